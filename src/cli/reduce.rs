//! `friq reduce RB.frb --strategy NAME -o OUT.frb`: shrink a rule-base (docs/friq-spec.md 5).

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::progress::{INTERRUPTED, Progress};
use friq::RuleBase;
use friq::unstable::number::format as num;
use friq::unstable::output;
use friq::unstable::reduce;
use friq::workflow::reduction::{Event, Report};
use friq::workflow::{self, Reduced};
use friq::{Diagnostics, Error, ErrorKind};
use friq::{ReduceConfig, Strategy};

/// Reduce a rule-base: remove (or merge) rules as long as greedy episodes still succeed as the
/// strategy's accept test demands (docs/friq-spec.md 5).
///
/// Writes OUT (the input's header, comments and labels, the surviving rules, and a provenance
/// comment) and the trial log OUT with extension `.reduce.csv` (columns
/// `trial,rules_removed,accepted,steps,reward,rules`; `none` for the steps and reward of a trial
/// that ran no episode). Prints a summary and, for every surviving rule, why it is still there.
/// With `--strategy all` every strategy runs and a comparison table is printed; `-o DIR` then
/// writes each result as DIR/NN-NAME.frb with its log. `friq list strategies` lists the
/// strategies. Ctrl-C stops after the current trial and writes what was accepted so far (exit
/// code 130).
#[derive(clap::Args)]
pub struct Args {
    /// The `.frb` file with the constructed rule-base.
    file: PathBuf,
    /// A strategy name or number, or `all` (default: the file's `reduction_strategy`).
    #[arg(long, short)]
    strategy: Option<String>,
    /// Where to write the reduced rule-base (with `--strategy all`: a folder for every result).
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// Override a setting, e.g. `--set reduction_tolerance=inf` (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// The strategy (6-13) that antecedent-redundancy hands over to.
    #[arg(long, value_name = "STRATEGY")]
    then: Option<String>,
    /// Also write OUT with extension `.mf-removed.frb`: without the state dimensions that are
    /// `any` in every rule and the terms no rule uses (for reading; it cannot run).
    #[arg(long)]
    remove_unused: bool,
    /// The comparison table of `--strategy all` as text or Markdown.
    #[arg(long, value_enum, default_value = "text")]
    format: TableFormat,
    /// No progress and no rule-by-rule story.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum TableFormat {
    Text,
    Md,
}

/// What to run.
enum Choice {
    One(Strategy),
    All,
}

pub fn run(args: Args) -> super::Outcome {
    reduce_file(&args)
}

fn reduce_file(args: &Args) -> Result<i32, Diagnostics> {
    let mut rb = friq::load(&args.file)?;
    for (name, value) in super::parse_sets(&args.set)? {
        rb.settings.set(name, value);
    }
    let choice = match args.strategy.as_deref() {
        Some("all") => Choice::All,
        Some(name) => Choice::One(name.parse()?),
        None => Choice::One(workflow::file_strategy(&rb)?),
    };
    let mut config = ReduceConfig::from_rulebase(&rb)?;
    if let Some(then) = &args.then {
        if !matches!(
            choice,
            Choice::One(Strategy::AntecedentRedundancy) | Choice::All
        ) {
            return Err(usage("`--then` goes with `--strategy antecedent-redundancy`").into());
        }
        config = config.with_then(then.parse()?)?;
    }
    match choice {
        Choice::All => {
            if !args.quiet {
                warn_if_failing(&rb, &args.file);
            }
            compare(&rb, &config, args.output.as_deref(), args.format)
        }
        Choice::One(strategy) => {
            let out = args
                .output
                .as_deref()
                .ok_or_else(|| usage("give the output file with `-o OUT.frb`"))?;
            one(&rb, strategy, &config, out, args)
        }
    }
}

fn usage(message: &str) -> Error {
    Error::new(ErrorKind::Missing, message)
}

