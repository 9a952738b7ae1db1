//! A report folder: `report.md` (or `report.txt`) with the SVGs it shows, for `friq report`
//! and `friq extract`.

use std::path::{Path, PathBuf};

use super::Runner;
use super::{output, provenance};
use crate::env::SessionFactory;
use crate::error::Diagnostics;
use crate::evaluation::{EvaluateOptions, Evaluation};
use crate::learn::Problem;
use crate::logs::{ReductionLog, TrainingLog};
use crate::model::{RuleBase, SettingName};
use crate::output::Outputs;
use crate::plot::CurveMarks;
use crate::report::{
    GreedyRun, LearningContext, OutcomeContext, ReductionContext, ReportContext, Stage, StopTest,
    SuccessRate, SurfaceContext, Templates, TextFormat, UsageContext, choose_surface,
};
use crate::{plot, usage};

use crate::plot::{LEARNING_FILE, REDUCTION_FILE, SURFACE_FILE as SURFACE};

/// What goes into a report besides the rule-base.
///
/// ```
/// use friq::workflow::ReportInputs;
///
/// // The logs beside a rule file, and the episodes the report runs.
/// let inputs = ReportInputs {
///     rule_file: Some("out/learned.frb".into()),
///     training_log: Some(friq::logs::training_log_path("out/learned.frb".as_ref())),
///     usage: true,
///     ..ReportInputs::default()
/// };
/// # let _ = inputs;
/// ```
#[derive(Clone, Default)]
pub struct ReportInputs {
    /// The rule file reported on: the logs are checked against its provenance (a log of
    /// another run is refused) and errors name it.
    pub rule_file: Option<PathBuf>,
    /// The construction log, drawn as the learning curve.
    pub training_log: Option<PathBuf>,
    /// The reduction log, drawn as the reduction history.
    pub reduction_log: Option<PathBuf>,
    /// Rule counts of the run's stages (seed, constructed, reduced), if known.
    pub stages: Vec<Stage>,
    /// Run the rule-base (needs an environment): rule usage in the greedy run, the policy
    /// surface over the dimensions that usage picks, and the success rate over
    /// `report_episodes` seeded starts.
    pub usage: bool,
    /// Sessions of an environment outside friq's registry (a Python object) to run the
    /// rule-base in instead of the file's environment ([`Runner::sessions`]).
    pub sessions: Option<SessionFactory>,
}

impl std::fmt::Debug for ReportInputs {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ReportInputs")
            .field("rule_file", &self.rule_file)
            .field("training_log", &self.training_log)
            .field("reduction_log", &self.reduction_log)
            .field("stages", &self.stages)
            .field("usage", &self.usage)
            .field("sessions", &self.sessions.is_some())
            .finish()
    }
}

/// The report file's name in its folder.
pub(super) fn report_name(format: TextFormat) -> &'static str {
    match format {
        TextFormat::Markdown => "report.md",
        TextFormat::Text => "report.txt",
    }
}

/// Write the report of `rb` into `dir` (created if needed); returns the report's path.
/// Every SVG the report refers to is written with it, as one set.
///
/// ```
/// use friq::report::{Templates, TextFormat};
/// use friq::workflow::{ReportInputs, write_report};
///
/// let dir = tempfile::tempdir()?;
/// let rb = friq::load("rulebases/pong.frb".as_ref())?;
/// let inputs = ReportInputs { usage: true, ..ReportInputs::default() };
/// let report = write_report(&rb, dir.path(), TextFormat::Text, &Templates::embedded(), &inputs)?;
/// assert!(std::fs::read_to_string(&report)?.contains("pong"));
/// assert!(dir.path().join("surface.svg").is_file());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// A log that cannot be read or does not belong to the rule file, a template or plot error,
/// or a folder that cannot be written. Nothing is written then: everything is made in memory
/// first and the files replace the old ones together or not at all
/// ([`crate::output::Outputs`]).
pub fn write_report(
    rb: &RuleBase,
    dir: &Path,
    format: TextFormat,
    templates: &Templates,
    inputs: &ReportInputs,
) -> Result<PathBuf, Diagnostics> {
    let logs = Logs {
        training: inputs
            .training_log
            .as_deref()
            .map(|p| TrainingLog::read(p).map(|l| (p.to_path_buf(), l)))
            .transpose()?,
        reduction: inputs
            .reduction_log
            .as_deref()
            .map(|p| ReductionLog::read(p).map(|l| (p.to_path_buf(), l)))
            .transpose()?,
    };
    let report = report_outputs(rb, dir, format, templates, inputs, &logs)?;
    report.files.write()?;
    Ok(report.path)
}

/// The logs a report draws, with their paths; `extract` hands over those it holds.
#[derive(Debug, Default)]
pub(super) struct Logs {
    /// The construction log.
    pub training: Option<(PathBuf, TrainingLog)>,
    /// The reduction log.
    pub reduction: Option<(PathBuf, ReductionLog)>,
}

/// A report made in memory ([`report_outputs`]).
#[derive(Debug)]
pub(super) struct ReportFiles {
    /// The partition plots, the learning curve, the reduction history, the surface, then
    /// the report.
    pub files: Outputs,
    /// The report's path.
    pub path: PathBuf,
    /// The evaluation behind the summary's success rate (when `inputs.usage` ran the
    /// rule-base), so that a caller can state the same verdict.
    pub judged: Option<Evaluation>,
}

