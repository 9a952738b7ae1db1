//! Differences between two rule-bases: what changed from one run (or edit) to the next.
//!
//! [`compare`] looks at what decides the rule-base's answers:
//! - the **environment** line (a built-in's name, `process "CMD" in "FOLDER"`,
//!   `gymnasium "ID"`), as the files write it;
//! - the **settings**, by the value in effect (given or default): added, removed or changed;
//!   a default written out or left out is listed but is no difference ([`SettingKind`]);
//! - the **dimensions**, by name: added, removed, or changed in universe, scaling, resolution
//!   or start, and their **terms**, by name: added, removed or moved (value changed);
//! - the **rules**, matched by position (every state dimension by name, then the action; NaN
//!   equals NaN, and a dimension one side lacks counts as don't care), never by line. Rules at
//!   the same position more than once are matched in order. A matched rule has changed when
//!   its q differs beyond the tolerance: |a-b| > tol·max(|a|, |b|, 1).
//!
//! Labels, phrases, comments and quality-word definitions are presentation and are not
//! compared. [`compare_behaviour`] adds what the rule-bases *do*: both evaluated on the same
//! seeded starts. [`text`], [`markdown`] and [`json`] write a [`Diff`], summary first, in full
//! or as the summary alone ([`View`]).

mod behaviour;
mod render;
mod settings;
mod summary;

use std::collections::{HashMap, VecDeque};

use serde::Serialize;

pub use behaviour::{Behaviour, BehaviourVerdict, Paired, Side, compare_behaviour, mcnemar_exact};
pub use render::{View, json, markdown, text};
pub use settings::{EnvironmentChange, SettingChange, SettingKind};
pub use summary::{Counts, Tally};

use crate::language::{print_position, print_scaling, print_universe};
use crate::model::{Dimension, Rule, RuleBase};
use crate::number;

/// The default q tolerance.
pub const DEFAULT_TOLERANCE: f64 = 1e-9;

/// Everything that differs between rule-base `a` (before) and `b` (after).
///
/// ```
/// let a = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let diff = friq::diff::compare(&a, &a, friq::diff::DEFAULT_TOLERANCE);
/// assert!(diff.is_equal());
/// assert_eq!(diff.summary(), "no differences; 32 rules equal");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Diff {
    /// The name of `a`'s rule-base.
    pub a: String,
    /// The name of `b`'s rule-base.
    pub b: String,
    /// The q tolerance used.
    pub tolerance: f64,
    /// The `environment` line, when it differs.
    pub environment: Option<EnvironmentChange>,
    /// Settings whose value differs, and defaults written out or left out.
    pub settings: Vec<SettingChange>,
    /// Dimensions added, removed or changed.
    pub dimensions: Vec<DimensionChange>,
    /// Rules removed or changed (in `a`'s order), then rules added (in `b`'s order).
    pub rules: Vec<RuleChange>,
    /// Rules matched with q within the tolerance.
    pub unchanged_rules: usize,
    /// What both do on the same starts, once [`compare_behaviour`] ran (not part of
    /// [`Diff::is_equal`], which is about the files).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub behaviour: Option<Behaviour>,
}

/// A dimension that differs.
///
/// ```
/// use friq::diff::{DimensionChange, PropertyChange};
///
/// let text = std::fs::read_to_string("rulebases/cartpole.frb")?;
/// let a = friq::parse_str("a.frb", &text)?;
/// let b = friq::parse_str("b.frb", &text.replacen("resolution 2", "resolution 3", 1))?;
/// let diff = friq::diff::compare(&a, &b, friq::diff::DEFAULT_TOLERANCE);
/// let DimensionChange::Changed {
///     name, properties, ..
/// } = &diff.dimensions[0]
/// else {
///     panic!("a changed dimension");
/// };
/// assert_eq!(name, "shift");
/// let resolution = PropertyChange {
///     property: "resolution",
///     before: "2".into(),
///     after: "3".into(),
/// };
/// assert_eq!(properties, &[resolution]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "change", rename_all = "lowercase")]
pub enum DimensionChange {
    /// Only in `b`.
    Added {
        /// The dimension's name.
        name: String,
    },
    /// Only in `a`.
    Removed {
        /// The dimension's name.
        name: String,
    },
    /// In both, with differences.
    Changed {
        /// The dimension's name.
        name: String,
        /// Universe, scaling, resolution or start changes.
        properties: Vec<PropertyChange>,
        /// Terms added, removed or moved.
        terms: Vec<TermChange>,
    },
}

