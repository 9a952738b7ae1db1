//! Acrobot (docs/friq-spec.md section 4.3).
//!
//! State (t1, t2, w1, w2); the torque is the action value (scaling 1).

use std::f64::consts::PI;

use super::{AxisRule, EnvError, Environment, GridQuantiser, StateGrid, Step};

/// Registry name (spec 4.3).
pub const NAME: &str = "acrobot";

/// Number of state dimensions: (t1, t2, w1, w2) (spec 4.3).
pub const STATE_DIMS: usize = 4;

/// Start state s0 = 0 (spec 4.3).
pub const START: [f64; STATE_DIMS] = [0.0; STATE_DIMS];

/// Integration sub-step dt (spec 4.3).
pub const DT: f64 = 0.05;

/// Number of Euler sub-steps per step (spec 4.3).
pub const SUB_STEPS: usize = 4;

/// Bound of w1: ±4π (spec 4.3).
const W1_MAX: f64 = 4.0 * PI;

/// Bound of w2: ±9π, the rounded f64 product 9·π (spec 4.3).
const W2_MAX: f64 = 9.0 * PI;

/// π/2, subtracted inside the gravity cosines (spec 4.3).
const HALF_PI: f64 = PI / 2.0;

/// The f64 value of (0.5 + 1)·9.8 (spec 4.3); one ulp above 14.7.
const GRAVITY_1: f64 = 14.700000000000001;

/// The acrobot benchmark (spec 4.3).
///
/// ```
/// use friq::env::{Acrobot, Environment, StateGrid};
///
/// let rb = friq::load("rulebases/acrobot.frb".as_ref())?;
/// # let grid = |d: &friq::model::Dimension| StateGrid {
/// #     values: d.grid(),
/// #     step: d.grid_step().unwrap(),
/// # };
/// let grids: Vec<StateGrid> = rb.states.iter().map(grid).collect();
/// let acrobot = Acrobot::new(&grids)?;
/// let mut next = [0.0; 4];
/// let step = acrobot.step(acrobot.start(), 1.0, &mut next);
/// // spec 4.3: a reward of -10 a step until the goal
/// assert_eq!((step.reward, step.terminated), (-10.0, false));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Acrobot {
    quantiser: GridQuantiser,
    goal: Goal,
}

/// When the acrobot has reached its goal.
///
/// ```
/// use friq::env::{Acrobot, Environment, Goal, StateGrid};
///
/// let rb = friq::load("rulebases/acrobot.frb".as_ref())?;
/// # let grid = |d: &friq::model::Dimension| StateGrid {
/// #     values: d.grid(),
/// #     step: d.grid_step().unwrap(),
/// # };
/// let grids: Vec<StateGrid> = rb.states.iter().map(grid).collect();
/// // The arm folded back: the reference's test counts it, the tip height does not.
/// let folded = [2.0 * std::f64::consts::FRAC_PI_3, std::f64::consts::PI, 0.0, 0.0];
/// let reference = Acrobot::new(&grids)?;
/// let clean = Acrobot::new(&grids)?.with_goal(Goal::TipHeight);
/// let mut next = [0.0; 4];
/// assert!(reference.step(&folded, 0.0, &mut next).terminated);
/// assert!(!clean.step(&folded, 0.0, &mut next).terminated);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Goal {
    /// The reference's test, `(0 - cos t1) - cos t2 >= 1` (spec 4.3, `compat = reference`):
    /// it uses t2 where the tip height needs t1 + t2, so a folded arm counts.
    #[default]
    Reference,
    /// The tip above the bar by one link, `-cos t1 - cos(t1 + t2) > 1`: the goal of Sutton and
    /// Barto (1998, 11.3) and of Gymnasium's `Acrobot-v1` (`compat = clean`, spec 9).
    TipHeight,
}

impl Acrobot {
    /// Builds the acrobot for a rule-base with the given state grids
    /// (spec 4.3), which it quantises onto as mountain car does (spec 4.2).
    ///
    /// # Errors
    /// [`EnvError::DimensionMismatch`] unless there are exactly 4 grids;
    /// [`EnvError::InvalidGrid`] for an empty, unsorted or non-finite grid or
    /// a step that is not positive and finite.
    pub fn new(grids: &[StateGrid]) -> Result<Self, EnvError> {
        Ok(Self {
            quantiser: GridQuantiser::new(NAME, STATE_DIMS, grids)?,
            goal: Goal::Reference,
        })
    }

