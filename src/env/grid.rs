//! The rule file's own state grid (issue "the file owns the grid"; docs/friq-spec.md 9):
//! how observations are quantised in `compat = clean` and for every environment without a
//! reference quantiser (process, Gymnasium, Pong).
//!
//! A dimension's grid is its terms' values together with the lattice of `resolution` steps
//! from the first term up to the last one. An observation snaps to the nearest point of that
//! grid; below the first term it takes the first, above the last the last, NaN the first.
//! With terms one `resolution` apart (the shipped seeds) the grid is the terms themselves and
//! the rule is spec 4.2's `G[round((v + |G0|)/ε)]` for a non-positive first term, bit for bit.
//! With a finer `resolution` observations land between the terms as well, and learning puts
//! rules there; a term off the lattice is a grid point of its own (`check` warns about it).

use super::{EnvError, StateGrid};

/// How close (relative to the step) a lattice point must be to a term to be that term: the
/// lattice is computed as `first + k·ε` in f64, and decimal term values differ from it, in
/// the last bits (0.205 steps from -1.5 give -1.2949999999999999 for the term -1.295) or in
/// the last written digit (cart-pole's pole terms -0.2094, -0.1571, ... are kπ/60 to four
/// places, 0.0001 off the lattice of 0.0524 steps).
pub(crate) const ON_TERM: f64 = 0.01;

/// One dimension's grid.
#[derive(Debug, Clone, PartialEq)]
struct Axis {
    terms: Vec<f64>,
    step: f64,
    /// The number of whole steps from the first term that stay within the last.
    steps: f64,
}

impl Axis {
    fn first(&self) -> f64 {
        self.terms[0]
    }

    fn last(&self) -> f64 {
        self.terms[self.terms.len() - 1]
    }

    /// The grid point nearest to `v` (see the module docs). O(log terms).
    fn snap(&self, v: f64) -> f64 {
        let (first, last) = (self.first(), self.last());
        // NaN lands on the first term too.
        if v.is_nan() || v <= first {
            return first;
        }
        if v >= last {
            return last;
        }
        // Half away from zero, as spec 4.2 rounds; v - first > 0 here.
        // Generated controllers print this function (src/codegen): keep the two in step.
        let k = ((v - first) / self.step).round().min(self.steps);
        let lattice = first + k * self.step;
        let i = self.terms.partition_point(|t| *t < v);
        let (below, above) = (self.terms[i - 1], self.terms[i]);
        let term = if v - below < above - v { below } else { above };
        if (v - term).abs() < (v - lattice).abs() || (term - lattice).abs() <= self.step * ON_TERM {
            term
        } else {
            lattice
        }
    }

    /// The first term (0-based) that is not on the lattice, if any.
    fn off_lattice(&self) -> Option<usize> {
        let first = self.first();
        self.terms.iter().position(|&t| {
            let k = ((t - first) / self.step).round();
            (t - (first + k * self.step)).abs() > self.step * ON_TERM
        })
    }
}

/// The file's grid of every state dimension.
///
/// ```
/// use friq::env::{FileGrid, StateGrid};
///
/// let grids = [StateGrid {
///     values: vec![-1.0, 0.0, 1.0],
///     step: 0.5,
/// }];
/// let grid = FileGrid::new("mine", &grids)?;
/// let mut out = [0.0];
/// grid.quantise(&[0.8], &mut out);
/// assert_eq!(out, [1.0]); // the nearest term
/// grid.quantise(&[0.4], &mut out);
/// assert_eq!(out, [0.5]); // a point of the `resolution` lattice
/// # Ok::<(), friq::env::EnvError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct FileGrid {
    axes: Vec<Axis>,
}

impl FileGrid {
    /// The grid of the state grids `grids` (terms' values and `resolution`, spec 3.1).
    ///
    /// # Errors
    /// A grid with no values, a non-finite or unsorted value, or a step that is not positive
    /// and finite (`env` names the environment in the message).
    pub fn new(env: &'static str, grids: &[StateGrid]) -> Result<FileGrid, EnvError> {
        let axes = grids
            .iter()
            .enumerate()
            .map(|(dim, g)| {
                super::check_grid(env, dim, g)?;
                let span = g.values[g.values.len() - 1] - g.values[0];
                Ok(Axis {
                    terms: g.values.clone(),
                    step: g.step,
                    steps: (span / g.step * (1.0 + ON_TERM)).floor(),
                })
            })
            .collect::<Result<_, EnvError>>()?;
        Ok(FileGrid { axes })
    }

    /// The number of state dimensions.
    pub fn dims(&self) -> usize {
        self.axes.len()
    }

