//! A reduction's trial log ([`ReductionLog`]) from its [`Report`]: the conversion lives with
//! reduction, so the log formats ([`crate::logs`]) import nothing of it.

use super::Report;
use crate::logs::{ReductionLog, TrialRecord};

impl ReductionLog {
    /// The log of a reduction run.
    pub fn from_report(report: &Report) -> ReductionLog {
        let mut trials: Vec<TrialRecord> = report
            .trials
            .iter()
            .map(|t| (t, t.outcome.filter(|o| o.episodes() > 1)))
            .map(|(t, starts)| TrialRecord {
                trial: t.number as u64,
                rules_removed: t.rules_removed() as i64,
                accepted: t.accepted(),
                steps: t.outcome.map(|o| o.steps as u64),
                reward: t.outcome.map(|o| o.reward),
                successes: starts.map(|o| o.successes() as u64),
                episodes: starts.map(|o| o.episodes() as u64),
                rules: if t.accepted() {
                    t.rules
                } else {
                    t.rules_before
                } as u64,
            })
            .collect();
        // A reordered result that fails its final check falls back to the last tested
        // rule-base: the last line holds the rules the run really ended with.
        if let Some(last) = trials.last_mut() {
            last.rules = report.rules().len() as u64;
        }
        ReductionLog { trials }
    }
}
