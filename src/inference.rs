//! A rule-base as a FIVE engine, and the questions a user asks it.
//!
//! [`Interpolator`] builds the per-dimension vague environments from the model (universe,
//! scaling, FRIQ-SPEC.md 2.1-2.5), loads the rules in rule-base order and answers: q for every
//! action at a state with the best action and the rules that carry the answer, or the one
//! interpolated q at a full state-action point.

use serde::Serialize;

use crate::error::{Error, ErrorKind};
use crate::five::{self, ActionSet, Engine, ExactHit, Hit, SnapPath, VagueEnv, Workspace};
use crate::model::{Dimension, FuzzySet, RuleBase, Scaling, UniverseSpec};

/// Which FIVE path answers queries (FRIQ-SPEC.md 2.6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Path {
    /// The fast path when every dimension allows it (fixed-step universe, constant
    /// steepness), else the general one.
    #[default]
    Auto,
    /// \[M\] general snapping: any universe and scaling.
    General,
    /// \[C\] fixres snapping, as the reference implementation.
    Fast,
}

/// The vague environment of one dimension.
pub fn vague_env(d: &Dimension) -> Result<VagueEnv, Error> {
    let err = |e: five::FiveError| {
        Error::new(
            ErrorKind::InvalidValue,
            format!("dimension `{}`: {e}", d.name),
        )
    };
    let universe = match &d.universe {
        UniverseSpec::Range { min, max, step } => five::Universe::fixed_step(*min, *max, *step),
        UniverseSpec::Points(p) => five::Universe::from_points(p.clone()),
    }
    .map_err(err)?;
    match d.scaling {
        Scaling::Constant(s) => VagueEnv::constant(universe, s),
        Scaling::Terms => {
            let sets: Vec<five::FuzzySet> = d
                .terms
                .iter()
                .filter_map(|t| t.set.as_ref())
                .map(|s| match *s {
                    FuzzySet::Triangle([a, b, c]) => five::FuzzySet::Triangle(a, b, c),
                    FuzzySet::Trapezoid([a, b, c, e]) => five::FuzzySet::Trapezoid(a, b, c, e),
                })
                .collect();
            five::ScalingFunction::from_sets(&sets)
                .and_then(|f| VagueEnv::new(universe, &f, five::Sampling::Linear))
        }
    }
    .map_err(err)
}

/// A rule-base loaded into FIVE.
#[derive(Debug, Clone)]
pub struct Interpolator {
    engine: Engine,
    actions: ActionSet,
    policy: ExactHit,
}

/// The answer at a state: q per action, the best action and the rules behind it.
#[derive(Debug, Clone, Serialize)]
pub struct StateAnswer {
    /// q of every action term, in the action dimension's order.
    pub q: Vec<f64>,
    /// Index of the best action: the first maximum (FRIQ-SPEC.md 3.5).
    pub best: usize,
    /// The rules with the largest normalised weight at (state, best action), largest first.
    pub contributions: Vec<Contribution>,
}

/// One rule's share of an interpolated answer.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Contribution {
    /// 0-based rule index in rule-base order.
    pub rule: usize,
    /// Normalised weight w_r / Σw (1 for an exact hit, FRIQ-SPEC.md 2.10).
    pub weight: f64,
}

impl Interpolator {
    /// Load a rule-base. Shepard power from the settings (default m), exact hits answered by the
    /// first hitting rule as the reference does (FRIQ-SPEC.md 2.9).
    pub fn new(rb: &RuleBase, path: Path) -> Result<Interpolator, Error> {
        let envs = rb
            .dimensions()
            .map(vague_env)
            .collect::<Result<Vec<_>, _>>()?;
        let err = |e: five::FiveError| {
            Error::new(
                ErrorKind::InvalidValue,
                format!("rule-base `{}`: {e}", rb.name),
            )
        };
        let mut engine = Engine::new(envs)
            .and_then(|e| e.with_power(rb.shepard_power()))
            .map_err(err)?;
        let snap = match path {
            Path::General => SnapPath::General,
            Path::Fast => SnapPath::Fast,
            Path::Auto if engine.supports_fast_path() => SnapPath::Fast,
            Path::Auto => SnapPath::General,
        };
        engine = engine.with_snap_path(snap).map_err(err)?;
        engine.reserve(rb.rules.len());
        let mut point = Vec::with_capacity(rb.antecedent_dims());
        for r in &rb.rules {
            point.clear();
            point.extend(r.antecedents());
            engine.push_rule(&point, r.q).map_err(err)?;
        }
        let actions = engine.action_set(&rb.action.grid()).map_err(err)?;
        Ok(Interpolator {
            engine,
            actions,
            policy: ExactHit::First,
        })
    }

    /// The FIVE engine.
    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    /// The engine and the snapped action grid, for callers that change the rules (learning).
    pub fn into_parts(self) -> (Engine, ActionSet) {
        (self.engine, self.actions)
    }

    /// The snapped action grid.
    pub fn actions(&self) -> &ActionSet {
        &self.actions
    }

    /// A workspace sized for this rule-base.
    pub fn workspace(&self) -> Workspace {
        self.engine.workspace()
    }

    /// The one interpolated q at a state-action point, by the engine's path.
    pub fn q_at(&self, point: &[f64], ws: &mut Workspace) -> Result<f64, Error> {
        self.engine
            .infer(point, self.policy, ws)
            .map_err(query_error)
    }

    /// q of every action at a state, the best action, and the `top` rules with the largest
    /// weight at (state, best action).
    pub fn at_state(
        &self,
        state: &[f64],
        top: usize,
        ws: &mut Workspace,
    ) -> Result<StateAnswer, Error> {
        let q = self
            .engine
            .action_values(state, &self.actions, self.policy, ws)
            .map_err(query_error)?
            .to_vec();
        // First maximum; NaN never wins (FRIQ-SPEC.md 3.5).
        let mut best = 0;
        let mut best_q = f64::NEG_INFINITY;
        for (i, v) in q.iter().enumerate() {
            if *v > best_q {
                best = i;
                best_q = *v;
            }
        }
        let mut point = state.to_vec();
        point.push(self.actions.values()[best]);
        let contributions = self.contributions(&point, top, ws)?;
        Ok(StateAnswer {
            q,
            best,
            contributions,
        })
    }

    /// The `top` rules by normalised weight at a point, largest first (ties by rule order).
    pub fn contributions(
        &self,
        point: &[f64],
        top: usize,
        ws: &mut Workspace,
    ) -> Result<Vec<Contribution>, Error> {
        let mut w = Vec::new();
        let hit = self
            .engine
            .normalized_weights(point, ws, &mut w)
            .map_err(query_error)?;
        let mut list: Vec<Contribution> = match hit {
            // The reference answers an exact hit with the first hitting rule alone.
            Hit::Exact { first, .. } => vec![Contribution {
                rule: first,
                weight: 1.0,
            }],
            Hit::Interpolated { .. } => w
                .iter()
                .enumerate()
                .filter(|(_, w)| **w > 0.0)
                .map(|(rule, weight)| Contribution {
                    rule,
                    weight: *weight,
                })
                .collect(),
        };
        list.sort_by(|a, b| b.weight.total_cmp(&a.weight).then(a.rule.cmp(&b.rule)));
        list.truncate(top);
        Ok(list)
    }
}

fn query_error(e: five::FiveError) -> Error {
    Error::new(ErrorKind::InvalidValue, format!("query: {e}"))
}
