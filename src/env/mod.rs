//! Benchmark environments (docs/friq-spec.md section 4).
//!
//! Each environment is a purely numeric, immutable description of one
//! benchmark: its start state, its dynamics with reward and terminal flag,
//! and its quantisation of observations onto the rule-base's state grids.
//! The environments do not learn and do not decide about bootstrapping; the
//! episode loop (spec 3.4) drives them.
//!
//! All arithmetic follows spec 3.8: f64, the spec's evaluation order and
//! parenthesisation exactly as written, no fused multiply-add, and correctly
//! rounded `sin`/`cos` from the `core-math` crate.

use std::fmt;

pub(crate) mod acrobot;
pub(crate) mod builtin;
pub(crate) mod cartpole;
pub(crate) mod command;
pub(crate) mod grid;
pub(crate) mod gymnasium;
pub(crate) mod model;
pub(crate) mod mountaincar;
pub(crate) mod pong;
pub(crate) mod process;
pub(crate) mod quantiser;
pub(crate) mod session;

pub use acrobot::{Acrobot, Goal};
pub use builtin::{Builtin, ReferenceQuantiser, builtin, builtins};
pub use cartpole::CartPole;
pub use grid::FileGrid;
pub use model::{ModelSession, episode_seed};
pub use mountaincar::MountainCar;
pub use pong::Pong;
pub use process::{Actions, ProcessError, ReplyProblem, StartFailure};
pub use quantiser::{AxisRule, Quantiser};
pub use session::{Session, SessionFactory, StepOutcome};

/// The names of the known environments: the benchmarks in the order of spec 4.1–4.3, Pong
/// (docs/pong.md), then the Gymnasium-exact presets under their Gymnasium ids (docs/gymnasium.md):
/// the names of [`builtins`], in order.
pub const NAMES: &[&str] = &builtin::names();

/// A benchmark environment (spec 4).
///
/// Implementations are immutable and shareable across threads. [`step`] and
/// [`quantise`] do not allocate: they run once per step of every episode.
///
/// [`step`]: Environment::step
/// [`quantise`]: Environment::quantise
///
/// ```
/// use friq::env::{Environment, StateGrid};
///
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// # let grid = |d: &friq::model::Dimension| StateGrid {
/// #     values: d.grid(),
/// #     step: d.grid_step().unwrap(),
/// # };
/// let grids: Vec<StateGrid> = rb.states.iter().map(grid).collect();
/// let env = friq::env::by_name("cartpole", &grids)?;
/// assert_eq!((env.name(), env.state_dims()), ("cartpole", 4));
/// let (mut state, mut next) = (env.start().to_vec(), vec![0.0; 4]);
/// let mut steps = 0;
/// while !env.step(&state, -1.0, &mut next).terminated {
///     std::mem::swap(&mut state, &mut next);
///     steps += 1;
/// }
/// assert!(steps > 0); // pushed left until the cart or the pole fails
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub trait Environment: Send + Sync + fmt::Debug {
    /// The registry name (one of [`NAMES`]).
    fn name(&self) -> &'static str;

    /// The number of state dimensions n (spec 1); the action is not counted.
    fn state_dims(&self) -> usize;

    /// The default start state s0 (spec 4.1–4.3), of length
    /// [`state_dims`](Environment::state_dims): every episode's start unless
    /// [`reset`](Environment::reset) draws one.
    fn start(&self) -> &[f64];

    /// Writes the start state of an episode into `state`. An environment with random
    /// starts (e.g. Pong's serves) draws it from a generator seeded by `seed` alone, so the
    /// same seed gives the same start; `None` gives the default start. The paper's benchmarks
    /// always start at [`start`](Environment::start).
    fn reset(&self, seed: Option<u64>, state: &mut [f64]) {
        let _ = seed;
        state.copy_from_slice(self.start());
    }

    /// Whether every episode starts at [`start`](Environment::start) (construction then
    /// uses the stop test of spec 3.9; random starts use the window test).
    fn fixed_start(&self) -> bool {
        true
    }

    /// One step of the dynamics from `state` under the action value `action`
    /// (a value of the action grid, before the environment's own action
    /// scaling). Writes the successor state into `next` and returns the reward
    /// and terminal flag computed on that successor (spec 3.4, 4.1–4.3).
    ///
    /// # Panics
    /// If `state` or `next` does not have exactly
    /// [`state_dims`](Environment::state_dims) entries.
    fn step(&self, state: &[f64], action: f64, next: &mut [f64]) -> Step;

    /// Quantises an observation onto the state grids (spec 4.1 for cart-pole,
    /// 4.2 for mountain car and acrobot), writing the result into `out`.
    ///
    /// # Panics
    /// If `state` or `out` does not have exactly
    /// [`state_dims`](Environment::state_dims) entries.
    fn quantise(&self, state: &[f64], out: &mut [f64]);

    /// [`quantise`](Environment::quantise) as data, one rule per state dimension, when it is
    /// one of the paper's reference quantisers (spec 4.1, 4.2); `None` otherwise.
    fn reference_quantisation(&self) -> Option<Vec<AxisRule>> {
        None
    }
}

