//! How `policy` turns an observation into the state learning chose actions in.
//!
//! A [`Quantisation`] describes the learner's quantiser ([`env::Quantiser::of`]) as data, so the
//! emitters print it without knowing environments: cart-pole's own rule (4.1), the generic grid
//! rule of 4.2 (mountain car, acrobot) in `compat = reference`, else the file's grid
//! (docs/friq-spec.md 9), also for a rule-base without an environment.

use crate::env;
pub(crate) use crate::env::AxisRule as Rule;
use crate::error::{Diagnostics, Error, ErrorKind};
use crate::model::RuleBase;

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
            env::Quantiser::Reference(env) => env.reference_quantisation().ok_or_else(|| {
                Error::new(
                    ErrorKind::InvalidValue,
                    format!(
                        "no quantiser for environment `{}` in code generation",
                        env.name()
                    ),
                )
            })?,
        }))
    }
}
