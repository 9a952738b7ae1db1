//! How observations become the states rules are looked up at ([`Quantiser`]).

use std::sync::Arc;

use super::{Environment, FileGrid, StateGrid};

/// How observations become the states rules are looked up at: the one rule for "how does
/// learning quantise this file", shared by the learner, `friq infer --policy`, `friq codegen`
/// and the Python package's `policy` ([`Quantiser::of`]).
///
/// ```
/// use friq::env::Quantiser;
///
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// let quantiser = Quantiser::of(&rb)?;
/// assert_eq!(quantiser.reference(), Some("cartpole")); // `compat = reference`
/// let mut state = [0.0; 4];
/// quantiser.quantise(&[0.3, -2.0, 0.01, 0.0], &mut state);
/// assert_eq!(state[..2], [1.0, -1.0]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub enum Quantiser {
    /// The reference quantiser of one of the paper's benchmarks (spec 4.1, 4.2).
    Reference(Arc<dyn Environment>),
    /// The file's grid (docs/friq-spec.md 9).
    Grid(FileGrid),
}

impl Quantiser {
    /// Quantises an observation: one value per state dimension into `out`.
    ///
    /// # Panics
    /// If `obs` or `out` does not have one value per state dimension.
    pub fn quantise(&self, obs: &[f64], out: &mut [f64]) {
        match self {
            Quantiser::Reference(env) => env.quantise(obs, out),
            Quantiser::Grid(grid) => grid.quantise(obs, out),
        }
    }

    /// The name of the benchmark whose reference quantiser this is, or `None` for the file's
    /// grid.
    pub fn reference(&self) -> Option<&'static str> {
        match self {
            Quantiser::Reference(env) => Some(env.name()),
            Quantiser::Grid(_) => None,
        }
    }
}

/// One state dimension's quantiser as data: what an environment's reference quantiser does
/// ([`Environment::reference_quantisation`]), for code generation to print.
///
/// ```
/// use friq::env::{AxisRule, Environment, StateGrid};
///
/// let rb = friq::load("rulebases/cartpole.frb".as_ref())?;
/// # let grid = |d: &friq::model::Dimension| StateGrid {
/// #     values: d.grid(),
/// #     step: d.grid_step().unwrap(),
/// # };
/// let grids: Vec<StateGrid> = rb.states.iter().map(grid).collect();
/// let cartpole = friq::env::by_name("cartpole", &grids)?;
/// let rules = cartpole.reference_quantisation().expect("spec 4.1 as data");
/// assert_eq!(rules[0], AxisRule::Sign);
/// assert_eq!(rules[1], AxisRule::RoundClamp { limit: 1.0 });
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum AxisRule {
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
    /// The file's grid (docs/friq-spec.md 9, [`super::FileGrid`]): the nearest of the terms and
    /// the `resolution` lattice from the first term.
    Snap(super::grid::SnapAxis),
}
