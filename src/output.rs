//! Writing outputs so that nothing is lost: a temp file in the target's folder, then a rename;
//! several files as one set; and never over an input of the running command.
//!
//! Only regular files (and new names) are replaced that way. Anything else that already exists
//! at the path, a character device such as `/dev/null`, a FIFO, a socket or a terminal, is
//! written through: renaming over it would replace the device node with a plain file.
//!
//! No output replaces a file the running command read ([`crate::input`]): every write checks
//! its target, after following symbolic links, against the command's inputs, so a command
//! gets the check without asking for it. Commands check their outputs before the work as
//! well ([`refuse_inputs`]), so a long run is not lost to the check at its end. Only
//! `friq fmt --write` rewrites its input, and says so ([`rewrite`]).
//!
//! Temp files are named `.NAME.friq-tmp-XXXXXX` beside the output `NAME` (and the old file
//! kept while a set is renamed `.NAME.friq-old-XXXXXX`), so that one left by a kill is
//! recognisable ([`is_leftover`]); the next write of the same output removes such leftovers.

// The one place that writes, renames and removes outputs (clippy.toml).
#![allow(clippy::disallowed_methods)]

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{Error, ErrorKind};

/// What a temp file's name holds between the output's name and the random letters.
const TEMP_MARK: &str = ".friq-tmp-";

/// What the name of the old file's link holds while a set is renamed (see [`Outputs`]).
const OLD_MARK: &str = ".friq-old-";

/// Number of random letters at the end of a temp file's name.
const TEMP_RANDOM: usize = 6;

/// Write `contents` to `path` atomically: readers see the old file or the new one, never half.
/// A path that names something other than a regular file (a device, a FIFO) is written
/// through instead; a folder, and an input of the running command, are refused.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), Error> {
    let mut set = Outputs::new();
    set.add(path, contents);
    set.write()
}

/// Rewrite the input `path` in place, atomically (`friq fmt --write`): the one write that may
/// replace a file the command read.
pub fn rewrite(path: &Path, contents: &[u8]) -> Result<(), Error> {
    stage(path, contents.to_vec(), Replace::InputToo)?.commit()
}

/// Files replaced together: the `.h` and `.c` of a controller, a rule file and its log, a
/// report with its plots.
///
/// Every file is written beside its target and synced first ([`Outputs::stage`]); then the
/// devices and FIFOs among the targets are written through; then the files are renamed into
/// place in the order they were added. A failure before the last rename puts back the files
/// it had replaced (their old contents stay linked beside them until the set is in place), so
/// a failed write replaces nothing. A kill in the microseconds between two renames can still
/// leave the first files new: add the file that vouches for the others last (a rule file,
/// whose provenance holds its log's fingerprint).
#[derive(Debug, Default)]
pub struct Outputs {
    files: Vec<(PathBuf, Vec<u8>)>,
}

impl Outputs {
    /// No files yet.
    pub fn new() -> Outputs {
        Outputs::default()
    }

    /// Add a file to write; renamed after the files added before it.
    pub fn add(&mut self, path: impl Into<PathBuf>, contents: impl Into<Vec<u8>>) {
        self.files.push((path.into(), contents.into()));
    }

    /// Add every file of `other`, after these.
    pub fn append(&mut self, other: Outputs) {
        self.files.extend(other.files);
    }

    /// The targets, in order.
    pub fn paths(&self) -> impl Iterator<Item = &Path> {
        self.files.iter().map(|(p, _)| p.as_path())
    }

    /// Write and sync every file beside its target; nothing is replaced yet.
    ///
    /// # Errors
    /// A target that is a folder or an input of the running command, two files at one path,
    /// or a temp file that cannot be written (a full disk): then no temp file is left.
    pub fn stage(self) -> Result<StagedSet, Error> {
        let mut staged: Vec<Staged> = Vec::with_capacity(self.files.len());
        for (path, contents) in self.files {
            let s = stage(&path, contents, Replace::NoInput)?;
            if staged.iter().any(|o| o.path == s.path) {
                return Err(Error::new(
                    ErrorKind::InvalidValue,
                    format!("two outputs would be written to `{}`", path.display()),
                )
                .hint("please report this with the command and its input"));
            }
            staged.push(s);
        }
        Ok(StagedSet { files: staged })
    }

