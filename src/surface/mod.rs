//! Triangulated surfaces and their smoothing by Discrete Smooth Interpolation.
//!
//! - [`TriMesh`]: points and triangles, validated on construction, with vertex
//!   adjacency ([`Adjacency`], CSR), boundary vertices and area.
//! - [`dsi`]: Mallet's (1989) Discrete Smooth Interpolation — minimise the squared
//!   umbrella Laplacian plus weighted soft constraints, under hard constraints (fixed
//!   vertices), by a sparse Cholesky factorisation or Jacobi-preconditioned conjugate
//!   gradients.
//!
//! Pure geometry: this module knows no files; the `georibbon dsi` subcommand reads and
//! writes GOCAD TSurfs with [`crate::gocad`].
//!
//! ```
//! use georibbon::surface::{dsi, DsiOptions, TriMesh};
//! use glam::DVec3;
//!
//! // A 5 x 5 grid with a bump in the middle; the fixed border holds it in place.
//! let mut points = Vec::new();
//! for j in 0..5 {
//!     for i in 0..5 {
//!         let z = if (i, j) == (2, 2) { 1.0 } else { 0.0 };
//!         points.push(DVec3::new(i as f64, j as f64, z));
//!     }
//! }
//! let mut triangles = Vec::new();
//! for j in 0..4 {
//!     for i in 0..4 {
//!         let v = j * 5 + i;
//!         triangles.push([v, v + 1, v + 6]);
//!         triangles.push([v, v + 6, v + 5]);
//!     }
//! }
//! let mesh = TriMesh::new(points, triangles)?;
//! let (smooth, report) = dsi(&mesh, &DsiOptions::default())?;
//! assert!(smooth.points[12].z < 1.0 && smooth.points[12].z > 0.0);
//! assert_eq!(report.fixed, 16);
//! # Ok::<_, georibbon::Error>(())
//! ```

mod dsi;
mod mesh;

pub use dsi::{dsi, Constraint, DsiOptions, DsiReport, Fixed, Solver, DEFAULT_DATA_WEIGHT};
pub use mesh::{Adjacency, TriMesh};

use glam::DVec3;
use thiserror::Error;

/// Errors of [`TriMesh::new`] and [`dsi`]; all are the caller's input at fault except
/// [`SurfaceError::NotConverged`] and [`SurfaceError::Factorisation`], which report a
/// solver that could not finish.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum SurfaceError {
    /// A triangle refers to a vertex that does not exist.
    #[error(
        "triangle {triangle}: vertex index {index} out of range (the mesh has {vertices} vertices)"
    )]
    IndexOutOfRange {
        /// 0-based triangle index.
        triangle: usize,
        /// The offending vertex index.
        index: usize,
        /// Number of vertices.
        vertices: usize,
    },
    /// A triangle uses the same vertex twice.
    #[error("triangle {triangle}: degenerate index triple {indices:?} (a vertex is repeated)")]
    DegenerateTriangle {
        /// 0-based triangle index.
        triangle: usize,
        /// Its three vertex indices.
        indices: [usize; 3],
    },
    /// A vertex has a NaN or infinite coordinate.
    #[error("vertex {vertex}: non-finite coordinate ({}, {}, {})", point.x, point.y, point.z)]
    NonFiniteVertex {
        /// 0-based vertex index.
        vertex: usize,
        /// Its coordinates.
        point: DVec3,
    },
    /// A weight is NaN, infinite or negative.
    #[error("{what}: weight {value} is invalid (expected a finite number >= 0)")]
    InvalidWeight {
        /// Which weight, e.g. `data_weight` or `constraint 3`.
        what: String,
        /// The value given.
        value: f64,
    },
    /// A constraint point has a NaN or infinite coordinate.
    #[error("constraint {constraint}: non-finite point ({}, {}, {})", point.x, point.y, point.z)]
    NonFiniteConstraint {
        /// 0-based constraint index.
        constraint: usize,
        /// The point given.
        point: DVec3,
    },
    /// Constraint points were given for a mesh without triangles.
    #[error("{constraints} constraint point(s) given, but the mesh has no triangles to pull")]
    NoTriangles {
        /// Number of constraints.
        constraints: usize,
    },
    /// A fixed vertex index does not exist.
    #[error("fixed vertex index {index} out of range (the mesh has {vertices} vertices)")]
    FixedOutOfRange {
        /// The offending index.
        index: usize,
        /// Number of vertices.
        vertices: usize,
    },
    /// The tolerance is not a finite number > 0.
    #[error("tolerance {value} is invalid (expected a finite number > 0)")]
    InvalidTolerance {
        /// The value given.
        value: f64,
    },
    /// A connected part of the mesh has no fixed vertex, no constraint point and a zero
    /// data weight: it could slide anywhere, so the system is singular.
    #[error(
        "the connected part of the mesh holding vertex {vertex} ({size} vertices) has no \
         fixed vertex, no constraint point and data_weight 0: nothing holds it in place \
         (the system is singular); fix vertices, add constraints or set data_weight > 0"
    )]
    Unconstrained {
        /// A vertex of that part (its smallest index).
        vertex: usize,
        /// Number of vertices in that part.
        size: usize,
    },
    /// Conjugate gradients did not reach the tolerance within the iteration limit.
    #[error(
        "conjugate gradients stopped after {iterations} iterations at relative residual \
         {residual:e} (tolerance {tolerance:e}); raise max_iterations or use the cholesky solver"
    )]
    NotConverged {
        /// Iterations run.
        iterations: usize,
        /// Relative residual reached.
        residual: f64,
        /// The tolerance asked for.
        tolerance: f64,
    },
    /// The sparse Cholesky factorisation failed (out of memory, or not positive definite).
    #[error("sparse Cholesky factorisation failed: {message}")]
    Factorisation {
        /// faer's error.
        message: String,
    },
}
