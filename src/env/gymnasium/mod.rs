//! Gymnasium-exact classic-control presets: `CartPole-v1`, `MountainCar-v0`, `Acrobot-v1` and
//! `MountainCarContinuous-v0` (docs/gymnasium.md).
//!
//! Each preset reproduces Gymnasium 1.4.0's environment as `gymnasium.make(ID)` returns it:
//! the same start state for `reset(seed=S)` bit for bit (through numpy's seeding, see
//! [`seeding`]), the same dynamics, rewards and `terminated`, truncation at the registered
//! `max_episode_steps`, observations as float32 values, discrete actions by index and a
//! continuous action as its float32 force. The
//! tests check them against trajectories recorded from Gymnasium itself
//! (`tests/fixtures/gymnasium/`, `dev/record_gymnasium.py`); docs/gymnasium.md 4 lists the
//! places where the platform's floating point lets results differ, and by how much.
//!
//! The interface is Gymnasium's: [`Gym::reset`] with an optional seed, [`Gym::step`] with an
//! action (an index, or a force) giving the observation, reward, `terminated` and `truncated`.
//! Every preset is also a [`Session`](super::Session) (module [`session`](mod@session)): a rule
//! file names it by its id (`environment CartPole-v1`) and its action terms are the action
//! indices, or the forces themselves.
//!
//! [`bridge_argv`] runs Gymnasium itself instead, any task, through the Python bridge
//! `bridges/gymnasium_env.py` (`environment gymnasium "ID"`, README "Gymnasium").

use std::fmt;

use crate::{Error, ErrorKind};

pub(crate) mod acrobot;
pub(crate) mod cartpole;
pub(crate) mod mountaincar;
pub(crate) mod mountaincar_continuous;
pub mod seeding;
pub(crate) mod session;

pub use acrobot::Acrobot;
pub use cartpole::CartPole;
pub use mountaincar::MountainCar;
pub use mountaincar_continuous::MountainCarContinuous;
use seeding::Generator;

/// The Gymnasium ids of the presets, in the order of the registry ([`super::builtins`]).
pub const IDS: &[&str] = &super::builtin::preset_ids();

/// The actions a task takes: Gymnasium's action space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Space {
    /// `Discrete(n)`: the action indices `0..n`.
    Discrete(usize),
    /// A one-dimensional float32 `Box(low, high)`: the action is the value itself (a force).
    Box {
        /// The smallest value.
        low: f32,
        /// The largest value.
        high: f32,
    },
}

impl Space {
    /// The refusal of an action value the space does not hold, for a running session (no
    /// action term to point at).
    fn refuse(self, env: &'static str, value: f64) -> super::EnvError {
        match self {
            Space::Discrete(n) => super::EnvError::NotAnActionIndex {
                env,
                index: None,
                value,
                last: n - 1,
            },
            Space::Box { low, high } => super::EnvError::ActionOutOfRange {
                env,
                index: None,
                value,
                min: f64::from(low),
                max: f64::from(high),
            },
        }
    }
}

/// An action as a task's [`Dynamics::step`] takes it: an index (`usize`) of a `Discrete`
/// space, a force (`f32`) of a `Box`.
pub trait Action: Copy + fmt::Debug + Send + 'static {
    /// The action `value` (a rule-base's action term, a protocol's number) stands for in
    /// `space`, `None` when the space holds no such action: the index `i` when `value` is
    /// exactly an integer below n ([`action_index`]); a value in `[low, high]` rounded to
    /// float32, as Gymnasium's `Box` holds it.
    fn from_value(value: f64, space: Space) -> Option<Self>;
    /// Whether `space` holds the action ([`Gym::step`] refuses the others).
    fn within(self, space: Space) -> bool;
}

impl Action for usize {
    fn from_value(value: f64, space: Space) -> Option<usize> {
        match space {
            Space::Discrete(n) => action_index(value, n),
            Space::Box { .. } => None,
        }
    }

    fn within(self, space: Space) -> bool {
        matches!(space, Space::Discrete(n) if self < n)
    }
}

impl Action for f32 {
    fn from_value(value: f64, space: Space) -> Option<f32> {
        // Rounded to nearest, ties to even, as numpy's float32 cast; `within` refuses NaN.
        Some(value as f32).filter(|a| a.within(space))
    }

    fn within(self, space: Space) -> bool {
        matches!(space, Space::Box { low, high } if (low..=high).contains(&self))
    }
}

/// The action space of the preset `id`, `None` when `id` is not a preset.
pub fn space(id: &str) -> Option<Space> {
    super::builtin(id)?.space()
}

