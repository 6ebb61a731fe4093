//! `stiffness.learn`: the command line's `stiffness learn` from Python.
//!
//! The recordings are a DEMOS.csv path (read by stiffness-io) or columns
//! `demo, time, marker, x, y, z` (a dict of arrays, a NumPy structured
//! array, a pandas DataFrame: anything with `obj["demo"]`), made into the
//! same `stiffness_io::table::Table` a DEMOS.csv gives and validated by the
//! same `stiffness_io::demos::from_table`. The keyword settings are the
//! `learn` options of the command line with `_` for `-`, with its defaults
//! (stiffness-learn's `LearnSettings::default()`), its ranges
//! (`stiffness_learn::ranges`) and its words; the checks the command line
//! makes once the recordings are read (durations, `rest_length` against the
//! recorded arm, `components = "auto:MIN-MAX"` against the training rows,
//! the memory estimate) follow, through the same functions of stiffness-io
//! (`learn_check`, `drop`, `source`, `threads`, `memory`) with the keyword
//! names. Motion-capture files (C3D, wide CSV) are read as the command line
//! reads them. Learning runs with the GIL released, on `threads` threads
//! when given; a panic is a `RuntimeError`.

use std::path::PathBuf;

use mocap_import::Units;
use numpy::PyUntypedArrayMethods;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyList, PyString, PyTuple};
use serde_json::{Value, json};
use stiffness_io::memory::Limit;
use stiffness_io::naming::Naming;
use stiffness_io::show::show;
use stiffness_io::source::MocapChoice;
use stiffness_io::table::Table;
use stiffness_learn::ranges::{self, Bounds};
use stiffness_learn::{
    AlignMethod, AlignSettings, BaseFrame, ComponentRange, DEFAULT_COMPONENT_RANGE, GmmSettings,
    GridSettings, Horizon, LearnError, LearnSettings, LqrSettings, NormKind, PSplineSettings,
    PolynomialSettings, SmootherKind, Terminal, ValidLearnSettings,
};

use crate::convert::{f64_array, io_error, no_panic, slice};
use crate::model::{LearnRun, Model, Source};
/// `n_init`'s range.
const N_INIT: Bounds = Bounds::int(1, stiffness_learn::MAX_N_INIT as u64);
/// `boundary_band`'s range.
const BOUNDARY_BAND: Bounds = Bounds::closed(0.0, 0.5);
/// `seed`'s range.
const SEED: Bounds = Bounds::int(0, u64::MAX);

/// One keyword of `learn`: its name, the metavariable and help of
/// `stiffness learn --help` (with keyword names), its range.
struct Opt {
    name: &'static str,
    help: &'static str,
    bounds: Option<Bounds>,
    /// Extra words after the range ("and below links").
    more: &'static str,
}

const fn opt(name: &'static str, help: &'static str, bounds: Option<Bounds>) -> Opt {
    Opt {
        name,
        help,
        bounds,
        more: "",
    }
}

