//! Cart-pole (docs/friq-spec.md section 4.1).
//!
//! State (x, xd, θ, θd); force F = 10·a; explicit Euler with τ = 0.02.

use std::f64::consts::PI;

use super::{AxisRule, EnvError, Environment, StateGrid, Step, check_dims};

/// Registry name (spec 4.1).
pub const NAME: &str = "cartpole";

/// Number of state dimensions: (x, xd, θ, θd) (spec 4.1).
pub const STATE_DIMS: usize = 4;

/// Start state s0 = (1, 0, 0, 0) (spec 4.1).
pub const START: [f64; STATE_DIMS] = [1.0, 0.0, 0.0, 0.0];

/// Action scaling: the force is F = 10·a (spec 4.1).
pub const FORCE_SCALE: f64 = 10.0;

/// Euler time step τ (spec 4.1).
pub const TAU: f64 = 0.02;

/// Quantisation step of θ: π/60 with π = M_PI (spec 4.1, Q12).
const THETA_STEP: f64 = PI / 60.0;

/// Quantisation bound of θ: ±π/15 as an f64 (spec 4.1). This is the constant
/// of the spec, not the outermost grid value 0.2094: the result lands in the
/// same universe cell as that grid value, so exact hits happen.
const THETA_LIMIT: f64 = PI / 15.0;

/// Failure bound of θ: |θ| > π/4 ends the episode (spec 4.1).
const THETA_FAIL: f64 = PI / 4.0;

/// Failure bound of x: |x| > 4 ends the episode (spec 4.1).
const X_FAIL: f64 = 4.0;

/// The cart-pole benchmark (spec 4.1).
///
/// Its quantisation is fixed by the spec and does not read the grid values;
/// the grids are only checked for their count.
///
/// ```
/// use friq::env::{CartPole, Environment, StateGrid};
///
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// # let grid = |d: &friq::model::Dimension| StateGrid {
/// #     values: d.grid(),
/// #     step: d.grid_step().unwrap(),
/// # };
/// let grids: Vec<StateGrid> = rb.states.iter().map(grid).collect();
/// let cartpole = CartPole::new(&grids)?;
/// let mut next = [0.0; 4];
/// let step = cartpole.step(cartpole.start(), 1.0, &mut next); // push right
/// assert!(next[1] > 0.0 && !step.terminated);
/// let mut quantised = [0.0; 4];
/// cartpole.quantise(&next, &mut quantised);
/// assert_eq!(quantised[0], 1.0); // the sign of x
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct CartPole(());

impl CartPole {
    /// Builds cart-pole for a rule-base with the given state grids (spec 4.1).
    ///
    /// # Errors
    /// [`EnvError::DimensionMismatch`] unless there are exactly 4 grids.
    pub fn new(grids: &[StateGrid]) -> Result<Self, EnvError> {
        check_dims(NAME, STATE_DIMS, grids)?;
        Ok(Self(()))
    }
}

/// The grids of the reference rule file (spec 4.1): x, xd, θ, θd with their
/// steps ε_k. Handy for tests and for writing a fresh rule file.
pub fn reference_grids() -> Vec<StateGrid> {
    let grid = |values: &[f64], step: f64| StateGrid {
        values: values.to_vec(),
        step,
    };
    vec![
        grid(&[-1.0, 1.0], 2.0),
        grid(&[-1.0, 0.0, 1.0], 1.0),
        grid(
            &[
                -0.2094, -0.1571, -0.1047, -0.0524, 0.0, 0.0524, 0.1047, 0.1571, 0.2094,
            ],
            0.0524,
        ),
        grid(&[-1.0, 1.0], 2.0),
    ]
}

/// The values spec 4.1's quantiser gives in state dimension `dim`: those it gives all the
/// time (ẋ rounded to -1, 0, 1; θ in π/60 steps to ±π/15; the signs ±1 of x and θ̇) and
/// the exact 0 that x and θ̇ keep only when they are exactly 0 (the reference start).
pub fn reference_outputs(dim: usize) -> (Vec<f64>, Vec<f64>) {
    match dim {
        1 => (vec![-1.0, 0.0, 1.0], Vec::new()),
        2 => (
            (-4..=4).map(|k| f64::from(k) * THETA_STEP).collect(),
            Vec::new(),
        ),
        _ => (vec![-1.0, 1.0], vec![0.0]),
    }
}