/// The action index an action value stands for: `Some(i)` when the value is exactly the
/// integer `i` below `count` (`-0` is 0), `None` for anything else (a fraction, a negative
/// number, NaN, an index out of range).
pub fn action_index(value: f64, count: usize) -> Option<usize> {
    // `count` is a handful of actions, far below 2^53: the comparison is exact.
    let integral = value.fract() == 0.0 && value >= 0.0 && value < count as f64;
    // An integral value in [0, count) converts exactly.
    integral.then_some(value as usize)
}

/// The preset `id` as a fresh session (not yet reset, docs/gymnasium.md 1), `None` when `id`
/// is not one of [`IDS`]: [`Builtin::session`](super::Builtin::session). The presets compute
/// with correctly rounded functions ([`CoreMath`]).
pub fn session(id: &str) -> Option<Box<dyn super::Session>> {
    super::builtin(id)?.session()
}

/// The source of the Gymnasium bridge (`bridges/gymnasium_env.py`), built into the binary so
/// `environment gymnasium "ID"` works from any directory.
pub const BRIDGE_SOURCE: &str = include_str!("../../../bridges/gymnasium_env.py");

/// The environment variable naming the Python interpreter (with gymnasium installed) that
/// runs the bridge; `python3` when it is not set.
pub const PYTHON_VAR: &str = "FRIQ_PYTHON";

/// The command line of the Gymnasium bridge for the task `id` (`environment gymnasium "ID"`):
/// `[python, "-c", BRIDGE_SOURCE, id]`, with `python` from [`PYTHON_VAR`] or `python3`.
/// The bridge speaks friq's process protocol (README "Environment protocol").
pub fn bridge_argv(id: &str) -> Vec<String> {
    vec![
        python(),
        "-c".to_owned(),
        BRIDGE_SOURCE.to_owned(),
        id.to_owned(),
    ]
}

/// The Python interpreter for Gymnasium: [`PYTHON_VAR`] when set and not empty, else
/// `python3`.
pub fn python() -> String {
    std::env::var(PYTHON_VAR)
        .ok()
        .filter(|p| !p.is_empty())
        .unwrap_or_else(|| "python3".to_owned())
}

/// The seed of an environment's generator before its first seeded reset.
///
/// Gymnasium draws fresh OS entropy there; friq never uses hidden entropy, so a `reset(None)`
/// of a never-seeded environment starts as `reset(Some(0))` does.
pub const DEFAULT_SEED: u64 = 0;

/// One classic-control task: its start distribution, dynamics and observation, without the
/// time limit (which [`Gym`] adds, as Gymnasium's `TimeLimit` wrapper does).
pub trait Dynamics: Clone + fmt::Debug + Default + Send {
    /// The Gymnasium id, e.g. `CartPole-v1`.
    const ID: &'static str;
    /// The registered `max_episode_steps`: the step at which `truncated` becomes true.
    const MAX_EPISODE_STEPS: u32;
    /// The actions it takes (Gymnasium's `action_space`).
    const SPACE: Space;
    /// What [`step`](Dynamics::step) takes: an index, or a force.
    type Action: Action;
    /// The internal state (Gymnasium's `env.unwrapped.state`), as float64 values.
    type State: Copy + fmt::Debug + Default + Send + AsRef<[f64]> + AsMut<[f64]>;
    /// The observation, as the float32 values Gymnasium returns.
    type Obs: Copy + fmt::Debug + Default + AsRef<[f32]>;

    /// Draws the start state from `rng`, as Gymnasium's `reset` does after seeding, and
    /// clears any per-episode bookkeeping.
    fn start(&mut self, rng: &mut Generator) -> Self::State;

    /// One step from `state` under `action` (already checked to be in
    /// [`SPACE`](Dynamics::SPACE)): the successor state, the reward and `terminated`.
    fn step(&mut self, state: &Self::State, action: Self::Action) -> (Self::State, f64, bool);

    /// The observation of `state`.
    fn observe(state: &Self::State) -> Self::Obs;

    /// The per-episode bookkeeping beyond the state, as one number for a snapshot
    /// (of the preset's session): 0 when there is none.
    fn memory(&self) -> f64 {
        0.0
    }

    /// Sets the bookkeeping from a number [`memory`](Dynamics::memory) gave; `false` (and
    /// nothing changed) for a number it cannot have given.
    fn set_memory(&mut self, memory: f64) -> bool {
        memory == 0.0
    }
}