/// Reduce with one strategy and write the results.
fn one(
    rb: &RuleBase,
    strategy: Strategy,
    config: &ReduceConfig,
    out: &Path,
    args: &Args,
) -> Result<i32, Diagnostics> {
    let start = Instant::now();
    let pruned_path = out.with_extension("mf-removed.frb");
    // Every output of the set, refused before the first greedy run if it is an input.
    let log_path = friq::logs::reduction_log_path(out);
    let extra = args.remove_unused.then_some(pruned_path.as_path());
    output::refuse_inputs([out, log_path.as_path()].into_iter().chain(extra))?;
    if !args.quiet {
        warn_if_failing(rb, &args.file);
    }
    let progress = Progress::new(args.quiet);
    // The rule file, its log and the reading copy are one set.
    let (reduced, mut files) =
        friq::unstable::workflow::reduce_unwritten(rb, strategy, config, out, &progress)?;
    let mut written = vec![out.to_path_buf(), reduced.log_path.clone()];
    if args.remove_unused {
        let pruned = reduce::remove_unused(&reduced.rulebase);
        files.add(&pruned_path, friq::print(&pruned.rulebase));
        written.push(pruned_path);
    }
    files.write()?;
    let names: Vec<&str> = rb.states.iter().map(|d| d.name.as_str()).collect();
    super::print(&summary(&reduced.report, start.elapsed(), &written, &names))?;
    if !args.quiet {
        let dims: Vec<String> = rb.states.iter().map(|d| d.name.clone()).collect();
        super::print(&format!(
            "\nwhy each rule is left:\n{}",
            reduced.report.story(&dims)
        ))?;
    }
    if reduced.report.stopped() {
        eprintln!(
            "interrupted: {} holds what was accepted in {} trials, not a finished reduction",
            out.display(),
            reduced.report.trials.len()
        );
        return Ok(INTERRUPTED);
    }
    if reduced.report.validation.is_some_and(|v| !v.held) {
        eprintln!(
            "not validated: {} holds the best rule-base forward selection found, but it does not hold on the held-out starts",
            out.display()
        );
        return Ok(super::VERDICT_NO);
    }
    Ok(super::SUCCESS)
}

/// Warn, before reducing, when the input's greedy run already fails
/// ([`workflow::Runner::already_fails`]).
fn warn_if_failing(rb: &RuleBase, file: &Path) {
    let name = file.display().to_string();
    if let Some(warning) = workflow::Runner::new().already_fails(rb, &name) {
        eprintln!("warning: {warning}\n");
    }
}

fn summary(report: &Report, elapsed: Duration, written: &[PathBuf], names: &[&str]) -> String {
    let accepted = report
        .trials
        .iter()
        .skip(1)
        .filter(|t| t.accepted())
        .count();
    let files: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
    let mut s = format!(
        "{}: {} -> {} rules in {} trials ({accepted} accepted), {:.2} s\n\
         before: {}\nafter:  {}\n",
        report.strategy,
        report.input_rules,
        report.rules().len(),
        report.trials.len(),
        elapsed.as_secs_f64(),
        report.before,
        report.after,
    );
    if let Some(v) = &report.validation {
        s.push_str(&workflow::validation_table(v));
    }
    if let Some(line) = report.simulated() {
        s.push_str(&format!("forward selection {line}\n"));
    }
    for e in &report.events {
        s.push_str(&format!("note: {}\n", event_text(e, names)));
    }
    s.push_str(&format!("wrote {}\n", files.join(", ")));
    s
}

fn event_text(e: &Event, names: &[&str]) -> String {
    match e {
        Event::CapReached(n) => format!("stopped by the iteration cap of {n}"),
        Event::Reordered { after_trial, why } => {
            format!("after trial {after_trial}: {why} (not a trial)")
        }
        Event::KeptLastTested => {
            "the reordered result failed its check; the last tested rule-base is kept".into()
        }
        Event::Stopped => "interrupted (Ctrl-C): the result is what was accepted".into(),
        Event::Generalised {
            dropped,
            visited,
            unused,
        } => workflow::generalised_text(*dropped, *visited, unused, names),
        Event::KeptInput => friq::workflow::reduction::KEPT_INPUT.into(),
    }
}

