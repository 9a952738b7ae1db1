//! Greedy evaluation without learning (docs/friq-spec.md 5 "Frame"): the episode of 3.4 with no
//! updates, for `friq run` and for rule-base reduction.
//!
//! An [`Evaluator`] loads a rule-base once and can then run any number of episodes on it or
//! on any subset of its rules (rules removed, order kept — what MIN_Q, MAX_Q and
//! HALF_GROUP_REMOVAL test). With the weight cache no episode computes a distance or a power
//! for a state it has seen before, whichever rules are left out, and a warm episode does not
//! allocate. Consequents may be changed freely between episodes ([`Evaluator::qs_mut`]);
//! other changes go through [`Evaluator::set_engine`].

use crate::env::Session;
use crate::error::Error;
use crate::five::{ActionSet, Engine, ExactHit, FiveError};
use crate::inference::{EnginePath, Interpolator};
use crate::model::{Rule, RuleBase};

use super::cache::Rules;
use super::episode::{
    self, Buffers, EpisodeOutcome, Failure, Policy, QOutOfRange, StepRecord, Transition, first_max,
};
use super::problem::Problem;
use super::qvalues::{Backend, QValues};
use super::replay::{self, Generation, Run, Trajectory};

/// A policy choosing greedily through a closure and never learning.
struct Greedy<F>(F);

impl<F: FnMut(&[f64]) -> (usize, f64)> Policy for Greedy<F> {
    fn select(&mut self, state: &[f64]) -> (usize, f64) {
        (self.0)(state)
    }

    fn observe(&mut self, _: &Transition<'_>) -> Result<(), QOutOfRange> {
        Ok(())
    }
}

/// Runs greedy episodes on a rule-base and its subsets, reusing caches across calls.
///
/// An evaluator opens its environment session on first use and keeps it; a clone opens its
/// own.
#[derive(Debug)]
pub struct Evaluator {
    engine: Engine,
    actions: ActionSet,
    backend: Backend,
    /// Exact hits by the run's `compat` (docs/friq-spec.md 2.9, Q9).
    policy: ExactHit,
    q: QValues,
    active: Vec<usize>,
    buffers: Buffers,
    /// The consequents' identity: a trajectory replays only on the q it was recorded with.
    generation: Generation,
    session: Option<Box<dyn Session>>,
    /// Bytes the weight cache may hold (`cache_limit`).
    cache_limit: usize,
}

impl Clone for Evaluator {
    fn clone(&self) -> Evaluator {
        Evaluator {
            engine: self.engine.clone(),
            actions: self.actions.clone(),
            backend: self.backend,
            policy: self.policy,
            q: self.q.clone(),
            active: self.active.clone(),
            buffers: self.buffers.clone(),
            generation: self.generation,
            session: None,
            cache_limit: self.cache_limit,
        }
    }
}

/// The evaluator's session, opened on first use.
fn session<'s>(
    slot: &'s mut Option<Box<dyn Session>>,
    problem: &Problem,
) -> Result<&'s mut dyn Session, Error> {
    if slot.is_none() {
        *slot = Some(problem.open()?);
    }
    Ok(&mut **slot.as_mut().expect("just opened"))
}

impl Evaluator {
    /// An evaluator for the rules of `rb` on `problem` (made from `rb` or a rule-base with
    /// the same dimensions and environment).
    ///
    /// # Errors
    /// A rule-base FIVE cannot load.
    pub fn new(problem: &Problem, rb: &RuleBase, backend: Backend) -> Result<Evaluator, Error> {
        let (engine, actions) = Interpolator::new(rb, EnginePath::Auto)?.into_parts();
        Ok(Evaluator::from_engine(problem, engine, actions, backend))
    }

    /// An evaluator for a loaded engine and its snapped action grid (e.g. from
    /// [`Interpolator::into_parts`]).
    pub fn from_engine(
        problem: &Problem,
        engine: Engine,
        actions: ActionSet,
        backend: Backend,
    ) -> Evaluator {
        let policy = problem.config().exact_hit();
        Evaluator {
            q: QValues::new(backend, &engine, &actions, policy)
                .with_cache_limit(problem.config().cache_limit()),
            cache_limit: problem.config().cache_limit(),
            policy,
            active: Vec::with_capacity(engine.len()),
            buffers: Buffers::new(problem.state_dims()),
            generation: Generation::fresh(),
            backend,
            engine,
            actions,
            session: None,
        }
    }

    /// An evaluator for the engine a learner ends with, keeping the learner's Q source (its
    /// weight cache answers every query with the bits of a fresh one: [`QCache`]'s entries are
    /// exact for the engine's rules, whatever it has seen).
    ///
    /// [`QCache`]: super::QCache
    pub(crate) fn from_learned(
        problem: &Problem,
        engine: Engine,
        actions: ActionSet,
        q: QValues,
    ) -> Evaluator {
        Evaluator {
            policy: problem.config().exact_hit(),
            cache_limit: problem.config().cache_limit(),
            active: Vec::with_capacity(engine.len()),
            buffers: Buffers::new(problem.state_dims()),
            generation: Generation::fresh(),
            backend: q.backend(),
            q,
            engine,
            actions,
            session: None,
        }
    }

