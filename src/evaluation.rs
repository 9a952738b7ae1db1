//! Judging a rule-base by its behaviour: N greedy episodes from seeded starts, no learning
//! (`friq evaluate`). Episode i starts from `reset(episode_seed(S, i))` (docs/friq-spec.md 9), so
//! the same seed gives the same starts, the same episodes and the same figures, and a seed
//! that training did not use gives starts it never saw.
//!
//! The one evaluation layer: it stands below [`crate::workflow`] (which re-exports it and
//! whose [`Runner`](crate::workflow::Runner) runs it in other sessions), so `diff` and the
//! pipeline steps judge rule-bases through the same episodes.

use serde::Serialize;

use crate::env;
use crate::env::SessionFactory;
use crate::error::{Diagnostics, Error, ErrorKind};
use crate::five::Engine;
use crate::learn::{Backend, Construction, EpisodeOutcome, Evaluator, Problem, StepRecord};
use crate::model::{RuleBase, SettingName, SettingValue};

/// How to evaluate, checked: built with [`EvaluateOptions::new`] and its setters.
///
/// ```
/// use friq::workflow::EvaluateOptions;
///
/// let options = EvaluateOptions::new(200)?.seed(99).max_steps(10_000)?.worst(3);
/// assert!(EvaluateOptions::new(0).is_err());
/// # let _ = options;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct EvaluateOptions {
    episodes: usize,
    seed: Option<u64>,
    max_steps: Option<usize>,
    worst: usize,
    first: usize,
}

impl EvaluateOptions {
    /// `episodes` episodes (at least 1) from the rule-base's own `seed` and `max_steps`,
    /// listing the 5 worst starts.
    ///
    /// # Errors
    /// No episodes.
    pub fn new(episodes: usize) -> Result<EvaluateOptions, Error> {
        if episodes == 0 {
            return Err(Error::new(
                ErrorKind::InvalidValue,
                "`episodes` must be at least 1",
            ));
        }
        Ok(EvaluateOptions {
            episodes,
            seed: None,
            max_steps: None,
            worst: 5,
            first: 0,
        })
    }

    /// The seed S of the starts (default: the file's `seed` setting).
    pub fn seed(mut self, seed: u64) -> EvaluateOptions {
        self.seed = Some(seed);
        self
    }

    /// The horizon H (default: the file's `max_steps`).
    ///
    /// # Errors
    /// `0`.
    pub fn max_steps(mut self, steps: usize) -> Result<EvaluateOptions, Error> {
        if steps == 0 {
            return Err(Error::new(
                ErrorKind::InvalidValue,
                "`max_steps` must be at least 1",
            ));
        }
        self.max_steps = Some(steps);
        Ok(self)
    }

    /// How many of the worst starts to list.
    pub fn worst(mut self, n: usize) -> EvaluateOptions {
        self.worst = n;
        self
    }

    /// Run the starts from the `first`-th (0-based) on: episodes `first + 1` to `first +
    /// episodes`, as those episodes of a longer evaluation with the same seed run (default 0).
    /// A part of an evaluation split over workers.
    pub fn first(mut self, first: usize) -> EvaluateOptions {
        self.first = first;
        self
    }
}

/// The smallest, mean and largest of a quantity over the episodes.
///
/// ```
/// let rb = friq::load("rulebases/pong.frb".as_ref())?;
/// let e = friq::workflow::evaluate(&rb, &friq::workflow::EvaluateOptions::new(5)?)?;
/// assert!(e.steps.min <= e.steps.mean && e.steps.mean <= e.steps.max);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stats {
    /// The mean, summed in episode order.
    pub mean: f64,
    /// The smallest value.
    pub min: f64,
    /// The largest value.
    pub max: f64,
}

/// One evaluated episode's start.
///
/// ```
/// use friq::workflow::{EvaluateOptions, evaluate};
///
/// let rb = friq::load("rulebases/pong.frb".as_ref())?;
/// let e = evaluate(&rb, &EvaluateOptions::new(10)?.seed(3).worst(2))?;
/// for start in &e.worst {
///     println!("episode {} (seed {}) from {:?}: {} steps", start.episode, start.seed, start.start, start.steps);
/// }
/// assert_eq!(e.worst.len(), 2);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EpisodeStart {
    /// 1-based episode number.
    pub episode: usize,
    /// The seed its `reset` received.
    pub seed: u64,
    /// The first observation.
    pub start: Vec<f64>,
    /// Steps run.
    pub steps: usize,
    /// The episode's reward.
    pub reward: f64,
    /// Whether it succeeded (reward above `success_above`).
    pub success: bool,
}

