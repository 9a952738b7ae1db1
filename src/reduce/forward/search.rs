//! The search of forward selection: paths from the best first additions, each grown by rounds
//! of additions with the floating exclusion, solved results validated on held-out starts and
//! pruned (see the parent module's documentation).

use super::candidates::{Candidate, pairs};
use super::judge::{Base, Checked, Judge, Score};
use super::race::{Pace, Race};
use super::{COARSE, DEEPER, QUICK_SHARE, SCREEN};
use crate::error::Error;
use crate::model::Rule;
use crate::reduce::Starts;
use crate::reduce::report::{Change, Judged, Report, Trial, Validation, Verdict};
use crate::reduce::rules::{RuleId, RuleList};
use crate::reduce::strategy::Strategy;
use crate::reduce::{Event, Oracle, Outcome, Progress, Stage, TrialObserver};
use std::collections::HashMap;
use std::sync::Mutex;

/// Candidate additions (rule indices) with their scores, best first.
type Ranked = Vec<(Vec<usize>, Score)>;

/// What the search aims at and how widely it looks.
#[derive(Debug, Clone, Copy)]
pub(super) struct Plan {
    /// How much a round judges.
    pub(super) effort: Effort,
    /// `reduction_success_rate`: the selection's target (default: the input's rate).
    pub(super) target: Option<f64>,
    /// `validation_success_rate`: the held-out starts' target (default: the selection's).
    pub(super) validation_target: Option<f64>,
    /// `reduction_mean_above`: the mean reward a solved rule-base reaches (default: none).
    pub(super) mean_above: Option<f64>,
    /// `validation_lower_bound`: judge the held-out starts by the lower end of their 95%
    /// Wilson interval rather than their success rate.
    pub(super) lower_bound: bool,
    /// `reduction_repair`: swap the rules of a solved rule-base that does not hold before
    /// growing it.
    pub(super) repair: bool,
    /// How many of the best first additions start a path of their own.
    pub(super) paths: usize,
    /// Whether a path that meets a rule-base an earlier path had stops there.
    pub(super) stop_met: bool,
}

/// How much a round judges: the settings that make forward selection cheaper on a slow
/// environment, by default the module's constants.
#[derive(Debug, Clone, Copy)]
pub(super) struct Effort {
    /// `reduction_screen_episodes`: the starts every candidate is judged on first.
    pub(super) quick: usize,
    /// `reduction_confirm`: a round's best candidates judged on all starts.
    pub(super) confirm: usize,
    /// `reduction_swaps`: the most swaps per rule of a path's first addition.
    pub(super) swaps: usize,
    /// `reduction_pairs_max`: the most pairs the first round tries.
    pub(super) max_pairs: usize,
}

/// The state of one forward selection.
pub(super) struct Selection<'a> {
    judge: &'a dyn Judge,
    oracle: &'a dyn Oracle,
    observer: Option<&'a dyn TrialObserver>,
    input: RuleList,
    pool: Vec<Candidate>,
    /// Rules created so far (the next one gets the id after the input's and theirs).
    created: usize,
    /// Rounds of additions so far.
    round: usize,
    current: RuleList,
    score: Option<Score>,
    /// The current rule-base's recorded episodes on all starts.
    base: Base,
    trials: Vec<Trial>,
    before: Outcome,
    after: Outcome,
    events: Vec<Event>,
    /// The validations so far, by the rules' bits ([`rule_bits`]).
    validated: Mutex<HashMap<Vec<u64>, Option<Checked>>>,
    /// The path being grown.
    path: usize,
    /// Every rule-base a path has had (its rules' bits, in sorted order), with the first
    /// path that had it.
    seen: HashMap<Vec<u64>, usize>,
    /// Whether the current rule-base is one an earlier path had.
    met: bool,
    /// What the search aims at and how widely it looks.
    plan: Plan,
}

/// A result of one path: solved on the selection's starts, validated, pruned.
#[derive(Debug, Clone)]
struct Found {
    rules: RuleList,
    score: Score,
    outcome: Outcome,
    validation: Option<Checked>,
    held: bool,
}

/// The targets of a run, once the input's rate is known.
#[derive(Debug, Clone, Copy)]
struct Targets {
    selection: f64,
    validation: f64,
    mean_above: Option<f64>,
    lower_bound: bool,
}

impl Targets {
    fn solved(&self, s: &Score) -> bool {
        s.rate() >= self.selection
            && s.rate() > 0.0
            && self.mean_above.is_none_or(|m| s.reward >= m)
    }

    /// The most failed held-out episodes of `n` at a horizon that can still hold.
    fn most_failures(&self, n: usize) -> usize {
        let s = |successes| Score {
            successes,
            episodes: n,
            reward: 0.0,
        };
        let holds = |f: usize| {
            self.holds(Some(&Checked {
                short: s(n - f),
                long: s(n - f),
                cut: false,
            }))
        };
        (0..=n).take_while(|&f| holds(f)).last().unwrap_or(0)
    }

