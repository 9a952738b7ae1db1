//! Writing outputs so that nothing is lost: a temp file in the target's folder, then a rename.
//!
//! Only regular files (and new names) are replaced that way. Anything else that already exists
//! at the path, a character device such as `/dev/null`, a FIFO, a socket or a terminal, is
//! written through: renaming over it would replace the device node with a plain file.
//!
//! Temp files are named `.NAME.friq-tmp-XXXXXX` beside the output `NAME`, so that one left by a
//! kill is recognisable; the next write of the same output removes such leftovers first.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::Error;

/// What a temp file's name holds between the output's name and the random letters.
const TEMP_MARK: &str = ".friq-tmp-";

/// Number of random letters at the end of a temp file's name.
const TEMP_RANDOM: usize = 6;

/// Write `contents` to `path` atomically: readers see the old file or the new one, never half.
/// A path that names something other than a regular file (a device, a FIFO) is written
/// through instead; a directory is refused.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), Error> {
    stage(path, contents)?.commit()
}

/// A write prepared by [`stage`]: a synced temp file beside the output, waiting for its rename,
/// or the contents for a device or FIFO, written through on commit. Dropped uncommitted, it
/// removes its temp file and leaves the output as it was.
pub(crate) struct Staged<'a> {
    path: PathBuf,
    tmp: Option<tempfile::NamedTempFile>,
    through: &'a [u8],
}

impl Staged<'_> {
    /// Rename the temp file over the output (or write a device or FIFO through).
    pub(crate) fn commit(self) -> Result<(), Error> {
        match self.tmp {
            Some(tmp) => tmp
                .persist(&self.path)
                .map(drop)
                .map_err(|e| Error::io(&self.path, "replace", e.error)),
            None => write_through(&self.path, self.through),
        }
    }
}

/// Refuses an output path that is a folder, before any work is done for it (a long run would
/// otherwise end in this error).
///
/// # Errors
/// `path` is an existing folder.
pub fn refuse_folder(path: &Path) -> Result<(), Error> {
    if std::fs::metadata(path).is_ok_and(|m| m.is_dir()) {
        return Err(
            Error::io(path, "write", std::io::Error::other("it is a folder"))
                .hint("name a file inside it"),
        );
    }
    Ok(())
}

/// Everything of [`write_atomic`] but the rename, so that several outputs can be written first
/// and renamed together (a rule file and its log). A device or FIFO is only written on commit.
pub(crate) fn stage<'a>(path: &Path, contents: &'a [u8]) -> Result<Staged<'a>, Error> {
    // Write through a symbolic link rather than replacing it.
    let resolved = std::fs::canonicalize(path).ok();
    let path = resolved.as_deref().unwrap_or(path);
    refuse_folder(path)?;
    let existing = std::fs::metadata(path).ok();
    match &existing {
        Some(m) if !m.is_file() => {
            return Ok(Staged {
                path: path.to_path_buf(),
                tmp: None,
                through: contents,
            });
        }
        _ => {}
    }
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    remove_stale_temps(dir, &name);
    let mut tmp = tempfile::Builder::new()
        .prefix(&format!(".{name}{TEMP_MARK}"))
        .rand_bytes(TEMP_RANDOM)
        .tempfile_in(dir)
        .map_err(|e| Error::io(path, "create a temporary file next to", e))?;
    tmp.write_all(contents)
        .map_err(|e| Error::io(path, "write", e))?;
    // A temp file is created owner-only; give the output the permissions (and, where allowed,
    // the owner) of the file it replaces, or those of an ordinary new file.
    let permissions = existing
        .as_ref()
        .map(|m| m.permissions())
        .or_else(new_file_permissions);
    // The owner first: changing it clears set-id bits that the permissions then restore.
    if let Some(m) = &existing {
        keep_owner(tmp.as_file(), m);
    }
    if let Some(p) = permissions {
        tmp.as_file()
            .set_permissions(p)
            .map_err(|e| Error::io(path, "set the permissions of", e))?;
    }
    tmp.as_file()
        .sync_all()
        .map_err(|e| Error::io(path, "write", e))?;
    Ok(Staged {
        path: path.to_path_buf(),
        tmp: Some(tmp),
        through: &[],
    })
}

