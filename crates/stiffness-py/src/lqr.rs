//! `stiffness.riccati`: the riccati crate under SciPy's signatures.

use faer::{Mat, MatRef};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray2, PyArray3, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use riccati::FiniteSolution;

use crate::convert::{f64_array, no_panic, slice, value_error};

/// A 2-D matrix from a scalar, a 1-D or a 2-D array (numpy.atleast_2d,
/// as SciPy does), checked finite by the solver.
fn matrix(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Mat<f64>> {
    let a = f64_array(obj, name)?;
    let (r, c) = match *a.shape() {
        [] => (1, 1),
        [n] => (1, n),
        [r, c] => (r, c),
        _ => {
            return Err(PyValueError::new_err(format!(
                "{name} must be a matrix (2-D array), got shape {:?}",
                a.shape()
            )));
        }
    };
    Ok(MatRef::from_row_major_slice(slice(&a)?, r, c).to_owned())
}

fn to_numpy<'py>(py: Python<'py>, m: MatRef<'_, f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

fn refuse(name: &str, what: &str, v: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
    match v {
        Some(v) if !v.is_none() => Err(PyValueError::new_err(format!(
            "{name} ({what}) is not supported: pass {name}=None"
        ))),
        _ => Ok(()),
    }
}

/// Solves the continuous-time algebraic Riccati equation
/// ``A'X + XA - XB R^-1 B'X + Q = 0`` for its stabilising solution X
/// (SciPy's ``scipy.linalg.solve_continuous_are``).
///
/// a (n, n), b (n, m), q (n, n) symmetric positive semi-definite, r (m, m)
/// symmetric positive definite; scalars and vectors are taken as
/// ``numpy.atleast_2d``. ``e`` and ``s`` (generalised problems) are not
/// supported and must be None; ``balanced`` is accepted and ignored.
/// Raises ValueError naming the matrix at fault (shapes, non-finite entries,
/// Q or R not (semi-)definite, (A, B) not stabilisable, no convergence).
#[pyfunction]
#[pyo3(signature = (a, b, q, r, e=None, s=None, balanced=true))]
#[allow(clippy::too_many_arguments, reason = "SciPy's signature")]
pub(crate) fn solve_continuous_are<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    r: &Bound<'py, PyAny>,
    e: Option<&Bound<'py, PyAny>>,
    s: Option<&Bound<'py, PyAny>>,
    balanced: bool,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let _ = balanced;
    refuse("e", "a descriptor matrix", e)?;
    refuse("s", "a cross term", s)?;
    let (a, b, q, r) = (
        matrix(a, "A")?,
        matrix(b, "B")?,
        matrix(q, "Q")?,
        matrix(r, "R")?,
    );
    let sol = py.detach(|| {
        no_panic(|| {
            riccati::solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).map_err(value_error)
        })
    })?;
    Ok(to_numpy(py, sol.p.as_ref()))
}

/// Solves the discrete-time algebraic Riccati equation
/// ``X = A'XA - A'XB (R + B'XB)^-1 B'XA + Q`` for its stabilising solution
/// (SciPy's ``scipy.linalg.solve_discrete_are``); arguments as
/// ``solve_continuous_are``.
#[pyfunction]
#[pyo3(signature = (a, b, q, r, e=None, s=None, balanced=true))]
#[allow(clippy::too_many_arguments, reason = "SciPy's signature")]
pub(crate) fn solve_discrete_are<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    r: &Bound<'py, PyAny>,
    e: Option<&Bound<'py, PyAny>>,
    s: Option<&Bound<'py, PyAny>>,
    balanced: bool,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let _ = balanced;
    refuse("e", "a descriptor matrix", e)?;
    refuse("s", "a cross term", s)?;
    let (a, b, q, r) = (
        matrix(a, "A")?,
        matrix(b, "B")?,
        matrix(q, "Q")?,
        matrix(r, "R")?,
    );
    let sol = py.detach(|| {
        no_panic(|| {
            riccati::solve_dare(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).map_err(value_error)
        })
    })?;
    Ok(to_numpy(py, sol.p.as_ref()))
}