/// A dimension property (`universe`, `scaling`, `resolution`, `start`) as the file writes it
/// (`none` for no `resolution`, `the environment's` for no `start`).
///
/// ```
/// use friq::diff::DimensionChange;
///
/// let text = std::fs::read_to_string("rulebases/cartpole.frb")?;
/// let a = friq::parse_str("a.frb", &text)?;
/// let b = friq::parse_str("b.frb", &text.replacen("scaling 1", "scaling 2", 1))?;
/// let diff = friq::diff::compare(&a, &b, friq::diff::DEFAULT_TOLERANCE);
/// let DimensionChange::Changed { properties, .. } = &diff.dimensions[0] else {
///     panic!()
/// };
/// assert_eq!(properties[0].property, "scaling");
/// assert_eq!(
///     (properties[0].before.as_str(), properties[0].after.as_str()),
///     ("1", "2")
/// );
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PropertyChange {
    /// `universe`, `scaling`, `resolution` or `start`.
    pub property: &'static str,
    /// As `a` writes it.
    pub before: String,
    /// As `b` writes it.
    pub after: String,
}

/// A term that differs.
///
/// ```
/// use friq::diff::{DimensionChange, TermChange};
///
/// let text = std::fs::read_to_string("rulebases/cartpole.frb")?;
/// let a = friq::parse_str("a.frb", &text)?;
/// let b = friq::parse_str(
///     "b.frb",
///     &text.replacen("term left = -1", "term left = -0.5", 1),
/// )?;
/// let diff = friq::diff::compare(&a, &b, friq::diff::DEFAULT_TOLERANCE);
/// let DimensionChange::Changed { terms, .. } = &diff.dimensions[0] else {
///     panic!()
/// };
/// let moved = TermChange::Moved {
///     name: "left".into(),
///     before: -1.0,
///     after: -0.5,
/// };
/// assert_eq!(terms, &[moved]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "change", rename_all = "lowercase")]
pub enum TermChange {
    /// Only in `b`.
    Added {
        /// The term's name.
        name: String,
        /// Its value.
        value: f64,
    },
    /// Only in `a`.
    Removed {
        /// The term's name.
        name: String,
        /// Its value.
        value: f64,
    },
    /// The same name at another value.
    Moved {
        /// The term's name.
        name: String,
        /// Its value in `a`.
        before: f64,
        /// Its value in `b`.
        after: f64,
    },
}

/// A rule that differs.
///
/// ```
/// use friq::diff::RuleChange;
///
/// let a = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let mut b = a.clone();
/// b.rules[2].q += 1.0;
/// let diff = friq::diff::compare(&a, &b, friq::diff::DEFAULT_TOLERANCE);
/// let RuleChange::Changed {
///     a: in_a,
///     b: in_b,
///     before,
///     after,
/// } = &diff.rules[0]
/// else {
///     panic!("a changed rule");
/// };
/// assert_eq!((*in_a, *in_b), (3, 3));
/// assert_eq!(after.q - before.q, 1.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "change", rename_all = "lowercase")]
pub enum RuleChange {
    /// Only in `a`: its 1-based number there.
    Removed {
        /// Its 1-based number in `a`.
        a: usize,
        /// The rule.
        rule: RuleSide,
    },
    /// Only in `b`.
    Added {
        /// Its 1-based number in `b`.
        b: usize,
        /// The rule.
        rule: RuleSide,
    },
    /// In both, with q beyond the tolerance.
    Changed {
        /// Its 1-based number in `a`.
        a: usize,
        /// Its 1-based number in `b`.
        b: usize,
        /// The rule in `a`.
        before: RuleSide,
        /// The rule in `b`.
        after: RuleSide,
    },
}

