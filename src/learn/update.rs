//! The update after every step (docs/friq-spec.md 3.6), with the rule insertion of 3.7.
//!
//! ```text
//! Qn = FIVE(sq, a); dQ = α·((r + γ·Qp) − Qn)
//! if dQ > B+ or dQ < B-:
//!     p* = closest possible position of (sq, a)
//!     if no rule hits p*: append (p*, FIVE(p*) + dQ); new = true; return
//!     new = false
//! limit = n_rules − (new ? 1 : 0)
//! exact hit h of (sq, a): q_h = Qn + dQ if h < limit; return   (clean: every hitting h)
//! w = normalised weights over all rules; q_i = Qn + dQ·w_i for i < limit with w_i > 0.05
//! ```
//!
//! Reference mode keeps the quirks: the consequents are overwritten with `Qn + dQ·w_i` (Q8),
//! a terminal step still bootstraps on `Qp` (Q7), and the `new` flag (skip_rules = 1, Q5)
//! lives for the whole construction run, so the newest rule is not written by an ordinary
//! update until the next insertion attempt. Clean mode adds `dQ·w_i` to the consequents
//! (the paper's eq. 9), drops `γ·Qp` on terminal steps, never skips a rule, and on an exact
//! hit adds `dQ` to every hitting rule (their mean is the answer there, Q9).
//!
//! An update that would make a q infinite (a reward near the largest number, or q growing to
//! about r / (1 - γ)) changes nothing and says so ([`QOutOfRange`]): every q written is
//! finite. The check bounds every written value by `max(|Qn|, |q_i|) + |dQ|` before writing.

use std::collections::HashSet;

use crate::five::{ActionSet, Engine, ExactHit, Workspace};
use crate::model::Compat;

use super::config::LearnConfig;
use super::episode::{QOutOfRange, Transition};
use super::hasher::BuildKeyHasher;
use super::position::InsertionGrids;
use super::qvalues::QValues;

/// Normalised weights at or below this are not updated (docs/friq-spec.md 3.6).
const MIN_WEIGHT: f64 = 0.05;

/// What an update records about the rules it writes. The single learner records nothing
/// (`()`, compiled away); parallel agents count writes per rule for the merge
/// ([`Visits`], docs/friq-spec.md 9).
pub(crate) trait Writes: Clone + std::fmt::Debug + Send {
    /// The write counters of rules `0..len`, if writes are counted.
    fn counts(&mut self, len: usize) -> Option<&mut [u64]>;
}

impl Writes for () {
    #[inline(always)]
    fn counts(&mut self, _len: usize) -> Option<&mut [u64]> {
        None
    }
}

/// Writes per rule since the last merge: how often each rule's q was set by an update, an
/// appended rule counting its insertion (docs/friq-spec.md 9).
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Visits(pub Vec<u64>);

impl Writes for Visits {
    #[inline]
    fn counts(&mut self, len: usize) -> Option<&mut [u64]> {
        if self.0.len() < len {
            self.0.resize(len, 0);
        }
        Some(&mut self.0[..len])
    }
}

/// The update's state across steps and episodes.
#[derive(Debug, Clone)]
pub(crate) struct Updater<W: Writes = ()> {
    grids: InsertionGrids,
    /// The reference's `new` flag: the last insertion attempt appended a rule.
    new: bool,
    /// The antecedent bits of every rule: a position found here certainly has a rule at
    /// distance 0, which answers most insertion attempts without a pass over the rules.
    /// Looked up, never iterated: a fixed hash changes no result.
    positions: HashSet<Box<[u64]>, BuildKeyHasher>,
    position: Vec<f64>,
    key: Vec<u64>,
    weights: Vec<f64>,
    ws: Workspace,
    writes: W,
}

impl<W: Writes + Default> Updater<W> {
    pub(crate) fn new(grids: InsertionGrids, engine: &Engine) -> Updater<W> {
        Updater {
            grids,
            new: false,
            positions: positions(engine),
            position: Vec::with_capacity(engine.dims()),
            key: Vec::with_capacity(engine.dims()),
            weights: Vec::with_capacity(engine.len()),
            ws: engine.workspace(),
            writes: W::default(),
        }
    }
}

impl<W: Writes> Updater<W> {
    /// The insertion grids as refined so far.
    pub(crate) fn grids(&self) -> &InsertionGrids {
        &self.grids
    }

    /// What the updates recorded.
    pub(crate) fn writes(&self) -> &W {
        &self.writes
    }

    /// What the updates recorded, to reset.
    pub(crate) fn writes_mut(&mut self) -> &mut W {
        &mut self.writes
    }

