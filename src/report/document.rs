//! [`ReportContext`]: what the `report` template receives, the rule-base view plus a run's
//! summary and, when a run recorded them, rule usage, the learning curve and the reduction
//! history.
//!
//! Only the rule-base is needed; the learner and the reducer fill the optional parts from what
//! they measured ([`UsageContext::new`], [`LearningContext::new`], [`ReductionContext::new`]).

use serde::Serialize;

use super::{OutcomeContext, RuleBaseContext, StopTest, SurfaceContext};
use crate::error::Error;
use crate::logs::{EpisodeRecord, ReductionLog, TrainingLog, TrialRecord};
use crate::model::{RuleBase, SettingName, SettingValue};
use crate::usage::Usage;

/// The context of the `report` template.
///
/// ```
/// use friq::report::{ReportContext, Templates, TextFormat};
///
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let context = ReportContext::new(&rb); // the rule-base alone: no run's figures
/// assert!(context.outcome.is_none() && context.learning.is_none());
/// let text = friq::report::report(&context, TextFormat::Text, &Templates::embedded())?;
/// assert!(text.contains("cart-pole, Table II"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Serialize)]
pub struct ReportContext {
    /// The rule-base the report is about (the final one of a run).
    pub rulebase: RuleBaseContext,
    /// Environment, settings, seed, rule counts, the stop test and the strategy.
    pub summary: Summary,
    /// What the rule-base achieves in greedy episodes, if they were run (needs an environment).
    pub outcome: Option<OutcomeContext>,
    /// The policy surface over the two state dimensions the used rules spread along most, if
    /// drawn (needs rule usage and two state dimensions).
    pub surface: Option<SurfaceContext>,
    /// How much each rule was used in a greedy episode, if measured.
    pub usage: Option<UsageContext>,
    /// The construction episodes, if logged.
    pub learning: Option<LearningContext>,
    /// The reduction trials, if logged.
    pub reduction: Option<ReductionContext>,
}

/// The summary of a run.
///
/// ```
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let summary = friq::report::ReportContext::new(&rb).summary;
/// assert_eq!(summary.environment.as_deref(), Some("cartpole"));
/// assert_eq!(summary.seed, Some(0));
/// assert!(summary.stages.is_empty() && summary.unused.is_empty());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// The environment the rule-base is for, if it names one.
    pub environment: Option<String>,
    /// Every setting with a value (given or default), in canonical order.
    pub settings: Vec<SettingContext>,
    /// The random seed.
    pub seed: Option<u64>,
    /// The rule count at each stage of the run (e.g. seed 32, constructed 182, reduced 7);
    /// empty when the report is about a rule-base alone.
    pub stages: Vec<Stage>,
    /// How construction ended, if the rule file records it (`friq train` provenance).
    pub stop_test: Option<StopTest>,
    /// The reduction strategy that made the rule-base, if it was reduced.
    pub strategy: Option<String>,
    /// The labels of the state dimensions no rule names (every rule is `any` there): not
    /// used by the controller. Empty without rules.
    pub unused: Vec<String>,
    /// The validation of a forward selection's result, when the run made it (`friq extract`).
    pub validation: Option<super::ValidationContext>,
}

/// One setting.
///
/// ```
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let settings = friq::report::ReportContext::new(&rb).summary.settings;
/// let alpha = settings.iter().find(|s| s.name == "alpha").unwrap();
/// assert_eq!((alpha.value.as_str(), alpha.given), ("0.3", true));
/// assert!(settings.iter().any(|s| !s.given)); // the defaults are listed too
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Serialize)]
pub struct SettingContext {
    /// The name (`alpha`).
    pub name: &'static str,
    /// The value as the file writes it.
    pub value: String,
    /// Whether the file gives it (else it is the default).
    pub given: bool,
    /// What it does, as Markdown (friq's own text, with `code` in backticks: a template prints
    /// it with `|safe`).
    pub description: &'static str,
}

/// The rule count after one stage of a run.
///
/// ```
/// use friq::report::{ReportContext, Stage, Templates, TextFormat};
///
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let mut context = ReportContext::new(&rb);
/// context.summary.stages = vec![
///     Stage {
///         name: "seed".into(),
///         rules: 32,
///     },
///     Stage {
///         name: "reduced".into(),
///         rules: 5,
///     },
/// ];
/// let md = friq::report::report(&context, TextFormat::Markdown, &Templates::embedded())?;
/// assert!(md.contains("32"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Serialize)]
pub struct Stage {
    /// The stage (`seed`, `constructed`, `reduced`).
    pub name: String,
    /// Rules after it.
    pub rules: usize,
}

