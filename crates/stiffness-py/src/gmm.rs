//! `stiffness.GaussianMixture`: gmm-em under scikit-learn's names.

use faer::linalg::solvers::DenseSolveCore;
use faer::{Mat, MatRef, Side};
use gmm_em::{EmConfig, GaussianMixture as Gmm, GmmError, Init};
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyUntypedArrayMethods};
use pyo3::exceptions::{PyAttributeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rand::SeedableRng;
use rand::rngs::StdRng;

use crate::convert::{check_finite, f64_array_nd, no_panic, slice, value_error};
use crate::interrupt::run_interruptible;

/// Rows and their components, as `sample` returns them.
type Drawn<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<i64>>);

/// What `fit` found.
#[derive(Clone)]
pub(crate) struct Fitted {
    pub(crate) model: Gmm,
    n_iter: usize,
    converged: bool,
    lower_bound: f64,
}

/// Gaussian mixture with full covariances fitted by EM (scikit-learn's
/// ``sklearn.mixture.GaussianMixture`` conventions, computed in Rust).
///
/// Parameters
/// ----------
/// n_components : int, default 1
///     Number of components K (>= 1, and at most the number of rows in fit).
/// covariance_type : {"full"}, default "full"
///     Only full covariances are implemented.
/// tol : float, default 1e-3
///     Stop when the average log-likelihood of two successive E-steps differs
///     by less than this (finite, >= 0; 0 runs exactly ``max_iter``).
/// reg_covar : float, default 1e-6
///     Added to every covariance diagonal in each M-step (finite, >= 0).
/// max_iter : int, default 100
///     Most EM iterations (>= 1).
/// n_init : int, default 1
///     Number of k-means starts (>= 1); the best final likelihood is kept.
/// init_params : {"kmeans"}, default "kmeans"
///     k-means++ seeding then Lloyd's k-means; ignored when all three of
///     ``weights_init``, ``means_init`` and ``precisions_init`` are given.
/// weights_init : array (K,), optional
/// means_init : array (K, D), optional
/// precisions_init : array (K, D, D), optional
///     A start for EM: the three together (a partial start is refused).
/// random_state : int or None, default None
///     Seed of the k-means++ seeding and of ``sample`` (None means 0: the
///     fit is deterministic).
///
/// Attributes (after fit)
/// ----------------------
/// weights_ (K,), means_ (K, D), covariances_ (K, D, D), precisions_
/// (K, D, D), converged_, n_iter_, lower_bound_ (the average log-likelihood
/// of the last E-step, as scikit-learn's), n_features_in_.
///
/// Long fits release the GIL and stop with KeyboardInterrupt on Ctrl-C.
/// Threads: rayon's pool (set RAYON_NUM_THREADS before import to size it).
#[pyclass(module = "stiffness", name = "GaussianMixture")]
pub(crate) struct GaussianMixture {
    #[pyo3(get, set)]
    n_components: i64,
    #[pyo3(get, set)]
    covariance_type: String,
    #[pyo3(get, set)]
    tol: f64,
    #[pyo3(get, set)]
    reg_covar: f64,
    #[pyo3(get, set)]
    max_iter: i64,
    #[pyo3(get, set)]
    n_init: i64,
    #[pyo3(get, set)]
    init_params: String,
    weights_init: Option<Py<PyAny>>,
    means_init: Option<Py<PyAny>>,
    precisions_init: Option<Py<PyAny>>,
    #[pyo3(get, set)]
    random_state: Option<i64>,
    pub(crate) fitted: Option<Fitted>,
    sample_rng: Option<StdRng>,
}

