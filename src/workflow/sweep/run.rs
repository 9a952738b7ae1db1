//! One run of a sweep: `train` or `extract` into the run's folder, then its judgement, with
//! the CPU seconds it took.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::plan::{SweepPlan, SweepRun};
use crate::error::{Diagnostics, Error};
use crate::evaluation::Evaluation;
use crate::model::{RuleBase, SettingValue};
use crate::report::{Templates, TextFormat};
use crate::workflow::extract::{ExtractPlan, extract};
use crate::workflow::observer::Observer;
use crate::workflow::runner::Runner;
use crate::workflow::train::train_to_file;

/// The rule file a `train` run writes into its folder (with `learned.log.csv`), as `extract`
/// names it.
pub const LEARNED: &str = "learned.frb";

/// What one finished run of a sweep achieved (a line of `summary.json`'s `runs`).
///
/// ```
/// use friq::model::{SettingName, SettingValue};
/// use friq::workflow::{RunEnd, Silent, SweepPlan};
///
/// let dir = tempfile::tempdir()?;
/// let seed = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// let plan = SweepPlan::new(
///     5..=5,
///     vec![(SettingName::MaxEpisodes, vec![SettingValue::Number(2.0)])],
///     false,
/// )?;
/// let run = &plan.runs()[0];
/// let templates = friq::report::Templates::embedded();
/// let style = friq::workflow::RunStyle {
///     format: friq::report::TextFormat::Text,
///     templates: &templates,
/// };
/// let RunEnd::Finished(record) =
///     friq::workflow::run_one(&seed, &plan, run, dir.path(), style, 1, &Silent)?
/// else {
///     panic!("not interrupted");
/// };
/// assert_eq!(
///     (record.name.as_str(), record.seed, record.episodes),
///     ("seed-5", 5, 2)
/// );
/// assert_eq!(record.judged_episodes, 1); // mountain car starts in one state
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// The run's folder name.
    pub name: String,
    /// The training seed.
    pub seed: u64,
    /// The sweep's settings for this run, by name.
    pub settings: indexmap::IndexMap<String, serde_json::Value>,
    /// Construction episodes run.
    pub episodes: usize,
    /// Whether the stop test held.
    pub stop_test_held: bool,
    /// Rules of the learned rule-base.
    pub rules_learned: usize,
    /// Rules of the reduced rule-base (extract runs only).
    pub rules_reduced: Option<usize>,
    /// The judged rule-base's episodes from the judging starts.
    pub judged_episodes: usize,
    /// How many of them succeeded.
    pub successes: usize,
    /// `successes / judged_episodes`.
    pub success_rate: f64,
    /// Its 95% Wilson interval, `[low, high]`.
    pub success_interval: [f64; 2],
    /// The mean reward of the judged episodes.
    pub mean_reward: f64,
    /// CPU seconds of friq's threads for the run (none where the platform does not tell);
    /// an environment process's own time is not included.
    pub cpu_seconds: Option<f64>,
    /// The threshold on the mean reward the environment declares, if any.
    pub reward_threshold: Option<f64>,
    /// Whether the run meets the task's threshold ([`meets_threshold`]).
    pub meets_threshold: bool,
    /// What the run was made from (the seed file, its settings, the plan's judging): a
    /// resumed sweep reruns a run whose key changed.
    pub key: String,
}

/// How a run's result is judged: `report_episodes` greedy episodes (one from a fixed start)
/// from the starts of `seed`, as the report's success rate is counted.
///
/// ```
/// let rb = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// let judged = friq::workflow::judge(&rb, friq::workflow::JUDGE_SEED)?;
/// assert_eq!(judged.episodes, 1); // a fixed start: one episode says it all
/// assert_eq!(judged.seed, friq::workflow::JUDGE_SEED);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// A rule-base that cannot run, or an environment that failed.
pub fn judge(rb: &RuleBase, seed: u64) -> Result<Evaluation, Diagnostics> {
    Runner::new().judge_result(rb, seed)
}

/// Whether a judged run meets its task's threshold (the one place that decides it): the mean
/// reward meets the threshold the environment declares ([`Evaluation::solved`]), or, where it
/// declares none, every judged start succeeds (a reward above `success_above` in each).
///
/// ```
/// use friq::workflow::{EvaluateOptions, meets_threshold};
///
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let judged = friq::workflow::evaluate(&rb, &EvaluateOptions::new(1)?)?;
/// assert_eq!(judged.solved, None); // cart-pole declares no threshold ...
/// assert!(meets_threshold(&judged)); // ... and its one start succeeds
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn meets_threshold(judged: &Evaluation) -> bool {
    judged.solved.unwrap_or(judged.successes == judged.episodes)
}

/// How the runs of a sweep write their reports (extract runs).
///
/// ```
/// use friq::report::{Templates, TextFormat};
/// use friq::workflow::RunStyle;
///
/// let templates = Templates::embedded();
/// let style = RunStyle {
///     format: TextFormat::Markdown,
///     templates: &templates,
/// };
/// assert_eq!(style.format, TextFormat::Markdown);
/// ```
#[derive(Clone, Copy)]
pub struct RunStyle<'a> {
    /// `report.md` or `report.txt`.
    pub format: TextFormat,
    /// The report's templates.
    pub templates: &'a Templates,
}

