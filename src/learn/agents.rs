//! Parallel agents (`agents = N`, `merge_every = K`; docs/friq-spec.md 9): N learners share
//! the seed rule-base, each with its own environment session, starts and exploration, and
//! learn side by side on threads. A *round* runs K episodes of every agent at once; then their
//! rule-bases are merged into one ([`super::merge`]) that every agent continues from.
//!
//! ```text
//! agent i's seed: S_i = S for i = 0, else episode_seed(S ^ "agents", i)
//! its j-th episode starts from reset(episode_seed(S_i, j)); it explores with Pcg64(S_i)
//! round: agents 0..N each run K episodes (the last round shares out what is left of
//!        max_episodes agent by agent), then the merge; the round's episodes are numbered
//!        agent by agent
//! round with merge_steps = S: agents 0..N each run S steps, or until they ended their
//!        share of what is left of max_episodes (left/N, the first left%N agents one more);
//!        an episode the S steps cut goes on in the next round from the merged base; rounds
//!        in which no episode ended go on into the next before the stop test and the log
//! stop test (3.9, 9) after the merge, on the merged base: the round's episodes in that order
//!        as if one learner ran them, "inserted no rule and moved no q by T" judged on the
//!        merged base against the base the round started from
//! ```
//!
//! Agents never share memory during a round, and the merge takes them in agent order, so
//! the result does not depend on the thread count. `agents = 1` is not a team: it is the
//! single [`Learner`](super::Learner), bit for bit.

use rayon::prelude::*;

use crate::env::{self, Session};
use crate::error::{Diagnostics, Error, ErrorKind};
use crate::five::Engine;
use crate::model::RuleBase;

use super::cache::Row;
use super::construct::{
    self, Agent, EpisodeReport, Exploration, Step, Steps, Stopped, TrainSummary,
};
use super::episode::{self, Buffers, EpisodeOutcome, Failure, Progress, Running};
use super::evaluate::Evaluator;
use super::merge::{self, AgentRules};
use super::position::InsertionGrids;
use super::problem::{Problem, ProblemBuilder};
use super::qvalues::Backend;
use super::update::Visits;

/// The name of the agents' seed stream: agent i > 0 draws from
/// `episode_seed(seed ^ AGENTS_STREAM, i)`.
const AGENTS_STREAM: u64 = 0x6167_656e_7473; // "agents"

/// The seed of agent `agent` (0-based) of a run with seed `seed`: the run's own for agent 0,
/// so that its starts and exploration are those of a single learner.
///
/// ```
/// assert_eq!(friq::unstable::learn::agent_seed(11, 0), 11);
/// assert_ne!(friq::unstable::learn::agent_seed(11, 1), 11);
/// ```
pub fn agent_seed(seed: u64, agent: usize) -> u64 {
    match agent {
        0 => seed,
        i => env::episode_seed(seed ^ AGENTS_STREAM, i as u64),
    }
}

/// One agent of a team: its session, rule-base, weight cache and streams.
#[derive(Debug)]
struct Member {
    session: Box<dyn Session>,
    agent: Agent<Visits>,
    buffers: Buffers,
    seed: u64,
    /// The agent's own episodes so far, started (its next start is
    /// `episode_seed(seed, episodes)`).
    episodes: usize,
    /// The episode under way, when rounds are counted in steps and one cut it.
    running: Option<Running>,
    /// Whether that episode ran steps in a report whose stop test found the rule-base not
    /// settled (so it is not settled either, whatever later reports find).
    tainted: bool,
}

/// What one agent did in a round.
#[derive(Debug)]
struct Played {
    outcomes: Vec<EpisodeOutcome>,
    failure: Option<Failure>,
    /// Whether the first of `outcomes` is of an episode tainted by an earlier report.
    tainted: bool,
}

impl Played {
    /// Episodes run, a failed one included.
    fn ran(&self) -> usize {
        self.outcomes.len() + usize::from(self.failure.is_some())
    }
}

impl Member {
    /// Runs `n` learning episodes, stopping at the first failure. O(n·max_steps) updates.
    fn play(&mut self, problem: &Problem, n: usize) -> Played {
        let mut outcomes = Vec::with_capacity(n);
        for _ in 0..n {
            let seed = env::episode_seed(self.seed, self.episodes as u64);
            let outcome = episode::run(
                problem,
                &mut *self.session,
                &mut self.agent,
                &mut self.buffers,
                Some(seed),
                None,
            );
            self.episodes += 1;
            match outcome {
                Ok(o) => outcomes.push(o),
                Err(f) => {
                    return Played {
                        outcomes,
                        failure: Some(f),
                        tainted: false,
                    };
                }
            }
            Exploration::decay(&mut self.agent.explore);
        }
        Played {
            outcomes,
            failure: None,
            tainted: false,
        }
    }

