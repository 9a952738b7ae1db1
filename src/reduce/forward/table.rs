//! Greedy episodes by policy table: the judge forward selection uses whenever the oracle runs
//! an environment (a built-in, a preset, a process, Gymnasium, a caller's sessions).
//!
//! A candidate of k rules answers only a few quantised states (cart-pole: 108 in clean mode),
//! so the greedy action of each state it meets is computed once, O(|A|·k·m) by FIVE, and every
//! later step of every episode is a table look-up. The episodes are the oracle's, bit for bit,
//! because every greedy action is FIVE's first maximum at the quantised state.
//!
//! **From a recorded base.** Most candidates are a recorded rule-base with one rule more or
//! less ([`Record`]). A candidate's episode from a start is the base's up to the first state
//! whose greedy action the candidate changes: there it is resumed (the session restored to the
//! snapshot taken at that state's first visit, with the rewards summed so far), or, where the
//! session cannot be restored (a process whose spec does not say `"restore":true`), run
//! again from its start. An episode that meets no changed state is the base's. So a candidate costs FIVE at the states the base met before
//! the first change, and the steps after it.

use std::collections::HashMap;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use super::judge::{Base, Checked, Judge, Score, Tally};
use crate::env::Session;
use crate::error::{Error, ErrorKind};
use crate::five::{ActionSet, Engine, ExactHit, Workspace, first_max};
use crate::inference::{EnginePath, Interpolator};
use crate::learn::EpisodeOutcome;
use crate::learn::Problem;
use crate::learn::episode::{self, Buffers, Policy, QOutOfRange, Resume, Transition};
use crate::learn::hasher::BuildKeyHasher;
use crate::model::{RuleBase, SettingName};
use crate::reduce::{Outcome, RuleList, Starts};

use super::candidates::{Candidate, grid_candidates, large};

/// A table of greedy answers by the bits of a quantised state.
type Table = HashMap<Box<[u64]>, (usize, f64), BuildKeyHasher>;

/// The held-out starts a result is validated on (docs/friq-spec.md 9).
#[derive(Debug, Clone)]
pub struct Holdout {
    /// The problem with the validation horizon and the validation starts' seed.
    problem: Problem,
    /// The starts.
    starts: Starts,
}

/// The name of the validation starts' seed stream: their seed is
/// `episode_seed(seed, VALIDATION_STREAM)`, apart from every run seed's own starts.
pub const VALIDATION_STREAM: u64 = 0x7661_6c69_6461_7465; // "validate"

/// A whole-number setting.
fn count(rb: &RuleBase, name: SettingName) -> Option<usize> {
    rb.settings.number(name).map(|v| v as usize)
}

impl Holdout {
    /// The held-out starts of `rb` judged in `problem` (at the reduction's horizon, from the
    /// run's seed): `validation_episodes` (default `reduction_episodes`; one with a fixed
    /// start) of at most `validation_horizon` steps (default ten reduction horizons), drawn
    /// from the seed [`VALIDATION_STREAM`] gives the run's seed.
    pub fn of(problem: &Problem, rb: &RuleBase) -> Holdout {
        let episodes = count(rb, SettingName::ValidationEpisodes)
            .or_else(|| count(rb, SettingName::ReductionEpisodes))
            .unwrap_or(1);
        let horizon = count(rb, SettingName::ValidationHorizon)
            .unwrap_or_else(|| problem.config().max_steps().saturating_mul(10));
        let seed = crate::env::episode_seed(problem.config().seed(), VALIDATION_STREAM);
        Holdout {
            problem: problem.with_episodes(horizon, seed),
            starts: Starts {
                seed,
                episodes: if problem.fixed_start() { 1 } else { episodes },
                horizon,
            },
        }
    }
}

/// Greedy episodes of a rule-base's environment by policy table (see the module
/// documentation).
pub struct TableJudge {
    problem: Problem,
    holdout: Option<Holdout>,
    template: RuleBase,
    /// The template's engine without rules, cloned into every scratch.
    engine: Engine,
    actions: ActionSet,
    policy: ExactHit,
    /// The starts a full judgement runs now: `reduction_episodes`, doubled by
    /// [`Judge::widen`] up to `most`.
    starts: AtomicUsize,
    /// `reduction_episodes_max` (default `reduction_episodes`).
    most: usize,
    /// `reduction_episodes`: the oracle's N, which a fixed start repeats.
    episodes: usize,
    /// Whether sessions can be restored: a built-in's can; a process environment's when its
    /// spec says so (the first session opened tells).
    restorable: std::sync::OnceLock<bool>,
    pool: Mutex<Vec<Scratch>>,
    steps: AtomicU64,
}

