//! `friq.train`, `friq.reduce` and `friq.evaluate`: the library's workflow in the
//! environment `env=` names ([`crate::environment`]).

use std::path::PathBuf;
use std::sync::Arc;

use friq::model::{SettingName, SettingValue};
use friq::unstable::number;
use friq::workflow::{self, TrainError, Trained};
use friq::{ReduceConfig, Strategy};
use pyo3::exceptions::PyUserWarning;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::environment::{self, Env};
use crate::errors::{
    self, Caller, Interrupted, NotReducedWarning, NotSolvedWarning, friq_error, plain_error,
};
use crate::interrupt::{Guard, Stopper};
use crate::judge::PyJudge;
use crate::rulebase::{PyRuleBase, Training};
use crate::session::Sessions;

/// `settings={"alpha": 0.2, "compat": "clean"}` as checked `--set` assignments.
fn settings(map: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(SettingName, SettingValue)>> {
    let Some(map) = map else {
        return Ok(Vec::new());
    };
    let mut out = Vec::with_capacity(map.len());
    for (name, value) in map.iter() {
        out.push(assignment(&name.extract::<String>()?, &value)?);
    }
    Ok(out)
}

/// `name` set to `value` (a str, or a number) as the checked `--set NAME=VALUE`.
pub(crate) fn assignment(
    name: &str,
    value: &Bound<'_, PyAny>,
) -> PyResult<(SettingName, SettingValue)> {
    let text = match value.cast::<PyString>() {
        Ok(s) => s.to_str()?.to_owned(),
        Err(_) => number::format(value.extract::<f64>()?),
    };
    workflow::parse_assignment(&format!("{name}={text}")).map_err(friq_error)
}

/// What a run needs around the library call: friq's SIGINT handler, the observer that stops
/// on it, and the Python environment's sessions.
pub(crate) struct Run {
    guard: Option<Guard>,
    stopper: Stopper,
    sessions: Option<Sessions>,
    /// The Python exception behind a failure outside the sessions (a judge's).
    cause: Option<PyErr>,
}

impl Run {
    pub(crate) fn start(py: Python<'_>, env: &Env, rb: &friq::RuleBase) -> PyResult<Run> {
        let guard = Guard::install(py)?;
        let sessions = env.sessions(py, rb, guard.flag())?;
        Ok(Run {
            stopper: Stopper::new(guard.flag().clone()),
            guard: Some(guard),
            sessions,
            cause: None,
        })
    }

    /// The sessions' factory for the library, if the environment is a Python one.
    pub(crate) fn factory(&self) -> Option<friq::env::SessionFactory> {
        self.sessions.as_ref().map(Sessions::factory)
    }

    /// The library's runner: stopped by Ctrl-C, in the Python environment's sessions if any.
    pub(crate) fn runner(&self) -> workflow::Runner<'_> {
        workflow::Runner::new()
            .observer(&self.stopper)
            .sessions(self.factory())
    }

    /// The Python exception behind a failure outside the sessions, for the error's
    /// `__cause__`.
    fn cause(&mut self, cause: PyErr) {
        self.cause = Some(cause);
    }

    /// friq's error as an exception with the Python exception behind it (an environment's or
    /// a judge's) as its `__cause__`.
    fn error(&mut self, py: Python<'_>, d: friq::Diagnostics) -> PyErr {
        let err = friq_error(d);
        let session = self.sessions.as_ref().and_then(Sessions::take_failure);
        if let Some(cause) = session.or_else(|| self.cause.take()) {
            err.set_cause(py, Some(cause));
        }
        err
    }

    /// The result, or the error; friq's SIGINT handler is removed first, and an error a
    /// signal handler raised wins.
    pub(crate) fn check<T>(
        &mut self,
        py: Python<'_>,
        result: Result<T, friq::Diagnostics>,
    ) -> PyResult<T> {
        drop(self.guard.take());
        if let Some(e) = self.stopper.take_error() {
            return Err(e);
        }
        result.map_err(|d| self.error(py, d))
    }

    /// A rule-base [`check`](Run::check)ed, or `friq.Interrupted` carrying it when Ctrl-C
    /// stopped the run.
    fn finish(
        mut self,
        py: Python<'_>,
        result: Result<PyRuleBase, friq::Diagnostics>,
    ) -> PyResult<Py<PyRuleBase>> {
        let result = Py::new(py, self.check(py, result)?)?;
        self.interrupted(py, result)
    }

    fn interrupted(&self, py: Python<'_>, result: Py<PyRuleBase>) -> PyResult<Py<PyRuleBase>> {
        if self.stopper.interrupted() {
            let err = Interrupted::new_err("interrupted by Ctrl-C; `result` holds what was done");
            err.value(py).setattr("result", result)?;
            return Err(err);
        }
        Ok(result)
    }

    /// A training's result, or its error with what was learned before it as `result`.
    fn trained(
        mut self,
        py: Python<'_>,
        result: Result<Trained, TrainError>,
        out: Option<PathBuf>,
    ) -> PyResult<Py<PyRuleBase>> {
        drop(self.guard.take());
        if let Some(e) = self.stopper.take_error() {
            return Err(e);
        }
        let learned = |t: Trained| {
            let training = Training::of(&t.summary, t.solved());
            PyRuleBase::trained(t.learned, out.clone(), training)
        };
        match result {
            Ok(t) => {
                if let Some(why) = t.shortfall() {
                    let holder = match &out {
                        Some(p) => p.display().to_string(),
                        None => "the result".into(),
                    };
                    let text = format!(
                        "not solved: {why}; {holder} holds what was learned (train it again, or raise `max_episodes`)"
                    );
                    errors::warn::<NotSolvedWarning>(py, text)?;
                }
                let result = Py::new(py, learned(t))?;
                self.interrupted(py, result)
            }
            Err(e) => {
                let err = self.error(py, e.diagnostics);
                if let Some(t) = e.learned {
                    err.value(py).setattr("result", Py::new(py, learned(*t))?)?;
                }
                Err(err)
            }
        }
    }
}

