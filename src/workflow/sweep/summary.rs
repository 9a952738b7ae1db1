//! A sweep's summary: `summary.md`, `summary.json` and `summary.svg`, from its runs' records.

use std::path::Path;

use serde::Serialize;

use super::plan::SweepPlan;
use super::run::RunRecord;
use crate::error::Error;
use crate::number::display_number;

/// The mean, median, smallest and largest of one figure over the runs that have it.
///
/// ```
/// use friq::workflow::Spread;
///
/// let spread = Spread::of(&[3.0, 5.0, 4.0, 9.0]).expect("values");
/// assert_eq!((spread.mean, spread.median), (5.25, 4.5));
/// assert_eq!((spread.min, spread.max), (3.0, 9.0));
/// assert_eq!(Spread::of(&[]), None);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Spread {
    /// The mean, summed in run order.
    pub mean: f64,
    /// The median (the mean of the two middle values of an even count).
    pub median: f64,
    /// The smallest value.
    pub min: f64,
    /// The largest value.
    pub max: f64,
}

impl Spread {
    /// The spread of `values`, none when there are none.
    pub fn of(values: &[f64]) -> Option<Spread> {
        if values.is_empty() {
            return None;
        }
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len();
        let median = if n % 2 == 1 {
            sorted[n / 2]
        } else {
            sorted[n / 2 - 1] / 2.0 + sorted[n / 2] / 2.0
        };
        Some(Spread {
            mean: values.iter().fold(0.0, |s, v| s + v) / n as f64,
            median,
            min: sorted[0],
            max: sorted[n - 1],
        })
    }
}

/// The figures of a run that the summary spreads, in order: JSON key, label, and the value.
/// A figure of a run: its key, its heading, and how to read it from a run's record.
type Figure = (&'static str, &'static str, fn(&RunRecord) -> Option<f64>);

const FIGURES: [Figure; 6] = [
    ("episodes", "episodes", |r| Some(r.episodes as f64)),
    ("rules_learned", "rules learned", |r| {
        Some(r.rules_learned as f64)
    }),
    ("rules_reduced", "rules reduced", |r| {
        r.rules_reduced.map(|n| n as f64)
    }),
    ("success_rate", "success rate", |r| Some(r.success_rate)),
    ("mean_reward", "mean reward", |r| Some(r.mean_reward)),
    ("cpu_seconds", "CPU seconds", |r| r.cpu_seconds),
];

/// Across the runs: each figure's spread and the share that meets the task's threshold.
///
/// ```
/// use friq::workflow::{SweepPlan, summarize};
///
/// let plan = SweepPlan::new(1..=2, Vec::new(), false)?;
/// let summary = summarize("pong", &plan, Vec::new(), Vec::new()); // no run finished yet
/// assert_eq!(
///     (summary.across.runs, summary.across.meets_threshold),
///     (0, None) // no share of no runs: `null` in summary.json, "-" in summary.md
/// );
/// assert!(summary.across.figures.values().all(Option::is_none));
/// # Ok::<(), friq::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Across {
    /// Finished runs.
    pub runs: usize,
    /// Each figure's spread, by its key (none for a figure no run has).
    #[serde(flatten)]
    pub figures: indexmap::IndexMap<String, Option<Spread>>,
    /// The share of the finished runs that meet the task's threshold (none without runs).
    pub meets_threshold: Option<f64>,
    /// What the threshold is.
    pub threshold: String,
}

/// A run that did not finish: its name and why.
///
/// ```
/// use friq::workflow::{SweepPlan, Unfinished, summarize};
///
/// let plan = SweepPlan::new(1..=1, Vec::new(), false)?;
/// let failed = Unfinished {
///     name: "seed-1".into(),
///     reason: "the environment process died".into(),
/// };
/// let summary = summarize("pong", &plan, Vec::new(), vec![failed]);
/// assert_eq!(summary.unfinished[0].name, "seed-1");
/// # Ok::<(), friq::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Unfinished {
    /// The run's folder name.
    pub name: String,
    /// The error, or that the sweep was interrupted.
    pub reason: String,
}

/// How the runs were judged.
///
/// ```
/// use friq::workflow::{JUDGE_SEED, SweepPlan, summarize};
///
/// let plan = SweepPlan::new(1..=3, Vec::new(), true)?;
/// let judging = summarize("pong", &plan, Vec::new(), Vec::new()).judging;
/// assert_eq!((judging.seed, judging.extract), (JUDGE_SEED, true));
/// # Ok::<(), friq::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Judging {
    /// The seed of the judging starts.
    pub seed: u64,
    /// Whether each run was an extract (its reduced rule-base judged) or a train.
    pub extract: bool,
}

