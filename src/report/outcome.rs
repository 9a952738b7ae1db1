//! What the report's summary says a rule-base achieves: the stop test of its construction, its
//! greedy run and its success rate over seeded starts, and the verdict "solved" or not.
//!
//! The figures come from `workflow::evaluate` (the one evaluator); this module only holds them
//! for the templates.

use serde::Serialize;

/// The verdict of the summary. When the environment declares a threshold on the mean reward
/// (Gymnasium's `reward_threshold`), solved means the mean reward meets it; otherwise it is
/// the success rate's verdict.
///
/// ```
/// use friq::report::{GreedyRun, OutcomeContext, SuccessRate, TaskVerdict};
///
/// let greedy = GreedyRun {
///     steps: 500,
///     reward: 500.0,
///     success: true,
/// };
/// let rate = |successes, mean_reward| SuccessRate {
///     episodes: 100,
///     successes,
///     percent: successes as f64,
///     interval: [0.0, 100.0],
///     seed: 1,
///     max_steps: 500,
///     fixed_start: false,
///     mean_reward,
///     threshold: Some(475.0),
/// };
/// assert_eq!(
///     OutcomeContext::new(greedy, rate(97, 490.0)).verdict,
///     TaskVerdict::Solved
/// );
/// assert_eq!(
///     OutcomeContext::new(greedy, rate(97, 400.0)).verdict,
///     TaskVerdict::Partly
/// );
/// assert_eq!(
///     OutcomeContext::new(greedy, rate(0, 20.0)).verdict,
///     TaskVerdict::NotSolved
/// );
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum TaskVerdict {
    /// Every evaluated start succeeded (with a fixed start: the greedy run succeeded); with a
    /// threshold, the mean reward meets it.
    #[serde(rename = "solved")]
    Solved,
    /// Some starts succeeded, not all; with a threshold, some succeeded but the mean reward
    /// misses it.
    #[serde(rename = "partly solved")]
    Partly,
    /// No start succeeded.
    #[serde(rename = "not solved")]
    NotSolved,
}

/// How construction ended, as the rule file's provenance records it.
///
/// ```
/// use friq::report::{ReportContext, StopTest, Templates, TextFormat};
///
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let mut context = ReportContext::new(&rb);
/// context.summary.stop_test = Some(StopTest {
///     held: true,
///     episodes: 58,
///     max_episodes: 1000,
/// });
/// let md = friq::report::report(&context, TextFormat::Markdown, &Templates::embedded())?;
/// assert!(md.contains("58"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct StopTest {
    /// Whether the stop test held (docs/friq-spec.md 3.9; with random starts, section 9).
    pub held: bool,
    /// Construction episodes run.
    pub episodes: u64,
    /// `max_episodes` of the run.
    pub max_episodes: u64,
}

/// A forward selection's validation (docs/friq-spec.md 9), as the report shows it: the
/// starts the result was selected on and the held-out ones side by side, and the verdict.
///
/// ```
/// use friq::report::{ReportContext, Templates, TextFormat, ValidationContext, ValidationRow};
///
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let mut context = ReportContext::new(&rb);
/// let row = |name: &str, seed, successes| ValidationRow {
///     name: name.into(),
///     starts: 100,
///     seed,
///     steps: 1000,
///     successes,
///     interval: [90.0, 99.0],
/// };
/// context.summary.validation = Some(ValidationContext {
///     held: false,
///     verdict: "not validated: ...".into(),
///     rows: vec![row("selection", 11, 100), row("held out", 62, 93), row("held out", 62, 90)],
/// });
/// let md = friq::report::report(&context, TextFormat::Markdown, &Templates::embedded())?;
/// assert!(md.contains("| held out | 100 | 62 | 1000 | 93/100 |"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ValidationContext {
    /// Whether the result holds on the held-out starts.
    pub held: bool,
    /// "validation holds: …" or "not validated: …", as `friq extract` prints it.
    pub verdict: String,
    /// The selection's starts, then the held-out ones at the selection's horizon and at
    /// `validation_horizon`.
    pub rows: Vec<ValidationRow>,
}

/// One row of a [`ValidationContext`]: starts, their seed, their horizon and the successes.
///
/// ```
/// let row = friq::report::ValidationRow {
///     name: "held out".into(),
///     starts: 500,
///     seed: 62,
///     steps: 10000,
///     successes: 497,
///     interval: [98.3, 99.8],
/// };
/// assert!(row.successes <= row.starts);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ValidationRow {
    /// `selection` or `held out`.
    pub name: String,
    /// The starts judged.
    pub starts: usize,
    /// The seed that draws them.
    pub seed: u64,
    /// Steps per episode at most.
    pub steps: usize,
    /// The episodes that succeeded.
    pub successes: usize,
    /// The 95% Wilson interval of the success rate, in percent.
    pub interval: [f64; 2],
}

