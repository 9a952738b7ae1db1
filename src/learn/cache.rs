//! The Shepard-weight cache: FIVE answers at quantised states without recomputing distances
//! or powers (docs/friq-spec.md 2.9, 8).
//!
//! Observations are quantised onto a finite grid and rules only move when they are appended,
//! so for every snapped state seen (the key: the universe indices of the state coordinates,
//! docs/friq-spec.md 2.6) the cache keeps the unnormalised weight `w_r = 1/|d_r|^P` of every rule
//! at every action, plus the first exactly hitting rule per action. A query is then a dot
//! product over the rules in rule-base order:
//!
//! - exact hit: q of the first hitting rule, as [\[C\]](crate::five::ExactHit::First), in
//!   `compat = reference`; the mean of the hitting rules in `compat = clean`
//!   ([`QCache::with_exact_hit`]);
//! - otherwise `Σ w_r·q_r / Σ w_r`, both sums accumulated in rule-base order from 0.0,
//!   NaN when `Σ w_r == 0`.
//!
//! That is the same sequence of floating-point operations as [`Engine::infer`], so the
//! answers are bit-identical. Appending a rule extends an entry lazily on its next use: the
//! new weights go at the end, which is exactly where a full recomputation would add them, and
//! the new rule becomes the entry's hit only if no earlier rule hits. Zero distances are
//! stored as NaN weights, so a query over a subset of the rules (reduction) can find its
//! first hit among the rules it keeps.
//!
//! The cache needs every dimension in cumulative VE mode (no infinite steepness), where all
//! distances are non-negative and a weight depends on its rule and the point only;
//! [`QCache::supports`] says whether an engine qualifies. The unquantised start state of
//! the reference (Q6) is simply another key: FIVE only sees snapped coordinates.
//!
//! Weights are stored rule-major (`w[r·S + i]` for action `i`, the stride `S` being `N`
//! rounded up to a block of 8 actions, padded with zeros), so that the answers for a
//! block of actions accumulate side by side in registers: independent sums, each still in
//! rule order, which the compiler vectorises without reordering any sum.

use std::collections::HashMap;

use crate::five::{ActionSet, Engine, ExactHit, SnappedPoint, VeMode, Workspace};

use super::hasher::BuildKeyHasher;

/// No exact hit.
const NONE: usize = usize::MAX;

/// Actions accumulated together; the weight rows are padded to a multiple of this.
const LANES: usize = 8;

