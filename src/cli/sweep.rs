//! `friq sweep SEED.frb --seeds A..B [--set NAME=V1,V2,...]... [--extract] -o DIR`: many
//! trainings (or extracts) over training seeds and setting values, in parallel, summarised.

use std::path::PathBuf;
use std::time::Instant;

use super::TemplatesArg;
use super::progress::{INTERRUPTED, Progress};
use friq::model::{SettingName, SettingValue};
use friq::report::TextFormat;
use friq::unstable::number::display_number;
use friq::workflow::{self, RunStyle, SweepOptions, SweepPlan};
use friq::{Diagnostics, Error, ErrorKind};

/// Train (or extract) from one seed over many training seeds and setting values.
///
/// Runs every combination of a seed from `--seeds` and the values of each `--set`, several at
/// a time (`--jobs`), each into its own folder `DIR/seed-S[-NAME-V...]` (the settings with
/// more than one value name it) holding exactly what `friq train --seed S --set NAME=V ... -o
/// DIR/seed-S.../learned.frb` writes, or with `--extract` what `friq extract ... -o
/// DIR/seed-S...` writes. Every result (the reduced rule-base of an extract) is then judged on
/// the same `report_episodes` starts from `--judge-seed`. `DIR/summary.md`, `summary.json` and
/// `summary.svg` give each run's seed, settings, episodes, rules learned and reduced, success
/// rate with its 95% interval, mean reward and CPU seconds, and across the runs each figure's
/// mean, median, min and max and the share of runs that meet the task's threshold. Ctrl-C
/// stops the runs in progress, keeps the finished ones and writes the summary of those (exit
/// code 130); `--resume` then runs the rest. Exit code 2 when a run failed (the summary says
/// why), else 0.
#[derive(clap::Args)]
pub struct Args {
    /// The seed rule-base.
    #[arg(value_name = "SEED.frb")]
    input: PathBuf,
    /// The training seeds, `A..B` (both included) or one seed `A`.
    #[arg(long, value_name = "A..B")]
    seeds: String,
    /// A setting's values, e.g. `--set alpha=0.3,0.5`; may be repeated (every combination
    /// runs). One value sets it for every run.
    #[arg(long = "set", value_name = "NAME=V1,V2,...")]
    sets: Vec<String>,
    /// Each run is a whole `extract` (train, reduce, report), not a `train`.
    #[arg(long)]
    extract: bool,
    /// Runs at a time (default: one per thread).
    #[arg(long, short, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    jobs: Option<u32>,
    /// Keep the runs a sweep into DIR already finished and run the others.
    #[arg(long)]
    resume: bool,
    /// The seed of the starts every result is judged on.
    #[arg(long, value_name = "S", default_value_t = workflow::JUDGE_SEED)]
    judge_seed: u64,
    /// The folder to write (created if needed).
    #[arg(long, short, value_name = "DIR")]
    output: PathBuf,
    #[command(flatten)]
    templates: TemplatesArg,
    /// No progress, only the final summary.
    #[arg(long, short)]
    quiet: bool,
}

pub fn run(args: Args) -> super::Outcome {
    sweep(&args)
}

fn sweep(args: &Args) -> super::Outcome {
    let started = Instant::now();
    let (seed, warnings) = friq::load_with_warnings(&args.input)?;
    if !args.quiet {
        for w in &warnings {
            eprintln!("{w:#}\n");
        }
    }
    let plan = SweepPlan::new(seeds(&args.seeds)?, sets(&args.sets)?, args.extract)?
        .judged_from(args.judge_seed)?;
    let templates = args.templates.load()?;
    let style = RunStyle {
        format: TextFormat::Markdown,
        templates: &templates,
    };
    let options = SweepOptions {
        jobs: args
            .jobs
            .map_or_else(rayon::current_num_threads, |j| j as usize),
        resume: args.resume,
    };
    let progress = Progress::new(args.quiet);
    let swept = workflow::sweep(&seed, &plan, &args.output, style, options, &progress)?;
    let s = &swept.summary;
    let rate = s.across.figures.get("success_rate").copied().flatten();
    super::print(&format!(
        "{}: {} of {} runs finished ({} kept from before), success rate median {}, {} meet the threshold\n\
         wrote {} in {:.2} s\n",
        seed.name,
        s.runs.len(),
        s.planned,
        swept.resumed,
        rate.map_or("-".into(), |r| format!(
            "{}%",
            display_number(100.0 * r.median)
        )),
        s.across
            .meets_threshold
            .map_or("-".into(), |m| format!("{}%", display_number(100.0 * m))),
        args.output.join("summary.md").display(),
        started.elapsed().as_secs_f64()
    ))?;
    for u in &s.unfinished {
        eprintln!("{}: {}", u.name, u.reason);
    }
    if swept.interrupted {
        eprintln!(
            "interrupted: the finished runs are kept; run again with `--resume` for the rest"
        );
        return Ok(INTERRUPTED);
    }
    Ok(if swept.failed() > 0 {
        super::FAILURE
    } else {
        super::SUCCESS
    })
}

