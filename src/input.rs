//! Reading inputs: every file friq reads goes through [`read_text`], which refuses a file
//! larger than its kind's limit (before holding more of it than the limit) and notes it as
//! an input of the running command, so that no output of that command replaces it
//! ([`crate::output`] refuses to write over a noted input).
//!
//! Noting is on only in a process that asks for it ([`note_inputs`]; the `friq` command does
//! at its start, so every command has the check): a library caller may well load a file and
//! save over it later, which is no command replacing its own input.

// The one place that opens inputs (clippy.toml).
#![allow(clippy::disallowed_methods)]

use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::error::{Error, ErrorKind};

/// The largest rule file, YAML or JSON document or template friq reads: 64 MiB, about 600,000
/// rules. Parsing holds several times a document's size in memory.
pub const MAX_DOCUMENT_BYTES: u64 = 64 << 20;

/// The largest log or csv table friq reads (training and reduction logs, `infer --csv`
/// queries, reference tables): 1 GiB, some 20 million log lines.
pub const MAX_TABLE_BYTES: u64 = 1 << 30;

/// What a file is, for its size limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A rule file, a YAML or JSON document, a template: [`MAX_DOCUMENT_BYTES`].
    Document,
    /// A log or a csv table: [`MAX_TABLE_BYTES`].
    Table,
}

impl Kind {
    fn limit(self) -> u64 {
        match self {
            Kind::Document => MAX_DOCUMENT_BYTES,
            Kind::Table => MAX_TABLE_BYTES,
        }
    }
}

/// One regular file: on Unix its device and inode, which every path of it shares (symbolic
/// and hard links alike); elsewhere its canonical path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct FileId(Identity);

#[cfg(unix)]
type Identity = (u64, u64);
#[cfg(not(unix))]
type Identity = PathBuf;

impl FileId {
    /// The regular file at `path` (links followed); `None` for a missing file and for
    /// anything that is not a regular file (a device, a FIFO: nothing to replace).
    pub(crate) fn of(path: &Path) -> Option<FileId> {
        let meta = std::fs::metadata(path).ok().filter(|m| m.is_file())?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            Some(FileId((meta.dev(), meta.ino())))
        }
        #[cfg(not(unix))]
        {
            let _ = meta;
            std::fs::canonicalize(path).ok().map(FileId)
        }
    }
}

/// The files a command has read, each as its path was first given.
#[derive(Debug, Default)]
struct Inputs(Vec<(FileId, PathBuf)>);

impl Inputs {
    fn note(&mut self, path: &Path) {
        if let Some(id) = FileId::of(path) {
            if !self.0.iter().any(|(i, _)| *i == id) {
                self.0.push((id, path.to_path_buf()));
            }
        }
    }

    /// The input that `path` is (links followed), as it was given.
    fn find(&self, path: &Path) -> Option<PathBuf> {
        let id = FileId::of(path)?;
        self.0
            .iter()
            .find(|(i, _)| *i == id)
            .map(|(_, p)| p.clone())
    }
}

/// The inputs of the running command; `None` while noting is off.
static NOTED: Mutex<Option<Inputs>> = Mutex::new(None);

fn noted() -> std::sync::MutexGuard<'static, Option<Inputs>> {
    NOTED
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Note every file read from now on as an input of the running command: no output of this
/// process may replace one (`crate::output`). The `friq` command calls this once at its
/// start.
pub fn note_inputs() {
    noted().get_or_insert_with(Inputs::default);
}

/// Note `path` as an input of the running command (when noting is on).
pub(crate) fn note(path: &Path) {
    if let Some(inputs) = noted().as_mut() {
        inputs.note(path);
    }
}

/// The input of the running command that `path` is (links followed), as it was given.
pub(crate) fn input_at(path: &Path) -> Option<PathBuf> {
    noted().as_ref()?.find(path)
}

