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

/// One step of a trace: the observation and the state it was quantised to.
type Step = (Vec<f64>, Vec<f64>);

/// A training run of `text` (`episodes` episodes), then one greedy episode of what it learned
/// with `friq run --trace`: every step's observation and the state it was quantised to
/// (without the first step, which the reference takes unquantised, Q6), and the warnings
/// `check` gives on `text`.
fn visited(text: &str, episodes: &str) -> (Vec<Step>, String) {
    let dir = tempfile::tempdir().unwrap();
    let seed = dir.path().join("seed.frb");
    std::fs::write(&seed, text).unwrap();
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_owned();
    let checked = friq_ok(&["check", &path("seed.frb")]);
    let train = ["train", &path("seed.frb"), "-o", &path("learned.frb")];
    let o = friq(&[&train[..], &["--max-episodes", episodes, "--quiet"]].concat());
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", stderr(&o));
    let run = ["run", &path("learned.frb"), "--trace", &path("trace.csv")];
    let o = friq(&run);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", stderr(&o));
    let dims = parse(text).states.len();
    let trace = std::fs::read_to_string(dir.path().join("trace.csv")).unwrap();
    let rows = trace.lines().skip(1).map(|line| {
        let v: Vec<f64> = line.split(',').map(|f| f.parse().unwrap()).collect();
        (v[2..2 + dims].to_vec(), v[2 + dims..2 + 2 * dims].to_vec())
    });
    (rows.skip(1).collect(), stderr(&checked))
}

/// The file's own grid of `text` (its terms and `resolution` lattice, docs/friq-spec.md 9).
fn file_grid(text: &str) -> friq::env::FileGrid {
    let rb = parse(text);
    let grids: Vec<friq::env::StateGrid> = rb
        .states
        .iter()
        .map(|d| friq::env::StateGrid {
            values: d.grid(),
            step: d.grid_step().unwrap(),
        })
        .collect();
    friq::env::FileGrid::new("test", &grids).unwrap()
}

/// How many visited states the file's grid would quantise otherwise in dimension `dim`.
fn off_the_file_grid(text: &str, steps: &[Step], dim: usize) -> usize {
    let grid = file_grid(text);
    let mut snapped = vec![0.0; grid.dims()];
    steps
        .iter()
        .filter(|(obs, quantised)| {
            grid.quantise(obs, &mut snapped);
            snapped[dim].to_bits() != quantised[dim].to_bits()
        })
        .count()
}

/// Issue 24 item 8, spec 4.2's warnings (mountain car, `compat = reference`): where `check`
/// says the reference quantiser does not quantise onto a dimension's grid, a training run's
/// states land elsewhere than the file's grid puts them; on the shipped seed, which gets no
/// such warning, every state lands where the file's grid puts it.
#[test]
fn every_spec_42_grid_warning_holds_in_a_training_run() {
    let seed = seed_text("mountaincar.frb");
    let (steps, warnings) = visited(&seed, "30");
    assert!(!warnings.contains("does not quantise"), "{warnings}");
    assert!(steps.len() > 50, "{} steps", steps.len());
    for dim in 0..2 {
        assert_eq!(off_the_file_grid(&seed, &steps, dim), 0, "dimension {dim}");
    }
    let position = parse(&seed).states[0].clone();
    let moved = &position.terms[2];
    let uneven = seed.replacen(
        &format!("= {}", friq::unstable::number::format(moved.value)),
        &format!("= {}", friq::unstable::number::format(moved.value + 0.05)),
        1,
    );
    assert_ne!(uneven, seed);
    let (steps, warnings) = visited(&uneven, "30");
    let header = format!("does not quantise onto the grid of `{}`", position.name);
    assert!(warnings.contains(&header), "{warnings}");
    assert!(
        warnings.contains("observations land on other terms than the nearest"),
        "{warnings}"
    );
    assert!(
        off_the_file_grid(&uneven, &steps, 0) > 0,
        "the run agrees with the file's grid"
    );
}

/// Issue 24 item 8, the lattice warning (`compat = clean`): a term moved off the `resolution`
/// lattice is "a grid point of its own between lattice points": a training run's states
/// land on it and on the lattice point it left, which is no term any more.
#[test]
fn the_off_lattice_warning_holds_in_a_training_run() {
    let seed = seed_text("cartpole-robust.frb");
    let little_left = "term \"little left\" = -0.0524";
    assert!(seed.contains(little_left));
    let text = seed.replace(little_left, "term \"little left\" = -0.07");
    let (steps, warnings) = visited(&text, "40");
    assert!(
        warnings.contains(
            "term `little left` = -0.07 is not on the lattice of `resolution` 0.0524 steps"
        ),
        "{warnings}"
    );
    assert!(warnings.contains("so this term is a grid point of its own between lattice points"));
    let pole: Vec<f64> = steps.iter().map(|(_, q)| q[2]).collect();
    let lattice = -0.2094 + 3.0 * 0.0524;
    assert!(pole.contains(&-0.07), "no state at the term: {pole:?}");
    assert!(
        pole.contains(&lattice),
        "no state at the lattice point {lattice}: {pole:?}"
    );
    assert!(pole.iter().all(|&v| v != -0.0524), "{pole:?}");
}

/// Issue 24 item 8, the duplicate-rule warning: at their position `compat = reference`
/// answers with the first of the two rules and `compat = clean` with their mean.
#[test]
fn the_duplicate_rule_warning_says_how_they_answer() {
    let seed = seed_text("cartpole.frb");
    let first = seed
        .lines()
        .find(|l| l.trim_start().starts_with("if "))
        .unwrap()
        .to_owned();
    let rb = parse(&seed);
    let rule = rb.rules[0].clone();
    let again = first.replace(
        &format!("(q = {})", friq::unstable::number::format(rule.q)),
        &format!("(q = {})", friq::unstable::number::format(rule.q + 10.0)),
    );
    assert_ne!(again, first);
    let text = seed.replacen(&first, &format!("{first}\n{again}"), 1);
    let mean = (rule.q + (rule.q + 10.0)) / 2.0;
    for (compat, expected) in [("reference", rule.q), ("clean", mean)] {
        let text = text.replace("compat = reference", &format!("compat = {compat}"));
        let (twice, warnings) = friq::parse_with_warnings(&friq::Source::new("twice.frb", text))
            .unwrap_or_else(|d| panic!("{d:#}"));
        let note = warnings
            .iter()
            .map(|w| format!("{w:#}"))
            .collect::<String>();
        assert!(
            note.contains("duplicate rule: the same conditions and action as rule 1"),
            "{note}"
        );
        assert!(note.contains("`compat = reference` answers with the first of them and `compat = clean` the mean of them"), "{note}");
        let engine = friq::inference::Interpolator::new(&twice, Default::default()).unwrap();
        let point = [&rule.states[..], &[rule.action]].concat();
        let q = engine.q_at(&point, &mut engine.workspace()).unwrap();
        assert!(
            (q - expected).abs() < 1e-9,
            "{compat}: q {q}, not {expected}"
        );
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
