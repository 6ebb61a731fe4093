//! Memory estimates and the memory limit (docs/limits.md), for every front
//! end that refuses work the machine cannot hold before starting it.
//!
//! Before any work, a command estimates the memory its sizes need (grid,
//! links, samples, components, queries x outputs, ...) with the function of
//! this module named after it, and [`Limit::check`] turns an estimate above
//! the limit into bad input naming the options that set the size, the
//! estimate and the limit.
//!
//! The limit is the one given (`--max-memory SIZE`, the Python keyword
//! `max_memory`) when there is one, otherwise [`DEFAULT_FRACTION`] of the
//! machine's physical memory (the smaller of `/proc/meminfo`'s MemTotal and
//! a cgroup memory limit), or [`FALLBACK_LIMIT`] when neither can be read.
//!
//! The estimates are upper bounds of the peak resident memory of the largest
//! arrays and of the output text, measured against the release binary's peak
//! RSS (docs/limits.md has the measurements); they are not exact, only good
//! enough that a run the machine cannot hold is refused instead of aborted.
//!
//! ```
//! use stiffness_io::memory::{Limit, format_bytes, parse_size};
//! use stiffness_io::naming::Naming;
//!
//! assert_eq!(parse_size("4G"), Ok(4 << 30));
//! assert_eq!(parse_size("512M"), Ok(512 << 20));
//! assert!(parse_size("12").is_err()); // below 1M
//! assert_eq!(format_bytes(1.5 * (1u64 << 30) as f64), "1.5 GiB");
//! let limit = Limit::given(64 << 20, Naming::Python)?;
//! let e = limit.check("grid_t 100000", 1e12, Naming::Python).unwrap_err();
//! assert!(e.to_string().ends_with("the limit of 64.0 MiB set by max_memory"));
//! # Ok::<(), stiffness_io::Error>(())
//! ```

use crate::naming::Naming;
use crate::{Error, Result};

/// The default limit is this fraction of the machine's physical memory.
pub const DEFAULT_FRACTION: f64 = 0.5;
/// The limit when the machine's memory cannot be read (4 GiB).
pub const FALLBACK_LIMIT: u64 = 4 << 30;
/// Smallest `--max-memory` (1 MiB).
pub const MIN_LIMIT: u64 = 1 << 20;
/// Largest `--max-memory` (1024 TiB).
pub const MAX_LIMIT: u64 = 1 << 50;

const KIB: f64 = 1024.0;

/// Where the limit in force comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Source {
    /// `--max-memory`.
    Option,
    /// [`DEFAULT_FRACTION`] of this much physical memory.
    Machine(u64),
    /// [`FALLBACK_LIMIT`]: the machine's memory could not be read.
    Fallback,
}

/// The memory limit in force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    /// Bytes.
    pub bytes: u64,
    /// Where it comes from (for messages).
    pub source: Source,
}

impl Limit {
    /// The default: [`DEFAULT_FRACTION`] of the physical memory, or the fallback.
    pub fn default_for_machine() -> Self {
        match physical_memory() {
            Some(total) => Self {
                bytes: ((total as f64 * DEFAULT_FRACTION) as u64).max(MIN_LIMIT),
                source: Source::Machine(total),
            },
            None => Self {
                bytes: FALLBACK_LIMIT,
                source: Source::Fallback,
            },
        }
    }

    /// A limit of `bytes` given as an option (`--max-memory`, `max_memory`):
    /// between [`MIN_LIMIT`] and [`MAX_LIMIT`], otherwise bad input naming
    /// the option as `naming` does.
    pub fn given(bytes: u64, naming: Naming) -> Result<Self> {
        check_size(bytes)
            .map_err(|e| Error::input(format!("{}: {e}", naming.option("max_memory"))))?;
        Ok(Self {
            bytes,
            source: Source::Option,
        })
    }

    /// The limit in words, naming the option that changes it as `naming`
    /// does.
    pub fn describe(&self, naming: Naming) -> String {
        let usage = naming.usage("max_memory", "SIZE");
        match self.source {
            Source::Option => format!(
                "the limit of {} set by {}",
                format_bytes(self.bytes as f64),
                naming.option("max_memory")
            ),
            Source::Machine(total) => format!(
                "the limit of {} (half of this machine's {}; {usage} changes it)",
                format_bytes(self.bytes as f64),
                format_bytes(total as f64)
            ),
            Source::Fallback => format!(
                "the limit of {} (the machine's memory could not be read; {usage} changes it)",
                format_bytes(self.bytes as f64)
            ),
        }
    }

