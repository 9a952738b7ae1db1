//! `friq extract SEED.frb -o DIR`: the whole job, train, reduce and report, in one command.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::TemplatesArg;
use super::progress::{INTERRUPTED, Progress};
use super::table::TextFormatArg;
use super::train::RunArgs;
use friq::Diagnostics;
use friq::workflow::{self, ExtractPlan};

/// Learn a rule-base from a seed, reduce it and report on it, all into one folder.
///
/// DIR receives `learned.frb` with its episode log `learned.log.csv` (`friq train`),
/// `reduced.frb` with its trial log `reduced.reduce.csv` (`friq reduce`, with the strategy of
/// `--strategy`, else the file's `reduction_strategy`, else min-q), and `report.md` with its
/// SVGs (`friq report`): the reduced rules as tables and sentences, the partitions, rule usage,
/// the learning curve and the reduction history. The files a previous extract wrote into DIR
/// are removed once training succeeded. Ctrl-C stops the current phase and finishes the folder with what was
/// done (exit code 130). Exit code 1 when the reduced rule-base fails from every start its
/// reduction judged it on; a training that is not solved (its stop test never held, or its
/// greedy run fails, as `friq train` says) is a warning, because the reduction may still
/// build a rule-base that works (forward selection does). When the environment declares a
/// threshold on the mean reward (the Gymnasium presets' `reward_threshold`), a line says
/// whether the report's episodes meet it, and exit code 1 says they miss it. The folder is
/// written in full either way.
#[derive(clap::Args)]
pub struct Args {
    /// The seed rule-base.
    #[arg(value_name = "SEED.frb")]
    input: PathBuf,
    /// The folder to write (created if needed).
    #[arg(long, short, value_name = "DIR")]
    output: PathBuf,
    /// The reduction strategy, by name or number (default: the file's `reduction_strategy`).
    #[arg(long, short)]
    strategy: Option<String>,
    #[command(flatten)]
    run: RunArgs,
    /// The report as Markdown (`report.md`) or plain text (`report.txt`).
    #[arg(long, short, value_enum, default_value = "md")]
    format: TextFormatArg,
    #[command(flatten)]
    templates: TemplatesArg,
    /// No progress, only the final summary.
    #[arg(long, short)]
    quiet: bool,
}

pub fn run(args: Args) -> super::Outcome {
    extract(&args)
}

fn extract(args: &Args) -> Result<i32, Diagnostics> {
    let started = Instant::now();
    let seed = args.run.seed_file(&args.input, args.quiet)?;
    let templates = args.templates.load()?;
    let plan = ExtractPlan {
        overrides: args.run.overrides_for(&seed, args.quiet)?,
        strategy: args.strategy.as_deref().map(str::parse).transpose()?,
        format: args.format.into(),
        templates: &templates,
    };
    let progress = Progress::new(args.quiet);
    let done = workflow::extract(&seed, &plan, &args.output, &progress)?;
    let (learned, reduced) = (&done.trained.learned, &done.reduced);
    let (before, after) = (&reduced.report.before, &reduced.report.after);
    super::print(&format!(
        "{}: {} -> {} -> {} rules ({} episodes, then {}); greedy run {} -> {}\n\
         wrote {} and the rule-bases, logs and plots beside it in {:.2} s\n",
        seed.name,
        seed.rules.len(),
        learned.rules.len(),
        reduced.rulebase.rules.len(),
        done.trained.summary.episodes,
        done.strategy.name(),
        before,
        after,
        done.report.display(),
        started.elapsed().as_secs_f64()
    ))?;
    // The threshold's verdict on the report's episodes: on stdout when met, as a verdict of
    // "no" on stderr (exit code 1, below) when missed.
    let judged = done.judged.as_ref();
    let threshold = judged.and_then(|e| {
        let verdict = e.threshold_verdict()?;
        Some(format!(
            "{verdict} (the report's {} episodes from the starts of seed {})",
            e.episodes, e.seed
        ))
    });
    let missed = judged.is_some_and(|e| e.solved == Some(false));
    if let (false, Some(line)) = (missed, &threshold) {
        super::print(&format!("{line}\n"))?;
    }
    if let Some(v) = &reduced.report.validation {
        super::print(&workflow::validation_table(v))?;
    }
    if let Some(line) = reduced.report.simulated() {
        super::print(&format!("forward selection {line}\n"))?;
    }
    if reduced.report.kept_input() {
        eprintln!(
            "note: no rule-base forward selection built did as well as the learned one: reduced.frb is the learned rule-base, unchanged"
        );
    }
    if progress.interrupted() {
        eprintln!("interrupted: the folder holds what was done, not a finished run");
        return Ok(INTERRUPTED);
    }
    if !done.trained.solved() {
        eprintln!("{}", unsolved_training(&done, &args.output));
    }
    if reduced.report.validation.is_some_and(|v| !v.held) {
        eprintln!(
            "not validated: reduced.frb holds the best rule-base forward selection found, but it does not hold on the held-out starts; the report says how it does"
        );
        return Ok(super::VERDICT_NO);
    }
    if after.successes() == 0 {
        eprintln!(
            "not solved: the reduced rule-base fails from every start it was judged on ({after}); the report says how it fails"
        );
        return Ok(super::VERDICT_NO);
    }
    if let (true, Some(line)) = (missed, &threshold) {
        eprintln!("{line}");
        return Ok(super::VERDICT_NO);
    }
    Ok(super::SUCCESS)
}

/// What to say of a training that is not solved: a note when forward selection's result
/// holds on the held-out starts anyway (the learned base was only its raw material), else a
/// warning with what to try.
fn unsolved_training(done: &workflow::Extracted, dir: &Path) -> String {
    let held = done
        .reduced
        .report
        .validation
        .as_ref()
        .is_some_and(|v| v.held);
    if held {
        format!(
            "note: training is not solved: {}; the rules forward selection built from it hold on the held-out starts all the same",
            done.trained.shortfall().unwrap_or_default()
        )
    } else {
        let learned = dir.join("learned.frb");
        format!(
            "warning: training is {}",
            super::train::unsolved(&done.trained, &learned)
        )
    }
}
