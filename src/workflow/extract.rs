//! The whole job in one folder: train, reduce and report (`friq extract`).

use std::path::{Path, PathBuf};

use super::observer::{Observer, Phase};
use super::reduce::{Reduced, reduce_unwritten};
use super::report::{Logs, ReportFiles, ReportInputs, report_files, report_outputs};
use super::train::{Trained, train_to_file};
use super::{file_strategy, output};
use crate::error::{Diagnostics, Error};
use crate::evaluation::Evaluation;
use crate::model::{RuleBase, SettingName, SettingValue};
use crate::reduce::{ReduceConfig, Strategy};
use crate::report::{Stage, Templates, TextFormat};

/// How [`extract`] runs.
///
/// ```
/// use friq::report::{Templates, TextFormat};
/// use friq::workflow::ExtractPlan;
///
/// let templates = Templates::embedded();
/// let plan = ExtractPlan {
///     overrides: Vec::new(),
///     strategy: Some(friq::Strategy::MinQ),
///     format: TextFormat::Text,
///     templates: &templates,
/// };
/// # let _ = plan;
/// ```
#[derive(Clone)]
pub struct ExtractPlan<'a> {
    /// Settings applied to the seed before learning, in order (a later one wins); the learned
    /// rule-base keeps them for its reduction.
    pub overrides: Vec<(SettingName, SettingValue)>,
    /// The reduction strategy; `None` takes the file's ([`file_strategy`]).
    pub strategy: Option<Strategy>,
    /// `report.md` or `report.txt`.
    pub format: TextFormat,
    /// The templates of the report.
    pub templates: &'a Templates,
}

/// What [`extract`] wrote (see there for an example).
///
/// ```
/// use friq::report::{Templates, TextFormat};
/// use friq::workflow::{self, ExtractPlan, Silent};
///
/// let dir = tempfile::tempdir()?;
/// let seed = friq::load("rulebases/pong.frb".as_ref())?;
/// let templates = Templates::embedded();
/// let plan = ExtractPlan {
///     overrides: Vec::new(),
///     strategy: None,
///     format: TextFormat::Text,
///     templates: &templates,
/// };
/// let done = workflow::extract(&seed, &plan, dir.path(), &Silent)?;
/// assert!(done.trained.log_path.ends_with("learned.log.csv"));
/// assert_eq!(done.strategy, friq::Strategy::MinQ); // pong.frb's `reduction_strategy`
/// assert!(done.report.ends_with("report.txt"));
/// assert!(done.judged.is_some());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Extracted {
    /// `learned.frb` and its log.
    pub trained: Trained,
    /// The strategy used.
    pub strategy: Strategy,
    /// `reduced.frb` and its log.
    pub reduced: Reduced,
    /// The report's path.
    pub report: PathBuf,
    /// The evaluation behind the report's summary: `report_episodes` greedy episodes of the
    /// reduced rule-base from the file's seeded starts, with the environment's threshold and
    /// whether the mean reward meets it ([`Evaluation::threshold_verdict`]).
    pub judged: Option<Evaluation>,
}

/// The rule files and logs of an extract folder.
pub(super) const RUN_FILES: [&str; 4] = [
    "learned.frb",
    "learned.log.csv",
    "reduced.frb",
    "reduced.reduce.csv",
];

/// The files an extract of `seed` writes into its folder.
pub(super) fn files(seed: &RuleBase) -> Vec<String> {
    let mut names: Vec<String> = RUN_FILES.iter().map(|s| s.to_string()).collect();
    names.extend(report_files(Some(seed)));
    names
}