/// What [`run_one`] ended with: a finished run, or one the observer stopped (its folder holds
/// what was done, and it is no finished run).
///
/// ```
/// use friq::workflow::{Observer, RunEnd, SweepPlan};
///
/// /// Stops before any work.
/// struct Stop;
/// impl Observer for Stop {
///     fn stop_requested(&self) -> bool {
///         true
///     }
/// }
///
/// let dir = tempfile::tempdir()?;
/// let seed = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// let plan = SweepPlan::new(1..=1, Vec::new(), false)?;
/// let templates = friq::report::Templates::embedded();
/// let style = friq::workflow::RunStyle {
///     format: friq::report::TextFormat::Text,
///     templates: &templates,
/// };
/// let end =
///     friq::workflow::run_one(&seed, &plan, &plan.runs()[0], dir.path(), style, 1, &Stop)?;
/// assert_eq!(end, RunEnd::Interrupted);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum RunEnd {
    /// The run finished and was judged.
    Finished(Box<RunRecord>),
    /// The observer stopped it.
    Interrupted,
}

/// Run `run` of `plan` from `seed` into `dir/NAME/`: the files `friq train --seed S --set
/// NAME=V... -o dir/NAME/learned.frb` writes (or `friq extract ... -o dir/NAME` with
/// `plan.extract()`), byte for byte, then the judgement of the result (the reduced rule-base
/// of an extract) on the plan's judging starts. The CPU seconds count every thread of the run:
/// it runs on a pool of `threads` threads of its own. A library caller (the Python package)
/// runs a sweep's runs one by one with this, then [`super::summarize`].
///
/// ```
/// use friq::workflow::{RunEnd, Silent, SweepPlan};
///
/// let dir = tempfile::tempdir()?;
/// let text = std::fs::read_to_string("rulebases/mountaincar.frb")?;
/// let seed = friq::parse_str(
///     "mc.frb",
///     &text.replace("max_episodes = 1000", "max_episodes = 2"),
/// )?;
/// let plan = SweepPlan::new(1..=1, Vec::new(), false)?;
/// let templates = friq::report::Templates::embedded();
/// let style = friq::workflow::RunStyle {
///     format: friq::report::TextFormat::Text,
///     templates: &templates,
/// };
/// let end =
///     friq::workflow::run_one(&seed, &plan, &plan.runs()[0], dir.path(), style, 1, &Silent)?;
/// assert!(matches!(end, RunEnd::Finished(_)));
/// assert!(dir.path().join("seed-1/learned.frb").is_file());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// Those of `train_to_file`, `extract` and [`judge`].
pub fn run_one(
    seed: &RuleBase,
    plan: &SweepPlan,
    run: &SweepRun,
    dir: &Path,
    style: RunStyle<'_>,
    threads: usize,
    observer: &dyn Observer,
) -> Result<RunEnd, Diagnostics> {
    let folder = dir.join(&run.name);
    let (ended, cpu) = measured(
        threads,
        || -> Result<Option<(Done, Evaluation)>, Diagnostics> {
            let done = if plan.extract() {
                extract_run(seed, run, &folder, style, observer)?
            } else {
                train_run(seed, run, &folder, observer)?
            };
            let Some(done) = done else { return Ok(None) };
            let judged = judge(&done.judged, plan.judge_seed())?;
            Ok(Some((done, judged)))
        },
    );
    let Some((done, judged)) = ended? else {
        return Ok(RunEnd::Interrupted);
    };
    Ok(RunEnd::Finished(Box::new(RunRecord {
        name: run.name.clone(),
        seed: run.seed,
        settings: run
            .settings
            .iter()
            .map(|(n, v)| (n.to_string(), json_value(v)))
            .collect(),
        episodes: done.episodes,
        stop_test_held: done.stop_test_held,
        rules_learned: done.rules_learned,
        rules_reduced: done.rules_reduced,
        judged_episodes: judged.episodes,
        successes: judged.successes,
        success_rate: judged.success_rate,
        success_interval: judged.success_interval,
        mean_reward: judged.reward.mean,
        cpu_seconds: cpu,
        reward_threshold: judged.reward_threshold,
        meets_threshold: meets_threshold(&judged),
        key: run_key(seed, plan, run),
    })))
}

/// What a run did, before its judgement.
struct Done {
    episodes: usize,
    stop_test_held: bool,
    rules_learned: usize,
    rules_reduced: Option<usize>,
    /// The rule-base to judge: the learned one, or the reduced one of an extract.
    judged: RuleBase,
}

