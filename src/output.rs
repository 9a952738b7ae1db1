//! Writing outputs so that nothing is lost: a temp file in the target's folder, then a rename.

use std::io::Write;
use std::path::Path;

use crate::error::Error;

/// Write `contents` to `path` atomically: readers see the old file or the new one, never half.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), Error> {
    // Write through a symbolic link rather than replacing it.
    let resolved = std::fs::canonicalize(path).ok();
    let path = resolved.as_deref().unwrap_or(path);
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::NamedTempFile::new_in(dir)
        .map_err(|e| Error::io(path, "create a temporary file next to", e))?;
    tmp.write_all(contents)
        .map_err(|e| Error::io(path, "write", e))?;
    // A temp file is created owner-only; give the output the permissions of the file it
    // replaces, or those of an ordinary new file.
    let permissions = std::fs::metadata(path)
        .map(|m| m.permissions())
        .ok()
        .or_else(new_file_permissions);
    if let Some(p) = permissions {
        tmp.as_file()
            .set_permissions(p)
            .map_err(|e| Error::io(path, "set the permissions of", e))?;
    }
    tmp.as_file()
        .sync_all()
        .map_err(|e| Error::io(path, "write", e))?;
    tmp.persist(path)
        .map_err(|e| Error::io(path, "replace", e.error))?;
    Ok(())
}

/// Refuse to write `out` when it is one of the `inputs`: an input is never overwritten
/// unless the user asks for it (`fmt --write`).
pub fn ensure_not_input(out: &Path, inputs: &[&Path]) -> Result<(), Error> {
    let Ok(target) = std::fs::canonicalize(out) else {
        return Ok(()); // a new file is no input
    };
    for input in inputs {
        if std::fs::canonicalize(input).is_ok_and(|i| i == target) {
            return Err(Error::new(
                crate::ErrorKind::InvalidValue,
                format!(
                    "the output `{}` is the input `{}`",
                    out.display(),
                    input.display()
                ),
            )
            .hint("write to another file; only `friq fmt --write` rewrites its input"));
        }
    }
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

/// The permissions of an ordinary new file (`rw-r--r--`) on Unix; elsewhere the temp file's
/// own are fine.
fn new_file_permissions() -> Option<std::fs::Permissions> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        Some(std::fs::Permissions::from_mode(0o644))
    }
    #[cfg(not(unix))]
    {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(unix)]
    #[test]
    fn replaced_files_keep_their_permissions() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.txt");
        write_atomic(&path, b"one").unwrap();
        assert_eq!(
            std::fs::metadata(&path).unwrap().permissions().mode() & 0o777,
            0o644
        );
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o600)).unwrap();
        write_atomic(&path, b"two").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        assert_eq!(
            std::fs::metadata(&path).unwrap().permissions().mode() & 0o777,
            0o600
        );
    }
}
