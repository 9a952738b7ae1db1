//! Reduction by replay: a greedy episode on a rule-base with some rules removed, checked
//! against the recorded episode of the rule-base that still had them, and simulated only from
//! the first step where the greedy action changes (docs/friq-spec.md 3.4, 3.5, 5 "Frame").
//!
//! # Why it works
//!
//! A greedy episode is deterministic: the state after `k` steps depends only on the actions
//! chosen before, and the environment's step is a function of the state alone. So a candidate
//! `C' = C \ R` follows the recorded [`Trajectory`] of `C` until the first decision `k` where
//! `first_max` over its own action values (docs/friq-spec.md 3.5: the first maximum, NaN never
//! wins) differs from the recorded action. Up to there its steps and its reward sum (added in
//! the same order) are the recorded ones bit for bit; from `k` on the episode is resumed from
//! the recorded state, reward sum and step count (`episode::resume`), so the outcome is
//! exactly the one of a full simulation of `C'`.
//!
//! # Deciding without the dot products, bit-exactly
//!
//! Every decision of a trajectory keeps, per action, the cache's sums `S = Σ w_r·q_r` and
//! `W = Σ w_r` over its rules together with rigorous bounds `es`, `ew` on their distance to the
//! *exact real* sums of the same stored weights and q (or the first exact hit). For `C'` the
//! real sums are `S − Σ_R w_r·q_r` and `W − Σ_R w_r`, an O(|R|) correction per action. The
//! floating-point correction is **not** the value a full simulation computes (that one adds the
//! terms of `C'` in rule order from 0.0), so it is never used as an answer; it only brackets
//! that answer:
//!
//! - the full simulation's `Ŝ'` and `Ŵ'` are within `γ_n·Σ|w_r·q_r| ≤ γ_n·qmax·W'` and
//!   `γ_n·W'` of the real sums (Higham, *Accuracy and Stability of Numerical Algorithms*,
//!   2002, eq. 3.5 for a recursive dot product; all weights are non-negative, `qmax` bounds
//!   every `|q_r|`, `γ_n = n·u/(1 − n·u)`, `u = 2⁻⁵³`); the correction adds `γ_|R|` of its
//!   own terms and one rounding of the subtraction; every bound is doubled, multiplied by
//!   `1 + 16u` and padded with `n·f64::MIN_POSITIVE` for underflow, which covers the rounding
//!   of the bounds themselves. That gives a box `[s_lo, s_hi] × [w_lo, w_hi]`, `w_lo > 0`,
//!   holding the full simulation's `(Ŝ', Ŵ')`;
//! - rounding is monotone, so `fl(Ŝ'/Ŵ')` is at least the float `lo = next_down(fl(s_lo/w))`
//!   (`w` the end of the box that minimises the ratio): one division, for the recorded
//!   action only;
//! - another action's `fl(Ŝ'/Ŵ')` is at most a float `L` when `s_hi < L·w` at both ends of
//!   `[w_lo, w_hi]` (the products' rounding taken off), and below `L` when that holds for
//!   `next_down(L)`: no division.
//!
//! The recorded action `a` is certainly chosen again when every action before it is
//! certainly smaller and every action after it certainly not larger (the first-maximum tie
//! rule). Exact hits are their own case: with `compat = reference` (only the first hit
//! answers, docs/friq-spec.md Q9) a recorded first hit that is kept is still the first hit of
//! `C'` (it was the first in `C ⊇ C'`), so that q is exact; a removed hit, and every hit with
//! `compat = clean` (the mean of the hitting rules of `C'`), is recomputed exactly for that
//! action (O(|C'|)). Whenever the bracket cannot decide (near ties, non-finite sums, zero
//! weight sums, sums that may overflow into the fallback of docs/friq-spec.md 2.9), the
//! decision is recomputed exactly over `C'` with the cache's own accumulation and its own
//! answer (`Weights::value`: exact-hit policy and overflow fallback, O(|C'|·N)), and
//! compared exactly. A recomputed decision resets
//! the bounds of its sums to the fresh `γ_n` ones; corrected ones add their correction's
//! bound, so the trajectory of an accepted candidate can be the reference of the next.
//!
//! A decision costs O(|R|·N) and one division instead of O(|C'|·N) (plus the cache's state
//! lookup and writing the record); after the divergence the episode costs what a full
//! simulation costs. The property test below compares replay with full simulation on random
//! rule-bases, along chains of removals.

use std::sync::atomic::{AtomicU64, Ordering};

use crate::five::{ActionSet, Engine};

use super::cache::{QCache, Rules, Weights};
use super::episode::{
    self, Buffers, EpisodeOutcome, Failure, Policy, Resume, Transition, first_max,
};
use super::problem::Problem;
use crate::env::Session;

/// No exact hit.
const NONE: usize = usize::MAX;

/// The unit roundoff of f64.
const U: f64 = f64::EPSILON / 2.0;

/// A factor above 1 by far more than the rounding of a few additions of bounds.
const SAFE: f64 = 1.0 + 16.0 * U;

