//! A sweep (`friq sweep`): every combination of training seeds and setting values, each run a
//! `train` or an `extract` into a folder of its own, run in parallel, then a summary.
//!
//! ```text
//! DIR/seed-S[-NAME-V...]/   the files `friq train` (learned.frb, learned.log.csv) or
//!                           `friq extract` writes for that run, byte for byte
//! DIR/.sweep/NAME.json      the figures of each finished run (what `--resume` keeps)
//! DIR/summary.md|json|svg   the runs, and across them each figure's mean, median, min, max
//!                           and the share of runs that meet the task's threshold
//! ```
//!
//! Each run's result (the reduced rule-base of an extract) is judged on the same starts, from
//! the plan's judging seed ([`judge`]). The runs are independent: each runs on a rayon pool of
//! its own, so its bytes do not depend on the others or on the thread count, and its CPU
//! seconds are its own. A front end that runs the runs elsewhere (the Python package, a
//! cluster) calls [`run_one`] for each of [`SweepPlan::runs`] and then [`summarize`] and
//! [`write_summary`].

mod plan;
mod run;
mod summary;

use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

pub use plan::{JUDGE_SEED, MAX_RUNS, SweepPlan, SweepRun};
pub use run::{LEARNED, RunEnd, RunRecord, RunStyle, judge, meets_threshold, run_one};
pub use summary::{Across, Judging, Spread, Summary, Unfinished, summarize, write_summary};

use super::observer::Observer;
use super::output;
use crate::error::{Diagnostics, Error};
use crate::learn::{self, Problem};
use crate::model::RuleBase;

/// The folder of a sweep's records of finished runs, inside the sweep's folder.
pub const RECORDS: &str = ".sweep";

/// How a sweep runs.
///
/// ```
/// use friq::workflow::SweepOptions;
///
/// let options = SweepOptions {
///     jobs: 2,
///     resume: true,
/// }; // `friq sweep --jobs 2 --resume`
/// assert!(options.resume);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SweepOptions {
    /// Runs at a time (at least 1); each gets an equal share of rayon's threads.
    pub jobs: usize,
    /// Keep the finished runs of an earlier sweep into the same folder (those whose record
    /// is there and was made from the same seed, settings and judging) and run the others.
    pub resume: bool,
}

/// What [`sweep`] did.
///
/// ```
/// use friq::model::{SettingName, SettingValue};
/// use friq::workflow::{RunStyle, Silent, SweepOptions, SweepPlan};
///
/// let dir = tempfile::tempdir()?;
/// let seed = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// let plan = SweepPlan::new(
///     1..=2,
///     vec![(SettingName::MaxEpisodes, vec![SettingValue::Number(2.0)])],
///     false,
/// )?;
/// let templates = friq::report::Templates::embedded();
/// let style = RunStyle {
///     format: friq::report::TextFormat::Text,
///     templates: &templates,
/// };
/// let options = SweepOptions {
///     jobs: 1,
///     resume: false,
/// };
/// let swept = friq::workflow::sweep(&seed, &plan, dir.path(), style, options, &Silent)?;
/// assert_eq!(
///     (swept.resumed, swept.failed(), swept.interrupted),
///     (0, 0, false)
/// );
/// let again = friq::workflow::sweep(
///     &seed,
///     &plan,
///     dir.path(),
///     style,
///     SweepOptions {
///         resume: true,
///         ..options
///     },
///     &Silent,
/// )?;
/// assert_eq!(again.resumed, 2); // both runs kept
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Swept {
    /// The summary, as written.
    pub summary: Summary,
    /// Runs kept from an earlier sweep (`--resume`).
    pub resumed: usize,
    /// Whether the observer stopped the sweep.
    pub interrupted: bool,
}

impl Swept {
    /// Runs that failed (an error, not an interruption).
    pub fn failed(&self) -> usize {
        self.summary
            .unfinished
            .iter()
            .filter(|u| !u.reason.starts_with(INTERRUPTED))
            .count()
    }
}

/// What an unfinished run's reason starts with when the sweep was interrupted.
const INTERRUPTED: &str = "interrupted";

/// A run's state while the sweep runs.
#[allow(clippy::large_enum_variant)] // one per run of a sweep
enum Slot {
    Pending,
    Done(RunRecord),
    Failed(String),
    Interrupted,
}