/// What one thread needs to judge: an engine for the candidate's rules, the session and the
/// table.
struct Scratch {
    engine: Engine,
    ws: Workspace,
    point: Vec<f64>,
    session: Box<dyn Session>,
    buffers: Buffers,
    table: Table,
    key: Vec<u64>,
    /// The candidate's greedy action at each state of a record, [`UNKNOWN`] until asked.
    memo: Vec<u32>,
    state: Vec<f64>,
}

/// A state of a record whose action is not computed yet.
const UNKNOWN: u32 = u32::MAX;

impl TableJudge {
    /// The judge of `problem` (its horizon the reduction's, `reduction_horizon`) for the
    /// rules of `rb`, with `reduction_episodes` starts (default 1; one when every episode
    /// starts in the same state), validated on the held-out starts of [`Holdout::of`].
    ///
    /// # Errors
    /// Rules FIVE cannot load.
    pub fn new(problem: &Problem, rb: &RuleBase) -> Result<TableJudge, Error> {
        let mut bare = rb.clone();
        bare.rules.clear();
        let (engine, actions) = Interpolator::new(&bare, EnginePath::Auto)?.into_parts();
        let fixed = problem.fixed_start();
        let episodes = count(rb, SettingName::ReductionEpisodes)
            .unwrap_or(1)
            .max(1);
        Ok(TableJudge {
            problem: problem.clone(),
            holdout: Some(Holdout::of(problem, rb)),
            policy: problem.config().exact_hit(),
            template: rb.clone(),
            engine,
            actions,
            starts: AtomicUsize::new(if fixed { 1 } else { episodes }),
            most: if fixed {
                1
            } else {
                count(rb, SettingName::ReductionEpisodesMax)
                    .unwrap_or(episodes)
                    .max(episodes)
            },
            episodes,
            restorable: std::sync::OnceLock::new(),
            pool: Mutex::new(Vec::new()),
            steps: AtomicU64::new(0),
        })
    }

    /// Run `f` on a scratch of the pool (or a new one).
    fn with_scratch<T>(
        &self,
        f: impl FnOnce(&mut Scratch) -> Result<T, Error>,
    ) -> Result<T, Error> {
        let taken = self.pool.lock().expect("no panics while locked").pop();
        let mut s = match taken {
            Some(s) => s,
            None => self.scratch()?,
        };
        let out = f(&mut s);
        self.pool.lock().expect("no panics while locked").push(s);
        out
    }

    fn scratch(&self) -> Result<Scratch, Error> {
        let session = self.problem.open()?;
        self.restorable
            .get_or_init(|| self.problem.restorable() || session.snapshot(&mut Vec::new()));
        Ok(Scratch {
            engine: self.engine.clone(),
            ws: self.engine.workspace(),
            point: Vec::with_capacity(self.engine.dims()),
            session,
            buffers: Buffers::new(self.problem.state_dims()),
            table: Table::default(),
            key: Vec::with_capacity(self.problem.state_dims()),
            memo: Vec::new(),
            state: vec![0.0; self.problem.state_dims()],
        })
    }

    /// Whether episodes resume at a recorded state (else they run again from their start).
    fn restorable(&self) -> bool {
        self.restorable.get().copied().unwrap_or(false)
    }

    fn count(&self, steps: usize) {
        self.steps.fetch_add(steps as u64, Ordering::Relaxed);
    }
}

/// A greedy policy answering each quantised state once from FIVE, then from its table.
struct TablePolicy<'a> {
    engine: &'a Engine,
    actions: &'a ActionSet,
    policy: ExactHit,
    ws: &'a mut Workspace,
    table: &'a mut Table,
    key: &'a mut Vec<u64>,
}

impl TablePolicy<'_> {
    /// The greedy answer at `state`: O(m) for a known state (hashing its bits), O(|A|·k·m)
    /// the first time.
    fn answer(&mut self, state: &[f64]) -> (usize, f64) {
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
}

impl Policy for TablePolicy<'_> {
    fn select(&mut self, state: &[f64]) -> (usize, f64) {
        self.answer(state)
    }

    fn observe(&mut self, _: &Transition<'_>) -> Result<(), QOutOfRange> {
        Ok(())
    }
}

