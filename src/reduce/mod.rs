//! Rule-base reduction (docs/friq-spec.md 5): shrink a constructed rule-base to the rules that matter.
//!
//! This module owns the reduction frame and the 22 strategies; it does not run episodes. A
//! reduction asks an [`Oracle`] (the oracle) how a candidate rule list performs. For the
//! benchmarks that is the greedy, non-learning episode of docs/friq-spec.md 3.4; tests use fake
//! oracles. Files:
//!
//! - `frame`: baseline, accept test, iteration cap, the (speculatively parallel) driver;
//! - `episode`: the real oracle, greedy episodes through the learner's evaluator;
//! - `rules`: the ordered rule list with rule identities, distances, means;
//! - `report`: trials, verdicts, the CSV log and the rule-level story;
//! - one file per strategy family, each implementing the `Plan` trait: `by_q` (1, 2),
//!   `half_group` (3), `build_extremes` (4), `antecedent_redundancy` (5), `eliminate` (6-13),
//!   `cluster_removal` (14-17), `cluster_build` (18-21), `hierarchical` (22); `kmeans` is the
//!   seeded k-means they share;
//! - `unused`: removing dimensions and terms no rule uses ("Remove unnecessary MFs");
//! - `antecedents`: minimal antecedents, leaving out of a result's rules the conditions that
//!   do not change the greedy action (friq's own, run after a reduction in `compat = clean`).
//!
//! **Several exact hits.** Strategies 5 and 9-21 can leave rules with `any` antecedents or at
//! the same position, so one query can hit several rules exactly (Q9). docs/friq-spec.md 7 asks the
//! episode runner for the mean q of the hitting rules in clean mode (`ExactHit::Mean`) and for
//! the first hitting rule in reference mode (`ExactHit::First`, as \[C\]). The learner's
//! evaluator, which [`EpisodeOracle`] runs, and its cache answer by the run's policy
//! (`LearnConfig::exact_hit`), so clean-mode reductions of such rule-bases take the mean.

mod antecedent_redundancy;
mod antecedents;
mod build_extremes;
mod by_q;
mod cluster_build;
mod cluster_removal;
mod eliminate;
mod episode;
mod forward;
mod frame;
mod half_group;
mod hierarchical;
pub(crate) mod kmeans;
mod log;
mod remote;
mod report;
mod rules;
mod strategy;
mod unused;

#[cfg(test)]
mod tests;

use std::time::{Duration, Instant};

use rayon::prelude::*;

pub use antecedents::{Starts, minimise_report, unused_dimensions};
pub use episode::EpisodeOracle;
pub(crate) use episode::judged;
pub use remote::RemoteJudge;
pub(crate) use remote::RemoteOracle;
pub use report::{Change, Event, Judged, Report, Survivor, Trial, Validation, Verdict};
pub use rules::{RuleId, RuleList};
pub use strategy::{AcceptTest, Strategy};
pub use unused::{Pruned, remove_unused};

use crate::error::{Error, ErrorKind};
use crate::learn::EpisodeOutcome;
use crate::model::{Compat, Rule, RuleBase, SettingName};
use frame::{Context, Frame, Plan};

/// How a candidate did over its judging episodes: one episode in the reference test
/// (`reduction_episodes = 1`, docs/friq-spec.md 5), or N from the run's seeded starts
/// (docs/friq-spec.md 9). For one episode `steps` and `reward` are that episode's, bit for bit.
///
/// Built with [`Outcome::episode`] (one episode) or [`Outcome::over`] (N, in start order);
/// the counts are private so that they always agree with each other.
///
/// ```
/// use friq::workflow::reduction::Outcome;
///
/// let one = Outcome::episode(1000, 2654.5, true);
/// assert_eq!((one.episodes(), one.successes(), one.steps), (1, 1, 1000));
/// assert_eq!(one.success_rate(), 1.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// Steps of the episode; over N episodes their mean rounded to the nearest whole step
    /// (ties up; [`Outcome::mean_steps`] is exact).
    pub steps: usize,
    /// The episode's total reward; over N episodes the mean of their rewards, summed in
    /// start order and divided by N.
    pub reward: f64,
    episodes: usize,
    successes: usize,
    total_steps: usize,
}

