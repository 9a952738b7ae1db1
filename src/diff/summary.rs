//! The counts of what changed, and the one-line summary made from them.

use serde::Serialize;

use super::{Diff, DimensionChange, EnvironmentChange, RuleChange, SettingKind, TermChange};

/// How many things were removed, added and changed.
///
/// ```
/// use friq::diff::Tally;
///
/// let a = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let mut b = a.clone();
/// b.rules.truncate(30);
/// let rules = friq::diff::compare(&a, &b, friq::diff::DEFAULT_TOLERANCE)
///     .counts()
///     .rules;
/// assert_eq!(
///     rules,
///     Tally {
///         removed: 2,
///         added: 0,
///         changed: 0
///     }
/// );
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Tally {
    /// Only in `a`.
    pub removed: usize,
    /// Only in `b`.
    pub added: usize,
    /// In both, different (a term: moved).
    pub changed: usize,
}

impl Tally {
    fn total(&self) -> usize {
        self.removed + self.added + self.changed
    }

    /// "2 rules removed, 1 added", with `moved` as the verb of changes.
    fn phrase(&self, noun: &str, changed: &str) -> Option<String> {
        let parts: Vec<(usize, &str)> = [
            (self.removed, "removed"),
            (self.added, "added"),
            (self.changed, changed),
        ]
        .into_iter()
        .filter(|(n, _)| *n > 0)
        .collect();
        let ((first, verb), rest) = parts.split_first()?;
        let mut out = count(*first, noun, verb);
        for (n, verb) in rest {
            out.push_str(&format!(", {n} {verb}"));
        }
        Some(out)
    }
}

/// Everything [`Diff::summary`] says, as numbers (the JSON's `counts`).
///
/// ```
/// use friq::diff::Counts;
///
/// let a = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let mut b = a.clone();
/// b.rules.pop();
/// let diff = friq::diff::compare(&a, &b, friq::diff::DEFAULT_TOLERANCE);
/// let counts = Counts::of(&diff);
/// assert_eq!((counts.rules.removed, counts.rules_unchanged), (1, 31));
/// assert!(!counts.is_equal());
/// assert_eq!(counts.line(), diff.summary());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Counts {
    /// The `environment` line: removed, added or changed (at most one).
    pub environment: Tally,
    /// Settings whose value in effect differs.
    pub settings: Tally,
    /// Defaults written out in `b` that `a` left implicit: no difference.
    pub defaults_made_explicit: usize,
    /// Defaults `a` wrote out that `b` leaves implicit: no difference.
    pub defaults_made_implicit: usize,
    /// Dimensions removed or added (a changed one counts its properties and terms).
    pub dimensions: Tally,
    /// Dimension properties (`universe`, `scaling`, `resolution`, `start`) changed.
    pub dimension_properties: usize,
    /// Terms removed, added or moved.
    pub terms: Tally,
    /// Rules removed, added or with another q.
    pub rules: Tally,
    /// Rules matched with q within the tolerance.
    pub rules_unchanged: usize,
}

impl Counts {
    /// Counts the changes a diff lists.
    pub fn of(diff: &Diff) -> Counts {
        let mut c = Counts {
            rules_unchanged: diff.unchanged_rules,
            ..Counts::default()
        };
        match &diff.environment {
            Some(EnvironmentChange::Added { .. }) => c.environment.added += 1,
            Some(EnvironmentChange::Removed { .. }) => c.environment.removed += 1,
            Some(EnvironmentChange::Changed { .. }) => c.environment.changed += 1,
            None => {}
        }
        for s in &diff.settings {
            match s.change {
                SettingKind::Added => c.settings.added += 1,
                SettingKind::Removed => c.settings.removed += 1,
                SettingKind::Changed => c.settings.changed += 1,
                SettingKind::Explicit => c.defaults_made_explicit += 1,
                SettingKind::Implicit => c.defaults_made_implicit += 1,
            }
        }
        for d in &diff.dimensions {
            c.count_dimension(d);
        }
        for r in &diff.rules {
            match r {
                RuleChange::Removed { .. } => c.rules.removed += 1,
                RuleChange::Added { .. } => c.rules.added += 1,
                RuleChange::Changed { .. } => c.rules.changed += 1,
            }
        }
        c
    }

