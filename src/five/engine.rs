//! The FIVE engine: a rule base over per-dimension vague environments, with Shepard
//! interpolation (docs/friq-spec.md 2.8–2.11) and the best-action search of FRIQ-learning
//! (docs/friq-spec.md 3.5, 8).
//!
//! [`Engine`] owns the vague environments (state dimensions first, the action dimension last),
//! the Shepard power, the snapping path and the rules. Rules are stored column-wise, one array
//! per dimension (docs/friq-spec.md 8): the antecedent, its cached universe index and its cached VE
//! value, plus one array of consequents `q`. Queries never allocate once a [`Workspace`] has
//! grown to the rule count.

use super::error::FiveError;
use super::vague::{SnapPath, VagueEnv, VeMode};

/// The greedy choice (docs/friq-spec.md 3.5): the index and value of the first maximum, replaced
/// only by a strictly greater value, so NaN never wins; `(0, NaN)` when every value is NaN or
/// there is none (a rule-base without rules). O(len).
pub fn first_max(values: &[f64]) -> (usize, f64) {
    let mut best = 0;
    let mut best_q = f64::NEG_INFINITY;
    for (i, &q) in values.iter().enumerate() {
        if q > best_q {
            best = i;
            best_q = q;
        }
    }
    (best, values.get(best).copied().unwrap_or(f64::NAN))
}

/// Every weight `w = 1/d^P` stays within `[1e-250, 1e250]`: sums of many weights and their
/// products with large q stay finite (a product that still overflows is caught by the
/// Shepard sum, [`shepard_scaled`]).
const WEIGHT_EXPONENT_BUDGET: f64 = 250.0 * std::f64::consts::LN_10;

/// The largest Shepard power `P` for which every weight `1/d^P` of a non-zero distance on these
/// vague environments stays within `[1e-250, 1e250]`: `budget / max(ln D, ln(1/δ))` with `D`
/// the largest possible distance (the hypotenuse of the VE spans) and `δ` the smallest
/// non-zero one (the smallest VE gap of any dimension; 1 for the count of infinite entries of
/// a per-interval dimension, docs/friq-spec.md 2.8). `+inf` when no distance leaves `[1, 1]`.
/// O(Σ L).
pub fn power_limit(envs: &[VagueEnv]) -> f64 {
    let mut largest_sq = 0.0f64;
    let mut smallest = f64::INFINITY;
    for env in envs {
        let (lo, hi) = distance_bounds(env);
        largest_sq += hi * hi;
        smallest = smallest.min(lo);
    }
    let worst = largest_sq.sqrt().ln().max(-smallest.ln());
    if worst > 0.0 {
        WEIGHT_EXPONENT_BUDGET / worst
    } else {
        f64::INFINITY
    }
}

/// The smallest non-zero and the largest `|δ|` of one dimension (docs/friq-spec.md 2.8).
fn distance_bounds(env: &VagueEnv) -> (f64, f64) {
    let ve = env.values();
    match env.mode() {
        VeMode::Cumulative => {
            let gap = ve
                .windows(2)
                .map(|w| (w[1] - w[0]).abs())
                .filter(|g| *g > 0.0)
                .fold(f64::INFINITY, f64::min);
            let span = ve
                .last()
                .zip(ve.first())
                .map_or(0.0, |(l, f)| (l - f).abs());
            (gap, span)
        }
        VeMode::PerInterval => {
            let finite = ve.iter().skip(1).filter(|v| v.is_finite() && **v > 0.0);
            let gap = finite.clone().fold(1.0f64, |g, &v| g.min(v));
            let sum: f64 = finite.sum();
            (gap, sum.max(ve.len() as f64))
        }
    }
}

/// Index marking a "don't care" (NaN) coordinate in [`SnappedPoint::indices`] and
/// [`Engine::snapped_column`] (docs/friq-spec.md 2.11).
pub const DONT_CARE: usize = usize::MAX;

/// What a query returns when some rule is hit exactly (distance 0, docs/friq-spec.md 2.9, Q9).
///
/// ```
/// use friq::inference::{EnginePath, ExactHit, Interpolator};
///
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// assert_eq!(
///     Interpolator::new(&rb, EnginePath::Auto)?.exact_hit(),
///     ExactHit::First
/// ); // `compat = reference`
/// let text = std::fs::read_to_string("rulebases/cartpole.frb")?;
/// let clean = friq::parse_str(
///     "clean.frb",
///     &text.replace("compat = reference", "compat = clean"),
/// )?;
/// assert_eq!(
///     Interpolator::new(&clean, EnginePath::Auto)?.exact_hit(),
///     ExactHit::Mean
/// );
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ExactHit {
    /// \[C\]: q of the first hitting rule in rule-base order (the reference behaviour).
    #[default]
    First,
    /// \[M\] FIVE: the mean q of all hitting rules (their sum in rule-base order, divided by
    /// their count).
    Mean,
    /// \[M\] best-action mode: the sum of the q of all hitting rules, in rule-base order.
    Sum,
}

