//! Gymnasium's `Acrobot-v1` (docs/gymnasium.md 3.3).
//!
//! State (θ₁, θ₂, θ̇₁, θ̇₂); actions 0, 1, 2 apply a torque of −1, 0, 1 to the joint between
//! the links. The observation is (cos θ₁, sin θ₁, cos θ₂, sin θ₂, θ̇₁, θ̇₂). One step
//! integrates Sutton and Barto's ("book") equations of the two-link pendulum over 0.2 s with
//! one classical fourth-order Runge–Kutta step, then wraps both angles into [−π, π] and
//! bounds the velocities to ±4π and ±9π. The episode terminates when the tip is more than
//! one link above the pivot, −cos θ₁ − cos(θ₂ + θ₁) > 1. Reward −1 per step, 0 on the
//! terminating one. Start: each state number uniform in [−0.1, 0.1), rounded to float32 (the
//! state is float64 from the first step on).
//!
//! Links of mass 1 and length 1, centres of mass at 0.5, moments of inertia 1, g = 9.8:
//!
//! ```text
//! d₁ = m₁l_c1² + m₂(l₁² + l_c2² + 2l₁l_c2 cos θ₂) + I₁ + I₂
//! d₂ = m₂(l_c2² + l₁l_c2 cos θ₂) + I₂
//! φ₂ = m₂l_c2 g cos(θ₁ + θ₂ − π/2)
//! φ₁ = −m₂l₁l_c2 θ̇₂² sin θ₂ − 2m₂l₁l_c2 θ̇₂θ̇₁ sin θ₂ + (m₁l_c1 + m₂l₁) g cos(θ₁ − π/2) + φ₂
//! θ̈₂ = (a + d₂/d₁·φ₁ − m₂l₁l_c2 θ̇₁² sin θ₂ − φ₂) / (m₂l_c2² + I₂ − d₂²/d₁)
//! θ̈₁ = −(d₂θ̈₂ + φ₁) / d₁
//! ```
//!
//! Every sum and product is evaluated left to right as written (numpy evaluates the Runge–
//! Kutta combination `y + dt/6·(k₁ + 2k₂ + 2k₃ + k₄)` element by element in that order), in
//! f64, without fused multiply-add. `sin`/`cos` and the squares of state-dependent numbers
//! (`x**2` in numpy, the C library's `pow`) are correctly rounded unless another [`Libm`] is
//! chosen; squares of constants are exact either way.

use std::f64::consts::PI;
use std::marker::PhantomData;

use super::seeding::Generator;
use super::{CoreMath, Dynamics, Libm, Space, clip, to_f32};

const DT: f64 = 0.2;
const M1: f64 = 1.0;
const M2: f64 = 1.0;
const L1: f64 = 1.0;
const LC1: f64 = 0.5;
const LC2: f64 = 0.5;
const I1: f64 = 1.0;
const I2: f64 = 1.0;
const G: f64 = 9.8;
const MAX_VEL_1: f64 = 4.0 * PI;
const MAX_VEL_2: f64 = 9.0 * PI;
const TORQUES: [f64; 3] = [-1.0, 0.0, 1.0];
const START_BOUND: f64 = 0.1;

/// `Acrobot-v1`'s dynamics with the functions of `T`; [`AcrobotV1`](super::AcrobotV1) adds
/// the 500-step limit.
#[derive(Debug, Clone, Default)]
pub struct Acrobot<T: Libm = CoreMath>(PhantomData<T>);

/// The state with the torque appended, as Gymnasium integrates it (the torque's derivative
/// is 0, so it stays put).
type Augmented = [f64; 5];