/// The source of [`Generation`]s.
static GENERATIONS: AtomicU64 = AtomicU64::new(0);

/// The identity of one set of consequents: trajectories only replay on the q they were
/// recorded with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Generation(u64);

impl Generation {
    /// A generation no other has.
    pub(crate) fn fresh() -> Generation {
        Generation(GENERATIONS.fetch_add(1, Ordering::Relaxed))
    }
}

/// One action at one decision: the sums over the trajectory's rules and their error bounds.
#[derive(Debug, Clone, Copy)]
struct Sums {
    /// Within `es` of the real `Σ w_r·q_r`; unused with a hit.
    s: f64,
    /// Within `ew` of the real `Σ w_r`; unused with a hit.
    w: f64,
    es: f64,
    ew: f64,
    /// The first exactly hitting rule, or [`NONE`].
    hit: usize,
}

/// A recorded greedy episode on a set of rules: per decision (the start and every step) the
/// unquantised and quantised state, the reward summed so far, the chosen action and the sums
/// of every action. About `(2m + 2 + 5N)·8` bytes per step.
#[derive(Debug, Clone)]
pub struct Trajectory {
    generation: Generation,
    /// The seed of the `reset` it starts from (a replay starts where its reference did).
    seed: Option<u64>,
    /// The rules, strictly increasing.
    rules: Vec<usize>,
    /// The rules as a bit set, for the superset test.
    bits: Vec<u64>,
    dims: usize,
    n_actions: usize,
    raw: Vec<f64>,
    quantized: Vec<f64>,
    totals: Vec<f64>,
    chosen: Vec<usize>,
    sums: Vec<Sums>,
    outcome: EpisodeOutcome,
    /// Decisions computed over all the rules (a full simulation's cost), not replayed.
    simulated: usize,
}

impl Trajectory {
    /// `bits` are `rules` as a bit set ([`bitset`]).
    fn new(
        generation: Generation,
        seed: Option<u64>,
        rules: &[usize],
        bits: Vec<u64>,
        dims: usize,
        n_actions: usize,
    ) -> Trajectory {
        Trajectory {
            generation,
            seed,
            rules: rules.to_vec(),
            bits,
            dims,
            n_actions,
            raw: Vec::new(),
            quantized: Vec::new(),
            totals: Vec::new(),
            chosen: Vec::new(),
            sums: Vec::new(),
            outcome: EpisodeOutcome {
                steps: 0,
                reward: 0.0,
                success: false,
            },
            simulated: 0,
        }
    }

    /// How many decisions were computed over all the candidate's rules rather than replayed
    /// (every decision of a full simulation).
    pub fn simulated(&self) -> usize {
        self.simulated
    }

    /// The outcome of the recorded episode.
    pub fn outcome(&self) -> EpisodeOutcome {
        self.outcome
    }

    /// The seed of the `reset` it starts from.
    pub fn seed(&self) -> Option<u64> {
        self.seed
    }

    /// The rules it was recorded on, strictly increasing.
    pub fn rules(&self) -> &[usize] {
        &self.rules
    }

    /// The chosen action of every decision, the start's first.
    pub fn actions(&self) -> &[usize] {
        &self.chosen
    }

    /// How many rules of this trajectory `keep` (a bit set of [`bitset`]) leaves out, when
    /// it is a subset of them; else `None`. O(n/64).
    pub(crate) fn removed_for(&self, keep: &[u64], kept: usize) -> Option<usize> {
        // The sets may be of engines of different lengths (rules appended since): words
        // beyond either end are empty.
        let have = |w: usize| self.bits.get(w).copied().unwrap_or(0);
        let subset = keep
            .iter()
            .enumerate()
            .all(|(w, &want)| want & !have(w) == 0);
        subset.then(|| self.rules.len() - kept)
    }

    /// Whether it was recorded with these consequents.
    pub(crate) fn is_of(&self, generation: Generation) -> bool {
        self.generation == generation
    }

    fn decisions(&self) -> usize {
        self.chosen.len()
    }

    fn quantized(&self, k: usize) -> &[f64] {
        &self.quantized[k * self.dims..(k + 1) * self.dims]
    }

    fn raw(&self, k: usize) -> &[f64] {
        // A snapshot may hold more than the observation (a Gymnasium preset's elapsed steps
        // and generator, docs/gymnasium.md 7); every snapshot of one session has one length.
        let len = self.raw.len() / self.totals.len().max(1);
        &self.raw[k * len..(k + 1) * len]
    }

    fn sums(&self, k: usize) -> &[Sums] {
        &self.sums[k * self.n_actions..(k + 1) * self.n_actions]
    }

    /// Room for as many decisions as `other` has.
    fn reserve(&mut self, other: &Trajectory) {
        self.raw.reserve(other.raw.len());
        self.quantized.reserve(other.quantized.len());
        self.totals.reserve(other.totals.len());
        self.chosen.reserve(other.chosen.len());
        self.sums.reserve(other.sums.len());
    }

    fn push_state(&mut self, raw: &[f64], total: f64) {
        self.raw.extend_from_slice(raw);
        self.totals.push(total);
    }
}

