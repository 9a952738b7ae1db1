//! `friq.RuleBase`: a rule-base loaded into FIVE, answering q, best actions and the policy.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::OnceLock;

use rayon::prelude::*;

use friq::env::Quantiser;
use friq::inference::{EnginePath, Interpolator};
use friq::unstable::five;
use friq::unstable::language;
use friq::workflow;
use pyo3::prelude::*;

use crate::errors::{friq_error, value_error};
use crate::query::{self, Kind, Rows, Shape};

/// Rows a parallel task answers: enough to outweigh a task's cost, few enough to share a
/// batch of a few thousand states between the cores.
const ROWS_PER_TASK: usize = 64;

/// A rule-base (a `.frb` file) loaded into FIVE: ask it for q, best actions and the policy.
///
/// Made by `friq.load`, `friq.parse`, `friq.train` and `friq.reduce`; immutable (`train` and
/// `reduce` return new rule-bases). Queries take one state of shape (d,) or a batch of shape
/// (n, d), any array-like of real numbers, and answer with floats or numpy arrays; a batch is
/// answered in Rust in one call.
///
/// Examples
/// --------
/// >>> rb = friq.load("rulebases/cartpole.frb")
/// >>> rb.state_names
/// ['shift', 'speed', 'pole', 'fall']
/// >>> len(rb), len(rb.actions)
/// (32, 21)
/// >>> rb.best_action([1.0, 0.0, 0.05, -1.0])      # the seed's q are all 0
/// (-1.0, 0.0)
#[pyclass(name = "RuleBase", module = "friq", frozen)]
pub struct PyRuleBase {
    pub(crate) rb: friq::RuleBase,
    /// The file it was read from or written to, where `report` looks for its logs.
    pub(crate) path: Option<PathBuf>,
    /// `friq infer`'s engine for states: the fast path where every dimension allows it.
    states: OnceLock<Interpolator>,
    /// `friq infer`'s engine for one state-action point: the general path.
    points: OnceLock<Interpolator>,
    /// The learner's quantiser ([`Quantiser::of`]), built on the first `policy`.
    quantiser: OnceLock<Quantiser>,
    /// How training ended, for a result of `friq.train`.
    training: Option<Training>,
}

/// How the training that returned a rule-base ended.
#[derive(Debug, Clone, Copy)]
pub struct Training {
    /// The training episodes run.
    episodes: usize,
    /// The stop test held after the last episode.
    stop_met: bool,
    /// The stop test held and the greedy run after training succeeded (`friq train`'s exit 0).
    solved: bool,
}

impl Training {
    pub fn of(summary: &friq::workflow::TrainSummary, solved: bool) -> Training {
        Training {
            episodes: summary.episodes,
            stop_met: summary.stop_met,
            solved,
        }
    }
}

/// One rule: its conditions, action and q.
#[pyclass(name = "Rule", module = "friq", frozen, get_all)]
pub struct PyRule {
    /// One value per state dimension, in order; `None` is `any`.
    states: Vec<Option<f64>>,
    /// The action value.
    action: f64,
    /// The rule's q.
    q: f64,
    text: String,
}

#[pymethods]
impl PyRule {
    fn __str__(&self) -> &str {
        &self.text
    }

    fn __repr__(&self) -> String {
        format!("<friq.Rule {}>", self.text)
    }
}

impl PyRuleBase {
    /// A rule-base read from (or written to) `path`.
    pub(crate) fn new(rb: friq::RuleBase, path: Option<PathBuf>) -> PyRuleBase {
        PyRuleBase {
            rb,
            path,
            states: OnceLock::new(),
            points: OnceLock::new(),
            quantiser: OnceLock::new(),
            training: None,
        }
    }

    /// A rule-base `friq.train` returned, with how training ended.
    pub(crate) fn trained(
        rb: friq::RuleBase,
        path: Option<PathBuf>,
        training: Training,
    ) -> PyRuleBase {
        PyRuleBase {
            training: Some(training),
            ..PyRuleBase::new(rb, path)
        }
    }

