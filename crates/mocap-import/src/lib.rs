//! Motion-capture trials as labelled marker tracks in metres.
//!
//! The demonstrations of the method (D. Bruno, S. Calinon, D. G. Caldwell,
//! ICIRA 2015, Sec. 2: "positions of a few markers along the arm over time")
//! come from motion-capture systems (Vicon, Qualisys, OptiTrack, Optotrak,
//! Motion Analysis). They write one C3D file per trial, usually in
//! millimetres, with marker labels, a frame rate and gaps where a marker was
//! hidden; their CSV exports are *wide*: one row per frame, three columns per
//! marker. This crate reads both into one [`Trial`]: the chosen markers in
//! the chosen order (base to tip), their positions in metres frame by frame,
//! a time per frame in seconds, and `None` where a marker was not seen.
//!
//! - **C3D** ([`c3d`]): read by the maintained `c3dio` crate (Intel, DEC and
//!   SGI/MIPS processor variants, integer and float data). Before `c3dio`
//!   sees a byte, the 512-byte header is checked against the file's length,
//!   so a corrupt header cannot ask for more memory than the file could
//!   hold; any failure inside the reader becomes an [`ImportError`] naming
//!   the file. Units come from `POINT:UNITS`; frame `i` (from 0) of a trial
//!   whose first frame is `f` (C3D counts from 1) is at `(f - 1 + i) / rate`
//!   seconds. A point with a negative residual, a NaN coordinate, or exactly
//!   `(0, 0, 0)` (what some systems write for a gap), is missing. Analog channels and force
//!   plates are ignored.
//! - **Wide CSV** ([`wide`]): a header row with a time column (`time`,
//!   `time_s`, `time (s)` or `t`, any case) and, per marker, three columns
//!   `<marker>_x, <marker>_y, <marker>_z` or `<marker>:X, <marker>:Y,
//!   <marker>:Z`; other columns (a frame number, say) are ignored; an empty
//!   cell is a gap. The unit is given ([`ImportSettings::units`], metres
//!   when not given).
//! - **Marker selection** ([`ImportSettings::markers`]): the listed labels,
//!   in the order listed (base first); a label the file lacks is an error
//!   that lists the labels it has. Without a list, every labelled point in
//!   the file's order, and a warning that names the order used.
//! - [`read_trials`] reads several files as the demonstrations of one task:
//!   they must hold the same markers; frame rates that differ by more than
//!   1 % are accepted (each trial keeps its own clock) with a warning.
//!
//! Formats are told apart by content ([`Format::sniff`]), never by a file's
//! extension.
//!
//! # Example
//!
//! ```
//! use mocap_import::{Format, ImportSettings, Units, read_trial_bytes};
//!
//! let csv = b"Frame,Time,base_x,base_y,base_z,tip_x,tip_y,tip_z\n\
//!             1,0.00,0,0,0,0,0,400\n\
//!             2,0.01,0,0,0,1,0,400\n";
//! let settings = ImportSettings { units: Some(Units::Millimetres), ..Default::default() };
//! let (trial, warnings) = read_trial_bytes("trial.csv", csv, &settings)?;
//! assert_eq!(Format::sniff(csv), Some(Format::WideCsv));
//! assert_eq!(trial.labels, ["base", "tip"]);
//! assert_eq!(trial.point(1, 1), Some([0.001, 0.0, 0.4]));
//! assert_eq!(warnings.len(), 1); // the marker order used, as no list was given
//! # Ok::<(), mocap_import::ImportError>(())
//! ```

pub mod c3d;
mod error;
mod format;
mod read;
mod trial;
mod units;
pub mod wide;

pub use error::ImportError;
pub use format::Format;
pub use read::{read_trial, read_trial_bytes, read_trials};
pub use trial::{ImportSettings, Trial};
pub use units::Units;
