//! Outputs (README "Commands"): no output replaces an input of the same command, a set of files
//! is replaced as a set or not at all, and a command's files are written before it prints.

use std::path::Path;
use std::process::{Command, Output, Stdio};

use crate::cli::{stderr, stdout};
use crate::common::root;

/// Runs the `friq` binary in `dir`.
fn friq_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_friq"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("friq runs")
}

/// A folder with the mountain-car seed as `seed.frb`, a trained `t.frb` with its log
/// `t.log.csv` and a reduction `r.frb` with its log `r.reduce.csv`.
fn workspace() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::copy(root().join("rulebases/mountaincar.frb"), d.join("seed.frb")).unwrap();
    let train = friq_in(
        d,
        &[
            "train",
            "seed.frb",
            "-o",
            "t.frb",
            "--max-episodes",
            "2",
            "-q",
        ],
    );
    assert_eq!(train.status.code(), Some(1), "{}", stderr(&train));
    let reduce = friq_in(d, &["reduce", "t.frb", "-s", "min-q", "-o", "r.frb", "-q"]);
    assert_eq!(reduce.status.code(), Some(0), "{}", stderr(&reduce));
    dir
}

/// Every file of `dir` (recursively) with its bytes, sorted by path.
fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut all = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            let meta = std::fs::symlink_metadata(&path).unwrap();
            let name = path.strip_prefix(dir).unwrap().display().to_string();
            if meta.is_dir() {
                stack.push(path);
            } else if meta.is_symlink() {
                let target = std::fs::read_link(&path).unwrap();
                all.push((name, format!("-> {}", target.display()).into_bytes()));
            } else {
                all.push((name, std::fs::read(&path).unwrap()));
            }
        }
    }
    all.sort();
    all
}

/// What a command did to a folder it would replace an input in: its exit code, whether
/// it printed anything or changed a file, and the first two lines of its message. Refused
/// before any work, it prints nothing, changes nothing and exits 2.
fn attempt(dir: &Path, args: &[&str]) -> String {
    let before = contents(dir);
    let o = friq_in(dir, args);
    let changed = if contents(dir) == before {
        "nothing changed"
    } else {
        "CHANGED THE FOLDER"
    };
    let printed = if stdout(&o).is_empty() {
        ""
    } else {
        ", PRINTED"
    };
    let message = stderr(&o);
    format!(
        "friq {}\nexit {:?}, {changed}{printed}\n{}",
        args.join(" "),
        o.status.code(),
        message.lines().take(2).collect::<Vec<_>>().join("\n")
    )
}

#[test]
fn no_output_replaces_an_input_of_the_same_command() {
    let cases: &[&[&str]] = &[
        &["run", "seed.frb", "--trace", "seed.frb"],
        &["plot", "curve", "t.log.csv", "-o", "t.log.csv"],
        &["plot", "reduction", "r.reduce.csv", "-o", "r.reduce.csv"],
        // An extract folder holding its own seed under a name extract writes there.
        &["extract", "x/learned.frb", "-o", "x", "-q"],
        &["extract", "x/reduced.frb", "-o", "x", "-q"],
        &["extract", "x/report.md", "-o", "x", "-q"],
        &["extract", "x/learned.log.csv", "-o", "x", "-q"],
        &["extract", "x/velocity.svg", "-o", "x", "-q"],
        &[
            "reduce",
            "x/01-min-q.frb",
            "--strategy",
            "all",
            "-o",
            "x",
            "-q",
        ],
        &[
            "report",
            "t.frb",
            "-o",
            ".",
            "--training-log",
            "learning.svg",
        ],
        // The log beside the output is an output too: refused before training or reducing
        // (no progress lines before the error).
        &["train", "o.log.csv", "-o", "o.frb", "--max-episodes", "2"],
        &["reduce", "o.reduce.csv", "-s", "min-q", "-o", "o.frb"],
        &[
            "reduce",
            "o.mf-removed.frb",
            "-s",
            "min-q",
            "-o",
            "o.frb",
            "--remove-unused",
        ],
        // Through a symbolic link: the file it points to is the input.
        &["plot", "curve", "t.log.csv", "-o", "link.csv"],
        &["plot", "curve", "link.csv", "-o", "t.log.csv"],
        &["diff", "seed.frb", "t.frb", "-o", "t.frb"],
    ];
    let shown: Vec<String> = cases
        .iter()
        .map(|args| {
            let dir = workspace();
            let d = dir.path();
            std::fs::create_dir(d.join("x")).unwrap();
            if let Some(seed) = args.iter().find(|a| a.starts_with("x/")) {
                std::fs::copy(d.join("t.frb"), d.join(seed)).unwrap();
            }
            std::fs::copy(d.join("t.log.csv"), d.join("learning.svg")).unwrap();
            for seed in ["o.log.csv", "o.reduce.csv", "o.mf-removed.frb"] {
                std::fs::copy(d.join("t.frb"), d.join(seed)).unwrap();
            }
            #[cfg(unix)]
            std::os::unix::fs::symlink("t.log.csv", d.join("link.csv")).unwrap();
            attempt(d, args)
        })
        .collect();
    insta::assert_snapshot!(shown.join("\n\n"));
}

