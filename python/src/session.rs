//! A Python object with Gymnasium's interface as a friq [`Session`], called in process.
//!
//! `reset(seed=S)` returns `(observation, info)`, `step(action)` returns
//! `(observation, reward, terminated, truncated, info)` (Gymnasium's `Env` API). The GIL is
//! held only while Python is called: friq's own work between the calls runs without it.
//!
//! Actions: the rule-base's action terms are mapped onto the object's `action_space` once,
//! when the session opens: for a `Discrete(n, start)` space each term's value must be a whole
//! number in `[start, start + n)` and is passed as that `int` (the term's value is the index);
//! for a `Box` each value must lie in `[low, high]` and is passed as an array of the space's
//! shape and dtype filled with it; without an `action_space` the value is passed as a `float`,
//! as the process protocol does.

use std::fmt;
use std::sync::{Arc, Mutex};

use friq::env::SessionFactory;
use friq::env::{EnvError, Session, StepOutcome};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::interrupt::Flag;

/// Where a session keeps the Python exception behind its last failure, so that the caller
/// raises it as the cause of friq's error.
pub type Failure = Arc<Mutex<Option<PyErr>>>;

/// A Python environment object as a [`Session`].
pub struct PySession {
    env: Py<PyAny>,
    dims: usize,
    /// The Python object passed for each action value, in the action grid's order.
    actions: Vec<(f64, Py<PyAny>)>,
    /// Whether each action object is copied before it is passed (arrays the env could change).
    copy: bool,
    flag: Flag,
    failure: Failure,
}

impl fmt::Debug for PySession {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("PySession")
            .field("dims", &self.dims)
            .field("actions", &self.actions.len())
            .finish_non_exhaustive()
    }
}

/// How the action values reach the object.
enum Space {
    Discrete { n: i64, start: i64 },
    Box { low: Vec<f64>, high: Vec<f64> },
    Value,
}

fn space_of(space: &Bound<'_, PyAny>) -> PyResult<Result<Space, String>> {
    if space.is_none() {
        return Ok(Ok(Space::Value));
    }
    let class: String = space.get_type().name()?.extract()?;
    Ok(Ok(match class.as_str() {
        "Discrete" => Space::Discrete {
            n: space.getattr("n")?.extract()?,
            start: space.getattr("start")?.extract()?,
        },
        "Box" => {
            let flat = |name: &str| -> PyResult<Vec<f64>> {
                space
                    .getattr(name)?
                    .call_method0("ravel")?
                    .call_method0("tolist")?
                    .extract()
            };
            Space::Box {
                low: flat("low")?,
                high: flat("high")?,
            }
        }
        other => {
            return Ok(Err(format!(
                "the environment's `action_space` is a `{other}`; friq maps its actions onto \
                 `Discrete` or `Box` spaces, or passes them as numbers when there is no \
                 `action_space`"
            )));
        }
    }))
}

impl PySession {
    /// A session on `env` for a rule-base with `dims` state dimensions and the action values
    /// `actions`.
    ///
    /// # Errors
    /// A message when the action values do not fit the object's `action_space`; a Python
    /// error when reading the space fails.
    pub fn open(
        py: Python<'_>,
        env: Py<PyAny>,
        dims: usize,
        actions: &[f64],
        flag: Flag,
        failure: Failure,
    ) -> PyResult<Result<PySession, String>> {
        let bound = env.bind(py);
        let space = match bound.getattr_opt("action_space")? {
            Some(s) => s,
            None => py.None().into_bound(py),
        };
        let kind = match space_of(&space)? {
            Ok(k) => k,
            Err(m) => return Ok(Err(m)),
        };
        let mut objects = Vec::with_capacity(actions.len());
        for (i, &v) in actions.iter().enumerate() {
            let obj = match &kind {
                Space::Discrete { n, start } => {
                    let whole = v.fract() == 0.0 && v >= *start as f64 && v < (*start + *n) as f64;
                    if !whole {
                        return Ok(Err(format!(
                            "action value {v} (term {}) is no index of the environment's \
                             `Discrete({n}, start={start})` action space; give the action terms \
                             the values {start} .. {}",
                            i + 1,
                            start + n - 1
                        )));
                    }
                    (v as i64).into_pyobject(py)?.into_any().unbind()
                }
                Space::Box { low, high } => {
                    if low.iter().zip(high).any(|(l, h)| !(*l <= v && v <= *h)) {
                        return Ok(Err(format!(
                            "action value {v} (term {}) is outside the environment's `Box` \
                             action space [{}, {}]",
                            i + 1,
                            fmt_list(low),
                            fmt_list(high)
                        )));
                    }
                    let numpy = py.import("numpy")?;
                    let kwargs = PyDict::new(py);
                    kwargs.set_item("dtype", space.getattr("dtype")?)?;
                    numpy
                        .call_method("full", (space.getattr("shape")?, v), Some(&kwargs))?
                        .unbind()
                }
                Space::Value => v.into_pyobject(py)?.into_any().unbind(),
            };
            objects.push((v, obj));
        }
        Ok(Ok(PySession {
            env,
            dims,
            actions: objects,
            copy: matches!(kind, Space::Box { .. }),
            flag,
            failure,
        }))
    }