/// Which rules of the engine a query uses.
#[derive(Debug, Clone, Copy)]
pub enum Rules<'a> {
    /// All rules of the engine.
    All,
    /// These rule indices, strictly increasing (a rule-base with the others removed).
    Subset(&'a [usize]),
    /// These rule indices in this order, repeats allowed: the rule-base made of those rules
    /// in that order (a reduction's reordered or extended candidate). O(|rules|) to find a
    /// first hit, where `Subset` skips to it.
    Ordered(&'a [usize]),
}

/// One snapped state: weights of the rules `0..covered` at every action.
#[derive(Debug, Clone)]
struct Entry {
    /// An observation with this key; any other gives the same snapped point.
    state: Box<[f64]>,
    covered: usize,
    /// `w[r·S + i]`: weight of rule `r` at `(state, A[i])`; NaN for a zero distance, 0 in
    /// the padding.
    w: Vec<f64>,
    /// First rule at distance 0 per action, or [`NONE`].
    hit: Vec<usize>,
    /// Last rule at distance 0 per action, or [`NONE`]: an exact hit's mean only needs the
    /// rules from `hit` to `last`.
    last: Vec<usize>,
    /// `(Σ w_r·q_r, Σ w_r)` over all `covered` rules per action, for the q of
    /// `totals_of.0` and `totals_of.1` rules (see [`QCache::weights_with_totals`]).
    totals: Vec<(f64, f64)>,
    totals_of: Option<(u64, usize)>,
}

/// Cached FIVE answers per snapped state (see the module documentation).
#[derive(Debug, Clone)]
pub struct QCache {
    /// Which entries the ids of [`QCache::entry_id`] name: new for every cache, copy and
    /// [`QCache::clear`].
    identity: Identity,
    n_actions: usize,
    stride: usize,
    /// Looked up, never iterated: a fixed hash changes no result (`learn::hasher`).
    index: HashMap<Box<[usize]>, usize, BuildKeyHasher>,
    entries: Vec<Entry>,
    x: Vec<f64>,
    point: SnappedPoint,
    ws: Workspace,
    values: Vec<f64>,
    /// The two entries created or found through the index last, newest first: the learner
    /// asks about `sq2` when selecting and about the same state as `sq` in the next update.
    recent: [usize; 2],
    /// The memory limit and what a full cache uses (boxed: the learner keeps a `QCache`
    /// inline next to the small uncached source).
    budget: Box<Budget>,
    /// The answer at an exact hit (docs/friq-spec.md 2.9, Q9).
    policy: ExactHit,
}

/// The identity of one set of cache entries (see [`QCache::entry_id`]). A copy of a cache is
/// another set: its entries may grow apart.
#[derive(Debug)]
struct Identity(u64);

impl Identity {
    fn fresh() -> Identity {
        use std::sync::atomic::{AtomicU64, Ordering};
        static NEXT: AtomicU64 = AtomicU64::new(0);
        Identity(NEXT.fetch_add(1, Ordering::Relaxed))
    }
}

impl Clone for Identity {
    fn clone(&self) -> Identity {
        Identity::fresh()
    }
}

/// The memory limit of a [`QCache`] and the scratch entry of a full one.
#[derive(Debug, Clone)]
struct Budget {
    /// The entry of a new state when the cache is full ([`SCRATCH`]).
    scratch: Entry,
    /// Bytes the entries take (estimated: weights, hits, states, keys).
    used: usize,
    /// The most bytes the entries may take.
    limit: usize,
}

/// The default memory limit of a [`QCache`]: 512 MiB.
pub const DEFAULT_LIMIT: usize = 512 << 20;

/// The id of the scratch entry.
const SCRATCH: usize = usize::MAX - 1;

impl QCache {
    /// Whether the cache reproduces `engine` exactly: every dimension in cumulative VE mode.
    pub fn supports(engine: &Engine) -> bool {
        engine.envs().iter().all(|e| e.mode() == VeMode::Cumulative)
    }

    /// An empty cache for queries on `engine` with `actions`.
    ///
    /// # Panics
    /// If [`QCache::supports`] is false.
    pub fn new(engine: &Engine, actions: &ActionSet) -> QCache {
        QCache::with_limit(engine, actions, DEFAULT_LIMIT)
    }

    /// An empty cache whose entries take at most about `limit` bytes. A full cache answers
    /// new states without keeping them and starts over when appended rules would make it
    /// grow; answers are the same bits at any limit, only slower when it is small.
    ///
    /// # Panics
    /// If [`QCache::supports`] is false.
    pub fn with_limit(engine: &Engine, actions: &ActionSet, limit: usize) -> QCache {
        assert!(
            QCache::supports(engine),
            "the weight cache needs cumulative vague environments"
        );
        let n_actions = actions.len();
        QCache {
            identity: Identity::fresh(),
            n_actions,
            stride: n_actions.div_ceil(LANES) * LANES,
            index: HashMap::default(),
            entries: Vec::new(),
            x: vec![0.0; engine.dims()],
            point: SnappedPoint::new(),
            ws: engine.workspace(),
            values: vec![0.0; n_actions],
            recent: [NONE; 2],
            budget: Box::new(Budget {
                scratch: Entry {
                    state: Box::new([]),
                    covered: 0,
                    w: Vec::new(),
                    hit: Vec::new(),
                    last: Vec::new(),
                    totals: Vec::new(),
                    totals_of: None,
                },
                used: 0,
                limit,
            }),
            policy: ExactHit::First,
        }
    }

    /// The same cache holding at most about `limit` bytes (see [`QCache::with_limit`]); for
    /// an empty cache.
    pub fn limited(mut self, limit: usize) -> QCache {
        self.budget.limit = limit;
        self
    }

    /// Answer exact hits by `policy` instead of the first hitting rule: `compat = clean` uses
    /// the mean of the hitting rules (docs/friq-spec.md 2.9, Q9), bit-identical to
    /// [`Engine::infer`] with the same policy.
    pub fn with_exact_hit(mut self, policy: ExactHit) -> QCache {
        self.policy = policy;
        self
    }

    /// Forget everything (after antecedents changed other than by appending).
    pub fn clear(&mut self) {
        self.identity = Identity::fresh();
        self.index.clear();
        self.entries.clear();
        self.recent = [NONE; 2];
        self.budget.used = 0;
    }

    /// Forget the weights of the rules from `len` on (the engine's rules from there were
    /// replaced): every entry keeps those of the rules before, which have not moved, and
    /// takes the new ones lazily on its next use, as after an append. O(entries·N).
    pub fn truncate(&mut self, len: usize) {
        self.identity = Identity::fresh();
        let stride = self.stride;
        let mut freed = 0;
        for e in &mut self.entries {
            freed += cut(e, len, stride);
        }
        cut(&mut self.budget.scratch, len, stride);
        self.budget.used = self.budget.used.saturating_sub(freed);
    }

    /// Lay every entry out anew for an engine whose rules from `keep` on were replaced (a
    /// merge of parallel agents, docs/friq-spec.md 9): `rows[k − keep]` says where the weights
    /// of the new rule `k` are, in this cache's old layout ([`Row::Own`]) or in another
    /// cache of an engine with the same universes and actions ([`Row::Other`]). An entry
    /// takes the leading rows it finds, within the memory limit, and extends the rest lazily:
    /// the same bits either way, since a weight depends only on the snapped state and the
    /// rule. O(entries·rows·N), no powers.
    pub(crate) fn relayout(&mut self, keep: usize, rows: &[Row<'_>]) {
        self.identity = Identity::fresh();
        let stride = self.stride;
        let mut tail = Vec::new();
        cut(&mut self.budget.scratch, keep, stride);
        let runs: Vec<(Row<'_>, usize)> = runs(rows).collect();
        // Entries are independent: the order of the index does not matter.
        for (key, &id) in &self.index {
            let e = &mut self.entries[id];
            tail.clear();
            tail.extend_from_slice(e.w.get(keep * stride..).unwrap_or_default());
            let old = e.covered;
            self.budget.used = self.budget.used.saturating_sub(cut(e, keep, stride));
            if e.covered < keep {
                continue;
            }
            // A run of rows from one place is found once and copied at once.
            for &(first, len) in &runs {
                let w = match first {
                    Row::Own(r) if (keep..old).contains(&r) => {
                        &tail[(r - keep) * stride..(old.min(r + len) - keep) * stride]
                    }
                    Row::Own(_) => break,
                    Row::Other(cache, r) => match cache.rows(key, r, len) {
                        Some(w) => w,
                        None => break,
                    },
                };
                if push_rows(e, w, stride, &mut self.budget) < len {
                    break;
                }
            }
        }
    }

    /// Entries for the states `donor` has and this cache has not, with the leading rows of
    /// `rows` (`rows[k]` for rule `k`; [`Row::Own`] is not known for a state this cache has
    /// not met), within the memory limit (see [`QCache::relayout`]). O(new entries·rows·N).
    pub(crate) fn adopt(&mut self, donor: &QCache, rows: &[Row<'_>]) {
        let runs: Vec<(Row<'_>, usize)> = runs(rows).collect();
        for (key, &at) in &donor.index {
            if self.index.contains_key(key) {
                continue;
            }
            let state = &donor.entries[at].state;
            let cost = self.cost(0, state.len());
            if self.budget.used + cost + self.stride * 8 > self.budget.limit {
                continue;
            }
            self.budget.used += cost;
            let mut e = Entry {
                state: state.clone(),
                covered: 0,
                w: Vec::new(),
                hit: vec![NONE; self.n_actions],
                last: vec![NONE; self.n_actions],
                totals: Vec::new(),
                totals_of: None,
            };
            for &(first, len) in &runs {
                let Row::Other(cache, r) = first else { break };
                match cache.rows(key, r, len) {
                    Some(w) if push_rows(&mut e, w, self.stride, &mut self.budget) == len => {}
                    _ => break,
                }
            }
            self.index.insert(key.clone(), self.entries.len());
            self.entries.push(e);
        }
    }

    /// The weights of the rules `r..r + len` at the state of `key`, row after row, as many
    /// of them as this cache has (`None`: not even rule `r`'s).
    fn rows(&self, key: &[usize], r: usize, len: usize) -> Option<&[f64]> {
        let e = &self.entries[*self.index.get(key)?];
        (r < e.covered).then(|| &e.w[r * self.stride..e.covered.min(r + len) * self.stride])
    }

    /// Bytes the entries take (an estimate: weights, hits, states and keys).
    pub fn memory(&self) -> usize {
        self.budget.used
    }

    /// Number of snapped states cached.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether nothing is cached.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// `Q(state, A[i])` for every action, bit-identical to [`Engine::infer`] on the rule-base
    /// made of `rules`. O(|rules|·N) once the state's entry is warm; a new state or appended
    /// rules cost `N` distance passes and one power per new (rule, action).
    pub fn action_values(
        &mut self,
        engine: &Engine,
        actions: &ActionSet,
        state: &[f64],
        rules: Rules<'_>,
    ) -> &[f64] {
        let id = self.entry(engine, actions, state);
        let (n, stride) = (self.n_actions, self.stride);
        let e = if id == SCRATCH {
            &self.budget.scratch
        } else {
            &self.entries[id]
        };
        let q = engine.qs();
        for block in (0..n).step_by(LANES) {
            let (acc, sum) = match rules {
                Rules::All => accumulate(e, q, stride, block, 0..engine.len()),
                Rules::Subset(list) | Rules::Ordered(list) => {
                    accumulate(e, q, stride, block, list.iter().copied())
                }
            };
            for (lane, i) in (block..n.min(block + LANES)).enumerate() {
                // Only a hit's NaN weight makes the sum NaN (weights are otherwise
                // non-negative numbers, padding 0), so a number means no rule of `rules`
                // hits: this skips first_hit's O(|rules|) search for an `Ordered` list
                // whenever the engine has a hit that `rules` leaves out. Same answers.
                let hit = if sum[lane].is_nan() {
                    first_hit(e, stride, i, rules)
                } else {
                    None
                };
                self.values[i] = match hit {
                    Some(h) => exact_value(e, q, (stride, i), rules, h, self.policy),
                    None => shepard_or(acc[lane], sum[lane], || {
                        rescaled(e, q, stride, i, rules, sum[lane])
                    }),
                };
            }
        }
        &self.values
    }

    /// `Q(state, A[action])` over all rules, bit-identical to [`Engine::infer`]. O(len).
    pub fn value(
        &mut self,
        engine: &Engine,
        actions: &ActionSet,
        state: &[f64],
        action: usize,
    ) -> f64 {
        let id = self.entry(engine, actions, state);
        let e = self.get(id);
        let q = engine.qs();
        match first_hit(e, self.stride, action, Rules::All) {
            Some(h) => exact_value(e, q, (self.stride, action), Rules::All, h, self.policy),
            None => {
                let (mut vagc, mut ws) = (0.0, 0.0);
                for (w, &qr) in column(e, self.stride, action).zip(q) {
                    vagc += w * qr;
                    ws += w;
                }
                shepard_or(vagc, ws, || {
                    rescaled(e, q, self.stride, action, Rules::All, ws)
                })
            }
        }
    }

    /// The normalised weights at `(state, A[action])` over all rules (docs/friq-spec.md 2.10),
    /// bit-identical to [`Engine::normalized_weights`]: the first exact hit with 1 at every
    /// hitting rule and 0 elsewhere in `out`, or `None` with `w_r / Σw` in `out`. O(len).
    pub fn normalized_weights(
        &mut self,
        engine: &Engine,
        actions: &ActionSet,
        state: &[f64],
        action: usize,
        out: &mut Vec<f64>,
    ) -> Option<usize> {
        let id = self.entry(engine, actions, state);
        let e = self.get(id);
        let stride = self.stride;
        let hit = first_hit(e, stride, action, Rules::All);
        out.clear();
        match hit {
            // As the engine: 1 at every hitting rule (NaN weight, distance 0), 0 elsewhere.
            Some(_) => {
                out.extend(column(e, stride, action).map(|w| if w.is_nan() { 1.0 } else { 0.0 }))
            }
            None => {
                let ws = column(e, stride, action).fold(0.0, |s, w| s + w);
                out.extend(column(e, stride, action).map(|w| w / ws));
            }
        }
        hit
    }

    /// The weights of every rule at `state` (the entry, created or extended to all rules of
    /// `engine`), for replaying a recorded episode without its dot products
    /// ([`replay`](super::replay)).
    pub(crate) fn weights(
        &mut self,
        engine: &Engine,
        actions: &ActionSet,
        state: &[f64],
    ) -> Weights<'_> {
        let id = self.entry(engine, actions, state);
        Weights {
            entry: self.get(id),
            stride: self.stride,
            n_actions: self.n_actions,
            policy: self.policy,
        }
    }

    /// Whether an exact hit is answered by the first hitting rule alone
    /// ([`ExactHit::First`], `compat = reference`).
    pub(crate) fn first_hit_answers(&self) -> bool {
        self.policy == ExactHit::First
    }

    /// The length of an entry's row of weights per rule: the actions, padded to a block.
    pub(crate) fn stride(&self) -> usize {
        self.stride
    }

    /// The identity of this cache's entries: an id of [`QCache::entry_id`] names the same
    /// state for as long as the identity stays.
    pub(crate) fn identity(&self) -> u64 {
        self.identity.0
    }

    /// The id of `state`'s entry, created or extended to all rules of `engine`, or `None`
    /// when the cache is full and the state is not kept. O(m) to find, as a query.
    pub(crate) fn entry_id(
        &mut self,
        engine: &Engine,
        actions: &ActionSet,
        state: &[f64],
    ) -> Option<u32> {
        let id = self.entry(engine, actions, state);
        (id != SCRATCH).then(|| u32::try_from(id).ok()).flatten()
    }

    /// [`QCache::weights`] of the entry `id` named while the cache had `identity`, without
    /// looking `state` up: O(1) when the id still names it with every rule of `engine`,
    /// else the lookup of [`QCache::weights`].
    pub(crate) fn weights_by_id(
        &mut self,
        identity: u64,
        id: Option<u32>,
        engine: &Engine,
        actions: &ActionSet,
        state: &[f64],
    ) -> Weights<'_> {
        let known = id.map(|id| id as usize).filter(|&id| {
            identity == self.identity.0
                && self
                    .entries
                    .get(id)
                    .is_some_and(|e| e.covered == engine.len())
        });
        let Some(id) = known else {
            return self.weights(engine, actions, state);
        };
        // The id names the entry of `state`'s snapped key, as the lookup would (an entry keeps
        // the first observation with its key, which may differ from `state` in its bits).
        Weights {
            entry: &self.entries[id],
            stride: self.stride,
            n_actions: self.n_actions,
            policy: self.policy,
        }
    }

    /// [`QCache::weights`] with the sums `(Σ w_r·q_r, Σ w_r)` of every action over all rules
    /// of `engine`, accumulated as [`QCache::action_values`] does with [`Rules::All`] (so the
    /// same bits). They are kept in the entry for the consequents named `q_key` (the caller's
    /// identity of the current q: a change of q must come with a new key); O(len·N) when
    /// they are not known yet, O(1) after.
    pub(crate) fn weights_with_totals(
        &mut self,
        engine: &Engine,
        actions: &ActionSet,
        state: &[f64],
        q_key: u64,
    ) -> (Weights<'_>, &[(f64, f64)]) {
        let id = self.entry(engine, actions, state);
        let (n, stride, len) = (self.n_actions, self.stride, engine.len());
        let e = if id == SCRATCH {
            &mut self.budget.scratch
        } else {
            &mut self.entries[id]
        };
        if e.totals_of != Some((q_key, len)) {
            e.totals.resize(n, (0.0, 0.0));
            let q = engine.qs();
            for block in (0..n).step_by(LANES) {
                let (acc, sum) = accumulate(e, q, stride, block, 0..len);
                for (lane, i) in (block..n.min(block + LANES)).enumerate() {
                    e.totals[i] = (acc[lane], sum[lane]);
                }
            }
            e.totals_of = Some((q_key, len));
        }
        let e: &Entry = e;
        let w = Weights {
            entry: e,
            stride,
            n_actions: n,
            policy: self.policy,
        };
        (w, &e.totals)
    }

    /// The entry of `state`, created or extended to all rules of `engine`. O(m) to find.
    ///
    /// When keeping it would pass the memory limit: a new state goes to the scratch entry
    /// (computed for this query, kept only until the next new state); an entry that must grow
    /// for appended rules empties the cache first (every entry would grow alike).
    fn entry(&mut self, engine: &Engine, actions: &ActionSet, state: &[f64]) -> usize {
        let recent = self.recent.into_iter().find(|&id| {
            id != NONE
                && self.entries[id]
                    .state
                    .iter()
                    .zip(state)
                    .all(|(a, b)| a.to_bits() == b.to_bits())
        });
        let mut id = recent.unwrap_or_else(|| self.find_or_insert(engine, actions, state));
        let (covered, len) = (self.get(id).covered, engine.len());
        if id != SCRATCH
            && covered > 0
            && covered < len
            && self.budget.used + (len - covered) * self.stride * 8 > self.budget.limit
        {
            self.clear();
            id = self.find_or_insert(engine, actions, state);
        }
        if self.get(id).covered < engine.len() {
            self.extend(engine, actions, id);
        }
        id
    }

    /// The entry with this id (or the scratch entry).
    fn get(&self, id: usize) -> &Entry {
        if id == SCRATCH {
            &self.budget.scratch
        } else {
            &self.entries[id]
        }
    }

    /// Bytes an entry over `rules` rules takes, key, first and last hits, totals and index
    /// included.
    fn cost(&self, rules: usize, dims: usize) -> usize {
        (rules * self.stride + 4 * self.n_actions + 2 * dims) * 8 + 64
    }

    /// The entry of `state`'s snapped key, created empty when new (the scratch entry when a
    /// new entry would pass the memory limit).
    fn find_or_insert(&mut self, engine: &Engine, actions: &ActionSet, state: &[f64]) -> usize {
        let ns = state.len();
        self.x[..ns].copy_from_slice(state);
        self.x[ns] = actions.values()[0];
        engine
            .snap_into(&self.x, &mut self.point)
            .expect("the state has the engine's state dimensions");
        let key = &self.point.indices()[..ns];
        if let Some(&id) = self.index.get(key) {
            self.recent = [id, self.recent[0]];
            return id;
        }
        let fresh = Entry {
            state: state.into(),
            covered: 0,
            w: Vec::new(),
            hit: vec![NONE; self.n_actions],
            last: vec![NONE; self.n_actions],
            totals: Vec::new(),
            totals_of: None,
        };
        let cost = self.cost(engine.len(), ns);
        if self.budget.used + cost > self.budget.limit {
            self.budget.scratch = fresh;
            return SCRATCH;
        }
        self.budget.used += cost;
        let id = self.entries.len();
        self.index.insert(key.into(), id);
        self.entries.push(fresh);
        self.recent = [id, self.recent[0]];
        id
    }

    /// Weights of the rules `covered..len` of entry `id`, appended in rule order: a new entry
    /// takes all distances of a point at once, an old one only those of the new rules.
    /// O((len − covered)·(m + N)) distance work and N·(len − covered) powers.
    fn extend(&mut self, engine: &Engine, actions: &ActionSet, id: usize) {
        let stride = self.stride;
        let e = if id == SCRATCH {
            &mut self.budget.scratch
        } else {
            &mut self.entries[id]
        };
        let (from, len) = (e.covered, engine.len());
        if id != SCRATCH && from > 0 {
            self.budget.used += (len - from) * stride * 8;
        }
        e.w.resize(len * stride, 0.0);
        let (power, hit, last) = (engine.power(), &mut e.hit, &mut e.last);
        let w = &mut e.w[from * stride..];
        // Rule by rule, every action of a rule side by side: the state is snapped once, each
        // rule's state terms are summed once (the same distances as a full point's), and the
        // powers of a row are taken in vector registers.
        let each = |r: usize, d: &[f64]| {
            let row = &mut w[(r - from) * stride..][..d.len()];
            // docs/friq-spec.md 2.9: w = 1/|d|^P with the correctly rounded pow. Distances are
            // never negative in cumulative mode.
            crate::five::power::reciprocal_powers(d, power, row);
            for (i, (w, &d)) in row.iter_mut().zip(d).enumerate() {
                if d == 0.0 {
                    // Rules come in order: the first hit of an action is the first one set.
                    if hit[i] == NONE {
                        hit[i] = r;
                    }
                    last[i] = r;
                    *w = f64::NAN;
                }
            }
        };
        engine
            .action_distances(&e.state, actions, from..len, &mut self.ws, each)
            .expect("a state of the engine's state dimensions");
        e.covered = len;
    }
}

/// Where the weights of a rule are found when a cache is laid out anew
/// ([`QCache::relayout`], [`QCache::adopt`]).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Row<'a> {
    /// Row `r` of the cache itself, before the new layout.
    Own(usize),
    /// Row `r` of another cache.
    Other(&'a QCache, usize),
}

impl Row<'_> {
    /// Whether this is the row `n` places after `first`, from the same place.
    fn follows(&self, first: Row<'_>, n: usize) -> bool {
        match (*self, first) {
            (Row::Own(r), Row::Own(f)) => r == f + n,
            (Row::Other(c, r), Row::Other(d, f)) => std::ptr::eq(c, d) && r == f + n,
            _ => false,
        }
    }
}

/// Cut entry `e` back to the first `len` rules; returns the bytes freed.
fn cut(e: &mut Entry, len: usize, stride: usize) -> usize {
    if e.covered <= len {
        return 0;
    }
    let freed = (e.covered - len) * stride * 8;
    e.covered = len;
    e.w.truncate(len * stride);
    // The first hit of an action is the smallest hitting index: at or past `len`, no kept
    // rule hits.
    e.hit
        .iter_mut()
        .filter(|h| **h >= len)
        .for_each(|h| *h = NONE);
    for (action, last) in e.last.iter_mut().enumerate() {
        if *last >= len && *last != NONE {
            *last = last_hit(&e.w, stride, action, e.hit[action]);
        }
    }
    e.totals_of = None;
    freed
}

/// The last rule at distance 0 at `action` among the rows of `w`, searched back to `first`,
/// the first one ([`NONE`]: none).
fn last_hit(w: &[f64], stride: usize, action: usize, first: usize) -> usize {
    if first == NONE {
        return NONE;
    }
    (first..w.len() / stride)
        .rev()
        .find(|&r| w[r * stride + action].is_nan())
        .unwrap_or(first)
}

/// Append the weights `w` of the next rules, rows of `stride`, to entry `e`, as many as
/// the budget has room for; returns how many. O(|w|).
fn push_rows(e: &mut Entry, w: &[f64], stride: usize, budget: &mut Budget) -> usize {
    let room = budget.limit.saturating_sub(budget.used) / (stride * 8);
    let n = (w.len() / stride).min(room);
    if n == 0 {
        return 0;
    }
    let w = &w[..n * stride];
    for (r, row) in (e.covered..).zip(w.chunks_exact(stride)) {
        for ((h, last), x) in e.hit.iter_mut().zip(&mut e.last).zip(row) {
            if x.is_nan() {
                if *h == NONE {
                    *h = r;
                }
                *last = r;
            }
        }
    }
    e.w.extend_from_slice(w);
    e.covered += n;
    e.totals_of = None;
    budget.used += w.len() * 8;
    n
}

/// `rows` in runs: the first row of each run of consecutive rows from one place, and the
/// run's length.
fn runs<'r, 'a>(rows: &'r [Row<'a>]) -> impl Iterator<Item = (Row<'a>, usize)> + 'r {
    let mut at = 0;
    std::iter::from_fn(move || {
        let first = *rows.get(at)?;
        let len = 1
            + (rows[at + 1..].iter().zip(1..))
                .take_while(|&(row, n)| row.follows(first, n))
                .count();
        at += len;
        Some((first, len))
    })
}

/// The weights of all rules at one snapped state, read-only (see [`QCache::weights`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Weights<'a> {
    entry: &'a Entry,
    stride: usize,
    n_actions: usize,
    policy: ExactHit,
}

impl Weights<'_> {
    /// `w_r` at `A[action]`: NaN for an exact hit (distance 0).
    #[inline]
    pub(crate) fn at(&self, rule: usize, action: usize) -> f64 {
        self.entry.w[rule * self.stride + action]
    }

    /// Whether `Σ_r w_ri·(max(hi_i − q_r, q_r − lo_i) + t2_i) < tw_i` over `rules` (at most
    /// a few) at every action `i`, `limits` being the four rows `lo`, `hi`, `t2`, `tw` of
    /// the stride's length ([`replay`](super::replay)'s limits; the padding's weights are
    /// 0): each sum rounded up by its operations first (all terms are non-negative), and by
    /// `|rules|·2⁻¹⁰⁷⁴` for products that underflow (each loses at most half the smallest
    /// subnormal), so the real sums are below too. A hit (NaN weight) never is.
    /// O(|rules|·N), a block of actions at a time.
    #[inline]
    pub(crate) fn within(&self, rules: &[usize], q: &[f64], limits: &[f64]) -> bool {
        let stride = self.stride;
        debug_assert_eq!(limits.len(), 4 * stride);
        // Three roundings per term and k − 1 additions, relative to non-negative terms.
        let up = 1.0 + (rules.len() as f64 + 6.0) * f64::EPSILON;
        let underflow = rules.len() as f64 * f64::from_bits(1);
        let (lo, rest) = limits.split_at(stride);
        let (hi, rest) = rest.split_at(stride);
        let (t2, tw) = rest.split_at(stride);
        let block = |v: &[f64], b: usize| -> [f64; LANES] {
            v[b..b + LANES].try_into().expect("padded rows")
        };
        (0..stride).step_by(LANES).all(|b| {
            let (lo, hi, t2, tw) = (block(lo, b), block(hi, b), block(t2, b), block(tw, b));
            let mut sum = [0.0f64; LANES];
            for &r in rules {
                let row = block(&self.entry.w, r * stride + b);
                let qr = q[r];
                for lane in 0..LANES {
                    // Plain comparisons (the operands are finite): vector max, not maxnum.
                    let (above, below) = (hi[lane] - qr, qr - lo[lane]);
                    let d = if above > below { above } else { below };
                    sum[lane] += row[lane] * (d + t2[lane]);
                }
            }
            let mut fits = true;
            for lane in 0..LANES {
                fits &= sum[lane] * up + underflow < tw[lane];
            }
            fits
        })
    }

    /// The first rule of `rules` hitting `A[action]` exactly.
    pub(crate) fn first_hit(&self, action: usize, rules: Rules<'_>) -> Option<usize> {
        first_hit(self.entry, self.stride, action, rules)
    }

    /// Whether an exact hit is answered by the first hitting rule alone
    /// ([`ExactHit::First`], `compat = reference`).
    pub(crate) fn first_hit_answers(&self) -> bool {
        self.policy == ExactHit::First
    }

    /// The answer over `rules` at `A[action]` from its sums `(Σ w_r·q_r, Σ w_r)` (of
    /// [`Weights::column_sums`] or [`Weights::all_sums`]): the exact hit by the cache's
    /// policy, the Shepard quotient or its overflow fallback, by the very code of
    /// [`QCache::action_values`], so bit-identical to it (docs/friq-spec.md 2.9, Q9).
    /// O(1) without a hit or overflow, else O(|rules|).
    pub(crate) fn value(&self, q: &[f64], action: usize, rules: &[usize], sums: (f64, f64)) -> f64 {
        let (e, stride, subset) = (self.entry, self.stride, Rules::Subset(rules));
        match first_hit(e, stride, action, subset) {
            Some(h) => exact_value(e, q, (stride, action), subset, h, self.policy),
            None => shepard_or(sums.0, sums.1, || {
                rescaled(e, q, stride, action, subset, sums.1)
            }),
        }
    }

    /// `(Σ w_r·q_r, Σ w_r)` over `rules` at `A[action]`, each in rule order from 0.0: the
    /// same operations as [`QCache::action_values`] makes for that action. O(|rules|).
    pub(crate) fn column_sums(&self, q: &[f64], action: usize, rules: &[usize]) -> (f64, f64) {
        let (mut vagc, mut ws) = (0.0, 0.0);
        for &r in rules {
            let w = self.at(r, action);
            vagc += w * q[r];
            ws += w;
        }
        (vagc, ws)
    }

    /// `(Σ w_r·q_r, Σ w_r)` over `rules` for every action into `out`, as
    /// [`QCache::action_values`] accumulates them. O(|rules|·N).
    pub(crate) fn all_sums(&self, q: &[f64], rules: &[usize], out: &mut [(f64, f64)]) {
        let n = self.n_actions;
        for block in (0..n).step_by(LANES) {
            let (acc, sum) = accumulate(self.entry, q, self.stride, block, rules.iter().copied());
            for (lane, i) in (block..n.min(block + LANES)).enumerate() {
                out[i] = (acc[lane], sum[lane]);
            }
        }
    }
}

