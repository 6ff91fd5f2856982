//! Discrete Smooth Interpolation (Mallet 1989) on a [`TriMesh`]: the functional, the
//! weights and the solvers are described in the [`surface`](super) module docs.

use glam::DVec3;
use rstar::{PointDistance, RTree, RTreeObject, AABB};

use super::{SurfaceError, TriMesh};

/// The default [`DsiOptions::data_weight`]; see the [`surface`](super) module docs for
/// why.
pub const DEFAULT_DATA_WEIGHT: f64 = 0.1;

/// [`Solver::Auto`] falls back to conjugate gradients when the Cholesky factor would
/// take more than this many bytes (8 GiB).
pub const CHOLESKY_MEMORY_LIMIT: usize = 8 << 30;

/// [`Solver::Auto`] takes Cholesky when a constraint weight exceeds this multiple of
/// the data weight (the condition number grows with the ratio, and CG with its square
/// root).
pub const AUTO_CG_WEIGHT_RATIO: f64 = 1000.0;

/// Which vertices are held fixed (`border` or `none` on the command line).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[non_exhaustive]
pub enum Fixed {
    /// The boundary vertices (on an edge used by one triangle) keep their positions: the
    /// surface's outline does not shrink (the default).
    #[default]
    Border,
    /// No vertex is fixed by rule (only `DsiOptions::fixed_vertices`).
    None,
}

/// The linear solver (`auto`, `cholesky` or `conjugate-gradient` / `cg`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[non_exhaustive]
pub enum Solver {
    /// Conjugate gradients when the data weight is > 0 and no constraint weight exceeds
    /// `AUTO_CG_WEIGHT_RATIO` times it (faster, no fill-in), Cholesky otherwise
    /// (where CG would crawl) or when CG does not converge; see the `surface`(super)
    /// module docs. Never reported: `DsiReport::solver` says which one ran.
    #[default]
    Auto,
    /// Sparse Cholesky factorisation (faer), direct.
    Cholesky,
    /// Jacobi-preconditioned conjugate gradients, iterative.
    #[serde(alias = "cg")]
    #[cfg_attr(feature = "cli", value(alias = "cg"))]
    ConjugateGradient,
}

/// A soft constraint: pull the nearest point of the surface toward `point`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constraint {
    /// The target point, metres (x east, y north, z up).
    pub point: DVec3,
    /// Its weight (dimensionless, >= 0), against the roughness and the data weight.
    pub weight: f64,
}

impl Constraint {
    /// A constraint toward `point` with `weight`.
    pub fn new(point: DVec3, weight: f64) -> Self {
        Constraint { point, weight }
    }
}

/// Options of [`dsi`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct DsiOptions {
    /// Weight of each vertex's pull toward its own input position (dimensionless, >= 0;
    /// default [`DEFAULT_DATA_WEIGHT`]). Larger keeps more of the input, noise included.
    pub data_weight: f64,
    /// Which vertices are fixed by rule (default [`Fixed::Border`]).
    pub fixed: Fixed,
    /// More fixed vertices, by index (default none).
    pub fixed_vertices: Vec<usize>,
    /// Constraint points (default none).
    pub constraints: Vec<Constraint>,
    /// The linear solver (default [`Solver::Auto`]).
    pub solver: Solver,
    /// Conjugate gradients stop when the residual of every coordinate is below this
    /// fraction of its right-hand side's norm (default 1e-12). The unknowns are
    /// displacements, so this is relative to how far the surface moves.
    pub tolerance: f64,
    /// Conjugate gradients give up after this many iterations (default 10 000).
    pub max_iterations: usize,
}

impl Default for DsiOptions {
    fn default() -> Self {
        DsiOptions {
            data_weight: DEFAULT_DATA_WEIGHT,
            fixed: Fixed::Border,
            fixed_vertices: Vec::new(),
            constraints: Vec::new(),
            solver: Solver::Auto,
            tolerance: 1e-12,
            max_iterations: 10_000,
        }
    }
}

impl DsiOptions {
    /// Use this data weight.
    pub fn with_data_weight(mut self, w: f64) -> Self {
        self.data_weight = w;
        self
    }

    /// Fix vertices by this rule.
    pub fn with_fixed(mut self, fixed: Fixed) -> Self {
        self.fixed = fixed;
        self
    }

    /// Also fix these vertices.
    pub fn with_fixed_vertices(mut self, v: Vec<usize>) -> Self {
        self.fixed_vertices = v;
        self
    }

    /// Use these constraint points.
    pub fn with_constraints(mut self, c: Vec<Constraint>) -> Self {
        self.constraints = c;
        self
    }

    /// Use this solver.
    pub fn with_solver(mut self, solver: Solver) -> Self {
        self.solver = solver;
        self
    }

    /// Use this conjugate-gradient tolerance (relative residual).
    pub fn with_tolerance(mut self, tolerance: f64) -> Self {
        self.tolerance = tolerance;
        self
    }

    /// Use this conjugate-gradient iteration limit.
    pub fn with_max_iterations(mut self, n: usize) -> Self {
        self.max_iterations = n;
        self
    }
}

/// What [`dsi`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct DsiReport {
    /// The solver that ran ([`Solver::Cholesky`] or [`Solver::ConjugateGradient`]; for
    /// a mesh with no free vertex, the one asked for).
    pub solver: Solver,
    /// Conjugate-gradient iterations (the most any coordinate needed); 0 for Cholesky.
    pub iterations: usize,
    /// The relative residual `|r_f − A d_f| / |r_f|` of the solved system, the largest of
    /// the three coordinates (0 when there was nothing to solve).
    pub residual: f64,
    /// Number of vertices.
    pub vertices: usize,
    /// Number of fixed vertices.
    pub fixed: usize,
}