    fn engine<'a>(
        &self,
        cell: &'a OnceLock<Interpolator>,
        path: EnginePath,
    ) -> PyResult<&'a Interpolator> {
        if let Some(e) = cell.get() {
            return Ok(e);
        }
        if self.rb.rules.is_empty() {
            return Err(value_error(format!(
                "rule-base `{}` has no rules to interpolate; add a rule such as \
                 `if ... then ... (q = 0)`",
                self.rb.name
            )));
        }
        let e = Interpolator::new(&self.rb, path).map_err(friq_error)?;
        Ok(cell.get_or_init(|| e))
    }

    /// The rule-base's state dimensions, to check a query against.
    fn shape(&self) -> Shape<'_> {
        Shape {
            name: &self.rb.name,
            dims: self.rb.states.iter().map(|d| d.name.as_str()).collect(),
        }
    }

    /// An engine error at a query (the engine refuses what the checks let through).
    fn query_error(&self, e: impl std::fmt::Display) -> PyErr {
        value_error(format!("rule-base `{}`: {e}", self.rb.name))
    }

    /// q of every action term at each state, row-major (`friq infer`'s bits), without the GIL;
    /// rows in parallel, [`ROWS_PER_TASK`] to a task, each task with its own workspace.
    fn q_rows(&self, py: Python<'_>, states: &Rows) -> PyResult<Vec<f64>> {
        let fi = self.engine(&self.states, EnginePath::Auto)?;
        let policy = fi.exact_hit();
        let (width, a) = (self.rb.states.len().max(1), fi.actions().len());
        let mut out = vec![0.0; states.rows * a];
        py.detach(|| {
            out.par_chunks_mut(ROWS_PER_TASK * a.max(1))
                .zip(states.values.par_chunks(ROWS_PER_TASK * width))
                .try_for_each_init(
                    || fi.workspace(),
                    |ws, (out, states)| {
                        for (out, state) in out.chunks_exact_mut(a).zip(states.chunks_exact(width))
                        {
                            out.copy_from_slice(fi.engine().action_values(
                                state,
                                fi.actions(),
                                policy,
                                ws,
                            )?);
                        }
                        Ok(())
                    },
                )
        })
        .map_err(|e: five::FiveError| self.query_error(e))?;
        Ok(out)
    }

    /// The best action's value and q at each state: the first maximum (docs/friq-spec.md 3.5).
    fn best_rows(&self, py: Python<'_>, states: &Rows) -> PyResult<(Vec<f64>, Vec<f64>)> {
        let q = self.q_rows(py, states)?;
        let terms = &self.rb.action.terms;
        Ok(q.chunks_exact(terms.len().max(1))
            .map(|row| {
                let (best, q) = five::first_max(row);
                (terms[best].value, q)
            })
            .unzip())
    }

    /// The action learning would take at each observation: quantised as the learner does,
    /// then the best action. Observations quantised alike get the same answer, so each
    /// distinct quantised state is answered once.
    fn policy_rows(&self, py: Python<'_>, observations: &Rows) -> PyResult<Vec<f64>> {
        let quantiser = self.quantiser()?;
        let width = self.rb.states.len().max(1);
        let (distinct, of_row) = py.detach(|| {
            let mut state = vec![0.0; width];
            let mut seen: HashMap<Vec<u64>, usize> = HashMap::new();
            let mut distinct = Vec::new();
            let of_row: Vec<usize> = observations
                .iter()
                .map(|obs| {
                    quantiser.quantise(obs, &mut state);
                    let key: Vec<u64> = state.iter().map(|v| v.to_bits()).collect();
                    *seen.entry(key).or_insert_with(|| {
                        distinct.extend_from_slice(&state);
                        distinct.len() / width - 1
                    })
                })
                .collect();
            (distinct, of_row)
        });
        let rows = Rows {
            rows: distinct.len() / width,
            values: distinct,
            width,
            batch: true,
        };
        let (actions, _) = self.best_rows(py, &rows)?;
        Ok(of_row.into_iter().map(|i| actions[i]).collect())
    }

    fn quantiser(&self) -> PyResult<&Quantiser> {
        if let Some(q) = self.quantiser.get() {
            return Ok(q);
        }
        let q = Quantiser::of(&self.rb).map_err(friq_error)?;
        Ok(self.quantiser.get_or_init(|| q))
    }
}