    /// Keeps `e` for the caller and returns the environment error friq reports.
    fn fail(&self, py: Python<'_>, what: &str, e: PyErr) -> EnvError {
        let message = format!(
            "the Python environment's `{what}` raised {}",
            describe(py, &e)
        );
        if let Ok(mut slot) = self.failure.lock() {
            *slot = Some(e);
        }
        failure(message)
    }

    /// Writes an observation into `obs`, checking its length.
    fn observation(&self, value: &Bound<'_, PyAny>, obs: &mut [f64]) -> Result<(), String> {
        let mut n = 0;
        let mut put = |v: &Bound<'_, PyAny>| -> Result<(), String> {
            let x: f64 = v
                .extract()
                .map_err(|_| format!("an observation value is not a number: {v}"))?;
            if !x.is_finite() {
                return Err(format!(
                    "observation value {} is {x}; friq learns only from finite values (check \
                     the environment's dynamics)",
                    n + 1
                ));
            }
            if n < obs.len() {
                obs[n] = x;
            }
            n += 1;
            Ok(())
        };
        match value.try_iter() {
            Ok(items) => {
                for item in items {
                    put(&item.map_err(|e| e.to_string())?)?;
                }
            }
            Err(_) => put(value)?,
        }
        if n != self.dims {
            return Err(format!(
                "the observation has {n} values, the rule-base has {} state dimensions",
                self.dims
            ));
        }
        Ok(())
    }

    fn action_object<'py>(&self, py: Python<'py>, action: f64) -> PyResult<Bound<'py, PyAny>> {
        match self.actions.iter().find(|(v, _)| *v == action) {
            Some((_, obj)) if self.copy => obj.bind(py).call_method0("copy"),
            Some((_, obj)) => Ok(obj.bind(py).clone()),
            None => Ok(action.into_pyobject(py)?.into_any()),
        }
    }
}

/// A Python exception as one line: its type and message.
pub fn describe(py: Python<'_>, e: &PyErr) -> String {
    let name = e
        .get_type(py)
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "an exception".into());
    format!("`{name}`: {}", e.value(py))
}

fn fmt_list(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| x.to_string()).collect();
    parts.join(", ")
}

/// An environment failure with its message.
fn failure(message: String) -> EnvError {
    EnvError::External(message)
}

impl Session for PySession {
    fn observation_dims(&self) -> usize {
        self.dims
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [f64]) -> Result<(), EnvError> {
        Python::attach(|py| {
            let kwargs = PyDict::new(py);
            let reply = kwargs
                .set_item("seed", seed)
                .and_then(|()| self.env.bind(py).call_method("reset", (), Some(&kwargs)));
            let reply = reply.map_err(|e| self.fail(py, "reset", e))?;
            // Gymnasium: `(observation, info)`.
            let first = match reply.cast::<PyTuple>() {
                Ok(t) if t.len() == 2 => t.get_item(0).map_err(|e| self.fail(py, "reset", e))?,
                _ => {
                    return Err(failure(format!(
                        "the Python environment's `reset` returned {}, not `(observation, info)`",
                        short(&reply)
                    )));
                }
            };
            self.observation(&first, obs)
                .map_err(|m| failure(format!("`reset`: {m}")))?;
            self.poll(py)
        })
    }

    fn step(&mut self, action: f64, obs: &mut [f64]) -> Result<StepOutcome, EnvError> {
        Python::attach(|py| {
            let reply = self
                .action_object(py, action)
                .and_then(|a| self.env.bind(py).call_method1("step", (a,)))
                .map_err(|e| self.fail(py, "step", e))?;
            // Gymnasium: `(observation, reward, terminated, truncated, info)`.
            let parts = match reply.cast::<PyTuple>() {
                Ok(t) if t.len() == 5 => t,
                _ => {
                    return Err(failure(format!(
                        "the Python environment's `step` returned {}, not `(observation, \
                         reward, terminated, truncated, info)`",
                        short(&reply)
                    )));
                }
            };
            let item = |i: usize| parts.get_item(i).map_err(|e| self.fail(py, "step", e));
            self.observation(&item(0)?, obs)
                .map_err(|m| failure(format!("`step`: {m}")))?;
            let reward: f64 = item(1)?
                .extract()
                .map_err(|_| failure("`step`: the reward is not a number".into()))?;
            if !reward.is_finite() {
                return Err(failure(format!(
                    "`step`: the reward is {reward}; friq learns only from finite rewards"
                )));
            }
            let flag = |i: usize, name: &str| -> Result<bool, EnvError> {
                item(i)?
                    .is_truthy()
                    .map_err(|_| failure(format!("`step`: `{name}` is not a truth value")))
            };
            let terminated = flag(2, "terminated")?;
            let truncated = flag(3, "truncated")?;
            self.poll(py)?;
            Ok(StepOutcome {
                reward,
                terminated,
                truncated,
            })
        })
    }
}

