//! Strategy 23, forward selection (friq's own, docs/friq-spec.md 9): build a rule-base up from
//! nothing instead of tearing the input down.
//!
//! **Candidates** are rules at the grid positions: every combination of the state dimensions'
//! terms with every action value, with q the input's interpolation there, `+L` or `-L` (`L`
//! the input's largest |q|). Without the rule-base (a test's oracle) the positions are the
//! values the input's rules take per dimension and q is `±L`.
//!
//! **Rounds.** Each round tries the current rule-base plus one candidate and adds the one that
//! most improves the judged result: success rate first, then mean reward. The first round also
//! tries pairs, because every one-rule base is the same constant policy (one rule interpolates
//! to its q everywhere, so the first action wins everywhere): a pair `+L` and `-L` at the
//! highest action and two state positions pushes one way near the first and the other way
//! near the second (at most [`MAX_PAIRS`] of them). After an addition a rule is left out
//! again while that beats the best rule-base of the smaller size seen so far (floating
//! search, Pudil et al. 1994). Selection stops when the success rate reaches the target
//! (`reduction_success_rate`, else the input's rate, and above 0), when no candidate
//! improves, or at the input's rule count; then rules are pruned while the task stays
//! solved. A built rule-base with a lower success rate than the input's is not kept: the
//! result is then the input.
//!
//! **Judging.** A candidate is judged on the first [`SCREEN`] starts, and the best
//! [`CONFIRM`] of a round again on all N (`reduction_episodes`). With a built-in environment
//! the judge is [`TableJudge`]: a candidate of k rules has only a few quantised states to
//! answer (cart-pole: 108 in clean mode), so the greedy action of each state it meets is
//! computed once, O(|A|·k·m) by FIVE, and every later step of every episode is a table look-up.
//! A round of C candidates costs O(C·(V·|A|·k·m + SCREEN·T)) for V states met and T steps
//! per episode, most candidates failing within a few steps. Cart-pole: C = 108·21·3 = 6804,
//! plus 108·107 = 11,556 pairs in the first round. Candidates are judged in parallel on
//! rayon and chosen in candidate order (the first best wins), so the result is the same on
//! any thread count.

use std::collections::HashMap;
use std::sync::Mutex;

use rayon::prelude::*;

use super::report::{Change, Report, Trial, Verdict};
use super::rules::{RuleId, RuleList};
use super::strategy::Strategy;
use super::{Oracle, Outcome, ReduceConfig, TrialObserver};
use crate::env::Session;
use crate::error::{Error, ErrorKind};
use crate::five::{ActionSet, Engine, ExactHit, Workspace, first_max};
use crate::inference::{EnginePath, Interpolator};
use crate::learn::Problem;
use crate::learn::episode::{self, Buffers, Policy, Transition};
use crate::model::{Rule, RuleBase, SettingName};

/// Starts every candidate is judged on first.
pub const SCREEN: usize = 20;

/// Candidates of a round judged again on all starts.
pub const CONFIRM: usize = 32;

/// The most pairs the first round tries; with more (S·(S−1) for S state positions: acrobot's
/// 225 positions give 50,400) it tries single rules only, and the second round completes the
/// first pair.
pub const MAX_PAIRS: usize = 20_000;

/// How a rule-base did on some starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Score {
    /// Episodes that succeeded.
    pub successes: usize,
    /// Episodes run.
    pub episodes: usize,
    /// The mean reward, summed in episode order.
    pub reward: f64,
}

impl Score {
    /// `successes / episodes`.
    pub fn rate(&self) -> f64 {
        self.successes as f64 / self.episodes.max(1) as f64
    }

    /// Whether this is better than `other`: a higher success rate, or the same rate and a
    /// higher mean reward.
    pub fn beats(&self, other: &Score) -> bool {
        self.order(other) == std::cmp::Ordering::Greater
    }