impl Outcome {
    /// One episode: its steps, its total reward, and whether it succeeded
    /// (its reward above `success_above`).
    pub fn episode(steps: usize, reward: f64, success: bool) -> Outcome {
        Outcome {
            steps,
            reward,
            episodes: 1,
            successes: usize::from(success),
            total_steps: steps,
        }
    }

    /// The episodes of one candidate from the run's starts, in start order (episode i from
    /// start i). `None` without episodes. O(N).
    pub fn over(episodes: &[EpisodeOutcome]) -> Option<Outcome> {
        let n = episodes.len();
        if n == 0 {
            return None;
        }
        if let [one] = episodes {
            return Some(Outcome::from(*one));
        }
        let total_steps: usize = episodes.iter().map(|e| e.steps).sum();
        // Summed in start order from 0.0, as `friq evaluate` sums its mean.
        let reward = crate::number::mean(episodes.iter().map(|e| e.reward));
        Some(Outcome {
            steps: (total_steps + n / 2) / n,
            reward,
            episodes: n,
            successes: episodes.iter().filter(|e| e.success).count(),
            total_steps,
        })
    }

    /// The number of episodes N (at least 1).
    pub fn episodes(&self) -> usize {
        self.episodes
    }

    /// How many of them succeeded.
    pub fn successes(&self) -> usize {
        self.successes
    }

    /// `successes / episodes`.
    pub fn success_rate(&self) -> f64 {
        self.successes as f64 / self.episodes as f64
    }

    /// The mean reward per episode (the same as `reward`).
    pub fn mean_reward(&self) -> f64 {
        self.reward
    }

    /// The mean steps per episode, exactly.
    pub fn mean_steps(&self) -> f64 {
        self.total_steps as f64 / self.episodes as f64
    }

    /// The steps of all episodes together.
    pub fn total_steps(&self) -> usize {
        self.total_steps
    }
}

/// "412 steps, reward -10311.2"; over many starts "success 18/20, mean 873.45 steps, mean
/// reward 873.45".
impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let num = crate::number::format;
        if self.episodes > 1 {
            write!(
                f,
                "success {}/{}, mean {} steps, mean reward {}",
                self.successes,
                self.episodes,
                num(self.mean_steps()),
                num(self.reward)
            )
        } else {
            write!(f, "{} steps, reward {}", self.steps, num(self.reward))
        }
    }
}

impl From<EpisodeOutcome> for Outcome {
    fn from(e: EpisodeOutcome) -> Outcome {
        Outcome::episode(e.steps, e.reward, e.success)
    }
}

/// The oracle: how a rule list performs. It must be deterministic, because the frame compares
/// candidates with the baseline and may evaluate several candidates at once on rayon (each
/// call gets its own rule list; keep per-call state such as FIVE workspaces inside the call).
///
/// A candidate comes as a [`RuleList`], which shares the run's input: most candidates keep
/// input rules only, and [`RuleList::input_subset`] names them without comparing a rule.
pub trait Oracle: Sync {
    /// Run the rule list (never empty) and say how it went.
    ///
    /// # Errors
    /// Whatever keeps the episode from running (an environment error, a bad rule).
    fn evaluate(&self, rules: &RuleList) -> Result<Outcome, Error>;

    /// The environment the oracle runs its episodes in (at the reduction's horizon, from the
    /// run's starts) and the rule-base the candidates come from, if it runs one: forward
    /// selection then judges its many small candidates by policy table and validates its
    /// result on held-out starts (`forward`).
    fn judging(&self) -> Option<(&crate::learn::Problem, &RuleBase)> {
        None
    }
}