/// A rule as one side has it.
///
/// ```
/// use friq::diff::RuleChange;
///
/// let a = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let mut b = a.clone();
/// b.rules.remove(0);
/// let diff = friq::diff::compare(&a, &b, friq::diff::DEFAULT_TOLERANCE);
/// let RuleChange::Removed { a: 1, rule } = &diff.rules[0] else {
///     panic!("rule 1 removed")
/// };
/// assert!(rule.position.starts_with("if shift is left"));
/// assert_eq!(rule.q, a.rules[0].q);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RuleSide {
    /// `if .. then ACTION` as that side's file writes it.
    pub position: String,
    /// Its q.
    pub q: f64,
    /// The quality word as tables show it ([`RuleBase::quality_label`]).
    pub quality: Option<String>,
}

impl Diff {
    /// Whether the rule-bases are equal (within the tolerance): nothing but presentation and
    /// written-out defaults differs. The behaviour does not enter.
    pub fn is_equal(&self) -> bool {
        self.counts().is_equal()
    }

    /// The counts of what changed.
    pub fn counts(&self) -> Counts {
        Counts::of(self)
    }

    /// One line: "no differences; 5 rules equal", or e.g. "environment changed; 1 setting
    /// changed; 1 term moved; 1 rule removed, 1 changed; 3 rules unchanged".
    pub fn summary(&self) -> String {
        self.counts().line()
    }
}

/// Whether two q values are equal within a tolerance: |a-b| <= tol·max(|a|, |b|, 1).
///
/// ```
/// use friq::diff::{DEFAULT_TOLERANCE, q_equal};
///
/// assert!(q_equal(1000.0, 1000.0 + 1e-7, DEFAULT_TOLERANCE));
/// assert!(!q_equal(1000.0, 1000.1, DEFAULT_TOLERANCE));
/// assert!(q_equal(0.0, 1e-10, DEFAULT_TOLERANCE)); // tol·max(|a|, |b|, 1)
/// ```
pub fn q_equal(a: f64, b: f64, tolerance: f64) -> bool {
    (a - b).abs() <= tolerance * a.abs().max(b.abs()).max(1.0)
}

/// Compare rule-base `a` (before) with `b` (after).
///
/// ```
/// let text = std::fs::read_to_string("rulebases/cartpole.frb")?;
/// let a = friq::parse_str("before.frb", &text)?;
/// let b = friq::parse_str("after.frb", &text.replace("gamma = 1", "gamma = 0.9"))?;
/// let diff = friq::diff::compare(&a, &b, friq::diff::DEFAULT_TOLERANCE);
/// assert!(!diff.is_equal());
/// assert_eq!(diff.summary(), "1 setting changed; 32 rules unchanged");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn compare(a: &RuleBase, b: &RuleBase, tolerance: f64) -> Diff {
    let (rules, unchanged_rules) = compare_rules(a, b, tolerance);
    Diff {
        a: a.name.clone(),
        b: b.name.clone(),
        tolerance,
        environment: settings::compare_environment(a, b),
        settings: settings::compare_settings(a, b),
        dimensions: compare_dimensions(a, b),
        rules,
        unchanged_rules,
        behaviour: None,
    }
}

fn compare_dimensions(a: &RuleBase, b: &RuleBase) -> Vec<DimensionChange> {
    let removed = a
        .dimensions()
        .filter(|d| b.dimension_named(&d.name).is_none())
        .map(|d| DimensionChange::Removed {
            name: d.name.clone(),
        });
    let changed = a.dimensions().filter_map(|da| {
        let (_, db) = b.dimension_named(&da.name)?;
        compare_dimension(da, db)
    });
    let added = b
        .dimensions()
        .filter(|d| a.dimension_named(&d.name).is_none())
        .map(|d| DimensionChange::Added {
            name: d.name.clone(),
        });
    removed.chain(changed).chain(added).collect()
}

fn compare_dimension(a: &Dimension, b: &Dimension) -> Option<DimensionChange> {
    let resolution = |d: &Dimension| d.resolution.map_or("none".into(), number::format);
    let start = |d: &Dimension| {
        d.start
            .map_or("the environment's".into(), |s| s.to_string())
    };
    let properties: Vec<PropertyChange> = [
        (
            "universe",
            print_universe(&a.universe),
            print_universe(&b.universe),
        ),
        (
            "scaling",
            print_scaling(&a.scaling),
            print_scaling(&b.scaling),
        ),
        ("resolution", resolution(a), resolution(b)),
        ("start", start(a), start(b)),
    ]
    .into_iter()
    .filter(|(_, before, after)| before != after)
    .map(|(property, before, after)| PropertyChange {
        property,
        before,
        after,
    })
    .collect();
    let terms = compare_terms(a, b);
    (!properties.is_empty() || !terms.is_empty()).then(|| DimensionChange::Changed {
        name: a.name.clone(),
        properties,
        terms,
    })
}

