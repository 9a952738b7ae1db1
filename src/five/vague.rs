//! The vague environment of one dimension (docs/friq-spec.md 2.5) and the one-dimension scaled
//! distance δ (docs/friq-spec.md 2.7).
//!
//! A [`VagueEnv`] owns a universe, the steepness sampled on it, and the VE array built from
//! them, either cumulatively or, when some sample is infinite, per interval. It also decides
//! whether the fast (\[C\] fixres) snapping path is allowed on this dimension.

use super::error::FiveError;
use super::scaling::{Sampling, ScalingFunction};
use super::universe::Universe;

/// How the VE array is laid out (docs/friq-spec.md 2.5).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VeMode {
    /// No infinite sample: `VE[j]` is the scaled distance from `U[0]` to `U[j]`.
    Cumulative,
    /// Some sample is infinite: `VE[0] = -1` (a marker) and `VE[j]` is the scaled length of the
    /// interval `[U[j-1], U[j]]`.
    PerInterval,
}

/// Which snapping rule maps crisp values to universe indices (docs/friq-spec.md 2.6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SnapPath {
    /// \[M\] general snapping, [`Universe::snap_nearest`]: valid for any universe and scaling.
    #[default]
    General,
    /// \[C\] fixres snapping, [`Universe::snap_fixed`]: the reference behaviour, allowed only on
    /// fixed-step universes with constant finite steepness ([`VagueEnv::supports_fast_snap`]).
    Fast,
}

/// The vague environment of one antecedent dimension (docs/friq-spec.md 2.5).
#[derive(Debug, Clone, PartialEq)]
pub struct VagueEnv {
    universe: Universe,
    samples: Vec<f64>,
    values: Vec<f64>,
    mode: VeMode,
    constant: Option<f64>,
}

impl VagueEnv {
    /// Samples `scaling` on `universe` (docs/friq-spec.md 2.3) and builds the VE (2.5).
    ///
    /// # Errors
    /// An invalid sampling coefficient, or a NaN sample (see [`VagueEnv::from_samples`]).
    pub fn new(
        universe: Universe,
        scaling: &ScalingFunction,
        sampling: Sampling,
    ) -> Result<Self, FiveError> {
        let samples = scaling.sample(&universe, sampling)?;
        Self::from_samples(universe, samples)
    }

    /// Constant steepness `s` on `universe` (docs/friq-spec.md 3.2: every FRIQ dimension is built
    /// this way, one scaling point per grid value with the same steepness).
    ///
    /// # Errors
    /// `s` negative or not finite.
    pub fn constant(universe: Universe, s: f64) -> Result<Self, FiveError> {
        Self::new(universe, &ScalingFunction::constant(s)?, Sampling::Linear)
    }

    /// Builds the VE from one steepness sample per universe point (docs/friq-spec.md 2.5):
    /// - no infinite sample (cumulative mode): `VE[0] = 0`,
    ///   `VE[j+1] = VE[j] + ((U[j+1]-U[j])·(s[j]+s[j+1]))·0.5`, summed sequentially;
    /// - some `+inf` sample (per-interval mode): `VE[0] = -1`,
    ///   `VE[j+1] = ((U[j+1]-U[j])·(s[j]+s[j+1]))·0.5`, each entry on its own.
    ///
    /// # Errors
    /// Not one sample per universe point, or a sample that is negative or NaN.
    pub fn from_samples(universe: Universe, samples: Vec<f64>) -> Result<Self, FiveError> {
        if samples.len() != universe.len() {
            return Err(FiveError::SampleCountMismatch {
                expected: universe.len(),
                got: samples.len(),
            });
        }
        if let Some((index, &value)) = samples
            .iter()
            .enumerate()
            .find(|&(_, &s)| s.is_nan() || s < 0.0)
        {
            return Err(FiveError::InvalidSample { index, value });
        }
        let u = universe.points();
        let mode = if samples.iter().any(|s| s.is_infinite()) {
            VeMode::PerInterval
        } else {
            VeMode::Cumulative
        };
        let mut values = Vec::with_capacity(u.len());
        match mode {
            VeMode::Cumulative => {
                values.push(0.0);
                for j in 0..u.len() - 1 {
                    let prev = values[j];
                    values.push(prev + ((u[j + 1] - u[j]) * (samples[j] + samples[j + 1])) * 0.5);
                }
            }
            VeMode::PerInterval => {
                values.push(-1.0);
                for j in 0..u.len() - 1 {
                    values.push(((u[j + 1] - u[j]) * (samples[j] + samples[j + 1])) * 0.5);
                }
            }
        }
        let first = samples[0];
        let constant = (first.is_finite() && samples.iter().all(|&s| s == first)).then_some(first);
        Ok(Self {
            universe,
            samples,
            values,
            mode,
            constant,
        })
    }

