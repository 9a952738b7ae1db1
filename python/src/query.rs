//! Array-likes in, numpy arrays out: the states of `RuleBase.q_values`, `best_action`,
//! `policy` and `q`, checked once, and their answers.
//!
//! A query takes anything numpy's `asarray` turns into real numbers (a list, a tuple, a numpy
//! array of any real dtype, a Gymnasium observation) of shape `(d,)`, one state, or `(n, d)`,
//! a batch of `n` states, `d` being the rule-base's state dimensions. The values are copied
//! once into a row-major `Vec<f64>` (float32 observations widen exactly), checked finite, and
//! answered by friq's engine row by row without the GIL: a batch costs no Python per row.

use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use numpy::{PyArrayDescrMethods, PyReadonlyArrayDyn};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyString};

use crate::errors::value_error;

/// What the values of a query are, for messages: `"state"` or `"observation"`.
#[derive(Clone, Copy)]
pub struct Kind(pub &'static str);

/// States (or observations) of a query: `rows` rows of `width` values, row-major.
pub struct Rows {
    pub values: Vec<f64>,
    pub rows: usize,
    /// Values a row (the state dimensions, at least 1).
    pub width: usize,
    /// Given as `(n, d)`: the answers are arrays; else one state and scalars.
    pub batch: bool,
}

impl Rows {
    /// Each row's values.
    pub fn iter(&self) -> impl Iterator<Item = &[f64]> {
        self.values.chunks_exact(self.width.max(1)).take(self.rows)
    }
}

/// `value` as a float64 numpy array: itself when it is one, else `numpy.asarray(value)` of a
/// real dtype (bool, integers, floats) cast to float64. Text and other dtypes are a
/// `TypeError`, as numpy's own numeric functions give.
fn float_array<'py>(
    value: &Bound<'py, PyAny>,
    kind: Kind,
) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    if let Ok(a) = value.cast::<PyArrayDyn<f64>>() {
        return Ok(a.readonly());
    }
    if value.is_instance_of::<PyString>() || value.is_instance_of::<PyBytes>() {
        return Err(PyTypeError::new_err(format!(
            "the {} must be numbers, got a string",
            kind.0
        )));
    }
    let py = value.py();
    let array = py.import("numpy")?.call_method1("asarray", (value,))?;
    let array = array.cast_into::<PyUntypedArray>().map_err(PyErr::from)?;
    let dtype = array.dtype();
    if !matches!(dtype.kind(), b'b' | b'i' | b'u' | b'f') {
        return Err(PyTypeError::new_err(format!(
            "the {} must be real numbers, got an array of dtype `{}`",
            kind.0,
            dtype.str()?
        )));
    }
    let cast = array.call_method1("astype", ("float64",))?;
    Ok(cast.cast_into::<PyArrayDyn<f64>>()?.readonly())
}

/// What a rule-base's states look like, for checking a query against them.
pub struct Shape<'a> {
    /// The rule-base's name.
    pub name: &'a str,
    /// The state dimensions' names, in order.
    pub dims: Vec<&'a str>,
}

impl Shape<'_> {
    fn wrong_width(&self, kind: Kind, got: usize, batch: bool) -> PyErr {
        let n = self.dims.len();
        let what = if batch {
            format!("each {} (a row) has {got} values", kind.0)
        } else {
            format!("the {} has {got} values", kind.0)
        };
        value_error(format!(
            "{what}, rule-base `{}` has {n} state dimensions ({})",
            self.name,
            self.dims.join(", ")
        ))
    }

    fn wrong_rank(&self, kind: Kind, shape: &[usize]) -> PyErr {
        let shape: Vec<String> = shape.iter().map(|s| s.to_string()).collect();
        value_error(format!(
            "the {} must have shape (d,) for one or (n, d) for n of them, with d = {} ({}); \
             got shape ({})",
            kind.0,
            self.dims.len(),
            self.dims.join(", "),
            shape.join(", ")
        ))
    }

    /// The first NaN or infinite value as an error naming its row and dimension.
    fn finite(&self, kind: Kind, rows: &Rows) -> PyResult<()> {
        for (i, row) in rows.iter().enumerate() {
            if let Some((k, v)) = row.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                let place = if rows.batch {
                    format!("{}s[{i}]", kind.0)
                } else {
                    format!("the {}", kind.0)
                };
                return Err(value_error(format!(
                    "{place}: `{}` is {v}; friq answers only for finite values",
                    self.dims[k]
                )));
            }
        }
        Ok(())
    }

    /// `value` as checked rows: shape `(d,)` or `(n, d)`, every value finite.
    pub fn rows(&self, value: &Bound<'_, PyAny>, kind: Kind) -> PyResult<Rows> {
        let array = float_array(value, kind)?;
        let view = array.as_array();
        let (rows, width, batch) = match *view.shape() {
            [d] => (1, d, false),
            [n, d] => (n, d, true),
            ref other => return Err(self.wrong_rank(kind, other)),
        };
        if width != self.dims.len() {
            return Err(self.wrong_width(kind, width, batch));
        }
        let rows = Rows {
            values: view.iter().copied().collect(),
            rows,
            width,
            batch,
        };
        self.finite(kind, &rows)?;
        Ok(rows)
    }
}

/// The action values of `q`: a number for every row, or one per row (shape `(n,)`), finite.
/// Returns the values and whether they were an array.
pub fn actions(value: &Bound<'_, PyAny>) -> PyResult<(Vec<f64>, bool)> {
    let kind = Kind("action");
    let array = float_array(value, kind)?;
    let view = array.as_array();
    let batch = match view.ndim() {
        0 => false,
        1 => true,
        _ => {
            return Err(value_error(format!(
                "the action must be a number or an array of shape (n,), got {} dimensions",
                view.ndim()
            )));
        }
    };
    let values: Vec<f64> = view.iter().copied().collect();
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Err(value_error(format!(
            "the action is {v}; friq answers only for finite values"
        )));
    }
    Ok((values, batch))
}

/// One number per row: a Python float for one state, else an array of shape `(n,)`.
pub fn column(py: Python<'_>, values: Vec<f64>, batch: bool) -> PyResult<Py<PyAny>> {
    if batch {
        return Ok(PyArray1::from_vec(py, values).into_any().unbind());
    }
    Ok(values[0].into_pyobject(py)?.into_any().unbind())
}

/// `width` numbers per row: shape `(width,)` for one state, else `(n, width)`.
pub fn table(py: Python<'_>, values: Vec<f64>, width: usize, batch: bool) -> PyResult<Py<PyAny>> {
    if !batch {
        return Ok(PyArray1::from_vec(py, values).into_any().unbind());
    }
    let rows = values.len().checked_div(width).unwrap_or(0);
    let array = Array2::from_shape_vec((rows, width), values)
        .map_err(|e| value_error(format!("internal: {e}")))?;
    Ok(numpy::IntoPyArray::into_pyarray(array, py)
        .into_any()
        .unbind())
}
