//! Orientations: strike/dip in the notations geologists write, as unit vectors, their
//! interpolation along a line, and planes fitted to a draped trace's own shape.
//!
//! Along a line, [`interpolate_along`] fills in orientations between controls (stations
//! at arc-length positions) with a shape-preserving interpolation on the unit sphere:
//! between two controls the normal never leaves the angle they span (see
//! [`Interpolation`]); [`departures`] measures how far any interpolation strays outside
//! it, and [`control_distances`] how far each position is from its nearest control.
//!
//! [`interpolate_scalar`] carries a station's numeric field along the same line
//! (monotone cubic by default, see [`ScalarInterpolation`]), and
//! [`interpolate_lineation`] a lineation (plunge/trend, an axial vector) on the sphere.
//!
//! Pure geometry: this module knows no files.

mod along;
mod geometry;
mod orientation;
mod parse;
mod scalar;

pub use along::{
    control_distances, departures, interpolate_along, AlongOptions, Departure, Extrapolation,
    Interpolation, KnotSpacing, OrientedSample, DEPARTURE_WARN_DEG, SPHERICAL_TOLERANCE_DEG,
};
pub(crate) use geometry::sym_eigen3;
pub use geometry::{
    check_window, fit_plane_windows, window_controls, GeometryError, GeometryOptions, WindowFit,
    DEFAULT_MAX_TILT_DEG, DEFAULT_MIN_PLANARITY, DEFAULT_VERTICAL_BAND_DEG, DEFAULT_WINDOW,
    MIN_WINDOW_POINTS,
};
pub use orientation::{Orientation, VERTICAL_DIP_DEG};
pub use parse::{
    parse_azimuth_deg, parse_orientation, parse_orientation_angles, GivenOrientation, Notation,
};
pub use scalar::{
    interpolate_lineation, interpolate_scalar, lineation_vector, plunge_trend_deg, LineationSample,
    ScalarInterpolation, ScalarOptions, ScalarSample,
};

/// Errors of orientation handling.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OrientError {
    /// An angle outside its valid range, or not finite.
    #[error("{what} {value} is outside [{min}, {max}] degrees")]
    OutOfRange {
        /// Which angle.
        what: &'static str,
        /// The offending value.
        value: f64,
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// A zero or non-finite normal vector.
    #[error("normal vector ({x}, {y}, {z}) has no direction")]
    ZeroNormal {
        /// x component.
        x: f64,
        /// y component.
        y: f64,
        /// z component.
        z: f64,
    },
    /// An orientation string that could not be parsed.
    #[error("cannot read orientation {text:?}: {reason}")]
    Parse {
        /// The text.
        text: String,
        /// What was wrong.
        reason: String,
    },
    /// Interpolation along a line could not be done.
    #[error("orientation interpolation: {0}")]
    Interpolation(String),
    /// A plane could not be fitted to a trace's shape.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// A curve operation failed during interpolation.
    #[error(transparent)]
    Curve(#[from] crate::curve::CurveError),
}