/// The checked EM settings (the start is filled in by `fit` when given).
fn em_config(g: &GaussianMixture) -> PyResult<EmConfig> {
    if g.covariance_type != "full" {
        return Err(PyValueError::new_err(format!(
            "covariance_type = {:?} is not supported: only \"full\"",
            g.covariance_type
        )));
    }
    if g.init_params != "kmeans" {
        return Err(PyValueError::new_err(format!(
            "init_params = {:?} is not supported: only \"kmeans\" (or give weights_init, means_init and precisions_init)",
            g.init_params
        )));
    }
    let count = |name: &str, v: i64| -> PyResult<usize> {
        usize::try_from(v).ok().filter(|&u| u >= 1).ok_or_else(|| {
            PyValueError::new_err(format!("{name} = {v} is invalid: it must be at least 1"))
        })
    };
    let components = count("n_components", g.n_components)?;
    let max_iter = count("max_iter", g.max_iter)?;
    let n_init = count("n_init", g.n_init)?;
    let seed = match g.random_state {
        None => 0,
        Some(v) => u64::try_from(v).map_err(|_| {
            PyValueError::new_err(format!(
                "random_state = {v} is invalid: it must be a non-negative int or None"
            ))
        })?,
    };
    if !(g.tol.is_finite() && g.tol >= 0.0) {
        return Err(PyValueError::new_err(format!(
            "tol = {} is invalid: it must be finite and >= 0",
            g.tol
        )));
    }
    if !(g.reg_covar.is_finite() && g.reg_covar >= 0.0) {
        return Err(PyValueError::new_err(format!(
            "reg_covar = {} is invalid: it must be finite and >= 0",
            g.reg_covar
        )));
    }
    let given = [&g.weights_init, &g.means_init, &g.precisions_init]
        .iter()
        .filter(|v| v.is_some())
        .count();
    if given != 0 && given != 3 {
        return Err(PyValueError::new_err(
            "give all of weights_init, means_init and precisions_init, or none of them (a partial start is not supported)",
        ));
    }
    Ok(EmConfig {
        components,
        max_iter,
        tol: g.tol,
        reg: g.reg_covar,
        init: Init::KMeans,
        n_init,
        seed,
    })
}

/// Weights (K), means (K x D) and precisions (K x D x D) as a mixture.
fn given_start(
    py: Python<'_>,
    w: &Py<PyAny>,
    m: &Py<PyAny>,
    p: &Py<PyAny>,
    k: usize,
    d: usize,
) -> PyResult<Gmm> {
    let w = f64_array_nd(w.bind(py), "weights_init", 1)?;
    let m = f64_array_nd(m.bind(py), "means_init", 2)?;
    let p = f64_array_nd(p.bind(py), "precisions_init", 3)?;
    if w.shape() != [k] {
        return Err(PyValueError::new_err(format!(
            "weights_init has shape {:?}, expected ({k},) for n_components = {k}",
            w.shape()
        )));
    }
    if m.shape() != [k, d] {
        return Err(PyValueError::new_err(format!(
            "means_init has shape {:?}, expected ({k}, {d}) for n_components = {k} and {d} features",
            m.shape()
        )));
    }
    if p.shape() != [k, d, d] {
        return Err(PyValueError::new_err(format!(
            "precisions_init has shape {:?}, expected ({k}, {d}, {d})",
            p.shape()
        )));
    }
    let (ws, ms, ps) = (slice(&w)?, slice(&m)?, slice(&p)?);
    check_finite("weights_init", ws, w.shape())?;
    check_finite("means_init", ms, m.shape())?;
    check_finite("precisions_init", ps, p.shape())?;
    let means = ms.chunks(d).map(<[f64]>::to_vec).collect();
    let mut covs = Vec::with_capacity(k);
    for c in 0..k {
        let prec = MatRef::from_row_major_slice(&ps[c * d * d..(c + 1) * d * d], d, d);
        let llt = prec.llt(Side::Lower).map_err(|_| {
            PyValueError::new_err(format!(
                "precisions_init[{c}] is not symmetric positive definite"
            ))
        })?;
        let mut cov: Mat<f64> = llt.inverse();
        // Exactly symmetric, as the model requires.
        for i in 0..d {
            for j in 0..i {
                let v = 0.5 * (cov[(i, j)] + cov[(j, i)]);
                cov[(i, j)] = v;
                cov[(j, i)] = v;
            }
        }
        covs.push(cov);
    }
    Gmm::new(ws.to_vec(), means, covs).map_err(|e| value_error(format!("the initial model: {e}")))
}

