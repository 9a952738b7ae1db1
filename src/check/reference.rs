//! What the reference quantisers of the paper's benchmarks ignore of a file's grid in
//! `compat = reference` (docs/friq-spec.md 4.1, 4.2, 9): the warnings of `friq check` that
//! say whether an edit of the terms or the `resolution` changes what is learned. It asks
//! the environments for their reference grids and outputs and learning for where rules go
//! (spec 3.7).

use crate::env::{self, ReferenceQuantiser, StateGrid};

/// Where the reference quantiser of a built-in ignores or reinterprets the file's grid, so
/// that an edit of the terms or the `resolution` has no effect (or another one) in
/// `compat = reference`.
#[derive(Debug, Clone, PartialEq)]
pub struct Ignored {
    /// The 0-based state dimension.
    pub dim: usize,
    /// The first term that differs, if a term is to blame (else the dimension itself).
    pub term: Option<usize>,
    /// What the reference quantiser does instead.
    pub reason: String,
}

/// The dimensions of `grids` whose edits the reference quantiser `quantiser` of a built-in
/// ignores (docs/friq-spec.md 4.1, 4.2; [`env::Builtin::reference_quantiser`]).
pub fn ignored_in_reference(quantiser: ReferenceQuantiser, grids: &[StateGrid]) -> Vec<Ignored> {
    match quantiser {
        ReferenceQuantiser::CartPole => cartpole_ignored(grids),
        ReferenceQuantiser::Spec42 => grids
            .iter()
            .enumerate()
            .filter_map(|(dim, g)| spec_42_ignored(dim, g))
            .collect(),
    }
}

/// Cart-pole's quantiser (4.1) has fixed outputs: signs, rounded speeds and π/60 steps.
/// What an edit of the grid can still change is where rules go (3.7): the term nearest to
/// each of those outputs, or the midpoint of a gap at least two `resolution` steps wide.
/// A dimension warns when its grid differs from the reference's; the reason says whether
/// that moves any rule position (then learning changes) or not (then it does not).
fn cartpole_ignored(grids: &[StateGrid]) -> Vec<Ignored> {
    let reference = env::cartpole::reference_grids();
    grids
        .iter()
        .zip(&reference)
        .enumerate()
        .filter(|(_, (g, r))| g != r)
        .map(|(dim, (g, r))| {
            let (common, rare) = env::cartpole::reference_outputs(dim);
            let all = [&common[..], &rare[..]].concat();
            let moves = if positions(g, &common) != positions(r, &common) {
                Moves::Often
            } else if positions(g, &all) != positions(r, &all) {
                Moves::AtExactZero
            } else {
                Moves::Never
            };
            Ignored {
                dim,
                term: differing_term(g, r),
                reason: cartpole_reason(moves),
            }
        })
        .collect()
}

/// The first differing term, else the first extra one (or the last when one is missing).
fn differing_term(g: &StateGrid, r: &StateGrid) -> Option<usize> {
    g.values
        .iter()
        .zip(&r.values)
        .position(|(a, b)| a != b)
        .or_else(|| {
            let (n, m) = (g.values.len(), r.values.len());
            (n != m).then(|| if n > m { m } else { n.saturating_sub(1) })
        })
}

/// The rule positions (spec 3.7) the quantiser's `outputs` take on `grid`, with the midpoints
/// they insert: two passes, so a later output's midpoint is seen by the earlier ones too.
fn positions(grid: &StateGrid, outputs: &[f64]) -> Vec<u64> {
    let mut g = grid.clone();
    outputs.iter().for_each(|&v| {
        crate::learn::position::closest(&mut g, v);
    });
    outputs
        .iter()
        .map(|&v| crate::learn::position::closest(&mut g, v).to_bits())
        .collect()
}

/// Which rule positions (spec 3.7) of the cart-pole quantiser's outputs a grid edit moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Moves {
    /// Some of the values the quantiser gives all the time.
    Often,
    /// Only that of the exact 0 of x or θ̇ (the reference start).
    AtExactZero,
    /// None.
    Never,
}

/// What the edit of a cart-pole dimension does in `compat = reference`.
fn cartpole_reason(moves: Moves) -> String {
    const FIXED: &str = "cart-pole's reference quantiser has fixed outputs (docs/friq-spec.md 4.1), so observations quantise to the same values whatever this dimension's terms and `resolution`";
    match moves {
        Moves::Often => format!(
            "{FIXED}; but rules are placed on the terms nearest to those values or halfway between two terms (3.7), and this edit moves some of those positions, so it changes what it learns in a way the quantiser does not follow"
        ),
        Moves::AtExactZero => format!(
            "{FIXED}; rules are placed where they were (3.7) except in a state where this value is exactly 0 (the reference start), so this edit changes what it learns only if learning inserts a rule there"
        ),
        Moves::Never => format!(
            "{FIXED}, and rules are placed where they were (3.7: the same nearest terms and midpoints), so this edit does not change what it learns"
        ),
    }
}

/// Spec 4.2 indexes the terms by `resolution` steps from `|G0|`: it agrees with the file's
/// grid only when the terms are one step apart and the first is not positive.
fn spec_42_ignored(dim: usize, g: &StateGrid) -> Option<Ignored> {
    let first = *g.values.first()?;
    if first > 0.0 {
        return Some(Ignored {
            dim,
            term: Some(0),
            reason: format!(
                "the reference quantiser counts `resolution` steps from -|first term| (docs/friq-spec.md 4.2), so with a positive first term an observation above it lands about {} steps higher than the nearest grid point (2·first term/`resolution`)",
                crate::number::display_number(2.0 * first / g.step)
            ),
        });
    }
    let term = g.values.iter().enumerate().position(|(i, &t)| {
        (t - (first + i as f64 * g.step)).abs() > g.step * env::grid::ON_TERM
    })?;
    Some(Ignored {
        dim,
        term: Some(term),
        reason: "the reference quantiser takes the i-th term for i `resolution` steps from the first (docs/friq-spec.md 4.2), so with terms that are not one step apart observations land on other terms than the nearest".to_owned(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What the built-in `name`'s reference quantiser ignores, none without one.
    fn ignored_by(name: &str, grids: &[StateGrid]) -> Vec<Ignored> {
        env::builtin(name)
            .and_then(env::Builtin::reference_quantiser)
            .map_or_else(Vec::new, |q| ignored_in_reference(q, grids))
    }

    #[test]
    fn reference_quantisers_report_ignored_edits() {
        let mut grids = env::cartpole::reference_grids();
        assert!(ignored_by("cartpole", &grids).is_empty());
        grids[1].values.push(2.0);
        let ignored = ignored_by("cartpole", &grids);
        assert_eq!(ignored.len(), 1);
        assert_eq!((ignored[0].dim, ignored[0].term), (1, Some(3)));
        let uneven = StateGrid {
            values: vec![-1.0, 0.0, 2.0],
            step: 1.0,
        };
        assert_eq!(ignored_by("acrobot", &[uneven])[0].term, Some(2));
        let positive = StateGrid {
            values: vec![1.0, 2.0],
            step: 1.0,
        };
        assert_eq!(ignored_by("mountaincar", &[positive])[0].term, Some(0));
        assert!(ignored_by("pong", &grids).is_empty());
    }

    #[test]
    fn a_uniform_grid_is_what_spec_4_2_quantises_onto() {
        let sg = StateGrid {
            values: vec![-1.5, -1.295, -1.09, -0.885],
            step: 0.205,
        };
        assert!(ignored_by("mountaincar", &[sg]).is_empty());
    }
}
