//! The real oracle: greedy, non-learning episodes of a benchmark (docs/friq-spec.md 5 "Frame": the
//! 3.4 episode with no updates and greedy selection), run by the learner's
//! [`learn::evaluate::Evaluator`](crate::learn::evaluate::Evaluator).
//!
//! Most candidates are the input with some rules left out, in input order (MIN_Q, MAX_Q, the
//! group and cluster removals, the builds from input rules). Those run on the input's engine
//! with the other rules switched off, through the learner's Shepard-weight cache, so a state
//! seen in any earlier episode costs no distance or power again. Candidates with new or changed
//! rules (merged means, centroids, `any` antecedents, reorders) get an engine of their own.
//!
//! Evaluators are kept in a pool, one per concurrent caller, so rayon workers never share
//! one; the answers are bit-identical whichever evaluator (and cache state) serves a call.
//!
//! **Replay.** Every subset episode is recorded ([`Trajectory`]); the [`TRAJECTORIES`]
//! recorded or used last are kept. A subset candidate is replayed against the kept trajectory of
//! a superset that leaves out the fewest rules ([`crate::learn::replay`]): MIN_Q's next
//! candidate is the last accepted rule-base without one rule, so its episode costs O(|R|·N)
//! per step until the greedy action changes. Which trajectory serves (or none) never changes
//! an outcome, only its cost.
//!
//! **Many starts** (docs/friq-spec.md 9). With `reduction_episodes = N > 1` every candidate
//! runs N greedy episodes, episode i from `reset(episode_seed(seed, i))` ([`Problem::episode_seed`],
//! the starts `friq evaluate` draws), each at most `reduction_horizon` steps. The N episodes
//! of a candidate run in parallel on rayon and are combined in start order
//! ([`Outcome::over`]), so the outcome does not depend on the thread count. Every start keeps
//! its own recorded trajectories, and an episode replays only against one of its own start:
//! a candidate costs about N times one replayed episode. When every episode starts in the
//! same state ([`Problem::fixed_start`]) the N episodes are the same episode: it runs once.

use std::borrow::Cow;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use rayon::prelude::*;

use super::rules::same_bits;
use super::{Oracle, Outcome, RuleList};
use crate::error::{Diagnostics, Error};
use crate::learn::evaluate::Evaluator as Episodes;
use crate::learn::problem::{Problem, ProblemBuilder};
use crate::learn::replay::bitset;
use crate::learn::{Backend, EpisodeOutcome, Trajectory};
use crate::model::{Rule, RuleBase, SettingName};

/// Greedy episodes of a rule-base's environment.
pub struct EpisodeOracle {
    problem: Problem,
    /// The rule-base the candidates come from (its rules are the input).
    template: RuleBase,
    backend: Backend,
    /// Cloned for every new pool member (behind a lock: evaluators hold sessions, which are
    /// used by one thread at a time).
    prototype: Mutex<Episodes>,
    pool: Mutex<Vec<Episodes>>,
    /// The judging episodes N (`reduction_episodes`).
    episodes: usize,
    /// Per start that runs, the recorded subset episodes from it, the most recently recorded
    /// or used first.
    trajectories: Vec<Mutex<Vec<Arc<Trajectory>>>>,
    replay: bool,
    /// Reduction inputs seen, and whether each is the template's rules.
    inputs: Mutex<Vec<(Arc<[Rule]>, bool)>>,
    /// Rules candidates created (merged, centroids, `any` antecedents), appended after the
    /// input in every evaluator of the pool, so that such candidates run on the shared
    /// engine and cache as ordered lists of rules ([`Evaluator::run_ordered`]).
    created: Mutex<Created>,
}

/// The created rules, by their bits, in the order they were appended.
#[derive(Debug, Default)]
struct Created {
    index: HashMap<Vec<u64>, usize>,
    rules: Vec<Rule>,
}

