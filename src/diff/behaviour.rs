//! What two rule-bases *do*, side by side: both run N greedy episodes from the same seeded
//! starts through [`crate::workflow::evaluate`] (no second evaluator), each in its own environment.
//!
//! Episode i of both starts from `reset(episode_seed(S, i))` (docs/friq-spec.md 9) with one
//! seed S and one horizon H, so the comparison is paired: start by start, which one succeeded.
//! The verdict goes by the success count, then by the mean reward; the exact McNemar test on
//! the starts only one of them succeeds from says how likely a success difference that large
//! is by chance (two-sided, p = min(1, 2·P(X <= min(n_a, n_b))), X ~ Binomial(n_a + n_b, 1/2)).

use serde::Serialize;

use crate::error::Diagnostics;
use crate::evaluation::{self, EpisodeStart, EvaluateOptions, Evaluation};
use crate::model::RuleBase;

/// How many of each side's worst starts the comparison keeps (as `friq evaluate` lists).
const WORST: usize = 5;

/// Which rule-base.
///
/// ```
/// use friq::diff::{BehaviourVerdict, Side};
/// use friq::workflow::EvaluateOptions;
///
/// let a = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let mut b = a.clone();
/// b.rules.truncate(1);
/// let behaviour = friq::diff::compare_behaviour(&a, &b, &EvaluateOptions::new(3)?)?;
/// if let BehaviourVerdict::MoreSuccesses(side) | BehaviourVerdict::HigherReward(side) =
///     behaviour.verdict
/// {
///     assert!(matches!(side, Side::A | Side::B));
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// The first (before).
    A,
    /// The second (after).
    B,
}

/// Which rule-base behaved better, and by what.
///
/// ```
/// use friq::diff::BehaviourVerdict;
/// use friq::workflow::EvaluateOptions;
///
/// let a = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let behaviour = friq::diff::compare_behaviour(&a, &a, &EvaluateOptions::new(3)?)?;
/// assert_eq!(behaviour.verdict, BehaviourVerdict::Tie);
/// assert!(behaviour.identical);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BehaviourVerdict {
    /// It succeeded from more of the starts.
    MoreSuccesses(Side),
    /// As many successes, a higher mean reward.
    HigherReward(Side),
    /// As many successes and the same mean reward.
    Tie,
    /// As many successes, in environments that differ: their rewards are on scales of their
    /// own, so the mean rewards decide nothing.
    Incomparable,
}

/// The starts by who succeeded from them.
///
/// ```
/// use friq::workflow::EvaluateOptions;
///
/// let a = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let paired = friq::diff::compare_behaviour(&a, &a, &EvaluateOptions::new(4)?)?.paired;
/// assert!(paired.only_a.is_empty() && paired.only_b.is_empty());
/// assert_eq!(paired.both + paired.neither, 4);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Paired {
    /// Both succeeded.
    pub both: usize,
    /// The episodes (1-based) only `a` succeeded in.
    pub only_a: Vec<usize>,
    /// The episodes only `b` succeeded in.
    pub only_b: Vec<usize>,
    /// Neither succeeded.
    pub neither: usize,
}

/// The behaviour of both rule-bases on the same starts.
///
/// ```
/// use friq::workflow::EvaluateOptions;
///
/// let a = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let mut b = a.clone();
/// b.rules.truncate(1);
/// let mut diff = friq::diff::compare(&a, &b, friq::diff::DEFAULT_TOLERANCE);
/// let behaviour = friq::diff::compare_behaviour(&a, &b, &EvaluateOptions::new(3)?.seed(7))?;
/// assert_eq!((behaviour.episodes, behaviour.seed), (3, 7));
/// assert!(behaviour.same_environment && behaviour.same_starts);
/// diff.behaviour = Some(behaviour);
/// assert!(friq::diff::text(&diff, friq::diff::View::Full, false).contains("successes"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Behaviour {
    /// Episodes each ran.
    pub episodes: usize,
    /// The seed S of the starts, shared by both.
    pub seed: u64,
    /// The horizon H, shared by both.
    pub max_steps: usize,
    /// Whether both files declare the same environment (otherwise each ran in its own).
    pub same_environment: bool,
    /// Whether every episode began in the same first observation on both sides (`start`
    /// lines or environments that differ make them differ).
    pub same_starts: bool,
    /// Whether every episode had the same steps, reward and success on both sides.
    pub identical: bool,
    /// `a`'s evaluation (its `worst` lists its 5 worst starts).
    pub a: Evaluation,
    /// `b`'s evaluation.
    pub b: Evaluation,
    /// The starts by who succeeded from them.
    pub paired: Paired,
    /// The exact McNemar p-value of the success difference (1 when no start tells them apart).
    pub p_value: f64,
    /// Which behaved better.
    pub verdict: BehaviourVerdict,
}