    /// Success rate, then mean reward (a total order: NaN sorts as `f64::total_cmp` says).
    fn order(&self, other: &Score) -> std::cmp::Ordering {
        self.rate()
            .total_cmp(&other.rate())
            .then(self.reward.total_cmp(&other.reward))
    }
}

/// What forward selection asks about a candidate.
pub trait Judge: Sync {
    /// The starts of a full judgement (N).
    fn starts(&self) -> usize;
    /// How `rules` (never empty) do on the first `starts` of the run's starts.
    ///
    /// # Errors
    /// Whatever keeps an episode from running.
    fn judge(&self, rules: &RuleList, starts: usize) -> Result<Score, Error>;
    /// The candidate rules, in a fixed order (see the module documentation).
    fn candidates(&self, input: &RuleList) -> Vec<Candidate> {
        let m = input.rule(0).states.len() + 1;
        let axes: Vec<Vec<f64>> = (0..m)
            .map(|k| {
                let mut v: Vec<f64> = input
                    .rules()
                    .map(|r| r.antecedents().nth(k).expect("a column"))
                    .filter(|x| !x.is_nan())
                    .collect();
                v.sort_by(f64::total_cmp);
                v.dedup();
                v
            })
            .collect();
        grid_candidates(&axes, large(input), |_| None)
    }
}

/// A candidate rule and how its q was chosen.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// The rule.
    pub rule: Rule,
    /// Which q it has.
    pub kind: QKind,
}

/// Where a candidate's q comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QKind {
    /// The input's interpolation at the position.
    Input,
    /// `+L`.
    High,
    /// `-L`.
    Low,
}

/// `L`: the input's largest finite |q|, or 1 when every q is 0.
fn large(input: &RuleList) -> f64 {
    let l = input
        .qs()
        .filter(|q| q.is_finite())
        .fold(0.0_f64, |a, q| a.max(q.abs()));
    if l > 0.0 { l } else { 1.0 }
}

/// Every combination of `axes` (the last one the action), each with q from `interp` (when it
/// answers), `+large` and `-large`. O(Π|axis|).
fn grid_candidates(
    axes: &[Vec<f64>],
    large: f64,
    interp: impl Fn(&[f64]) -> Option<f64>,
) -> Vec<Candidate> {
    let mut out = Vec::new();
    let mut point = vec![0.0; axes.len()];
    let mut at = vec![0usize; axes.len()];
    if axes.iter().any(Vec::is_empty) {
        return out;
    }
    loop {
        for (k, &i) in at.iter().enumerate() {
            point[k] = axes[k][i];
        }
        let (states, action) = point.split_at(axes.len() - 1);
        let rule = |q: f64, kind: QKind| Candidate {
            rule: Rule::new(states.to_vec(), action[0], q),
            kind,
        };
        if let Some(q) = interp(&point).filter(|q| q.is_finite()) {
            out.push(rule(q, QKind::Input));
        }
        out.push(rule(large, QKind::High));
        out.push(rule(-large, QKind::Low));
        // The next combination, the action fastest.
        let mut k = axes.len();
        loop {
            if k == 0 {
                return out;
            }
            k -= 1;
            at[k] += 1;
            if at[k] < axes[k].len() {
                break;
            }
            at[k] = 0;
        }
    }
}

/// The pairs of the first round: `+L` at the highest action and one state position with `-L`
/// at the same action and another position, as indices into `pool`. O(S²) for S positions.
fn pairs(pool: &[Candidate]) -> Vec<[usize; 2]> {
    let top = pool
        .iter()
        .map(|c| c.rule.action)
        .fold(f64::NEG_INFINITY, f64::max);
    let at_top = |kind: QKind| -> Vec<usize> {
        (0..pool.len())
            .filter(|&i| pool[i].kind == kind && pool[i].rule.action == top)
            .collect()
    };
    let (high, low) = (at_top(QKind::High), at_top(QKind::Low));
    let mut out = Vec::with_capacity(high.len() * low.len());
    for &h in &high {
        for &l in &low {
            if pool[h].rule.states != pool[l].rule.states {
                out.push([h, l]);
            }
        }
    }
    out
}

