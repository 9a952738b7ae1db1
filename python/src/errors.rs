//! friq's errors as Python exceptions.

use pyo3::exceptions::{PyException, PyKeyboardInterrupt};
use pyo3::prelude::*;

pyo3::create_exception!(
    friq,
    FriqError,
    PyException,
    "An error friq reports: a rule file that does not parse, a setting out of range, an \
     environment that failed. `str(e)` is friq's located message (`file:line:col`, the source \
     line, a caret and a hint), as the command line prints it."
);

pyo3::create_exception!(
    friq,
    Interrupted,
    PyKeyboardInterrupt,
    "Ctrl-C stopped `train` or `reduce` after the current episode or trial. A subclass of \
     `KeyboardInterrupt`; its `result` attribute holds what was learned or accepted so far \
     (a `RuleBase`)."
);

/// A friq error (or every error of one input) as a [`FriqError`] with the located message.
pub fn friq_error(d: impl Into<friq::Diagnostics>) -> PyErr {
    FriqError::new_err(format!("{:#}", d.into()))
}

/// An error of the caller's own making (a wrong length, an unknown option) as a [`FriqError`].
pub fn usage_error(message: impl Into<String>) -> PyErr {
    FriqError::new_err(message.into())
}
