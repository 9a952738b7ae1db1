//! Incremental rule-base construction (docs/friq-spec.md 3.9): learning episodes until the stop
//! test holds or `max_episodes` have run.
//!
//! Before every episode the rule count and every q are saved. After it, construction stops
//! when the rule count and the steps are unchanged, the reward is above R_good and equal
//! (exact `==`) to the previous episode's, and no saved q moved by T or more. The result is
//! the rule-base as it stands after that episode.
//!
//! That test only holds when every episode starts in the same state. With random starts
//! (a file's `start` ranges, Pong's serves, process and Gymnasium environments) episode i
//! starts from `reset(episode_seed(seed, i))`, and construction stops when the last W
//! (`stop_window`) episodes in a row each succeeded, inserted no rule and moved no q by T or
//! more (docs/friq-spec.md 9).

use std::ops::ControlFlow;

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

use crate::env::Session;
use crate::error::{Diagnostics, Error, ErrorKind};
use crate::five::{ActionSet, Engine};
use crate::inference::{EnginePath, Interpolator};
use crate::model::{Compat, Rule, RuleBase};

use super::config::LearnConfig;
use super::episode::{self, Buffers, EpisodeOutcome, Policy, QOutOfRange, Transition, first_max};
use super::evaluate::Evaluator;
use super::position::InsertionGrids;
use super::problem::{Problem, ProblemBuilder};
use super::qvalues::{Backend, QValues};
use super::update::{Updater, Writes};

/// The per-episode ε decay of clean mode (\[M\], docs/friq-spec.md 3.5).
const EPSILON_DECAY: f64 = 0.99;

/// Rules reserved up front for insertions, so that a typical run never grows the rule
/// columns inside an episode (growing beyond still works, amortised).
pub(super) const RESERVED_RULES: usize = 1024;

/// What one construction episode did, as [`Observer::episode`](crate::workflow::Observer::episode)
/// hears it.
///
/// ```
/// use friq::workflow::{EpisodeReport, Observer};
///
/// struct Printer;
///
/// impl Observer for Printer {
///     fn episode(&self, r: &EpisodeReport) {
///         println!("episode {}: {} -> {} rules, {} steps", r.episode, r.rules_before, r.rules, r.outcome.steps);
///     }
/// }
/// # let _ = Printer;
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeReport {
    /// 1-based episode number.
    pub episode: usize,
    /// Steps, reward and success of the episode.
    pub outcome: EpisodeOutcome,
    /// Rules before the episode.
    pub rules_before: usize,
    /// Rules after the episode.
    pub rules: usize,
    /// `max |q_i − q_i,prev|` over the rules that existed before the episode (0 when none).
    pub max_dq: f64,
    /// Whether the stop test of docs/friq-spec.md 3.9 holds after this episode.
    pub stop: bool,
}

/// A construction run that the environment ended: how far it got, and why it stopped. The
/// learner keeps what it had learned ([`Learner::rulebase`]).
#[derive(Debug, Clone)]
pub struct Stopped {
    /// The episodes that completed.
    pub summary: TrainSummary,
    /// What the environment did, naming the episode and the step.
    pub error: Error,
}

/// How a construction run ended ([`Trained::summary`](crate::workflow::Trained::summary)).
///
/// ```
/// let dir = tempfile::tempdir()?;
/// let seed = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let trained = friq::workflow::train_to_file(&seed, &[], &dir.path().join("out.frb"), &friq::workflow::Silent)?;
/// let s = trained.summary;
/// assert!(s.stop_met && !s.interrupted);
/// assert_eq!(s.episodes, 58); // the reference run (docs/friq-spec.md 3.9)
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainSummary {
    /// Episodes run.
    pub episodes: usize,
    /// Steps run over all episodes.
    pub steps: usize,
    /// The stop test held after the last episode.
    pub stop_met: bool,
    /// The caller asked to stop before the stop test held or `max_episodes` ran.
    pub interrupted: bool,
    /// The last episode, if any ran.
    pub last: Option<EpisodeReport>,
}

/// Clean mode's ε-greedy exploration with a named, seeded generator.
#[derive(Debug, Clone)]
pub(super) struct Exploration {
    rng: Pcg64,
    epsilon: f64,
}

