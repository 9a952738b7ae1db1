//! A report folder: `report.md` (or `report.txt`) with the SVGs it shows, for `friq report`
//! and `friq extract`.

use std::path::{Path, PathBuf};

use super::{LearningContext, ReductionContext, ReportContext, Stage, Templates, TextFormat};
use crate::error::{Diagnostics, Error};
use crate::logs::{ReductionLog, TrainingLog};
use crate::model::RuleBase;
use crate::{output, plot, usage};

/// What goes into a report besides the rule-base.
#[derive(Debug, Clone, Default)]
pub struct Inputs {
    /// The construction log, drawn as the learning curve.
    pub training_log: Option<PathBuf>,
    /// The reduction log, drawn as the reduction history.
    pub reduction_log: Option<PathBuf>,
    /// Rule counts of the run's stages (seed, constructed, reduced), if known.
    pub stages: Vec<Stage>,
    /// Measure rule usage in a greedy episode (needs an environment).
    pub usage: bool,
}

/// Write the report of `rb` into `dir` (created if needed); returns the report's path.
/// Every SVG the report refers to is written next to it first.
pub fn write(
    rb: &RuleBase,
    dir: &Path,
    format: TextFormat,
    templates: &Templates,
    inputs: &Inputs,
) -> Result<PathBuf, Diagnostics> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "create the folder", e))?;
    let mut ctx = ReportContext::new(rb);
    let names = plot::file_names(rb);
    for (i, name) in names.iter().enumerate() {
        output::write_atomic(&dir.join(name), plot::partition(rb, i)?.as_bytes())?;
    }
    ctx.set_partition_plots(&names);
    if let Some(path) = &inputs.training_log {
        let log = TrainingLog::read(path)?;
        if !log.episodes.is_empty() {
            output::write_atomic(
                &dir.join("learning.svg"),
                plot::learning_curve(&log)?.as_bytes(),
            )?;
            ctx.learning = Some(LearningContext::new(&log, Some("learning.svg".into())));
        }
    }
    if let Some(path) = &inputs.reduction_log {
        let log = ReductionLog::read(path)?;
        // The log records what each accepted trial removed, so the start is the end plus those.
        let removed: i64 = log
            .trials
            .iter()
            .filter(|t| t.accepted)
            .map(|t| t.rules_removed)
            .sum();
        let initial = u64::try_from(rb.rules.len() as i64 + removed).unwrap_or(0);
        output::write_atomic(
            &dir.join("reduction.svg"),
            plot::reduction_history(&log, initial)?.as_bytes(),
        )?;
        ctx.reduction = Some(ReductionContext::new(
            &log,
            initial,
            Some("reduction.svg".into()),
        )?);
    }
    if inputs.usage && rb.environment.is_some() {
        ctx.usage = Some(super::UsageContext::new(&usage::measure(rb)?));
    }
    ctx.summary.stages = inputs.stages.clone();
    let (name, text) = match format {
        TextFormat::Markdown => ("report.md", super::report(&ctx, format, templates)?),
        TextFormat::Text => ("report.txt", super::report(&ctx, format, templates)?),
    };
    let path = dir.join(name);
    output::write_atomic(&path, text.as_bytes())?;
    Ok(path)
}