    /// The same acrobot with another goal test.
    pub fn with_goal(self, goal: Goal) -> Self {
        Self { goal, ..self }
    }

    /// Its goal test.
    pub fn goal(&self) -> Goal {
        self.goal
    }
}

/// The grids of the reference rule file (spec 4.3): t1, t2, w1, w2, each
/// with ε = 0.785398163397448.
// The literals are the reference's decimal values, deliberately not π/2 and
// π/4 (spec 4.3); clippy's approx_constant would have us replace them.
#[allow(clippy::approx_constant)]
pub fn reference_grids() -> Vec<StateGrid> {
    let step = 0.785398163397448;
    let angle = StateGrid {
        values: vec![
            -1.570796326794897,
            -0.785398163397448,
            0.0,
            0.785398163397448,
            1.570796326794897,
        ],
        step,
    };
    // Generator of spec 2.1 with L = 3 and δ = step gives exactly these.
    let velocity = StateGrid {
        values: vec![-0.785398163397448, 0.0, 0.785398163397448],
        step,
    };
    vec![angle.clone(), angle, velocity.clone(), velocity]
}

impl Environment for Acrobot {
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
        let &[mut t1, mut t2, mut w1, mut w2] =
            <&[f64; STATE_DIMS]>::try_from(state).expect("acrobot state");
        let next = <&mut [f64; STATE_DIMS]>::try_from(next).expect("acrobot next state");

        // Accelerations, computed once per step from the old state and held
        // for all sub-steps (spec 4.3); parenthesised exactly as written.
        let c2 = core_math::cos(t2);
        let s2 = core_math::sin(t2);
        let d1 = ((0.25 + (1.25 + 1.0 * c2)) + 1.0) + 1.0;
        let d2 = (0.25 + 0.5 * c2) + 1.0;
        let f2 = 4.9 * core_math::cos((t1 + t2) - HALF_PI);
        let f1 =
            (((-0.5 * w2) * s2) * (w2 - 2.0 * w1) + GRAVITY_1 * core_math::cos(t1 - HALF_PI)) + f2;
        let acc2 =
            (((action + f1 * (d2 / d1)) - ((0.5 * w1) * w1) * s2) - f2) / (1.25 - (d2 * d2) / d1);
        let acc1 = -(d2 * acc2 + f1) / d1;

        // Sub-steps: each velocity is updated and clamped before its angle
        // moves, and joint 1 before joint 2 (spec 4.3).
        for _ in 0..SUB_STEPS {
            w1 = (w1 + acc1 * DT).clamp(-W1_MAX, W1_MAX);
            t1 += w1 * DT;
            w2 = (w2 + acc2 * DT).clamp(-W2_MAX, W2_MAX);
            t2 += w2 * DT;
        }
        // A clamp, not a wrap to (-π, π] (spec 4.3).
        t1 = t1.clamp(-PI, PI);
        t2 = t2.clamp(-PI, PI);
        *next = [t1, t2, w1, w2];

        // The reference's goal test uses cos t2, not cos(t1 + t2) (spec 4.3).
        if self.goal.reached(t1, t2) {
            Step {
                reward: 1000.0,
                terminated: true,
            }
        } else {
            Step {
                reward: -10.0,
                terminated: false,
            }
        }
    }

    fn quantise(&self, state: &[f64], out: &mut [f64]) {
        self.quantiser.quantise(state, out);
    }

    fn reference_quantisation(&self) -> Option<Vec<AxisRule>> {
        Some(self.quantiser.rules())
    }
}

impl Goal {
    /// Whether the state with angles `t1`, `t2` (after the step's clamp) is the goal.
    pub fn reached(self, t1: f64, t2: f64) -> bool {
        match self {
            Goal::Reference => reached_goal(t1, t2),
            Goal::TipHeight => tip_above_bar(t1, t2),
        }
    }
}