impl Exploration {
    /// ε decays after every episode of the agent (\[M\], docs/friq-spec.md 3.5).
    pub(super) fn decay(explore: &mut Option<Exploration>) {
        if let Some(x) = explore.as_mut() {
            x.epsilon *= EPSILON_DECAY;
        }
    }
}

/// The learning agent: the rule-base and everything the policy and update need. `W` records
/// the rules the updates write: nothing for the single learner, the visits for parallel
/// agents ([`super::agents`]).
#[derive(Debug, Clone)]
pub(super) struct Agent<W: Writes = ()> {
    pub(super) config: LearnConfig,
    pub(super) engine: Engine,
    pub(super) actions: ActionSet,
    pub(super) q: QValues,
    pub(super) updater: Updater<W>,
    pub(super) explore: Option<Exploration>,
}

impl<W: Writes + Default> Agent<W> {
    /// An agent of `problem` starting from the rules of `rb`, exploring (in clean mode with
    /// ε > 0) with `Pcg64` seeded with `seed`.
    ///
    /// # Errors
    /// A rule-base FIVE cannot load.
    pub(super) fn new(
        problem: &Problem,
        rb: &RuleBase,
        backend: Backend,
        seed: u64,
    ) -> Result<Agent<W>, Error> {
        let (mut engine, actions) = Interpolator::new(rb, EnginePath::Auto)?.into_parts();
        engine.reserve(RESERVED_RULES);
        let config = problem.config().clone();
        let explore =
            (config.compat() == Compat::Clean && config.epsilon() > 0.0).then(|| Exploration {
                rng: Pcg64::seed_from_u64(seed),
                epsilon: config.epsilon(),
            });
        let grids = InsertionGrids::new(problem.grids(), problem.actions(), problem.action_step());
        Ok(Agent {
            q: QValues::new(backend, &engine, &actions, config.exact_hit())
                .with_cache_limit(config.cache_limit()),
            updater: Updater::new(grids, &engine),
            config,
            engine,
            actions,
            explore,
        })
    }
}

impl<W: Writes> Agent<W> {
    /// The learned rules with the agent's Q source, for a greedy run without recomputing what
    /// its weight cache holds.
    pub(super) fn into_evaluator(self, problem: &Problem) -> Evaluator {
        let Agent {
            engine, actions, q, ..
        } = self;
        Evaluator::from_learned(problem, engine, actions, q)
    }
}

impl<W: Writes> Policy for Agent<W> {
    /// Greedy (docs/friq-spec.md 3.5); in clean mode with ε > 0 a uniform random action when a
    /// uniform draw in [0, 1) is below ε (Q2 fixed). Either way the returned q is
    /// `Q(state, a)`, the `Qp` of the update.
    fn select(&mut self, state: &[f64]) -> (usize, f64) {
        let values = self.q.action_values(&self.engine, &self.actions, state);
        if let Some(x) = self.explore.as_mut() {
            if x.rng.random::<f64>() < x.epsilon {
                let a = x.rng.random_range(0..values.len());
                return (a, values[a]);
            }
        }
        first_max(values)
    }

    fn observe(&mut self, t: &Transition<'_>) -> Result<(), QOutOfRange> {
        self.updater
            .update(
                &self.config,
                &mut self.engine,
                &mut self.q,
                &self.actions,
                t,
            )
            .map(drop)
    }
}

/// A construction run in progress.
#[derive(Debug)]
pub struct Learner {
    problem: Problem,
    session: Box<dyn Session>,
    agent: Agent,
    buffers: Buffers,
    episodes: usize,
    prev: Option<(usize, f64)>,
    /// Good episodes in a row, for the window test of random starts.
    streak: usize,
    prev_q: Vec<f64>,
}

/// The problem `problem` builds, for a construction starting from the rules of its
/// rule-base.
///
/// # Errors
/// No rules, or what [`ProblemBuilder::build`] refuses.
pub(super) fn problem_for(problem: &ProblemBuilder<'_>) -> Result<Problem, Diagnostics> {
    check_rules(problem.rulebase())?;
    problem.build()
}

