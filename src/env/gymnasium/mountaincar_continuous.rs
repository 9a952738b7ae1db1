//! Gymnasium's `MountainCarContinuous-v0` (docs/gymnasium.md 3.4).
//!
//! State (position, velocity); the action is the force, a float32 in [−1, 1] (Gymnasium's
//! `Box(-1, 1, (1,), float32)`). One step, as Gymnasium documents it:
//!
//! ```text
//! velocity ← clip(velocity + (force·0.0015 − 0.0025·cos(3·position)), −0.07, 0.07)
//! position ← clip(position + velocity, −1.2, 0.6)
//! velocity ← 0 if position = −1.2 and velocity < 0      (the left wall is inelastic)
//! ```
//!
//! The episode terminates when position ≥ 0.45 and velocity ≥ 0. Reward −0.1·force² every
//! step, plus 100 on the terminating one. Start: position uniform in [−0.6, −0.4), velocity 0.
//!
//! **Precision.** Gymnasium's state of this task is float64 at the reset and float32 after
//! every step, and numpy computes with a float32 operand in float32 even where the other is a
//! Python float (numpy's promotion rules, NEP 50). Checked against the recorded trajectories
//! (docs/gymnasium.md 3.4), one step is:
//!
//! - `force·0.0015` in float32 (the power rounded to float32), and minus the gravity term
//!   `0.0025·cos(3·position)` (float64, then rounded to float32) in float32;
//! - `3·position`, the velocity and position updates, the clips and the comparisons in the
//!   state's precision: float64 on an episode's first step, float32 on every later one;
//! - the new state rounded to float32; the reward `(100 or 0) − (force²)·0.1` in float64.
//!
//! Whether the state is already float32 is the per-episode bookkeeping of a snapshot
//! ([`Dynamics::memory`]). `cos` is correctly rounded (`core-math`) unless another [`Libm`]
//! is chosen.

use std::marker::PhantomData;

use super::seeding::Generator;
use super::{CoreMath, Dynamics, Libm, Space, clip, to_f32};

const POWER: f64 = 0.0015;
const GRAVITY: f64 = 0.0025;
const MIN_POSITION: f64 = -1.2;
const MAX_POSITION: f64 = 0.6;
const MAX_SPEED: f64 = 0.07;
const GOAL_POSITION: f64 = 0.45;
const GOAL_REWARD: f64 = 100.0;
const ACTION_COST: f64 = 0.1;
const START_LOW: f64 = -0.6;
const START_HIGH: f64 = -0.4;

/// `MountainCarContinuous-v0`'s dynamics with the functions of `T`;
/// [`MountainCarContinuousV0`](super::MountainCarContinuousV0) adds the 999-step limit.
#[derive(Debug, Clone, Default)]
pub struct MountainCarContinuous<T: Libm = CoreMath> {
    /// Whether the state is float32 yet (it is after the first step of an episode).
    narrow: bool,
    trig: PhantomData<T>,
}

impl<T: Libm> Dynamics for MountainCarContinuous<T> {
    const ID: &'static str = "MountainCarContinuous-v0";
    const MAX_EPISODE_STEPS: u32 = 999;
    const SPACE: Space = Space::Box {
        low: -1.0,
        high: 1.0,
    };
    type Action = f32;
    type State = [f64; 2];
    type Obs = [f32; 2];

    fn start(&mut self, rng: &mut Generator) -> [f64; 2] {
        self.narrow = false;
        [rng.uniform(START_LOW, START_HIGH), 0.0]
    }

    fn step(&mut self, state: &[f64; 2], force: f32) -> ([f64; 2], f64, bool) {
        // float32 · float32, as numpy multiplies a float32 force by a Python float.
        let push = force * POWER as f32;
        let (next, terminated) = if self.narrow {
            narrow_step::<T>(state, push)
        } else {
            wide_step::<T>(state, push)
        };
        self.narrow = true;
        let force = f64::from(force);
        let base = if terminated { GOAL_REWARD } else { 0.0 };
        // force² is exact in float64 for a float32 force.
        (next, base - force * force * ACTION_COST, terminated)
    }

