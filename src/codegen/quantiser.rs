//! How `policy` turns an observation into the state learning chose actions in.
//!
//! A [`Quantisation`] describes the learner's quantiser ([`env::Quantiser::of`]) as data, so the
//! emitters print it without knowing environments: cart-pole's own rule (4.1), the generic grid
//! rule of 4.2 (mountain car, acrobot) in `compat = reference`, else the file's grid
//! (docs/friq-spec.md 9), also for a rule-base without an environment.

use std::f64::consts::PI;

use crate::env::{self, StateGrid};
use crate::error::{Diagnostics, Error, ErrorKind};
use crate::learn::Problem;
use crate::model::RuleBase;

/// One state dimension's quantiser.
#[derive(Debug, Clone, PartialEq)]
pub enum Rule {
    /// -1 below 0, +1 above, 0 (and NaN) unchanged (cart-pole's x and θd, 4.1).
    Sign,
    /// Round half away from zero, then clamp to `[-limit, limit]` (cart-pole's xd).
    RoundClamp {
        /// The clamp bound.
        limit: f64,
    },
    /// `floor(v/step)·step`, clamped to `[-limit, limit]` (cart-pole's θ).
    FloorClamp {
        /// The quantisation step.
        step: f64,
        /// The clamp bound.
        limit: f64,
    },
    /// Spec 4.2: `i = round((v + |G[0]|)/ε)`, half away from zero, clamped to `[0, len-1]`
    /// in f64 (NaN goes to 0); the value is `G[i]`.
    Grid(StateGrid),
    /// The file's grid (docs/friq-spec.md 9, [`env::FileGrid`]): the nearest of the terms and
    /// the `resolution` lattice from the first term.
    Snap(env::grid::SnapAxis),
}

/// The quantiser of every state dimension, in state order.
#[derive(Debug, Clone, PartialEq)]
pub struct Quantisation(pub Vec<Rule>);

impl Quantisation {
    /// The quantiser friq's learner uses for `rb`: [`env::Quantiser::of`], the one rule
    /// shared with the learner, `friq infer --policy` and the Python package (a file without
    /// an environment quantises onto its own grid, docs/friq-spec.md 9).
    ///
    /// # Errors
    /// An environment friq does not know, or grids it cannot use.
    pub fn of(rb: &RuleBase) -> Result<Quantisation, Diagnostics> {
        let quantiser = env::Quantiser::of(rb)?;
        Ok(Quantisation(match &quantiser {
            env::Quantiser::Grid(grid) => {
                (0..grid.dims()).map(|k| Rule::Snap(grid.axis(k))).collect()
            }
            env::Quantiser::Reference(env) => reference(env.name(), rb)?,
        }))
    }
}

/// The reference quantiser of one of the paper's benchmarks (spec 4.1, 4.2).
fn reference(name: &str, rb: &RuleBase) -> Result<Vec<Rule>, Diagnostics> {
    Ok(match name {
        env::cartpole::NAME => vec![
            Rule::Sign,
            Rule::RoundClamp { limit: 1.0 },
            // π/60 and π/15 with π = M_PI (spec 4.1, Q12).
            Rule::FloorClamp {
                step: PI / 60.0,
                limit: PI / 15.0,
            },
            Rule::Sign,
        ],
        env::mountaincar::NAME | env::acrobot::NAME => {
            let problem = Problem::new(rb)?;
            problem.grids().iter().cloned().map(Rule::Grid).collect()
        }
        other => {
            return Err(Error::new(
                ErrorKind::InvalidValue,
                format!("no quantiser for environment `{other}` in code generation"),
            )
            .into());
        }
    })
}
