//! Mountain car (docs/friq-spec.md section 4.2).
//!
//! State (x, v); action scaling 1, so the action value is the push.

use super::{AxisRule, EnvError, Environment, GridQuantiser, StateGrid, Step};

/// Registry name (spec 4.2).
pub const NAME: &str = "mountaincar";

/// Number of state dimensions: (x, v) (spec 4.2).
pub const STATE_DIMS: usize = 2;

/// Start state s0 = (-0.5, 0) (spec 4.2).
pub const START: [f64; STATE_DIMS] = [-0.5, 0.0];

/// Velocity bound: v is clamped to [-0.07, 0.07] (spec 4.2).
const V_MAX: f64 = 0.07;

/// The left wall: x ≤ -1.5 is set to -1.5 with v = 0 (spec 4.2).
const X_WALL: f64 = -1.5;

/// The goal: x ≥ 0.45 ends the episode with r = +1000 (spec 4.2).
const X_GOAL: f64 = 0.45;

/// The mountain-car benchmark (spec 4.2).
///
/// ```
/// use friq::env::{Environment, MountainCar, StateGrid};
///
/// let rb = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// # let grid = |d: &friq::model::Dimension| StateGrid {
/// #     values: d.grid(),
/// #     step: d.grid_step().unwrap(),
/// # };
/// let grids: Vec<StateGrid> = rb.states.iter().map(grid).collect();
/// let car = MountainCar::new(&grids)?;
/// assert_eq!(car.start(), [-0.5, 0.0]);
/// let mut next = [0.0; 2];
/// car.step(car.start(), -1.0, &mut next);
/// assert!(next[1] < 0.0); // pushed left
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct MountainCar {
    quantiser: GridQuantiser,
}

impl MountainCar {
    /// Builds mountain car for a rule-base with the given state grids
    /// (spec 4.2), which it quantises onto.
    ///
    /// # Errors
    /// [`EnvError::DimensionMismatch`] unless there are exactly 2 grids;
    /// [`EnvError::InvalidGrid`] for an empty, unsorted or non-finite grid or
    /// a step that is not positive and finite.
    pub fn new(grids: &[StateGrid]) -> Result<Self, EnvError> {
        Ok(Self {
            quantiser: GridQuantiser::new(NAME, STATE_DIMS, grids)?,
        })
    }
}

/// The grids of the reference rule file (spec 4.2): x and v with their steps
/// ε_k, as decimal literals (MATLAB's colon ranges differ in the last bits).
pub fn reference_grids() -> Vec<StateGrid> {
    vec![
        StateGrid {
            values: vec![
                -1.5, -1.295, -1.09, -0.885, -0.68, -0.475, -0.27, -0.065, 0.14, 0.345,
            ],
            step: 0.205,
        },
        StateGrid {
            values: vec![-0.07, -0.042, -0.014, 0.014, 0.042, 0.07],
            step: 0.028,
        },
    ]
}

impl Environment for MountainCar {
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
        let &[x, v] = <&[f64; STATE_DIMS]>::try_from(state).expect("mountain-car state");
        let next = <&mut [f64; STATE_DIMS]>::try_from(next).expect("mountain-car next state");

        // Spec 4.2, parenthesised as written; the action scaling is 1.
        let v2 = ((v + 0.001 * action) + (-0.0025 * core_math::cos(3.0 * x))) * 0.999;
        // The spec applies the lower bound first; with -0.07 < 0.07 that is
        // the same as `clamp` for every input (NaN stays NaN in both).
        let mut v2 = v2.clamp(-V_MAX, V_MAX);
        let mut x2 = x + v2;
        // The left wall stops the car dead; ≤, so landing exactly on -1.5
        // also zeroes v (spec 4.2).
        if x2 <= X_WALL {
            x2 = X_WALL;
            v2 = 0.0;
        }
        *next = [x2, v2];