/// A function of the rules (a copy of them, O(n) per call: for tests and small rule-bases).
impl<F: Fn(&[Rule]) -> Outcome + Sync> Oracle for F {
    fn evaluate(&self, rules: &RuleList) -> Result<Outcome, Error> {
        Ok(self(&rules.to_rules()))
    }
}

/// How far a long reduction has got, told while it judges candidates (forward selection:
/// after every candidate judged).
///
/// ```
/// use friq::workflow::reduction::{Progress, Stage};
///
/// // What a `workflow::Observer` sees in `reduction_progress` while forward selection runs.
/// let progress = Progress {
///     round: 3,
///     stage: Stage::Adding,
///     rules: 2,
///     judged: 1234,
///     candidates: 6804,
///     best: None,
///     steps: 19_500_000,
/// };
/// assert_eq!(
///     progress.to_string(),
///     "round 3, adding to 2 rules: 6804 candidates, 1234 judgements; 19.5 M steps"
/// );
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// The round (1-based, counted over the whole search).
    pub round: usize,
    /// What the round does.
    pub stage: Stage,
    /// Rules of the rule-base the round starts from.
    pub rules: usize,
    /// Judgements in this round so far (a candidate judged on more starts later counts again).
    pub judged: usize,
    /// Candidates the round started with.
    pub candidates: usize,
    /// The best rule-base so far (the current one) on the judging starts.
    pub best: Option<Outcome>,
    /// Environment steps simulated so far.
    pub steps: u64,
}

/// What a round of a search does.
///
/// ```
/// use friq::workflow::Observer;
/// use friq::workflow::reduction::{Progress, Stage};
///
/// /// Prints when forward selection starts validating its result.
/// struct Validating;
/// impl Observer for Validating {
///     fn reduction_progress(&self, progress: &Progress) {
///         if progress.stage == Stage::Validating {
///             println!("validating {} rules", progress.rules);
///         }
///     }
/// }
/// # let _ = Validating;
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Tries rules to add.
    Adding,
    /// Tries rules to leave out.
    Removing,
    /// Runs a result on the held-out starts.
    Validating,
}

impl std::fmt::Display for Progress {
    /// "round 3, adding to 2 rules: 6804 candidates, 1234 judgements, best so far success 72/100,
    /// mean 874 steps, mean reward 1061.7; 19.5 M steps"
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let what = match self.stage {
            Stage::Adding => "adding to",
            Stage::Removing => "leaving out one of",
            Stage::Validating => "validating",
        };
        write!(
            f,
            "round {}, {what} {} rules: {} candidates, {} judgements",
            self.round, self.rules, self.candidates, self.judged
        )?;
        if let Some(b) = self.best {
            write!(f, ", best so far {b}")?;
        }
        write!(f, "; {:.1} M steps", self.steps as f64 / 1e6)
    }
}

/// Watches a reduction: told of every trial, asked whether to stop (Ctrl-C in the CLI).
pub trait TrialObserver: Sync {
    /// After every trial, with the rules of the current rule-base.
    fn trial(&self, _trial: &Trial, _rules_left: usize) {}
    /// While candidates are judged (forward selection), often: keep it cheap.
    fn progress(&self, _progress: &Progress) {}
    /// Asked before every batch of candidates; `true` ends the reduction with what was
    /// accepted so far ([`Event::Stopped`]).
    fn stop_requested(&self) -> bool {
        false
    }
}

impl<F: Fn(&Trial, usize) + Sync> TrialObserver for F {
    fn trial(&self, trial: &Trial, rules_left: usize) {
        self(trial, rules_left)
    }
}

