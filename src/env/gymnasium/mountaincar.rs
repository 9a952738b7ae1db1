//! Gymnasium's `MountainCar-v0` (docs/gymnasium.md 3.2).
//!
//! State (position, velocity); actions 0, 1, 2 accelerate left, not at all, right. One step,
//! as Gymnasium documents it:
//!
//! ```text
//! velocity ← clip(velocity + (action − 1)·0.001 + cos(3·position)·(−0.0025), −0.07, 0.07)
//! position ← clip(position + velocity, −1.2, 0.6)
//! velocity ← 0 if position = −1.2 and velocity < 0      (the left wall is inelastic)
//! ```
//!
//! The episode terminates when position ≥ 0.5 and velocity ≥ 0. Reward −1 every step.
//! Start: position uniform in [−0.6, −0.4), velocity 0. f64 arithmetic in the order written;
//! `cos` is correctly rounded (`core-math`) unless another [`Libm`] is chosen.

use std::marker::PhantomData;

use super::seeding::Generator;
use super::{CoreMath, Dynamics, Libm, Space, clip, to_f32};

const FORCE: f64 = 0.001;
const GRAVITY: f64 = 0.0025;
const MIN_POSITION: f64 = -1.2;
const MAX_POSITION: f64 = 0.6;
const MAX_SPEED: f64 = 0.07;
const GOAL_POSITION: f64 = 0.5;
const GOAL_VELOCITY: f64 = 0.0;
const START_LOW: f64 = -0.6;
const START_HIGH: f64 = -0.4;

/// `MountainCar-v0`'s dynamics with the functions of `T`; [`MountainCarV0`](super::MountainCarV0)
/// adds the 200-step limit.
#[derive(Debug, Clone, Default)]
pub struct MountainCar<T: Libm = CoreMath>(PhantomData<T>);

impl<T: Libm> Dynamics for MountainCar<T> {
    const ID: &'static str = "MountainCar-v0";
    const MAX_EPISODE_STEPS: u32 = 200;
    const SPACE: Space = Space::Discrete(3);
    type Action = usize;
    type State = [f64; 2];
    type Obs = [f32; 2];

    fn start(&mut self, rng: &mut Generator) -> [f64; 2] {
        [rng.uniform(START_LOW, START_HIGH), 0.0]
    }

    fn step(&mut self, state: &[f64; 2], action: usize) -> ([f64; 2], f64, bool) {
        let [position, velocity] = *state;
        // `action` is 0, 1 or 2, so the push is exactly −0.001, 0 or 0.001.
        let push = (action as f64 - 1.0) * FORCE;
        let velocity = clip(
            velocity + (push + T::cos(3.0 * position) * (-GRAVITY)),
            -MAX_SPEED,
            MAX_SPEED,
        );
        let position = clip(position + velocity, MIN_POSITION, MAX_POSITION);
        let velocity = if position == MIN_POSITION && velocity < 0.0 {
            0.0
        } else {
            velocity
        };
        let terminated = position >= GOAL_POSITION && velocity >= GOAL_VELOCITY;
        ([position, velocity], -1.0, terminated)
    }

    fn observe(state: &[f64; 2]) -> [f32; 2] {
        to_f32(*state)
    }
}
