//! One episode (docs/friq-spec.md 3.4), shared by learning and greedy evaluation.
//!
//! ```text
//! s = reset(seed); sq = quantise(s) (the reference's benchmarks: s itself, Q6); a = select(sq)
//! for t in 1..=max_steps:
//!     s2, r, terminated, truncated = step(a); total += r; sq2 = quantise(s2); a2 = select(sq2)
//!     observe(sq, a, r, sq2, a2)        # the learner's update, nothing when evaluating
//!     s = s2; sq = sq2; a = a2; steps += 1
//!     if terminated or truncated: break
//! ```
//!
//! The environment is a [`Session`]; its failures end the episode with a [`Failure`] naming
//! the step. The rewards are summed step by step in order. Every number stays finite: a
//! reward that is not a finite number, a total that leaves the range of 64-bit floats or an
//! update that would make a q infinite ends the episode there ([`Failure::Range`]), before
//! that step changes anything, so what was learned before stays sound. The buffers are allocated once per
//! runner, so an episode itself does not allocate (a process session's I/O aside).

use crate::env::{EnvError, Session};
use crate::error::{Error, ErrorKind};

use super::problem::Problem;

/// What a policy sees after one step: the state and action, the reward and `Qp` of the
/// SARSA update (the successor and its action are the next step's state and action).
#[derive(Debug, Clone, Copy)]
pub struct Transition<'a> {
    /// The (quantised) state `sq` the action was chosen in.
    pub state: &'a [f64],
    /// The action index `a`.
    pub action: usize,
    /// The reward of the step.
    pub reward: f64,
    /// `Qp = Q(sq2, a2)`, computed while choosing `a2` (docs/friq-spec.md 3.5).
    pub next_q: f64,
    /// Whether the task ended with this step (not a time limit).
    pub terminated: bool,
}

/// One step as a trace records it.
#[derive(Debug, Clone, Copy)]
pub struct StepRecord<'a> {
    /// 1-based step number.
    pub step: usize,
    /// The observation before the step.
    pub state: &'a [f64],
    /// The state the action was chosen in: quantised, except the reference's first step (Q6).
    pub quantised: &'a [f64],
    /// The action index.
    pub action: usize,
    /// The action value.
    pub action_value: f64,
    /// The reward of the step.
    pub reward: f64,
    /// Whether the episode ends with this step (the task ended or a time limit struck).
    pub terminal: bool,
    /// The quantised observation after the step.
    pub next_quantised: &'a [f64],
    /// The action chosen there (taken next, unless the episode ends).
    pub next_action: usize,
}

/// The result of one episode ([`EpisodeReport::outcome`](crate::workflow::EpisodeReport)).
///
/// ```
/// use friq::workflow::{EpisodeOutcome, EpisodeReport, Observer};
///
/// struct Successes(std::sync::atomic::AtomicUsize);
///
/// impl Observer for Successes {
///     fn episode(&self, r: &EpisodeReport) {
///         let EpisodeOutcome { success, .. } = r.outcome;
///         if success {
///             self.0.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
///         }
///     }
/// }
/// # let _ = Successes(Default::default());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeOutcome {
    /// Steps run.
    pub steps: usize,
    /// Sum of the rewards, in step order.
    pub reward: f64,
    /// `reward > success_above` (docs/friq-spec.md 3.9, 5).
    pub success: bool,
}

/// An environment failure inside an episode.
#[derive(Debug, Clone)]
pub enum Failure {
    /// A request failed.
    At {
        /// The 1-based step whose `step` request failed; 0 for the `reset`.
        step: usize,
        /// What the environment did.
        error: EnvError,
    },
    /// The session could not be opened or restored.
    Session(Error),
    /// A number left the range of 64-bit floats at a step: the reward itself, the episode's
    /// total, or a rule's q after the update. That step changed nothing.
    Range {
        /// The 1-based step.
        step: usize,
        /// The environment, as `friq evaluate` names it.
        environment: String,
        /// The step's reward.
        reward: f64,
        /// Which number.
        what: OutOfRange,
    },
}