    /// Snaps every observation value onto its dimension's grid. O(n log terms).
    ///
    /// # Panics
    /// If `obs` or `out` does not have one value per dimension.
    pub fn quantise(&self, obs: &[f64], out: &mut [f64]) {
        assert_eq!(
            obs.len(),
            self.axes.len(),
            "observation has the wrong length"
        );
        assert_eq!(out.len(), self.axes.len(), "output has the wrong length");
        for ((o, &v), axis) in out.iter_mut().zip(obs).zip(&self.axes) {
            *o = axis.snap(v);
        }
    }

    /// For each dimension, the first term off its `resolution` lattice (`check` warns: the
    /// term is a grid point of its own, between lattice points).
    pub fn off_lattice(&self) -> Vec<Option<usize>> {
        self.axes.iter().map(Axis::off_lattice).collect()
    }
}

/// One dimension's grid as data, for code generation: the numbers with which
/// [`FileGrid::quantise`] snaps in that dimension, step by step.
#[derive(Debug, Clone, PartialEq)]
pub struct SnapAxis {
    /// The term values, ascending.
    pub terms: Vec<f64>,
    /// The `resolution` ε.
    pub step: f64,
    /// Whole steps from the first term that stay within the last.
    pub steps: f64,
    /// `ε·1e-9`: how close a lattice point must be to a term to be that term.
    pub on_term: f64,
}

impl FileGrid {
    /// Dimension `k`'s grid as data.
    pub fn axis(&self, k: usize) -> SnapAxis {
        let a = &self.axes[k];
        SnapAxis {
            terms: a.terms.clone(),
            step: a.step,
            steps: a.steps,
            on_term: a.step * ON_TERM,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(values: &[f64], step: f64) -> FileGrid {
        FileGrid::new(
            "test",
            &[StateGrid {
                values: values.to_vec(),
                step,
            }],
        )
        .unwrap()
    }

    fn snap(g: &FileGrid, v: f64) -> f64 {
        let mut out = [0.0];
        g.quantise(&[v], &mut out);
        out[0]
    }

    #[test]
    fn observations_snap_to_the_nearest_grid_point() {
        let g = grid(&[-1.0, 0.0, 1.0], 1.0);
        assert_eq!(snap(&g, -0.4), 0.0);
        assert_eq!(snap(&g, 0.5), 1.0); // half away from the first term
        assert_eq!(snap(&g, -7.0), -1.0);
        assert_eq!(snap(&g, 1e300), 1.0);
        assert_eq!(snap(&g, f64::NAN), -1.0);
        // A finer resolution puts lattice points between the terms (the issue's example:
        // terms 1 apart, resolution 0.1; spec 4.2 would send 0.35 to the last term).
        let g = grid(&[-1.0, 0.0, 1.0], 0.1);
        assert_eq!(snap(&g, 0.34), -1.0 + 13.0 * 0.1);
        assert_eq!(snap(&g, 0.02), 0.0);
        assert_eq!(snap(&g, 0.96), 1.0);
    }

    #[test]
    fn off_lattice_terms_are_grid_points_and_reported() {
        let g = grid(&[0.0, 0.25, 1.0], 0.5);
        assert_eq!(snap(&g, 0.3), 0.25);
        assert_eq!(snap(&g, 0.45), 0.5);
        assert_eq!(snap(&g, 0.8), 1.0);
        assert_eq!(g.off_lattice(), vec![Some(1)]);
        assert_eq!(
            grid(&[-1.5, -1.295, -1.09], 0.205).off_lattice(),
            vec![None]
        );
        // Four-place decimals of kπ/60 are on the lattice of 0.0524 steps (within 1%).
        let pole = [
            -0.2094, -0.1571, -0.1047, -0.0524, 0.0, 0.0524, 0.1047, 0.1571, 0.2094,
        ];
        let g = grid(&pole, 0.0524);
        assert_eq!(g.off_lattice(), vec![None]);
        assert_eq!(snap(&g, -0.13), -0.1047);
        assert_eq!(snap(&g, -0.14), -0.1571);
        assert_eq!(snap(&g, 0.01), 0.0);
    }

    #[test]
    fn uniform_grids_match_spec_4_2_bit_for_bit() {
        let values: Vec<f64> = "-1.5 -1.295 -1.09 -0.885 -0.68 -0.475 -0.27 -0.065 0.14 0.345"
            .split(' ')
            .map(|v| v.parse().unwrap())
            .collect();
        let sg = StateGrid {
            values: values.clone(),
            step: 0.205,
        };
        let g = FileGrid::new("test", std::slice::from_ref(&sg)).unwrap();
        for i in 0..=4000 {
            let v = -2.0 + i as f64 * 0.001;
            assert_eq!(
                snap(&g, v).to_bits(),
                super::super::quantise_on_grid(v, &sg).to_bits(),
                "{v}"
            );
        }
    }
}
