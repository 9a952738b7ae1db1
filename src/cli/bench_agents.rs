//! The agents section of `friq bench`: environment steps per second of learning with 1, 2
//! and 4 parallel agents (`agents`, docs/friq-spec.md 9) on `rulebases/cartpole-robust.frb`
//! and `rulebases/acrobot-robust.frb`, each as a ratio to one agent measured in the same run.
//!
//! Every run learns for the seed's whole `max_episodes` (the stop window is set beyond it), so
//! each does the same number of episodes (twice that for the two learners apart below); they
//! differ in the episodes themselves (every agent has its own starts) and so in their steps.
//! The target: 2 agents on 2 cores at least 1.7× one agent's steps/s.
//!
//! The teams run twice: merging every `merge_every` episodes (the default), where a round
//! waits for its slowest agent, and every [`MERGE_STEPS`] steps (`merge_steps`), where the
//! agents of a round do equal work. The 2 agents merging by steps run once more on one
//! thread: the same work, bit for bit, so that their ratio is the speed-up of the threads
//! alone, apart from what a team does differently from one agent. Two single learners of the
//! seed run side by side and share nothing: what the machine's two cores give one learner's
//! work at all in that run.
//!
//! The counts take turns, run by run, so that a slow spell of a shared machine does not fall
//! on one of them, and every count is shown by its fastest run and by its median run. On a
//! shared machine one thread sometimes runs much faster than it usually does, two threads at
//! once hardly ever (the README's Performance section), so the fastest runs set one agent's
//! best against a team's usual; the medians set usual against usual.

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

/// One run timed: its agents, the steps between merges if by steps, whether it runs on one
/// thread rather than on every thread of the pool, and whether its agents are single
/// learners side by side that never merge.
#[derive(Debug, Clone, Copy)]
struct Timed {
    agents: usize,
    steps: Option<usize>,
    one_thread: bool,
    apart: bool,
}

const fn timed(agents: usize, steps: Option<usize>, one_thread: bool) -> Timed {
    Timed {
        agents,
        steps,
        one_thread,
        apart: false,
    }
}

/// The runs timed. One agent first: the baseline. Last, two single learners of the seed
/// side by side on two threads: what the machine's two cores give one learner's work when
/// nothing is shared.
const RUNS: [Timed; 7] = [
    timed(1, None, false),
    timed(2, None, false),
    timed(4, None, false),
    timed(2, Some(MERGE_STEPS), false),
    timed(4, Some(MERGE_STEPS), false),
    timed(2, Some(MERGE_STEPS), true),
    Timed {
        apart: true,
        ..timed(2, None, false)
    },
];

/// The `merge_steps` of the runs that merge by steps: Ray RLlib's default batch of 4000 steps
/// between two updates of the weights its workers share.
const MERGE_STEPS: usize = 4000;

/// Print the agents table.
pub fn agents(repeat: u32) -> Result<(), Diagnostics> {
    let threads = rayon::current_num_threads();
    let of = if repeat == 1 {
        "1 run".to_owned()
    } else {
        format!("{repeat} runs")
    };
    outln!(
        "\nagents: steps/s of learning, each seed's max_episodes in all (twice for the learners \
         apart), on {threads} threads; best and median of {of} each"
    )?;
    outln!(
        "{:<16} {:>6} {:>11} {:>7} {:>8} {:>8} {:>6} {:>8} {:>8} {:>10} {:>7} {:>8}",
        "seed",
        "agents",
        "merge",
        "threads",
        "episodes",
        "steps",
        "rules",
        "best s",
        "median s",
        "med st/s",
        "x best",
        "x median"
    )?;
    for (name, text) in SEEDS {
        let seed = friq::parse_str(name, text)?;
        let runs = interleaved(&seed, repeat)?;
        for (spec, count) in RUNS.iter().zip(&runs) {
            row(name, spec, count, &runs[0], threads)?;
        }
        summary(name, &runs, threads)?;
    }
    Ok(())
}

/// The lines under a seed's rows: what the threads gain the same team, and the team against
/// two single learners side by side, each as a ratio to one agent.
fn summary(name: &str, runs: &[Runs], threads: usize) -> Result<(), Diagnostics> {
    let (one, all) = (team(runs, true), team(runs, false));
    outln!(
        "{name}: 2 agents by {MERGE_STEPS} steps on {threads} threads are {:.2}x (best) and \
         {:.2}x (median) the same agents on 1 thread",
        one.best() / all.best(),
        one.median() / all.median()
    )?;
    let (apart, base) = (runs.last().expect("the runs apart"), runs[0].median_rate());
    outln!(
        "{name}: by medians, 2 agents by {MERGE_STEPS} steps reach {:.2}x one agent's steps/s \
         where 2 single learners side by side reach {:.2}x",
        all.median_rate() / base,
        apart.median_rate() / base
    )?;
    Ok(())
}

