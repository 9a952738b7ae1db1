//! The closest possible rule position (docs/friq-spec.md 3.7): where a new rule goes.
//!
//! Per dimension the observation is moved onto its insertion grid, which starts as the term
//! values (the action grid for the action). When the grid step ε is at most half the gap
//! around the observation and the observation lies in the middle half of that gap, the gap's
//! midpoint is inserted into the grid for good and becomes the position: the \[M\] semantics
//! (Q3; \[C\]'s version corrupts its grid). Otherwise the nearer neighbour wins, ties going up.
//!
//! The grids here only decide rule positions. Observations are still quantised by the
//! environment onto the rule file's terms, and the actions tried stay the action terms.

use crate::env::StateGrid;

/// The insertion grids of all dimensions, states first and the action last.
#[derive(Debug, Clone, PartialEq)]
pub struct InsertionGrids {
    grids: Vec<StateGrid>,
}

impl InsertionGrids {
    /// Grids starting at the state grids and the action values with step `action_step`.
    pub fn new(states: &[StateGrid], actions: &[f64], action_step: f64) -> InsertionGrids {
        let mut grids = states.to_vec();
        grids.push(StateGrid {
            values: actions.to_vec(),
            step: action_step,
        });
        InsertionGrids { grids }
    }

    /// The current grids (refined by midpoint insertions), states first, action last.
    pub fn grids(&self) -> &[StateGrid] {
        &self.grids
    }

    /// The grids of several learners that started alike, joined: per dimension every value
    /// any of them holds, ascending, each once (parallel agents after a merge,
    /// docs/friq-spec.md 9). With no midpoint insertion anywhere they are the grids of each.
    ///
    /// # Panics
    /// If `all` is empty.
    pub(crate) fn union(all: &[&InsertionGrids]) -> InsertionGrids {
        let mut joined = all[0].clone();
        for (k, grid) in joined.grids.iter_mut().enumerate() {
            for other in &all[1..] {
                if other.grids[k].values != grid.values {
                    grid.values.extend_from_slice(&other.grids[k].values);
                    grid.values.sort_by(f64::total_cmp);
                    grid.values.dedup_by(|a, b| a.to_bits() == b.to_bits());
                }
            }
        }
        joined
    }

    /// The closest possible position of `(state, action)` into `out`, dimension by dimension
    /// in ascending order. O(m·|G|); a midpoint insertion shifts one grid.
    pub fn position(&mut self, state: &[f64], action: f64, out: &mut Vec<f64>) {
        out.clear();
        let values = state.iter().copied().chain(std::iter::once(action));
        for (grid, v) in self.grids.iter_mut().zip(values) {
            out.push(closest(grid, v));
        }
    }
}

/// docs/friq-spec.md 3.7 in one dimension, with the spec's order of operations.
pub(crate) fn closest(grid: &mut StateGrid, v: f64) -> f64 {
    let g = &mut grid.values;
    let Some(i) = g.iter().position(|&x| v < x) else {
        return g[g.len() - 1];
    };
    if i == 0 {
        return g[0];
    }
    let (lo, hi) = (g[i - 1], g[i]);
    let gap = (hi - lo).abs();
    if grid.step <= gap / 2.0 && gap / 4.0 + lo <= v && v <= gap / 4.0 * 3.0 + lo {
        let mid = lo + gap / 2.0;
        g.insert(i, mid);
        return mid;
    }
    if (v - lo) < (hi - v) { lo } else { hi }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(values: &[f64], step: f64) -> StateGrid {
        StateGrid {
            values: values.to_vec(),
            step,
        }
    }

    #[test]
    fn outside_the_grid_goes_to_the_nearest_end() {
        let mut g = grid(&[-1.0, 1.0], 2.0);
        assert_eq!(closest(&mut g, -3.0), -1.0);
        assert_eq!(closest(&mut g, 1.0), 1.0);
        assert_eq!(closest(&mut g, 7.0), 1.0);
        assert_eq!(closest(&mut g, f64::NAN), 1.0);
    }

    #[test]
    fn the_nearer_neighbour_wins_and_ties_go_up() {
        // docs/friq-spec.md 3.7: mountain car's v = 0 between ±0.014 gives 0.014, x = -0.5 gives
        // -0.475; cart-pole's x = 0 (Q11) gives +1.
        let mut v = grid(&[-0.07, -0.042, -0.014, 0.014, 0.042, 0.07], 0.028);
        assert_eq!(closest(&mut v, 0.0), 0.014);
        let mut x = grid(&[-0.68, -0.475, -0.27], 0.205);
        assert_eq!(closest(&mut x, -0.5), -0.475);
        assert_eq!(closest(&mut x, -0.6), -0.68);
        let mut s = grid(&[-1.0, 1.0], 2.0);
        assert_eq!(closest(&mut s, 0.0), 1.0);
        assert_eq!(s.values, [-1.0, 1.0]);
    }

    #[test]
    fn a_fine_step_inserts_the_midpoint_for_good() {
        let mut g = grid(&[0.0, 1.0], 0.25);
        // 0.3 is in the middle half [0.25, 0.75] of the gap: the midpoint is inserted.
        assert_eq!(closest(&mut g, 0.3), 0.5);
        assert_eq!(g.values, [0.0, 0.5, 1.0]);
        // Now the gap around 0.3 is [0, 0.5]: 0.3 is in its middle half [0.125, 0.375].
        assert_eq!(closest(&mut g, 0.3), 0.25);
        assert_eq!(g.values, [0.0, 0.25, 0.5, 1.0]);
        // Gaps of 0.25 are not refined below the step (0.25 > 0.125): nearest neighbour.
        assert_eq!(closest(&mut g, 0.3), 0.25);
        assert_eq!(closest(&mut g, 0.1), 0.0);
        assert_eq!(g.values, [0.0, 0.25, 0.5, 1.0]);
    }

    #[test]
    fn joined_grids_hold_every_midpoint_once() {
        let start = InsertionGrids::new(&[grid(&[0.0, 1.0], 0.25)], &[-1.0, 1.0], 0.5);
        let (mut a, mut b) = (start.clone(), start.clone());
        let mut out = Vec::new();
        // a refines [0, 1] at 0.5 and then 0.25; b at 0.5 and at the action's 0.
        a.position(&[0.3], -1.0, &mut out);
        a.position(&[0.3], -1.0, &mut out);
        b.position(&[0.6], 0.1, &mut out);
        assert_eq!(a.grids()[0].values, [0.0, 0.25, 0.5, 1.0]);
        assert_eq!(b.grids()[0].values, [0.0, 0.5, 1.0]);
        let joined = InsertionGrids::union(&[&a, &b]);
        assert_eq!(joined.grids()[0].values, [0.0, 0.25, 0.5, 1.0]);
        assert_eq!(joined.grids()[1].values, [-1.0, 0.0, 1.0]);
        assert_eq!(InsertionGrids::union(&[&start, &start]), start);
    }

    #[test]
    fn positions_cover_states_then_the_action() {
        let mut grids = InsertionGrids::new(&[grid(&[-1.0, 1.0], 2.0)], &[-1.0, 0.0, 1.0], 1.0);
        let mut out = Vec::new();
        grids.position(&[0.2], 0.4, &mut out);
        assert_eq!(out, [1.0, 0.0]);
    }
}