/// The keywords, in the order of `stiffness learn --help`.
const OPTIONS: &[Opt] = &[
    opt(
        "seed",
        "Random seed (the default GMM initialisation is deterministic).",
        Some(SEED),
    ),
    opt(
        "links",
        "Number of links N of the chain.",
        Some(ranges::LINKS),
    ),
    Opt {
        name: "components",
        help: "GMM components K (capped by the data: at most one per 60 training rows and one \
               per two grid times), or \"auto\" / \"auto:MIN-MAX\": fit every K in MIN..=MAX \
               (default 5-40, MAX capped the same way) and keep the lowest BIC.",
        bounds: Some(ranges::COMPONENTS),
        more: " (MIN at most the training rows)",
    },
    opt(
        "align",
        "Temporal alignment of the demonstrations before the joint variables: \"none\", \
         \"dtw\" (DTW of the tip's approach onto the medoid demo) or \"landmarks\" (warps \
         through the tip's approach start and arrival).",
        None,
    ),
    opt(
        "align_band",
        "Sakoe-Chiba band of align=\"dtw\", a fraction of the length (ignored otherwise).",
        Some(ranges::ALIGN_BAND),
    ),
    Opt {
        name: "degree",
        help: "Total degree of the polynomial smoother (selects it with smoother=\"auto\"); \
               None: P-splines (7 with smoother=\"polynomial\").",
        bounds: Some(ranges::DEGREE),
        more: ", and below links",
    },
    opt(
        "smoother",
        "Surface smoother: \"auto\" (P-splines unless degree is given, then the polynomial), \
         \"pspline\" (tensor-product P-splines, penalty by GCV per joint variable) or \
         \"polynomial\" (the paper's least-squares polynomial surface of total degree degree).",
        None,
    ),
    opt(
        "segments_t",
        "P-spline segments along t.",
        Some(ranges::SEGMENTS_T),
    ),
    opt(
        "segments_s",
        "P-spline segments along s.",
        Some(ranges::SEGMENTS_S),
    ),
    opt(
        "horizon",
        "Horizon of the minimal-intervention controller: \"finite\" (discrete recursion, eq. 6), \
         \"finite-continuous\" (Riccati ODE) or \"infinite\" (eq. 7, at every grid point).",
        None,
    ),
    opt(
        "terminal",
        "Terminal cost of a finite horizon, along t and along s: \"stationary\" (the algebraic \
         Riccati solution for the last Q: the gains at the end equal the infinite-horizon ones, \
         the arm stays stiff) or \"zero\" (the paper's example: the gains fall to 0 at the end). \
         Ignored with horizon=\"infinite\".",
        None,
    ),
    opt(
        "r",
        "Control weight r (R = r I in standardised joint variables, time in seconds).",
        Some(ranges::R),
    ),
    opt(
        "grid_t",
        "Number of t values of the grid.",
        Some(ranges::GRID_T),
    ),
    opt(
        "train_s",
        "Number of links (evenly picked) whose grid rows train the GMM.",
        Some(ranges::TRAIN_S),
    ),
    opt(
        "norm",
        "Scalar shown for the stiffness matrices (the summary's contrasts): \"spectral\", \
         \"trace\", \"det\" or \"max-eig\".",
        None,
    ),
    Opt {
        name: "rest_length",
        help: "Rest length of the arm in metres (None: estimated from the data).",
        bounds: Some(ranges::REST_LENGTH),
        more: ", and within a factor 10 of the estimate",
    },
    opt(
        "explore_end",
        "Normalised time where the exploration ends, for the contrasts (None: 0.45).",
        Some(ranges::EXPLORE_END),
    ),
    opt("max_iter", "Maximum EM iterations.", Some(ranges::MAX_ITER)),
    opt(
        "tol",
        "EM tolerance on the average log-likelihood.",
        Some(ranges::TOL),
    ),
    opt(
        "reg",
        "EM covariance regulariser (standardised units).",
        Some(ranges::REG),
    ),
    opt(
        "n_init",
        "EM starts: the deterministic time-based start, then N - 1 k-means++ starts from \
         seed + 1, seed + 2, ...; the highest log-likelihood is kept (the summary's em_starts \
         lists every start).",
        Some(N_INIT),
    ),
    opt(
        "boundary_band",
        "Reflection band at the borders of (t, s): training rows within F of t = 0, t = 1, \
         s = 0 or s = 1 are mirrored across that border before EM (0 = none).",
        Some(BOUNDARY_BAND),
    ),
    opt(
        "base_frame",
        "Base frame of the chain: \"auto\" (from the recordings: origin at marker 0, x along \
         the arm's mean start direction, y along the principal direction of the markers' motion \
         across it), or 9 numbers OX,OY,OZ,XX,XY,XZ,YX,YY,YZ as a string or a sequence (origin \
         in metres, the arm's direction, a y direction).",
        None,
    ),
    opt(
        "drop_markers",
        "Markers to leave out: ids as a sequence of ints or a comma-separated str (e.g. one \
         hidden through a demo); the others are renumbered in order. Marker 0, the base, \
         stays. None: none.",
        None,
    ),
    opt(
        "drop_demos",
        "Demos to leave out: ids as a sequence of ints or a comma-separated str. None: none.",
        None,
    ),
    opt(
        "markers",
        "Motion-capture markers to keep, by label, base first (C3D and wide CSV): a sequence \
         of str or a comma-separated str. None: every labelled marker in the file's order, \
         with a warning that lists it.",
        None,
    ),
    opt(
        "units",
        "Unit of motion-capture coordinates: \"mm\", \"cm\" or \"m\". None: C3D its \
         POINT:UNITS, wide CSV m.",
        None,
    ),
    opt(
        "threads",
        "Worker threads; 1 means strictly single-threaded (the model is the same for any \
         number). None: rayon's pool (all cores unless RAYON_NUM_THREADS says otherwise). \
         Range: 1 to 8 x the available cores, at most 1024.",
        None,
    ),
    opt(
        "max_memory",
        "Memory limit the run's estimate is checked against before any work: bytes (an int) \
         or a size with a binary unit (\"512M\", \"4G\"). None: half the machine's memory. \
         Range: 1M to 1024T.",
        None,
    ),
];

/// The command line's options that concern its files, not the model: why
/// `learn` has no such keyword.
const FILE_OPTIONS: &[(&str, &str)] = &[
    ("out", "learn returns the Model; Model.save writes it"),
    ("quiet", "learn prints nothing"),
    ("no_report", "learn writes no report"),
    ("model_format", "choose it in Model.save / Model.to_bytes"),
    ("demos", "the recordings are the first, positional argument"),
];

/// The command line's `SmootherArg`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Smoother {
    Auto,
    Pspline,
    Polynomial,
}

/// The command line's `MethodOptions` plus `seed`, integers as given
/// (range-checked by [`Opts::check`]).
#[derive(Debug, Clone)]
struct Opts {
    seed: i128,
    links: i128,
    components: Components,
    align: AlignMethod,
    align_band: f64,
    degree: Option<i128>,
    smoother: Smoother,
    segments_t: i128,
    segments_s: i128,
    horizon: Horizon,
    terminal: Terminal,
    r: f64,
    grid_t: i128,
    train_s: i128,
    norm: NormKind,
    rest_length: Option<f64>,
    explore_end: Option<f64>,
    max_iter: i128,
    tol: f64,
    reg: f64,
    n_init: i128,
    boundary_band: f64,
    base_frame: BaseFrame,
    drop_markers: Vec<i64>,
    drop_demos: Vec<i64>,
    mocap: MocapChoice,
    threads: Option<i128>,
    max_memory: Option<u64>,
}

