//! A [`Diff`] as JSON for scripts: `a`, `b`, `summary` and `counts` first, then the details.

use serde::Serialize;

use super::View;
use crate::diff::{
    Behaviour, BehaviourVerdict, Counts, Diff, DimensionChange, EnvironmentChange, RuleChange,
    SettingChange,
};

/// What both views hold.
#[derive(Serialize)]
struct Head<'a> {
    a: &'a str,
    b: &'a str,
    /// [`Diff::summary`].
    summary: String,
    counts: Counts,
}

/// The behaviour's verdict alone (the summary view).
#[derive(Serialize)]
struct Verdicts {
    /// The verdict line of the text.
    summary: String,
    verdict: BehaviourVerdict,
    p_value: f64,
    episodes: usize,
    /// `a`'s and `b`'s successes.
    successes: [usize; 2],
}

#[derive(Serialize)]
struct Summary<'a> {
    #[serde(flatten)]
    head: Head<'a>,
    #[serde(skip_serializing_if = "Option::is_none")]
    behaviour: Option<Verdicts>,
}

#[derive(Serialize)]
struct Full<'a> {
    #[serde(flatten)]
    head: Head<'a>,
    tolerance: f64,
    environment: &'a Option<EnvironmentChange>,
    settings: &'a [SettingChange],
    dimensions: &'a [DimensionChange],
    rules: &'a [RuleChange],
    unchanged_rules: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    behaviour: Option<&'a Behaviour>,
}

/// The diff as pretty JSON, ending in a newline. Both views start with `a`, `b`, `summary`
/// (the summary line) and `counts` ([`Counts`]); [`View::Summary`] adds only the behaviour's
/// `summary`, `verdict`, `p_value`, `episodes` and `successes`, [`View::Full`] every field
/// of [`Diff`].
///
/// ```
/// use friq::diff::View;
///
/// let a = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let mut b = a.clone();
/// b.rules.pop();
/// let diff = friq::diff::compare(&a, &b, friq::diff::DEFAULT_TOLERANCE);
/// let json: serde_json::Value = serde_json::from_str(&friq::diff::json(&diff, View::Full))?;
/// assert_eq!(json["counts"]["rules"]["removed"], 1);
/// assert_eq!(json["rules"][0]["change"], "removed");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn json(diff: &Diff, view: View) -> String {
    let head = Head {
        a: &diff.a,
        b: &diff.b,
        summary: diff.summary(),
        counts: diff.counts(),
    };
    let text = match view {
        View::Summary => serde_json::to_string_pretty(&Summary {
            head,
            behaviour: diff.behaviour.as_ref().map(|b| Verdicts {
                summary: super::behaviour::summary_line(diff, b),
                verdict: b.verdict,
                p_value: b.p_value,
                episodes: b.episodes,
                successes: [b.a.successes, b.b.successes],
            }),
        }),
        View::Full => serde_json::to_string_pretty(&Full {
            head,
            tolerance: diff.tolerance,
            environment: &diff.environment,
            settings: &diff.settings,
            dimensions: &diff.dimensions,
            rules: &diff.rules,
            unchanged_rules: diff.unchanged_rules,
            behaviour: diff.behaviour.as_ref(),
        }),
    };
    text.expect("a diff always serializes") + "\n"
}
