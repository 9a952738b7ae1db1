//! friq from Python: the `friq._friq` extension module behind the `friq` package
//! (python/friq/__init__.py re-exports it; the stubs are python/friq/__init__.pyi).
//!
//! Every call goes through the friq library as the command line does: the same engines
//! (`friq infer`), the same workflow functions (`train`, `reduce`, `report`), the same errors
//! with their locations. Work that does not call Python runs with the GIL released.

mod environment;
mod errors;
mod interrupt;
mod judge;
mod query;
mod report;
mod rulebase;
mod session;
mod sweep;
mod workflow;

use pyo3::prelude::*;

/// friq: fuzzy rule-bases learned by FRIQ-learning on top of FIVE interpolation.
#[pymodule]
mod _friq {
    use pyo3::prelude::*;

    #[pymodule_export]
    use crate::errors::{FriqError, Interrupted, NotReducedWarning, NotSolvedWarning};
    #[pymodule_export]
    use crate::report::report;
    #[pymodule_export]
    use crate::rulebase::{PyRule, PyRuleBase, load, parse};
    #[pymodule_export]
    use crate::sweep::{judge, sweep_runs};
    #[pymodule_export]
    use crate::workflow::{evaluate, reduce, train, wilson_interval};

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        crate::errors::register(m)
    }
}
