//! "Remove unnecessary MFs" (docs/friq-spec.md 5, \[M\], optional after a reduction): drop every state
//! dimension that is `any` (NaN) in every rule, and the terms of constant-scaling state
//! dimensions that no rule uses. The result is for reading: the environment needs every state,
//! and the terms are its grids, so the environment is left out when anything was dropped.
//! Q17 fixed: columns are visited from the last, so a removal never shifts a column still to
//! be visited.

use crate::model::{RuleBase, Scaling};

/// A pruned rule-base and what was dropped.
#[derive(Debug, Clone, PartialEq)]
pub struct Pruned {
    /// The rule-base without the dropped dimensions and terms.
    pub rulebase: RuleBase,
    /// Dropped state dimensions, in dimension order.
    pub dimensions: Vec<String>,
    /// Dropped terms, as (dimension, term).
    pub terms: Vec<(String, String)>,
}

/// Drop unused state dimensions and terms.
pub fn remove_unused(rb: &RuleBase) -> Pruned {
    let mut out = rb.clone();
    let mut dimensions = Vec::new();
    for k in (0..out.states.len()).rev() {
        if !out.rules.is_empty() && out.rules.iter().all(|r| r.states[k].is_nan()) {
            dimensions.push(out.states.remove(k).name);
            for r in &mut out.rules {
                r.states.remove(k);
            }
        }
    }
    dimensions.reverse();
    let mut terms = Vec::new();
    for (k, d) in out.states.iter_mut().enumerate() {
        if d.scaling == Scaling::Terms {
            continue;
        }
        let used = |v: f64| rb_uses(&out.rules, k, v);
        if !d.terms.iter().any(|t| used(t.value)) {
            continue;
        }
        d.terms.retain(|t| {
            let keep = used(t.value);
            if !keep {
                terms.push((d.name.clone(), t.name.clone()));
            }
            keep
        });
    }
    if !dimensions.is_empty() || !terms.is_empty() {
        out.environment = None;
        out.comments.push(format!(
            "Unused dimensions and terms removed (friq reduce --remove-unused); {}.",
            "for reading only: without them the environment cannot run this rule-base"
        ));
    }
    Pruned {
        rulebase: out,
        dimensions,
        terms,
    }
}

fn rb_uses(rules: &[crate::model::Rule], k: usize, v: f64) -> bool {
    rules.iter().any(|r| r.states[k] == v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::parse_str;
    use crate::language::print;

    const TINY: &str = include_str!("../../tests/fixtures/valid/tiny.frb");

    #[test]
    fn dimensions_any_in_every_rule_and_unused_terms_go() {
        let text = TINY
            .replace("velocity is slow", "velocity is any")
            .replace("velocity is fast", "velocity is any");
        let rb = parse_str("t", &text).unwrap();
        let p = remove_unused(&rb);
        assert_eq!(p.dimensions, ["velocity"]);
        assert_eq!(p.terms, [("position".to_string(), "middle".to_string())]);
        assert_eq!(p.rulebase.states.len(), 1);
        assert_eq!(p.rulebase.rules[1].states, [0.345]);
        assert_eq!(p.rulebase.environment, None);
        // It reads back as a rule file.
        let back = parse_str("p", &print(&p.rulebase)).unwrap();
        assert_eq!(print(&back), print(&p.rulebase));
    }

    #[test]
    fn a_rule_base_that_uses_everything_is_unchanged() {
        let rb = parse_str("t", &TINY.replace("    term middle = -0.475\n", "")).unwrap();
        assert_eq!(remove_unused(&rb).rulebase, rb);
    }
}
