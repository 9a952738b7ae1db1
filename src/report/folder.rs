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
    // Everything is made in memory first, so a failing template or log leaves no half folder.
    let mut ctx = ReportContext::new(rb);
    let names = plot::file_names(rb);
    let mut files: Vec<(String, String)> = Vec::new();
    for (i, name) in names.iter().enumerate() {
        files.push((name.clone(), plot::partition(rb, i)?));
    }
    ctx.set_partition_plots(&names);
    if let Some(path) = &inputs.training_log {
        let log = TrainingLog::read(path)?;
        if !log.episodes.is_empty() {
            files.push(("learning.svg".into(), plot::learning_curve(&log)?));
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
        files.push((
            "reduction.svg".into(),
            plot::reduction_history(&log, initial)?,
        ));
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
    let name = match format {
        TextFormat::Markdown => "report.md",
        TextFormat::Text => "report.txt",
    };
    files.push((name.into(), super::report(&ctx, format, templates)?));
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "create the folder", e))?;
    for (file, text) in &files {
        output::write_atomic(&dir.join(file), text.as_bytes())?;
    }
    Ok(dir.join(name))
}
