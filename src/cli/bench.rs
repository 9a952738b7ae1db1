//! `friq bench`: timing of rule-base construction on the shipped seeds (the three benchmarks
//! and Pong).

use std::time::{Duration, Instant};

use friq::Diagnostics;
use friq::RuleBase;
use friq::model::EnvironmentDecl;
use friq::unstable::learn::{self, Backend};
use friq::workflow::TrainSummary;

/// The shipped seeds of the three benchmarks and Pong, built into the binary so the benchmark
/// runs anywhere; each names its built-in on its `environment` line.
const SEEDS: [&str; 4] = [
    include_str!("../../rulebases/cartpole.frb"),
    include_str!("../../rulebases/mountaincar.frb"),
    include_str!("../../rulebases/acrobot.frb"),
    include_str!("../../rulebases/pong.frb"),
];

/// The shipped seeds with the names of the built-ins they run in (the registry's, `cartpole`).
fn named_seeds() -> Result<Vec<(&'static str, &'static str)>, Diagnostics> {
    SEEDS
        .iter()
        .map(|&text| {
            let rb = friq::parse_str("seed", text)?;
            let name = rb
                .environment
                .as_ref()
                .and_then(EnvironmentDecl::builtin)
                .and_then(friq::env::builtin)
                .map(friq::env::Builtin::name)
                .expect("a shipped seed names a built-in");
            Ok((name, text))
        })
        .collect()
}

/// Time rule-base construction on the shipped seeds, cached against uncached.
///
/// Constructs the cart-pole, mountain-car, acrobot and Pong rule-bases from their seeds (best of N
/// runs), with the weight cache and, as the baseline measured in the same run, without it.
/// Prints episodes/s and steps/s of the cached run and the speed-up; checks that both give
/// the same rule-base. The reduction section times every strategy on every constructed
/// rule-base as a ratio to uncached MIN_Q; the judging section times MIN_Q judged on 20
/// starts against 1 start. The agents section times learning with 1, 2 and 4 parallel agents,
/// merging by episodes and by steps (steps/s, as a ratio to one agent in the same run), 2
/// agents once more on one thread (what the threads alone gain) and two single learners side
/// by side (what two threads give at all). The scaling section (only when asked for) times
/// infer, one episode and MIN_Q against the number of rules and of state dimensions. The
/// process section (only when asked for) times process environments in Python, and the
/// gymnasium section (only when asked for) times the Gymnasium-exact presets against
/// Gymnasium's own Python environments.
#[derive(clap::Args)]
pub struct Args {
    /// The sections to run (default: all).
    #[arg(value_enum)]
    sections: Vec<Section>,
    /// Runs per measurement; the fastest counts (the agents section also shows the median).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..))]
    repeat: u32,
}

/// A part of the benchmark.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Section {
    /// Rule-base construction, cached and uncached.
    Construction,
    /// Every reduction strategy (`friq reduce`).
    Reduction,
    /// Reduction candidates judged on 20 starts against 1 (`reduction_episodes`).
    Judging,
    /// Time and memory against rule count and state dimensions, on synthetic rule-bases.
    Scaling,
    /// Steps/s of process environments (Python, `env serve`) and friq's share of a step.
    Process,
    /// Steps/s of learning with 1, 2 and 4 parallel agents against one (merging by episodes
    /// and by steps, and 2 agents on one thread), on cartpole-robust and acrobot-robust.
    Agents,
    /// Steps/s of the Gymnasium-exact presets against Gymnasium's own Python in the same run
    /// (needs `$FRIQ_PYTHON` or `python3` with gymnasium).
    Gymnasium,
}

pub fn run(args: Args) -> super::Outcome {
    let wants = |s| args.sections.is_empty() || args.sections.contains(&s);
    let construction = || {
        if wants(Section::Construction) {
            bench(args.repeat)
        } else {
            Ok(())
        }
    };
    let reduction = || {
        if wants(Section::Reduction) {
            super::bench_reduce::reduction(&named_seeds()?, args.repeat)
        } else {
            Ok(())
        }
    };
    let judging = || {
        if wants(Section::Judging) {
            outln!("")?;
            super::bench_reduce::judging(SEEDS[0], args.repeat)
        } else {
            Ok(())
        }
    };
    let scaling = || {
        if args.sections.contains(&Section::Scaling) {
            super::bench_scaling::scaling(SEEDS[0])
        } else {
            Ok(())
        }
    };
    let process = || {
        if args.sections.contains(&Section::Process) {
            super::bench_process::process(args.repeat).map_err(Diagnostics::from)
        } else {
            Ok(())
        }
    };
    let agents = || {
        if wants(Section::Agents) {
            super::bench_agents::agents(args.repeat)
        } else {
            Ok(())
        }
    };
    let gymnasium = || {
        if args.sections.contains(&Section::Gymnasium) {
            super::bench_gymnasium::gymnasium(args.repeat)
        } else {
            Ok(())
        }
    };
    construction()
        .and_then(|()| reduction())
        .and_then(|()| judging())
        .and_then(|()| agents())
        .and_then(|()| scaling())
        .and_then(|()| process())
        .and_then(|()| gymnasium())?;
    Ok(super::SUCCESS)
}

fn bench(repeat: u32) -> Result<(), Diagnostics> {
    outln!(
        "{:<12} {:>6} {:>8} {:>8} {:>10} {:>11} {:>10} {:>11} {:>9}",
        "benchmark",
        "rules",
        "episodes",
        "steps",
        "cached s",
        "episodes/s",
        "steps/s",
        "uncached s",
        "speed-up"
    )?;
    for (name, text) in named_seeds()? {
        let seed = friq::parse_str(name, text)?;
        let (cached_rb, summary, cached) = best_of(&seed, Backend::Cached, repeat)?;
        let (direct_rb, _, direct) = best_of(&seed, Backend::Direct, repeat)?;
        if friq::print(&cached_rb) != friq::print(&direct_rb) {
            return Err(friq::Error::new(
                friq::ErrorKind::InvalidValue,
                format!("{name}: the cached and uncached runs learned different rule-bases"),
            )
            .into());
        }
        let secs = cached.as_secs_f64();
        outln!(
            "{:<12} {:>6} {:>8} {:>8} {:>10.4} {:>11.0} {:>10.0} {:>11.4} {:>8.1}x",
            name,
            cached_rb.rules.len(),
            summary.episodes,
            summary.steps,
            secs,
            summary.episodes as f64 / secs,
            summary.steps as f64 / secs,
            direct.as_secs_f64(),
            direct.as_secs_f64() / secs
        )?;
    }
    Ok(())
}

/// The fastest of `repeat` constructions, with its result.
pub(super) fn best_of(
    seed: &RuleBase,
    backend: Backend,
    repeat: u32,
) -> Result<(RuleBase, TrainSummary, Duration), Diagnostics> {
    let mut best: Option<(RuleBase, TrainSummary, Duration)> = None;
    for _ in 0..repeat {
        let started = Instant::now();
        let (rb, summary) = learn::train(seed, backend)?;
        let took = started.elapsed();
        if best.as_ref().is_none_or(|b| took < b.2) {
            best = Some((rb, summary, took));
        }
    }
    Ok(best.expect("at least one run"))
}
