//! Universes of discourse (docs/friq-spec.md 2.1) and snapping a crisp value to a universe index
//! (docs/friq-spec.md 2.6).
//!
//! This module owns the sorted grid `U` of one dimension, its mean spacing `h = D/(L-1)`, and both
//! snapping rules: [`Universe::snap_nearest`] (the general \[M\] rule) and [`Universe::snap_fixed`]
//! (the \[C\] fixres rule used by the reference).

use super::error::{FiveError, MAX_UNIVERSE_LEN};

/// A sorted, strictly increasing grid of finite `f64` points (docs/friq-spec.md 2.1).
#[derive(Debug, Clone, PartialEq)]
pub struct Universe {
    points: Vec<f64>,
    /// `h = D/(L-1)` with `D = U[L-1] - U[0]` (NaN when `L == 1`).
    h: f64,
    /// The generator step, when the universe was built by [`Universe::fixed_step`] with a range
    /// that is a whole number of steps.
    step: Option<f64>,
}

impl Universe {
    /// Fixed-step universe over `[min, max]` (docs/friq-spec.md 2.1, the \[C\] generator).
    ///
    /// `L = round((max-min)/step) + 1` (round half away from zero).
    /// - When `min == -max`, this is exactly the spec 2.1 generator:
    ///   `from = -(((L-1) as f64)·step)/2`, `U[i] = from + step·i` for `i in 0..=L/2`, and
    ///   `U[i] = -U[L-1-i]` for the rest. The generated end points may differ from `±max` in the
    ///   last bits; that is intended.
    /// - Otherwise `U[i] = min + step·i` and `U[L-1] = max`.
    ///
    /// The result counts as fixed-step ([`Universe::is_fixed_step`]) when it is symmetric, or
    /// when `(max-min)/step` is within `1e-9` (relative) of a whole number.
    ///
    /// # Errors
    /// Non-positive or non-finite `step`, non-finite bounds or `min > max`, more than
    /// [`MAX_UNIVERSE_LEN`] points, or a grid that rounding leaves not strictly increasing.
    pub fn fixed_step(min: f64, max: f64, step: f64) -> Result<Self, FiveError> {
        if step.is_nan() || step <= 0.0 || step.is_infinite() {
            return Err(FiveError::InvalidStep(step));
        }
        if !min.is_finite() || !max.is_finite() || min > max {
            return Err(FiveError::InvalidBounds { min, max });
        }
        let ratio = (max - min) / step;
        let steps = ratio.round();
        if steps.is_nan() || steps >= MAX_UNIVERSE_LEN as f64 {
            return Err(FiveError::UniverseTooLarge(steps + 1.0));
        }
        let len = steps as usize + 1;
        let symmetric = min == -max;
        let points = if symmetric {
            symmetric_grid(len, step)
        } else {
            let mut points: Vec<f64> = (0..len).map(|i| min + step * i as f64).collect();
            points[len - 1] = max;
            points
        };
        check_points(&points)?;
        let whole = (ratio - steps).abs() <= 1e-9 * steps.max(1.0);
        let step = (symmetric || whole).then_some(step);
        Ok(Self::build(points, step))
    }

    /// Universe from explicit points (docs/friq-spec.md 2.1 "sorted grid"). The points must be finite
    /// and strictly increasing; they are not sorted for you. Such a universe never counts as
    /// fixed-step, so the fast snapping path is not available on it.
    ///
    /// # Errors
    /// No points, a non-finite point, or points that are not strictly increasing.
    pub fn from_points(points: Vec<f64>) -> Result<Self, FiveError> {
        if points.len() > MAX_UNIVERSE_LEN {
            return Err(FiveError::UniverseTooLarge(points.len() as f64));
        }
        check_points(&points)?;
        Ok(Self::build(points, None))
    }

    fn build(points: Vec<f64>, step: Option<f64>) -> Self {
        let len = points.len();
        let h = (points[len - 1] - points[0]) / (len - 1) as f64;
        Self { points, h, step }
    }