/// The data `X` (N x D, finite) as a row-major slice and its shape.
pub(crate) fn data_matrix<'py>(
    x: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<(numpy::PyReadonlyArrayDyn<'py, f64>, usize, usize)> {
    let a = f64_array_nd(x, name, 2)?;
    let (n, d) = (a.shape()[0], a.shape()[1]);
    if n == 0 || d == 0 {
        return Err(PyValueError::new_err(format!(
            "{name} has shape ({n}, {d}): it needs at least one row and one column"
        )));
    }
    check_finite(name, slice(&a)?, a.shape())?;
    Ok((a, n, d))
}

fn gmm_error(e: GmmError) -> PyErr {
    value_error(e)
}

impl GaussianMixture {
    pub(crate) fn fitted(&self) -> PyResult<&Fitted> {
        self.fitted.as_ref().ok_or_else(|| {
            PyAttributeError::new_err(
                "this GaussianMixture instance is not fitted yet: call fit(X) first",
            )
        })
    }

    /// The model and a checked `X` of its dimension.
    fn with_data<'py, T: Send>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        f: impl FnOnce(&Gmm, MatRef<'_, f64>) -> Result<T, GmmError> + Send,
    ) -> PyResult<T> {
        let model = &self.fitted()?.model;
        let (a, n, d) = data_matrix(x, "X")?;
        if d != model.dim() {
            return Err(PyValueError::new_err(format!(
                "X has {d} features, but this GaussianMixture was fitted with {}",
                model.dim()
            )));
        }
        let xs = slice(&a)?;
        py.detach(|| {
            no_panic(|| f(model, MatRef::from_row_major_slice(xs, n, d)).map_err(gmm_error))
        })
    }
}

