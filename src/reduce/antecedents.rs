//! Minimal antecedents (friq's own, docs/friq-spec.md 9): after a reduction, every rule loses
//! the conditions that do not change what the controller does.
//!
//! A reduced rule names every dimension (forward selection's candidates are grid rules, the
//! framework's strategies keep the learned ones), so its sentence talks about inputs that do
//! not matter. A condition left out is `any` (docs/friq-spec.md 2.11: FIVE ignores the
//! dimension for that rule), and it may be left out when the greedy action stays the same on
//! every state the controller meets:
//!
//! 1. **Visits.** The greedy episodes of the rule-base from the given [`Starts`] (the judging
//!    starts of the reduction and of the report, and validation starts) are run once; every
//!    quantised state a decision is taken in is recorded with its greedy action, FIVE's first
//!    maximum.
//! 2. **Whole dimensions first**: dimension k is left out of every rule that names it, when
//!    the greedy action stays the same on every visited state. Leaving a dimension out of all
//!    rules drops a term that is the same for all of them where their positions agree, which
//!    is what a dimension that does not matter often looks like.
//! 3. **Then single conditions**, rule by rule and dimension by dimension, under the same
//!    test. A change that would put a rule at the position of another (the same action and
//!    the same antecedents, `any` included) is not made: it would be a duplicate.
//!
//! The greedy policy decides every step of an episode from its quantised state, so the same
//! action on every visited state means the same episodes, step for step, on every start the
//! visits came from: the judged figures (success rate, mean reward, and the validation's) are
//! the same before and after, bit for bit, and the result is deterministic. A dimension no
//! rule names afterwards is "not used by the controller" ([`Minimal::unused`]).
//!
//! Cost: V visited states, m state dimensions, k rules and |A| actions; each of the at most
//! m + k·m tests costs O(V·|A|·k·m) FIVE work, and the visits cost the episodes once.

use std::collections::HashMap;

use crate::env::Session;
use crate::error::{Error, ErrorKind};
use crate::five::{ExactHit, Workspace, first_max};
use crate::inference::{EnginePath, Interpolator};
use crate::learn::ProblemBuilder;
use crate::learn::episode::{self, Buffers, Policy, QOutOfRange, Transition};
use crate::model::{Rule, RuleBase, SettingName, SettingValue};

use super::report::{Event, Report};

/// Greedy episodes whose decisions must stay the same: `episodes` episodes from the starts of
/// seed `seed` (episode i from `reset(episode_seed(seed, i))`, as `friq evaluate --seed`
/// draws them), each at most `horizon` steps.
///
/// ```
/// use friq::workflow::reduction::Starts;
///
/// // 100 episodes of at most 500 steps from the starts of seed 11, as `friq evaluate --seed 11`
/// // draws them.
/// let starts = Starts {
///     seed: 11,
///     episodes: 100,
///     horizon: 500,
/// };
/// assert_eq!(starts.episodes, 100);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Starts {
    /// The seed S of the starts.
    pub seed: u64,
    /// How many episodes (one is run when every episode starts in the same state).
    pub episodes: usize,
    /// Steps per episode at most.
    pub horizon: usize,
}

/// What [`minimal_antecedents`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct Minimal {
    /// The rules, in order, with the conditions that do not matter left out (NaN, `any`).
    pub rules: Vec<Rule>,
    /// How many conditions were left out.
    pub dropped: usize,
    /// How many distinct quantised states the episodes decided in.
    pub visited: usize,
    /// The state dimensions (0-based) that no rule names: not used by the controller.
    pub unused: Vec<usize>,
}

/// Leaves out of the rules of `problem`'s rule-base every condition that does not change the greedy action on the
/// states the episodes of `starts` visit (see the module documentation). The rules' order, q
/// and actions stay; only antecedents become `any`.
///
/// # Errors
/// A rule-base that cannot run (settings, environment, rules FIVE cannot load), no rules, or
/// an environment that fails during the episodes.
pub fn minimal_antecedents(
    problem: &ProblemBuilder<'_>,
    starts: &[Starts],
) -> Result<Minimal, Error> {
    let rb = problem.rulebase();
    if rb.rules.is_empty() {
        return Err(Error::new(
            ErrorKind::InvalidValue,
            "the rule-base has no rules whose conditions could be left out",
        ));
    }
    let visits = Visits::collect(problem, starts)?;
    let mut search = Search {
        template: rb,
        policy: visits.policy,
        visits: &visits,
        rules: rb.rules.clone(),
        dropped: 0,
    };
    search.whole_dimensions()?;
    search.single_conditions()?;
    let unused = unused_dimensions(&search.rules, rb.states.len());
    Ok(Minimal {
        dropped: search.dropped,
        visited: visits.states.len(),
        unused,
        rules: search.rules,
    })
}

