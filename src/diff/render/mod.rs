//! A [`Diff`] as text for a terminal (optionally coloured), as Markdown or as JSON: the summary
//! first, then the details ([`View::Full`]), or the summary alone ([`View::Summary`]).

mod behaviour;
mod json;

use std::fmt::Write;

pub use json::json;

use super::{
    Diff, DimensionChange, EnvironmentChange, RuleChange, RuleSide, SettingChange, SettingKind,
    TermChange,
};
use crate::number::format as num;
use crate::report::{code_span as code, escape_markdown, escape_plain};

/// How much to write.
///
/// ```
/// use friq::diff::View;
///
/// let a = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let mut b = a.clone();
/// b.rules.pop();
/// let diff = friq::diff::compare(&a, &b, friq::diff::DEFAULT_TOLERANCE);
/// let summary = friq::diff::text(&diff, View::Summary, false);
/// assert_eq!(summary, "1 rule removed; 31 rules unchanged\n");
/// assert!(friq::diff::text(&diff, View::Full, false).len() > summary.len());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// The summary, then every difference.
    Full,
    /// Only the summary (and the behaviour's verdict, when evaluated).
    Summary,
}

/// What a line reports.
#[derive(Clone, Copy)]
enum Mark {
    Removed,
    Added,
    Changed,
    /// Written differently, the same in effect (a default written out or left out).
    Same,
}

impl Mark {
    fn sign(self) -> char {
        match self {
            Mark::Removed => '-',
            Mark::Added => '+',
            Mark::Changed => '~',
            Mark::Same => '=',
        }
    }

    /// The ANSI colour: red, green, yellow, dim.
    fn colour(self) -> &'static str {
        match self {
            Mark::Removed => "\x1b[31m",
            Mark::Added => "\x1b[32m",
            Mark::Changed => "\x1b[33m",
            Mark::Same => "\x1b[2m",
        }
    }
}

/// The diff as text: `--- A` and `+++ B`, the summary line (and the behaviour's, when
/// evaluated), then one line per difference, marked `-` (removed), `+` (added), `~` (changed)
/// or `=` (a default written out or left out), then the behaviour of both. With `colour`, the
/// lines are red, green, yellow and dim. [`View::Summary`] writes the summary lines alone.
///
/// ```
/// use friq::diff::View;
///
/// let a = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let mut b = a.clone();
/// b.rules[0].q = 10.0;
/// let diff = friq::diff::compare(&a, &b, friq::diff::DEFAULT_TOLERANCE);
/// let text = friq::diff::text(&diff, View::Full, false);
/// assert!(text.starts_with("--- cart-pole\n+++ cart-pole\n1 rule changed"));
/// assert!(text.lines().any(|l| l.starts_with("~ ")));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn text(diff: &Diff, view: View, colour: bool) -> String {
    let mut out = String::new();
    if view == View::Full {
        let (a, b) = (escape_plain(&diff.a), escape_plain(&diff.b));
        let _ = write!(out, "--- {a}\n+++ {b}\n");
    }
    let _ = writeln!(out, "{}", diff.summary());
    if let Some(b) = &diff.behaviour {
        let _ = writeln!(out, "{}", behaviour::summary_line(diff, b));
    }
    if view == View::Summary {
        return out;
    }
    let lines = header_lines(diff, escape_plain).into_iter().chain(
        diff.rules
            .iter()
            .map(|r| (mark(r), escape_plain(&rule_line(r)))),
    );
    for (mark, line) in lines {
        if colour {
            let _ = writeln!(out, "{}{} {line}\x1b[0m", mark.colour(), mark.sign());
        } else {
            let _ = writeln!(out, "{} {line}", mark.sign());
        }
    }
    if let Some(b) = &diff.behaviour {
        out.push_str(&behaviour::text(diff, b));
    }
    out
}