/// How many recorded episodes the oracle keeps (about `steps·(5N + 2m + 2)·8` bytes each:
/// 0.9 MB for cart-pole). Enough for every strategy of `--strategy all` to find its current
/// rule-base's most of the time; a miss costs one full simulation. With many starts they are
/// shared out among the starts, [`PER_START`] at least each.
const TRAJECTORIES: usize = 32;

/// The fewest recorded episodes kept per start: the current rule-base's and those of the
/// candidates evaluated beside it.
const PER_START: usize = 4;

impl EpisodeOracle {
    /// The oracle for the rules of `rb` in its environment, with its settings.
    ///
    /// # Errors
    /// No or an unknown environment, bad settings, or rules FIVE cannot load.
    pub fn new(rb: &RuleBase) -> Result<EpisodeOracle, Diagnostics> {
        EpisodeOracle::with_backend(rb, Backend::Cached)
    }

    /// The oracle computing Q values by `backend` ([`Backend::Direct`] is the uncached
    /// baseline of `friq bench`; both give the same bits).
    ///
    /// # Errors
    /// As [`EpisodeOracle::new`].
    pub fn with_backend(rb: &RuleBase, backend: Backend) -> Result<EpisodeOracle, Diagnostics> {
        EpisodeOracle::build(&Problem::builder(rb), backend)
    }

    /// The oracle for the rules of the rule-base of `problem`, in the environment `problem`
    /// names (e.g. sessions a caller opens, [`ProblemBuilder::sessions`]); candidates
    /// evaluated in parallel open one session each.
    ///
    /// # Errors
    /// What [`ProblemBuilder::build`] refuses, or rules FIVE cannot load.
    pub fn build(
        problem: &ProblemBuilder<'_>,
        backend: Backend,
    ) -> Result<EpisodeOracle, Diagnostics> {
        let rb = problem.rulebase();
        let judged = problem.with_rulebase(&judged(rb)).build()?;
        EpisodeOracle::with_problem(judged, rb, backend)
    }

    fn with_problem(
        problem: Problem,
        rb: &RuleBase,
        backend: Backend,
    ) -> Result<EpisodeOracle, Diagnostics> {
        let prototype = Episodes::new(&problem, rb, backend)?;
        // A whole number from 1, checked with the other settings by the problem.
        let episodes = rb
            .settings
            .number(SettingName::ReductionEpisodes)
            .map_or(1, |n| n as usize);
        let starts = if problem.fixed_start() { 1 } else { episodes };
        Ok(EpisodeOracle {
            problem,
            template: rb.clone(),
            backend,
            prototype: Mutex::new(prototype),
            pool: Mutex::new(Vec::new()),
            episodes,
            trajectories: (0..starts).map(|_| Mutex::new(Vec::new())).collect(),
            replay: true,
            inputs: Mutex::new(Vec::new()),
            created: Mutex::new(Created::default()),
        })
    }

    /// The same oracle simulating every candidate in full (the baseline replay is timed
    /// against in `friq bench reduction`; the outcomes are the same bits).
    pub fn without_replay(mut self) -> EpisodeOracle {
        self.replay = false;
        self
    }

    /// Whether a run's shared input is this oracle's rules (bit for bit): compared once per
    /// input, then known by identity (the input is kept, so its address is not reused).
    fn is_template(&self, input: &Arc<[Rule]>) -> bool {
        let mut known = self.inputs.lock().expect("no panics while locked");
        if let Some((_, same)) = known.iter().find(|(k, _)| Arc::ptr_eq(k, input)) {
            return *same;
        }
        let rules = &self.template.rules;
        let same =
            input.len() == rules.len() && input.iter().zip(rules).all(|(a, b)| same_bits(a, b));
        known.push((Arc::clone(input), same));
        same
    }

