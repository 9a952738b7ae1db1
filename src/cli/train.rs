//! `friq train SEED.frb -o OUT.frb`: incremental rule-base construction (docs/friq-spec.md 3.9).

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::progress::{INTERRUPTED, Progress};
use friq::Diagnostics;
use friq::RuleBase;
use friq::model::{SettingName, SettingValue};
use friq::workflow::{self, Trained};

/// Learn a rule-base by FRIQ-learning, starting from the rules of SEED.frb.
///
/// Writes OUT.frb (the seed's header, comments, dimensions and settings with the overrides
/// applied, then the learned rules in order, under a provenance comment) and, next to it,
/// the per-episode log OUT.log.csv with the columns `episode,steps,reward,rules,max_dq,seconds`
/// (`max_dq` is the largest change of a q that existed before the episode, `seconds` the time
/// since training started). The same input and settings always give the same OUT.frb. Then the
/// learned rule-base runs one greedy episode from the run's first start. Exit code 1 when the
/// stop test never held (`max_episodes` ran out) or that greedy run fails: both files are
/// written all the same. Ctrl-C stops after the current episode and still writes both files
/// (exit code 130); OUT.frb can be trained on.
#[derive(clap::Args)]
pub struct Args {
    /// The rule-base to start from.
    #[arg(value_name = "SEED.frb")]
    input: PathBuf,
    /// The learned rule-base to write.
    #[arg(long, short, value_name = "OUT.frb")]
    output: PathBuf,
    #[command(flatten)]
    run: RunArgs,
    /// Print neither progress nor the summary.
    #[arg(long, short)]
    quiet: bool,
}

/// The settings of a learning run on the command line, shared with `extract`.
#[derive(clap::Args)]
pub struct RunArgs {
    /// At most this many episodes (sets `max_episodes`; wins over `--set`).
    #[arg(long, value_name = "N")]
    max_episodes: Option<u64>,
    /// Seed of the random number generator, up to 2^53 (sets `seed`; wins over `--set`).
    /// Only `compat = clean` explores; the reference mode is deterministic.
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
    /// Learners side by side on threads, each with its own starts and exploration, merging
    /// their rule-bases every `merge_every` episodes or `merge_steps` steps (sets `agents`; wins
    /// over `--set`).
    #[arg(long, value_name = "N")]
    agents: Option<u64>,
    /// Override a setting, e.g. `--set alpha=0.5`; may be repeated.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    sets: Vec<String>,
    /// Start overrides, e.g. `--start "shift=-1.5..1.5,pole=0"`: as `start` lines in the
    /// file, written into the result.
    #[arg(long, value_name = "NAME=V|NAME=LOW..HIGH,...")]
    start: Option<String>,
}

impl RunArgs {
    /// The seed with the `--start` overrides applied; its warnings (e.g. a grid edit
    /// `compat = reference` ignores) go to stderr unless `quiet`.
    pub fn seed_file(&self, path: &Path, quiet: bool) -> Result<RuleBase, Diagnostics> {
        let (mut rb, warnings) = friq::load_with_warnings(path)?;
        if !quiet && !warnings.is_empty() {
            eprintln!("{}\n", super::shown(&warnings));
        }
        if let Some(text) = &self.start {
            super::starts::apply_starts(&mut rb, &super::starts::parse_starts(text)?)?;
        }
        Ok(rb)
    }

    /// [`RunArgs::overrides`], warning on stderr (unless `quiet`) of a setting they and
    /// `seed` set that would do nothing ([`workflow::idle_settings`]).
    pub fn overrides_for(
        &self,
        seed: &RuleBase,
        quiet: bool,
    ) -> Result<Vec<(SettingName, SettingValue)>, Diagnostics> {
        let overrides = self.overrides()?;
        if let Some(warning) = workflow::idle_settings(seed, &overrides).filter(|_| !quiet) {
            eprintln!("warning: {warning}\n");
        }
        Ok(overrides)
    }

    /// `--set` assignments in order, then `--max-episodes`, `--seed` and `--agents`.
    fn overrides(&self) -> Result<Vec<(SettingName, SettingValue)>, Diagnostics> {
        let flags = [
            (SettingName::MaxEpisodes, self.max_episodes),
            (SettingName::Seed, self.seed),
            (SettingName::Agents, self.agents),
        ];
        Ok(workflow::overrides_with(
            super::parse_sets(&self.sets)?,
            &flags,
        )?)
    }
}

pub fn run(args: Args) -> super::Outcome {
    train(&args)
}

fn train(args: &Args) -> Result<i32, Diagnostics> {
    let started = Instant::now();
    let seed = args.run.seed_file(&args.input, args.quiet)?;
    let overrides = args.run.overrides_for(&seed, args.quiet)?;
    let progress = Progress::new(args.quiet);
    let trained = workflow::train_to_file(&seed, &overrides, &args.output, &progress)?;
    if !args.quiet {
        super::print(&summary(&trained, &seed, &args.output, started))?;
    }
    if trained.summary.interrupted {
        eprintln!(
            "interrupted: {} holds the rules learned in {} episodes, not a finished run",
            args.output.display(),
            trained.summary.episodes
        );
        return Ok(INTERRUPTED);
    }
    if !trained.solved() {
        eprintln!("{}", unsolved(&trained, &args.output));
        return Ok(super::VERDICT_NO);
    }
    Ok(super::SUCCESS)
}

/// Why a finished run is no success, and what to try.
pub(super) fn unsolved(trained: &Trained, out: &Path) -> String {
    format!(
        "not solved: {}; {} holds what was learned (train it again, or raise `max_episodes`)",
        trained.shortfall().unwrap_or_default(),
        out.display()
    )
}

fn summary(trained: &Trained, seed: &RuleBase, out: &Path, started: Instant) -> String {
    let (learned, summary) = (&trained.learned, &trained.summary);
    let ending = if summary.stop_met {
        "stop test met"
    } else if summary.interrupted {
        "interrupted"
    } else {
        "stop test not met"
    };
    let s = if summary.episodes == 1 { "" } else { "s" };
    let mut text = format!(
        "{}: {} episode{s} ({ending}), {} rules ({} learned)\n",
        learned.name,
        summary.episodes,
        learned.rules.len(),
        learned.rules.len() - seed.rules.len()
    );
    if let Some(last) = &summary.last {
        text.push_str(&format!(
            "final episode: {} steps, reward {:.6}{}\n",
            last.outcome.steps,
            last.outcome.reward,
            if last.outcome.success {
                ", success"
            } else {
                ""
            }
        ));
    }
    if let Some(g) = &trained.greedy {
        text.push_str(&format!(
            "greedy run: {} steps, reward {:.6}, {}\n",
            g.steps.mean,
            g.reward.mean,
            if g.successes == 1 {
                "success"
            } else {
                "no success"
            }
        ));
    }
    text.push_str(&format!(
        "wrote {} and {} in {:.2} s\n",
        out.display(),
        trained.log_path.display(),
        started.elapsed().as_secs_f64()
    ));
    text
}
