//! The Gymnasium bridge (`bridges/gymnasium_env.py`, run as `env::gymnasium::bridge_argv`)
//! against Gymnasium itself: its protocol replies, and the same trajectories as the built-in
//! `CartPole-v1` for the same seeds and actions.
//!
//! These tests need `$FRIQ_PYTHON` (default `python3`) with gymnasium installed; without it
//! they fail and say what to install (`.ci/run` sets it up).

use std::io::{BufRead, BufReader, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::time::Duration;

use friq::unstable::env::gymnasium::{self, PYTHON_VAR, bridge_argv};
use serde_json::{Value, json};

/// How long one reply may take (Gymnasium's import dominates the first).
const REPLY_TIMEOUT: Duration = Duration::from_secs(60);

/// A running bridge, driven over its stdin/stdout.
struct Bridge {
    child: Child,
    stdin: Option<ChildStdin>,
    lines: Receiver<String>,
}

/// Fails (never skips) when the Python that runs the bridge has no gymnasium.
fn require_gymnasium() {
    let python = std::env::var(PYTHON_VAR).unwrap_or_else(|_| "python3".to_owned());
    let ok = Command::new(&python)
        .args(["-c", "import gymnasium"])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    assert!(
        ok,
        "the Gymnasium bridge tests need Python with gymnasium: `{python}` (from ${PYTHON_VAR}, \
         default python3) cannot import it. Run `python3 -m pip install -r \
         dev/requirements-ci.txt` (in a virtual environment, then set {PYTHON_VAR} to its \
         python), or run `.ci/run`, which does both"
    );
}

impl Bridge {
    fn start(id: &str) -> Bridge {
        require_gymnasium();
        let argv = bridge_argv(id);
        let mut child = Command::new(&argv[0])
            .args(&argv[1..])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start `{}`: {e}", argv[0]));
        let stdout = child.stdout.take().expect("piped");
        let (tx, lines) = channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                let Ok(line) = line else { break };
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        Bridge {
            stdin: child.stdin.take(),
            child,
            lines,
        }
    }

    fn send(&mut self, request: &Value) {
        let stdin = self.stdin.as_mut().expect("open");
        writeln!(stdin, "{request}").expect("the bridge reads its stdin");
        stdin.flush().unwrap();
    }

    /// One request, its reply.
    fn ask(&mut self, request: &Value) -> Value {
        self.send(request);
        match self.lines.recv_timeout(REPLY_TIMEOUT) {
            Ok(line) => serde_json::from_str(&line)
                .unwrap_or_else(|e| panic!("reply to {request} is not JSON ({e}): {line}")),
            Err(RecvTimeoutError::Timeout) => panic!("no reply to {request} in {REPLY_TIMEOUT:?}"),
            Err(RecvTimeoutError::Disconnected) => panic!("the bridge exited on {request}"),
        }
    }

    /// `close`: the bridge exits with status 0 without a reply.
    fn close(mut self) {
        self.send(&json!({"op": "close"}));
        drop(self.stdin.take());
        assert!(self.child.wait().unwrap().success());
        assert!(self.lines.recv().is_err(), "a reply to `close`");
    }
}

impl Drop for Bridge {
    fn drop(&mut self) {
        // A failed test must not leave the child behind.
        if self.stdin.is_some() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("a list: {v}"))
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn gymnasium_bridge_protocol_replies() {
    let mut b = Bridge::start("CartPole-v1");
    assert_eq!(
        b.ask(&json!({"op": "spec"})),
        json!({
            "observation": {"dims": 4, "names": ["x", "x_dot", "theta", "theta_dot"]},
            "action": {"values": [0, 1]},
            "reward_threshold": 475.0
        })
    );
    // The bridge's names are the ones friq's fit check gives for the built-in presets.
    for id in gymnasium::IDS {
        let mut b = Bridge::start(id);
        let spec = b.ask(&json!({"op": "spec"}));
        let shape = friq::env::shape(id).expect("a preset");
        assert_eq!(spec["observation"]["names"], json!(shape.states), "{id}");
        assert_eq!(spec["observation"]["dims"], shape.states.len(), "{id}");
        // Gymnasium's registered threshold is the one the preset declares.
        assert_eq!(spec["reward_threshold"].as_f64(), shape.threshold, "{id}");
        match gymnasium::space(id).unwrap() {
            gymnasium::Space::Discrete(n) => {
                let values: Vec<usize> = (0..n).collect();
                assert_eq!(spec["action"]["values"], json!(values), "{id}");
            }
            gymnasium::Space::Box { low, high } => {
                assert_eq!(spec["action"], json!({"low": low, "high": high}), "{id}");
            }
        }
        b.close();
    }
    let early = b.ask(&json!({"op": "step", "action": 0}));
    assert_eq!(early["error"], "`step` before the first `reset`");

    // reset(seed=0) is the recorded start (tests/fixtures/gymnasium/CartPole-v1.jsonl).
    let reset = b.ask(&json!({"op": "reset", "seed": 0}));
    let mut env = gymnasium::CartPoleV1::new();
    let want = env.reset(Some(0)).map(f64::from);
    assert_eq!(bits(&floats(&reset["obs"])), bits(&want));
    assert_eq!(bits(&floats(&reset["state"])), bits(env.state().unwrap()));

    let step = b.ask(&json!({"op": "step", "action": 1}));
    let keys: Vec<&str> = step
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    assert_eq!(keys, ["obs", "reward", "state", "terminated", "truncated"]); // sorted by serde_json
    assert_eq!(
        (&step["reward"], &step["terminated"], &step["truncated"]),
        (&json!(1.0), &json!(false), &json!(false))
    );

    for (bad, message) in [
        (
            json!(2),
            "`CartPole-v1` takes the action indices 0 to 1, got 2",
        ),
        (
            json!(0.5),
            "`CartPole-v1` takes the action indices 0 to 1, got 0.5",
        ),
        (
            json!("left"),
            "`action` must be a finite number, got \"left\"",
        ),
    ] {
        let reply = b.ask(&json!({"op": "step", "action": bad}));
        assert_eq!(reply, json!({ "error": message }));
    }
    let reply = b.ask(&json!({"op": "reset", "seed": -1}));
    assert!(
        reply["error"]
            .as_str()
            .unwrap()
            .contains("non-negative integer")
    );
    let reply = b.ask(&json!({"op": "jump"}));
    assert!(
        reply["error"]
            .as_str()
            .unwrap()
            .starts_with("unknown `op` \"jump\"")
    );
    // After the refusals the bridge still serves, from where the episode was.
    let step = b.ask(&json!({"op": "step", "action": 0}));
    env.step(1).unwrap();
    let want = env.step(0).unwrap().obs.map(f64::from);
    assert_eq!(bits(&floats(&step["obs"])), bits(&want));
    b.close();
}

#[test]
fn gymnasium_bridge_continuous_action_spec() {
    let mut b = Bridge::start("MountainCarContinuous-v0");
    assert_eq!(
        b.ask(&json!({"op": "spec"})),
        json!({
            "observation": {"dims": 2, "names": ["position", "velocity"]},
            "action": {"low": -1.0, "high": 1.0},
            "reward_threshold": 90.0
        })
    );
    b.ask(&json!({"op": "reset", "seed": 3}));
    let step = b.ask(&json!({"op": "step", "action": 0.25}));
    assert_eq!(floats(&step["obs"]).len(), 2);
    let reply = b.ask(&json!({"op": "step", "action": 1.5}));
    assert!(reply["error"].as_str().unwrap().contains("[-1.0, 1.0]"));
    b.close();
}

/// Pendulum-v1 declares `restore`: setting a `state` it sent and the steps so far puts it
/// back there, so the next steps and the TimeLimit's truncation are those it had, bit for
/// bit; a task not in the bridge's list refuses.
#[test]
fn gymnasium_bridge_restores_pendulum_bit_for_bit() {
    let mut b = Bridge::start("Pendulum-v1");
    assert_eq!(b.ask(&json!({"op": "spec"}))["restore"], json!(true));
    b.ask(&json!({"op": "reset", "seed": 11}));
    let torque = |t: usize| if t % 3 == 0 { 2.0 } else { -0.5 };
    let mut state = Value::Null;
    for t in 0..190 {
        state = b.ask(&json!({"op": "step", "action": torque(t)}))["state"].clone();
    }
    let ahead = |b: &mut Bridge| -> Vec<Value> {
        (190..200)
            .map(|t| b.ask(&json!({"op": "step", "action": torque(t)})))
            .collect()
    };
    let first = ahead(&mut b);
    assert_eq!(first[9]["truncated"], json!(true));
    let restore = json!({"op": "restore", "state": state, "steps": 190});
    assert_eq!(b.ask(&restore), json!({}));
    assert_eq!(ahead(&mut b), first);
    let mut fresh = Bridge::start("Pendulum-v1");
    assert_eq!(fresh.ask(&restore), json!({}));
    assert_eq!(ahead(&mut fresh), first);
    b.close();
    fresh.close();
    let mut cartpole = Bridge::start("CartPole-v1");
    assert!(
        cartpole
            .ask(&json!({"op": "spec"}))
            .get("restore")
            .is_none()
    );
    let refused = cartpole.ask(&json!({"op": "restore", "state": [0, 0, 0, 0], "steps": 0}));
    assert!(
        refused["error"]
            .as_str()
            .unwrap()
            .contains("cannot be restored")
    );
    cartpole.close();
}

/// The action of a simple balancing controller (push towards the pole's fall), with a
/// deterministic flip every 7th step so the episodes end in both ways.
fn controller(obs: &[f64], t: usize, flip: bool) -> u8 {
    let push_right = obs[2] + 0.5 * obs[3] > 0.0;
    u8::from(push_right ^ (flip && t % 7 == 3))
}

/// Same seeds and actions, same trajectories: the built-in session and Gymnasium through the
/// bridge agree on every observation, state, reward, `terminated` and `truncated`, bit for
/// bit, over episodes that fail early and one truncated at 500 steps.
#[test]
fn gymnasium_bridge_and_builtin_cartpole_agree() {
    let mut b = Bridge::start("CartPole-v1");
    let mut env = gymnasium::session("CartPole-v1").expect("a preset");
    let mut obs = [0.0; 4];
    let (mut steps, mut truncations) = (0, 0);
    for (seed, flip) in [(0, true), (1, true), (7, false), (12345, true), (99, false)] {
        let reply = b.ask(&json!({"op": "reset", "seed": seed}));
        env.reset(Some(seed), &mut obs).unwrap();
        assert_eq!(bits(&floats(&reply["obs"])), bits(&obs), "reset {seed}");
        assert_eq!(
            bits(&floats(&reply["state"])),
            bits(env.state().unwrap()),
            "reset {seed}"
        );
        for t in 0.. {
            let action = controller(&obs, t, flip);
            let reply = b.ask(&json!({"op": "step", "action": action}));
            let out = env.step(f64::from(action), &mut obs).unwrap();
            let what = format!("seed {seed} step {}", t + 1);
            assert_eq!(bits(&floats(&reply["obs"])), bits(&obs), "{what}");
            assert_eq!(
                bits(&floats(&reply["state"])),
                bits(env.state().unwrap()),
                "{what}"
            );
            assert_eq!(reply["reward"].as_f64(), Some(out.reward), "{what}");
            assert_eq!(reply["terminated"], out.terminated, "{what}");
            assert_eq!(reply["truncated"], out.truncated, "{what}");
            steps += 1;
            if out.terminated || out.truncated {
                truncations += usize::from(out.truncated);
                assert_eq!(out.truncated, t + 1 == 500, "{what}");
                break;
            }
        }
    }
    assert!(
        truncations >= 1 && steps > 600,
        "{steps} steps, {truncations} truncated"
    );
    b.close();
}

/// MountainCarContinuous-v0: the built-in session takes the force itself, the bridge sends it
/// as a float32 array, and both give the same trajectories bit for bit, through the goal.
#[test]
fn gymnasium_bridge_and_builtin_mountaincar_continuous_agree() {
    let id = "MountainCarContinuous-v0";
    let mut b = Bridge::start(id);
    let mut env = gymnasium::session(id).expect("a preset");
    let mut obs = [0.0; 2];
    let mut goals = 0;
    for seed in [0, 5, 42] {
        let reply = b.ask(&json!({"op": "reset", "seed": seed}));
        env.reset(Some(seed), &mut obs).unwrap();
        assert_eq!(bits(&floats(&reply["state"])), bits(env.state().unwrap()));
        for t in 0..999 {
            // With the velocity, at fractions of full force that float32 does not hold.
            let force = [1.0, 0.3, 0.7, -0.45][t % 4] * if obs[1] >= 0.0 { 1.0 } else { -1.0 };
            let reply = b.ask(&json!({"op": "step", "action": force}));
            let out = env.step(force, &mut obs).unwrap();
            let what = format!("seed {seed} step {}", t + 1);
            assert_eq!(bits(&floats(&reply["obs"])), bits(&obs), "{what}");
            assert_eq!(
                bits(&floats(&reply["state"])),
                bits(env.state().unwrap()),
                "{what}"
            );
            assert_eq!(reply["reward"].as_f64(), Some(out.reward), "{what}");
            assert_eq!(reply["terminated"], out.terminated, "{what}");
            if out.terminated || out.truncated {
                goals += usize::from(out.terminated);
                break;
            }
        }
    }
    assert_eq!(goals, 3);
    b.close();
}

/// Issue 9's goal through the bridge: `rulebases/gym-cartpole-v1.frb` learns Gymnasium's own
/// CartPole-v1 and its greedy policy averages at least 475 over 100 episodes from seeds
/// training never saw (training uses `seed = 0`, the evaluation seed 12345).
#[test]
fn gymnasium_bridge_seed_solves_cartpole_v1() {
    require_gymnasium();
    let dir = tempfile::tempdir().unwrap();
    let learned = dir.path().join("learned.frb");
    let learned = learned.to_str().unwrap();
    crate::cli::friq_ok(&[
        "train",
        "rulebases/gym-cartpole-v1.frb",
        "-o",
        learned,
        "-q",
    ]);
    let o = crate::cli::friq_ok(&[
        "evaluate",
        learned,
        "--episodes",
        "100",
        "--seed",
        "12345",
        "--format",
        "json",
    ]);
    let json: Value = serde_json::from_str(&crate::cli::stdout(&o)).unwrap();
    let mean = json["reward"]["mean"].as_f64().unwrap();
    assert!(mean >= 475.0, "mean reward {mean}: {json}");
    assert_eq!(json["environment"], "gymnasium \"CartPole-v1\"");
}

/// Without gymnasium (here hidden behind a `gymnasium` module that cannot be imported, so
/// this runs on any Python), `friq evaluate` on a Gymnasium file fails with exit 2 and its
/// hint names `FRIQ_PYTHON`, the setting that picks another interpreter.
#[test]
fn the_missing_gymnasium_hint_names_friq_python() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("gymnasium.py"),
        "raise ImportError(\"No module named 'gymnasium'\")\n",
    )
    .unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_friq"))
        .args([
            "evaluate",
            "rulebases/gym-cartpole-v1.frb",
            "--episodes",
            "1",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env(PYTHON_VAR, "python3")
        .env("PYTHONPATH", dir.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("cannot import gymnasium"), "{err}");
    assert!(err.contains("set `FRIQ_PYTHON` to a Python"), "{err}");
}
