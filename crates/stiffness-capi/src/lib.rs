//! The C API of a learned stiffness model: a C or C++ controller opens the
//! model file that `stiffness learn` wrote (CBOR or JSON, told apart by
//! content) and asks, every control tick, for the stiffness and damping of
//! both dynamical systems and for the mean joint variables it tracks, at any
//! normalised time `t` and arm index `s` in [0, 1].
//!
//! The header is `include/stiffness.h` (generated from this crate by
//! cbindgen: `cargo xtask capi --header`); `cargo xtask capi --prefix DIR`
//! installs it with `libstiffness.so`, `libstiffness.a`, a pkg-config file
//! and a CMake package (`find_package(stiffness)`, `stiffness::stiffness`).
//! docs/embedding.md of the repository is the user's guide.
//!
//! # What it computes
//! Nothing new: every query is [`stiffness_learn::Model`]'s.
//! [`stiffness_gains_at`] is [`Model::gains_at`](stiffness_learn::Model::gains_at):
//! the minimal-intervention gains of the paper's eq. (5)-(7), `u = Kp (x̂ - x)
//! - Kv ẋ`, of the time-directed and the arm-index-directed system, bilinear
//! between the four grid points around (t, s) and brought to the physical
//! units of (theta_x, theta_y, theta_z, dL) by `Kp = D Kp_z D^-1` (rad and m;
//! time in seconds, arm index in [0, 1]), each 4 x 4 matrix row-major,
//! exactly the values `stiffness gains` writes at the grid points.
//! [`stiffness_mean_at`] is [`Model::mean_at`](stiffness_learn::Model::mean_at):
//! the GMR mean of eq. (1)-(4), `x̂`, and its rate of change in seconds.
//!
//! # Rules of the boundary
//! - Every function returns a [`StiffnessStatus`] (0 is success); on failure
//!   [`stiffness_last_error`] has a sentence saying what and where, for the
//!   calling thread.
//! - No panic crosses the boundary: every entry point catches it and returns
//!   [`StiffnessStatus::Panic`].
//! - Null or misaligned pointers are refused with
//!   [`StiffnessStatus::NullPointer`] / [`StiffnessStatus::InvalidArgument`].
//! - The queries ([`stiffness_gains_at`], [`stiffness_mean_at`],
//!   [`stiffness_model_facts`]) allocate nothing and take no lock on success,
//!   and any number of threads may query one model at once. Opening a model
//!   reads a file and allocates: do it before the real-time loop.
//!
//! # Example (from Rust; C is the same calls)
//! ```no_run
//! use stiffness_capi::*;
//! let mut model: *mut StiffnessModel = std::ptr::null_mut();
//! // SAFETY: a NUL-terminated path and a place for the handle.
//! let st = unsafe { stiffness_model_open(c"run/model.cbor".as_ptr(), &mut model) };
//! assert_eq!(st, StiffnessStatus::Ok);
//! let mut g = StiffnessGains::default();
//! // SAFETY: `model` came from stiffness_model_open, `g` is writable.
//! let st = unsafe { stiffness_gains_at(model, 0.5, 1.0, &mut g) };
//! assert_eq!(st, StiffnessStatus::Ok);
//! let kp_theta_y = g.kp_t[4 + 1]; // row 1, column 1, in 1/s^2
//! # let _ = kp_theta_y;
//! // SAFETY: freed once, not used afterwards.
//! unsafe { stiffness_model_free(model) };
//! ```

use std::cell::RefCell;
use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

use stiffness_learn::{Horizon, LearnError, Matrix4, Model, Terminal, Vector4};

/// What a call returned: 0 is success, anything else a failure whose words
/// are in [`stiffness_last_error`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StiffnessStatus {
    /// Success.
    Ok = 0,
    /// A pointer argument was null.
    NullPointer = 1,
    /// An argument is not valid (a misaligned pointer, a path that is not
    /// UTF-8 where the platform needs it, ...).
    InvalidArgument = 2,
    /// The model file cannot be read.
    Io = 3,
    /// The bytes are not a valid stiffness model (either encoding).
    BadModel = 4,
    /// `t` or `s` outside [0, 1], or not finite.
    OutOfRange = 5,
    /// The caller's buffer is shorter than the values to write.
    BufferTooSmall = 6,
    /// An internal error: a panic was caught at the boundary (a bug; please
    /// report it with the message).
    Panic = 7,
}