    /// Runs until `budget` steps have run or `share` episodes have ended, whichever comes
    /// first, going on with the episode a round before cut, and cutting the last one where the
    /// budget runs out. Stops at the first failure. O(budget) updates.
    fn play_steps(&mut self, problem: &Problem, budget: usize, share: usize) -> Played {
        let mut played = Played {
            outcomes: Vec::new(),
            failure: None,
            tainted: false,
        };
        let mut left = budget;
        while left > 0 && played.outcomes.len() < share {
            match self.advance(problem, left) {
                Ok((Progress::Ended(o), n)) => {
                    left -= n;
                    played.tainted |= played.outcomes.is_empty() && self.tainted;
                    self.tainted = false;
                    played.outcomes.push(o);
                    Exploration::decay(&mut self.agent.explore);
                }
                Ok((Progress::Running(r), n)) => {
                    left -= n;
                    self.running = Some(r);
                }
                Err(f) => {
                    played.failure = Some(f);
                    break;
                }
            }
        }
        played
    }

    /// The episode under way, or the next one started, run for at most `budget` steps.
    fn advance(&mut self, problem: &Problem, budget: usize) -> Result<(Progress, usize), Failure> {
        let (session, agent, b) = (&mut *self.session, &mut self.agent, &mut self.buffers);
        let running = match self.running.take() {
            Some(r) => r,
            None => {
                let seed = env::episode_seed(self.seed, self.episodes as u64);
                self.episodes += 1;
                episode::start(problem, session, agent, b, Some(seed))?
            }
        };
        episode::advance(problem, session, agent, b, running, budget)
    }

    /// Continue from `merged`, which the round started from `base_len` rules of: the rules
    /// this agent shares with it in place, the others replaced. Returns how many it shares;
    /// the caller lays the weight cache out anew from there. O(rules·m).
    fn rebase(&mut self, merged: &Engine, grids: &InsertionGrids, base_len: usize) -> usize {
        let engine = &mut self.agent.engine;
        let keep = merge::shared_prefix(engine, merged, base_len);
        self.agent.updater.forget(engine, keep);
        engine.truncate(keep);
        for r in keep..merged.len() {
            let point = merged.antecedents(r).expect("a rule index");
            engine
                .push_rule(&point, 0.0)
                .expect("a merged rule is finite");
        }
        engine.qs_mut().copy_from_slice(merged.qs());
        self.agent.updater.rebase(engine, grids.clone(), keep);
        let writes = &mut self.agent.updater.writes_mut().0;
        writes.clear();
        writes.resize(merged.len(), 0);
        keep
    }
}

/// Parallel agents learning one rule-base (see the module documentation).
#[derive(Debug)]
pub struct Team {
    problem: Problem,
    members: Vec<Member>,
    /// The merged base every agent continues from.
    merged: Engine,
    /// The merged insertion grids.
    grids: InsertionGrids,
    episodes: usize,
    prev: Option<(usize, f64)>,
    /// Good episodes in a row, for the window test of random starts.
    streak: usize,
    prev_q: Vec<f64>,
}

impl Team {
    /// `agents` settings' learners starting from the rules of `rb`, with the problem and
    /// settings of `rb`.
    ///
    /// # Errors
    /// As [`super::Learner::new`].
    pub fn new(rb: &RuleBase, backend: Backend) -> Result<Team, Diagnostics> {
        Team::build(&Problem::builder(rb), backend)
    }

    /// `agents` settings' learners starting from the rules of the rule-base of `problem`, in
    /// the environment `problem` names ([`ProblemBuilder::sessions`]).
    ///
    /// # Errors
    /// As [`super::Learner::build`].
    pub fn build(problem: &ProblemBuilder<'_>, backend: Backend) -> Result<Team, Diagnostics> {
        let rb = problem.rulebase();
        Ok(Team::with_problem(
            construct::problem_for(problem)?,
            rb,
            backend,
        )?)
    }

    /// A team of `problem`'s `agents` (at least one) for `problem`, which was made from
    /// `rb`, starting from the rules of `rb`.
    ///
    /// # Errors
    /// A rule-base FIVE cannot load, or an environment that cannot be started.
    pub fn with_problem(problem: Problem, rb: &RuleBase, backend: Backend) -> Result<Team, Error> {
        let seed = problem.config().seed();
        let members = (0..problem.config().agents().max(1))
            .map(|i| {
                let seed = agent_seed(seed, i);
                Ok(Member {
                    session: problem.open()?,
                    agent: Agent::new(&problem, rb, backend, seed)?,
                    buffers: Buffers::new(problem.state_dims()),
                    seed,
                    episodes: 0,
                    running: None,
                    tainted: false,
                })
            })
            .collect::<Result<Vec<Member>, Error>>()?;
        let merged = members[0].agent.engine.clone();
        let grids = members[0].agent.updater.grids().clone();
        Ok(Team {
            grids,
            prev_q: Vec::with_capacity(merged.len() + construct::RESERVED_RULES),
            problem,
            members,
            merged,
            episodes: 0,
            prev: None,
            streak: 0,
        })
    }

