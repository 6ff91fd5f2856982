//! Triangulated surfaces and their smoothing by Discrete Smooth Interpolation.
//!
//! - [`TriMesh`]: points and triangles, validated on construction, with vertex
//!   adjacency ([`Adjacency`], CSR), boundary vertices and area.
//! - [`dsi`]: Mallet's (1989) Discrete Smooth Interpolation — minimise the squared
//!   umbrella Laplacian plus weighted soft constraints, under hard constraints (fixed
//!   vertices), by a sparse Cholesky factorisation or Jacobi-preconditioned conjugate
//!   gradients.
//!
//! - [`dsi_scalar`]: the same roughness applied to a scalar property on a fixed mesh,
//!   from scattered soft or hard control values (see its docs).
//!
//! Pure geometry: this module knows no files; the `georibbon dsi` subcommand reads and
//! writes GOCAD TSurfs with [`crate::gocad`].
//!
//! # Discrete Smooth Interpolation
//!
//! ## What is minimised
//!
//! With `p` the input positions and `x` the output positions (each coordinate on its
//! own, the three solved together):
//!
//! ```text
//! F(x) = Σ_v |(L x)_v|²  +  w_d Σ_v |x_v − p_v|²  +  Σ_c w_c |Σ_k β_ck x_{t_ck} − q_c|²
//! (L x)_v = Σ_{u ∈ N(v)} (x_u − x_v) / |N(v)|
//! ```
//!
//! - **Roughness** `Σ_v |(L x)_v|²`: the squared *umbrella* Laplacian, uniform weights
//!   `1/|N(v)|`, at every vertex. For an interior vertex `N(v)` is its mesh neighbours;
//!   for a boundary vertex it is its neighbours along the boundary (the ends of its
//!   boundary edges), so the border is smoothed as a curve: a one-sided umbrella over
//!   all its neighbours would drag the interior vertices outward, several metres on the
//!   10 m test grid. A vertex in no triangle contributes nothing. `(L x)_v` is the vector from
//!   `x_v` to the centroid of its neighbours, a length: all three terms are squared
//!   lengths, so the weights are dimensionless and do not depend on the mesh's scale or
//!   its coordinates' offset.
//! - **Data term**, weight `w_d` = [`DsiOptions::data_weight`]: each vertex pulled toward
//!   its own input position.
//! - **Constraint points** `q_c`, weight `w_c` ([`Constraint`]): the point of the input
//!   surface nearest to `q_c` — barycentric coordinates `β_c` in the nearest triangle
//!   `t_c`, found once on the input mesh by an exact point–triangle distance in an
//!   R-tree — is pulled toward `q_c`. The anchor keeps its barycentric coordinates while
//!   the surface moves (Mallet's linear constraint), so one linear solve suffices.
//! - **Fixed vertices** (hard constraints, [`Fixed`] and
//!   [`DsiOptions::fixed_vertices`]) keep their input position exactly; they are
//!   eliminated from the unknowns.
//!
//! The unknowns are the displacements `d = x − p` of the free vertices, so the system
//! does not carry UTM-sized numbers: `(LᵀL + w_d I + Σ_c w_c β_c β_cᵀ)_ff d_f = r_f` with
//! `r = −LᵀL p + Σ_c w_c β_c (q_c − β_cᵀ p)`. The matrix is symmetric positive definite
//! as soon as every connected part of the mesh has a fixed vertex, a constraint point or
//! `w_d > 0` (otherwise a constant shift costs nothing: [`SurfaceError::Unconstrained`]).
//! It has the sparsity of the mesh's 2-ring.
//!
//! ## Solvers
//!
//! [`Solver::Cholesky`]: faer's sparse Cholesky (AMD ordering), one factorisation and
//! three right-hand sides. [`Solver::ConjugateGradient`]: Jacobi-preconditioned
//! conjugate gradients on the three coordinates at once, to [`DsiOptions::tolerance`].
//! With `w_d > 0` the matrix's eigenvalues lie in `[w_d, |L|² + w_d]` plus the
//! constraint weights, and `|L|² <= |L|₁ |L|∞` is about 8 on meshes of even degree,
//! whatever their size: CG needs the same few dozen iterations at any size (61 at
//! 1e4, 1e5 and 1e6 vertices in `benches/dsi.rs` and `examples/dsi_large.rs`) and no
//! fill-in. [`Solver::Auto`] (the default) takes CG when `w_d > 0` and no constraint
//! weight exceeds [`AUTO_CG_WEIGHT_RATIO`] `w_d`, and Cholesky otherwise (with
//! `w_d = 0` the system is a discrete bi-Laplacian whose condition grows like the
//! square of the vertex count, where CG crawls); it falls back to Cholesky when CG does
//! not converge, and to CG when the factor would need more than
//! [`CHOLESKY_MEMORY_LIMIT`] bytes.
//!
//! Measured on one core (release, a noisy grid at the default weight, fixed border):
//! 1e5 vertices CG 0.50 s, Cholesky 0.62 s; 1e6 vertices CG 5.8 s with a peak resident
//! memory of 0.73 GB, Cholesky 13.3 s and 2.7 GB.
//!
//! ## Choosing the data weight
//!
//! [`DEFAULT_DATA_WEIGHT`] = 0.1. A mode of the surface keeps the fraction
//! `w_d / (μ² + w_d)` of its amplitude, with `μ` its umbrella eigenvalue: on a grid
//! of spacing `h`, `μ ≈ (2πh/λ)²` for z = sin(kx) cos(ky) of wavelength `λ`, while
//! vertex-scale noise has `μ` near 1 and keeps about `w_d`. Measured (z = 50 sin(kx)
//! cos(ky) m on 60 x 60 vertices at 10 m, 3 m Gaussian noise on z, fixed border; RMS
//! error to the truth over the free vertices, relief = RMS of z − mean over the truth's):
//!
//! | wavelength | w_d = 0.01 | 0.05 | **0.1** | 0.5 |
//! |---|---|---|---|---|
//! | 24 vertices | 0.54x, relief 0.838 | 1.62x, 0.949 | **2.33x, 0.971** | 2.19x, 0.992 |
//! | 40 vertices | 2.08x, 0.963 | 3.75x, 0.990 | **3.51x, 0.995** | 2.24x, 0.999 |
//! | 60 vertices | 4.95x, 0.989 | 4.41x, 0.998 | **3.70x, 1.000** | 2.24x, 1.002 |
//!
//! (noise cut = error before / after). 0.1 is the one weight that at least doubles
//! the accuracy for every feature at least 24 vertices across and flattens none by more
//! than 3 %; smaller weights smooth harder and flatten narrow features (0.01 makes
//! the 24-vertex case worse than the noise), larger ones leave more noise. Features
//! narrower than about 20 vertices are not resolved well enough by the mesh to be told
//! from noise; raise `data_weight` for them.
//!
//! # Example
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
mod dsi_scalar;
mod mesh;

pub use dsi::{
    closest_on_triangle, dsi, Constraint, DsiOptions, DsiReport, Fixed, Solver,
    AUTO_CG_WEIGHT_RATIO, CHOLESKY_MEMORY_LIMIT, DEFAULT_DATA_WEIGHT,
};
pub use dsi_scalar::{
    dsi_scalar, ScalarControl, ScalarDsiOptions, ScalarDsiReport, Trend, DEFAULT_CONTROL_WEIGHT,
    SPREAD_3D,
};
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
    /// A scalar control of [`dsi_scalar`] cannot be used.
    #[error("control {control}: {message}")]
    InvalidControl {
        /// 1-based control number, in the order given.
        control: usize,
        /// What is wrong.
        message: String,
    },
    /// The sparse Cholesky factorisation failed (out of memory, or not positive definite).
    #[error("sparse Cholesky factorisation failed: {message}")]
    Factorisation {
        /// faer's error.
        message: String,
    },
}
