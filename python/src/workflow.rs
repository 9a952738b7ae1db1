//! `friq.train`, `friq.reduce` and `friq.evaluate`: the library's workflow with the file's
//! environment, a built-in one by name, or a Python object as the environment.

use std::path::PathBuf;

use friq::model::{EnvironmentDecl, SettingName, SettingValue};
use friq::unstable::number;
use friq::workflow;
use friq::{ReduceConfig, Strategy};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::errors::{Interrupted, friq_error, usage_error};
use crate::interrupt::{Flag, Guard, Stopper};
use crate::rulebase::PyRuleBase;
use crate::session::Sessions;

/// The `env` argument: the file's own environment, a built-in one by name, or a Python object.
enum EnvArg {
    File,
    Name(String),
    Object(Py<PyAny>),
}

impl EnvArg {
    fn of(env: Option<&Bound<'_, PyAny>>) -> PyResult<EnvArg> {
        Ok(match env {
            None => EnvArg::File,
            Some(e) if e.is_none() => EnvArg::File,
            Some(e) => match e.cast::<PyString>() {
                Ok(name) => EnvArg::Name(name.to_str()?.to_owned()),
                Err(_) => EnvArg::Object(e.clone().unbind()),
            },
        })
    }

    /// `rb` running in this environment: a name replaces the file's `environment` line.
    fn apply(&self, rb: &friq::RuleBase) -> friq::RuleBase {
        let mut rb = rb.clone();
        if let EnvArg::Name(name) = self {
            rb.environment = Some(EnvironmentDecl::Builtin(name.clone()));
        }
        rb
    }

    /// The sessions of a Python object for `rb`, which poll the flag Ctrl-C raises.
    fn sessions(
        &self,
        py: Python<'_>,
        rb: &friq::RuleBase,
        flag: &Flag,
    ) -> PyResult<Option<Sessions>> {
        match self {
            EnvArg::Object(env) => Ok(Some(Sessions::new(
                py,
                env.clone_ref(py),
                rb,
                flag.clone(),
            )?)),
            _ => Ok(None),
        }
    }
}

/// `settings={"alpha": 0.2, "compat": "clean"}` as checked `--set` assignments.
fn settings(map: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(SettingName, SettingValue)>> {
    let Some(map) = map else {
        return Ok(Vec::new());
    };
    let mut out = Vec::with_capacity(map.len());
    for (name, value) in map.iter() {
        let name: String = name.extract()?;
        let text = match value.cast::<PyString>() {
            Ok(s) => s.to_str()?.to_owned(),
            Err(_) => number::format(value.extract::<f64>()?),
        };
        out.push(workflow::parse_assignment(&format!("{name}={text}")).map_err(friq_error)?);
    }
    Ok(out)
}

/// Where a workflow writes: the caller's `out`, or a temporary folder removed afterwards
/// (the workflow functions always write the rule file with its log).
struct Output {
    path: PathBuf,
    keep: bool,
    _dir: Option<tempfile::TempDir>,
}

impl Output {
    fn new(out: Option<PathBuf>, name: &str) -> PyResult<Output> {
        if let Some(path) = out {
            return Ok(Output {
                path,
                keep: true,
                _dir: None,
            });
        }
        let dir = tempfile::Builder::new()
            .prefix("friq-python-")
            .tempdir()
            .map_err(|e| usage_error(format!("cannot create a temporary folder: {e}")))?;
        Ok(Output {
            path: dir.path().join(name),
            keep: false,
            _dir: Some(dir),
        })
    }

    fn result(&self, rb: friq::RuleBase) -> PyRuleBase {
        PyRuleBase::new(rb, self.keep.then(|| self.path.clone()))
    }
}

/// What a run needs around the library call: friq's SIGINT handler, the observer that stops
/// on it, and the Python object's sessions.
struct Run {
    guard: Option<Guard>,
    stopper: Stopper,
    sessions: Option<Sessions>,
}

impl Run {
    fn start(py: Python<'_>, env: &EnvArg, rb: &friq::RuleBase) -> PyResult<Run> {
        let guard = Guard::install(py)?;
        let sessions = env.sessions(py, rb, guard.flag())?;
        Ok(Run {
            stopper: Stopper::new(guard.flag().clone()),
            guard: Some(guard),
            sessions,
        })
    }

    /// The library's runner: stopped by Ctrl-C, in the Python object's sessions if any.
    fn runner(&self) -> workflow::Runner<'_> {
        workflow::Runner::new()
            .observer(&self.stopper)
            .sessions(self.sessions.as_ref().map(Sessions::factory))
    }

    /// The result, or the error with the Python exception behind it (an environment's) as
    /// its `__cause__`; friq's SIGINT handler is removed first.
    fn check<T>(&mut self, py: Python<'_>, result: Result<T, friq::Diagnostics>) -> PyResult<T> {
        drop(self.guard.take());
        if let Some(e) = self.stopper.take_error() {
            return Err(e);
        }
        result.map_err(|d| {
            let err = friq_error(d);
            if let Some(cause) = self.sessions.as_ref().and_then(Sessions::take_failure) {
                err.set_cause(py, Some(cause));
            }
            err
        })
    }

    /// A rule-base [`check`](Run::check)ed, or `friq.Interrupted` carrying it when Ctrl-C
    /// stopped the run.
    fn finish(
        mut self,
        py: Python<'_>,
        result: Result<PyRuleBase, friq::Diagnostics>,
    ) -> PyResult<Py<PyRuleBase>> {
        let result = Py::new(py, self.check(py, result)?)?;
        if self.stopper.interrupted() {
            let err = Interrupted::new_err("interrupted by Ctrl-C; `result` holds what was done");
            err.value(py).setattr("result", result)?;
            return Err(err);
        }
        Ok(result)
    }
}