/// Whether `name` is a built-in whose reference quantiser `compat = reference` keeps (spec
/// 4.1, 4.2): [`Builtin::reference_quantiser`].
///
/// ```
/// assert!(friq::env::has_reference_quantiser("cartpole"));
/// assert!(friq::env::has_reference_quantiser("acrobot"));
/// assert!(!friq::env::has_reference_quantiser("pong"));
/// assert!(!friq::env::has_reference_quantiser("unknown"));
/// ```
pub fn has_reference_quantiser(name: &str) -> bool {
    builtin(name).is_some_and(|b| b.reference_quantiser().is_some())
}

/// The outcome of one [`Environment::step`] (spec 3.4).
///
/// ```
/// use friq::env::{Environment, StateGrid, Step};
///
/// let rb = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// # let grid = |d: &friq::model::Dimension| StateGrid {
/// #     values: d.grid(),
/// #     step: d.grid_step().unwrap(),
/// # };
/// let grids: Vec<StateGrid> = rb.states.iter().map(grid).collect();
/// let car = friq::env::by_name("mountaincar", &grids)?;
/// let mut next = [0.0; 2];
/// let Step { reward, terminated } = car.step(car.start(), 0.0, &mut next);
/// assert_eq!((reward, terminated), (-10.0, false)); // spec 4.2: -10 a step until the goal
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// The reward r of the step, computed on the successor state.
    pub reward: f64,
    /// Whether the task ends after this step. In `compat = reference` a terminal step still
    /// bootstraps (spec 3.4, Q7); that is the learning loop's business.
    pub terminated: bool,
}

/// The grid of one state dimension as the rule file defines it (spec 3.1):
/// the sorted term values G_k and the step ε_k.
///
/// ```
/// use friq::env::StateGrid;
///
/// let rb = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// let position = &rb.states[0];
/// let grid = StateGrid {
///     values: position.grid(),
///     step: position.grid_step().expect("a resolution"),
/// };
/// assert_eq!(grid.step, 0.205);
/// assert!(grid.values.windows(2).all(|w| w[0] < w[1]));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct StateGrid {
    /// The grid values G_k, strictly increasing.
    pub values: Vec<f64>,
    /// The grid step ε_k, positive and finite.
    pub step: f64,
}

