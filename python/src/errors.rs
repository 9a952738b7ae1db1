//! friq's errors as Python exceptions, and the warning of a run that did not succeed.
//!
//! ```text
//! Exception
//! └── FriqError                      every error friq reports
//!     ├── FriqValueError             also a ValueError: a bad value, name, shape or file text
//!     └── FriqFileNotFoundError      also a FileNotFoundError: a file or folder that is missing
//! KeyboardInterrupt
//! └── Interrupted                    Ctrl-C stopped a run; `result` holds what was done
//! UserWarning
//! ├── NotSolvedWarning               `train` finished without solving the task
//! └── NotReducedWarning              `reduce` kept its input, or its result is not validated
//! ```
//!
//! [`error`] is the one place where a friq error becomes a Python exception: the class from
//! the first error's kind, the text as the command line prints it but without its leading
//! `error: ` (Python prints the class name).

use friq::{Diagnostics, ErrorKind};
use pyo3::exceptions::{
    PyException, PyFileNotFoundError, PyKeyboardInterrupt, PyUserWarning, PyValueError,
};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

pyo3::create_exception!(
    friq,
    FriqError,
    PyException,
    "An error friq reports: a rule file that does not parse, a setting out of range, an \
     environment that failed. `str(e)` is friq's located message (`file:line:col`, the source \
     line, a caret and a hint), as the command line prints it. Bad values also raise \
     `ValueError` (`friq.FriqValueError`), missing files `FileNotFoundError` \
     (`friq.FriqFileNotFoundError`). An error that ends a `train` after learning began has \
     the rule-base learned until then as its `result` attribute (else `result` is None)."
);

pyo3::create_exception!(
    friq,
    Interrupted,
    PyKeyboardInterrupt,
    "Ctrl-C stopped `train` or `reduce` after the current episode or trial. A subclass of \
     `KeyboardInterrupt`; its `result` attribute holds what was learned or accepted so far \
     (a `RuleBase`)."
);

pyo3::create_exception!(
    friq,
    NotSolvedWarning,
    PyUserWarning,
    "`friq.train` finished without solving the task: the stop test never held within \
     `max_episodes`, or the learned rule-base's greedy run fails (the command line's exit \
     code 1). The result is returned all the same; its `solved` and `stop_test_held` say \
     which. Silence it with `warnings.simplefilter(\"ignore\", friq.NotSolvedWarning)`."
);

pyo3::create_exception!(
    friq,
    NotReducedWarning,
    PyUserWarning,
    "`friq.reduce` did not finish with a reduction that holds: nothing it built did as well \
     as the input, so the result is the input unchanged, or forward selection's result does \
     not hold on its held-out starts (the command line's `not validated`, exit code 1). The \
     result is returned all the same. Silence it with \
     `warnings.simplefilter(\"ignore\", friq.NotReducedWarning)`."
);

/// Warn with `W` (a warning class of this module) and `text`, from the line of the caller
/// of a function of `_friq` called directly (`friq.train`).
pub fn warn<W: pyo3::PyTypeInfo>(py: Python<'_>, text: String) -> PyResult<()> {
    warn_from::<W>(py, text, Caller::Direct)
}

/// Who called the function of `_friq` that warns: the line a warning names.
#[derive(Debug, Clone, Copy)]
pub enum Caller {
    /// The user's code, directly (`friq.train` is `_friq.train`).
    Direct,
    /// A function of the `friq` package (`friq.reduce` in `friq/_judging.py`), called from
    /// the user's code: the warning names the user's line, not the package's.
    Wrapped,
}

/// [`warn`] from `caller`'s line.
pub fn warn_from<W: pyo3::PyTypeInfo>(
    py: Python<'_>,
    text: String,
    caller: Caller,
) -> PyResult<()> {
    let text = std::ffi::CString::new(text.replace('\0', " "))?;
    let level = match caller {
        Caller::Direct => 1,
        Caller::Wrapped => 2,
    };
    PyErr::warn(py, &py.get_type::<W>(), &text, level)
}

/// The exception classes with two bases, made once per interpreter.
static VALUE_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static FILE_NOT_FOUND: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// `class NAME(FriqError, base)` in module `friq`, with `BaseException`'s `str` (the
/// message alone: an `OSError` would print `[Errno ...]`).
fn subclass(
    py: Python<'_>,
    name: &str,
    base: &Bound<'_, PyType>,
    doc: &str,
) -> PyResult<Py<PyType>> {
    let bases = PyTuple::new(py, [py.get_type::<FriqError>(), base.clone()])?;
    let body = PyDict::new(py);
    body.set_item("__module__", "friq")?;
    body.set_item("__doc__", doc)?;
    body.set_item("__str__", py.get_type::<PyException>().getattr("__str__")?)?;
    let class = py.get_type::<PyType>().call1((name, bases, body))?;
    Ok(class.cast_into::<PyType>()?.unbind())
}