/// `rules` (strictly increasing, each below `n`) as a bit set. A run of consecutive rules
/// within a word is set at once, so a candidate that keeps most rules costs about n/64 steps
/// (O(|rules|) at worst).
pub(crate) fn bitset(rules: &[usize], n: usize) -> Vec<u64> {
    debug_assert!(rules.windows(2).all(|p| p[0] < p[1]), "strictly increasing");
    let mut bits = vec![0u64; n.div_ceil(64)];
    let mut j = 0;
    while j < rules.len() {
        let (r, lo) = (rules[j], rules[j] % 64);
        // Strictly increasing: the next `len` rules are consecutive when the last is r + len − 1.
        let end = (j + 64 - lo).min(rules.len());
        let len = if rules[end - 1] == r + (end - 1 - j) {
            end - j
        } else {
            1
        };
        let mask = if len == 64 {
            !0
        } else {
            ((1u64 << len) - 1) << lo
        };
        bits[r / 64] |= mask;
        j += len;
    }
    bits
}

/// The error bounds of one engine (see the module documentation).
#[derive(Debug, Clone, Copy)]
struct Bounds {
    /// `2·γ` for sums over the engine's rules.
    gamma: f64,
    /// The largest |q| of the engine.
    qmax: f64,
    /// Underflow padding.
    tiny: f64,
}

impl Bounds {
    fn new(engine: &Engine) -> Bounds {
        let n = engine.len() as f64 + 2.0;
        Bounds {
            gamma: 2.0 * n * U / (1.0 - n * U),
            qmax: engine.qs().iter().fold(0.0, |m: f64, q| m.max(q.abs())),
            tiny: n * f64::MIN_POSITIVE,
        }
    }

    /// The sums of a full simulation: exact, with fresh bounds.
    fn exact(&self, (s, w): (f64, f64), hit: Option<usize>) -> Sums {
        Sums {
            s,
            w,
            es: self.gamma * self.qmax * w.abs() + self.tiny,
            ew: self.gamma * w.abs() + self.tiny,
            hit: hit.unwrap_or(NONE),
        }
    }
}

/// The largest float below `x` (for finite `x`): rounding is monotone, so a real value above
/// the float `next_down(fl(y))` is also above `y` whatever way `fl(y)` rounded.
fn next_down(x: f64) -> f64 {
    if x == 0.0 {
        -f64::from_bits(1)
    } else if x > 0.0 {
        f64::from_bits(x.to_bits() - 1)
    } else {
        f64::from_bits(x.to_bits() + 1)
    }
}

/// What a replay or recording works on: one engine, its cache and the candidate's rules.
pub(crate) struct Run<'a> {
    pub cache: &'a mut QCache,
    pub engine: &'a Engine,
    pub actions: &'a ActionSet,
    pub generation: Generation,
    /// The candidate's rules, strictly increasing.
    pub keep: &'a [usize],
}

/// Records every decision of a greedy episode as a full simulation would take it.
///
/// When the candidate leaves out few of the engine's rules (`left_out`), a decision is
/// first tried as a replay decision against the entry's totals over all rules
/// ([`QCache::weights_with_totals`]): the same corrections and box tests as against a
/// recorded trajectory (see the module documentation), with the action a full simulation
/// would probably choose as the one to confirm. That is what makes a candidate cheap after
/// it diverged from its reference: O(|left out|·N) per step instead of O(|keep|·N). With
/// nothing left out the totals are the full simulation's sums themselves.
struct Recorder<'a, 'b> {
    run: &'b mut Run<'a>,
    bounds: Bounds,
    out: &'b mut Trajectory,
    sums: Vec<(f64, f64)>,
    values: Vec<f64>,
    /// The engine's rules not in the candidate (strictly increasing), when few.
    left_out: Option<Vec<usize>>,
    reference: Vec<Sums>,
    fresh: Vec<Sums>,
    corr: Vec<Corr>,
}

/// The totals are corrected when at most this share of the candidate's rules is left out
/// (a correction costs a product per left-out rule and action, a full sum one per kept).
const CORRECT_UP_TO: usize = 4;