crate::vectors::widest! {
    /// `Σ w_r·q_r` and `Σ w_r` over `rules` for the actions `block..block + LANES`, each sum
    /// in rule order from 0.0 (padding lanes are garbage). O(|rules|·LANES), in registers:
    /// the hottest loop of learning and of every full simulation, in the widest vector
    /// registers there are (`crate::vectors`; every width gives the same bits).
    fn accumulate(
        e: &Entry,
        q: &[f64],
        stride: usize,
        block: usize,
        rules: impl Iterator<Item = usize>,
    ) -> ([f64; LANES], [f64; LANES]) = accumulate_lanes;
}

/// The portable body of [`accumulate`].
#[inline(always)]
fn accumulate_lanes(
    e: &Entry,
    q: &[f64],
    stride: usize,
    block: usize,
    rules: impl Iterator<Item = usize>,
) -> ([f64; LANES], [f64; LANES]) {
    let mut acc = [0.0; LANES];
    let mut sum = [0.0; LANES];
    for r in rules {
        let at = r * stride + block;
        let row: &[f64; LANES] = e.w[at..at + LANES].try_into().expect("padded rows");
        let qr = q[r];
        for lane in 0..LANES {
            acc[lane] += row[lane] * qr;
            sum[lane] += row[lane];
        }
    }
    (acc, sum)
}

