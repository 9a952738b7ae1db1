//! `friq codegen --f32`: a controller in single precision for small microcontrollers.
//!
//! Smaller and faster than the exact controller, not bit for bit. Two choices keep its error
//! small and provable:
//!
//! - **Snapping is exact.** friq snaps a coordinate to a universe index (docs/friq-spec.md
//!   2.6) and `policy` quantises an observation first (4, 9); both are monotone step
//!   functions of one coordinate. The generator finds, by bisection over the ordered `f32`
//!   values, the first `f32` at which friq's own f64 functions change their index
//!   ([`Steps`]), so the generated code snaps an `f32` input by comparisons only and lands on
//!   the index friq gives that input. The interpolated q depends on the state only through
//!   these indices, so the only error left is arithmetic.
//! - **The arithmetic error is bounded** ([`Tolerance`]): the tables rounded to `f32`, the
//!   distance sums, the power by repeated multiplication and the Shepard mean, to first order
//!   in the unit roundoff `u = 2^-24`; the bound is written into the generated header.
//!
//! The vague-environment tables are scaled by a power of two ([`Single::scale`], exact) so
//! that every distance and weight stays in `f32`'s normal range.

pub(crate) mod c;
pub(crate) mod rust;

use crate::env::Quantiser;
use crate::error::{Diagnostics, Error, ErrorKind};
use crate::five::{ExactHit, VeMode};
use crate::inference::{EnginePath, Interpolator};
use crate::model::RuleBase;

use super::comment::CommentText;
use super::model::Controller;
use super::power::Power;

/// The unit roundoff of `f32` (round to nearest).
const U32: f64 = 1.0 / 16_777_216.0;
/// The unit roundoff of `f64`, for friq's own rounding in the reference answer.
const U64: f64 = 1.0 / 9_007_199_254_740_992.0;

/// A coordinate's map onto universe indices as a table: `index[j]` for inputs below
/// `bounds[j]` (and at or above `bounds[j-1]`), NaN to `nan`. Exact for inputs within the
/// dimension's [`limit`].
#[derive(Debug, Clone, PartialEq)]
pub struct Steps {
    /// The first `f32` of each new index, ascending.
    pub bounds: Vec<f32>,
    /// One more index than bounds.
    pub index: Vec<usize>,
    /// The index of NaN, `None` for "any" (the dimension is skipped).
    pub nan: Option<usize>,
}

/// The ordered integer of an `f32` (-0.0 just below +0.0).
fn key(x: f32) -> i64 {
    let b = x.to_bits();
    if b & 0x8000_0000 != 0 {
        -i64::from(b & 0x7fff_ffff) - 1
    } else {
        i64::from(b)
    }
}

fn from_key(k: i64) -> f32 {
    // Both arms are in range: keys come from `key` of non-NaN values.
    if k < 0 {
        f32::from_bits((-(k + 1)) as u32 | 0x8000_0000)
    } else {
        f32::from_bits(k as u32)
    }
}

impl Steps {
    /// The table of `f`, a non-decreasing step function of a coordinate on `[-limit, limit]`
    /// (checked at every step found), and its value at NaN. O(S · 32) evaluations for S
    /// steps.
    ///
    /// # Errors
    /// `f` decreases, or changes between -0.0 and +0.0 (a comparison cannot tell them apart).
    pub fn of(f: impl Fn(f64) -> usize, nan: Option<usize>, limit: f32) -> Result<Steps, Error> {
        let at = |k: i64| f(f64::from(from_key(k)));
        // Inputs within ±limit: far beyond the universe friq's nearest-point snapping stops
        // being monotone (`x - u[i]` rounds to the same value for every point, and ties go
        // low, to index 0), so the table gives larger inputs the index of ±limit.
        let (lo, hi) = (key(-limit), key(limit));
        let mut bounds = Vec::new();
        let mut index = vec![at(lo)];
        // (lo, f(lo), hi, f(hi)) intervals, leftmost first.
        let mut todo = vec![(lo, index[0], hi, at(hi))];
        while let Some((lo, f_lo, hi, f_hi)) = todo.pop() {
            if f_lo == f_hi {
                continue;
            }
            if f_hi < f_lo {
                return Err(not_monotone(from_key(hi)));
            }
            if hi == lo + 1 {
                if hi == 0 {
                    return Err(not_monotone(0.0));
                }
                bounds.push(from_key(hi));
                index.push(f_hi);
                continue;
            }
            let mid = lo + (hi - lo) / 2;
            let f_mid = at(mid);
            todo.push((mid, f_mid, hi, f_hi));
            todo.push((lo, f_lo, mid, f_mid));
        }
        Ok(Steps { bounds, index, nan })
    }