/// [`minimal_antecedents`] on a reduction's result: its rules get the minimal antecedents
/// (same ids, same order) and the report records it as [`Event::Generalised`]. Does nothing
/// when the report already records it, so forward selection and `extract` may both call it.
///
/// # Errors
/// As [`minimal_antecedents`].
pub fn minimise_report(
    problem: &ProblemBuilder<'_>,
    report: &mut Report,
    starts: &[Starts],
) -> Result<(), Error> {
    let rb = problem.rulebase();
    let done = report
        .events
        .iter()
        .any(|e| matches!(e, Event::Generalised { .. }));
    if done || report.result.is_empty() {
        return Ok(());
    }
    let mut input = rb.clone();
    input.rules = report.result.to_rules();
    let minimal = minimal_antecedents(&problem.with_rulebase(&input), starts)?;
    for (i, rule) in minimal.rules.iter().enumerate() {
        if !super::rules::same_bits(report.result.rule(i), rule) {
            report.result.rule_mut(i).states.clone_from(&rule.states);
        }
    }
    report.events.push(Event::Generalised {
        dropped: minimal.dropped,
        visited: minimal.visited,
        unused: minimal.unused,
    });
    Ok(())
}

/// The state dimensions (0-based, of `dims`) that no rule names.
pub fn unused_dimensions(rules: &[Rule], dims: usize) -> Vec<usize> {
    (0..dims)
        .filter(|&k| rules.iter().all(|r| r.states[k].is_nan()))
        .collect()
}

/// The quantised states the episodes decided in, in the order first met, with the greedy
/// action (its index) taken there, with the run's exact-hit policy
/// ([`LearnConfig::exact_hit`](crate::learn::LearnConfig::exact_hit)).
struct Visits {
    states: Vec<Vec<f64>>,
    actions: Vec<usize>,
    policy: ExactHit,
}

impl Visits {
    /// Runs the episodes of every entry of `starts` with `rb`'s rules. O(episodes × steps)
    /// steps, and FIVE once per distinct state.
    fn collect(problem: &ProblemBuilder<'_>, starts: &[Starts]) -> Result<Visits, Error> {
        let rb = problem.rulebase();
        let interp = Interpolator::new(rb, EnginePath::Auto)?;
        let policy = problem.build().map_err(first_error)?.config().exact_hit();
        let mut recorder = Recorder {
            interp: &interp,
            policy,
            ws: interp.workspace(),
            seen: HashMap::new(),
            visits: Visits {
                states: Vec::new(),
                actions: Vec::new(),
                policy,
            },
        };
        for s in starts {
            recorder.run(problem, s)?;
        }
        Ok(recorder.visits)
    }
}

/// A greedy policy that records every state it decides in.
struct Recorder<'a> {
    interp: &'a Interpolator,
    policy: ExactHit,
    ws: Workspace,
    seen: HashMap<Box<[u64]>, usize>,
    visits: Visits,
}

impl Recorder<'_> {
    /// The episodes of one set of starts.
    fn run(&mut self, problem: &ProblemBuilder<'_>, starts: &Starts) -> Result<(), Error> {
        let mut run = problem.rulebase().clone();
        let number = |v: usize| SettingValue::Number(v as f64);
        run.settings
            .set(SettingName::Seed, SettingValue::Number(starts.seed as f64));
        run.settings
            .set(SettingName::MaxSteps, number(starts.horizon));
        let problem = problem.with_rulebase(&run).build().map_err(first_error)?;
        let episodes = if problem.fixed_start() {
            1
        } else {
            starts.episodes
        };
        let mut session: Box<dyn Session> = problem.open()?;
        let mut buffers = Buffers::new(problem.state_dims());
        for i in 0..episodes {
            let seed = problem.episode_seed(i);
            episode::run(&problem, &mut *session, self, &mut buffers, seed, None)
                .map_err(|f| f.into_error(i + 1))?;
        }
        Ok(())
    }
}

impl Policy for Recorder<'_> {
    /// O(m) for a known state, O(|A|·k·m) the first time.
    fn select(&mut self, state: &[f64]) -> (usize, f64) {
        let key: Box<[u64]> = state.iter().map(|v| v.to_bits()).collect();
        if let Some(&i) = self.seen.get(&key) {
            return (self.visits.actions[i], 0.0);
        }
        let values = self
            .interp
            .engine()
            .action_values(state, self.interp.actions(), self.policy, &mut self.ws)
            .expect("the state has the engine's state dimensions");
        let (best, q) = first_max(values);
        self.seen.insert(key, self.visits.states.len());
        self.visits.states.push(state.to_vec());
        self.visits.actions.push(best);
        (best, q)
    }

    fn observe(&mut self, _: &Transition<'_>) -> Result<(), QOutOfRange> {
        Ok(())
    }
}

/// The first of a rule-base's problems.
fn first_error(d: crate::error::Diagnostics) -> Error {
    d.0.into_iter().next().unwrap_or_else(|| {
        Error::new(
            ErrorKind::InvalidValue,
            "the rule-base cannot run its environment",
        )
    })
}

/// The greedy search for conditions to leave out.
struct Search<'a> {
    template: &'a RuleBase,
    policy: ExactHit,
    visits: &'a Visits,
    rules: Vec<Rule>,
    dropped: usize,
}