/// Spec 4.3 goal: (0 - cos t1) - cos t2 ≥ 1, as written (t2, not t1 + t2).
fn reached_goal(t1: f64, t2: f64) -> bool {
    (0.0 - core_math::cos(t1)) - core_math::cos(t2) >= 1.0
}

/// The tip height above the bar, in link lengths, is `-cos t1 - cos(t1 + t2)` (t1 = 0
/// hanging down); the goal is a height above 1, strictly (spec 9).
fn tip_above_bar(t1: f64, t2: f64) -> bool {
    -core_math::cos(t1) - core_math::cos(t1 + t2) > 1.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env() -> Acrobot {
        Acrobot::new(&reference_grids()).unwrap()
    }

    fn step(s: [f64; 4], a: f64) -> ([f64; 4], Step) {
        let mut next = [f64::NAN; 4];
        let r = env().step(&s, a, &mut next);
        (next, r)
    }

    fn bits(v: [f64; 4]) -> [u64; 4] {
        v.map(f64::to_bits)
    }

    /// One step from s0 = 0 with torque 1. With t1 = t2 = 0: cos t2 = 1 and
    /// sin t2 = 0 exactly, so d1 = 4.5, d2 = 1.75, the velocity terms vanish,
    /// and both gravity terms use c = cos(-π/2) = 6.123233995736766e-17.
    #[test]
    fn env_acrobot_step_from_start_torque_one() {
        let c = core_math::cos(-PI / 2.0);
        assert_eq!(c, 6.123233995736766e-17);
        let f2 = 4.9 * c;
        let f1 = 14.700000000000001 * c + f2;
        assert_eq!(f2, 3.0003846579110154e-16);
        assert_eq!(f1, 1.2001538631644063e-15);
        let acc2 = ((1.0 + f1 * (1.75 / 4.5)) - f2) / (1.25 - (1.75 * 1.75) / 4.5);
        let acc1 = -(1.75 * acc2 + f1) / 4.5;
        assert_eq!(acc2, 1.7560975609756102);
        assert_eq!(acc1, -0.6829268292682932);
        // Four sub-steps, unrolled; no clamp is reached.
        let (mut t1, mut t2, mut w1, mut w2) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
        for _ in 0..4 {
            w1 += acc1 * 0.05;
            t1 += w1 * 0.05;
            w2 += acc2 * 0.05;
            t2 += w2 * 0.05;
        }

        let (next, r) = step(START, 1.0);
        assert_eq!(next, [t1, t2, w1, w2]);
        // Bit patterns from an independent evaluation (Python + mpmath).
        assert_eq!(
            bits(next),
            [
                0xbf917ba117ba117f,
                0x3fa67a6167a6167c,
                0xbfc17ba117ba117f,
                0x3fd67a6167a6167c
            ],
            "{next:?}"
        );
        assert_eq!(
            r,
            Step {
                reward: -10.0,
                terminated: false
            }
        );
    }

    #[test]
    fn env_acrobot_step_generic_state() {
        let (next, r) = step([0.3, -0.2, 0.5, -1.0], -1.0);
        assert_eq!(
            bits(next),
            [
                0x3fd745c2e715e125,
                0xbfd83c03d3a3732e,
                0x3fcac294d7c478c0,
                0xbfea89a8e8276650
            ],
            "{next:?}"
        );
        assert!(!r.terminated);
        assert_eq!(r.reward, -10.0);
    }

    /// States chosen so that every plausible deviation from spec 4.3 changes
    /// at least one bit of one of them: regrouping d2, f1 or acc2, splitting
    /// acc1, `cos(t1 + (t2 - π/2))`, the literal 14.7, recomputing the
    /// accelerations per sub-step, or moving an angle before its velocity.
    /// Bits from an independent evaluation (Python + mpmath).
    #[test]
    fn env_acrobot_step_pins_the_evaluation_order() {
        let (next, r) = step([1.503, -1.81, 1.674, -4.414], 0.0);
        assert_eq!(
            bits(next),
            [
                0x3ff79d9fb2fece12,
                0xc00277ab28a2b8cc,
                0xbff38755f6fcdcd4,
                0xbff56cc5619ea5b7
            ],
            "{next:?}"
        );
        assert!(!r.terminated);
        let (next, r) = step([2.191, -1.156, 1.988, -5.923], -1.0);
        assert_eq!(
            bits(next),
            [
                0x40012fca92757b9a,
                0xbffe5bfff6201aad,
                0xbff88bbc6d57955e,
                0xc00305e9ba30f456
            ],
            "{next:?}"
        );
        assert!(!r.terminated);
    }

    /// States where using this machine's glibc `cos`/`sin` (what
    /// `f64::cos`/`sin` call) at one call site, instead of the correctly
    /// rounded value spec 3.8 requires, changes the successor: one state each
    /// for cos t2, cos((t1+t2) - π/2), cos(t1 - π/2) and sin t2. Bits from
    /// Python + mpmath.
    #[test]
    fn env_acrobot_uses_correctly_rounded_sin_cos() {
        #[rustfmt::skip]
        let cases: [([f64; 4], f64, [u64; 4]); 4] = [
            ([-0.253, 0.473, 0.307, 2.188], 1.0,
             [0xbfc3247fb0ca9976, 0x3feb41a3e206b3e0, 0x3fe496a4de50962f, 0x3ffb7a115ff6c406]),
            ([-2.478, 1.914, -1.613, -0.62], 0.0,
             [0xc0058881f06d0f53, 0x3ffb93e3eb8822e9, 0xbfe7b9d11982c92e, 0xbff26b1e1462bfbe]),
            ([0.581, -1.53, -0.225, 2.563], -1.0,
             [0x3fda7aeffecefc81, 0xbfeaa7e68bcef45d, 0xbff33f5f7f4f9865, 0x40102726f87e0cdf]),
            ([1.122, 1.622, -0.212, 4.536], -1.0,
             [0x3ff11660be4389d6, 0x4003db8dc1877f3c, 0xbfd386a573c4d698, 0x4010a3df5e973aca]),
        ];
        for (s, a, want) in cases {
            let (next, _) = step(s, a);
            assert_eq!(bits(next), want, "{s:?}: {next:?}");
        }
    }

    #[test]
    fn env_acrobot_velocities_clamp_every_sub_step() {
        // With t2 = 0 the accelerations are mild (acc1 < 0, acc2 > 0), so the
        // huge start velocities clamp in every sub-step: w1 = -4π, w2 = 9π.
        let (next, r) = step([3.0, 0.0, -100.0, 100.0], 0.0);
        let w1 = -4.0 * PI;
        let w2 = 9.0 * PI;
        assert_eq!(w2, 28.274333882308138);
        let t1 = (((3.0 + w1 * 0.05) + w1 * 0.05) + w1 * 0.05) + w1 * 0.05;
        // t2 = 4·(9π·0.05) ≈ 5.65, clamped to π.
        assert_eq!(bits(next), bits([t1, PI, w1, w2]), "{next:?}");
        assert_eq!(t1, 0.4867258771281655);
        assert!(!r.terminated);
    }

    #[test]
    fn env_acrobot_angles_are_clamped_not_wrapped() {
        // w1 clamps to 4π in the first sub-step and then decays by acc1·dt;
        // t1 ≈ 3 + 2.5 → π (a wrap would give ≈ -0.77), t2 ≈ -5.6 → -π.
        let (next, r) = step([3.0, 0.0, 100.0, -100.0], 0.0);
        assert_eq!(
            bits(next),
            [
                0x400921fb54442d18,
                0xc00921fb54442d18,
                0x4028dea0a053a951,
                0xc03c2c52efbef632
            ],
            "{next:?}"
        );
        assert_eq!(next[0], PI);
        assert_eq!(next[1], -PI);
        assert!(next[2] < 4.0 * PI && next[2] > 4.0 * PI - 0.5);
        assert!(next[3] > -9.0 * PI && next[3] < -9.0 * PI + 0.5);
        // (0 - cos π) - cos(-π) = 2 ≥ 1: the goal.
        assert_eq!(
            r,
            Step {
                reward: 1000.0,
                terminated: true
            }
        );
    }

    #[test]
    fn env_acrobot_goal_uses_t2_not_t1_plus_t2() {
        // (0 - cos 3) - cos 0.2 = 0.0099 < 1, although -cos 3 - cos 3.2 ≈ 1.99.
        assert!(!reached_goal(3.0, 0.2));
        // (0 - cos 3) - cos 3 = 1.98 ≥ 1, although -cos 3 - cos 6 ≈ 0.03.
        assert!(reached_goal(3.0, 3.0));
        assert!(!reached_goal(0.0, 0.0));
        // Boundary: at t1 = π/2, t2 = π the exact sum is 1, but in f64
        // 0 - cos(π/2) = -6.1e-17 and the sum rounds to 1 - 2^-53: not reached.
        assert_eq!(
            (0.0 - core_math::cos(PI / 2.0)) - core_math::cos(PI),
            0.9999999999999999
        );
        assert!(!reached_goal(PI / 2.0, PI));
        // t1 = π, t2 = π: (0 - (-1)) - (-1) = 2.
        assert!(reached_goal(PI, PI));
    }

    #[test]
    fn env_acrobot_clean_goal_is_the_tip_height() {
        let clean = Goal::TipHeight;
        // Folded: t2 = 3 swings the second link back down; the reference counts it.
        assert!(Goal::Reference.reached(3.0, 3.0));
        assert!(!clean.reached(3.0, 3.0), "tip height -cos 3 - cos 6 ≈ 0.03");
        // Straight up: t1 = π, t2 = 0, tip height 2; the reference's -cos π - cos 0 = 0.
        assert!(clean.reached(PI, 0.0));
        assert!(!Goal::Reference.reached(PI, 0.0));
        // Hanging: tip height -2.
        assert!(!clean.reached(0.0, 0.0));
        // First link horizontal, second straight up: the height is 1, not above it (in f64
        // -cos(π/2) = -6.1e-17, and the height rounds to 1 - 2^-53).
        assert!(!clean.reached(PI / 2.0, PI / 2.0));
        assert!(clean.reached(PI / 2.0 + 0.01, PI / 2.0));
    }

    #[test]
    fn env_acrobot_goal_changes_only_the_terminal_step() {
        let reference = env();
        let clean = env().with_goal(Goal::TipHeight);
        assert_eq!(reference.goal(), Goal::Reference);
        // A folded state one step from the reference's goal.
        let s = [3.0, 3.0, 0.0, 0.0];
        let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
        let ra = reference.step(&s, 0.0, &mut a);
        let rb = clean.step(&s, 0.0, &mut b);
        assert_eq!(bits(a), bits(b), "the same dynamics");
        assert!(ra.terminated && ra.reward == 1000.0, "{ra:?}");
        assert!(!rb.terminated && rb.reward == -10.0, "{rb:?}");
    }

    fn quantise(s: [f64; 4]) -> [f64; 4] {
        let mut out = [f64::NAN; 4];
        env().quantise(&s, &mut out);
        out
    }

    #[test]
    #[allow(clippy::approx_constant)] // grid literals, see `reference_grids`
    fn env_acrobot_quantise_velocities() {
        let e = 0.785398163397448;
        let w = |v: f64| {
            let q = quantise([0.0, 0.0, v, v]);
            assert_eq!(q[2], q[3]);
            q[2]
        };
        assert_eq!(w(0.0), 0.0);
        assert_eq!(w(0.39), 0.0);
        // (ε/2 + ε)/ε = 1.5 → 2; (-ε/2 + ε)/ε = 0.5 → 1: half away from zero.
        assert_eq!(w(e / 2.0), e);
        assert_eq!(w(-e / 2.0), 0.0);
        assert_eq!(w(-0.4), -e);
        assert_eq!(w(5.0), e);
        assert_eq!(w(-5.0), -e);
    }

    #[test]
    #[allow(clippy::approx_constant)] // grid literals, see `reference_grids`
    fn env_acrobot_quantise_angles() {
        let t = |v: f64| {
            let q = quantise([v, v, 0.0, 0.0]);
            assert_eq!(q[0], q[1]);
            q[0]
        };
        assert_eq!(t(0.0), 0.0);
        assert_eq!(t(0.39), 0.0);
        assert_eq!(t(0.4), 0.785398163397448);
        assert_eq!(t(1.2), 1.570796326794897);
        assert_eq!(t(-1.2), -1.570796326794897);
        assert_eq!(t(PI), 1.570796326794897);
        assert_eq!(t(-PI), -1.570796326794897);
    }
}