/// `components`: K, or the range of K the lowest BIC chooses from, with
/// the text it was given as (for messages).
#[derive(Debug, Clone)]
enum Components {
    Fixed(i128),
    Auto {
        min: usize,
        max: usize,
        text: String,
    },
}

impl Components {
    fn text(&self) -> String {
        match self {
            Self::Fixed(k) => k.to_string(),
            Self::Auto { text, .. } => text.clone(),
        }
    }
}

impl Default for Opts {
    fn default() -> Self {
        let d = LearnSettings::default();
        let p = PSplineSettings::default();
        Self {
            seed: d.gmm.seed.into(),
            links: d.links as i128,
            components: Components::Fixed(d.gmm.components as i128),
            align: d.align.method,
            align_band: d.align.band,
            degree: None,
            smoother: Smoother::Auto,
            segments_t: p.segments_t as i128,
            segments_s: p.segments_s as i128,
            horizon: d.lqr.horizon,
            terminal: d.lqr.terminal,
            r: d.lqr.r,
            grid_t: d.grid.grid_t as i128,
            train_s: d.grid.train_s as i128,
            norm: d.norm,
            rest_length: d.rest_length,
            explore_end: None,
            max_iter: d.gmm.max_iter as i128,
            tol: d.gmm.tol,
            reg: d.gmm.reg,
            n_init: d.gmm.n_init as i128,
            boundary_band: d.gmm.boundary_band,
            base_frame: d.base_frame,
            drop_markers: Vec::new(),
            drop_demos: Vec::new(),
            mocap: MocapChoice::default(),
            threads: None,
            max_memory: None,
        }
    }
}

/// The command line's out-of-range words, with the keyword for the option.
fn out_of_range(name: &str, value: impl std::fmt::Display, bounds: Bounds) -> PyErr {
    let kind = match bounds {
        Bounds::Int { .. } => "an integer from ",
        Bounds::Real { .. } => "",
    };
    PyValueError::new_err(format!(
        "{name} {value} is out of range: must be {kind}{} (see docs/limits.md)",
        bounds.text()
    ))
}

fn check_int(name: &str, v: i128, bounds: Bounds) -> PyResult<usize> {
    match u64::try_from(v) {
        Ok(u) if bounds.contains_int(u) => {
            usize::try_from(u).map_err(|_| out_of_range(name, v, bounds))
        }
        _ => Err(out_of_range(name, v, bounds)),
    }
}

fn check_real(name: &str, v: f64, bounds: Bounds) -> PyResult<f64> {
    if bounds.contains_real(v) {
        Ok(v)
    } else {
        Err(out_of_range(name, show(v), bounds))
    }
}

fn type_name(v: &Bound<'_, PyAny>) -> String {
    v.get_type()
        .name()
        .map_or_else(|_| "?".into(), |n| n.to_string())
}

/// An integer keyword (a Python or NumPy integer; not a bool, not a float).
fn int_of(name: &str, v: &Bound<'_, PyAny>) -> PyResult<i128> {
    if v.is_instance_of::<PyBool>() || v.is_instance_of::<PyFloat>() {
        return Err(PyTypeError::new_err(format!(
            "{name} must be an integer, got {}",
            type_name(v)
        )));
    }
    v.extract::<i128>().map_err(|_| {
        PyTypeError::new_err(format!("{name} must be an integer, got {}", type_name(v)))
    })
}

/// A real keyword (an int or a float, Python's or NumPy's; not a bool).
fn real_of(name: &str, v: &Bound<'_, PyAny>) -> PyResult<f64> {
    if v.is_instance_of::<PyBool>() {
        return Err(PyTypeError::new_err(format!(
            "{name} must be a number, got bool"
        )));
    }
    v.extract::<f64>()
        .map_err(|_| PyTypeError::new_err(format!("{name} must be a number, got {}", type_name(v))))
}

fn str_of(name: &str, v: &Bound<'_, PyAny>) -> PyResult<String> {
    v.cast::<PyString>()
        .map(|s| s.to_string())
        .map_err(|_| PyTypeError::new_err(format!("{name} must be a str, got {}", type_name(v))))
}

fn named<T, E: std::fmt::Display>(name: &str, r: Result<T, E>) -> PyResult<T> {
    r.map_err(|e| {
        let m = e.to_string();
        if m.contains(name) || m.contains(&name.replace('_', "-")) {
            PyValueError::new_err(m)
        } else {
            PyValueError::new_err(format!("{name}: {m}"))
        }
    })
}