/// Run every run of `plan` from `seed` into `dir` (see the module documentation), then write
/// the summary. When `observer` asks to stop, the runs in progress stop as `train` and
/// `extract` stop (their folders hold what was done), no new run starts, and the summary of
/// the finished runs is written.
///
/// ```
/// use friq::model::{SettingName, SettingValue};
/// use friq::workflow::{RunStyle, Silent, SweepOptions, SweepPlan};
///
/// let dir = tempfile::tempdir()?;
/// let seed = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// // Two training seeds × two learning rates, two episodes each.
/// let axes = vec![
///     (
///         SettingName::Alpha,
///         vec![SettingValue::Number(0.3), SettingValue::Number(0.5)],
///     ),
///     (SettingName::MaxEpisodes, vec![SettingValue::Number(2.0)]),
/// ];
/// let plan = SweepPlan::new(1..=2, axes, false)?;
/// let templates = friq::report::Templates::embedded();
/// let style = RunStyle {
///     format: friq::report::TextFormat::Text,
///     templates: &templates,
/// };
/// let swept = friq::workflow::sweep(
///     &seed,
///     &plan,
///     dir.path(),
///     style,
///     SweepOptions {
///         jobs: 2,
///         resume: false,
///     },
///     &Silent,
/// )?;
/// assert_eq!(swept.summary.runs.len(), 4);
/// assert!(dir.path().join("summary.md").is_file());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// A combination of settings the seed cannot run with (checked for every run before any
/// starts), a folder that cannot be written, or the summary. A run that fails is no error of
/// the sweep: the summary lists it, and the other runs go on.
pub fn sweep(
    seed: &RuleBase,
    plan: &SweepPlan,
    dir: &Path,
    style: RunStyle<'_>,
    options: SweepOptions,
    observer: &dyn Observer,
) -> Result<Swept, Diagnostics> {
    let runs = plan.runs();
    check_runs(seed, plan, &runs)?;
    refuse_inputs(seed, plan, &runs, dir)?;
    output::prepare_folder(dir)?;
    output::prepare_folder(&dir.join(RECORDS))?;
    let record = |run: &SweepRun| dir.join(RECORDS).join(format!("{}.json", run.name));
    let mut resumed = 0;
    let slots: Vec<Mutex<Slot>> = runs
        .iter()
        .map(|run| {
            let kept = run::read_record(&record(run)).filter(|r| {
                options.resume
                    && r.key == run::run_key(seed, plan, run)
                    && dir.join(&run.name).is_dir()
            });
            Mutex::new(match kept {
                Some(r) => {
                    resumed += 1;
                    observer.run_finished(&r, true);
                    Slot::Done(r)
                }
                None => Slot::Pending,
            })
        })
        .collect();
    let pending: Vec<usize> = (0..runs.len())
        .filter(|&i| matches!(*lock(&slots[i]), Slot::Pending))
        .collect();
    let jobs = options.jobs.clamp(1, pending.len().max(1));
    let threads = (rayon::current_num_threads() / jobs).max(1);
    let next = AtomicUsize::new(0);
    let quiet = StopOnly(observer);
    let work = || {
        while !observer.stop_requested() {
            let Some(&i) = pending.get(next.fetch_add(1, Ordering::SeqCst)) else {
                break;
            };
            let run = &runs[i];
            // A record left for this run would outlive a rerun that is interrupted.
            #[allow(clippy::disallowed_methods)] // the sweep's own bookkeeping, no output
            let _ = std::fs::remove_file(record(run));
            let slot = match run_one(seed, plan, run, dir, style, threads, &quiet) {
                Ok(RunEnd::Finished(r)) => match run::write_record(&record(run), &r) {
                    Ok(()) => {
                        observer.run_finished(&r, false);
                        Slot::Done(*r)
                    }
                    Err(e) => Slot::Failed(e.to_string()),
                },
                Ok(RunEnd::Interrupted) => Slot::Interrupted,
                Err(d) => Slot::Failed(d.to_string()),
            };
            *lock(&slots[i]) = slot;
        }
    };
    std::thread::scope(|s| {
        for _ in 1..jobs {
            s.spawn(work);
        }
        work();
    });
    let (mut done, mut unfinished) = (Vec::new(), Vec::new());
    for (run, slot) in runs.iter().zip(slots) {
        let reason = match slot.into_inner().unwrap_or_else(|e| e.into_inner()) {
            Slot::Done(r) => {
                done.push(r);
                continue;
            }
            Slot::Failed(e) => e,
            Slot::Interrupted => format!("{INTERRUPTED}: its folder holds what was done"),
            Slot::Pending => format!("{INTERRUPTED} before it started"),
        };
        unfinished.push(Unfinished {
            name: run.name.clone(),
            reason,
        });
    }
    let summary = summarize(&seed.name, plan, done, unfinished);
    write_summary(&summary, dir)?;
    Ok(Swept {
        summary,
        resumed,
        interrupted: observer.stop_requested(),
    })
}