/// One row of the table: the `runs` of `spec`, against `base`, one agent's.
fn row(
    name: &str,
    spec: &Timed,
    runs: &Runs,
    base: &Runs,
    threads: usize,
) -> Result<(), Diagnostics> {
    let merge = match (spec.agents, spec.steps) {
        _ if spec.apart => "never".to_owned(),
        (1, _) => "-".to_owned(),
        (_, None) => "by episodes".to_owned(),
        (_, Some(s)) => format!("{s} steps"),
    };
    outln!(
        "{:<16} {:>6} {:>11} {:>7} {:>8} {:>8} {:>6} {:>8.4} {:>8.4} {:>10.0} {:>6.2}x {:>7.2}x",
        name,
        spec.agents,
        merge,
        if spec.one_thread {
            1
        } else {
            threads.min(spec.agents)
        },
        runs.episodes,
        runs.steps,
        runs.rules,
        runs.best(),
        runs.median(),
        runs.median_rate(),
        runs.best_rate() / base.best_rate(),
        runs.median_rate() / base.median_rate()
    )?;
    Ok(())
}

/// `repeat` runs of `seed` with each of [`RUNS`], taken in turn (1, 2, 4, 1, 2, 4, ...), so
/// that a slow spell of a shared machine slows every count alike; a run on one thread runs
/// in a pool of its own.
fn interleaved(seed: &RuleBase, repeat: u32) -> Result<Vec<Runs>, Diagnostics> {
    let seeds: Vec<RuleBase> = RUNS
        .iter()
        .map(|r| with_agents(seed, if r.apart { 1 } else { r.agents }, r.steps))
        .collect();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(|e| {
            friq::Error::new(friq::ErrorKind::Io, format!("cannot start a thread: {e}"))
        })?;
    let mut all: Vec<Option<Runs>> = vec![None; RUNS.len()];
    for _ in 0..repeat.max(1) {
        for ((slot, rb), timed) in all.iter_mut().zip(&seeds).zip(&RUNS) {
            let time = || run(rb, timed.apart);
            let (runs, took) = if timed.one_thread {
                one.install(time)?
            } else {
                time()?
            };
            slot.get_or_insert(runs).seconds.push(took);
        }
    }
    Ok(all
        .into_iter()
        .map(|r| r.expect("at least one run"))
        .collect())
}

/// One run of `rb`, or two side by side (`apart`): what it did and its seconds.
fn run(rb: &RuleBase, apart: bool) -> Result<(Runs, f64), Diagnostics> {
    let started = std::time::Instant::now();
    let train = || friq::unstable::learn::train(rb, Backend::Cached);
    let learned = if apart {
        let (a, b) = rayon::join(train, train);
        vec![a?, b?]
    } else {
        vec![train()?]
    };
    let took = started.elapsed().as_secs_f64();
    let runs = Runs {
        episodes: learned.iter().map(|(_, s)| s.episodes).sum(),
        steps: learned.iter().map(|(_, s)| s.steps).sum(),
        rules: learned[0].0.rules.len(),
        seconds: Vec::new(),
    };
    Ok((runs, took))
}

/// The runs of one count: what it did (the same every run; the rules of one learner) and
/// every run's seconds.
#[derive(Debug, Clone)]
struct Runs {
    episodes: usize,
    steps: usize,
    rules: usize,
    seconds: Vec<f64>,
}

impl Runs {
    /// The fastest run's seconds.
    fn best(&self) -> f64 {
        self.seconds.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Steps/s of the fastest run.
    fn best_rate(&self) -> f64 {
        self.steps as f64 / self.best()
    }

    /// Steps/s of the median run.
    fn median_rate(&self) -> f64 {
        self.steps as f64 / self.median()
    }

    /// The median run's seconds (the mean of the middle two of an even count).
    fn median(&self) -> f64 {
        let mut s = self.seconds.clone();
        s.sort_by(f64::total_cmp);
        let n = s.len();
        (s[(n - 1) / 2] + s[n / 2]) / 2.0
    }
}

/// The runs of the 2 agents merging by [`MERGE_STEPS`] steps, on one thread or on all.
fn team(runs: &[Runs], one_thread: bool) -> &Runs {
    RUNS.iter()
        .zip(runs)
        .find(|(r, _)| r.agents == 2 && r.steps == Some(MERGE_STEPS) && r.one_thread == one_thread)
        .map(|(_, runs)| runs)
        .expect("a team of 2 merging by steps on each thread count")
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