/// Which number left the range ([`Failure::Range`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OutOfRange {
    /// The reward itself is not a finite number.
    Reward,
    /// The episode's total: the rewards before this step summed to the value.
    Total(f64),
    /// A rule's q: the update would make it the value.
    Q(f64),
}

/// An update that would make a rule's q the value, which is not a finite number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct QOutOfRange(pub f64);

impl Failure {
    fn at(step: usize) -> impl FnOnce(EnvError) -> Failure {
        move |error| Failure::At { step, error }
    }

    /// The failure as a friq error naming episode `episode` (1-based) and the step.
    pub fn into_error(self, episode: usize) -> Error {
        let (step, error) = match self {
            Failure::At { step, error } => (step, error),
            Failure::Session(e) => return e,
            Failure::Range {
                step,
                environment,
                reward,
                what,
            } => return out_of_range(episode, step, &environment, reward, what),
        };
        let at = match step {
            0 => "the reset".to_owned(),
            s => format!("step {s}"),
        };
        Error::from(error).within(format_args!("episode {episode}, {at}"))
    }
}

/// The error of [`Failure::Range`]: which number, at which step, and what to do.
fn out_of_range(
    episode: usize,
    step: usize,
    environment: &str,
    reward: f64,
    what: OutOfRange,
) -> Error {
    let r = crate::number::display_number(reward);
    let (message, hint) = match what {
        OutOfRange::Reward => (
            format!("the environment `{environment}` gave the reward {r}, not a finite number"),
            "an environment's rewards must be finite numbers",
        ),
        OutOfRange::Total(before) => (
            format!(
                "the rewards of `{environment}` sum beyond the range of numbers: the reward {r} after a total of {}",
                crate::number::display_number(before)
            ),
            "scale the environment's rewards down: friq sums them as 64-bit floats, which end near 1.8e308",
        ),
        OutOfRange::Q(q) => (
            format!(
                "the reward {r} of `{environment}` drives a rule's q beyond the range of numbers (the update would make it {})",
                crate::number::display_number(q)
            ),
            "scale the environment's rewards down, or lower `gamma`: a q grows to about reward / (1 - gamma)",
        ),
    };
    Error::new(
        ErrorKind::Environment,
        format!("episode {episode}, step {step}: {message}"),
    )
    .hint(hint)
}

/// Chooses actions and, when learning, updates after every step.
pub(crate) trait Policy {
    /// The action for `state` and its Q (the `Qp` of the update).
    fn select(&mut self, state: &[f64]) -> (usize, f64);
    /// Called after every step.
    ///
    /// # Errors
    /// The update would make a rule's q a number that is not finite; then it changed nothing.
    fn observe(&mut self, t: &Transition<'_>) -> Result<(), QOutOfRange>;
    /// Whether [`Policy::before_select`] wants the session's snapshots.
    fn wants_snapshots(&self) -> bool {
        false
    }
    /// Called before every [`Policy::select`] with the session's snapshot and the reward
    /// summed so far, when [`Policy::wants_snapshots`] (a replay records them to resume
    /// there, [`super::replay`]).
    fn before_select(&mut self, _snapshot: &[f64], _total: f64) {}
}

/// Where a resumed episode picks up: the episode as it stood before `select` at the state
/// reached after `steps` steps, with the action chosen there. A restored session continues
/// exactly as the original did, so this restores the episode exactly.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Resume<'a> {
    /// The session's snapshot there.
    pub raw: &'a [f64],
    /// The state `sq` the action was chosen in.
    pub quantised: &'a [f64],
    /// Steps run so far.
    pub steps: usize,
    /// The rewards of those steps, summed in order.
    pub total: f64,
    /// The action chosen in `quantised`.
    pub action: usize,
}

/// The state buffers of an episode, reused across episodes.
#[derive(Debug, Clone)]
pub(crate) struct Buffers {
    s: Vec<f64>,
    s2: Vec<f64>,
    sq: Vec<f64>,
    sq2: Vec<f64>,
    snapshot: Vec<f64>,
}