    /// The problem being learned.
    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    /// The merged rule-base as it stands, as a FIVE engine.
    pub fn engine(&self) -> &Engine {
        &self.merged
    }

    /// The number of agents.
    pub fn agents(&self) -> usize {
        self.members.len()
    }

    /// Episodes run so far by all agents together.
    pub fn episodes(&self) -> usize {
        self.episodes
    }

    /// One round: every agent's episodes at once, the merge, and the stop test on the merged
    /// base (merging by steps, the rounds until one in which an episode ended). The report's
    /// `episode` counts every agent's episodes so far, its outcome is the round's mean (steps
    /// rounded to the nearest whole step, the reward summed in episode order) and succeeds
    /// when every episode did. O(N·K·max_steps) updates on N threads.
    ///
    /// # Errors
    /// An environment failed (the error names the episode, the agent and the step). The round
    /// is then not merged: the team stays at the base it started from (merging by steps, the
    /// base of the last report). Or the team has already run its `max_episodes`.
    pub fn round(&mut self) -> Result<EpisodeReport, Error> {
        self.step().map(|s| s.report)
    }

    /// Rounds until the stop test holds, `max_episodes` episodes have run in total, or
    /// `on_round` (called after every round) breaks.
    ///
    /// # Errors
    /// The environment failed: [`Stopped`] says how far construction got; the merged base
    /// of the last round stays in the team.
    pub fn train(
        &mut self,
        on_round: impl FnMut(&EpisodeReport) -> std::ops::ControlFlow<()>,
    ) -> Result<TrainSummary, Box<Stopped>> {
        construct::construct(self, on_round)
    }

    /// `seed` with the merged rules, as [`super::Learner::rulebase`] writes them.
    pub fn rulebase(&self, seed: &RuleBase) -> RuleBase {
        construct::learned_rulebase(&self.merged, seed)
    }

    /// The merged rules with agent 0's Q source (it continues from the merged base).
    pub(crate) fn into_evaluator(mut self, problem: &Problem) -> Evaluator {
        self.members.swap_remove(0).agent.into_evaluator(problem)
    }

    /// How many episodes each agent runs this round: K, or what is left of `max_episodes`
    /// shared out agent by agent. Merging by steps, the most each may end: what is left,
    /// shared out evenly, the first agents taking one more.
    fn shares(&self) -> Vec<usize> {
        let config = self.problem.config();
        let left = config.max_episodes().saturating_sub(self.episodes);
        let n = self.members.len();
        if config.merge_steps().is_some() {
            return (0..n)
                .map(|i| left / n + usize::from(i < left % n))
                .collect();
        }
        let k = config.merge_every();
        (0..n).map(|i| left.saturating_sub(i * k).min(k)).collect()
    }

