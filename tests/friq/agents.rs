//! Parallel agents (`--agents N`, docs/friq-spec.md 9) through the `friq` binary: the same
//! bytes on any thread count, a log with a line per merge, and the settings checked.

use std::path::Path;
use std::process::Command;

use crate::cli::{friq, stderr};
use crate::common::root;

/// `friq ARGS` with `RAYON_NUM_THREADS=threads`, its exit code and stderr.
fn friq_on(threads: &str, args: &[&str]) -> (Option<i32>, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_friq"))
        .args(args)
        .current_dir(root())
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// A training log without its `seconds` column.
fn log_without_times(path: &Path) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_owned() + "\n")
        .collect()
}

/// The rule file and the log (without times) of 3 agents learning 24 cart-pole episodes with
/// `setting`, on `threads` threads, and the log's episode column.
fn team_on(threads: &str, setting: &str) -> (String, String, Vec<String>) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.frb");
    let out_text = out.display().to_string();
    let args = [
        "train",
        "rulebases/cartpole-robust.frb",
        "--agents",
        "3",
        "--max-episodes",
        "24",
        "--set",
        setting,
        "-q",
        "-o",
        &out_text,
    ];
    let (code, err) = friq_on(threads, &args);
    assert_eq!(code, Some(1), "not solved in 24 episodes: {err}");
    let log = log_without_times(&out.with_extension("log.csv"));
    let episodes = log
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().to_owned())
        .collect();
    (std::fs::read_to_string(&out).unwrap(), log, episodes)
}

#[test]
fn a_team_learns_the_same_bytes_on_1_and_2_threads() {
    let (rb1, log1, episodes) = team_on("1", "merge_every=3");
    let (rb2, log2, _) = team_on("2", "merge_every=3");
    assert_eq!(rb1, rb2, "the rule file");
    assert_eq!(log1, log2, "the log");
    // A line per merge: rounds of 3 agents × 3 episodes, 24 episodes in all (the last
    // round shares out 6 of them).
    assert_eq!(episodes, ["9", "18", "24"]);
    assert!(
        rb1.contains("# Agents: 3 side by side, merged every 3 episodes of each"),
        "{rb1}"
    );
    assert!(
        rb1.contains("# Training log: 3 merges, fingerprint "),
        "{rb1}"
    );
    assert!(
        rb1.contains("    agents = 3\n    merge_every = 3\n"),
        "{rb1}"
    );
}

#[test]
fn a_team_merging_by_steps_learns_the_same_bytes_on_1_and_2_threads() {
    let (rb1, log1, episodes) = team_on("1", "merge_steps=40");
    let (rb2, log2, _) = team_on("2", "merge_steps=40");
    assert_eq!(rb1, rb2, "the rule file");
    assert_eq!(log1, log2, "the log");
    let counts: Vec<usize> = episodes.iter().map(|e| e.parse().unwrap()).collect();
    assert!(counts.windows(2).all(|w| w[0] < w[1]), "{counts:?}");
    assert_eq!(counts.last(), Some(&24));
    assert!(
        rb1.contains(
            "# Agents: 3 side by side, merged every 40 steps of each, an episode under way going on past a merge"
        ),
        "{rb1}"
    );
    assert!(rb1.contains("    merge_steps = 40\n"), "{rb1}");
}

#[test]
fn merge_steps_none_merges_by_episodes() {
    let (none, log_none, _) = team_on("2", "merge_steps=none");
    let (every, log_every, _) = team_on("2", "merge_every=10");
    assert_eq!(log_none, log_every, "the log");
    let rules = |rb: &str| -> Vec<String> {
        rb.lines()
            .filter(|l| l.starts_with("if "))
            .map(str::to_owned)
            .collect()
    };
    assert!(rules(&none).len() > 10, "{none}");
    assert_eq!(rules(&none), rules(&every), "the rules");
    assert!(
        none.contains("# Agents: 3 side by side, merged every 10 episodes of each"),
        "{none}"
    );
    assert!(none.contains("    merge_steps = none\n"), "{none}");
}

#[test]
fn extract_with_agents_reports_on_the_merged_base() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x");
    let out_text = out.display().to_string();
    let (code, err) = friq_on(
        "2",
        &[
            "extract",
            "rulebases/cartpole-robust.frb",
            "--agents",
            "2",
            "--max-episodes",
            "20",
            "-s",
            "min-q",
            "--set",
            "reduction_episodes=3",
            "-q",
            "-o",
            &out_text,
        ],
    );
    assert!(matches!(code, Some(0 | 1)), "{err}");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("| agents | 2 |"), "{report}");
    // The report read the log as the rule file's own (the fingerprints agree).
    assert!(out.join("learning.svg").is_file());
}