/// The LQR that gave the model's gains (`learn --horizon`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StiffnessHorizon {
    /// Finite horizon, discrete backward recursion (`finite`).
    Finite = 0,
    /// Finite horizon, continuous Riccati equation (`finite-continuous`).
    FiniteContinuous = 1,
    /// Infinite horizon at every point (`infinite`).
    Infinite = 2,
}

/// The terminal cost of a finite horizon (`learn --terminal`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StiffnessTerminal {
    /// The algebraic Riccati solution of the last weight (`stationary`).
    Stationary = 0,
    /// Zero terminal cost (`zero`).
    Zero = 1,
}

/// A model opened by [`stiffness_model_open`] or
/// [`stiffness_model_from_bytes`]; opaque to C. Immutable once opened, so
/// any number of threads may query it at once; freed by
/// [`stiffness_model_free`].
#[derive(Debug)]
pub struct StiffnessModel {
    model: Model,
}

/// Facts of a model ([`stiffness_model_facts`]).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StiffnessFacts {
    /// Number of links N of the chain (grid s values, one per link).
    pub links: usize,
    /// Mean demonstration duration in seconds: t = 1 is this many seconds
    /// after t = 0 (the time scale of Kp_t, Kv_t and dq_dt).
    pub duration_s: f64,
    /// Number of grid times (values of t).
    pub grid_t: usize,
    /// Number of grid arm indices (values of s; equals `links`).
    pub grid_s: usize,
    /// Rest length of the arm in metres.
    pub rest_length_m: f64,
    /// Markers per sample in the recordings learned from.
    pub markers: usize,
    /// Number of demonstrations learned from.
    pub demos: usize,
    /// The LQR horizon.
    pub horizon: StiffnessHorizon,
    /// The terminal cost (recorded also under the infinite horizon, where
    /// it has no effect).
    pub terminal: StiffnessTerminal,
    /// The horizon's name as `stiffness gains` prints it (`finite`,
    /// `finite-continuous`, `infinite`): static, NUL-terminated, never freed.
    pub horizon_name: *const c_char,
    /// The terminal cost's name (`stationary`, `zero`): static,
    /// NUL-terminated, never freed.
    pub terminal_name: *const c_char,
}

/// Kp and Kv of both systems at one (t, s) ([`stiffness_gains_at`]), each a
/// 4 x 4 matrix row-major (`k[4 * i + j]` is row i, column j) over the joint
/// variables (theta_x, theta_y, theta_z, dL) in rad and m.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StiffnessGains {
    /// Stiffness of the time-directed system, 1/s^2.
    pub kp_t: [f64; 16],
    /// Damping of the time-directed system, 1/s.
    pub kv_t: [f64; 16],
    /// Stiffness of the arm-index-directed system, per unit s^2.
    pub kp_s: [f64; 16],
    /// Damping of the arm-index-directed system, per unit s.
    pub kv_s: [f64; 16],
}

/// The reference at one (t, s) ([`stiffness_mean_at`]): the mean joint
/// variables (theta_x, theta_y, theta_z, dL) and their time derivative.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StiffnessMean {
    /// Mean joint variables, rad and m.
    pub q: [f64; 4],
    /// Their rate of change in task time, rad/s and m/s.
    pub dq_dt: [f64; 4],
}