impl Buffers {
    pub(crate) fn new(n: usize) -> Buffers {
        Buffers {
            s: vec![0.0; n],
            s2: vec![0.0; n],
            sq: vec![0.0; n],
            sq2: vec![0.0; n],
            snapshot: Vec::with_capacity(n + 1),
        }
    }
}

/// Runs one episode of `problem` in `session` under `policy`, from `reset(seed)`.
/// O(max_steps) policy calls.
///
/// # Errors
/// The session failed; the episode's work so far (the policy's updates) stays done.
pub(crate) fn run(
    problem: &Problem,
    session: &mut dyn Session,
    policy: &mut impl Policy,
    b: &mut Buffers,
    seed: Option<u64>,
    trace: Option<&mut dyn FnMut(&StepRecord<'_>)>,
) -> Result<EpisodeOutcome, Failure> {
    let begun = start(problem, session, policy, b, seed)?;
    finish(problem, session, policy, b, trace, begun, usize::MAX).map(Progress::ended)
}

/// An episode under way between two calls of [`advance`]: its state is in the buffers it
/// ran in, with the action chosen there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Running {
    /// The action chosen in the buffers' state `sq`.
    action: usize,
    /// Steps run so far.
    steps: usize,
    /// The rewards of those steps, summed in order.
    total: f64,
}

/// Where [`advance`] left an episode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Progress {
    /// It ended (the task ended, or `max_steps`).
    Ended(EpisodeOutcome),
    /// Its step budget ran out first.
    Running(Running),
}

impl Progress {
    /// The outcome of a loop that ran without a budget, which always ends.
    fn ended(self) -> EpisodeOutcome {
        match self {
            Progress::Ended(o) => o,
            Progress::Running(_) => unreachable!("an episode without a budget ends"),
        }
    }
}

/// Starts an episode of `problem` from `reset(seed)`, as [`run`] does, without stepping it:
/// [`advance`] runs it on. The state goes into `b`.
///
/// # Errors
/// The reset failed.
pub(crate) fn start(
    problem: &Problem,
    session: &mut dyn Session,
    policy: &mut impl Policy,
    b: &mut Buffers,
    seed: Option<u64>,
) -> Result<Running, Failure> {
    session.reset(seed, &mut b.s).map_err(Failure::at(0))?;
    if problem.unquantised_first_step() {
        b.sq.copy_from_slice(&b.s);
    } else {
        problem.quantise(&b.s, &mut b.sq);
    }
    if policy.wants_snapshots() {
        session.snapshot(&mut b.snapshot);
        policy.before_select(&b.snapshot, 0.0);
    }
    let (action, _) = policy.select(&b.sq);
    Ok(Running {
        action,
        steps: 0,
        total: 0.0,
    })
}

/// Runs `episode`, whose state is in `b`, for at most `budget` more steps: the same bits as
/// [`run`] gives for the whole episode, however it is cut (a policy that changed between the
/// calls aside). Returns where it stands and the steps run. O(budget) policy calls.
///
/// # Errors
/// As [`run`]; the steps before the failure stay done.
pub(crate) fn advance(
    problem: &Problem,
    session: &mut dyn Session,
    policy: &mut impl Policy,
    b: &mut Buffers,
    episode: Running,
    budget: usize,
) -> Result<(Progress, usize), Failure> {
    let progress = finish(problem, session, policy, b, None, episode, budget)?;
    let now = match progress {
        Progress::Ended(o) => o.steps,
        Progress::Running(r) => r.steps,
    };
    Ok((progress, now - episode.steps))
}

