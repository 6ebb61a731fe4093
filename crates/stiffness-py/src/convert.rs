//! From Python values to the crates' inputs and back: float64 C-contiguous
//! arrays (converted from any real-valued array-like, never truncated),
//! errors as Python exceptions, panics as `RuntimeError`.

use std::panic::{AssertUnwindSafe, catch_unwind};

use numpy::{PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;

/// A float64 C-contiguous view of `obj`: the array itself when it already is
/// one (no copy), otherwise `numpy.ascontiguousarray(obj, dtype=float64)`
/// after checking that its values are real numbers (bool, integers or
/// floats: a complex or text array is a `TypeError`, never truncated).
pub(crate) fn f64_array<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>()
        && a.is_c_contiguous()
    {
        return Ok(a.readonly());
    }
    let py = obj.py();
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (obj,)).map_err(|e| {
        PyTypeError::new_err(format!(
            "{name} must be an array of real numbers ({})",
            e.value(py)
        ))
    })?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "b" | "i" | "u" | "f") {
        let dtype = arr.getattr("dtype")?.str()?.to_string();
        return Err(PyTypeError::new_err(format!(
            "{name} must be an array of real numbers, got dtype {dtype}"
        )));
    }
    let conv = np.call_method(
        "ascontiguousarray",
        (arr,),
        Some(&[("dtype", "float64")].into_py_dict(py)?),
    )?;
    Ok(conv.cast_into::<PyArrayDyn<f64>>()?.readonly())
}

/// [`f64_array`] with exactly `ndim` dimensions.
pub(crate) fn f64_array_nd<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    ndim: usize,
) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    let a = f64_array(obj, name)?;
    if a.ndim() != ndim {
        return Err(PyValueError::new_err(format!(
            "{name} must be a {ndim}-D array, got {} dimension(s) with shape {:?}",
            a.ndim(),
            a.shape()
        )));
    }
    Ok(a)
}

/// The first NaN or infinity of `values` (row-major, `shape`) as a
/// `ValueError` naming `name` and the index.
pub(crate) fn check_finite(name: &str, values: &[f64], shape: &[usize]) -> PyResult<()> {
    if let Some(pos) = values.iter().position(|v| !v.is_finite()) {
        let mut idx = vec![0; shape.len()];
        let mut rest = pos;
        for (d, n) in shape.iter().enumerate().rev() {
            idx[d] = rest % n.max(&1);
            rest /= n.max(&1);
        }
        return Err(PyValueError::new_err(format!(
            "{name}{idx:?} is not a finite number ({})",
            values[pos]
        )));
    }
    Ok(())
}

/// A contiguous array's values (always available for the arrays of
/// [`f64_array`]).
pub(crate) fn slice<'a>(a: &'a PyReadonlyArrayDyn<'_, f64>) -> PyResult<&'a [f64]> {
    a.as_slice()
        .map_err(|e| PyRuntimeError::new_err(format!("internal error: {e}")))
}

/// Any error of the crates as a `ValueError` with its message.
pub(crate) fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A stiffness-io error: bad input is a `ValueError`, anything else a
/// `RuntimeError`; the message as the command line prints it.
pub(crate) fn io_error(e: stiffness_io::Error) -> PyErr {
    if e.is_input() {
        PyValueError::new_err(e.message().to_string())
    } else {
        PyRuntimeError::new_err(e.message().to_string())
    }
}

/// Runs `f`, turning a panic into a `RuntimeError` (a panic is a bug; it
/// must not cross into Python as anything else).
pub(crate) fn no_panic<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|p| Err(panic_error(p.as_ref())))
}

/// The `RuntimeError` for a caught panic payload.
pub(crate) fn panic_error(payload: &(dyn std::any::Any + Send)) -> PyErr {
    let msg = payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into());
    PyRuntimeError::new_err(format!("internal error in stiffness (a bug): {msg}"))
}

use pyo3::types::IntoPyDict;