/// What went wrong in a call, and where: the text of
/// [`stiffness_last_error`] and the [`StiffnessStatus`] returned.
#[derive(Debug, thiserror::Error)]
pub enum CapiError {
    /// A null pointer argument.
    #[error("{function}: `{argument}` is a null pointer")]
    NullPointer {
        /// The entry point.
        function: &'static str,
        /// The argument's name in the header.
        argument: &'static str,
    },
    /// A pointer not aligned for its type.
    #[error("{function}: `{argument}` is not aligned for its type ({align}-byte alignment needed)")]
    Misaligned {
        /// The entry point.
        function: &'static str,
        /// The argument's name in the header.
        argument: &'static str,
        /// The alignment needed.
        align: usize,
    },
    /// Any other invalid argument.
    #[error("{function}: {message}")]
    InvalidArgument {
        /// The entry point.
        function: &'static str,
        /// What is wrong.
        message: String,
    },
    /// The model file cannot be read.
    #[error("{function}: cannot read {path}: {source}")]
    Io {
        /// The entry point.
        function: &'static str,
        /// The file.
        path: String,
        /// The system's reason.
        #[source]
        source: std::io::Error,
    },
    /// The bytes are not a valid model.
    #[error("{function}: {origin}: {message}")]
    BadModel {
        /// The entry point.
        function: &'static str,
        /// The file, or the size of the bytes.
        origin: String,
        /// The reader's words.
        message: String,
    },
    /// A query outside [0, 1].
    #[error("{function}: {message}")]
    OutOfRange {
        /// The entry point.
        function: &'static str,
        /// The library's words (which coordinate and its value).
        message: String,
    },
    /// A caller's buffer too short.
    #[error("{function}: {what} has {needed} values, the buffer `{argument}` holds {given}")]
    BufferTooSmall {
        /// The entry point.
        function: &'static str,
        /// The argument's name.
        argument: &'static str,
        /// What was to be written.
        what: &'static str,
        /// Values needed.
        needed: usize,
        /// Values the caller said the buffer holds.
        given: usize,
    },
    /// A panic caught at the boundary.
    #[error("{function}: internal error (a bug, please report it): {message}")]
    Panic {
        /// The entry point.
        function: &'static str,
        /// The panic's message.
        message: String,
    },
}

impl CapiError {
    /// The status code a C caller sees for this error.
    pub fn status(&self) -> StiffnessStatus {
        match self {
            CapiError::NullPointer { .. } => StiffnessStatus::NullPointer,
            CapiError::Misaligned { .. } | CapiError::InvalidArgument { .. } => {
                StiffnessStatus::InvalidArgument
            }
            CapiError::Io { .. } => StiffnessStatus::Io,
            CapiError::BadModel { .. } => StiffnessStatus::BadModel,
            CapiError::OutOfRange { .. } => StiffnessStatus::OutOfRange,
            CapiError::BufferTooSmall { .. } => StiffnessStatus::BufferTooSmall,
            CapiError::Panic { .. } => StiffnessStatus::Panic,
        }
    }
}

thread_local! {
    /// The calling thread's last error message (set on failure only).
    static LAST_ERROR: RefCell<Option<CString>> = const { RefCell::new(None) };
}

/// Records `message` as the calling thread's last error.
fn set_last_error(message: &str) {
    let text = CString::new(message.replace('\0', "?")).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = Some(text));
}

/// The text of a caught panic's payload.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic without a message".into()
    }
}

/// Runs one entry point's body: its error (or a caught panic) becomes the
/// last error and the status returned.
fn guard(function: &'static str, body: impl FnOnce() -> Result<(), CapiError>) -> StiffnessStatus {
    let outcome = catch_unwind(AssertUnwindSafe(body)).unwrap_or_else(|payload| {
        Err(CapiError::Panic {
            function,
            message: panic_message(payload.as_ref()),
        })
    });
    match outcome {
        Ok(()) => StiffnessStatus::Ok,
        Err(e) => {
            let status = e.status();
            // Recording the error must not unwind either.
            let text = e.to_string();
            if catch_unwind(|| set_last_error(&text)).is_err() {
                return StiffnessStatus::Panic;
            }
            status
        }
    }
}

/// Checks that `p` is neither null nor misaligned.
fn check_ptr<T>(
    function: &'static str,
    argument: &'static str,
    p: *const T,
) -> Result<(), CapiError> {
    if p.is_null() {
        Err(CapiError::NullPointer { function, argument })
    } else if !p.is_aligned() {
        Err(CapiError::Misaligned {
            function,
            argument,
            align: std::mem::align_of::<T>(),
        })
    } else {
        Ok(())
    }
}

/// The model behind a handle.
///
/// # Safety
/// `p` is null or a handle from [`stiffness_model_open`] /
/// [`stiffness_model_from_bytes`] not yet freed, for the lifetime `'a`.
unsafe fn model_ref<'a>(
    function: &'static str,
    p: *const StiffnessModel,
) -> Result<&'a Model, CapiError> {
    check_ptr(function, "model", p)?;
    // SAFETY: not null, aligned, and by the caller's contract a live handle
    // (a `Box<StiffnessModel>` leaked by `into_handle`), only read.
    Ok(unsafe { &(*p).model })
}

/// Writes `value` to the caller's `out`.
///
/// # Safety
/// `out` is null or valid for writing one `T`.
unsafe fn write_out<T>(
    function: &'static str,
    argument: &'static str,
    out: *mut T,
    value: T,
) -> Result<(), CapiError> {
    check_ptr(function, argument, out.cast_const())?;
    // SAFETY: not null, aligned, writable by the caller's contract; `write`
    // does not read or drop the old (possibly uninitialised) contents.
    unsafe { out.write(value) };
    Ok(())
}

