//! Writing outputs so that nothing is lost: a temp file in the target's folder, then a rename.

use std::io::Write;
use std::path::Path;

use crate::error::Error;

/// Write `contents` to `path` atomically: readers see the old file or the new one, never half.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), Error> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::NamedTempFile::new_in(dir)
        .map_err(|e| Error::io(path, "create a temporary file next to", e))?;
    tmp.write_all(contents)
        .map_err(|e| Error::io(path, "write", e))?;
    tmp.as_file()
        .sync_all()
        .map_err(|e| Error::io(path, "write", e))?;
    tmp.persist(path)
        .map_err(|e| Error::io(path, "replace", e.error))?;
    Ok(())
}

/// Write to `path`, or to standard output when `path` is `None` or `-`.
pub fn write_or_stdout(path: Option<&Path>, contents: &str) -> Result<(), Error> {
    match path.filter(|p| p.as_os_str() != "-") {
        Some(p) => write_atomic(p, contents.as_bytes()),
        None => {
            let mut out = std::io::stdout().lock();
            out.write_all(contents.as_bytes())
                .and_then(|_| out.flush())
                .map_err(|e| Error::io(Path::new("<stdout>"), "write", e))
        }
    }
}