/// Every strategy on `rb`, with each result written into `dir` if given, and the comparison
/// table; a strategy that could not run makes the command fail (exit 2) after the table is
/// printed.
fn compare(
    rb: &RuleBase,
    config: &ReduceConfig,
    dir: Option<&Path>,
    format: TableFormat,
) -> Result<i32, Diagnostics> {
    let start = Instant::now();
    let runs = workflow::reduce_all(rb, config, dir)?;
    // Judged on many starts (docs/friq-spec.md 9): mean steps and reward, and a success column.
    let starts = runs
        .iter()
        .any(|(_, r, _)| r.as_ref().is_ok_and(|r| r.report.after.episodes() > 1));
    let mut rows = Vec::new();
    for (s, result, time) in &runs {
        let mut cells = match result {
            Ok(Reduced { report: r, .. }) => vec![
                r.rules().len().to_string(),
                r.after.steps.to_string(),
                num(r.after.reward),
            ],
            Err(d) => vec![format!("error: {d}"), String::new(), String::new()],
        };
        if starts {
            cells.push(match result {
                Ok(Reduced { report: r, .. }) => {
                    format!("{}/{}", r.after.successes(), r.after.episodes())
                }
                Err(_) => String::new(),
            });
        }
        let mut row = vec![s.number().to_string(), s.name().to_string()];
        row.extend(cells);
        row.push(format!("{:.2}", time.as_secs_f64()));
        rows.push(row);
    }
    let header: &[&str] = if starts {
        &[
            "#",
            "strategy",
            "rules after",
            "mean steps",
            "mean reward",
            "success",
            "seconds",
        ]
    } else {
        &["#", "strategy", "rules after", "steps", "reward", "seconds"]
    };
    let mut text = table(header, &rows, format);
    text.push_str(&format!(
        "input: {} rules; {} strategies in {:.2} s\n",
        rb.rules.len(),
        runs.len(),
        start.elapsed().as_secs_f64()
    ));
    if let Some(d) = dir {
        text.push_str(&format!(
            "wrote every result with its log into {}\n",
            d.display()
        ));
    }
    super::print(&text)?;
    let failed: Vec<Error> = runs
        .into_iter()
        .filter_map(|(s, r, _)| r.err().map(|d| (s, d)))
        .flat_map(|(s, d)| {
            d.0.into_iter()
                .map(move |e| Error::new(e.kind(), format!("{s}: {}", e.message())))
        })
        .collect();
    if failed.is_empty() {
        Ok(super::SUCCESS)
    } else {
        Err(Diagnostics(failed))
    }
}

fn table(header: &[&str], rows: &[Vec<String>], format: TableFormat) -> String {
    let widths: Vec<usize> = (0..header.len())
        .map(|c| {
            rows.iter()
                .map(|r| r[c].chars().count())
                .chain([header[c].chars().count()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let line = |cells: Vec<&str>| -> String {
        let padded: Vec<String> = cells
            .iter()
            .zip(&widths)
            // Not `{c:w$}`: `format!`'s width stops at 65,535 (an error message may be long).
            .map(|(c, w)| format!("{c}{}", " ".repeat(w.saturating_sub(c.chars().count()))))
            .collect();
        match format {
            TableFormat::Md => format!("| {} |\n", padded.join(" | ")),
            TableFormat::Text => format!("{}\n", padded.join("  ").trim_end()),
        }
    };
    let mut out = line(header.to_vec());
    if format == TableFormat::Md {
        let rule: Vec<String> = widths.iter().map(|w| "-".repeat(*w)).collect();
        out.push_str(&line(rule.iter().map(String::as_str).collect()));
    }
    for r in rows {
        out.push_str(&line(r.iter().map(String::as_str).collect()));
    }
    out
}
