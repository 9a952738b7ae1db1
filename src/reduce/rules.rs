//! The ordered rule list a reduction works on, with a stable identity for every rule.
//!
//! Strategies remove, restore, merge and reorder rules; the report tells which input rule
//! survived and why, so every rule carries a [`RuleId`]: its 0-based index in the input, or a
//! fresh number for rules a strategy creates (merged means, centroids).

use std::collections::HashSet;
use std::fmt;
use std::sync::Arc;

use crate::model::Rule;
use crate::model::same_value;

/// The identity of a rule across a reduction: `RuleId(i)` is input rule `i` (0-based); ids from
/// the input length upward name rules a strategy created. Displays 1-based, `#1` for the first
/// input rule, as the paper numbers rules (R#).
///
/// ```
/// use friq::workflow::reduction::RuleId;
///
/// assert_eq!(RuleId(0).to_string(), "#1"); // numbered as the paper numbers rules (R#)
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct RuleId(pub usize);

impl fmt::Display for RuleId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "#{}", self.0 + 1)
    }
}

/// Rules in rule-base order (order matters, docs/friq-spec.md 1) with their ids.
///
/// A reduction makes one candidate per trial, most of them the current rule-base with a rule
/// or a few left out: 20,000 trials on 20,000 rules for MIN_Q. So a list does not own its
/// rules: it holds the run's input, shared by every list of the run, and one slot per rule,
/// an index into the input or into the few rules it has of its own (created rules, changed
/// antecedents). Leaving rules out copies the slots, O(n) machine words, and never a rule;
/// an oracle can tell the input rules a candidate keeps from the slots alone
/// ([`RuleList::input_subset`]).
///
/// ```
/// use friq::workflow::reduction::{RuleId, RuleList};
///
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let list = RuleList::numbered(&rb.rules);
/// let fewer = list.without(&[0, 2]);
/// assert_eq!(fewer.len(), 3);
/// assert_eq!(
///     fewer.ids().collect::<Vec<_>>(),
///     [RuleId(1), RuleId(3), RuleId(4)]
/// );
/// assert_eq!(fewer.rule(0), &rb.rules[1]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct RuleList {
    /// The run's input: slot `s < input.len()` is input rule `s`, unchanged, `RuleId(s)`.
    input: Arc<[Rule]>,
    /// The list's own rules with their ids: slot `input.len() + k` is `own[k]`.
    own: Vec<(RuleId, Rule)>,
    /// One per rule, in order.
    slots: Vec<usize>,
}

impl PartialEq for RuleList {
    /// The same rules (by value) with the same ids in the same order.
    fn eq(&self, other: &RuleList) -> bool {
        self.len() == other.len()
            && (0..self.len()).all(|i| self.id(i) == other.id(i) && self.rule(i) == other.rule(i))
    }
}

impl RuleList {
    /// The input of a reduction: rule `i` gets `RuleId(i)`.
    pub fn numbered(rules: &[Rule]) -> RuleList {
        RuleList {
            input: rules.into(),
            own: Vec::new(),
            slots: (0..rules.len()).collect(),
        }
    }