/// The sequence q_seq (T, n, n) as T matrices.
fn sequence(obj: &Bound<'_, PyAny>) -> PyResult<Vec<Mat<f64>>> {
    let a = f64_array(obj, "Q_seq")?;
    let [t, n, m] = *a.shape() else {
        return Err(PyValueError::new_err(format!(
            "Q_seq must be a 3-D array (T, n, n), got shape {:?}",
            a.shape()
        )));
    };
    let v = slice(&a)?;
    Ok((0..t)
        .map(|i| MatRef::from_row_major_slice(&v[i * n * m..(i + 1) * n * m], n, m).to_owned())
        .collect())
}

type Seqs<'py> = (Bound<'py, PyArray3<f64>>, Bound<'py, PyArray3<f64>>);

fn finite_out<'py>(py: Python<'py>, sol: &FiniteSolution) -> Seqs<'py> {
    let (n, m) = (sol.state_dim(), sol.input_dim());
    let ps: Vec<MatRef<'_, f64>> = sol.p_seq().collect();
    let ks: Vec<MatRef<'_, f64>> = sol.k_seq().collect();
    let p = Array3::from_shape_fn((ps.len(), n, n), |(t, i, j)| ps[t][(i, j)]);
    let k = Array3::from_shape_fn((ks.len(), m, n), |(t, i, j)| ks[t][(i, j)]);
    (p.into_pyarray(py), k.into_pyarray(py))
}

/// Discrete finite-horizon LQR: the backward Riccati recursion over
/// ``T = len(q_seq)`` steps from ``P_T = terminal`` (zero when None).
///
/// Returns (P (T+1, n, n), K (T, m, n)), K_t computed from P_{t+1}, the
/// control u_t = -K_t x_t.
#[pyfunction]
#[pyo3(signature = (a, b, r, q_seq, terminal=None))]
pub(crate) fn finite_discrete<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    r: &Bound<'py, PyAny>,
    q_seq: &Bound<'py, PyAny>,
    terminal: Option<&Bound<'py, PyAny>>,
) -> PyResult<Seqs<'py>> {
    let (a, b, r) = (matrix(a, "A")?, matrix(b, "B")?, matrix(r, "R")?);
    let qs = sequence(q_seq)?;
    let term = terminal.map(|t| matrix(t, "terminal")).transpose()?;
    let sol = py.detach(|| {
        no_panic(|| {
            riccati::finite_discrete(
                a.as_ref(),
                b.as_ref(),
                r.as_ref(),
                &qs,
                term.as_ref().map(Mat::as_ref),
            )
            .map_err(value_error)
        })
    })?;
    Ok(finite_out(py, &sol))
}

/// Continuous finite-horizon LQR: the Riccati ODE integrated backwards from
/// ``P((T-1) dt) = terminal`` (zero when None), Q linear between the T
/// samples of q_seq spaced dt (> 0) apart.
///
/// Returns (P (T, n, n), K (T, m, n)) at the sample times, K = R^-1 B' P.
#[pyfunction]
#[pyo3(signature = (a, b, r, q_seq, dt, terminal=None))]
pub(crate) fn finite_continuous<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    r: &Bound<'py, PyAny>,
    q_seq: &Bound<'py, PyAny>,
    dt: f64,
    terminal: Option<&Bound<'py, PyAny>>,
) -> PyResult<Seqs<'py>> {
    let (a, b, r) = (matrix(a, "A")?, matrix(b, "B")?, matrix(r, "R")?);
    let qs = sequence(q_seq)?;
    let term = terminal.map(|t| matrix(t, "terminal")).transpose()?;
    let sol = py.detach(|| {
        no_panic(|| {
            riccati::finite_continuous(
                a.as_ref(),
                b.as_ref(),
                r.as_ref(),
                &qs,
                dt,
                term.as_ref().map(Mat::as_ref),
            )
            .map_err(value_error)
        })
    })?;
    Ok(finite_out(py, &sol))
}