impl Recorder<'_, '_> {
    /// The decision at `state` as a full simulation takes it, recorded. The value returned
    /// with the action is NaN when the decision was confirmed without computing it (greedy
    /// evaluation never reads it).
    fn decide(&mut self, state: &[f64]) -> (usize, f64) {
        let Recorder {
            run,
            bounds,
            out,
            sums,
            values,
            left_out,
            reference,
            fresh,
            corr,
        } = self;
        let q = run.engine.qs();
        let (chosen, value) = match left_out {
            None => {
                let w = run.cache.weights(run.engine, run.actions, state);
                w.all_sums(q, run.keep, sums);
                out.simulated += 1;
                exact_values(&w, q, run.keep, sums, bounds, values, &mut out.sums)
            }
            Some(left_out) => {
                let key = run.generation.0;
                let (w, totals) =
                    run.cache
                        .weights_with_totals(run.engine, run.actions, state, key);
                if left_out.is_empty() {
                    out.simulated += 1;
                    exact_values(&w, q, run.keep, totals, bounds, values, &mut out.sums)
                } else {
                    for (i, (r, &t)) in reference.iter_mut().zip(totals).enumerate() {
                        *r = bounds.exact(t, w.first_hit(i, Rules::All));
                    }
                    let step = Step {
                        w,
                        q,
                        keep: run.keep,
                        removed: left_out,
                        bounds: *bounds,
                    };
                    step.corrections(corr);
                    let guess = step.guess(reference, corr, values);
                    let confirmed = step.certainly(reference, guess, fresh, corr);
                    out.sums.extend_from_slice(fresh);
                    if confirmed {
                        (guess, f64::NAN)
                    } else {
                        out.simulated += 1;
                        let a = step.exact(fresh, sums, values);
                        let at = out.sums.len() - fresh.len();
                        out.sums[at..].copy_from_slice(fresh);
                        (a, values[a])
                    }
                }
            }
        };
        out.quantized.extend_from_slice(state);
        out.chosen.push(chosen);
        (chosen, value)
    }
}

/// Every action's value from its sums over `keep` as a full simulation computes them, the
/// sums recorded with fresh bounds; the greedy choice and its value.
fn exact_values(
    w: &Weights<'_>,
    q: &[f64],
    keep: &[usize],
    sums: &[(f64, f64)],
    bounds: &Bounds,
    values: &mut [f64],
    record: &mut Vec<Sums>,
) -> (usize, f64) {
    for (i, &sum) in sums.iter().enumerate() {
        let hit = w.first_hit(i, Rules::Subset(keep));
        values[i] = w.value(q, i, keep, sum);
        record.push(bounds.exact(sum, hit));
    }
    first_max(values)
}

impl Policy for Recorder<'_, '_> {
    fn select(&mut self, state: &[f64]) -> (usize, f64) {
        self.decide(state)
    }

    fn observe(&mut self, _: &Transition<'_>) {}

    fn wants_snapshots(&self) -> bool {
        true
    }

    fn before_select(&mut self, raw: &[f64], total: f64) {
        self.out.push_state(raw, total);
    }
}

impl<'a> Run<'a> {
    fn recorder<'b>(&'b mut self, out: &'b mut Trajectory) -> Recorder<'a, 'b> {
        let n = self.actions.len();
        let left = self.engine.len() - self.keep.len();
        let left_out = (left * CORRECT_UP_TO <= self.keep.len())
            .then(|| complement(self.keep, self.engine.len()));
        Recorder {
            bounds: Bounds::new(self.engine),
            run: self,
            out,
            sums: vec![(0.0, 0.0); n],
            values: vec![0.0; n],
            left_out,
            reference: vec![Sums::placeholder(); n],
            fresh: vec![Sums::placeholder(); n],
            corr: vec![Corr::default(); n],
        }
    }

    /// An empty record of the candidate from `reset(seed)`, its rules as `bits`.
    fn empty(&self, problem: &Problem, seed: Option<u64>, bits: Vec<u64>) -> Trajectory {
        Trajectory::new(
            self.generation,
            seed,
            self.keep,
            bits,
            problem.state_dims(),
            self.actions.len(),
        )
    }

    /// A full simulation of the candidate from `reset(seed)`, recorded. O(steps·|keep|·N) once
    /// the cache is warm. The session must be restorable ([`Problem::restorable`]).
    ///
    /// # Errors
    /// The session failed.
    pub(crate) fn record(
        &mut self,
        problem: &Problem,
        session: &mut dyn Session,
        buffers: &mut Buffers,
        seed: Option<u64>,
    ) -> Result<Trajectory, Failure> {
        let mut out = self.empty(problem, seed, bitset(self.keep, self.engine.len()));
        out.outcome = episode::run(
            problem,
            session,
            &mut self.recorder(&mut out),
            buffers,
            seed,
            None,
        )?;
        Ok(out)
    }