    /// [`Outputs::stage`], then [`StagedSet::commit`].
    ///
    /// # Errors
    /// As those: nothing is replaced then.
    pub fn write(self) -> Result<(), Error> {
        self.stage()?.commit()
    }
}

/// A set of outputs staged by [`Outputs::stage`], waiting for its renames. Dropped
/// uncommitted, it removes its temp files and leaves every output as it was.
#[derive(Debug)]
pub struct StagedSet {
    files: Vec<Staged>,
}

impl StagedSet {
    /// Write the devices and FIFOs through, then rename every temp file over its target in
    /// order; a failure puts back what was already replaced.
    ///
    /// # Errors
    /// A device that cannot be written or a rename that fails (the error says what was put
    /// back).
    pub fn commit(self) -> Result<(), Error> {
        let (through, files): (Vec<Staged>, Vec<Staged>) =
            self.files.into_iter().partition(|s| s.tmp.is_none());
        for s in through {
            s.commit()?;
        }
        // The old file of each target, linked beside it until every rename is done.
        let olds: Vec<Option<tempfile::TempPath>> = files.iter().map(Staged::keep_old).collect();
        let mut done: Vec<(PathBuf, Option<tempfile::TempPath>)> = Vec::new();
        for (s, old) in files.into_iter().zip(olds) {
            let path = s.path.clone();
            if let Err(e) = s.commit() {
                return Err(put_back(done, e));
            }
            done.push((path, old));
        }
        Ok(())
    }
}

/// Undo the renames of `done` after `error`: each target gets its old file back (or is
/// removed when it was new); the error says so.
fn put_back(done: Vec<(PathBuf, Option<tempfile::TempPath>)>, error: Error) -> Error {
    if done.is_empty() {
        return error;
    }
    let mut names = Vec::new();
    for (path, old) in done.into_iter().rev() {
        let undone = match old {
            Some(old) => std::fs::rename(&old, &path),
            None => std::fs::remove_file(&path),
        };
        if undone.is_ok() {
            names.push(format!("`{}`", path.display()));
        }
    }
    names.reverse();
    error.note(
        None,
        format!(
            "{} put back as {} were: the outputs are written together or not at all",
            names.join(", "),
            if names.len() == 1 { "it" } else { "they" }
        ),
    )
}

/// Whether an output may replace an input of the running command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Replace {
    /// No: the usual case.
    NoInput,
    /// Yes: `fmt --write`.
    InputToo,
}

/// A write prepared by [`stage`]: a synced temp file beside the output, waiting for its rename,
/// or the contents for a device or FIFO, written through on commit. Dropped uncommitted, it
/// removes its temp file and leaves the output as it was.
#[derive(Debug)]
pub(crate) struct Staged {
    path: PathBuf,
    tmp: Option<tempfile::NamedTempFile>,
    through: Vec<u8>,
}

impl Staged {
    /// Rename the temp file over the output (or write a device or FIFO through).
    fn commit(self) -> Result<(), Error> {
        match self.tmp {
            Some(tmp) => tmp
                .persist(&self.path)
                .map(drop)
                .map_err(|e| Error::io(&self.path, "replace", e.error)),
            None => write_through(&self.path, &self.through),
        }
    }

