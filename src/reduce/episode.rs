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

use std::sync::{Arc, Mutex};

use super::{Oracle, Outcome};
use crate::error::{Diagnostics, Error};
use crate::learn::evaluate::Evaluator as Episodes;
use crate::learn::problem::Problem;
use crate::learn::replay::bitset;
use crate::learn::{Backend, Trajectory};
use crate::model::{Rule, RuleBase};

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
    /// Recorded subset episodes, the most recently recorded or used first.
    trajectories: Mutex<Vec<Arc<Trajectory>>>,
    replay: bool,
}

/// How many recorded episodes the oracle keeps (about `steps·(5N + 2m + 2)·8` bytes each:
/// 0.9 MB for cart-pole). Enough for every strategy of `--strategy all` to find its current
/// rule-base's most of the time; a miss costs one full simulation.
const TRAJECTORIES: usize = 32;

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
        EpisodeOracle::with_problem(Problem::new(rb)?, rb, backend)
    }

    /// The oracle for the rules of `rb` in sessions `sessions` opens (an environment outside
    /// friq's registry, [`Problem::with_sessions`]); candidates evaluated in parallel open one
    /// session each.
    ///
    /// # Errors
    /// Bad settings, or rules FIVE cannot load.
    pub fn with_sessions(
        rb: &RuleBase,
        sessions: crate::learn::problem::SessionFactory,
    ) -> Result<EpisodeOracle, Diagnostics> {
        EpisodeOracle::with_problem(Problem::with_sessions(rb, sessions)?, rb, Backend::Cached)
    }

    fn with_problem(
        problem: Problem,
        rb: &RuleBase,
        backend: Backend,
    ) -> Result<EpisodeOracle, Diagnostics> {
        let prototype = Episodes::new(&problem, rb, backend)?;
        Ok(EpisodeOracle {
            problem,
            template: rb.clone(),
            backend,
            prototype: Mutex::new(prototype),
            pool: Mutex::new(Vec::new()),
            trajectories: Mutex::new(Vec::new()),
            replay: true,
        })
    }

    /// The same oracle simulating every candidate in full (the baseline replay is timed
    /// against in `friq bench reduction`; the outcomes are the same bits).
    pub fn without_replay(mut self) -> EpisodeOracle {
        self.replay = false;
        self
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
    /// The episode of the input rules flagged in `active`, by replay when a kept trajectory
    /// of a superset serves (see the module documentation). O(n/64) per kept trajectory to
    /// choose.
    fn subset(&self, active: &[bool]) -> Result<crate::learn::EpisodeOutcome, Error> {
        if !self.replay {
            return self.with_pooled(|ev| ev.run_subset(&self.problem, active));
        }
        let keep: Vec<usize> = (0..active.len()).filter(|&r| active[r]).collect();
        let bits = bitset(&keep, active.len());
        let reference = {
            let mut kept = self.trajectories.lock().expect("no panics while locked");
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
        let (outcome, recorded) =
            self.with_pooled(|ev| ev.run_recorded(&self.problem, &keep, reference.as_deref()))?;
        if let Some(t) = recorded {
            let mut kept = self.trajectories.lock().expect("no panics while locked");
            kept.insert(0, Arc::new(t));
            kept.truncate(TRAJECTORIES);
        }
        Ok(outcome)
    }
}

impl Oracle for EpisodeOracle {
    fn evaluate(&self, rules: &[Rule]) -> Result<Outcome, Error> {
        let o = match subset_of(&self.template.rules, rules) {
            Some(active) => self.subset(&active)?,
            None => {
                let mut rb = self.template.clone();
                rb.rules = rules.to_vec();
                Episodes::new(&self.problem, &rb, self.backend)?.run(&self.problem)?
            }
        };
        Ok(Outcome {
            steps: o.steps,
            reward: o.reward,
        })
    }
}

/// One flag per input rule when `rules` are input rules in input order (bit-equal
/// antecedents and q), else `None`.
fn subset_of(input: &[Rule], rules: &[Rule]) -> Option<Vec<bool>> {
    let mut active = vec![false; input.len()];
    let mut next = 0;
    for r in rules {
        let found = (next..input.len()).find(|&i| same_bits(&input[i], r))?;
        active[found] = true;
        next = found + 1;
    }
    Some(active)
}

fn same_bits(a: &Rule, b: &Rule) -> bool {
    a.q.to_bits() == b.q.to_bits()
        && a.states.len() == b.states.len()
        && a.antecedents()
            .zip(b.antecedents())
            .all(|(x, y)| x.to_bits() == y.to_bits())
}