    /// The merge of every agent's rule-base, which every agent then continues from.
    ///
    /// The weight caches share their work: agent 0 keeps its own rules, copies the weights of
    /// the others' rules from their caches and adopts the states only they met; then every
    /// other agent copies from agent 0's what it does not hold. Only the weights of a state
    /// and a rule that no agent has met together are computed, lazily. After the last round
    /// (`max_episodes` reached) only agent 0 goes on, as the learned base's Q source: the
    /// others' caches are emptied instead of laid out.
    fn merge(&mut self) {
        let last = self.episodes >= self.problem.config().max_episodes();
        let base_len = self.merged.len();
        let rules: Vec<AgentRules<'_>> = self
            .members
            .iter()
            .map(|m| AgentRules {
                engine: &m.agent.engine,
                writes: &m.agent.updater.writes().0,
            })
            .collect();
        let merge::Merged { engine, origins } = merge::merge(base_len, &rules);
        self.merged = engine;
        let grids: Vec<&InsertionGrids> = self
            .members
            .iter()
            .map(|m| m.agent.updater.grids())
            .collect();
        self.grids = InsertionGrids::union(&grids);
        let (merged, grids) = (&self.merged, &self.grids);
        // Every agent's rules and positions at once: they leave the weight caches alone.
        let keeps: Vec<usize> = self
            .members
            .par_iter_mut()
            .map(|m| m.rebase(merged, grids, base_len))
            .collect();
        let (first, rest) = self.members.split_first_mut().expect("at least one agent");
        // Where merged rule k's weights are, for agent 0: its own, or the contributor's.
        let origin = |k: usize| match origins[k - base_len] {
            (0, r) => Row::Own(r),
            (a, r) => rest[a - 1]
                .agent
                .q
                .cache()
                .map_or(Row::Own(usize::MAX), |c| Row::Other(c, r)),
        };
        let rows: Vec<Row<'_>> = (keeps[0]..merged.len()).map(origin).collect();
        first.agent.q.relayout(keeps[0], &rows);
        for donor in rest.iter().filter_map(|m| m.agent.q.cache()) {
            let rows: Vec<Row<'_>> = (0..merged.len())
                .map(|k| {
                    if k < base_len {
                        Row::Other(donor, k)
                    } else {
                        origin(k)
                    }
                })
                .collect();
            first.agent.q.adopt(donor, &rows);
        }
        let Some(cache) = first.agent.q.cache() else {
            return;
        };
        let all: Vec<Row<'_>> = (0..merged.len()).map(|k| Row::Other(cache, k)).collect();
        let rest = rest.par_iter_mut().zip(&keeps[1..]);
        rest.enumerate().for_each(|(j, (m, &keep))| {
            if last {
                m.agent.q.clear();
                return;
            }
            let rows: Vec<Row<'_>> = (keep..merged.len())
                .map(|k| match origins[k - base_len] {
                    (a, r) if a == j + 1 => Row::Own(r),
                    _ => all[k],
                })
                .collect();
            m.agent.q.relayout(keep, &rows);
            m.agent.q.adopt(cache, &all);
        });
    }

    /// Every agent back on the merged base and grids, as the round started (a round that
    /// failed).
    fn restore(&mut self) {
        let base_len = self.merged.len();
        for m in &mut self.members {
            let keep = m.rebase(&self.merged, &self.grids, base_len);
            m.agent.q.relayout(keep, &[]);
        }
    }

    /// The first failure of a round in agent order, naming the episode in round order.
    fn failure(&self, first: usize, played: &[Played]) -> Option<Error> {
        let mut before = first;
        for (i, p) in played.iter().enumerate() {
            if let Some(f) = &p.failure {
                let episode = before + p.outcomes.len() + 1;
                let note = format!(
                    "in agent {} of {} (docs/friq-spec.md 9); the round was not merged",
                    i + 1,
                    played.len()
                );
                return Some(f.clone().into_error(episode).note(None, note));
            }
            before += p.ran();
        }
        None
    }

    /// The rounds of one report: one, or merging by steps, until one in which an episode
    /// ended. A round that fails leaves the team at the base of the last report, which is the
    /// log's last line.
    ///
    /// # Errors
    /// As [`Team::round`], and when the team has already run its `max_episodes`.
    fn play_report(&mut self) -> Result<Vec<(EpisodeOutcome, bool)>, Error> {
        let max = self.problem.config().max_episodes();
        if self.episodes >= max {
            return Err(Error::new(
                ErrorKind::InvalidValue,
                format!("the team has run all of its `max_episodes` = {max} episodes"),
            ));
        }
        let start = (self.problem.config().merge_steps())
            .map(|_| (self.merged.clone(), self.grids.clone()));
        // On a thread of the pool, so that a round's agents and its merge start there rather
        // than each waking the pool from outside and waiting to be woken in turn.
        rayon::scope(|_| self.play_rounds(start))
    }

    /// Rounds until one in which an episode ended (see [`Team::play_report`]); a failed one
    /// puts every agent back on `start`, the base of the report, if given.
    fn play_rounds(
        &mut self,
        start: Option<(Engine, InsertionGrids)>,
    ) -> Result<Vec<(EpisodeOutcome, bool)>, Error> {
        loop {
            match self.play_round() {
                Ok(outcomes) if outcomes.is_empty() => {}
                Ok(outcomes) => return Ok(outcomes),
                Err(e) => {
                    if let Some((merged, grids)) = start {
                        (self.merged, self.grids) = (merged, grids);
                        self.restore();
                    }
                    return Err(e);
                }
            }
        }
    }

    /// One round and its merge; returns the episodes that ended in it, in agent order (none
    /// when merging by steps and every agent's episode went on past the round), each with
    /// whether an earlier report tainted it.
    ///
    /// # Errors
    /// As [`Team::round`].
    fn play_round(&mut self) -> Result<Vec<(EpisodeOutcome, bool)>, Error> {
        let shares = self.shares();
        let (problem, steps) = (&self.problem, self.problem.config().merge_steps());
        let played: Vec<Played> = self
            .members
            .par_iter_mut()
            .zip(shares.into_par_iter())
            .map(|(m, n)| match steps {
                Some(budget) => m.play_steps(problem, budget, n),
                None => m.play(problem, n),
            })
            .collect();
        let first = self.episodes;
        self.episodes += played.iter().map(Played::ran).sum::<usize>();
        if let Some(error) = self.failure(first, &played) {
            self.restore();
            return Err(error);
        }
        self.merge();
        Ok(played
            .into_iter()
            .flat_map(|p| {
                let tainted = p.tainted;
                p.outcomes
                    .into_iter()
                    .enumerate()
                    .map(move |(i, o)| (o, tainted && i == 0))
            })
            .collect())
    }

