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
//! # Most decisions without the boxes
//!
//! Before the box tests a decision gets a cheaper sufficient test: per recorded decision
//! and action, the record keeps once (`Limits`) how much weight left-out rules may have
//! there, given their q, without any action's value crossing the chosen one's (a weighted
//! mean moves by at most the removed weight's share of its distance to the removed q). A
//! candidate is then O(|R|·N) additions and comparisons per decision, no division and no
//! record: the weights come from the cache entry named once per record
//! (`QCache::weights_by_id`, no state lookup), and a candidate that never changes its
//! action shares its reference's record ([`Trajectory`]: the record, and the rules it
//! lacks), so MIN_Q's chain of accepted removals writes nothing per step. A trajectory
//! lacking more than `SHARE_REMOVED` of its record's rules, or whose decisions the limits
//! no longer decide for the rules its reference lacked, gets its own record (fresh limits).
//!
//! A decision costs O(|R|·N) instead of O(|C'|·N); after the divergence the episode costs
//! what a full simulation costs. The property tests below compare replay with full
//! simulation on random rule-bases, along chains of removals and of single removals (where
//! records are shared), in both compat modes.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

use crate::five::{ActionSet, Engine};

use super::cache::{QCache, Rules, Weights};
use super::episode::{
    self, Buffers, EpisodeOutcome, Failure, Policy, QOutOfRange, Resume, Transition, first_max,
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

/// One action at one decision: the sums over the record's rules and their error bounds.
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

/// A recorded greedy episode on a set of rules.
///
/// Its decisions are a `Record`: its own, or, when it was replayed without a change of
/// action, the record it was replayed against, which holds more rules (`removed` are the
/// ones it lacks). Such a trajectory costs nothing per decision where a record costs
/// `(2m + 2 + 5N)·8` bytes, and replaying a candidate against it is replaying against that
/// record with the removed rules of both.
#[derive(Debug, Clone)]
pub struct Trajectory {
    generation: Generation,
    /// The seed of the `reset` it starts from (a replay starts where its reference did).
    seed: Option<u64>,
    /// The rules, strictly increasing.
    rules: Vec<usize>,
    /// The rules as a bit set, for the superset test.
    bits: Vec<u64>,
    outcome: EpisodeOutcome,
    /// Decisions computed over all the rules (a full simulation's cost), not replayed.
    simulated: usize,
    /// The states, actions and sums of every decision, over `rules ∪ removed`.
    record: Arc<Record>,
    /// The rules the record has and this trajectory lacks, strictly increasing.
    removed: Vec<usize>,
}

/// The weight cache entry of every decision's state ([`QCache::entry_id`]), `None` where the
/// cache was full.
type EntryIds = Arc<[Option<u32>]>;

/// Per decision (the start and every step) of a greedy episode: the unquantised
/// and quantised state, the reward summed so far, the chosen action and the sums of every
/// action. About `(2m + 2 + 5N)·8` bytes per decision.
#[derive(Debug)]
struct Record {
    dims: usize,
    n_actions: usize,
    raw: Vec<f64>,
    quantised: Vec<f64>,
    totals: Vec<f64>,
    chosen: Vec<usize>,
    sums: Vec<Sums>,
    /// Per decision, how much weight removed rules may have at each action without
    /// changing the chosen one ([`Limits`]), computed once.
    limits: OnceLock<Limits>,
    /// The weight cache entries of the decisions' states, for the cache (by identity) they
    /// were named in last.
    entries: Mutex<Option<(u64, EntryIds)>>,
}

impl Trajectory {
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
        &self.record.chosen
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
}

impl Record {
    /// An empty record.
    fn new(dims: usize, n_actions: usize) -> Record {
        Record {
            dims,
            n_actions,
            raw: Vec::new(),
            quantised: Vec::new(),
            totals: Vec::new(),
            chosen: Vec::new(),
            sums: Vec::new(),
            limits: OnceLock::new(),
            entries: Mutex::new(None),
        }
    }

    fn decisions(&self) -> usize {
        self.chosen.len()
    }

    fn quantised(&self, k: usize) -> &[f64] {
        &self.quantised[k * self.dims..(k + 1) * self.dims]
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

    /// Room for `decisions` decisions like those of `other`.
    fn reserve(&mut self, other: &Record, decisions: usize) {
        let per = |len: usize| len / other.decisions().max(1) * decisions;
        self.raw.reserve(per(other.raw.len()));
        self.quantised.reserve(per(other.quantised.len()));
        self.totals.reserve(decisions);
        self.chosen.reserve(decisions);
        self.sums.reserve(decisions * self.n_actions);
    }

    fn push_state(&mut self, raw: &[f64], total: f64) {
        self.raw.extend_from_slice(raw);
        self.totals.push(total);
    }

    /// Decision `k` of `other` (state, reward so far and action) with the sums `sums`.
    fn push_decision_of(&mut self, other: &Record, k: usize, sums: &[Sums]) {
        self.push_state(other.raw(k), other.totals[k]);
        self.quantised.extend_from_slice(other.quantised(k));
        self.chosen.push(other.chosen[k]);
        self.sums.extend_from_slice(sums);
    }

    /// The limits of every decision (see [`Limits`]), computed on first use.
    /// O(decisions·N) once.
    fn limits(
        &self,
        bounds: &Bounds,
        q: &[f64],
        stride: usize,
        first_hit_answers: bool,
    ) -> &Limits {
        self.limits.get_or_init(|| {
            let mut rows = vec![0.0; self.decisions() * 4 * stride];
            let mut w_lo = vec![0.0; self.n_actions];
            for (k, row) in rows.chunks_exact_mut(4 * stride).enumerate() {
                let (sums, a) = (self.sums(k), self.chosen[k]);
                limit_row(sums, a, q, bounds, first_hit_answers, &mut w_lo, row);
            }
            Limits { rows, stride }
        })
    }

    /// The ids of the decisions' cache entries in `cache`, named on first use with this
    /// cache (a lookup per decision), then shared. O(decisions) once per cache.
    /// With the identity they name entries under ([`QCache::weights_by_id`]).
    fn entries(&self, cache: &mut QCache, engine: &Engine, actions: &ActionSet) -> (u64, EntryIds) {
        let mut known = self.entries.lock().expect("no panics while locked");
        let identity = cache.identity();
        if let Some((_, ids)) = known.as_ref().filter(|(of, _)| *of == identity) {
            return (identity, Arc::clone(ids));
        }
        let ids: EntryIds = (0..self.decisions())
            .map(|k| cache.entry_id(engine, actions, self.quantised(k)))
            .collect();
        // Naming may have emptied a full cache (appended rules): then the ids name nothing
        // under the new identity and every use looks its state up; they are not kept.
        if cache.identity() == identity {
            *known = Some((identity, Arc::clone(&ids)));
        }
        (identity, ids)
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

/// Per decision and action, how much weight the rules a candidate leaves out may have
/// there without changing the chosen action: `Σ_R w_ri·(d_ri + 2t_i) < t_i·w_lo_i` at
/// every action `i` is enough ([`Weights::within`]). The error analysis, with `V_i` the real value of action `i`
/// over the record's rules (stored weights and q, or the first exact hit) and `C` the
/// candidate, the record's rules without `R`:
///
/// - `V_i^C − V_i = Σ_R w_ri·(V_i − q_r) / (W_i − Σ_R w_ri)` (exact algebra), so with
///   `Wr_i = Σ_R w_ri`, `d_ri = max(hi_i − q_r, q_r − lo_i) ≥ |V_i − q_r|` and
///   `W_i ≥ w_lo_i`, `|V_i^C − V_i| ≤ δ_i = Σ_R w_ri·d_ri/(W_i − Wr_i)`: a weighted mean
///   moves by at most the removed weight's share of its distance to the removed q. An exact hit that no removed rule hits keeps
///   its value (the first hit stays the first, [C]); a removed hit is a NaN weight, which
///   no limit admits.
/// - The full simulation's `fl(Ŝ/Ŵ)` is within `ε = (2γ_n/(1 − γ_n) + u)·qmax +
///   (underflow)/W` of `V_i^C` (the sums' bounds of the module documentation, `|V| ≤ qmax`
///   for a mean with non-negative weights, one rounding of the division).
/// - With the record's brackets `[lo_i, hi_i]` of `V_i`, `G_j = lo_a − hi_j − 2ε` for the
///   chosen `a` and `G = min_j G_j`: tolerances `t_a = G/2` and `t_j = G_j − G/2` add up to
///   at most `G_j`, so `δ_i < t_i` everywhere makes `a` the strict first maximum; and
///   `δ_i < t_i ⇔ Σ_R w_ri·(d_ri + t_i) < t_i·W_i`, which the test implies; its `2t_i`
///   also keeps `Wr_i < w_lo_i/2`, so the candidate's weight sum stays above
///   [`TINY_WEIGHT`] for the underflow term of `ε`.
///
/// A decision with a non-finite or possibly overflowing sum, a weight sum that may be tiny,
/// no positive `G`, or an exact hit answered by a mean (`compat = clean`) has limits of
/// `−∞`: the box tests decide it.
#[derive(Debug)]
struct Limits {
    /// Per decision four rows of the stride's length ([`Weights::within`]): `lo_i`, `hi_i`,
    /// `2·t_i` and `t_i·w_lo_i` (rounded down); in the padding 0, 0, 0, `+∞`.
    rows: Vec<f64>,
    stride: usize,
}

impl Limits {
    fn row(&self, k: usize) -> &[f64] {
        &self.rows[k * 4 * self.stride..(k + 1) * 4 * self.stride]
    }
}

/// Below this the weight sums are not trusted to bound underflow (see [`Limits`]).
const TINY_WEIGHT: f64 = 1e-200;

/// The limits of one decision whose chosen action is `a` into `row` (four rows, see
/// [`Limits`]; `t_i·w_lo_i` left at 0 when there are none), with `w_lo` a scratch row of
/// `N`. O(N), two divisions per action.
fn limit_row(
    sums: &[Sums],
    a: usize,
    q: &[f64],
    b: &Bounds,
    first_hit_answers: bool,
    w_lo: &mut [f64],
    row: &mut [f64],
) {
    // Products and sums of the full simulation that underflow err by at most
    // `n·MIN_POSITIVE` in all, over a weight sum of at least TINY_WEIGHT.
    let eps2 = 2.0 * ((b.gamma + 2.0 * U) * b.qmax + b.tiny / TINY_WEIGHT) * SAFE;
    let n = sums.len();
    let stride = row.len() / 4;
    let (lo, rest) = row.split_at_mut(stride);
    let (hi, rest) = rest.split_at_mut(stride);
    let (t2, tw) = rest.split_at_mut(stride);
    // The brackets: outward rounded, a point for an exact hit answered by its first rule
    // (kept unless a removed rule hits: a NaN weight, never within).
    for (i, r) in sums.iter().enumerate() {
        if r.hit != NONE {
            if !first_hit_answers {
                return;
            }
            (lo[i], hi[i], w_lo[i]) = (q[r.hit], q[r.hit], f64::INFINITY);
            continue;
        }
        let Some((s_lo, s_hi, w_min, w_max)) = r.box_of(b) else {
            return;
        };
        lo[i] = (if s_lo >= 0.0 {
            s_lo / w_max
        } else {
            s_lo / w_min
        })
        .next_down();
        hi[i] = (if s_hi >= 0.0 {
            s_hi / w_min
        } else {
            s_hi / w_max
        })
        .next_up();
        w_lo[i] = w_min;
    }
    // G_j (into `t2` for now) and their least.
    let mut least = f64::INFINITY;
    let mut positive = true;
    for j in (0..n).filter(|&j| j != a) {
        t2[j] = ((lo[a] - hi[j]).next_down() - eps2).next_down();
        // NaN is not positive either (and `f64::min` would skip it).
        positive &= t2[j] > 0.0;
        least = least.min(t2[j]);
    }
    if !positive {
        t2[..n].fill(0.0);
        return;
    }
    let half = (least / 2.0).next_down();
    for i in 0..n {
        let t = if i == a {
            half
        } else {
            (t2[i] - half).next_down()
        };
        t2[i] = 2.0 * t;
        tw[i] = if w_lo[i] == f64::INFINITY {
            f64::INFINITY
        } else {
            // Rounded down.
            let c = t * w_lo[i] * (1.0 - 4.0 * U);
            if c.is_nan() {
                f64::NEG_INFINITY
            } else {
                c.next_down()
            }
        };
    }
    tw[n..].fill(f64::INFINITY);
}

impl Sums {
    /// The box `[s_lo, s_hi] × [w_lo, w_hi]` of the real sums these stand for, outward
    /// rounded; `None` when a sum is not finite, the weight sum may be below
    /// `4·`[`TINY_WEIGHT`] (a candidate within its limits keeps more than half of it), or a
    /// subset's `Σ w_r·q_r` could overflow into the fallback of docs/friq-spec.md 2.9 (every
    /// subset's weights sum to at most `w_hi`).
    fn box_of(&self, b: &Bounds) -> Option<(f64, f64, f64, f64)> {
        let (s_lo, s_hi) = ((self.s - self.es).next_down(), (self.s + self.es).next_up());
        let (w_lo, w_hi) = ((self.w - self.ew).next_down(), (self.w + self.ew).next_up());
        let finite = s_lo.is_finite() && s_hi.is_finite() && w_hi.is_finite();
        // A NaN lower end is not a weight sum either.
        if !finite || w_lo.is_nan() || w_lo < 4.0 * TINY_WEIGHT || b.qmax * w_hi >= f64::MAX / 4.0 {
            return None;
        }
        Some((s_lo, s_hi, w_lo, w_hi))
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
    out: &'b mut Record,
    /// Decisions computed in full.
    simulated: usize,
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

/// A trajectory shares its reference's record unless more than one decision in this many
/// needed the box tests only because of the rules the reference already lacked, or it
/// lacks more than [`SHARE_REMOVED`] of the record's rules: past that its own record (fresh
/// limits) is cheaper to replay against.
const SHARE_UP_TO: usize = 8;

/// The most rules a trajectory sharing a record may lack of it (every replay against it
/// adds their weights up at every decision).
const SHARE_REMOVED: usize = 16;

impl Recorder<'_, '_> {
    /// The decision at `state` as a full simulation takes it, recorded. The value returned
    /// with the action is NaN when the decision was confirmed without computing it (greedy
    /// evaluation never reads it).
    fn decide(&mut self, state: &[f64]) -> (usize, f64) {
        let Recorder {
            run,
            bounds,
            out,
            simulated,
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
                *simulated += 1;
                exact_values(&w, q, run.keep, sums, bounds, values, &mut out.sums)
            }
            Some(left_out) => {
                let key = run.generation.0;
                let (w, totals) =
                    run.cache
                        .weights_with_totals(run.engine, run.actions, state, key);
                if left_out.is_empty() {
                    *simulated += 1;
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
                    if confirmed {
                        out.sums.extend_from_slice(fresh);
                        (guess, f64::NAN)
                    } else {
                        *simulated += 1;
                        let a = step.exact(fresh, sums, values);
                        out.sums.extend_from_slice(fresh);
                        (a, values[a])
                    }
                }
            }
        };
        out.quantised.extend_from_slice(state);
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

    fn observe(&mut self, _: &Transition<'_>) -> Result<(), QOutOfRange> {
        Ok(())
    }

    fn wants_snapshots(&self) -> bool {
        true
    }

    fn before_select(&mut self, raw: &[f64], total: f64) {
        self.out.push_state(raw, total);
    }
}

/// A replay's scratch space, one per action.
struct Scratch {
    fresh: Vec<Sums>,
    corr: Vec<Corr>,
    sums: Vec<(f64, f64)>,
    values: Vec<f64>,
}

impl Scratch {
    fn new(n: usize) -> Scratch {
        Scratch {
            fresh: vec![Sums::placeholder(); n],
            corr: vec![Corr::default(); n],
            sums: vec![(0.0, 0.0); n],
            values: vec![0.0; n],
        }
    }
}

impl<'a> Run<'a> {
    fn recorder<'b>(&'b mut self, out: &'b mut Record) -> Recorder<'a, 'b> {
        let n = self.actions.len();
        let left = self.engine.len() - self.keep.len();
        let left_out = (left * CORRECT_UP_TO <= self.keep.len())
            .then(|| complement(self.keep, self.engine.len()));
        Recorder {
            bounds: Bounds::new(self.engine),
            run: self,
            out,
            simulated: 0,
            sums: vec![(0.0, 0.0); n],
            values: vec![0.0; n],
            left_out,
            reference: vec![Sums::placeholder(); n],
            fresh: vec![Sums::placeholder(); n],
            corr: vec![Corr::default(); n],
        }
    }

    /// A trajectory of the candidate from `reset(seed)` with its own record.
    fn own(
        &self,
        seed: Option<u64>,
        bits: Vec<u64>,
        record: Record,
        outcome: EpisodeOutcome,
        simulated: usize,
    ) -> Trajectory {
        Trajectory {
            generation: self.generation,
            seed,
            rules: self.keep.to_vec(),
            bits,
            outcome,
            simulated,
            record: Arc::new(record),
            removed: Vec::new(),
        }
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
        let mut out = Record::new(problem.state_dims(), self.actions.len());
        let mut recorder = self.recorder(&mut out);
        let outcome = episode::run(problem, session, &mut recorder, buffers, seed, None)?;
        let simulated = recorder.simulated;
        let bits = bitset(self.keep, self.engine.len());
        Ok(self.own(seed, bits, out, outcome, simulated))
    }

    /// The candidate's episode by replay of `reference`, recorded: bit-identical to
    /// [`Run::record`] from the start `reference` was recorded from. Per decision O(|R|·N)
    /// for the rules `R` the candidate leaves out of `reference` and O(1) for those
    /// `reference` already lacked, when its [`Limits`] decide; O(|R'|·N) for all the rules
    /// `R'` its record has and the candidate lacks when the box tests of the module
    /// documentation must; a full simulation in `session` (restored there) from the first
    /// divergence.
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
        let base = Arc::clone(&reference.record);
        // Left out now, and left out of the record in all: O(n/64 + |R'|).
        let now = difference(&reference.rules, self.keep);
        let removed = merge(&reference.removed, &now);
        let mut bits = reference.bits.clone();
        now.iter().for_each(|&r| bits[r / 64] &= !(1 << (r % 64)));
        let bounds = Bounds::new(self.engine);
        let first_hit_answers = self.cache.first_hit_answers();
        let stride = self.cache.stride();
        let limits = base.limits(&bounds, self.engine.qs(), stride, first_hit_answers);
        let (identity, ids) = base.entries(self.cache, self.engine, self.actions);
        let mut scratch = Scratch::new(self.actions.len());
        let (mut stale, mut simulated) = (0, 0);
        for k in 0..base.decisions() {
            let state = base.quantised(k);
            let recorded = base.chosen[k];
            let w = self
                .cache
                .weights_by_id(identity, ids[k], self.engine, self.actions, state);
            let q = self.engine.qs();
            if w.within(&removed, q, limits.row(k)) {
                continue;
            }
            // The rules the reference already lacked are what the limits cannot take: a
            // record of the reference's own would have decided it.
            stale += usize::from(removed.len() > now.len() && w.within(&now, q, limits.row(k)));
            let step = Step {
                w,
                q: self.engine.qs(),
                keep: self.keep,
                removed: &removed,
                bounds,
            };
            let chosen = step.decide(base.sums(k), recorded, &mut scratch, &mut simulated);
            if chosen != recorded {
                let diverged = Divergence {
                    at: k,
                    chosen,
                    sums: scratch.fresh,
                };
                return self.diverge(
                    problem, session, buffers, reference, &removed, diverged, simulated,
                );
            }
        }
        let mut replayed = Trajectory {
            generation: self.generation,
            seed: reference.seed,
            rules: self.keep.to_vec(),
            bits,
            outcome: reference.outcome,
            simulated,
            record: base,
            removed,
        };
        let decisions = replayed.record.decisions();
        if stale * SHARE_UP_TO > decisions || replayed.removed.len() > SHARE_REMOVED {
            let own = self.materialize(&replayed.record, &replayed.removed, decisions);
            replayed.record = Arc::new(own);
            replayed.removed.clear();
        }
        Ok(replayed)
    }

    /// The candidate's own record of the decisions `0..upto` of `base`, a record of its
    /// rules and `removed`: the same states and actions, the sums without `removed`.
    /// O(upto·min(|removed|, |keep|)·N).
    fn materialize(&mut self, base: &Record, removed: &[usize], upto: usize) -> Record {
        let mut out = Record::new(base.dims, base.n_actions);
        out.reserve(base, upto + 1);
        let (identity, ids) = base.entries(self.cache, self.engine, self.actions);
        let bounds = Bounds::new(self.engine);
        let mut scratch = Scratch::new(self.actions.len());
        let correct = removed.len() <= self.keep.len();
        for k in 0..upto {
            let state = base.quantised(k);
            let w = self
                .cache
                .weights_by_id(identity, ids[k], self.engine, self.actions, state);
            let step = Step {
                w,
                q: self.engine.qs(),
                keep: self.keep,
                removed,
                bounds,
            };
            if correct {
                step.corrections(&mut scratch.corr);
                step.fresh_sums(base.sums(k), &scratch.corr, &mut scratch.fresh);
            } else {
                step.exact(&mut scratch.fresh, &mut scratch.sums, &mut scratch.values);
            }
            out.push_decision_of(base, k, &scratch.fresh);
        }
        out
    }

    /// The candidate's trajectory when its action at `diverged.at` differs from the one
    /// `reference` recorded: its own record, the decisions before materialized, the rest
    /// simulated from the restored state.
    #[allow(clippy::too_many_arguments)]
    fn diverge(
        &mut self,
        problem: &Problem,
        session: &mut dyn Session,
        buffers: &mut Buffers,
        reference: &Trajectory,
        removed: &[usize],
        diverged: Divergence,
        simulated: usize,
    ) -> Result<Trajectory, Failure> {
        let k = diverged.at;
        let base = Arc::clone(&reference.record);
        let mut out = self.materialize(&base, removed, k);
        out.push_state(base.raw(k), base.totals[k]);
        out.quantised.extend_from_slice(base.quantised(k));
        out.chosen.push(diverged.chosen);
        out.sums.extend_from_slice(&diverged.sums);
        let (outcome, more) = if k < reference.outcome.steps {
            let at = Resume {
                raw: base.raw(k),
                quantised: base.quantised(k),
                steps: k,
                total: base.totals[k],
                action: diverged.chosen,
            };
            let mut recorder = self.recorder(&mut out);
            let outcome = episode::resume(problem, session, &mut recorder, buffers, at)?;
            (outcome, recorder.simulated)
        } else {
            // The last decision never acts: the episode ended before it.
            (reference.outcome, 0)
        };
        let bits = bitset(self.keep, self.engine.len());
        Ok(self.own(reference.seed, bits, out, outcome, simulated + more))
    }
}

/// Where a replay's action changed: the decision, the candidate's action and sums there.
struct Divergence {
    at: usize,
    chosen: usize,
    sums: Vec<Sums>,
}

/// `a ∪ b`, both strictly increasing and disjoint. O(|a| + |b|).
fn merge(a: &[usize], b: &[usize]) -> Vec<usize> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        if a[i] < b[j] {
            out.push(a[i]);
            i += 1;
        } else {
            out.push(b[j]);
            j += 1;
        }
    }
    out.extend_from_slice(&a[i..]);
    out.extend_from_slice(&b[j..]);
    out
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
            let (v, sums) = self.value_at(&reference[i], cw[i], i);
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

    /// Action `i`'s value under the candidate as far as the reference's sums `r` and the
    /// removed rules' correction `c` tell it, and the candidate's sums. O(1), O(|keep|) when
    /// a hit must be recomputed.
    fn value_at(&self, r: &Sums, c: Corr, i: usize) -> (Value, Sums) {
        if r.hit == NONE {
            self.corrected(r, c)
        } else if self.w.first_hit_answers() && self.removed.binary_search(&r.hit).is_err() {
            // Only the first hit answers ([C]) and it is kept: still the first of `C'`.
            (Value::Exact(self.q[r.hit]), *r)
        } else {
            self.exact_action(i)
        }
    }

    /// The candidate's sums of every action from the reference's, given the removed rules'
    /// [`Step::corrections`]. O(N), O(|keep|) per hit to recompute.
    fn fresh_sums(&self, reference: &[Sums], cw: &[Corr], fresh: &mut [Sums]) {
        for (i, (r, f)) in reference.iter().zip(fresh.iter_mut()).enumerate() {
            *f = self.value_at(r, cw[i], i).1;
        }
    }

    /// The candidate's greedy action where the reference chose `recorded`, its sums in
    /// `scratch.fresh`: by the box tests when they decide, else computed in full (counted in
    /// `simulated`). O(|R|·N), O(|keep|·N) in full.
    fn decide(
        &self,
        reference: &[Sums],
        recorded: usize,
        scratch: &mut Scratch,
        simulated: &mut usize,
    ) -> usize {
        self.corrections(&mut scratch.corr);
        if self.certainly(reference, recorded, &mut scratch.fresh, &scratch.corr) {
            recorded
        } else {
            *simulated += 1;
            self.exact(&mut scratch.fresh, &mut scratch.sums, &mut scratch.values)
        }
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

    /// The sums without the removed rules, and the box of the full simulation's sums. The
    /// box's ends are rounded to nearest, not outward: the doubled `γ_n·qmax·W'` of its
    /// half-widths is at least `n·u·|s|`, far more than those two roundings.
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
            reference = replay_is_full_simulation(&mut ev, &problem, &keep, &reference)?;
        }
        Ok(())
    }

    /// The replay of `keep` against `reference`: the full simulation's outcome, the actions
    /// of a fresh recording, the candidate's rules. Returns the replayed trajectory.
    fn replay_is_full_simulation(
        ev: &mut Evaluator,
        problem: &Problem,
        keep: &[usize],
        reference: &Trajectory,
    ) -> Result<Trajectory, TestCaseError> {
        let mut active = vec![false; ev.engine().len()];
        keep.iter().for_each(|&r| active[r] = true);
        let full = ev.run_subset(problem, &active).unwrap();
        let fresh = ev.run_recorded(problem, 0, keep, None).unwrap().1.unwrap();
        let (outcome, replayed) = ev.run_recorded(problem, 0, keep, Some(reference)).unwrap();
        let replayed = replayed.unwrap();
        prop_assert_eq!(outcome.steps, full.steps);
        prop_assert_eq!(outcome.reward.to_bits(), full.reward.to_bits());
        prop_assert_eq!(outcome.success, full.success);
        prop_assert_eq!(fresh.outcome(), full);
        prop_assert_eq!(replayed.actions(), fresh.actions());
        prop_assert_eq!(replayed.rules(), keep);
        Ok(replayed)
    }

    /// Replay along a chain of single removals, as MIN_Q makes them: each candidate is the
    /// last one without the rule `picks` names, replayed against the last trajectory whose
    /// actions it kept (so against records it shares, [`SHARE_REMOVED`] deep) and checked
    /// against a full simulation. Returns how many replayed trajectories shared a record.
    fn check_removals(rb: &RuleBase, picks: &[usize]) -> Result<usize, TestCaseError> {
        let problem = Problem::new(rb).unwrap();
        let mut ev = Evaluator::new(&problem, rb, Backend::Cached).unwrap();
        let all: Vec<usize> = (0..rb.rules.len()).collect();
        let mut reference = ev.run_recorded(&problem, 0, &all, None).unwrap().1.unwrap();
        let mut shared = 0;
        for &pick in picks {
            let gone = reference.rules()[pick % reference.rules().len()];
            let keep: Vec<usize> = reference
                .rules()
                .iter()
                .copied()
                .filter(|&r| r != gone)
                .collect();
            if keep.len() < 2 {
                break;
            }
            let before = reference.outcome();
            let replayed = replay_is_full_simulation(&mut ev, &problem, &keep, &reference)?;
            shared += usize::from(!replayed.removed.is_empty());
            // MIN_Q goes on from an accepted candidate: here, one that kept the episode.
            if replayed.outcome() == before {
                reference = replayed;
            }
        }
        Ok(shared)
    }

    #[test]
    fn single_removals_share_records_and_equal_full_simulation() {
        // The learned cart-pole rule-base, MIN_Q's order of a kind: most removals keep
        // the episode, so most replays share a record.
        let picks: Vec<usize> = (0..60).map(|i| i * 37 + 5).collect();
        let shared = check_removals(learned(), &picks).unwrap();
        assert!(shared > 20, "{shared} of 60 replays shared a record");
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

        /// Replay along single removals, where replayed trajectories share records and
        /// the limits decide most decisions.
        #[test]
        fn single_removal_replay_equals_full_simulation(
            rb in rulebase(),
            picks in proptest::collection::vec(any::<usize>(), 1..40),
        ) {
            check_removals(&rb, &picks)?;
        }

        /// The same in `compat = clean`, with exact hits answered by the mean and q near 1e308.
        #[test]
        fn clean_single_removal_replay_equals_full_simulation(
            rb in clean_rulebase(),
            picks in proptest::collection::vec(any::<usize>(), 1..40),
        ) {
            check_removals(&rb, &picks)?;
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