        if x2 >= X_GOAL {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn env() -> MountainCar {
        MountainCar::new(&reference_grids()).unwrap()
    }

    fn step(s: [f64; 2], a: f64) -> ([f64; 2], Step) {
        let mut next = [f64::NAN; 2];
        let r = env().step(&s, a, &mut next);
        (next, r)
    }

    fn bits(v: [f64; 2]) -> [u64; 2] {
        v.map(f64::to_bits)
    }

    /// From s0 = (-0.5, 0): cos(3·-0.5) = cos(-1.5) = 0.0707372016677029, so
    /// v' = ((0 + 0.001·a) - 0.0025·0.0707…)·0.999 and x' = -0.5 + v'.
    #[test]
    fn env_mountaincar_step_from_start_each_action() {
        let c = core_math::cos(-1.5);
        assert_eq!(c.to_bits(), 0x3fb21bd54fc5f9a7);
        let expected = [
            (-1.0, [0xbfe009a18cf6d2ae, 0xbf534319eda55cc5]),
            (0.0, [0xbfe001727eec4df0, 0xbf2727eec4df0220]),
            (1.0, [0xbfdff286e1c39264, 0x3f4af23c78db3879]),
        ];
        for (a, want) in expected {
            let (next, r) = step(START, a);
            let v2 = ((0.0 + 0.001 * a) + (-0.0025 * c)) * 0.999;
            assert_eq!(next, [-0.5 + v2, v2], "a = {a}");
            assert_eq!(bits(next), want, "a = {a}: {next:?}");
            assert_eq!(
                r,
                Step {
                    reward: -10.0,
                    terminated: false
                }
            );
        }
    }

    /// A state where regrouping the velocity update (`v + (0.001·a + g)`,
    /// `(v + g) + 0.001·a`, or distributing the `·0.999`) changes the result;
    /// bits from an independent evaluation (Python + mpmath).
    #[test]
    fn env_mountaincar_step_pins_the_evaluation_order() {
        let (next, _) = step([-0.016, 0.0084], 1.0);
        assert_eq!(
            bits(next),
            [0xbf82a521573b70c8, 0x3f7c3ef49d4fc660],
            "{next:?}"
        );
    }

    /// A state where this machine's glibc `cos` (what `f64::cos` calls) is
    /// off by one ulp from the correctly rounded cos(3x) that spec 3.8
    /// requires, and the difference survives into v'. Bits from Python +
    /// mpmath.
    #[test]
    fn env_mountaincar_uses_correctly_rounded_cos() {
        assert_eq!(core_math::cos(3.0 * -0.754).to_bits(), 0xbfe4661d1a3f8fa9);
        let (next, _) = step([-0.754, -0.0056], 1.0);
        assert_eq!(
            bits(next),
            [0xbfe8395f0cb8f516, 0xbf689a711311c1e3],
            "{next:?}"
        );
    }

    #[test]
    fn env_mountaincar_velocity_is_clamped() {
        // (0.0799 + 0.001 - 0.0025)·0.999 = 0.0783 → 0.07.
        let (next, r) = step([0.0, 0.0799], 1.0);
        assert_eq!(next, [0.07, 0.07]);
        assert!(!r.terminated);
        // (-0.08 - 0.001 - 0.0025)·0.999 = -0.0834 → -0.07.
        let (next, r) = step([0.0, -0.08], -1.0);
        assert_eq!(next, [-0.07, -0.07]);
        assert_eq!(r.reward, -10.0);
    }

    #[test]
    fn env_mountaincar_left_wall_stops_the_car() {
        // v' clamps to -0.07, x' = -1.52 ≤ -1.5.
        let (next, r) = step([-1.45, -0.07], -1.0);
        assert_eq!(bits(next), bits([-1.5, 0.0]));
        assert_eq!(r.reward, -10.0);
        assert!(!r.terminated);
        // Landing exactly on the wall: -1.43 + -0.07 == -1.5 in f64, and the
        // test is ≤, so v is zeroed too.
        assert_eq!(-1.43 + -0.07, -1.5);
        let (next, _) = step([-1.43, -0.08], -1.0);
        assert_eq!(bits(next), bits([-1.5, 0.0]));
        // Just short of the wall nothing happens.
        let (next, _) = step([-1.43, -0.07], -1.0);
        assert_eq!(
            bits(next),
            [0xbff7ff9c9123a5c0, 0xbfb1e54e30f2adf8],
            "{next:?}"
        );
    }

    #[test]
    fn env_mountaincar_goal() {
        let (next, r) = step([0.4, 0.05], 1.0);
        assert_eq!(bits(next), [0x3fdccd8565cc0dd0, 0x3fa99f5e6193a1b4]);
        assert!(next[0] >= 0.45);
        assert_eq!(
            r,
            Step {
                reward: 1000.0,
                terminated: true
            }
        );
        // x' = 0.45 exactly is already the goal (≥): 0.38 + 0.07 == 0.45.
        assert_eq!(0.38 + 0.07, 0.45);
        let (next, r) = step([0.38, 0.08], 1.0);
        assert_eq!(next, [0.45, 0.07]);
        assert!(r.terminated);
        assert_eq!(r.reward, 1000.0);
    }

    fn quantise(s: [f64; 2]) -> [f64; 2] {
        let mut out = [f64::NAN; 2];
        env().quantise(&s, &mut out);
        out
    }

    #[test]
    fn env_mountaincar_quantise_velocity() {
        // (0 + 0.07)/0.028 is exactly 2.5 in f64; half away from zero gives 3,
        // so v = 0 quantises to 0.014 (spec 3.7 relies on this).
        assert_eq!((0.0 + 0.07) / 0.028, 2.5);
        assert_eq!(quantise([-0.5, 0.0])[1], 0.014);
        assert_eq!(quantise([-0.5, 0.0139])[1], 0.014);
        assert_eq!(quantise([-0.5, -0.0141])[1], -0.014);
        assert_eq!(quantise([-0.5, -0.007])[1], -0.014);
        // Clamped at both ends.
        assert_eq!(quantise([-0.5, 0.5])[1], 0.07);
        assert_eq!(quantise([-0.5, -0.5])[1], -0.07);
    }

    #[test]
    fn env_mountaincar_quantise_position() {
        // (-0.5 + 1.5)/0.205 = 4.88 → 5.
        assert_eq!(quantise([-0.5, 0.0])[0], -0.475);
        assert_eq!(quantise([-1.5, 0.0])[0], -1.5);
        assert_eq!(quantise([-2.0, 0.0])[0], -1.5);
        assert_eq!(quantise([0.45, 0.0])[0], 0.345);
        assert_eq!(quantise([1.0, 0.0])[0], 0.345);
    }
}