    fn count_dimension(&mut self, d: &DimensionChange) {
        match d {
            DimensionChange::Removed { .. } => self.dimensions.removed += 1,
            DimensionChange::Added { .. } => self.dimensions.added += 1,
            DimensionChange::Changed {
                properties, terms, ..
            } => {
                self.dimension_properties += properties.len();
                for t in terms {
                    match t {
                        TermChange::Removed { .. } => self.terms.removed += 1,
                        TermChange::Added { .. } => self.terms.added += 1,
                        TermChange::Moved { .. } => self.terms.changed += 1,
                    }
                }
            }
        }
    }

    /// Whether nothing that decides the rule-base's answers differs.
    pub fn is_equal(&self) -> bool {
        self.environment.total()
            + self.settings.total()
            + self.dimensions.total()
            + self.dimension_properties
            + self.terms.total()
            + self.rules.total()
            == 0
    }

    /// The summary line: "no differences; 5 rules equal", or e.g. "environment changed;
    /// 1 setting changed; 1 term moved; 1 rule removed, 1 changed; 3 rules unchanged", with
    /// defaults written out or left out at the end.
    pub fn line(&self) -> String {
        let mut parts: Vec<String> = Vec::new();
        if self.is_equal() {
            parts.push("no differences".into());
            parts.push(count(self.rules_unchanged, "rule", "equal"));
        } else {
            let environment = [
                (self.environment.removed, "environment removed"),
                (self.environment.added, "environment added"),
                (self.environment.changed, "environment changed"),
            ];
            parts.extend(
                environment
                    .iter()
                    .filter(|(n, _)| *n > 0)
                    .map(|(_, s)| s.to_string()),
            );
            parts.extend(self.settings.phrase("setting", "changed"));
            parts.extend(self.dimensions.phrase("dimension", "changed"));
            if self.dimension_properties > 0 {
                parts.push(count(
                    self.dimension_properties,
                    "dimension property",
                    "changed",
                ));
            }
            parts.extend(self.terms.phrase("term", "moved"));
            parts.extend(self.rules.phrase("rule", "changed"));
            parts.push(count(self.rules_unchanged, "rule", "unchanged"));
        }
        if self.defaults_made_explicit + self.defaults_made_implicit > 0 {
            parts.push(defaults_phrase(
                self.defaults_made_explicit,
                self.defaults_made_implicit,
            ));
        }
        parts.join("; ")
    }
}

/// "1 default made explicit, 2 made implicit".
fn defaults_phrase(explicit: usize, implicit: usize) -> String {
    match (explicit, implicit) {
        (0, n) => count(n, "default", "made implicit"),
        (n, 0) => count(n, "default", "made explicit"),
        (e, i) => format!(
            "{}, {i} made implicit",
            count(e, "default", "made explicit")
        ),
    }
}

/// "1 rule removed", "2 rules unchanged"; "property" becomes "properties".
fn count(n: usize, noun: &str, verb: &str) -> String {
    let plural = match (n, noun.strip_suffix('y')) {
        (1, _) => noun.to_string(),
        (_, Some(stem)) => format!("{stem}ies"),
        _ => format!("{noun}s"),
    };
    format!("{n} {plural} {verb}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phrases_count_by_noun_in_a_fixed_order() {
        let t = Tally {
            removed: 0,
            added: 1,
            changed: 2,
        };
        assert_eq!(t.phrase("term", "moved").unwrap(), "1 term added, 2 moved");
        assert_eq!(Tally::default().phrase("term", "moved"), None);
        assert_eq!(
            count(2, "dimension property", "changed"),
            "2 dimension properties changed"
        );
        assert_eq!(
            defaults_phrase(1, 2),
            "1 default made explicit, 2 made implicit"
        );
    }
}
