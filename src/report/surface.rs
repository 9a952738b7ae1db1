//! The report's policy surface: which two state dimensions it shows and where it holds the
//! others.
//!
//! The axes are the two state dimensions along which the rules the greedy run uses spread the
//! most: per dimension, the usage-weighted standard deviation of the rules' positions (rules
//! that say `any` there left out), relative to the width of the plotted axis
//! ([`plot::surface_axis`]). A dimension the used rules all place alike, or ignore, scores 0.
//! Ties go to the earlier dimension, and the axes keep the file's dimension order. Every other
//! state dimension is held where the most used rule sits (`any` where it says `any`).

use serde::Serialize;

use super::RuleBaseContext;
use crate::model::RuleBase;
use crate::plot::{self, SurfaceSpec, SurfaceValue};
use crate::usage::Usage;

/// Cells per axis of the report's surface (`friq plot surface`'s default).
const CELLS: usize = 60;

/// The surface plot of a report.
///
/// ```
/// use friq::report::{Held, ReportContext, SurfaceContext, Templates, TextFormat};
///
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let mut context = ReportContext::new(&rb);
/// let held = |name: &str, value: &str| Held {
///     name: name.into(),
///     label: name.into(),
///     value: value.into(),
/// };
/// context.surface = Some(SurfaceContext {
///     plot: "surface.svg".into(),
///     x: "pole pos".into(),
///     y: "pole fall".into(),
///     rule: 1,
///     held: vec![held("shift", "right"), held("speed", "stands")],
/// });
/// let md = friq::report::report(&context, TextFormat::Markdown, &Templates::embedded())?;
/// assert!(md.contains("surface.svg"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Serialize)]
pub struct SurfaceContext {
    /// The plot's path relative to the report.
    pub plot: String,
    /// The label of the dimension on the x axis.
    pub x: String,
    /// The label of the dimension on the y axis.
    pub y: String,
    /// The R# of the most used rule, whose position holds the other dimensions.
    pub rule: usize,
    /// The other state dimensions with the value each is held at.
    pub held: Vec<Held>,
}

/// A state dimension held at one value.
///
/// ```
/// use friq::report::Held;
///
/// // `shift` held at the most used rule's term, as `friq plot surface --fix shift=right` would.
/// let held = Held {
///     name: "shift".into(),
///     label: "shift".into(),
///     value: "right".into(),
/// };
/// assert_eq!(format!("{}={}", held.name, held.value), "shift=right");
/// ```
#[derive(Debug, Clone, Serialize)]
pub struct Held {
    /// The dimension's name (as `--fix` takes it).
    pub name: String,
    /// Its label.
    pub label: String,
    /// The value: a term name, a number or `*` (any).
    pub value: String,
}

/// The surface a report shows: the plot's spec and the most used rule (0-based).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SurfaceChoice {
    /// What `plot::surface` draws.
    pub(crate) spec: SurfaceSpec,
    /// The most used rule, whose position holds the other dimensions.
    pub(crate) rule: usize,
}

/// The surface to show for `rb` after its greedy run measured `usage`; none with fewer than
/// two state dimensions or no rules. O(rules × dimensions).
pub(crate) fn choose_surface(rb: &RuleBase, usage: &Usage) -> Option<SurfaceChoice> {
    let n = rb.states.len();
    if n < 2 || rb.rules.is_empty() {
        return None;
    }
    let scores: Vec<f64> = (0..n).map(|k| spread(rb, &usage.weight, k)).collect();
    let mut order: Vec<usize> = (0..n).collect();
    // A stable sort: equal scores keep the earlier dimension first.
    order.sort_by(|a, b| scores[*b].total_cmp(&scores[*a]));
    let (x, y) = (order[0].min(order[1]), order[0].max(order[1]));
    let rule =
        usage.weight.iter().enumerate().fold(
            0,
            |best, (i, w)| if *w > usage.weight[best] { i } else { best },
        );
    Some(SurfaceChoice {
        spec: SurfaceSpec {
            x,
            y,
            state: rb.rules[rule].states.clone(),
            value: SurfaceValue::Action,
            cells: CELLS,
            // The report shows the policy that runs (issue: a smooth raw surface misleads
            // where the controller snaps to a coarse grid).
            quantise: true,
        },
        rule,
    })
}

/// The usage-weighted standard deviation of the rules' positions in state dimension `k`,
/// relative to the plotted axis width; 0 when no used rule names a value there.
fn spread(rb: &RuleBase, weight: &[f64], k: usize) -> f64 {
    let points: Vec<(f64, f64)> = rb
        .rules
        .iter()
        .zip(weight)
        .filter(|(r, w)| r.states[k].is_finite() && **w > 0.0)
        .map(|(r, w)| (*w, r.states[k]))
        .collect();
    let total: f64 = points.iter().map(|(w, _)| w).sum();
    if total <= 0.0 {
        return 0.0;
    }
    let mean = points.iter().map(|(w, v)| w * v).sum::<f64>() / total;
    let var = points
        .iter()
        .map(|(w, v)| w * (v - mean).powi(2))
        .sum::<f64>()
        / total;
    let axis = plot::surface_axis(rb, k);
    var.sqrt() / (axis.end - axis.start)
}

impl SurfaceContext {
    /// The report's words for a chosen surface drawn into `plot`.
    pub(crate) fn new(
        rb: &RuleBaseContext,
        choice: &SurfaceChoice,
        plot: String,
    ) -> SurfaceContext {
        let spec = &choice.spec;
        let rule = &rb.rules[choice.rule];
        let held = (0..rb.states.len())
            .filter(|k| *k != spec.x && *k != spec.y)
            .map(|k| Held {
                name: rb.states[k].name.clone(),
                label: rb.states[k].label.clone(),
                value: rule.states[k].name.clone(),
            })
            .collect();
        SurfaceContext {
            plot,
            x: rb.states[spec.x].label.clone(),
            y: rb.states[spec.y].label.clone(),
            rule: rule.number,
            held,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_axes_are_the_dimensions_the_used_rules_spread_along() {
        let rb = crate::check::parse_str(
            "t.frb",
            &std::fs::read_to_string(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/tests/fixtures/valid/table2.frb"
            ))
            .unwrap(),
        )
        .unwrap();
        let usage = |weight: Vec<f64>| Usage {
            decisive: vec![0; weight.len()],
            weight,
            selections: 1,
            outcome: crate::learn::EpisodeOutcome {
                steps: 1,
                reward: 0.0,
                success: true,
            },
        };
        // Only rules 4 (right, right, upright, left) and 5 (right, stands, max right, right)
        // used, weights 1 and 3: the spread (√(¼·¾) times the gap) over the axis width is 0
        // for shift, 0.433/4 = 0.108 for speed, 0.433·0.2094/0.5236 = 0.173 for pole and
        // 0.433·2/6 = 0.144 for fall.
        let choice = choose_surface(&rb, &usage(vec![0.0, 0.0, 0.0, 1.0, 3.0])).unwrap();
        assert_eq!((choice.spec.x, choice.spec.y), (2, 3));
        assert_eq!(choice.rule, 4);
        assert_eq!(choice.spec.state, rb.rules[4].states);
        // Nothing used: every score is 0 and the first two dimensions are shown.
        let none = choose_surface(&rb, &usage(vec![0.0; 5])).unwrap();
        assert_eq!((none.spec.x, none.spec.y, none.rule), (0, 1, 0));
    }
}
