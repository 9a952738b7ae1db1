//! Forward selection on a slow environment (issue 21 item 7): the pendulum of
//! `examples/pendulum/pendulum.py` over the process protocol, whose spec declares `restore`,
//! reduced with the cheap settings of `tests/fixtures/pendulum/controller.frb`.

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use friq::env::Session;
use friq::unstable::env::process::Process;

use crate::common::root;
use crate::process::python;

/// The pendulum script with `args`, started from its folder.
fn pendulum(args: &[&str]) -> Process {
    let mut argv = vec![python(), "pendulum.py".to_owned()];
    argv.extend(args.iter().map(|a| (*a).to_owned()));
    Process::spawn(
        &argv,
        &root().join("examples/pendulum"),
        Duration::from_secs(10),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

/// `steps` steps of alternating torques; the observations' bits.
fn run(p: &mut Process, steps: usize) -> Vec<u64> {
    let mut obs = [0.0; 3];
    let mut out = Vec::new();
    for t in 0..steps {
        p.step(if t % 3 == 0 { 2.0 } else { -1.0 }, &mut obs)
            .unwrap();
        out.extend(obs.iter().map(|v| v.to_bits()));
    }
    out
}

/// A snapshot of a process that declares `restore` is its steps and state; restoring it
/// replays the same steps bit for bit, in the same session and in a fresh one. Without
/// `restore` in the spec there is no snapshot.
#[test]
fn a_process_environment_with_restore_resumes_bit_for_bit() {
    let mut p = pendulum(&[]);
    let mut obs = [0.0; 3];
    p.reset(Some(7), &mut obs).unwrap();
    run(&mut p, 5);
    let mut snapshot = Vec::new();
    assert!(p.snapshot(&mut snapshot));
    assert_eq!(snapshot.len(), 3, "{snapshot:?}");
    assert_eq!(snapshot[0], 5.0);
    let ahead = run(&mut p, 12);
    assert!(p.restore(&snapshot));
    assert_eq!(run(&mut p, 12), ahead);
    let mut fresh = pendulum(&[]);
    assert!(fresh.restore(&snapshot));
    assert_eq!(run(&mut fresh, 12), ahead);
    let mut plain = pendulum(&["--no-restore"]);
    plain.reset(Some(7), &mut obs).unwrap();
    assert!(!plain.snapshot(&mut snapshot));
    assert!(!plain.restore(&[5.0, 0.1, 0.2]));
}

/// The controller fixture in `dir` with `$FRIQ_PYTHON` and the script's folder, the script
/// given `args`.
fn controller_in(dir: &Path, args: &str) {
    let fixture = root().join("tests/fixtures/pendulum/controller.frb");
    let text = std::fs::read_to_string(fixture).unwrap();
    let line = r#"environment process "python3 pendulum.py" in "../../../examples/pendulum""#;
    assert!(text.contains(line));
    let python = python().replace('\\', r"\\").replace('\'', r"\'");
    let folder = root().join("examples/pendulum");
    let folder = folder.display().to_string().replace('\\', r"\\");
    let text = text.replace(
        line,
        &format!(r#"environment process "'{python}' pendulum.py{args}" in "{folder}""#),
    );
    std::fs::write(dir.join("controller.frb"), text).unwrap();
}

fn friq_in(dir: &Path, args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_friq"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("friq runs");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        matches!(out.status.code(), Some(0 | 1)),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// The mean reward of `file` over 100 starts of seed 12345, which the reduction never saw.
fn held_out_mean(dir: &Path, file: &str) -> f64 {
    let args = ["evaluate", file, "--episodes", "100", "--seed", "12345"];
    let json = friq_in(dir, &[&args[..], &["--format", "json"]].concat());
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    v["reward"]["mean"].as_f64().expect("a mean reward")
}

/// The steps the summary says forward selection simulated.
fn simulated(summary: &str) -> u64 {
    let line = summary
        .lines()
        .find(|l| l.starts_with("forward selection simulated "))
        .unwrap_or_else(|| panic!("no steps in the summary:\n{summary}"));
    assert!(line.contains(" per rule of the result ("), "{line}");
    line.split_whitespace().nth(3).unwrap().parse().unwrap()
}

/// Forward selection through the process protocol with the cheap settings: the result's mean
/// reward on 100 held-out starts is within 10% of the input's (or better), with fewer rules;
/// with `restore` the episodes resume at recorded states, which gives the same rules from
/// fewer steps than running every changed episode again from its start.
#[test]
fn forward_selection_on_a_slow_process_environment_resumes_and_keeps_the_mean() {
    let mut results = Vec::new();
    for args in ["", " --no-restore"] {
        let tmp = tempfile::tempdir().unwrap();
        controller_in(tmp.path(), args);
        let reduce = [
            "reduce",
            "controller.frb",
            "--strategy",
            "forward-selection",
            "--set",
            "reduction_mean_above=-300",
            "-o",
            "reduced.frb",
            "--quiet",
        ];
        let summary = friq_in(tmp.path(), &reduce);
        let reduced = crate::common::load(&tmp.path().join("reduced.frb"));
        let input = held_out_mean(tmp.path(), "controller.frb");
        let output = held_out_mean(tmp.path(), "reduced.frb");
        assert!(reduced.rules.len() < 8, "{summary}");
        assert!(
            output >= input - 0.1 * input.abs(),
            "reduced {output} vs input {input}\n{summary}"
        );
        results.push((simulated(&summary), format!("{:?}", reduced.rules)));
    }
    let (resumed, again) = (&results[0], &results[1]);
    assert_eq!(resumed.1, again.1, "the same rules either way");
    assert!(resumed.0 < again.0, "{} vs {} steps", resumed.0, again.0);
}
