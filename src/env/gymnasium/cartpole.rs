//! Gymnasium's `CartPole-v1` (docs/gymnasium.md 3.1).
//!
//! State (x, ẋ, θ, θ̇); action 0 pushes left, 1 right, with a force of 10; explicit Euler
//! with τ = 0.02, each new value from the old ones (position from the old velocity, velocity
//! from the acceleration). Barto, Sutton and Anderson's equations as Gymnasium documents them:
//!
//! ```text
//! temp = (F + m_p·l·θ̇²·sin θ) / (m_c + m_p)
//! θ̈    = (g·sin θ − cos θ·temp) / (l·(4/3 − m_p·cos²θ / (m_c + m_p)))
//! ẍ    = temp − m_p·l·θ̈·cos θ / (m_c + m_p)
//! ```
//!
//! with g = 9.8, m_c = 1, m_p = 0.1, l = 0.5 (half the pole). The episode terminates when
//! |x| > 2.4 or |θ| > 12° (24π/360). Reward 1 for every step up to and including the
//! terminating one, 0 for steps after it. Start: each of the four numbers uniform in
//! [−0.05, 0.05). Products and quotients are evaluated left to right as written, in f64,
//! without fused multiply-add; `sin`/`cos` are correctly rounded (`core-math`) unless another
//! [`Libm`] is chosen.

use std::marker::PhantomData;

use super::seeding::Generator;
use super::{CoreMath, Dynamics, Libm, Space, to_f32};

const GRAVITY: f64 = 9.8;
const MASS_CART: f64 = 1.0;
const MASS_POLE: f64 = 0.1;
const TOTAL_MASS: f64 = MASS_POLE + MASS_CART;
/// Half the pole's length.
const LENGTH: f64 = 0.5;
const POLE_MASS_LENGTH: f64 = MASS_POLE * LENGTH;
const FORCE_MAG: f64 = 10.0;
const TAU: f64 = 0.02;
/// 12° in radians, computed as Gymnasium's `12 * 2 * math.pi / 360`.
const THETA_THRESHOLD: f64 = 12.0 * 2.0 * std::f64::consts::PI / 360.0;
const X_THRESHOLD: f64 = 2.4;
/// The bounds of the start distribution of every state number.
const START_BOUND: f64 = 0.05;

/// `CartPole-v1`'s dynamics with the functions of `T`; [`CartPoleV1`](super::CartPoleV1)
/// adds the 500-step limit.
#[derive(Debug, Clone, Default)]
pub struct CartPole<T: Libm = CoreMath> {
    /// Whether the episode has terminated: later steps earn 0 (Gymnasium's
    /// `steps_beyond_terminated`).
    terminated: bool,
    trig: PhantomData<T>,
}

impl<T: Libm> Dynamics for CartPole<T> {
    const ID: &'static str = "CartPole-v1";
    const MAX_EPISODE_STEPS: u32 = 500;
    const SPACE: Space = Space::Discrete(2);
    type Action = usize;
    type State = [f64; 4];
    type Obs = [f32; 4];

    fn start(&mut self, rng: &mut Generator) -> [f64; 4] {
        self.terminated = false;
        rng.uniform_array(-START_BOUND, START_BOUND)
    }

    fn step(&mut self, state: &[f64; 4], action: usize) -> ([f64; 4], f64, bool) {
        let [x, x_dot, theta, theta_dot] = *state;
        let force = if action == 1 { FORCE_MAG } else { -FORCE_MAG };
        let cos = T::cos(theta);
        let sin = T::sin(theta);
        let temp = (force + POLE_MASS_LENGTH * (theta_dot * theta_dot) * sin) / TOTAL_MASS;
        let theta_acc = (GRAVITY * sin - cos * temp)
            / (LENGTH * (4.0 / 3.0 - MASS_POLE * (cos * cos) / TOTAL_MASS));
        let x_acc = temp - POLE_MASS_LENGTH * theta_acc * cos / TOTAL_MASS;
        let next = [
            x + TAU * x_dot,
            x_dot + TAU * x_acc,
            theta + TAU * theta_dot,
            theta_dot + TAU * theta_acc,
        ];
        let [x, _, theta, _] = next;
        // |v| > T is Gymnasium's `v < -T or v > T` exactly (negation is exact), NaN included.
        let terminated = x.abs() > X_THRESHOLD || theta.abs() > THETA_THRESHOLD;
        // Gymnasium pays the terminating step, and 0 for any step after it.
        let reward = if self.terminated { 0.0 } else { 1.0 };
        self.terminated |= terminated;
        (next, reward, terminated)
    }

    fn observe(state: &[f64; 4]) -> [f32; 4] {
        to_f32(*state)
    }

    fn memory(&self) -> f64 {
        f64::from(u8::from(self.terminated))
    }

    fn set_memory(&mut self, memory: f64) -> bool {
        let valid = memory == 0.0 || memory == 1.0;
        if valid {
            self.terminated = memory == 1.0;
        }
        valid
    }
}