    /// Forget the positions of the rules from `keep` on of `engine`, which are about to be
    /// replaced: call it before the engine changes, and [`Updater::rebase`] after.
    /// O((len − keep)·m).
    pub(crate) fn forget(&mut self, engine: &Engine, keep: usize) {
        for r in keep..engine.len() {
            let point = engine.antecedents(r).expect("a rule index");
            self.key.clear();
            self.key.extend(point.iter().map(|v| v.to_bits()));
            self.positions.remove(&self.key[..]);
        }
    }

    /// Continue from a merged rule-base (docs/friq-spec.md 9): `engine` now holds it, the
    /// same as before up to `keep` (whose later rules [`Updater::forget`] has forgotten),
    /// and `grids` are the merged insertion grids. The `new` flag of Q5 is cleared: the
    /// merged base has no rule this learner appended last. O((len − keep)·m): the positions
    /// set is what it would be built anew, since a rule is appended only where none is.
    pub(crate) fn rebase(&mut self, engine: &Engine, grids: InsertionGrids, keep: usize) {
        self.grids = grids;
        self.new = false;
        self.positions.extend(
            (keep..engine.len()).map(|r| bits(&engine.antecedents(r).expect("a rule index"))),
        );
        debug_assert!(
            self.positions == positions(engine),
            "positions of the merged base"
        );
    }

    /// One update; returns whether a rule was appended. O(len·m) plus the Q queries.
    ///
    /// # Errors
    /// A q it would write is not a finite number: then nothing changed.
    pub(crate) fn update(
        &mut self,
        config: &LearnConfig,
        engine: &mut Engine,
        q: &mut QValues,
        actions: &ActionSet,
        t: &Transition<'_>,
    ) -> Result<bool, QOutOfRange> {
        let clean = config.compat() == Compat::Clean;
        let qn = q.value(engine, actions, t.state, t.action);
        let target = if clean && t.terminated {
            t.reward
        } else {
            t.reward + config.gamma() * t.next_q
        };
        let dq = config.alpha() * (target - qn);
        if !(qn.abs() + dq.abs()).is_finite() {
            return Err(QOutOfRange(qn + dq));
        }
        if dq > config.insert_above() || dq < config.insert_below() {
            if self.insert(engine, actions.values()[t.action], t.state, dq)? {
                self.new = true;
                if let Some(c) = self.writes.counts(engine.len()) {
                    c[engine.len() - 1] += 1;
                }
                return Ok(true);
            }
            self.new = false;
        }
        let limit = engine.len() - usize::from(self.new && !clean);
        let write = |old: f64, w: f64| if clean { old + dq * w } else { qn + dq * w };
        let hit = q.normalized_weights(engine, actions, t.state, t.action, &mut self.weights);
        if clean {
            // Each written q is `q_i + dQ·w_i` with w_i <= 1: bounded by |q_i| + |dQ|.
            let largest = engine.qs()[..limit]
                .iter()
                .zip(&self.weights)
                .filter(|&(_, &w)| w > MIN_WEIGHT)
                .fold(0.0f64, |m, (q, _)| m.max(q.abs()));
            if !(largest + dq.abs()).is_finite() {
                return Err(QOutOfRange(largest.copysign(dq) + dq));
            }
        }
        let qs = engine.qs_mut();
        match hit {
            // Reference: only the first hit moves (Q9), `Qn + dQ` (dQ·1 is dQ bit for bit).
            Some(h) if !clean => {
                if h < limit {
                    qs[h] = write(qs[h], 1.0);
                    if let Some(c) = self.writes.counts(h + 1) {
                        c[h] += 1;
                    }
                }
            }
            // Clean: the weights are 1 at every hitting rule and 0 elsewhere, so the loop
            // below moves each hitting rule by dQ and the mean they answer moves by dQ
            // (docs/friq-spec.md 3.6, Q9).
            _ => {
                let weighted = qs[..limit].iter_mut().zip(&self.weights);
                match self.writes.counts(limit) {
                    None => {
                        for (qi, &w) in weighted {
                            if w > MIN_WEIGHT {
                                *qi = write(*qi, w);
                            }
                        }
                    }
                    Some(counts) => {
                        // Without branches, so that it vectorises: the select keeps the old
                        // q bit for bit where the rule does not move.
                        for ((qi, &w), c) in weighted.zip(counts) {
                            let moves = w > MIN_WEIGHT;
                            let moved = write(*qi, w);
                            *qi = if moves { moved } else { *qi };
                            *c += u64::from(moves);
                        }
                    }
                }
            }
        }
        Ok(false)
    }