/// Rule usage (docs/friq-spec.md 6 "Measure RB usage").
///
/// ```
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let usage = friq::unstable::usage::measure(&rb, None)?; // one greedy episode
/// let context = friq::report::UsageContext::new(&usage);
/// assert_eq!(context.rows.len(), 5);
/// assert_eq!(context.steps, 1000);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Serialize)]
pub struct UsageContext {
    /// One row per rule, in rule-base order.
    pub rows: Vec<UsageRow>,
    /// Number of greedy selections measured.
    pub selections: usize,
    /// Steps of the measured episode.
    pub steps: usize,
    /// Reward of the measured episode.
    pub reward: f64,
}

/// The usage of one rule.
///
/// ```
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let rows =
///     friq::report::UsageContext::new(&friq::unstable::usage::measure(&rb, None)?).rows;
/// let total: f64 = rows.iter().map(|r| r.percent).sum();
/// assert!((total - 100.0).abs() < 1e-9);
/// assert!(rows.iter().any(|r| r.label == "very high"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Serialize)]
pub struct UsageRow {
    /// The rule's number (R#).
    pub rule: usize,
    /// The summed weight u_r.
    pub usage: f64,
    /// 100·u_r/Σu.
    pub percent: f64,
    /// The reference's usage label of u_r/max u (docs/friq-spec.md 6): below 0.005 `zero`,
    /// 0.01 `negligible`, 0.1 `very low`, 0.4 `low`, 0.6 `medium`, 0.85 `high`, else
    /// `very high`.
    pub label: &'static str,
    /// How many selections the rule carried the largest weight at the chosen action.
    pub decisive: usize,
}

/// A construction run.
///
/// ```
/// use friq::logs::TrainingLog;
/// use friq::report::LearningContext;
///
/// let text =
///     "episode,steps,reward,rules,max_dq,seconds\n1,12,-4,33,250.5,0.01\n2,1000,0,34,0,0.4\n";
/// let log = TrainingLog::parse(&friq::Source::new("train.log.csv", text))?;
/// let learning = LearningContext::new(&log, Some("learning.svg".into()));
/// assert_eq!((learning.episodes.len(), learning.last.rules), (2, 34));
/// assert_eq!((learning.total, learning.rounds), (2, false));
///
/// // Parallel agents log a line per round: 20 episodes in 2 lines.
/// let text = "episode,steps,reward,rules,max_dq,seconds\n10,12,-4,33,250.5,0.01\n20,14,-3,35,9,0.02\n";
/// let log = TrainingLog::parse(&friq::Source::new("team.log.csv", text))?;
/// let learning = LearningContext::new(&log, None);
/// assert_eq!((learning.total, learning.rounds), (20, true));
/// # Ok::<(), friq::Error>(())
/// ```
#[derive(Debug, Clone, Serialize)]
pub struct LearningContext {
    /// Every line of the log, in order: an episode, or with parallel agents a round's mean.
    pub episodes: Vec<EpisodeRecord>,
    /// The last line.
    pub last: EpisodeRecord,
    /// Episodes run in all: the last line's episode number.
    pub total: u64,
    /// Whether the lines are rounds of parallel agents (their episode numbers skip), each
    /// the mean of its round's episodes (docs/friq-spec.md 9).
    pub rounds: bool,
    /// The learning curve's path relative to the report, if drawn.
    pub plot: Option<String>,
}

/// A reduction run.
///
/// ```
/// use friq::logs::ReductionLog;
/// use friq::report::ReductionContext;
///
/// let text = "trial,rules_removed,accepted,steps,reward,rules\n\
///     1,0,true,1000,0,5\n2,1,false,20,-1,5\n3,1,true,1000,0,4\n";
/// let log = ReductionLog::parse(&friq::Source::new("r.reduce.csv", text))?;
/// let reduction = ReductionContext::new(&log, None)?;
/// assert_eq!((reduction.accepted, reduction.rejected), (1, 1));
/// # Ok::<(), friq::Error>(())
/// ```
#[derive(Debug, Clone, Serialize)]
pub struct ReductionContext {
    /// Every trial, in order.
    pub trials: Vec<TrialRecord>,
    /// How many candidates were accepted (trial 1, the run of the unchanged input, is not one:
    /// [`ReductionLog::verdict_counts`], as the reduction plot counts).
    pub accepted: usize,
    /// How many were rejected.
    pub rejected: usize,
    /// Rules before the reduction.
    pub rules_before: u64,
    /// Rules after it.
    pub rules_after: u64,
    /// The reduction history's path relative to the report, if drawn.
    pub plot: Option<String>,
}

impl ReportContext {
    /// The report of a rule-base alone: no stages, usage, learning or reduction.
    pub fn new(rb: &RuleBase) -> ReportContext {
        ReportContext {
            rulebase: RuleBaseContext::new(rb),
            summary: Summary::new(rb),
            outcome: None,
            surface: None,
            usage: None,
            learning: None,
            reduction: None,
        }
    }