/// The time derivative of the augmented state (the equations above).
fn derivatives<T: Libm>(s: &Augmented) -> Augmented {
    let [theta1, theta2, dtheta1, dtheta2, a] = *s;
    let cos2 = T::cos(theta2);
    let sin2 = T::sin(theta2);
    let d1 = M1 * (LC1 * LC1) + M2 * ((L1 * L1) + (LC2 * LC2) + 2.0 * L1 * LC2 * cos2) + I1 + I2;
    let d2 = M2 * ((LC2 * LC2) + L1 * LC2 * cos2) + I2;
    let phi2 = M2 * LC2 * G * T::cos(theta1 + theta2 - PI / 2.0);
    let phi1 = -M2 * L1 * LC2 * T::square(dtheta2) * sin2
        - 2.0 * M2 * L1 * LC2 * dtheta2 * dtheta1 * sin2
        + (M1 * LC1 + M2 * L1) * G * T::cos(theta1 - PI / 2.0)
        + phi2;
    let ddtheta2 = (a + d2 / d1 * phi1 - M2 * L1 * LC2 * T::square(dtheta1) * sin2 - phi2)
        / (M2 * (LC2 * LC2) + I2 - T::square(d2) / d1);
    let ddtheta1 = -(d2 * ddtheta2 + phi1) / d1;
    [dtheta1, dtheta2, ddtheta1, ddtheta2, 0.0]
}

/// `y + h·k`, element by element.
fn euler(y: &Augmented, h: f64, k: &Augmented) -> Augmented {
    std::array::from_fn(|i| y[i] + h * k[i])
}

/// One classical Runge–Kutta step of length [`DT`] from `y0`.
fn rk4<T: Libm>(y0: &Augmented) -> Augmented {
    let half = DT / 2.0;
    let k1 = derivatives::<T>(y0);
    let k2 = derivatives::<T>(&euler(y0, half, &k1));
    let k3 = derivatives::<T>(&euler(y0, half, &k2));
    let k4 = derivatives::<T>(&euler(y0, DT, &k3));
    let sixth = DT / 6.0;
    std::array::from_fn(|i| y0[i] + sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// Gymnasium's `wrap(x, m, M)`: shifts `x` by whole periods `M − m` into [m, M].
///
/// Reachable angles are within a few periods (the velocities are bounded); a non-finite `x`
/// is returned as it is instead of looping forever.
fn wrap(mut x: f64, m: f64, big_m: f64) -> f64 {
    if !x.is_finite() {
        return x;
    }
    let diff = big_m - m;
    while x > big_m {
        x -= diff;
    }
    while x < m {
        x += diff;
    }
    x
}

impl<T: Libm> Dynamics for Acrobot<T> {
    const ID: &'static str = "Acrobot-v1";
    const MAX_EPISODE_STEPS: u32 = 500;
    const SPACE: Space = Space::Discrete(3);
    type Action = usize;
    type State = [f64; 4];
    type Obs = [f32; 6];

    fn start(&mut self, rng: &mut Generator) -> [f64; 4] {
        // Gymnasium keeps the start as float32 (`.astype(np.float32)`).
        rng.uniform_array(-START_BOUND, START_BOUND)
            .map(|v: f64| f64::from(v as f32))
    }

    fn step(&mut self, state: &[f64; 4], action: usize) -> ([f64; 4], f64, bool) {
        let [t1, t2, w1, w2] = *state;
        let [t1, t2, w1, w2, _] = rk4::<T>(&[t1, t2, w1, w2, TORQUES[action]]);
        let next = [
            wrap(t1, -PI, PI),
            wrap(t2, -PI, PI),
            clip(w1, -MAX_VEL_1, MAX_VEL_1),
            clip(w2, -MAX_VEL_2, MAX_VEL_2),
        ];
        let terminated = -T::cos(next[0]) - T::cos(next[1] + next[0]) > 1.0;
        (next, if terminated { 0.0 } else { -1.0 }, terminated)
    }

    fn observe(state: &[f64; 4]) -> [f32; 6] {
        let [t1, t2, w1, w2] = *state;
        to_f32([T::cos(t1), T::sin(t1), T::cos(t2), T::sin(t2), w1, w2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn acrobot_wrap_shifts_by_whole_periods() {
        let two_pi = PI - -PI;
        assert_eq!(wrap(3.5, -PI, PI), 3.5 - two_pi);
        assert_eq!(wrap(-7.0, -PI, PI), -7.0 + two_pi);
        assert_eq!(wrap(-10.0, -PI, PI), -10.0 + two_pi + two_pi);
        // The ends stay: only x > M or x < m is shifted.
        assert_eq!(wrap(PI, -PI, PI), PI);
        assert_eq!(wrap(-PI, -PI, PI), -PI);
        assert_eq!(wrap(f64::INFINITY, -PI, PI), f64::INFINITY);
        assert!(wrap(f64::NAN, -PI, PI).is_nan());
    }
}