    /// A second link to the file this output replaces, named `.NAME.friq-old-XXXXXX` beside
    /// it and removed when dropped: a failed set is put back from it. `None` for a new file,
    /// or where the file system has no hard links (then that file cannot be put back).
    fn keep_old(&self) -> Option<tempfile::TempPath> {
        if std::fs::symlink_metadata(&self.path).map_or(true, |m| !m.is_file()) {
            return None;
        }
        let (dir, name) = dir_and_name(&self.path);
        tempfile::Builder::new()
            .prefix(&format!(".{name}{OLD_MARK}"))
            .rand_bytes(TEMP_RANDOM)
            .make_in(dir, |link| std::fs::hard_link(&self.path, link))
            .ok()
            .map(tempfile::NamedTempFile::into_temp_path)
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

/// Refuses outputs that are inputs of the running command, before the work: every write
/// checks this too, but a training should not run for an hour to be refused at its end.
///
/// # Errors
/// The first output that is an input, naming both.
pub fn refuse_inputs<P: AsRef<Path>>(outputs: impl IntoIterator<Item = P>) -> Result<(), Error> {
    for out in outputs {
        let out = out.as_ref();
        if let Some(input) = crate::input::input_at(out) {
            return Err(replaces_input(out, &input));
        }
    }
    Ok(())
}

fn replaces_input(out: &Path, input: &Path) -> Error {
    let message = if out == input {
        format!(
            "the output `{}` is the input `{}`",
            out.display(),
            input.display()
        )
    } else {
        format!(
            "the output `{}` is the input `{}` (the same file)",
            out.display(),
            input.display()
        )
    };
    Error::new(ErrorKind::InvalidValue, message)
        .hint("write to another file or folder: no command replaces its own input (only `friq fmt --write` rewrites one)")
}

/// The folder of `path` (`.` for a bare name) and its file name.
fn dir_and_name(path: &Path) -> (&Path, String) {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    (dir, name)
}

/// Everything of a write but the rename, so that several outputs can be written first and
/// renamed together ([`Outputs`]). A device or FIFO is only written on commit.
fn stage(path: &Path, contents: Vec<u8>, replace: Replace) -> Result<Staged, Error> {
    if replace == Replace::NoInput {
        refuse_inputs([path])?;
    }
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
    let (dir, name) = dir_and_name(path);
    remove_stale_temps(dir, &name);
    let mut tmp = tempfile::Builder::new()
        .prefix(&format!(".{name}{TEMP_MARK}"))
        .rand_bytes(TEMP_RANDOM)
        .tempfile_in(dir)
        .map_err(|e| Error::io(path, "create a temporary file next to", e))?;
    tmp.write_all(&contents)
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
        through: Vec::new(),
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

/// Whether `file_name` is a temp file (or a kept old file) of friq's own naming for the
/// output `name`.
fn is_own_temp(file_name: &str, name: &str) -> bool {
    file_name
        .strip_prefix('.')
        .and_then(|rest| rest.strip_prefix(name))
        .is_some_and(is_leftover_tail)
}

/// `.friq-tmp-XXXXXX` or `.friq-old-XXXXXX`.
fn is_leftover_tail(tail: &str) -> bool {
    [TEMP_MARK, OLD_MARK]
        .iter()
        .filter_map(|mark| tail.strip_prefix(mark))
        .any(|random| {
            random.len() == TEMP_RANDOM && random.bytes().all(|b| b.is_ascii_alphanumeric())
        })
}

/// Whether `path` names a file friq leaves only when killed while writing: a temp file
/// `.NAME.friq-tmp-XXXXXX` or a kept old file `.NAME.friq-old-XXXXXX` (the next write of
/// `NAME` removes it). Commands that take many files skip such names.
pub fn is_leftover(path: &Path) -> bool {
    let Some(file_name) = path.file_name().and_then(|n| n.to_str()) else {
        return false;
    };
    let Some(rest) = file_name.strip_prefix('.') else {
        return false;
    };
    let tail = rest.len().saturating_sub(TEMP_MARK.len() + TEMP_RANDOM);
    rest.is_char_boundary(tail) && tail > 0 && is_leftover_tail(&rest[tail..])
}

/// Remove temp files that an earlier, killed write of the output `name` left in `dir`.
/// Best effort: a leftover that cannot be removed does not stop the new write; one the
/// running command reads is no leftover.
fn remove_stale_temps(dir: &Path, name: &str) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let is_file = entry.file_type().is_ok_and(|t| t.is_file());
        let path = entry.path();
        if is_file
            && is_own_temp(&entry.file_name().to_string_lossy(), name)
            && crate::input::input_at(&path).is_none()
        {
            let _ = std::fs::remove_file(path);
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
        assert!(is_own_temp(".out.txt.friq-old-x1Y2z3", "out.txt"));
        assert!(!is_own_temp("out.txt.friq-tmp-x1Y2z3", "out.txt"));
        assert!(is_leftover(Path::new("dir/.out.frb.friq-tmp-x1Y2z3")));
        assert!(is_leftover(Path::new(".a.friq-old-x1Y2z3")));
        for name in [
            "out.frb",
            ".out.frb",
            ".friq-tmp-x1Y2z3",
            ".é.friq-tmp-x1Y2z",
            "x.friq-tmp-abcdef",
        ] {
            assert!(!is_leftover(Path::new(name)), "{name}");
        }
    }

    /// A folder's files and their contents, sorted.
    fn listing(dir: &Path) -> Vec<(String, String)> {
        let mut v: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| {
                let p = e.unwrap().path();
                let name = p.file_name().unwrap().to_string_lossy().into_owned();
                (
                    name,
                    std::fs::read_to_string(&p).unwrap_or_else(|_| "<folder>".into()),
                )
            })
            .collect();
        v.sort();
        v
    }

    fn old_pair(dir: &Path) -> (PathBuf, PathBuf) {
        let (h, c) = (dir.join("ctl.h"), dir.join("ctl.c"));
        std::fs::write(&h, "old h").unwrap();
        std::fs::write(&c, "old c").unwrap();
        (h, c)
    }

    #[test]
    fn a_set_is_written_whole_and_leaves_nothing_beside_it() {
        let dir = tempfile::tempdir().unwrap();
        let (h, c) = old_pair(dir.path());
        let mut set = Outputs::new();
        set.add(&h, "new h");
        set.add(&c, "new c");
        set.add(dir.path().join("new.txt"), "new");
        set.write().unwrap();
        let s = |a: &str, b: &str| (a.to_owned(), b.to_owned());
        assert_eq!(
            listing(dir.path()),
            [
                s("ctl.c", "new c"),
                s("ctl.h", "new h"),
                s("new.txt", "new")
            ]
        );
    }

    #[test]
    fn a_set_that_cannot_be_staged_replaces_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let (h, c) = old_pair(dir.path());
        let before = listing(dir.path());
        let mut set = Outputs::new();
        set.add(&h, "new h");
        set.add(&c, "new c");
        set.add(dir.path().join("missing/x.c"), "x");
        assert!(set.write().is_err());
        assert_eq!(listing(dir.path()), before, "old pair, no temp files");
        let mut twice = Outputs::new();
        twice.add(&h, "one");
        twice.add(dir.path().join(".").join("ctl.h"), "two");
        let e = twice.write().unwrap_err();
        assert!(
            e.to_string().starts_with("two outputs would be written to"),
            "{e}"
        );
        assert_eq!(listing(dir.path()), before);
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn a_device_of_a_set_that_fails_replaces_nothing() {
        // `train -o /dev/full`: the log beside it must not be replaced (or created) either.
        let dir = tempfile::tempdir().unwrap();
        let (h, _) = old_pair(dir.path());
        let before = listing(dir.path());
        let mut set = Outputs::new();
        set.add(&h, "new h");
        set.add("/dev/full", "rules");
        let e = set.write().unwrap_err();
        assert!(e.to_string().contains("no space left on device"), "{e}");
        assert_eq!(listing(dir.path()), before);
    }

    #[test]
    fn a_rename_that_fails_puts_back_the_files_already_replaced() {
        let dir = tempfile::tempdir().unwrap();
        let (h, c) = old_pair(dir.path());
        let fresh = dir.path().join("fresh.txt");
        let mut set = Outputs::new();
        set.add(&h, "new h");
        set.add(&fresh, "new file");
        set.add(&c, "new c");
        let staged = set.stage().unwrap();
        // Between staging and renaming, `ctl.c` becomes a folder that holds a file: renaming
        // a file over it fails.
        std::fs::remove_file(&c).unwrap();
        std::fs::create_dir(&c).unwrap();
        std::fs::write(c.join("inside"), "x").unwrap();
        let e = staged.commit().unwrap_err();
        assert!(e.to_string().starts_with("cannot replace"), "{e}");
        let shown = format!("{e:#}");
        assert!(shown.contains("put back as they were"), "{shown}");
        let s = |a: &str, b: &str| (a.to_owned(), b.to_owned());
        assert_eq!(
            listing(dir.path()),
            [s("ctl.c", "<folder>"), s("ctl.h", "old h")],
            "the old `ctl.h`, no `fresh.txt`, no temp or old files"
        );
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