/// The diff as Markdown: a title, the summary (and the behaviour's verdict), then the
/// environment, settings and dimensions as a list, the rules as a table and the behaviour as
/// a table. [`View::Summary`] stops after the summary.
///
/// ```
/// use friq::diff::View;
///
/// let a = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let mut b = a.clone();
/// b.rules.pop();
/// let diff = friq::diff::compare(&a, &b, friq::diff::DEFAULT_TOLERANCE);
/// let md = friq::diff::markdown(&diff, View::Summary);
/// assert!(md.starts_with("# Differences from `cart-pole` to `cart-pole`"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn markdown(diff: &Diff, view: View) -> String {
    let mut out = format!(
        "# Differences from {} to {}\n\n{}.\n",
        code(&diff.a),
        code(&diff.b),
        diff.summary()
    );
    if let Some(b) = &diff.behaviour {
        let _ = write!(out, "\n{}.\n", behaviour::summary_line(diff, b));
    }
    if view == View::Summary {
        return out;
    }
    let header = header_lines(diff, escape_markdown);
    if !header.is_empty() {
        out.push_str("\n## Environment, settings and dimensions\n\n");
        for (mark, line) in header {
            let _ = writeln!(out, "- {} {line}", verb(mark));
        }
    }
    if !diff.rules.is_empty() {
        out.push_str("\n## Rules\n\n");
        out.push_str("| change | R# before | R# after | rule | q before | q after | quality before | quality after |\n");
        out.push_str("|:--|--:|--:|:--|--:|--:|:--|:--|\n");
        for r in &diff.rules {
            out.push_str(&rule_row(r));
        }
    }
    if let Some(b) = &diff.behaviour {
        out.push_str(&behaviour::markdown(diff, b));
    }
    out
}

fn verb(mark: Mark) -> &'static str {
    match mark {
        Mark::Removed => "removed:",
        Mark::Added => "added:",
        Mark::Changed => "changed:",
        Mark::Same => "no effect:",
    }
}

/// The environment, settings and dimension lines; names are code spans, the environments
/// go through `text` (escaped for the output).
fn header_lines(diff: &Diff, text: fn(&str) -> String) -> Vec<(Mark, String)> {
    let t = |e: &dyn std::fmt::Display| text(&e.to_string());
    let environment = diff.environment.iter().map(|e| match e {
        EnvironmentChange::Changed { before, after } => (
            Mark::Changed,
            format!("environment: {} -> {}", t(before), t(after)),
        ),
        EnvironmentChange::Added { after } => (Mark::Added, format!("environment {}", t(after))),
        EnvironmentChange::Removed { before } => {
            (Mark::Removed, format!("environment {}", t(before)))
        }
    });
    environment
        .chain(diff.settings.iter().map(setting_line))
        .chain(diff.dimensions.iter().flat_map(dimension_lines))
        .collect()
}

fn setting_line(s: &SettingChange) -> (Mark, String) {
    let or_none = |v: &Option<String>| v.clone().unwrap_or_else(|| "none".into());
    let (before, after) = (or_none(&s.before), or_none(&s.after));
    let name = s.name;
    match s.change {
        SettingKind::Changed => (
            Mark::Changed,
            format!("setting `{name}`: {before} -> {after}"),
        ),
        SettingKind::Added => (
            Mark::Added,
            match &s.before {
                Some(d) => format!("setting `{name}` = {after} (the default was {d})"),
                None => format!("setting `{name}` = {after}"),
            },
        ),
        SettingKind::Removed => (
            Mark::Removed,
            match &s.after {
                Some(d) => format!("setting `{name}` = {before} (now the default {d})"),
                None => format!("setting `{name}` = {before}"),
            },
        ),
        SettingKind::Explicit => (
            Mark::Same,
            format!("setting `{name}` = {after}: the default, now written out"),
        ),
        SettingKind::Implicit => (
            Mark::Same,
            format!("setting `{name}` = {before}: the default, no longer written out"),
        ),
    }
}