    /// Refuses a run whose estimated memory `bytes` (plus [`BASE`])
    /// exceeds this limit; `sizes` names the options (and data sizes) that
    /// set it, e.g. `"--grid-t 100000 with --links 20 and 3 demos"`.
    pub fn check(&self, sizes: &str, bytes: f64, naming: Naming) -> Result<()> {
        let bytes = bytes + BASE;
        if bytes.is_finite() && bytes <= self.bytes as f64 {
            return Ok(());
        }
        Err(Error::input(format!(
            "{sizes}: needs an estimated {} of memory, more than {}",
            format_bytes(bytes),
            self.describe(naming)
        )))
    }
}

impl Limit {
    /// Refuses to read an input file whose in-memory form would exceed this
    /// limit: `factor` bytes of memory per byte of file (a bound for the
    /// parser's needs); `option` names the file's option as the message
    /// shows it (`--demos`, `demos`). A file that cannot be inspected is left
    /// for the reader to report.
    pub fn check_input_file(
        &self,
        option: &str,
        path: &std::path::Path,
        factor: f64,
        naming: Naming,
    ) -> Result<()> {
        let Ok(meta) = std::fs::metadata(path) else {
            return Ok(());
        };
        self.check(
            &format!(
                "{option} {} ({})",
                path.display(),
                format_bytes(meta.len() as f64)
            ),
            meta.len() as f64 * factor,
            naming,
        )
    }

    /// The largest input file a reader may read with `factor` bytes of
    /// memory per byte of file under this limit (what
    /// [`Limit::check_input_file`] allows; the readers of this crate take
    /// it).
    pub fn input_limit(&self, factor: f64) -> u64 {
        let room = (self.bytes as f64 - BASE).max(0.0) / factor;
        if room >= u64::MAX as f64 {
            u64::MAX
        } else {
            room as u64
        }
    }
}

/// Bytes of memory per byte of a CSV table file: the text, and its parsed
/// numbers (8 bytes each, at most one per two bytes of text) with a copy as
/// a matrix; typical files (numbers of 6-20 characters) need less.
pub const CSV_FACTOR: f64 = 6.0;
/// Bytes of memory per byte of a JSON file parsed into a tree of values.
pub const JSON_FACTOR: f64 = 40.0;
/// Bytes of memory per byte of a CBOR or JSON model read into typed arrays.
pub const MODEL_FACTOR: f64 = 16.0;

/// Memory of the process before any data: the binary, its libraries and
/// thread stacks (about 8 MiB measured; counted twice for margin).
pub const BASE: f64 = 16.0 * 1024.0 * 1024.0;

/// Formats a byte count with a binary unit: `512 B`, `1.5 KiB`, `64.0 GiB`.
pub fn format_bytes(bytes: f64) -> String {
    if !bytes.is_finite() {
        return "more than can be counted".into();
    }
    let units = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut v = bytes.max(0.0);
    let mut u = 0;
    while v >= KIB && u + 1 < units.len() {
        v /= KIB;
        u += 1;
    }
    if u == 0 {
        format!("{v:.0} B")
    } else if v >= 1000.0 && u + 1 == units.len() {
        format!("{v:.3e} {}", units[u])
    } else {
        format!("{v:.1} {}", units[u])
    }
}

fn check_size(bytes: u64) -> Result<u64, String> {
    if (MIN_LIMIT..=MAX_LIMIT).contains(&bytes) {
        Ok(bytes)
    } else {
        Err(format!(
            "{bytes} bytes is out of range: must be between 1M and 1024T"
        ))
    }
}