/// What `friq evaluate` reports (its JSON form, field for field).
///
/// ```
/// use friq::workflow::{EvaluateOptions, evaluate};
///
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let e = evaluate(&rb, &EvaluateOptions::new(20)?)?;
/// // Cart-pole starts at the same state every episode: one verdict, 20 times.
/// assert!(e.fixed_start);
/// assert_eq!(e.successes, 0); // the seed's 32 rules do not balance the pole yet
/// println!("{}", serde_json::to_string(&e)?);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// The rule-base's name.
    pub rulebase: String,
    /// The environment.
    pub environment: String,
    /// The seed S of the starts.
    pub seed: u64,
    /// The horizon.
    pub max_steps: usize,
    /// Episodes run.
    pub episodes: usize,
    /// Episodes that succeeded.
    pub successes: usize,
    /// `successes / episodes`.
    pub success_rate: f64,
    /// The 95% Wilson score interval of the success rate, `[low, high]`.
    pub success_interval: [f64; 2],
    /// Steps per episode.
    pub steps: Stats,
    /// Reward per episode.
    pub reward: Stats,
    /// The worst episodes: failures first, then the fewest steps, then the lowest reward.
    pub worst: Vec<EpisodeStart>,
    /// Whether every episode starts in the same state (a deterministic environment without
    /// `start` ranges): then every episode is the same one, and the success rate is that
    /// episode's verdict, not an estimate (its interval says nothing).
    pub fixed_start: bool,
    /// The success threshold on the mean reward the environment declares
    /// ([`Problem::reward_threshold`]; absent from the JSON when it declares none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reward_threshold: Option<f64>,
    /// Whether the mean reward meets the threshold (absent without a threshold): the task is
    /// solved by its own bar.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solved: Option<bool>,
}

impl Evaluation {
    /// The verdict against the environment's threshold in words, `None` without one:
    /// "solved: the mean reward 500 meets the threshold 475", or with both figures when it
    /// misses, "not solved: every start succeeds, but the mean reward -133.83 misses the
    /// threshold -110".
    pub fn threshold_verdict(&self) -> Option<String> {
        self.reward_threshold
            .map(|t| threshold_verdict(self.successes, self.episodes, self.reward.mean, t))
    }
}

/// "solved: the mean reward M meets the threshold T" when `mean >= threshold`, else "not
/// solved: ..." with the successes ("every start succeeds, but the mean reward M misses the
/// threshold T"; "3 of 100 starts succeed and the mean reward M misses the threshold T").
pub fn threshold_verdict(successes: usize, episodes: usize, mean: f64, threshold: f64) -> String {
    let (m, t) = (
        crate::number::format(mean),
        crate::number::format(threshold),
    );
    if mean >= threshold {
        return format!("solved: the mean reward {m} meets the threshold {t}");
    }
    let starts = match (successes, episodes) {
        (_, 1) if successes == 1 => "the episode succeeds, but".to_owned(),
        (s, n) if s == n => "every start succeeds, but".to_owned(),
        (s, n) => format!("{s} of {n} starts succeed and"),
    };
    format!("not solved: {starts} the mean reward {m} misses the threshold {t}")
}

pub use crate::interval::wilson_interval;

/// Runs the episodes. O(episodes × steps) greedy decisions.
///
/// ```
/// use friq::workflow::{EvaluateOptions, evaluate};
///
/// let rb = friq::load("rulebases/pong.frb".as_ref())?;
/// let e = evaluate(&rb, &EvaluateOptions::new(20)?.seed(2026))?;
/// let [low, high] = e.success_interval;
/// println!("{} of {} ({low:.2} to {high:.2})", e.successes, e.episodes);
/// assert_eq!(e, evaluate(&rb, &EvaluateOptions::new(20)?.seed(2026))?); // same seed, same figures
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// A rule-base that cannot run (settings, environment, rules FIVE cannot load), or an
/// environment that failed (naming the episode and step).
pub fn evaluate(rb: &RuleBase, options: &EvaluateOptions) -> Result<Evaluation, Diagnostics> {
    evaluate_in(rb, None, options, None)
}