/// A handle for a model: ownership passes to the caller.
fn into_handle(model: Model) -> *mut StiffnessModel {
    Box::into_raw(Box::new(StiffnessModel { model }))
}

/// The reader's words for a model that fails to read.
fn model_error(function: &'static str, origin: String, e: LearnError) -> CapiError {
    let message = match e {
        LearnError::ModelFile(m) => m,
        other => other.to_string(),
    };
    CapiError::BadModel {
        function,
        origin,
        message,
    }
}

/// The path a C string names (bytes as they are on Unix, UTF-8 elsewhere).
fn path_of(function: &'static str, text: &CStr) -> Result<PathBuf, CapiError> {
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        let _ = function;
        Ok(PathBuf::from(std::ffi::OsStr::from_bytes(text.to_bytes())))
    }
    #[cfg(not(unix))]
    {
        text.to_str()
            .map(PathBuf::from)
            .map_err(|_| CapiError::InvalidArgument {
                function,
                message: "`path` is not UTF-8".into(),
            })
    }
}

/// Reads and validates the model file at `path`.
fn open_path(function: &'static str, path: &CStr) -> Result<Model, CapiError> {
    let path = path_of(function, path)?;
    let shown = path.display().to_string();
    let io = |source| CapiError::Io {
        function,
        path: shown.clone(),
        source,
    };
    let meta = std::fs::metadata(&path).map_err(io)?;
    if !meta.is_file() {
        return Err(CapiError::InvalidArgument {
            function,
            message: format!("{shown} is not a regular file"),
        });
    }
    let bytes = std::fs::read(&path).map_err(io)?;
    Model::from_bytes(&bytes).map_err(|e| model_error(function, shown.clone(), e))
}

/// Opens the model file at `path`: CBOR or JSON as `stiffness learn` wrote
/// it (`model.cbor`, `model.json`), told apart by content, validated field
/// by field. On success `*out_model` is a new handle, to be freed with
/// [`stiffness_model_free`]; on failure it is set to null.
///
/// Not real-time safe: reads the file and allocates.
///
/// Returns `STIFFNESS_STATUS_OK`, or `NULL_POINTER`, `INVALID_ARGUMENT`,
/// `IO` (cannot read), `BAD_MODEL` (not a valid model; the last error says
/// which field), `PANIC`.
///
/// # Safety
/// `path` is null or a NUL-terminated string; `out_model` is null or valid
/// for writing one pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn stiffness_model_open(
    path: *const c_char,
    out_model: *mut *mut StiffnessModel,
) -> StiffnessStatus {
    const F: &str = "stiffness_model_open";
    guard(F, || {
        // SAFETY: `out_model` is null or writable (contract).
        unsafe { write_out(F, "out_model", out_model, std::ptr::null_mut())? };
        if path.is_null() {
            return Err(CapiError::NullPointer {
                function: F,
                argument: "path",
            });
        }
        // SAFETY: not null and NUL-terminated by the caller's contract.
        let path = unsafe { CStr::from_ptr(path) };
        let model = open_path(F, path)?;
        // SAFETY: checked writable above.
        unsafe { write_out(F, "out_model", out_model, into_handle(model)) }
    })
}

/// Opens a model from the `len` bytes at `data` (the contents of a model
/// file, either encoding). The bytes are copied out; the caller keeps them.
/// On success `*out_model` is a new handle, to be freed with
/// [`stiffness_model_free`]; on failure it is set to null.
///
/// Not real-time safe: allocates.
///
/// Returns `STIFFNESS_STATUS_OK`, or `NULL_POINTER`, `BAD_MODEL`, `PANIC`.
///
/// # Safety
/// `data` is null or valid for reading `len` bytes; `out_model` is null or
/// valid for writing one pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn stiffness_model_from_bytes(
    data: *const u8,
    len: usize,
    out_model: *mut *mut StiffnessModel,
) -> StiffnessStatus {
    const F: &str = "stiffness_model_from_bytes";
    guard(F, || {
        // SAFETY: `out_model` is null or writable (contract).
        unsafe { write_out(F, "out_model", out_model, std::ptr::null_mut())? };
        check_ptr(F, "data", data)?;
        if len > isize::MAX as usize {
            return Err(CapiError::InvalidArgument {
                function: F,
                message: format!("`len` = {len} is larger than any object"),
            });
        }
        // SAFETY: not null, readable for `len` bytes (contract), len checked
        // against isize::MAX; only read during this call.
        let bytes = unsafe { std::slice::from_raw_parts(data, len) };
        let model =
            Model::from_bytes(bytes).map_err(|e| model_error(F, format!("{len} bytes"), e))?;
        // SAFETY: checked writable above.
        unsafe { write_out(F, "out_model", out_model, into_handle(model)) }
    })
}