/// One greedy episode from the run's first start (`friq run`'s first episode).
///
/// ```
/// use friq::report::GreedyRun;
/// use friq::workflow::EvaluateOptions;
///
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let run = &friq::workflow::evaluate(&rb, &EvaluateOptions::new(1)?)?.worst[0];
/// let greedy = GreedyRun {
///     steps: run.steps,
///     reward: run.reward,
///     success: run.success,
/// };
/// assert_eq!(greedy.steps, 1000);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GreedyRun {
    /// Steps run.
    pub steps: usize,
    /// Total reward.
    pub reward: f64,
    /// Whether the reward is above `success_above` (and, where the environment says so, the
    /// task ended well).
    pub success: bool,
}

/// The success rate over seeded starts (`friq evaluate --episodes N` with the file's seed).
///
/// ```
/// use friq::report::SuccessRate;
/// use friq::workflow::EvaluateOptions;
///
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let e = friq::workflow::evaluate(&rb, &EvaluateOptions::new(3)?)?;
/// let rate = SuccessRate {
///     episodes: e.episodes,
///     successes: e.successes,
///     percent: 100.0 * e.successes as f64 / e.episodes as f64,
///     interval: [0.0, 100.0],
///     seed: e.seed,
///     max_steps: e.max_steps,
///     fixed_start: true,
///     mean_reward: e.reward.mean,
///     threshold: None,
/// };
/// assert_eq!(rate.successes, 3); // cart-pole always starts in the same state
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SuccessRate {
    /// Episodes run: `report_episodes`, or 1 when every start is the same.
    pub episodes: usize,
    /// Episodes that succeeded.
    pub successes: usize,
    /// 100 · successes / episodes.
    pub percent: f64,
    /// The 95% Wilson interval in percent, `[low, high]`.
    pub interval: [f64; 2],
    /// The seed S of the starts (episode i starts from `reset(episode_seed(S, i))`).
    pub seed: u64,
    /// Steps per episode at most.
    pub max_steps: usize,
    /// Every episode begins in the same state: one episode says it all.
    pub fixed_start: bool,
    /// The mean reward per episode, summed in episode order.
    pub mean_reward: f64,
    /// The environment's threshold on the mean reward, if it declares one.
    pub threshold: Option<f64>,
}

/// What the rule-base achieves.
///
/// ```
/// use friq::report::{
///     GreedyRun, OutcomeContext, ReportContext, SuccessRate, Templates, TextFormat,
/// };
///
/// let rb = friq::load("tests/fixtures/valid/table2.frb".as_ref())?;
/// let greedy = GreedyRun {
///     steps: 1000,
///     reward: 0.0,
///     success: true,
/// };
/// let success = SuccessRate {
///     episodes: 1,
///     successes: 1,
///     percent: 100.0,
///     interval: [20.7, 100.0],
///     seed: 0,
///     max_steps: 1000,
///     fixed_start: true,
///     mean_reward: 0.0,
///     threshold: None,
/// };
/// let mut context = ReportContext::new(&rb);
/// context.outcome = Some(OutcomeContext::new(greedy, success));
/// let md = friq::report::report(&context, TextFormat::Markdown, &Templates::embedded())?;
/// assert!(md.contains("**Solved** from the fixed start."));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OutcomeContext {
    /// Solved, partly solved or not solved: by the success rate (all, some, none of the starts).
    pub verdict: TaskVerdict,
    /// The greedy run from the first start.
    pub greedy: GreedyRun,
    /// The success rate over the seeded starts.
    pub success: SuccessRate,
}

impl OutcomeContext {
    /// The verdict over the starts, with the greedy run beside it: by the threshold when
    /// there is one (met: solved; missed: partly solved when some start succeeded), else by
    /// the success rate.
    pub fn new(greedy: GreedyRun, success: SuccessRate) -> OutcomeContext {
        let verdict = match (success.successes, success.threshold) {
            (_, Some(t)) if success.mean_reward >= t => TaskVerdict::Solved,
            (0, _) => TaskVerdict::NotSolved,
            (_, Some(_)) => TaskVerdict::Partly,
            (s, None) if s == success.episodes => TaskVerdict::Solved,
            _ => TaskVerdict::Partly,
        };
        OutcomeContext {
            verdict,
            greedy,
            success,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rate(successes: usize, mean_reward: f64, threshold: Option<f64>) -> SuccessRate {
        SuccessRate {
            episodes: 100,
            successes,
            percent: successes as f64,
            interval: [0.0, 100.0],
            seed: 1,
            max_steps: 200,
            fixed_start: false,
            mean_reward,
            threshold,
        }
    }

    #[test]
    fn a_threshold_decides_solved_by_the_mean_reward() {
        let greedy = GreedyRun {
            steps: 1,
            reward: 1.0,
            success: true,
        };
        let verdict = |s| OutcomeContext::new(greedy, s).verdict;
        assert_eq!(verdict(rate(100, -133.8, None)), TaskVerdict::Solved);
        assert_eq!(
            verdict(rate(100, -133.8, Some(-110.0))),
            TaskVerdict::Partly
        );
        assert_eq!(verdict(rate(97, -105.0, Some(-110.0))), TaskVerdict::Solved);
        assert_eq!(
            verdict(rate(0, -200.0, Some(-110.0))),
            TaskVerdict::NotSolved
        );
        assert_eq!(verdict(rate(40, -150.0, None)), TaskVerdict::Partly);
    }
}