/// The episodes of one rule-base from the first starts of a run, with the states they met
/// (see the module documentation).
pub(crate) struct Record {
    index: HashMap<Box<[u64]>, u32, BuildKeyHasher>,
    keys: Vec<Box<[u64]>>,
    /// The rule-base's greedy action at each state.
    actions: Vec<usize>,
    episodes: Vec<Recorded>,
}

/// One recorded episode.
struct Recorded {
    outcome: EpisodeOutcome,
    /// The first visit of every state it met, in step order.
    visits: Vec<Visit>,
    /// The sessions's snapshots at the visits, `Visit::snapshot` into it.
    snapshots: Vec<f64>,
}

/// A table policy that notes the rewards summed over the first `at` steps.
struct Horizon<'a> {
    policy: TablePolicy<'a>,
    at: usize,
    selects: usize,
    total: Option<f64>,
}

impl Policy for Horizon<'_> {
    fn select(&mut self, state: &[f64]) -> (usize, f64) {
        self.selects += 1;
        self.policy.answer(state)
    }

    fn observe(&mut self, _: &Transition<'_>) -> Result<(), QOutOfRange> {
        Ok(())
    }

    fn wants_snapshots(&self) -> bool {
        true
    }

    /// Called before the select after `selects` steps, with their rewards summed.
    fn before_select(&mut self, _snapshot: &[f64], total: f64) {
        if self.selects == self.at {
            self.total = Some(total);
        }
    }
}

/// The first visit of a state in an episode: as the episode stood before choosing there.
#[derive(Debug, Clone, Copy)]
struct Visit {
    key: u32,
    steps: usize,
    total: f64,
    snapshot: (u32, u32),
}

/// A table policy that records the first visits of an episode into a [`Record`].
struct Recorder<'a, 'r> {
    policy: TablePolicy<'a>,
    record: &'r mut Record,
    episode: Recorded,
    seen: Vec<bool>,
    snapshots: bool,
    pending: (Vec<f64>, f64),
    selects: usize,
}

impl Policy for Recorder<'_, '_> {
    fn select(&mut self, state: &[f64]) -> (usize, f64) {
        let answer = self.policy.answer(state);
        let key = self.record.id(self.policy.key, answer.0);
        if self.seen.len() <= key as usize {
            self.seen.resize(key as usize + 1, false);
        }
        if !std::mem::replace(&mut self.seen[key as usize], true) {
            let at = self.episode.snapshots.len() as u32;
            if self.snapshots {
                self.episode.snapshots.extend_from_slice(&self.pending.0);
            }
            self.episode.visits.push(Visit {
                key,
                steps: self.selects,
                total: self.pending.1,
                snapshot: (at, self.episode.snapshots.len() as u32 - at),
            });
        }
        self.selects += 1;
        answer
    }

    fn observe(&mut self, _: &Transition<'_>) -> Result<(), QOutOfRange> {
        Ok(())
    }

    fn wants_snapshots(&self) -> bool {
        true
    }

    fn before_select(&mut self, snapshot: &[f64], total: f64) {
        self.pending.0.clear();
        self.pending.0.extend_from_slice(snapshot);
        self.pending.1 = total;
    }
}

impl Record {
    fn new() -> Record {
        Record {
            index: HashMap::default(),
            keys: Vec::new(),
            actions: Vec::new(),
            episodes: Vec::new(),
        }
    }

    /// The id of the state with bits `key`, where the rule-base answers `action`.
    fn id(&mut self, key: &[u64], action: usize) -> u32 {
        if let Some(&id) = self.index.get(key) {
            return id;
        }
        let id = self.keys.len() as u32;
        self.keys.push(key.into());
        self.index.insert(key.into(), id);
        self.actions.push(action);
        id
    }
}

impl Scratch {
    /// Load `rules` into the engine and forget the last candidate's answers.
    fn load(&mut self, judge: &TableJudge, rules: &RuleList) -> Result<(), Error> {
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
        Ok(())
    }