/// The accept thresholds (docs/friq-spec.md 5, Q20). \[C\] hard-wires tolerance 0 for strategies
/// 1-2; friq takes `reduction_tolerance` in both modes, and the benchmark seeds set 0, so the
/// reference reductions come out as \[C\]'s. Rewards are compared at full precision (Q14:
/// \[M\] saw q rounded to 5 digits).
///
/// ```
/// use friq::model::Compat;
/// use friq::workflow::reduction::Criteria;
///
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let criteria = friq::ReduceConfig::from_rulebase(&rb)?.criteria();
/// assert_eq!(
///     (criteria.success_above, criteria.tolerance, criteria.compat),
///     (0.0, 0.0, Compat::Reference)
/// );
/// // A test of my own: any reward above 0 passes, judged on the starts at 95%.
/// let mine = Criteria {
///     tolerance: f64::INFINITY,
///     success_rate: Some(0.95),
///     ..criteria
/// };
/// let config = friq::ReduceConfig::new(mine, vec![(-8.0, 8.0); 5])?;
/// assert_eq!(config.criteria().success_rate, Some(0.95));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Criteria {
    /// R_good: a successful episode has a reward above it.
    pub success_above: f64,
    /// The accepted reward change; `inf` accepts any reward above R_good.
    pub tolerance: f64,
    /// Reference mode applies \[C\]'s equal-steps test to strategies 1-2; clean mode uses
    /// steps <= steps_inc everywhere.
    pub compat: Compat,
    /// `reduction_success_rate`: the success rate a candidate must reach. `None` asks for
    /// the input's. The reference test (one episode, `None`) does not look at it; see
    /// [`Criteria::judges_starts`].
    pub success_rate: Option<f64>,
    /// `reduction_mean_above`: the mean reward a candidate must reach over its episodes
    /// (e.g. the task's threshold, [`crate::env::threshold`]), or keep when the input's is
    /// lower; `None` asks for none. Setting it judges by the starts, as `success_rate` does.
    pub mean_above: Option<f64>,
}

impl Criteria {
    /// Whether candidates are judged by their success rate and mean reward over the run's
    /// starts (docs/friq-spec.md 9) rather than by the reference's one-episode test
    /// (docs/friq-spec.md 5): when the baseline ran more than one episode or a success rate
    /// is set.
    pub fn judges_starts(&self, baseline: &Outcome) -> bool {
        baseline.episodes() > 1 || self.success_rate.is_some() || self.mean_above.is_some()
    }
}

/// Everything a reduction needs besides the rules and the oracle, checked when built (the
/// linfa way: private fields, a checked constructor, `with_*` setters that check too).
///
/// ```
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let config = friq::ReduceConfig::from_rulebase(&rb)?.with_seed(7);
/// assert_eq!((config.seed(), config.criteria().success_above), (7, 0.0));
/// assert!(config.with_similar_distance(-1.0).is_err());
/// # Ok::<(), friq::Diagnostics>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ReduceConfig {
    criteria: Criteria,
    seed: u64,
    bounds: Vec<(f64, f64)>,
    similar_distance: f64,
    then: Option<Strategy>,
}

impl ReduceConfig {
    /// The similar-rule distance of strategies 5 and 10-13 in the framework.
    pub const DEFAULT_SIMILAR_DISTANCE: f64 = 0.1;

