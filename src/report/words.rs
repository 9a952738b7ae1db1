//! The words a rule is read with (docs/friq-spec.md 9 "Words for rules"): its standing among
//! the actions at its own position, and hedged names for values between terms.
//!
//! A quality word names q on an absolute scale, which misleads where every q has one sign: in
//! mountain car every q is negative, so the rules the greedy policy follows would read "bad".
//! The standing instead compares the rule's action with the other actions *at the rule's
//! position*, as the rule-base answers there through FIVE, so it says what the greedy policy
//! does at that state.

use serde::Serialize;

use crate::five;
use crate::inference::{EnginePath, Interpolator};
use crate::model::{Rule, RuleBase};

/// How close (absolutely) a value must be to a term's value to be read as that term: the
/// reference's humanize tolerance (docs/friq-spec.md 6).
pub const TERM_TOLERANCE: f64 = 1e-4;

/// How an action value reads: its label and its clause (the action's phrase), as the
/// rule's own cells read (the report's contexts describe them; words knows no context).
pub type Describe<'a> = &'a dyn Fn(f64) -> (String, Option<String>);

/// Which words describe a rule in sentences and in the label table's quality column.
///
/// ```
/// use friq::report::{RuleBaseContext, Template, Templates, Words};
///
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let render = |words| {
///     Templates::embedded().render(
///         Template::Sentences,
///         &RuleBaseContext::with_words(&rb, words),
///     )
/// };
/// assert!(render(Words::Relative)?.contains("is the best action here"));
/// assert!(render(Words::Absolute)?.contains("is a very bad idea: do something else."));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Words {
    /// The rule's action against the other actions at its position ([`Standing`]): "the best
    /// action here", "worse than push to the left".
    #[default]
    Relative,
    /// The quality word of q alone (the file's `quality` block, else the reference's humanize
    /// label): "... is a bad idea: do something else."
    Absolute,
}

/// Where a rule's action stands among the actions at its position.
///
/// ```
/// use friq::report::{Rank, RuleBaseContext};
///
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let standing = RuleBaseContext::new(&rb).rules[0].standing.clone().unwrap();
/// assert_eq!((standing.rank, standing.place), (Rank::Best, 1));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Rank {
    /// Its q is larger than every other action's: the greedy policy takes it here.
    Best,
    /// Its q equals the largest other q (the greedy policy takes the first of them).
    Tied,
    /// Another action has a larger q.
    Worse,
}

/// A rule's action compared with every action term at the rule's state antecedents, by the
/// rule-base's own answers there (FIVE, `any` antecedents as don't-care coordinates).
///
/// ```
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let rules = friq::report::RuleBaseContext::new(&rb).rules;
/// let standing = rules[0]
///     .standing
///     .as_ref()
///     .expect("an answer at its position");
/// assert_eq!(standing.phrase, "the best action here");
/// assert!(standing.actions >= 2);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Serialize)]
pub struct Standing {
    /// `best`, `tied` or `worse`.
    pub rank: Rank,
    /// 1 + how many actions have a larger q here.
    pub place: usize,
    /// How many actions were compared: the action terms, and the rule's action when it is
    /// none of them.
    pub actions: usize,
    /// The rule-base's q of the rule's action at its position (it differs from the rule's q
    /// when another rule answers that point first).
    pub q: f64,
    /// What it is compared with, by label: the greedy action (`worse`), the actions with the
    /// same q (`tied`) or the runner-up (`best`); repeated labels once.
    pub rivals: Vec<String>,
    /// The same as action clauses (the action's phrase).
    pub rival_clauses: Vec<String>,
    /// Table words: `best here`, `as good as LABEL`, `all equal here` (every other action
    /// ties), `worse than LABEL`.
    pub label: String,
    /// Sentence words: `the best action here`, `as good as CLAUSE`, `as good as any other
    /// action here`, `worse than CLAUSE`.
    pub phrase: String,
}

/// The standing of the rules in `range` (within the rule count), in rule order; `None` for
/// every rule when the rule-base cannot be loaded into FIVE, and for a rule where the
/// rule-base has no answer (no weights). O(r·A·R) for r of R rules and A action terms: one
/// FIVE query per rule and action. `action` describes the rivals' action values.
pub(super) fn standings(
    rb: &RuleBase,
    action: Describe<'_>,
    range: std::ops::Range<usize>,
) -> Vec<Option<Standing>> {
    let rules = &rb.rules[range];
    let Ok(interpolator) = Interpolator::new(rb, EnginePath::Auto) else {
        return vec![None; rules.len()];
    };
    let mut ws = interpolator.workspace();
    rules
        .iter()
        .map(|r| standing(&interpolator, rb, action, r, &mut ws))
        .collect()
}