fn dimension_lines(d: &DimensionChange) -> Vec<(Mark, String)> {
    match d {
        DimensionChange::Added { name } => vec![(Mark::Added, format!("dimension {}", code(name)))],
        DimensionChange::Removed { name } => {
            vec![(Mark::Removed, format!("dimension {}", code(name)))]
        }
        DimensionChange::Changed {
            name,
            properties,
            terms,
        } => {
            let name = code(name);
            let props = properties.iter().map(|p| {
                (
                    Mark::Changed,
                    format!(
                        "dimension {name}: {} {} -> {}",
                        p.property, p.before, p.after
                    ),
                )
            });
            let terms = terms.iter().map(|t| match t {
                TermChange::Added { name: t, value } => (
                    Mark::Added,
                    format!("dimension {name}: term {} = {}", code(t), num(*value)),
                ),
                TermChange::Removed { name: t, value } => (
                    Mark::Removed,
                    format!("dimension {name}: term {} = {}", code(t), num(*value)),
                ),
                TermChange::Moved {
                    name: t,
                    before,
                    after,
                } => (
                    Mark::Changed,
                    format!(
                        "dimension {name}: term {} moved {} -> {}",
                        code(t),
                        num(*before),
                        num(*after)
                    ),
                ),
            });
            props.chain(terms).collect()
        }
    }
}

fn mark(r: &RuleChange) -> Mark {
    match r {
        RuleChange::Removed { .. } => Mark::Removed,
        RuleChange::Added { .. } => Mark::Added,
        RuleChange::Changed { .. } => Mark::Changed,
    }
}

/// `q = 1322, good`.
fn q_text(side: &RuleSide) -> String {
    match &side.quality {
        Some(w) => format!("q = {}, {w}", num(side.q)),
        None => format!("q = {}", num(side.q)),
    }
}

fn rule_line(r: &RuleChange) -> String {
    match r {
        RuleChange::Removed { a, rule } => format!("R{a}: {} ({})", rule.position, q_text(rule)),
        RuleChange::Added { b, rule } => format!("R{b}: {} ({})", rule.position, q_text(rule)),
        RuleChange::Changed {
            a,
            b,
            before,
            after,
        } => {
            let quality = match (&before.quality, &after.quality) {
                (None, None) => String::new(),
                (x, y) if x == y => format!(" ({})", x.as_deref().unwrap_or_default()),
                (x, y) => {
                    let word = |w: &Option<String>| w.clone().unwrap_or_else(|| "none".into());
                    format!(" ({} -> {})", word(x), word(y))
                }
            };
            format!(
                "R{a} -> R{b}: {}: q {} -> {}{quality}",
                after.position,
                num(before.q),
                num(after.q)
            )
        }
    }
}

fn rule_row(r: &RuleChange) -> String {
    let cell = |s: &str| escape_markdown(s);
    let quality = |s: &RuleSide| s.quality.as_deref().map(cell).unwrap_or_default();
    let (change, a, b, before, after) = match r {
        RuleChange::Removed { a, rule } => {
            ("removed", a.to_string(), String::new(), Some(rule), None)
        }
        RuleChange::Added { b, rule } => ("added", String::new(), b.to_string(), None, Some(rule)),
        RuleChange::Changed {
            a,
            b,
            before,
            after,
        } => (
            "changed",
            a.to_string(),
            b.to_string(),
            Some(before),
            Some(after),
        ),
    };
    let position = after
        .or(before)
        .map(|s| cell(&s.position))
        .unwrap_or_default();
    let q = |s: Option<&RuleSide>| s.map(|s| num(s.q)).unwrap_or_default();
    format!(
        "| {change} | {a} | {b} | {position} | {} | {} | {} | {} |\n",
        q(before),
        q(after),
        before.map(quality).unwrap_or_default(),
        after.map(quality).unwrap_or_default(),
    )
}