/// Parses a size: bytes, or a number (decimals allowed) with a binary unit K,
/// M, G or T (optionally followed by `B` or `iB`), case-insensitive. The
/// value must lie between 1M and 1024T.
pub fn parse_size(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let unit = unit.trim().to_ascii_uppercase();
    let scale: f64 = match unit.as_str() {
        "" | "B" => 1.0,
        "K" | "KB" | "KIB" => KIB,
        "M" | "MB" | "MIB" => KIB * KIB,
        "G" | "GB" | "GIB" => KIB * KIB * KIB,
        "T" | "TB" | "TIB" => KIB * KIB * KIB * KIB,
        _ => {
            return Err(format!(
                "'{text}': unknown unit '{unit}' (use bytes, or K, M, G, T: e.g. 512M, 4G)"
            ));
        }
    };
    let value: f64 = num
        .parse()
        .map_err(|_| format!("'{text}' is not a size (e.g. 512M, 4G, 1073741824)"))?;
    let bytes = value * scale;
    if !(bytes.is_finite() && bytes >= MIN_LIMIT as f64 && bytes <= MAX_LIMIT as f64) {
        return Err(format!(
            "'{text}' is out of range: must be between 1M and 1024T"
        ));
    }
    check_size(bytes.round() as u64)
}

/// The machine's physical memory in bytes, bounded by a cgroup memory limit
/// when there is one; `None` when it cannot be read.
pub fn physical_memory() -> Option<u64> {
    let total = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|t| meminfo_total(&t));
    let cgroup = [
        "/sys/fs/cgroup/memory.max",
        "/sys/fs/cgroup/memory/memory.limit_in_bytes",
    ]
    .iter()
    .find_map(|p| std::fs::read_to_string(p).ok())
    .and_then(|t| t.trim().parse::<u64>().ok());
    match (total, cgroup) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

/// `MemTotal` of /proc/meminfo text, in bytes.
fn meminfo_total(text: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line
        .trim_start_matches("MemTotal:")
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    kib.checked_mul(1024)
}

// The estimates. Each counts the bytes of the largest arrays a command holds
// at once, with the output text (CSV about 24 bytes per number, JSON about
// 80 per number in a tree of values). Sizes are f64 so that no product
// overflows.

const F64: f64 = 8.0;
/// Bytes of CSV text per number written.
const CSV_NUMBER: f64 = 24.0;
/// Bytes per number in a JSON tree of values and its text.
const JSON_NUMBER: f64 = 80.0;

/// `gmm fit`: N rows of D columns, K components, M starts (one start's
/// arrays live at a time, plus the best model).
pub fn gmm_fit(rows: usize, dim: usize, components: usize) -> f64 {
    let (n, d, k) = (rows as f64, dim as f64, components as f64);
    // data (table + matrix + sorted copy), the responsibilities (EM works
    // through them in chunks: counted once), per-component covariances,
    // Cholesky factors and accumulators.
    F64 * (3.0 * n * d + n * k + 6.0 * k * d * d + 4.0 * k * d)
}

/// `gmm loglik`: N rows, D columns, K components.
pub fn gmm_loglik(rows: usize, dim: usize, components: usize) -> f64 {
    let (n, d, k) = (rows as f64, dim as f64, components as f64);
    F64 * (2.0 * n * d + 2.0 * n + n * k + 3.0 * k * d * d)
}

/// `gmr`: N queries of I inputs, O outputs, K components.
pub fn gmr(queries: usize, inputs: usize, outputs: usize, components: usize) -> f64 {
    let (n, i, o, k) = (
        queries as f64,
        inputs as f64,
        outputs as f64,
        components as f64,
    );
    let per_query = o + o * o;
    // predictions, the rows copy and the CSV text; the queries; per-component
    // conditioners.
    n * per_query * (2.0 * F64 + CSV_NUMBER) + F64 * (n * i + k * (i + o) * (i + o) * 3.0 + n * k)
}

/// `riccati`: n states, m inputs, T steps of a finite-horizon problem (T = 0
/// for CARE / DARE).
pub fn riccati(states: usize, inputs: usize, steps: usize) -> f64 {
    let (n, m, t) = (states as f64, inputs as f64, steps as f64);
    // the sequences as matrices and as JSON; dense work arrays of the
    // algebraic solvers (2n x 2n Hamiltonian, about 12 of them).
    (t + 1.0) * (n * n + m * n) * (F64 + JSON_NUMBER) + F64 * 12.0 * 4.0 * n * n + F64 * 4.0 * m * m
}