/// Smooth `mesh` by Discrete Smooth Interpolation; see the [`surface`](super) module
/// docs for the functional, the weights and the solvers.
///
/// The result has the same vertices (in the same order, fixed ones unmoved) and the
/// same triangles.
///
/// # Errors
/// [`SurfaceError::InvalidWeight`] for a NaN, infinite or negative data or constraint
/// weight; [`SurfaceError::NonFiniteConstraint`]; [`SurfaceError::FixedOutOfRange`];
/// [`SurfaceError::InvalidTolerance`]; [`SurfaceError::NoTriangles`] for constraints on a
/// mesh without triangles; [`SurfaceError::Unconstrained`] when a connected part of the
/// mesh is held by nothing (singular system); [`SurfaceError::NotConverged`] when
/// conjugate gradients run out of iterations; [`SurfaceError::Factorisation`] when faer
/// fails.
pub fn dsi(mesh: &TriMesh, opts: &DsiOptions) -> Result<(TriMesh, DsiReport), SurfaceError> {
    let n = mesh.points.len();
    check_options(mesh, opts)?;
    let fixed = fixed_mask(mesh, opts);
    let nfixed = fixed.iter().filter(|&&f| f).count();
    let adj = mesh.adjacency();
    let stencil = Stencil::new(mesh, &adj);
    let anchors = anchor_constraints(mesh, &opts.constraints);
    if opts.data_weight == 0.0 {
        check_held(&adj, &fixed, &anchors)?;
    }
    let mut free_id = vec![usize::MAX; n];
    let mut free = Vec::new();
    for v in 0..n {
        if !fixed[v] {
            free_id[v] = free.len();
            free.push(v);
        }
    }
    let mut report = DsiReport {
        solver: match opts.solver {
            Solver::Auto if cg_is_quick(opts) => Solver::ConjugateGradient,
            Solver::Auto => Solver::Cholesky,
            s => s,
        },
        iterations: 0,
        residual: 0.0,
        vertices: n,
        fixed: nfixed,
    };
    if free.is_empty() {
        return Ok((mesh.clone(), report));
    }
    let sys = System::assemble(mesh, &stencil, &anchors, opts.data_weight, &free, &free_id);
    let rhs = sys.rhs(mesh, &stencil, &anchors, &free);
    let auto = opts.solver == Solver::Auto;
    let d = match report.solver {
        Solver::Cholesky => match solve_cholesky(&sys, &rhs, auto)? {
            Some(d) => d,
            None => {
                report.solver = Solver::ConjugateGradient;
                solve_cg(&sys, &rhs, opts, &mut report)?
            }
        },
        _ => match solve_cg(&sys, &rhs, opts, &mut report) {
            Err(SurfaceError::NotConverged { .. }) if auto => {
                report.solver = Solver::Cholesky;
                report.iterations = 0;
                solve_cholesky(&sys, &rhs, false)?.unwrap_or_default()
            }
            other => other?,
        },
    };
    report.residual = sys.relative_residual(&d, &rhs);
    let mut out = mesh.clone();
    for (k, &v) in free.iter().enumerate() {
        out.points[v] += DVec3::from_array(d[k]);
    }
    Ok((out, report))
}

/// [`Solver::Auto`]'s choice of conjugate gradients: a data weight > 0 bounds the
/// condition number independently of the mesh size, and constraint weights up to
/// [`AUTO_CG_WEIGHT_RATIO`] times the data weight keep it small.
fn cg_is_quick(opts: &DsiOptions) -> bool {
    let heaviest = opts
        .constraints
        .iter()
        .map(|c| c.weight)
        .fold(0.0, f64::max);
    opts.data_weight > 0.0 && heaviest <= AUTO_CG_WEIGHT_RATIO * opts.data_weight
}

fn check_options(mesh: &TriMesh, opts: &DsiOptions) -> Result<(), SurfaceError> {
    let weight_ok = |w: f64| w.is_finite() && w >= 0.0;
    if !weight_ok(opts.data_weight) {
        return Err(SurfaceError::InvalidWeight {
            what: "data_weight".into(),
            value: opts.data_weight,
        });
    }
    if !(opts.tolerance.is_finite() && opts.tolerance > 0.0) {
        return Err(SurfaceError::InvalidTolerance {
            value: opts.tolerance,
        });
    }
    for (c, con) in opts.constraints.iter().enumerate() {
        if !weight_ok(con.weight) {
            return Err(SurfaceError::InvalidWeight {
                what: format!("constraint {c}"),
                value: con.weight,
            });
        }
        if !con.point.is_finite() {
            return Err(SurfaceError::NonFiniteConstraint {
                constraint: c,
                point: con.point,
            });
        }
    }
    if !opts.constraints.is_empty() && mesh.triangles.is_empty() {
        return Err(SurfaceError::NoTriangles {
            constraints: opts.constraints.len(),
        });
    }
    let n = mesh.points.len();
    if let Some(&index) = opts.fixed_vertices.iter().find(|&&i| i >= n) {
        return Err(SurfaceError::FixedOutOfRange { index, vertices: n });
    }
    Ok(())
}

fn fixed_mask(mesh: &TriMesh, opts: &DsiOptions) -> Vec<bool> {
    let mut fixed = match opts.fixed {
        Fixed::Border => mesh.boundary_mask(),
        Fixed::None => vec![false; mesh.points.len()],
    };
    for &v in &opts.fixed_vertices {
        fixed[v] = true;
    }
    fixed
}

/// A constraint tied to the input surface: the nearest point `Σ_k bary[k] p[tri[k]]`.
pub(super) struct Anchor {
    pub(super) tri: [usize; 3],
    pub(super) bary: [f64; 3],
    pub(super) weight: f64,
    pub(super) target: DVec3,
}

/// A triangle in the R-tree, with its exact point distance.
struct TriangleObject {
    index: usize,
    corners: [DVec3; 3],
}

impl RTreeObject for TriangleObject {
    type Envelope = AABB<[f64; 3]>;
    fn envelope(&self) -> Self::Envelope {
        let [a, b, c] = self.corners;
        AABB::from_corners(a.min(b).min(c).to_array(), a.max(b).max(c).to_array())
    }
}

impl PointDistance for TriangleObject {
    fn distance_2(&self, point: &[f64; 3]) -> f64 {
        let q = DVec3::from_array(*point);
        let [a, b, c] = self.corners;
        let (_, nearest) = closest_on_triangle(q, a, b, c);
        nearest.distance_squared(q)
    }
}