    /// Whether a validation holds: the held-out success rate (with `validation_lower_bound`
    /// the lower end of its 95% Wilson interval) reaches the target at both horizons.
    fn holds(&self, v: Option<&Checked>) -> bool {
        v.is_none_or(|v| {
            let judged = if self.lower_bound {
                v.lower()
            } else {
                v.rate()
            };
            !v.cut && judged >= self.validation && v.rate() > 0.0
        })
    }
}

impl<'a> Selection<'a> {
    pub(super) fn new(
        rules: &[Rule],
        judge: &'a dyn Judge,
        oracle: &'a dyn Oracle,
        observer: Option<&'a dyn TrialObserver>,
        plan: Plan,
    ) -> Result<Selection<'a>, Error> {
        let input = RuleList::numbered(rules);
        let before = oracle.evaluate(&input)?;
        let mut s = Selection {
            judge,
            oracle,
            observer,
            pool: judge.candidates(&input),
            created: 0,
            round: 0,
            current: input.only(&[]),
            input,
            score: None,
            base: Base::default(),
            trials: Vec::new(),
            before,
            after: before,
            events: Vec::new(),
            validated: Mutex::new(HashMap::new()),
            path: 0,
            seen: HashMap::new(),
            met: false,
            plan,
        };
        let n = s.input.len();
        s.record(Change::Baseline, n, before);
        Ok(s)
    }

    /// Search, then report: the smallest validated result of the paths (the first on ties),
    /// else the best unvalidated one, else the input.
    pub(super) fn run(mut self) -> Result<Report, Error> {
        let plan = self.plan;
        let n = self.judge.starts();
        let input_score = self.judge.judge(&self.input, n)?;
        let target = plan.target.unwrap_or(input_score.rate());
        let targets = Targets {
            selection: target,
            validation: plan.validation_target.unwrap_or(target),
            mean_above: plan.mean_above,
            lower_bound: plan.lower_bound,
        };
        let firsts = self.ranked_additions(plan.paths)?.unwrap_or_default();
        let mut paths: Vec<Path> = firsts
            .into_iter()
            .map(|(first, score)| Path::new(first, score, self.input.len()))
            .collect();
        let smallest = paths.iter().map(|p| p.first.len()).min().unwrap_or(1);
        // Deepening: every path's first addition improved by swaps, then every path up to
        // `DEEPER` rules more, then twice as many, until one holds.
        let mut cap = smallest;
        let mut found: Vec<Found> = Vec::new();
        loop {
            for (k, path) in paths.iter_mut().enumerate() {
                self.path = k;
                // A path only matters while it can end smaller than a validated result.
                let held = found.iter().filter(|f| f.held).map(|f| f.rules.len()).min();
                let cap = held.map_or(cap, |h| cap.min(h - 1)).min(self.input.len());
                if path.done
                    || self.stop_requested()
                    || path.size() > cap
                    || (path.rules.is_some() && path.size() >= cap)
                {
                    continue;
                }
                let held = self.grow(path, cap, &targets)?;
                if let Some(f) = held {
                    found.push(f);
                }
            }
            let held = found.iter().any(|f| f.held);
            if held
                || cap >= self.input.len()
                || paths.iter().all(|p| p.done)
                || self.stop_requested()
            {
                break;
            }
            cap = if cap == smallest {
                cap + DEEPER
            } else {
                2 * cap
            }
            .min(self.input.len());
        }
        found.extend(paths.into_iter().filter_map(|p| p.last));
        self.finish(found, input_score, targets)
    }

    /// The result among `found`, logged as the last trial when it is not the current
    /// rule-base, and the report.
    fn finish(
        mut self,
        found: Vec<Found>,
        input_score: Score,
        targets: Targets,
    ) -> Result<Report, Error> {
        // A built rule-base is kept only when it does as well as the input: its success rate,
        // and with `reduction_mean_above` its mean up to that bar.
        let input_mean = targets
            .mean_above
            .map_or(f64::NEG_INFINITY, |m| m.min(input_score.reward));
        let best = found
            .into_iter()
            .filter(|f| f.score.rate() >= input_score.rate() && f.score.reward >= input_mean)
            .min_by(|a, b| a.rank(b, &targets));
        let holdout = self.judge.holdout();
        let selection = self.judge.selection();
        let validation = |score: Score, v: Option<Checked>, held: bool| {
            let (h, sel) = (holdout?, selection?);
            let v = v?;
            let judged = |starts: Starts, s: Score| Judged {
                starts,
                successes: s.successes,
                reward: s.reward,
            };
            Some(Validation {
                selection: judged(
                    Starts {
                        episodes: score.episodes,
                        ..sel
                    },
                    score,
                ),
                short: judged(
                    Starts {
                        horizon: sel.horizon,
                        ..h
                    },
                    v.short,
                ),
                long: judged(h, v.long),
                target: targets.validation,
                lower_bound: targets.lower_bound,
                held,
            })
        };
        let (result, after, validated) = match best {
            Some(f) => {
                // A validation cut short is run on every held-out start for the report.
                let checked = match f.validation {
                    Some(c) if c.cut => self.validate(&f.rules)?,
                    c => c,
                };
                let v = validation(f.score, checked, f.held);
                if !same_rules(&f.rules, &self.current) {
                    self.current = f.rules.clone();
                    let before = self.trials.last().map_or(0, |t| t.rules);
                    self.record(
                        Change::Build {
                            kept: vec![],
                            added: f.rules.ids().collect(),
                        },
                        before,
                        f.outcome,
                    );
                }
                (f.rules, f.outcome, v)
            }
            None => {
                let v = self.validate(&self.input)?;
                let held = targets.holds(v.as_ref());
                self.fall_back();
                (
                    self.input.clone(),
                    self.before,
                    validation(input_score, v, held),
                )
            }
        };
        Ok(Report {
            strategy: Strategy::ForwardSelection,
            secondary: None,
            input_rules: self.input.len(),
            result,
            before: self.before,
            after,
            trials: self.trials,
            events: self.events,
            validation: validated,
            steps: Some(self.judge.steps()).filter(|&s| s > 0),
        })
    }

    /// The input is the result: say so, and log it as the last trial so that the log ends
    /// on the result.
    fn fall_back(&mut self) {
        self.events.push(Event::KeptInput);
        if self.trials.len() > 1 {
            let before = self.current.len();
            self.current = self.input.clone();
            self.record(Change::Check, before, self.before);
        }
    }

    /// Make `path` current: its rule-base, or its first addition (from no rules) when it
    /// has not started.
    fn enter(&mut self, path: &Path) -> Result<(), Error> {
        match &path.rules {
            Some((rules, score)) if score.episodes == self.judge.starts() => {
                self.make_current(rules.clone(), *score)
            }
            Some((rules, _)) => {
                // Scored before the starts were widened: judge it on all of them.
                let score = self.judge.judge(rules, self.judge.starts())?;
                self.make_current(rules.clone(), score)
            }
            None => {
                self.current = self.input.only(&[]);
                self.score = None;
                self.base = Base::default();
                self.accept(&path.first, path.score)
            }
        }
    }

    /// Grow `path` by rounds of additions (each followed by the floating exclusion) until it
    /// is solved on the selection's starts and holds on the held-out ones, nothing improves
    /// (the path is done), or it has `cap` rules. The result when it holds (pruned; the path
    /// is done); its last solved or, unsolved, current rule-base stays in `path.last`.
    fn grow(
        &mut self,
        path: &mut Path,
        cap: usize,
        targets: &Targets,
    ) -> Result<Option<Found>, Error> {
        self.enter(path)?;
        if path.rules.is_none() {
            let all: Vec<usize> = (0..self.pool.len()).collect();
            self.swap_while_better(&all)?;
            path.best_of[self.current.len()] = self.score;
        }
        loop {
            if self.met {
                // An earlier path had this rule-base and went on from it.
                path.done = true;
                path.rules = Some((self.current.clone(), self.score.expect("a path has rules")));
                return Ok(None);
            }
            if self.score.is_some_and(|s| targets.solved(&s)) && !path.validated {
                let f = self.validated(targets)?;
                path.validated = true;
                if f.held {
                    path.done = true;
                    path.last = Some(f.clone());
                    return Ok(Some(f));
                }
                path.last = Some(f);
                if let Some(f) = self.repair(path, targets)? {
                    return Ok(Some(f));
                }
            }
            if self.current.len() >= cap || self.stop_requested() {
                break;
            }
            let best = self.best_addition()?;
            let stuck = match best {
                None => true,
                Some((_, score)) => self.score.is_some_and(|s| !score.beats(&s)),
            };
            if stuck {
                // Solved here but not holding, and no addition scores better: the starts
                // cannot tell the candidates apart; with more of them, go on.
                if self.failed_here(path, targets) && self.widen()? {
                    // On the wider starts, first the rules swapped while that scores better.
                    if let Some(f) = self.repair(path, targets)? {
                        return Ok(Some(f));
                    }
                    continue;
                }
                path.done = true;
                break;
            }
            let (add, score) = best.expect("not stuck");
            self.accept(&add, score)?;
            path.validated = false;
            let k = self.current.len();
            if path.best_of[k].is_none_or(|b| score.beats(&b)) {
                path.best_of[k] = Some(score);
            }
            if !targets.solved(&score) {
                self.float(&mut path.best_of, targets)?;
            }
        }
        path.rules = Some((self.current.clone(), self.score.expect("a path has rules")));
        // Never solved: what the path got to (validated, to be reported).
        if path.last.as_ref().is_none_or(|f| !targets.solved(&f.score)) {
            let stopped = self.stop_requested();
            path.last = Some(Found {
                rules: self.current.clone(),
                score: self.score.expect("a path has rules"),
                outcome: self.after,
                validation: if stopped {
                    None
                } else {
                    self.validate(&self.current)?
                },
                held: false,
            });
        }
        Ok(None)
    }

    /// Whether the current rule-base of `path` is solved on the selection's starts and was
    /// validated without holding.
    fn failed_here(&self, path: &Path, targets: &Targets) -> bool {
        path.validated
            && self.score.is_some_and(|s| targets.solved(&s))
            && path
                .last
                .as_ref()
                .is_some_and(|f| !f.held && same_rules(&f.rules, &self.current))
    }

    /// With `reduction_repair`, the current rule-base of `path` (solved, not holding; after the
    /// starts widened, judged on all of them): its rules swapped while that scores better (as
    /// a path's first addition is), then, when that changed it and it is still solved,
    /// validated again as the path's last solved rule-base. The result when it holds (the
    /// path is done).
    fn repair(&mut self, path: &mut Path, targets: &Targets) -> Result<Option<Found>, Error> {
        if !self.plan.repair || self.stop_requested() {
            return Ok(None);
        }
        let before = self.current.clone();
        let all: Vec<usize> = (0..self.pool.len()).collect();
        self.swap_while_better(&all)?;
        if same_rules(&before, &self.current) || !self.score.is_some_and(|s| targets.solved(&s)) {
            return Ok(None);
        }
        let f = self.validated(targets)?;
        path.done = f.held;
        path.last = Some(f.clone());
        Ok(f.held.then_some(f))
    }

    /// Double the selection's starts (`reduction_episodes_max`): the current rule-base is
    /// judged and recorded on all of them. Whether they grew.
    fn widen(&mut self) -> Result<bool, Error> {
        if self.stop_requested() || !self.judge.widen() {
            return Ok(false);
        }
        let score = self.judge.judge(&self.current, self.judge.starts())?;
        self.make_current(self.current.clone(), score)?;
        Ok(true)
    }

    /// Swap one rule of the current rule-base for one of `pool` while the best swap scores
    /// better (at most `reduction_swaps`, default four, swaps per rule).
    fn swap_while_better(&mut self, pool: &[usize]) -> Result<(), Error> {
        // Coordinate descent: the best replacement of one rule at a time, round the rules,
        // until none of them can be replaced for the better.
        let (mut i, mut failed, mut swapped) = (0, 0, 0);
        while failed < self.current.len() && swapped < self.plan.effort.swaps * self.current.len() {
            let swaps: Vec<Swap> = pool
                .iter()
                .filter(|&&c| !self.taken(c))
                .map(|&c| (i, c))
                .collect();
            self.round += 1;
            let best = self.best_swap(&swaps)?;
            if self.stop_requested() {
                return Ok(());
            }
            if let Some((m, score)) = best {
                // The replaced rule's successors move up one: `i` is the next rule now.
                self.swap(m, score)?;
                if self.met {
                    return Ok(());
                }
                (failed, swapped) = (0, swapped + 1);
            } else {
                failed += 1;
                i += 1;
            }
            if i >= self.current.len() {
                i = 0;
            }
        }
        Ok(())
    }

    /// The current rule-base with its `i`-th rule replaced by pool rule `c` (at the end).
    fn swapped(&self, (i, c): Swap) -> RuleList {
        let mut list = self.current.without(&[i]);
        list.push(
            RuleId(self.input.len() + self.created),
            self.pool[c].rule.clone(),
        );
        list
    }

    /// Make a swap (scoring `score`) and log it.
    fn swap(&mut self, m: Swap, score: Score) -> Result<(), Error> {
        let before = self.current.len();
        let next = self.swapped(m);
        let change = Change::Remove {
            removed: vec![self.current.id(m.0)],
            added: vec![RuleId(self.input.len() + self.created)],
        };
        self.created += 1;
        self.make_current(next, score)?;
        self.record(change, before, self.after);
        Ok(())
    }

    /// The best of `swaps` (raced as [`Selection::rank`] does) when it beats the current
    /// rule-base. A swap that fails more of the starts than the current rule-base cannot beat
    /// it, so the race drops it once it has ([`Race`]'s `need`).
    fn best_swap(&mut self, swaps: &[Swap]) -> Result<Option<(Swap, Score)>, Error> {
        let lists = |m: usize| self.swapped(swaps[m]);
        let current = self.score;
        // (Only on the starts the current score was judged on: a path entered after the
        // starts widened has its first addition's score on fewer.)
        let most = current
            .filter(|s| s.episodes == self.judge.starts())
            .map(|s| s.episodes - s.successes);
        let best = self.race_lists(&lists, swaps.len(), 1, most)?;
        let Some(best) = best else {
            return self.stopped();
        };
        Ok(best
            .into_iter()
            .next()
            .map(|(m, s)| (swaps[m], s))
            .filter(|(_, s)| current.is_some_and(|c| s.beats(&c))))
    }

    /// Floating search (Pudil et al. 1994): leave a rule out again while that beats the best
    /// rule-base of the smaller size seen so far (or until it is solved).
    fn float(&mut self, best_of: &mut [Option<Score>], targets: &Targets) -> Result<(), Error> {
        while self.current.len() > 2 {
            let Some((i, s)) = self.best_removal(f64::NEG_INFINITY)? else {
                break;
            };
            let k = self.current.len() - 1;
            if best_of[k].is_some_and(|b| !s.beats(&b)) {
                break;
            }
            best_of[k] = Some(s);
            self.remove(i, s)?;
            if targets.solved(&s) {
                break;
            }
        }
        Ok(())
    }

    /// The current (solved) rule-base validated, and pruned while it stays solved and holds.
    fn validated(&mut self, targets: &Targets) -> Result<Found, Error> {
        let v = self.check(&self.current, targets)?;
        let held = targets.holds(v.as_ref());
        let mut found = Found {
            rules: self.current.clone(),
            score: self.score.expect("a solved rule-base has a score"),
            outcome: self.after,
            validation: v,
            held,
        };
        if held {
            self.prune(targets, &mut found)?;
        }
        Ok(found)
    }

    /// Backward elimination: while leaving out one rule keeps the rule-base solved and the
    /// validation holding, leave out the rule whose absence scores best.
    fn prune(&mut self, targets: &Targets, found: &mut Found) -> Result<(), Error> {
        loop {
            let Some((i, s)) = self.best_removal(targets.selection)? else {
                return Ok(());
            };
            let without = self.current.without(&[i]);
            let v = self.check(&without, targets)?;
            if !targets.holds(v.as_ref()) || !targets.solved(&s) {
                return Ok(());
            }
            self.remove(i, s)?;
            *found = Found {
                rules: self.current.clone(),
                score: s,
                outcome: self.after,
                validation: v,
                held: true,
            };
        }
    }

    /// The additions of this round: single pool rules at positions the current rule-base
    /// does not hold (at the coarse actions, [`coarse`]), and from no rules the pairs too.
    fn additions(&self) -> Vec<Vec<usize>> {
        if self.current.is_empty() && self.input.len() >= 2 {
            // Every single rule alone is the same constant policy: pairs when there are.
            let pairs = pairs(&self.pool);
            if !pairs.is_empty() && pairs.len() <= self.plan.effort.max_pairs {
                return pairs.into_iter().map(Vec::from).collect();
            }
        }
        let coarse = coarse(self.judge_actions());
        (0..self.pool.len())
            .filter(|&i| !self.taken(i) && coarse.contains(&self.pool[i].rule.action.to_bits()))
            .map(|i| vec![i])
            .collect()
    }

    /// Whether the current rule-base holds pool rule `i`'s position.
    fn taken(&self, i: usize) -> bool {
        let r = &self.pool[i].rule;
        self.current
            .rules()
            .any(|c| c.states == r.states && c.action == r.action)
    }

    /// The action values of the pool, ascending.
    fn judge_actions(&self) -> Vec<f64> {
        let mut a: Vec<f64> = self.pool.iter().map(|c| c.rule.action).collect();
        a.sort_by(f64::total_cmp);
        a.dedup();
        a
    }

    /// The single addition `add` with the same rule at every action between the coarse
    /// actions around its own (see [`coarse`]), as additions.
    fn refinements(&self, add: &[usize]) -> Vec<Vec<usize>> {
        let [one] = add else {
            return vec![add.to_vec()];
        };
        let actions = self.judge_actions();
        let coarse = coarse(actions.clone());
        let c = &self.pool[*one];
        let at = actions
            .iter()
            .position(|&a| a == c.rule.action)
            .expect("a pool action");
        let is_coarse = |k: usize| coarse.contains(&actions[k].to_bits());
        let lo = (0..at).rev().find(|&k| is_coarse(k)).unwrap_or(0);
        let hi = (at + 1..actions.len())
            .find(|&k| is_coarse(k))
            .unwrap_or(actions.len() - 1);
        let mut out = vec![vec![*one]];
        out.extend(
            (0..self.pool.len())
                .filter(|&i| {
                    let r = &self.pool[i];
                    let k = actions.iter().position(|&a| a == r.rule.action);
                    i != *one
                        && r.kind == c.kind
                        && r.rule.states == c.rule.states
                        && k.is_some_and(|k| k > lo && k < hi && !is_coarse(k))
                        && !self.taken(i)
                })
                .map(|i| vec![i]),
        );
        out
    }

    /// The current rule-base with pool rules `add` appended, numbered after the rules created
    /// so far.
    fn with(&self, add: &[usize]) -> RuleList {
        let mut list = self.current.clone();
        let first = self.input.len() + self.created;
        for (k, &i) in add.iter().enumerate() {
            list.push(RuleId(first + k), self.pool[i].rule.clone());
        }
        list
    }

    /// The round's best addition ([`Selection::ranked_additions`]).
    fn best_addition(&mut self) -> Result<Option<(Vec<usize>, Score)>, Error> {
        let first = |r: Option<Vec<(Vec<usize>, Score)>>| r.and_then(|r| r.into_iter().next());
        let Some((add, score)) = first(self.ranked_additions(1)?) else {
            return Ok(None);
        };
        let near = self.refinements(&add);
        if near.len() == 1 {
            return Ok(Some((add, score)));
        }
        Ok(first(self.rank(near, 1)?))
    }

    /// The best `keep` additions of this round, best first (candidate order on ties), by
    /// screening on [`SCREEN`] starts and confirming the best [`super::CONFIRM`] (at least `keep`)
    /// on all, raced ([`Race`]). `None` when the observer stopped it (then
    /// [`Event::Stopped`] is logged).
    fn ranked_additions(&mut self, keep: usize) -> Result<Option<Ranked>, Error> {
        let additions = self.additions();
        self.round += 1;
        self.rank(additions, keep)
    }

    /// The best `keep` of `additions` (see [`Selection::ranked_additions`]).
    fn rank(&mut self, additions: Vec<Vec<usize>>, keep: usize) -> Result<Option<Ranked>, Error> {
        let lists = |a: usize| self.with(&additions[a]);
        let best = self.race_lists(&lists, additions.len(), keep, None)?;
        let Some(best) = best else {
            return self.stopped();
        };
        Ok(Some(
            best.into_iter()
                .map(|(a, s)| (additions[a].clone(), s))
                .collect(),
        ))
    }

    /// The best `keep` of `count` candidates (`lists` makes each), best first (candidate
    /// order on ties), with their scores: all on [`super::QUICK`] starts, the best share of them on
    /// [`SCREEN`], the best [`super::CONFIRM`] (at least `keep`) on all, raced ([`Race`]),
    /// without those that fail more than `most` of the starts (then fewer than `keep` may
    /// come out). `None` when the observer stopped it.
    fn race_lists(
        &self,
        lists: &(dyn Fn(usize) -> RuleList + Sync),
        count: usize,
        keep: usize,
        most: Option<usize>,
    ) -> Result<Option<Vec<(usize, Score)>>, Error> {
        let n = self.judge.starts();
        let need = |to: usize| most.map_or(0, |m| to.saturating_sub(m));
        let mut race = Race::new(count);
        let pace = self.pace(Stage::Adding, count);
        let confirm = self.plan.effort.confirm.max(keep);
        let rungs = [
            (
                self.plan.effort.quick,
                (count / QUICK_SHARE).max(4 * confirm),
            ),
            (SCREEN, confirm),
        ];
        let mut from = 0;
        for (to, best) in rungs {
            if n <= to || from >= to {
                continue;
            }
            if !race.run(
                self.judge,
                &self.base,
                lists,
                &stages(from, to),
                (best, need(to)),
                &pace,
            )? {
                return Ok(None);
            }
            race.alive = race.best(best);
            from = to;
        }
        if !race.run(
            self.judge,
            &self.base,
            lists,
            &stages(from, n),
            (keep, need(n)),
            &pace,
        )? {
            return Ok(None);
        }
        Ok(Some(
            race.best(keep)
                .into_iter()
                .map(|a| (a, race.tallies[a].score()))
                .collect(),
        ))
    }

    /// How a race of `candidates` candidates stops and reports (doing `stage`).
    fn pace(&self, stage: Stage, candidates: usize) -> Pace<'a> {
        let (observer, judge) = (self.observer, self.judge);
        let progress = self.progress(stage, candidates);
        Pace {
            stop: Box::new(move || observer.is_some_and(|o| o.stop_requested())),
            judged: Box::new(move |judged| {
                if let Some(o) = observer {
                    o.progress(&Progress {
                        judged,
                        steps: judge.steps(),
                        ..progress
                    });
                }
            }),
        }
    }

    /// Where the search is, `stage` of `candidates` candidates starting.
    fn progress(&self, stage: Stage, candidates: usize) -> Progress {
        Progress {
            round: self.round,
            stage,
            rules: self.current.len(),
            judged: 0,
            candidates,
            best: Some(self.after).filter(|_| !self.current.is_empty()),
            steps: self.judge.steps(),
        }
    }

    /// Validate `rules` on every held-out start, telling the observer first; a rule-base
    /// validated before (the same rules in the same order, bit for bit) is not run again.
    fn validate(&self, rules: &RuleList) -> Result<Option<Checked>, Error> {
        self.validate_within(rules, None)
    }

    /// Validate `rules` for `targets`: stopped once it cannot hold any more.
    fn check(&self, rules: &RuleList, targets: &Targets) -> Result<Option<Checked>, Error> {
        let n = self.judge.holdout().map_or(0, |h| h.episodes);
        self.validate_within(rules, Some(targets.most_failures(n)))
    }

    /// [`Selection::validate`], cut once more than `most` episodes failed.
    fn validate_within(
        &self,
        rules: &RuleList,
        most: Option<usize>,
    ) -> Result<Option<Checked>, Error> {
        let key = rule_bits(rules);
        let known = self.validated.lock().expect("no panics while locked");
        if let Some(v) = known
            .get(&key)
            .filter(|v| most.is_some() || v.is_none_or(|v| !v.cut))
        {
            return Ok(*v);
        }
        drop(known);
        if let Some(o) = self.observer {
            o.progress(&self.progress(Stage::Validating, 1));
        }
        let v = self.judge.validate(rules, most)?;
        self.validated
            .lock()
            .expect("no panics while locked")
            .insert(key, v);
        Ok(v)
    }

    fn stop_requested(&self) -> bool {
        self.observer.is_some_and(|o| o.stop_requested()) || self.events.contains(&Event::Stopped)
    }

    /// Log that the observer stopped the selection; nothing more is added.
    fn stopped<T>(&mut self) -> Result<Option<T>, Error> {
        if !self.events.contains(&Event::Stopped) {
            self.events.push(Event::Stopped);
        }
        Ok(None)
    }

    /// The rule whose absence scores best among those with a success rate of at least
    /// `floor` (the first on ties), with that score; none for a single rule. O(k) judgements
    /// of k − 1 rules, raced.
    fn best_removal(&mut self, floor: f64) -> Result<Option<(usize, Score)>, Error> {
        if self.current.len() < 2 {
            return Ok(None);
        }
        let n = self.judge.starts();
        let need = (0..=n).find(|&s| rate(s, n) >= floor).unwrap_or(n + 1);
        let lists = |i: usize| self.current.without(&[i]);
        let mut race = Race::new(self.current.len());
        let pace = self.pace(Stage::Removing, self.current.len());
        if !race.run(
            self.judge,
            &self.base,
            &lists,
            &stages(0, n),
            (1, need),
            &pace,
        )? {
            return self.stopped();
        }
        let allowed = race
            .alive
            .iter()
            .map(|&i| (i, race.tallies[i].score()))
            .filter(|(_, s)| s.rate() >= floor);
        Ok(first_best(allowed))
    }

    /// Leave out the `i`-th rule (its absence scores `score`) and log it.
    fn remove(&mut self, i: usize, score: Score) -> Result<(), Error> {
        let change = Change::Remove {
            removed: vec![self.current.id(i)],
            added: vec![],
        };
        let before = self.current.len();
        let next = self.current.without(&[i]);
        self.make_current(next, score)?;
        self.record(change, before, self.after);
        Ok(())
    }

    /// Make the current rule-base plus `add` current and log it.
    fn accept(&mut self, add: &[usize], score: Score) -> Result<(), Error> {
        let before = self.current.len();
        let next = self.with(add);
        self.created += add.len();
        self.make_current(next, score)?;
        let change = Change::Build {
            kept: vec![],
            added: self.current.ids().collect(),
        };
        self.record(change, before, self.after);
        Ok(())
    }

    /// `next` (scoring `score`) becomes current: its episodes are recorded, and its outcome
    /// is theirs (or the oracle's).
    fn make_current(&mut self, next: RuleList, score: Score) -> Result<(), Error> {
        self.base = self.judge.record(&next, self.judge.starts())?;
        self.after = match self.judge.outcome(&self.base) {
            Some(o) => o,
            None => self.oracle.evaluate(&next)?,
        };
        self.current = next;
        self.score = Some(score);
        let mut key: Vec<Vec<u64>> = self
            .current
            .rules()
            .map(|r| r.antecedents().chain([r.q]).map(f64::to_bits).collect())
            .collect();
        key.sort_unstable();
        let first = *self.seen.entry(key.concat()).or_insert(self.path);
        self.met = self.plan.stop_met && first != self.path;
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

impl Found {
    fn validation_rate(&self) -> f64 {
        self.validation.map_or(f64::NEG_INFINITY, |v| v.rate())
    }

    /// Which result is better (`Less`): one that holds, with the fewest rules, then the best
    /// validation; else one solved on the selection's starts, by its validation, then the
    /// fewest rules; else the best selection score.
    fn rank(&self, other: &Found, targets: &Targets) -> std::cmp::Ordering {
        let class = |f: &Found| match (f.held, targets.solved(&f.score)) {
            (true, _) => 0,
            (false, true) => 1,
            (false, false) => 2,
        };
        let by_validation = other.validation_rate().total_cmp(&self.validation_rate());
        let by_size = self.rules.len().cmp(&other.rules.len());
        class(self).cmp(&class(other)).then(match class(self) {
            0 => by_size.then(by_validation),
            1 => by_validation.then(by_size),
            _ => other.score.order(&self.score).then(by_size),
        })
    }
}

/// A swap a round tries: replace the rule at this index by this pool rule.
type Swap = (usize, usize);

/// One path of the search: from one of the best first additions, grown round by round.
struct Path {
    first: Vec<usize>,
    score: Score,
    /// Where it got to, once started.
    rules: Option<(RuleList, Score)>,
    /// The best score seen at each size, for the floating exclusion.
    best_of: Vec<Option<Score>>,
    /// Its last solved (or, unsolved, final) rule-base, validated.
    last: Option<Found>,
    /// Whether its current rule-base was validated already.
    validated: bool,
    /// Whether it cannot grow any more (nothing improves, or it holds).
    done: bool,
}

impl Path {
    fn new(first: Vec<usize>, score: Score, input: usize) -> Path {
        Path {
            first,
            score,
            rules: None,
            best_of: vec![None; input + 2],
            last: None,
            validated: false,
            done: false,
        }
    }

    /// The rules it has (or will have after its first addition).
    fn size(&self) -> usize {
        self.rules
            .as_ref()
            .map_or(self.first.len(), |(r, _)| r.len())
    }
}

/// Whether two rule lists are the same rules in the same order (bit for bit).
fn same_rules(a: &RuleList, b: &RuleList) -> bool {
    a.len() == b.len()
        && a.rules()
            .zip(b.rules())
            .all(|(x, y)| crate::reduce::rules::same_bits(x, y))
}

/// The bits of `rules` in order (antecedents, action and q of each), a key for a rule-base.
fn rule_bits(rules: &RuleList) -> Vec<u64> {
    let mut out = Vec::new();
    for r in rules.rules() {
        out.push(r.states.len() as u64);
        out.extend(r.antecedents().map(f64::to_bits));
        out.push(r.q.to_bits());
    }
    out
}

/// The first of the best `(index, score)` pairs.
fn first_best(scores: impl Iterator<Item = (usize, Score)>) -> Option<(usize, Score)> {
    let mut best: Option<(usize, Score)> = None;
    for (i, s) in scores {
        if best.is_none_or(|(_, b)| s.beats(&b)) {
            best = Some((i, s));
        }
    }
    best
}

/// `successes / n` as [`Score::rate`] computes it.
fn rate(successes: usize, n: usize) -> f64 {
    successes as f64 / n.max(1) as f64
}

/// The stage ends of a race from `from` to `to` judged starts: doubling from 2, then `to`.
fn stages(from: usize, to: usize) -> Vec<usize> {
    let mut out = Vec::new();
    let mut end = (2 * from).max(2);
    while end < to {
        out.push(end);
        end *= 2;
    }
    out.push(to);
    out
}

/// The coarse actions (their bits) additions are made at: with more than [`COARSE`] action
/// values, [`COARSE`] of them evenly spaced from the lowest to the highest; else all. A chosen
/// rule is then tried at the actions between its coarse neighbours too.
fn coarse(actions: Vec<f64>) -> Vec<u64> {
    let c = COARSE;
    let n = actions.len();
    if c < 2 || n <= c {
        return actions.iter().map(|a| a.to_bits()).collect();
    }
    (0..c)
        .map(|k| actions[(k * (n - 1) + (c - 1) / 2) / (c - 1)].to_bits())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checked(short: usize, long: usize, n: usize) -> Checked {
        let s = |successes| Score {
            successes,
            episodes: n,
            reward: 0.0,
        };
        Checked {
            short: s(short),
            long: s(long),
            cut: false,
        }
    }

    /// `validation_lower_bound`: 297 of 300 show 97% at 95% confidence (the Wilson lower end
    /// is 0.971), 296 do not (0.966), though both success rates are above 97%.
    #[test]
    fn the_lower_bound_asks_more_than_the_rate() {
        let targets = |lower_bound| Targets {
            selection: 0.97,
            validation: 0.97,
            mean_above: None,
            lower_bound,
        };
        for (short, long, rate, bound) in [
            (297, 300, true, true),
            (300, 296, true, false),
            (296, 296, true, false),
            (290, 300, false, false),
        ] {
            let v = checked(short, long, 300);
            assert_eq!(targets(false).holds(Some(&v)), rate, "{short} {long}");
            assert_eq!(targets(true).holds(Some(&v)), bound, "{short} {long}");
        }
        // 100 of 100 do not show 97% (the lower end is 96.3%).
        assert!(!targets(true).holds(Some(&checked(100, 100, 100))));
    }
}
