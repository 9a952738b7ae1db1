//! Outputs checked before the work, and a rule file written with its log as a pair.

use std::path::Path;

use crate::error::{Error, ErrorKind};

/// The folder a file is written into (`.` for a bare name).
fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Check an output file before the work: not an input of the running command, not a folder,
/// its folder created if missing and writable. A training or reduction is then never lost for
/// want of a place to write it. A device or FIFO is written through, so it needs no folder
/// check.
pub fn prepare_file(out: &Path) -> Result<(), Error> {
    crate::output::refuse_inputs([out])?;
    if std::fs::metadata(out).is_ok_and(|m| !m.is_file() && !m.is_dir()) {
        return Ok(());
    }
    if out.is_dir() {
        return Err(Error::new(
            ErrorKind::InvalidValue,
            format!("the output `{}` is a folder", out.display()),
        )
        .hint("give a file name, e.g. `-o out.frb`"));
    }
    prepare_folder(folder_of(out))
}

/// [`prepare_file`] for a rule file and its log, `log` being the log's path: neither may be
/// an input of the running command.
pub(crate) fn prepare_pair(rule_file: &Path, log: &Path) -> Result<(), Error> {
    crate::output::refuse_inputs([log])?;
    prepare_file(rule_file)
}

/// Create a folder if missing and check that friq can write into it.
pub(crate) fn prepare_folder(dir: &Path) -> Result<(), Error> {
    if dir.exists() && !dir.is_dir() {
        return Err(Error::new(
            ErrorKind::InvalidValue,
            format!("the output folder `{}` is a file", dir.display()),
        )
        .hint("name a folder to write into (created when missing), not a file"));
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "create the folder", e))?;
    tempfile::Builder::new()
        .prefix(".friq-probe-")
        .tempfile_in(dir)
        .map(drop)
        .map_err(|e| Error::io(dir, "write into the folder", e))
}

/// Point a process environment's folder at where it is from `out`'s folder: a rule file
/// written elsewhere than its seed keeps starting the program where the seed did (the `in`
/// of `environment process "..." in "FOLDER"`). Nothing changes for other environments or
/// when both folders are the same.
pub(crate) fn relocate(rb: &mut crate::RuleBase, out: &Path) {
    let Some(crate::model::EnvironmentDecl::Process {
        folder,
        dir: Some(dir),
        ..
    }) = &mut rb.environment
    else {
        return;
    };
    let (Ok(target), Ok(from)) = (dir.canonicalize(), folder_of(out).canonicalize()) else {
        return;
    };
    let common = target
        .components()
        .zip(from.components())
        .take_while(|(a, b)| a == b)
        .count();
    let mut rel = std::path::PathBuf::new();
    for _ in from.components().skip(common) {
        rel.push("..");
    }
    for c in target.components().skip(common) {
        rel.push(c);
    }
    *folder = (!rel.as_os_str().is_empty()).then(|| rel.to_string_lossy().into_owned());
}

/// Write a rule file and its log as a pair once `check` (that the rule file reads back) has
/// passed: one [`crate::output::Outputs`] set, so both temp files are written and synced
/// first, then the log is renamed into place, then the rule file, and a failure puts back
/// what was replaced. A crash between the renames leaves a new log beside the old rule file,
/// which the fingerprint in the rule file's provenance reveals when the pair is read
/// ([`super::check_log`]). When `check` fails, nothing is renamed and its error is returned
/// (before any error of the writing).
///
/// The temp files are written and synced on a second thread while `check` runs, so that the
/// wait for the disk (`fsync`, often milliseconds on a busy file system) overlaps the check
/// instead of following it. Every file is still synced before its rename, as before: the
/// overlap moves no rename earlier than its sync and drops none. (Measured on this project's
/// ext4 machine, `fdatasync` instead of `fsync` and syncing the two files from two threads
/// were no faster: the journal commit is the wait either way.)
pub(crate) fn write_pair_checked<E: From<Error>>(
    rule_file: &Path,
    rules: &str,
    log: &Path,
    log_text: &str,
    check: impl FnOnce() -> Result<(), E>,
) -> Result<(), E> {
    // One set, the log first and the rule file last (it vouches for the log): the temp files
    // of `output::Outputs`, named as friq's own, stale ones removed, mode and owner kept,
    // devices written through on commit, an input of the command refused.
    let stage_both = || {
        let mut set = crate::output::Outputs::new();
        set.add(log, log_text);
        set.add(rule_file, rules);
        set.stage()
    };
    let (checked, staged) = std::thread::scope(|s| {
        match std::thread::Builder::new().spawn_scoped(s, stage_both) {
            Ok(staging) => {
                let checked = check();
                let staged = staging
                    .join()
                    .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
                (checked, Some(staged))
            }
            // No second thread: one after the other, the check first.
            Err(_) => (check(), None),
        }
    });
    checked?;
    let staged = match staged {
        Some(staged) => staged?,
        None => stage_both()?,
    };
    Ok(staged.commit()?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outputs_are_checked_before_the_work() {
        let dir = tempfile::tempdir().unwrap();
        let err = prepare_file(dir.path()).unwrap_err();
        assert!(err.to_string().ends_with("is a folder"), "{err}");
        let file = dir.path().join("file");
        std::fs::write(&file, "x").unwrap();
        assert!(prepare_file(&file.join("out.frb")).is_err());
        let nested = dir.path().join("a/b/out.frb");
        prepare_file(&nested).unwrap();
        assert!(dir.path().join("a/b").is_dir());
        let names: Vec<_> = std::fs::read_dir(dir.path().join("a/b")).unwrap().collect();
        assert!(names.is_empty(), "the probe is removed");
    }

    #[test]
    fn a_pair_is_written_whole() {
        let dir = tempfile::tempdir().unwrap();
        let (rb, log) = (dir.path().join("o.frb"), dir.path().join("o.log.csv"));
        write_pair_checked(&rb, "rules", &log, "log", || Ok::<_, Error>(())).unwrap();
        assert_eq!(std::fs::read_to_string(&rb).unwrap(), "rules");
        assert_eq!(std::fs::read_to_string(&log).unwrap(), "log");
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            2,
            "no temp files left"
        );
    }

    #[test]
    fn a_failed_check_leaves_the_old_pair_and_no_temp_files() {
        let dir = tempfile::tempdir().unwrap();
        let (rb, log) = (dir.path().join("o.frb"), dir.path().join("o.log.csv"));
        std::fs::write(&rb, "old rules").unwrap();
        std::fs::write(&log, "old log").unwrap();
        let refuse = || Err(Error::new(ErrorKind::Syntax, "does not read back"));
        let err = write_pair_checked(&rb, "new", &log, "new", refuse).unwrap_err();
        assert_eq!(err.to_string(), "does not read back");
        assert_eq!(std::fs::read_to_string(&rb).unwrap(), "old rules");
        assert_eq!(std::fs::read_to_string(&log).unwrap(), "old log");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
        // The check's error comes first, even when the writing fails as well.
        let nowhere = dir.path().join("missing/o.frb");
        let err = write_pair_checked(&nowhere, "x", &log, "x", refuse).unwrap_err();
        assert_eq!(err.to_string(), "does not read back");
        assert!(write_pair_checked(&nowhere, "x", &log, "x", || Ok::<_, Error>(())).is_err());
    }
}