/// −1 for negative, +1 for positive; 0 (and NaN) stay as they are (spec 4.1,
/// Q11: the 0 is off the grid, deliberately).
fn sign_keep_zero(v: f64) -> f64 {
    if v < 0.0 {
        -1.0
    } else if v > 0.0 {
        1.0
    } else {
        v
    }
}

/// The failure test of spec 4.1: x < -4, x > 4, θ < -π/4 or θ > π/4. The
/// bounds are strict, so |x| = 4 or |θ| = π/4 is not yet a failure.
// Written as the spec's four comparisons rather than `!range.contains`, which
// would also call a NaN state a failure.
#[allow(clippy::manual_range_contains)]
fn failed(x: f64, th: f64) -> bool {
    x < -X_FAIL || x > X_FAIL || th < -THETA_FAIL || th > THETA_FAIL
}

impl Environment for CartPole {
    fn name(&self) -> &'static str {
        NAME
    }

    fn state_dims(&self) -> usize {
        STATE_DIMS
    }

    fn start(&self) -> &[f64] {
        &START
    }

    fn step(&self, state: &[f64], action: f64, next: &mut [f64]) -> Step {
        let &[x, xd, th, thd] = <&[f64; STATE_DIMS]>::try_from(state).expect("cart-pole state");
        let next = <&mut [f64; STATE_DIMS]>::try_from(next).expect("cart-pole next state");

        // Spec 4.1 dynamics, parenthesised exactly as written. 0.05 is the
        // f64 product 0.1·0.5 (pole mass · half length) and 1.1 the f64 sum
        // 1.0 + 0.1 (total mass); both equal these literals bit for bit.
        let f = FORCE_SCALE * action;
        let s = core_math::sin(th);
        let c = core_math::cos(th);
        let tmp = (f + ((0.05 * thd) * thd) * s) / 1.1;
        let thdd = (9.8 * s - c * tmp) / (0.5 * (4.0 / 3.0 - ((0.1 * c) * c) / 1.1));
        let xdd = tmp - ((0.05 * thdd) * c) / 1.1;

        // Explicit Euler from the old values, no clamps (spec 4.1).
        let x2 = x + TAU * xd;
        let xd2 = xd + TAU * xdd;
        let th2 = th + TAU * thd;
        let thd2 = thd + TAU * thdd;
        *next = [x2, xd2, th2, thd2];

        // Reward on the new state, [C] form (spec 4.1, Q12).
        if failed(x2, th2) {
            Step {
                reward: (-10000.0 - 50.0 * x2.abs()) - 100.0 * th2.abs(),
                terminated: true,
            }
        } else {
            Step {
                // 10·θd, not 10·|θd|: the spec's form, signed.
                reward: ((10.0 - (1000.0 * th2) * th2) - 5.0 * x2.abs()) - 10.0 * thd2,
                terminated: false,
            }
        }
    }

    fn quantise(&self, state: &[f64], out: &mut [f64]) {
        let &[x, xd, th, thd] = <&[f64; STATE_DIMS]>::try_from(state).expect("cart-pole state");
        let out = <&mut [f64; STATE_DIMS]>::try_from(out).expect("cart-pole output");

        // xd: round half away from zero, then clamp to [-1, 1] (spec 4.1).
        let xd_q = xd.round().clamp(-1.0, 1.0);
        // θ: floor onto multiples of π/60, then clamp to ±π/15 (spec 4.1).
        // floor, not trunc: -0.01 goes to -π/60.
        let th_q = ((th / THETA_STEP).floor() * THETA_STEP).clamp(-THETA_LIMIT, THETA_LIMIT);
        *out = [sign_keep_zero(x), xd_q, th_q, sign_keep_zero(thd)];
    }

    fn reference_quantisation(&self) -> Option<Vec<AxisRule>> {
        Some(vec![
            AxisRule::Sign,
            AxisRule::RoundClamp { limit: 1.0 },
            AxisRule::FloorClamp {
                step: THETA_STEP,
                limit: THETA_LIMIT,
            },
            AxisRule::Sign,
        ])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env() -> CartPole {
        CartPole::new(&reference_grids()).unwrap()
    }

    fn step(s: [f64; 4], a: f64) -> ([f64; 4], Step) {
        let mut next = [f64::NAN; 4];
        let r = env().step(&s, a, &mut next);
        (next, r)
    }

    fn assert_bits(actual: &[f64], expected_bits: &[u64]) {
        let actual_bits: Vec<u64> = actual.iter().map(|v| v.to_bits()).collect();
        assert_eq!(
            actual_bits,
            expected_bits,
            "{actual:?} vs {:?}",
            expected_bits
                .iter()
                .map(|&b| f64::from_bits(b))
                .collect::<Vec<_>>()
        );
    }

    /// One step from s0 = (1, 0, 0, 0). With θ = 0, sin θ = 0 and cos θ = 1
    /// exactly, and θd = 0, so by hand:
    ///   tmp  = F/1.1
    ///   θdd  = -tmp / (0.5·(4/3 - 0.1/1.1))
    ///   xdd  = tmp - (0.05·θdd)/1.1
    ///   s'   = (1, 0.02·xdd, 0, 0.02·θdd)
    ///   r    = (10 - 5) - 10·θd'
    fn by_hand_from_start(a: f64) -> ([f64; 4], f64) {
        let f = 10.0 * a;
        let tmp = f / 1.1;
        let denom = 0.5 * (4.0 / 3.0 - 0.1 / 1.1);
        let thdd = -tmp / denom;
        let xdd = tmp - (0.05 * thdd) / 1.1;
        let next = [1.0, 0.02 * xdd, 0.0, 0.02 * thdd];
        (next, 5.0 - 10.0 * next[3])
    }

    #[test]
    fn env_cartpole_step_from_start_full_push() {
        let (next, r) = step(START, 1.0);
        let (hand, hand_r) = by_hand_from_start(1.0);
        assert_eq!(next, hand);
        assert_eq!(r.reward, hand_r);
        assert!(!r.terminated);
        // Bit patterns from an independent evaluation (Python + mpmath).
        assert_bits(
            &next,
            &[
                0x3ff0000000000000,
                0x3fc8f9c18f9c18fa,
                0x0000000000000000,
                0xbfd2bb512bb512bb,
            ],
        );
        assert_bits(&[r.reward], &[0x401fb512bb512bb5]);
        assert_eq!(r.reward, 7.926829268292683);
    }

    #[test]
    fn env_cartpole_step_from_start_odd_action() {
        let a = -0.3999999999999999;
        assert_eq!(a, f64::from_bits(0xbfd9999999999998)); // -0x1.9999999999998p-2
        let (next, r) = step(START, a);
        let (hand, hand_r) = by_hand_from_start(a);
        assert_eq!(next, hand);
        assert_eq!(r.reward, hand_r);
        assert!(!r.terminated);
        assert_bits(
            &next,
            &[
                0x3ff0000000000000,
                0xbfb3fb013fb013fa,
                0x0000000000000000,
                0x3fbdf881df881df6,
            ],
        );
        assert_bits(&[r.reward], &[0x400ea2576a2576a3]);
    }

    #[test]
    fn env_cartpole_step_generic_state() {
        // Exercises every term, including sin/cos of a non-zero angle.
        let (x, xd, th, thd, a) = (0.5, -0.3, 0.1, 0.2, 0.7);
        let (next, r) = step([x, xd, th, thd], a);
        // Written out independently of the implementation's layout.
        let sn = core_math::sin(0.1);
        let cs = core_math::cos(0.1);
        let pole = (0.05 * 0.2) * 0.2;
        let tmp = (7.0 + pole * sn) / 1.1;
        let num = 9.8 * sn - cs * tmp;
        let den = 0.5 * (4.0 / 3.0 - ((0.1 * cs) * cs) / 1.1);
        let thdd = num / den;
        let xdd = tmp - ((0.05 * thdd) * cs) / 1.1;
        let hand = [
            0.5 + 0.02 * -0.3,
            -0.3 + 0.02 * xdd,
            0.1 + 0.02 * 0.2,
            0.2 + 0.02 * thdd,
        ];
        assert_eq!(next, hand);
        assert_bits(
            &next,
            &[
                0x3fdf9db22d0e5604,
                0xbfc51c8d59f2b757,
                0x3fba9fbe76c8b43a,
                0x3f9c6e2684af8c18,
            ],
        );
        let hand_r = ((10.0 - (1000.0 * hand[2]) * hand[2]) - 5.0 * hand[0]) - 10.0 * hand[3];
        assert_eq!(r.reward, hand_r);
        assert_bits(&[r.reward], &[0xc00c82556092f674]);
        assert!(!r.terminated);
    }

    /// States chosen so that every plausible re-association of the spec 4.1
    /// formulas (e.g. `(0.1·C)·C` → `0.1·(C·C)`, `((0.05·θd)·θd)·S` →
    /// `(0.05·(θd·θd))·S`, splitting `/1.1`, regrouping either reward sum)
    /// changes at least one bit of one of them. The bit patterns come from an
    /// independent evaluation (Python + mpmath, correctly rounded sin/cos).
    #[test]
    fn env_cartpole_step_pins_the_evaluation_order() {
        #[rustfmt::skip]
        let cases: [([f64; 4], f64, [u64; 5], bool); 5] = [
            ([2.069, -1.874, 0.121, 0.283], -0.8,
             [0x4000408d8ec95bff, 0xc00040cbb01e8725, 0x3fc0366516db0dd8, 0x3fe1b3f252e03d03,
              0xc035bb863b13a51b], false),
            ([-2.203, -1.111, -0.549, 1.684], 1.0,
             [0xc001cd4024b33daf, 0xbfed466b5df39a24, 0xbfe07d805e5f30e8, 0x3ff4793148e87ae6,
              0xc07177a07de7c56b], false),
            ([0.496, -0.941, 0.338, -0.971], -0.9,
             [0x3fde8a1dfb9389b5, 0xbff1e8e22284e1b5, 0x3fd4639d5e4a3833, 0xbfe3e0266a7346e3,
              0xc055eac0711dd69d], false),
            ([2.612, 0.246, 0.378, 1.851], -0.8,
             [0x4004ef73c0c1fc8f, 0x3fb679a3e6590b24, 0x3fda8fb00bcbe61d, 0x400170c3d362c494,
              0xc068a40ed4d9acdc], false),
            // Terminal (θ' = -0.8744): pins the failure reward's grouping.
            ([-2.807, -0.583, -0.873, -0.07], -0.3999999999999999,
             [f64::to_bits(-2.81866), f64::to_bits(-0.6510671522643767), f64::to_bits(-0.8744),
              f64::to_bits(-0.22967758381787742), f64::to_bits(-10228.373000000001)], true),
        ];
        for (s, a, want, terminal) in cases {
            let (next, r) = step(s, a);
            let mut got = next.to_vec();
            got.push(r.reward);
            assert_bits(&got, &want);
            assert_eq!(r.terminated, terminal, "{s:?}");
        }
    }

    /// Angles where this machine's glibc `sin`/`cos` (what `f64::sin`/`cos`
    /// call) is off by one ulp from the correctly rounded value, which spec
    /// 3.8 requires. Bits from Python + mpmath.
    #[test]
    fn env_cartpole_uses_correctly_rounded_sin_cos() {
        let th = 0.239507438881986;
        assert_eq!(core_math::sin(th).to_bits(), 0x3fce5d5c7040dffd);
        let (next, r) = step([0.0, 0.0, th, 0.0], 0.0);
        let mut got = next.to_vec();
        got.push(r.reward);
        #[rustfmt::skip]
        assert_bits(&got, &[0x0000000000000000, 0xbf6af6b89531b411, 0x3fcea82e0492cbf0,
                            0x3fb31510afe79158, 0xc0480dfac26cd617]);
        let th = -0.7302077003573841;
        assert_eq!(core_math::cos(th).to_bits(), 0x3fe7d7557adefe45);
        let (next, r) = step([0.0, 0.0, th, 0.0], 0.0);
        let mut got = next.to_vec();
        got.push(r.reward);
        #[rustfmt::skip]
        assert_bits(&got, &[0x0000000000000000, 0x3f7c45ac70980de4, 0xbfe75ddc8a0a508c,
                            0xbfca16bd548c9daa, 0xc08049521de6bd93]);
    }

    #[test]
    fn env_cartpole_terminal_when_pole_falls() {
        // θ' = 0.78 + 0.02·2 = 0.82 > π/4.
        let (next, r) = step([0.5, 0.0, 0.78, 2.0], 0.0);
        assert_bits(
            &next,
            &[
                0x3fe0000000000000,
                0xbf717eb5e7e71ccf,
                0x3fea3d70a3d70a3e,
                0x4001b0c7f1bb27a3,
            ],
        );
        assert!(r.terminated);
        assert_eq!(r.reward, (-10000.0 - 50.0 * 0.5) - 100.0 * next[2]);
        assert_eq!(r.reward, -10107.0);
        // Falling the other way: θ' = -0.82.
        let (next, r) = step([-0.5, 0.0, -0.78, -2.0], 0.0);
        assert!(next[2] < -PI / 4.0);
        assert!(r.terminated);
        assert_eq!(r.reward, -10107.0);
    }

    #[test]
    fn env_cartpole_terminal_when_cart_leaves_track() {
        // x' = 3.99 + 0.02·1 = 4.01 > 4.
        let (next, r) = step([3.99, 1.0, 0.0, 0.0], 0.0);
        assert_eq!(next, [3.99 + 0.02, 1.0, 0.0, 0.0]);
        assert!(r.terminated);
        assert_eq!(r.reward, -10000.0 - 50.0 * (3.99 + 0.02));
        assert_eq!(r.reward, -10200.5);
        let (_, r) = step([-3.99, -1.0, 0.0, 0.0], 0.0);
        assert!(r.terminated);
        assert_eq!(r.reward, -10200.5);
    }

    #[test]
    fn env_cartpole_bounds_are_strict() {
        // x' = 4 exactly: not terminal, ordinary reward (10 - 0) - 5·4.
        let (next, r) = step([4.0, 0.0, 0.0, 0.0], 0.0);
        assert_eq!(next, [4.0, 0.0, 0.0, 0.0]);
        assert!(!r.terminated);
        assert_eq!(r.reward, -10.0);
        // θ' = π/4 exactly (θd = 0): not terminal.
        let (next, r) = step([0.0, 0.0, PI / 4.0, 0.0], 0.0);
        assert_eq!(next[2], PI / 4.0);
        assert!(!r.terminated);
        assert_bits(&[r.reward], &[0xc083080534997cd2]);
        // And the negative bounds: x' = -4, θ' = -π/4.
        let (next, r) = step([-4.0, 0.0, -PI / 4.0, 0.0], 0.0);
        assert_eq!([next[0], next[2]], [-4.0, -PI / 4.0]);
        assert!(!r.terminated);
    }

    fn quantise(s: [f64; 4]) -> [f64; 4] {
        let mut out = [f64::NAN; 4];
        env().quantise(&s, &mut out);
        out
    }

    #[test]
    fn env_cartpole_quantise_x_and_thd_signs() {
        assert_eq!(quantise([0.0, 0.0, 0.0, 0.0]), [0.0, 0.0, 0.0, 0.0]);
        assert_eq!(
            quantise([1e-300, 0.0, 0.0, -1e-300])[..],
            [1.0, 0.0, 0.0, -1.0]
        );
        assert_eq!(quantise([-3.5, 0.0, 0.0, 7.0])[..], [-1.0, 0.0, 0.0, 1.0]);
    }

    #[test]
    fn env_cartpole_quantise_xd_rounds_half_away_then_clamps() {
        let xd = |v: f64| quantise([0.0, v, 0.0, 0.0])[1];
        assert_eq!(xd(0.5), 1.0);
        assert_eq!(xd(-0.5), -1.0);
        assert_eq!(xd(0.49), 0.0);
        assert_eq!(xd(-0.4), 0.0);
        assert_eq!(xd(-2.7), -1.0);
        assert_eq!(xd(2.7), 1.0);
        assert_eq!(xd(1.2), 1.0);
    }

    #[test]
    fn env_cartpole_quantise_theta_floors_and_clamps() {
        let th = |v: f64| quantise([0.0, 0.0, v, 0.0])[2];
        let step = PI / 60.0;
        // 0.06/(π/60) = 1.146 → floor 1.
        assert_eq!(th(0.06), (0.06 / step).floor() * step);
        assert_eq!(th(0.06), step);
        // 0.16/(π/60) = 3.06 → 3·(π/60).
        assert_eq!(th(0.16), 3.0 * step);
        // floor, not trunc: a small negative angle goes down a whole step.
        assert_eq!(th(-0.01), -step);
        assert_eq!(th(0.0), 0.0);
        // 4·(π/60) equals π/15 bit for bit, so the clamp bites from 5 up.
        assert_eq!(th(0.21), PI / 15.0);
        assert_eq!(th(1.0), PI / 15.0);
        assert_eq!(th(1.0).to_bits(), 0x3fcacee9f37bebd5);
        assert_eq!(th(-1.0), -PI / 15.0);
        assert_eq!(th(-0.25), -PI / 15.0);
    }
}
