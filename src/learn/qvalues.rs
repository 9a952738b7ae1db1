//! Where the learner's Q values come from: the FIVE engine directly, or the weight cache.
//!
//! Both answer the three questions of docs/friq-spec.md 3.5–3.6 over all rules — Q at every
//! action, Q at one action, and the normalised weights — with the same bits; the direct path
//! is the baseline the cache is tested and timed against.

use crate::five::{ActionSet, Engine, ExactHit, Hit, Workspace};

use super::cache::{QCache, Row, Rules};

/// How Q values are computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Backend {
    /// The weight cache ([`QCache`]); falls back to [`Backend::Direct`] when the engine has
    /// a dimension in per-interval VE mode.
    #[default]
    Cached,
    /// Every query recomputes distances and powers ([`Engine::action_values`],
    /// [`Engine::infer`]): the uncached baseline.
    Direct,
}

/// A Q source over all rules of an engine.
#[derive(Debug, Clone)]
pub(crate) enum QValues {
    Direct {
        ws: Workspace,
        x: Vec<f64>,
        policy: ExactHit,
    },
    Cached(QCache),
}

impl QValues {
    /// The source for `engine` with `actions`, answering exact hits by `policy`
    /// ([`LearnConfig::exact_hit`](super::LearnConfig::exact_hit) of the run).
    pub(crate) fn new(
        backend: Backend,
        engine: &Engine,
        actions: &ActionSet,
        policy: ExactHit,
    ) -> QValues {
        match backend {
            Backend::Cached if QCache::supports(engine) => {
                QValues::Cached(QCache::new(engine, actions).with_exact_hit(policy))
            }
            _ => QValues::Direct {
                ws: engine.workspace(),
                x: vec![0.0; engine.dims()],
                policy,
            },
        }
    }

    /// The weight cache, if any, holding at most `limit` bytes ([`QCache::with_limit`]);
    /// call before the first query. Results are the same at any limit.
    pub(crate) fn with_cache_limit(self, limit: usize) -> QValues {
        match self {
            QValues::Cached(c) => QValues::Cached(c.limited(limit)),
            direct => direct,
        }
    }

    /// The weight cache, if the cache is in use.
    pub(crate) fn cache(&self) -> Option<&QCache> {
        match self {
            QValues::Cached(c) => Some(c),
            QValues::Direct { .. } => None,
        }
    }

    /// The engine's rules from `keep` on were replaced: [`QCache::relayout`], when the cache
    /// is in use (the direct path keeps nothing).
    pub(crate) fn relayout(&mut self, keep: usize, rows: &[Row<'_>]) {
        if let QValues::Cached(c) = self {
            c.relayout(keep, rows);
        }
    }

    /// [`QCache::clear`], when the cache is in use: every answer recomputed from here.
    pub(crate) fn clear(&mut self) {
        if let QValues::Cached(c) = self {
            c.clear();
        }
    }

    /// [`QCache::adopt`], when the cache is in use.
    pub(crate) fn adopt(&mut self, donor: &QCache, rows: &[Row<'_>]) {
        if let QValues::Cached(c) = self {
            c.adopt(donor, rows);
        }
    }

    /// The backend actually in use.
    pub(crate) fn backend(&self) -> Backend {
        match self {
            QValues::Direct { .. } => Backend::Direct,
            QValues::Cached(_) => Backend::Cached,
        }
    }

    /// `Q(state, A[i])` for every action.
    pub(crate) fn action_values(
        &mut self,
        engine: &Engine,
        actions: &ActionSet,
        state: &[f64],
    ) -> &[f64] {
        match self {
            QValues::Direct { ws, policy, .. } => engine
                .action_values(state, actions, *policy, ws)
                .expect("the state has the engine's state dimensions"),
            QValues::Cached(c) => c.action_values(engine, actions, state, Rules::All),
        }
    }

    /// `Q(state, A[action])`.
    pub(crate) fn value(
        &mut self,
        engine: &Engine,
        actions: &ActionSet,
        state: &[f64],
        action: usize,
    ) -> f64 {
        match self {
            QValues::Direct { ws, x, policy } => {
                fill_point(x, state, actions.values()[action]);
                engine
                    .infer(x, *policy, ws)
                    .expect("the point has the engine's dimensions")
            }
            QValues::Cached(c) => c.value(engine, actions, state, action),
        }
    }

    /// The first exact hit at `(state, A[action])`, or `None` with the normalised weights in
    /// `out` (docs/friq-spec.md 2.10).
    pub(crate) fn normalized_weights(
        &mut self,
        engine: &Engine,
        actions: &ActionSet,
        state: &[f64],
        action: usize,
        out: &mut Vec<f64>,
    ) -> Option<usize> {
        match self {
            QValues::Direct { ws, x, .. } => {
                fill_point(x, state, actions.values()[action]);
                match engine
                    .normalized_weights(x, ws, out)
                    .expect("the point has the engine's dimensions")
                {
                    Hit::Exact { first, .. } => Some(first),
                    Hit::Interpolated { .. } => None,
                }
            }
            QValues::Cached(c) => c.normalized_weights(engine, actions, state, action, out),
        }
    }
}

/// `x = (state, action)`.
fn fill_point(x: &mut [f64], state: &[f64], action: f64) {
    x[..state.len()].copy_from_slice(state);
    x[state.len()] = action;
}