    /// The candidate's episode by replay of `reference`, recorded: bit-identical to
    /// [`Run::record`] from the start `reference` was recorded from. O(steps·|R|·N) up to the
    /// first divergence, a full simulation in `session` (restored there) after.
    ///
    /// # Errors
    /// The session failed.
    ///
    /// # Panics
    /// If `reference` was recorded with other consequents or does not contain every rule of
    /// the candidate.
    pub(crate) fn replay(
        &mut self,
        problem: &Problem,
        session: &mut dyn Session,
        buffers: &mut Buffers,
        reference: &Trajectory,
    ) -> Result<Trajectory, Failure> {
        assert!(reference.is_of(self.generation), "a trajectory of these q");
        let removed = difference(&reference.rules, self.keep);
        // The reference's rules without the removed ones: O(n/64 + |R|).
        let mut bits = reference.bits.clone();
        removed
            .iter()
            .for_each(|&r| bits[r / 64] &= !(1 << (r % 64)));
        let mut out = self.empty(problem, reference.seed, bits);
        out.reserve(reference);
        let n = self.actions.len();
        let mut fresh = vec![Sums::placeholder(); n];
        let mut corr = vec![Corr::default(); n];
        let (mut sums, mut values) = (vec![(0.0, 0.0); n], vec![0.0; n]);
        let bounds = Bounds::new(self.engine);
        for k in 0..reference.decisions() {
            let state = reference.quantized(k);
            let recorded = reference.chosen[k];
            let step = Step {
                w: self.cache.weights(self.engine, self.actions, state),
                q: self.engine.qs(),
                keep: self.keep,
                removed: &removed,
                bounds,
            };
            step.corrections(&mut corr);
            let chosen = if step.certainly(reference.sums(k), recorded, &mut fresh, &corr) {
                recorded
            } else {
                out.simulated += 1;
                step.exact(&mut fresh, &mut sums, &mut values)
            };
            out.push_state(reference.raw(k), reference.totals[k]);
            out.quantized.extend_from_slice(state);
            out.chosen.push(chosen);
            out.sums.extend_from_slice(&fresh);
            if chosen != recorded {
                out.outcome = if k < reference.outcome.steps {
                    let at = Resume {
                        raw: reference.raw(k),
                        quantized: state,
                        steps: k,
                        total: reference.totals[k],
                        action: chosen,
                    };
                    episode::resume(problem, session, &mut self.recorder(&mut out), buffers, at)?
                } else {
                    // The last decision never acts: the episode ended before it.
                    reference.outcome
                };
                return Ok(out);
            }
        }
        out.outcome = reference.outcome;
        Ok(out)
    }
}

impl Sums {
    fn placeholder() -> Sums {
        Sums {
            s: f64::NAN,
            w: f64::NAN,
            es: f64::INFINITY,
            ew: f64::INFINITY,
            hit: NONE,
        }
    }
}

/// One decision of a replay: the cache's weights at its state and the candidate.
struct Step<'a> {
    w: Weights<'a>,
    q: &'a [f64],
    keep: &'a [usize],
    removed: &'a [usize],
    bounds: Bounds,
}

/// The floats a full simulation sums for one action lie in `[s_lo, s_hi] × [w_lo, w_hi]`,
/// `w_lo > 0`.
#[derive(Debug, Clone, Copy)]
struct Bracket {
    s_lo: f64,
    s_hi: f64,
    w_lo: f64,
    w_hi: f64,
}

impl Bracket {
    /// A float at most the full simulation's `fl(Ŝ/Ŵ)`: the smallest ratio of the box, one
    /// float lower (see [`next_down`]). One division.
    fn lower(&self) -> f64 {
        let w = if self.s_lo >= 0.0 {
            self.w_hi
        } else {
            self.w_lo
        };
        next_down(self.s_lo / w)
    }

    /// Whether the full simulation's `fl(Ŝ/Ŵ)` is certainly at most the float `bound` (and
    /// below it when `strict`): every `S/W` of the box is below `bound` (below the float
    /// under it when `strict`), so by monotone rounding `fl` is too. `S < L·W` for all `W`
    /// of the box when it holds at both ends; the products' rounding is taken off. No
    /// division.
    fn below(&self, bound: f64, strict: bool) -> bool {
        let l = if strict { next_down(bound) } else { bound };
        let m = (l * self.w_lo).min(l * self.w_hi);
        self.s_hi < m - 4.0 * U * m.abs()
    }
}

/// One action's value under the candidate, as far as replay knows it.
#[derive(Debug, Clone, Copy)]
enum Value {
    /// The full simulation's value.
    Exact(f64),
    /// The full simulation's sums are in this box.
    Within(Bracket),
    /// Nothing (non-finite sums, a weight sum that may be 0).
    Unknown,
}