impl Search<'_> {
    /// Step 2: each dimension out of every rule at once, in dimension order.
    fn whole_dimensions(&mut self) -> Result<(), Error> {
        for k in 0..self.template.states.len() {
            let named: Vec<usize> = (0..self.rules.len())
                .filter(|&i| !self.rules[i].states[k].is_nan())
                .collect();
            if named.len() > 1 {
                self.try_drop(&named, k)?;
            }
        }
        Ok(())
    }

    /// Step 3: each remaining condition on its own, rule by rule.
    fn single_conditions(&mut self) -> Result<(), Error> {
        for i in 0..self.rules.len() {
            for k in 0..self.template.states.len() {
                if !self.rules[i].states[k].is_nan() {
                    self.try_drop(&[i], k)?;
                }
            }
        }
        Ok(())
    }

    /// Leaves dimension `k` out of the rules `which` when that keeps every visited state's
    /// greedy action and makes no duplicate; says whether it did.
    fn try_drop(&mut self, which: &[usize], k: usize) -> Result<bool, Error> {
        let mut candidate = self.rules.clone();
        for &i in which {
            candidate[i].states[k] = f64::NAN;
        }
        if has_duplicate(&candidate) || !self.same_policy(&candidate)? {
            return Ok(false);
        }
        self.dropped += which.len();
        self.rules = candidate;
        Ok(true)
    }

    /// Whether `rules` take the recorded greedy action on every visited state. Stops at the
    /// first difference.
    fn same_policy(&self, rules: &[Rule]) -> Result<bool, Error> {
        let mut rb = self.template.clone();
        rb.rules = rules.to_vec();
        let interp = Interpolator::new(&rb, EnginePath::Auto)?;
        let mut ws = interp.workspace();
        for (state, &want) in self.visits.states.iter().zip(&self.visits.actions) {
            let values = interp
                .engine()
                .action_values(state, interp.actions(), self.policy, &mut ws)
                .map_err(|e| Error::new(ErrorKind::InvalidValue, e.to_string()))?;
            if first_max(values).0 != want {
                return Ok(false);
            }
        }
        Ok(true)
    }
}

/// Whether two rules sit at one position (the same action and antecedents, `any` equal to
/// `any`). O(k²·m).
fn has_duplicate(rules: &[Rule]) -> bool {
    rules
        .iter()
        .enumerate()
        .any(|(i, a)| rules[i + 1..].iter().any(|b| a.same_position(b)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seed(name: &str) -> RuleBase {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("rulebases");
        crate::check::load(&path.join(name)).unwrap()
    }

    /// Two opposite rules at the same cart position and velocity: both terms are shared, so
    /// leaving x and x_dot out of both keeps every decision (the distance terms they add are
    /// the same for both rules). The pole's angle and fall decide: they stay.
    #[test]
    fn shared_positions_are_left_out_and_the_deciding_ones_stay() {
        let mut rb = seed("CartPole-v1.frb");
        let max = 0.2094;
        rb.rules = vec![
            Rule::new(vec![0.0, 0.0, max, 1.0], 1.0, 100.0),
            Rule::new(vec![0.0, 0.0, -max, -1.0], 1.0, -100.0),
        ];
        let starts = [Starts {
            seed: 3,
            episodes: 20,
            horizon: 500,
        }];
        let m = minimal_antecedents(&crate::learn::Problem::builder(&rb), &starts).unwrap();
        assert_eq!(m.unused, [0, 1], "{:?}", m.rules);
        assert!(m.visited > 10, "{}", m.visited);
        // x and x_dot out of both rules (4), then single conditions the visits allow.
        let named = |r: &Rule| r.states.iter().filter(|v| !v.is_nan()).count();
        assert_eq!(m.dropped, 8 - m.rules.iter().map(named).sum::<usize>());
        assert!(m.dropped >= 4);
        assert!(
            m.rules.iter().any(|r| !r.states[2].is_nan()),
            "{:?}",
            m.rules
        );
        for (got, was) in m.rules.iter().zip(&rb.rules) {
            for (g, w) in got.states.iter().zip(&was.states) {
                assert!(g.is_nan() || g == w, "{got:?} from {was:?}");
            }
            assert_eq!((got.action, got.q), (was.action, was.q));
        }
        // The same episodes: the evaluation is the same, bit for bit.
        let judge = |rules: &[Rule]| {
            let mut r = rb.clone();
            r.rules = rules.to_vec();
            crate::workflow::evaluate(
                &r,
                &crate::workflow::EvaluateOptions::new(20).unwrap().seed(3),
            )
            .unwrap()
        };
        let (before, after) = (judge(&rb.rules), judge(&m.rules));
        assert_eq!(before.reward.mean.to_bits(), after.reward.mean.to_bits());
        assert_eq!(before.successes, after.successes);
    }

    /// A change that would make two rules one is not made.
    #[test]
    fn no_condition_is_left_out_that_makes_a_duplicate() {
        let rules = [
            Rule::new(vec![0.0, f64::NAN], 1.0, 1.0),
            Rule::new(vec![1.0, f64::NAN], 1.0, 2.0),
        ];
        assert!(!has_duplicate(&rules));
        let mut same = rules.clone();
        same[1].states[0] = 0.0;
        assert!(has_duplicate(&same));
        assert_eq!(unused_dimensions(&rules, 2), [1]);
    }
}