/// A judge asking the reduction's oracle, always on all its starts (it screens nothing).
struct OracleJudge<'a> {
    oracle: &'a dyn Oracle,
}

impl Judge for OracleJudge<'_> {
    fn starts(&self) -> usize {
        1
    }

    fn judge(&self, rules: &RuleList, _: usize) -> Result<Score, Error> {
        let o = self.oracle.evaluate(rules)?;
        Ok(Score {
            successes: o.successes(),
            episodes: o.episodes(),
            reward: o.reward,
        })
    }
}

/// Greedy episodes of a rule-base's environment by policy table (see the module
/// documentation): the same episodes as the reduction oracle's, bit for bit, because every
/// greedy action is FIVE's first maximum at the quantised state.
pub struct TableJudge {
    problem: Problem,
    template: RuleBase,
    /// The template's engine without rules, cloned into every scratch.
    engine: Engine,
    actions: ActionSet,
    policy: ExactHit,
    starts: usize,
    pool: Mutex<Vec<Scratch>>,
}

/// What one thread needs to judge: an engine for the candidate's rules, the session and the
/// table.
struct Scratch {
    engine: Engine,
    ws: Workspace,
    point: Vec<f64>,
    session: Box<dyn Session>,
    buffers: Buffers,
    table: HashMap<Box<[u64]>, (usize, f64)>,
    key: Vec<u64>,
}

impl TableJudge {
    /// The judge of `rb`'s environment with its reduction settings, as the oracle runs them:
    /// `reduction_episodes` starts (default 1; one when every episode starts in the same
    /// state) of at most `reduction_horizon` steps (default `max_steps`).
    ///
    /// # Errors
    /// Bad settings, no or an unknown environment, or rules FIVE cannot load.
    pub fn new(rb: &RuleBase) -> Result<TableJudge, Error> {
        let count = |name| rb.settings.number(name).map(|v| v as usize);
        let mut run = rb.clone();
        if let Some(h) = rb.settings.get(SettingName::ReductionHorizon) {
            run.settings.set(SettingName::MaxSteps, h);
        }
        let problem = Problem::new(&run).map_err(first_error)?;
        // Every episode is the same one from a fixed start (as the oracle runs it once).
        let problem_fixed = problem.fixed_start();
        let mut bare = run.clone();
        bare.rules.clear();
        let (engine, actions) = Interpolator::new(&bare, EnginePath::Auto)?.into_parts();
        Ok(TableJudge {
            policy: problem.config().exact_hit(),
            problem,
            template: run,
            engine,
            actions,
            starts: if problem_fixed {
                1
            } else {
                count(SettingName::ReductionEpisodes).unwrap_or(1).max(1)
            },
            pool: Mutex::new(Vec::new()),
        })
    }

    fn scratch(&self) -> Result<Scratch, Error> {
        if let Some(s) = self.pool.lock().expect("no panics while locked").pop() {
            return Ok(s);
        }
        Ok(Scratch {
            engine: self.engine.clone(),
            ws: self.engine.workspace(),
            point: Vec::with_capacity(self.engine.dims()),
            session: self.problem.open()?,
            buffers: Buffers::new(self.problem.state_dims()),
            table: HashMap::new(),
            key: Vec::with_capacity(self.problem.state_dims()),
        })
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

/// A greedy policy answering each quantised state once from FIVE, then from its table.
struct TablePolicy<'a> {
    engine: &'a Engine,
    actions: &'a ActionSet,
    policy: ExactHit,
    ws: &'a mut Workspace,
    table: &'a mut HashMap<Box<[u64]>, (usize, f64)>,
    key: &'a mut Vec<u64>,
}

impl Policy for TablePolicy<'_> {
    /// O(m) for a known state (hashing its bits), O(|A|·k·m) the first time.
    fn select(&mut self, state: &[f64]) -> (usize, f64) {
        self.key.clear();
        self.key.extend(state.iter().map(|v| v.to_bits()));
        if let Some(&answer) = self.table.get(&self.key[..]) {
            return answer;
        }
        let answer = first_max(
            self.engine
                .action_values(state, self.actions, self.policy, self.ws)
                .expect("the state has the engine's state dimensions"),
        );
        self.table
            .insert(self.key.clone().into_boxed_slice(), answer);
        answer
    }