/// `components`: an integer K, or "K", "auto", "auto:MIN-MAX" (the command
/// line's `parse_components`, its words).
fn components_of(v: &Bound<'_, PyAny>) -> PyResult<Components> {
    if !v.is_instance_of::<PyString>() {
        let k = int_of("components", v).map_err(|_| {
            PyTypeError::new_err(format!(
                "components must be an integer, \"auto\" or \"auto:MIN-MAX\", got {}",
                type_name(v)
            ))
        })?;
        if k == 0 {
            return Err(PyValueError::new_err("components must be at least 1"));
        }
        return Ok(Components::Fixed(k));
    }
    let text = str_of("components", v)?;
    let bad = |why: &str| PyValueError::new_err(format!("components {text}: {why}"));
    match text.strip_prefix("auto") {
        Some("") => Ok(Components::Auto {
            min: DEFAULT_COMPONENT_RANGE.min,
            max: DEFAULT_COMPONENT_RANGE.max,
            text,
        }),
        Some(range) => {
            let parsed = range.strip_prefix(':').and_then(|r| {
                let (a, b) = r.split_once('-')?;
                Some((
                    a.trim().parse::<usize>().ok()?,
                    b.trim().parse::<usize>().ok()?,
                ))
            });
            let Some((min, max)) = parsed else {
                return Err(bad(
                    "expected auto:MIN-MAX with whole numbers, e.g. auto:5-40",
                ));
            };
            if min == 0 {
                return Err(bad("MIN must be at least 1"));
            }
            if min > max {
                return Err(bad("the range is reversed: MIN must not exceed MAX"));
            }
            Ok(Components::Auto { min, max, text })
        }
        None => match text.trim().parse::<i128>() {
            Ok(0) => Err(PyValueError::new_err("components must be at least 1")),
            Ok(k) if k > 0 => Ok(Components::Fixed(k)),
            _ => Err(bad("expected a whole number K, auto or auto:MIN-MAX")),
        },
    }
}

/// `base_frame`: "auto", "OX,...,YZ", or a sequence of 9 numbers.
fn base_frame_of(v: &Bound<'_, PyAny>) -> PyResult<BaseFrame> {
    let text = if v.is_instance_of::<PyString>() {
        str_of("base_frame", v)?
    } else if v.is_instance_of::<PyList>()
        || v.is_instance_of::<PyTuple>()
        || v.hasattr("__array__")?
    {
        let a = f64_array(v, "base_frame")?;
        let vals = slice(&a)?;
        if a.ndim() != 1 || vals.len() != 9 {
            return Err(PyValueError::new_err(format!(
                "base_frame must be \"auto\" or 9 numbers OX,OY,OZ,XX,XY,XZ,YX,YY,YZ, got shape {:?}",
                a.shape()
            )));
        }
        vals.iter().map(|x| show(*x)).collect::<Vec<_>>().join(",")
    } else {
        return Err(PyTypeError::new_err(format!(
            "base_frame must be \"auto\", a str of 9 numbers or a sequence of 9 numbers, got {}",
            type_name(v)
        )));
    };
    named("base_frame", text.parse::<BaseFrame>())
}

impl Opts {
    /// The keywords, type-checked (ranges follow in [`Opts::check`]).
    fn from_kwargs(kw: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut o = Self::default();
        let Some(kw) = kw else { return Ok(o) };
        for (k, v) in kw.iter() {
            let key: String = k.extract()?;
            let none = v.is_none();
            match key.as_str() {
                "seed" => o.seed = int_of("seed", &v)?,
                "links" => o.links = int_of("links", &v)?,
                "components" => o.components = components_of(&v)?,
                "align" => o.align = named("align", str_of("align", &v)?.parse::<AlignMethod>())?,
                "align_band" => o.align_band = real_of("align_band", &v)?,
                "degree" => {
                    o.degree = if none {
                        None
                    } else {
                        Some(int_of("degree", &v)?)
                    }
                }
                "smoother" => {
                    o.smoother = match str_of("smoother", &v)?.as_str() {
                        "auto" => Smoother::Auto,
                        "pspline" => Smoother::Pspline,
                        "polynomial" => Smoother::Polynomial,
                        other => {
                            return Err(PyValueError::new_err(format!(
                                "smoother: unknown smoother '{other}' (expected auto, pspline or polynomial)"
                            )));
                        }
                    }
                }
                "segments_t" => o.segments_t = int_of("segments_t", &v)?,
                "segments_s" => o.segments_s = int_of("segments_s", &v)?,
                "horizon" => {
                    o.horizon = named("horizon", str_of("horizon", &v)?.parse::<Horizon>())?
                }
                "terminal" => {
                    o.terminal = named("terminal", str_of("terminal", &v)?.parse::<Terminal>())?
                }
                "r" => o.r = real_of("r", &v)?,
                "grid_t" => o.grid_t = int_of("grid_t", &v)?,
                "train_s" => o.train_s = int_of("train_s", &v)?,
                "norm" => o.norm = named("norm", str_of("norm", &v)?.parse::<NormKind>())?,
                "rest_length" => {
                    o.rest_length = if none {
                        None
                    } else {
                        Some(real_of("rest_length", &v)?)
                    }
                }
                "explore_end" => {
                    o.explore_end = if none {
                        None
                    } else {
                        Some(real_of("explore_end", &v)?)
                    }
                }
                "max_iter" => o.max_iter = int_of("max_iter", &v)?,
                "tol" => o.tol = real_of("tol", &v)?,
                "reg" => o.reg = real_of("reg", &v)?,
                "n_init" => o.n_init = int_of("n_init", &v)?,
                "boundary_band" => o.boundary_band = real_of("boundary_band", &v)?,
                "base_frame" => o.base_frame = base_frame_of(&v)?,
                "drop_markers" => o.drop_markers = ids_of("drop_markers", &v)?,
                "drop_demos" => o.drop_demos = ids_of("drop_demos", &v)?,
                "markers" => o.mocap.markers = if none { None } else { Some(labels_of(&v)?) },
                "units" => {
                    o.mocap.units = if none {
                        None
                    } else {
                        Some(named("units", str_of("units", &v)?.parse::<Units>())?)
                    }
                }
                "threads" => {
                    o.threads = if none {
                        None
                    } else {
                        Some(int_of("threads", &v)?)
                    }
                }
                "max_memory" => o.max_memory = size_of(Some(&v))?,
                other => {
                    let why = FILE_OPTIONS
                        .iter()
                        .find(|(n, _)| *n == other)
                        .map_or_else(String::new, |(_, w)| format!(" ({w})"));
                    return Err(PyTypeError::new_err(format!(
                        "learn() got an unexpected keyword argument '{other}'{why}; the settings \
                         are: {}",
                        OPTIONS
                            .iter()
                            .map(|o| o.name)
                            .collect::<Vec<_>>()
                            .join(", ")
                    )));
                }
            }
        }
        Ok(o)
    }