fn standing(
    interpolator: &Interpolator,
    rb: &RuleBase,
    action: Describe<'_>,
    rule: &Rule,
    ws: &mut five::Workspace,
) -> Option<Standing> {
    let q = interpolator.at_state(&rule.states, 0, ws).ok()?.q;
    let values = rb.action.grid();
    let own = values
        .iter()
        .position(|v| (v - rule.action).abs() <= TERM_TOLERANCE);
    let own_q = match own {
        Some(i) => q[i],
        None => {
            let mut point = rule.states.clone();
            point.push(rule.action);
            interpolator.q_at(&point, ws).ok()?
        }
    };
    if own_q.is_nan() || q.iter().any(|v| v.is_nan()) {
        return None;
    }
    let others: Vec<usize> = (0..q.len()).filter(|i| Some(*i) != own).collect();
    let best_other = others
        .iter()
        .map(|&i| q[i])
        .fold(f64::NEG_INFINITY, f64::max);
    let (rank, rivals): (Rank, Vec<usize>) = if own_q > best_other {
        let (runner_up, _) = five::first_max(&others.iter().map(|&i| q[i]).collect::<Vec<_>>());
        (
            Rank::Best,
            others.get(runner_up).copied().into_iter().collect(),
        )
    } else if own_q == best_other {
        let tied = others.iter().copied().filter(|&i| q[i] == own_q).collect();
        (Rank::Tied, tied)
    } else {
        (Rank::Worse, vec![five::first_max(&q).0])
    };
    let cells: Vec<(String, Option<String>)> = rivals.iter().map(|&i| action(values[i])).collect();
    let labels = unique(cells.iter().map(|c| c.0.clone()));
    let clauses = unique(cells.iter().filter_map(|c| c.1.clone()));
    let (label, phrase) = match rank {
        Rank::Best => ("best here".to_string(), "the best action here".to_string()),
        // Every other action ties (e.g. a seed's q = 0 everywhere): naming them all says less.
        Rank::Tied if others.len() > 1 && rivals.len() == others.len() => (
            "all equal here".to_string(),
            "as good as any other action here".to_string(),
        ),
        Rank::Tied => (
            format!("as good as {}", labels.join(" or ")),
            format!("as good as {}", clauses.join(" or ")),
        ),
        Rank::Worse => (
            format!("worse than {}", labels.join(" or ")),
            format!("worse than {}", clauses.join(" or ")),
        ),
    };
    Some(Standing {
        rank,
        place: 1 + others.iter().filter(|&&i| q[i] > own_q).count(),
        actions: others.len() + 1,
        q: own_q,
        rivals: labels,
        rival_clauses: clauses,
        label,
        phrase,
    })
}

/// The items in order, each once.
fn unique(items: impl Iterator<Item = String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for item in items {
        if !out.contains(&item) {
            out.push(item);
        }
    }
    out
}

/// A value that is no term, in words: the nearest term with a hedge. Within a quarter of the
/// gap to the nearest term it is `about P` (P the term's phrase); between two terms otherwise
/// `between P and Q` (`about P` when both read alike); outside the terms' span and farther
/// than a quarter gap, `beyond P`. The action reads `something like P` and `something between
/// P and Q`, as its phrases are commands. `None` without a gap to measure by (fewer than two
/// terms and no `resolution`): the number is then shown.
///
/// ```
/// use friq::report::hedge;
///
/// let terms = [(0.0, "standing"), (1.0, "moving")];
/// assert_eq!(
///     hedge(&terms, None, 0.1, false).as_deref(),
///     Some("about standing")
/// );
/// assert_eq!(
///     hedge(&terms, None, 0.5, false).as_deref(),
///     Some("between standing and moving")
/// );
/// assert_eq!(hedge(&[(0.0, "standing")], None, 0.5, false), None); // no gap to measure by
/// ```
pub fn hedge(
    terms: &[(f64, &str)],
    resolution: Option<f64>,
    v: f64,
    action: bool,
) -> Option<String> {
    let gap = |i: usize, j: usize| match (terms.get(i), terms.get(j)) {
        (Some(a), Some(b)) => Some((b.0 - a.0).abs()),
        _ => resolution,
    };
    let about = |p: &str| {
        if action {
            format!("something like {p}")
        } else {
            format!("about {p}")
        }
    };
    let (first, last) = (terms.first()?, terms.last()?);
    let near = |t: &(f64, &str), g: f64| (v - t.0).abs() <= g / 4.0;
    if v < first.0 {
        let g = gap(0, 1)?;
        return Some(if near(first, g) {
            about(first.1)
        } else {
            format!("beyond {}", first.1)
        });
    }
    if v > last.0 {
        let n = terms.len();
        let g = gap(n.wrapping_sub(2), n - 1)?;
        return Some(if near(last, g) {
            about(last.1)
        } else {
            format!("beyond {}", last.1)
        });
    }
    let i = terms.windows(2).position(|w| v <= w[1].0)?;
    let (a, b) = (&terms[i], &terms[i + 1]);
    let g = b.0 - a.0;
    Some(if a.1 == b.1 || near(a, g) {
        about(a.1)
    } else if near(b, g) {
        about(b.1)
    } else if action {
        format!("something between {} and {}", a.1, b.1)
    } else {
        format!("between {} and {}", a.1, b.1)
    })
}

#[cfg(test)]
mod tests {
    use super::hedge;

    #[test]
    fn values_between_terms_name_the_nearest_with_a_hedge() {
        let terms = [(-1.0, "left"), (0.0, "stands"), (1.0, "right")];
        let h = |v| hedge(&terms, None, v, false).unwrap();
        assert_eq!(h(0.75), "about right");
        assert_eq!(h(0.5), "between stands and right");
        assert_eq!(h(0.0625), "about stands");
        assert_eq!(h(-1.2), "about left");
        assert_eq!(h(1.5), "beyond right");
        assert_eq!(
            hedge(&terms, None, 0.5, true).unwrap(),
            "something between stands and right"
        );
        let alike = [(0.3, "slowly"), (0.4, "slowly")];
        assert_eq!(
            hedge(&alike, None, 0.35, true).unwrap(),
            "something like slowly"
        );
        let one = [(0.0, "zero")];
        assert_eq!(hedge(&one, Some(1.0), 0.2, false).unwrap(), "about zero");
        assert_eq!(hedge(&one, None, 0.2, false), None);
        assert_eq!(hedge(&[], Some(1.0), 0.2, false), None);
    }
}