    fn observe(&mut self, _: &Transition<'_>) {}
}

impl Scratch {
    /// The first `starts` episodes of `judge`'s run on `rules`. O(V·|A|·k·m + starts·T).
    fn run(&mut self, judge: &TableJudge, rules: &RuleList, starts: usize) -> Result<Score, Error> {
        self.engine.clear();
        for r in rules.rules() {
            self.point.clear();
            self.point.extend(r.antecedents());
            self.engine.push_rule(&self.point, r.q).map_err(|e| {
                Error::new(
                    ErrorKind::InvalidValue,
                    format!("rule-base `{}`: {e}", judge.template.name),
                )
            })?;
        }
        self.table.clear();
        let mut policy = TablePolicy {
            engine: &self.engine,
            actions: &judge.actions,
            policy: judge.policy,
            ws: &mut self.ws,
            table: &mut self.table,
            key: &mut self.key,
        };
        let (mut successes, mut total) = (0, 0.0);
        for i in 0..starts {
            let seed = judge.problem.episode_seed(i);
            let o = episode::run(
                &judge.problem,
                &mut *self.session,
                &mut policy,
                &mut self.buffers,
                seed,
                None,
            )
            .map_err(|f| f.into_error(i + 1))?;
            successes += usize::from(o.success);
            total += o.reward;
        }
        Ok(Score {
            successes,
            episodes: starts,
            reward: total / starts.max(1) as f64,
        })
    }
}

impl Judge for TableJudge {
    fn starts(&self) -> usize {
        self.starts
    }

    fn judge(&self, rules: &RuleList, starts: usize) -> Result<Score, Error> {
        let mut s = self.scratch()?;
        let score = s.run(self, rules, starts);
        self.pool.lock().expect("no panics while locked").push(s);
        score
    }

    fn candidates(&self, input: &RuleList) -> Vec<Candidate> {
        let mut axes: Vec<Vec<f64>> = self.template.states.iter().map(|d| d.grid()).collect();
        axes.push(self.problem.actions().to_vec());
        let mut rb = self.template.clone();
        rb.rules = input.to_rules();
        let interp = Interpolator::new(&rb, EnginePath::Auto).ok();
        let ws = Mutex::new(self.engine.workspace());
        grid_candidates(&axes, large(input), |point| {
            let i = interp.as_ref()?;
            let mut ws = ws.lock().expect("no panics while locked");
            i.engine().infer(point, self.policy, &mut ws).ok()
        })
    }
}

/// Reduce `rules` by forward selection: with a [`TableJudge`] when the oracle runs a built-in
/// environment, else by asking the oracle.
///
/// # Errors
/// An error of the oracle or the judge.
pub(crate) fn run(
    rules: &[Rule],
    config: &ReduceConfig,
    oracle: &dyn Oracle,
    observer: Option<&dyn TrialObserver>,
) -> Result<Report, Error> {
    let table = oracle.rulebase().map(TableJudge::new).transpose()?;
    let fallback = OracleJudge { oracle };
    let judge: &dyn Judge = match &table {
        Some(t) => t,
        None => &fallback,
    };
    let c = config.criteria();
    Selection::new(rules, judge, oracle, observer)?.run(c.success_rate, c.mean_above)
}

/// The state of one forward selection.
struct Selection<'a> {
    judge: &'a dyn Judge,
    oracle: &'a dyn Oracle,
    observer: Option<&'a dyn TrialObserver>,
    input: RuleList,
    pool: Vec<Candidate>,
    /// Pool indices chosen so far, in order.
    chosen: Vec<usize>,
    current: RuleList,
    score: Option<Score>,
    trials: Vec<Trial>,
    before: Outcome,
    after: Outcome,
    events: Vec<super::Event>,
}