/// Runs `a` and `b` on the same starts: `options`' episodes, seed and horizon, where an unset
/// seed or horizon is `a`'s own (`seed`, `max_steps`) and `b` takes the same. Each runs in its
/// own environment with its own `start` lines, and each episode succeeds by its own file's
/// test (`success_above`), as `friq evaluate` would judge it. `options`' count of worst starts
/// is not used (each side keeps its 5 worst). O(episodes × steps) greedy decisions per side.
///
/// ```
/// use friq::workflow::EvaluateOptions;
///
/// let a = friq::load("rulebases/mountaincar.frb".as_ref())?;
/// let options = EvaluateOptions::new(2)?.max_steps(50)?;
/// let behaviour = friq::diff::compare_behaviour(&a, &a, &options)?;
/// assert_eq!(behaviour.max_steps, 50);
/// assert_eq!(behaviour.p_value, 1.0); // no start tells them apart
/// assert_eq!(behaviour.a.successes, behaviour.b.successes);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// A rule-base that cannot run, or an environment that failed, with a note naming the
/// rule-base.
pub fn compare_behaviour(
    a: &RuleBase,
    b: &RuleBase,
    options: &EvaluateOptions,
) -> Result<Behaviour, Diagnostics> {
    let all = options.clone().worst(usize::MAX);
    let mut ea = evaluate(a, &all)?;
    let same = all
        .seed(ea.seed)
        .max_steps(ea.max_steps)
        .map_err(Diagnostics::from)?;
    let mut eb = evaluate(b, &same)?;
    let (runs_a, runs_b) = (by_episode(&ea), by_episode(&eb));
    let paired = pair(&runs_a, &runs_b);
    let same_starts = runs_a.iter().zip(&runs_b).all(|(x, y)| x.start == y.start);
    let identical = runs_a.iter().zip(&runs_b).all(|(x, y)| {
        (x.steps, x.success) == (y.steps, y.success) && x.reward.to_bits() == y.reward.to_bits()
    });
    ea.worst.truncate(WORST);
    eb.worst.truncate(WORST);
    Ok(Behaviour {
        episodes: ea.episodes,
        seed: ea.seed,
        max_steps: ea.max_steps,
        same_environment: a.environment == b.environment,
        same_starts,
        identical,
        p_value: mcnemar_exact(paired.only_a.len(), paired.only_b.len()),
        verdict: verdict(&ea, &eb, a.environment == b.environment),
        paired,
        a: ea,
        b: eb,
    })
}

fn evaluate(rb: &RuleBase, options: &EvaluateOptions) -> Result<Evaluation, Diagnostics> {
    evaluation::evaluate(rb, options).map_err(|d| {
        let note = format!("while evaluating `{}` for the comparison", rb.name);
        Diagnostics(
            d.0.into_iter()
                .map(|e| e.note(None, note.clone()))
                .collect(),
        )
    })
}

/// Every episode, in episode order (the evaluation lists them worst first).
fn by_episode(e: &Evaluation) -> Vec<&EpisodeStart> {
    let mut runs: Vec<&EpisodeStart> = e.worst.iter().collect();
    runs.sort_by_key(|r| r.episode);
    runs
}

fn pair(a: &[&EpisodeStart], b: &[&EpisodeStart]) -> Paired {
    let mut p = Paired {
        both: 0,
        only_a: Vec::new(),
        only_b: Vec::new(),
        neither: 0,
    };
    for (x, y) in a.iter().zip(b) {
        match (x.success, y.success) {
            (true, true) => p.both += 1,
            (true, false) => p.only_a.push(x.episode),
            (false, true) => p.only_b.push(x.episode),
            (false, false) => p.neither += 1,
        }
    }
    p
}