/// What `summary.json` holds.
///
/// ```
/// use friq::workflow::{SweepPlan, Unfinished, summarize, write_summary};
///
/// let plan = SweepPlan::new(1..=1, Vec::new(), false)?;
/// let failed = Unfinished {
///     name: "seed-1".into(),
///     reason: "the environment process died".into(),
/// };
/// let summary = summarize("pong", &plan, Vec::new(), vec![failed]);
/// assert_eq!(
///     (
///         summary.rulebase.as_str(),
///         summary.planned,
///         summary.runs.len()
///     ),
///     ("pong", 1, 0)
/// );
/// let dir = tempfile::tempdir()?;
/// write_summary(&summary, dir.path())?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The seed rule-base's name.
    pub rulebase: String,
    /// How the runs were judged.
    pub judging: Judging,
    /// Runs planned.
    pub planned: usize,
    /// The finished runs, in plan order.
    pub runs: Vec<RunRecord>,
    /// The runs that failed or were interrupted.
    pub unfinished: Vec<Unfinished>,
    /// Across the finished runs.
    pub across: Across,
}

/// What the threshold of [`super::meets_threshold`] is, in words.
const THRESHOLD: &str = "the mean reward meets the threshold the environment declares, or, \
     where it declares none, every judged start succeeds (a reward above `success_above`)";

/// The summary of a sweep's runs (`runs` finished, in plan order; `unfinished` the others).
///
/// ```
/// use friq::model::{SettingName, SettingValue};
/// use friq::workflow::{RunEnd, Silent, SweepPlan};
///
/// // Run a sweep's runs one by one, as a front end that runs them elsewhere would.
/// let dir = tempfile::tempdir()?;
/// let seed = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// let few = vec![(SettingName::MaxEpisodes, vec![SettingValue::Number(2.0)])];
/// let plan = SweepPlan::new(1..=2, few, false)?;
/// let templates = friq::report::Templates::embedded();
/// let style = friq::workflow::RunStyle {
///     format: friq::report::TextFormat::Text,
///     templates: &templates,
/// };
/// let mut records = Vec::new();
/// for run in plan.runs() {
///     if let RunEnd::Finished(record) =
///         friq::workflow::run_one(&seed, &plan, &run, dir.path(), style, 1, &Silent)?
///     {
///         records.push(*record);
///     }
/// }
/// let summary = friq::workflow::summarize(&seed.name, &plan, records, Vec::new());
/// assert_eq!(summary.across.runs, 2);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn summarize(
    rulebase: &str,
    plan: &SweepPlan,
    runs: Vec<RunRecord>,
    unfinished: Vec<Unfinished>,
) -> Summary {
    let figures = FIGURES
        .iter()
        .map(|(key, _, f)| {
            let values: Vec<f64> = runs.iter().filter_map(f).collect();
            (key.to_string(), Spread::of(&values))
        })
        .collect();
    let meeting = runs.iter().filter(|r| r.meets_threshold).count();
    let across = Across {
        runs: runs.len(),
        figures,
        meets_threshold: (!runs.is_empty()).then(|| meeting as f64 / runs.len() as f64),
        threshold: THRESHOLD.into(),
    };
    Summary {
        rulebase: rulebase.into(),
        judging: Judging {
            seed: plan.judge_seed(),
            extract: plan.extract(),
        },
        planned: runs.len() + unfinished.len(),
        runs,
        unfinished,
        across,
    }
}

/// The files of a sweep's summary, in its folder.
pub(super) const SUMMARY_FILES: [&str; 3] = ["summary.json", "summary.md", "summary.svg"];

/// Write `summary.md`, `summary.json` and `summary.svg` into `dir`, as a set: all three are
/// written and synced before any replaces its old file.
///
/// ```
/// use friq::workflow::{SweepPlan, summarize};
///
/// let dir = tempfile::tempdir()?;
/// let plan = SweepPlan::new(1..=1, Vec::new(), false)?;
/// friq::workflow::write_summary(
///     &summarize("pong", &plan, Vec::new(), Vec::new()),
///     dir.path(),
/// )?;
/// for file in ["summary.md", "summary.json", "summary.svg"] {
///     assert!(dir.path().join(file).is_file());
/// }
/// let md = std::fs::read_to_string(dir.path().join("summary.md"))?;
/// assert!(md.contains("\nNo run finished, so none meets the task's threshold: "));
/// let json = std::fs::read_to_string(dir.path().join("summary.json"))?;
/// assert!(json.contains("\"meets_threshold\": null"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// A file that cannot be written, or the plot.
pub fn write_summary(summary: &Summary, dir: &Path) -> Result<(), Error> {
    let json = serde_json::to_string_pretty(summary).expect("a summary serialises") + "\n";
    let md = markdown(summary);
    let svg = plot(summary)?;
    let mut files = crate::output::Outputs::new();
    let [json_file, md_file, svg_file] = SUMMARY_FILES.map(|n| dir.join(n));
    files.add(json_file, json);
    files.add(md_file, md);
    files.add(svg_file, svg);
    files.write()?;
    Ok(())
}

/// Text for a Markdown table cell: `|`, `<`, `>`, `&`, `` ` ``, `*`, `_`, `[` and `]` escaped,
/// line breaks as spaces.
fn cell(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '|' | '`' | '*' | '_' | '[' | ']' | '\\' => {
                out.push('\\');
                out.push(c);
            }
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            c if c.is_control() || c == '\u{2028}' || c == '\u{2029}' => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

/// A figure for a table: "-" for none.
fn figure(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), display_number)
}