/// Errors building an environment (spec 4).
///
/// ```
/// use friq::env::EnvError;
///
/// let e = friq::env::check_fit("cartpole", 3, &[-1.0, 1.0]).unwrap_err();
/// assert!(matches!(
///     e,
///     EnvError::DimensionMismatch {
///         expected: 4,
///         found: 3,
///         ..
///     }
/// ));
/// assert!(e.hint().unwrap().contains("x, xd, θ, θd"));
/// let e = friq::env::by_name("cartpol", &[]).unwrap_err();
/// assert!(matches!(
///     e,
///     EnvError::UnknownName {
///         suggestion: Some("cartpole"),
///         ..
///     }
/// ));
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EnvError {
    /// The name is not one of [`NAMES`].
    #[error(
        "unknown environment `{name}`; known environments: {known}{hint}",
        known = NAMES.join(", "),
        hint = match .suggestion {
            Some(s) => format!(" (did you mean `{s}`?)"),
            None => String::new(),
        }
    )]
    UnknownName {
        /// The name that was asked for.
        name: String,
        /// The closest known name, if any is close enough.
        suggestion: Option<&'static str>,
    },
    /// The rule-base has a different number of state dimensions.
    #[error("environment `{env}` has {expected} state dimensions, the rule-base has {found}")]
    DimensionMismatch {
        /// The environment's name.
        env: &'static str,
        /// The environment's state dimension count.
        expected: usize,
        /// The number of state grids given.
        found: usize,
    },
    /// An action value the environment cannot take.
    #[error(
        "environment `{env}` takes action values in [{min}, {max}], {whose} {value}",
        min = crate::number::format(*.min),
        max = crate::number::format(*.max),
        whose = if .index.is_some() { "the rule-base has" } else { "got the action value" },
        value = crate::number::format(*.value)
    )]
    ActionOutOfRange {
        /// The environment's name.
        env: &'static str,
        /// The 0-based index of the action value in the rule-base's action grid, when known
        /// (a fit check knows it, a running session does not).
        index: Option<usize>,
        /// The action value.
        value: f64,
        /// The smallest action value the environment takes.
        min: f64,
        /// The largest action value the environment takes.
        max: f64,
    },
    /// An action value that is not one of a discrete environment's action indices (the
    /// Gymnasium presets take the indices `0..n`, docs/gymnasium.md 1).
    #[error(
        "environment `{env}` takes the action indices 0 to {last}, {whose} {value}",
        whose = if .index.is_some() { "the rule-base has" } else { "got the action value" },
        value = crate::number::format(*.value)
    )]
    NotAnActionIndex {
        /// The environment's name.
        env: &'static str,
        /// The 0-based index of the action value in the rule-base's action grid, when known
        /// (a fit check knows it, a running session does not).
        index: Option<usize>,
        /// The action value.
        value: f64,
        /// The largest action index.
        last: usize,
    },
    /// A step of a session that was never reset (Gymnasium's `ResetNeeded`).
    #[error("environment `{env}`: `step` before the first `reset`")]
    ResetNeeded {
        /// The environment's name.
        env: &'static str,
    },
    /// A state grid cannot be used for quantisation.
    #[error("environment `{env}`, state dimension {dim} (0-based): {reason}")]
    InvalidGrid {
        /// The environment's name.
        env: &'static str,
        /// The 0-based state dimension k (spec 1).
        dim: usize,
        /// What is wrong with the grid.
        reason: String,
    },
    /// A process environment failed or does not fit (README "Environment protocol"). Boxed:
    /// it carries the request and the reply, and `EnvError` travels in every step's `Result`.
    #[error(transparent)]
    Process(Box<process::ProcessError>),
    /// An environment outside friq's registry failed: a session a caller supplies
    /// ([`crate::workflow::Runner::sessions`], e.g. a Python object); the message says how.
    #[error("{0}")]
    External(String),
}

impl EnvError {
    /// The error for a name that is not one of [`NAMES`], with a "did you mean" suggestion
    /// when one is close.
    ///
    /// ```
    /// let e = friq::env::EnvError::unknown("cart-pole");
    /// assert!(e.to_string().ends_with("(did you mean `cartpole`?)"));
    /// ```
    pub fn unknown(name: &str) -> EnvError {
        EnvError::UnknownName {
            name: name.to_owned(),
            suggestion: suggest(name),
        }
    }