    fn observe(state: &[f64; 2]) -> [f32; 2] {
        to_f32(*state)
    }

    fn memory(&self) -> f64 {
        f64::from(u8::from(self.narrow))
    }

    fn set_memory(&mut self, memory: f64) -> bool {
        let valid = memory == 0.0 || memory == 1.0;
        if valid {
            self.narrow = memory == 1.0;
        }
        valid
    }
}

/// The velocity change `push − 0.0025·cos(3x)` in float32, the gravity term from float64
/// (`three_x` is 3·position in the state's precision).
fn acceleration<T: Libm>(push: f32, three_x: f64) -> f32 {
    push - (GRAVITY * T::cos(three_x)) as f32
}

/// A step from a float64 state (an episode's first): the updates in float64, the result
/// rounded to float32.
fn wide_step<T: Libm>(state: &[f64; 2], push: f32) -> ([f64; 2], bool) {
    let [position, velocity] = *state;
    let accel = f64::from(acceleration::<T>(push, 3.0 * position));
    let velocity = clip(velocity + accel, -MAX_SPEED, MAX_SPEED);
    let position = clip(position + velocity, MIN_POSITION, MAX_POSITION);
    let velocity = if position == MIN_POSITION && velocity < 0.0 {
        0.0
    } else {
        velocity
    };
    let terminated = position >= GOAL_POSITION && velocity >= 0.0;
    let narrow = to_f32([position, velocity]).map(f64::from);
    (narrow, terminated)
}

/// A step from a float32 state: every update, clip and comparison in float32 (the bounds
/// rounded to float32, as numpy compares a float32 with a Python float).
fn narrow_step<T: Libm>(state: &[f64; 2], push: f32) -> ([f64; 2], bool) {
    // The state holds float32 values: the casts are exact.
    let [position, velocity] = to_f32(*state);
    let accel = acceleration::<T>(push, f64::from(3.0 * position));
    let velocity = clip32(velocity + accel, -MAX_SPEED as f32, MAX_SPEED as f32);
    let low = MIN_POSITION as f32;
    let position = clip32(position + velocity, low, MAX_POSITION as f32);
    let velocity = if position == low && velocity < 0.0 {
        0.0
    } else {
        velocity
    };
    let terminated = position >= GOAL_POSITION as f32 && velocity >= 0.0;
    ([f64::from(position), f64::from(velocity)], terminated)
}

/// `min(max(v, low), high)` in float32.
fn clip32(v: f32, low: f32, high: f32) -> f32 {
    v.max(low).min(high)
}

#[cfg(test)]
mod tests {
    use super::super::{Gym, MountainCarContinuousV0};
    use super::*;

    /// The first step computes in float64 and rounds the state to float32; a force's cost is
    /// 0.1·force², and refused forces leave the episode as it was.
    #[test]
    fn the_first_step_is_float64_and_every_state_after_it_float32() {
        let mut env = MountainCarContinuousV0::new();
        env.reset(Some(0));
        let start = env.state().unwrap().to_vec();
        assert_ne!(f64::from(start[0] as f32), start[0], "a float64 start");
        let t = env.step(0.5).unwrap();
        assert_eq!(t.reward, -(0.5 * 0.5 * 0.1));
        for &v in env.state().unwrap() {
            assert_eq!(f64::from(v as f32), v);
        }
        assert_eq!(t.obs.map(f64::from).as_slice(), env.state().unwrap());
        for bad in [1.5, f32::NAN, -1.0000001] {
            assert!(env.step(bad).is_err(), "{bad}");
        }
        assert_eq!(env.elapsed_steps(), 1);
        let mut copy: Gym<MountainCarContinuous> = env.clone();
        assert_eq!(copy.step(-1.0).unwrap(), env.step(-1.0).unwrap());
    }
}
