//! Strategies 1 MIN_Q and 2 MAX_Q (docs/friq-spec.md 5): take the unmarked rule with the smallest
//! (largest) |q|, remove it and test; on reject restore it at its index and mark it; stop when
//! every rule is marked. Also the fallback of HALF_GROUP_REMOVAL.
//!
//! Every rule is picked once (removed or marked) and rules are only removed, so the picks are
//! the rules of the starting rule-base in one order fixed at the start: by |q| (ascending for
//! MIN_Q, descending for MAX_Q), ties in rule-base order (the first extreme, docs/friq-spec.md
//! 5), rules with NaN q never. The plan sorts once, O(n log n), and then walks that order: a
//! proposal costs finding the rule's index, O(n), and copying the list without it.

use std::sync::Arc;

use super::frame::{Candidate, Context, Plan, Step};
use super::report::Change;
use super::rules::{RuleId, RuleList};

#[derive(Debug, Clone)]
pub(crate) struct ByQ {
    max: bool,
    /// The picks in order, made from the rule-base the plan starts on (shared by the clones
    /// of the speculative driver).
    order: Option<Arc<[RuleId]>>,
    /// The next pick.
    next: usize,
}

impl ByQ {
    /// MIN_Q, or MAX_Q with `max`.
    pub fn new(max: bool) -> ByQ {
        ByQ {
            max,
            order: None,
            next: 0,
        }
    }
}

/// The ids of `list` by |q| (descending with `max`), stable, without NaN q.
fn pick_order(list: &RuleList, max: bool) -> Arc<[RuleId]> {
    let mut keyed: Vec<(f64, RuleId)> = (0..list.len())
        .map(|i| (list.rule(i).q.abs(), list.id(i)))
        .filter(|(k, _)| !k.is_nan())
        .collect();
    keyed.sort_by(|a, b| {
        let o = a.0.total_cmp(&b.0);
        if max { o.reverse() } else { o }
    });
    keyed.into_iter().map(|(_, id)| id).collect()
}

impl Plan for ByQ {
    fn propose(&mut self, current: &RuleList, _: &Context) -> Step {
        let order = self
            .order
            .get_or_insert_with(|| pick_order(current, self.max));
        let Some(&id) = order.get(self.next) else {
            return Step::Done;
        };
        let i = current
            .position(id)
            .expect("a pick is still in the rule-base");
        // Rejecting restores the rule at its original index: the current list is unchanged.
        Step::Test(Candidate {
            rules: current.without(&[i]),
            change: Change::Remove {
                removed: vec![id],
                added: vec![],
            },
        })
    }

    fn resolve(&mut self, _accepted: bool) {
        // Removed or marked: either way the rule is never picked again.
        self.next += 1;
    }
}