/// FIVE has nothing to interpolate without rules: every Q is NaN and no ΔQ ever triggers an
/// insertion.
fn check_rules(rb: &RuleBase) -> Result<(), Error> {
    if rb.rules.is_empty() {
        return Err(Error::new(
            ErrorKind::Missing,
            format!(
                "rule-base `{}` has no rules to start learning from",
                rb.name
            ),
        )
        .hint(
            "start from the 2^(n+1) corner rules (docs/friq-spec.md 3.3), as the shipped seeds do",
        ));
    }
    Ok(())
}

impl Learner {
    /// A learner starting from the rules of `rb`, with the problem and settings of `rb`.
    ///
    /// # Errors
    /// As [`Problem::new`], or a rule-base FIVE cannot load.
    pub fn new(rb: &RuleBase, backend: Backend) -> Result<Learner, Diagnostics> {
        Learner::build(&Problem::builder(rb), backend)
    }

    /// A learner starting from the rules of the rule-base of `problem`, in the environment
    /// `problem` names (e.g. sessions a caller opens, [`ProblemBuilder::sessions`]).
    ///
    /// # Errors
    /// A rule-base without rules, what [`ProblemBuilder::build`] refuses, or a rule-base
    /// FIVE cannot load.
    pub fn build(problem: &ProblemBuilder<'_>, backend: Backend) -> Result<Learner, Diagnostics> {
        let rb = problem.rulebase();
        Ok(Learner::with_problem(problem_for(problem)?, rb, backend)?)
    }

    /// A learner for `problem`, which was made from `rb`, starting from the rules of `rb`.
    ///
    /// # Errors
    /// A rule-base FIVE cannot load, or an environment that cannot be started.
    pub fn with_problem(
        problem: Problem,
        rb: &RuleBase,
        backend: Backend,
    ) -> Result<Learner, Error> {
        let agent = Agent::new(&problem, rb, backend, problem.config().seed())?;
        Ok(Learner {
            buffers: Buffers::new(problem.state_dims()),
            prev_q: Vec::with_capacity(agent.engine.len() + RESERVED_RULES),
            session: problem.open()?,
            problem,
            agent,
            episodes: 0,
            prev: None,
            streak: 0,
        })
    }

    /// The problem being learned.
    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    /// The rule-base as it stands, as a FIVE engine.
    pub fn engine(&self) -> &Engine {
        &self.agent.engine
    }

    /// The backend in use (the cache falls back to direct queries when it cannot reproduce
    /// the engine, see [`Backend::Cached`]).
    pub fn backend(&self) -> Backend {
        self.agent.q.backend()
    }

    /// The insertion grids as refined by midpoint insertions (docs/friq-spec.md 3.7), states first.
    pub fn insertion_grids(&self) -> &InsertionGrids {
        self.agent.updater.grids()
    }

    /// Episodes run so far.
    pub fn episodes(&self) -> usize {
        self.episodes
    }

    /// One learning episode followed by the stop test. O(max_steps) updates.
    ///
    /// # Errors
    /// The environment failed (the error names the episode and the step). The updates of the
    /// steps before stay learned, and the episode counts as run.
    pub fn episode(&mut self) -> Result<EpisodeReport, Error> {
        let rules_before = self.agent.engine.len();
        self.prev_q.clear();
        self.prev_q.extend_from_slice(self.agent.engine.qs());
        let seed = self.problem.episode_seed(self.episodes);
        let outcome = episode::run(
            &self.problem,
            &mut *self.session,
            &mut self.agent,
            &mut self.buffers,
            seed,
            None,
        );
        self.episodes += 1;
        let outcome = outcome.map_err(|f| f.into_error(self.episodes))?;
        let engine = &self.agent.engine;
        let max_dq = max_change(engine.qs(), &self.prev_q);
        let config = &self.problem.config();
        let settled = engine.len() == rules_before && max_dq < config.stop_tolerance();
        let stop = if self.problem.fixed_start() {
            settled
                && self
                    .prev
                    .is_some_and(|(s, r)| s == outcome.steps && r == outcome.reward)
                && outcome.success
        } else {
            self.streak = if settled && outcome.success {
                self.streak + 1
            } else {
                0
            };
            self.streak >= config.stop_window()
        };
        self.prev = Some((outcome.steps, outcome.reward));
        Exploration::decay(&mut self.agent.explore);
        Ok(EpisodeReport {
            episode: self.episodes,
            outcome,
            rules_before,
            rules: engine.len(),
            max_dq,
            stop,
        })
    }