/// `summary.md`: the runs, then the spread across them.
fn markdown(s: &Summary) -> String {
    let what = if s.judging.extract {
        "extract"
    } else {
        "train"
    };
    let mut t = format!(
        "# Sweep of {}\n\n{} of {} runs finished (`friq {what}` each). Each result is judged \
         on the same starts, from seed {} (`friq evaluate --seed {}`; the reduced rule-base \
         of an extract).\n\n",
        cell(&s.rulebase),
        s.runs.len(),
        s.planned,
        s.judging.seed,
        s.judging.seed
    );
    let names: Vec<&String> = s
        .runs
        .first()
        .map(|r| r.settings.keys().collect())
        .unwrap_or_default();
    t.push_str("| run | seed |");
    for n in &names {
        t.push_str(&format!(" {} |", cell(n)));
    }
    t.push_str(" episodes | rules learned | rules reduced | success | 95% interval | mean reward | CPU s | meets threshold |\n|---|---|");
    t.push_str(&"---|".repeat(names.len() + 8));
    t.push('\n');
    for r in &s.runs {
        t.push_str(&format!("| {} | {} |", cell(&r.name), r.seed));
        for v in r.settings.values() {
            let text = match (v.as_str(), v.as_f64()) {
                (Some(word), _) => word.to_owned(),
                (None, Some(x)) => display_number(x),
                (None, None) => v.to_string(),
            };
            t.push_str(&format!(" {} |", cell(&text)));
        }
        t.push_str(&format!(
            " {} | {} | {} | {}/{} ({}) | {} .. {} | {} | {} | {} |\n",
            r.episodes,
            r.rules_learned,
            r.rules_reduced.map_or("-".into(), |n| n.to_string()),
            r.successes,
            r.judged_episodes,
            percent(r.success_rate),
            percent(r.success_interval[0]),
            percent(r.success_interval[1]),
            display_number(r.mean_reward),
            r.cpu_seconds.map_or("-".into(), |c| format!("{c:.2}")),
            if r.meets_threshold { "yes" } else { "no" }
        ));
    }
    t.push_str(
        "\n## Across the runs\n\n| figure | mean | median | min | max |\n|---|---|---|---|---|\n",
    );
    for (key, label, _) in FIGURES {
        let spread = s.across.figures.get(key).copied().flatten();
        t.push_str(&format!(
            "| {label} | {} | {} | {} | {} |\n",
            figure(spread.map(|x| x.mean)),
            figure(spread.map(|x| x.median)),
            figure(spread.map(|x| x.min)),
            figure(spread.map(|x| x.max))
        ));
    }
    t.push_str(&match s.across.meets_threshold {
        Some(p) => format!(
            "\n{} of the runs meet the task's threshold: {}.\n",
            percent(p),
            s.across.threshold
        ),
        None => format!(
            "\nNo run finished, so none meets the task's threshold: {}.\n",
            s.across.threshold
        ),
    });
    if !s.unfinished.is_empty() {
        t.push_str("\n## Unfinished runs\n\n");
        for u in &s.unfinished {
            t.push_str(&format!("- {}: {}\n", cell(&u.name), cell(&u.reason)));
        }
        t.push_str("\nRun the sweep again with `--resume` to run them and keep the others.\n");
    }
    t
}

/// A share as a percentage with one decimal, `97.4%`.
fn percent(p: f64) -> String {
    format!("{:.1}%", 100.0 * p)
}

/// The share of runs meeting the threshold, `-` without runs.
fn share(p: Option<f64>) -> String {
    p.map_or_else(|| "-".into(), percent)
}

/// `summary.svg`: each figure's values over the runs, the median as a line; a run that meets
/// the threshold is a filled dot, one that misses it a ring.
fn plot(s: &Summary) -> Result<String, Error> {
    let panels: Vec<crate::plot::SpreadPanel> = FIGURES
        .iter()
        .filter_map(|(key, label, f)| {
            let points: Vec<(f64, f64, bool)> = s
                .runs
                .iter()
                .enumerate()
                .filter_map(|(i, r)| Some(((i + 1) as f64, f(r)?, r.meets_threshold)))
                .collect();
            let median = s.across.figures.get(*key).copied().flatten()?.median;
            Some(crate::plot::SpreadPanel {
                name: label,
                points,
                median,
            })
        })
        .collect();
    let title = format!(
        "sweep of {}: {} runs, {} meet the threshold",
        s.rulebase,
        s.runs.len(),
        share(s.across.meets_threshold)
    );
    crate::plot::spread(&title, &panels)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spreads_are_computed_as_documented() {
        let s = Spread::of(&[3.0, 1.0, 10.0, 2.0]).unwrap();
        assert_eq!(
            s,
            Spread {
                mean: 4.0,
                median: 2.5,
                min: 1.0,
                max: 10.0
            }
        );
        assert_eq!(Spread::of(&[5.0, -1.0, 2.0]).unwrap().median, 2.0);
        assert_eq!(Spread::of(&[]), None);
    }

    #[test]
    fn names_in_markdown_cells_stay_text() {
        assert_eq!(cell("a|b<script>`x`\nc"), "a\\|b&lt;script&gt;\\`x\\` c");
    }
}