fn compare_terms(a: &Dimension, b: &Dimension) -> Vec<TermChange> {
    let removed_or_moved = a
        .terms
        .iter()
        .filter_map(|ta| match b.term_named(&ta.name) {
            None => Some(TermChange::Removed {
                name: ta.name.clone(),
                value: ta.value,
            }),
            Some(tb) if tb.value != ta.value => Some(TermChange::Moved {
                name: ta.name.clone(),
                before: ta.value,
                after: tb.value,
            }),
            Some(_) => None,
        });
    let added = b
        .terms
        .iter()
        .filter(|tb| a.term_named(&tb.name).is_none())
        .map(|tb| TermChange::Added {
            name: tb.name.clone(),
            value: tb.value,
        });
    removed_or_moved.chain(added).collect()
}

/// A rule's position over the union of both sides' state dimensions, then the action, as
/// bits (0 for ±0, one NaN for every NaN) so that equal positions hash equally.
type Key = Vec<u64>;

fn key(rb: &RuleBase, state_names: &[&str], r: &Rule) -> Key {
    let bits = |v: f64| {
        if v.is_nan() {
            f64::NAN.to_bits()
        } else if v == 0.0 {
            0
        } else {
            v.to_bits()
        }
    };
    state_names
        .iter()
        .map(|name| {
            rb.states
                .iter()
                .position(|d| d.name == *name)
                .map_or(f64::NAN, |k| r.states[k])
        })
        .chain(std::iter::once(r.action))
        .map(bits)
        .collect()
}

fn side(rb: &RuleBase, r: &Rule) -> RuleSide {
    RuleSide {
        position: print_position(rb, r),
        q: r.q,
        quality: rb.quality_label(r.q).map(str::to_string),
    }
}

/// The rule changes and the number of unchanged matched rules.
fn compare_rules(a: &RuleBase, b: &RuleBase, tolerance: f64) -> (Vec<RuleChange>, usize) {
    let mut names: Vec<&str> = a.states.iter().map(|d| d.name.as_str()).collect();
    for d in &b.states {
        if !names.contains(&d.name.as_str()) {
            names.push(&d.name);
        }
    }
    let mut in_b: HashMap<Key, VecDeque<usize>> = HashMap::new();
    for (j, r) in b.rules.iter().enumerate() {
        in_b.entry(key(b, &names, r)).or_default().push_back(j);
    }
    let mut matched_b = vec![false; b.rules.len()];
    let (mut changes, mut unchanged) = (Vec::new(), 0);
    for (i, ra) in a.rules.iter().enumerate() {
        let Some(j) = in_b
            .get_mut(&key(a, &names, ra))
            .and_then(VecDeque::pop_front)
        else {
            changes.push(RuleChange::Removed {
                a: i + 1,
                rule: side(a, ra),
            });
            continue;
        };
        matched_b[j] = true;
        let r_b = &b.rules[j];
        if q_equal(ra.q, r_b.q, tolerance) {
            unchanged += 1;
        } else {
            changes.push(RuleChange::Changed {
                a: i + 1,
                b: j + 1,
                before: side(a, ra),
                after: side(b, r_b),
            });
        }
    }
    changes.extend(
        b.rules
            .iter()
            .enumerate()
            .filter(|(j, _)| !matched_b[*j])
            .map(|(j, r)| RuleChange::Added {
                b: j + 1,
                rule: side(b, r),
            }),
    );
    (changes, unchanged)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tolerance_is_relative_with_a_floor_of_one() {
        assert!(q_equal(1000.0, 1000.0 + 5e-7, 1e-9));
        assert!(!q_equal(1000.0, 1000.0 + 2e-6, 1e-9));
        assert!(q_equal(0.0, 5e-10, 1e-9));
        assert!(!q_equal(0.0, 2e-9, 1e-9));
    }
}
