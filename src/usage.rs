//! Rule usage in a greedy run (docs/friq-spec.md 6, "Measure RB usage").
//!
//! One greedy episode without updates. At every greedy selection (the first one and one per
//! step), for every candidate action, the normalised weight vector of FIVE (2.10; an exact hit
//! gives 1 to each hitting rule) is added to a per-rule sum u_r. Beside the reference's sums,
//! friq counts how often each rule carries the largest weight at the action actually chosen:
//! the rule that "decided" that step.

use crate::env::SessionFactory;
use crate::error::{Diagnostics, Error};
use crate::evaluation::traced_episodes;
use crate::five::{Hit, first_max};
use crate::inference::{EnginePath, Interpolator};
use crate::learn::{EpisodeOutcome, Problem};
use crate::model::RuleBase;

/// What one greedy episode says about each rule.
#[derive(Debug, Clone, PartialEq)]
pub struct Usage {
    /// Σ of the rule's normalised weight over every selection and candidate action.
    pub weight: Vec<f64>,
    /// How many selections the rule carried the largest weight at the chosen action.
    pub decisive: Vec<usize>,
    /// Number of greedy selections.
    pub selections: usize,
    /// The episode that was measured.
    pub outcome: EpisodeOutcome,
}

/// Run one greedy episode of the rule-base's environment (or in `sessions` when given, an
/// environment outside friq's registry such as a Python object) and measure each rule's
/// usage. O(selections × actions × rules).
pub fn measure(rb: &RuleBase, sessions: Option<SessionFactory>) -> Result<Usage, Diagnostics> {
    let problem = Problem::builder(rb).sessions(sessions).build()?;
    // The states each selection saw, and the action it chose.
    let mut selections: Vec<(Vec<f64>, usize)> = Vec::new();
    let mut last_next = None;
    let mut trace = |_: usize, r: &crate::learn::StepRecord<'_>| {
        selections.push((r.quantised.to_vec(), r.action));
        last_next = Some((r.next_quantised.to_vec(), r.next_action));
    };
    let outcome = traced_episodes(&problem, rb, 0..1, Some(&mut trace))?
        .pop()
        .expect("one episode");
    let fi = Interpolator::new(rb, EnginePath::Auto)?;
    // The selection after the last step (3.4 selects a2 even on a terminal step).
    selections.extend(last_next);
    accumulate(&fi, rb.rules.len(), &selections, outcome).map_err(Diagnostics::from)
}

fn accumulate(
    fi: &Interpolator,
    rules: usize,
    selections: &[(Vec<f64>, usize)],
    outcome: EpisodeOutcome,
) -> Result<Usage, Error> {
    let mut usage = Usage {
        weight: vec![0.0; rules],
        decisive: vec![0; rules],
        selections: selections.len(),
        outcome,
    };
    let mut ws = fi.workspace();
    let mut w = Vec::with_capacity(rules);
    let mut point = Vec::new();
    for (state, chosen) in selections {
        for (i, &a) in fi.actions().values().iter().enumerate() {
            point.clear();
            point.extend_from_slice(state);
            point.push(a);
            let hit = fi
                .engine()
                .normalized_weights(&point, &mut ws, &mut w)
                .map_err(|e| Error::from(e).within("usage"))?;
            for (u, x) in usage.weight.iter_mut().zip(&w) {
                *u += x;
            }
            if i == *chosen {
                let top = match hit {
                    Hit::Exact { first, .. } => Some(first),
                    Hit::Interpolated { .. } => decisive_rule(&w),
                };
                if let Some(r) = top {
                    usage.decisive[r] += 1;
                }
            }
        }
    }
    Ok(usage)
}

/// The rule with the first largest weight, if any rule has weight at all.
fn decisive_rule(w: &[f64]) -> Option<usize> {
    let (r, x) = first_max(w);
    (x > 0.0).then_some(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_decisive_rule_is_the_first_of_equals() {
        assert_eq!(decisive_rule(&[0.2, 0.4, 0.4]), Some(1));
        assert_eq!(decisive_rule(&[0.0, 0.0]), None);
    }
}