impl<'a> Selection<'a> {
    fn new(
        rules: &[Rule],
        judge: &'a dyn Judge,
        oracle: &'a dyn Oracle,
        observer: Option<&'a dyn TrialObserver>,
    ) -> Result<Selection<'a>, Error> {
        let input = RuleList::numbered(rules);
        let before = oracle.evaluate(&input)?;
        let mut s = Selection {
            judge,
            oracle,
            observer,
            pool: judge.candidates(&input),
            chosen: Vec::new(),
            current: input.only(&[]),
            input,
            score: None,
            trials: Vec::new(),
            before,
            after: before,
            events: Vec::new(),
        };
        let n = s.input.len();
        s.record(Change::Baseline, n, before);
        Ok(s)
    }

    /// Build, then prune; `target` is `reduction_success_rate` (default: the input's rate),
    /// `mean_above` is `reduction_mean_above` (a solved rule-base's mean reward reaches it).
    fn run(mut self, target: Option<f64>, mean_above: Option<f64>) -> Result<Report, Error> {
        let n = self.judge.starts();
        let input_score = self.judge.judge(&self.input, n)?;
        let target = target.unwrap_or(input_score.rate());
        let mean_ok = |s: &Score, m: Option<f64>| m.is_none_or(|m| s.reward >= m);
        let solved = |s: &Score| s.rate() >= target && s.rate() > 0.0 && mean_ok(s, mean_above);
        // The best score seen at each size, for the floating exclusion.
        let mut best_of: Vec<Option<Score>> = vec![None; self.input.len() + 2];
        let mut rounds = 0;
        'build: while self.current.len() < self.input.len() && rounds < 4 * self.input.len() {
            rounds += 1;
            if self.observer.is_some_and(|o| o.stop_requested()) {
                self.events.push(super::Event::Stopped);
                break;
            }
            let Some((add, score)) = self.best_addition()? else {
                break;
            };
            if self.score.is_some_and(|s| !score.beats(&s)) {
                break;
            }
            self.accept(&add, score)?;
            let k = self.current.len();
            if best_of[k].is_none_or(|b| score.beats(&b)) {
                best_of[k] = Some(score);
            }
            if solved(&score) {
                break;
            }
            // Floating search (Pudil et al. 1994): leave a rule out again while that beats
            // the best rule-base of the smaller size seen so far.
            while self.current.len() > 2 {
                let Some((i, s)) = self.best_removal(|_| true)? else {
                    break;
                };
                let k = self.current.len() - 1;
                if best_of[k].is_some_and(|b| !s.beats(&b)) {
                    break;
                }
                best_of[k] = Some(s);
                self.remove(i, s)?;
                if solved(&s) {
                    break 'build;
                }
            }
        }
        self.prune(target, mean_above)?;
        let input_mean = mean_above.map(|m| m.min(input_score.reward));
        let keep_built = self.score.is_some_and(|s| {
            s.rate() >= input_score.rate() && mean_ok(&s, input_mean) && !self.current.is_empty()
        });
        let result = if keep_built {
            self.current
        } else {
            self.after = self.before;
            self.input.clone()
        };
        Ok(Report {
            strategy: Strategy::ForwardSelection,
            secondary: None,
            input_rules: self.input.len(),
            result,
            before: self.before,
            after: self.after,
            trials: self.trials,
            events: self.events,
        })
    }

    /// The additions of this round: single pool rules not chosen yet at positions the current
    /// rule-base does not hold, and in the first round the pairs too.
    fn additions(&self) -> Vec<Vec<usize>> {
        let taken = |i: usize| {
            let r = &self.pool[i].rule;
            self.current
                .rules()
                .any(|c| c.states == r.states && c.action == r.action)
        };
        let mut out: Vec<Vec<usize>> = (0..self.pool.len())
            .filter(|&i| !taken(i))
            .map(|i| vec![i])
            .collect();
        if self.current.is_empty() && self.input.len() >= 2 {
            let pairs = pairs(&self.pool);
            if pairs.len() <= MAX_PAIRS {
                out.extend(pairs.into_iter().map(Vec::from));
            }
        }
        out
    }

    /// The current rule-base with pool rules `add` appended.
    fn with(&self, add: &[usize]) -> RuleList {
        let mut list = self.current.clone();
        let first = self.input.len() + self.chosen.len();
        for (k, &i) in add.iter().enumerate() {
            list.push(RuleId(first + k), self.pool[i].rule.clone());
        }
        list
    }

    /// The round's best addition by screening on [`SCREEN`] starts and confirming the best
    /// [`CONFIRM`] on all; the first best wins ties.
    fn best_addition(&self) -> Result<Option<(Vec<usize>, Score)>, Error> {
        let n = self.judge.starts();
        let (screen, confirm) = (SCREEN, CONFIRM);
        let additions = self.additions();
        let judge_all = |which: &[usize], starts: usize| -> Result<Vec<Score>, Error> {
            which
                .par_iter()
                .map(|&a| self.judge.judge(&self.with(&additions[a]), starts))
                .collect()
        };
        let all: Vec<usize> = (0..additions.len()).collect();
        let finalists = if n > screen {
            let screened = judge_all(&all, screen)?;
            let mut order = all;
            // Stable: equal scores keep candidate order.
            order.sort_by(|&a, &b| screened[b].order(&screened[a]));
            order.truncate(confirm);
            order.sort_unstable();
            order
        } else {
            all
        };
        let scores = judge_all(&finalists, n)?;
        let mut best: Option<(usize, Score)> = None;
        for (&a, &s) in finalists.iter().zip(&scores) {
            if best.is_none_or(|(_, b)| s.beats(&b)) {
                best = Some((a, s));
            }
        }
        Ok(best.map(|(a, s)| (additions[a].clone(), s)))
    }

    /// Backward elimination after the build: while leaving out one rule keeps the task solved
    /// (the success rate at least `target` and the mean reward at least `mean_above`;
    /// unsolved: at least the current figures), leave out the rule whose absence scores best.
    fn prune(&mut self, target: f64, mean_above: Option<f64>) -> Result<(), Error> {
        while let Some(current) = self.score {
            let floor = current.rate().min(target);
            let mean_floor = mean_above.map_or(f64::NEG_INFINITY, |m| m.min(current.reward));
            let allowed = |s: &Score| s.rate() >= floor && s.reward >= mean_floor;
            let Some((i, s)) = self.best_removal(allowed)? else {
                break;
            };
            self.remove(i, s)?;
        }
        Ok(())
    }

    /// The rule whose absence scores best among those `allowed` accepts (the first on ties),
    /// with that score; none for a single rule. O(k) judgements of k − 1 rules, in parallel.
    fn best_removal(
        &self,
        allowed: impl Fn(&Score) -> bool,
    ) -> Result<Option<(usize, Score)>, Error> {
        if self.current.len() < 2 {
            return Ok(None);
        }
        let n = self.judge.starts();
        let scores: Vec<Score> = (0..self.current.len())
            .into_par_iter()
            .map(|i| self.judge.judge(&self.current.without(&[i]), n))
            .collect::<Result<_, _>>()?;
        let mut best: Option<(usize, Score)> = None;
        for (i, &s) in scores.iter().enumerate() {
            if allowed(&s) && best.is_none_or(|(_, b)| s.beats(&b)) {
                best = Some((i, s));
            }
        }
        Ok(best)
    }

    /// Leave out the `i`-th rule (its absence scores `score`) and log it.
    fn remove(&mut self, i: usize, score: Score) -> Result<(), Error> {
        let next = self.current.without(&[i]);
        let outcome = self.oracle.evaluate(&next)?;
        let change = Change::Remove {
            removed: vec![self.current.id(i)],
            added: vec![],
        };
        let before = self.current.len();
        self.current = next;
        self.score = Some(score);
        self.after = outcome;
        self.record(change, before, outcome);
        Ok(())
    }

    /// Make the current rule-base plus `add` current and log it.
    fn accept(&mut self, add: &[usize], score: Score) -> Result<(), Error> {
        let next = self.with(add);
        let outcome = self.oracle.evaluate(&next)?;
        let before = self.current.len();
        self.chosen.extend_from_slice(add);
        self.current = next;
        self.score = Some(score);
        self.after = outcome;
        let change = Change::Build {
            kept: vec![],
            added: self.current.ids().collect(),
        };
        self.record(change, before, outcome);
        Ok(())
    }

    /// Log a trial on the current rule-base (the first is the baseline, on the input), which
    /// had `rules_before` rules before it; every later trial was accepted.
    fn record(&mut self, change: Change, rules_before: usize, outcome: Outcome) {
        let number = self.trials.len() + 1;
        let (rules, verdict) = match number {
            1 => (self.input.len(), Verdict::Baseline),
            _ => (self.current.len(), Verdict::Accepted),
        };
        let trial = Trial {
            number,
            change,
            rules_before,
            rules,
            outcome: Some(outcome),
            verdict,
        };
        if let Some(o) = self.observer {
            o.trial(&trial, rules);
        }
        self.trials.push(trial);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::SettingValue;
    use crate::reduce::EpisodeOracle;

    /// The table judge's episodes are the oracle's: the same successes and mean reward, bit
    /// for bit, on a rule-base from a grid search's first rounds and on its seed.
    #[test]
    fn the_table_judge_agrees_with_the_oracle() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut rb = crate::language::load(&path.join("rulebases/cartpole-robust.frb")).unwrap();
        rb.settings
            .set(SettingName::ReductionEpisodes, SettingValue::Number(12.0));
        rb.settings
            .set(SettingName::ReductionHorizon, SettingValue::Number(300.0));
        let oracle = EpisodeOracle::new(&rb).unwrap();
        let judge = TableJudge::new(&rb).unwrap();
        assert_eq!(judge.starts(), 12);
        let input = RuleList::numbered(&rb.rules);
        let pool = judge.candidates(&input);
        // 2·3·9·2 positions × 21 actions × (interpolated, +L, -L).
        assert_eq!(pool.len(), 108 * 21 * 3);
        let mut few = input.only(&[]);
        for (k, i) in [0, 2, 4000, 5001, 6803].into_iter().enumerate() {
            few.push(RuleId(100 + k), pool[i].rule.clone());
        }
        for rules in [&input, &few] {
            let o = oracle.evaluate(rules).unwrap();
            let s = judge.judge(rules, 12).unwrap();
            assert_eq!((s.successes, s.episodes), (o.successes(), o.episodes()));
            assert_eq!(s.reward.to_bits(), o.reward.to_bits());
        }
    }

    #[test]
    fn scores_order_by_success_rate_then_mean_reward() {
        let s = |successes, reward| Score {
            successes,
            episodes: 10,
            reward,
        };
        assert!(s(3, -100.0).beats(&s(2, 50.0)));
        assert!(s(2, 51.0).beats(&s(2, 50.0)));
        assert!(!s(2, 50.0).beats(&s(2, 50.0)));
    }

    #[test]
    fn pairs_are_opposite_at_the_highest_action_and_two_positions() {
        let rule = |x: f64, a: f64, q: f64, kind| Candidate {
            rule: Rule::new(vec![x], a, q),
            kind,
        };
        let pool = grid_candidates(&[vec![0.0, 1.0], vec![-1.0, 1.0]], 2.0, |_| None);
        assert_eq!(pool.len(), 8);
        assert_eq!(pool[2], rule(0.0, 1.0, 2.0, QKind::High));
        assert_eq!(pairs(&pool), [[2, 7], [6, 3]]);
    }
}