    /// Episodes until the stop test holds, `max_episodes` episodes have run in total, or
    /// `on_episode` (called after every episode) breaks.
    ///
    /// # Errors
    /// The environment failed: [`Stopped`] says how far construction got; what was learned
    /// stays in the learner.
    pub fn train(
        &mut self,
        on_episode: impl FnMut(&EpisodeReport) -> ControlFlow<()>,
    ) -> Result<TrainSummary, Box<Stopped>> {
        construct(self, on_episode)
    }

    /// The learned rules with the learner's Q source, for a greedy run of what was learned
    /// without recomputing what the learner's weight cache holds.
    pub(crate) fn into_evaluator(self, problem: &Problem) -> Evaluator {
        self.agent.into_evaluator(problem)
    }

    /// `seed` with the learned rules: its own rules keep their comments and take the learned
    /// q, the appended rules follow in insertion order.
    pub fn rulebase(&self, seed: &RuleBase) -> RuleBase {
        learned_rulebase(&self.agent.engine, seed)
    }
}

impl Steps for Learner {
    fn done(&self) -> usize {
        self.episodes
    }

    fn max_episodes(&self) -> usize {
        self.problem.config().max_episodes()
    }

    fn step(&mut self) -> Result<Step, Error> {
        let report = self.episode()?;
        Ok(Step {
            report,
            episodes: 1,
            steps: report.outcome.steps,
        })
    }
}

/// One step of construction: an episode, or a round of parallel agents and its merge.
#[derive(Debug, Clone, Copy)]
pub(super) struct Step {
    /// What the step did, and whether the stop test holds after it.
    pub report: EpisodeReport,
    /// Episodes it ran.
    pub episodes: usize,
    /// Environment steps it ran.
    pub steps: usize,
}

/// What [`construct`] drives: a learner or a team of agents.
pub(super) trait Steps {
    /// Episodes run so far.
    fn done(&self) -> usize;
    /// `max_episodes`.
    fn max_episodes(&self) -> usize;
    /// The next step.
    fn step(&mut self) -> Result<Step, Error>;
}

/// Steps until the stop test holds, `max_episodes` episodes have run in total, or `on_step`
/// (called after every step) breaks (docs/friq-spec.md 3.9).
pub(super) fn construct(
    steps: &mut impl Steps,
    mut on_step: impl FnMut(&EpisodeReport) -> ControlFlow<()>,
) -> Result<TrainSummary, Box<Stopped>> {
    let mut summary = TrainSummary {
        episodes: 0,
        steps: 0,
        stop_met: false,
        interrupted: false,
        last: None,
    };
    while steps.done() < steps.max_episodes() {
        let step = match steps.step() {
            Ok(step) => step,
            Err(error) => return Err(Box::new(Stopped { summary, error })),
        };
        summary.episodes += step.episodes;
        summary.steps += step.steps;
        summary.last = Some(step.report);
        let flow = on_step(&step.report);
        if step.report.stop {
            summary.stop_met = true;
            break;
        }
        if flow.is_break() {
            summary.interrupted = true;
            break;
        }
    }
    Ok(summary)
}

/// `max_i |now_i − before_i|` over the rules `before` has (0 when none): the `max_dq` of an
/// episode or a round.
pub(super) fn max_change(now: &[f64], before: &[f64]) -> f64 {
    now.iter()
        .zip(before)
        .map(|(q, p)| (q - p).abs())
        .fold(0.0, |m, d| if d > m { d } else { m })
}

/// `seed` with the rules of `engine`: the seed's own rules keep their comments and take the
/// learned q, the appended rules follow in insertion order.
pub(super) fn learned_rulebase(engine: &Engine, seed: &RuleBase) -> RuleBase {
    let n = seed.states.len();
    let mut rb = seed.clone();
    rb.rules = (0..engine.len())
        .map(|r| {
            let q = engine.qs()[r];
            match seed.rules.get(r) {
                Some(rule) => Rule { q, ..rule.clone() },
                None => {
                    let a = engine.antecedents(r).expect("a rule index");
                    Rule::new(a[..n].to_vec(), a[n], q)
                }
            }
        })
        .collect();
    rb
}