    /// A configuration with seed 0, the default similar distance and no secondary strategy.
    /// `bounds` are the universe bounds of every antecedent dimension, states then action
    /// (centroid clipping).
    ///
    /// # Errors
    /// A non-finite `success_above`, a success rate outside [0, 1], a NaN or negative
    /// tolerance, or bounds that are not finite and ordered.
    pub fn new(criteria: Criteria, bounds: Vec<(f64, f64)>) -> Result<ReduceConfig, Error> {
        let invalid = |m: String| Err(Error::new(ErrorKind::InvalidValue, m));
        if !criteria.success_above.is_finite() {
            return invalid(format!(
                "`success_above` must be a finite number, got {}",
                crate::number::format(criteria.success_above)
            ));
        }
        if let Some(rate) = criteria.success_rate.filter(|r| !(0.0..=1.0).contains(r)) {
            return invalid(format!(
                "`reduction_success_rate` must be in [0, 1], got {}",
                crate::number::format(rate)
            ));
        }
        if let Some(m) = criteria.mean_above.filter(|m| !m.is_finite()) {
            return invalid(format!(
                "`reduction_mean_above` must be a finite number, got {}",
                crate::number::format(m)
            ));
        }
        if criteria.tolerance.is_nan() || criteria.tolerance < 0.0 {
            return invalid(format!(
                "`reduction_tolerance` must be 0 or more (`inf` accepts any change), got {}",
                crate::number::format(criteria.tolerance)
            ));
        }
        if let Some(i) = bounds
            .iter()
            .position(|(lo, hi)| !(lo.is_finite() && hi.is_finite() && lo <= hi))
        {
            return invalid(format!(
                "dimension {} has universe bounds that are not finite and ordered",
                i + 1
            ));
        }
        Ok(ReduceConfig {
            criteria,
            seed: 0,
            bounds,
            similar_distance: Self::DEFAULT_SIMILAR_DISTANCE,
            then: None,
        })
    }

    /// The configuration a rule file's settings give: `success_above`, `reduction_tolerance`
    /// (default 0), `compat`, `reduction_success_rate` (default none: the input's),
    /// `reduction_mean_above` (default none), `seed`
    /// (default 0), and the dimensions' universes. The judging episodes themselves
    /// (`reduction_episodes`, `reduction_horizon`) are the oracle's ([`EpisodeOracle`]).
    ///
    /// # Errors
    /// No `success_above`, or a value [`ReduceConfig::new`] refuses.
    pub fn from_rulebase(rb: &RuleBase) -> Result<ReduceConfig, Error> {
        let s = &rb.settings;
        let success_above = s.number(SettingName::SuccessAbove).ok_or_else(|| {
            Error::new(
                ErrorKind::Missing,
                "reduction needs the setting `success_above` (R_good)",
            )
        })?;
        let criteria = Criteria {
            success_above,
            tolerance: s.number(SettingName::ReductionTolerance).unwrap_or(0.0),
            compat: s.compat(),
            success_rate: s.number(SettingName::ReductionSuccessRate),
            mean_above: s.number(SettingName::ReductionMeanAbove),
        };
        // The seed setting is checked to be a whole number up to 2^53: an exact cast.
        let seed = s.number(SettingName::Seed).unwrap_or(0.0) as u64;
        Ok(
            ReduceConfig::new(criteria, rb.dimensions().map(|d| d.bounds()).collect())?
                .with_seed(seed),
        )
    }

    /// The k-means seed (strategies 14-21).
    pub fn with_seed(mut self, seed: u64) -> ReduceConfig {
        self.seed = seed;
        self
    }

    /// The similar-rule distance of strategies 5 and 10-13.
    ///
    /// # Errors
    /// A distance that is not finite and above 0.
    pub fn with_similar_distance(mut self, distance: f64) -> Result<ReduceConfig, Error> {
        if !(distance.is_finite() && distance > 0.0) {
            return Err(Error::new(
                ErrorKind::InvalidValue,
                format!(
                    "the similar-rule distance must be above 0, got {}",
                    crate::number::format(distance)
                ),
            ));
        }
        self.similar_distance = distance;
        Ok(self)
    }

    /// The strategy (6-13) that antecedent-redundancy hands over to; without one it stops
    /// after its walk.
    ///
    /// # Errors
    /// A strategy outside 6-13.
    pub fn with_then(mut self, then: Strategy) -> Result<ReduceConfig, Error> {
        if !then.is_secondary() {
            return Err(Error::new(
                ErrorKind::InvalidValue,
                format!("antecedent-redundancy can hand over to strategies 6-13, not `{then}`"),
            ));
        }
        self.then = Some(then);
        Ok(self)
    }