    /// The stop test after the merge (see the module documentation). An episode that an
    /// earlier report tainted (`true` beside it) is not settled: it ran steps while the
    /// rule-base was not. Episodes still running are tainted when this report is not settled.
    fn stop_test(&mut self, settled: bool, outcomes: &[(EpisodeOutcome, bool)]) -> bool {
        for m in self.members.iter_mut().filter(|m| m.running.is_some()) {
            m.tainted |= !settled;
        }
        if self.problem.fixed_start() {
            let mut held = settled;
            for &(o, tainted) in outcomes {
                held &= !tainted && o.success && self.prev == Some((o.steps, o.reward));
                self.prev = Some((o.steps, o.reward));
            }
            held
        } else {
            for &(o, tainted) in outcomes {
                self.streak = if settled && !tainted && o.success {
                    self.streak + 1
                } else {
                    0
                };
            }
            self.streak >= self.problem.config().stop_window()
        }
    }
}

impl Steps for Team {
    fn done(&self) -> usize {
        self.episodes
    }

    fn max_episodes(&self) -> usize {
        self.problem.config().max_episodes()
    }

    fn step(&mut self) -> Result<Step, Error> {
        let rules_before = self.merged.len();
        self.prev_q.clear();
        self.prev_q.extend_from_slice(self.merged.qs());
        let outcomes = self.play_report()?;
        let max_dq = construct::max_change(self.merged.qs(), &self.prev_q);
        let config = self.problem.config();
        let settled = self.merged.len() == rules_before && max_dq < config.stop_tolerance();
        let stop = self.stop_test(settled, &outcomes);
        let outcomes: Vec<EpisodeOutcome> = outcomes.into_iter().map(|(o, _)| o).collect();
        let (n, steps) = (outcomes.len(), outcomes.iter().map(|o| o.steps).sum());
        Ok(Step {
            report: EpisodeReport {
                episode: self.episodes,
                outcome: EpisodeOutcome {
                    steps: (steps + n / 2) / n,
                    reward: outcomes.iter().fold(0.0, |s, o| s + o.reward) / n as f64,
                    success: outcomes.iter().all(|o| o.success),
                },
                rules_before,
                rules: self.merged.len(),
                max_dq,
                stop,
            },
            episodes: n,
            steps,
        })
    }
}

/// Construction as a rule-base's `agents` setting asks: the single learner of 3.9 for
/// `agents = 1` (the default), parallel agents otherwise.
///
/// ```
/// # let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("rulebases/mountaincar.frb");
/// let mut rb = friq::load(&path)?;
/// use friq::model::{SettingName, SettingValue};
/// rb.settings.set(SettingName::Agents, SettingValue::Number(2.0));
/// rb.settings.set(SettingName::MaxEpisodes, SettingValue::Number(4.0));
/// let mut construction = friq::unstable::learn::Construction::new(&rb, friq::unstable::learn::Backend::Cached)?;
/// let summary = construction.train(|_| std::ops::ControlFlow::Continue(())).unwrap();
/// assert_eq!(summary.episodes, 4);
/// let learned = construction.rulebase(&rb);
/// assert!(learned.rules.len() >= rb.rules.len());
/// # Ok::<(), friq::Diagnostics>(())
/// ```
#[derive(Debug)]
#[allow(clippy::large_enum_variant)] // one per training run
pub enum Construction {
    /// One learner.
    One(super::Learner),
    /// Parallel agents.
    Many(Team),
}

impl Construction {
    /// The construction of `rb` with its settings.
    ///
    /// # Errors
    /// As [`super::Learner::new`].
    pub fn new(rb: &RuleBase, backend: Backend) -> Result<Construction, Diagnostics> {
        Construction::build(&Problem::builder(rb), backend)
    }

    /// The construction of the rule-base of `problem`, in the environment `problem` names
    /// ([`ProblemBuilder::sessions`]).
    ///
    /// # Errors
    /// As [`super::Learner::build`].
    pub fn build(
        problem: &ProblemBuilder<'_>,
        backend: Backend,
    ) -> Result<Construction, Diagnostics> {
        let rb = problem.rulebase();
        Ok(Construction::with_problem(
            construct::problem_for(problem)?,
            rb,
            backend,
        )?)
    }

