//! How `policy` turns an observation into the state learning chose actions in.
//!
//! A [`Quantiser`] describes the environment's quantiser (docs/friq-spec.md 4) as data, so the
//! emitters print it without knowing environments: cart-pole's own rule (4.1), the generic grid
//! rule of 4.2 (mountain car, acrobot), or none for a rule-base without an environment. A
//! rule-base that quantises onto its own grid only needs another [`Quantiser::of`] arm.

use std::f64::consts::PI;

use crate::env::{self, StateGrid};
use crate::error::{Error, ErrorKind};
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

/// The quantiser of every state dimension, or none.
#[derive(Debug, Clone, PartialEq)]
pub enum Quantiser {
    /// Observations are used as they are (the rule-base names no environment).
    Identity,
    /// One rule per state dimension, in state order.
    PerDimension(Vec<Rule>),
}

impl Quantiser {
    /// The quantiser friq's learner uses for `rb` (src/learn/problem.rs builds the same grids).
    ///
    /// # Errors
    /// An environment friq does not know, or grids it cannot use.
    pub fn of(rb: &RuleBase) -> Result<Quantiser, Error> {
        if rb.environment.is_none() {
            return Ok(Quantiser::Identity);
        }
        // The learner's own problem: the environment, its name and grids checked as learning
        // checks them.
        let problem =
            Problem::new(rb).map_err(|d| Error::new(ErrorKind::InvalidValue, d.to_string()))?;
        let grids = problem.grids().to_vec();
        let Some(name) = problem.reference_quantizer() else {
            return Ok(file_grid(&problem));
        };
        Ok(Quantiser::PerDimension(match name {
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
            env::mountaincar::NAME | env::acrobot::NAME | env::pong::NAME => {
                grids.into_iter().map(Rule::Grid).collect()
            }
            other => {
                return Err(Error::new(
                    ErrorKind::InvalidValue,
                    format!("no quantiser for environment `{other}` in code generation"),
                ));
            }
        }))
    }
}

/// The file's grid (docs/friq-spec.md 9): every dimension snaps onto its terms and lattice.
fn file_grid(problem: &Problem) -> Quantiser {
    let grid = env::FileGrid::new("file", problem.grids());
    Quantiser::PerDimension(match grid {
        Ok(grid) => (0..grid.dims()).map(|k| Rule::Snap(grid.axis(k))).collect(),
        // The problem's own grid was built from the same grids.
        Err(_) => unreachable!("the problem checked its grids"),
    })
}
