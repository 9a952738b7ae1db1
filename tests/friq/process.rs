//! Process environments (README "Environment protocol"): the Python example, environments
//! that misbehave in every way the protocol names (`tests/fixtures/process/misbehave.sh`),
//! and `friq env serve` driven over pipes.

use std::io::{BufRead, BufReader, Write};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::Duration;

use friq::env::{Actions, ProcessError};
use friq::env::{EnvError, Session};
use friq::unstable::env::process::Process;

use crate::common::root;

/// Short enough to keep the hanging case fast, long enough for a loaded machine to start `sh`.
const TIMEOUT: Duration = Duration::from_millis(500);

/// The Python interpreter: `$FRIQ_PYTHON`, else `python3`. Fails (never skips) without one.
pub(crate) fn python() -> String {
    let python = std::env::var("FRIQ_PYTHON").unwrap_or_else(|_| "python3".to_owned());
    let runs = Command::new(&python)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        runs,
        "these tests run Python environments with `{python}`, which does not run: install \
         Python 3, or set FRIQ_PYTHON to an interpreter (`.ci/run` sets up one in target/ci-venv)"
    );
    python
}

fn fixtures() -> PathBuf {
    root().join("tests/fixtures/process")
}

fn words(argv: &[&str]) -> Vec<String> {
    argv.iter().map(|s| (*s).to_owned()).collect()
}

