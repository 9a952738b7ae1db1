//! Judging elsewhere: a [`RemoteJudge`] runs a candidate's judging episodes where its caller
//! decides (the workers of a Python executor, `friq.reduce(executor=)`), and [`RemoteOracle`]
//! is the [`Oracle`] that asks it. The episodes are the ones [`super::EpisodeOracle`] runs in
//! process (the same starts, horizon and policy), so a reduction judged elsewhere is the same
//! reduction.

use std::sync::Arc;

use super::{Oracle, Outcome, RuleList};
use crate::error::Error;
use crate::learn::{EpisodeOutcome, Problem};
use crate::model::RuleBase;

/// Runs the judging episodes of a candidate rule-base somewhere else.
///
/// `episodes(rb, seed, starts)` must give the greedy episodes of `rb` from the starts
/// `0..starts` of `seed` (episode i reset with [`crate::env::episode_seed`]`(seed, i)`), of at
/// most its `max_steps` steps each, in start order: what `friq evaluate --seed SEED --episodes
/// STARTS` runs. It is called from several threads at once, one candidate each.
///
/// ```
/// use std::sync::Arc;
/// use friq::workflow::{EpisodeOutcome, EvaluateOptions, RemoteJudge, Runner};
///
/// /// Judges in this process; a real judge sends `friq::print(rb)` to a worker, which parses
/// /// it and runs these episodes on an environment of its own.
/// struct Here;
/// impl RemoteJudge for Here {
///     fn episodes(&self, rb: &friq::RuleBase, seed: u64, starts: usize) -> Result<Vec<EpisodeOutcome>, friq::Error> {
///         let options = EvaluateOptions::new(starts)?.seed(seed).worst(starts);
///         let e = friq::workflow::evaluate(rb, &options).map_err(|d| d.errors()[0].clone())?;
///         let mut runs = e.worst.clone();
///         runs.sort_by_key(|r| r.episode);
///         Ok(runs.iter().map(|r| EpisodeOutcome { steps: r.steps, reward: r.reward, success: r.success }).collect())
///     }
/// }
/// let rb = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// let dir = tempfile::tempdir()?;
/// let out = dir.path().join("reduced.frb");
/// let config = friq::ReduceConfig::from_rulebase(&rb)?;
/// let strategy = friq::Strategy::MinQ;
/// let here = Runner::new().judge(Arc::new(Here)).reduce_to_file(&rb, strategy, &config, &out)?;
/// let alone = Runner::new().reduce_to_file(&rb, strategy, &config, &out)?;
/// assert_eq!(here.rulebase.rules, alone.rulebase.rules);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub trait RemoteJudge: Send + Sync {
    /// The episodes of `rb` from the first `starts` starts of `seed`, in start order.
    ///
    /// # Errors
    /// Whatever kept an episode from running (an environment's error, a worker that died).
    fn episodes(
        &self,
        rb: &RuleBase,
        seed: u64,
        starts: usize,
    ) -> Result<Vec<EpisodeOutcome>, Error>;
}

/// The oracle of a reduction whose episodes a [`RemoteJudge`] runs: each candidate is the
/// template with the candidate's rules, judged on the template's starts.
pub(crate) struct RemoteOracle {
    judge: Arc<dyn RemoteJudge>,
    /// The judging problem in this process: forward selection judges its candidate sets by
    /// policy table on it ([`Oracle::judging`]).
    problem: Problem,
    /// The rule-base the candidates come from, with `max_steps` at the reduction's horizon.
    template: RuleBase,
    /// The starts that run: `episodes`, or 1 when every episode starts alike.
    starts: usize,
    /// The judging episodes N (`reduction_episodes`).
    episodes: usize,
}

impl RemoteOracle {
    /// The oracle judging candidates of `template` (already at the judging horizon, as
    /// `problem` is) on `episodes` starts, or on one when every episode starts alike.
    pub(crate) fn new(
        judge: Arc<dyn RemoteJudge>,
        problem: Problem,
        template: RuleBase,
        episodes: usize,
    ) -> RemoteOracle {
        let starts = if problem.fixed_start() { 1 } else { episodes };
        RemoteOracle {
            judge,
            problem,
            template,
            starts,
            episodes,
        }
    }
}

impl Oracle for RemoteOracle {
    fn judging(&self) -> Option<(&Problem, &RuleBase)> {
        Some((&self.problem, &self.template))
    }

    fn evaluate(&self, rules: &RuleList) -> Result<Outcome, Error> {
        let mut rb = self.template.clone();
        rb.rules = rules.to_rules();
        let seed = self.problem.config().seed();
        let mut runs = self.judge.episodes(&rb, seed, self.starts)?;
        if runs.len() != self.starts {
            return Err(Error::new(
                crate::ErrorKind::Environment,
                format!(
                    "the judge ran {} episodes of a candidate, {} were asked for",
                    runs.len(),
                    self.starts
                ),
            ));
        }
        if runs.len() < self.episodes {
            runs = vec![runs[0]; self.episodes];
        }
        Ok(Outcome::over(&runs).expect("at least one episode"))
    }
}