impl Step<'_> {
    /// Whether `first_max` over the candidate's values certainly picks `a` (the recorded
    /// action), with the candidate's sums of every action in `fresh`, given the removed
    /// rules' [`Step::corrections`] `cw`: O(N), one division.
    fn certainly(&self, reference: &[Sums], a: usize, fresh: &mut [Sums], cw: &[Corr]) -> bool {
        let value = |i: usize, fresh: &mut [Sums]| -> Value {
            let r = &reference[i];
            let (v, sums) = if r.hit == NONE {
                self.corrected(r, cw[i])
            } else if self.w.first_hit_answers() && self.removed.binary_search(&r.hit).is_err() {
                // Only the first hit answers ([C]) and it is kept: still the first of `C'`.
                (Value::Exact(self.q[r.hit]), *r)
            } else {
                self.exact_action(i)
            };
            fresh[i] = sums;
            v
        };
        let lo = match value(a, fresh) {
            Value::Exact(v) => v,
            Value::Within(b) => b.lower(),
            Value::Unknown => f64::NAN,
        };
        let mut sure = lo.is_finite();
        for j in (0..reference.len()).filter(|&j| j != a) {
            // First maximum (docs/friq-spec.md 3.5): an action before `a` must be below it, one
            // after it must not be above it.
            let strict = j < a;
            sure &= match value(j, fresh) {
                Value::Exact(v) if strict => v < lo,
                Value::Exact(v) => v <= lo,
                Value::Within(b) => b.below(lo, strict),
                Value::Unknown => false,
            };
        }
        sure
    }

    /// `Σ_R w_r·q_r`, `Σ_R w_r` and `Σ_R |w_r·q_r|` of every action, row by row. O(|R|·N).
    fn corrections(&self, out: &mut [Corr]) {
        out.fill(Corr::default());
        for &rule in self.removed {
            let qr = self.q[rule];
            for (i, c) in out.iter_mut().enumerate() {
                let wr = self.w.at(rule, i);
                let t = wr * qr;
                c.s += t;
                c.w += wr;
                c.a += t.abs();
            }
        }
    }

    /// The action a full simulation most probably chooses: `first_max` over the corrected
    /// quotients and the kept first hits ([C]), NaN where a hit was removed or the mean of
    /// several answers (then a wrong guess is simply not confirmed). O(N).
    fn guess(&self, reference: &[Sums], cw: &[Corr], values: &mut [f64]) -> usize {
        for (i, (r, c)) in reference.iter().zip(cw).enumerate() {
            values[i] = if r.hit == NONE {
                (r.s - c.s) / (r.w - c.w)
            } else if self.w.first_hit_answers() && self.removed.binary_search(&r.hit).is_err() {
                self.q[r.hit]
            } else {
                f64::NAN
            };
        }
        first_max(values).0
    }

    /// The sums without the removed rules, and the box of the full simulation's sums.
    fn corrected(&self, r: &Sums, c: Corr) -> (Value, Sums) {
        let b = &self.bounds;
        let g = 2.0 * (self.removed.len() as f64 + 2.0) * U;
        // `SAFE` covers the rounding of the bounds' own sums.
        let sums = Sums {
            s: r.s - c.s,
            w: r.w - c.w,
            es: (r.es + g * (c.a + r.s.abs())) * SAFE + b.tiny,
            ew: (r.ew + g * (c.w + r.w.abs())) * SAFE + b.tiny,
            hit: NONE,
        };
        // The full simulation's own rounding, over at most the engine's rules.
        let w_up = sums.w + sums.ew;
        let bs = (sums.es + b.gamma * b.qmax * w_up) * SAFE + b.tiny;
        let bw = (sums.ew + b.gamma * w_up) * SAFE + b.tiny;
        let bracket = Bracket {
            s_lo: sums.s - bs,
            s_hi: sums.s + bs,
            w_lo: sums.w - bw,
            w_hi: sums.w + bw,
        };
        let finite = [bracket.s_lo, bracket.s_hi, bracket.w_hi]
            .iter()
            .all(|x| x.is_finite());
        // Every product and partial sum of the full simulation's `Σ w_r·q_r` is at most
        // `qmax·Ŵ'` (non-negative weights) up to rounding; when that may leave the f64 range
        // the full simulation may take the overflow fallback (docs/friq-spec.md 2.9), which
        // the box does not describe.
        let no_overflow = b.qmax * bracket.w_hi < f64::MAX / 4.0;
        let value = if finite && no_overflow && bracket.w_lo > 0.0 {
            Value::Within(bracket)
        } else {
            Value::Unknown
        };
        (value, sums)
    }

    /// The candidate's value at one action exactly. O(|keep|).
    fn exact_action(&self, i: usize) -> (Value, Sums) {
        let hit = self.w.first_hit(i, Rules::Subset(self.keep));
        let sums = match hit {
            Some(_) => (f64::NAN, f64::NAN),
            None => self.w.column_sums(self.q, i, self.keep),
        };
        let value = self.w.value(self.q, i, self.keep, sums);
        (Value::Exact(value), self.bounds.exact(sums, hit))
    }

    /// Every action exactly, as a full simulation computes them, and its greedy choice.
    /// O(|keep|·N).
    fn exact(&self, fresh: &mut [Sums], sums: &mut [(f64, f64)], values: &mut [f64]) -> usize {
        self.w.all_sums(self.q, self.keep, sums);
        for (i, &sum) in sums.iter().enumerate() {
            let hit = self.w.first_hit(i, Rules::Subset(self.keep));
            values[i] = self.w.value(self.q, i, self.keep, sum);
            fresh[i] = self.bounds.exact(sum, hit);
        }
        first_max(values).0
    }
}

/// The removed rules' share of one action's sums.
#[derive(Debug, Clone, Copy, Default)]
struct Corr {
    s: f64,
    w: f64,
    a: f64,
}

/// The rules below `n` not in `keep` (strictly increasing). O(n), a block of kept rules at a
/// time.
fn complement(keep: &[usize], n: usize) -> Vec<usize> {
    const BLOCK: usize = 32;
    let (mut i, mut j, mut out) = (0, 0, Vec::new());
    while i < n {
        // Strictly increasing: the block is consecutive when its ends are.
        if j + BLOCK <= keep.len() && keep[j] == i && keep[j + BLOCK - 1] == i + BLOCK - 1 {
            i += BLOCK;
            j += BLOCK;
            continue;
        }
        if keep.get(j) == Some(&i) {
            j += 1;
        } else {
            out.push(i);
        }
        i += 1;
    }
    out
}