/// FRIQ-learning from `rb` (`friq train`).
#[pyfunction]
#[pyo3(signature = (rb, env = None, *, seed = 0, max_episodes = None, settings = None, out = None))]
pub fn train(
    py: Python<'_>,
    rb: &PyRuleBase,
    env: Option<&Bound<'_, PyAny>>,
    seed: u64,
    max_episodes: Option<u64>,
    settings: Option<&Bound<'_, PyDict>>,
    out: Option<PathBuf>,
) -> PyResult<Py<PyRuleBase>> {
    let env = EnvArg::of(env)?;
    let overrides = workflow::overrides_with(
        self::settings(settings)?,
        &[
            (SettingName::Seed, Some(seed)),
            (SettingName::MaxEpisodes, max_episodes),
        ],
    )
    .map_err(friq_error)?;
    let seed_rb = env.apply(&rb.rb);
    let output = Output::new(out, "learned.frb")?;
    let run = Run::start(py, &env, &seed_rb)?;
    let runner = run.runner();
    let trained = py.detach(|| runner.train_to_file(&seed_rb, &overrides, &output.path));
    run.finish(py, trained.map(|t| output.result(t.learned)))
}

/// Rule-base reduction (`friq reduce`).
#[pyfunction]
#[pyo3(signature = (rb, env = None, *, strategy = None, settings = None, out = None))]
pub fn reduce(
    py: Python<'_>,
    rb: &PyRuleBase,
    env: Option<&Bound<'_, PyAny>>,
    strategy: Option<&str>,
    settings: Option<&Bound<'_, PyDict>>,
    out: Option<PathBuf>,
) -> PyResult<Py<PyRuleBase>> {
    let env = EnvArg::of(env)?;
    let mut input = env.apply(&rb.rb);
    for (name, value) in self::settings(settings)? {
        input.settings.set(name, value);
    }
    let strategy: Strategy = match strategy {
        Some(name) => name.parse().map_err(friq_error)?,
        None => workflow::file_strategy(&input).map_err(friq_error)?,
    };
    let config = ReduceConfig::from_rulebase(&input).map_err(friq_error)?;
    let output = Output::new(out, "reduced.frb")?;
    let run = Run::start(py, &env, &input)?;
    let runner = run.runner();
    let reduced = py.detach(|| runner.reduce_to_file(&input, strategy, &config, &output.path));
    run.finish(py, reduced.map(|r| output.result(r.rulebase)))
}

/// Greedy episodes without learning (`friq evaluate`): a dict with `episodes`, `successes`,
/// `success_rate`, `interval` (Wilson 95%), `steps` and `rewards` (`mean`, `min`, `max`).
#[pyfunction]
#[pyo3(signature = (rb, env = None, *, episodes = 100, seed = 1))]
pub fn evaluate<'py>(
    py: Python<'py>,
    rb: &PyRuleBase,
    env: Option<&Bound<'py, PyAny>>,
    episodes: usize,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let env = EnvArg::of(env)?;
    let input = env.apply(&rb.rb);
    let options = workflow::EvaluateOptions::new(episodes)
        .map_err(friq_error)?
        .seed(seed);
    let run = Run::start(py, &env, &input)?;
    let runner = run.runner();
    let result = py.detach(|| runner.evaluate(&input, &options));
    let mut run = run;
    let e = run.check(py, result)?;
    let stats = |s: &workflow::Stats| -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("mean", s.mean)?;
        d.set_item("min", s.min)?;
        d.set_item("max", s.max)?;
        Ok(d)
    };
    let out = PyDict::new(py);
    out.set_item("episodes", e.episodes)?;
    out.set_item("successes", e.successes)?;
    out.set_item("success_rate", e.success_rate)?;
    out.set_item("interval", (e.success_interval[0], e.success_interval[1]))?;
    out.set_item("steps", stats(&e.steps)?)?;
    out.set_item("rewards", stats(&e.reward)?)?;
    Ok(out)
}