    /// The rules evaluated.
    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    /// The consequents, to change between episodes (they are never cached).
    pub fn qs_mut(&mut self) -> &mut [f64] {
        self.generation = Generation::fresh();
        self.engine.qs_mut()
    }

    /// Replace the rules (e.g. after changing antecedents); the cache starts over.
    pub fn set_engine(&mut self, engine: Engine) {
        self.q = QValues::new(self.backend, &engine, &self.actions, self.policy)
            .with_cache_limit(self.cache_limit);
        self.engine = engine;
        self.generation = Generation::fresh();
    }

    /// One greedy episode on the rules `keep` (strictly increasing), recorded, and by replay
    /// of `reference` when it is given and usable: recorded on these q, containing every rule
    /// of `keep` and leaving out fewer rules than `keep` has (else replay would cost more than
    /// a full simulation). Bit-identical to [`Evaluator::run_subset`] either way
    /// ([`Trajectory`](crate::learn::Trajectory)). Without the weight cache there is nothing to replay with:
    /// the episode is simulated and not recorded.
    ///
    /// The episode starts from `reset` with the seed of the run's episode `start` (0-based,
    /// [`Problem::episode_seed`]); a trajectory replays only for the start it was recorded
    /// from.
    ///
    /// # Errors
    /// The environment failed.
    ///
    /// # Panics
    /// If `keep` is not strictly increasing below the number of rules.
    pub fn run_recorded(
        &mut self,
        problem: &Problem,
        start: usize,
        keep: &[usize],
        reference: Option<&Trajectory>,
    ) -> Result<(EpisodeOutcome, Option<Trajectory>), Error> {
        let n = self.engine.len();
        assert!(
            keep.windows(2).all(|p| p[0] < p[1]) && keep.last().is_none_or(|&r| r < n),
            "rule indices, strictly increasing"
        );
        let replayable = problem.restorable() && matches!(self.q, QValues::Cached(_));
        let seed = problem.episode_seed(start);
        if !replayable {
            let mut active = vec![false; n];
            keep.iter().for_each(|&r| active[r] = true);
            let o = self
                .run_episode(problem, Some(&active), seed, None)
                .map_err(|f| f.into_error(start + 1))?;
            return Ok((o, None));
        }
        let QValues::Cached(cache) = &mut self.q else {
            unreachable!("checked above")
        };
        let session = session(&mut self.session, problem)?;
        let mut run = Run {
            cache,
            engine: &self.engine,
            actions: &self.actions,
            generation: self.generation,
            keep,
        };
        let bits = replay::bitset(keep, n);
        let usable = reference.filter(|t| {
            t.is_of(self.generation)
                && t.seed() == seed
                && t.removed_for(&bits, keep.len())
                    .is_some_and(|r| r < keep.len())
        });
        let t = match usable {
            Some(t) => run.replay(problem, session, &mut self.buffers, t),
            None => run.record(problem, session, &mut self.buffers, seed),
        }
        .map_err(|f| f.into_error(start + 1))?;
        Ok((t.outcome(), Some(t)))
    }