    /// The number of rules.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Whether there are no rules.
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// The rules, in order.
    pub fn rules(&self) -> impl ExactSizeIterator<Item = &Rule> + '_ {
        (0..self.len()).map(|i| self.rule(i))
    }

    /// The rules, in order, as a rule list of their own. O(n) rules cloned.
    pub fn to_rules(&self) -> Vec<Rule> {
        self.rules().cloned().collect()
    }

    /// The identities of the rules, in order.
    pub fn ids(&self) -> impl ExactSizeIterator<Item = RuleId> + '_ {
        (0..self.len()).map(|i| self.id(i))
    }

    /// The `i`-th rule.
    pub fn rule(&self, i: usize) -> &Rule {
        let s = self.slots[i];
        match s.checked_sub(self.input.len()) {
            None => &self.input[s],
            Some(k) => &self.own[k].1,
        }
    }

    /// The identity of the `i`-th rule.
    pub fn id(&self, i: usize) -> RuleId {
        let s = self.slots[i];
        match s.checked_sub(self.input.len()) {
            None => RuleId(s),
            Some(k) => self.own[k].0,
        }
    }

    /// The consequents in rule order.
    pub fn qs(&self) -> impl Iterator<Item = f64> + '_ {
        self.rules().map(|r| r.q)
    }

    /// The position of the rule with this id. O(n).
    pub fn position(&self, id: RuleId) -> Option<usize> {
        let n = self.input.len();
        self.slots.iter().position(|&s| match s.checked_sub(n) {
            None => s == id.0,
            Some(k) => self.own[k].0 == id,
        })
    }

    /// The input index of the `i`-th rule when it is an unchanged input rule.
    pub fn input_index(&self, i: usize) -> Option<usize> {
        Some(self.slots[i]).filter(|&s| s < self.input.len())
    }

    /// The input every list of this run shares.
    pub fn input(&self) -> &Arc<[Rule]> {
        &self.input
    }

    /// When every rule is an unchanged input rule, in input order: their indices in the
    /// input (strictly increasing). O(n), no rule compared.
    pub fn input_subset(&self) -> Option<&[usize]> {
        let n = self.input.len();
        let ordered = self.slots.windows(2).all(|p| p[0] < p[1]);
        (ordered && self.slots.last().is_none_or(|&s| s < n)).then_some(&self.slots[..])
    }

    /// Append a rule. Input rule `id` unchanged (bit for bit, comments too) takes its input
    /// slot.
    pub fn push(&mut self, id: RuleId, rule: Rule) {
        if self
            .input
            .get(id.0)
            .is_some_and(|r| same_bits(r, &rule) && r.comments == rule.comments)
        {
            self.slots.push(id.0);
        } else {
            self.slots.push(self.input.len() + self.own.len());
            self.own.push((id, rule));
        }
    }

    /// Without the rules at `indices` (any order); the others keep their order. O(n) slots
    /// (plus the list's own rules).
    pub fn without(&self, indices: &[usize]) -> RuleList {
        if self.own.is_empty() && indices.len() <= 8 {
            // Input slots only and few gaps: copy the runs between them.
            let mut gaps: Vec<usize> = indices
                .iter()
                .copied()
                .filter(|&i| i < self.len())
                .collect();
            gaps.sort_unstable();
            gaps.dedup();
            let mut slots = Vec::with_capacity(self.len());
            let mut from = 0;
            for g in gaps.into_iter().chain(std::iter::once(self.len())) {
                slots.extend_from_slice(&self.slots[from..g]);
                from = g + 1;
            }
            return RuleList {
                input: Arc::clone(&self.input),
                own: Vec::new(),
                slots,
            };
        }
        let drop = Positions::new(indices, self.len());
        self.filtered(|i| !drop.has(i))
    }

    /// Only the rules whose ids are in `keep` (any order), in this list's order.
    pub fn only(&self, keep: &[RuleId]) -> RuleList {
        let keep: HashSet<RuleId> = keep.iter().copied().collect();
        self.filtered(|i| keep.contains(&self.id(i)))
    }

    /// Without the rules whose ids are in `drop`, in this list's order.
    pub fn without_ids(&self, drop: &[RuleId]) -> RuleList {
        let drop: HashSet<RuleId> = drop.iter().copied().collect();
        self.filtered(|i| !drop.contains(&self.id(i)))
    }

    /// The rules at the positions `keep` accepts, in order; own rules no slot uses any more
    /// are dropped.
    fn filtered(&self, keep: impl Fn(usize) -> bool) -> RuleList {
        self.reordered((0..self.len()).filter(|&i| keep(i)))
    }

    /// The rules at these positions, in this order.
    fn reordered(&self, positions: impl Iterator<Item = usize>) -> RuleList {
        let n = self.input.len();
        let mut out = RuleList {
            input: Arc::clone(&self.input),
            own: Vec::new(),
            slots: Vec::with_capacity(self.len()),
        };
        for i in positions {
            let s = self.slots[i];
            if s < n {
                out.slots.push(s);
            } else {
                out.slots.push(n + out.own.len());
                out.own.push(self.own[s - n].clone());
            }
        }
        out
    }

    /// Mutable access to one rule (for setting antecedents): an input rule becomes one of
    /// the list's own first, with its id.
    pub fn rule_mut(&mut self, i: usize) -> &mut Rule {
        let n = self.input.len();
        if self.slots[i] < n {
            let s = self.slots[i];
            self.slots[i] = n + self.own.len();
            self.own.push((RuleId(s), self.input[s].clone()));
        }
        &mut self.own[self.slots[i] - n].1
    }

    /// Stable sort by |q|, ascending or descending (docs/friq-spec.md 5 strategies 7, 8, 11, 12).
    pub fn sorted_by_abs_q(&self, descending: bool) -> RuleList {
        let mut order: Vec<usize> = (0..self.len()).collect();
        order.sort_by(|&a, &b| {
            let o = self.rule(a).q.abs().total_cmp(&self.rule(b).q.abs());
            if descending { o.reverse() } else { o }
        });
        self.reordered(order.into_iter())
    }

    /// The rules as full numeric rows: states, action, q (the rows k-means clusters).
    pub fn rows(&self) -> Vec<Vec<f64>> {
        self.rules().map(row).collect()
    }

    /// Whether some rule has exactly this row (antecedents and q; NaN equals NaN).
    pub fn contains_row(&self, rule: &Rule) -> bool {
        let r = row(rule);
        self.rules()
            .any(|x| row(x).iter().zip(&r).all(|(a, b)| same_value(*a, *b)))
    }
}

/// Positions to leave out: a short list searched, a long one as flags (O(1) per test).
enum Positions<'a> {
    Few(&'a [usize]),
    Many(Vec<bool>),
}