/// `all \ part`, both strictly increasing. O(|all|), runs of equal elements compared a
/// block at a time.
///
/// # Panics
/// If `part` is not a subset of `all`.
fn difference(all: &[usize], part: &[usize]) -> Vec<usize> {
    const BLOCK: usize = 32;
    let (mut i, mut j, mut out) = (0, 0, Vec::new());
    while i < all.len() {
        if i + BLOCK <= all.len()
            && j + BLOCK <= part.len()
            && all[i..i + BLOCK] == part[j..j + BLOCK]
        {
            i += BLOCK;
            j += BLOCK;
            continue;
        }
        if part.get(j) == Some(&all[i]) {
            j += 1;
        } else {
            out.push(all[i]);
        }
        i += 1;
    }
    assert!(j == part.len(), "the candidate's rules are the reference's");
    out
}

#[cfg(test)]
mod tests {
    use std::sync::OnceLock;

    use proptest::prelude::*;

    use super::*;
    use crate::learn::tests::seed;
    use crate::learn::{Backend, Evaluator};
    use crate::model::{Rule, RuleBase, SettingName, SettingValue};

    /// The constructed cart-pole rule-base (182 rules): long episodes, many exact hits.
    fn learned() -> &'static RuleBase {
        static RB: OnceLock<RuleBase> = OnceLock::new();
        RB.get_or_init(|| {
            crate::learn::train(&seed("cartpole.frb"), Backend::Cached)
                .unwrap()
                .0
        })
    }

    /// A rule of `rb`'s dimensions from `pick`: mostly on term values (so exact hits occur),
    /// sometimes between them; q from a small set (so ties occur) or anywhere.
    fn rule(rb: &RuleBase, pick: &[u32]) -> Rule {
        let coord = |d: &crate::model::Dimension, p: u32| {
            let n = d.terms.len() as u32;
            let (lo, hi) = (d.terms[0].value, d.terms[(n - 1) as usize].value);
            if p % 5 == 4 {
                lo + (hi - lo) * f64::from(p % 997) / 997.0
            } else {
                d.terms[(p % n) as usize].value
            }
        };
        let states = rb
            .states
            .iter()
            .zip(pick)
            .map(|(d, &p)| coord(d, p))
            .collect();
        let action = coord(&rb.action, pick[rb.states.len()]);
        let p = pick[rb.states.len() + 1];
        let q = if p % 2 == 0 {
            f64::from(p % 7) * 100.0 - 300.0
        } else {
            f64::from(p % 20_011) / 10.0 - 1000.0
        };
        Rule::new(states, action, q)
    }

    /// A rule-base: the learned cart-pole one, or random rules on the cart-pole or
    /// mountain-car seed.
    fn rulebase() -> impl Strategy<Value = RuleBase> {
        let random = |name: &'static str| {
            let base = seed(name);
            let width = base.states.len() + 2;
            proptest::collection::vec(proptest::collection::vec(any::<u32>(), width), 3..40)
                .prop_map(move |picks| {
                    let mut rb = base.clone();
                    rb.rules = picks.iter().map(|p| rule(&base, p)).collect();
                    rb
                })
        };
        prop_oneof![
            Just(learned().clone()),
            random("cartpole.frb"),
            random("mountaincar.frb"),
        ]
    }

    /// `rb` in `compat = clean` (exact hits answer the mean of the hitting rules,
    /// docs/friq-spec.md Q9) with rules added that hit exactly where others do: for every
    /// pick a copy of a rule with another q, and for every third pick with one state
    /// coordinate `any` as well. With `huge`, every q is scaled to at most ±1.5e308 so that
    /// `Σ w_r·q_r` overflows into the fallback of docs/friq-spec.md 2.9.
    fn clean(mut rb: RuleBase, picks: &[u32], huge: bool) -> RuleBase {
        rb.settings.set(
            SettingName::CompatMode,
            SettingValue::Word("clean".to_owned()),
        );
        for &p in picks {
            let mut r = rb.rules[p as usize % rb.rules.len()].clone();
            r.q = f64::from(p % 13) * 500.0 - 3000.0;
            if p % 3 == 0 {
                let d = (p as usize / 3) % r.states.len();
                r.states[d] = f64::NAN;
            }
            rb.rules.push(r);
        }
        if huge {
            rb.rules.iter_mut().for_each(|r| r.q *= 5e304);
        }
        rb
    }

    /// Clean-mode rule-bases with exact hits of several rules, some with huge q.
    fn clean_rulebase() -> impl Strategy<Value = RuleBase> {
        (
            rulebase(),
            proptest::collection::vec(any::<u32>(), 1..64),
            any::<bool>(),
        )
            .prop_map(|(rb, picks, huge)| clean(rb, &picks, huge))
    }

    /// Replay against full simulation along a chain of removals; each replayed trajectory
    /// is the next reference.
    fn check_chain(rb: &RuleBase, draws: &[f64], shares: &[f64]) -> Result<(), TestCaseError> {
        let problem = Problem::new(rb).unwrap();
        let mut ev = Evaluator::new(&problem, rb, Backend::Cached).unwrap();
        let all: Vec<usize> = (0..rb.rules.len()).collect();
        let (_, first) = ev.run_recorded(&problem, 0, &all, None).unwrap();
        let mut reference = first.unwrap();
        for (round, &share) in shares.iter().enumerate() {
            let keep = thin(reference.rules(), &draws[round % draws.len()..], share);
            prop_assume!(!keep.is_empty());
            let mut active = vec![false; rb.rules.len()];
            keep.iter().for_each(|&r| active[r] = true);
            let full = ev.run_subset(&problem, &active).unwrap();
            let (_, fresh) = ev.run_recorded(&problem, 0, &keep, None).unwrap();
            let fresh = fresh.unwrap();
            let (outcome, replayed) = ev
                .run_recorded(&problem, 0, &keep, Some(&reference))
                .unwrap();
            let replayed = replayed.unwrap();
            prop_assert_eq!(outcome.steps, full.steps);
            prop_assert_eq!(outcome.reward.to_bits(), full.reward.to_bits());
            prop_assert_eq!(fresh.outcome(), full);
            prop_assert_eq!(replayed.actions(), fresh.actions());
            prop_assert_eq!(replayed.rules(), &keep[..]);
            reference = replayed;
        }
        Ok(())
    }

    /// The rules of `from` with each one left out when its draw is below `share`.
    fn thin(from: &[usize], draws: &[f64], share: f64) -> Vec<usize> {
        from.iter()
            .zip(draws.iter().cycle())
            .filter(|(_, d)| **d >= share)
            .map(|(&r, _)| r)
            .collect()
    }

    proptest! {
        /// The bit set, the complement and the difference of strictly increasing lists, as
        /// their definitions say.
        #[test]
        fn sets_of_rules_are_what_they_say(
            flags in proptest::collection::vec(any::<u8>(), 0..300),
            sub in proptest::collection::vec(any::<bool>(), 300),
        ) {
            // Mostly long runs of kept rules, as candidates are.
            let keep: Vec<usize> = (0..flags.len()).filter(|&r| flags[r] > 20).collect();
            let part: Vec<usize> = keep.iter().copied().filter(|&r| sub[r]).collect();
            let bits = bitset(&keep, flags.len());
            for r in 0..flags.len() {
                prop_assert_eq!(bits[r / 64] >> (r % 64) & 1 == 1, keep.contains(&r));
            }
            let missing: Vec<usize> = (0..flags.len()).filter(|r| !keep.contains(r)).collect();
            prop_assert_eq!(complement(&keep, flags.len()), missing);
            let gone: Vec<usize> = keep.iter().copied().filter(|r| !part.contains(r)).collect();
            prop_assert_eq!(difference(&keep, &part), gone);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(40))]

        /// Replay is a full simulation: same outcome, same decisions, along a chain of
        /// removals where each replayed trajectory is the next reference.
        #[test]
        fn replay_equals_full_simulation(
            rb in rulebase(),
            draws in proptest::collection::vec(0.0f64..1.0, 1..64),
            shares in proptest::collection::vec(0.0f64..0.4, 1..4),
        ) {
            check_chain(&rb, &draws, &shares)?;
        }

        /// The same in `compat = clean` with several rules hitting exactly (the mean
        /// answers) and with q near 1e308 (the overflow fallback answers).
        #[test]
        fn clean_replay_equals_full_simulation(
            rb in clean_rulebase(),
            draws in proptest::collection::vec(0.0f64..1.0, 1..64),
            shares in proptest::collection::vec(0.0f64..0.4, 1..4),
        ) {
            check_chain(&rb, &draws, &shares)?;
        }
    }

    #[test]
    fn single_removals_replay_most_decisions() {
        // MIN_Q's candidates on the learned cart-pole rule-base: the 182 rule-bases without
        // one rule. Most keep the episode (MIN_Q removes 175 rules) and are replayed with
        // hardly a decision computed in full.
        let rb = learned();
        let problem = Problem::new(rb).unwrap();
        let mut ev = Evaluator::new(&problem, rb, Backend::Cached).unwrap();
        let all: Vec<usize> = (0..rb.rules.len()).collect();
        let reference = ev.run_recorded(&problem, 0, &all, None).unwrap().1.unwrap();
        assert_eq!(reference.simulated(), reference.actions().len());
        let (mut decisions, mut simulated) = (0, 0);
        for r in 0..rb.rules.len() {
            let keep: Vec<usize> = all.iter().copied().filter(|&x| x != r).collect();
            let t = ev
                .run_recorded(&problem, 0, &keep, Some(&reference))
                .unwrap()
                .1
                .unwrap();
            decisions += t.actions().len();
            simulated += t.simulated();
        }
        assert!(
            simulated * 10 < decisions,
            "{simulated} of {decisions} decisions simulated"
        );
    }
}
