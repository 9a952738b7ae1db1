//! The running side of an environment: a [`Session`] is what an episode drives, Gymnasium's
//! interface (`reset(seed)`, then `step(action)` until `terminated` or `truncated`).
//!
//! Three kinds of environment sit behind it:
//! - **models**: a pure [`Environment`](super::Environment) (the paper's benchmarks, Pong)
//!   wrapped in a [`ModelSession`](super::ModelSession), which holds the state and can be restored to any earlier
//!   snapshot (reduction by replay resumes episodes there);
//! - **presets**: the Gymnasium-exact built-ins, which keep their own seeded generator;
//! - **processes**: an environment in another program, spoken to over JSON Lines
//!   (README "Environment protocol"); they cannot be restored.
//!
//! A session is used by one thread at a time; callers running episodes in parallel open one
//! session each ([`crate::learn::Problem::open`]).

use std::fmt;

use std::sync::Arc;

use super::EnvError;

/// What one step of a [`Session`] reports besides the new observation (Gymnasium's
/// `step` return without `info`).
///
/// ```
/// use friq::env::{Session, StepOutcome};
///
/// let mut session = friq::env::builtin("CartPole-v1")
///     .unwrap()
///     .session()
///     .expect("a preset");
/// let mut obs = [0.0; 4];
/// session.reset(Some(0), &mut obs)?;
/// let StepOutcome {
///     reward,
///     terminated,
///     truncated,
/// } = session.step(1.0, &mut obs)?;
/// assert_eq!((reward, terminated, truncated), (1.0, false, false));
/// # Ok::<(), friq::env::EnvError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutcome {
    /// The reward of the step.
    pub reward: f64,
    /// The task ended (success or failure): in `compat = clean` nothing is bootstrapped
    /// beyond this step.
    pub terminated: bool,
    /// A time limit ended the episode; the task itself did not end.
    pub truncated: bool,
}

/// A running environment (see the module docs).
///
/// Errors are the environment's: a process that died, hung or sent nonsense. The caller adds
/// the episode and the step.
///
/// ```
/// use friq::env::{EnvError, Session, StepOutcome};
///
/// /// A walk along a line from 0 to the goal at 1.
/// #[derive(Debug, Default)]
/// struct Walk(f64);
///
/// impl Session for Walk {
///     fn observation_dims(&self) -> usize {
///         1
///     }
///     fn reset(&mut self, _seed: Option<u64>, obs: &mut [f64]) -> Result<(), EnvError> {
///         (self.0, obs[0]) = (0.0, 0.0);
///         Ok(())
///     }
///     fn step(&mut self, action: f64, obs: &mut [f64]) -> Result<StepOutcome, EnvError> {
///         self.0 += 0.25 * action;
///         obs[0] = self.0;
///         Ok(StepOutcome {
///             reward: -1.0,
///             terminated: self.0 >= 1.0,
///             truncated: false,
///         })
///     }
/// }
///
/// let mut walk = Walk::default();
/// let mut obs = [0.0];
/// walk.reset(None, &mut obs)?;
/// let mut steps = 1;
/// while !walk.step(1.0, &mut obs)?.terminated {
///     steps += 1;
/// }
/// assert_eq!((steps, obs[0]), (4, 1.0));
/// # Ok::<(), EnvError>(())
/// ```
pub trait Session: Send + fmt::Debug {
    /// The number of observation values: the rule-base's state dimensions.
    fn observation_dims(&self) -> usize;

    /// Starts an episode and writes its first observation into `obs`. A `seed` makes the start
    /// reproducible: the same seed gives the same start; `None` asks for the environment's
    /// default start.
    ///
    /// # Errors
    /// The environment failed or replied with something that is not an observation.
    fn reset(&mut self, seed: Option<u64>, obs: &mut [f64]) -> Result<(), EnvError>;

    /// Takes the action value `action` (a value of the rule-base's action grid) and writes the
    /// next observation into `obs`.
    ///
    /// # Errors
    /// The environment failed or replied with something that is not a step.
    fn step(&mut self, action: f64, obs: &mut [f64]) -> Result<StepOutcome, EnvError>;

    /// The success threshold on the mean reward per episode the environment declares
    /// (Gymnasium's `reward_threshold`), if any: a run is "solved" when the mean reward over
    /// its judged episodes is at least this.
    fn reward_threshold(&self) -> Option<f64> {
        None
    }

    /// The full internal state, when the environment shares it (shown in traces).
    fn state(&self) -> Option<&[f64]> {
        None
    }

    /// Writes everything needed to [`restore`](Session::restore) the session to where it is
    /// now into `out` (replaced), and says whether the session can be restored at all.
    fn snapshot(&self, out: &mut Vec<f64>) -> bool {
        out.clear();
        false
    }

    /// Returns the session to a state written by [`snapshot`](Session::snapshot); `false` when
    /// it cannot (then nothing changed).
    fn restore(&mut self, _snapshot: &[f64]) -> bool {
        false
    }
}

/// Opens sessions of an environment friq does not know by name (e.g. a Python object): one
/// per thread that runs episodes (`workflow::Runner::sessions`).
///
/// ```
/// use friq::env::{Session, SessionFactory};
/// use friq::workflow::{EvaluateOptions, Runner};
/// use std::sync::Arc;
///
/// // Gymnasium's CartPole-v1 as friq has it built in, one session per thread.
/// let sessions: SessionFactory = Arc::new(|| {
///     Ok(friq::env::builtin("CartPole-v1")
///         .unwrap()
///         .session()
///         .unwrap() as Box<dyn Session>)
/// });
/// let rb = friq::load("rulebases/gym-cartpole-v1.frb".as_ref())?;
/// let evaluation = Runner::new()
///     .sessions(sessions)
///     .evaluate(&rb, &EvaluateOptions::new(2)?)?;
/// assert_eq!(evaluation.episodes, 2);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub type SessionFactory = Arc<dyn Fn() -> Result<Box<dyn Session>, crate::Error> + Send + Sync>;