/// How the rules relate to a query point (docs/friq-spec.md 2.9, 2.10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Hit {
    /// Some rule is at distance 0: `first` is the first hitting rule (\[C\]'s only answer),
    /// `count` the number of hitting rules.
    Exact {
        /// First hitting rule in rule-base order.
        first: usize,
        /// Number of hitting rules.
        count: usize,
    },
    /// No exact hit: Shepard interpolation with this sum of unnormalised weights, accumulated in
    /// rule-base order.
    Interpolated {
        /// `Σ w_r` in rule-base order.
        weight_sum: f64,
    },
}

/// A point snapped to the universes: per dimension the universe index and its VE value, or
/// [`DONT_CARE`] and NaN for a NaN coordinate (docs/friq-spec.md 2.6, 2.11). Usable as a cache key
/// for a quantised state: build it with [`Engine::snap_into`]. Equality and hashing compare the
/// indices and the VE values bit for bit, so "don't care" coordinates compare equal.
#[derive(Debug, Clone, Default)]
pub struct SnappedPoint {
    idx: Vec<usize>,
    ve: Vec<f64>,
}

impl PartialEq for SnappedPoint {
    fn eq(&self, other: &Self) -> bool {
        self.idx == other.idx
            && self.ve.len() == other.ve.len()
            && self
                .ve
                .iter()
                .zip(&other.ve)
                .all(|(a, b)| a.to_bits() == b.to_bits())
    }
}

impl Eq for SnappedPoint {}

impl std::hash::Hash for SnappedPoint {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.idx.hash(state);
        for v in &self.ve {
            v.to_bits().hash(state);
        }
    }
}

impl SnappedPoint {
    /// An empty point, to be filled by [`Engine::snap_into`].
    pub fn new() -> Self {
        Self::default()
    }

    /// Universe index per dimension ([`DONT_CARE`] for NaN coordinates).
    pub fn indices(&self) -> &[usize] {
        &self.idx
    }

    /// VE value per dimension (NaN for NaN coordinates).
    pub fn ve_values(&self) -> &[f64] {
        &self.ve
    }

    /// Number of dimensions.
    pub fn len(&self) -> usize {
        self.idx.len()
    }

    /// Whether the point has no dimensions (it has not been filled yet).
    pub fn is_empty(&self) -> bool {
        self.idx.is_empty()
    }
}

/// The action grid snapped once on the action dimension: `VEa[i] = VE_a[idx(A[i])]`
/// (docs/friq-spec.md 3.2). Built by [`Engine::action_set`].
#[derive(Debug, Clone)]
pub struct ActionSet {
    values: Vec<f64>,
    idx: Vec<usize>,
    ve: Vec<f64>,
    path: SnapPath,
}

impl ActionSet {
    /// The action values `A[i]`.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Universe index of every action ([`DONT_CARE`] for NaN).
    pub fn indices(&self) -> &[usize] {
        &self.idx
    }

    /// `VEa[i]`, the VE value of every action (NaN for NaN).
    pub fn ve_values(&self) -> &[f64] {
        &self.ve
    }

    /// Number of actions `N` (at least 1).
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Always `false`: an action set has at least one action.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
}

/// Scratch buffers for queries. The hot functions only grow them (amortised) when the rule or
/// action count exceeds their capacity; size them up front with [`Engine::workspace`] or
/// [`Workspace::with_capacity`] and they never allocate. One workspace per thread.
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    point: SnappedPoint,
    dist: Vec<f64>,
    sq: Vec<f64>,
    neg: Vec<f64>,
    action_q: Vec<f64>,
}

impl Workspace {
    /// An empty workspace; it grows on first use.
    pub fn new() -> Self {
        Self::default()
    }

    /// A workspace for `dims` dimensions, `rules` rules and `actions` actions.
    pub fn with_capacity(dims: usize, rules: usize, actions: usize) -> Self {
        Self {
            point: SnappedPoint {
                idx: Vec::with_capacity(dims),
                ve: Vec::with_capacity(dims),
            },
            dist: Vec::with_capacity(rules),
            sq: Vec::with_capacity(rules),
            neg: Vec::with_capacity(rules),
            action_q: Vec::with_capacity(actions),
        }
    }
}

/// Squared-distance accumulator of one rule (docs/friq-spec.md 2.8): `sq` sums `δ_k²` of the
/// non-negative `δ_k`, `neg` those of the negative ones, both with `k` ascending from 0.0.
#[derive(Debug, Clone, Copy)]
struct Acc {
    sq: f64,
    neg: f64,
}

impl Acc {
    const ZERO: Self = Self { sq: 0.0, neg: 0.0 };

    /// Cumulative-mode term `(VE[rule] - VE[x])²`, which equals `δ²` bit for bit.
    #[inline]
    fn add_difference(&mut self, t: f64) {
        self.sq += t * t;
    }

    /// Per-interval-mode term: `δ` may be negative (`-(number of inf entries)`).
    #[inline]
    fn add_delta(&mut self, delta: f64) {
        if delta < 0.0 {
            self.neg += delta * delta;
        } else {
            self.sq += delta * delta;
        }
    }

    /// `sqrt(Σ δ²)`, or `-sqrt(Σ over negative δ)` when some `δ < 0` (every negative `δ` is at
    /// most -1, so its square is positive).
    #[inline]
    fn distance(self) -> f64 {
        if self.neg > 0.0 {
            -self.neg.sqrt()
        } else {
            self.sq.sqrt()
        }
    }
}