    /// The candidate as indices into the input followed by the created rules (new ones
    /// registered), when the cache serves it and the created rules stay fewer than the input
    /// (every cache entry grows by each of them); else `None`. O(n).
    fn ordered(&self, rules: &RuleList) -> Option<Vec<usize>> {
        if self.backend != Backend::Cached || !self.is_template(rules.input()) {
            return None;
        }
        let n = self.template.rules.len();
        let dims = self.template.states.len();
        let mut created = self.created.lock().expect("no panics while locked");
        let mut order = Vec::with_capacity(rules.len());
        for (i, rule) in rules.rules().enumerate() {
            if let Some(s) = rules.input_index(i) {
                order.push(s);
                continue;
            }
            let key: Vec<u64> = rule
                .antecedents()
                .chain([rule.q])
                .map(f64::to_bits)
                .collect();
            let at = match created.index.get(&key) {
                Some(&at) => at,
                None => {
                    // What the engine loads: one antecedent per dimension, none infinite.
                    let loads =
                        rule.states.len() == dims && rule.antecedents().all(|x| !x.is_infinite());
                    if !loads || created.rules.len() >= n {
                        return None;
                    }
                    let at = created.rules.len();
                    created.rules.push(rule.clone());
                    created.index.insert(key, at);
                    at
                }
            };
            order.push(n + at);
        }
        Some(order)
    }

    /// Run on an evaluator of the pool (or a fresh copy of the prototype).
    fn with_pooled<T>(&self, f: impl FnOnce(&mut Episodes) -> T) -> T {
        let taken = self.pool.lock().expect("no panics while locked").pop();
        let mut ev = taken.unwrap_or_else(|| {
            self.prototype
                .lock()
                .expect("no panics while locked")
                .clone()
        });
        let out = f(&mut ev);
        self.pool.lock().expect("no panics while locked").push(ev);
        out
    }
}

impl EpisodeOracle {
    /// The judging episodes N (`reduction_episodes`, default 1).
    pub fn episodes(&self) -> usize {
        self.episodes
    }

    /// The episode from start `start` of the input rules `keep` (strictly increasing), by
    /// replay when a kept trajectory of a superset from that start serves (see the module
    /// documentation). O(n/64) per kept trajectory to choose.
    fn subset(&self, keep: &[usize], start: usize) -> Result<EpisodeOutcome, Error> {
        let n = self.template.rules.len();
        if !self.replay {
            let mut active = vec![false; n];
            keep.iter().for_each(|&r| active[r] = true);
            let seed = self.problem.episode_seed(start);
            return self.with_pooled(|ev| {
                ev.run_episode(&self.problem, Some(&active), seed, None)
                    .map_err(|f| f.into_error(start + 1))
            });
        }
        let bits = bitset(keep, n);
        let trajectories = &self.trajectories[start];
        let reference = {
            let mut kept = trajectories.lock().expect("no panics while locked");
            let best = kept
                .iter()
                .enumerate()
                .filter_map(|(i, t)| Some((t.removed_for(&bits, keep.len())?, i)))
                .min_by_key(|&(removed, _)| removed)
                .map(|(_, i)| i);
            // Least recently used last: the reference of every candidate stays.
            best.map(|i| {
                let t = kept.remove(i);
                kept.insert(0, Arc::clone(&t));
                t
            })
        };
        let (outcome, recorded) = self
            .with_pooled(|ev| ev.run_recorded(&self.problem, start, keep, reference.as_deref()))?;
        if let Some(t) = recorded {
            let per_start = (TRAJECTORIES / self.trajectories.len()).max(PER_START);
            let mut kept = trajectories.lock().expect("no panics while locked");
            kept.insert(0, Arc::new(t));
            kept.truncate(per_start);
        }
        Ok(outcome)
    }