/// Frees a model. A null `model` is ignored.
///
/// Not real-time safe: frees memory. No other thread may be querying the
/// model.
///
/// # Safety
/// `model` is null or a handle from [`stiffness_model_open`] /
/// [`stiffness_model_from_bytes`], freed at most once and not used after.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn stiffness_model_free(model: *mut StiffnessModel) {
    if model.is_null() || !model.is_aligned() {
        return;
    }
    let _ = catch_unwind(|| {
        // SAFETY: a live handle made by `into_handle` (Box::into_raw), given
        // back exactly once (contract).
        drop(unsafe { Box::from_raw(model) });
    });
}

const fn horizon_of(h: Horizon) -> (StiffnessHorizon, &'static CStr) {
    match h {
        Horizon::FiniteDiscrete => (StiffnessHorizon::Finite, c"finite"),
        Horizon::FiniteContinuous => (StiffnessHorizon::FiniteContinuous, c"finite-continuous"),
        Horizon::Infinite => (StiffnessHorizon::Infinite, c"infinite"),
    }
}

const fn terminal_of(t: Terminal) -> (StiffnessTerminal, &'static CStr) {
    match t {
        Terminal::Stationary => (StiffnessTerminal::Stationary, c"stationary"),
        Terminal::Zero => (StiffnessTerminal::Zero, c"zero"),
    }
}

/// The facts of a model, as `stiffness gains` prints them in its summary
/// (`grid_t`, `grid_s`, `links`, `duration_s`, `horizon`, `terminal`).
///
/// Real-time safe: no allocation, no lock.
///
/// # Safety
/// `model` is null or a live handle; `out` is null or valid for writing one
/// [`StiffnessFacts`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn stiffness_model_facts(
    model: *const StiffnessModel,
    out: *mut StiffnessFacts,
) -> StiffnessStatus {
    const F: &str = "stiffness_model_facts";
    guard(F, || {
        // SAFETY: null or a live handle (contract).
        let m = unsafe { model_ref(F, model)? };
        let lqr = &m.settings().lqr;
        let (horizon, horizon_name) = horizon_of(lqr.horizon);
        let (terminal, terminal_name) = terminal_of(lqr.terminal);
        let facts = StiffnessFacts {
            links: m.links(),
            duration_s: m.duration_s(),
            grid_t: m.grid_t().len(),
            grid_s: m.grid_s().len(),
            rest_length_m: m.rest_length(),
            markers: m.markers(),
            demos: m.demos(),
            horizon,
            terminal,
            horizon_name: horizon_name.as_ptr(),
            terminal_name: terminal_name.as_ptr(),
        };
        // SAFETY: null or writable (contract).
        unsafe { write_out(F, "out", out, facts) }
    })
}

/// Copies `values` into the caller's buffer of `len` doubles.
///
/// # Safety
/// `out` is null or valid for writing `len` doubles.
unsafe fn write_axis(
    function: &'static str,
    what: &'static str,
    values: &[f64],
    out: *mut f64,
    len: usize,
) -> Result<(), CapiError> {
    check_ptr(function, "out", out.cast_const())?;
    if len < values.len() {
        return Err(CapiError::BufferTooSmall {
            function,
            argument: "out",
            what,
            needed: values.len(),
            given: len,
        });
    }
    // SAFETY: not null, aligned, writable for `len` >= values.len() doubles
    // (contract); a Rust slice never overlaps the caller's buffer.
    unsafe { std::ptr::copy_nonoverlapping(values.as_ptr(), out, values.len()) };
    Ok(())
}