    /// The universe.
    pub fn universe(&self) -> &Universe {
        &self.universe
    }

    /// The sampled steepness, one value per universe point.
    pub fn samples(&self) -> &[f64] {
        &self.samples
    }

    /// The VE array (docs/friq-spec.md 2.5).
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Cumulative or per-interval (docs/friq-spec.md 2.5).
    pub fn mode(&self) -> VeMode {
        self.mode
    }

    /// The steepness when every sample is the same finite value.
    pub fn constant_steepness(&self) -> Option<f64> {
        self.constant
    }

    /// Whether [`SnapPath::Fast`] is allowed: a fixed-step universe with constant finite
    /// steepness, the configuration the \[C\] reference (FIXRES, NOINF) was validated on.
    pub fn supports_fast_snap(&self) -> bool {
        self.universe.is_fixed_step() && self.constant.is_some()
    }

    /// Universe index of `p` by the given rule (docs/friq-spec.md 2.6): O(log L) for
    /// [`SnapPath::General`], O(1) for [`SnapPath::Fast`]. Does not check that the fast path is
    /// allowed; the engine does that once.
    pub fn snap(&self, p: f64, path: SnapPath) -> usize {
        match path {
            SnapPath::General => self.universe.snap_nearest(p),
            SnapPath::Fast => self.universe.snap_fixed(p),
        }
    }

    /// δ(p1, p2), the scaled distance in this dimension (docs/friq-spec.md 2.7): 0 when either point
    /// is NaN ("don't care"); otherwise, with `i1`, `i2` the indices snapped by `path`,
    /// `|VE[i2] - VE[i1]|` in cumulative mode, and in per-interval mode `Σ VE[lo+1..=hi]`
    /// summed in ascending order, or `-(number of inf entries)` when that sum is `+inf`.
    /// O(log L) or O(1) snapping, plus O(|i2-i1|) in per-interval mode.
    pub fn delta(&self, p1: f64, p2: f64, path: SnapPath) -> f64 {
        if p1.is_nan() || p2.is_nan() {
            return 0.0;
        }
        self.delta_between(self.snap(p1, path), self.snap(p2, path))
    }

    /// δ between two universe indices (docs/friq-spec.md 2.7):
    /// - cumulative mode: `|VE[i2] - VE[i1]|`, O(1);
    /// - per-interval mode: `Σ VE[lo+1..=hi]` summed in ascending order, O(|i2-i1|); when that sum
    ///   is `+inf` the result is `-(number of inf entries)`.
    ///
    /// # Panics
    /// If an index is not below the universe length (an internal invariant: indices come from
    /// snapping).
    pub(crate) fn delta_between(&self, i1: usize, i2: usize) -> f64 {
        let ve = &self.values;
        match self.mode {
            VeMode::Cumulative => (ve[i2] - ve[i1]).abs(),
            VeMode::PerInterval => {
                let (lo, hi) = if i1 <= i2 { (i1, i2) } else { (i2, i1) };
                let range = &ve[lo + 1..=hi];
                let sum = range.iter().fold(0.0, |acc, &v| acc + v);
                if sum == f64::INFINITY {
                    -(range.iter().filter(|&&v| v == f64::INFINITY).count() as f64)
                } else {
                    sum
                }
            }
        }
    }