/// One dimension of the rule columns (docs/friq-spec.md 8).
#[derive(Debug, Clone)]
struct Column {
    ante: Vec<f64>,
    idx: Vec<usize>,
    ve: Vec<f64>,
}

/// A FIVE rule base with its vague environments (docs/friq-spec.md 2).
///
/// Dimensions are `k = 0..m`: the state dimensions, then the action last (docs/friq-spec.md 1).
/// Rules are kept in rule-base order, which decides ties everywhere. Cloning is the snapshot
/// mechanism (e.g. for reduction, docs/friq-spec.md 8).
#[derive(Debug, Clone)]
pub struct Engine {
    envs: Vec<VagueEnv>,
    modes: Vec<VeMode>,
    power: f64,
    path: SnapPath,
    cols: Vec<Column>,
    q: Vec<f64>,
}

impl Engine {
    /// An empty rule base over `envs` (state dimensions first, action last), with Shepard power
    /// `P = m` (docs/friq-spec.md 2.9) and [`SnapPath::General`].
    ///
    /// # Errors
    /// No dimensions.
    pub fn new(envs: Vec<VagueEnv>) -> Result<Self, FiveError> {
        if envs.is_empty() {
            return Err(FiveError::NoDimensions);
        }
        let modes = envs.iter().map(VagueEnv::mode).collect();
        let cols = envs
            .iter()
            .map(|_| Column {
                ante: Vec::new(),
                idx: Vec::new(),
                ve: Vec::new(),
            })
            .collect();
        Ok(Self {
            power: envs.len() as f64,
            envs,
            modes,
            path: SnapPath::General,
            cols,
            q: Vec::new(),
        })
    }

    /// Sets the Shepard power `P` (docs/friq-spec.md 2.9).
    ///
    /// # Errors
    /// `power` not positive and finite, or above [`power_limit`] of the environments.
    pub fn with_power(mut self, power: f64) -> Result<Self, FiveError> {
        if power.is_nan() || power <= 0.0 || power.is_infinite() {
            return Err(FiveError::InvalidPower(power));
        }
        let limit = power_limit(&self.envs);
        if power > limit {
            return Err(FiveError::PowerTooLarge { power, limit });
        }
        self.power = power;
        Ok(self)
    }

    /// Sets the snapping path (docs/friq-spec.md 2.6) and re-snaps the cached rule indices.
    /// Snapped points and action sets made before no longer fit.
    ///
    /// # Errors
    /// [`SnapPath::Fast`] when some dimension does not allow it
    /// ([`VagueEnv::supports_fast_snap`]).
    pub fn with_snap_path(mut self, path: SnapPath) -> Result<Self, FiveError> {
        if path == SnapPath::Fast {
            if let Some(k) = self.envs.iter().position(|e| !e.supports_fast_snap()) {
                return Err(FiveError::FastPathUnavailable(k));
            }
        }
        self.path = path;
        for k in 0..self.envs.len() {
            for r in 0..self.q.len() {
                let (i, v) = self.snap_coord(k, self.cols[k].ante[r]);
                self.cols[k].idx[r] = i;
                self.cols[k].ve[r] = v;
            }
        }
        Ok(self)
    }

    /// Whether [`SnapPath::Fast`] is allowed: every dimension has a fixed-step universe and
    /// constant finite steepness (as in every FRIQ benchmark, docs/friq-spec.md 3.2).
    pub fn supports_fast_path(&self) -> bool {
        self.envs.iter().all(VagueEnv::supports_fast_snap)
    }

    /// Number of antecedent dimensions `m`.
    pub fn dims(&self) -> usize {
        self.envs.len()
    }

    /// Number of state dimensions `n = m - 1`.
    pub fn state_dims(&self) -> usize {
        self.envs.len() - 1
    }

    /// The vague environments, state dimensions first, action last.
    pub fn envs(&self) -> &[VagueEnv] {
        &self.envs
    }

    /// Whether an exact hit (a distance of 0, [`Engine::first_exact_hit`]) between a rule and
    /// a point, neither with a "don't care" coordinate, is one of equal universe indices in
    /// every dimension: no two universe points of a dimension are at a distance that squares
    /// to 0. Then such a point's first exact hit is the first rule with its indices.
    pub fn hits_are_equal_indices(&self) -> bool {
        self.envs.iter().all(VagueEnv::points_distinct)
    }

    /// Shepard power `P`.
    pub fn power(&self) -> f64 {
        self.power
    }

    /// The snapping path.
    pub fn snap_path(&self) -> SnapPath {
        self.path
    }

    /// Number of rules.
    pub fn len(&self) -> usize {
        self.q.len()
    }

    /// Whether the rule base is empty.
    pub fn is_empty(&self) -> bool {
        self.q.is_empty()
    }

    /// Reserves room for `additional` more rules, so that pushing them does not allocate.
    pub fn reserve(&mut self, additional: usize) {
        for col in &mut self.cols {
            col.ante.reserve(additional);
            col.idx.reserve(additional);
            col.ve.reserve(additional);
        }
        self.q.reserve(additional);
    }

    /// A workspace sized for this engine's dimensions and rule capacity.
    pub fn workspace(&self) -> Workspace {
        Workspace::with_capacity(self.dims(), self.q.capacity().max(1), 0)
    }