#[pymethods]
impl GaussianMixture {
    #[new]
    #[pyo3(signature = (n_components=1, *, covariance_type="full".to_string(), tol=1e-3,
        reg_covar=1e-6, max_iter=100, n_init=1, init_params="kmeans".to_string(),
        weights_init=None, means_init=None, precisions_init=None, random_state=None))]
    #[allow(clippy::too_many_arguments, reason = "scikit-learn's constructor")]
    fn new(
        n_components: i64,
        covariance_type: String,
        tol: f64,
        reg_covar: f64,
        max_iter: i64,
        n_init: i64,
        init_params: String,
        weights_init: Option<Py<PyAny>>,
        means_init: Option<Py<PyAny>>,
        precisions_init: Option<Py<PyAny>>,
        random_state: Option<i64>,
    ) -> PyResult<Self> {
        let g = Self {
            n_components,
            covariance_type,
            tol,
            reg_covar,
            max_iter,
            n_init,
            init_params,
            weights_init,
            means_init,
            precisions_init,
            random_state,
            fitted: None,
            sample_rng: None,
        };
        em_config(&g)?;
        Ok(g)
    }

    /// Fits the mixture to the rows of X (N x D) by EM; returns self.
    ///
    /// Releases the GIL; Ctrl-C stops it with KeyboardInterrupt (checked
    /// before every EM iteration).
    #[pyo3(signature = (X, y=None))]
    #[allow(non_snake_case, reason = "scikit-learn's argument name")]
    fn fit<'py>(
        mut slf: PyRefMut<'py, Self>,
        X: &Bound<'py, PyAny>,
        y: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let _ = y;
        let py = X.py();
        let mut cfg = em_config(&slf)?;
        let (a, n, d) = data_matrix(X, "X")?;
        if cfg.components > n {
            return Err(PyValueError::new_err(format!(
                "n_components = {} exceeds the {n} rows of X",
                cfg.components
            )));
        }
        if let (Some(w), Some(m), Some(p)) =
            (&slf.weights_init, &slf.means_init, &slf.precisions_init)
        {
            cfg.init = Init::Given(given_start(py, w, m, p, cfg.components, d)?);
        }
        let xs = slice(&a)?;
        let res = run_interruptible(py, |cancel| {
            gmm_em::fit_cancellable(MatRef::from_row_major_slice(xs, n, d), &cfg, cancel)
                .map_err(gmm_error)
        })?;
        slf.fitted = Some(Fitted {
            lower_bound: res
                .history
                .last()
                .copied()
                .unwrap_or(res.avg_log_likelihood),
            model: res.model,
            n_iter: res.iterations,
            converged: res.converged,
        });
        slf.sample_rng = Some(StdRng::seed_from_u64(cfg.seed));
        Ok(slf)
    }

    /// Fits, then returns the labels of X (``fit(X).predict(X)``).
    #[pyo3(signature = (X, y=None))]
    #[allow(non_snake_case, reason = "scikit-learn's argument name")]
    fn fit_predict<'py>(
        slf: PyRefMut<'py, Self>,
        X: &Bound<'py, PyAny>,
        y: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<i64>>> {
        let slf = Self::fit(slf, X, y)?;
        slf.predict(X.py(), X)
    }

    /// Log of the mixture density at every row of X: shape (N,).
    #[allow(non_snake_case, reason = "scikit-learn's argument name")]
    fn score_samples<'py>(
        &self,
        py: Python<'py>,
        X: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let v = self.with_data(py, X, |m, x| m.log_density_batch(x))?;
        Ok(v.into_pyarray(py))
    }

    /// Average log-likelihood of the rows of X.
    #[pyo3(signature = (X, y=None))]
    #[allow(non_snake_case, reason = "scikit-learn's argument name")]
    fn score<'py>(
        &self,
        py: Python<'py>,
        X: &Bound<'py, PyAny>,
        y: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<f64> {
        let _ = y;
        self.with_data(py, X, |m, x| m.avg_log_likelihood(x))
    }

    /// Posterior probability of every component for every row: shape (N, K).
    #[allow(non_snake_case, reason = "scikit-learn's argument name")]
    fn predict_proba<'py>(
        &self,
        py: Python<'py>,
        X: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let r = self.with_data(py, X, |m, x| m.responsibilities(x))?;
        Ok(Array2::from_shape_fn((r.nrows(), r.ncols()), |(i, j)| r[(i, j)]).into_pyarray(py))
    }

    /// The most probable component of every row: shape (N,), int64.
    #[allow(non_snake_case, reason = "scikit-learn's argument name")]
    fn predict<'py>(
        &self,
        py: Python<'py>,
        X: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<i64>>> {
        let r = self.with_data(py, X, |m, x| m.responsibilities(x))?;
        let labels = Array1::from_shape_fn(r.nrows(), |i| {
            let mut best = 0;
            for j in 1..r.ncols() {
                if r[(i, j)] > r[(i, best)] {
                    best = j;
                }
            }
            best as i64
        });
        Ok(labels.into_pyarray(py))
    }

    /// Bayesian information criterion on X: -2 N score(X) + p ln N.
    #[allow(non_snake_case, reason = "scikit-learn's argument name")]
    fn bic<'py>(&self, py: Python<'py>, X: &Bound<'py, PyAny>) -> PyResult<f64> {
        self.with_data(py, X, |m, x| m.bic(x))
    }

    /// Akaike information criterion on X: -2 N score(X) + 2 p.
    #[allow(non_snake_case, reason = "scikit-learn's argument name")]
    fn aic<'py>(&self, py: Python<'py>, X: &Bound<'py, PyAny>) -> PyResult<f64> {
        self.with_data(py, X, |m, x| {
            let ll = m.avg_log_likelihood(x)?;
            Ok(gmm_em::aic(ll, x.nrows(), m.n_components(), m.dim()))
        })
    }

    /// Draws n_samples rows; returns (X (n, D), labels (n,)) as scikit-learn
    /// (rows in the order drawn, not grouped by component). Successive
    /// calls continue one random stream seeded by random_state.
    #[pyo3(signature = (n_samples=1))]
    fn sample<'py>(&mut self, py: Python<'py>, n_samples: usize) -> PyResult<Drawn<'py>> {
        if n_samples == 0 {
            return Err(PyValueError::new_err(
                "n_samples = 0 is invalid: it must be at least 1",
            ));
        }
        let model = self.fitted()?.model.clone();
        let rng = self
            .sample_rng
            .get_or_insert_with(|| StdRng::seed_from_u64(0));
        let (x, labels) = model.sample_labelled(n_samples, rng);
        let d = model.dim();
        let xa = Array2::from_shape_fn((n_samples, d), |(i, j)| x[(i, j)]);
        let la = Array1::from_iter(labels.into_iter().map(|c| c as i64));
        Ok((xa.into_pyarray(py), la.into_pyarray(py)))
    }

    /// Mixing weights, shape (K,).
    #[getter]
    fn weights_<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.fitted()?.model.weights().to_vec().into_pyarray(py))
    }

    /// Component means, shape (K, D).
    #[getter]
    fn means_<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let m = &self.fitted()?.model;
        let a = Array2::from_shape_fn((m.n_components(), m.dim()), |(k, j)| m.mean(k)[j]);
        Ok(a.into_pyarray(py))
    }

    /// Component covariances, shape (K, D, D).
    #[getter]
    fn covariances_<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let m = &self.fitted()?.model;
        let a = Array3::from_shape_fn((m.n_components(), m.dim(), m.dim()), |(k, i, j)| {
            m.covariance(k)[(i, j)]
        });
        Ok(a.into_pyarray(py))
    }

    /// Precision matrices (inverse covariances), shape (K, D, D).
    #[getter]
    fn precisions_<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let m = &self.fitted()?.model;
        let d = m.dim();
        let mut a = Array3::zeros((m.n_components(), d, d));
        for k in 0..m.n_components() {
            let l = m.cholesky_lower(k);
            let mut inv = Mat::<f64>::identity(d, d);
            l.solve_lower_triangular_in_place(inv.as_mut());
            // Σ⁻¹ = L⁻ᵀ L⁻¹
            let p = inv.transpose() * &inv;
            for i in 0..d {
                for j in 0..d {
                    a[[k, i, j]] = p[(i, j)];
                }
            }
        }
        Ok(a.into_pyarray(py))
    }

    /// Whether EM met the tolerance before max_iter.
    #[getter]
    fn converged_(&self) -> PyResult<bool> {
        Ok(self.fitted()?.converged)
    }

    /// EM iterations run.
    #[getter]
    fn n_iter_(&self) -> PyResult<usize> {
        Ok(self.fitted()?.n_iter)
    }

    /// Average log-likelihood measured in the last E-step.
    #[getter]
    fn lower_bound_(&self) -> PyResult<f64> {
        Ok(self.fitted()?.lower_bound)
    }

    /// Number of features D seen in fit.
    #[getter]
    fn n_features_in_(&self) -> PyResult<usize> {
        Ok(self.fitted()?.model.dim())
    }

    /// The start given (or None).
    #[getter]
    fn weights_init(&self, py: Python<'_>) -> Option<Py<PyAny>> {
        self.weights_init.as_ref().map(|v| v.clone_ref(py))
    }

    #[setter]
    fn set_weights_init(&mut self, v: Option<Py<PyAny>>) {
        self.weights_init = v;
    }

    /// The start given (or None).
    #[getter]
    fn means_init(&self, py: Python<'_>) -> Option<Py<PyAny>> {
        self.means_init.as_ref().map(|v| v.clone_ref(py))
    }

    #[setter]
    fn set_means_init(&mut self, v: Option<Py<PyAny>>) {
        self.means_init = v;
    }

    /// The start given (or None).
    #[getter]
    fn precisions_init(&self, py: Python<'_>) -> Option<Py<PyAny>> {
        self.precisions_init.as_ref().map(|v| v.clone_ref(py))
    }

    #[setter]
    fn set_precisions_init(&mut self, v: Option<Py<PyAny>>) {
        self.precisions_init = v;
    }

    /// The constructor's arguments as a dict (scikit-learn's get_params).
    #[pyo3(signature = (deep=true))]
    fn get_params<'py>(&self, py: Python<'py>, deep: bool) -> PyResult<Bound<'py, PyDict>> {
        let _ = deep;
        let d = PyDict::new(py);
        d.set_item("n_components", self.n_components)?;
        d.set_item("covariance_type", &self.covariance_type)?;
        d.set_item("tol", self.tol)?;
        d.set_item("reg_covar", self.reg_covar)?;
        d.set_item("max_iter", self.max_iter)?;
        d.set_item("n_init", self.n_init)?;
        d.set_item("init_params", &self.init_params)?;
        d.set_item("weights_init", self.weights_init(py))?;
        d.set_item("means_init", self.means_init(py))?;
        d.set_item("precisions_init", self.precisions_init(py))?;
        d.set_item("random_state", self.random_state)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "GaussianMixture(n_components={}, tol={}, reg_covar={}, max_iter={}, n_init={}, random_state={})",
            self.n_components,
            self.tol,
            self.reg_covar,
            self.max_iter,
            self.n_init,
            self.random_state
                .map_or_else(|| "None".to_string(), |s| s.to_string())
        )
    }
}