    /// The kind of friq error this is: the one table from the environments' errors to
    /// [`ErrorKind`](crate::ErrorKind)s.
    pub fn kind(&self) -> crate::ErrorKind {
        use crate::ErrorKind;
        match self {
            EnvError::UnknownName { .. } => ErrorKind::UnknownName,
            EnvError::DimensionMismatch { .. }
            | EnvError::ActionOutOfRange { .. }
            | EnvError::NotAnActionIndex { .. }
            | EnvError::InvalidGrid { .. } => ErrorKind::InvalidValue,
            EnvError::ResetNeeded { .. } | EnvError::Process(_) | EnvError::External(_) => {
                ErrorKind::Environment
            }
        }
    }
}

/// An environment's error as a friq error of its [kind](EnvError::kind), with the
/// environment's hint; the caller adds where it happened with
/// [`Error::within`](crate::Error::within).
impl From<EnvError> for crate::Error {
    fn from(e: EnvError) -> crate::Error {
        let err = crate::Error::new(e.kind(), e.to_string());
        match e.hint() {
            Some(h) => err.hint(h),
            None => err,
        }
    }
}

/// A process environment's error as a friq error (through [`EnvError::Process`]).
impl From<process::ProcessError> for crate::Error {
    fn from(e: process::ProcessError) -> crate::Error {
        EnvError::from(e).into()
    }
}

impl From<process::ProcessError> for EnvError {
    fn from(e: process::ProcessError) -> EnvError {
        EnvError::Process(Box::new(e))
    }
}

/// What a rule-base must fit to run in a known environment (spec 4.1–4.3).
///
/// ```
/// let shape = friq::env::shape("mountaincar").unwrap();
/// assert_eq!(shape.states, ["x", "v"]);
/// assert_eq!(shape.actions, (-1.0, 1.0));
/// assert_eq!(shape.doc(), "docs/friq-spec.md 4.2");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shape {
    /// The registry name (one of [`NAMES`]).
    pub name: &'static str,
    /// The state dimensions, in the order the environment reads them.
    pub states: &'static [&'static str],
    /// The smallest and largest action value the dynamics take (before the action scaling).
    pub actions: (f64, f64),
    /// Where the environment is described: a section of docs/friq-spec.md (`4.1`) or a page
    /// of its own (`docs/pong.md`, `docs/gymnasium.md 3.1`); [`Shape::doc`] gives the
    /// reference to print.
    pub section: &'static str,
    /// The default start state, for `friq env list`.
    pub start: &'static str,
    /// The reward and when an episode ends, for `friq env list`.
    pub reward: &'static str,
    /// The success threshold on the mean reward per episode (Gymnasium's `reward_threshold`:
    /// the task counts as solved when the mean over the judged episodes is at least this), if
    /// the environment declares one. The paper's benchmarks and Pong declare none.
    pub threshold: Option<f64>,
}

impl Shape {
    /// The number of action indices of a discrete environment (the Gymnasium presets with a
    /// `Discrete` action space take the indices `0..n`, docs/gymnasium.md 1), or `None` for
    /// one whose action is a number in [`Shape::actions`].
    ///
    /// ```
    /// assert_eq!(friq::env::shape("CartPole-v1").unwrap().action_count(), Some(2));
    /// assert_eq!(friq::env::shape("cartpole").unwrap().action_count(), None);
    /// ```
    pub fn action_count(&self) -> Option<usize> {
        builtin(self.name).and_then(Builtin::action_count)
    }

    /// The documentation reference: `docs/friq-spec.md 4.1`, or the environment's own page.
    pub fn doc(&self) -> String {
        if self.section.starts_with("docs/") {
            self.section.to_owned()
        } else {
            format!("docs/friq-spec.md {}", self.section)
        }
    }
}

/// The shape of the environment called `name`, if it is known.
///
/// ```
/// let shape = friq::env::shape("acrobot").expect("a built-in");
/// assert_eq!(shape.states.len(), 4);
/// assert!(friq::env::shape("pendulum").is_none());
/// ```
pub fn shape(name: &str) -> Option<&'static Shape> {
    builtin(name).map(Builtin::shape)
}