    fn policy<'a>(&'a mut self, judge: &'a TableJudge) -> (TablePolicy<'a>, Parts<'a>) {
        (
            TablePolicy {
                engine: &self.engine,
                actions: &judge.actions,
                policy: judge.policy,
                ws: &mut self.ws,
                table: &mut self.table,
                key: &mut self.key,
            },
            Parts {
                session: &mut *self.session,
                buffers: &mut self.buffers,
            },
        )
    }

    /// Episode `i` of `problem` from its start under the loaded rules.
    fn episode(
        &mut self,
        judge: &TableJudge,
        problem: &Problem,
        i: usize,
    ) -> Result<EpisodeOutcome, Error> {
        let (mut policy, parts) = self.policy(judge);
        let o = episode::run(
            problem,
            parts.session,
            &mut policy,
            parts.buffers,
            problem.episode_seed(i),
            None,
        )
        .map_err(|f| f.into_error(i + 1))?;
        judge.count(o.steps);
        Ok(o)
    }

    /// Episodes `tally.done..to` of `problem` on the loaded rules, added to `tally`.
    /// O(V·|A|·k·m + starts·T).
    fn run(
        &mut self,
        judge: &TableJudge,
        problem: &Problem,
        tally: &mut Tally,
        to: usize,
    ) -> Result<(), Error> {
        for i in tally.done..to {
            let o = self.episode(judge, problem, i)?;
            tally.add(o);
        }
        Ok(())
    }

    /// The held-out episodes of `holdout` on the loaded rules, each also judged over its
    /// first `reduction_horizon` steps (as an episode of that horizon ends: the rewards
    /// summed until then, success above `success_above`).
    fn validate(
        &mut self,
        judge: &TableJudge,
        holdout: &Holdout,
        most: Option<usize>,
    ) -> Result<Checked, Error> {
        let short_horizon = judge.problem.config().max_steps();
        let above = judge.problem.config().success_above();
        let (mut short, mut long) = (Tally::default(), Tally::default());
        let failed = |t: &Tally| t.done - t.successes;
        for i in 0..holdout.starts.episodes {
            if most.is_some_and(|m| failed(&short).max(failed(&long)) > m) {
                return Ok(Checked {
                    short: short.score(),
                    long: long.score(),
                    cut: true,
                });
            }
            let (policy, parts) = self.policy(judge);
            let mut watch = Horizon {
                policy,
                at: short_horizon,
                selects: 0,
                total: None,
            };
            let problem = &holdout.problem;
            let o = episode::run(
                problem,
                parts.session,
                &mut watch,
                parts.buffers,
                problem.episode_seed(i),
                None,
            )
            .map_err(|f| f.into_error(i + 1))?;
            judge.count(o.steps);
            long.add(o);
            let reward = watch.total.unwrap_or(o.reward);
            short.add(EpisodeOutcome {
                steps: o.steps.min(short_horizon),
                reward,
                success: episode::succeeded(reward, above),
            });
        }
        Ok(Checked {
            short: short.score(),
            long: long.score(),
            cut: false,
        })
    }

    /// The first `starts` episodes of `rules`, recorded.
    fn record(
        &mut self,
        judge: &TableJudge,
        rules: &RuleList,
        starts: usize,
    ) -> Result<Record, Error> {
        self.load(judge, rules)?;
        let mut record = Record::new();
        for i in 0..starts {
            let (policy, parts) = self.policy(judge);
            let mut recorder = Recorder {
                policy,
                record: &mut record,
                episode: Recorded {
                    outcome: EpisodeOutcome {
                        steps: 0,
                        reward: 0.0,
                        success: false,
                    },
                    visits: Vec::new(),
                    snapshots: Vec::new(),
                },
                seen: Vec::new(),
                snapshots: judge.restorable(),
                pending: (Vec::new(), 0.0),
                selects: 0,
            };
            let o = episode::run(
                &judge.problem,
                parts.session,
                &mut recorder,
                parts.buffers,
                judge.problem.episode_seed(i),
                None,
            )
            .map_err(|f| f.into_error(i + 1))?;
            judge.count(o.steps);
            let mut episode = recorder.episode;
            episode.outcome = o;
            record.episodes.push(episode);
        }
        Ok(record)
    }

    /// The candidate's greedy action at state `key` of `base`.
    fn action_at(&mut self, judge: &TableJudge, base: &Record, key: u32) -> usize {
        let k = key as usize;
        if self.memo[k] == UNKNOWN {
            for (s, &bits) in self.state.iter_mut().zip(base.keys[k].iter()) {
                *s = f64::from_bits(bits);
            }
            let state = std::mem::take(&mut self.state);
            let (mut policy, _) = self.policy(judge);
            let (a, _) = policy.answer(&state);
            self.state = state;
            self.memo[k] = a as u32;
        }
        self.memo[k] as usize
    }

    /// Episodes `tally.done..to` of the loaded rules, added to `tally`, each the base's up to
    /// the first state whose action the rules change (see the module documentation).
    fn run_from(
        &mut self,
        judge: &TableJudge,
        base: &Record,
        tally: &mut Tally,
        to: usize,
    ) -> Result<(), Error> {
        self.memo.clear();
        self.memo.resize(base.keys.len(), UNKNOWN);
        for i in tally.done..to {
            let recorded = &base.episodes[i];
            let change = recorded
                .visits
                .iter()
                .find(|v| self.action_at(judge, base, v.key) != base.actions[v.key as usize]);
            let o = match change {
                None => recorded.outcome,
                Some(v) if judge.restorable() => self.resume(judge, base, recorded, v, i)?,
                Some(_) => self.episode(judge, &judge.problem, i)?,
            };
            tally.add(o);
        }
        Ok(())
    }

    /// Episode `i` resumed at the visit `v` of its recording.
    fn resume(
        &mut self,
        judge: &TableJudge,
        base: &Record,
        recorded: &Recorded,
        v: &Visit,
        i: usize,
    ) -> Result<EpisodeOutcome, Error> {
        let action = self.memo[v.key as usize] as usize;
        let (from, len) = (v.snapshot.0 as usize, v.snapshot.1 as usize);
        let quantised: Vec<f64> = base.keys[v.key as usize]
            .iter()
            .map(|&b| f64::from_bits(b))
            .collect();
        let at = Resume {
            raw: &recorded.snapshots[from..from + len],
            quantised: &quantised,
            steps: v.steps,
            total: v.total,
            action,
        };
        let (mut policy, parts) = self.policy(judge);
        let o = episode::resume(
            &judge.problem,
            parts.session,
            &mut policy,
            parts.buffers,
            at,
        )
        .map_err(|f| f.into_error(i + 1))?;
        judge.count(o.steps - v.steps);
        Ok(o)
    }
}