/// What [`traced_episodes`] calls after every step: the 0-based episode and the step.
pub type OnStep<'a> = &'a mut dyn FnMut(usize, &StepRecord<'_>);

/// Greedy episodes of `rb` in `problem`, step by step, as `friq run` and rule usage drive
/// them: episode k (0-based, each of `episodes`) starts where learning's episode k started
/// ([`Problem::episode_seed`]), and every step goes to `on_step` with k. The outcomes in
/// order.
///
/// # Errors
/// A rule-base FIVE cannot load, or an environment that failed (the error names the
/// episode as 1, as [`Evaluator::run_traced`] does).
pub fn traced_episodes(
    problem: &Problem,
    rb: &RuleBase,
    episodes: std::ops::Range<usize>,
    mut on_step: Option<OnStep<'_>>,
) -> Result<Vec<EpisodeOutcome>, Error> {
    let mut evaluator = Evaluator::new(problem, rb, Backend::Cached)?;
    episodes
        .map(|k| {
            let seed = problem.episode_seed(k);
            match on_step.as_mut() {
                Some(f) => {
                    let mut step = |s: &StepRecord<'_>| f(k, s);
                    evaluator.run_traced(problem, None, seed, Some(&mut step))
                }
                None => evaluator.run_traced(problem, None, seed, None),
            }
        })
        .collect()
}

/// [`evaluate`] (in `sessions` when given) of the rule-base `learner` learned, `rb` being
/// what it learned ([`Construction::rulebase`], the environment maybe relocated): the episodes run
/// on the learner's engine and weight cache, so the states it has seen cost no new weights.
/// The same figures as [`evaluate`] on `rb`: the cache answers with the engine's bits, and
/// the learner's rules are checked to be those of `rb` (a fresh evaluator otherwise).
///
/// # Errors
/// As [`evaluate`].
pub(crate) fn evaluate_learned(
    rb: &RuleBase,
    learner: Construction,
    sessions: Option<SessionFactory>,
    options: &EvaluateOptions,
) -> Result<Evaluation, Diagnostics> {
    evaluate_in(rb, sessions, options, Some(learner))
}

/// [`evaluate`] (in `sessions` when given), on `learner`'s engine when it holds the rules of
/// `rb`.
pub(crate) fn evaluate_in(
    rb: &RuleBase,
    sessions: Option<SessionFactory>,
    options: &EvaluateOptions,
    learner: Option<Construction>,
) -> Result<Evaluation, Diagnostics> {
    let mut rb = rb.clone();
    if let Some(h) = options.max_steps {
        rb.settings
            .set(SettingName::MaxSteps, SettingValue::Number(h as f64));
    }
    let problem = Problem::builder(&rb).sessions(sessions).build()?;
    let seed = options.seed.unwrap_or(problem.config().seed());
    let mut evaluator = match learner {
        Some(learner) if same_rules(learner.engine(), &rb) => learner.into_evaluator(&problem),
        _ => Evaluator::new(&problem, &rb, Backend::Cached)?,
    };
    let mut runs = Vec::with_capacity(options.episodes);
    for i in options.first..options.first + options.episodes {
        let episode_seed = env::episode_seed(seed, i as u64);
        let mut start = Vec::new();
        let mut first = |r: &StepRecord<'_>| {
            if r.step == 1 {
                start = r.state.to_vec();
            }
        };
        let o = evaluator
            .run_episode(&problem, None, Some(episode_seed), Some(&mut first))
            .map_err(|f| f.into_error(i + 1))?;
        runs.push(EpisodeStart {
            episode: i + 1,
            seed: episode_seed,
            start,
            steps: o.steps,
            reward: o.reward,
            success: o.success,
        });
    }
    Ok(summarise(&rb, &problem, seed, runs, options.worst))
}

/// Whether `engine` holds the rules of `rb` in order, bit for bit, with its Shepard power:
/// then it is the engine [`Evaluator::new`] would load from `rb`. O(rules × dimensions).
fn same_rules(engine: &Engine, rb: &RuleBase) -> bool {
    let n = rb.states.len();
    let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
    engine.len() == rb.rules.len()
        && engine.dims() == n + 1
        && same(engine.power(), rb.shepard_power())
        && rb.rules.iter().enumerate().all(|(r, rule)| {
            same(engine.qs()[r], rule.q)
                && rule
                    .antecedents()
                    .enumerate()
                    .all(|(k, a)| engine.antecedent(r, k).is_some_and(|e| same(e, a)))
        })
}