/// The success threshold on the mean reward the built-in `name` declares ([`Shape::threshold`]):
/// `Some(475.0)` for `CartPole-v1`, `None` for the paper's benchmarks and unknown names.
///
/// ```
/// assert_eq!(friq::env::threshold("CartPole-v1"), Some(475.0));
/// assert_eq!(friq::env::threshold("cartpole"), None);
/// ```
pub fn threshold(name: &str) -> Option<f64> {
    shape(name).and_then(|s| s.threshold)
}

/// Checks that a rule-base with `state_dims` state dimensions and the action values `actions`
/// fits the environment called `name`. `check` (with the error's location) and `train`/`run`
/// (through [`crate::learn::Problem`]) both ask this one function.
///
/// ```
/// use friq::env::{EnvError, check_fit};
///
/// assert!(check_fit("cartpole", 4, &[-1.0, 1.0]).is_ok());
/// let e = check_fit("cartpole", 4, &[-2.0, 1.0]).unwrap_err();
/// assert!(matches!(e, EnvError::ActionOutOfRange { value: -2.0, .. }));
/// assert!(matches!(
///     check_fit("CartPole-v1", 4, &[0.5]),
///     Err(EnvError::NotAnActionIndex { .. })
/// ));
/// ```
///
/// # Errors
/// [`EnvError::UnknownName`], [`EnvError::DimensionMismatch`], or
/// [`EnvError::ActionOutOfRange`] for the first action value outside the environment's range,
/// [`EnvError::NotAnActionIndex`] for the first one of a discrete environment (a Gymnasium
/// preset) that is not one of its action indices.
pub fn check_fit(name: &str, state_dims: usize, actions: &[f64]) -> Result<(), EnvError> {
    match builtin(name) {
        Some(b) => b.check_fit(state_dims, actions),
        None => Err(EnvError::unknown(name)),
    }
}

impl EnvError {
    /// What the environment expects, as a hint for the user (spec 4.1–4.3).
    pub fn hint(&self) -> Option<String> {
        match self {
            EnvError::DimensionMismatch { env, .. } => shape(env).map(|s| {
                format!(
                    "`{env}` reads {} state dimensions, in this order: {} ({})",
                    s.states.len(),
                    s.states.join(", "),
                    s.doc()
                )
            }),
            EnvError::ActionOutOfRange { env, min, max, .. } => shape(env).map(|s| {
                format!(
                    "`{env}` takes action values from {} to {}; keep the action terms in that range ({})",
                    crate::number::format(*min),
                    crate::number::format(*max),
                    s.doc()
                )
            }),
            EnvError::Process(e) => Some(e.fix()),
            EnvError::NotAnActionIndex { env, last, .. } => Some(format!(
                "the action terms of `{env}` are its action indices: {}",
                (0..=*last).map(|i| i.to_string()).collect::<Vec<_>>().join(", ")
            )),
            EnvError::ResetNeeded { .. } => {
                Some("call `reset` once before the first `step`".to_owned())
            }
            EnvError::UnknownName { .. } | EnvError::InvalidGrid { .. } | EnvError::External(_) => {
                None
            }
        }
    }
}

/// Builds the pure model called `name` (one of [`NAMES`] that is no Gymnasium preset:
/// [`Builtin::model`]) for a rule-base with the given state grids (spec 3.1, 4).
///
/// ```
/// use friq::env::StateGrid;
///
/// let rb = friq::load("rulebases/pong.frb".as_ref())?;
/// # let grid = |d: &friq::model::Dimension| StateGrid {
/// #     values: d.grid(),
/// #     step: d.grid_step().unwrap(),
/// # };
/// let grids: Vec<StateGrid> = rb.states.iter().map(grid).collect();
/// let pong = friq::env::by_name("pong", &grids)?;
/// assert_eq!(pong.state_dims(), 4);
/// assert!(friq::env::by_name("CartPole-v1", &grids).is_err()); // a preset: its own sessions
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// [`EnvError::UnknownName`] for a name not in [`NAMES`] (with a "did you
/// mean" suggestion when one is close) and for a preset, which is a session of its own
/// ([`Builtin::session`]), [`EnvError::DimensionMismatch`] when
/// the number of grids differs from the environment's state dimension count,
/// [`EnvError::InvalidGrid`] when a grid the environment quantises onto is
/// empty, unsorted, non-finite or has a non-positive step.
pub fn by_name(name: &str, grids: &[StateGrid]) -> Result<Box<dyn Environment>, EnvError> {
    by_name_in(name, grids, crate::model::Compat::Reference)
}

