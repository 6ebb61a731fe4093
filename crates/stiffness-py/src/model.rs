//! `stiffness.Model` and `stiffness.load_model`: a learned model
//! (stiffness-learn) from Python, read from and written to the CLI's model
//! files; `Model.reproduce` runs the learned controller as `stiffness
//! reproduce` does (stiffness-io's `reproduce`), `Model.report` writes the
//! report `stiffness learn` writes (stiffness-io's `report`).

use std::path::PathBuf;

use nalgebra::{Matrix4, Vector4};
use numpy::ndarray::{Array1, Array3, Array4, ArrayD, IxDyn};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayDyn, PyUntypedArrayMethods, ToPyArray,
};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use stiffness_learn::{Model as Learned, ModelFormat, PhysicalGains};

use stiffness_io::naming::Naming;
use stiffness_io::reproduce::{self, System};

use crate::convert::{f64_array, io_error, no_panic, slice, value_error};
use crate::learn::limit_of;

/// A learned stiffness model: the gains of both systems over the (t, s)
/// grid, the GMR mean and spread of the joint variables, the arm.
///
/// Made by ``stiffness.learn`` or read by ``stiffness.load_model`` (the CLI's
/// ``model.cbor``/``model.json``); ``save`` writes files the CLI reads.
/// Joint variables in the order (theta_x, theta_y, theta_z, dL), in rad and
/// m; t is normalised time and s the arm index, both in [0, 1].
#[pyclass(module = "stiffness", name = "Model", frozen)]
pub(crate) struct Model {
    pub(crate) source: Source,
    pub(crate) summary: Option<Py<PyDict>>,
    pub(crate) warnings: Vec<String>,
}

/// Where a model comes from: a learning run (with what its report needs),
/// or a model file.
pub(crate) enum Source {
    /// `stiffness.learn`: the run, its recordings and its summary.
    Learned(Box<LearnRun>),
    /// `load_model`, `model_from_bytes`.
    File(Box<Learned>),
}

/// A learning run as the report needs it.
pub(crate) struct LearnRun {
    pub(crate) learned: stiffness_learn::Learned,
    pub(crate) recordings: stiffness_learn::Recordings,
    pub(crate) summary: serde_json::Value,
}

type Four<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
);

/// `gains`' four arrays of shape `shape + (4, 4)`.
type FourDyn<'py> = (
    Bound<'py, PyArrayDyn<f64>>,
    Bound<'py, PyArrayDyn<f64>>,
    Bound<'py, PyArrayDyn<f64>>,
    Bound<'py, PyArrayDyn<f64>>,
);

/// `mean_at`'s (q, dq_dt).
type Pair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

fn mat4<'py>(py: Python<'py>, m: &Matrix4<f64>) -> Bound<'py, PyArray2<f64>> {
    // nalgebra is column-major: the transpose's storage is m row by row.
    let t = m.transpose();
    let a = numpy::ndarray::ArrayView2::from_shape((4, 4), t.as_slice())
        .unwrap_or_else(|_| unreachable!("a 4 x 4 matrix has 16 entries"));
    a.to_pyarray(py)
}

fn vec4<'py>(py: Python<'py>, v: &Vector4<f64>) -> Bound<'py, PyArray1<f64>> {
    v.as_slice().to_pyarray(py)
}

/// Writes `m` row-major into `out` (16 values).
fn put(out: &mut [f64], m: &Matrix4<f64>) {
    for i in 0..4 {
        for j in 0..4 {
            out[i * 4 + j] = m[(i, j)];
        }
    }
}

fn system_of(name: &str) -> PyResult<System> {
    System::ALL
        .into_iter()
        .find(|s| s.name() == name)
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "system = {name:?} is invalid: it must be \"time\" or \"arm-index\""
            ))
        })
}

fn format_of(name: &str) -> PyResult<ModelFormat> {
    ModelFormat::ALL
        .into_iter()
        .find(|f| f.name() == name)
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "format = {name:?} is invalid: it must be \"cbor\" or \"json\""
            ))
        })
}

impl Model {
    /// The learned model.
    fn inner(&self) -> &Learned {
        match &self.source {
            Source::Learned(run) => run.learned.model(),
            Source::File(m) => m,
        }
    }

    fn grid4(&self, f: impl Fn(usize, usize) -> Vector4<f64>) -> Array3<f64> {
        let (nt, ns) = (self.inner().grid_t().len(), self.inner().grid_s().len());
        Array3::from_shape_fn((nt, ns, 4), |(i, j, v)| f(i, j)[v])
    }
}