fn train_run(
    seed: &RuleBase,
    run: &SweepRun,
    folder: &Path,
    observer: &dyn Observer,
) -> Result<Option<Done>, Diagnostics> {
    let trained = train_to_file(seed, &run.overrides(), &folder.join(LEARNED), observer)?;
    if trained.summary.interrupted {
        return Ok(None);
    }
    Ok(Some(Done {
        episodes: trained.summary.episodes,
        stop_test_held: trained.summary.stop_met,
        rules_learned: trained.learned.rules.len(),
        rules_reduced: None,
        judged: trained.learned,
    }))
}

fn extract_run(
    seed: &RuleBase,
    run: &SweepRun,
    folder: &Path,
    style: RunStyle<'_>,
    observer: &dyn Observer,
) -> Result<Option<Done>, Diagnostics> {
    let extract_plan = ExtractPlan {
        overrides: run.overrides(),
        strategy: None,
        format: style.format,
        templates: style.templates,
    };
    let done = extract(seed, &extract_plan, folder, observer)?;
    if done.trained.summary.interrupted || done.reduced.report.stopped() {
        return Ok(None);
    }
    Ok(Some(Done {
        episodes: done.trained.summary.episodes,
        stop_test_held: done.trained.summary.stop_met,
        rules_learned: done.trained.learned.rules.len(),
        rules_reduced: Some(done.reduced.rulebase.rules.len()),
        judged: done.reduced.rulebase,
    }))
}

/// A setting's value in JSON: a number as a number, a word as a string.
fn json_value(v: &SettingValue) -> serde_json::Value {
    match v {
        // Whole numbers as JSON integers (exact up to 2^53), `inf` as its word.
        SettingValue::Number(x) if x.fract() == 0.0 && x.abs() <= 9_007_199_254_740_992.0 => {
            (*x as i64).into()
        }
        SettingValue::Number(x) => serde_json::Number::from_f64(*x)
            .map_or_else(|| v.to_string().into(), serde_json::Value::Number),
        SettingValue::Word(w) => w.clone().into(),
    }
}

/// What a run is made from, as a digest (64-bit FNV-1a, hex): the seed rule-base as printed,
/// the run's settings, and whether and how it is judged.
pub(super) fn run_key(seed: &RuleBase, plan: &SweepPlan, run: &SweepRun) -> String {
    let mut text = crate::language::print(seed);
    for (name, value) in run.overrides() {
        text.push_str(&format!("\n{name} = {value}"));
    }
    text.push_str(&format!(
        "\nextract {}, judged from {}",
        plan.extract(),
        plan.judge_seed()
    ));
    let hash = text.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    format!("{hash:016x}")
}

/// `f()` on a rayon pool of `threads` threads of its own, with the CPU seconds of those
/// threads (where the platform tells them; none when the pool cannot be built, and `f` runs
/// on the caller's pool).
fn measured<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> (T, Option<f64>) {
    let Ok(pool) = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .thread_name(|i| format!("friq-sweep-{i}"))
        .build()
    else {
        return (f(), None);
    };
    let out = pool.install(f);
    let cpu = pool.broadcast(|_| thread_cpu_seconds()).into_iter().sum();
    (out, cpu)
}

/// The CPU seconds of the calling thread.
#[cfg(unix)]
fn thread_cpu_seconds() -> Option<f64> {
    let t = rustix::time::clock_gettime(rustix::time::ClockId::ThreadCPUTime);
    Some(t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9)
}

/// The CPU seconds of the calling thread: not known here.
#[cfg(not(unix))]
fn thread_cpu_seconds() -> Option<f64> {
    None
}

/// Read the record of a finished run, if it is there and whole. Not through `crate::input`: the
/// sweep's own bookkeeping, which a resumed run replaces, is no input of the sweep.
#[allow(clippy::disallowed_methods)]
pub(super) fn read_record(path: &Path) -> Option<RunRecord> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}

/// Write the record of a finished run atomically.
pub(super) fn write_record(path: &Path, record: &RunRecord) -> Result<(), Error> {
    let text = serde_json::to_string_pretty(record).expect("a record serialises") + "\n";
    crate::output::write_atomic(path, text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluation::Stats;

    fn judged(successes: usize, mean: f64, threshold: Option<f64>) -> Evaluation {
        let stats = |v| Stats {
            mean: v,
            min: v,
            max: v,
        };
        Evaluation {
            rulebase: "r".into(),
            environment: "e".into(),
            seed: 1,
            max_steps: 10,
            episodes: 4,
            successes,
            success_rate: successes as f64 / 4.0,
            success_interval: [0.0, 1.0],
            steps: stats(10.0),
            reward: stats(mean),
            worst: Vec::new(),
            fixed_start: false,
            reward_threshold: threshold,
            solved: threshold.map(|t| mean >= t),
        }
    }

    #[test]
    fn the_threshold_is_the_environment_s_where_it_declares_one() {
        // Every start succeeds but the mean misses the task's bar, and the other way round.
        assert!(!meets_threshold(&judged(4, -133.8, Some(-110.0))));
        assert!(meets_threshold(&judged(3, 480.0, Some(475.0))));
        // Without a threshold: every judged start must succeed.
        assert!(meets_threshold(&judged(4, 1.0, None)));
        assert!(!meets_threshold(&judged(3, 1.0, None)));
    }
}