/// A mixture from any of: a fitted `stiffness.GaussianMixture`, an object
/// with `weights_`, `means_`, `covariances_` (scikit-learn) or with
/// `priors`, `means`, `covariances` (the gmr package).
pub(crate) fn mixture_of(obj: &Bound<'_, PyAny>) -> PyResult<Gmm> {
    if let Ok(g) = obj.cast::<GaussianMixture>() {
        return Ok(g.borrow().fitted()?.model.clone());
    }
    let get = |a: &str, b: &str| -> PyResult<Bound<'_, PyAny>> {
        obj.getattr(a).or_else(|_| obj.getattr(b)).map_err(|_| {
            PyTypeError::new_err(format!(
                "gmm must be a fitted stiffness.GaussianMixture or have {a} (or {b}), means and covariances"
            ))
        })
    };
    let w = f64_array_nd(&get("weights_", "priors")?, "gmm weights", 1)?;
    let m = f64_array_nd(&get("means_", "means")?, "gmm means", 2)?;
    let c = f64_array_nd(&get("covariances_", "covariances")?, "gmm covariances", 3)?;
    let (k, d) = (m.shape()[0], m.shape()[1]);
    if w.shape() != [k] || c.shape() != [k, d, d] {
        return Err(PyValueError::new_err(format!(
            "gmm shapes do not fit: weights {:?}, means {:?}, covariances {:?}",
            w.shape(),
            m.shape(),
            c.shape()
        )));
    }
    let (ws, ms, cs) = (slice(&w)?, slice(&m)?, slice(&c)?);
    let means = ms.chunks(d).map(<[f64]>::to_vec).collect();
    let covs = (0..k)
        .map(|c| MatRef::from_row_major_slice(&cs[c * d * d..(c + 1) * d * d], d, d).to_owned())
        .collect();
    Gmm::new(ws.to_vec(), means, covs).map_err(|e| value_error(format!("gmm: {e}")))
}