    /// How a candidate runs on the shared engine, decided once for all its episodes; `None`
    /// when it needs an engine of its own.
    fn route<'r>(&self, rules: &'r RuleList) -> Option<Route<'r>> {
        let fast = rules
            .input_subset()
            .filter(|_| self.is_template(rules.input()))
            .map(Cow::Borrowed);
        let slow = || subset_of(&self.template.rules, rules).map(Cow::Owned);
        match fast.or_else(slow) {
            Some(keep) => Some(Route::Subset(keep)),
            None => self.ordered(rules).map(Route::Ordered),
        }
    }

    /// The episode from start `start` of a candidate routed as `route`.
    fn run_from(&self, route: &Route<'_>, start: usize) -> Result<EpisodeOutcome, Error> {
        match route {
            Route::Subset(keep) => self.subset(keep, start),
            Route::Ordered(order) => self.with_pooled(|ev| {
                let created = self.created.lock().expect("no panics while locked");
                let from = ev.engine().len() - self.template.rules.len();
                ev.push_rules(&created.rules[from..])
                    .expect("created rules are checked to load");
                drop(created);
                ev.run_ordered(&self.problem, start, order)
            }),
        }
    }

    /// The episodes of a candidate on an engine of its own (one engine for all its starts,
    /// run in start order).
    fn run_own(&self, rules: &RuleList, starts: usize) -> Result<Vec<EpisodeOutcome>, Error> {
        let mut rb = self.template.clone();
        rb.rules = rules.to_rules();
        let mut ev = Episodes::new(&self.problem, &rb, self.backend)?;
        (0..starts)
            .map(|i| {
                ev.run_episode(&self.problem, None, self.problem.episode_seed(i), None)
                    .map_err(|f| f.into_error(i + 1))
            })
            .collect()
    }
}

/// How a candidate's episodes run on the shared engine and cache (see the module
/// documentation).
enum Route<'r> {
    /// Input rules, by their indices, by replay.
    Subset(Cow<'r, [usize]>),
    /// Input and created rules in this order.
    Ordered(Vec<usize>),
}

/// The rule-base the judging episodes run: `rb` with `max_steps` set to `reduction_horizon`
/// when it is given (docs/friq-spec.md 9).
pub(crate) fn judged(rb: &RuleBase) -> Cow<'_, RuleBase> {
    match rb.settings.get(SettingName::ReductionHorizon) {
        Some(h) => {
            let mut rb = rb.clone();
            rb.settings.set(SettingName::MaxSteps, h);
            Cow::Owned(rb)
        }
        None => Cow::Borrowed(rb),
    }
}

impl Oracle for EpisodeOracle {
    fn judging(&self) -> Option<(&Problem, &RuleBase)> {
        Some((&self.problem, &self.template))
    }

    /// N episodes from the run's first N starts, in parallel when N > 1 (one when every
    /// episode starts in the same state). O(N) episodes.
    fn evaluate(&self, rules: &RuleList) -> Result<Outcome, Error> {
        let starts = self.trajectories.len();
        let route = self.route(rules);
        let mut runs = match route {
            None => self.run_own(rules, starts)?,
            Some(route) if starts == 1 => vec![self.run_from(&route, 0)?],
            Some(route) => (0..starts)
                .into_par_iter()
                .map(|i| self.run_from(&route, i))
                .collect::<Result<Vec<_>, Error>>()?,
        };
        if runs.len() < self.episodes {
            // A fixed start: every episode is the first.
            runs = vec![runs[0]; self.episodes];
        }
        Ok(Outcome::over(&runs).expect("at least one episode"))
    }
}

/// The indices of `rules` in `input` when they are input rules in input order (bit-equal
/// antecedents and q), else `None`. O(n) rules compared.
fn subset_of(input: &[Rule], rules: &RuleList) -> Option<Vec<usize>> {
    let mut keep = Vec::with_capacity(rules.len());
    let mut next = 0;
    for r in rules.rules() {
        let found = (next..input.len()).find(|&i| same_bits(&input[i], r))?;
        keep.push(found);
        next = found + 1;
    }
    Some(keep)
}