/// The corridor example of the README, started from its folder.
fn corridor() -> Process {
    let argv = words(&[&python(), "corridor.py"]);
    Process::spawn(
        &argv,
        &root().join("examples/envs"),
        Duration::from_secs(10),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

/// An error as the user sees it: the message and the fix.
fn shown(e: &EnvError) -> String {
    format!("{e}\nhint: {}", e.hint().unwrap_or_default())
}

/// Runs `misbehave.sh MODE` through a spec, a reset and two steps; the first error.
fn misbehave(mode: &str) -> EnvError {
    let argv = words(&["sh", "misbehave.sh", mode]);
    let mut obs = [0.0];
    let mut process = match Process::spawn(&argv, &fixtures(), TIMEOUT) {
        Ok(p) => p,
        Err(e) => return e,
    };
    (|| {
        process.reset(Some(1), &mut obs)?;
        process.step(1.0, &mut obs)?;
        process.step(0.0, &mut obs)?;
        Ok::<(), EnvError>(())
    })()
    .err()
    .map(|e| {
        // After a failure every call gives the same error: nothing is read out of step.
        assert_eq!(process.step(1.0, &mut obs).unwrap_err(), e);
        e
    })
    .unwrap_or_else(|| panic!("`{mode}` behaved"))
}

#[test]
fn the_corridor_example_runs_an_episode() {
    let mut env = corridor();
    let spec = env.spec();
    assert_eq!(spec.dims, 1);
    assert_eq!(spec.names.as_deref(), Some(&["x".to_owned()][..]));
    assert_eq!(spec.actions, Actions::Values(vec![-1.0, 0.0, 1.0]));
    assert_eq!(env.observation_dims(), 1);
    env.check_fit(1, &[-1.0, 0.0, 1.0]).unwrap();
    let mut obs = [f64::NAN];
    env.reset(None, &mut obs).unwrap();
    assert_eq!(obs, [0.0]);
    assert_eq!(env.state(), None);
    let mut steps = 0;
    let last = loop {
        let outcome = env.step(1.0, &mut obs).unwrap();
        steps += 1;
        if outcome.terminated || steps == 20 {
            break outcome;
        }
        assert_eq!(outcome.reward, -1.0);
    };
    assert!(last.terminated && !last.truncated, "{last:?}");
    assert_eq!((steps, last.reward), (9, 100.0));
    assert!(obs[0] >= 0.85);
    // A seed gives the same start every time, another seed another start.
    let mut a = [0.0];
    let mut b = [0.0];
    env.reset(Some(7), &mut a).unwrap();
    env.reset(Some(8), &mut b).unwrap();
    env.reset(Some(7), &mut obs).unwrap();
    assert_eq!(a, obs);
    assert_ne!(a, b);
}

#[test]
fn the_corridor_spec_is_checked_against_the_rule_base() {
    let env = corridor();
    let process_error = |e: EnvError| match e {
        EnvError::Process(p) => *p,
        other => panic!("{other:?}"),
    };
    let err = process_error(env.check_fit(2, &[0.0]).unwrap_err());
    assert!(
        matches!(
            err,
            ProcessError::Dimensions {
                observed: 1,
                found: 2,
                ..
            }
        ),
        "{err:?}"
    );
    let err = env.check_fit(1, &[-1.0, 0.5]).unwrap_err();
    assert!(
        matches!(
            process_error(err.clone()),
            ProcessError::Action { index: 1, .. }
        ),
        "{err:?}"
    );
    // `$FRIQ_PYTHON` may be a long path.
    insta::assert_snapshot!(shown(&err).replace(&python(), "python3"), @r#"
    the environment process `python3 corridor.py` does not take the action value 0.5 (action term 1, 0-based); it takes one of -1, 0, 1
    hint: make every action term one of the values the environment takes (its `spec` reply)
    "#);
}

#[test]
fn misbehaving_environments_get_clear_errors() {
    let modes = [
        "bad-spec",
        "no-spec",
        "garbage",
        "nan",
        "wrong-length",
        "refuses",
        "huge",
        "dies",
        "hangs",
        "not-bool",
        "missing",
    ];
    let mut report = String::new();
    for mode in modes {
        let err = misbehave(mode);
        report.push_str(&format!("== {mode}\n{}\n\n", shown(&err)));
    }
    insta::assert_snapshot!(report);
}

#[test]
fn environments_that_cannot_start() {
    let dir = fixtures();
    let start = |argv: &[&str], dir: &std::path::Path| {
        shown(&Process::spawn(&words(argv), dir, TIMEOUT).unwrap_err())
    };
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("env.py"), "print('hi')\n").unwrap();
    let report = [
        start(&["friq-no-such-environment", "--fast"], &dir),
        start(&["./no-such-env.py"], &dir),
        start(&["./env.py"], tmp.path()),
        start(&["sh"], &dir.join("no-such-folder")).replace(&dir.display().to_string(), "DIR"),
        start(&[], &dir),
    ]
    .join("\n\n");
    insta::assert_snapshot!(report);
}

/// `friq env serve NAME` with piped standard streams.
struct Served {
    child: std::process::Child,
    replies: BufReader<std::process::ChildStdout>,
}

impl Served {
    fn start(name: &str) -> Served {
        let mut child = Command::new(env!("CARGO_BIN_EXE_friq"))
            .args(["env", "serve", name])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .expect("friq runs");
        let replies = BufReader::new(child.stdout.take().unwrap());
        Served { child, replies }
    }

    fn ask(&mut self, request: &str) -> serde_json::Value {
        let stdin = self.child.stdin.as_mut().unwrap();
        writeln!(stdin, "{request}").unwrap();
        stdin.flush().unwrap();
        let mut line = String::new();
        self.replies.read_line(&mut line).unwrap();
        serde_json::from_str(&line).unwrap_or_else(|e| panic!("{e}: {line:?}"))
    }

    /// Closes the input (or sends `close`) and returns the exit code.
    fn end(mut self, close: bool) -> Option<i32> {
        if close {
            writeln!(self.child.stdin.as_mut().unwrap(), r#"{{"op":"close"}}"#).unwrap();
        }
        drop(self.child.stdin.take());
        self.child.wait().unwrap().code()
    }
}

/// Issue 21 item 6: `friq env serve MountainCarContinuous-v0` takes the force itself,
/// `{"op":"step","action":<number>}` within its Box [-1, 1], and steps as the built-in
/// session does (reward -0.1·force² per step).
#[test]
fn env_serve_mountaincar_continuous_takes_the_force() {
    let id = "MountainCarContinuous-v0";
    let mut s = Served::start(id);
    let spec = s.ask(r#"{"op":"spec"}"#);
    assert_eq!(spec["observation"]["dims"], 2);
    assert_eq!(
        spec["action"],
        serde_json::json!({"low": -1.0, "high": 1.0})
    );
    assert_eq!(spec["reward_threshold"].as_f64(), Some(90.0));
    let numbers = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let start = s.ask(r#"{"op":"reset","seed":7}"#);
    let mut session = friq::unstable::env::gymnasium::session(id).unwrap();
    let mut obs = vec![0.0; 2];
    session.reset(Some(7), &mut obs).unwrap();
    assert_eq!(numbers(&start["obs"]), obs);
    for force in [0.5, -0.25, 1.0] {
        let step = s.ask(&format!(r#"{{"op":"step","action":{force}}}"#));
        let out = session.step(force, &mut obs).unwrap();
        assert_eq!(numbers(&step["obs"]), obs, "force {force}");
        assert_eq!(
            step["reward"].as_f64().unwrap(),
            out.reward,
            "force {force}"
        );
        assert!(
            (out.reward + 0.1 * force * force).abs() < 1e-9,
            "{}",
            out.reward
        );
    }
    for bad in [
        r#"{"op":"step","action":2}"#,
        r#"{"op":"step","action":"left"}"#,
    ] {
        assert!(s.ask(bad)["error"].is_string(), "{bad}");
    }
    assert_eq!(s.end(true), Some(0));
}

#[test]
fn env_serve_speaks_the_protocol() {
    let mut s = Served::start("mountaincar");
    let spec = s.ask(r#"{"op":"spec"}"#);
    assert_eq!(spec["observation"]["dims"], 2);
    assert_eq!(spec["observation"]["names"], serde_json::json!(["x", "v"]));
    assert_eq!(
        spec["action"],
        serde_json::json!({"low": -1.0, "high": 1.0})
    );
    let early = s.ask(r#"{"op":"step","action":1}"#);
    assert!(
        early["error"].as_str().unwrap().contains("send `reset`"),
        "{early}"
    );
    let start = s.ask(r#"{"op":"reset","seed":null}"#);
    assert_eq!(start["obs"], serde_json::json!([-0.5, 0.0]));
    assert_eq!(start["state"], start["obs"]);
    let step = s.ask(r#"{"op":"step","action":1}"#);
    assert_eq!(step["reward"], -10.0);
    assert_eq!(step["terminated"], false);
    assert_eq!(step["truncated"], false);
    assert_eq!(step["obs"].as_array().unwrap().len(), 2);
    assert!(step["obs"][1].as_f64().unwrap() > 0.0, "{step}");
    let mut errors = String::new();
    for bad in [
        "not json",
        "[1, 2]",
        r#"{"seed":1}"#,
        r#"{"op":"stpe","action":0}"#,
        r#"{"op":"step","action":2}"#,
        r#"{"op":"step","action":"left"}"#,
        r#"{"op":"step"}"#,
        r#"{"op":"reset","seed":-3}"#,
    ] {
        let reply = s.ask(bad);
        errors.push_str(&format!("{bad}\n  {}\n", reply["error"].as_str().unwrap()));
    }
    insta::assert_snapshot!(errors);
    // Bad requests changed nothing: the episode goes on from where it was.
    let next = s.ask(r#"{"op":"step","action":1}"#);
    assert!(next["obs"][0].as_f64().unwrap() > step["obs"][0].as_f64().unwrap());
    assert_eq!(s.end(true), Some(0));
    assert_eq!(Served::start("acrobot").end(false), Some(0));
}

#[test]
fn a_process_environment_can_be_friq_itself() {
    // `friq env serve` is a process environment like any other: spawn it through the protocol.
    let argv = words(&[env!("CARGO_BIN_EXE_friq"), "env", "serve", "cartpole"]);
    let mut env = Process::spawn(&argv, &root(), Duration::from_secs(10)).unwrap();
    assert_eq!(env.spec().dims, 4);
    env.check_fit(4, &[-1.0, 0.0, 1.0]).unwrap();
    let mut obs = [0.0; 4];
    env.reset(None, &mut obs).unwrap();
    assert_eq!(obs, [1.0, 0.0, 0.0, 0.0]);
    let outcome = env.step(-1.0, &mut obs).unwrap();
    assert!(!outcome.terminated);
    assert_eq!(env.state(), Some(&obs[..]));
    assert!(obs[1] < 0.0, "{obs:?}");
}

/// Runs the `friq` binary in `dir`.
fn friq_in(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_friq"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("friq runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The shipped corridor seed and script in `dir`, with `$FRIQ_PYTHON` for `python3` (quoted:
/// it may be any path); the script's path.
fn corridor_in(dir: &std::path::Path) -> PathBuf {
    let examples = root().join("examples/envs");
    let seed = std::fs::read_to_string(examples.join("corridor.frb")).unwrap();
    let line = r#"environment process "python3 corridor.py""#;
    assert!(seed.contains(line));
    let python = python().replace('\\', r"\\").replace('\'', r"\'");
    let seed = seed.replace(
        line,
        &format!(r#"environment process "'{python}' corridor.py""#),
    );
    std::fs::write(dir.join("corridor.frb"), seed).unwrap();
    let script = examples.join("corridor.py");
    std::fs::copy(&script, dir.join("corridor.py")).unwrap();
    script
}

#[test]
fn the_corridor_seed_learns_and_extracts() {
    let tmp = tempfile::tempdir().unwrap();
    let script = corridor_in(tmp.path());
    let out = friq_in(tmp.path(), &["extract", "corridor.frb", "-o", "out"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let summary = text(&out.stdout);
    assert!(summary.contains("corridor: 4 -> "), "{summary}");
    for file in ["learned.frb", "reduced.frb", "report.md"] {
        assert!(tmp.path().join("out").join(file).is_file(), "{file}");
    }
    // The learned controller reaches the goal from every seeded start it is run from: `run`
    // exits 1 when an episode fails. Its process line runs beside it.
    std::fs::copy(&script, tmp.path().join("out/corridor.py")).unwrap();
    let run = friq_in(tmp.path(), &["run", "out/learned.frb", "--episodes", "5"]);
    assert_eq!(
        run.status.code(),
        Some(0),
        "{}{}",
        text(&run.stdout),
        text(&run.stderr)
    );
    assert_eq!(text(&run.stdout).matches("success").count(), 5);
}

#[test]
fn training_keeps_what_it_learned_when_the_environment_dies() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("learned.frb");
    let train = friq_in(
        &fixtures(),
        &["train", "dies_later.frb", "-o", out.to_str().unwrap()],
    );
    assert_eq!(train.status.code(), Some(2));
    let stderr = text(&train.stderr);
    assert!(
        stderr.contains("error: episode 2, step 51: the environment process `sh dies_later.sh` exited (exit status: 4)"),
        "{stderr}"
    );
    assert!(
        stderr.contains("  | out of fuel after 150 steps"),
        "{stderr}"
    );
    let learned = std::fs::read_to_string(&out).expect("the learned rule file is written");
    assert!(learned.contains(r#"rulebase "dies-later""#));
    let log = std::fs::read_to_string(tmp.path().join("learned.log.csv")).unwrap();
    assert_eq!(log.lines().count(), 2, "a header and episode 1: {log}");
}

#[test]
fn env_list_names_every_builtin() {
    let out = friq_in(&root(), &["env", "list", "--format", "json"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let list: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let names: Vec<&str> = list
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, friq::env::NAMES);
    let cartpole = &list[0];
    assert_eq!(
        cartpole["states"],
        serde_json::json!(["x", "xd", "θ", "θd"])
    );
    assert_eq!(
        cartpole["actions"],
        serde_json::json!({"low": -1.0, "high": 1.0})
    );
    assert_eq!(cartpole["start"], "x = 1, xd = 0, θ = 0, θd = 0");
    assert!(cartpole["reward"].as_str().unwrap().contains("terminated"));
    // The paper's benchmarks declare no threshold, the Gymnasium presets Gymnasium's.
    let thresholds: Vec<Option<f64>> = list
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["reward_threshold"].as_f64())
        .collect();
    let want: Vec<Option<f64>> = friq::env::NAMES
        .iter()
        .map(|n| friq::env::threshold(n))
        .collect();
    assert_eq!(thresholds, want);
    assert_eq!(thresholds[..4], [None; 4]);
    assert_eq!(friq::env::threshold("CartPole-v1"), Some(475.0));
    let text_list = text(&friq_in(&root(), &["env", "list"]).stdout);
    assert!(
        text_list.contains(
            "truncated at 200 steps\n  solved   a mean reward of at least -110 per episode\n"
        ),
        "{text_list}"
    );
    let unknown = friq_in(&root(), &["env", "serve", "cartpol"]);
    assert_eq!(unknown.status.code(), Some(2));
    assert!(text(&unknown.stderr).contains("(did you mean `cartpole`?)"));
}

#[test]
fn a_training_that_learned_nothing_keeps_the_earlier_files() {
    // The environment hangs in episode 1: no episode finished, so `out.frb` and its log of an
    // earlier run stay as they were (and without them, nothing is written).
    let tmp = tempfile::tempdir().unwrap();
    let (out, log) = (tmp.path().join("out.frb"), tmp.path().join("out.log.csv"));
    std::fs::write(&out, "the earlier rules\n").unwrap();
    std::fs::write(&log, "the earlier log\n").unwrap();
    let train = |out: &std::path::Path| {
        friq_in(
            &fixtures(),
            &[
                "train",
                "hangs_first.frb",
                "-o",
                out.to_str().unwrap(),
                "-q",
            ],
        )
    };
    let kept = train(&out);
    assert_eq!(kept.status.code(), Some(2));
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        "the earlier rules\n"
    );
    assert_eq!(std::fs::read_to_string(&log).unwrap(), "the earlier log\n");
    let fresh = tmp.path().join("fresh.frb");
    let nothing = train(&fresh);
    assert_eq!(nothing.status.code(), Some(2));
    assert_eq!(
        std::fs::read_dir(tmp.path()).unwrap().count(),
        2,
        "nothing new"
    );
    let shown = format!("{}\n{}", text(&kept.stderr), text(&nothing.stderr))
        .replace(&tmp.path().display().to_string(), "TMP");
    insta::assert_snapshot!(shown);
}

#[test]
fn rewards_beyond_the_range_of_numbers_name_the_step_and_keep_what_was_learned() {
    // Every step pays 1e308 and ends the episode; `compat = reference` bootstraps on it, so q
    // grows towards 1e308 / (1 - gamma) and the update that would pass f64::MAX is refused.
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out.frb");
    let train = friq_in(
        &fixtures(),
        &[
            "train",
            "huge_rewards.frb",
            "-o",
            out.to_str().unwrap(),
            "-q",
        ],
    );
    assert_eq!(train.status.code(), Some(2));
    let learned = friq::load(&out).expect("what was learned reads back");
    assert!(learned.rules.iter().all(|r| r.q.is_finite()));
    assert!(learned.rules.iter().any(|r| r.q > 9e307), "q grew first");
    // Episodes of three steps: the total passes f64::MAX at the second; `run` and `evaluate`
    // say so instead of "reward inf, success".
    let seed = std::fs::read_to_string(fixtures().join("huge_rewards.frb")).unwrap();
    let long = seed.replace("rewards.sh 1e308\"", "rewards.sh 1e308 3\"");
    std::fs::write(tmp.path().join("long.frb"), long).unwrap();
    std::fs::copy(fixtures().join("rewards.sh"), tmp.path().join("rewards.sh")).unwrap();
    let run = friq_in(tmp.path(), &["run", "long.frb"]);
    let evaluate = friq_in(tmp.path(), &["evaluate", "long.frb", "-n", "3"]);
    for o in [&run, &evaluate] {
        assert_eq!(o.status.code(), Some(2), "{}", text(&o.stdout));
        assert!(o.stdout.is_empty(), "{}", text(&o.stdout));
    }
    let shown = [&train, &run, &evaluate]
        .map(|o| text(&o.stderr).replace(&tmp.path().display().to_string(), "TMP"))
        .join("\n");
    insta::assert_snapshot!(shown);
}

/// A process environment's `spec` may declare a threshold on the mean reward; `evaluate`
/// judges by it. `friq env serve MountainCar-v0` sends Gymnasium's -110, so the seed run
/// through it is judged as the built-in preset is, figure for figure.
#[test]
fn a_process_environment_s_threshold_decides_solved() {
    let mut s = Served::start("MountainCar-v0");
    assert_eq!(s.ask(r#"{"op":"spec"}"#)["reward_threshold"], -110.0);
    assert_eq!(s.end(true), Some(0));
    let tmp = tempfile::tempdir().unwrap();
    let seed = std::fs::read_to_string(root().join("rulebases/MountainCar-v0.frb")).unwrap();
    let command = format!(
        "environment process \"{} env serve MountainCar-v0\"",
        env!("CARGO_BIN_EXE_friq")
    );
    let served = seed.replace("environment MountainCar-v0", &command);
    assert_ne!(served, seed);
    std::fs::write(tmp.path().join("served.frb"), served).unwrap();
    std::fs::write(tmp.path().join("builtin.frb"), &seed).unwrap();
    let evaluate = |file: &str, format: &str| {
        let o = friq_in(
            tmp.path(),
            &["evaluate", file, "-n", "4", "--seed", "3", "-f", format],
        );
        assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
        text(&o.stdout)
    };
    let json: serde_json::Value = serde_json::from_str(&evaluate("served.frb", "json")).unwrap();
    assert_eq!(json["reward_threshold"], -110.0);
    assert_eq!(json["solved"], false);
    let builtin: serde_json::Value =
        serde_json::from_str(&evaluate("builtin.frb", "json")).unwrap();
    for key in ["reward", "successes", "reward_threshold", "solved"] {
        assert_eq!(json[key], builtin[key], "{key}");
    }
    // Every q of the seed is 0: the first action, push left, everywhere; no start reaches
    // the goal in 200 steps.
    let shown = evaluate("served.frb", "text");
    assert!(
        shown.contains(
            "\nnot solved: 0 of 4 starts succeed and the mean reward -200 misses the threshold -110\n"
        ),
        "{shown}"
    );
}

/// Issue 24 item 12: the guide's tank (examples/tank) checks as docs/your-own-problem.md
/// shows, and learns over the process protocol (20 episodes here; the guide pastes a whole
/// `extract`).
#[test]
fn the_guides_tank_example_checks_and_learns() {
    let guide = std::fs::read_to_string(root().join("docs/your-own-problem.md")).unwrap();
    let o = friq_in(&root(), &["check", "examples/tank/tank.frb"]);
    assert_eq!(o.status.code(), Some(0));
    let line = String::from_utf8_lossy(&o.stdout).trim_end().to_owned();
    assert!(
        guide.contains(&format!("$ friq check examples/tank/tank.frb\n{line}\n")),
        "{line}"
    );
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tank.frb");
    let args = [
        "train",
        "examples/tank/tank.frb",
        "--max-episodes",
        "20",
        "-o",
    ];
    let o = friq_in(&root(), &[&args[..], &[out.to_str().unwrap()]].concat());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{err}");
    let learned = crate::common::load(&out);
    assert!(learned.rules.len() > 8, "{} rules", learned.rules.len());
    // Issue 24 item 9: the midpoints learning inserted between the sparse terms read as the
    // grid (`error is -0.3`, not -0.30000000000000004), and the file is the learned rules
    // bit for bit.
    let text = std::fs::read_to_string(&out).unwrap();
    let rules: Vec<&str> = text
        .lines()
        .filter(|l| l.trim_start().starts_with("if "))
        .collect();
    let noisy = |l: &&&str| l.contains("000000000") || l.contains("999999999");
    let conditions: Vec<&str> = rules
        .iter()
        .map(|l| l.split(" (q = ").next().unwrap())
        .collect();
    assert!(!conditions.iter().any(|l| noisy(&l)), "{conditions:?}");
    let midpoints = learned
        .rules
        .iter()
        .filter(|r| learned.states[0].term_at(r.states[0]).is_none());
    assert!(
        midpoints.count() > 0,
        "no rule between the error's terms: {rules:?}"
    );
    let again = friq::parse_str("again", &friq::print(&learned)).unwrap();
    let bits = |rb: &friq::RuleBase| -> Vec<Vec<u64>> {
        rb.rules
            .iter()
            .map(|r| {
                r.states
                    .iter()
                    .chain([&r.action, &r.q])
                    .map(|v| v.to_bits())
                    .collect()
            })
            .collect()
    };
    assert_eq!(bits(&again), bits(&learned));
}

/// Ctrl-C in a terminal signals the whole foreground process group: friq and, unless it
/// runs in a group of its own, the environment process too. friq must finish the episode,
/// close the environment, write what it learned and exit 130.
#[test]
fn ctrl_c_to_the_process_group_stops_train_on_a_process_environment_with_130() {
    let run = crate::common::train_until_ctrl_c(&root().join("examples/envs/corridor.frb"), true);
    run.assert_stopped_and_written();
}

/// A long forward selection on a process environment (issue 24 item 7): on a pipe it prints
/// how far it got every `FRIQ_PROGRESS_SECONDS` (10 s by default), with the candidates and
/// judgements so far; Ctrl-C to friq's process group stops it within a candidate, and it
/// writes what was accepted, says so and exits 130.
#[test]
fn forward_selection_on_a_process_environment_shows_progress_and_stops_on_ctrl_c() {
    let tmp = tempfile::tempdir().unwrap();
    corridor_in(tmp.path());
    let train = ["train", "corridor.frb", "-o", "learned.frb", "--quiet"];
    let learned = friq_in(tmp.path(), &train);
    assert!(
        matches!(learned.status.code(), Some(0 | 1)),
        "{}",
        text(&learned.stderr)
    );
    let mut command = Command::new(env!("CARGO_BIN_EXE_friq"));
    command
        .current_dir(tmp.path())
        .env("FRIQ_PROGRESS_SECONDS", "0.2")
        .args(["reduce", "learned.frb", "--strategy", "forward-selection"])
        // A mean reward no episode reaches: the search goes on until it is stopped.
        .args([
            "--set",
            "reduction_episodes=50",
            "--set",
            "reduction_mean_above=1e9",
        ])
        .args(["-o", "reduced.frb"]);
    let run = crate::common::until_ctrl_c(command, "round ", true, tmp);
    let progress = run.before.last().unwrap();
    assert!(
        progress.starts_with("round 1, adding to 0 rules: ")
            && progress.contains(" candidates, ")
            && progress.contains(" judgements"),
        "{progress}"
    );
    assert_eq!(run.code, Some(130), "{:?}\n{:?}", run.before, run.rest);
    let said = run
        .rest
        .iter()
        .any(|l| l.starts_with("interrupted: reduced.frb holds what was accepted"));
    assert!(said, "{:?}", run.rest);
    let reduced = crate::common::load(&run.dir.path().join("reduced.frb"));
    assert!(
        reduced.rules.len()
            <= crate::common::load(&run.dir.path().join("learned.frb"))
                .rules
                .len()
    );
}