/// Number of terms of a polynomial surface of `degree` (total or tensor).
pub fn surface_terms(degree: usize, tensor: bool) -> f64 {
    let d = degree as f64;
    if tensor {
        (d + 1.0) * (d + 1.0)
    } else {
        (d + 1.0) * (d + 2.0) / 2.0
    }
}

/// `surface fit`: N data rows with V value columns, E evaluation rows, P terms.
pub fn surface_fit(rows: usize, values: usize, evals: usize, terms: f64) -> f64 {
    let (n, v, e) = (rows as f64, values as f64, evals as f64);
    // design matrix (factorised in place), values and coefficients; the
    // evaluations and their CSV text.
    F64 * (1.2 * n * terms + 2.0 * n * (v + 2.0) + terms * terms + terms * v)
        + e * v * (F64 + CSV_NUMBER)
        + F64 * e * terms
}

/// `joints`: S samples of M markers, N links.
pub fn joints(samples: usize, markers: usize, links: usize) -> f64 {
    let (s, m, n) = (samples as f64, markers as f64, links as f64);
    // per link and sample: the joint variables, frames and resampled curve
    // (~30 numbers), the output row (9 numbers) and its CSV text.
    s * n * (30.0 * F64 + 9.0 * (F64 + CSV_NUMBER)) + s * m * 10.0 * F64
}

/// Sizes of a `learn` run (also the learning half of `demo`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LearnSizes {
    /// Demonstrations.
    pub demos: usize,
    /// Samples over all demos.
    pub samples: usize,
    /// Markers per sample.
    pub markers: usize,
    /// `--links`.
    pub links: usize,
    /// `--grid-t`.
    pub grid_t: usize,
    /// `--train-s` (at most the links are used).
    pub train_s: usize,
    /// `--components`.
    pub components: usize,
    /// Numbers per sample of the smoother's design matrix (P-splines:
    /// segments_t + 3, the t factor of the Kronecker product; the polynomial:
    /// links x terms, one row per sample and link).
    pub design_per_sample: usize,
    /// Whether report.html and its figures are written.
    pub report: bool,
}

/// `learn`: the joint variables of every sample, the smoothed surfaces of
/// every demo on the grid, the GMM's training rows, the GMR and gain fields
/// over the grid, the model file, stiffness.csv and the report.
pub fn learn(z: &LearnSizes) -> f64 {
    let d = z.demos as f64;
    let samples = z.samples as f64;
    let n = z.links as f64;
    let grid = z.grid_t as f64 * n;
    let train = z.grid_t as f64 * (z.train_s.min(z.links)) as f64;
    let k = z.components as f64;
    // joint variables with their frames and the own-time evaluation of the
    // surfaces (~12 numbers per link and sample), the markers
    let joints = samples * n * 12.0 * F64 + samples * z.markers as f64 * 6.0 * F64;
    // per demo: values and t-derivatives on the grid (8 numbers per point);
    // the smoother's design matrix and its factorisation
    let surfaces = d * grid * 8.0 * F64 + samples * z.design_per_sample as f64 * 2.0 * F64;
    // GMM rows (6 columns, standardised copy) with responsibilities
    let gmm = d * train * (12.0 + 2.0 * k) * F64;
    // per grid point: GMR mean and covariance, gains of both systems (kp, kv:
    // 4 x 16), the Riccati workspaces, norms (~200 numbers); the model holds
    // them again and its CBOR text (~9 bytes per number); stiffness.csv
    let fields = grid * 200.0 * F64 + grid * 100.0 * (F64 + 9.0) + grid * 12.0 * CSV_NUMBER;
    // report: heat maps of the grid (~6 figures, ~150 bytes per cell as SVG and
    // again inlined in the HTML), line plots of every demo
    let report = if z.report {
        grid * 6.0 * 150.0 * 2.0 + d * grid * 20.0
    } else {
        0.0
    };
    joints + surfaces + gmm + fields + report
}

/// `demo`: the synthetic recordings (D demos x S samples x M markers) and
/// their DEMOS.csv text, then the learning run.
pub fn demo_recordings(samples: usize, markers: usize) -> f64 {
    let pts = samples as f64 * markers as f64;
    // points (3 numbers) and the generator's fine chain (40 links per sample,
    // once at a time), the CSV (6 numbers per row)
    pts * 3.0 * F64 + pts * 6.0 * CSV_NUMBER
}

