//! The head of the file: the `environment` line and the settings.
//!
//! A setting is compared by its value in effect (given, else its default; `shepard_power`
//! defaults to the number of antecedent dimensions, docs/friq-spec.md 2.9), because that is
//! what learning, reduction and evaluation use. A default written out (or a written default
//! deleted) changes nothing a run does, so it is no difference: it is still listed, as
//! [`SettingKind::Explicit`] or [`SettingKind::Implicit`], so that every setting line that
//! differs between the files is accounted for.

use serde::Serialize;

use crate::model::{RuleBase, SettingName};
use crate::number;

/// The `environment` line that differs, as each file writes it.
///
/// ```
/// use friq::diff::EnvironmentChange;
///
/// let a = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let text = std::fs::read_to_string("rulebases/cartpole.frb")?;
/// let b = friq::parse_str("b.frb", &text.replace("environment cartpole\n", ""))?;
/// let diff = friq::diff::compare(&a, &b, friq::diff::DEFAULT_TOLERANCE);
/// let removed = EnvironmentChange::Removed {
///     before: "cartpole".into(),
/// };
/// assert_eq!(diff.environment, Some(removed));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(tag = "change", rename_all = "lowercase")]
pub enum EnvironmentChange {
    /// Only `b` has the line.
    Added {
        /// What follows `environment` in `b`.
        after: String,
    },
    /// Only `a` has the line.
    Removed {
        /// What follows `environment` in `a`.
        before: String,
    },
    /// Both have it, differently.
    Changed {
        /// What follows `environment` in `a`.
        before: String,
        /// What follows `environment` in `b`.
        after: String,
    },
}

/// How a setting differs.
///
/// ```
/// use friq::diff::SettingKind;
///
/// let text = std::fs::read_to_string("rulebases/cartpole.frb")?;
/// let a = friq::parse_str("a.frb", &text)?;
/// let b = friq::parse_str("b.frb", &text.replace("alpha = 0.3", "alpha = 0.5"))?;
/// let diff = friq::diff::compare(&a, &b, friq::diff::DEFAULT_TOLERANCE);
/// assert_eq!(diff.settings[0].change, SettingKind::Changed);
/// assert!(SettingKind::Changed.is_difference() && !SettingKind::Explicit.is_difference());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SettingKind {
    /// Given only in `b`, with a value other than `a`'s default.
    Added,
    /// Given only in `a`; `b` takes a default that differs from it.
    Removed,
    /// Another value in effect (given in both, or a default that moved with the dimensions).
    Changed,
    /// Given only in `b`, at the default `a` already had: no difference.
    Explicit,
    /// Given only in `a`, at the default `b` takes: no difference.
    Implicit,
}

impl SettingKind {
    /// Whether the value in effect differs (not just the way it is written).
    pub fn is_difference(self) -> bool {
        !matches!(self, SettingKind::Explicit | SettingKind::Implicit)
    }
}

/// A setting that differs in value or in whether the file gives it.
///
/// ```
/// let text = std::fs::read_to_string("rulebases/cartpole.frb")?;
/// let a = friq::parse_str("a.frb", &text)?;
/// let b = friq::parse_str("b.frb", &text.replace("alpha = 0.3", "alpha = 0.5"))?;
/// let change = &friq::diff::compare(&a, &b, friq::diff::DEFAULT_TOLERANCE).settings[0];
/// assert_eq!(change.name, "alpha");
/// assert_eq!(
///     (change.before.as_deref(), change.after.as_deref()),
///     (Some("0.3"), Some("0.5"))
/// );
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SettingChange {
    /// The setting's name.
    pub name: &'static str,
    /// How it differs.
    pub change: SettingKind,
    /// The value in effect in `a` (given or default), none when unset without default.
    pub before: Option<String>,
    /// The value in effect in `b`.
    pub after: Option<String>,
}

/// The environment change, if the lines differ as written. A `process` line compares its
/// command and folder as the file writes them (relative to the file's folder).
pub(super) fn compare_environment(a: &RuleBase, b: &RuleBase) -> Option<EnvironmentChange> {
    let line = |rb: &RuleBase| rb.environment.as_ref().map(ToString::to_string);
    match (line(a), line(b)) {
        (Some(before), Some(after)) if before != after => {
            Some(EnvironmentChange::Changed { before, after })
        }
        (None, Some(after)) => Some(EnvironmentChange::Added { after }),
        (Some(before), None) => Some(EnvironmentChange::Removed { before }),
        _ => None,
    }
}

/// Every setting whose value in effect differs or that only one file gives, in canonical order.
pub(super) fn compare_settings(a: &RuleBase, b: &RuleBase) -> Vec<SettingChange> {
    SettingName::ALL
        .iter()
        .filter_map(|&name| {
            let (before, after) = (value(a, name), value(b, name));
            let given = (
                a.settings.given(name).is_some(),
                b.settings.given(name).is_some(),
            );
            let change = match (before == after, given) {
                (true, (false, true)) => SettingKind::Explicit,
                (true, (true, false)) => SettingKind::Implicit,
                (true, _) => return None,
                (false, (false, true)) => SettingKind::Added,
                (false, (true, false)) => SettingKind::Removed,
                (false, _) => SettingKind::Changed,
            };
            Some(SettingChange {
                name: name.as_str(),
                change,
                before,
                after,
            })
        })
        .collect()
}

/// The value in effect, as the file would write it.
fn value(rb: &RuleBase, name: SettingName) -> Option<String> {
    match name {
        SettingName::ShepardPower => Some(number::format(rb.shepard_power())),
        _ => rb.settings.get(name).map(|v| v.to_string()),
    }
}