#[pymethods]
impl PyRuleBase {
    /// The interpolated q at state-action points (the general path, as
    /// `friq infer --at "...,ACTION=VALUE"`).
    ///
    /// Parameters
    /// ----------
    /// state : array_like, shape (d,) or (n, d)
    ///     One state (d values, one per state dimension in `state_names` order) or n states.
    /// action : float or array_like, shape (n,)
    ///     The action value: one for every state, or one per state.
    ///
    /// Returns
    /// -------
    /// float or numpy.ndarray, shape (n,)
    ///     A float for one state and one action, else one q per state (or per action, when
    ///     one state is given with n actions).
    ///
    /// Raises
    /// ------
    /// FriqValueError
    ///     A shape that does not fit, or a NaN or infinite value.
    ///
    /// Examples
    /// --------
    /// >>> rb = friq.load("rulebases/cartpole.frb")
    /// >>> rb.q([1.0, 0.0, 0.05, -1.0], 10.0)
    /// 0.0
    /// >>> rb.q([[1.0, 0.0, 0.05, -1.0]] * 3, [-10.0, 0.0, 10.0])
    /// array([0., 0., 0.])
    fn q(
        &self,
        py: Python<'_>,
        state: &Bound<'_, PyAny>,
        action: &Bound<'_, PyAny>,
    ) -> PyResult<Py<PyAny>> {
        let states = self.shape().rows(state, Kind("state"))?;
        let (actions, many) = query::actions(action)?;
        let n = match (states.rows, actions.len()) {
            (s, a) if s == a || a == 1 => s,
            (1, a) if many => a,
            (s, a) => {
                return Err(value_error(format!(
                    "{s} states and {a} actions: give one action, or one per state"
                )));
            }
        };
        let fi = self.engine(&self.points, EnginePath::General)?;
        let width = self.rb.states.len();
        let q = py
            .detach(|| {
                let mut ws = fi.workspace();
                let mut point = vec![0.0; width + 1];
                (0..n)
                    .map(|i| {
                        let state = &states.values[(i % states.rows) * width..][..width];
                        point[..width].copy_from_slice(state);
                        point[width] = actions[i % actions.len()];
                        fi.q_at(&point, &mut ws)
                    })
                    .collect::<Result<Vec<f64>, friq::Error>>()
            })
            .map_err(friq_error)?;
        query::column(py, q, states.batch || many)
    }

    /// q of every action term at a state, in the action dimension's order (`actions`).
    ///
    /// Parameters
    /// ----------
    /// state : array_like, shape (d,) or (n, d)
    ///     One state or n states; any real dtype (a Gymnasium observation, a list).
    ///
    /// Returns
    /// -------
    /// numpy.ndarray, shape (a,) or (n, a)
    ///     `friq infer`'s q values, a = `len(rb.actions)`.
    ///
    /// Raises
    /// ------
    /// FriqValueError
    ///     A shape that does not fit, or a NaN or infinite value.
    ///
    /// Examples
    /// --------
    /// >>> rb = friq.load("rulebases/cartpole.frb")
    /// >>> rb.q_values([1.0, 0.0, 0.05, -1.0]).shape
    /// (21,)
    /// >>> import numpy
    /// >>> rb.q_values(numpy.zeros((5, 4))).shape
    /// (5, 21)
    fn q_values(&self, py: Python<'_>, state: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let states = self.shape().rows(state, Kind("state"))?;
        let q = self.q_rows(py, &states)?;
        query::table(py, q, self.rb.action.terms.len(), states.batch)
    }

