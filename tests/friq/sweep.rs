//! `friq sweep`: each run the bytes of the same `train` or `extract` alone, the summary's
//! figures, failed runs listed, and bad plans refused before any work.

use std::path::Path;

use crate::cli::{friq, stderr, stdout};
use crate::common::root;

/// Every file of `dir`, by name, with a training log's `seconds` column cut off.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
        .into_iter()
        .map(|name| {
            let bytes = std::fs::read(dir.join(&name)).unwrap();
            let bytes = if name.ends_with(".log.csv") {
                String::from_utf8(bytes)
                    .unwrap()
                    .lines()
                    .map(|l| l.rsplit_once(',').unwrap().0.to_owned() + "\n")
                    .collect::<String>()
                    .into_bytes()
            } else {
                bytes
            };
            (name, bytes)
        })
        .collect()
}

/// Settings that keep a cart-pole extract to a few seconds.
const QUICK: [&str; 8] = [
    "--set",
    "max_episodes=6",
    "--set",
    "report_episodes=3",
    "--set",
    "reduction_strategy=min-q",
    "--set",
    "reduction_episodes=2",
];

#[test]
fn a_run_of_a_sweep_is_the_same_bytes_as_the_run_alone() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = dir.path().join("sweep");
    let mut args = vec![
        "sweep",
        "rulebases/cartpole-robust.frb",
        "--seeds",
        "4..5",
        "--set",
        "agents=1,2",
        "--extract",
        "--jobs",
        "2",
        "-q",
    ];
    args.extend(QUICK);
    let sweep_text = sweep.display().to_string();
    args.extend(["-o", &sweep_text]);
    let o = friq(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stdout(&o).starts_with("cart-pole-robust: 4 of 4 runs finished (0 kept from before)"),
        "{}",
        stdout(&o)
    );
    let alone = dir.path().join("alone");
    let alone_text = alone.display().to_string();
    let mut args = vec![
        "extract",
        "rulebases/cartpole-robust.frb",
        "--seed",
        "5",
        "--agents",
        "2",
        "-q",
        "-o",
        &alone_text,
    ];
    args.extend(QUICK);
    let o = friq(&args);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", stderr(&o));
    let run = files(&sweep.join("seed-5-agents-2"));
    assert!(run.iter().any(|(n, _)| n == "report.md"), "{run:?}");
    assert_eq!(run, files(&alone));
}

