//! The `env` argument of every function that runs episodes (`train`, `reduce`, `evaluate`,
//! `report`): the one place where what a caller passes becomes what friq drives.
//!
//! | `env=` | friq drives |
//! |---|---|
//! | `None` (left out) | the rule file's own `environment` line |
//! | a name friq has built in (`"cartpole"`, `"CartPole-v1"`; `friq env list`) | the Rust environment, no Python per step |
//! | any other string (`"Pendulum-v1"`) | `gymnasium.make(id)`, called in process (a creator) |
//! | a class, or a zero-argument callable without `reset`/`step` | a creator: each session calls it for an environment of its own |
//! | an object with `reset` and `step` (Gymnasium's `Env` interface) | that object; parallel episodes run on `copy.deepcopy`s of it |
//!
//! [`resolve`] decides; [`Env::apply`] gives the rule-base to run (a built-in name replaces
//! the file's `environment` line) and [`Env::sessions`] the sessions of a Python environment.
//! A creator is what a pool of workers needs: each worker calls it and builds its own
//! environment, where an object would have to be copied or shared.

use friq::model::EnvironmentDecl;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyString, PyType};

use crate::errors::value_error;
use crate::interrupt::Flag;
use crate::session::{Make, Sessions};

/// What `env=` named, resolved.
pub enum Env {
    /// The rule file's own environment.
    File,
    /// An environment built into friq, by name.
    Builtin(String),
    /// A zero-argument callable that makes an environment object.
    Creator(Py<PyAny>),
    /// One environment object.
    Object(Py<PyAny>),
}

/// Resolves `env` as the table in the module documentation says.
///
/// # Errors
/// A string that is neither built in nor a Gymnasium id while gymnasium is not installed (a
/// `FriqValueError`), or a value that is none of the kinds (a `TypeError`).
pub fn resolve(env: Option<&Bound<'_, PyAny>>) -> PyResult<Env> {
    let Some(env) = env.filter(|e| !e.is_none()) else {
        return Ok(Env::File);
    };
    if let Ok(name) = env.cast::<PyString>() {
        return by_name(name.to_str()?);
    }
    let interface = env.hasattr("reset")? && env.hasattr("step")?;
    if env.is_instance_of::<PyType>() || (env.is_callable() && !interface) {
        return Ok(Env::Creator(env.clone().unbind()));
    }
    if interface {
        return Ok(Env::Object(env.clone().unbind()));
    }
    Err(PyTypeError::new_err(format!(
        "`env` must be an environment id (a string), a class or a zero-argument function that \
         makes an environment, or an object with `reset` and `step`; got a `{}`",
        env.get_type().name()?
    )))
}

/// A built-in name as itself, any other as `gymnasium.make(id)`.
fn by_name(name: &str) -> PyResult<Env> {
    if friq::env::NAMES.contains(&name) {
        return Ok(Env::Builtin(name.to_owned()));
    }
    Python::attach(|py| {
        let gymnasium = py.import("gymnasium").map_err(|e| {
            let err = value_error(format!(
                "`{name}` is not an environment built into friq ({}); as a Gymnasium id it \
                 needs gymnasium: `pip install gymnasium`",
                friq::env::NAMES.join(", ")
            ));
            err.set_cause(py, Some(e));
            err
        })?;
        let make = gymnasium.getattr("make")?;
        let partial = py.import("functools")?.getattr("partial")?;
        Ok(Env::Creator(partial.call1((make, name))?.unbind()))
    })
}

impl Env {
    /// `rb` as it runs in this environment: a built-in name replaces the file's
    /// `environment` line.
    pub fn apply(&self, rb: &friq::RuleBase) -> friq::RuleBase {
        let mut rb = rb.clone();
        if let Env::Builtin(name) = self {
            rb.environment = Some(EnvironmentDecl::Builtin(name.clone()));
        }
        rb
    }

    /// The sessions of a Python environment for `rb`, polling the flag Ctrl-C raises; `None`
    /// for the file's or a built-in environment. A creator is called here for the first
    /// session's object.
    ///
    /// # Errors
    /// The creator raised (a `FriqError` with its exception as the cause), or the action
    /// terms do not fit the environment's `action_space`.
    pub fn sessions(
        &self,
        py: Python<'_>,
        rb: &friq::RuleBase,
        flag: &Flag,
    ) -> PyResult<Option<Sessions>> {
        let (first, make) = match self {
            Env::File | Env::Builtin(_) => return Ok(None),
            Env::Object(env) => (env.clone_ref(py), Make::Copy),
            Env::Creator(create) => {
                let first = create.bind(py).call0().map_err(|e| {
                    let err = crate::errors::plain_error(format!(
                        "making the environment failed: `{}` raised {}",
                        describe_callable(create.bind(py)),
                        crate::session::describe(py, &e)
                    ));
                    err.set_cause(py, Some(e));
                    err
                })?;
                (first.unbind(), Make::Call(create.clone_ref(py)))
            }
        };
        Sessions::new(py, first, make, rb, flag.clone()).map(Some)
    }
}

/// A creator for a message: `gymnasium.make("Pendulum-v1")`, a class's or function's name.
fn describe_callable(create: &Bound<'_, PyAny>) -> String {
    let partial = create
        .getattr("func")
        .and_then(|f| f.getattr("__name__"))
        .and_then(|n| {
            Ok((
                n.extract::<String>()?,
                create.getattr("args")?.repr()?.to_string(),
            ))
        });
    if let Ok((func, args)) = partial {
        return format!("{func}{}", args.trim_end_matches(",)").to_owned() + ")");
    }
    create
        .getattr("__qualname__")
        .and_then(|n| n.extract::<String>())
        .unwrap_or_else(|_| "env".into())
}
