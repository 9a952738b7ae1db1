//! The process section of `friq bench`: what a process environment costs per step
//! (issue 9 "Performance").
//!
//! Three measurements, each the best of `repeat` runs of [`STEPS`] steps:
//! - friq driving the README's Python example (`examples/envs/corridor.py`);
//! - friq driving a trivial Python environment (JSON in and out, no dynamics): friq's share
//!   of a step is its CPU time (all threads, `getrusage`) over the wall time, split into its
//!   own code (user time, which must stay well under 10%) and the kernel's work for the pipe
//!   round trip (system time: the system calls and wake-ups every process protocol pays, on
//!   both sides); and, for scale, one that answers with canned strings;
//! - a Python client driving `friq env serve cartpole`, the serving side's share measured
//!   the same way on the child.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use friq::env::Session;
use friq::unstable::env::process::Process;
use friq::{Error, ErrorKind};

/// Steps per measurement.
const STEPS: u32 = 20_000;

/// The README's example environment, built in so the benchmark runs anywhere.
const CORRIDOR: &str = include_str!("../../examples/envs/corridor.py");

/// The least a Python environment does: read each request as JSON and answer in JSON, no
/// dynamics. friq's share of a step against it is the figure of issue 9 (well under 10%).
const TRIVIAL: &str = r#"
import json, sys
SPEC = {"observation": {"dims": 4}, "action": {"values": [-1, 0, 1]}}
OBS = [0.1, 0.2, 0.3, 0.4]
for line in sys.stdin:
    op = json.loads(line)["op"]
    if op == "step":
        reply = {"obs": OBS, "reward": 1.0, "terminated": False, "truncated": False}
    elif op == "reset":
        reply = {"obs": OBS}
    elif op == "spec":
        reply = SPEC
    else:
        break
    print(json.dumps(reply), flush=True)
"#;

/// Not even JSON: canned replies, so the pipe round trip is all there is (friq's side then
/// is a large share of very little).
const CANNED: &str = r#"
import sys
out = sys.stdout
SPEC = '{"observation":{"dims":4},"action":{"values":[-1,0,1]}}\n'
RESET = '{"obs":[0.1,0.2,0.3,0.4]}\n'
STEP = '{"obs":[0.1,0.2,0.3,0.4],"reward":1.0,"terminated":false,"truncated":false}\n'
for line in sys.stdin:
    if '"step"' in line:
        out.write(STEP)
    elif '"reset"' in line:
        out.write(RESET)
    elif '"spec"' in line:
        out.write(SPEC)
    else:
        break
    out.flush()
"#;

/// A Python client of `friq env serve`: argv = [friq, steps, environment]; prints wall seconds and the
/// server's CPU seconds.
const CLIENT: &str = r#"
import json, resource, subprocess, sys, time
friq, steps, name = sys.argv[1], int(sys.argv[2]), sys.argv[3]
env = subprocess.Popen([friq, "env", "serve", name], stdin=subprocess.PIPE,
                       stdout=subprocess.PIPE, text=True, bufsize=1)
def ask(request):
    env.stdin.write(json.dumps(request) + "\n")
    env.stdin.flush()
    return json.loads(env.stdout.readline())
ask({"op": "spec"})
start = time.perf_counter()
ask({"op": "reset", "seed": None})
for i in range(steps):
    reply = ask({"op": "step", "action": 1 if i % 2 else -1})
    if reply["terminated"]:
        ask({"op": "reset", "seed": None})
wall = time.perf_counter() - start
before = resource.getrusage(resource.RUSAGE_CHILDREN)
env.stdin.close()
env.wait()
after = resource.getrusage(resource.RUSAGE_CHILDREN)
print(wall, after.ru_utime - before.ru_utime, after.ru_stime - before.ru_stime)
"#;

/// Print the process table.
pub fn process(repeat: u32) -> Result<(), Error> {
    let python = python()?;
    let dir = tempfile::tempdir()
        .map_err(|e| Error::from_io(format!("cannot make a temporary folder: {e}"), e))?;
    for (name, text) in [
        ("corridor.py", CORRIDOR),
        ("trivial.py", TRIVIAL),
        ("canned.py", CANNED),
    ] {
        let path = dir.path().join(name);
        #[allow(clippy::disallowed_methods)] // a benchmark's script in its own temp folder
        std::fs::write(&path, text).map_err(|e| Error::io(&path, "write", e))?;
    }
    outln!(
        "\nprocess environments: {STEPS} steps, best of {repeat} (friq's CPU time over the wall time: in its own code, and in the kernel for the pipes)"
    )?;
    outln!(
        "{:<34} {:>10} {:>11} {:>13} {:>11} {:>13}",
        "environment",
        "steps/s",
        "µs/step",
        "friq µs/step",
        "friq code",
        "friq kernel"
    )?;
    let corridor = best(repeat, || drive(&python, "corridor.py", dir.path()))?;
    row("corridor.py (README example)", corridor)?;
    let trivial = best(repeat, || drive(&python, "trivial.py", dir.path()))?;
    row("trivial Python environment", trivial)?;
    let canned = best(repeat, || drive(&python, "canned.py", dir.path()))?;
    row("canned replies (no JSON in Python)", canned)?;
    let served = best(repeat, || serve_from_python(&python))?;
    row("env serve cartpole, Python client", served)
}