/// `reproduce`: T times of M markers (5 numbers per row and its CSV text),
/// with the perturbed and the unperturbed trajectories, and the chain's
/// frames (N links) for every time.
pub fn reproduce(times: usize, markers: usize, links: usize) -> f64 {
    let (t, m, n) = (times as f64, markers as f64, links as f64);
    t * m * (5.0 * (F64 + CSV_NUMBER) + 2.0 * 3.0 * F64) + t * n * 40.0 * F64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_in_binary_units() {
        assert_eq!(parse_size("1048576"), Ok(1 << 20));
        assert_eq!(parse_size("1M"), Ok(1 << 20));
        assert_eq!(parse_size("1.5g"), Ok(3 << 29));
        assert_eq!(parse_size(" 2 GiB "), Ok(2 << 30));
        assert_eq!(parse_size("3TB"), Ok(3 << 40));
        assert_eq!(parse_size("1024T"), Ok(1 << 50));
        for bad in ["", "G", "-1G", "1e3G", "4X", "1025T", "1K", "nanG", "1..2G"] {
            assert!(parse_size(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn meminfo_is_read_in_bytes() {
        let text = "MemFree: 1 kB\nMemTotal:       16318568 kB\nSwapTotal: 0 kB\n";
        assert_eq!(meminfo_total(text), Some(16318568 * 1024));
        assert_eq!(meminfo_total("nothing here"), None);
    }

    #[test]
    fn bytes_format_with_units() {
        assert_eq!(format_bytes(512.0), "512 B");
        assert_eq!(format_bytes(1536.0), "1.5 KiB");
        assert_eq!(format_bytes(64e9), "59.6 GiB");
        assert_eq!(format_bytes(f64::INFINITY), "more than can be counted");
    }

    #[test]
    fn estimates_grow_with_every_size_and_never_overflow() {
        let base = LearnSizes {
            demos: 8,
            samples: 1300,
            markers: 8,
            links: 20,
            grid_t: 100,
            train_s: 10,
            components: 25,
            design_per_sample: 39,
            report: true,
        };
        let e = learn(&base);
        assert!(e > 1e6 && e < 1e9, "{e}");
        let bigger = [
            LearnSizes { demos: 80, ..base },
            LearnSizes {
                samples: 13000,
                ..base
            },
            LearnSizes { links: 200, ..base },
            LearnSizes {
                grid_t: 1000,
                ..base
            },
            LearnSizes {
                components: 250,
                ..base
            },
        ];
        for b in bigger {
            assert!(learn(&b) > e, "{b:?}");
        }
        let huge = LearnSizes {
            links: usize::MAX,
            grid_t: usize::MAX,
            ..base
        };
        assert!(learn(&huge).is_finite() && learn(&huge) > 1e30);
        assert!(joints(382, 8, 100_000) > 1e10);
        assert!(gmr(1, 1, usize::MAX, 1).is_infinite() || gmr(1, 1, usize::MAX, 1) > 1e30);
    }

    #[test]
    fn check_names_the_sizes_the_estimate_and_the_limit() {
        let limit = Limit::given(64 << 20, Naming::Cli).unwrap();
        let check = |sizes: &str, bytes: f64| limit.check(sizes, bytes, Naming::Cli);
        assert!(check("--links 3", 1e6).is_ok());
        assert!(
            check("--links 3", 60.0 * 1024.0 * 1024.0).is_err(),
            "the base counts"
        );
        let e = check("--links 100000 with 382 samples", 1e12).unwrap_err();
        let m = e.to_string();
        assert!(e.is_input());
        assert!(
            m.starts_with("--links 100000") && m.contains("931.3 GiB") && m.contains("64.0 MiB"),
            "{m}"
        );
        assert!(m.ends_with("set by --max-memory"), "{m}");
        assert!(check("x", f64::NAN).is_err());
        let e = Limit::given(12, Naming::Python).unwrap_err().to_string();
        assert!(e.starts_with("max_memory: "), "{e}");
        assert!(Limit::default_for_machine().bytes >= MIN_LIMIT);
        let python = Limit::default_for_machine().describe(Naming::Python);
        assert!(python.contains("max_memory=SIZE changes it"), "{python}");
    }
}