fn summarise(
    rb: &RuleBase,
    problem: &Problem,
    seed: u64,
    runs: Vec<EpisodeStart>,
    worst: usize,
) -> Evaluation {
    let n = runs.len();
    let successes = runs.iter().filter(|r| r.success).count();
    let stats = |f: &dyn Fn(&EpisodeStart) -> f64| {
        let (mut min, mut max) = (f64::INFINITY, f64::NEG_INFINITY);
        for r in &runs {
            let v = f(r);
            min = min.min(v);
            max = max.max(v);
        }
        Stats {
            mean: crate::number::mean(runs.iter().map(f)),
            min,
            max,
        }
    };
    let steps = stats(&|r| r.steps as f64);
    let reward = stats(&|r| r.reward);
    let fixed_start = problem.fixed_start();
    let mut order: Vec<&EpisodeStart> = runs.iter().collect();
    order.sort_by(|a, b| {
        (a.success, a.steps)
            .cmp(&(b.success, b.steps))
            .then(a.reward.total_cmp(&b.reward))
            .then(a.episode.cmp(&b.episode))
    });
    Evaluation {
        rulebase: rb.name.clone(),
        environment: problem.env_name().to_owned(),
        seed,
        max_steps: problem.config().max_steps(),
        episodes: n,
        successes,
        success_rate: successes as f64 / n as f64,
        success_interval: wilson_interval(successes, n),
        steps,
        reward,
        worst: order.into_iter().take(worst).cloned().collect(),
        fixed_start,
        reward_threshold: problem.reward_threshold(),
        solved: problem.reward_threshold().map(|t| reward.mean >= t),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::Learner;

    #[test]
    fn the_learner_s_cache_gives_the_figures_of_a_fresh_evaluation() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("rulebases/cartpole.frb");
        let seed = crate::check::load(&path).unwrap();
        let mut learner = Learner::new(&seed, Backend::Cached).unwrap();
        for _ in 0..5 {
            learner.episode().unwrap();
        }
        let learned = learner.rulebase(&seed);
        assert!(learned.rules.len() > seed.rules.len(), "rules were learned");
        let learner = Construction::One(learner);
        assert!(
            same_rules(learner.engine(), &learned),
            "the learner's engine is reused"
        );
        let one = EvaluateOptions::new(1).unwrap();
        let fresh = evaluate(&learned, &one).unwrap();
        assert_eq!(
            evaluate_learned(&learned, learner, None, &one).unwrap(),
            fresh
        );
        // Other rules (one q changed) are not the learner's: a fresh evaluator runs them.
        let mut other = learned.clone();
        other.rules[0].q += 1.0;
        let mut learner = Learner::new(&seed, Backend::Cached).unwrap();
        for _ in 0..5 {
            learner.episode().unwrap();
        }
        assert!(same_rules(learner.engine(), &learned));
        assert!(!same_rules(learner.engine(), &other));
        let learner = Construction::One(learner);
        let changed = evaluate(&other, &one).unwrap();
        assert_eq!(
            evaluate_learned(&other, learner, None, &one).unwrap(),
            changed
        );
    }

    #[test]
    fn parts_from_first_are_the_episodes_of_the_whole() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("rulebases/cartpole.frb");
        let rb = crate::check::load(&path).unwrap();
        let all = |n: usize, first: usize| {
            let options = EvaluateOptions::new(n)
                .unwrap()
                .seed(7)
                .worst(n)
                .first(first);
            let mut runs = evaluate(&rb, &options).unwrap().worst;
            runs.sort_by_key(|r| r.episode);
            runs
        };
        let whole = all(5, 0);
        let mut parts = all(2, 0);
        parts.extend(all(3, 2));
        assert_eq!(parts, whole);
        assert_eq!(
            whole.iter().map(|r| r.episode).collect::<Vec<_>>(),
            [1, 2, 3, 4, 5]
        );
        assert_ne!(whole[0].seed, whole[2].seed);
    }

    #[test]
    fn the_threshold_verdict_states_both_figures() {
        assert_eq!(
            threshold_verdict(100, 100, 500.0, 475.0),
            "solved: the mean reward 500 meets the threshold 475"
        );
        assert_eq!(
            threshold_verdict(100, 100, -133.8, -110.0),
            "not solved: every start succeeds, but the mean reward -133.8 misses the threshold -110"
        );
        assert_eq!(
            threshold_verdict(3, 100, 200.5, 475.0),
            "not solved: 3 of 100 starts succeed and the mean reward 200.5 misses the threshold 475"
        );
        // Exactly at the threshold is solved (Gymnasium: mean reward >= reward_threshold).
        assert!(threshold_verdict(0, 10, -110.0, -110.0).starts_with("solved"));
    }
}