    /// The best action at a state and its q: the first maximum (docs/friq-spec.md 3.5).
    ///
    /// Parameters
    /// ----------
    /// state : array_like, shape (d,) or (n, d)
    ///     One state or n states. The state is used as given; `policy` quantises an
    ///     observation first, as learning did.
    ///
    /// Returns
    /// -------
    /// action : float or numpy.ndarray, shape (n,)
    ///     The best action term's value.
    /// q : float or numpy.ndarray, shape (n,)
    ///     Its q.
    ///
    /// Examples
    /// --------
    /// >>> import numpy
    /// >>> rb = friq.load("rulebases/cartpole.frb")
    /// >>> action, q = rb.best_action([1.0, 0.0, 0.05, -1.0])
    /// >>> actions, qs = rb.best_action(numpy.zeros((5, 4)))
    /// >>> actions.shape, qs.shape
    /// ((5,), (5,))
    fn best_action(
        &self,
        py: Python<'_>,
        state: &Bound<'_, PyAny>,
    ) -> PyResult<(Py<PyAny>, Py<PyAny>)> {
        let states = self.shape().rows(state, Kind("state"))?;
        let (actions, q) = self.best_rows(py, &states)?;
        Ok((
            query::column(py, actions, states.batch)?,
            query::column(py, q, states.batch)?,
        ))
    }

    /// The action value learning would choose for an observation: quantised as the learner
    /// does (docs/friq-spec.md 4, 9: the paper's quantisers for its benchmarks in
    /// `compat = reference`, else the file's grid), then the best action.
    ///
    /// Parameters
    /// ----------
    /// observation : array_like, shape (d,) or (n, d)
    ///     One observation (e.g. `env.reset(seed=7)[0]`) or n of them.
    ///
    /// Returns
    /// -------
    /// float or numpy.ndarray, shape (n,)
    ///     The action value; for a Gymnasium `Discrete` space pass `int(...)` to `env.step`.
    ///
    /// Raises
    /// ------
    /// FriqValueError
    ///     A shape that does not fit, or a NaN or infinite value.
    ///
    /// Examples
    /// --------
    /// >>> import gymnasium
    /// >>> env = gymnasium.make("CartPole-v1")
    /// >>> rb = friq.load("python/examples/cartpole-v1.frb")
    /// >>> action = int(rb.policy(env.reset(seed=7)[0]))
    /// >>> action in (0, 1)
    /// True
    fn policy(&self, py: Python<'_>, observation: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let observations = self.shape().rows(observation, Kind("observation"))?;
        let actions = self.policy_rows(py, &observations)?;
        query::column(py, actions, observations.batch)
    }

    /// The number of rules.
    fn __len__(&self) -> usize {
        self.rb.rules.len()
    }

    /// The rules, in rule-base order.
    #[getter]
    fn rules(&self) -> Vec<PyRule> {
        self.rb
            .rules
            .iter()
            .map(|r| PyRule {
                states: r
                    .states
                    .iter()
                    .map(|v| (!v.is_nan()).then_some(*v))
                    .collect(),
                action: r.action,
                q: r.q,
                text: language::print_rule(&self.rb, r),
            })
            .collect()
    }

    /// For a result of `friq.train`: whether the run solved the task, i.e. the stop test
    /// held and the greedy run after training succeeded (`friq train`'s exit code 0).
    /// None for a rule-base that did not come from `train`.
    #[getter]
    fn solved(&self) -> Option<bool> {
        self.training.map(|t| t.solved)
    }

    /// For a result of `friq.train`: whether the stop test held after the last episode
    /// (docs/friq-spec.md 3.9, 9). None for a rule-base that did not come from `train`.
    #[getter]
    fn stop_test_held(&self) -> Option<bool> {
        self.training.map(|t| t.stop_met)
    }

    /// For a result of `friq.train`: the training episodes it ran (`friq sweep`'s
    /// `episodes`). None for a rule-base that did not come from `train`.
    #[getter]
    fn episodes(&self) -> Option<usize> {
        self.training.map(|t| t.episodes)
    }

    /// The rule-base's name (`rulebase NAME`).
    #[getter]
    fn name(&self) -> &str {
        &self.rb.name
    }

    /// The environment the file names, if any.
    #[getter]
    fn environment(&self) -> Option<String> {
        self.rb.environment.as_ref().map(|e| e.to_string())
    }

    /// The state dimensions' names, in order.
    #[getter]
    fn state_names(&self) -> Vec<String> {
        self.rb.states.iter().map(|d| d.name.clone()).collect()
    }

    /// The action dimension's name.
    #[getter]
    fn action_name(&self) -> &str {
        &self.rb.action.name
    }