    /// The command line's `check_learn` + `check_method`, in its order.
    fn check(&self) -> PyResult<Checked> {
        let threads = self.threads.map(check_threads).transpose()?;
        let limit = limit_given(self.max_memory)?;
        let seed = check_int("seed", self.seed, SEED)? as u64;
        let links = check_int("links", self.links, ranges::LINKS)?;
        let components = match &self.components {
            Components::Fixed(k) => (check_int("components", *k, ranges::COMPONENTS)?, None),
            Components::Auto { min, max, .. } => {
                check_int("components", *max as i128, ranges::COMPONENTS)?;
                (
                    *max,
                    Some(ComponentRange {
                        min: *min,
                        max: *max,
                    }),
                )
            }
        };
        check_real("align_band", self.align_band, ranges::ALIGN_BAND)?;
        let n_init = check_int("n_init", self.n_init, N_INIT)?;
        check_real("boundary_band", self.boundary_band, BOUNDARY_BAND)?;
        let degree = self
            .degree
            .map(|d| check_int("degree", d, ranges::DEGREE))
            .transpose()?;
        let segments_t = check_int("segments_t", self.segments_t, ranges::SEGMENTS_T)?;
        let segments_s = check_int("segments_s", self.segments_s, ranges::SEGMENTS_S)?;
        check_real("r", self.r, ranges::R)?;
        let grid_t = check_int("grid_t", self.grid_t, ranges::GRID_T)?;
        let train_s = check_int("train_s", self.train_s, ranges::TRAIN_S)?;
        if let Some(l) = self.rest_length {
            check_real("rest_length", l, ranges::REST_LENGTH)?;
        }
        if let Some(e) = self.explore_end {
            check_real("explore_end", e, ranges::EXPLORE_END)?;
        }
        let max_iter = check_int("max_iter", self.max_iter, ranges::MAX_ITER)?;
        check_real("tol", self.tol, ranges::TOL)?;
        check_real("reg", self.reg, ranges::REG)?;
        let polynomial = match (self.smoother, degree) {
            (Smoother::Polynomial, d) | (Smoother::Auto, d @ Some(_)) => {
                Some(d.unwrap_or(PolynomialSettings::default().degree))
            }
            _ => None,
        };
        if let Some(d) = polynomial
            && d >= links
        {
            return Err(PyValueError::new_err(format!(
                "degree {d} (the polynomial smoother) needs at least {} links, links is {links}: \
                 along s the surface is fitted through the links' positions",
                d + 1
            )));
        }
        let smoother = match polynomial {
            Some(degree) => SmootherKind::Polynomial(PolynomialSettings { degree }),
            None => SmootherKind::PSpline(PSplineSettings {
                segments_t,
                segments_s,
            }),
        };
        let settings = LearnSettings {
            links,
            smoother,
            gmm: GmmSettings {
                components: components.0,
                max_iter,
                tol: self.tol,
                reg: self.reg,
                seed,
                auto: components.1,
                n_init,
                boundary_band: self.boundary_band,
                ..GmmSettings::default()
            },
            lqr: LqrSettings {
                horizon: self.horizon,
                r: self.r,
                terminal: self.terminal,
            },
            grid: GridSettings { grid_t, train_s },
            rest_length: self.rest_length,
            norm: self.norm,
            explore_end: self.explore_end,
            align: AlignSettings {
                method: self.align,
                band: self.align_band,
            },
            base_frame: self.base_frame,
        }
        .check()
        .map_err(learn_error)?;
        Ok(Checked {
            settings,
            components_text: self.components.text(),
            threads,
            limit,
        })
    }
}