#[pymethods]
impl Model {
    /// Kp and Kv of both systems at normalised time t and arm index s (both
    /// in [0, 1]), in physical units, as ``stiffness gains`` writes them:
    /// (kp_t, kv_t, kp_s, kv_s), each a 4 x 4 array (rows and columns
    /// theta_x, theta_y, theta_z, dL). Bilinear between grid points.
    fn gains_at<'py>(&self, py: Python<'py>, t: f64, s: f64) -> PyResult<Four<'py>> {
        let g = self.inner().gains_at(t, s).map_err(value_error)?;
        Ok((
            mat4(py, &g.kp_t),
            mat4(py, &g.kv_t),
            mat4(py, &g.kp_s),
            mat4(py, &g.kv_s),
        ))
    }

    /// ``gains_at`` over arrays: t and s of the same shape (or one of them
    /// a scalar); returns (kp_t, kv_t, kp_s, kv_s), each of shape
    /// ``shape + (4, 4)``. Every value must lie in [0, 1].
    fn gains<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        s: &Bound<'py, PyAny>,
    ) -> PyResult<FourDyn<'py>> {
        let (ta, sa) = (f64_array(t, "t")?, f64_array(s, "s")?);
        let (tv, sv) = (slice(&ta)?, slice(&sa)?);
        let shape: Vec<usize> = if ta.shape() == sa.shape() || sv.len() == 1 {
            ta.shape().to_vec()
        } else if tv.len() == 1 {
            sa.shape().to_vec()
        } else {
            return Err(PyValueError::new_err(format!(
                "t and s must have the same shape (or one be a scalar), got {:?} and {:?}",
                ta.shape(),
                sa.shape()
            )));
        };
        let n: usize = shape.iter().product();
        let at = |v: &[f64], i: usize| if v.len() == 1 { v[0] } else { v[i] };
        let model = self.inner();
        let bufs = py.detach(|| {
            no_panic(|| {
                let mut out = [
                    vec![0.0; n * 16],
                    vec![0.0; n * 16],
                    vec![0.0; n * 16],
                    vec![0.0; n * 16],
                ];
                for i in 0..n {
                    let g: PhysicalGains = model
                        .gains_at(at(tv, i), at(sv, i))
                        .map_err(|e| PyValueError::new_err(format!("at index {i}: {e}")))?;
                    let [a, b, c, d] = &mut out;
                    put(&mut a[i * 16..(i + 1) * 16], &g.kp_t);
                    put(&mut b[i * 16..(i + 1) * 16], &g.kv_t);
                    put(&mut c[i * 16..(i + 1) * 16], &g.kp_s);
                    put(&mut d[i * 16..(i + 1) * 16], &g.kv_s);
                }
                Ok(out)
            })
        })?;
        let mut full = shape.clone();
        full.extend([4, 4]);
        let [a, b, c, d] = bufs;
        let arr = |v: Vec<f64>| -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
            Ok(ArrayD::from_shape_vec(IxDyn(&full), v)
                .map_err(value_error)?
                .into_pyarray(py))
        };
        Ok((arr(a)?, arr(b)?, arr(c)?, arr(d)?))
    }

    /// The mean joint variables at (t, s) and their time derivative:
    /// (q (4,) in rad and m, dq_dt (4,) in rad/s and m/s).
    fn mean_at<'py>(&self, py: Python<'py>, t: f64, s: f64) -> PyResult<Pair<'py>> {
        let m = self.inner().mean_at(t, s).map_err(value_error)?;
        Ok((vec4(py, &m.q), vec4(py, &m.dq_dt)))
    }

    /// Drives the arm with the learned controller, as ``stiffness
    /// reproduce`` does, and returns its CSV's columns as a dict of 1-D
    /// arrays, one row per (time, marker): "time" (s, float64), "marker"
    /// (int64, 0 the base), "x", "y", "z" (m, float64).
    ///
    /// ``perturb``: "NAME=VALUE[,NAME=VALUE...][@S0:S1][@t=T]", offsets of
    /// the joint variables (NAME theta_x, theta_y, theta_z in rad, dl in m)
    /// of the links with S0 <= s <= S1 (default all) added at normalised
    /// time T (default 0, the start; the first grid time >= T), e.g.
    /// "theta_y=0.2@0.5:1@t=0.9"; default "" (none). Angles within +-pi,
    /// dl within +-0.5 times a link's rest length. ``system``: "time"
    /// (default; the arm driven over time from its initial shape) or
    /// "arm-index" (at every grid time the static pose integrated from the
    /// base; refuses a link range or an onset). ``max_memory``: the memory
    /// limit (bytes, or a size such as "512M", "4G"; 1M to 1024T; default
    /// half the machine's memory) the run's estimate is checked against.
    /// Bad options are a ValueError in the command line's words; runs with
    /// the GIL released.
    #[pyo3(signature = (*, perturb="", system="time", max_memory=None))]
    fn reproduce<'py>(
        &self,
        py: Python<'py>,
        perturb: &str,
        system: &str,
        max_memory: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let system = system_of(system)?;
        let limit = limit_of(max_memory)?;
        let p = reproduce::parse_perturbation(perturb, system).map_err(io_error)?;
        let model = self.inner();
        reproduce::check_perturbation(&p, model, &limit, Naming::Python).map_err(io_error)?;
        let rows = py.detach(|| {
            no_panic(|| {
                reproduce::run(model, &p, system, "the model")
                    .map(|r| r.rows())
                    .map_err(io_error)
            })
        })?;
        let col = |c: usize| Array1::from_iter(rows.iter().map(|r| r[c])).into_pyarray(py);
        let d = PyDict::new(py);
        d.set_item("time", col(0))?;
        d.set_item(
            "marker",
            Array1::from_iter(rows.iter().map(|r| r[1] as i64)).into_pyarray(py),
        )?;
        d.set_item("x", col(2))?;
        d.set_item("y", col(3))?;
        d.set_item("z", col(4))?;
        Ok(d)
    }

    /// Writes the HTML report ``stiffness learn`` writes (report.html: one
    /// self-contained page, every figure inline) to ``path``; with
    /// ``figures=True`` (default False) also each figure as
    /// ``figures/<name>.svg`` in the folder of ``path``, as ``learn`` does.
    /// Only for a model from ``stiffness.learn`` (the report needs the
    /// recordings and the run); a model read from a file is a ValueError.
    /// The page's summary table is ``Model.summary`` (the command line's
    /// also lists its ``model_file``). Renders with the GIL released.
    #[pyo3(signature = (path, *, figures=false))]
    fn report(&self, py: Python<'_>, path: PathBuf, figures: bool) -> PyResult<()> {
        let Source::Learned(run) = &self.source else {
            return Err(PyValueError::new_err(
                "report needs the learning run: this model was read from a file, which holds \
                 no recordings (stiffness.learn returns a model that can report; stiffness \
                 learn writes report.html beside model.cbor)",
            ));
        };
        let files = py.detach(|| {
            no_panic(|| {
                stiffness_io::report::render(
                    &run.learned,
                    &run.recordings,
                    &run.summary,
                    stiffness_io::report::LEARN_TITLE,
                )
                .map_err(io_error)
            })
        })?;
        let folder = path.parent().map(PathBuf::from).unwrap_or_default();
        let os_error = |e: stiffness_io::Error| PyOSError::new_err(e.message().to_string());
        py.detach(|| {
            for (name, bytes) in &files {
                if name == "report.html" {
                    stiffness_io::output::write_atomic(&path, bytes).map_err(os_error)?;
                } else if figures {
                    let file = folder.join(name);
                    if let Some(dir) = file.parent() {
                        std::fs::create_dir_all(dir).map_err(|e| {
                            PyOSError::new_err(format!("cannot create {}: {e}", dir.display()))
                        })?;
                    }
                    stiffness_io::output::write_atomic(&file, bytes).map_err(os_error)?;
                }
            }
            Ok(())
        })
    }

    /// Normalised times of the grid, shape (nt,).
    #[getter]
    fn grid_t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner().grid_t().to_pyarray(py)
    }

    /// Arm indices of the grid, shape (ns,).
    #[getter]
    fn grid_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner().grid_s().to_pyarray(py)
    }

    /// GMR mean of the joint variables on the grid, shape (nt, ns, 4), rad and m.
    #[getter]
    fn mean<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        let mean = self.inner().mean();
        self.grid4(|i, j| *mean.at(i, j)).into_pyarray(py)
    }

    /// GMR standard deviation of the joint variables on the grid, shape
    /// (nt, ns, 4), rad and m.
    #[getter]
    fn std<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        let sd = self.inner().joint_std();
        self.grid4(|i, j| *sd.at(i, j)).into_pyarray(py)
    }

    /// The stiffness and damping maps on the grid, as ``stiffness gains``
    /// writes them: a dict with "t" (nt,), "s" (ns,) and "kp_t", "kv_t",
    /// "kp_s", "kv_s", each (nt, ns, 4, 4) in physical units.
    fn gains_grid<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (nt, ns) = (self.inner().grid_t().len(), self.inner().grid_s().len());
        let mut maps = [
            Array4::<f64>::zeros((nt, ns, 4, 4)),
            Array4::<f64>::zeros((nt, ns, 4, 4)),
            Array4::<f64>::zeros((nt, ns, 4, 4)),
            Array4::<f64>::zeros((nt, ns, 4, 4)),
        ];
        for i in 0..nt {
            for j in 0..ns {
                let g = self.inner().gains_at_grid(i, j).ok_or_else(|| {
                    PyValueError::new_err(format!("the model has no gains at ({i}, {j})"))
                })?;
                for (map, m) in maps.iter_mut().zip([g.kp_t, g.kv_t, g.kp_s, g.kv_s]) {
                    for a in 0..4 {
                        for b in 0..4 {
                            map[[i, j, a, b]] = m[(a, b)];
                        }
                    }
                }
            }
        }
        let d = PyDict::new(py);
        d.set_item("t", self.grid_t(py))?;
        d.set_item("s", self.grid_s(py))?;
        let [a, b, c, e] = maps;
        d.set_item("kp_t", a.into_pyarray(py))?;
        d.set_item("kv_t", b.into_pyarray(py))?;
        d.set_item("kp_s", c.into_pyarray(py))?;
        d.set_item("kv_s", e.into_pyarray(py))?;
        Ok(d)
    }

    /// Number of links of the arm.
    #[getter]
    fn links(&self) -> usize {
        self.inner().links()
    }

    /// Rest length of one link (m).
    #[getter]
    fn rest_length(&self) -> f64 {
        self.inner().rest_length()
    }

    /// Duration of the task (s).
    #[getter]
    fn duration_s(&self) -> f64 {
        self.inner().duration_s()
    }

    /// Number of demonstrations learned from.
    #[getter]
    fn demos(&self) -> usize {
        self.inner().demos()
    }

    /// Number of markers per sample.
    #[getter]
    fn markers(&self) -> usize {
        self.inner().markers()
    }

    /// Number of GMM components used.
    #[getter]
    fn components(&self) -> usize {
        self.inner().gmm().n_components()
    }

    /// The summary: for a model from ``learn``, the dict summary.json holds;
    /// for a model read from a file, what the file tells (links, grid,
    /// components, demos, duration).
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        if let Some(s) = &self.summary {
            return s.bind(py).copy();
        }
        let d = PyDict::new(py);
        d.set_item("links", self.inner().links())?;
        d.set_item("rest_length", self.inner().rest_length())?;
        d.set_item("markers", self.inner().markers())?;
        d.set_item("demos", self.inner().demos())?;
        d.set_item("duration_s", self.inner().duration_s())?;
        d.set_item("grid_t", self.inner().grid_t().len())?;
        d.set_item("grid_s", self.inner().grid_s().len())?;
        d.set_item("components", self.inner().gmm().n_components())?;
        Ok(d)
    }

    /// Warnings of the run that learned it (a list of strings; empty for a
    /// model read from a file).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// Writes the model file: format "cbor" (default) or "json", files the
    /// CLI's ``reproduce --model`` and ``gains --model`` read.
    #[pyo3(signature = (path, format="cbor"))]
    fn save(&self, py: Python<'_>, path: PathBuf, format: &str) -> PyResult<()> {
        let f = format_of(format)?;
        let bytes = self.inner().to_bytes(f).map_err(value_error)?;
        py.detach(|| std::fs::write(&path, bytes))
            .map_err(|e| PyOSError::new_err(format!("cannot write {}: {e}", path.display())))
    }

    /// The model file's bytes in format "cbor" (default) or "json".
    #[pyo3(signature = (format="cbor"))]
    fn to_bytes(&self, format: &str) -> PyResult<Vec<u8>> {
        self.inner()
            .to_bytes(format_of(format)?)
            .map_err(value_error)
    }

    fn __repr__(&self) -> String {
        format!(
            "<stiffness.Model: {} links, grid {} x {}, {} components, {} demos, {:.3} s>",
            self.inner().links(),
            self.inner().grid_t().len(),
            self.inner().grid_s().len(),
            self.inner().gmm().n_components(),
            self.inner().demos(),
            self.inner().duration_s()
        )
    }
}

