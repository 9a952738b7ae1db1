//! Environments of your own (issue 9): the file owns the grid in clean mode, start states,
//! seeded episodes, the stop test for random starts, failures that keep what was learned,
//! `friq evaluate` and `infer --policy`.

use std::ops::ControlFlow;
use std::sync::Arc;

use friq::RuleBase;
use friq::env::{EnvError, Session, StepOutcome};
use friq::model::{SettingName, SettingValue};
use friq::unstable::learn::{Backend, Learner, Problem};

use crate::cli::{friq, friq_ok, friq_unsolved, stderr, stdout};
use crate::common::root;

fn seed_text(name: &str) -> String {
    std::fs::read_to_string(root().join("rulebases").join(name)).unwrap()
}

fn parse(text: &str) -> RuleBase {
    friq::parse_str("test.frb", text).unwrap_or_else(|d| panic!("{d:#}"))
}

/// The cart-pole seed with `term fast = 2` added to `speed` (the hand edit).
fn with_fast_term(text: &str) -> String {
    text.replace(
        "term right = 1 phrase \"moving to the right\"",
        "term right = 1 phrase \"moving to the right\"\n    term fast = 2 phrase \"fast\"",
    )
}

fn learned_rules(text: &str, episodes: f64) -> Vec<friq::model::Rule> {
    let mut rb = parse(text);
    rb.settings
        .set(SettingName::MaxEpisodes, SettingValue::Number(episodes));
    friq::unstable::learn::train(&rb, Backend::Cached)
        .unwrap_or_else(|d| panic!("{d:#}"))
        .0
        .rules
}

#[test]
fn editing_a_term_changes_clean_learning_and_warns_in_reference() {
    let reference = seed_text("cartpole.frb");
    // Reference mode keeps the cart-pole quantiser: the edit changes nothing, and says so.
    assert_eq!(
        learned_rules(&reference, 30.0),
        learned_rules(&with_fast_term(&reference), 30.0)
    );
    let dir = tempfile::tempdir().unwrap();
    let edited = dir.path().join("fast.frb");
    std::fs::write(&edited, with_fast_term(&reference)).unwrap();
    let o = friq_ok(&["check", edited.to_str().unwrap()]);
    let err = stderr(&o);
    assert!(
        err.contains(
            "in `compat = reference` `cartpole` does not quantise onto the grid of `speed`"
        ),
        "{err}"
    );
    let line = 1 + with_fast_term(&reference)
        .lines()
        .position(|l| l.contains("term fast"))
        .unwrap();
    assert!(
        err.contains(&format!("fast.frb:{line}:5")),
        "located on the new term: {err}"
    );
    let out = dir.path().join("out.frb");
    let edited = edited.to_str().unwrap();
    let o = friq_unsolved(&[
        "train",
        edited,
        "-o",
        out.to_str().unwrap(),
        "--max-episodes",
        "1",
    ]);
    assert!(
        stderr(&o).contains("does not quantise onto the grid of `speed`"),
        "train warns too: {}",
        stderr(&o)
    );
    // Clean mode quantises onto the file's grid: the same edit changes what is learned.
    let clean = reference.replace("compat = reference", "compat = clean");
    assert_ne!(
        learned_rules(&clean, 30.0),
        learned_rules(&with_fast_term(&clean), 30.0)
    );
}

/// The note of `check`'s `compat = reference` warning on `text`'s grid of `dim`.
fn reference_grid_note(text: &str, dim: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("edited.frb");
    std::fs::write(&path, text).unwrap();
    let (_, warnings) = friq::load_with_warnings(&path).unwrap_or_else(|d| panic!("{d:#}"));
    let header = format!("does not quantise onto the grid of `{dim}`");
    let w = warnings
        .iter()
        .find(|w| w.to_string().contains(&header))
        .unwrap_or_else(|| panic!("no warning on `{dim}`: {warnings:?}"));
    format!("{w:#}")
}