    /// Whether δ of two different universe points never squares to 0, so that an exact hit
    /// (distance 0, docs/friq-spec.md 3.6) between points without "don't care" is one of
    /// equal indices. In cumulative mode `VE` must strictly increase with every adjacent gap's
    /// square above 0: a wider gap rounds to no less, and its square to no less. In
    /// per-interval mode every interval's scaled length `VE[j]` (j ≥ 1) must be `+inf` (its
    /// sums give a negative δ, a negative distance) or above 0 with its square above 0: a
    /// finite sum of them is at least each of them. False for anything else (a NaN, a zero
    /// gap), where hits are found by distance.
    pub(crate) fn points_distinct(&self) -> bool {
        let ve = &self.values;
        let square = |v: f64| v * v > 0.0;
        match self.mode {
            VeMode::Cumulative => ve.windows(2).all(|w| w[1] > w[0] && square(w[1] - w[0])),
            VeMode::PerInterval => ve
                .iter()
                .skip(1)
                .all(|&v| v == f64::INFINITY || (v > 0.0 && square(v))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::scaling::{Breakpoints, ScalingPoint};
    use super::*;

    fn last(ve: &VagueEnv) -> f64 {
        ve.values()[ve.values().len() - 1]
    }

    fn constant(min: f64, max: f64, step: f64, s: f64) -> VagueEnv {
        VagueEnv::constant(Universe::fixed_step(min, max, step).unwrap(), s).unwrap()
    }

    // The steepness literal is copied from the spec as written.
    #[allow(clippy::excessive_precision)]
    #[test]
    fn cart_pole_ve_end_values_match_spec() {
        // docs/friq-spec.md 4.1, L = 1001 everywhere; the action steepness is (21-1)/2 = 10.
        let cases = [
            (8.0, 0.016, 1.0, 15.999999999999996),
            (16.0, 0.032, 1.0, 31.999999999999993),
            (
                std::f64::consts::FRAC_PI_2, // 1.5707963267948966 in the spec
                0.0031415926535897933,
                21.485917317405871,
                67.50000000000013,
            ),
            (8.0, 0.016, 1.0, 15.999999999999996),
            (4.0, 0.008, 10.0, 79.99999999999864),
        ];
        for (max, step, s, want) in cases {
            let want: f64 = want;
            let ve = constant(-max, max, step, s);
            assert_eq!(ve.universe().len(), 1001);
            assert_eq!(
                last(&ve).to_bits(),
                want.to_bits(),
                "range ±{max}, step {step}"
            );
            assert_eq!(ve.mode(), VeMode::Cumulative);
            assert!(ve.supports_fast_snap());
        }
    }

    #[test]
    fn mountain_car_ve_end_values_match_spec() {
        // docs/friq-spec.md 4.2, L = 41; the action steepness is (3-1)/2 = 1.
        for (max, step, want) in [(2.0, 0.1, 4.0f64), (0.1, 0.005, 0.20000000000000007)] {
            let ve = constant(-max, max, step, 1.0);
            assert_eq!(ve.universe().len(), 41);
            assert_eq!(
                last(&ve).to_bits(),
                want.to_bits(),
                "range ±{max}, step {step}"
            );
        }
    }

    #[test]
    fn non_uniform_partition_ve_and_delta() {
        // Samples [1, 1, 0.75, 1, 1] (see the scaling tests) on U = 0..=4:
        // VE = [0, 1, 1 + 1.75/2 = 1.875, 1.875 + 0.875 = 2.75, 2.75 + 1 = 3.75].
        let f = ScalingFunction::from_sets(&[
            Breakpoints::Triangle(0.0, 1.0, 2.0),
            Breakpoints::Triangle(1.0, 3.0, 4.0),
            Breakpoints::Triangle(3.0, 4.0, 4.0),
        ])
        .unwrap();
        let u = Universe::fixed_step(0.0, 4.0, 1.0).unwrap();
        let ve = VagueEnv::new(u, &f, Sampling::Linear).unwrap();
        assert_eq!(ve.values(), &[0.0, 1.0, 1.875, 2.75, 3.75]);
        assert_eq!(ve.mode(), VeMode::Cumulative);
        assert!(!ve.supports_fast_snap(), "steepness is not constant");
        assert_eq!(ve.delta(3.0, 1.2, SnapPath::General), 1.75);
        assert_eq!(ve.delta(1.2, 3.0, SnapPath::General), 1.75);
        assert_eq!(ve.delta(f64::NAN, 3.0, SnapPath::General), 0.0);
        assert_eq!(ve.delta(3.0, f64::NAN, SnapPath::General), 0.0);
    }

    #[test]
    fn zero_width_side_switches_to_per_interval_mode() {
        // Triangles (0, 0, 2) and (2, 4, 4) give points (0, inf, 0.5) and (4, 0.5, inf).
        // On U = -1..=4 the sample at -1 < p_1 is s_left(0) = inf; the rest are 0.5
        // (U[5] = 4 = p_last at j = L-1 takes s_left(4) = 0.5).
        let f = ScalingFunction::from_sets(&[
            Breakpoints::Triangle(0.0, 0.0, 2.0),
            Breakpoints::Triangle(2.0, 4.0, 4.0),
        ])
        .unwrap();
        let u = Universe::fixed_step(-1.0, 4.0, 1.0).unwrap();
        let ve = VagueEnv::new(u, &f, Sampling::Linear).unwrap();
        let inf = f64::INFINITY;
        assert_eq!(ve.samples(), &[inf, 0.5, 0.5, 0.5, 0.5, 0.5]);
        assert_eq!(ve.mode(), VeMode::PerInterval);
        // VE[0] = -1 marker; VE[1] = (1*(inf+0.5))*0.5 = inf; VE[j] = (1*(0.5+0.5))*0.5 = 0.5.
        assert_eq!(ve.values(), &[-1.0, inf, 0.5, 0.5, 0.5, 0.5]);
        // δ(1, 3) = VE[3] + VE[4] = 1 (indices 2 and 4).
        assert_eq!(ve.delta(1.0, 3.0, SnapPath::General), 1.0);
        // δ(-1, 1) = VE[1] + VE[2] = inf, one inf entry: -1.
        assert_eq!(ve.delta(-1.0, 1.0, SnapPath::General), -1.0);
        assert_eq!(ve.delta(1.0, -1.0, SnapPath::General), -1.0);
        assert_eq!(ve.delta(2.0, 2.0, SnapPath::General), 0.0);
    }

    #[test]
    fn per_interval_counts_every_inf_entry() {
        let u = Universe::fixed_step(0.0, 3.0, 1.0).unwrap();
        let inf = f64::INFINITY;
        let ve = VagueEnv::from_samples(u, vec![inf, inf, 1.0, 1.0]).unwrap();
        assert_eq!(ve.values(), &[-1.0, inf, inf, 1.0]);
        assert_eq!(ve.delta(0.0, 3.0, SnapPath::General), -2.0);
        assert_eq!(ve.delta(2.0, 3.0, SnapPath::General), 1.0);
    }

    #[test]
    fn nan_samples_are_rejected() {
        // A zero-width right side facing a finite left side: ((0.5-inf)/2)*(u-0) + inf = NaN.
        let f = ScalingFunction::new(vec![
            ScalingPoint::new(0.0, 1.0, f64::INFINITY).unwrap(),
            ScalingPoint::new(2.0, 0.5, 0.5).unwrap(),
        ])
        .unwrap();
        let u = Universe::fixed_step(0.0, 2.0, 1.0).unwrap();
        assert!(matches!(
            VagueEnv::new(u.clone(), &f, Sampling::Linear),
            Err(FiveError::InvalidSample { index: 0, .. })
        ));
        assert_eq!(
            VagueEnv::from_samples(u, vec![1.0])
                .unwrap_err()
                .to_string(),
            "expected 3 scaling samples, one per universe point, got 1"
        );
    }

    #[test]
    fn points_are_distinct_unless_a_gap_squares_to_zero() {
        let u = || Universe::fixed_step(0.0, 3.0, 1.0).unwrap();
        let env = |samples: Vec<f64>| VagueEnv::from_samples(u(), samples).unwrap();
        assert!(env(vec![1.0; 4]).points_distinct());
        assert!(env(vec![f64::INFINITY, f64::INFINITY, 1.0, 1.0]).points_distinct());
        // A zero steepness between points 1 and 2 (cumulative and per-interval), and gaps
        // whose squares underflow.
        assert!(!env(vec![1.0, 0.0, 0.0, 1.0]).points_distinct());
        assert!(!env(vec![f64::INFINITY, 1.0, 0.0, 0.0]).points_distinct());
        assert!(!env(vec![1e-170; 4]).points_distinct());
        assert!(env(vec![1e-150; 4]).points_distinct());
    }
}