    /// The grid points `U[0..L]`.
    pub fn points(&self) -> &[f64] {
        &self.points
    }

    /// Number of points `L` (at least 1).
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Always `false`: a universe has at least one point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// `U[0]`.
    pub fn min(&self) -> f64 {
        self.points[0]
    }

    /// `U[L-1]`.
    pub fn max(&self) -> f64 {
        self.points[self.points.len() - 1]
    }

    /// `h = D/(L-1)` (docs/friq-spec.md 2.1); NaN for a one-point universe.
    pub fn h(&self) -> f64 {
        self.h
    }

    /// The generator step of a fixed-step universe, else `None`.
    pub fn step(&self) -> Option<f64> {
        self.step
    }

    /// Whether the fast (\[C\] fixres) snapping rule is meaningful on this universe.
    pub fn is_fixed_step(&self) -> bool {
        self.step.is_some()
    }

    /// docs/friq-spec.md 2.6 \[M\] general snapping: the first index minimising `|U[i]-p|`, so ties go
    /// to the lower index.
    ///
    /// Returns exactly what a linear scan (`best = 0; replace when strictly smaller`) returns,
    /// including rounding ties between non-adjacent points and the degenerate inputs: NaN gives
    /// 0, and so does `+inf` (every `|U[i]-p|` is `inf`, so the first index wins).
    ///
    /// O(log L): a binary search finds the neighbours of `p`; when the lower side wins, a second
    /// binary search finds the start of its run of equal rounded distances (the computed
    /// distances are monotone on each side of `p`, because rounding is monotone).
    ///
    /// On a fixed-step universe both searches start with a guess from `(p − U[0])/h`, taken
    /// only when the neighbouring points confirm it (O(1) then).
    pub fn snap_nearest(&self, p: f64) -> usize {
        let u = &self.points;
        let i = self.lower_bound(p);
        if i == 0 {
            // p <= U[0], or p is NaN: the distances never decrease from index 0 on.
            return 0;
        }
        let d_lo = p - u[i - 1];
        if i == u.len() || d_lo <= u[i] - p {
            // The best lower-side distance; find the first index reaching it: `i − 1` itself
            // unless the point before is as near (a rounding tie far from 0).
            if i == 1 || p - u[i - 2] > d_lo {
                i - 1
            } else {
                u[..i].partition_point(|&x| p - x > d_lo)
            }
        } else {
            i
        }
    }

    /// The number of points below `p` (`partition_point(|x| x < p)`): on a fixed-step
    /// universe the index `ceil((p − U[0])/h)` when the points around it confirm it, else a
    /// binary search.
    #[inline]
    fn lower_bound(&self, p: f64) -> usize {
        let u = &self.points;
        if self.step.is_some() && u.len() > 1 {
            let t = (p - u[0]) / self.h;
            if t >= 0.0 && t < u.len() as f64 {
                // ceil(t) by the cast, without a call to `ceil`.
                let g = t as usize;
                let g = g + usize::from((g as f64) < t);
                // Sorted points: `g` is the count iff U[g−1] < p <= U[g] (U[len] as +inf).
                let below = g == 0 || u[g - 1] < p;
                // (p is no NaN here: t would be NaN.)
                let above = g == u.len() || u[g] >= p;
                if below && above {
                    return g;
                }
            }
        }
        u.partition_point(|&x| x < p)
    }