/// Write into an existing non-regular file (device, FIFO, terminal) as it is.
fn write_through(path: &Path, contents: &[u8]) -> Result<(), Error> {
    let mut file = std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .map_err(|e| Error::io(path, "open", e))?;
    file.write_all(contents)
        .and_then(|_| file.flush())
        .map_err(|e| Error::io(path, "write", e))
}

/// Whether `file_name` is a temp file of friq's own naming for the output `name`.
fn is_own_temp(file_name: &str, name: &str) -> bool {
    file_name
        .strip_prefix('.')
        .and_then(|rest| rest.strip_prefix(name))
        .and_then(|rest| rest.strip_prefix(TEMP_MARK))
        .is_some_and(|random| {
            random.len() == TEMP_RANDOM && random.bytes().all(|b| b.is_ascii_alphanumeric())
        })
}

/// Remove temp files that an earlier, killed write of the output `name` left in `dir`.
/// Best effort: a leftover that cannot be removed does not stop the new write.
fn remove_stale_temps(dir: &Path, name: &str) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let is_file = entry.file_type().is_ok_and(|t| t.is_file());
        if is_file && is_own_temp(&entry.file_name().to_string_lossy(), name) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Give the temp file the owner and group of the file it replaces (`fmt --write` on a file of
/// another user, run as root). Without the right to do so the new file keeps the writer's.
fn keep_owner(file: &std::fs::File, old: &std::fs::Metadata) {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let Ok(new) = file.metadata() {
            if (new.uid(), new.gid()) != (old.uid(), old.gid()) {
                let _ = std::os::unix::fs::fchown(file, Some(old.uid()), Some(old.gid()));
            }
        }
    }
    #[cfg(not(unix))]
    let _ = (file, old);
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

    #[test]
    fn temp_files_are_recognisable_and_stale_ones_are_removed() {
        let dir = tempfile::tempdir().unwrap();
        let stale = dir.path().join(".out.txt.friq-tmp-AbC123");
        let foreign = dir.path().join(".out.txt.friq-tmp-keep-me");
        let other = dir.path().join(".other.txt.friq-tmp-AbC123");
        for p in [&stale, &foreign, &other] {
            std::fs::write(p, "left over").unwrap();
        }
        write_atomic(&dir.path().join("out.txt"), b"new").unwrap();
        assert!(
            !stale.exists(),
            "a stale temp of the same output is removed"
        );
        assert!(
            foreign.exists() && other.exists(),
            "other files are left alone"
        );
        assert!(is_own_temp(".out.txt.friq-tmp-x1Y2z3", "out.txt"));
        assert!(!is_own_temp("out.txt.friq-tmp-x1Y2z3", "out.txt"));
    }

    #[test]
    fn a_directory_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let e = write_atomic(dir.path(), b"x").unwrap_err();
        assert!(e.to_string().contains("it is a folder"), "{e}");
        assert!(refuse_folder(dir.path()).is_err());
        assert!(refuse_folder(&dir.path().join("new.txt")).is_ok());
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_is_written_through_not_replaced() {
        use std::os::unix::fs::FileTypeExt;
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("pipe");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: a valid NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0);
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read(fifo).unwrap())
        };
        write_atomic(&fifo, b"through the pipe").unwrap();
        assert_eq!(reader.join().unwrap(), b"through the pipe");
        assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    }

    #[cfg(unix)]
    #[test]
    fn a_character_device_stays_a_device() {
        use std::os::unix::fs::FileTypeExt;
        write_atomic(Path::new("/dev/null"), b"gone").unwrap();
        assert!(
            std::fs::metadata("/dev/null")
                .unwrap()
                .file_type()
                .is_char_device()
        );
    }

    /// Run as root (as on this project's machines and CI): a file of another user keeps its
    /// owner, and a read-only one its mode.
    #[cfg(unix)]
    #[test]
    fn replaced_files_keep_owner_and_read_only_mode() {
        use std::os::unix::fs::{MetadataExt, PermissionsExt};
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("theirs.frb");
        std::fs::write(&path, "old").unwrap();
        std::os::unix::fs::chown(&path, Some(4242), Some(4343))
            .expect("this test runs as root, like the project's CI");
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o444)).unwrap();
        write_atomic(&path, b"new").unwrap();
        let m = std::fs::metadata(&path).unwrap();
        assert_eq!((m.uid(), m.gid(), m.mode() & 0o777), (4242, 4343, 0o444));
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
    }
}
