//! `friq evaluate RB.frb --episodes N`: how often a rule-base succeeds from seeded starts.

use std::fmt::Write as _;
use std::path::PathBuf;

use friq::Diagnostics;
use friq::unstable::number::format as num;
use friq::workflow::{self, EpisodeStart, EvaluateOptions, Evaluation};

/// Run N greedy episodes from seeded starts, without learning, and report the success rate.
///
/// Episode i starts from the environment's `reset` with a seed made from S and i (the file's
/// `start` lines and `--start` draw from it too), so the same seed gives the same output and a
/// seed training did not use gives starts it never saw. Prints the success rate with its 95%
/// Wilson interval, the steps and reward (mean, min, max) and the worst starts. Exit code 1
/// when the success rate is below `--require`.
#[derive(clap::Args)]
pub struct Args {
    /// The rule-base.
    #[arg(value_name = "RB.frb")]
    file: PathBuf,
    /// Episodes to run.
    #[arg(long, short = 'n', default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=100_000_000))]
    episodes: u64,
    /// Seed S of the starts (default: the file's `seed` setting).
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
    /// Start overrides, e.g. `--start "shift=-1.5..1.5,pole=0"` (as `start` lines would).
    #[arg(long, value_name = "NAME=V|NAME=LOW..HIGH,...")]
    start: Option<String>,
    /// The horizon: steps per episode at most (default: the file's `max_steps`).
    #[arg(long, value_name = "H", value_parser = clap::value_parser!(u64).range(1..))]
    max_steps: Option<u64>,
    /// Exit with code 1 when the success rate is below RATE (0 to 1).
    #[arg(long, value_name = "RATE")]
    require: Option<f64>,
    /// Text, Markdown, or JSON for scripts.
    #[arg(long, short, value_enum, default_value = "text")]
    format: Format,
    /// How many of the worst starts to list.
    #[arg(long, default_value_t = 5)]
    worst: usize,
}

/// The output formats.
#[derive(Clone, Copy, clap::ValueEnum)]
enum Format {
    /// Plain text (also `txt`).
    #[value(alias = "txt")]
    Text,
    /// Markdown.
    Md,
    /// JSON: `episodes`, `successes`, `success_rate`, `success_interval`, `steps`, `reward`,
    /// `worst`, ...
    Json,
}

pub fn run(args: Args) -> super::Outcome {
    evaluate(&args)
}

fn evaluate(args: &Args) -> Result<i32, Diagnostics> {
    if let Some(r) = args.require.filter(|r| !(0.0..=1.0).contains(r)) {
        return Err(friq::Error::new(
            friq::ErrorKind::InvalidValue,
            format!("`--require` must be a rate from 0 to 1, got {}", num(r)),
        )
        .hint("e.g. `--require 0.95` for 95%")
        .into());
    }
    let mut rb = friq::load(&args.file)?;
    if let Some(text) = &args.start {
        super::starts::apply_starts(&mut rb, &super::starts::parse_starts(text)?)?;
    }
    let mut options = EvaluateOptions::new(args.episodes as usize)?.worst(args.worst);
    if let Some(s) = args.seed {
        options = options.seed(s);
    }
    if let Some(h) = args.max_steps {
        options = options.max_steps(h as usize)?;
    }
    let e = workflow::evaluate(&rb, &options)?;
    let names: Vec<&str> = rb.states.iter().map(|d| d.name.as_str()).collect();
    let text = match args.format {
        Format::Text => text(&e, &names),
        Format::Md => markdown(&e, &names),
        Format::Json => serde_json::to_string_pretty(&e).expect("an evaluation serialises") + "\n",
    };
    super::print(&text)?;
    Ok(match args.require {
        Some(r) if e.success_rate < r => {
            eprintln!(
                "the success rate {} is below the required {}",
                percent(e.success_rate),
                percent(r)
            );
            super::VERDICT_NO
        }
        _ => super::SUCCESS,
    })
}

/// The first letter in upper case ("Solved: ...").
fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map(|f| f.to_uppercase().chain(c).collect())
        .unwrap_or_default()
}

fn percent(rate: f64) -> String {
    format!("{:.1}%", rate * 100.0)
}