    /// Append rules after the others. The weight cache extends its entries to them on their
    /// next use; the other rules' indices and q, and so recorded trajectories, stay valid.
    ///
    /// # Errors
    /// A rule FIVE cannot load (the wrong number of antecedents, an infinite one); the rules
    /// before it are appended.
    pub fn push_rules<'r>(
        &mut self,
        rules: impl IntoIterator<Item = &'r Rule>,
    ) -> Result<(), FiveError> {
        for r in rules {
            let x: Vec<f64> = r.antecedents().collect();
            self.engine.push_rule(&x, r.q)?;
        }
        Ok(())
    }

    /// One greedy episode on the rules `order` (indices, in any order, repeats allowed): the
    /// same bits as an episode on the rule-base of exactly those rules in that order (a
    /// reduction's reordered candidates and those with created rules, appended by
    /// [`Evaluator::push_rules`]). Without the cache that rule-base is built. The episode
    /// starts as the run's episode `start` (0-based, [`Problem::episode_seed`]).
    ///
    /// # Errors
    /// The environment failed.
    ///
    /// # Panics
    /// If an index is not below the number of rules.
    pub fn run_ordered(
        &mut self,
        problem: &Problem,
        start: usize,
        order: &[usize],
    ) -> Result<EpisodeOutcome, Error> {
        let session = session(&mut self.session, problem)?;
        let (engine, actions) = (&self.engine, &self.actions);
        let (b, seed) = (&mut self.buffers, problem.episode_seed(start));
        match &mut self.q {
            QValues::Cached(cache) => {
                let rules = Rules::Ordered(order);
                let mut greedy =
                    Greedy(|s: &[f64]| first_max(cache.action_values(engine, actions, s, rules)));
                episode::run(problem, session, &mut greedy, b, seed, None)
            }
            QValues::Direct { .. } => {
                let mut sub = engine.clone();
                while !sub.is_empty() {
                    sub.remove_rule(sub.len() - 1).expect("a rule index");
                }
                for &r in order {
                    let x = engine.antecedents(r).expect("a rule index");
                    sub.push_rule(&x, engine.qs()[r])
                        .expect("a rule of the engine");
                }
                let mut q = QValues::new(Backend::Direct, &sub, actions, self.policy);
                let mut greedy = Greedy(|s: &[f64]| first_max(q.action_values(&sub, actions, s)));
                episode::run(problem, session, &mut greedy, b, seed, None)
            }
        }
        .map_err(|f| f.into_error(start + 1))
    }

    /// One greedy episode on all rules, from the start of the run's first episode.
    ///
    /// # Errors
    /// The environment failed.
    pub fn run(&mut self, problem: &Problem) -> Result<EpisodeOutcome, Error> {
        self.run_traced(problem, None, problem.episode_seed(0), None)
    }

    /// One greedy episode on the rules whose `active` flag is set, in rule order: the same
    /// bits as an episode on a rule-base without the others.
    ///
    /// # Errors
    /// The environment failed.
    ///
    /// # Panics
    /// If `active` does not have one flag per rule.
    pub fn run_subset(
        &mut self,
        problem: &Problem,
        active: &[bool],
    ) -> Result<EpisodeOutcome, Error> {
        self.run_traced(problem, Some(active), problem.episode_seed(0), None)
    }

    /// One greedy episode from `reset(seed)` on all rules or those flagged in `active`,
    /// calling `trace` after every step.
    ///
    /// # Errors
    /// The environment failed (the error names the episode as 1).
    ///
    /// # Panics
    /// If `active` does not have one flag per rule.
    pub fn run_traced(
        &mut self,
        problem: &Problem,
        active: Option<&[bool]>,
        seed: Option<u64>,
        trace: Option<&mut dyn FnMut(&StepRecord<'_>)>,
    ) -> Result<EpisodeOutcome, Error> {
        self.run_episode(problem, active, seed, trace)
            .map_err(|f| f.into_error(1))
    }

    /// [`Evaluator::run_traced`] with the failure as it is, for callers that number episodes.
    pub(crate) fn run_episode(
        &mut self,
        problem: &Problem,
        active: Option<&[bool]>,
        seed: Option<u64>,
        trace: Option<&mut dyn FnMut(&StepRecord<'_>)>,
    ) -> Result<EpisodeOutcome, Failure> {
        let session = session(&mut self.session, problem).map_err(Failure::Session)?;
        let (engine, actions) = (&self.engine, &self.actions);
        let Some(active) = active else {
            let q = &mut self.q;
            let mut greedy = Greedy(|s: &[f64]| first_max(q.action_values(engine, actions, s)));
            return episode::run(
                problem,
                session,
                &mut greedy,
                &mut self.buffers,
                seed,
                trace,
            );
        };
        assert_eq!(active.len(), engine.len(), "one flag per rule");
        self.active.clear();
        self.active.extend(
            active
                .iter()
                .enumerate()
                .filter(|(_, a)| **a)
                .map(|(r, _)| r),
        );
        match &mut self.q {
            QValues::Cached(cache) => {
                let rules = Rules::Subset(&self.active);
                let mut greedy =
                    Greedy(|s: &[f64]| first_max(cache.action_values(engine, actions, s, rules)));
                episode::run(
                    problem,
                    session,
                    &mut greedy,
                    &mut self.buffers,
                    seed,
                    trace,
                )
            }
            QValues::Direct { .. } => {
                // No cache (per-interval VE): evaluate a copy without the inactive rules.
                let mut sub = engine.clone();
                for r in (0..engine.len()).rev().filter(|&r| !active[r]) {
                    sub.remove_rule(r).expect("a rule index");
                }
                let mut q = QValues::new(Backend::Direct, &sub, actions, self.policy);
                let mut greedy = Greedy(|s: &[f64]| first_max(q.action_values(&sub, actions, s)));
                episode::run(
                    problem,
                    session,
                    &mut greedy,
                    &mut self.buffers,
                    seed,
                    trace,
                )
            }
        }
    }
}

/// One greedy episode on the rules of `rb` (a one-off [`Evaluator`]).
///
/// # Errors
/// A rule-base FIVE cannot load, or the environment failed.
pub fn evaluate(
    problem: &Problem,
    rb: &RuleBase,
    backend: Backend,
) -> Result<EpisodeOutcome, Error> {
    Evaluator::new(problem, rb, backend)?.run(problem)
}
