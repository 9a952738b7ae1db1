//! `friq run RB.frb`: greedy episodes without learning (docs/friq-spec.md 5 "Frame").

use std::fmt::Write as _;
use std::path::PathBuf;

use friq::Diagnostics;
use friq::RuleBase;
use friq::model::SettingName;
use friq::unstable::evaluation::traced_episodes;
use friq::unstable::learn::{Problem, StepRecord};
use friq::unstable::number::format as num;
use friq::unstable::output;
use friq::workflow;

/// Run a rule-base greedily in its environment, without learning.
///
/// Prints the steps, the total reward and whether each episode succeeded (reward above
/// `success_above`). Exit code 1 when an episode does not succeed.
#[derive(clap::Args)]
pub struct Args {
    /// The rule-base.
    #[arg(value_name = "RB.frb")]
    file: PathBuf,
    /// Episodes to run. Episode k starts where learning's episode k started (from the
    /// environment's `reset` seeded by the `seed` setting and k); with fixed starts they repeat.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    episodes: u64,
    /// Seed of the starts (sets `seed` for this run).
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
    /// Start overrides, e.g. `--start "shift=-1.5..1.5,pole=0"` (as `start` lines would).
    #[arg(long, value_name = "NAME=V|NAME=LOW..HIGH,...")]
    start: Option<String>,
    /// Write one row per step: episode, step, the state, the state the action was chosen in
    /// (quantised, except the reference's first step), the action and the reward.
    #[arg(long, value_name = "TRACE.csv")]
    trace: Option<PathBuf>,
}

pub fn run(args: Args) -> super::Outcome {
    Ok(if evaluate(&args)? {
        super::SUCCESS
    } else {
        super::VERDICT_NO
    })
}

/// Runs the episodes; whether all succeeded. The trace is written before anything is printed.
fn evaluate(args: &Args) -> Result<bool, Diagnostics> {
    let mut rb = friq::load(&args.file)?;
    if let Some(path) = &args.trace {
        output::refuse_folder(path)?;
        output::refuse_inputs([path])?;
    }
    if let Some(text) = &args.start {
        super::starts::apply_starts(&mut rb, &super::starts::parse_starts(text)?)?;
    }
    let overrides = workflow::overrides_with(Vec::new(), &[(SettingName::Seed, args.seed)])?;
    for (name, value) in overrides {
        rb.settings.set(name, value);
    }
    let problem = Problem::new(&rb)?;
    let mut trace = args.trace.as_ref().map(|_| trace_header(&rb));
    // Episode k starts where learning's episode k started (the run's seeded starts).
    let episodes = 0..args.episodes as usize;
    let outcomes = match trace.as_mut() {
        Some(text) => {
            let mut row = |k: usize, s: &StepRecord<'_>| trace_row(text, k as u64 + 1, s);
            traced_episodes(&problem, &rb, episodes, Some(&mut row))
        }
        None => traced_episodes(&problem, &rb, episodes, None),
    }?;
    let mut all = true;
    let mut printed = String::new();
    for (k, outcome) in outcomes.iter().enumerate() {
        let episode = k + 1;
        all &= outcome.success;
        let _ = writeln!(
            printed,
            "episode {episode}: {} steps, reward {:.6}, {}",
            outcome.steps,
            outcome.reward,
            if outcome.success {
                "success"
            } else {
                "no success"
            }
        );
    }
    if let (Some(path), Some(text)) = (&args.trace, trace) {
        output::write_atomic(path, text.as_bytes())?;
    }
    super::print(&printed)?;
    Ok(all)
}

/// `episode,step,<states>,<states>_quantized,<action>,reward`.
fn trace_header(rb: &RuleBase) -> String {
    let mut cols = vec!["episode".to_string(), "step".to_string()];
    cols.extend(rb.states.iter().map(|d| super::csv::field(&d.name)));
    cols.extend(
        rb.states
            .iter()
            .map(|d| super::csv::field(&format!("{}_quantized", d.name))),
    );
    cols.push(super::csv::field(&rb.action.name));
    cols.push("reward".into());
    cols.join(",") + "\n"
}

fn trace_row(text: &mut String, episode: u64, s: &StepRecord<'_>) {
    let _ = write!(text, "{episode},{}", s.step);
    for v in s.state.iter().chain(s.quantised) {
        let _ = write!(text, ",{}", num(*v));
    }
    let _ = writeln!(text, ",{},{}", num(s.action_value), num(s.reward));
}