impl PySession {
    /// Runs pending signal handlers between steps: friq's raises the flag the run's observer
    /// stops on after the episode; another handler's error (a second Ctrl-C) ends the step.
    fn poll(&self, py: Python<'_>) -> Result<(), EnvError> {
        self.flag
            .poll(py)
            .map(drop)
            .map_err(|e| self.fail(py, "signal handler", e))
    }
}

/// A Python value shortened for a message.
fn short(v: &Bound<'_, PyAny>) -> String {
    let text = v
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "a value".into());
    if text.chars().count() > 60 {
        format!("`{}...`", text.chars().take(60).collect::<String>())
    } else {
        format!("`{text}`")
    }
}

/// How sessions after the first get their own environment object.
pub enum Make {
    /// A `copy.deepcopy` of the object the first session drives.
    Copy,
    /// A call of this zero-argument creator (a class, a function, `gymnasium.make` of an id).
    Call(Py<PyAny>),
}

/// The sessions of one Python environment, as friq's [`SessionFactory`]: the first session
/// is on `first` (opened, and its action space checked, before the run starts); every
/// further one, for episodes run in parallel (reduction), is on an object of its own, made as
/// [`Make`] says, so no two episodes ever share an object.
pub struct Sessions {
    factory: SessionFactory,
    failure: Failure,
}

impl Sessions {
    /// The sessions of `first` and the objects `make` makes, for `rb`.
    ///
    /// # Errors
    /// The action terms do not fit the object's `action_space` (a `FriqValueError`), or
    /// reading the space failed.
    pub fn new(
        py: Python<'_>,
        first: Py<PyAny>,
        make: Make,
        rb: &friq::RuleBase,
        flag: Flag,
    ) -> PyResult<Sessions> {
        let failure = Failure::default();
        let dims = rb.states.len();
        let actions = rb.action.grid();
        let opened = PySession::open(
            py,
            first.clone_ref(py),
            dims,
            &actions,
            flag.clone(),
            failure.clone(),
        )?
        .map_err(crate::errors::value_error)?;
        let opened = Mutex::new(Some(opened));
        let shared = failure.clone();
        let factory: SessionFactory = Arc::new(move || {
            if let Some(s) = opened.lock().ok().and_then(|mut f| f.take()) {
                return Ok(Box::new(s) as Box<dyn Session>);
            }
            Python::attach(|py| {
                let env = another(py, &first, &make)?;
                let session =
                    PySession::open(py, env, dims, &actions, flag.clone(), shared.clone())
                        .map_err(|e| {
                            friq::Error::new(friq::ErrorKind::Environment, describe(py, &e))
                        })?
                        .map_err(|m| friq::Error::new(friq::ErrorKind::Environment, m))?;
                Ok(Box::new(session) as Box<dyn Session>)
            })
        });
        Ok(Sessions { factory, failure })
    }

    /// The factory to give the library.
    pub fn factory(&self) -> SessionFactory {
        Arc::clone(&self.factory)
    }

    /// The Python exception behind the last failure of a session, if any.
    pub fn take_failure(&self) -> Option<PyErr> {
        self.failure.lock().ok().and_then(|mut f| f.take())
    }
}

/// An environment object of its own for a parallel episode, as `make` says.
fn another(py: Python<'_>, first: &Py<PyAny>, make: &Make) -> Result<Py<PyAny>, friq::Error> {
    let fail = |e: PyErr, what: &str, hint: &str| {
        friq::Error::new(
            friq::ErrorKind::Environment,
            format!(
                "cannot make the Python environment for a parallel episode: {what} raised {}",
                describe(py, &e)
            ),
        )
        .hint(hint)
    };
    match make {
        Make::Copy => py
            .import("copy")
            .and_then(|c| c.call_method1("deepcopy", (first.bind(py),)))
            .map(Bound::unbind)
            .map_err(|e| {
                fail(e, "`copy.deepcopy`", "friq runs reduction trials in parallel, each on its own copy of the environment: make the object deep-copyable, or pass a class or a zero-argument function that makes one as `env`")
            }),
        Make::Call(create) => create
            .bind(py)
            .call0()
            .map(Bound::unbind)
            .map_err(|e| fail(e, "the environment's creator", "each parallel episode calls `env` to make its own environment")),
    }
}
