//! `stiffness.gmr.predict`: Gaussian mixture regression (the gmr crate)
//! with the gmr package's `GMM.predict(indices, X)` conventions.

use gmr::Conditioner;
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::convert::{no_panic, slice, value_error};
use crate::gmm::{data_matrix, mixture_of};

/// Gaussian mixture regression: the conditional distribution of the other
/// dimensions given ``X`` on the dimensions ``inputs``, moment-matched to
/// one Gaussian per query (eq. 1-4 of the paper; the gmr package's
/// ``GMM.predict(indices, X)``, which returns the same means).
///
/// Parameters
/// ----------
/// gmm : stiffness.GaussianMixture (fitted), or any object with
///     ``weights_``/``means_``/``covariances_`` (scikit-learn) or
///     ``priors``/``means``/``covariances`` (gmr.GMM).
/// X : array (n, len(inputs))
///     Query values, in the order of ``inputs``.
/// inputs : sequence of int
///     The conditioning dimensions (distinct, each in [0, D)); the outputs
///     are all the other dimensions, in increasing order.
/// return_cov : bool, default False
///     Also return the covariances, shape (n, O, O).
///
/// Returns
/// -------
/// means (n, O), or (means, covariances) with return_cov.
#[pyfunction]
#[pyo3(signature = (gmm, X, inputs, return_cov=false))]
#[allow(non_snake_case, reason = "the gmr package's argument name")]
pub(crate) fn gmr_predict<'py>(
    py: Python<'py>,
    gmm: &Bound<'py, PyAny>,
    X: &Bound<'py, PyAny>,
    inputs: Vec<i64>,
    return_cov: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let model = mixture_of(gmm)?;
    let d = model.dim();
    let mut idx = Vec::with_capacity(inputs.len());
    for &i in &inputs {
        let ok = usize::try_from(i).ok().filter(|&u| u < d);
        idx.push(ok.ok_or_else(|| {
            PyValueError::new_err(format!(
                "inputs contains {i}: every input must be a dimension in [0, {d})"
            ))
        })?);
    }
    let cond = Conditioner::new(&model, &idx).map_err(value_error)?;
    let (a, n, ni) = data_matrix(X, "X")?;
    if ni != idx.len() {
        return Err(PyValueError::new_err(format!(
            "X has {ni} columns, but there are {} inputs",
            idx.len()
        )));
    }
    let _ = a.shape();
    let xs = slice(&a)?;
    let pred = py.detach(|| no_panic(|| cond.predict_batch(xs).map_err(value_error)))?;
    let no = cond.n_outputs();
    let means = Array2::from_shape_vec((n, no), pred.means).map_err(value_error)?;
    let means = means.into_pyarray(py).into_any();
    if return_cov {
        let covs = Array3::from_shape_vec((n, no, no), pred.covs).map_err(value_error)?;
        Ok((means, covs.into_pyarray(py)).into_pyobject(py)?.into_any())
    } else {
        Ok(means)
    }
}
