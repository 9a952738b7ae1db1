//! Shared test helpers: paths of shipped files, fixtures and the reference data.

use std::path::{Path, PathBuf};

/// The crate root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every shipped seed rule-base.
pub fn shipped_rulebases() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("rulebases"))
        .expect("rulebases/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "frb"))
        .collect();
    v.sort();
    assert!(v.len() >= 3, "the three benchmark seeds are shipped");
    v
}

/// The reference rule-bases, shipped as test data in `tests/fixtures/reference/` (numbers
/// only; see the README there), so every reproduction test runs on a fresh clone.
pub fn reference_dir() -> PathBuf {
    root().join("tests/fixtures/reference")
}

/// Load a rule file, panicking with its rendered diagnostics.
pub fn load(path: &Path) -> friq::RuleBase {
    friq::load(path).unwrap_or_else(|d| panic!("{d:#}"))
}

/// A valid fixture by file name.
pub fn valid_fixture(name: &str) -> PathBuf {
    root().join("tests/fixtures/valid").join(name)
}

/// The file stem, for snapshot names.
pub fn stem(path: &Path) -> String {
    path.file_stem()
        .expect("a file name")
        .to_string_lossy()
        .into_owned()
}

/// Every image a Markdown report refers to, `![..](FILE)`.
pub fn images(report: &str) -> Vec<String> {
    report
        .match_indices("](")
        .map(|(i, _)| report[i + 2..].split(')').next().unwrap().to_string())
        .collect()
}

/// What a command did when Ctrl-C came after a line of its standard error ([`until_ctrl_c`];
/// [`train_until_ctrl_c`]: `friq train SEED -o DIR/out.frb` after its first milestone line).
pub struct Interrupted {
    /// Its exit code.
    pub code: Option<i32>,
    /// Its standard error up to the line it waited for (the last).
    pub before: Vec<String>,
    /// Its standard error after that line.
    pub rest: Vec<String>,
    /// The folder of `out.frb` and `out.log.csv`.
    pub dir: tempfile::TempDir,
}

/// Train `seed` so that the stop test never holds, and send SIGINT after the first
/// milestone line: to friq alone, or (`group`) to friq's whole process group, as a terminal
/// does.
pub fn train_until_ctrl_c(seed: &Path, group: bool) -> Interrupted {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.frb");
    let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_friq"));
    command
        .arg("train")
        .arg(seed)
        .arg("-o")
        .arg(out)
        // success_above that no reward reaches: the stop test never holds.
        .args(["--set", "success_above=1e300", "--max-episodes", "1000000"]);
    until_ctrl_c(command, "episode 1:", group, dir)
}

/// Run `command` (whose outputs go into `dir`) until its standard error shows a line starting
/// with `first`, then send SIGINT to it alone or (`group`) to its whole process group.
pub fn until_ctrl_c(
    mut command: std::process::Command,
    first: &str,
    group: bool,
    dir: tempfile::TempDir,
) -> Interrupted {
    use std::io::{BufRead, BufReader};
    use std::os::unix::process::CommandExt;
    use std::process::{Command, Stdio};
    command.stdout(Stdio::null()).stderr(Stdio::piped());
    if group {
        command.process_group(0);
    }
    let mut child = command.spawn().unwrap();
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let mut before = Vec::new();
    for line in lines.by_ref().map(|l| l.unwrap()) {
        let found = line.starts_with(first);
        before.push(line);
        if found {
            break;
        }
    }
    assert!(
        child.try_wait().unwrap().is_none(),
        "it ended before a line starting with `{first}`: {before:?}"
    );
    let target = match group {
        true => format!("-{}", child.id()),
        false => child.id().to_string(),
    };
    let kill = Command::new("kill")
        .args(["-INT", "--", &target])
        .status()
        .unwrap();
    assert!(kill.success());
    let rest = lines.map(|l| l.unwrap()).collect();
    Interrupted {
        code: child.wait().unwrap().code(),
        before,
        rest,
        dir,
    }
}

impl Interrupted {
    /// Not a finished run: exit code 130, and it says so; the rule file it wrote reads back
    /// and records the interruption.
    pub fn assert_stopped_and_written(&self) {
        assert_eq!(self.code, Some(130), "{:?}", self.rest);
        let said = self.rest.iter().any(|l| l.starts_with("interrupted: "));
        assert!(said, "{:?}", self.rest);
        let text = std::fs::read_to_string(self.dir.path().join("out.frb")).unwrap();
        friq::parse_str("out", &text).unwrap_or_else(|d| panic!("{d:#}"));
        assert!(text.contains("interrupted, the stop test was not met"));
    }
}