    /// docs/friq-spec.md 2.6 \[C\] fixres snapping (the reference rule), O(1):
    /// `ℓ = trunc((p-U[0])/h)`; `ℓ < 0` gives 0 and `ℓ >= L` gives `L-1`; otherwise `ℓ` when
    /// `|U[ℓ]-p| <= |U[ℓ+1]-p|`, else `ℓ+1`, reading `U[L]` as `+inf`.
    ///
    /// NaN gives 0; a one-point universe always gives 0. Only meaningful on fixed-step
    /// universes; near a cell edge it can differ from [`Universe::snap_nearest`].
    pub fn snap_fixed(&self, p: f64) -> usize {
        let u = &self.points;
        let len = u.len();
        if len == 1 {
            return 0;
        }
        let t = (p - u[0]) / self.h;
        // `trunc(t) < 0` or NaN gives 0. A `t` in (-1, 0) truncates to 0, whose neighbour test
        // below keeps 0 as well (`p < U[0] < U[1]`), so every `t < 0` can return here; the
        // rest truncates by the cast (no call to `trunc`).
        if t.is_nan() || t < 0.0 {
            return 0;
        }
        if t >= len as f64 {
            return len - 1;
        }
        let l = t as usize;
        let next = if l + 1 < len { u[l + 1] } else { f64::INFINITY };
        if (u[l] - p).abs() <= (next - p).abs() {
            l
        } else {
            l + 1
        }
    }
}

/// The spec 2.1 generator for `len` points and step `step`.
fn symmetric_grid(len: usize, step: f64) -> Vec<f64> {
    let from = -(((len - 1) as f64) * step) / 2.0;
    let mut points = vec![0.0; len];
    for (i, point) in points.iter_mut().enumerate().take(len / 2 + 1) {
        *point = from + step * i as f64;
    }
    for i in len / 2 + 1..len {
        points[i] = -points[len - 1 - i];
    }
    points
}