    /// Appends a rule at the closest possible position of `(state, action)` unless a rule
    /// hits it exactly; its q is `FIVE(p*) + dQ` on the rule-base before appending.
    ///
    /// # Errors
    /// That q is not a finite number: nothing is appended.
    fn insert(
        &mut self,
        engine: &mut Engine,
        action: f64,
        state: &[f64],
        dq: f64,
    ) -> Result<bool, QOutOfRange> {
        self.grids.position(state, action, &mut self.position);
        let p = &self.position;
        self.key.clear();
        self.key.extend(p.iter().map(|v| v.to_bits()));
        // Bit-equal antecedents are at distance 0; otherwise ask FIVE (same cell, don't-care).
        let exists = self.positions.contains(&self.key[..])
            || engine
                .first_exact_hit(p, &mut self.ws)
                .expect("the position has the engine's dimensions")
                .is_some();
        if exists {
            return Ok(false);
        }
        let q0 = engine
            .infer(p, ExactHit::First, &mut self.ws)
            .expect("the position has the engine's dimensions");
        if !(q0 + dq).is_finite() {
            return Err(QOutOfRange(q0 + dq));
        }
        engine
            .push_rule(p, q0 + dq)
            .expect("grid positions are finite");
        self.positions.insert(self.key.as_slice().into());
        Ok(true)
    }
}

/// The antecedent bits of every rule of `engine`.
fn positions(engine: &Engine) -> HashSet<Box<[u64]>, BuildKeyHasher> {
    (0..engine.len())
        .map(|r| bits(&engine.antecedents(r).expect("a rule index")))
        .collect()
}