    /// The construction of `problem`, which was made from `rb`.
    ///
    /// # Errors
    /// A rule-base FIVE cannot load, or an environment that cannot be started.
    pub fn with_problem(
        problem: Problem,
        rb: &RuleBase,
        backend: Backend,
    ) -> Result<Construction, Error> {
        Ok(match problem.config().agents() {
            1 => Construction::One(super::Learner::with_problem(problem, rb, backend)?),
            _ => Construction::Many(Team::with_problem(problem, rb, backend)?),
        })
    }

    /// The problem being learned.
    pub fn problem(&self) -> &Problem {
        match self {
            Construction::One(l) => l.problem(),
            Construction::Many(t) => t.problem(),
        }
    }

    /// The rule-base as it stands (the merged one of parallel agents).
    pub fn engine(&self) -> &Engine {
        match self {
            Construction::One(l) => l.engine(),
            Construction::Many(t) => t.engine(),
        }
    }

    /// Episodes (of one learner) or rounds (of parallel agents) until the stop test holds,
    /// `max_episodes` episodes have run in total, or `on_step` breaks.
    ///
    /// # Errors
    /// As [`super::Learner::train`] and [`Team::train`].
    pub fn train(
        &mut self,
        on_step: impl FnMut(&EpisodeReport) -> std::ops::ControlFlow<()>,
    ) -> Result<TrainSummary, Box<Stopped>> {
        match self {
            Construction::One(l) => l.train(on_step),
            Construction::Many(t) => t.train(on_step),
        }
    }

    /// `seed` with the learned rules ([`super::Learner::rulebase`]).
    pub fn rulebase(&self, seed: &RuleBase) -> RuleBase {
        match self {
            Construction::One(l) => l.rulebase(seed),
            Construction::Many(t) => t.rulebase(seed),
        }
    }