fn check_points(points: &[f64]) -> Result<(), FiveError> {
    if points.is_empty() {
        return Err(FiveError::EmptyUniverse);
    }
    for (index, &value) in points.iter().enumerate() {
        if !value.is_finite() {
            return Err(FiveError::NonFinitePoint { index, value });
        }
        if index > 0 && points[index - 1] >= value {
            return Err(FiveError::UnsortedPoints {
                index,
                prev: points[index - 1],
                next: value,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The specification of `snap_nearest`: a linear scan keeping the first minimum.
    fn linear_scan(u: &[f64], p: f64) -> usize {
        let mut best = 0;
        let mut best_d = (u[0] - p).abs();
        for (i, &x) in u.iter().enumerate().skip(1) {
            let d = (x - p).abs();
            if d < best_d {
                best = i;
                best_d = d;
            }
        }
        best
    }

    #[test]
    fn symmetric_generator_matches_spec_formula() {
        // L = 5, step 0.1: from = -(4*0.1)/2 = -0.2; U[0..=2] = from + 0.1*i; U[3..] mirrored.
        let u = Universe::fixed_step(-0.2, 0.2, 0.1).unwrap();
        let from = -(4.0 * 0.1) / 2.0;
        let lower = [from, from + 0.1, from + 0.1 * 2.0];
        let expected = [lower[0], lower[1], lower[2], -lower[1], -lower[0]];
        assert_eq!(u.points(), &expected);
        assert_eq!(u.step(), Some(0.1));
        // from + 0.2 is not exactly 0 in f64: the middle point is computed, not mirrored.
        assert_eq!(u.points()[2].to_bits(), (from + 0.2).to_bits());
    }

    #[test]
    fn even_length_generator_mirrors_after_half() {
        // L = 4: i = 0..=2 are computed, U[3] = -U[0].
        let u = Universe::fixed_step(-1.5, 1.5, 1.0).unwrap();
        assert_eq!(u.points(), &[-1.5, -0.5, 0.5, 1.5]);
    }

    #[test]
    fn offset_generator_ends_at_max() {
        let u = Universe::fixed_step(0.0, 1.0, 0.3).unwrap();
        // L = round(3.33) + 1 = 4; the last point is max, so the grid is not fixed-step.
        assert_eq!(u.points(), &[0.0, 0.3, 0.6, 1.0]);
        assert!(!u.is_fixed_step());
        let u = Universe::fixed_step(0.0, 4.0, 1.0).unwrap();
        assert_eq!(u.points(), &[0.0, 1.0, 2.0, 3.0, 4.0]);
        assert!(u.is_fixed_step());
        assert_eq!(u.h(), 1.0);
    }

    #[test]
    fn cart_pole_theta_universe_has_1001_points() {
        // ±1.5707963267948966 (spec 4.1) is FRAC_PI_2.
        let half_pi = std::f64::consts::FRAC_PI_2;
        let u = Universe::fixed_step(-half_pi, half_pi, 0.0031415926535897933).unwrap();
        assert_eq!(u.len(), 1001);
        assert_eq!(u.points()[0], -u.points()[1000]);
    }

    #[test]
    fn constructor_errors_name_the_problem() {
        let e = Universe::fixed_step(-1.0, 1.0, 0.0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "universe step must be positive and finite, got 0"
        );
        assert!(matches!(
            Universe::fixed_step(1.0, -1.0, 0.1),
            Err(FiveError::InvalidBounds { .. })
        ));
        assert!(matches!(
            Universe::fixed_step(0.0, 1e300, 1e-300),
            Err(FiveError::UniverseTooLarge(_))
        ));
        assert_eq!(
            Universe::from_points(vec![]).unwrap_err(),
            FiveError::EmptyUniverse
        );
        assert_eq!(
            Universe::from_points(vec![0.0, 2.0, 1.0]).unwrap_err(),
            FiveError::UnsortedPoints {
                index: 2,
                prev: 2.0,
                next: 1.0
            }
        );
        assert!(matches!(
            Universe::from_points(vec![0.0, f64::NAN]),
            Err(FiveError::NonFinitePoint { index: 1, .. })
        ));
    }

    #[test]
    fn snapping_ties_go_low() {
        let u = Universe::fixed_step(0.0, 3.0, 1.0).unwrap();
        for (p, want) in [
            (0.5, 0),
            (1.5, 1),
            (2.5, 2),
            (0.49, 0),
            (0.51, 1),
            (-0.7, 0),
            (-5.0, 0),
            (3.6, 3),
            (10.0, 3),
        ] {
            assert_eq!(u.snap_nearest(p), want, "nearest {p}");
            assert_eq!(u.snap_fixed(p), want, "fixed {p}");
        }
    }

    #[test]
    fn snap_fixed_follows_the_c_steps() {
        let u = Universe::fixed_step(0.0, 3.0, 1.0).unwrap();
        // trunc(-0.7) = 0 (toward zero), then the neighbour test keeps 0.
        assert_eq!(u.snap_fixed(-0.7), 0);
        // l = L-1 = 3: U[4] is read as +inf, so 3 stays.
        assert_eq!(u.snap_fixed(3.9), 3);
        // l >= L.
        assert_eq!(u.snap_fixed(4.0), 3);
        assert_eq!(u.snap_fixed(f64::INFINITY), 3);
        assert_eq!(u.snap_fixed(f64::NEG_INFINITY), 0);
        assert_eq!(u.snap_fixed(f64::NAN), 0);
        let one = Universe::from_points(vec![2.0]).unwrap();
        assert_eq!(one.snap_fixed(5.0), 0);
        assert_eq!(one.snap_nearest(5.0), 0);
    }

    #[test]
    fn snap_nearest_reproduces_non_adjacent_rounding_ties() {
        // p - 0.5 and p - 1.0 both round to 1e16, and so does 2e16 - p: a linear scan keeps 0.
        let u = [0.5, 1.0, 2e16];
        let p = 1e16;
        assert_eq!(p - 0.5, 1e16);
        assert_eq!(p - 1.0, 1e16);
        let universe = Universe::from_points(u.to_vec()).unwrap();
        assert_eq!(linear_scan(&u, p), 0);
        assert_eq!(universe.snap_nearest(p), 0);
        // +inf: every distance is inf, the first index wins.
        assert_eq!(universe.snap_nearest(f64::INFINITY), 0);
        assert_eq!(universe.snap_nearest(f64::NEG_INFINITY), 0);
        assert_eq!(universe.snap_nearest(f64::NAN), 0);
    }

    fn universe_points() -> impl Strategy<Value = Vec<f64>> {
        prop_oneof![
            // Ordinary grids.
            proptest::collection::vec(-100.0..100.0f64, 1..40),
            // Tiny points next to huge ones: rounding ties between non-adjacent points.
            proptest::collection::vec(
                prop_oneof![-4.0..4.0f64, (-3e16..3e16f64), Just(0.5), Just(1.0)],
                1..12
            ),
        ]
        .prop_map(|mut v| {
            v.sort_by(f64::total_cmp);
            v.dedup();
            v
        })
    }

    /// The C steps of [`Universe::snap_fixed`] as written, with `trunc`.
    fn snap_fixed_by_trunc(u: &Universe, p: f64) -> usize {
        let (pts, len) = (u.points(), u.len());
        if len == 1 {
            return 0;
        }
        let t = ((p - pts[0]) / u.h()).trunc();
        if t.is_nan() || t < 0.0 {
            return 0;
        }
        if t >= len as f64 {
            return len - 1;
        }
        let l = t as usize;
        let next = if l + 1 < len {
            pts[l + 1]
        } else {
            f64::INFINITY
        };
        if (pts[l] - p).abs() <= (next - p).abs() {
            l
        } else {
            l + 1
        }
    }

    proptest! {
        /// Fixed-step universes take the guessed index; it must be the search's answer.
        #[test]
        fn fixed_step_snapping_equals_the_scan_and_the_c_steps(
            half in prop_oneof![0.5..20.0f64, Just(8.0), Just(std::f64::consts::FRAC_PI_2)],
            points in 1usize..1200,
            offset in prop_oneof![Just(0.0), -5.0..5.0f64],
            at in -0.2..1.2f64,
            pick in 0usize..1200,
            nudge in -3i64..=3,
        ) {
            let (min, max) = if offset == 0.0 { (-half, half) } else { (offset, offset + half) };
            let step = (max - min) / points as f64;
            let u = Universe::fixed_step(min, max, step).unwrap();
            prop_assume!(u.is_fixed_step());
            let pts = u.points().to_vec();
            // Anywhere, on a point, next to one by a few ulps, and on a midpoint.
            let i = pick % pts.len();
            let near = f64::from_bits((pts[i].to_bits() as i64 + nudge) as u64);
            let mid = if i + 1 < pts.len() { (pts[i] + pts[i + 1]) / 2.0 } else { pts[i] };
            for p in [min + at * (max - min), pts[i], near, mid, f64::NAN, -1e300, 1e300] {
                prop_assert_eq!(u.snap_nearest(p), linear_scan(&pts, p), "nearest {}", p);
                prop_assert_eq!(u.snap_fixed(p), snap_fixed_by_trunc(&u, p), "fixed {}", p);
            }
        }

        #[test]
        fn snap_nearest_equals_linear_scan(
            points in universe_points(),
            p in prop_oneof![
                -150.0..150.0f64,
                -4e16..4e16f64,
                Just(1e16),
                Just(f64::INFINITY),
                Just(f64::NEG_INFINITY),
                Just(f64::NAN),
            ],
            pick in 0usize..64,
            mid in any::<bool>(),
        ) {
            let u = Universe::from_points(points.clone()).unwrap();
            prop_assert_eq!(u.snap_nearest(p), linear_scan(&points, p));
            // Exact grid points and exact midpoints (ties).
            let i = pick % points.len();
            let q = if mid && i + 1 < points.len() {
                (points[i] + points[i + 1]) / 2.0
            } else {
                points[i]
            };
            prop_assert_eq!(u.snap_nearest(q), linear_scan(&points, q));
        }
    }
}
