//! The pipeline as library calls: train to a file, reduce to a file, report into a folder, or
//! all three at once ([`extract`]); many trainings or extracts over seeds and settings at
//! once ([`sweep`]).
//!
//! Every step writes what the CLI writes (the `friq train`, `reduce`, `report` and `extract`
//! commands are thin wrappers around these functions): a rule file with its provenance and the
//! log that belongs to it, written as a pair ([`train_to_file`], [`reduce_to_file`]). Outputs
//! are checked before the work starts, so a run is never lost for want of a folder. Progress
//! and cancellation go through an [`Observer`]: the CLI draws a progress bar and stops on
//! Ctrl-C, a library user passes [`Silent`] or an observer of its own.
//!
//! A log and its rule file are a pair: the rule file's provenance records the log's
//! fingerprint ([`crate::logs`]), and [`write_report`] refuses a log that does not belong to
//! the rule file it reports on (a stale log left from another run).

mod extract;
mod observer;
pub(crate) mod output;
mod provenance;
pub(crate) mod reduce;
mod report;
mod runner;
mod save;
mod strategy;
mod sweep;
mod train;
mod validation;

pub use crate::evaluation::{
    EpisodeStart, EvaluateOptions, Evaluation, Stats, evaluate, wilson_interval,
};
pub use extract::{ExtractPlan, Extracted, extract};
pub use observer::{Observer, Phase, Silent};
pub(crate) use provenance::check_log;
pub use reduce::{Reduced, generalised_text, reduce_all, reduce_to_file};
pub use report::{ReportInputs, write_report};
pub use save::save;
pub use strategy::file_strategy;
pub use sweep::{
    Across, JUDGE_SEED, Judging, LEARNED, MAX_RUNS, RECORDS, RunEnd, RunRecord, RunStyle, Spread,
    Summary, SweepOptions, SweepPlan, SweepRun, Swept, Unfinished, judge, meets_threshold, run_one,
    summarize, sweep, write_summary,
};

pub use runner::Runner;
pub use train::{TrainError, Trained, idle_settings, overrides_with, train_to_file};
pub use validation::{validation_table, verdict};

pub use crate::language::parse_assignment;
pub use crate::learn::{EpisodeOutcome, EpisodeReport, TrainSummary};
pub use crate::reduce::RemoteJudge;

/// What a reduction did: every trial with its verdict, and which rules survived and why
/// ([`Reduced::report`]).
pub mod reduction {
    pub use super::reduce::KEPT_INPUT;
    pub use crate::reduce::{
        AcceptTest, Change, Criteria, Event, Judged, Outcome, Progress, Report, RuleId, RuleList,
        Stage, Starts, Survivor, Trial, Validation, Verdict,
    };
}