/// Runs the rest of an episode from `at` (see [`Resume`]): the same bits as the whole
/// episode whose first `at.steps` steps led there. O(max_steps − at.steps) policy calls.
///
/// # Errors
/// The session failed, or cannot be restored to `at`.
pub(crate) fn resume(
    problem: &Problem,
    session: &mut dyn Session,
    policy: &mut impl Policy,
    b: &mut Buffers,
    at: Resume<'_>,
) -> Result<EpisodeOutcome, Failure> {
    if !session.restore(at.raw) {
        return Err(Failure::Session(Error::new(
            ErrorKind::Environment,
            "the environment cannot be restored to a recorded state, so reduction cannot replay episodes in it",
        )));
    }
    b.sq.copy_from_slice(at.quantised);
    let running = Running {
        action: at.action,
        steps: at.steps,
        total: at.total,
    };
    finish(problem, session, policy, b, None, running, usize::MAX).map(Progress::ended)
}

/// The loop of [`run`] from the state in `b` and `episode`, for at most `budget` steps.
fn finish(
    problem: &Problem,
    session: &mut dyn Session,
    policy: &mut impl Policy,
    b: &mut Buffers,
    mut trace: Option<&mut dyn FnMut(&StepRecord<'_>)>,
    episode: Running,
    budget: usize,
) -> Result<Progress, Failure> {
    let config = problem.config();
    let actions = problem.actions();
    let snapshots = policy.wants_snapshots();
    let Running {
        action: mut a,
        mut steps,
        mut total,
    } = episode;
    let until = steps.saturating_add(budget).min(config.max_steps());
    let mut ended = false;
    while steps < until {
        let step = session
            .step(actions[a], &mut b.s2)
            .map_err(Failure::at(steps + 1))?;
        let at = steps + 1;
        let range = |what| Failure::Range {
            step: at,
            environment: problem.env_name().to_owned(),
            reward: step.reward,
            what,
        };
        if !step.reward.is_finite() {
            return Err(range(OutOfRange::Reward));
        }
        if !(total + step.reward).is_finite() {
            return Err(range(OutOfRange::Total(total)));
        }
        total += step.reward;
        problem.quantise(&b.s2, &mut b.sq2);
        if snapshots {
            session.snapshot(&mut b.snapshot);
            policy.before_select(&b.snapshot, total);
        }
        let (a2, q2) = policy.select(&b.sq2);
        steps += 1;
        let ends = step.terminated || step.truncated;
        if let Some(f) = trace.as_mut() {
            f(&StepRecord {
                step: steps,
                state: &b.s,
                quantised: &b.sq,
                action: a,
                action_value: actions[a],
                reward: step.reward,
                terminal: ends,
                next_quantised: &b.sq2,
                next_action: a2,
            });
        }
        policy
            .observe(&Transition {
                state: &b.sq,
                action: a,
                reward: step.reward,
                next_q: q2,
                terminated: step.terminated,
            })
            .map_err(|QOutOfRange(q)| range(OutOfRange::Q(q)))?;
        std::mem::swap(&mut b.s, &mut b.s2);
        std::mem::swap(&mut b.sq, &mut b.sq2);
        a = a2;
        if ends {
            ended = true;
            break;
        }
    }
    if !ended && steps < config.max_steps() {
        return Ok(Progress::Running(Running {
            action: a,
            steps,
            total,
        }));
    }
    Ok(Progress::Ended(EpisodeOutcome {
        steps,
        reward: total,
        success: succeeded(total, config.success_above()),
    }))
}

/// Whether an episode with total reward `reward` succeeded: `reward > success_above`
/// (R_good, docs/friq-spec.md 3.9, 5; NaN never succeeds). The one definition construction's
/// stop test, `friq evaluate` and the reduction's accept test share.
pub fn succeeded(reward: f64, success_above: f64) -> bool {
    reward > success_above
}

pub(crate) use crate::five::first_max;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ties_go_to_the_first_action_and_nan_never_wins() {
        assert_eq!(first_max(&[1.0, 3.0, 3.0]), (1, 3.0));
        assert_eq!(first_max(&[f64::NAN, 2.0, f64::NAN]), (1, 2.0));
        let (i, q) = first_max(&[f64::NAN, f64::NAN]);
        assert_eq!(i, 0);
        assert!(q.is_nan());
        assert_eq!(first_max(&[f64::NEG_INFINITY, -1.0]), (1, -1.0));
    }
}