    /// Appends a rule (docs/friq-spec.md 1: new rules are appended) and returns its index. NaN
    /// antecedents mean "don't care" (2.11). The rule's universe index and VE value are cached
    /// per dimension (2.8 \[C\]). O(m) plus the snapping cost.
    ///
    /// # Errors
    /// Wrong number of antecedents, or an infinite antecedent.
    pub fn push_rule(&mut self, antecedents: &[f64], q: f64) -> Result<usize, FiveError> {
        self.insert_rule(self.len(), antecedents, q)?;
        Ok(self.len() - 1)
    }

    /// Inserts a rule at `index` (`index <= len`), shifting later rules; used to restore a rule
    /// at its original position. O(m·len).
    ///
    /// # Errors
    /// `index > len`, wrong number of antecedents, or an infinite antecedent.
    pub fn insert_rule(
        &mut self,
        index: usize,
        antecedents: &[f64],
        q: f64,
    ) -> Result<(), FiveError> {
        if index > self.len() {
            return Err(FiveError::RuleOutOfRange {
                index,
                len: self.len(),
            });
        }
        self.check_antecedents(antecedents)?;
        for (k, &a) in antecedents.iter().enumerate() {
            let (i, v) = self.snap_coord(k, a);
            let col = &mut self.cols[k];
            col.ante.insert(index, a);
            col.idx.insert(index, i);
            col.ve.insert(index, v);
        }
        self.q.insert(index, q);
        Ok(())
    }

    /// Removes the rule at `index` and returns its antecedents and q. O(m·len).
    ///
    /// # Errors
    /// `index` out of range.
    pub fn remove_rule(&mut self, index: usize) -> Result<(Vec<f64>, f64), FiveError> {
        self.check_rule(index)?;
        let antecedents = self
            .cols
            .iter_mut()
            .map(|col| {
                col.idx.remove(index);
                col.ve.remove(index);
                col.ante.remove(index)
            })
            .collect();
        Ok((antecedents, self.q.remove(index)))
    }

    /// Keeps only the first `len` rules.
    pub fn truncate(&mut self, len: usize) {
        for col in &mut self.cols {
            col.ante.truncate(len);
            col.idx.truncate(len);
            col.ve.truncate(len);
        }
        self.q.truncate(len);
    }

    /// Removes every rule, keeping the allocations.
    pub fn clear(&mut self) {
        self.truncate(0);
    }

    /// Consequent `q` of rule `index`.
    pub fn q(&self, index: usize) -> Option<f64> {
        self.q.get(index).copied()
    }

    /// All consequents, in rule-base order.
    pub fn qs(&self) -> &[f64] {
        &self.q
    }

    /// All consequents, mutable (consequents are not cached, so writing them is always safe).
    pub fn qs_mut(&mut self) -> &mut [f64] {
        &mut self.q
    }

    /// Sets the consequent of rule `index`.
    ///
    /// # Errors
    /// `index` out of range.
    pub fn set_q(&mut self, index: usize, q: f64) -> Result<(), FiveError> {
        self.check_rule(index)?;
        self.q[index] = q;
        Ok(())
    }

    /// Antecedent of rule `index` in dimension `dim`.
    pub fn antecedent(&self, index: usize, dim: usize) -> Option<f64> {
        self.cols.get(dim)?.ante.get(index).copied()
    }

    /// All antecedents of rule `index`, in dimension order (allocates).
    pub fn antecedents(&self, index: usize) -> Option<Vec<f64>> {
        (index < self.len()).then(|| self.cols.iter().map(|c| c.ante[index]).collect())
    }

    /// The antecedents of every rule in dimension `dim`, in rule-base order.
    pub fn column(&self, dim: usize) -> Option<&[f64]> {
        self.cols.get(dim).map(|c| c.ante.as_slice())
    }

    /// The cached universe index of every rule in dimension `dim` ([`DONT_CARE`] for NaN).
    pub fn snapped_column(&self, dim: usize) -> Option<&[usize]> {
        self.cols.get(dim).map(|c| c.idx.as_slice())
    }

    /// Sets one antecedent (NaN for "don't care", docs/friq-spec.md 2.11) and re-snaps its cache.
    ///
    /// # Errors
    /// `index` or `dim` out of range, or an infinite value.
    pub fn set_antecedent(
        &mut self,
        index: usize,
        dim: usize,
        value: f64,
    ) -> Result<(), FiveError> {
        self.check_rule(index)?;
        if dim >= self.dims() {
            return Err(FiveError::DimensionOutOfRange {
                index: dim,
                dims: self.dims(),
            });
        }
        if value.is_infinite() {
            return Err(FiveError::InfiniteAntecedent { dim, value });
        }
        let (i, v) = self.snap_coord(dim, value);
        let col = &mut self.cols[dim];
        col.ante[index] = value;
        col.idx[index] = i;
        col.ve[index] = v;
        Ok(())
    }

    /// Snaps a full point `x = (s_1..s_n, a)` to its universe indices and VE values
    /// (docs/friq-spec.md 2.6 with this engine's path; NaN coordinates become [`DONT_CARE`]).
    /// O(m log L) on the general path, O(m) on the fast one; no allocation once `out` has
    /// room for `m` dimensions.
    ///
    /// # Errors
    /// `x.len() != m`.
    pub fn snap_into(&self, x: &[f64], out: &mut SnappedPoint) -> Result<(), FiveError> {
        self.check_len(x.len(), self.dims())?;
        self.fill_point(x, out);
        Ok(())
    }