/// What [`Gym::step`] returns: Gymnasium's `(obs, reward, terminated, truncated)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transition<O> {
    /// The observation after the step.
    pub obs: O,
    /// The reward of the step.
    pub reward: f64,
    /// The task ended (failure or goal): Gymnasium's `terminated`.
    pub terminated: bool,
    /// The time limit was reached: Gymnasium's `truncated`.
    pub truncated: bool,
}

/// A preset as `gymnasium.make(D::ID)` gives it: the task's dynamics, its seeded generator
/// (Gymnasium's `np_random`) and the `TimeLimit` step counter.
#[derive(Debug, Clone)]
pub struct Gym<D: Dynamics> {
    dynamics: D,
    np_random: Generator,
    state: Option<D::State>,
    elapsed_steps: u32,
}

/// Gymnasium's `CartPole-v1`.
pub type CartPoleV1 = Gym<CartPole>;
/// Gymnasium's `MountainCar-v0`.
pub type MountainCarV0 = Gym<MountainCar>;
/// Gymnasium's `Acrobot-v1`.
pub type AcrobotV1 = Gym<Acrobot>;
/// Gymnasium's `MountainCarContinuous-v0`.
pub type MountainCarContinuousV0 = Gym<MountainCarContinuous>;

impl<D: Dynamics> Default for Gym<D> {
    fn default() -> Self {
        Gym::new()
    }
}

impl<D: Dynamics> Gym<D> {
    /// A fresh environment: not yet reset, its generator seeded with [`DEFAULT_SEED`].
    pub fn new() -> Self {
        Gym {
            dynamics: D::default(),
            np_random: seeding::np_random(DEFAULT_SEED),
            state: None,
            elapsed_steps: 0,
        }
    }

    /// The Gymnasium id.
    pub fn id(&self) -> &'static str {
        D::ID
    }

    /// The actions it takes.
    pub fn space(&self) -> Space {
        D::SPACE
    }

    /// The registered `max_episode_steps`.
    pub fn max_episode_steps(&self) -> u32 {
        D::MAX_EPISODE_STEPS
    }

    /// The environment's generator (Gymnasium's `env.np_random`).
    pub fn np_random(&self) -> &Generator {
        &self.np_random
    }

    /// Gymnasium's `reset(seed=seed)`: with a seed, the generator is replaced by
    /// `np_random(seed)`; without, the current generator goes on. Draws the start state and
    /// returns its observation. O(1).
    pub fn reset(&mut self, seed: Option<u64>) -> D::Obs {
        if let Some(seed) = seed {
            self.np_random = seeding::np_random(seed);
        }
        let state = self.dynamics.start(&mut self.np_random);
        self.state = Some(state);
        self.elapsed_steps = 0;
        D::observe(&state)
    }

    /// Gymnasium's `step(action)`. As in Gymnasium, stepping on after the end of an
    /// episode is allowed: the dynamics go on and `truncated` stays true past the limit.
    /// O(1), no allocation.
    ///
    /// # Errors
    /// [`ErrorKind::Missing`] before the first [`reset`](Gym::reset) (Gymnasium's
    /// `ResetNeeded`); [`ErrorKind::InvalidValue`] for an action the [`space`](Gym::space)
    /// does not hold (an index not below n; a force outside the `Box`, or NaN: Gymnasium
    /// would clip it, friq refuses it, as the bridge does).
    pub fn step(&mut self, action: D::Action) -> Result<Transition<D::Obs>, Error> {
        let Some(state) = self.state else {
            return Err(Error::new(
                ErrorKind::Missing,
                format!("`{}`: `step` called before `reset`", D::ID),
            )
            .hint("call `reset` once before the first `step`"));
        };
        if !action.within(D::SPACE) {
            let takes = match D::SPACE {
                Space::Discrete(n) => format!("has actions 0 to {}", n - 1),
                Space::Box { low, high } => format!("takes forces from {low} to {high}"),
            };
            return Err(Error::new(
                ErrorKind::InvalidValue,
                format!("`{}` {takes}, got action {action:?}", D::ID),
            ));
        }
        Ok(self.advance(&state, action))
    }

    /// One step from `state` (the current one) under a checked action. O(1).
    fn advance(&mut self, state: &D::State, action: D::Action) -> Transition<D::Obs> {
        let (next, reward, terminated) = self.dynamics.step(state, action);
        self.state = Some(next);
        self.elapsed_steps = self.elapsed_steps.saturating_add(1);
        Transition {
            obs: D::observe(&next),
            reward,
            terminated,
            truncated: self.elapsed_steps >= D::MAX_EPISODE_STEPS,
        }
    }

    /// The internal state (Gymnasium's `env.unwrapped.state`), `None` before the first reset.
    pub fn state(&self) -> Option<&[f64]> {
        self.state.as_ref().map(AsRef::as_ref)
    }

    /// Steps taken since the last reset (the `TimeLimit` counter).
    pub fn elapsed_steps(&self) -> u32 {
        self.elapsed_steps
    }
}