    /// The action terms' names, in order.
    #[getter]
    fn action_names(&self) -> Vec<String> {
        self.rb
            .action
            .terms
            .iter()
            .map(|t| t.name.clone())
            .collect()
    }

    /// The action terms' values, in order (what `q_values` answers for).
    #[getter]
    fn actions(&self) -> Vec<f64> {
        self.rb.action.grid()
    }

    /// The file this rule-base was read from or written to, if any.
    #[getter]
    fn path(&self) -> Option<String> {
        self.path.as_ref().map(|p| p.display().to_string())
    }

    /// The rule file's text in canonical form, as `friq fmt` prints it.
    ///
    /// Returns
    /// -------
    /// str
    ///     The text; `friq.parse` of it gives the same rule-base.
    ///
    /// Examples
    /// --------
    /// >>> rb = friq.load("rulebases/cartpole.frb")
    /// >>> friq.parse(rb.to_frb()).to_frb() == rb.to_frb()
    /// True
    fn to_frb(&self) -> String {
        friq::print(&self.rb)
    }

    /// Write the rule file to `path` atomically (a temp file, then a rename), creating its
    /// folder if needed.
    ///
    /// Parameters
    /// ----------
    /// path : str or os.PathLike
    ///     The rule file to write; an existing file is replaced whole or not at all.
    ///
    /// Raises
    /// ------
    /// FriqError
    ///     `path` is a folder (a `FriqValueError`) or cannot be written.
    ///
    /// Examples
    /// --------
    /// >>> rb = friq.load("rulebases/cartpole.frb")
    /// >>> rb.save("out/cartpole.frb")
    /// >>> friq.load("out/cartpole.frb").to_frb() == rb.to_frb()
    /// True
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| workflow::save(&self.rb, &path))
            .map_err(friq_error)
    }

    fn __repr__(&self) -> String {
        format!(
            "<friq.RuleBase {:?}: {} state dimensions, {} actions, {} rules>",
            self.rb.name,
            self.rb.states.len(),
            self.rb.action.terms.len(),
            self.rb.rules.len()
        )
    }
}

/// Read a rule file (`.frb`).
///
/// Parameters
/// ----------
/// path : str or os.PathLike
///     The rule file, e.g. one of `rulebases/` or what `friq train -o` wrote.
///
/// Returns
/// -------
/// RuleBase
///     The rule-base; its `path` is `path`, where `report` finds its logs.
///
/// Raises
/// ------
/// FriqFileNotFoundError
///     The file is missing (also a `FileNotFoundError`).
/// FriqValueError
///     The file does not parse or is inconsistent (also a `ValueError`); the message gives
///     `file:line:col`, the line, a caret and a hint, as `friq check` does.
///
/// Examples
/// --------
/// >>> rb = friq.load("rulebases/cartpole.frb")
/// >>> rb.name, rb.environment
/// ('cart-pole', 'cartpole')
#[pyfunction]
pub fn load(py: Python<'_>, path: PathBuf) -> PyResult<PyRuleBase> {
    let rb = py.detach(|| friq::load(&path)).map_err(friq_error)?;
    Ok(PyRuleBase::new(rb, Some(path)))
}

/// Parse a rule file's text.
///
/// Parameters
/// ----------
/// text : str
///     The rule file's text.
/// name : str, default "<string>"
///     The name errors give as the file (`name:line:col`).
///
/// Returns
/// -------
/// RuleBase
///     The rule-base, with no `path`.
///
/// Raises
/// ------
/// FriqValueError
///     The text does not parse or is inconsistent (also a `ValueError`).
///
/// Examples
/// --------
/// >>> rb = friq.parse(open("rulebases/cartpole.frb").read(), "cartpole.frb")
/// >>> len(rb)
/// 32
#[pyfunction]
#[pyo3(signature = (text, name = "<string>"))]
pub fn parse(text: &str, name: &str) -> PyResult<PyRuleBase> {
    let rb = friq::parse_str(name, text).map_err(friq_error)?;
    Ok(PyRuleBase::new(rb, None))
}

/// `p` if it is a file (a log beside a rule file).
pub(crate) fn existing(p: PathBuf) -> Option<PathBuf> {
    p.is_file().then_some(p)
}
