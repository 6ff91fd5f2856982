//! Structural ribbons: a draped map trace extended into the subsurface as a
//! triangulated strip, following the local plane orientation ([`build_ribbon`]),
//! measured within the plane or as depth ([`WidthMode`]), and trimmed where it folds
//! over itself ([`trim_folds`]).
//!
//! - [`build_ribbon`] builds one; [`extension_directions`] keeps its down-dip
//!   direction from flipping along the trace.
//! - [`solidify`] turns it into a closed slab on its way-up side, which shows
//!   overturned and refolded limbs at a glance.
//! - [`compare_neighbours`] checks that neighbouring ribbons of one surface agree in
//!   polarity, [`align_neighbours`] chooses which to flip, [`Ribbon::flip_polarity`]
//!   flips one.
//!
//! Takes in-memory lines and orientations, never paths.

mod builder;
mod neighbours;
mod polarity;
mod solid;
mod trim;

pub use builder::{
    build_ribbon, Extent, Ribbon, RibbonOptions, Sweep, WidthMode, DEFAULT_MAX_LENGTH_FACTOR,
    DEFAULT_ROW_SPACING, HORIZONTAL_DIP_DEG,
};
pub use neighbours::{align_neighbours, compare_neighbours, NeighbourOptions, NeighbourPair};
pub use polarity::extension_directions;
pub use solid::{solidify, Solid};
pub use trim::{trim_folds, TrimReport, TRIM_MAX_ANGLE_DEG, TRIM_MAX_SEPARATION};

/// Errors building a ribbon.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RibbonError {
    /// The trace has fewer than two distinct vertices.
    #[error("a ribbon needs a trace of at least two distinct vertices, got {0}")]
    TooShort(usize),
    /// The trace and its orientations differ in length.
    #[error("trace has {vertices} vertices but {orientations} orientations were given")]
    LengthMismatch {
        /// Trace vertices.
        vertices: usize,
        /// Orientations given.
        orientations: usize,
    },
    /// A ribbon option is invalid.
    #[error("invalid ribbon option {option} = {value}: {reason}")]
    InvalidOption {
        /// The option's name.
        option: &'static str,
        /// Its value.
        value: String,
        /// Why it is invalid.
        reason: &'static str,
    },
    /// A ribbon's triangle cannot be used: it names a vertex the ribbon does not have,
    /// repeats a vertex, or is wound inconsistently with its neighbours.
    #[error("ribbon triangle {triangle} {reason}")]
    InvalidTriangle {
        /// Index of the triangle in `Ribbon::triangles`.
        triangle: usize,
        /// What is wrong with it (with the vertex indices).
        reason: String,
    },
    /// Comparing neighbouring ribbons needs one group id per ribbon.
    #[error("{groups} group ids were given for {ribbons} ribbons; one per ribbon is needed")]
    GroupsMismatch {
        /// Ribbons given.
        ribbons: usize,
        /// Group ids given.
        groups: usize,
    },
    /// A non-finite coordinate in the trace.
    #[error("trace vertex {index} has a non-finite coordinate ({x}, {y}, {z})")]
    NonFinite {
        /// Vertex index.
        index: usize,
        /// x.
        x: f64,
        /// y.
        y: f64,
        /// z.
        z: f64,
    },
    /// The plane is perpendicular to the trace everywhere: no down-dip direction.
    #[error("the plane is perpendicular to the trace at every vertex: no direction to extend in")]
    NoDirection,
}