fn verdict(a: &Evaluation, b: &Evaluation, same_environment: bool) -> BehaviourVerdict {
    let side = |a_wins: bool| if a_wins { Side::A } else { Side::B };
    if a.successes != b.successes {
        BehaviourVerdict::MoreSuccesses(side(a.successes > b.successes))
    } else if !same_environment {
        BehaviourVerdict::Incomparable
    } else if a.reward.mean != b.reward.mean {
        BehaviourVerdict::HigherReward(side(a.reward.mean > b.reward.mean))
    } else {
        BehaviourVerdict::Tie
    }
}

/// The two-sided exact McNemar p-value for `n_a` starts only `a` succeeded from and `n_b`
/// only `b` did: min(1, 2·P(X <= min)) with X ~ Binomial(n_a + n_b, 1/2). The binomial
/// probabilities are summed in logs, so large counts do not overflow. O(min(n_a, n_b)).
///
/// ```
/// use friq::diff::mcnemar_exact;
///
/// assert_eq!(mcnemar_exact(0, 0), 1.0);
/// assert_eq!(mcnemar_exact(3, 3), 1.0);
/// assert!((mcnemar_exact(6, 0) - 0.03125).abs() < 1e-12); // 2 · (1/2)^6
/// ```
pub fn mcnemar_exact(n_a: usize, n_b: usize) -> f64 {
    let n = n_a + n_b;
    if n == 0 {
        return 1.0;
    }
    let (nf, ln2) = (n as f64, std::f64::consts::LN_2);
    let (mut ln_choose, mut tail) = (0.0, 0.0);
    for k in 0..=n_a.min(n_b) {
        if k > 0 {
            ln_choose += ((nf - k as f64 + 1.0) / k as f64).ln();
        }
        tail += (ln_choose - nf * ln2).exp();
    }
    (2.0 * tail).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rewards_of_different_environments_decide_nothing() {
        let e = |successes: usize, reward: f64| Evaluation {
            rulebase: "r".into(),
            environment: "e".into(),
            seed: 0,
            max_steps: 1,
            episodes: 4,
            successes,
            success_rate: successes as f64 / 4.0,
            success_interval: [0.0, 1.0],
            steps: crate::evaluation::Stats {
                mean: 1.0,
                min: 1.0,
                max: 1.0,
            },
            reward: crate::evaluation::Stats {
                mean: reward,
                min: reward,
                max: reward,
            },
            worst: Vec::new(),
            fixed_start: false,
            reward_threshold: None,
            solved: None,
        };
        assert_eq!(
            verdict(&e(2, 1.0), &e(2, 5.0), false),
            BehaviourVerdict::Incomparable
        );
        assert_eq!(
            verdict(&e(2, 1.0), &e(2, 5.0), true),
            BehaviourVerdict::HigherReward(Side::B)
        );
        assert_eq!(
            verdict(&e(3, 1.0), &e(2, 5.0), false),
            BehaviourVerdict::MoreSuccesses(Side::A)
        );
    }

    #[test]
    fn mcnemar_matches_the_binomial_tail() {
        // 1 of 10 discordant pairs one way: 2·(1 + 10)/1024.
        assert!((mcnemar_exact(1, 9) - 22.0 / 1024.0).abs() < 1e-15);
        assert_eq!(mcnemar_exact(9, 1), mcnemar_exact(1, 9));
        // 0 of 5: 2/32.
        assert!((mcnemar_exact(0, 5) - 2.0 / 32.0).abs() < 1e-15);
        assert_eq!(mcnemar_exact(3, 3), 1.0);
        assert_eq!(mcnemar_exact(0, 0), 1.0);
        // Large counts neither overflow nor round to 0: 2·sum(comb(500, k), k <= 100) / 2^500
        // in Python's exact integers is 1.6596294752173932e-43.
        let p = mcnemar_exact(100, 400);
        assert!((p / 1.659_629_475_217_393_2e-43 - 1.0).abs() < 1e-9, "{p}");
    }
}