    /// The accept thresholds.
    pub fn criteria(&self) -> Criteria {
        self.criteria
    }

    /// The k-means seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The similar-rule distance.
    pub fn similar_distance(&self) -> f64 {
        self.similar_distance
    }

    /// The secondary strategy of antecedent-redundancy.
    pub fn then(&self) -> Option<Strategy> {
        self.then
    }
}

/// Reduce `rules` with `strategy`, asking `oracle` about every candidate and telling
/// `observer` of every trial.
///
/// # Errors
/// No rules, or an error of the oracle.
pub fn run(
    rules: &[Rule],
    strategy: Strategy,
    config: &ReduceConfig,
    oracle: &dyn Oracle,
    observer: Option<&dyn TrialObserver>,
) -> Result<Report, Error> {
    if rules.is_empty() {
        return Err(Error::new(
            ErrorKind::InvalidValue,
            "the rule-base has no rules to reduce",
        ));
    }
    let ctx = Context {
        seed: config.seed,
        bounds: config.bounds.clone(),
        similar: config.similar_distance,
        secondary: config.then,
        first_new_id: rules.len(),
    };
    if strategy == Strategy::ForwardSelection {
        return forward::run(rules, config, oracle, observer);
    }
    let input = RuleList::numbered(rules);
    let mut frame = Frame::start(strategy, config.criteria, input, oracle, observer)?;
    frame.run(plan(strategy, &ctx), &ctx)?;
    Ok(Report {
        strategy,
        secondary: config
            .then
            .filter(|_| strategy == Strategy::AntecedentRedundancy),
        input_rules: rules.len(),
        result: frame.current,
        before: frame.before,
        after: frame.after,
        trials: frame.trials,
        events: frame.events,
        validation: None,
        steps: None,
    })
}

/// Run every strategy on the same input, in parallel; reports in number order with the wall
/// time of each run.
pub fn run_all(
    rules: &[Rule],
    config: &ReduceConfig,
    oracle: &dyn Oracle,
) -> Vec<(Strategy, Result<Report, Error>, Duration)> {
    Strategy::ALL
        .par_iter()
        .map(|&s| {
            let start = Instant::now();
            let report = run(rules, s, config, oracle, None);
            (s, report, start.elapsed())
        })
        .collect()
}

/// The plan of a strategy.
fn plan(strategy: Strategy, ctx: &Context) -> Box<dyn Plan> {
    use Strategy::*;
    match strategy {
        MinQ | MaxQ => Box::new(by_q::ByQ::new(strategy == MaxQ)),
        HalfGroupRemoval => Box::new(half_group::HalfGroup::new()),
        BuildMinAndMaxQ => Box::new(build_extremes::BuildExtremes::default()),
        AntecedentRedundancy => Box::new(antecedent_redundancy::AntecedentRedundancy::new(
            ctx.secondary.map(|s| eliminate::Eliminate::new(s, ctx)),
        )),
        EliminateDuplicatedFirst
        | EliminateDuplicatedMinQ
        | EliminateDuplicatedMaxQ
        | EliminateDuplicatedMergeMean
        | EliminateSimilarFirst
        | EliminateSimilarMinQ
        | EliminateSimilarMaxQ
        | EliminateSimilarMergeMean => Box::new(eliminate::Eliminate::new(strategy, ctx)),
        KmeansRemoveOne | KmeansRemoveMany | KmeansReplaceOne | KmeansReplaceMany => {
            Box::new(cluster_removal::ClusterRemoval::new(strategy, ctx))
        }
        KmeansBuildCentroid | KmeansBuildMinAndMaxQ | KmeansBuildMaxAbsQ | KmeansBuildMinAbsQ => {
            Box::new(cluster_build::ClusterBuild::new(strategy, ctx))
        }
        ClusterHierarchical => Box::new(hierarchical::Hierarchical::default()),
        ForwardSelection => unreachable!("forward selection has its own driver (`forward::run`)"),
    }
}