    /// Rule distance `d_r` between rule `index` and `x` (docs/friq-spec.md 2.8): `sqrt(Σ_k δ_k²)`
    /// with `k` ascending from 0.0 and IEEE sqrt, or `-sqrt(Σ over the negative δ_k)` when some
    /// `δ_k < 0`. O(m), plus O(L) per per-interval dimension.
    ///
    /// # Errors
    /// `index` out of range or `x.len() != m`.
    pub fn rule_distance(
        &self,
        index: usize,
        x: &[f64],
        ws: &mut Workspace,
    ) -> Result<f64, FiveError> {
        self.check_rule(index)?;
        self.snap_into(x, &mut ws.point)?;
        Ok(self.rule_acc(index, &ws.point, self.dims()).distance())
    }

    /// Every rule's distance to `x` (docs/friq-spec.md 2.8), in rule-base order. O(len·m).
    ///
    /// # Errors
    /// `x.len() != m`.
    pub fn distances<'w>(&self, x: &[f64], ws: &'w mut Workspace) -> Result<&'w [f64], FiveError> {
        self.snap_into(x, &mut ws.point)?;
        self.fill_distances(&ws.point, &mut ws.dist);
        Ok(&ws.dist)
    }

    /// The first rule at distance 0 from `x`, if any (docs/friq-spec.md 2.9, 3.6 "rule exists").
    /// O(len·m) worst case; stops at the first hit.
    ///
    /// # Errors
    /// `x.len() != m`.
    pub fn first_exact_hit(
        &self,
        x: &[f64],
        ws: &mut Workspace,
    ) -> Result<Option<usize>, FiveError> {
        self.snap_into(x, &mut ws.point)?;
        let m = self.dims();
        Ok((0..self.len()).find(|&r| self.rule_acc(r, &ws.point, m).distance() == 0.0))
    }

    /// `FIVE(RB, x)` (docs/friq-spec.md 2.9): on an exact hit the value chosen by `policy`;
    /// otherwise Shepard interpolation — when some `d_r > 0`, negative `d_r` become `+inf`;
    /// then in one loop in rule-base order `w = 1/|d_r|^P` (correctly rounded pow),
    /// `vagc += w·q_r`, `ws += w`; the result is `vagc/ws`, or NaN when `ws == 0` (e.g. an empty
    /// rule base).
    ///
    /// O(len·m) distance terms (plus O(L) per per-interval term) and up to `len` pow calls; with
    /// [`ExactHit::First`] it returns at the first zero distance. No allocation once `ws` has
    /// room for the rules.
    ///
    /// # Errors
    /// `x.len() != m`.
    pub fn infer(&self, x: &[f64], policy: ExactHit, ws: &mut Workspace) -> Result<f64, FiveError> {
        self.snap_into(x, &mut ws.point)?;
        Ok(self.infer_point(&ws.point, policy, &mut ws.dist))
    }

    /// [`Engine::infer`] on a point already snapped by [`Engine::snap_into`]; same bits.
    ///
    /// # Errors
    /// `point` does not fit this engine.
    pub fn infer_snapped(
        &self,
        point: &SnappedPoint,
        policy: ExactHit,
        ws: &mut Workspace,
    ) -> Result<f64, FiveError> {
        self.check_point(point)?;
        Ok(self.infer_point(point, policy, &mut ws.dist))
    }

    /// Unnormalised Shepard weights of every rule at a snapped point, for caching per quantised
    /// state (docs/friq-spec.md 2.9, 2.10). `out` is refilled with one entry per rule:
    /// - exact hit: 1 for every hitting rule, 0 otherwise, and [`Hit::Exact`];
    /// - otherwise `w_r = 1/|d_r|^P` after the negative-distance rule, and
    ///   [`Hit::Interpolated`] with `Σ w_r` in rule-base order.
    ///
    /// [`Engine::combine`] on the result reproduces [`Engine::infer`] bit for bit while the
    /// antecedents are unchanged. O(len·m) plus `len` pow calls.
    ///
    /// # Errors
    /// `point` does not fit this engine.
    pub fn weights(
        &self,
        point: &SnappedPoint,
        ws: &mut Workspace,
        out: &mut Vec<f64>,
    ) -> Result<Hit, FiveError> {
        self.check_point(point)?;
        self.fill_distances(point, &mut ws.dist);
        Ok(self.weights_from(&ws.dist, out))
    }

    /// The conclusion from weights made by [`Engine::weights`], with the current consequents:
    /// exact hit as chosen by `policy` (rules with non-zero weight are the hits), otherwise
    /// `Σ w_r·q_r / Σ w_r` accumulated in one loop in rule-base order (NaN when `Σ w_r == 0`).
    /// O(len).
    ///
    /// # Errors
    /// `weights.len()` is not the rule count, or `hit` names a rule out of range.
    pub fn combine(&self, weights: &[f64], hit: Hit, policy: ExactHit) -> Result<f64, FiveError> {
        if weights.len() != self.len() {
            return Err(FiveError::WeightCountMismatch {
                expected: self.len(),
                got: weights.len(),
            });
        }
        Ok(match hit {
            Hit::Exact { first, .. } => {
                self.check_rule(first)?;
                self.exact_value(first, policy, |r| weights[r] != 0.0)
            }
            Hit::Interpolated { .. } => self.shepard(weights.iter().copied()),
        })
    }

    /// Normalised weights at `x` (docs/friq-spec.md 2.10): on an exact hit 1 for each hitting rule
    /// and 0 otherwise (not normalised; [`Hit::Exact`] also gives the first hit, \[C\]'s only
    /// answer); otherwise `w_r/ws` with the weights and sum of [`Engine::infer`] (NaN when
    /// `ws == 0`). O(len·m) plus `len` pow calls.
    ///
    /// # Errors
    /// `x.len() != m`.
    pub fn normalized_weights(
        &self,
        x: &[f64],
        ws: &mut Workspace,
        out: &mut Vec<f64>,
    ) -> Result<Hit, FiveError> {
        self.snap_into(x, &mut ws.point)?;
        self.fill_distances(&ws.point, &mut ws.dist);
        let hit = self.weights_from(&ws.dist, out);
        if let Hit::Interpolated { weight_sum } = hit {
            for w in out.iter_mut() {
                *w /= weight_sum;
            }
        }
        Ok(hit)
    }

    /// Snaps the action grid on the action dimension once: `VEa[i] = VE_a[idx(A[i])]`
    /// (docs/friq-spec.md 3.2). NaN actions are "don't care".
    ///
    /// # Errors
    /// No actions, or an infinite action value.
    pub fn action_set(&self, values: &[f64]) -> Result<ActionSet, FiveError> {
        if values.is_empty() {
            return Err(FiveError::EmptyActionSet);
        }
        let a = self.state_dims();
        if let Some(&value) = values.iter().find(|v| v.is_infinite()) {
            return Err(FiveError::InfiniteAntecedent { dim: a, value });
        }
        let (idx, ve) = values.iter().map(|&v| self.snap_coord(a, v)).unzip();
        Ok(ActionSet {
            values: values.to_vec(),
            idx,
            ve,
            path: self.path,
        })
    }

    /// `Q(state, A[i])` for every action, in action order (docs/friq-spec.md 3.5, 8), each equal bit
    /// for bit to [`Engine::infer`] on the full point `(state, A[i])`.
    ///
    /// The state is snapped once and each rule's state sum of squares `S_r` computed once; then
    /// for each action `d_r = sqrt(S_r + (VEa[i] - VE_a[rule])²)` (same order of operations as
    /// the full distance), followed by the exact-hit test or Shepard interpolation.
    /// O(len·m + N·len) distance work and up to `N·len` pow calls; no allocation once `ws` has
    /// room for the rules and actions.
    ///
    /// # Errors
    /// `state.len() != m - 1`, or `actions` was built for another engine configuration.
    pub fn action_values<'w>(
        &self,
        state: &[f64],
        actions: &ActionSet,
        policy: ExactHit,
        ws: &'w mut Workspace,
    ) -> Result<&'w [f64], FiveError> {
        let a = self.state_dims();
        self.check_len(state.len(), a)?;
        self.check_actions(actions)?;
        self.fill_point(state, &mut ws.point);
        let n = self.len();
        ws.sq.clear();
        ws.neg.clear();
        for r in 0..n {
            let acc = self.rule_acc(r, &ws.point, a);
            ws.sq.push(acc.sq);
            ws.neg.push(acc.neg);
        }
        ws.action_q.clear();
        for (&ai, &av) in actions.idx.iter().zip(&actions.ve) {
            let (sq, neg) = (&ws.sq, &ws.neg);
            let q = self.conclude_streaming(policy, &mut ws.dist, |r| {
                let mut acc = Acc {
                    sq: sq[r],
                    neg: neg[r],
                };
                self.add_term(&mut acc, a, r, ai, av);
                acc.distance()
            });
            ws.action_q.push(q);
        }
        Ok(&ws.action_q)
    }

    /// The distances of every rule in `rules` to the points `(state, A[i])`, rule by rule:
    /// `each(r, d)` with `d[i]` the distance of rule `r` to `(state, A[i])`, equal bit for bit
    /// to [`Engine::rule_distance`] of that point. The state is snapped once and each rule's
    /// state terms summed once, as in [`Engine::action_values`]. O(|rules|·(m + N)).
    ///
    /// # Errors
    /// `state.len() != m - 1`, `rules` beyond the rule count, or `actions` built for another
    /// engine configuration.
    pub fn action_distances(
        &self,
        state: &[f64],
        actions: &ActionSet,
        rules: std::ops::Range<usize>,
        ws: &mut Workspace,
        mut each: impl FnMut(usize, &[f64]),
    ) -> Result<(), FiveError> {
        let a = self.state_dims();
        self.check_len(state.len(), a)?;
        self.check_actions(actions)?;
        if rules.end > self.len() {
            return Err(FiveError::RuleOutOfRange {
                index: rules.end - 1,
                len: self.len(),
            });
        }
        self.fill_point(state, &mut ws.point);
        // Cumulative action terms with every action on the grid: `d = sqrt(S_r + t²)` for
        // each action, as add_term and distance compute it, in a loop without branches.
        let plain = self.modes[a] == VeMode::Cumulative && !actions.idx.contains(&DONT_CARE);
        let col = &self.cols[a];
        for r in rules {
            let acc = self.rule_acc(r, &ws.point, a);
            ws.dist.clear();
            if plain && acc.neg == 0.0 && col.idx[r] != DONT_CARE {
                let ve = col.ve[r];
                ws.dist.extend(actions.ve.iter().map(|&av| {
                    let t = ve - av;
                    (acc.sq + t * t).sqrt()
                }));
            } else {
                ws.dist
                    .extend(actions.idx.iter().zip(&actions.ve).map(|(&ai, &av)| {
                        let mut acc = acc;
                        self.add_term(&mut acc, a, r, ai, av);
                        acc.distance()
                    }));
            }
            each(r, &ws.dist);
        }
        Ok(())
    }

    /// Greedy action (docs/friq-spec.md 3.5): `(i, Q(state, A[i]))` for the first maximum over
    /// [`Engine::action_values`]; a later action replaces the incumbent only when strictly
    /// greater, and NaN never wins (the incumbent starts at `-inf`, index 0). When every value
    /// is NaN (e.g. an empty rule base) the result is `(0, NaN)`. The returned q is the value
    /// the learner uses as `Qp` (3.6). Same complexity as [`Engine::action_values`].
    ///
    /// # Errors
    /// As [`Engine::action_values`].
    pub fn best_action(
        &self,
        state: &[f64],
        actions: &ActionSet,
        policy: ExactHit,
        ws: &mut Workspace,
    ) -> Result<(usize, f64), FiveError> {
        Ok(first_max(self.action_values(state, actions, policy, ws)?))
    }

    // ----- internals -----

    fn check_len(&self, got: usize, expected: usize) -> Result<(), FiveError> {
        if got == expected {
            Ok(())
        } else {
            Err(FiveError::DimensionMismatch { expected, got })
        }
    }

    fn check_rule(&self, index: usize) -> Result<(), FiveError> {
        if index < self.len() {
            Ok(())
        } else {
            Err(FiveError::RuleOutOfRange {
                index,
                len: self.len(),
            })
        }
    }

    fn check_antecedents(&self, antecedents: &[f64]) -> Result<(), FiveError> {
        self.check_len(antecedents.len(), self.dims())?;
        match antecedents.iter().position(|a| a.is_infinite()) {
            Some(dim) => Err(FiveError::InfiniteAntecedent {
                dim,
                value: antecedents[dim],
            }),
            None => Ok(()),
        }
    }

    /// Whether `(i, v)` is what snapping gives in dimension `k` for some coordinate.
    fn fits(&self, k: usize, i: usize, v: f64) -> bool {
        if i == DONT_CARE {
            v.is_nan()
        } else {
            self.envs[k]
                .values()
                .get(i)
                .is_some_and(|&x| x.to_bits() == v.to_bits())
        }
    }

    fn check_point(&self, point: &SnappedPoint) -> Result<(), FiveError> {
        self.check_len(point.len(), self.dims())?;
        let fits = (0..self.dims()).all(|k| self.fits(k, point.idx[k], point.ve[k]));
        if fits {
            Ok(())
        } else {
            Err(FiveError::ForeignInput("snapped point"))
        }
    }

    fn check_actions(&self, actions: &ActionSet) -> Result<(), FiveError> {
        let a = self.state_dims();
        let fits = actions.path == self.path
            && actions
                .idx
                .iter()
                .zip(&actions.ve)
                .all(|(&i, &v)| self.fits(a, i, v));
        if fits {
            Ok(())
        } else {
            Err(FiveError::ForeignInput("action set"))
        }
    }

    /// Universe index and VE value of coordinate `x` in dimension `k`.
    #[inline]
    fn snap_coord(&self, k: usize, x: f64) -> (usize, f64) {
        if x.is_nan() {
            (DONT_CARE, f64::NAN)
        } else {
            let env = &self.envs[k];
            let i = env.snap(x, self.path);
            (i, env.values()[i])
        }
    }

    /// Snaps the leading `x.len()` dimensions into `out`.
    fn fill_point(&self, x: &[f64], out: &mut SnappedPoint) {
        out.idx.clear();
        out.ve.clear();
        for (k, &v) in x.iter().enumerate() {
            let (i, e) = self.snap_coord(k, v);
            out.idx.push(i);
            out.ve.push(e);
        }
    }

    /// Adds dimension `k`'s term of rule `r` against a query coordinate snapped to `(qi, qv)`;
    /// nothing for "don't care" on either side (δ = 0, and adding 0.0 would not change the sum).
    #[inline]
    fn add_term(&self, acc: &mut Acc, k: usize, r: usize, qi: usize, qv: f64) {
        let col = &self.cols[k];
        let ri = col.idx[r];
        if qi == DONT_CARE || ri == DONT_CARE {
            return;
        }
        match self.modes[k] {
            VeMode::Cumulative => acc.add_difference(col.ve[r] - qv),
            VeMode::PerInterval => acc.add_delta(self.envs[k].delta_between(ri, qi)),
        }
    }

    /// The accumulated terms of rule `r` over dimensions `0..dims`, `k` ascending.
    #[inline]
    fn rule_acc(&self, r: usize, point: &SnappedPoint, dims: usize) -> Acc {
        let mut acc = Acc::ZERO;
        for k in 0..dims {
            self.add_term(&mut acc, k, r, point.idx[k], point.ve[k]);
        }
        acc
    }

    fn fill_distances(&self, point: &SnappedPoint, dist: &mut Vec<f64>) {
        let m = self.dims();
        dist.clear();
        dist.extend((0..self.len()).map(|r| self.rule_acc(r, point, m).distance()));
    }

    fn infer_point(&self, point: &SnappedPoint, policy: ExactHit, dist: &mut Vec<f64>) -> f64 {
        let m = self.dims();
        self.conclude_streaming(policy, dist, |r| self.rule_acc(r, point, m).distance())
    }

    /// Computes `d_r` in rule-base order into `dist`; with [`ExactHit::First`] returns at the
    /// first zero distance, otherwise concludes over all distances.
    #[inline]
    fn conclude_streaming(
        &self,
        policy: ExactHit,
        dist: &mut Vec<f64>,
        distance: impl Fn(usize) -> f64,
    ) -> f64 {
        dist.clear();
        dist.reserve(self.len());
        for r in 0..self.len() {
            let d = distance(r);
            if d == 0.0 && policy == ExactHit::First {
                return self.q[r];
            }
            dist.push(d);
        }
        self.conclude(dist, policy)
    }

    /// docs/friq-spec.md 2.9 over a full distance vector.
    fn conclude(&self, dist: &[f64], policy: ExactHit) -> f64 {
        match dist.iter().position(|&d| d == 0.0) {
            Some(first) => self.exact_value(first, policy, |r| dist[r] == 0.0),
            None => {
                let any_pos = dist.iter().any(|&d| d > 0.0);
                self.shepard(dist.iter().map(|&d| self.weight(d, any_pos)))
            }
        }
    }

    /// Exact-hit conclusion from the first hit `first` and a hit predicate.
    fn exact_value(&self, first: usize, policy: ExactHit, is_hit: impl Fn(usize) -> bool) -> f64 {
        match policy {
            ExactHit::First => self.q[first],
            ExactHit::Mean | ExactHit::Sum => {
                let rest = || (first + 1..self.len()).filter(|&r| is_hit(r));
                let (sum, count) =
                    rest().fold((self.q[first], 1usize), |(s, n), r| (s + self.q[r], n + 1));
                match policy {
                    // Finite q have a finite mean, also where their sum overflows.
                    ExactHit::Mean if !sum.is_finite() => {
                        let hits = std::iter::once(first).chain(rest());
                        crate::number::mean(hits.map(|r| self.q[r]))
                    }
                    ExactHit::Mean => sum / count as f64,
                    _ => sum,
                }
            }
        }
    }

    /// `w = 1/|d|^P`, with a negative `d` read as `+inf` when some distance is positive.
    #[inline]
    fn weight(&self, d: f64, any_positive: bool) -> f64 {
        let d = if any_positive && d < 0.0 {
            f64::INFINITY
        } else {
            d
        };
        1.0 / super::power::pow(d.abs(), self.power)
    }

    /// Shepard sums in one loop in rule-base order; NaN when the weight sum is 0. When `Σ w·q`
    /// overflows (q near the largest f64), the normalised weights are summed instead
    /// ([`shepard_scaled`]); every finite answer keeps its bits.
    #[inline]
    fn shepard(&self, weights: impl Iterator<Item = f64> + Clone) -> f64 {
        let mut vagc = 0.0;
        let mut ws = 0.0;
        for (w, &q) in weights.clone().zip(&self.q) {
            vagc += w * q;
            ws += w;
        }
        if ws == 0.0 {
            f64::NAN
        } else if vagc.is_finite() {
            vagc / ws
        } else {
            shepard_scaled(weights.zip(self.q.iter().copied()), ws)
        }
    }

    fn weights_from(&self, dist: &[f64], out: &mut Vec<f64>) -> Hit {
        out.clear();
        if let Some(first) = dist.iter().position(|&d| d == 0.0) {
            out.extend(dist.iter().map(|&d| if d == 0.0 { 1.0 } else { 0.0 }));
            let count = dist.iter().filter(|&&d| d == 0.0).count();
            return Hit::Exact { first, count };
        }
        let any_pos = dist.iter().any(|&d| d > 0.0);
        let mut weight_sum = 0.0;
        out.extend(dist.iter().map(|&d| {
            let w = self.weight(d, any_pos);
            weight_sum += w;
            w
        }));
        Hit::Interpolated { weight_sum }
    }
}

/// `Σ (w_r/ws)·q_r` in rule-base order: a convex combination of the q, so every partial sum
/// stays within the largest |q| and nothing overflows. The fallback of a Shepard sum whose
/// `Σ w·q` overflowed (docs/friq-spec.md 2.9; friq's choice, the reference returns inf).
pub fn shepard_scaled(pairs: impl Iterator<Item = (f64, f64)>, ws: f64) -> f64 {
    pairs.fold(0.0, |acc, (w, q)| acc + (w / ws) * q)
}