impl<'a> Positions<'a> {
    fn new(indices: &'a [usize], len: usize) -> Positions<'a> {
        if indices.len() <= 8 {
            return Positions::Few(indices);
        }
        let mut flags = vec![false; len];
        indices
            .iter()
            .filter(|&&i| i < len)
            .for_each(|&i| flags[i] = true);
        Positions::Many(flags)
    }

    fn has(&self, i: usize) -> bool {
        match self {
            Positions::Few(list) => list.contains(&i),
            Positions::Many(flags) => flags[i],
        }
    }
}

/// Whether two rules are the same bits (antecedents and q; comments aside).
pub fn same_bits(a: &Rule, b: &Rule) -> bool {
    a.q.to_bits() == b.q.to_bits()
        && a.states.len() == b.states.len()
        && a.antecedents()
            .zip(b.antecedents())
            .all(|(x, y)| x.to_bits() == y.to_bits())
}

/// A rule as a row: states, action, q.
pub fn row(rule: &Rule) -> Vec<f64> {
    rule.antecedents().chain(std::iter::once(rule.q)).collect()
}

/// A rule from a row of `states + 2` numbers (states, action, q).
pub fn from_row(row: &[f64]) -> Rule {
    let n = row.len() - 2;
    Rule::new(row[..n].to_vec(), row[n], row[n + 1])
}

/// Euclidean distance over the state antecedents only; a NaN ("don't care") on either side
/// contributes 0, as in FIVE (docs/friq-spec.md 2.7, 2.11). The similar-rule test of strategies 5,
/// 10-13 compares it with 0.1 ([M] similar-rule distance, docs/friq-spec.md 4).
pub fn state_distance(a: &Rule, b: &Rule) -> f64 {
    euclid(a.states.iter().copied(), b.states.iter().copied())
}

/// Euclidean distance over all antecedents (states and action), NaN contributing 0: the
/// "full-antecedent" distance of strategy 22.
pub fn antecedent_distance(a: &Rule, b: &Rule) -> f64 {
    euclid(a.antecedents(), b.antecedents())
}

fn euclid(a: impl Iterator<Item = f64>, b: impl Iterator<Item = f64>) -> f64 {
    let mut sum = 0.0;
    for (x, y) in a.zip(b) {
        if !x.is_nan() && !y.is_nan() {
            sum += (x - y) * (x - y);
        }
    }
    sum.sqrt()
}

/// The column mean of `members` (states, action and q), summed in the given order. A NaN in a
/// column makes the mean NaN there: a member that does not care keeps the merged rule from
/// caring (strategies 9 and 13).
pub fn mean_rule(members: &[&Rule]) -> Rule {
    let rows: Vec<Vec<f64>> = members.iter().map(|r| row(r)).collect();
    let n = rows.len() as f64;
    let width = rows[0].len();
    let mean: Vec<f64> = (0..width)
        .map(|c| rows.iter().map(|r| r[c]).sum::<f64>() / n)
        .collect();
    from_row(&mean)
}

/// First index of the largest (`max`) or smallest key, skipping NaN keys (docs/friq-spec.md 5: ties
/// go to the first index; marked rules have NaN q).
pub fn first_extreme(keys: impl Iterator<Item = f64>, max: bool) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (i, k) in keys.enumerate().filter(|(_, k)| !k.is_nan()) {
        let better = match best {
            None => true,
            Some((_, b)) => (max && k > b) || (!max && k < b),
        };
        if better {
            best = Some((i, k));
        }
    }
    best.map(|(i, _)| i)
}

/// The shadow copy of the consequents in which a rule is "marked" by setting its q to NaN
/// (docs/friq-spec.md 5). Kept aligned with the current rule-base: accepted removals remove entries.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Marks(Vec<f64>);

impl Marks {
    /// No rule marked.
    pub fn of(list: &RuleList) -> Marks {
        Marks(list.qs().collect())
    }

    /// |q| of the unmarked rules, with their indices.
    pub fn unmarked(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.0
            .iter()
            .enumerate()
            .filter(|(_, q)| !q.is_nan())
            .map(|(i, q)| (i, q.abs()))
    }

    pub fn mark(&mut self, i: usize) {
        self.0[i] = f64::NAN;
    }

    /// Drop the entries of removed rules.
    pub fn remove(&mut self, indices: &[usize]) {
        let mut i = 0;
        self.0.retain(|_| {
            i += 1;
            !indices.contains(&(i - 1))
        });
    }
}

/// A centroid row as a rule, its antecedents clipped to the universes (strategies 16-18).
pub fn clipped_rule(row: &[f64], bounds: &[(f64, f64)], comment: String) -> Rule {
    let mut rule = from_row(row);
    for (v, &(lo, hi)) in rule.states.iter_mut().zip(bounds) {
        *v = v.clamp(lo, hi);
    }
    if let Some(&(lo, hi)) = bounds.last() {
        rule.action = rule.action.clamp(lo, hi);
    }
    rule.comments = vec![comment];
    rule
}

/// "#3, #7, #12".
pub fn id_list(ids: impl Iterator<Item = RuleId>) -> String {
    ids.map(|i| i.to_string()).collect::<Vec<_>>().join(", ")
}