/// The elementary functions a preset computes with (docs/gymnasium.md 4): `sin`, `cos` and
/// the square `x**2` of a numpy float64 scalar (which numpy computes with the C library's
/// `pow`, not as `x * x`).
pub trait Libm: Clone + Copy + fmt::Debug + Default + Send + Sync + 'static {
    /// The sine of `x`.
    fn sin(x: f64) -> f64;
    /// The cosine of `x`.
    fn cos(x: f64) -> f64;
    /// `x**2` on a numpy float64 scalar.
    fn square(x: f64) -> f64;
}

/// Correctly rounded functions: `sin`/`cos` from `core-math`, the square as `x * x`. The same
/// bits on every platform; the presets' default.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CoreMath;

impl Libm for CoreMath {
    fn sin(x: f64) -> f64 {
        core_math::sin(x)
    }
    fn cos(x: f64) -> f64 {
        core_math::cos(x)
    }
    fn square(x: f64) -> f64 {
        x * x
    }
}

/// The platform's C library (Rust's `f64::sin`, `f64::cos`, `f64::powf`), which Gymnasium's
/// `math` and numpy calls also reach. Results then depend on the platform; with glibc they
/// reproduce Gymnasium's recorded trajectories bit for bit (docs/gymnasium.md 4).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PlatformLibm;

impl Libm for PlatformLibm {
    fn sin(x: f64) -> f64 {
        x.sin()
    }
    fn cos(x: f64) -> f64 {
        x.cos()
    }
    fn square(x: f64) -> f64 {
        // The opaque exponent keeps the compiler from turning `pow(x, 2)` into `x * x`:
        // the point is the C library's `pow`, rounding errors included.
        x.powf(std::hint::black_box(2.0))
    }
}

/// `min(max(v, low), high)`: numpy's `clip` (MountainCar-v0) and Gymnasium's `bound`
/// (Acrobot-v1) alike.
fn clip(v: f64, low: f64, high: f64) -> f64 {
    v.max(low).min(high)
}

/// Rounds float64 values to the float32 values Gymnasium's `np.array(..., dtype=np.float32)`
/// gives (round to nearest, ties to even).
fn to_f32<const N: usize>(values: [f64; N]) -> [f32; N] {
    // `as f32` rounds to nearest, ties to even, as numpy's cast does.
    values.map(|v| v as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gym_step_before_reset_and_bad_action_are_errors() {
        let mut env = CartPoleV1::new();
        let err = env.step(0).unwrap_err();
        assert_eq!(err.kind(), ErrorKind::Missing);
        assert_eq!(err.message(), "`CartPole-v1`: `step` called before `reset`");
        env.reset(Some(1));
        let err = env.step(2).unwrap_err();
        assert_eq!(err.kind(), ErrorKind::InvalidValue);
        assert_eq!(
            err.message(),
            "`CartPole-v1` has actions 0 to 1, got action 2"
        );
        assert_eq!(env.elapsed_steps(), 0);
        assert!(env.step(1).is_ok());
        assert_eq!(env.elapsed_steps(), 1);
    }

    #[test]
    fn gym_unseeded_reset_starts_like_the_default_seed() {
        let mut a = MountainCarV0::new();
        let mut b = MountainCarV0::new();
        assert_eq!(a.reset(None), b.reset(Some(DEFAULT_SEED)));
        // Later unseeded resets go on with the same generator.
        assert_eq!(a.reset(None), b.reset(None));
        assert_ne!(a.reset(None), b.reset(Some(DEFAULT_SEED)));
    }

    #[test]
    fn gym_truncates_at_the_registered_limit_and_steps_on() {
        let mut env = MountainCarV0::new();
        env.reset(Some(3));
        for t in 1..=201 {
            let tr = env.step(1).unwrap();
            assert!(!tr.terminated);
            assert_eq!(tr.truncated, t >= 200, "step {t}");
        }
        assert_eq!(
            IDS,
            &[
                "CartPole-v1",
                "MountainCar-v0",
                "Acrobot-v1",
                "MountainCarContinuous-v0"
            ]
        );
        assert_eq!(
            [
                CartPoleV1::new().max_episode_steps(),
                env.max_episode_steps(),
                AcrobotV1::new().max_episode_steps(),
                MountainCarContinuousV0::new().max_episode_steps()
            ],
            [500, 200, 500, 999]
        );
    }
}