/// Issue 24 item 8: every cart-pole grid warning of `compat = reference` says whether the
/// edit changes what is learned, and a training run agrees: the issue's `little left` moved
/// to -0.07 changes it; a `resolution` that halves no gap and a term beyond the quantiser's
/// values (`fast = 2`) do not; a `resolution` that halves the cart's gap only moves the
/// position of the exact 0 (the start), and changes learning only if a rule goes there.
#[test]
fn every_reference_grid_warning_holds_in_a_training_run() {
    let seed = seed_text("cartpole.frb");
    let little_left = "term \"little left\" = -0.0524";
    let cases = [
        (
            "pole",
            seed.replace(little_left, "term \"little left\" = -0.07"),
            Some(true),
        ),
        (
            "shift",
            seed.replacen("    resolution 2\n", "    resolution 1\n", 1),
            None,
        ),
        (
            "pole",
            seed.replace("    resolution 0.0524\n", "    resolution 0.03\n"),
            Some(false),
        ),
        ("speed", with_fast_term(&seed), Some(false)),
    ];
    let learned = learned_rules(&seed, 60.0);
    for (dim, text, changes) in cases {
        assert_ne!(text, seed, "the edit of `{dim}` applies");
        let note = reference_grid_note(&text, dim);
        let says = [
            "so it changes what it learns",
            "so this edit does not change what it learns",
            "so this edit changes what it learns only if learning inserts a rule there",
        ]
        .map(|s| note.contains(s));
        assert_eq!(says.iter().filter(|s| **s).count(), 1, "{note}");
        let trained = learned_rules(&text, 60.0);
        let changed = trained != learned;
        match changes {
            Some(c) => {
                assert_eq!(says[0], c, "{note}");
                assert_eq!(
                    changed, c,
                    "`{dim}`: the training run disagrees with {note}"
                );
            }
            None => {
                assert!(says[2], "{note}");
                // Only if a rule sits where the cart is exactly at the centre.
                let at_zero = trained.iter().any(|r| r.states[0] == 0.0);
                assert!(
                    !changed || at_zero,
                    "`{dim}`: changed with no rule at 0: {note}"
                );
            }
        }
    }
}

#[test]
fn start_lines_round_trip_and_are_checked() {
    let text = seed_text("mountaincar.frb").replace(
        "    resolution 0.205\n",
        "    resolution 0.205\n    start -0.6 .. -0.4\n",
    );
    let rb = parse(&text);
    assert_eq!(
        rb.states[0].start,
        Some(friq::model::Start::Uniform {
            low: -0.6,
            high: -0.4
        })
    );
    let printed = friq::print(&rb);
    assert!(printed.contains("    start -0.6 .. -0.4\n"), "{printed}");
    assert_eq!(parse(&printed), rb);
    let empty = text.replace("start -0.6 .. -0.4", "start 1 .. 0");
    let err = friq::parse_str("t.frb", &empty).unwrap_err();
    assert!(
        err.to_string().contains("the start range 1 .. 0 is empty"),
        "{err}"
    );
    let action = seed_text("mountaincar.frb")
        .replace("    resolution 1\n", "    resolution 1\n    start 0\n");
    let err = friq::parse_str("t.frb", &action).unwrap_err();
    assert!(
        err.to_string()
            .contains("the action dimension has no start"),
        "{err}"
    );
}