/// `A..B` or `A`.
fn seeds(text: &str) -> Result<std::ops::RangeInclusive<u64>, Error> {
    let bad = || {
        Error::new(
            ErrorKind::InvalidValue,
            format!("`--seeds` must be `A..B` or `A` with whole numbers from 0, got `{text}`"),
        )
        .hint("e.g. `--seeds 1..10`")
    };
    let number = |s: &str| s.trim().parse::<u64>().map_err(|_| bad());
    match text.split_once("..") {
        Some((a, b)) => Ok(number(a)?..=number(b)?),
        None => {
            let a = number(text)?;
            Ok(a..=a)
        }
    }
}

/// `NAME=V1,V2,...` each, every value checked as `--set NAME=V` checks it.
fn sets(sets: &[String]) -> Result<Vec<(SettingName, Vec<SettingValue>)>, Diagnostics> {
    let mut axes = Vec::new();
    for text in sets {
        let (name, values) = text.split_once('=').unwrap_or((text, ""));
        if values.split(',').any(|v| v.trim().is_empty()) {
            return Err(Error::new(
                ErrorKind::InvalidValue,
                format!("`--set {text}` has an empty value of `{}`", name.trim()),
            )
            .hint(format!(
                "give `{}` values between commas, e.g. `--set {}=1,2`",
                name.trim(),
                name.trim()
            ))
            .into());
        }
        let one: Vec<String> = values.split(',').map(|v| format!("{name}={v}")).collect();
        // One error per value would repeat an unknown name's message for every value.
        let parsed = super::parse_sets(&one).map_err(|mut d| {
            let mut seen = Vec::new();
            d.0.retain(|e| {
                let m = e.to_string();
                let new = !seen.contains(&m);
                seen.push(m);
                new
            });
            d
        })?;
        let name = parsed[0].0;
        axes.push((name, parsed.into_iter().map(|(_, v)| v).collect()));
    }
    Ok(axes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_are_a_range_or_one() {
        assert_eq!(seeds("1..10").unwrap(), 1..=10);
        assert_eq!(seeds("7").unwrap(), 7..=7);
        assert_eq!(
            seeds("1-10").unwrap_err().to_string(),
            "`--seeds` must be `A..B` or `A` with whole numbers from 0, got `1-10`"
        );
    }

    #[test]
    fn values_are_checked_as_set_checks_them() {
        let axes = sets(&["alpha=0.3,0.5".into(), "compat=clean".into()]).unwrap();
        assert_eq!(
            axes,
            [
                (
                    SettingName::Alpha,
                    vec![SettingValue::Number(0.3), SettingValue::Number(0.5)]
                ),
                (
                    SettingName::CompatMode,
                    vec![SettingValue::Word("clean".into())]
                ),
            ]
        );
        let err = sets(&["alpha=0.3,2".into()]).unwrap_err().to_string();
        assert!(err.contains("`alpha` must be in (0, 1], got 2"), "{err}");
        let err = sets(&["alpah=0.3".into()]).unwrap_err().to_string();
        assert!(err.contains("unknown setting `alpah`"), "{err}");
        // An unknown name is one error, not one per value.
        let err = sets(&["agnts=1,2".into()]).unwrap_err();
        assert_eq!(err.0.len(), 1, "{err}");
        for empty in ["agents=", "agents=1,,2", "agents=1, "] {
            let err = sets(&[empty.into()]).unwrap_err().to_string();
            assert_eq!(
                err,
                format!("`--set {empty}` has an empty value of `agents`")
            );
        }
    }
}