#[test]
fn agents_out_of_range_are_refused_naming_the_setting() {
    for (value, flag) in [("0", true), ("257", true), ("2.5", false)] {
        let args: Vec<String> = if flag {
            [
                "train",
                "rulebases/cartpole.frb",
                "--agents",
                value,
                "-o",
                "/dev/null/x.frb",
            ]
            .map(String::from)
            .to_vec()
        } else {
            vec![
                "train".into(),
                "rulebases/cartpole.frb".into(),
                "--set".into(),
                format!("agents={value}"),
                "-o".into(),
                "/dev/null/x.frb".into(),
            ]
        };
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = friq(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(
            stderr(&o).contains(&format!(
                "`agents` must be a whole number from 1 to 256, got {value}"
            )),
            "{}",
            stderr(&o)
        );
    }
}

#[test]
fn a_team_whose_environment_fails_keeps_the_last_merge() {
    // dies_later.sh dies at its 151st step: each agent's own process runs one 100-step
    // episode, then both fail in the second round, which is not merged.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("team.frb");
    let out_text = out.display().to_string();
    let o = friq(&[
        "train",
        "tests/fixtures/process/dies_later.frb",
        "--agents",
        "2",
        "--set",
        "merge_every=1",
        "-q",
        "-o",
        &out_text,
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("error: episode 3, step 51: the environment process"),
        "{err}"
    );
    assert!(
        err.contains("in agent 1 of 2 (docs/friq-spec.md 9); the round was not merged"),
        "{err}"
    );
    assert!(
        err.contains("what was learned in the 2 episodes before was written to"),
        "{err}"
    );
    let log = log_without_times(&out.with_extension("log.csv"));
    let lines: Vec<&str> = log.lines().collect();
    assert_eq!(lines.len(), 2, "{log}");
    assert!(lines[1].starts_with("2,100,-100,"), "{log}");
    let rb = std::fs::read_to_string(&out).unwrap();
    assert!(rb.contains("# Episodes: 2 of at most 200"), "{rb}");
}

#[test]
fn a_team_merging_by_steps_whose_environment_fails_keeps_the_last_logged_base() {
    // Rounds of 25 steps: each agent's 100-step episode ends in round 4 (the log's one line),
    // rounds 5 and 6 end no episode and are merged, round 7 dies at the 151st step. The
    // result is the base of the log's line: the rules of the same run stopped at 2 episodes.
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let out_text = out.display().to_string();
        let mut args = vec![
            "train",
            "tests/fixtures/process/dies_later.frb",
            "--agents",
            "2",
            "--set",
            "merge_steps=25",
            "-q",
            "-o",
            &out_text,
        ];
        args.extend(extra);
        let o = friq(&args);
        let rules: Vec<String> = std::fs::read_to_string(&out)
            .unwrap()
            .lines()
            .filter(|l| l.starts_with("if "))
            .map(str::to_owned)
            .collect();
        (o, rules, log_without_times(&out.with_extension("log.csv")))
    };
    let (failed, rules, log) = run("failed.frb", &[]);
    assert_eq!(failed.status.code(), Some(2), "{}", stderr(&failed));
    let err = stderr(&failed);
    assert!(
        err.contains("error: episode 3, step 51: the environment process"),
        "{err}"
    );
    assert_eq!(log.lines().count(), 2, "{log}");
    let (_, stopped, _) = run("stopped.frb", &["--max-episodes", "2"]);
    assert!(!rules.is_empty());
    assert_eq!(rules, stopped);
}

#[test]
fn merge_settings_with_one_agent_are_warned_of() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("one.frb").display().to_string();
    let train = |extra: &[&str]| {
        let mut args = vec![
            "train",
            "rulebases/cartpole-robust.frb",
            "--max-episodes",
            "3",
        ];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["-o", &out]);
        stderr(&friq(&args))
    };
    let err = train(&["--set", "merge_steps=100"]);
    assert!(
        err.starts_with(
            "warning: `merge_steps` = 100 does nothing with one agent (`agents` = 1): set `agents` above 1 to merge parallel agents, or leave it out\n\n"
        ),
        "{err}"
    );
    let err = train(&[
        "--set",
        "merge_every=2",
        "--set",
        "merge_steps=100",
        "--agents",
        "1",
    ]);
    assert!(
        err.starts_with(
            "warning: `merge_every` = 2 and `merge_steps` = 100 do nothing with one agent"
        ),
        "{err}"
    );
    for quiet in [
        &["--agents", "2", "--set", "merge_steps=100"][..],
        &["--set", "merge_steps=100", "-q"],
    ] {
        let err = train(quiet);
        assert!(!err.contains("warning:"), "{quiet:?}: {err}");
    }
}