    /// Whether the indices are `0, 1, 2, ...` (the table of indices is then left out).
    pub fn is_identity(&self) -> bool {
        self.index.iter().enumerate().all(|(j, &i)| i == j)
    }

    /// The index of `x` by the table (what the generated code computes).
    pub fn lookup(&self, x: f32) -> Option<usize> {
        if x.is_nan() {
            return self.nan;
        }
        Some(self.index[self.bounds.partition_point(|&b| b <= x)])
    }
}

/// How far from 0 a dimension's table is exact: 2^16 times the largest of the universe's
/// span and its ends' magnitudes (there `x - u[i]` still tells the points apart).
pub fn limit(points: &[f64]) -> f32 {
    let (first, last) = (points[0], points[points.len() - 1]);
    let size = (last - first).max(first.abs()).max(last.abs()).max(1.0);
    (size * 65536.0).min(f64::from(f32::MAX)) as f32
}

fn not_monotone(at: f32) -> Error {
    Error::new(
        ErrorKind::InvalidValue,
        format!("snapping is not a monotone step function near {at:e}; `--f32` cannot tabulate it"),
    )
    .hint("generate the exact controller (without `--f32`)")
}

/// One dimension in single precision.
#[derive(Debug, Clone, PartialEq)]
pub struct Dim {
    /// The dimension's name, escaped for comments.
    pub name: CommentText,
    /// The vague environment scaled by `2^scale`, rounded to `f32`.
    pub ve: Vec<f32>,
    /// Cumulative or per interval.
    pub mode: VeMode,
    /// An input coordinate's universe index.
    pub snap: Steps,
    /// Every rule's universe index, `None` for `any`.
    pub rule_index: Vec<Option<usize>>,
}

/// The documented error bound of a single-precision controller (to first order in `u`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Relative error bound of every Shepard weight.
    pub weight: f64,
    /// `|q_f32 - q_friq| <= absolute` for every q the controller answers.
    pub absolute: f64,
    /// `absolute` over the largest `|q|` of the rules.
    pub relative: f64,
}

/// A rule-base ready to be emitted in single precision.
#[derive(Debug, Clone, PartialEq)]
pub struct Single {
    /// The rule-base's name, escaped for comments.
    pub name: CommentText,
    /// The state dimensions, then the action dimension.
    pub dims: Vec<Dim>,
    /// Per state dimension, an observation's universe index after learning's quantiser.
    pub observe: Vec<Steps>,
    /// The consequents, in rule-base order.
    pub q: Vec<f32>,
    /// The action values, in order (rounded to `f32`).
    pub actions: Vec<f32>,
    /// Each action's universe index.
    pub action_index: Vec<usize>,
    /// The Shepard power.
    pub power: Power,
    /// The exact-hit rule.
    pub exact_hit: ExactHit,
    /// The VE tables are friq's times `2^scale` (exact; q does not change).
    pub scale: i32,
    /// The error bound.
    pub tolerance: Tolerance,
}