/// The bits of a point, as a set key.
fn bits(point: &[f64]) -> Box<[u64]> {
    point.iter().map(|v| v.to_bits()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inference::{EnginePath, Interpolator};
    use crate::learn::problem::Problem;
    use crate::learn::qvalues::Backend;
    use crate::model::{SettingName, SettingValue};

    struct Setup {
        config: LearnConfig,
        engine: Engine,
        actions: ActionSet,
        q: QValues,
        updater: Updater,
    }

    /// Mountain car's seed (docs/friq-spec.md 4.2): 8 corner rules with q = 0, α = 0.5,
    /// B+ = 1, B- = -4.
    fn setup(compat: &str) -> Setup {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("rulebases/mountaincar.frb");
        let mut rb = crate::check::load(&path).unwrap();
        rb.settings
            .set(SettingName::CompatMode, SettingValue::Word(compat.into()));
        let problem = Problem::new(&rb).unwrap();
        let (engine, actions) = Interpolator::new(&rb, EnginePath::Auto)
            .unwrap()
            .into_parts();
        let grids = InsertionGrids::new(problem.grids(), problem.actions(), problem.action_step());
        Setup {
            q: QValues::new(
                Backend::Cached,
                &engine,
                &actions,
                problem.config().exact_hit(),
            ),
            config: problem.config().clone(),
            updater: Updater::new(grids, &engine),
            engine,
            actions,
        }
    }

    impl Setup {
        fn update(&mut self, state: &[f64], action: usize, reward: f64, terminal: bool) -> bool {
            self.try_update(state, action, reward, terminal).unwrap()
        }

        fn try_update(
            &mut self,
            state: &[f64],
            action: usize,
            reward: f64,
            terminal: bool,
        ) -> Result<bool, QOutOfRange> {
            let t = Transition {
                state,
                action,
                reward,
                next_q: 0.0,
                terminated: terminal,
            };
            self.updater.update(
                &self.config,
                &mut self.engine,
                &mut self.q,
                &self.actions,
                &t,
            )
        }
    }

    const S0: [f64; 2] = [-0.5, 0.0];
    const CELL: [f64; 2] = [-0.475, 0.014];

    #[test]
    fn an_update_beyond_the_range_of_numbers_changes_nothing() {
        for compat in ["reference", "clean"] {
            let mut s = setup(compat);
            // A reward near the largest number: dQ = 0.5·1.7e308 appends a finite rule.
            assert!(s.update(&S0, 0, 1.7e308, false), "{compat}");
            let (rules, qs) = (s.engine.len(), s.engine.qs().to_vec());
            // Once more at the same position: Qn + dQ = 0.85e308 + 0.5·(1.7e308 + 1.7e308
            // - 0.85e308) is beyond f64::MAX.
            let next = Transition {
                state: &CELL,
                action: 0,
                reward: 1.7e308,
                next_q: 1.7e308,
                terminated: false,
            };
            let refused = s
                .updater
                .update(&s.config, &mut s.engine, &mut s.q, &s.actions, &next);
            assert!(
                matches!(refused, Err(QOutOfRange(q)) if q.is_infinite()),
                "{compat}: {refused:?}"
            );
            assert_eq!(
                (s.engine.len(), s.engine.qs()),
                (rules, &qs[..]),
                "{compat}"
            );
            // An infinite reward is refused before it reaches a q.
            assert!(
                s.try_update(&S0, 1, f64::INFINITY, true).is_err(),
                "{compat}"
            );
            assert_eq!(s.engine.qs(), &qs[..], "{compat}");
            assert!(s.engine.qs().iter().all(|q| q.is_finite()));
        }
    }

    #[test]
    fn a_large_dq_appends_at_the_closest_position() {
        let mut s = setup("reference");
        // Qn = 0, dQ = 0.5·(-10 - 0) = -5 < B-: the first rule of docs/friq-spec.md 3.7.
        assert!(s.update(&S0, 0, -10.0, false));
        assert_eq!(s.engine.antecedents(8).unwrap(), [-0.475, 0.014, -1.0]);
        assert_eq!(s.engine.qs()[8], -5.0);
        // Another attempt at the same position changes q instead of appending.
        assert!(!s.update(&CELL, 0, 10.0, false));
        assert_eq!(s.engine.len(), 9);
        // Qn = -5, dQ = 0.5·(10 + 5) = 7.5: q = Qn + dQ.
        assert_eq!(s.engine.qs()[8], 2.5);
    }

    #[test]
    fn the_newest_rule_is_skipped_until_the_next_insertion_attempt() {
        for (compat, expected) in [("reference", -5.0), ("clean", -4.5)] {
            let mut s = setup(compat);
            s.update(&S0, 0, -10.0, false);
            // dQ = 0.5·(-4 - -5) = 0.5 is inside [B-, B+]: no insertion attempt, so in
            // reference mode the `new` flag still protects rule 8 (Q5).
            assert!(!s.update(&CELL, 0, -4.0, false));
            assert_eq!(s.engine.qs()[8], expected, "{compat}");
        }
    }

    #[test]
    fn reference_overwrites_and_clean_increments_the_weighted_rules() {
        for compat in ["reference", "clean"] {
            let mut s = setup(compat);
            s.engine
                .qs_mut()
                .iter_mut()
                .enumerate()
                .for_each(|(i, q)| *q = i as f64);
            let x = [-1.5, -0.07, 0.0];
            let mut ws = s.engine.workspace();
            let qn = s.engine.infer(&x, ExactHit::First, &mut ws).unwrap();
            let mut w = Vec::new();
            s.engine.normalized_weights(&x, &mut ws, &mut w).unwrap();
            let before = s.engine.qs().to_vec();
            // Terminal: clean mode drops γ·Qp (0 here anyway), reference bootstraps.
            s.update(&x[..2], 1, qn + 1.0, true);
            let dq = 0.5 * ((qn + 1.0) - qn);
            for (i, (&q, &wi)) in s.engine.qs().iter().zip(&w).enumerate() {
                let expected = match (wi > 0.05, compat) {
                    (false, _) => before[i],
                    (true, "reference") => qn + dq * wi,
                    (true, _) => before[i] + dq * wi,
                };
                assert_eq!(q, expected, "{compat} rule {i}");
            }
            assert!(w.iter().any(|&wi| wi > 0.05) && w.iter().any(|&wi| wi <= 0.05));
        }
    }

    #[test]
    fn an_exact_hit_of_duplicates_moves_every_hitting_rule_in_clean_mode() {
        // Two rules at CELL with action -1 (A[0]), q = 2 and 6; the 8 seed rules have q = 0.
        // Terminal, r = 5, α = 0.5 (no bootstrap term: Qp = 0).
        // clean: Qn = mean(2, 6) = 4, dQ = 0.5·(5 - 4) = 0.5, both move: 2.5 and 6.5 (mean
        // 4.5 = Qn + dQ). reference: Qn = 2 (first hit), dQ = 0.5·(5 - 2) = 1.5, the first
        // is overwritten with Qn + dQ = 3.5 and the duplicate keeps 6.
        let p = [CELL[0], CELL[1], -1.0];
        for (compat, expected) in [("clean", [2.5, 6.5]), ("reference", [3.5, 6.0])] {
            for backend in [Backend::Cached, Backend::Direct] {
                let mut s = setup(compat);
                s.engine.push_rule(&p, 2.0).unwrap();
                s.engine.push_rule(&p, 6.0).unwrap();
                let policy = s.config.exact_hit();
                s.q = QValues::new(backend, &s.engine, &s.actions, policy);
                assert!(!s.update(&CELL, 0, 5.0, true));
                assert_eq!(s.engine.qs()[8..], expected, "{compat} {backend:?}");
                assert!(s.engine.qs()[..8].iter().all(|&q| q == 0.0), "{compat}");
            }
        }
    }

    #[test]
    fn clean_mode_does_not_bootstrap_on_terminal_steps() {
        let mut s = setup("clean");
        s.update(&S0, 0, -10.0, false);
        let t = Transition {
            state: &CELL,
            action: 0,
            reward: -4.0,
            next_q: 100.0,
            terminated: true,
        };
        s.updater
            .update(&s.config, &mut s.engine, &mut s.q, &s.actions, &t)
            .unwrap();
        // dQ = 0.5·(-4 - -5) without γ·Qp.
        assert_eq!(s.engine.qs()[8], -4.5);
    }
}