/// Reads a model file written by ``stiffness learn`` (``model.cbor`` or
/// ``model.json``, told by content) or by ``Model.save``. Raises
/// FileNotFoundError/OSError when it cannot be read, ValueError when it is
/// not a valid model (the CLI's words).
#[pyfunction]
pub(crate) fn load_model(py: Python<'_>, path: PathBuf) -> PyResult<Model> {
    let bytes = py.detach(|| std::fs::read(&path)).map_err(|e| {
        let msg = format!("cannot read {}: {e}", path.display());
        if e.kind() == std::io::ErrorKind::NotFound {
            pyo3::exceptions::PyFileNotFoundError::new_err(msg)
        } else {
            PyOSError::new_err(msg)
        }
    })?;
    model_from_bytes(py, &bytes, &path.display().to_string())
}

/// A model from a file's bytes (``load_model`` without the file).
#[pyfunction]
#[pyo3(signature = (data, source="<bytes>"))]
pub(crate) fn model_from_bytes(py: Python<'_>, data: &[u8], source: &str) -> PyResult<Model> {
    let inner = py.detach(|| {
        no_panic(|| {
            Learned::from_bytes(data).map_err(|e| PyValueError::new_err(format!("{source}: {e}")))
        })
    })?;
    Ok(Model {
        source: Source::File(Box::new(inner)),
        summary: None,
        warnings: Vec::new(),
    })
}