impl Single {
    /// The single-precision controller of `rb`.
    ///
    /// # Errors
    /// What [`crate::codegen::generate`] refuses; distances or consequents outside `f32`'s range.
    pub fn new(rb: &RuleBase) -> Result<Single, Diagnostics> {
        let c = Controller::new(rb)?;
        let fi = Interpolator::new(rb, EnginePath::Auto)?;
        let engine = fi.engine();
        let path = engine.snap_path();
        let snaps = engine
            .envs()
            .iter()
            .map(|env| {
                let limit = limit(env.universe().points());
                Steps::of(|x| env.snap(x, path), None, limit)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let quantiser = Quantiser::of(rb)?;
        let n = c.state_dims();
        let observe = (0..n)
            .map(|k| {
                let env = &engine.envs()[k];
                let quantised = |x: f64| {
                    let mut obs = vec![0.0; n];
                    let mut out = vec![0.0; n];
                    obs[k] = x;
                    quantiser.quantise(&obs, &mut out);
                    out[k]
                };
                let nan = quantised(f64::NAN);
                let nan = (!nan.is_nan()).then(|| env.snap(nan, path));
                let limit = limit(env.universe().points());
                Steps::of(|x| env.snap(quantised(x), path), nan, limit)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let (scale, tolerance) = scale_and_tolerance(&c)?;
        let dims = c
            .dims
            .iter()
            .zip(snaps)
            .map(|(d, snap)| Dim {
                name: d.name.clone(),
                ve: d
                    .ve
                    .iter()
                    .map(|&v| (v * 2f64.powi(scale)) as f32)
                    .collect(),
                mode: d.mode,
                snap,
                rule_index: d.rule_index.clone(),
            })
            .collect();
        Ok(Single {
            name: c.name.clone(),
            dims,
            observe,
            q: c.q.iter().map(|&q| q as f32).collect(),
            actions: c.actions.iter().map(|&a| a as f32).collect(),
            action_index: c.action_index.clone(),
            power: c.power,
            exact_hit: c.exact_hit,
            scale,
            tolerance,
        })
    }

    /// Number of state dimensions.
    pub fn state_dims(&self) -> usize {
        self.dims.len() - 1
    }

    /// Number of rules.
    pub fn rules(&self) -> usize {
        self.q.len()
    }

    /// The largest universe index, rule count or action count: whether `int16_t` holds them.
    pub fn fits_i16(&self) -> bool {
        let most = self
            .dims
            .iter()
            .map(|d| d.ve.len())
            .chain([self.rules(), self.actions.len()])
            .max()
            .unwrap_or(0);
        most < usize::from(i16::MAX as u16)
    }

    /// The comment lines about precision every generated file carries.
    pub fn about(&self) -> Vec<String> {
        let t = self.tolerance;
        vec![
            "Single precision (`--f32`): smaller and faster than friq's double arithmetic, not bit for bit.".into(),
            "Inputs snap to the universe indices friq gives the same f32 values (tabulated bounds, exact within 2^16 universe spans of 0; beyond, as the last bound).".into(),
            format!(
                "q is within {:.3e} of friq's q at the same (f32) input: {:.3e} times the largest |q| of the rules (relative weight error {:.3e}; README, Generated controllers).",
                t.absolute, t.relative, t.weight
            ),
            "Near ties the best action can differ from friq's; policy and best_action agree with friq where the best two q differ by more than twice that bound.".into(),
        ]
    }
}

/// Per dimension, the smallest and largest non-zero |δ| and the relative error of a computed δ.
struct Spread {
    min: f64,
    max: f64,
    rel: f64,
}

fn spread(d: &super::model::Dim) -> Spread {
    let len = d.ve.len();
    match d.mode {
        VeMode::Cumulative => {
            let mut s = Spread {
                min: f64::INFINITY,
                max: 0.0,
                rel: 0.0,
            };
            for (i, &a) in d.ve.iter().enumerate() {
                for &b in &d.ve[i + 1..] {
                    let gap = (a - b).abs();
                    if gap > 0.0 {
                        s.min = s.min.min(gap);
                        s.max = s.max.max(gap);
                        // Both stored values rounded, then the subtraction: the cancellation
                        // κ = (|a| + |b|)/|a - b| magnifies the storage rounding.
                        s.rel = s.rel.max((a.abs() + b.abs()) / gap);
                    }
                }
            }
            s.rel += 1.0;
            s
        }
        VeMode::PerInterval => {
            let finite: Vec<f64> = d.ve[1..]
                .iter()
                .copied()
                .filter(|v| v.is_finite())
                .collect();
            Spread {
                min: finite
                    .iter()
                    .copied()
                    .filter(|&v| v > 0.0)
                    .fold(f64::INFINITY, f64::min),
                max: finite.iter().sum(),
                // Up to L-1 stored entries, each rounded, summed with L-2 roundings.
                rel: len as f64,
            }
        }
    }
}

/// The power-of-two scale of the VE tables and the error bound.
fn scale_and_tolerance(c: &Controller) -> Result<(i32, Tolerance), Error> {
    let spreads: Vec<Spread> = c.dims.iter().map(spread).collect();
    let d_min = spreads.iter().map(|s| s.min).fold(f64::INFINITY, f64::min);
    let d_max = spreads.iter().map(|s| s.max * s.max).sum::<f64>().sqrt();
    let p = match c.power {
        Power::Exact(p) => f64::from(p),
        Power::General(p) => p,
    };
    let q_max = c.q.iter().map(|q| q.abs()).fold(0.0, f64::max);
    let q_range = c.q.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b))
        - c.q.iter().fold(f64::INFINITY, |a, &b| a.min(b));
    let scale = if d_min.is_finite() && d_max > 0.0 {
        -((d_min * d_max).sqrt().log2().round() as i32)
    } else {
        0
    };
    let f = 2f64.powi(scale);
    let r = c.rules() as f64;
    // Every non-zero distance^P and its weight normal in f32 (2^-126 .. 2^127), and the
    // weighted sums finite.
    let (lo, hi) = ((d_min * f).powf(p), (d_max * f).powf(p));
    let fits = !d_min.is_finite()
        || (lo >= 2f64.powi(-100)
            && hi <= 2f64.powi(100)
            && r * q_max.max(1.0) / lo <= 2f64.powi(120));
    if !fits || q_max > 1e30 {
        return Err(Error::new(
            ErrorKind::InvalidValue,
            format!(
                "rule-base `{}`: distances from {d_min:e} to {d_max:e} at Shepard power {p} (or q up to {q_max:e}) do not fit single precision",
                c.name
            ),
        )
        .hint("generate the exact controller (without `--f32`)"));
    }
    let bound = |u: f64| {
        let rel = spreads.iter().map(|s| s.rel).fold(0.0, f64::max) * u;
        let n = c.dims.len() as f64;
        // δ² (one rounding) summed over n dimensions, then sqrt.
        let d = (2.0 * rel + n * u) / 2.0 + u;
        let w = match c.power {
            // P - 1 products, then 1/x.
            Power::Exact(_) => p * d + p * u,
            // The library's powf within one ulp, then 1/x.
            Power::General(_) => p * d + 2.0 * u,
        };
        // Perturbing every weight by a factor in [1-w, 1+w] moves the weighted mean by at most
        // w/(1-w) times the spread of the consequents; the two sums of R terms, the division
        // and the consequents' own rounding add (2R + 2)u of the largest |q|.
        (w, w / (1.0 - w) * q_range + (2.0 * r + 2.0) * u * q_max)
    };
    let (weight, single) = bound(U32);
    let (_, double) = bound(U64);
    let absolute = single + double;
    Ok((
        scale,
        Tolerance {
            weight,
            absolute,
            relative: if q_max > 0.0 { absolute / q_max } else { 0.0 },
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_find_the_first_f32_of_each_index() {
        let f = |x: f64| usize::from(x >= 0.1) + usize::from(x > 2.0);
        let s = Steps::of(f, None, f32::MAX).unwrap();
        // 0.1f32 is a little above the f64 0.1; the first f32 above 2.0 is one ulp up.
        assert_eq!(s.bounds, vec![0.1f32, f32::from_bits(2.0f32.to_bits() + 1)]);
        assert_eq!(s.index, vec![0, 1, 2]);
        for x in [
            -1e30f32,
            -0.0,
            0.0,
            0.099_999_99,
            0.1,
            1.0,
            2.0,
            2.000_001,
            f32::INFINITY,
        ] {
            assert_eq!(s.lookup(x), Some(f(f64::from(x))), "{x}");
        }
        assert_eq!(s.lookup(f32::NAN), None);
        let e = Steps::of(|x| usize::from(x < 0.5), None, 1.0).unwrap_err();
        assert!(e.message().contains("not a monotone"), "{}", e.message());
    }
}