/// Writes the model's grid times (normalised t in [0, 1], increasing; the
/// `t.npy` of `stiffness gains`) into `out`, which holds `len` doubles
/// (at least [`StiffnessFacts::grid_t`]).
///
/// Real-time safe.
///
/// # Safety
/// `model` is null or a live handle; `out` is null or valid for writing
/// `len` doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn stiffness_model_grid_t(
    model: *const StiffnessModel,
    out: *mut f64,
    len: usize,
) -> StiffnessStatus {
    const F: &str = "stiffness_model_grid_t";
    guard(F, || {
        // SAFETY: null or a live handle (contract).
        let m = unsafe { model_ref(F, model)? };
        // SAFETY: null or writable for `len` doubles (contract).
        unsafe { write_axis(F, "the grid of t", m.grid_t(), out, len) }
    })
}

/// Writes the model's grid arm indices (s in [0, 1], one per link,
/// increasing; the `s.npy` of `stiffness gains`) into `out`, which holds
/// `len` doubles (at least [`StiffnessFacts::grid_s`]).
///
/// Real-time safe.
///
/// # Safety
/// `model` is null or a live handle; `out` is null or valid for writing
/// `len` doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn stiffness_model_grid_s(
    model: *const StiffnessModel,
    out: *mut f64,
    len: usize,
) -> StiffnessStatus {
    const F: &str = "stiffness_model_grid_s";
    guard(F, || {
        // SAFETY: null or a live handle (contract).
        let m = unsafe { model_ref(F, model)? };
        // SAFETY: null or writable for `len` doubles (contract).
        unsafe { write_axis(F, "the grid of s", m.grid_s(), out, len) }
    })
}

fn row_major(m: &Matrix4<f64>) -> [f64; 16] {
    std::array::from_fn(|k| m[(k / 4, k % 4)])
}

fn array4(v: &Vector4<f64>) -> [f64; 4] {
    [v[0], v[1], v[2], v[3]]
}

/// A query's coordinate error, in the library's words.
fn range_error(function: &'static str, e: LearnError) -> CapiError {
    match e {
        LearnError::InvalidRequest(message) => CapiError::OutOfRange { function, message },
        other => CapiError::InvalidArgument {
            function,
            message: other.to_string(),
        },
    }
}

/// Kp and Kv of the time-directed and the arm-index-directed systems at
/// normalised time `t` and arm index `s` (both in [0, 1], no clamping), in
/// physical units, each 4 x 4 row-major over (theta_x, theta_y, theta_z,
/// dL): bilinear between the four grid points around (t, s), exactly the
/// values `stiffness gains` writes at grid points. Physical time is
/// `t * duration_s`.
///
/// Real-time safe: no allocation and no lock on success (an error
/// allocates its message); any number of threads may call it on one model.
///
/// Returns `STIFFNESS_STATUS_OK`, or `OUT_OF_RANGE` (`*out` untouched),
/// `NULL_POINTER`, `INVALID_ARGUMENT`, `PANIC`.
///
/// # Safety
/// `model` is null or a live handle; `out` is null or valid for writing one
/// [`StiffnessGains`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn stiffness_gains_at(
    model: *const StiffnessModel,
    t: f64,
    s: f64,
    out: *mut StiffnessGains,
) -> StiffnessStatus {
    const F: &str = "stiffness_gains_at";
    guard(F, || {
        // SAFETY: null or a live handle (contract).
        let m = unsafe { model_ref(F, model)? };
        check_ptr(F, "out", out.cast_const())?;
        let g = m.gains_at(t, s).map_err(|e| range_error(F, e))?;
        let value = StiffnessGains {
            kp_t: row_major(&g.kp_t),
            kv_t: row_major(&g.kv_t),
            kp_s: row_major(&g.kp_s),
            kv_s: row_major(&g.kv_s),
        };
        // SAFETY: null or writable (contract).
        unsafe { write_out(F, "out", out, value) }
    })
}

/// The mean joint variables (theta_x, theta_y, theta_z, dL; rad, m) at
/// normalised time `t` and arm index `s` (both in [0, 1], no clamping), and
/// their rate of change in task time (rad/s, m/s): bilinear between the
/// grid points as [`stiffness_gains_at`], the rate from central differences
/// of the grid mean along t divided by the duration.
///
/// Real-time safe, as [`stiffness_gains_at`].
///
/// # Safety
/// `model` is null or a live handle; `out` is null or valid for writing one
/// [`StiffnessMean`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn stiffness_mean_at(
    model: *const StiffnessModel,
    t: f64,
    s: f64,
    out: *mut StiffnessMean,
) -> StiffnessStatus {
    const F: &str = "stiffness_mean_at";
    guard(F, || {
        // SAFETY: null or a live handle (contract).
        let m = unsafe { model_ref(F, model)? };
        check_ptr(F, "out", out.cast_const())?;
        let mean = m.mean_at(t, s).map_err(|e| range_error(F, e))?;
        let value = StiffnessMean {
            q: array4(&mean.q),
            dq_dt: array4(&mean.dq_dt),
        };
        // SAFETY: null or writable (contract).
        unsafe { write_out(F, "out", out, value) }
    })
}