/// The session and buffers of a scratch, borrowed beside its policy.
struct Parts<'a> {
    session: &'a mut dyn Session,
    buffers: &'a mut Buffers,
}

impl Judge for TableJudge {
    fn starts(&self) -> usize {
        self.starts.load(Ordering::Relaxed)
    }

    fn widen(&self) -> bool {
        let now = self.starts();
        let next = now.saturating_mul(2).min(self.most);
        self.starts.store(next, Ordering::Relaxed);
        next > now
    }

    fn judge(&self, rules: &RuleList, starts: usize) -> Result<Score, Error> {
        let mut tally = Tally::default();
        self.judge_on(&Base::default(), rules, &mut tally, starts)?;
        Ok(tally.score())
    }

    fn record(&self, rules: &RuleList, starts: usize) -> Result<Base, Error> {
        self.with_scratch(|s| s.record(self, rules, starts))
            .map(|r| Base(Some(r)))
    }

    fn judge_on(
        &self,
        base: &Base,
        rules: &RuleList,
        tally: &mut Tally,
        to: usize,
    ) -> Result<(), Error> {
        self.with_scratch(|s| {
            s.load(self, rules)?;
            match &base.0 {
                Some(record) if record.episodes.len() >= to => s.run_from(self, record, tally, to),
                _ => s.run(self, &self.problem, tally, to),
            }
        })
    }

    fn validate(&self, rules: &RuleList, most: Option<usize>) -> Result<Option<Checked>, Error> {
        let Some(h) = &self.holdout else {
            return Ok(None);
        };
        self.with_scratch(|s| {
            s.load(self, rules)?;
            s.validate(self, h, most)
        })
        .map(Some)
    }

    fn selection(&self) -> Option<Starts> {
        Some(Starts {
            seed: self.problem.config().seed(),
            episodes: self.starts(),
            horizon: self.problem.config().max_steps(),
        })
    }

    fn holdout(&self) -> Option<Starts> {
        self.holdout.as_ref().map(|h| h.starts)
    }

    fn outcome(&self, base: &Base) -> Option<Outcome> {
        let record = base.0.as_ref()?;
        let mut runs: Vec<EpisodeOutcome> = record.episodes.iter().map(|e| e.outcome).collect();
        if runs.len() < self.episodes && self.starts() == 1 {
            // A fixed start: every episode is the first, as the oracle repeats it.
            runs = vec![runs[0]; self.episodes];
        }
        Outcome::over(&runs)
    }

    fn steps(&self) -> u64 {
        self.steps.load(Ordering::Relaxed)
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