#[test]
fn the_summary_gives_every_run_and_the_spread_across_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().display().to_string();
    let o = friq(&[
        "sweep",
        "rulebases/cartpole-robust.frb",
        "--seeds",
        "1..3",
        "--set",
        "max_episodes=5",
        "--set",
        "report_episodes=4",
        "-q",
        "-o",
        &out,
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    let runs = json["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 3);
    for (run, seed) in runs.iter().zip(1..) {
        assert_eq!(run["seed"], seed);
        assert_eq!(run["name"], format!("seed-{seed}"));
        assert_eq!(run["settings"]["max_episodes"], 5);
        assert_eq!(run["episodes"], 5);
        assert_eq!(run["judged_episodes"], 4);
        assert!(run["rules_learned"].as_u64().unwrap() > 32);
        assert!(run["rules_reduced"].is_null());
        let rate = run["success_rate"].as_f64().unwrap();
        let [lo, hi] = [0, 1].map(|i| run["success_interval"][i].as_f64().unwrap());
        assert!(lo <= rate && rate <= hi, "{run}");
        assert!(run["mean_reward"].is_f64());
        assert!(run["cpu_seconds"].as_f64().unwrap() > 0.0);
        let learned = dir.path().join(format!("seed-{seed}/learned.frb"));
        assert!(learned.is_file() && learned.with_extension("log.csv").is_file());
    }
    let across = &json["across"];
    assert_eq!(across["runs"], 3);
    let rules: Vec<f64> = runs
        .iter()
        .map(|r| r["rules_learned"].as_f64().unwrap())
        .collect();
    let mut sorted = rules.clone();
    sorted.sort_by(f64::total_cmp);
    let spread = &across["rules_learned"];
    assert_eq!(spread["median"].as_f64().unwrap(), sorted[1]);
    assert_eq!(spread["min"].as_f64().unwrap(), sorted[0]);
    assert_eq!(spread["max"].as_f64().unwrap(), sorted[2]);
    let mean = spread["mean"].as_f64().unwrap();
    assert!((mean - rules.iter().sum::<f64>() / 3.0).abs() < 1e-9);
    assert!(across["rules_reduced"].is_null());
    for key in ["episodes", "success_rate", "mean_reward", "cpu_seconds"] {
        assert!(across[key]["median"].is_number(), "{key}");
    }
    let meeting = runs.iter().filter(|r| r["meets_threshold"] == true).count();
    assert_eq!(
        across["meets_threshold"].as_f64().unwrap(),
        meeting as f64 / 3.0
    );
    let md = std::fs::read_to_string(dir.path().join("summary.md")).unwrap();
    assert!(md.contains("| seed-2 | 2 | 5 | 4 | 5 |"), "{md}");
    assert!(md.contains("## Across the runs"), "{md}");
    let svg = std::fs::read_to_string(dir.path().join("summary.svg")).unwrap();
    let mut reader = quick_xml::Reader::from_str(&svg);
    loop {
        match reader.read_event() {
            Ok(quick_xml::events::Event::Eof) => break,
            Ok(_) => {}
            Err(e) => panic!("summary.svg is not well-formed: {e}"),
        }
    }
    assert!(svg.contains("sweep of cart-pole-robust: 3 runs"), "{svg}");
}

#[test]
fn failed_runs_are_listed_and_the_others_finish() {
    // The environment dies after 150 steps: with 1 episode of 100 steps a run finishes, with
    // 3 it fails in its second episode.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().display().to_string();
    let o = friq(&[
        "sweep",
        "tests/fixtures/process/dies_later.frb",
        "--seeds",
        "1",
        "--set",
        "max_episodes=1,3",
        "--set",
        "report_episodes=1",
        "-q",
        "-o",
        &out,
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("seed-1-max_episodes-3: episode 2, step 51: the environment process"),
        "{}",
        stderr(&o)
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(json["runs"][0]["name"], "seed-1-max_episodes-1");
    assert_eq!(json["unfinished"][0]["name"], "seed-1-max_episodes-3");
    let md = std::fs::read_to_string(dir.path().join("summary.md")).unwrap();
    assert!(md.contains("## Unfinished runs"), "{md}");
}

#[test]
fn bad_plans_are_refused_before_any_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never");
    let out = out.display().to_string();
    let cases = [
        (
            vec!["--seeds", "1..2", "--set", "agents=1,300"],
            "`agents` must be a whole number from 1 to 256, got 300",
        ),
        (
            vec!["--seeds", "1..2", "--set", "seed=4,5"],
            "a sweep sets `seed` from its seeds",
        ),
        (vec!["--seeds", "3..1"], "the seeds 3..1 are none"),
        (
            vec!["--seeds", "1..2", "--set", "dq_insert_below=5"],
            "`dq_insert_below` must be below `dq_insert_above`",
        ),
    ];
    for (extra, message) in cases {
        let mut args = vec!["sweep", "rulebases/cartpole-robust.frb", "-o", &out];
        args.extend(extra);
        let o = friq(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(message), "{args:?}: {}", stderr(&o));
        assert!(!root().join(&out).join("seed-1").exists());
    }
}

#[test]
fn a_sweep_that_would_replace_its_seed_is_refused_before_any_run() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = dir.path().join("sweep");
    let sweep_text = sweep.display().to_string();
    let first = [
        "sweep",
        "rulebases/cartpole.frb",
        "--seeds",
        "1",
        "--set",
        "max_episodes=2",
        "-q",
        "-o",
        &sweep_text,
    ];
    assert_eq!(friq(&first).status.code(), Some(0));
    let summary = std::fs::read(sweep.join("summary.md")).unwrap();
    let learned = sweep.join("seed-1/learned.frb").display().to_string();
    let o = friq(&["sweep", &learned, "--seeds", "1", "-q", "-o", &sweep_text]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("is the input"), "{}", stderr(&o));
    assert_eq!(std::fs::read(sweep.join("summary.md")).unwrap(), summary);
    // A file given as the folder is named as such, not as the sweep's own records.
    let o = friq(&[
        "sweep",
        "rulebases/cartpole.frb",
        "--seeds",
        "1",
        "-o",
        &learned,
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains(&format!("the output folder `{learned}` is a file")),
        "{}",
        stderr(&o)
    );
}