/// Checked settings, and what the data checks need to name.
struct Checked {
    settings: ValidLearnSettings,
    components_text: String,
    threads: Option<usize>,
    limit: Limit,
}

/// `threads`: 1 to stiffness-io's `max_threads()`, the command line's words.
fn check_threads(n: i128) -> PyResult<usize> {
    let as_usize = usize::try_from(n).unwrap_or(0);
    stiffness_io::threads::check_threads(as_usize, Naming::Python).map_err(|e| {
        // A negative count is named as given.
        let m = e.message().to_string();
        PyValueError::new_err(m.replacen(
            &format!("threads {as_usize} "),
            &format!("threads {n} "),
            1,
        ))
    })
}

/// `max_memory`: None, bytes (an int) or a size ("512M", "4G").
fn size_of(v: Option<&Bound<'_, PyAny>>) -> PyResult<Option<u64>> {
    let Some(v) = v.filter(|v| !v.is_none()) else {
        return Ok(None);
    };
    if v.is_instance_of::<PyString>() {
        let text = str_of("max_memory", v)?;
        return stiffness_io::memory::parse_size(&text)
            .map(Some)
            .map_err(|e| PyValueError::new_err(format!("max_memory: {e}")));
    }
    let n = int_of("max_memory", v).map_err(|_| {
        PyTypeError::new_err(format!(
            "max_memory must be an int (bytes), a str such as \"4G\" or None, got {}",
            type_name(v)
        ))
    })?;
    // Out of u64 is out of range all the same.
    Ok(Some(u64::try_from(n).unwrap_or(0)))
}

/// The memory limit: the one given, or the machine's default.
fn limit_given(bytes: Option<u64>) -> PyResult<Limit> {
    match bytes {
        Some(b) => Limit::given(b, Naming::Python).map_err(io_error),
        None => Ok(Limit::default_for_machine()),
    }
}

/// The memory limit of a `max_memory` keyword (for `Model.reproduce`).
pub(crate) fn limit_of(v: Option<&Bound<'_, PyAny>>) -> PyResult<Limit> {
    limit_given(size_of(v)?)
}

/// `drop_markers`, `drop_demos`: None, a comma-separated str, or a
/// sequence of ints; sorted, each once (the command line's `parse_ids`).
fn ids_of(name: &str, v: &Bound<'_, PyAny>) -> PyResult<Vec<i64>> {
    if v.is_none() {
        return Ok(Vec::new());
    }
    let text = if v.is_instance_of::<PyString>() {
        str_of(name, v)?
    } else {
        let items = v.try_iter().map_err(|_| {
            PyTypeError::new_err(format!(
                "{name} must be a sequence of ints, a comma-separated str or None, got {}",
                type_name(v)
            ))
        })?;
        let mut ids = Vec::new();
        for item in items {
            let id = int_of(name, &item?)?;
            ids.push(id.to_string());
        }
        ids.join(",")
    };
    stiffness_io::drop::parse_ids(&text, name, Naming::Python).map_err(io_error)
}

/// `markers`: a comma-separated str or a sequence of str (labels).
fn labels_of(v: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    if v.is_instance_of::<PyString>() {
        return Ok(str_of("markers", v)?
            .split(',')
            .map(str::to_string)
            .collect());
    }
    let items = v.try_iter().map_err(|_| {
        PyTypeError::new_err(format!(
            "markers must be a sequence of str, a comma-separated str or None, got {}",
            type_name(v)
        ))
    })?;
    items.map(|item| str_of("markers", &item?)).collect()
}

fn learn_error(e: LearnError) -> PyErr {
    if e.is_input_error() {
        PyValueError::new_err(e.to_string())
    } else {
        PyRuntimeError::new_err(e.to_string())
    }
}

/// Whether `v` is a path: a str or an os.PathLike.
fn is_path(v: &Bound<'_, PyAny>, pathlike: &Bound<'_, PyAny>) -> PyResult<bool> {
    Ok(v.is_instance_of::<PyString>() || v.is_instance(pathlike)?)
}