/// [`by_name`] for a run in `compat`: in `compat = clean` acrobot's goal is the tip height
/// ([`acrobot::Goal::TipHeight`], spec 9); the other built-ins do not depend on it. A thin
/// wrapper of [`builtin`] and [`Builtin::model`].
///
/// ```
/// use friq::env::StateGrid;
/// use friq::model::Compat;
///
/// let rb = friq::load("rulebases/acrobot.frb".as_ref())?;
/// # let grid = |d: &friq::model::Dimension| StateGrid {
/// #     values: d.grid(),
/// #     step: d.grid_step().unwrap(),
/// # };
/// let grids: Vec<StateGrid> = rb.states.iter().map(grid).collect();
/// let clean = friq::env::by_name_in("acrobot", &grids, Compat::Clean)?;
/// let reference = friq::env::by_name_in("acrobot", &grids, Compat::Reference)?;
/// assert_eq!(clean.name(), reference.name());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// As [`by_name`].
pub fn by_name_in(
    name: &str,
    grids: &[StateGrid],
    compat: crate::model::Compat,
) -> Result<Box<dyn Environment>, EnvError> {
    builtin(name)
        .and_then(|b| b.model(grids, compat))
        .unwrap_or_else(|| Err(EnvError::unknown(name)))
}

/// The known name closest to `name`, if it is close enough to be a likely
/// typo (e.g. `cart-pole`, `MountainCar`, `acrobat`).
fn suggest(name: &str) -> Option<&'static str> {
    crate::error::did_you_mean(&name.to_lowercase(), NAMES.iter().copied())
}

/// Checks that the rule-base has as many state grids as the environment has
/// state dimensions.
fn check_dims(env: &'static str, expected: usize, grids: &[StateGrid]) -> Result<(), EnvError> {
    if grids.len() == expected {
        Ok(())
    } else {
        Err(EnvError::DimensionMismatch {
            env,
            expected,
            found: grids.len(),
        })
    }
}

/// Checks that a grid can be quantised onto: values present, finite and strictly increasing,
/// and a positive finite step.
fn check_grid(env: &'static str, dim: usize, grid: &StateGrid) -> Result<(), EnvError> {
    let invalid = |reason: String| EnvError::InvalidGrid { env, dim, reason };
    if grid.values.is_empty() {
        return Err(invalid("the grid has no values".to_owned()));
    }
    if let Some(v) = grid.values.iter().find(|v| !v.is_finite()) {
        return Err(invalid(format!("grid value {v} is not finite")));
    }
    if let Some(w) = grid.values.windows(2).find(|w| w[0] >= w[1]) {
        return Err(invalid(format!(
            "grid values must be strictly increasing, found {} before {}",
            w[0], w[1]
        )));
    }
    if !(grid.step.is_finite() && grid.step > 0.0) {
        return Err(invalid(format!(
            "grid step must be positive and finite, got {}",
            grid.step
        )));
    }
    Ok(())
}

/// The generic grid quantiser of spec 4.2, shared by mountain car and acrobot.
#[derive(Debug, Clone, PartialEq)]
struct GridQuantiser {
    grids: Vec<StateGrid>,
}