/// The point of triangle `abc` nearest to `q`: its barycentric coordinates (summing to
/// 1, each in [0, 1]) and position. Region tests as in Ericson, *Real-Time Collision
/// Detection* §5.1.5; a triangle of zero area falls back to its three sides.
pub fn closest_on_triangle(q: DVec3, a: DVec3, b: DVec3, c: DVec3) -> ([f64; 3], DVec3) {
    let (ab, ac, aq) = (b - a, c - a, q - a);
    let (d1, d2) = (ab.dot(aq), ac.dot(aq));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ([1.0, 0.0, 0.0], a);
    }
    let bq = q - b;
    let (d3, d4) = (ab.dot(bq), ac.dot(bq));
    if d3 >= 0.0 && d4 <= d3 {
        return ([0.0, 1.0, 0.0], b);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let t = d1 / (d1 - d3);
        return ([1.0 - t, t, 0.0], a + t * ab);
    }
    let cq = q - c;
    let (d5, d6) = (ab.dot(cq), ac.dot(cq));
    if d6 >= 0.0 && d5 <= d6 {
        return ([0.0, 0.0, 1.0], c);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let t = d2 / (d2 - d6);
        return ([1.0 - t, 0.0, t], a + t * ac);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return ([0.0, 1.0 - t, t], b + t * (c - b));
    }
    let denom = va + vb + vc;
    if denom.is_nan() || denom <= 0.0 {
        // Zero area: the nearest of the three sides.
        let side = |p0: DVec3, p1: DVec3| {
            let e = p1 - p0;
            let t = if e.length_squared() > 0.0 {
                ((q - p0).dot(e) / e.length_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (t, p0 + t * e)
        };
        let (t0, p0) = side(a, b);
        let (t1, p1) = side(b, c);
        let (t2, p2) = side(c, a);
        let cands = [
            ([1.0 - t0, t0, 0.0], p0),
            ([0.0, 1.0 - t1, t1], p1),
            ([t2, 0.0, 1.0 - t2], p2),
        ];
        return cands
            .into_iter()
            .min_by(|x, y| x.1.distance_squared(q).total_cmp(&y.1.distance_squared(q)))
            .unwrap_or(([1.0, 0.0, 0.0], a));
    }
    let (v, w) = (vb / denom, vc / denom);
    ([1.0 - v - w, v, w], a + v * ab + w * ac)
}

fn anchor_constraints(mesh: &TriMesh, constraints: &[Constraint]) -> Vec<Anchor> {
    let active: Vec<&Constraint> = constraints.iter().filter(|c| c.weight > 0.0).collect();
    let points: Vec<DVec3> = active.iter().map(|c| c.point).collect();
    locate(mesh, &points)
        .into_iter()
        .zip(active)
        .filter_map(|(at, c)| {
            at.map(|(tri, bary)| Anchor {
                tri,
                bary,
                weight: c.weight,
                target: c.point,
            })
        })
        .collect()
}

/// The nearest point of the mesh to each of `points`: its triangle's vertices and its
/// barycentric coordinates there (`None` only for a mesh without triangles).
pub(super) fn locate(mesh: &TriMesh, points: &[DVec3]) -> Vec<Option<([usize; 3], [f64; 3])>> {
    if points.is_empty() || mesh.triangles.is_empty() {
        return vec![None; points.len()];
    }
    let objects: Vec<TriangleObject> = mesh
        .triangles
        .iter()
        .enumerate()
        .map(|(index, t)| TriangleObject {
            index,
            corners: t.map(|v| mesh.points[v]),
        })
        .collect();
    let tree = RTree::bulk_load(objects);
    points
        .iter()
        .map(|p| {
            let q = p.to_array();
            // `nearest_neighbor` may miss in rare rounding cases; the iterator does not.
            let t = tree
                .nearest_neighbor(&q)
                .or_else(|| tree.nearest_neighbor_iter(&q).next())?;
            let [a, b, c] = t.corners;
            let (bary, _) = closest_on_triangle(*p, a, b, c);
            Some((mesh.triangles[t.index], bary))
        })
        .collect()
}

/// With a zero data weight, every connected part needs a fixed vertex or an anchor.
pub(super) fn check_held(
    adj: &super::Adjacency,
    fixed: &[bool],
    anchors: &[Anchor],
) -> Result<(), SurfaceError> {
    let n = fixed.len();
    let mut held = fixed.to_vec();
    for a in anchors {
        for k in 0..3 {
            if a.bary[k] > 0.0 {
                held[a.tri[k]] = true;
            }
        }
    }
    let mut seen = vec![false; n];
    let mut stack = Vec::new();
    for start in 0..n {
        if seen[start] {
            continue;
        }
        seen[start] = true;
        stack.push(start);
        let (mut size, mut ok) = (0usize, false);
        while let Some(v) = stack.pop() {
            size += 1;
            ok |= held[v];
            for &u in adj.of(v) {
                if !seen[u] {
                    seen[u] = true;
                    stack.push(u);
                }
            }
        }
        if !ok {
            return Err(SurfaceError::Unconstrained {
                vertex: start,
                size,
            });
        }
    }
    Ok(())
}

/// The umbrella's neighbours of each vertex (`rows`: mesh neighbours inside, boundary
/// neighbours on the boundary) and its transpose (`cols`: the vertices whose umbrella
/// uses a vertex).
pub(super) struct Stencil {
    pub(super) rows: super::Adjacency,
    pub(super) cols: super::Adjacency,
}

impl Stencil {
    pub(super) fn new(mesh: &TriMesh, adj: &super::Adjacency) -> Stencil {
        let n = mesh.points.len();
        let mut along: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (a, b) in mesh.boundary_edges() {
            along[a].push(b);
            along[b].push(a);
        }
        let mut rows = super::Adjacency {
            offsets: vec![0],
            neighbours: Vec::with_capacity(adj.neighbours.len()),
        };
        for v in 0..n {
            if along[v].is_empty() {
                rows.neighbours.extend_from_slice(adj.of(v));
            } else {
                along[v].sort_unstable();
                rows.neighbours.extend_from_slice(&along[v]);
            }
            rows.offsets.push(rows.neighbours.len());
        }
        let mut offsets = vec![0usize; n + 1];
        for &u in &rows.neighbours {
            offsets[u + 1] += 1;
        }
        for v in 0..n {
            offsets[v + 1] += offsets[v];
        }
        let mut fill = offsets.clone();
        let mut neighbours = vec![0usize; rows.neighbours.len()];
        for v in 0..n {
            for &u in rows.of(v) {
                neighbours[fill[u]] = v;
                fill[u] += 1;
            }
        }
        Stencil {
            rows,
            cols: super::Adjacency {
                offsets,
                neighbours,
            },
        }
    }
}

/// A sparse accumulator: a dense column and the rows it touched.
struct Spa {
    acc: Vec<f64>,
    mark: Vec<bool>,
    touched: Vec<usize>,
}

impl Spa {
    fn add(&mut self, j: usize, val: f64) {
        if !self.mark[j] {
            self.mark[j] = true;
            self.touched.push(j);
        }
        self.acc[j] += val;
    }
}

/// The free-vertex system matrix, symmetric, both triangles stored, in compressed
/// sparse columns with sorted row indices.
pub(super) struct System {
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
    diag: Vec<f64>,
}

impl System {
    pub(super) fn assemble(
        mesh: &TriMesh,
        st: &Stencil,
        anchors: &[Anchor],
        data_weight: f64,
        free: &[usize],
        free_id: &[usize],
    ) -> System {
        let n = mesh.points.len();
        // Anchors touching each vertex, CSR.
        let mut a_ptr = vec![0usize; n + 1];
        for a in anchors {
            for &v in &a.tri {
                a_ptr[v + 1] += 1;
            }
        }
        for v in 0..n {
            a_ptr[v + 1] += a_ptr[v];
        }
        let mut fill = a_ptr.clone();
        let mut a_idx = vec![(0usize, 0usize); a_ptr[n]];
        for (c, a) in anchors.iter().enumerate() {
            for (k, &v) in a.tri.iter().enumerate() {
                a_idx[fill[v]] = (c, k);
                fill[v] += 1;
            }
        }

        // Column i of LᵀL = Σ_v L[v,i] L[v,:], over the rows v in {i} ∪ cols(i).
        let mut spa = Spa {
            acc: vec![0.0; n],
            mark: vec![false; n],
            touched: Vec::new(),
        };
        let mut col_ptr = Vec::with_capacity(free.len() + 1);
        col_ptr.push(0);
        let mut row_idx = Vec::new();
        let mut values = Vec::new();
        let mut diag = Vec::with_capacity(free.len());
        let mut column: Vec<(usize, f64)> = Vec::new();
        for &i in free {
            spa.add(i, data_weight);
            let row_v = |v: usize| -> Option<f64> {
                let deg = st.rows.degree(v);
                (deg > 0).then(|| 1.0 / deg as f64)
            };
            // v = i: L[i,i] = -1 (when i has neighbours).
            if let Some(inv) = row_v(i) {
                spa.add(i, 1.0);
                for &u in st.rows.of(i) {
                    spa.add(u, -inv);
                }
            }
            // v with i in its umbrella: L[v,i] = 1/deg(v).
            for &v in st.cols.of(i) {
                if let Some(inv) = row_v(v) {
                    spa.add(v, -inv);
                    for &u in st.rows.of(v) {
                        spa.add(u, inv * inv);
                    }
                }
            }
            for &(c, k) in &a_idx[a_ptr[i]..a_ptr[i + 1]] {
                let a = &anchors[c];
                let wb = a.weight * a.bary[k];
                for l in 0..3 {
                    spa.add(a.tri[l], wb * a.bary[l]);
                }
            }
            column.clear();
            let mut d = 0.0;
            for &j in &spa.touched {
                let val = spa.acc[j];
                spa.acc[j] = 0.0;
                spa.mark[j] = false;
                if j == i {
                    d = val;
                }
                let fj = free_id[j];
                if fj != usize::MAX && val != 0.0 {
                    column.push((fj, val));
                }
            }
            spa.touched.clear();
            column.sort_unstable_by_key(|e| e.0);
            for &(r, val) in &column {
                row_idx.push(r);
                values.push(val);
            }
            col_ptr.push(row_idx.len());
            diag.push(d);
        }
        System {
            col_ptr,
            row_idx,
            values,
            diag,
        }
    }

    /// `r_f = (−LᵀL p + Σ_c w_c β_c (q_c − β_cᵀ p))_f`, the three coordinates.
    fn rhs(
        &self,
        mesh: &TriMesh,
        st: &Stencil,
        anchors: &[Anchor],
        free: &[usize],
    ) -> Vec<[f64; 3]> {
        let n = mesh.points.len();
        let p = &mesh.points;
        // Umbrella of the input, as sums of differences (no cancellation at UTM sizes).
        let lp: Vec<DVec3> = (0..n)
            .map(|v| {
                let nb = st.rows.of(v);
                if nb.is_empty() {
                    DVec3::ZERO
                } else {
                    nb.iter().map(|&u| p[u] - p[v]).sum::<DVec3>() / nb.len() as f64
                }
            })
            .collect();
        let mut full = vec![DVec3::ZERO; n];
        for v in 0..n {
            // −Lᵀ y: (Lᵀ y)_i = −y_i + Σ_{v ∈ cols(i)} y_v / deg(v).
            if !st.rows.of(v).is_empty() {
                full[v] += lp[v];
            }
            for &u in st.cols.of(v) {
                full[v] -= lp[u] / st.rows.degree(u) as f64;
            }
        }
        for a in anchors {
            let at: DVec3 = (0..3).map(|k| a.bary[k] * p[a.tri[k]]).sum();
            // The residual target − anchor, computed as Σ β_k (q − p_k) to stay small.
            let miss: DVec3 = (0..3).map(|k| a.bary[k] * (a.target - p[a.tri[k]])).sum();
            debug_assert!((a.target - at - miss).length() <= 1e-6 * (1.0 + miss.length()));
            for k in 0..3 {
                full[a.tri[k]] += a.weight * a.bary[k] * miss;
            }
        }
        free.iter().map(|&v| full[v].to_array()).collect()
    }

    pub(super) fn len(&self) -> usize {
        self.diag.len()
    }

    /// `y = A x` for three columns at once.
    fn apply(&self, x: &[[f64; 3]], y: &mut [[f64; 3]]) {
        for (i, yi) in y.iter_mut().enumerate() {
            // Symmetric: row i of A is column i.
            let mut s = [0.0; 3];
            for e in self.col_ptr[i]..self.col_ptr[i + 1] {
                let (j, a) = (self.row_idx[e], self.values[e]);
                let xj = x[j];
                s[0] += a * xj[0];
                s[1] += a * xj[1];
                s[2] += a * xj[2];
            }
            *yi = s;
        }
    }

    /// `max_c |b_c − A x_c| / |b_c|` over the three coordinates (0 where `b_c = 0` and
    /// `x_c = 0`).
    pub(super) fn relative_residual(&self, x: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
        let mut ax = vec![[0.0; 3]; self.len()];
        self.apply(x, &mut ax);
        let (mut rr, mut bb) = ([0.0f64; 3], [0.0f64; 3]);
        for i in 0..self.len() {
            for c in 0..3 {
                rr[c] += (b[i][c] - ax[i][c]).powi(2);
                bb[c] += b[i][c].powi(2);
            }
        }
        (0..3)
            .map(|c| {
                if bb[c] > 0.0 {
                    (rr[c] / bb[c]).sqrt()
                } else {
                    rr[c].sqrt()
                }
            })
            .fold(0.0, f64::max)
    }
}

/// Sparse Cholesky, or `None` when `may_fall_back` and the factor would not fit in
/// [`CHOLESKY_MEMORY_LIMIT`] (or its allocation failed).
pub(super) fn solve_cholesky(
    sys: &System,
    rhs: &[[f64; 3]],
    may_fall_back: bool,
) -> Result<Option<Vec<[f64; 3]>>, SurfaceError> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, SymmetricOrdering};
    use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
    use faer::{Conj, Mat, Par, Side};

    let fail = |message: String| SurfaceError::Factorisation { message };
    let m = sys.len();
    let symbolic = SymbolicSparseColMatRef::new_checked(m, m, &sys.col_ptr, None, &sys.row_idx);
    let a = SparseColMatRef::new(symbolic, &sys.values);
    let sym = factorize_symbolic_cholesky(
        symbolic,
        Side::Lower,
        SymmetricOrdering::Amd,
        Default::default(),
    )
    .map_err(|e| fail(format!("symbolic analysis: {e:?}")))?;
    let len = sym.len_val();
    if may_fall_back && len.saturating_mul(8) > CHOLESKY_MEMORY_LIMIT {
        return Ok(None);
    }
    let mut l_values = Vec::new();
    if l_values.try_reserve_exact(len).is_err() {
        if may_fall_back {
            return Ok(None);
        }
        return Err(fail(format!(
            "out of memory for a factor of {len} values ({} MiB)",
            (len * 8) >> 20
        )));
    }
    l_values.resize(len, 0.0f64);
    let par = Par::Seq;
    let mut mem = MemBuffer::new(sym.factorize_numeric_llt_scratch::<f64>(par, Default::default()));
    let llt = sym
        .factorize_numeric_llt::<f64>(
            &mut l_values,
            a,
            Side::Lower,
            Default::default(),
            par,
            MemStack::new(&mut mem),
            Default::default(),
        )
        .map_err(|e| fail(format!("{e:?} (the system is not positive definite)")))?;
    let mut x = Mat::<f64>::from_fn(m, 3, |i, c| rhs[i][c]);
    let mut mem = MemBuffer::new(sym.solve_in_place_scratch::<f64>(3, par));
    llt.solve_in_place_with_conj(Conj::No, x.as_mut(), par, MemStack::new(&mut mem));
    Ok(Some(
        (0..m).map(|i| [x[(i, 0)], x[(i, 1)], x[(i, 2)]]).collect(),
    ))
}