    /// The learned rules with the learner's Q source.
    pub(crate) fn into_evaluator(self, problem: &Problem) -> Evaluator {
        match self {
            Construction::One(l) => l.into_evaluator(problem),
            Construction::Many(t) => t.into_evaluator(problem),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::Learner;
    use crate::learn::tests::seed;
    use crate::model::{SettingName, SettingValue};
    use std::ops::ControlFlow;

    fn with(mut rb: RuleBase, settings: &[(SettingName, f64)]) -> RuleBase {
        for &(name, v) in settings {
            rb.settings.set(name, SettingValue::Number(v));
        }
        rb
    }

    /// Trains `team` to its end, with every round's report.
    fn logged(team: &mut Team) -> (TrainSummary, Vec<EpisodeReport>) {
        let mut log = Vec::new();
        let summary = team
            .train(|r| {
                log.push(*r);
                ControlFlow::Continue(())
            })
            .unwrap();
        (summary, log)
    }

    fn bits(e: &Engine) -> Vec<Vec<u64>> {
        (0..e.len())
            .map(|r| {
                let mut a: Vec<u64> = e
                    .antecedents(r)
                    .unwrap()
                    .iter()
                    .map(|v| v.to_bits())
                    .collect();
                a.push(e.qs()[r].to_bits());
                a
            })
            .collect()
    }

    #[test]
    fn agent_zero_explores_and_starts_as_the_single_learner() {
        // Random starts and ε-greedy exploration (clean mode): agent 0's first round is the
        // single learner's first episodes, bit for bit; agent 1 runs other episodes.
        let rb = with(
            seed("cartpole-robust.frb"),
            &[(SettingName::Agents, 2.0), (SettingName::MergeEvery, 3.0)],
        );
        let mut team = Team::new(&rb, Backend::Cached).unwrap();
        let mut learner = Learner::new(&rb, Backend::Cached).unwrap();
        let solo: Vec<EpisodeOutcome> =
            (0..3).map(|_| learner.episode().unwrap().outcome).collect();
        let (problem, members) = (&team.problem, &mut team.members);
        let zero = members[0].play(problem, 3);
        let one = members[1].play(problem, 3);
        assert!(zero.failure.is_none() && one.failure.is_none());
        assert_eq!(zero.outcomes, solo);
        assert_eq!(bits(&members[0].agent.engine), bits(learner.engine()));
        assert_ne!(one.outcomes, solo);
    }

    #[test]
    fn an_episode_cut_into_rounds_of_steps_runs_as_the_whole() {
        // Agent 1 of two teams: one plays 3 whole episodes, the other the same in pieces of
        // 7 steps (no merge between them): the same outcomes and the same rule-base bits.
        let rb = with(seed("cartpole-robust.frb"), &[(SettingName::Agents, 2.0)]);
        let (mut whole, mut cut) = (
            Team::new(&rb, Backend::Cached).unwrap(),
            Team::new(&rb, Backend::Cached).unwrap(),
        );
        let played = whole.members[1].play(&whole.problem, 3);
        assert!(played.failure.is_none());
        let (problem, member) = (&cut.problem, &mut cut.members[1]);
        let (mut ended, mut calls) = (Vec::new(), 0);
        while ended.len() < 3 {
            let p = member.play_steps(problem, 7, 3 - ended.len());
            assert!(p.failure.is_none());
            ended.extend(p.outcomes);
            calls += 1;
        }
        assert_eq!(ended, played.outcomes);
        let steps: usize = ended.iter().map(|o| o.steps).sum();
        assert_eq!(
            calls,
            steps.div_ceil(7),
            "every call but the last ran 7 steps"
        );
        assert!(member.running.is_none() && member.episodes == 3);
        assert_eq!(
            bits(&member.agent.engine),
            bits(&whole.members[1].agent.engine)
        );
    }

    #[test]
    fn rounds_of_more_steps_than_the_shares_need_are_rounds_of_the_shares() {
        // 2 agents, 12 episodes: one round of 6 episodes each, by steps (a budget no share
        // uses up) as by `merge_every = 6`.
        let rb = with(
            seed("cartpole-robust.frb"),
            &[
                (SettingName::Agents, 2.0),
                (SettingName::MaxEpisodes, 12.0),
                (SettingName::StopWindow, 100.0),
            ],
        );
        let learn = |setting, v| {
            let mut team = Team::new(&with(rb.clone(), &[(setting, v)]), Backend::Cached).unwrap();
            let (summary, log) = logged(&mut team);
            (summary.episodes, summary.steps, log, bits(team.engine()))
        };
        let by_steps = learn(SettingName::MergeSteps, 1e9);
        assert_eq!(by_steps, learn(SettingName::MergeEvery, 6.0));
        assert_eq!((by_steps.0, by_steps.2.len()), (12, 1));
    }

    #[test]
    fn rounds_of_steps_end_at_max_episodes_reporting_ended_episodes() {
        // 3 agents, rounds of 5 steps (shorter than most episodes), 14 episodes: shares of
        // 5, 5 and 4; a report only after a round by which an episode ended; every agent on
        // the merged base at the end.
        let rb = with(
            seed("cartpole-robust.frb"),
            &[
                (SettingName::Agents, 3.0),
                (SettingName::MergeSteps, 5.0),
                (SettingName::MaxEpisodes, 14.0),
                (SettingName::StopWindow, 100.0),
            ],
        );
        let mut team = Team::new(&rb, Backend::Cached).unwrap();
        assert_eq!(team.shares(), [5, 5, 4]);
        let (summary, log) = logged(&mut team);
        assert_eq!(summary.episodes, 14);
        let episodes: Vec<usize> = log.iter().map(|r| r.episode).collect();
        assert!(episodes.windows(2).all(|w| w[0] < w[1]), "{episodes:?}");
        assert_eq!(episodes.last(), Some(&14));
        // Most 5-step rounds end no episode: they run on into the next (a report of no
        // episodes would have no mean), and a report starts where the one before ended.
        assert!(log.len() <= 14);
        assert!(summary.steps > 5 * 3 * log.len(), "{summary:?}");
        for w in log.windows(2) {
            assert_eq!(w[1].rules_before, w[0].rules);
        }
        for m in &team.members {
            assert_eq!(bits(&m.agent.engine), bits(team.engine()));
        }
        let started: usize = team.members.iter().map(|m| m.episodes).sum();
        assert!(started >= 14);
    }

    #[test]
    fn an_episode_that_ran_while_the_base_was_not_settled_does_not_count_as_settled() {
        // Random starts, a window of 2. Two good settled episodes stop; one of them tainted
        // does not. Agent 0's episode, cut after one step, is tainted by a report that was not
        // settled, and ends tainted; a team past `max_episodes` refuses another round.
        let rb = with(
            seed("cartpole-robust.frb"),
            &[
                (SettingName::Agents, 2.0),
                (SettingName::MergeSteps, 1.0),
                (SettingName::StopWindow, 2.0),
                (SettingName::MaxEpisodes, 2.0),
            ],
        );
        let mut team = Team::new(&rb, Backend::Cached).unwrap();
        let good = EpisodeOutcome {
            steps: 3,
            reward: 1.0,
            success: true,
        };
        assert!(team.stop_test(true, &[(good, false), (good, false)]));
        team.streak = 0;
        assert!(!team.stop_test(true, &[(good, true), (good, false)]));
        let problem = &team.problem;
        let cut = team.members[0].play_steps(problem, 1, 1);
        assert!(cut.outcomes.is_empty() && team.members[0].running.is_some());
        team.stop_test(true, &[]);
        assert!(!team.members[0].tainted);
        team.stop_test(false, &[]);
        assert!(team.members[0].tainted && !team.members[1].tainted);
        let problem = &team.problem;
        let ended = team.members[0].play_steps(problem, usize::MAX, 1);
        assert!(ended.tainted && ended.outcomes.len() == 1);
        assert!(!team.members[0].tainted && team.members[0].running.is_none());
        team.episodes = 2;
        let err = team.round().unwrap_err();
        assert!(err.to_string().contains("`max_episodes` = 2"), "{err}");
    }

    #[test]
    fn agents_that_learn_alike_learn_as_one_learner() {
        // Mountain car from its fixed start, clean and greedy: both agents run the same
        // episode every round, so each merge is that episode's rule-base, the stop test holds
        // in the round the single learner's holds in, and the result is the same bits.
        let rb = with(
            seed("mountaincar.frb"),
            &[
                (SettingName::Epsilon, 0.0),
                (SettingName::MaxEpisodes, 400.0),
            ],
        );
        let mut rb = rb;
        rb.settings
            .set(SettingName::CompatMode, SettingValue::Word("clean".into()));
        let mut learner = Learner::new(&rb, Backend::Cached).unwrap();
        let mut solo = Vec::new();
        let one = learner
            .train(|r| {
                solo.push(*r);
                ControlFlow::Continue(())
            })
            .unwrap();
        assert!(one.stop_met, "{one:?}");
        let two = with(
            rb.clone(),
            &[(SettingName::Agents, 2.0), (SettingName::MergeEvery, 1.0)],
        );
        let mut team = Team::new(&two, Backend::Cached).unwrap();
        let (summary, rounds) = logged(&mut team);
        assert!(summary.stop_met);
        assert_eq!(summary.episodes, 2 * one.episodes);
        assert_eq!(summary.steps, 2 * one.steps);
        assert_eq!(bits(team.engine()), bits(learner.engine()));
        let strip = |r: &EpisodeReport| (r.outcome, r.rules_before, r.rules, r.max_dq, r.stop);
        assert_eq!(
            rounds.iter().map(strip).collect::<Vec<_>>(),
            solo.iter().map(strip).collect::<Vec<_>>()
        );
        assert_eq!(rounds[0].episode, 2);
    }

    #[test]
    fn a_team_learns_the_same_bits_with_and_without_the_weight_cache() {
        // After every merge the caches keep, copy and re-extend weights; the uncached team
        // recomputes every answer. Three agents, several merges, random starts.
        let rb = with(
            seed("cartpole-robust.frb"),
            &[
                (SettingName::Agents, 3.0),
                (SettingName::MergeEvery, 4.0),
                (SettingName::MaxEpisodes, 36.0),
            ],
        );
        let learn = |backend| {
            let mut team = Team::new(&rb, backend).unwrap();
            let (_, log) = logged(&mut team);
            (bits(team.engine()), log)
        };
        let (cached, direct) = (learn(Backend::Cached), learn(Backend::Direct));
        assert!(cached.0.len() > rb.rules.len() + 20, "rules were learned");
        assert_eq!(cached, direct);
    }

    #[test]
    fn the_last_round_shares_out_what_is_left_agent_by_agent() {
        // No stop (a window longer than the run): 3 agents, 4 episodes each per round, 14 in
        // all: a round of 4 + 4 + 4, then 2 + 0 + 0.
        let rb = with(
            seed("cartpole-robust.frb"),
            &[
                (SettingName::Agents, 3.0),
                (SettingName::MergeEvery, 4.0),
                (SettingName::MaxEpisodes, 14.0),
                (SettingName::StopWindow, 100.0),
            ],
        );
        let mut team = Team::new(&rb, Backend::Cached).unwrap();
        assert_eq!(team.shares(), [4, 4, 4]);
        let first = team.round().unwrap();
        assert_eq!((first.episode, first.rules_before), (12, rb.rules.len()));
        assert_eq!(team.shares(), [2, 0, 0]);
        let mut episodes = vec![];
        let summary = team
            .train(|r| {
                episodes.push(r.episode);
                ControlFlow::Continue(())
            })
            .unwrap();
        assert_eq!((summary.episodes, episodes), (2, vec![14]));
        assert_eq!(
            team.members.iter().map(|m| m.episodes).collect::<Vec<_>>(),
            [6, 4, 4]
        );
        // Every agent continues from the merged base, weight cache and all.
        for m in &team.members {
            assert_eq!(bits(&m.agent.engine), bits(team.engine()));
            assert!(m.agent.updater.writes().0.iter().all(|&v| v == 0));
        }
    }
}
