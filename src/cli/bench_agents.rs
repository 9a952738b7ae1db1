//! The agents section of `friq bench`: environment steps per second of learning with 1, 2
//! and 4 parallel agents (`agents`, docs/friq-spec.md 9) on `rulebases/cartpole-robust.frb`
//! and `rulebases/acrobot-robust.frb`, each as a ratio to one agent measured in the same run.
//!
//! Every run learns for the seed's whole `max_episodes` (the stop window is set beyond it), so
//! each does the same number of episodes; they differ in the episodes themselves (every agent
//! has its own starts) and so in their steps. The target: 2 agents on 2 cores at least 1.7×
//! one agent's steps/s. The counts take turns, run by run, so that a slow spell of a shared
//! machine does not fall on one of them. The teams run twice: merging every `merge_every`
//! episodes (the default), where a round waits for its slowest agent, and every
//! [`MERGE_STEPS`] steps (`merge_steps`), where the agents of a round do equal work. The
//! 2 agents merging by steps run once more on one thread: the same work, bit for bit, so
//! that their ratio is the speed-up of the threads alone, apart from what a team does
//! differently from one agent.

use friq::Diagnostics;

use friq::RuleBase;
use friq::model::{SettingName, SettingValue};
use friq::unstable::learn::Backend;

/// The seeds of the section, built into the binary.
const SEEDS: [(&str, &str); 2] = [
    (
        "cartpole-robust",
        include_str!("../../rulebases/cartpole-robust.frb"),
    ),
    (
        "acrobot-robust",
        include_str!("../../rulebases/acrobot-robust.frb"),
    ),
];

/// One run timed: its agents, the steps between merges if by steps, and whether it runs on
/// one thread rather than on every thread of the pool.
#[derive(Debug, Clone, Copy)]
struct Timed {
    agents: usize,
    steps: Option<usize>,
    one_thread: bool,
}

const fn timed(agents: usize, steps: Option<usize>, one_thread: bool) -> Timed {
    Timed {
        agents,
        steps,
        one_thread,
    }
}

/// The runs timed. One agent first: the baseline.
const RUNS: [Timed; 6] = [
    timed(1, None, false),
    timed(2, None, false),
    timed(4, None, false),
    timed(2, Some(MERGE_STEPS), false),
    timed(4, Some(MERGE_STEPS), false),
    timed(2, Some(MERGE_STEPS), true),
];

/// The `merge_steps` of the runs that merge by steps: Ray RLlib's default batch of 4000 steps
/// between two updates of the weights its workers share.
const MERGE_STEPS: usize = 4000;

/// Print the agents table.
pub fn agents(repeat: u32) -> Result<(), Diagnostics> {
    outln!(
        "\nagents: steps/s of learning, each seed's max_episodes in all, on {} threads",
        rayon::current_num_threads()
    )?;
    let threads = rayon::current_num_threads();
    outln!(
        "{:<16} {:>6} {:>11} {:>7} {:>8} {:>8} {:>6} {:>10} {:>10} {:>9}",
        "seed",
        "agents",
        "merge",
        "threads",
        "episodes",
        "steps",
        "rules",
        "seconds",
        "steps/s",
        "speed-up"
    )?;
    for (name, text) in SEEDS {
        let seed = friq::parse_str(name, text)?;
        let runs = interleaved(&seed, repeat)?;
        let base = runs[0].1.steps as f64 / runs[0].2.as_secs_f64();
        for (run, (rb, summary, took)) in RUNS.iter().zip(&runs) {
            let rate = summary.steps as f64 / took.as_secs_f64();
            let merge = match (run.agents, run.steps) {
                (1, _) => "-".to_owned(),
                (_, None) => "by episodes".to_owned(),
                (_, Some(s)) => format!("{s} steps"),
            };
            outln!(
                "{:<16} {:>6} {:>11} {:>7} {:>8} {:>8} {:>6} {:>10.4} {:>10.0} {:>8.2}x",
                name,
                run.agents,
                merge,
                if run.one_thread {
                    1
                } else {
                    threads.min(run.agents)
                },
                summary.episodes,
                summary.steps,
                rb.rules.len(),
                took.as_secs_f64(),
                rate,
                rate / base
            )?;
        }
        let threaded = team_time(&runs, true) / team_time(&runs, false);
        outln!(
            "{name}: 2 agents by {MERGE_STEPS} steps on {threads} threads are {threaded:.2}x the same agents on 1 thread"
        )?;
    }
    Ok(())
}

/// The fastest of `repeat` runs of `seed` with each of [`RUNS`], taken in turn (1, 2, 4,
/// 1, 2, 4, ...), so that a slow spell of a shared machine slows every count alike; a run
/// on one thread runs in a pool of its own.
fn interleaved(seed: &RuleBase, repeat: u32) -> Result<Vec<Run>, Diagnostics> {
    let seeds: Vec<RuleBase> = RUNS
        .iter()
        .map(|r| with_agents(seed, r.agents, r.steps))
        .collect();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(|e| {
            friq::Error::new(friq::ErrorKind::Io, format!("cannot start a thread: {e}"))
        })?;
    let mut best: Vec<Option<Run>> = vec![None; RUNS.len()];
    for _ in 0..repeat.max(1) {
        for ((slot, rb), timed) in best.iter_mut().zip(&seeds).zip(&RUNS) {
            let time = || super::bench::best_of(rb, Backend::Cached, 1);
            let run = if timed.one_thread {
                one.install(time)?
            } else {
                time()?
            };
            if slot.as_ref().is_none_or(|b| run.2 < b.2) {
                *slot = Some(run);
            }
        }
    }
    Ok(best
        .into_iter()
        .map(|b| b.expect("at least one run"))
        .collect())
}

/// A learned rule-base, what its training did and how long it took.
type Run = (RuleBase, friq::workflow::TrainSummary, std::time::Duration);

/// The seconds of the 2 agents merging by [`MERGE_STEPS`] steps, on one thread or on all.
fn team_time(runs: &[Run], one_thread: bool) -> f64 {
    RUNS.iter()
        .zip(runs)
        .find(|(r, _)| r.agents == 2 && r.steps == Some(MERGE_STEPS) && r.one_thread == one_thread)
        .map_or(f64::NAN, |(_, run)| run.2.as_secs_f64())
}

/// `seed` with `agents` agents, merging every `steps` steps if given, and no stop before
/// `max_episodes`.
fn with_agents(seed: &RuleBase, agents: usize, steps: Option<usize>) -> RuleBase {
    let mut rb = seed.clone();
    let max = rb.settings.number(SettingName::MaxEpisodes).unwrap_or(1.0);
    let mut set = |name, v| rb.settings.set(name, SettingValue::Number(v));
    set(SettingName::Agents, agents as f64);
    set(SettingName::StopWindow, max + 1.0);
    if let Some(s) = steps {
        set(SettingName::MergeSteps, s as f64);
    }
    rb
}
