//! `friq diff A.frb B.frb`: what changed between two rule-bases.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use friq::Diagnostics;
use friq::RuleBase;
use friq::diff::{self, View};
use friq::unstable::output;
use friq::workflow::EvaluateOptions;

/// Compare two rule-bases; exit code 1 when they differ.
///
/// Compared are the `environment` line, the settings by the value in effect (added, removed,
/// changed; a default written out or left out is listed with `=` but is no difference), the
/// dimensions (universe, scaling, resolution, start) and their terms (added, removed, moved),
/// and the rules, matched by position, not by line (removed, added, or changed q with the
/// quality word before and after). The summary comes first; `--summary` prints it alone.
///
/// `--evaluate N` also runs both rule-bases for N greedy episodes from the same seeded starts
/// (as `friq evaluate`, each in its own environment; seed and horizon default to A's) and
/// compares steps, reward and success rates with their 95% Wilson intervals, start by start,
/// with a verdict line (exact McNemar test on the starts only one of them succeeds from).
///
/// Exit code 0 when the files are equal within the tolerance, 1 when they differ, 2 on error.
/// The behaviour does not change the exit code: it is reported on its own line.
/// Labels, phrases and comments are not compared.
#[derive(clap::Args)]
pub struct Args {
    /// The rule-base before.
    a: PathBuf,
    /// The rule-base after.
    b: PathBuf,
    /// Text (coloured on a terminal unless NO_COLOR is set), Markdown, or JSON.
    #[arg(long, short, value_enum, default_value = "text")]
    format: DiffFormatArg,
    /// Relative q tolerance: q values a and b are equal when |a-b| <= tol·max(|a|, |b|, 1).
    #[arg(long, default_value = "1e-9", value_parser = tolerance)]
    tolerance: f64,
    /// Print only the summary (counts of what changed, and the behaviour's verdict).
    #[arg(long)]
    summary: bool,
    /// Also compare the behaviour: N greedy episodes of each from the same seeded starts.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=100_000_000))]
    evaluate: Option<u64>,
    /// Seed S of the starts (default: A's `seed` setting), for `--evaluate`.
    #[arg(long, value_name = "S", requires = "evaluate")]
    seed: Option<u64>,
    /// The horizon: steps per episode at most (default: A's `max_steps`), for `--evaluate`.
    #[arg(long, value_name = "H", requires = "evaluate", value_parser = clap::value_parser!(u64).range(1..))]
    max_steps: Option<u64>,
    /// Start overrides for both, e.g. `--start "shift=-1.5..1.5,pole=0"`, for `--evaluate`.
    #[arg(long, value_name = "NAME=V|NAME=LOW..HIGH,...", requires = "evaluate")]
    start: Option<String>,
    /// Output file (default: standard output).
    #[arg(long, short)]
    output: Option<PathBuf>,
}

/// The diff's format on the command line.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DiffFormatArg {
    Text,
    Md,
    Json,
}

fn tolerance(text: &str) -> Result<f64, String> {
    match friq::unstable::number::parse(text) {
        Some(t) if t >= 0.0 && t.is_finite() => Ok(t),
        _ => Err(format!("expected a finite number from 0, got `{text}`")),
    }
}

pub fn run(args: Args) -> super::Outcome {
    diff(&args)
}

fn diff(args: &Args) -> Result<i32, Diagnostics> {
    let (a, b) = (friq::load(&args.a)?, friq::load(&args.b)?);
    let mut d = diff::compare(&a, &b, args.tolerance);
    d.a = args.a.display().to_string();
    d.b = args.b.display().to_string();
    if let Some(n) = args.evaluate {
        let options = evaluate_options(args, n)?;
        let (a, b) = (
            for_evaluation(args, &a, &args.a)?,
            for_evaluation(args, &b, &args.b)?,
        );
        d.behaviour = Some(diff::compare_behaviour(&a, &b, &options)?);
    }
    let view = if args.summary {
        View::Summary
    } else {
        View::Full
    };
    let to_terminal = args.output.is_none() && std::io::stdout().is_terminal();
    let colour = to_terminal && std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty());
    let text = match args.format {
        DiffFormatArg::Text => diff::text(&d, view, colour),
        DiffFormatArg::Md => diff::markdown(&d, view),
        DiffFormatArg::Json => diff::json(&d, view),
    };
    output::write_or_stdout(args.output.as_deref(), &text)?;
    Ok(if d.is_equal() {
        super::SUCCESS
    } else {
        super::VERDICT_NO
    })
}

fn evaluate_options(args: &Args, episodes: u64) -> Result<EvaluateOptions, friq::Error> {
    let mut options = EvaluateOptions::new(episodes as usize)?;
    if let Some(s) = args.seed {
        options = options.seed(s);
    }
    if let Some(h) = args.max_steps {
        options = options.max_steps(h as usize)?;
    }
    Ok(options)
}

/// The rule-base named by its path (so evaluation errors name the file), with `--start`.
fn for_evaluation(args: &Args, rb: &RuleBase, path: &Path) -> Result<RuleBase, Diagnostics> {
    let mut rb = rb.clone();
    rb.name = path.display().to_string();
    if let Some(text) = &args.start {
        super::starts::apply_starts(&mut rb, &super::starts::parse_starts(text)?)
            .map_err(|e| e.note(None, format!("`--start` for `{}`", path.display())))?;
    }
    Ok(rb)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_default_tolerance_is_the_library_default() {
        assert_eq!(super::tolerance("1e-9"), Ok(friq::diff::DEFAULT_TOLERANCE));
        assert!(super::tolerance("-1").is_err());
        assert!(super::tolerance("inf").is_err());
    }
}