/// Read a text file as an input of the running command (`note`).
///
/// # Errors
/// The file cannot be read, is not UTF-8, or is larger than `kind`'s limit (then no more
/// than the limit is read, so a huge file or an endless device costs no memory).
pub fn read_text(path: &Path, kind: Kind) -> Result<String, Error> {
    let text = read_unnoted(path, kind)?;
    note(path);
    Ok(text)
}

/// [`read_text`] without noting the file as an input: for a look at a file the command may
/// replace (the previous run in an extract folder).
///
/// # Errors
/// As [`read_text`].
pub(crate) fn read_unnoted(path: &Path, kind: Kind) -> Result<String, Error> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, "read", e))?;
    let limit = kind.limit();
    let mut bytes = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(path, "read", e))?;
    if bytes.len() as u64 > limit {
        return Err(too_large(path, kind));
    }
    // As `std::fs::read_to_string` words it.
    String::from_utf8(bytes).map_err(|_| {
        let invalid = std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "stream did not contain valid UTF-8",
        );
        Error::io(path, "read", invalid)
    })
}

fn too_large(path: &Path, kind: Kind) -> Error {
    let (what, mib) = match kind {
        Kind::Document => ("a rule file or document", MAX_DOCUMENT_BYTES >> 20),
        Kind::Table => ("a log or table", MAX_TABLE_BYTES >> 20),
    };
    Error::new(
        ErrorKind::Io,
        format!(
            "cannot read `{}`: it is larger than {mib} MiB, the limit for {what}",
            path.display()
        ),
    )
    .hint("split it, or check that it is the file you meant (README \"Limits\")")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_above_the_limit_is_refused_without_reading_it_whole() {
        // /dev/zero never ends: only the limit and one byte are read.
        let e = read_unnoted(Path::new("/dev/zero"), Kind::Document).unwrap_err();
        assert_eq!(
            e.to_string(),
            "cannot read `/dev/zero`: it is larger than 64 MiB, the limit for a rule file or document"
        );
        assert_eq!(e.kind(), ErrorKind::Io);
        let dir = tempfile::tempdir().unwrap();
        let small = dir.path().join("small.csv");
        std::fs::write(&small, "a,b\n").unwrap();
        assert_eq!(read_unnoted(&small, Kind::Table).unwrap(), "a,b\n");
        std::fs::write(&small, [0xff, 0xfe]).unwrap();
        let e = read_unnoted(&small, Kind::Table).unwrap_err();
        assert!(
            e.to_string()
                .ends_with("stream did not contain valid UTF-8"),
            "{e}"
        );
    }

    #[test]
    fn an_input_is_found_by_any_path_to_it() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("in.frb");
        std::fs::write(&file, "x").unwrap();
        let mut inputs = Inputs::default();
        inputs.note(&file);
        inputs.note(&dir.path().join("./in.frb"));
        inputs.note(&dir.path().join("missing.frb"));
        assert_eq!(inputs.0.len(), 1, "one file, noted once");
        assert_eq!(
            inputs.find(&dir.path().join("./in.frb")),
            Some(file.clone())
        );
        assert_eq!(inputs.find(&dir.path().join("other.frb")), None);
        // Replaced by a rename, the path is another file: no longer the input.
        std::fs::write(dir.path().join("new"), "y").unwrap();
        std::fs::rename(dir.path().join("new"), &file).unwrap();
        assert_eq!(inputs.find(&file), None);
    }

    #[test]
    fn a_file_is_the_same_through_every_link() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("in.frb");
        std::fs::write(&file, "x").unwrap();
        let id = FileId::of(&file).unwrap();
        #[cfg(unix)]
        {
            let link = dir.path().join("link.frb");
            std::os::unix::fs::symlink(&file, &link).unwrap();
            assert_eq!(FileId::of(&link), Some(id.clone()));
        }
        let other = dir.path().join("other.frb");
        std::fs::write(&other, "x").unwrap();
        assert_ne!(FileId::of(&other), Some(id));
        assert_eq!(FileId::of(&dir.path().join("missing")), None);
        assert_eq!(FileId::of(Path::new("/dev/null")), None, "a device");
        assert_eq!(FileId::of(dir.path()), None, "a folder");
    }
}
