//! FRIQ-learning with incremental rule-base construction (docs/friq-spec.md 3).
//!
//! - [`config`]: the checked settings ([`LearnConfig`]), `--set` overrides.
//! - [`problem`]: what a rule-base describes — environment, state grids and steps, actions.
//! - [`episode`]: the episode loop of 3.4, shared by learning and evaluation.
//! - [`position`]: the closest possible rule position of 3.7.
//! - `update`: the update of 3.6 with rule insertion.
//! - [`construct`]: the construction loop and stop test of 3.9 ([`Learner`]).
//! - [`agents`]: parallel agents that learn side by side and merge their rule-bases
//!   ([`Team`]; `merge` combines them, docs/friq-spec.md 9); [`Construction`] picks one
//!   learner or a team by the `agents` setting.
//! - [`cache`]: the Shepard-weight cache that makes all of it fast ([`QCache`]).
//! - [`evaluate`](mod@evaluate): greedy episodes without learning, reusable by reduction ([`Evaluator`]).
//! - [`replay`]: a rule subset's greedy episode checked against a recorded one ([`Trajectory`]).
//!
//! All arithmetic is f64 in the spec's order, through the FIVE engine ([`crate::five`]) or the
//! cache, which gives the same bits ([`Backend`]).
//!
//! # Compatibility modes (docs/friq-spec.md 7)
//!
//! `compat = reference` (the default) reproduces the reference C port's rule-bases bit for
//! bit, quirks included:
//! - Q5: skip_rules = 1 — after a rule is appended, ordinary updates leave the newest rule
//!   alone until the next insertion attempt; the flag is not reset between episodes.
//! - Q6: the first selection and the first update use the unquantised start state s0.
//! - Q7: a terminal step still bootstraps on `Qp = Q(sq2, a2)`.
//! - Q8: consequents are overwritten with `Qn + dQ·w_i` (`Qn + dQ` on an exact hit).
//! - Selection is purely greedy, as in every reference run (norandom = 1): `epsilon` is kept
//!   in the file but unused, so the random branch of Q2 never runs.
//!
//! `compat = clean` is the documented fixed behaviour:
//! - Q5: no skipping: every update may write every rule, the newest included.
//! - Q6: s0 is quantised before the first selection.
//! - Q7: a terminal step does not bootstrap: `dQ = α·(r − Qn)`.
//! - Q8: the paper's incremental update (eq. 9): `q_i += dQ·w_i` for `w_i > 0.05`, and
//!   `q_h += dQ` on an exact hit.
//! - Q2, Q4: ε-greedy selection: when a uniform draw in [0, 1) is below ε, a uniform random
//!   action (`rand_pcg::Pcg64` seeded with `seed`); ε is multiplied by 0.99 after every
//!   episode, as \[M\] does.
//!
//! Both modes:
//! - Q1 is not reproduced: at most `max_episodes` episodes run, exactly that many when the
//!   stop test never holds (\[C\] stops one short; no reference run gets there).
//! - Q3: midpoint insertion follows \[M\] (see [`position`]).
//! - Q9: an exact hit is answered by the run's policy ([`LearnConfig::exact_hit`]: the first
//!   hitting rule, as \[C\], in `compat = reference`, the mean in `compat = clean`);
//!   construction never puts two rules in one cell, so the two agree while learning.
//! - A dimension without `resolution` takes the smallest gap between its term values as its
//!   step ε ([`problem::resolution`]).

pub(crate) mod agents;
pub(crate) mod cache;
pub(crate) mod config;
pub(crate) mod construct;
pub(crate) mod episode;
pub(crate) mod evaluate;
pub(crate) mod hasher;
mod merge;
pub(crate) mod position;
pub(crate) mod problem;
mod qvalues;
pub(crate) mod replay;
mod update;

#[cfg(test)]
mod tests;

pub use agents::{Construction, Team, agent_seed};
pub use cache::{QCache, Rules};
pub use config::{AppliedOverride, LearnConfig, apply_overrides, check_dimensions};
pub use construct::{EpisodeReport, Learner, Stopped, TrainSummary};
pub use episode::{EpisodeOutcome, Failure, OutOfRange, StepRecord};
pub use evaluate::{Evaluator, evaluate};
pub use position::InsertionGrids;
pub use problem::{Problem, ProblemBuilder, resolution};
pub use qvalues::Backend;
pub use replay::Trajectory;

use crate::error::Diagnostics;
use crate::model::RuleBase;

/// Construct a rule-base from `rb` with its settings: the learned rule-base and how the run
/// ended (a one-off [`Construction`]: one learner, or parallel agents when `agents` > 1).
///
/// # Errors
/// As [`Learner::new`], or the environment failed.
pub fn train(rb: &RuleBase, backend: Backend) -> Result<(RuleBase, TrainSummary), Diagnostics> {
    let mut learner = Construction::new(rb, backend)?;
    let summary = learner
        .train(|_| std::ops::ControlFlow::Continue(()))
        .map_err(|s| s.error)?;
    Ok((learner.rulebase(rb), summary))
}