/// Learn from `seed`, reduce the result and report on it, all into `dir`: `learned.frb` with
/// `learned.log.csv`, `reduced.frb` with `reduced.reduce.csv`, and the report with its SVGs.
/// Files friq wrote there before (a previous run's) are removed once training succeeded, so
/// the folder holds one run; other files are left alone.
///
/// The files are written in two sets, each whole or not at all: the training pair when
/// training ends (what was learned is kept whatever follows), then the reduced pair with the
/// report. When the report cannot be made (its episodes fail), the reduced pair is written
/// alone and the error says so. No file of the folder may be an input (the seed, a template).
///
/// ```
/// use friq::report::{Templates, TextFormat};
/// use friq::workflow::{self, ExtractPlan, Silent};
///
/// let dir = tempfile::tempdir()?;
/// let seed = friq::load("rulebases/pong.frb".as_ref())?;
/// let templates = Templates::embedded();
/// let plan = ExtractPlan {
///     overrides: Vec::new(),
///     strategy: None, // the file's `reduction_strategy`
///     format: TextFormat::Markdown,
///     templates: &templates,
/// };
/// let done = workflow::extract(&seed, &plan, dir.path(), &Silent)?;
/// assert!(done.report.ends_with("report.md"));
/// assert!(done.reduced.rulebase.rules.len() <= done.trained.learned.rules.len());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// Those of [`super::train_to_file`], [`super::reduce_to_file`] and [`super::write_report`].
pub fn extract(
    seed: &RuleBase,
    plan: &ExtractPlan<'_>,
    dir: &Path,
    observer: &dyn Observer,
) -> Result<Extracted, Diagnostics> {
    output::prepare_folder(dir)?;
    let previous = previous_files(dir);
    // The files of this run and those of the previous one it removes, refused before the
    // work when one is an input.
    let mut names = files(seed);
    names.extend(previous.iter().cloned());
    crate::output::refuse_inputs(names.iter().map(|n| dir.join(n)))?;
    observer.phase(Phase::Train, &seed.name);
    let trained = train_to_file(seed, &plan.overrides, &dir.join(RUN_FILES[0]), observer)?;
    // Only now: a seed that cannot be trained leaves the previous run as it was.
    remove(dir, &previous)?;
    let learned = &trained.learned;
    let strategy = match plan.strategy {
        Some(s) => s,
        None => file_strategy(learned)?,
    };
    observer.phase(Phase::Reduce, strategy.name());
    let config = ReduceConfig::from_rulebase(learned)?;
    let (reduced, mut files) = reduce_unwritten(
        learned,
        strategy,
        &config,
        &dir.join(RUN_FILES[2]),
        observer,
    )?;
    observer.phase(Phase::Report, "usage, plots, tables and sentences");
    let stage = |name: &str, rules: usize| Stage {
        name: name.into(),
        rules,
    };
    let inputs = ReportInputs {
        rule_file: Some(dir.join(RUN_FILES[2])),
        training_log: Some(trained.log_path.clone()),
        reduction_log: Some(reduced.log_path.clone()),
        stages: vec![
            stage("seed", seed.rules.len()),
            stage("constructed", learned.rules.len()),
            stage("reduced", reduced.rulebase.rules.len()),
        ],
        usage: true,
        sessions: None,
    };
    let logs = Logs {
        training: Some((trained.log_path.clone(), trained.log.clone())),
        reduction: Some((
            reduced.log_path.clone(),
            crate::logs::ReductionLog::from_report(&reduced.report),
        )),
    };
    let report = report_outputs(
        &reduced.rulebase,
        dir,
        plan.format,
        plan.templates,
        &inputs,
        &logs,
    );
    let (report, judged) = match report {
        Ok(ReportFiles {
            files: report_files,
            path,
            judged,
        }) => {
            files.append(report_files);
            files.write()?;
            (path, judged)
        }
        Err(d) => {
            // Keep the reduction; say what is missing and how to make it.
            files.write()?;
            let note = format!(
                "`{}` and its log were written, the report was not (`friq report {} -o {}` makes it)",
                dir.join(RUN_FILES[2]).display(),
                dir.join(RUN_FILES[2]).display(),
                dir.display()
            );
            return Err(Diagnostics(
                d.0.into_iter()
                    .map(|e| e.note(None, note.clone()))
                    .collect(),
            ));
        }
    };
    Ok(Extracted {
        trained,
        strategy,
        reduced,
        report,
        judged,
    })
}

/// What a previous extract wrote into `dir` besides the training pair (which training
/// replaces): the reduced pair and the report files of its reduced rule-base (the partition
/// plots are named after its dimensions).
fn previous_files(dir: &Path) -> Vec<String> {
    // A look at the previous run, not an input: this run replaces it.
    let path = dir.join(RUN_FILES[2]);
    let previous = crate::input::read_unnoted(&path, crate::input::Kind::Document)
        .ok()
        .and_then(|text| crate::check::parse_str(&path.display().to_string(), &text).ok());
    let mut names: Vec<String> = RUN_FILES[2..].iter().map(|s| s.to_string()).collect();
    names.extend(report_files(previous.as_ref()));
    names
}

/// Remove those of `names` that are files in `dir`; none may be an input.
#[allow(clippy::disallowed_methods)] // a previous run's files, checked against the inputs
fn remove(dir: &Path, names: &[String]) -> Result<(), Error> {
    let paths: Vec<PathBuf> = names.iter().map(|n| dir.join(n)).collect();
    crate::output::refuse_inputs(&paths)?;
    for path in paths {
        if path.is_file() {
            std::fs::remove_file(&path).map_err(|e| Error::io(&path, "remove", e))?;
        }
    }
    Ok(())
}