/// The weights of one action, in rule order.
fn column(e: &Entry, stride: usize, action: usize) -> impl Iterator<Item = f64> + '_ {
    e.w.iter().skip(action).step_by(stride).copied()
}

/// The first rule of `rules` at distance 0 from `(state, A[action])`.
fn first_hit(e: &Entry, stride: usize, action: usize, rules: Rules<'_>) -> Option<usize> {
    let first = e.hit[action];
    if first == NONE {
        return None;
    }
    match rules {
        Rules::All => Some(first),
        // A strictly increasing list of every covered rule is all of them.
        Rules::Subset(list) if list.len() == e.covered => Some(first),
        Rules::Subset(list) => list
            .iter()
            .copied()
            .skip_while(|&r| r < first)
            .find(|&r| e.w[r * stride + action].is_nan()),
        Rules::Ordered(list) => list
            .iter()
            .copied()
            .find(|&r| e.w[r * stride + action].is_nan()),
    }
}

/// The answer at an exact hit whose first hitting rule is `first`, at `(stride, action)`: its
/// q, or the mean (sum) of the q of every hitting rule of `rules`, summed in rule order from
/// `first` as [`Engine::infer`] does (docs/friq-spec.md 2.9, Q9). O(|rules|) unless `First`.
fn exact_value(
    e: &Entry,
    q: &[f64],
    (stride, action): (usize, usize),
    rules: Rules<'_>,
    first: usize,
    policy: ExactHit,
) -> f64 {
    if policy == ExactHit::First {
        return q[first];
    }
    // No rule past the last hit of every covered rule hits.
    let last = e.last[action];
    let hits = |r: &usize| *r > first && e.w[r * stride + action].is_nan();
    let (sum, count) = match rules {
        Rules::All => (first + 1..=last)
            .filter(hits)
            .fold((q[first], 1), add_hit(q)),
        Rules::Subset(list) => list
            .iter()
            .copied()
            .skip_while(|&r| r <= first)
            .take_while(|&r| r <= last)
            .filter(hits)
            .fold((q[first], 1), add_hit(q)),
        // The hits after the first one's position, in list order.
        Rules::Ordered(list) => {
            let hit = |r: &usize| e.w[r * stride + action].is_nan();
            let mut rest = list.iter().copied().skip_while(|r| !hit(r));
            rest.next();
            rest.filter(hit).fold((q[first], 1), add_hit(q))
        }
    };
    match policy {
        // Finite q have a finite mean, also where their sum overflows (as `Engine::infer`).
        ExactHit::Mean if !sum.is_finite() => {
            let hit = |r: &usize| *r == first || e.w[r * stride + action].is_nan();
            let all: Vec<usize> = match rules {
                Rules::All => (0..e.covered).filter(|r| *r >= first && hit(r)).collect(),
                Rules::Subset(list) => list
                    .iter()
                    .copied()
                    .filter(|r| *r >= first && hit(r))
                    .collect(),
                Rules::Ordered(list) => list
                    .iter()
                    .copied()
                    .skip_while(|r| !hit(r))
                    .filter(hit)
                    .collect(),
            };
            crate::number::mean(all.iter().map(|&r| q[r]))
        }
        ExactHit::Mean => sum / count as f64,
        _ => sum,
    }
}

