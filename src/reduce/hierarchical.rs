//! Strategy 22 CLUSTER__HIERARCHICAL (docs/friq-spec.md 5), with the framework's quirks kept (Q19):
//!
//! H(RB) does nothing for fewer than 4 rules. Otherwise it splits RB around two pivots, P1 =
//! min_i(argmin_j d_ij) (in practice the first rule) and P2 = max_i(argmax_j d_ij) (not the
//! furthest pair), with the full-antecedent distance d; rules 1..|RB|-2 go left when
//! d(P1, j) <= thr and right otherwise (the last two rules get no branch), all-zero rows are
//! dropped. The signed max-q and min-q rules of each branch are its extremes; when max != min in
//! both branches they leave the branches. Then the accumulated final rule-base is tested (the
//! original while it is empty) by reward >= R_good alone; on failure, or while the final
//! rule-base is empty, the extremes are appended to it and H recurses on the right branch, then
//! on the left.
//!
//! The recursion is an explicit stack. An extreme already in the final rule-base is not
//! appended twice. When the recursion ends with a final rule-base that was never tested as it
//! stands, it is tested once more, so the result always passed the test.

use super::frame::{Candidate, Context, Plan, Step};
use super::report::Change;
use super::rules::{RuleList, antecedent_distance, first_extreme};

/// One H call after the split, waiting for its test.
#[derive(Debug, Clone)]
struct Split {
    extremes: Vec<usize>,
    node: RuleList,
    left: RuleList,
    right: RuleList,
    final_was_empty: bool,
}

#[derive(Debug, Clone, Default)]
pub(crate) struct Hierarchical {
    started: bool,
    original: RuleList,
    stack: Vec<RuleList>,
    result: RuleList,
    pending: Option<Split>,
    checked: bool,
}

impl Plan for Hierarchical {
    fn propose(&mut self, current: &RuleList, _: &Context) -> Step {
        if !self.started {
            self.started = true;
            self.original = current.clone();
            self.stack.push(current.clone());
        }
        while let Some(node) = self.stack.pop() {
            if node.len() < 4 {
                continue;
            }
            let final_was_empty = self.result.is_empty();
            self.pending = Some(split(node, final_was_empty));
            let rules = if final_was_empty {
                &self.original
            } else {
                &self.result
            };
            return Step::Test(build(rules.clone()));
        }
        if self.checked || self.result.is_empty() || self.result == *current {
            return Step::Done;
        }
        self.checked = true;
        Step::Test(build(self.result.clone()))
    }

    fn resolve(&mut self, accepted: bool) {
        let Some(s) = self.pending.take() else {
            return;
        };
        if !accepted || s.final_was_empty {
            for &i in &s.extremes {
                if self.result.position(s.node.id(i)).is_none() {
                    self.result.push(s.node.id(i), s.node.rule(i).clone());
                }
            }
            // Right first: it is popped first.
            self.stack.push(s.left);
            self.stack.push(s.right);
        }
    }
}

fn build(rules: RuleList) -> Candidate {
    let kept = rules.ids().collect();
    Candidate {
        rules,
        change: Change::Build {
            kept,
            added: vec![],
        },
    }
}

/// Split a node (at least 4 rules) into branches and extremes.
fn split(node: RuleList, final_was_empty: bool) -> Split {
    let n = node.len();
    let d: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| antecedent_distance(node.rule(i), node.rule(j)))
                .collect()
        })
        .collect();
    let arg = |row: &[f64], max: bool| first_extreme(row.iter().copied(), max).unwrap_or(0);
    let p1 = d.iter().map(|row| arg(row, false)).min().unwrap_or(0);
    let p2 = d.iter().map(|row| arg(row, true)).max().unwrap_or(0);
    let far = |p: usize| d[p].iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let thr = (far(p1) / 2.0 + far(p2) / 2.0) / 2.0;
    let (mut left, mut right) = (Vec::new(), Vec::new());
    for j in (0..n - 2).filter(|&j| !all_zero(&node, j)) {
        if d[p1][j] <= thr {
            left.push(j);
        } else {
            right.push(j);
        }
    }
    let (lx, rx) = (extremes(&node, &left), extremes(&node, &right));
    let distinct =
        |x: &Option<(usize, usize)>| x.is_some_and(|(hi, lo)| node.rule(hi).q != node.rule(lo).q);
    if distinct(&lx) && distinct(&rx) {
        for (branch, x) in [(&mut left, lx), (&mut right, rx)] {
            if let Some((hi, lo)) = x {
                branch.retain(|&j| j != hi && j != lo);
            }
        }
    }
    let mut ex: Vec<usize> = Vec::new();
    for (hi, lo) in [lx, rx].into_iter().flatten() {
        for i in [hi, lo] {
            if !ex.contains(&i) {
                ex.push(i);
            }
        }
    }
    Split {
        extremes: ex,
        left: subset(&node, &left),
        right: subset(&node, &right),
        node,
        final_was_empty,
    }
}

/// The signed max-q and min-q rules of a branch.
fn extremes(node: &RuleList, branch: &[usize]) -> Option<(usize, usize)> {
    let q = || branch.iter().map(|&j| node.rule(j).q);
    Some((
        branch[first_extreme(q(), true)?],
        branch[first_extreme(q(), false)?],
    ))
}

/// A row whose antecedents and q are all 0 (Q19: the framework drops them).
fn all_zero(node: &RuleList, j: usize) -> bool {
    let r = node.rule(j);
    r.q == 0.0 && r.antecedents().all(|a| a == 0.0)
}

fn subset(node: &RuleList, indices: &[usize]) -> RuleList {
    let ids: Vec<_> = indices.iter().map(|&i| node.id(i)).collect();
    node.only(&ids)
}
