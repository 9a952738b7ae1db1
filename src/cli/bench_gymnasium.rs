//! The gymnasium section of `friq bench`: steps per second of the Gymnasium-exact presets
//! against Gymnasium's own Python environments stepping in-process, in the same run
//! (docs/gymnasium.md 6).
//!
//! friq's side steps each preset as the learner does, through a boxed
//! [`Session`](friq::env::Session) with action values; Gymnasium's side is
//! `dev/time_gymnasium.py` (built in), run with `$FRIQ_PYTHON` or `python3`. Both step the
//! same action pattern and reset with seeds 0, 1, 2, ... at every episode end.

use std::process::Command;
use std::time::{Duration, Instant};

use friq::unstable::env::gymnasium::{self, PYTHON_VAR};
use friq::{Diagnostics, Error, ErrorKind};

/// Gymnasium's side: times `gymnasium.make(ID)` and the bare environment.
const TIMER: &str = include_str!("../../dev/time_gymnasium.py");

/// friq's steps per timed batch.
const STEPS: u64 = 1_000_000;

/// Gymnasium's steps per timed batch (Python is about 100 times slower).
const PYTHON_STEPS: u64 = 50_000;

/// The action index at global step `i`: the same pattern as `dev/time_gymnasium.py`.
fn action(i: u64, actions: u64) -> f64 {
    ((i / 4 + i / 11) % actions) as f64
}

/// Steps per second of the preset `id` as a session: the best of `repeat` batches after
/// one to warm up. O(STEPS) per batch.
fn friq_rate(id: &str, repeat: u32) -> f64 {
    let preset = friq::env::builtin(id).expect("one of the preset ids");
    let mut env = preset.session().expect("a preset");
    let actions = preset.action_count().expect("a discrete preset") as u64;
    let mut obs = vec![0.0; env.observation_dims()];
    let mut batch = || {
        let started = Instant::now();
        let mut seed = 0;
        // A preset refuses only a step before its reset or an action that is not an index,
        // neither of which happens here.
        let valid = "a reset preset takes its action indices";
        env.reset(Some(seed), &mut obs).expect(valid);
        for i in 0..STEPS {
            let out = env.step(action(i, actions), &mut obs).expect(valid);
            if out.terminated || out.truncated {
                seed += 1;
                env.reset(Some(seed), &mut obs).expect(valid);
            }
        }
        std::hint::black_box(&obs);
        started.elapsed()
    };
    batch();
    let best = (0..repeat).map(|_| batch()).min().unwrap_or(Duration::MAX);
    STEPS as f64 / best.as_secs_f64()
}

/// Gymnasium's timings: the line naming its versions, and per task its id with the steps/s
/// of `gymnasium.make` and of the bare environment.
struct PythonRates {
    versions: String,
    rates: Vec<(String, f64, f64)>,
}

/// Runs `dev/time_gymnasium.py` with the Gymnasium Python.
fn python_rates(repeat: u32) -> Result<PythonRates, Error> {
    let python = gymnasium::python();
    let missing = |why: String| {
        Error::new(
            ErrorKind::Missing,
            format!("cannot time Gymnasium with `{python}`: {why}"),
        )
        .hint(format!(
            "install gymnasium (`python3 -m pip install -r dev/requirements-ci.txt`) and set \
             {PYTHON_VAR} to that Python"
        ))
    };
    let out = Command::new(&python)
        .args(["-c", TIMER, "--steps", &PYTHON_STEPS.to_string()])
        .args(["--repeat", &repeat.to_string()])
        .output()
        .map_err(|e| missing(e.to_string()))?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        let stderr = String::from_utf8_lossy(&out.stderr);
        return Err(missing(
            stderr.lines().last().unwrap_or("no output").to_owned(),
        ));
    }
    let mut versions = String::new();
    let mut rates = Vec::new();
    for line in stdout.lines() {
        if let Some(v) = line.strip_prefix("# ") {
            versions = v.to_owned();
            continue;
        }
        let parts: Vec<&str> = line.split('\t').collect();
        if let [id, made, bare] = parts[..]
            && let (Ok(made), Ok(bare)) = (made.parse(), bare.parse())
        {
            rates.push((id.to_owned(), made, bare));
        }
    }
    Ok(PythonRates { versions, rates })
}

/// Print the table: friq's presets, Gymnasium's `make` and bare environments, the ratios.
pub fn gymnasium(repeat: u32) -> Result<(), Diagnostics> {
    // The discrete presets, which `dev/time_gymnasium.py` times with the same index pattern.
    let ids: Vec<&str> = friq::env::builtins()
        .filter(|b| b.action_count().is_some())
        .map(friq::env::Builtin::name)
        .collect();
    let friq: Vec<f64> = ids.iter().map(|id| friq_rate(id, repeat)).collect();
    let PythonRates {
        versions,
        rates: python,
    } = python_rates(repeat)?;
    outln!(
        "\ngymnasium: steps/s of friq's presets (sessions, best of {repeat} x {STEPS} steps) \
         and of Gymnasium in-process ({versions})"
    )?;
    outln!(
        "{:<16} {:>13} {:>13} {:>13} {:>10} {:>10}",
        "preset",
        "friq",
        "gym make",
        "gym bare",
        "vs make",
        "vs bare"
    )?;
    for (id, rate) in ids.iter().zip(friq) {
        let Some((_, made, bare)) = python.iter().find(|(i, ..)| i == id) else {
            return Err(Error::new(
                ErrorKind::Missing,
                format!("`dev/time_gymnasium.py` printed no rate for `{id}`"),
            )
            .into());
        };
        outln!(
            "{id:<16} {rate:>13.0} {made:>13.0} {bare:>13.0} {:>9.0}x {:>9.0}x",
            rate / made,
            rate / bare
        )?;
    }
    Ok(())
}