/// FRIQ-learning from a seed rule-base (`friq train`).
///
/// Parameters
/// ----------
/// rb : RuleBase
///     The seed: its dimensions, settings and first rules (e.g. `friq.load("seed.frb")`).
/// env : str, type, callable or environment object, optional
///     Where episodes run. Default None: the rule file's own `environment` line. A name
///     friq has built in (``"cartpole"``, ``"CartPole-v1"``) runs in Rust; any other string is
///     a Gymnasium id (``gymnasium.make(id)``, in process); a class or a zero-argument function
///     is called for an environment of its own; an object with Gymnasium's ``reset(seed=...)``
///     and ``step(action)`` is used as it is.
/// seed : int, default 0
///     The run's seed (the `seed` setting): every start and exploration step follows from it.
/// max_episodes : int, optional
///     The `max_episodes` setting; default None keeps the file's.
/// settings : dict of str to float, int or str, optional
///     Further settings, as ``friq train --set NAME=VALUE`` takes them, e.g.
///     ``{"alpha": 0.2, "compat": "clean"}``. Default None: the file's settings.
/// out : str or os.PathLike, optional
///     Also write the learned rule file there, with its episode log beside it
///     (``OUT.log.csv``), as ``friq train -o OUT`` does. Default None: nothing is written.
///
/// Returns
/// -------
/// RuleBase
///     The learned rule-base. ``solved`` says whether the stop test held and the greedy run
///     succeeded; ``stop_test_held`` the first half.
///
/// Raises
/// ------
/// FriqError
///     The seed, a setting or the environment failed; when learning had begun, ``result``
///     holds what was learned until then and ``__cause__`` the environment's exception.
/// Interrupted
///     Ctrl-C: training stopped after the current episode; ``result`` holds what was learned.
///
/// Warns
/// -----
/// NotSolvedWarning
///     The run finished unsolved (the command line's exit code 1): the stop test never held
///     within `max_episodes`, or the greedy run fails. Train again from the result, raise
///     `max_episodes`, or change the seed's terms and settings.
///
/// Examples
/// --------
/// >>> import friq, gymnasium
/// >>> seed = friq.load("rulebases/CartPole-v1.frb")    # it names its environment, CartPole-v1
/// >>> learned = friq.train(seed, seed=0)
/// >>> learned.solved, len(learned)
/// (True, 265)
/// >>> friq.evaluate(learned, episodes=100, seed=12345)["success_rate"]
/// 1.0
///
/// In a Gymnasium environment object (a short run, which warns that it is not solved):
///
/// >>> own = friq.load("python/examples/cartpole-v1.frb")
/// >>> short = friq.train(own, env=gymnasium.make("CartPole-v1"), max_episodes=20)
/// >>> short.solved, short.stop_test_held
/// (False, False)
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
    let env = environment::resolve(env)?;
    let overrides = workflow::overrides_with(
        self::settings(settings)?,
        &[
            (SettingName::Seed, Some(seed)),
            (SettingName::MaxEpisodes, max_episodes),
        ],
    )
    .map_err(friq_error)?;
    let seed_rb = env.apply(&rb.rb);
    if let Some(warning) = workflow::idle_settings(&seed_rb, &overrides) {
        errors::warn::<PyUserWarning>(py, warning)?;
    }
    let run = Run::start(py, &env, &seed_rb)?;
    let runner = run.runner();
    let trained = py.detach(|| match &out {
        None => runner.train(&seed_rb, &overrides),
        Some(out) => runner.train_to_file(&seed_rb, &overrides, out),
    });
    run.trained(py, trained, out)
}