fn start_text(s: &EpisodeStart, names: &[&str]) -> String {
    let values: Vec<String> = s
        .start
        .iter()
        .enumerate()
        .map(|(k, v)| format!("{}={}", names.get(k).copied().unwrap_or("?"), num(*v)))
        .collect();
    values.join(", ")
}

fn verdict(s: &EpisodeStart) -> &'static str {
    if s.success { "success" } else { "failure" }
}

/// One line per worst start: `line` gets the episode, seed, start, steps, reward and verdict.
fn worst_rows(
    t: &mut String,
    e: &Evaluation,
    names: &[&str],
    line: impl Fn([String; 6]) -> String,
) {
    // With a fixed start every episode is the same one: one row says it all.
    let shown = if e.fixed_start { 1 } else { e.worst.len() };
    for s in e.worst.iter().take(shown) {
        let cells = [
            s.episode.to_string(),
            s.seed.to_string(),
            start_text(s, names),
            s.steps.to_string(),
            format!("{:.6}", s.reward),
            verdict(s).to_owned(),
        ];
        t.push_str(&line(cells));
        t.push('\n');
    }
}

fn text(e: &Evaluation, names: &[&str]) -> String {
    let mut t = format!(
        "{}: {} episodes in `{}` from seed {}, at most {} steps each\n",
        e.rulebase, e.episodes, e.environment, e.seed, e.max_steps
    );
    let _ = writeln!(
        t,
        "success: {} of {} ({}), {}",
        e.successes,
        e.episodes,
        percent(e.success_rate),
        interval_text(e, "95% interval ")
    );
    let _ = writeln!(
        t,
        "steps:   mean {:.1}, min {}, max {}",
        e.steps.mean, e.steps.min, e.steps.max
    );
    let _ = writeln!(
        t,
        "reward:  mean {:.6}, min {:.6}, max {:.6}",
        e.reward.mean, e.reward.min, e.reward.max
    );
    if let Some(verdict) = e.threshold_verdict() {
        let _ = writeln!(t, "{verdict}");
    }
    if !e.worst.is_empty() {
        t.push_str("worst starts:\n");
        worst_rows(
            &mut t,
            e,
            names,
            |[episode, seed, start, steps, reward, verdict]| {
                format!(
                    "  episode {episode} (seed {seed}): {start} -> {steps} steps, reward {reward}, {verdict}"
                )
            },
        );
    }
    t
}

/// The 95% interval, or why there is none: with a fixed start every episode is the same one.
fn interval_text(e: &Evaluation, label: &str) -> String {
    if e.fixed_start {
        return FIXED_START.to_owned();
    }
    let [lo, hi] = e.success_interval;
    format!("{label}{} .. {}", percent(lo), percent(hi))
}

const FIXED_START: &str = "from a fixed start: every episode is the same one, so this is one \
     episode's verdict, not a rate (judge other starts with `--start NAME=LOW..HIGH`)";

fn markdown(e: &Evaluation, names: &[&str]) -> String {
    let mut t = format!(
        "# Evaluation of {}\n\n{} episodes in `{}` from seed {}, at most {} steps each.\n\n\
         | measure | value |\n|---|---|\n\
         | success | {} of {} ({}) |\n| 95% interval | {} |\n\
         | steps | mean {:.1}, min {}, max {} |\n| reward | mean {:.6}, min {:.6}, max {:.6} |\n",
        e.rulebase,
        e.episodes,
        e.environment,
        e.seed,
        e.max_steps,
        e.successes,
        e.episodes,
        percent(e.success_rate),
        interval_text(e, ""),
        e.steps.mean,
        e.steps.min,
        e.steps.max,
        e.reward.mean,
        e.reward.min,
        e.reward.max
    );
    if let (Some(t_), Some(verdict)) = (e.reward_threshold, e.threshold_verdict()) {
        let _ = writeln!(
            t,
            "| threshold | mean reward at least {} |\n\n**{}**",
            num(t_),
            capitalise(&verdict)
        );
    }
    if !e.worst.is_empty() {
        t.push_str("\n## Worst starts\n\n| episode | seed | start | steps | reward | result |\n|---|---|---|---|---|---|\n");
        worst_rows(&mut t, e, names, |cells| {
            format!("| {} |", cells.join(" | "))
        });
    }
    t
}