/// Adds one hitting rule's q to a (sum, count).
fn add_hit(q: &[f64]) -> impl Fn((f64, usize), usize) -> (f64, usize) + '_ {
    move |(sum, count), r| (sum + q[r], count + 1)
}

/// `vagc / ws`, NaN when the weight sum is 0 (docs/friq-spec.md 2.9).
pub(crate) fn shepard(vagc: f64, ws: f64) -> f64 {
    if ws == 0.0 { f64::NAN } else { vagc / ws }
}

/// [`shepard`], or `overflowed` when `vagc` left the f64 range, as [`Engine::infer`] does.
fn shepard_or(vagc: f64, ws: f64, overflowed: impl FnOnce() -> f64) -> f64 {
    if ws != 0.0 && !vagc.is_finite() {
        overflowed()
    } else {
        shepard(vagc, ws)
    }
}

/// [`crate::five::shepard_scaled`] over the cached weights of `rules` at one action. O(len).
fn rescaled(e: &Entry, q: &[f64], stride: usize, action: usize, rules: Rules<'_>, ws: f64) -> f64 {
    let pair = |r: usize| (e.w[r * stride + action], q[r]);
    match rules {
        Rules::All => crate::five::shepard_scaled((0..e.covered).map(pair), ws),
        Rules::Subset(list) | Rules::Ordered(list) => {
            crate::five::shepard_scaled(list.iter().map(|&r| pair(r)), ws)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::five::{ExactHit, Hit};
    use crate::inference::{EnginePath, Interpolator};

    fn cartpole() -> (Engine, ActionSet) {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("rulebases/cartpole.frb");
        let rb = crate::check::load(&path).unwrap();
        let (mut engine, actions) = Interpolator::new(&rb, EnginePath::Auto)
            .unwrap()
            .into_parts();
        for (i, q) in engine.qs_mut().iter_mut().enumerate() {
            *q = (i as f64 * 37.3).sin() * 100.0;
        }
        (engine, actions)
    }

    /// Quantised cart-pole states, the unquantised s0 and an off-grid point.
    fn states() -> Vec<[f64; 4]> {
        let th = std::f64::consts::PI / 60.0;
        vec![
            [1.0, 0.0, 0.0, 0.0],
            [1.0, 0.0, -th, 1.0],
            [-1.0, 1.0, 2.0 * th, -1.0],
            [0.0, -1.0, 4.0 * th, 1.0],
            [1.0, 0.0, 0.0, -1.0],
            [0.3, -0.7, 0.01, 0.2],
        ]
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    fn assert_same(cache: &mut QCache, engine: &Engine, actions: &ActionSet, s: &[f64]) {
        let mut ws = engine.workspace();
        let expected = bits(
            engine
                .action_values(s, actions, ExactHit::First, &mut ws)
                .unwrap(),
        );
        let got = bits(cache.action_values(engine, actions, s, Rules::All));
        assert_eq!(got, expected, "action values at {s:?}");
        let (mut w, mut w_ref) = (Vec::new(), Vec::new());
        for (i, &a) in actions.values().iter().enumerate() {
            let x = [s, &[a]].concat();
            let q = engine.infer(&x, ExactHit::First, &mut ws).unwrap();
            let got = cache.value(engine, actions, s, i);
            assert_eq!(got.to_bits(), q.to_bits(), "Q at {x:?}");
            let hit = cache.normalized_weights(engine, actions, s, i, &mut w);
            match engine.normalized_weights(&x, &mut ws, &mut w_ref).unwrap() {
                Hit::Exact { first, .. } => assert_eq!(hit, Some(first)),
                Hit::Interpolated { .. } => {
                    assert_eq!(hit, None);
                    assert_eq!(bits(&w), bits(&w_ref), "weights at {x:?}");
                }
            }
        }
    }

    #[test]
    fn exact_hits_of_duplicates_take_the_mean_like_the_engine() {
        let (mut engine, actions) = cartpole();
        let n = engine.len();
        for r in 0..n {
            let (x, q) = (engine.antecedents(r).unwrap(), engine.q(r).unwrap());
            engine.push_rule(&x, q + 1.0).unwrap();
        }
        let mut cache = QCache::new(&engine, &actions).with_exact_hit(ExactHit::Mean);
        let mut ws = engine.workspace();
        let subset: Vec<usize> = (0..engine.len()).filter(|r| r % 3 != 1).collect();
        let mut sub = engine.clone();
        for r in (0..engine.len()).rev().filter(|r| r % 3 == 1) {
            sub.remove_rule(r).unwrap();
        }
        let mut sub_ws = sub.workspace();
        for r in 0..n {
            let s = &engine.antecedents(r).unwrap()[..4];
            let expected = engine
                .action_values(s, &actions, ExactHit::Mean, &mut ws)
                .unwrap();
            let at_rule = actions
                .values()
                .iter()
                .position(|&a| a == engine.antecedent(r, 4).unwrap());
            // The rule and its copy hit: the mean of q and q + 1.
            let i = at_rule.unwrap();
            assert_eq!(expected[i], engine.q(r).unwrap() + 0.5);
            let expected = bits(expected);
            assert_eq!(
                bits(cache.action_values(&engine, &actions, s, Rules::All)),
                expected
            );
            let expected = bits(
                sub.action_values(s, &actions, ExactHit::Mean, &mut sub_ws)
                    .unwrap(),
            );
            let got = bits(cache.action_values(&engine, &actions, s, Rules::Subset(&subset)));
            assert_eq!(got, expected, "subset at {s:?}");
            let x = engine.antecedents(r).unwrap();
            let q = engine.infer(&x, ExactHit::Mean, &mut ws).unwrap();
            assert_eq!(cache.value(&engine, &actions, s, i).to_bits(), q.to_bits());
        }
        // Half of the copies cut off (a merge's truncation: the last hits move back to the
        // first ones), then a third copy of some rules appended (they move on again).
        let keep = n + n / 2;
        engine.truncate(keep);
        cache.truncate(keep);
        for r in (0..n).step_by(4) {
            let (x, q) = (engine.antecedents(r).unwrap(), engine.q(r).unwrap());
            engine.push_rule(&x, q + 2.0).unwrap();
        }
        for r in 0..n {
            let s = &engine.antecedents(r).unwrap()[..4];
            let expected = engine
                .action_values(s, &actions, ExactHit::Mean, &mut ws)
                .unwrap();
            assert_eq!(
                bits(cache.action_values(&engine, &actions, s, Rules::All)),
                bits(expected),
                "after the cut, rule {r}"
            );
        }
    }

    #[test]
    fn overflowing_sums_agree_with_the_engine_and_stay_finite() {
        let (mut engine, actions) = cartpole();
        for (i, q) in engine.qs_mut().iter_mut().enumerate() {
            *q = if i % 3 == 0 { -1e308 } else { 1e308 };
        }
        let mut cache = QCache::new(&engine, &actions);
        let (mut ws, mut point, mut w) = (engine.workspace(), SnappedPoint::new(), Vec::new());
        let mut overflowed = 0;
        for s in states() {
            assert_same(&mut cache, &engine, &actions, &s);
            let values = cache.action_values(&engine, &actions, &s, Rules::All);
            assert!(values.iter().all(|q| q.is_finite()), "{values:?} at {s:?}");
            for &a in actions.values() {
                engine
                    .snap_into(&[&s[..], &[a]].concat(), &mut point)
                    .unwrap();
                engine.weights(&point, &mut ws, &mut w).unwrap();
                let naive: f64 = w.iter().zip(engine.qs()).map(|(w, q)| w * q).sum();
                overflowed += usize::from(!naive.is_finite());
            }
        }
        assert!(overflowed > 0, "the case overflows a plain weighted sum");
    }

    #[test]
    fn answers_equal_the_engine_bit_for_bit_while_rules_are_appended() {
        let (mut engine, actions) = cartpole();
        let mut cache = QCache::new(&engine, &actions);
        for round in 0..3 {
            for s in states() {
                assert_same(&mut cache, &engine, &actions, &s);
            }
            // New rules at cached states: entries that interpolated turn into exact hits.
            for (k, s) in states().iter().enumerate().take(4) {
                let a = actions.values()[(round * 7 + k * 3) % actions.len()];
                engine
                    .push_rule(&[&s[..], &[a]].concat(), round as f64 - 5.5)
                    .unwrap();
            }
        }
        assert_eq!(cache.len(), states().len());
    }

    #[test]
    fn rules_replaced_after_a_truncation_are_answered_as_the_new_engine() {
        let (mut engine, actions) = cartpole();
        let base = engine.len();
        let mut cache = QCache::new(&engine, &actions);
        // Two rules that hit cached states exactly, then replaced by two others elsewhere
        // (a merge that puts another agent's rules after the base).
        for (k, s) in states().iter().enumerate().take(2) {
            let a = actions.values()[k * 5];
            engine.push_rule(&[&s[..], &[a]].concat(), 9.5).unwrap();
        }
        for s in states() {
            assert_same(&mut cache, &engine, &actions, &s);
        }
        let full = cache.memory();
        engine.truncate(base);
        cache.truncate(base);
        assert!(cache.memory() < full, "{} of {full} bytes", cache.memory());
        for (k, s) in states().iter().enumerate().skip(2).take(2) {
            let a = actions.values()[k * 3];
            engine.push_rule(&[&s[..], &[a]].concat(), -4.25).unwrap();
        }
        for s in states() {
            assert_same(&mut cache, &engine, &actions, &s);
        }
        assert_eq!(cache.len(), states().len());
    }

    #[test]
    fn a_cache_laid_out_anew_answers_as_the_new_engine() {
        // Two agents: engines that share the seed's rules and then append other rules. The
        // merge puts a's rules first, then b's: a keeps its rows and copies b's from b's
        // cache, adopting the states only b met (their rows of a's rules are not known);
        // b moves its own rows behind a's and copies a's from a's cache.
        let (mut a, actions) = cartpole();
        let base = a.len();
        let mut b = a.clone();
        let (mut ca, mut cb) = (QCache::new(&a, &actions), QCache::new(&b, &actions));
        for (k, s) in states().iter().enumerate().take(3) {
            a.push_rule(&[&s[..], &[actions.values()[k]]].concat(), 2.5)
                .unwrap();
            b.push_rule(&[&s[..], &[actions.values()[k + 4]]].concat(), -1.0)
                .unwrap();
        }
        for s in &states()[..4] {
            assert_same(&mut ca, &a, &actions, s);
        }
        for s in states() {
            assert_same(&mut cb, &b, &actions, &s);
        }
        let mut merged = a.clone();
        for r in base..b.len() {
            merged
                .push_rule(&b.antecedents(r).unwrap(), b.qs()[r])
                .unwrap();
        }
        let (old_b, n) = (cb.clone(), merged.len());
        let from_b: Vec<Row<'_>> = (base..b.len()).map(|r| Row::Other(&old_b, r)).collect();
        ca.relayout(a.len(), &from_b);
        let mut rows: Vec<Row<'_>> = (0..base).map(|r| Row::Other(&old_b, r)).collect();
        rows.extend((base..a.len()).map(Row::Own));
        ca.adopt(&old_b, &rows);
        let covered = |c: &QCache| c.entries.iter().map(|e| e.covered).collect::<Vec<_>>();
        assert_eq!(covered(&ca), [n, n, n, n, base, base]);
        let mut rows: Vec<Row<'_>> = (a.len()..n).map(|r| Row::Own(r - 3)).collect();
        rows.splice(0..0, (base..a.len()).map(|r| Row::Other(&ca, r)));
        cb.relayout(base, &rows);
        assert_eq!(covered(&cb), [n, n, n, n, base, base]);
        let a_after = ca.clone();
        for s in states() {
            assert_same(&mut ca, &merged, &actions, &s);
            assert_same(&mut cb, &merged, &actions, &s);
        }
        // Only the states a had not met were extended (with powers), and b had them all.
        assert_eq!(covered(&a_after)[..4], covered(&ca)[..4]);
        assert_eq!(cb.len(), states().len());
    }

    #[test]
    fn rows_come_in_runs_of_one_place() {
        let (engine, actions) = cartpole();
        let (c, d) = (
            QCache::new(&engine, &actions),
            QCache::new(&engine, &actions),
        );
        let rows = [
            Row::Own(3),
            Row::Own(4),
            Row::Other(&c, 5),
            Row::Other(&c, 6),
            Row::Other(&d, 7),
            Row::Other(&c, 8),
            Row::Own(9),
            Row::Own(11),
        ];
        let got: Vec<(String, usize)> = runs(&rows)
            .map(|(first, len)| {
                let name = match first {
                    Row::Own(r) => format!("own {r}"),
                    Row::Other(cache, r) if std::ptr::eq(cache, &c) => format!("c {r}"),
                    Row::Other(_, r) => format!("d {r}"),
                };
                (name, len)
            })
            .collect();
        let want = [
            ("own 3", 2),
            ("c 5", 2),
            ("d 7", 1),
            ("c 8", 1),
            ("own 9", 1),
            ("own 11", 1),
        ];
        assert_eq!(got, want.map(|(n, l)| (n.to_owned(), l)));
    }

    #[test]
    fn rows_are_pushed_as_far_as_the_budget_has_room_with_their_hits() {
        let stride = 8;
        let mut w = vec![1.0; 4 * stride];
        w[stride + 1] = f64::NAN;
        w[3 * stride + 1] = f64::NAN;
        w[3 * stride] = f64::NAN;
        for (room, pushed) in [(0, 0), (1, 1), (2, 2), (3, 3), (9, 4)] {
            let mut e = Entry {
                state: Box::new([]),
                covered: 2,
                w: vec![0.0; 2 * stride],
                hit: vec![NONE; 3],
                last: vec![NONE; 3],
                totals: Vec::new(),
                totals_of: Some((1, 1)),
            };
            // Room for `room` rows and a few bytes more.
            let mut budget = Budget {
                used: 100,
                limit: 100 + room * stride * 8 + 7,
                scratch: e.clone(),
            };
            assert_eq!(push_rows(&mut e, &w, stride, &mut budget), pushed);
            assert_eq!((e.covered, e.w.len()), (2 + pushed, (2 + pushed) * stride));
            assert_eq!(budget.used, 100 + pushed * stride * 8);
            // The first and last of the hitting rules that were pushed.
            let hit = |hits: &[usize]| {
                let pushed: Vec<usize> = hits.iter().copied().filter(|&r| r < 2 + pushed).collect();
                (
                    *pushed.first().unwrap_or(&NONE),
                    *pushed.last().unwrap_or(&NONE),
                )
            };
            assert_eq!((e.hit[1], e.last[1]), hit(&[3, 5]), "room {room}");
            assert_eq!((e.hit[0], e.last[0]), hit(&[5]), "room {room}");
            assert_eq!(e.hit[2], NONE);
            assert_eq!(e.totals_of.is_none(), pushed > 0);
        }
    }

    #[test]
    fn a_full_cache_gives_the_same_answers_within_its_limit() {
        let (mut engine, actions) = cartpole();
        // No room at all, room for about two entries, and the default.
        let entry = (engine.len() + 8) * 24 * 8;
        for limit in [0, 2 * entry, DEFAULT_LIMIT] {
            let mut cache = QCache::with_limit(&engine, &actions, limit);
            for round in 0..3 {
                for s in states() {
                    assert_same(&mut cache, &engine, &actions, &s);
                    assert!(cache.memory() <= limit, "{} bytes", cache.memory());
                }
                let a = actions.values()[round * 5];
                engine
                    .push_rule(&[&states()[round][..], &[a]].concat(), -7.5)
                    .unwrap();
            }
            assert_eq!(cache.len() == states().len(), limit == DEFAULT_LIMIT);
        }
    }

    #[test]
    fn an_ordered_list_answers_as_the_rule_base_in_that_order() {
        let (mut engine, actions) = cartpole();
        // Duplicates at the start of the rules, so that several rules hit exactly.
        for r in 0..8 {
            let (x, q) = (engine.antecedents(r).unwrap(), engine.q(r).unwrap());
            engine.push_rule(&x, q - 3.0).unwrap();
        }
        let n = engine.len();
        // Every third rule from the end, then rule 0's duplicate twice and rule 0.
        let mut order: Vec<usize> = (0..n).rev().filter(|r| r % 3 != 1).collect();
        order.extend([n - 8, n - 8, 0]);
        let mut sub = engine.clone();
        for r in (0..n).rev() {
            sub.remove_rule(r).unwrap();
        }
        for &r in &order {
            let (x, q) = (engine.antecedents(r).unwrap(), engine.q(r).unwrap());
            sub.push_rule(&x, q).unwrap();
        }
        for policy in [ExactHit::First, ExactHit::Mean] {
            let mut cache = QCache::new(&engine, &actions).with_exact_hit(policy);
            let mut ws = sub.workspace();
            let mut points = states();
            points.extend((0..8).map(|r| {
                let x = engine.antecedents(r).unwrap();
                [x[0], x[1], x[2], x[3]]
            }));
            for s in points {
                let expected = bits(sub.action_values(&s, &actions, policy, &mut ws).unwrap());
                let got = bits(cache.action_values(&engine, &actions, &s, Rules::Ordered(&order)));
                assert_eq!(got, expected, "{policy:?} at {s:?}");
            }
        }
    }

    #[test]
    fn a_subset_answers_as_the_rule_base_without_the_others() {
        let (engine, actions) = cartpole();
        let mut cache = QCache::new(&engine, &actions);
        // Keep every third rule, and make the first kept rule miss where the full set hits.
        let keep: Vec<usize> = (0..engine.len()).filter(|r| r % 3 == 1).collect();
        let mut sub = engine.clone();
        for r in (0..engine.len()).rev().filter(|r| !keep.contains(r)) {
            sub.remove_rule(r).unwrap();
        }
        let mut ws = sub.workspace();
        for s in states() {
            let full = bits(cache.action_values(&engine, &actions, &s, Rules::All));
            let expected = bits(
                sub.action_values(&s, &actions, ExactHit::First, &mut ws)
                    .unwrap(),
            );
            let got = bits(cache.action_values(&engine, &actions, &s, Rules::Subset(&keep)));
            assert_eq!(got, expected, "subset at {s:?}");
            assert_ne!(got, full, "the subset changes the answer at {s:?}");
        }
    }
}
