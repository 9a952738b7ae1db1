//! The candidate rules of forward selection: a rule at every grid position with three q, and
//! the first round's pairs.

use crate::model::Rule;
use crate::reduce::RuleList;

/// A candidate rule and how its q was chosen.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// The rule.
    pub rule: Rule,
    /// Which q it has.
    pub kind: QKind,
}

/// Where a candidate's q comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QKind {
    /// The input's interpolation at the position.
    Input,
    /// `+L`.
    High,
    /// `-L`.
    Low,
}

/// `L`: the input's largest finite |q|, or 1 when every q is 0.
pub(super) fn large(input: &RuleList) -> f64 {
    let l = input
        .qs()
        .filter(|q| q.is_finite())
        .fold(0.0_f64, |a, q| a.max(q.abs()));
    if l > 0.0 { l } else { 1.0 }
}

/// The values the input's rules take per column (states, then the action), sorted and
/// without repeats: the positions of a judge that knows no grid.
pub(super) fn input_axes(input: &RuleList) -> Vec<Vec<f64>> {
    let m = input.rule(0).states.len() + 1;
    (0..m)
        .map(|k| {
            let mut v: Vec<f64> = input
                .rules()
                .map(|r| r.antecedents().nth(k).expect("a column"))
                .filter(|x| !x.is_nan())
                .collect();
            v.sort_by(f64::total_cmp);
            v.dedup();
            v
        })
        .collect()
}

/// Every combination of `axes` (the last one the action), each with q from `interp` (when it
/// answers), `+large` and `-large`. O(Π|axis|).
pub(super) fn grid_candidates(
    axes: &[Vec<f64>],
    large: f64,
    interp: impl Fn(&[f64]) -> Option<f64>,
) -> Vec<Candidate> {
    let mut out = Vec::new();
    let mut point = vec![0.0; axes.len()];
    let mut at = vec![0usize; axes.len()];
    if axes.iter().any(Vec::is_empty) {
        return out;
    }
    loop {
        for (k, &i) in at.iter().enumerate() {
            point[k] = axes[k][i];
        }
        let (states, action) = point.split_at(axes.len() - 1);
        let rule = |q: f64, kind: QKind| Candidate {
            rule: Rule::new(states.to_vec(), action[0], q),
            kind,
        };
        if let Some(q) = interp(&point).filter(|q| q.is_finite()) {
            out.push(rule(q, QKind::Input));
        }
        out.push(rule(large, QKind::High));
        out.push(rule(-large, QKind::Low));
        if !next_combination(&mut at, axes) {
            return out;
        }
    }
}

/// Step `at` to the next combination of `axes`, the last axis fastest; `false` after the last.
fn next_combination(at: &mut [usize], axes: &[Vec<f64>]) -> bool {
    for k in (0..at.len()).rev() {
        at[k] += 1;
        if at[k] < axes[k].len() {
            return true;
        }
        at[k] = 0;
    }
    false
}

/// The pairs of the first round: `+L` at the highest action and one state position with `-L`
/// at the same action and another position, as indices into `pool`. O(S²) for S positions.
pub(super) fn pairs(pool: &[Candidate]) -> Vec<[usize; 2]> {
    let top = pool
        .iter()
        .map(|c| c.rule.action)
        .fold(f64::NEG_INFINITY, f64::max);
    let at_top = |kind: QKind| -> Vec<usize> {
        (0..pool.len())
            .filter(|&i| pool[i].kind == kind && pool[i].rule.action == top)
            .collect()
    };
    let (high, low) = (at_top(QKind::High), at_top(QKind::Low));
    let mut out = Vec::with_capacity(high.len() * low.len());
    for &h in &high {
        for &l in &low {
            if pool[h].rule.states != pool[l].rule.states {
                out.push([h, l]);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_are_opposite_at_the_highest_action_and_two_positions() {
        let rule = |x: f64, a: f64, q: f64, kind| Candidate {
            rule: Rule::new(vec![x], a, q),
            kind,
        };
        let pool = grid_candidates(&[vec![0.0, 1.0], vec![-1.0, 1.0]], 2.0, |_| None);
        assert_eq!(pool.len(), 8);
        assert_eq!(pool[2], rule(0.0, 1.0, 2.0, QKind::High));
        assert_eq!(pairs(&pool), [[2, 7], [6, 3]]);
    }
}