/// friq's CPU time, in its own code (user) and in the kernel (the pipes' system calls and
/// wake-ups, which every process protocol pays on both sides).
#[derive(Debug, Clone, Copy)]
struct Cpu {
    user: Duration,
    system: Duration,
}

/// Wall time and friq's CPU time of one measurement.
type Timing = (Duration, Option<Cpu>);

fn best(repeat: u32, mut run: impl FnMut() -> Result<Timing, Error>) -> Result<Timing, Error> {
    let mut best: Option<Timing> = None;
    for _ in 0..repeat {
        let t = run()?;
        if best.is_none_or(|b| t.0 < b.0) {
            best = Some(t);
        }
    }
    Ok(best.expect("repeat is at least 1"))
}

fn row(name: &str, (wall, cpu): Timing) -> Result<(), Error> {
    let per_step = |d: Duration| d.as_secs_f64() * 1e6 / f64::from(STEPS);
    let share = |d: Duration| format!("{:.1}%", 100.0 * d.as_secs_f64() / wall.as_secs_f64());
    let (friq, user, system) = match cpu {
        Some(c) => (
            format!("{:.2}", per_step(c.user + c.system)),
            share(c.user),
            share(c.system),
        ),
        None => ("n/a".to_owned(), "n/a".to_owned(), "n/a".to_owned()),
    };
    outln!(
        "{name:<34} {:>10.0} {:>11.2} {friq:>13} {user:>11} {system:>13}",
        f64::from(STEPS) / wall.as_secs_f64(),
        per_step(wall),
    )
}

/// friq drives the Python environment `script` for [`STEPS`] steps (resetting after the end
/// of a task), alternating the actions -1 and 1.
fn drive(python: &str, script: &str, dir: &Path) -> Result<Timing, Error> {
    let argv = [python.to_owned(), script.to_owned()];
    let failed = |e: friq::env::EnvError| Error::new(ErrorKind::InvalidValue, e.to_string());
    let mut env = Process::spawn(&argv, dir, Duration::from_secs(10)).map_err(failed)?;
    let mut obs = vec![0.0; env.observation_dims()];
    let cpu = cpu_time();
    let start = Instant::now();
    env.reset(None, &mut obs).map_err(failed)?;
    for i in 0..STEPS {
        let action = if i % 2 == 0 { -1.0 } else { 1.0 };
        if env.step(action, &mut obs).map_err(failed)?.terminated {
            env.reset(None, &mut obs).map_err(failed)?;
        }
    }
    let wall = start.elapsed();
    let cpu = cpu.zip(cpu_time()).map(|(a, b)| Cpu {
        user: b.user.saturating_sub(a.user),
        system: b.system.saturating_sub(a.system),
    });
    Ok((wall, cpu))
}

/// A Python client drives `friq env serve cartpole`.
fn serve_from_python(python: &str) -> Result<Timing, Error> {
    let friq = std::env::current_exe()
        .map_err(|e| Error::from_io(format!("cannot find the friq binary: {e}"), e))?;
    let out = Command::new(python)
        .args(["-c", CLIENT])
        .arg(&friq)
        .arg(STEPS.to_string())
        // The first built-in, cart-pole: actions from -1 to 1, as the client sends.
        .arg(friq::env::NAMES[0])
        .output()
        .map_err(|e| Error::from_io(format!("cannot run `{python}`: {e}"), e))?;
    let text = String::from_utf8_lossy(&out.stdout);
    let numbers: Vec<f64> = text
        .split_whitespace()
        .filter_map(|w| w.parse().ok())
        .collect();
    match numbers[..] {
        [wall, user, system] if out.status.success() => Ok((
            Duration::from_secs_f64(wall),
            Some(Cpu {
                user: Duration::from_secs_f64(user),
                system: Duration::from_secs_f64(system),
            }),
        )),
        _ => Err(Error::new(
            ErrorKind::InvalidValue,
            format!(
                "the Python client of `friq env serve` failed: {}",
                String::from_utf8_lossy(&out.stderr).trim()
            ),
        )),
    }
}

/// `$FRIQ_PYTHON`, else `python3`, if it runs.
fn python() -> Result<String, Error> {
    let python = std::env::var("FRIQ_PYTHON").unwrap_or_else(|_| "python3".to_owned());
    let runs = Command::new(&python)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if runs {
        Ok(python)
    } else {
        Err(Error::new(
            ErrorKind::Missing,
            format!(
                "the process benchmark runs Python environments with `{python}`, which does not run"
            ),
        )
        .hint("install Python 3, or set FRIQ_PYTHON to an interpreter"))
    }
}

/// The CPU time of this process so far, all threads, user and system apart.
#[cfg(unix)]
fn cpu_time() -> Option<Cpu> {
    let mut usage = std::mem::MaybeUninit::<libc::rusage>::uninit();
    // SAFETY: getrusage writes a whole `rusage` into the pointer on success (returns 0).
    let usage = unsafe {
        if libc::getrusage(libc::RUSAGE_SELF, usage.as_mut_ptr()) != 0 {
            return None;
        }
        usage.assume_init()
    };
    let micros = |t: libc::timeval| {
        Duration::from_secs(t.tv_sec as u64) + Duration::from_micros(t.tv_usec as u64)
    };
    Some(Cpu {
        user: micros(usage.ru_utime),
        system: micros(usage.ru_stime),
    })
}

#[cfg(not(unix))]
fn cpu_time() -> Option<Cpu> {
    None
}