impl GridQuantiser {
    /// Validates `grids` for environment `env` with `dims` state dimensions.
    fn new(env: &'static str, dims: usize, grids: &[StateGrid]) -> Result<Self, EnvError> {
        check_dims(env, dims, grids)?;
        for (dim, grid) in grids.iter().enumerate() {
            check_grid(env, dim, grid)?;
        }
        Ok(Self {
            grids: grids.to_vec(),
        })
    }

    /// The grid rule of every state dimension (spec 4.2), as data.
    fn rules(&self) -> Vec<AxisRule> {
        self.grids.iter().cloned().map(AxisRule::Grid).collect()
    }

    /// Quantises every state dimension (spec 4.2).
    fn quantise(&self, state: &[f64], out: &mut [f64]) {
        assert_eq!(state.len(), self.grids.len(), "state has the wrong length");
        assert_eq!(out.len(), self.grids.len(), "output has the wrong length");
        for ((o, &v), grid) in out.iter_mut().zip(state).zip(&self.grids) {
            *o = quantise_on_grid(v, grid);
        }
    }
}

/// Spec 4.2: i = round((v + |G[0]|)/ε), rounding half away from zero
/// (`f64::round`, like C's `round`), clamped to [0, len-1]; the value is G[i].
///
/// The clamp is done in f64 before converting to an index, so huge values
/// cannot overflow; a NaN observation maps to G[0].
fn quantise_on_grid(v: f64, grid: &StateGrid) -> f64 {
    let values = &grid.values;
    let last = values.len() - 1;
    let r = ((v + values[0].abs()) / grid.step).round();
    let i = if r >= last as f64 {
        last
    } else if r > 0.0 {
        // 0 < r < last and r is integral, so the cast is exact.
        r as usize
    } else {
        0
    };
    values[i]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` grids of two terms: what every model of spec 4 and Pong accepts.
    pub(super) fn grids(n: usize) -> Vec<StateGrid> {
        vec![
            StateGrid {
                values: vec![-1.0, 1.0],
                step: 2.0,
            };
            n
        ]
    }

    #[test]
    fn names_are_the_registry_names() {
        assert_eq!(
            NAMES,
            &[
                "cartpole",
                "mountaincar",
                "acrobot",
                "pong",
                "CartPole-v1",
                "MountainCar-v0",
                "Acrobot-v1",
                "MountainCarContinuous-v0"
            ]
        );
        for name in NAMES {
            assert_eq!(shape(name).map(|s| s.name), Some(*name));
        }
        for (name, dims) in [
            ("cartpole", 4),
            ("mountaincar", 2),
            ("acrobot", 4),
            ("pong", 4),
        ] {
            let env = by_name(name, &grids(dims)).unwrap();
            assert_eq!(env.name(), name);
            assert_eq!(env.state_dims(), dims);
            assert_eq!(env.start().len(), dims);
        }
    }

    #[test]
    fn env_unknown_name_lists_known_names_and_suggests() {
        let err = by_name("cart-pole", &grids(4)).unwrap_err();
        assert_eq!(
            err,
            EnvError::UnknownName {
                name: "cart-pole".to_owned(),
                suggestion: Some("cartpole"),
            }
        );
        assert_eq!(
            err.to_string(),
            "unknown environment `cart-pole`; known environments: \
             cartpole, mountaincar, acrobot, pong, CartPole-v1, MountainCar-v0, Acrobot-v1, \
             MountainCarContinuous-v0 (did you mean `cartpole`?)"
        );
        let err = by_name("MountainCar", &grids(2)).unwrap_err();
        assert!(err.to_string().ends_with("(did you mean `mountaincar`?)"));
        let err = by_name("acrobat", &grids(4)).unwrap_err();
        assert!(err.to_string().ends_with("(did you mean `acrobot`?)"));
        let err = by_name("pendulum", &grids(1)).unwrap_err();
        assert_eq!(
            err.to_string(),
            "unknown environment `pendulum`; known environments: \
             cartpole, mountaincar, acrobot, pong, CartPole-v1, MountainCar-v0, Acrobot-v1, \
             MountainCarContinuous-v0"
        );
    }

    #[test]
    fn env_wrong_dimension_count_is_an_error() {
        let err = by_name("cartpole", &grids(3)).unwrap_err();
        assert_eq!(
            err.to_string(),
            "environment `cartpole` has 4 state dimensions, the rule-base has 3"
        );
        let err = by_name("mountaincar", &grids(4)).unwrap_err();
        assert_eq!(
            err,
            EnvError::DimensionMismatch {
                env: "mountaincar",
                expected: 2,
                found: 4,
            }
        );
        let err = by_name("acrobot", &grids(2)).unwrap_err();
        assert_eq!(
            err.to_string(),
            "environment `acrobot` has 4 state dimensions, the rule-base has 2"
        );
    }

    #[test]
    fn env_check_fit_checks_dimensions_and_action_range() {
        assert_eq!(check_fit("cartpole", 4, &[-1.0, 0.0, 1.0]), Ok(()));
        let err = check_fit("cartpole", 3, &[0.0]).unwrap_err();
        assert!(err.hint().unwrap().contains("x, xd, θ, θd"), "{err:?}");
        let err = check_fit("acrobot", 4, &[-1.0, 0.0, 2.0]).unwrap_err();
        assert_eq!(
            err.to_string(),
            "environment `acrobot` takes action values in [-1, 1], the rule-base has 2"
        );
        assert!(matches!(
            err,
            EnvError::ActionOutOfRange { index: Some(2), .. }
        ));
        assert!(check_fit("mountaincar", 2, &[f64::NAN]).is_err());
        assert!(matches!(
            check_fit("pendulum", 1, &[]),
            Err(EnvError::UnknownName { .. })
        ));
    }

    #[test]
    fn env_invalid_grids_are_errors() {
        let bad = |values: Vec<f64>, step: f64| {
            let mut g = grids(2);
            g[1] = StateGrid { values, step };
            by_name("mountaincar", &g).unwrap_err().to_string()
        };
        assert_eq!(
            bad(vec![], 1.0),
            "environment `mountaincar`, state dimension 1 (0-based): the grid has no values"
        );
        assert!(bad(vec![0.0, f64::NAN], 1.0).contains("grid value NaN is not finite"));
        assert!(bad(vec![1.0, 0.0], 1.0).contains("strictly increasing, found 1 before 0"));
        assert!(bad(vec![0.0, 0.0], 1.0).contains("strictly increasing"));
        assert!(bad(vec![0.0, 1.0], 0.0).contains("positive and finite, got 0"));
        assert!(bad(vec![0.0, 1.0], f64::INFINITY).contains("positive and finite, got inf"));
        // Cart-pole's quantisation does not use the grid values (spec 4.1).
        let mut g = grids(4);
        g[2].values.clear();
        assert!(by_name("cartpole", &g).is_ok());
    }

    #[test]
    fn env_generic_quantiser_rounds_half_away_and_clamps() {
        let g = StateGrid {
            values: vec![0.0, 1.0, 2.0],
            step: 1.0,
        };
        assert_eq!(quantise_on_grid(0.5, &g), 1.0);
        assert_eq!(quantise_on_grid(0.49, &g), 0.0);
        assert_eq!(quantise_on_grid(1.5, &g), 2.0);
        assert_eq!(quantise_on_grid(-0.5, &g), 0.0);
        assert_eq!(quantise_on_grid(-1e300, &g), 0.0);
        assert_eq!(quantise_on_grid(1e300, &g), 2.0);
        assert_eq!(quantise_on_grid(f64::INFINITY, &g), 2.0);
        assert_eq!(quantise_on_grid(f64::NAN, &g), 0.0);
        // The offset is |G[0]|, not -G[0]: a positive first value shifts up.
        let g = StateGrid {
            values: vec![1.0, 2.0, 3.0],
            step: 1.0,
        };
        assert_eq!(quantise_on_grid(0.0, &g), 2.0);
    }
}
