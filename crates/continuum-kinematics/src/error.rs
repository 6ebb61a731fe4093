//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong in this crate: bad arguments or degenerate
/// geometry. Every message says what and where (link, marker, sample).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum KinematicsError {
    /// A chain needs at least one link.
    #[error("the chain needs at least one link (got 0)")]
    NoLinks,
    /// The rest length must be finite and positive.
    #[error("rest length must be finite and positive, got {0}")]
    BadRestLength(f64),
    /// The base transform has a non-finite entry.
    #[error("the base frame has a non-finite entry")]
    BadBase,
    /// `forward` got a different number of joints than the chain has links.
    #[error("expected {expected} link joints, got {found}")]
    JointCount {
        /// Number of links of the chain.
        expected: usize,
        /// Number of joints given.
        found: usize,
    },
    /// A joint variable is NaN or infinite.
    #[error("link {link}: joint variable {name} is not finite ({value})")]
    NonFiniteJoint {
        /// Link index (0 at the base).
        link: usize,
        /// `theta_x`, `theta_y`, `theta_z` or `dl`.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A link's length L0/N + dl is zero or negative.
    #[error("link {link}: length L0/N + dl = {length} is not positive")]
    NonPositiveLinkLength {
        /// Link index (0 at the base).
        link: usize,
        /// The resulting length in metres.
        length: f64,
    },
    /// Fewer than 3 markers in a sample.
    #[error("at least 3 markers are needed, got {0}")]
    TooFewMarkers(usize),
    /// A marker coordinate is NaN or infinite.
    #[error("marker {marker}: coordinate is not finite")]
    NonFiniteMarker {
        /// Marker index (0 at the base).
        marker: usize,
    },
    /// Two consecutive markers (or the base and marker 1) coincide.
    #[error(
        "markers {first} and {second} coincide ({distance} m apart, less than 1e-6 of the marker polyline's length)"
    )]
    MarkersCoincide {
        /// The first marker index.
        first: usize,
        /// The next marker index.
        second: usize,
        /// Their distance in metres.
        distance: f64,
    },
    /// The recordings hold no sample at all.
    #[error("the recordings hold no sample")]
    NoSamples,
    /// A sample of the recordings has a different number of markers.
    #[error("demo {demo}, sample {sample}: {found} markers, the recordings have {expected}")]
    MarkerCount {
        /// Demo id.
        demo: i64,
        /// Sample index within the demo.
        sample: usize,
        /// Markers in this sample.
        found: usize,
        /// Markers declared by the recordings.
        expected: usize,
    },
    /// A sample of the recordings failed; the inner error says why.
    #[error("demo {demo}, sample {sample}: {source}")]
    InSample {
        /// Demo id.
        demo: i64,
        /// Sample index within the demo.
        sample: usize,
        /// What went wrong.
        source: Box<KinematicsError>,
    },
    /// The base direction cannot be estimated (the start tangents cancel out).
    #[error("cannot estimate the base direction: the arm's start tangents cancel out")]
    DegenerateBase,
    /// A given base frame is unusable.
    #[error("bad base frame: {0}")]
    BadBaseAxes(String),
    /// The marker curve could not be fitted (singular spline system).
    #[error("the spline through the markers is singular (markers too close together)")]
    SingularCurve,
}