/// The files of the report of `rb` in `dir`, made in memory. `inputs`' log paths are not
/// read: `logs` holds them.
///
/// # Errors
/// As [`write_report`], but nothing is written.
pub(super) fn report_outputs(
    rb: &RuleBase,
    dir: &Path,
    format: TextFormat,
    templates: &Templates,
    inputs: &ReportInputs,
    logs: &Logs,
) -> Result<ReportFiles, Diagnostics> {
    let mut judged = None;
    let mut ctx = ReportContext::new(rb);
    let names = plot::file_names(rb);
    let mut files = Outputs::new();
    for (i, name) in names.iter().enumerate() {
        files.add(dir.join(name), plot::partition(rb, i)?);
    }
    ctx.set_partition_plots(&names);
    let rule_file = inputs
        .rule_file
        .clone()
        .unwrap_or_else(|| PathBuf::from(&rb.name));
    super::check_log(
        rb,
        &rule_file,
        logs.training.as_ref().map(|(p, l)| (p.as_path(), l)),
        logs.reduction.as_ref().map(|(p, l)| (p.as_path(), l)),
    )?;
    let training_end = provenance::recorded_training(rb);
    ctx.summary.stop_test = training_end.map(|t| StopTest {
        held: t.stop_met,
        episodes: t.episodes,
        max_episodes: t.max_episodes,
    });
    ctx.summary.strategy = provenance::recorded_strategy(rb);
    if let Some((_, log)) = &logs.training {
        let marks = CurveMarks {
            success_above: rb.settings.number(SettingName::SuccessAbove),
            // The stop test is checked after each episode: when it held, it held at the last.
            stop_episode: training_end
                .filter(|t| t.stop_met)
                .and_then(|_| log.episodes.last().map(|e| e.episode)),
        };
        files.add(dir.join(LEARNING_FILE), plot::learning_curve(log, &marks)?);
        ctx.learning = Some(LearningContext::new(log, Some(LEARNING_FILE.into())));
    }
    if let Some((_, log)) = &logs.reduction {
        files.add(dir.join(REDUCTION_FILE), plot::reduction_history(log)?);
        ctx.reduction = Some(ReductionContext::new(log, Some(REDUCTION_FILE.into()))?);
    }
    if inputs.usage && (rb.environment.is_some() || inputs.sessions.is_some()) {
        let usage = usage::measure(rb, inputs.sessions.clone())?;
        if let Some(choice) = choose_surface(rb, &usage) {
            files.add(dir.join(SURFACE), plot::surface(rb, &choice.spec)?);
            ctx.surface = Some(SurfaceContext::new(&ctx.rulebase, &choice, SURFACE.into()));
        }
        ctx.usage = Some(UsageContext::new(&usage));
        let (outcome, starts) = outcome(rb, inputs.sessions.as_ref())?;
        ctx.outcome = Some(outcome);
        judged = Some(starts);
    }
    ctx.summary.stages = inputs.stages.clone();
    // A forward selection's validation, as the reduced rule-base's provenance records it.
    ctx.summary.validation = super::validation::recorded(rb)
        .as_ref()
        .map(super::validation::context);
    let name = report_name(format);
    files.add(
        dir.join(name),
        crate::report::report(&ctx, format, templates)?,
    );
    output::prepare_folder(dir)?;
    Ok(ReportFiles {
        files,
        path: dir.join(name),
        judged,
    })
}

/// The greedy run (`friq run`'s first episode) and the success rate over `report_episodes`
/// seeded starts, both by `friq evaluate`'s evaluator with the file's seed and horizon. When
/// every start is the same, the greedy run is every episode: one is run, and the rate says so.
/// O(report_episodes × max_steps) greedy decisions.
fn outcome(
    rb: &RuleBase,
    sessions: Option<&SessionFactory>,
) -> Result<(OutcomeContext, Evaluation), Diagnostics> {
    let runner = Runner::new().sessions(sessions.cloned());
    let evaluate = |options: &EvaluateOptions| runner.evaluate(rb, options);
    // Sessions of an outside environment start where their object says: never a fixed start.
    let fixed_start = match sessions {
        None => Problem::new(rb)?.fixed_start(),
        Some(_) => false,
    };
    let first = evaluate(&EvaluateOptions::new(1)?)?;
    let episodes = match rb.settings.number(SettingName::ReportEpisodes) {
        Some(n) if !fixed_start => n as usize,
        _ => 1,
    };
    let starts = if episodes == 1 {
        first.clone()
    } else {
        evaluate(&EvaluateOptions::new(episodes)?.worst(0))?
    };
    let greedy = GreedyRun {
        steps: first.steps.mean as usize,
        reward: first.reward.mean,
        success: first.successes == 1,
    };
    let outcome = OutcomeContext::new(greedy, success_rate(&starts, fixed_start));
    Ok((outcome, starts))
}

fn success_rate(e: &Evaluation, fixed_start: bool) -> SuccessRate {
    SuccessRate {
        episodes: e.episodes,
        successes: e.successes,
        percent: 100.0 * e.success_rate,
        interval: e.success_interval.map(|p| 100.0 * p),
        seed: e.seed,
        max_steps: e.max_steps,
        fixed_start,
        mean_reward: e.reward.mean,
        threshold: e.reward_threshold,
    }
}

/// The files a report of `rb` writes into its folder (without `rb`, those named alike for
/// every rule-base).
pub(super) fn report_files(rb: Option<&RuleBase>) -> Vec<String> {
    let mut names = rb.map(plot::file_names).unwrap_or_default();
    names.extend(
        [
            LEARNING_FILE,
            REDUCTION_FILE,
            SURFACE,
            "report.md",
            "report.txt",
        ]
        .map(String::from),
    );
    names
}