/// Jacobi-preconditioned conjugate gradients, the three coordinates side by side.
pub(super) fn solve_cg(
    sys: &System,
    b: &[[f64; 3]],
    opts: &DsiOptions,
    report: &mut DsiReport,
) -> Result<Vec<[f64; 3]>, SurfaceError> {
    let m = sys.len();
    let inv_d: Vec<f64> = sys
        .diag
        .iter()
        .map(|&d| if d > 0.0 { 1.0 / d } else { 1.0 })
        .collect();
    let mut x = vec![[0.0f64; 3]; m];
    let mut r = b.to_vec();
    let mut z: Vec<[f64; 3]> = (0..m)
        .map(|i| [r[i][0] * inv_d[i], r[i][1] * inv_d[i], r[i][2] * inv_d[i]])
        .collect();
    let mut p = z.clone();
    let mut q = vec![[0.0f64; 3]; m];
    let dot = |u: &[[f64; 3]], v: &[[f64; 3]]| {
        let mut s = [0.0f64; 3];
        for (a, b) in u.iter().zip(v) {
            for c in 0..3 {
                s[c] += a[c] * b[c];
            }
        }
        s
    };
    let bnorm = dot(b, b).map(f64::sqrt);
    let mut rz = dot(&r, &z);
    let mut rnorm = bnorm;
    let done = |rnorm: &[f64; 3]| (0..3).all(|c| rnorm[c] <= opts.tolerance * bnorm[c]);
    let mut it = 0;
    while !done(&rnorm) {
        if it >= opts.max_iterations {
            let residual = (0..3)
                .map(|c| rnorm[c] / bnorm[c].max(f64::MIN_POSITIVE))
                .fold(0.0, f64::max);
            return Err(SurfaceError::NotConverged {
                iterations: it,
                residual,
                tolerance: opts.tolerance,
            });
        }
        it += 1;
        sys.apply(&p, &mut q);
        let pq = dot(&p, &q);
        let mut alpha = [0.0; 3];
        for c in 0..3 {
            // A converged coordinate stops moving.
            if rnorm[c] > opts.tolerance * bnorm[c] && pq[c] > 0.0 {
                alpha[c] = rz[c] / pq[c];
            }
        }
        for i in 0..m {
            for c in 0..3 {
                x[i][c] += alpha[c] * p[i][c];
                r[i][c] -= alpha[c] * q[i][c];
                z[i][c] = r[i][c] * inv_d[i];
            }
        }
        let rz_new = dot(&r, &z);
        let mut beta = [0.0; 3];
        for c in 0..3 {
            if rz[c] > 0.0 {
                beta[c] = rz_new[c] / rz[c];
            }
        }
        for i in 0..m {
            for c in 0..3 {
                p[i][c] = z[i][c] + beta[c] * p[i][c];
            }
        }
        rz = rz_new;
        rnorm = dot(&r, &r).map(f64::sqrt);
    }
    report.iterations = it;
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demo::SplitMix64;

    /// A `nx` x `ny` grid of spacing `h` from `origin`, z from `f`, with the cell
    /// diagonals chosen at random when `rng` is given (an irregular triangulation).
    fn grid(
        nx: usize,
        ny: usize,
        h: f64,
        origin: DVec3,
        f: impl Fn(f64, f64) -> f64,
        mut rng: Option<&mut SplitMix64>,
    ) -> TriMesh {
        let mut points = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                let (x, y) = (i as f64 * h, j as f64 * h);
                points.push(origin + DVec3::new(x, y, f(x, y)));
            }
        }
        let mut triangles = Vec::new();
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                let v = j * nx + i;
                let flip = rng.as_mut().is_some_and(|r| r.uniform() < 0.5);
                if flip {
                    triangles.push([v, v + 1, v + nx]);
                    triangles.push([v + 1, v + nx + 1, v + nx]);
                } else {
                    triangles.push([v, v + 1, v + nx + 1]);
                    triangles.push([v, v + nx + 1, v + nx]);
                }
            }
        }
        TriMesh::new(points, triangles).unwrap()
    }

    fn rms(values: impl Iterator<Item = f64>) -> f64 {
        let (mut s, mut n) = (0.0, 0usize);
        for v in values {
            s += v * v;
            n += 1;
        }
        (s / n as f64).sqrt()
    }

    #[test]
    fn dsi_all_fixed_returns_input_exactly() {
        let mut rng = SplitMix64::new(7);
        let mut mesh = grid(8, 6, 3.0, DVec3::ZERO, |x, y| x * y * 0.1, None);
        for p in &mut mesh.points {
            p.z += rng.normal();
        }
        let all: Vec<usize> = (0..mesh.points.len()).collect();
        for solver in [Solver::Auto, Solver::Cholesky, Solver::ConjugateGradient] {
            let opts = DsiOptions::default()
                .with_fixed(Fixed::None)
                .with_fixed_vertices(all.clone())
                .with_solver(solver)
                .with_constraints(vec![Constraint::new(DVec3::new(5.0, 5.0, 100.0), 10.0)]);
            let (out, rep) = dsi(&mesh, &opts).unwrap();
            assert_eq!(out, mesh, "solver {solver:?}");
            assert_eq!(rep.fixed, mesh.points.len());
        }
    }

    #[test]
    fn dsi_keeps_a_tilted_plane_planar_at_utm_coordinates() {
        // z = 800 + 0.3 (x − x0) − 0.2 (y − y0): normal ∝ (−0.3, 0.2, 1).
        let origin = DVec3::new(500_000.0, 7_000_000.0, 800.0);
        let plane = |x: f64, y: f64| 0.3 * x - 0.2 * y;
        let normal = DVec3::new(-0.3, 0.2, 1.0).normalize();
        let mut rng = SplitMix64::new(42);
        let mut mesh = grid(30, 25, 10.0, origin, plane, Some(&mut rng));
        // Irregular: jitter every vertex within its cell, staying on the plane.
        for p in &mut mesh.points {
            let (dx, dy) = (rng.range(-3.0, 3.0), rng.range(-3.0, 3.0));
            let (x, y) = (p.x - origin.x + dx, p.y - origin.y + dy);
            *p = origin + DVec3::new(x, y, plane(x, y));
        }
        let constraints: Vec<Constraint> = (0..40)
            .map(|_| {
                let (x, y) = (rng.range(0.0, 290.0), rng.range(0.0, 240.0));
                Constraint::new(origin + DVec3::new(x, y, plane(x, y)), rng.range(0.1, 5.0))
            })
            .collect();
        let dist = |p: DVec3| (p - origin).dot(normal).abs();
        let before = mesh.points.iter().map(|&p| dist(p)).fold(0.0, f64::max);
        assert!(before < 1e-9, "input off its plane by {before:e}");
        for fixed in [Fixed::Border, Fixed::None] {
            for solver in [Solver::Cholesky, Solver::ConjugateGradient] {
                for w in [DEFAULT_DATA_WEIGHT, 0.0] {
                    let opts = DsiOptions::default()
                        .with_fixed(fixed)
                        .with_data_weight(w)
                        .with_solver(solver)
                        .with_constraints(constraints.clone());
                    let Ok((out, rep)) = dsi(&mesh, &opts) else {
                        // Only CG on the data-weight-0 bi-Laplacian may legitimately give up.
                        assert!(solver == Solver::ConjugateGradient && w == 0.0);
                        continue;
                    };
                    let worst = out.points.iter().map(|&p| dist(p)).fold(0.0, f64::max);
                    let moved = out
                        .points
                        .iter()
                        .zip(&mesh.points)
                        .map(|(a, b)| a.distance(*b))
                        .fold(0.0, f64::max);
                    assert!(
                        worst <= 1e-9,
                        "{fixed:?} {solver:?} w={w}: a vertex is {worst:e} m off the plane \
                         (moved up to {moved} m; {rep:?})"
                    );
                    assert!(moved > 0.1, "{fixed:?} {solver:?} w={w}: nothing moved");
                }
            }
        }
    }

    /// z = 50 sin(kx) cos(ky), 40 vertices per wavelength, 60 x 60 vertices at 10 m,
    /// and a copy with 3 m of Gaussian noise on z.
    fn wavy() -> (TriMesh, TriMesh, impl Fn(f64, f64) -> f64) {
        wavy_with(40.0)
    }

    fn wavy_with(wavelength_vertices: f64) -> (TriMesh, TriMesh, impl Fn(f64, f64) -> f64) {
        let k = std::f64::consts::TAU / (10.0 * wavelength_vertices);
        let f = move |x: f64, y: f64| 50.0 * (k * x).sin() * (k * y).cos();
        let truth = grid(60, 60, 10.0, DVec3::ZERO, f, None);
        let mut noisy = truth.clone();
        let mut rng = SplitMix64::new(2026);
        for p in &mut noisy.points {
            p.z += 3.0 * rng.normal();
        }
        (truth, noisy, f)
    }

    #[test]
    fn dsi_removes_noise_keeps_shape() {
        // (wavelength in vertices, least noise cut, most relief lost) at the default
        // weight; measured 3.51x / 0.55 % and 2.33x / 2.9 % (see the module docs).
        for (wl, min_cut, max_loss) in [(40.0, 3.0, 0.01), (24.0, 2.0, 0.04)] {
            let (truth, noisy, f) = wavy_with(wl);
            let border = truth.boundary_mask();
            // The border is held as given, noise included: judge the free vertices.
            let err = |m: &TriMesh| {
                rms(m
                    .points
                    .iter()
                    .zip(&border)
                    .filter(|(_, &b)| !b)
                    .map(|(p, _)| p.z - f(p.x, p.y)))
            };
            let relief = |m: &TriMesh| {
                let mean = m.points.iter().map(|p| p.z).sum::<f64>() / m.points.len() as f64;
                rms(m.points.iter().map(|p| p.z - mean))
            };
            let (out, rep) = dsi(&noisy, &DsiOptions::default()).unwrap();
            let (e0, e1) = (err(&noisy), err(&out));
            let ratio = relief(&out) / relief(&truth);
            let what = format!(
                "wavelength {wl} vertices: rms error {e0:.3} -> {e1:.3} m ({:.2}x), relief ratio {ratio:.4}; {rep:?}",
                e0 / e1
            );
            assert!(
                e0 / e1 >= min_cut,
                "{what}: wanted a cut of at least {min_cut}x"
            );
            assert!(
                1.0 - ratio <= max_loss && ratio <= 1.0 + max_loss,
                "{what}: wanted relief within {max_loss}"
            );
            // On this symmetric grid every umbrella is centred in xy: only z may move.
            let drift = out
                .points
                .iter()
                .zip(&noisy.points)
                .map(|(a, b)| a.truncate().distance(b.truncate()))
                .fold(0.0, f64::max);
            assert!(drift < 1e-6, "{what}: a vertex slid {drift} m sideways");
        }
    }

    #[test]
    fn dsi_cg_agrees_with_cholesky() {
        let (_, noisy, _) = wavy();
        let cons = vec![
            Constraint::new(DVec3::new(123.0, 321.0, 80.0), 2.0),
            Constraint::new(DVec3::new(400.0, 77.0, -60.0), 0.5),
        ];
        let tol = 1e-10;
        for (fixed, w) in [(Fixed::Border, DEFAULT_DATA_WEIGHT), (Fixed::None, 0.5)] {
            let base = DsiOptions::default()
                .with_fixed(fixed)
                .with_data_weight(w)
                .with_constraints(cons.clone())
                .with_tolerance(tol);
            let (a, ra) = dsi(&noisy, &base.clone().with_solver(Solver::Cholesky)).unwrap();
            let (b, rb) = dsi(&noisy, &base.with_solver(Solver::ConjugateGradient)).unwrap();
            assert_eq!(
                (ra.solver, rb.solver),
                (Solver::Cholesky, Solver::ConjugateGradient)
            );
            assert!(ra.residual < 1e-12, "cholesky residual {}", ra.residual);
            assert!(rb.residual <= tol, "cg residual {} > {tol}", rb.residual);
            assert!(rb.iterations > 0 && rb.iterations < 500, "{rb:?}");
            // |Δd| <= κ · tol · |d|, κ <= (λmax + w) / w with λmax(LᵀL) <= |L|₁|L|∞ <= 4·2
            // plus the constraint weights.
            let kappa = (8.0 + 2.5 + w) / w;
            let (mut diff, mut disp) = (0.0f64, 0.0f64);
            for ((p, q), o) in a.points.iter().zip(&b.points).zip(&noisy.points) {
                diff += p.distance_squared(*q);
                disp += p.distance_squared(*o);
            }
            let (diff, disp) = (diff.sqrt(), disp.sqrt());
            assert!(
                diff <= kappa * tol * disp,
                "{fixed:?} w={w}: |cg - cholesky| = {diff:e}, bound {:e} ({ra:?} {rb:?})",
                kappa * tol * disp
            );
        }
    }

    #[test]
    fn dsi_constraint_pulls_nearest_point() {
        // A flat 11 x 11 plate, fixed border; one heavy constraint 10 m above (52, 47).
        let plate = grid(11, 11, 10.0, DVec3::ZERO, |_, _| 0.0, None);
        let target = DVec3::new(52.0, 47.0, 10.0);
        let opts = DsiOptions::default().with_constraints(vec![Constraint::new(target, 1e4)]);
        let (out, rep) = dsi(&plate, &opts).unwrap();
        // 1e4 / 0.1 is past AUTO_CG_WEIGHT_RATIO: the direct solver runs.
        assert_eq!(rep.solver, Solver::Cholesky, "{rep:?}");
        // The anchor (barycentric in the triangle under the target) ends near the target.
        let objects = TriangleObject {
            index: 0,
            corners: [
                DVec3::new(50.0, 40.0, 0.0),
                DVec3::new(60.0, 50.0, 0.0),
                DVec3::new(50.0, 50.0, 0.0),
            ],
        };
        let (bary, at) = closest_on_triangle(
            target,
            objects.corners[0],
            objects.corners[1],
            objects.corners[2],
        );
        assert!((at - DVec3::new(52.0, 47.0, 0.0)).length() < 1e-12, "{at}");
        let (a, b, c) = (4 * 11 + 5, 5 * 11 + 6, 5 * 11 + 5);
        let moved = bary[0] * out.points[a] + bary[1] * out.points[b] + bary[2] * out.points[c];
        assert!(
            (moved.z - 10.0).abs() < 0.05,
            "anchor at {moved}, target {target}"
        );
        // and the surface around it rises smoothly, the border stays.
        assert!(out.points[5 * 11 + 5].z > 5.0);
        assert_eq!(out.points[0], plate.points[0]);
    }

    #[test]
    fn closest_on_triangle_matches_brute_force() {
        let mut rng = SplitMix64::new(99);
        for case in 0..200 {
            let mut r = || {
                DVec3::new(
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                )
            };
            let (a, b, c, q) = (r(), r(), r(), 2.0 * r());
            let (bary, at) = closest_on_triangle(q, a, b, c);
            let sum = bary.iter().sum::<f64>();
            assert!(
                (sum - 1.0).abs() < 1e-12
                    && bary.iter().all(|&t| (-1e-12..=1.0 + 1e-12).contains(&t))
            );
            assert!((bary[0] * a + bary[1] * b + bary[2] * c - at).length() < 1e-12);
            let d = at.distance(q);
            let mut best = f64::INFINITY;
            let m = 200;
            for i in 0..=m {
                for j in 0..=m - i {
                    let (u, v) = (i as f64 / m as f64, j as f64 / m as f64);
                    best = best.min((a + u * (b - a) + v * (c - a)).distance(q));
                }
            }
            // Never worse than any sampled point; the sampling step bounds the gap.
            assert!(d <= best + 1e-12, "case {case}: {d} > brute {best}");
            assert!(d >= best - 0.03, "case {case}: {d} << brute {best}");
        }
    }

    #[test]
    fn dsi_errors_are_named() {
        let (_, mesh, _) = wavy();
        let run = |o: DsiOptions| dsi(&mesh, &o).unwrap_err();
        let e = run(DsiOptions::default().with_data_weight(f64::NAN));
        assert!(
            matches!(&e, SurfaceError::InvalidWeight { what, .. } if what == "data_weight"),
            "{e}"
        );
        let e = run(DsiOptions::default().with_data_weight(-1.0));
        assert!(
            e.to_string().contains("data_weight") && e.to_string().contains("-1"),
            "{e}"
        );
        let e = run(DsiOptions::default().with_constraints(vec![
            Constraint::new(DVec3::ZERO, 1.0),
            Constraint::new(DVec3::ZERO, -2.0),
        ]));
        assert!(
            e.to_string().contains("constraint 1") && e.to_string().contains("-2"),
            "{e}"
        );
        let e = run(DsiOptions::default()
            .with_constraints(vec![Constraint::new(DVec3::new(0.0, f64::NAN, 0.0), 1.0)]));
        assert!(
            matches!(e, SurfaceError::NonFiniteConstraint { constraint: 0, .. }),
            "{e}"
        );
        let e = run(DsiOptions::default().with_fixed_vertices(vec![3, 3600]));
        assert_eq!(
            e,
            SurfaceError::FixedOutOfRange {
                index: 3600,
                vertices: 3600
            }
        );
        let e = run(DsiOptions::default().with_tolerance(0.0));
        assert!(matches!(e, SurfaceError::InvalidTolerance { .. }), "{e}");
        let e = run(DsiOptions::default()
            .with_fixed(Fixed::None)
            .with_data_weight(0.0));
        assert_eq!(
            e,
            SurfaceError::Unconstrained {
                vertex: 0,
                size: 3600
            }
        );
        assert!(e.to_string().contains("singular"), "{e}");
        for solver in [Solver::Cholesky, Solver::ConjugateGradient] {
            let e = run(DsiOptions::default()
                .with_fixed(Fixed::None)
                .with_data_weight(0.0)
                .with_solver(solver));
            assert!(
                matches!(e, SurfaceError::Unconstrained { .. }),
                "{solver:?}: {e}"
            );
        }
        let e = run(DsiOptions::default()
            .with_solver(Solver::ConjugateGradient)
            .with_max_iterations(2));
        assert!(
            matches!(e, SurfaceError::NotConverged { iterations: 2, .. }),
            "{e}"
        );
        // A second, unheld piece is found too: a lone triangle away from the fixed grid.
        let mut two = mesh.clone();
        let base = two.points.len();
        two.points.extend([
            DVec3::new(1e3, 0.0, 0.0),
            DVec3::new(1e3 + 1.0, 0.0, 0.0),
            DVec3::new(1e3, 1.0, 0.0),
        ]);
        two.triangles.push([base, base + 1, base + 2]);
        let opts = DsiOptions::default()
            .with_fixed(Fixed::None)
            .with_data_weight(0.0)
            .with_fixed_vertices(vec![0]);
        let e = dsi(&two, &opts).unwrap_err();
        assert_eq!(
            e,
            SurfaceError::Unconstrained {
                vertex: base,
                size: 3
            }
        );
        // Constraints without triangles.
        let bare = TriMesh::new(vec![DVec3::ZERO], vec![]).unwrap();
        let e = dsi(
            &bare,
            &DsiOptions::default().with_constraints(vec![Constraint::new(DVec3::ZERO, 1.0)]),
        )
        .unwrap_err();
        assert!(
            matches!(e, SurfaceError::NoTriangles { constraints: 1 }),
            "{e}"
        );
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]
        /// On random small grids with random fixed vertices, weights and a constraint:
        /// the counts and triangles are kept, fixed vertices keep their positions bit
        /// for bit, and smoothing commutes with a rigid motion (a turn about z and a
        /// shift to UTM-sized coordinates): the functional knows no frame.
        #[test]
        fn dsi_fixed_exact_and_rigid_motion_equivariant(
            nx in 3usize..8,
            ny in 3usize..8,
            heights in proptest::collection::vec(-5.0f64..5.0, 64),
            fixed_bits in proptest::collection::vec(proptest::bool::weighted(0.2), 64),
            w in 0.01f64..2.0,
            border in proptest::bool::ANY,
            angle in 0.0f64..std::f64::consts::TAU,
            cw in 0.0f64..10.0,
        ) {
            let mut mesh = grid(nx, ny, 7.0, DVec3::ZERO, |_, _| 0.0, None);
            for (v, p) in mesh.points.iter_mut().enumerate() {
                p.z = heights[v];
            }
            let fixed_vertices: Vec<usize> = (0..nx * ny).filter(|&v| fixed_bits[v]).collect();
            let target = DVec3::new(10.0, 8.0, 12.0);
            let opts = DsiOptions::default()
                .with_data_weight(w)
                .with_fixed(if border { Fixed::Border } else { Fixed::None })
                .with_fixed_vertices(fixed_vertices.clone())
                .with_constraints(vec![Constraint::new(target, cw)])
                .with_solver(Solver::Cholesky);
            let (out, _) = dsi(&mesh, &opts).unwrap();
            proptest::prop_assert_eq!(&out.triangles, &mesh.triangles);
            proptest::prop_assert_eq!(out.points.len(), mesh.points.len());
            for &v in &fixed_vertices {
                proptest::prop_assert_eq!(out.points[v], mesh.points[v]);
            }
            let (c, sn) = (angle.cos(), angle.sin());
            let shift = DVec3::new(500_000.0, 7_000_000.0, 900.0);
            let motion = |p: DVec3| DVec3::new(c * p.x - sn * p.y, sn * p.x + c * p.y, p.z) + shift;
            let moved = TriMesh::new(mesh.points.iter().map(|&p| motion(p)).collect(), mesh.triangles.clone()).unwrap();
            let opts_moved = opts.clone().with_constraints(vec![Constraint::new(motion(target), cw)]);
            let (out_moved, _) = dsi(&moved, &opts_moved).unwrap();
            for (v, (a, b)) in out_moved.points.iter().zip(&out.points).enumerate() {
                let gap = (*a - motion(*b)).length();
                proptest::prop_assert!(gap < 1e-7, "vertex {}: {} vs {} ({} m apart)", v, a, motion(*b), gap);
            }
        }
    }

    #[test]
    fn fixed_and_solver_names_are_kebab_case() {
        let fixed: Vec<Fixed> = serde_json::from_str(r#"["border", "none"]"#).unwrap();
        assert_eq!(fixed, [Fixed::Border, Fixed::None]);
        let solvers: Vec<Solver> =
            serde_json::from_str(r#"["auto", "cholesky", "conjugate-gradient", "cg"]"#).unwrap();
        assert_eq!(
            solvers,
            [
                Solver::Auto,
                Solver::Cholesky,
                Solver::ConjugateGradient,
                Solver::ConjugateGradient
            ]
        );
        assert!(serde_json::from_str::<Fixed>(r#""all""#).is_err());
    }

    #[test]
    fn dsi_auto_falls_back_to_cholesky_when_cg_stalls() {
        let (_, noisy, _) = wavy();
        let opts = DsiOptions::default().with_max_iterations(2);
        let (auto, rep) = dsi(&noisy, &opts).unwrap();
        assert_eq!(
            (rep.solver, rep.iterations),
            (Solver::Cholesky, 0),
            "{rep:?}"
        );
        let (direct, _) = dsi(&noisy, &opts.with_solver(Solver::Cholesky)).unwrap();
        assert_eq!(auto, direct);
        // With data weight 0 Auto goes straight to Cholesky.
        let (_, rep) = dsi(&noisy, &DsiOptions::default().with_data_weight(0.0)).unwrap();
        assert_eq!(rep.solver, Solver::Cholesky, "{rep:?}");
        assert!(rep.residual < 1e-10, "{rep:?}");
    }

    #[test]
    fn dsi_keeps_counts_and_empty_mesh() {
        let empty = TriMesh::new(vec![], vec![]).unwrap();
        let (out, rep) = dsi(&empty, &DsiOptions::default()).unwrap();
        assert_eq!((out.points.len(), rep.vertices, rep.iterations), (0, 0, 0));
        let (_, noisy, _) = wavy();
        let (out, rep) = dsi(&noisy, &DsiOptions::default()).unwrap();
        assert_eq!(out.triangles, noisy.triangles);
        assert_eq!(out.points.len(), noisy.points.len());
        assert_eq!(rep.fixed, 4 * 59);
        assert_eq!(rep.solver, Solver::ConjugateGradient);
    }
}