#[test]
fn seeded_starts_repeat_and_differ_by_seed() {
    let args = |seed: &str| {
        stdout(&friq_ok(&[
            "evaluate",
            "rulebases/mountaincar.frb",
            "--episodes",
            "5",
            "--seed",
            seed,
            "--start",
            "position=-0.6..-0.4,velocity=-0.01..0.01",
            "--format",
            "json",
        ]))
    };
    let (a, b, c) = (args("3"), args("3"), args("4"));
    assert_eq!(a, b, "same seed, same bytes");
    let json: serde_json::Value = serde_json::from_str(&a).unwrap();
    let other: serde_json::Value = serde_json::from_str(&c).unwrap();
    let starts = |j: &serde_json::Value| -> Vec<f64> {
        j["worst"]
            .as_array()
            .unwrap()
            .iter()
            .map(|w| w["start"][0].as_f64().unwrap())
            .collect()
    };
    assert!(
        starts(&json).iter().all(|x| (-0.6..-0.4).contains(x)),
        "{a}"
    );
    assert_ne!(starts(&json), starts(&other));
    for field in [
        "episodes",
        "successes",
        "success_rate",
        "success_interval",
        "steps",
        "reward",
        "worst",
    ] {
        assert!(json.get(field).is_some(), "`{field}` in {a}");
    }
    assert!(json["steps"]["mean"].is_number() && json["reward"]["max"].is_number());
    let bad = friq(&[
        "evaluate",
        "rulebases/mountaincar.frb",
        "--start",
        "posiiton=0",
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        stderr(&bad).contains("did you mean `position`?"),
        "{}",
        stderr(&bad)
    );
}

#[test]
fn evaluate_requires_a_rate_and_reports_the_interval() {
    // The shipped seed's corner rules do not drive the car up the hill.
    let o = friq(&[
        "evaluate",
        "rulebases/mountaincar.frb",
        "--episodes",
        "3",
        "--require",
        "0.5",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("is below the required 50.0%"),
        "{}",
        stderr(&o)
    );
    // The seed's start is fixed: every episode is the same one, and no interval is claimed.
    let text = stdout(&o);
    assert!(
        text.contains("success: 0 of 3 (0.0%), from a fixed start: every episode is the same one"),
        "{text}"
    );
    assert_eq!(
        text.matches("  episode ").count(),
        1,
        "one worst row: {text}"
    );
    let ranged = stdout(&friq(&[
        "evaluate",
        "rulebases/mountaincar.frb",
        "--episodes",
        "3",
        "--start",
        "position=-0.6..-0.4",
    ]));
    assert!(
        ranged.contains("success: 0 of 3 (0.0%), 95% interval 0.0% .. 56.1%"),
        "{ranged}"
    );
    let md = stdout(&friq(&[
        "evaluate",
        "rulebases/mountaincar.frb",
        "-n",
        "2",
        "--format",
        "md",
    ]));
    assert!(md.contains("| success | 0 of 2 (0.0%) |"), "{md}");
    let bad = friq(&["evaluate", "rulebases/mountaincar.frb", "--require", "95"]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn infer_policy_takes_the_action_run_takes() {
    let dir = tempfile::tempdir().unwrap();
    let text = seed_text("mountaincar.frb").replace("compat = reference", "compat = clean");
    let seed = dir.path().join("seed.frb");
    std::fs::write(&seed, text).unwrap();
    let learned = dir.path().join("learned.frb");
    let trace = dir.path().join("trace.csv");
    let (seed, learned, trace) = (
        seed.to_str().unwrap(),
        learned.to_str().unwrap(),
        trace.to_str().unwrap(),
    );
    friq_unsolved(&["train", seed, "-o", learned, "--max-episodes", "20", "-q"]);
    friq(&["run", learned, "--trace", trace]);
    let rows = std::fs::read_to_string(trace).unwrap();
    // episode,step,position,velocity,position_quantized,velocity_quantized,push,reward
    let mut queries = String::from("position,velocity\n");
    let mut actions = Vec::new();
    for line in rows.lines().skip(1).take(200) {
        let f: Vec<&str> = line.split(',').collect();
        queries.push_str(&format!("{},{}\n", f[2], f[3]));
        actions.push(f[6].to_owned());
    }
    let csv = dir.path().join("q.csv");
    std::fs::write(&csv, queries).unwrap();
    let answers = stdout(&friq_ok(&[
        "infer",
        learned,
        "--policy",
        "--csv",
        csv.to_str().unwrap(),
    ]));
    let rb = crate::common::load(std::path::Path::new(learned));
    let best: Vec<String> = answers
        .lines()
        .skip(1)
        .map(|l| {
            let name = l.rsplit(',').next().unwrap();
            friq::unstable::number::format(rb.action.term_named(name).unwrap().value)
        })
        .collect();
    assert_eq!(best.len(), actions.len());
    assert_eq!(best, actions);
}

/// A session whose episodes all succeed at once, and that fails from episode `fail_at` on.
#[derive(Debug)]
struct Scripted {
    resets: usize,
    fail_at: usize,
}

impl Session for Scripted {
    fn observation_dims(&self) -> usize {
        2
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [f64]) -> Result<(), EnvError> {
        self.resets += 1;
        assert!(seed.is_some(), "friq always seeds its episodes");
        obs.copy_from_slice(&[-0.5, 0.0]);
        Ok(())
    }

    fn step(&mut self, _action: f64, obs: &mut [f64]) -> Result<StepOutcome, EnvError> {
        if self.resets >= self.fail_at {
            return Err(EnvError::InvalidGrid {
                env: "scripted",
                dim: 0,
                reason: "the scripted failure".into(),
            });
        }
        obs.copy_from_slice(&[-0.5, 0.0]);
        Ok(StepOutcome {
            reward: 1.0,
            terminated: true,
            truncated: false,
        })
    }
}

fn scripted_problem(fail_at: usize, window: f64) -> (Problem, RuleBase) {
    let mut rb =
        parse(&seed_text("mountaincar.frb").replace("compat = reference", "compat = clean"));
    for (name, v) in [
        (SettingName::StopWindow, window),
        (SettingName::DqInsertAbove, 1e9),
        (SettingName::DqInsertBelow, -1e9),
        (SettingName::StopTolerance, 1e9),
    ] {
        rb.settings.set(name, SettingValue::Number(v));
    }
    let factory: friq::env::SessionFactory =
        Arc::new(move || Ok(Box::new(Scripted { resets: 0, fail_at }) as Box<dyn Session>));
    (Problem::builder(&rb).sessions(factory).build().unwrap(), rb)
}

#[test]
fn random_starts_stop_after_a_window_of_good_episodes() {
    let (problem, rb) = scripted_problem(usize::MAX, 7.0);
    assert!(!problem.fixed_start());
    let mut learner = Learner::with_problem(problem, &rb, Backend::Cached).unwrap();
    let summary = learner.train(|_| ControlFlow::Continue(())).unwrap();
    assert!(summary.stop_met);
    assert_eq!(summary.episodes, 7);
}

#[test]
fn a_failing_environment_keeps_what_was_learned() {
    let (problem, rb) = scripted_problem(4, 100.0);
    let mut learner = Learner::with_problem(problem, &rb, Backend::Cached).unwrap();
    let stopped = learner.train(|_| ControlFlow::Continue(())).unwrap_err();
    assert_eq!(stopped.summary.episodes, 3);
    assert_eq!(
        stopped.error.to_string(),
        "episode 4, step 1: environment `scripted`, state dimension 0 (0-based): the scripted failure"
    );
    assert_eq!(learner.rulebase(&rb).rules.len(), rb.rules.len());
}

#[test]
fn a_training_that_fails_carries_what_was_learned_in_memory_and_on_file() {
    let (_, rb) = scripted_problem(4, 100.0);
    let factory = || -> friq::env::SessionFactory {
        Arc::new(|| {
            Ok(Box::new(Scripted {
                resets: 0,
                fail_at: 4,
            }) as Box<dyn Session>)
        })
    };
    let runner = || friq::workflow::Runner::new().sessions(factory());
    let e = runner().train(&rb, &[]).unwrap_err();
    let partial = e.learned.expect("what was learned before episode 4");
    assert_eq!(partial.summary.episodes, 3);
    assert!(partial.greedy.is_none() && partial.log_path.as_os_str().is_empty());
    // In memory, the error names no file.
    assert!(
        !e.diagnostics.to_string().contains("written"),
        "{}",
        e.diagnostics
    );
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("partial.frb");
    let on_file = runner().train_to_file(&rb, &[], &out).unwrap_err();
    let written = on_file.learned.expect("what was learned");
    assert!(format!("{:#}", on_file.diagnostics).contains(&format!(
        "what was learned in the 3 episodes before was written to {}",
        out.display()
    )));
    // The same rule-base in memory and in the file.
    assert_eq!(friq::print(&partial.learned), friq::print(&written.learned));
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        friq::print(&written.learned)
    );
}

#[test]
fn a_learned_process_file_written_elsewhere_still_finds_its_program() {
    let dir = tempfile::tempdir().unwrap();
    let learned = dir.path().join("deep/learned.frb");
    let learned = learned.to_str().unwrap();
    friq_unsolved(&[
        "train",
        "examples/envs/corridor.frb",
        "-o",
        learned,
        "--max-episodes",
        "3",
        "-q",
    ]);
    let text = std::fs::read_to_string(learned).unwrap();
    assert!(
        text.contains("environment process \"python3 corridor.py\" in \""),
        "{text}"
    );
    // Run from another working directory: the folder is relative to the file.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_friq"))
        .args(["run", learned])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_ne!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stdout(&o).contains("episode 1:"), "{}", stdout(&o));
}