    /// Set the partition plots' paths, one per dimension: the states, then the action.
    pub fn set_partition_plots(&mut self, paths: &[String]) {
        let rb = &mut self.rulebase;
        for (d, p) in rb
            .states
            .iter_mut()
            .chain(std::iter::once(&mut rb.action))
            .zip(paths)
        {
            d.plot = Some(p.clone());
        }
    }
}

impl Summary {
    fn new(rb: &RuleBase) -> Summary {
        let settings = SettingName::ALL
            .iter()
            .filter_map(|&name| {
                let value = match name {
                    SettingName::ShepardPower => Some(SettingValue::Number(rb.shepard_power())),
                    _ => rb.settings.get(name),
                }?;
                Some(SettingContext {
                    name: name.as_str(),
                    value: value.to_string(),
                    given: rb.settings.given(name).is_some(),
                    description: name.description(),
                })
            })
            .collect();
        Summary {
            environment: rb.environment.as_ref().map(ToString::to_string),
            settings,
            seed: rb.settings.number(SettingName::Seed).map(|s| s as u64),
            stages: Vec::new(),
            stop_test: None,
            strategy: None,
            unused: unused_labels(rb),
            validation: None,
        }
    }
}

/// The labels of the state dimensions no rule of `rb` names (none without rules).
fn unused_labels(rb: &RuleBase) -> Vec<String> {
    if rb.rules.is_empty() {
        return Vec::new();
    }
    crate::reduce::unused_dimensions(&rb.rules, rb.states.len())
        .into_iter()
        .map(|k| rb.states[k].display_label().to_string())
        .collect()
}

impl UsageContext {
    /// Usage rows from a measured greedy episode, in rule-base order.
    pub fn new(usage: &Usage) -> UsageContext {
        let max = usage.weight.iter().copied().fold(0.0, f64::max);
        let total: f64 = usage.weight.iter().sum();
        let rows = usage
            .weight
            .iter()
            .zip(&usage.decisive)
            .enumerate()
            .map(|(i, (&u, &decisive))| UsageRow {
                rule: i + 1,
                usage: u,
                percent: if total > 0.0 { 100.0 * u / total } else { 0.0 },
                label: usage_label(if max > 0.0 { u / max } else { 0.0 }),
                decisive,
            })
            .collect();
        UsageContext {
            rows,
            selections: usage.selections,
            steps: usage.outcome.steps,
            reward: usage.outcome.reward,
        }
    }
}

/// The reference's usage label of u/max(u) (docs/friq-spec.md 6): below 0.005 zero, 0.01
/// negligible, 0.1 very low, 0.4 low, 0.6 medium, 0.85 high, else very high.
pub fn usage_label(ratio: f64) -> &'static str {
    const LABELS: [(f64, &str); 6] = [
        (0.005, "zero"),
        (0.01, "negligible"),
        (0.1, "very low"),
        (0.4, "low"),
        (0.6, "medium"),
        (0.85, "high"),
    ];
    LABELS
        .iter()
        .find(|(limit, _)| ratio < *limit)
        .map_or("very high", |(_, label)| label)
}

impl LearningContext {
    /// The learning part of a report from a training log (which has at least one episode).
    pub fn new(log: &TrainingLog, plot: Option<String>) -> LearningContext {
        let last = *log.episodes.last().expect("a training log has episodes");
        LearningContext {
            last,
            total: last.episode,
            rounds: last.episode != log.episodes.len() as u64,
            episodes: log.episodes.clone(),
            plot,
        }
    }
}

impl ReductionContext {
    /// The reduction part of a report from a reduction log.
    pub fn new(log: &ReductionLog, plot: Option<String>) -> Result<ReductionContext, Error> {
        let initial = log.initial_rules();
        let left = log.rules_left();
        let (accepted, rejected) = log.verdict_counts();
        Ok(ReductionContext {
            trials: log.trials.clone(),
            accepted,
            rejected,
            rules_before: initial,
            rules_after: left.last().copied().unwrap_or(initial),
            plot,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A measured usage with the given weights, no decisive counts.
    pub fn usage(weight: &[f64]) -> Usage {
        Usage {
            weight: weight.to_vec(),
            decisive: vec![0; weight.len()],
            selections: 1,
            outcome: crate::learn::EpisodeOutcome {
                steps: 1,
                reward: 0.0,
                success: false,
            },
        }
    }

    #[test]
    fn usage_labels_follow_the_reference() {
        assert_eq!(usage_label(0.0), "zero");
        assert_eq!(usage_label(0.007), "negligible");
        assert_eq!(usage_label(0.5), "medium");
        assert_eq!(usage_label(0.85), "very high");
        let u = UsageContext::new(&usage(&[1.0, 3.0, 0.0]));
        assert_eq!(u.rows[1].label, "very high");
        assert_eq!(u.rows[0].percent, 25.0);
        assert_eq!(u.rows[2].label, "zero");
    }
}