/// Runs `friq` in `dir` with a standard output whose reader has left (`friq ... | head -c0`).
fn friq_closed_stdout(dir: &Path, args: &[&str]) -> Output {
    use std::os::fd::{FromRawFd, OwnedFd};
    let mut ends = [0; 2];
    // SAFETY: `ends` has room for the two descriptors `pipe` writes.
    assert_eq!(unsafe { libc::pipe(ends.as_mut_ptr()) }, 0);
    // SAFETY: both descriptors are fresh from `pipe` and owned by nothing else.
    let (reader, writer) =
        unsafe { (OwnedFd::from_raw_fd(ends[0]), OwnedFd::from_raw_fd(ends[1])) };
    drop(reader);
    Command::new(env!("CARGO_BIN_EXE_friq"))
        .args(args)
        .current_dir(dir)
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .expect("friq runs")
}

#[test]
fn a_closed_standard_output_loses_no_file() {
    let dir = workspace();
    let d = dir.path();
    // An older controller of another name prefix sits in the folder: both files are replaced.
    std::fs::create_dir(d.join("gen")).unwrap();
    std::fs::write(d.join("gen/friq_controller.c"), "/* older */\n").unwrap();
    let codegen = friq_closed_stdout(d, &["codegen", "t.frb", "--lang", "c", "-o", "gen"]);
    assert_eq!(codegen.status.code(), Some(0), "{}", stderr(&codegen));
    let c = std::fs::read_to_string(d.join("gen/friq_controller.c")).unwrap();
    let h = std::fs::read_to_string(d.join("gen/friq_controller.h")).unwrap();
    assert!(!c.contains("older") && c.contains("friq_q"), "{c}");
    assert!(h.contains("friq_q"), "{h}");
    let run = friq_closed_stdout(d, &["run", "t.frb", "--trace", "trace.csv"]);
    assert_eq!(run.status.code(), Some(1), "{}", stderr(&run));
    let trace = std::fs::read_to_string(d.join("trace.csv")).expect("the trace is written");
    assert_eq!(trace.lines().count(), 1001, "a header and 1000 steps");
}

#[cfg(target_os = "linux")]
#[test]
fn a_rule_file_on_a_full_device_leaves_its_log_as_it_was() {
    // `out.frb` is `/dev/full` (through a link, so the log lands here as `out.log.csv`): the
    // rule file cannot be written, so the log must not be replaced either.
    let dir = workspace();
    let d = dir.path();
    std::os::unix::fs::symlink("/dev/full", d.join("out.frb")).unwrap();
    std::fs::write(d.join("out.log.csv"), "the old log\n").unwrap();
    let before = contents(d);
    let o = friq_in(
        d,
        &[
            "train",
            "seed.frb",
            "-o",
            "out.frb",
            "--max-episodes",
            "2",
            "-q",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("no space left on device"),
        "{}",
        stderr(&o)
    );
    assert_eq!(contents(d), before, "the old log, no temp files");
}