/// The calling thread's last error: a NUL-terminated sentence naming the
/// function, the argument or file and what was wrong; `""` when no call on
/// this thread has failed. Successful calls leave it as it was. The text
/// belongs to the library and stays valid until the next failing call on
/// the same thread; copy it to keep it.
#[unsafe(no_mangle)]
pub extern "C" fn stiffness_last_error() -> *const c_char {
    catch_unwind(|| {
        LAST_ERROR.with(|e| match e.try_borrow() {
            // The CString lives in the thread-local until it is replaced by
            // the next failure on this thread.
            Ok(text) => text.as_ref().map_or(c"".as_ptr(), |t| t.as_ptr()),
            Err(_) => c"".as_ptr(),
        })
    })
    .unwrap_or(c"".as_ptr())
}

/// A status code's name (`"ok"`, `"null pointer"`, ...): static,
/// NUL-terminated. An unknown code gives `"unknown status"`.
#[unsafe(no_mangle)]
pub extern "C" fn stiffness_status_name(status: i32) -> *const c_char {
    let name = match status {
        0 => c"ok",
        1 => c"null pointer",
        2 => c"invalid argument",
        3 => c"cannot read the file",
        4 => c"not a valid stiffness model",
        5 => c"coordinate out of range",
        6 => c"buffer too small",
        7 => c"internal error",
        _ => c"unknown status",
    };
    name.as_ptr()
}

const VERSION: &CStr =
    match CStr::from_bytes_with_nul(concat!(env!("CARGO_PKG_VERSION"), "\0").as_bytes()) {
        Ok(v) => v,
        Err(_) => panic!("the package version holds a NUL"),
    };

/// The library's version (`"0.1.0"`): static, NUL-terminated.
#[unsafe(no_mangle)]
pub extern "C" fn stiffness_version() -> *const c_char {
    VERSION.as_ptr()
}

// One model is queried from many threads at once: it must stay Sync.
const _: () = {
    const fn shared<T: Send + Sync>() {}
    shared::<StiffnessModel>();
};

#[cfg(test)]
mod tests {
    use super::*;

    fn last() -> String {
        // SAFETY: the library's NUL-terminated string, alive until the next
        // failure on this thread.
        unsafe { CStr::from_ptr(stiffness_last_error()) }
            .to_string_lossy()
            .into_owned()
    }

    #[test]
    fn a_panic_becomes_a_status_and_words() {
        let st = guard("stiffness_test", || panic!("boom at {}", 3));
        assert_eq!(st, StiffnessStatus::Panic);
        assert_eq!(
            last(),
            "stiffness_test: internal error (a bug, please report it): boom at 3"
        );
        let st = guard("stiffness_test", || std::panic::panic_any(17_u8));
        assert_eq!(st, StiffnessStatus::Panic);
        assert!(last().ends_with("a panic without a message"));
        assert_eq!(guard("stiffness_test", || Ok(())), StiffnessStatus::Ok);
    }

    #[test]
    fn messages_with_nul_bytes_are_kept() {
        set_last_error("a\0b");
        assert_eq!(last(), "a?b");
    }

    #[test]
    fn every_status_has_a_name() {
        for (st, code) in [
            (StiffnessStatus::Ok, 0),
            (StiffnessStatus::NullPointer, 1),
            (StiffnessStatus::InvalidArgument, 2),
            (StiffnessStatus::Io, 3),
            (StiffnessStatus::BadModel, 4),
            (StiffnessStatus::OutOfRange, 5),
            (StiffnessStatus::BufferTooSmall, 6),
            (StiffnessStatus::Panic, 7),
        ] {
            assert_eq!(st as i32, code);
            // SAFETY: static NUL-terminated names.
            let name = unsafe { CStr::from_ptr(stiffness_status_name(code)) };
            assert_ne!(name.to_str().ok(), Some("unknown status"));
        }
    }
}