/// The class in `cell`, made on first use as [`subclass`] of `base`.
fn made<'py>(
    py: Python<'py>,
    cell: &'static PyOnceLock<Py<PyType>>,
    name: &str,
    base: Bound<'py, PyType>,
    doc: &str,
) -> PyResult<&'py Bound<'py, PyType>> {
    cell.get_or_try_init(py, || subclass(py, name, &base, doc))
        .map(|t| t.bind(py))
}

/// `friq.FriqValueError`: a `FriqError` that is also a `ValueError`.
pub fn value_error_type(py: Python<'_>) -> PyResult<&Bound<'_, PyType>> {
    made(
        py,
        &VALUE_ERROR,
        "FriqValueError",
        py.get_type::<PyValueError>(),
        "A bad value: a rule file that does not parse, a setting out of range, an unknown \
         name, a state of the wrong shape or with NaN or an infinite value. Both a \
         `friq.FriqError` and a `ValueError`.",
    )
}

/// `friq.FriqFileNotFoundError`: a `FriqError` that is also a `FileNotFoundError`.
pub fn file_not_found_type(py: Python<'_>) -> PyResult<&Bound<'_, PyType>> {
    made(
        py,
        &FILE_NOT_FOUND,
        "FriqFileNotFoundError",
        py.get_type::<PyFileNotFoundError>(),
        "A file or folder friq needs is missing (`errno` is ENOENT). Both a `friq.FriqError` \
         and a `FileNotFoundError`.",
    )
}

/// Adds the exception classes made at run time to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    py.get_type::<FriqError>().setattr("result", py.None())?;
    m.add("FriqValueError", value_error_type(py)?)?;
    m.add("FriqFileNotFoundError", file_not_found_type(py)?)?;
    Ok(())
}

/// Which class an error of `kind` raises.
enum Class {
    Value,
    FileNotFound,
    Plain,
}

fn class_of(e: &friq::Error) -> Class {
    match e.kind() {
        ErrorKind::Io if e.io_kind() == Some(std::io::ErrorKind::NotFound) => Class::FileNotFound,
        ErrorKind::Syntax
        | ErrorKind::UnknownName
        | ErrorKind::Duplicate
        | ErrorKind::OutOfUniverse
        | ErrorKind::OutOfOrder
        | ErrorKind::StepDoesNotDivide
        | ErrorKind::Missing
        | ErrorKind::NonFinite
        | ErrorKind::InvalidValue
        | ErrorKind::QualityMismatch
        | ErrorKind::Import => Class::Value,
        _ => Class::Plain,
    }
}

/// The message of every error, as the command line prints it but without the leading
/// `error: `.
fn message(d: &Diagnostics) -> String {
    let texts: Vec<String> = d
        .errors()
        .iter()
        .map(|e| {
            let text = format!("{e:#}");
            match text.strip_prefix("error: ") {
                Some(rest) => rest.to_owned(),
                None => text,
            }
        })
        .collect();
    texts.join("\n\n")
}

/// An exception of `class` with `text`; a missing file's carries `errno` ENOENT.
fn raise(py: Python<'_>, class: Class, text: String) -> PyErr {
    let made = match class {
        Class::Plain => return FriqError::new_err(text),
        Class::Value => value_error_type(py).and_then(|t| t.call1((text.clone(),))),
        Class::FileNotFound => file_not_found_type(py).and_then(|t| {
            let e = t.call1((text.clone(),))?;
            e.setattr("errno", 2)?;
            Ok(e)
        }),
    };
    match made {
        Ok(e) => PyErr::from_value(e),
        Err(_) => FriqError::new_err(text),
    }
}

/// A friq error (or every error of one input) as a Python exception of the first error's
/// class, with the located message.
pub fn friq_error(d: impl Into<friq::Diagnostics>) -> PyErr {
    let d = d.into();
    let class = d.errors().first().map_or(Class::Plain, class_of);
    let text = message(&d);
    Python::attach(|py| raise(py, class, text))
}

/// A value of the caller's own making that friq cannot use (a wrong shape, NaN, an unknown
/// option) as a `friq.FriqValueError`.
pub fn value_error(message: impl Into<String>) -> PyErr {
    Python::attach(|py| raise(py, Class::Value, message.into()))
}

/// An error that is neither a bad value nor a missing file (a temporary folder that cannot
/// be made) as a plain [`FriqError`].
pub fn plain_error(message: impl Into<String>) -> PyErr {
    FriqError::new_err(message.into())
}
