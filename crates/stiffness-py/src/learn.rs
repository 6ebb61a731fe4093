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
//! recorded arm, `components = "auto:MIN-MAX"` against the training rows)
//! follow. Learning runs with the GIL released; a panic is a `RuntimeError`.

use std::path::PathBuf;

use numpy::PyUntypedArrayMethods;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyList, PyString, PyTuple};
use stiffness_io::show::show;
use stiffness_io::table::Table;
use stiffness_learn::ranges::{self, Bounds};
use stiffness_learn::{
    AlignMethod, AlignSettings, BaseFrame, ComponentRange, DEFAULT_COMPONENT_RANGE, GmmSettings,
    GridSettings, Horizon, LearnError, LearnSettings, LqrSettings, NormKind, PSplineSettings,
    PolynomialSettings, Recordings, SmootherKind, Terminal, ValidLearnSettings,
};

use crate::convert::{f64_array, no_panic, slice};
use crate::model::Model;

/// Shortest and longest demonstration accepted, in seconds (the command
/// line's: the controller runs on the mean duration).
const DURATION_RANGE: (f64, f64) = (1e-3, 1e6);
/// How far `rest_length` may lie from the recorded arm's length (a factor).
const REST_LENGTH_FACTOR: f64 = 10.0;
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
];

/// The command line's options that concern its files, not the model: why
/// `learn` has no such keyword.
const FILE_OPTIONS: &[(&str, &str)] = &[
    ("out", "learn returns the Model; Model.save writes it"),
    ("quiet", "learn prints nothing"),
    ("no_report", "learn writes no report"),
    ("model_format", "choose it in Model.save / Model.to_bytes"),
    (
        "drop_markers",
        "leave the rows out of the columns before calling learn",
    ),
    (
        "drop_demos",
        "leave the rows out of the columns before calling learn",
    ),
    (
        "markers",
        "learn reads DEMOS.csv or columns, not motion-capture files",
    ),
    (
        "units",
        "learn reads DEMOS.csv or columns, not motion-capture files",
    ),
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
            auto_min: match self.components {
                Components::Auto { min, .. } => Some(min),
                Components::Fixed(_) => None,
            },
        })
    }
}

/// Checked settings, and what the data checks need to name.
struct Checked {
    settings: ValidLearnSettings,
    components_text: String,
    auto_min: Option<usize>,
}

fn learn_error(e: LearnError) -> PyErr {
    if e.is_input_error() {
        PyValueError::new_err(e.to_string())
    } else {
        PyRuntimeError::new_err(e.to_string())
    }
}

fn io_error(e: stiffness_io::Error) -> PyErr {
    if e.is_input() {
        PyValueError::new_err(e.message().to_string())
    } else {
        PyRuntimeError::new_err(e.message().to_string())
    }
}

/// The command line's `check_learn_data` without its memory estimate.
fn check_data(c: &Checked, rec: &Recordings, src: &str) -> PyResult<()> {
    let s = &c.settings;
    if let Some(min) = c.auto_min {
        let used = s.grid.train_s.min(s.links);
        let rows = rec
            .demos
            .len()
            .saturating_mul(s.grid.grid_t)
            .saturating_mul(used);
        if min > rows {
            return Err(PyValueError::new_err(format!(
                "components {}: MIN = {min} exceeds the {rows} training rows of the mixture \
                 ({} demos x grid_t {} x {used} links)",
                c.components_text,
                rec.demos.len(),
                s.grid.grid_t,
            )));
        }
    }
    for d in &rec.demos {
        let (Some(first), Some(last)) = (d.times.first(), d.times.last()) else {
            continue;
        };
        let duration = last - first;
        if !(DURATION_RANGE.0..=DURATION_RANGE.1).contains(&duration) {
            return Err(PyValueError::new_err(format!(
                "{src}: demo {} lasts {} s; learn accepts demonstrations from {} to {} s \
                 (are the times in seconds?)",
                d.id,
                show(duration),
                show(DURATION_RANGE.0),
                show(DURATION_RANGE.1)
            )));
        }
    }
    if let Some(l) = s.rest_length {
        let recorded = continuum_kinematics::estimate_rest_length(rec)
            .map_err(|e| PyValueError::new_err(format!("{src}: {e}")))?;
        let ratio = l / recorded;
        if !(ratio.is_finite() && (1.0 / REST_LENGTH_FACTOR..=REST_LENGTH_FACTOR).contains(&ratio))
        {
            return Err(PyValueError::new_err(format!(
                "rest_length {} is out of range for {src}: the recorded arm is {recorded} m long \
                 (median arc length); the rest length must lie within a factor \
                 {REST_LENGTH_FACTOR} of it",
                show(l)
            )));
        }
    }
    Ok(())
}

/// The recordings as the table DEMOS.csv gives: from a path, or from
/// columns.
fn table_of(py: Python<'_>, demos: &Bound<'_, PyAny>) -> PyResult<Table> {
    let os = py.import("os")?;
    let pathlike = os.getattr("PathLike")?;
    if demos.is_instance_of::<PyString>() || demos.is_instance(&pathlike)? {
        let path: PathBuf = demos.extract()?;
        let table = py.detach(|| {
            no_panic(|| stiffness_io::table::read_path(&path, u64::MAX).map_err(io_error))
        });
        return table.map_err(|e| {
            // A missing file is Python's FileNotFoundError.
            if !path.exists() {
                pyo3::exceptions::PyFileNotFoundError::new_err(e.value(py).to_string())
            } else {
                e
            }
        });
    }
    if demos.is_instance_of::<pyo3::types::PyBytes>() {
        return Err(PyTypeError::new_err(
            "demos must be a DEMOS.csv path (str or os.PathLike) or columns demo, time, marker, \
             x, y, z (a dict of arrays, a structured array, a DataFrame), got bytes",
        ));
    }
    columns_table(demos)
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
    let checked = Opts::from_kwargs(settings)?.check()?;
    let table = table_of(py, demos)?;
    let src = table.source.clone();
    let file =
        py.detach(|| no_panic(|| stiffness_io::demos::from_table(&table).map_err(io_error)))?;
    drop(table);
    let rec = file.recordings;
    check_data(&checked, &rec, &src)?;
    let s = &checked.settings;
    let recorded = stiffness_learn::check_recordings(&rec, s).map_err(learn_error)?;
    let mut warnings = Vec::new();
    for w in file.warnings {
        add(&mut warnings, w);
    }
    for w in recorded {
        add(&mut warnings, w.to_string());
    }
    let learned = py.detach(|| {
        no_panic(|| stiffness_learn::learn(&rec, s, &mut |_| {}).map_err(learn_error))
    })?;
    for w in &learned.stats().warnings {
        add(&mut warnings, w.to_string());
    }
    let summary = stiffness_io::summary::learn_summary(&learned, s, &warnings);
    let json = py.import("json")?;
    let text = serde_json::to_string(&summary)
        .map_err(|e| PyRuntimeError::new_err(format!("internal error: summary: {e}")))?;
    let dict = json.call_method1("loads", (text,))?.cast_into::<PyDict>()?;
    Ok(Model {
        inner: learned.model().clone(),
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