/// Where a reduction writes: the caller's `out`, or a temporary folder removed afterwards
/// (the reduction writes its rule file with its log).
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
            .map_err(|e| plain_error(format!("cannot create a temporary folder: {e}")))?;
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

/// The reduction behind `friq.reduce` (python/friq/_judging.py documents it): `rb` reduced
/// in `env` by `strategy` after `settings`, written to `out` if given. `judge`, if given, runs
/// every candidate's judging episodes instead of this process: `judge(text, seed, starts)`
/// gives the episodes of the rule file `text` from the starts `0..starts` of `seed` as
/// `(steps, reward, success)` in start order.
#[pyfunction]
#[pyo3(signature = (rb, env = None, *, strategy = None, settings = None, out = None, judge = None))]
#[allow(clippy::too_many_arguments)] // Python's keyword arguments
pub fn reduce(
    py: Python<'_>,
    rb: &PyRuleBase,
    env: Option<&Bound<'_, PyAny>>,
    strategy: Option<&str>,
    settings: Option<&Bound<'_, PyDict>>,
    out: Option<PathBuf>,
    judge: Option<Py<PyAny>>,
) -> PyResult<Py<PyRuleBase>> {
    let env = environment::resolve(env)?;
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
    let mut run = Run::start(py, &env, &input)?;
    let judge = judge.map(|j| Arc::new(PyJudge::new(j)));
    let mut runner = run.runner();
    if let Some(j) = &judge {
        runner = runner.judge(j.clone());
    }
    let name = rb
        .path
        .as_ref()
        .map_or(input.name.clone(), |p| p.display().to_string());
    if let Some(warning) = py.detach(|| runner.already_fails(&input, &name)) {
        errors::warn_from::<PyUserWarning>(py, warning, Caller::Wrapped)?;
    }
    let reduced = py.detach(|| runner.reduce_to_file(&input, strategy, &config, &output.path));
    if let Some(cause) = judge.as_ref().and_then(|j| j.take_failure()) {
        run.cause(cause);
    }
    let shortfall = reduced.as_ref().ok().and_then(|r| r.shortfall());
    let result = run.finish(py, reduced.map(|r| output.result(r.rulebase)))?;
    if let Some(why) = shortfall {
        errors::warn_from::<NotReducedWarning>(py, format!("not reduced: {why}"), Caller::Wrapped)?;
    }
    Ok(result)
}