/// Every file the sweep writes, refused before any run starts when one is an input (a
/// previous sweep's rule-base given as the seed of one into the same folder, say).
fn refuse_inputs(
    seed: &RuleBase,
    plan: &SweepPlan,
    runs: &[SweepRun],
    dir: &Path,
) -> Result<(), Error> {
    let per_run = match plan.extract() {
        true => super::extract::files(seed),
        false => vec![
            LEARNED.to_owned(),
            crate::logs::training_log_path(LEARNED.as_ref())
                .display()
                .to_string(),
        ],
    };
    let in_runs = runs
        .iter()
        .flat_map(|r| per_run.iter().map(move |n| dir.join(&r.name).join(n)));
    let summary = summary::SUMMARY_FILES.iter().map(|n| dir.join(n));
    crate::output::refuse_inputs(in_runs.chain(summary))
}

fn lock(slot: &Mutex<Slot>) -> std::sync::MutexGuard<'_, Slot> {
    slot.lock().unwrap_or_else(|e| e.into_inner())
}

/// Every run's settings checked as its training and reduction will check them, so that a
/// sweep does not fail run by run for a setting. Each combination once (the seed does not
/// change what is checked).
fn check_runs(seed: &RuleBase, plan: &SweepPlan, runs: &[SweepRun]) -> Result<(), Diagnostics> {
    let mut checked = Vec::new();
    for run in runs {
        if checked.contains(&run.settings) {
            continue;
        }
        let mut rb = seed.clone();
        learn::apply_overrides(&mut rb.settings, &run.overrides());
        let named = |d: Diagnostics| {
            Diagnostics(
                d.0.into_iter()
                    .map(|e| e.note(None, format!("in run `{}` of the sweep", run.name)))
                    .collect(),
            )
        };
        Problem::new(&rb).map_err(named)?;
        if plan.extract() {
            let check = || -> Result<(), Error> {
                super::file_strategy(&rb)?;
                crate::reduce::ReduceConfig::from_rulebase(&rb)?;
                Ok(())
            };
            check().map_err(|e| named(e.into()))?;
        }
        checked.push(run.settings.clone());
    }
    Ok(())
}

/// The observer the runs of a sweep see: they stop when the sweep's stops, and show nothing
/// (runs in parallel would draw over each other).
struct StopOnly<'a>(&'a dyn Observer);

impl Observer for StopOnly<'_> {
    fn stop_requested(&self) -> bool {
        self.0.stop_requested()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{SettingName, SettingValue};
    use crate::workflow::Silent;

    /// Stops the sweep once `after` runs have finished.
    struct StopAfter {
        after: usize,
        finished: AtomicUsize,
    }

    impl Observer for StopAfter {
        fn run_finished(&self, _run: &RunRecord, _resumed: bool) {
            self.finished.fetch_add(1, Ordering::SeqCst);
        }

        fn stop_requested(&self) -> bool {
            self.finished.load(Ordering::SeqCst) >= self.after
        }
    }

    #[test]
    fn an_interrupted_sweep_keeps_its_finished_runs_and_resume_runs_the_rest() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("rulebases/cartpole-robust.frb");
        let seed = crate::check::load(&path).unwrap();
        let n = |v: f64| vec![SettingValue::Number(v)];
        let plan = SweepPlan::new(
            1..=3,
            vec![
                (SettingName::MaxEpisodes, n(4.0)),
                (SettingName::ReportEpisodes, n(3.0)),
            ],
            false,
        )
        .unwrap();
        let dir = tempfile::tempdir().unwrap();
        let templates = crate::report::Templates::embedded();
        let style = RunStyle {
            format: crate::report::TextFormat::Markdown,
            templates: &templates,
        };
        let one = SweepOptions {
            jobs: 1,
            resume: true,
        };
        let stop = StopAfter {
            after: 1,
            finished: AtomicUsize::new(0),
        };
        let first = sweep(&seed, &plan, dir.path(), style, one, &stop).unwrap();
        assert!(first.interrupted);
        assert_eq!(first.summary.runs.len(), 1);
        let reasons: Vec<&str> = first
            .summary
            .unfinished
            .iter()
            .map(|u| u.reason.as_str())
            .collect();
        assert_eq!(reasons, ["interrupted before it started"; 2]);
        assert_eq!(first.failed(), 0);
        let json = std::fs::read_to_string(dir.path().join("summary.json")).unwrap();
        assert!(json.contains("\"planned\": 3"), "{json}");
        let rest = sweep(&seed, &plan, dir.path(), style, one, &Silent).unwrap();
        assert_eq!((rest.resumed, rest.summary.runs.len()), (1, 3));
        assert_eq!(rest.summary.runs[0], first.summary.runs[0]);
        assert!(rest.summary.unfinished.is_empty() && !rest.interrupted);
        // Another judging seed is another sweep: nothing is kept.
        let other = plan.judged_from(7).unwrap();
        let again = sweep(&seed, &other, dir.path(), style, one, &Silent).unwrap();
        assert_eq!(again.resumed, 0);
    }
}