/// The recordings as the table DEMOS.csv gives, and the warnings of
/// reading them: from a DEMOS.csv path or motion-capture files (one path,
/// or a list or tuple of paths; stiffness-io's `read_source`, as `learn
/// --demos FILES`), or from columns.
fn table_of(
    py: Python<'_>,
    demos: &Bound<'_, PyAny>,
    mocap: &MocapChoice,
    limit: &Limit,
) -> PyResult<(Table, Vec<String>)> {
    let os = py.import("os")?;
    let pathlike = os.getattr("PathLike")?;
    let paths: Option<Vec<PathBuf>> = if is_path(demos, &pathlike)? {
        Some(vec![demos.extract()?])
    } else if (demos.is_instance_of::<PyList>() || demos.is_instance_of::<PyTuple>())
        && demos.len()? > 0
        && demos
            .try_iter()?
            .all(|v| v.is_ok_and(|v| is_path(&v, &pathlike).unwrap_or(false)))
    {
        Some(demos.extract()?)
    } else {
        None
    };
    if let Some(paths) = paths {
        let source = py.detach(|| {
            no_panic(|| {
                stiffness_io::source::read_source("demos", &paths, mocap, limit, Naming::Python)
                    .map_err(io_error)
            })
        });
        return match source {
            Ok(s) => Ok((s.table, s.warnings)),
            // A missing file is Python's FileNotFoundError.
            Err(e) if paths.iter().any(|p| !p.exists()) => Err(
                pyo3::exceptions::PyFileNotFoundError::new_err(e.value(py).to_string()),
            ),
            Err(e) => Err(e),
        };
    }
    if demos.is_instance_of::<pyo3::types::PyBytes>() {
        return Err(PyTypeError::new_err(
            "demos must be a DEMOS.csv path (str or os.PathLike), motion-capture files (a path \
             or a list of paths) or columns demo, time, marker, x, y, z (a dict of arrays, a \
             structured array, a DataFrame), got bytes",
        ));
    }
    for (key, given) in [
        ("markers", mocap.markers.is_some()),
        ("units", mocap.units.is_some()),
    ] {
        if given {
            return Err(PyValueError::new_err(format!(
                "{key} applies to motion-capture files (C3D, wide CSV); the columns given are \
                 a DEMOS.csv's, whose markers are numbered from the base and in metres"
            )));
        }
    }
    Ok((columns_table(demos)?, Vec::new()))
}

/// The names of `obj`'s columns, for messages: a dict's or DataFrame's
/// keys, a structured array's field names.
fn column_names(obj: &Bound<'_, PyAny>) -> Vec<String> {
    let names = if let Ok(d) = obj.cast::<PyDict>() {
        Some(d.keys().into_any())
    } else if let Ok(n) = obj.getattr("dtype").and_then(|d| d.getattr("names")) {
        (!n.is_none()).then_some(n)
    } else {
        obj.getattr("columns").ok()
    };
    names
        .and_then(|n| n.try_iter().ok())
        .map(|it| {
            it.filter_map(Result::ok)
                .map(|x| x.str().map_or_else(|_| "?".into(), |s| s.to_string()))
                .collect()
        })
        .unwrap_or_default()
}

const SOURCE: &str = "demos";

fn columns_table(obj: &Bound<'_, PyAny>) -> PyResult<Table> {
    if !obj.hasattr("__getitem__")? {
        return Err(PyTypeError::new_err(format!(
            "demos must be a DEMOS.csv path (str or os.PathLike) or columns demo, time, marker, \
             x, y, z (a dict of arrays, a structured array, a DataFrame), got {}",
            type_name(obj)
        )));
    }
    let mut cols = Vec::with_capacity(6);
    for name in stiffness_io::demos::COLUMNS {
        let col = obj.get_item(name).map_err(|_| {
            PyValueError::new_err(format!(
                "{SOURCE}: no column named '{name}' (columns: {})",
                stiffness_io::show::shorten(&column_names(obj).join(", "))
            ))
        })?;
        let label = format!("demos['{name}']");
        // A pandas Series converts through __array__.
        let a = f64_array(&col, &label)?;
        if a.ndim() != 1 {
            return Err(PyValueError::new_err(format!(
                "{label} must be a 1-D column, got shape {:?}",
                a.shape()
            )));
        }
        cols.push(slice(&a)?.to_vec());
    }
    let rows = cols[0].len();
    for (c, name) in cols.iter().zip(stiffness_io::demos::COLUMNS) {
        if c.len() != rows {
            return Err(PyValueError::new_err(format!(
                "{SOURCE}: the columns differ in length: 'demo' has {rows} rows, '{name}' has {}",
                c.len()
            )));
        }
    }
    if rows == 0 {
        return Err(PyValueError::new_err(format!(
            "{SOURCE}: header line but no data rows"
        )));
    }
    let mut data = Vec::with_capacity(rows * 6);
    for i in 0..rows {
        for (c, name) in cols.iter().zip(stiffness_io::demos::COLUMNS) {
            let v = c[i];
            if !v.is_finite() {
                return Err(PyValueError::new_err(format!(
                    "{SOURCE}: line {}, column '{name}': {v} where a finite number is needed",
                    i + 2
                )));
            }
            data.push(v);
        }
    }
    Ok(Table {
        source: SOURCE.into(),
        header: stiffness_io::demos::COLUMNS
            .iter()
            .map(|s| s.to_string())
            .collect(),
        data,
        rows,
        cols: 6,
        // The lines of the DEMOS.csv these columns make (header on line 1).
        lines: (2..rows + 2).collect(),
    })
}

/// Keeps `text` unless it is there already (the command line prints each
/// warning once).
fn add(warnings: &mut Vec<String>, text: String) {
    if !warnings.contains(&text) {
        warnings.push(text);
    }
}