/// Greedy episodes without learning (`friq evaluate`): how often the rule-base succeeds.
///
/// Parameters
/// ----------
/// rb : RuleBase
///     The rule-base to judge.
/// env : str, type, callable or environment object, optional
///     Where the episodes run, as for `train`. Default None: the file's own environment.
/// episodes : int, default 100
///     How many episodes, each from its own seeded start.
/// seed : int, default 1
///     The seed of the starts: episode i is reset with ``episode_seed(seed, i)``. Use
///     another seed than training's to judge on starts it never saw.
///
/// first : int, default 0
///     Run the starts from the `first`-th on: a part of an evaluation that
///     ``friq.evaluate(executor=)`` split.
/// runs : bool, default False
///     Also give ``runs``: every episode's ``(episode, steps, reward, success)`` in order.
///
/// Returns
/// -------
/// dict
///     ``episodes``, ``successes``, ``success_rate`` (successes / episodes), ``interval``
///     (its Wilson 95% interval, a pair), ``steps`` and ``rewards`` (each a dict of
///     ``mean``, ``min``, ``max``). An episode succeeds when its reward is above the
///     `success_above` setting.
///
/// Raises
/// ------
/// FriqError
///     ``episodes`` below 1 (a `FriqValueError`), or the environment failed.
///
/// Examples
/// --------
/// With `reduced` from `reduce`'s example (MIN_Q judged on the file's 100 seeded starts,
/// `reduction_episodes`): its 13 rules succeed from 100 other starts too.
///
/// >>> result = friq.evaluate(reduced, episodes=100, seed=12345)
/// >>> result["success_rate"], result["rewards"]["mean"]
/// (1.0, 500.0)
#[pyfunction]
#[pyo3(signature = (rb, env = None, *, episodes = 100, seed = 1, first = 0, runs = false))]
pub fn evaluate<'py>(
    py: Python<'py>,
    rb: &PyRuleBase,
    env: Option<&Bound<'py, PyAny>>,
    episodes: usize,
    seed: u64,
    first: usize,
    runs: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let mut options = workflow::EvaluateOptions::new(episodes)
        .map_err(friq_error)?
        .seed(seed)
        .first(first);
    if runs {
        options = options.worst(episodes);
    }
    let e = evaluated(py, rb, env, |runner, input| {
        runner.evaluate(input, &options)
    })?;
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
    if runs {
        let mut all = e.worst.clone();
        all.sort_by_key(|r| r.episode);
        let all: Vec<_> = all
            .iter()
            .map(|r| (r.episode, r.steps, r.reward, r.success))
            .collect();
        out.set_item("runs", all)?;
    }
    Ok(out)
}

/// `rb` evaluated in `env` by `how` (the runner of `env` and the rule-base to run), with the
/// GIL released, Ctrl-C and an environment's exception handled as every run handles them.
pub(crate) fn evaluated(
    py: Python<'_>,
    rb: &PyRuleBase,
    env: Option<&Bound<'_, PyAny>>,
    how: impl FnOnce(
        &workflow::Runner<'_>,
        &friq::RuleBase,
    ) -> Result<workflow::Evaluation, friq::Diagnostics>
    + Send,
) -> PyResult<workflow::Evaluation> {
    let env = environment::resolve(env)?;
    let input = env.apply(&rb.rb);
    let mut run = Run::start(py, &env, &input)?;
    let runner = run.runner();
    let result = py.detach(|| how(&runner, &input));
    run.check(py, result)
}

/// The Wilson 95% interval of `successes` of `n` (`friq.evaluate`'s `interval`), for the
/// figures of an evaluation put together from parts.
#[pyfunction(name = "_wilson_interval")]
pub fn wilson_interval(successes: usize, n: usize) -> (f64, f64) {
    let [low, high] = workflow::wilson_interval(successes, n);
    (low, high)
}