/// Learns a stiffness model from demonstrations, as ``stiffness learn``
/// does (see ``stiffness.learn``'s help for the settings).
#[pyfunction]
#[pyo3(signature = (demos, /, **settings))]
pub(crate) fn learn(
    py: Python<'_>,
    demos: &Bound<'_, PyAny>,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<Model> {
    let opts = Opts::from_kwargs(settings)?;
    let checked = opts.check()?;
    let (table, reader_warnings) = table_of(py, demos, &opts.mocap, &checked.limit)?;
    let s = &checked.settings;
    let limit = &checked.limit;
    let (markers, demo_ids) = (&opts.drop_markers, &opts.drop_demos);
    let (file, src) = py.detach(|| {
        no_panic(|| {
            let table = stiffness_io::drop::drop_rows(table, markers, demo_ids, Naming::Python)
                .map_err(io_error)?;
            let file = stiffness_io::demos::from_table(&table).map_err(io_error)?;
            Ok((file, table.source))
        })
    })?;
    let rec = file.recordings;
    stiffness_io::learn_check::check_learn_data(
        s,
        &checked.components_text,
        &rec,
        &src,
        false,
        limit,
        Naming::Python,
    )
    .map_err(io_error)?;
    let recorded = stiffness_learn::check_recordings(&rec, s).map_err(learn_error)?;
    let mut warnings = Vec::new();
    for w in reader_warnings.into_iter().chain(file.warnings) {
        add(&mut warnings, w);
    }
    for w in recorded {
        add(&mut warnings, w.to_string());
    }
    let run = || no_panic(|| stiffness_learn::learn(&rec, s, &mut |_| {}).map_err(learn_error));
    let learned = py.detach(|| match checked.threads {
        None => run(),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| PyRuntimeError::new_err(format!("cannot start {n} worker threads: {e}")))?
            .install(run),
    })?;
    for w in &learned.stats().warnings {
        add(&mut warnings, w.to_string());
    }
    let mut summary = stiffness_io::summary::learn_summary(&learned, s, &warnings);
    if let Value::Object(m) = &mut summary {
        m.insert("dropped_markers".into(), json!(markers));
        m.insert("dropped_demos".into(), json!(demo_ids));
    }
    let json = py.import("json")?;
    let text = serde_json::to_string(&summary)
        .map_err(|e| PyRuntimeError::new_err(format!("internal error: summary: {e}")))?;
    let dict = json.call_method1("loads", (text,))?.cast_into::<PyDict>()?;
    Ok(Model {
        source: Source::Learned(Box::new(LearnRun {
            learned,
            recordings: rec,
            summary,
        })),
        summary: Some(dict.unbind()),
        warnings,
    })
}

/// The keywords of ``learn`` for its Python wrapper's signature and help:
/// ``(name, default, help)``, the default as a Python value (None for
/// "unset") and the help with its default and range.
#[pyfunction]
#[pyo3(name = "_learn_options")]
pub(crate) fn learn_options(py: Python<'_>) -> PyResult<Vec<(String, Py<PyAny>, String)>> {
    let d = LearnSettings::default();
    let p = PSplineSettings::default();
    let mut out = Vec::with_capacity(OPTIONS.len());
    for o in OPTIONS {
        let default: Py<PyAny> = match o.name {
            "seed" => d.gmm.seed.into_pyobject(py)?.into_any().unbind(),
            "links" => d.links.into_pyobject(py)?.into_any().unbind(),
            "components" => d.gmm.components.into_pyobject(py)?.into_any().unbind(),
            "align" => d.align.method.name().into_pyobject(py)?.into_any().unbind(),
            "align_band" => d.align.band.into_pyobject(py)?.into_any().unbind(),
            "smoother" => "auto".into_pyobject(py)?.into_any().unbind(),
            "segments_t" => p.segments_t.into_pyobject(py)?.into_any().unbind(),
            "segments_s" => p.segments_s.into_pyobject(py)?.into_any().unbind(),
            "horizon" => d.lqr.horizon.name().into_pyobject(py)?.into_any().unbind(),
            "terminal" => d.lqr.terminal.name().into_pyobject(py)?.into_any().unbind(),
            "r" => d.lqr.r.into_pyobject(py)?.into_any().unbind(),
            "grid_t" => d.grid.grid_t.into_pyobject(py)?.into_any().unbind(),
            "train_s" => d.grid.train_s.into_pyobject(py)?.into_any().unbind(),
            "norm" => d.norm.name().into_pyobject(py)?.into_any().unbind(),
            "max_iter" => d.gmm.max_iter.into_pyobject(py)?.into_any().unbind(),
            "tol" => d.gmm.tol.into_pyobject(py)?.into_any().unbind(),
            "reg" => d.gmm.reg.into_pyobject(py)?.into_any().unbind(),
            "n_init" => d.gmm.n_init.into_pyobject(py)?.into_any().unbind(),
            "boundary_band" => d.gmm.boundary_band.into_pyobject(py)?.into_any().unbind(),
            "base_frame" => d
                .base_frame
                .to_string()
                .into_pyobject(py)?
                .into_any()
                .unbind(),
            // degree, rest_length, explore_end: unset.
            _ => py.None(),
        };
        let range = o
            .bounds
            .map(|b| format!(" Range: {}{}.", b.text(), o.more))
            .unwrap_or_default();
        out.push((o.name.to_string(), default, format!("{}{range}", o.help)));
    }
    Ok(out)
}
