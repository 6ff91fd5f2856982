//! Discrete Smooth Interpolation of a scalar property on a fixed [`TriMesh`]: the same
//! umbrella roughness as [`super::dsi`], applied to one value per vertex instead of the
//! coordinates, with scattered control values as soft or hard constraints.
//!
//! # What is minimised
//!
//! The vertices stay where they are; the unknown is a value `φ_v` per vertex. With the
//! affine *trend* `T` of the controls removed (below), the residual `ψ = φ − T`
//! minimises
//!
//! ```text
//! F(ψ) = Σ_v ((L ψ)_v)²  +  w_d Σ_v ψ_v²  +  Σ_c w_c (Σ_k β_ck ψ_{t_ck} − (z_c − T(q_c)))²
//! ```
//!
//! with `L` the umbrella operator of [`super::dsi`] (uniform weights; boundary vertices
//! smoothed along the boundary), `w_d` = [`ScalarDsiOptions::data_weight`] (a pull
//! toward the trend, default 0) and, for each soft control at point `q_c` with value
//! `z_c` and weight `w_c`, the barycentric coordinates `β_c` of the mesh point nearest to
//! `q_c` in its triangle `t_c` (the same exact point–triangle search in an R-tree). A
//! **hard** control sets the value of the vertex nearest to its point (the corner of
//! that triangle with the largest barycentric coordinate), which is then eliminated
//! from the unknowns.
//!
//! # The trend
//!
//! The uniform umbrella is zero on constant fields everywhere, but on a linear field only
//! where a vertex is the centroid of its neighbours: not at a mesh's corners, nor on an
//! irregular triangulation. So that smooth fields are not bent by the mesh, the
//! least-squares affine function of the controls (every control counted once) is
//! removed first and added back after: `T(x) = a + g · (x − o)` in three dimensions
//! when the controls spread in three dimensions (their scaled covariance's determinant
//! above [`SPREAD_3D`], as on a curved surface), else `a + b u(x) + c v(x)` with `u`,
//! `v` coordinates in the mesh's mean plane. Controls sampled from a linear function of
//! position then give `ψ = 0` and the function is reproduced at every vertex (to
//! rounding), whatever the triangulation. With fewer than three controls, collinear
//! ones, or a mesh without a mean plane (its area vectors cancel), the trend is their
//! mean; [`ScalarDsiOptions::trend`] `= false` removes nothing.
//!
//! # Honouring the controls
//!
//! A soft control of weight `w` is a spring against the roughness: the larger `w`, the
//! closer the surface passes to it (as `w → ∞` it is met exactly, but the system's
//! condition grows with `w`). With noisy controls a moderate weight smooths the noise:
//! the result lies closer to the underlying field than the controls themselves.

use glam::DVec3;

use super::dsi::{check_held, locate, solve_cg, solve_cholesky, Anchor, Stencil, System};
use super::{DsiOptions, DsiReport, Solver, SurfaceError, TriMesh};

/// The determinant of the controls' covariance (positions scaled by their RMS distance
/// to their centroid, so the eigenvalues sum to 1) above which they are spread in three
/// dimensions and the trend is affine in x, y, z; below it, in the mesh's mean plane.
/// `1e-4` is a spread across the plane of roughly a twentieth of the spread along it.
pub const SPREAD_3D: f64 = 1e-4;

/// The default weight of a soft control ([`ScalarDsiOptions::control_weight`]).
pub const DEFAULT_CONTROL_WEIGHT: f64 = 1.0;

/// A control value at a point: soft (with a weight) or hard.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScalarControl {
    /// Where the value was measured, metres (located on the mesh's nearest point).
    pub point: DVec3,
    /// The value.
    pub value: f64,
    /// The control's weight; `None` for the options' [`ScalarDsiOptions::control_weight`].
    pub weight: Option<f64>,
    /// A hard control: the nearest vertex takes the value exactly.
    pub hard: bool,
}

impl ScalarControl {
    /// A soft control with the default weight.
    pub fn soft(point: DVec3, value: f64) -> Self {
        ScalarControl {
            point,
            value,
            weight: None,
            hard: false,
        }
    }

    /// A hard control: its nearest vertex takes `value`.
    pub fn hard(point: DVec3, value: f64) -> Self {
        ScalarControl {
            point,
            value,
            weight: None,
            hard: true,
        }
    }

    /// With this weight (soft controls).
    pub fn with_weight(mut self, weight: f64) -> Self {
        self.weight = Some(weight);
        self
    }
}

/// Options of [`dsi_scalar`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct ScalarDsiOptions {
    /// Weight of a soft control that gives none (default [`DEFAULT_CONTROL_WEIGHT`]).
    pub control_weight: f64,
    /// Pull of every vertex toward the trend (default 0: none). Needed (> 0) when a
    /// connected part of the mesh holds no control.
    pub data_weight: f64,
    /// Remove the controls' affine trend before smoothing (default true; see the module
    /// docs).
    pub trend: bool,
    /// The linear solver: [`Solver::Auto`] takes Cholesky with a zero data weight and
    /// conjugate gradients otherwise.
    pub solver: Solver,
    /// Conjugate-gradient tolerance (relative residual, default 1e-12).
    pub tolerance: f64,
    /// Conjugate-gradient iteration limit (default 10 000).
    pub max_iterations: usize,
}

impl Default for ScalarDsiOptions {
    fn default() -> Self {
        ScalarDsiOptions {
            control_weight: DEFAULT_CONTROL_WEIGHT,
            data_weight: 0.0,
            trend: true,
            solver: Solver::Auto,
            tolerance: 1e-12,
            max_iterations: 10_000,
        }
    }
}

impl ScalarDsiOptions {
    /// Weight soft controls without their own weight by `w`.
    pub fn with_control_weight(mut self, w: f64) -> Self {
        self.control_weight = w;
        self
    }

    /// Pull every vertex toward the trend with weight `w`.
    pub fn with_data_weight(mut self, w: f64) -> Self {
        self.data_weight = w;
        self
    }

    /// Remove the controls' affine trend first (or not).
    pub fn with_trend(mut self, trend: bool) -> Self {
        self.trend = trend;
        self
    }

    /// Use this solver.
    pub fn with_solver(mut self, solver: Solver) -> Self {
        self.solver = solver;
        self
    }
}

/// The trend removed before smoothing.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Trend {
    /// None ([`ScalarDsiOptions::trend`] false).
    None,
    /// The controls' mean.
    Constant(f64),
    /// `value + gradient · (x − origin)`, the gradient in the mesh's mean plane.
    Affine {
        /// A point of the plane (the controls' centroid).
        origin: DVec3,
        /// The value at `origin`.
        value: f64,
        /// The gradient, per metre.
        gradient: DVec3,
    },
}

impl Trend {
    /// The trend's value at `x`.
    pub fn at(&self, x: DVec3) -> f64 {
        match *self {
            Trend::None => 0.0,
            Trend::Constant(c) => c,
            Trend::Affine {
                origin,
                value,
                gradient,
            } => value + gradient.dot(x - origin),
        }
    }
}

/// What [`dsi_scalar`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct ScalarDsiReport {
    /// The solver that ran, its iterations and residual (as [`DsiReport`]).
    pub solve: DsiReport,
    /// The trend removed.
    pub trend: Trend,
    /// Number of soft controls.
    pub soft: usize,
    /// Number of hard controls (vertices set).
    pub hard: usize,
    /// The largest distance from a control's point to the mesh, metres.
    pub max_distance: f64,
    /// RMS of (interpolated value at a soft control's mesh point − its value).
    pub rms_misfit: f64,
    /// Largest |interpolated − value| over the soft controls.
    pub max_misfit: f64,
}

/// Interpolate a scalar property over `mesh` from `controls` (see the module docs):
/// one value per vertex, in vertex order.
///
/// # Errors
/// [`SurfaceError::InvalidControl`] for a non-finite value or point, a negative or
/// non-finite weight, or two hard controls with different values at one vertex;
/// [`SurfaceError::InvalidWeight`] for the options' weights;
/// [`SurfaceError::NoTriangles`] for a mesh without triangles;
/// [`SurfaceError::Unconstrained`] when a connected part of the mesh holds no control
/// and the data weight is 0; the solvers' errors.
pub fn dsi_scalar(
    mesh: &TriMesh,
    controls: &[ScalarControl],
    opts: &ScalarDsiOptions,
) -> Result<(Vec<f64>, ScalarDsiReport), SurfaceError> {
    let n = mesh.points.len();
    for (what, w) in [
        ("control_weight", opts.control_weight),
        ("data_weight", opts.data_weight),
    ] {
        if !(w.is_finite() && w >= 0.0) {
            return Err(SurfaceError::InvalidWeight {
                what: what.into(),
                value: w,
            });
        }
    }
    if !(opts.tolerance.is_finite() && opts.tolerance > 0.0) {
        return Err(SurfaceError::InvalidTolerance {
            value: opts.tolerance,
        });
    }
    let invalid = |control: usize, message: String| SurfaceError::InvalidControl {
        control: control + 1,
        message,
    };
    for (c, k) in controls.iter().enumerate() {
        if !k.point.is_finite() {
            return Err(invalid(
                c,
                format!(
                    "point ({}, {}, {}) is not finite",
                    k.point.x, k.point.y, k.point.z
                ),
            ));
        }
        if !k.value.is_finite() {
            return Err(invalid(c, format!("value {} is not finite", k.value)));
        }
        if let Some(w) = k.weight {
            if !(w.is_finite() && w >= 0.0) {
                return Err(invalid(
                    c,
                    format!("weight {w} is invalid (expected a finite number >= 0)"),
                ));
            }
        }
    }
    if mesh.triangles.is_empty() {
        return Err(SurfaceError::NoTriangles {
            constraints: controls.len(),
        });
    }
    let points: Vec<DVec3> = controls.iter().map(|c| c.point).collect();
    let located: Vec<([usize; 3], [f64; 3])> = locate(mesh, &points)
        .into_iter()
        .map(|l| l.ok_or(SurfaceError::NoTriangles { constraints: 0 }))
        .collect::<Result<_, _>>()?;
    let trend = if opts.trend {
        fit_trend(mesh, controls)
    } else {
        Trend::None
    };
    // Residual values: hard ones on their vertices, soft ones as anchors.
    let mut psi0 = vec![0.0; n];
    let mut fixed = vec![false; n];
    let mut hard_value: Vec<Option<(usize, f64)>> = vec![None; n];
    let mut anchors = Vec::new();
    let mut max_distance: f64 = 0.0;
    for (c, (k, (tri, bary))) in controls.iter().zip(&located).enumerate() {
        let on: DVec3 = (0..3).map(|i| bary[i] * mesh.points[tri[i]]).sum();
        max_distance = max_distance.max(on.distance(k.point));
        if k.hard {
            let corner = (0..3)
                .max_by(|&a, &b| bary[a].total_cmp(&bary[b]))
                .unwrap_or(0);
            let v = tri[corner];
            if let Some((other, value)) = hard_value[v] {
                if value != k.value {
                    return Err(invalid(
                        c,
                        format!(
                            "hard value {} falls on vertex {} like hard control {} with the \
                             value {value}",
                            k.value,
                            v + 1,
                            other + 1
                        ),
                    ));
                }
            }
            hard_value[v] = Some((c, k.value));
            fixed[v] = true;
            psi0[v] = k.value - trend.at(mesh.points[v]);
        } else {
            let weight = k.weight.unwrap_or(opts.control_weight);
            if weight > 0.0 {
                anchors.push(Anchor {
                    tri: *tri,
                    bary: *bary,
                    weight,
                    // The residual value, carried in x.
                    target: DVec3::new(k.value - trend.at(k.point), 0.0, 0.0),
                });
            }
        }
    }
    let adj = mesh.adjacency();
    if opts.data_weight == 0.0 {
        check_held(&adj, &fixed, &anchors)?;
    }
    let stencil = Stencil::new(mesh, &adj);
    let mut free_id = vec![usize::MAX; n];
    let mut free = Vec::new();
    for v in 0..n {
        if !fixed[v] {
            free_id[v] = free.len();
            free.push(v);
        }
    }
    let solver = match opts.solver {
        Solver::Auto if opts.data_weight > 0.0 => Solver::ConjugateGradient,
        Solver::Auto => Solver::Cholesky,
        s => s,
    };
    let mut solve = DsiReport {
        solver,
        iterations: 0,
        residual: 0.0,
        vertices: n,
        fixed: fixed.iter().filter(|&&f| f).count(),
    };
    let mut psi = psi0.clone();
    if !free.is_empty() {
        let sys = System::assemble(mesh, &stencil, &anchors, opts.data_weight, &free, &free_id);
        let rhs = scalar_rhs(&stencil, &anchors, &psi0, &free);
        let cg_opts = DsiOptions::default()
            .with_tolerance(opts.tolerance)
            .with_max_iterations(opts.max_iterations);
        let d = match solver {
            Solver::Cholesky => solve_cholesky(&sys, &rhs, false)?.unwrap_or_default(),
            _ => solve_cg(&sys, &rhs, &cg_opts, &mut solve)?,
        };
        solve.residual = sys.relative_residual(&d, &rhs);
        for (k, &v) in free.iter().enumerate() {
            psi[v] += d[k][0];
        }
    }
    let values: Vec<f64> = (0..n).map(|v| trend.at(mesh.points[v]) + psi[v]).collect();
    let misfits: Vec<f64> = controls
        .iter()
        .zip(&located)
        .filter(|(k, _)| !k.hard)
        .map(|(k, (tri, bary))| {
            let at: f64 = (0..3).map(|i| bary[i] * values[tri[i]]).sum();
            at - k.value
        })
        .collect();
    let soft = misfits.len();
    let rms_misfit = if soft > 0 {
        (misfits.iter().map(|m| m * m).sum::<f64>() / soft as f64).sqrt()
    } else {
        0.0
    };
    let max_misfit = misfits.iter().fold(0.0f64, |a, m| a.max(m.abs()));
    Ok((
        values,
        ScalarDsiReport {
            solve,
            trend,
            soft,
            hard: controls.len() - soft,
            max_distance,
            rms_misfit,
            max_misfit,
        },
    ))
}

/// `r_f = (−LᵀL ψ0 + Σ_c w_c β_c (z_c − β_cᵀ ψ0))_f` in the first of three columns.
fn scalar_rhs(st: &Stencil, anchors: &[Anchor], psi0: &[f64], free: &[usize]) -> Vec<[f64; 3]> {
    let n = psi0.len();
    let lp: Vec<f64> = (0..n)
        .map(|v| {
            let nb = st.rows.of(v);
            if nb.is_empty() {
                0.0
            } else {
                nb.iter().map(|&u| psi0[u] - psi0[v]).sum::<f64>() / nb.len() as f64
            }
        })
        .collect();
    let mut full = vec![0.0; n];
    for v in 0..n {
        if !st.rows.of(v).is_empty() {
            full[v] += lp[v];
        }
        for &u in st.cols.of(v) {
            full[v] -= lp[u] / st.rows.degree(u) as f64;
        }
    }
    for a in anchors {
        let at: f64 = (0..3).map(|k| a.bary[k] * psi0[a.tri[k]]).sum();
        let miss = a.target.x - at;
        for k in 0..3 {
            full[a.tri[k]] += a.weight * a.bary[k] * miss;
        }
    }
    free.iter().map(|&v| [full[v], 0.0, 0.0]).collect()
}

/// The controls' least-squares affine trend in the mesh's mean plane, or their mean.
fn fit_trend(mesh: &TriMesh, controls: &[ScalarControl]) -> Trend {
    if controls.is_empty() {
        return Trend::Constant(0.0);
    }
    let m = controls.len() as f64;
    let mean = controls.iter().map(|c| c.value).sum::<f64>() / m;
    let constant = Trend::Constant(mean);
    let area: DVec3 = mesh
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| mesh.points[v]);
            (b - a).cross(c - a)
        })
        .sum();
    let total: f64 = mesh
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| mesh.points[v]);
            (b - a).cross(c - a).length()
        })
        .sum();
    let origin = controls.iter().map(|c| c.point).sum::<DVec3>() / m;
    let radius = (controls
        .iter()
        .map(|c| (c.point - origin).length_squared())
        .sum::<f64>()
        / m)
        .sqrt();
    if controls.len() >= 4 && radius > 0.0 {
        // Controls spread in three dimensions (a curved surface): the affine function of
        // position, when their scaled covariance is far from singular.
        let mut cov = glam::DMat3::ZERO;
        for c in controls {
            let d = (c.point - origin) / radius;
            cov += glam::DMat3::from_cols(d * d.x, d * d.y, d * d.z);
        }
        let cov = cov / m;
        if cov.determinant() > SPREAD_3D {
            let mut ata = glam::DMat4::ZERO;
            let mut atb = glam::DVec4::ZERO;
            for c in controls {
                let d = (c.point - origin) / radius;
                let row = glam::DVec4::new(1.0, d.x, d.y, d.z);
                ata += glam::DMat4::from_cols(row * row.x, row * row.y, row * row.z, row * row.w);
                atb += row * (c.value - mean);
            }
            let ata = ata / m;
            let x = ata.inverse() * (atb / m);
            return Trend::Affine {
                origin,
                value: mean + x.x,
                gradient: DVec3::new(x.y, x.z, x.w) / radius,
            };
        }
    }
    if controls.len() < 3 || area.length() <= 1e-9 * total || area.length().is_nan() {
        return constant;
    }
    let nrm = area.normalize();
    let u = nrm.any_orthonormal_vector();
    let v = nrm.cross(u);
    if radius <= 0.0 || radius.is_nan() {
        return constant;
    }
    // Normal equations in scaled plane coordinates (well conditioned).
    let mut ata = glam::DMat3::ZERO;
    let mut atb = DVec3::ZERO;
    for c in controls {
        let d = (c.point - origin) / radius;
        let row = DVec3::new(1.0, d.dot(u), d.dot(v));
        ata += glam::DMat3::from_cols(row * row.x, row * row.y, row * row.z);
        atb += row * (c.value - mean);
    }
    let ata = ata / m;
    if ata.determinant().abs() < 1e-9 {
        return constant;
    }
    let x = ata.inverse() * (atb / m);
    Trend::Affine {
        origin,
        value: mean + x.x,
        gradient: (u * x.y + v * x.z) / radius,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demo::SplitMix64;

    /// A planar grid of `nx` x `ny` vertices at spacing `h`, tilted in 3D, with random
    /// cell diagonals (an irregular triangulation of uniform vertices).
    fn tilted_grid(nx: usize, ny: usize, h: f64, rng: &mut SplitMix64) -> TriMesh {
        let origin = DVec3::new(650_000.0, 7_400_000.0, 300.0);
        let (eu, ev) = (
            DVec3::new(0.8, 0.6, 0.0),
            DVec3::new(-0.6 * 0.9, 0.8 * 0.9, 0.435_889_894_354_067_4),
        );
        let mut points = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                // Uneven spacing too: jitter inside the plane.
                let (ju, jv) = (rng.uniform() - 0.5, rng.uniform() - 0.5);
                points.push(
                    origin + eu * ((i as f64 + 0.3 * ju) * h) + ev * ((j as f64 + 0.3 * jv) * h),
                );
            }
        }
        let mut tris = Vec::new();
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                let v = j * nx + i;
                if rng.uniform() < 0.5 {
                    tris.push([v, v + 1, v + nx + 1]);
                    tris.push([v, v + nx + 1, v + nx]);
                } else {
                    tris.push([v, v + 1, v + nx]);
                    tris.push([v + 1, v + nx + 1, v + nx]);
                }
            }
        }
        TriMesh::new(points, tris).unwrap()
    }

    fn linear(x: DVec3) -> f64 {
        12.5 + 0.003 * (x.x - 650_000.0) - 0.0071 * (x.y - 7_400_000.0) + 0.01 * (x.z - 300.0)
    }

    #[test]
    fn dsi_scalar_reproduces_a_linear_field_at_every_vertex() {
        let mut rng = SplitMix64::new(42);
        let mesh = tilted_grid(30, 25, 20.0, &mut rng);
        // Controls at random points of random triangles, soft.
        let mut controls = Vec::new();
        for _ in 0..40 {
            let t = mesh.triangles[(rng.uniform() * mesh.triangles.len() as f64) as usize];
            let (a, b) = (rng.uniform(), rng.uniform());
            let (a, b) = if a + b > 1.0 {
                (1.0 - a, 1.0 - b)
            } else {
                (a, b)
            };
            let p =
                mesh.points[t[0]] * (1.0 - a - b) + mesh.points[t[1]] * a + mesh.points[t[2]] * b;
            controls.push(ScalarControl::soft(p, linear(p)));
        }
        for solver in [Solver::Cholesky, Solver::ConjugateGradient] {
            let (values, rep) = dsi_scalar(
                &mesh,
                &controls,
                &ScalarDsiOptions::default().with_solver(solver),
            )
            .unwrap();
            assert!(matches!(rep.trend, Trend::Affine { .. }), "{:?}", rep.trend);
            for (v, (&p, val)) in mesh.points.iter().zip(&values).enumerate() {
                assert!(
                    (val - linear(p)).abs() <= 1e-9,
                    "{solver:?}: vertex {v} at {p}: {val} vs {}",
                    linear(p)
                );
            }
        }
    }

    #[test]
    fn dsi_scalar_reproduces_a_linear_field_on_a_curved_mesh() {
        // A syncline-like trough z = 0.002 x², controls on its vertices.
        let mut rng = SplitMix64::new(9);
        let flat = tilted_grid(20, 20, 15.0, &mut rng);
        let points: Vec<DVec3> = flat
            .points
            .iter()
            .map(|p| DVec3::new(p.x, p.y, 0.002 * (p.x - 650_100.0).powi(2)))
            .collect();
        let mesh = TriMesh::new(points, flat.triangles.clone()).unwrap();
        let controls: Vec<ScalarControl> = (0..mesh.points.len())
            .step_by(23)
            .map(|v| ScalarControl::soft(mesh.points[v], linear(mesh.points[v])))
            .collect();
        let (values, rep) = dsi_scalar(&mesh, &controls, &ScalarDsiOptions::default()).unwrap();
        assert!(matches!(rep.trend, Trend::Affine { .. }), "{:?}", rep.trend);
        for (v, (&p, val)) in mesh.points.iter().zip(&values).enumerate() {
            assert!(
                (val - linear(p)).abs() <= 1e-9,
                "vertex {v} at {p}: {val} vs {}",
                linear(p)
            );
        }
        // Without the trend the umbrella bends the field at the corners.
        let opts = ScalarDsiOptions::default().with_trend(false);
        let (raw, _) = dsi_scalar(&mesh, &controls, &opts).unwrap();
        let worst = mesh
            .points
            .iter()
            .zip(&raw)
            .map(|(&p, v)| (v - linear(p)).abs())
            .fold(0.0, f64::max);
        assert!(worst > 1e-6, "no trend: worst error {worst}");
    }

    #[test]
    fn dsi_scalar_smooths_noisy_controls_toward_the_truth() {
        let mut rng = SplitMix64::new(7);
        let mesh = tilted_grid(40, 40, 25.0, &mut rng);
        let truth = |p: DVec3| {
            let (x, y) = (p.x - 650_000.0, p.y - 7_400_000.0);
            100.0 + 0.02 * x + 15.0 * (x / 300.0).sin() * (y / 400.0).cos()
        };
        let mut controls = Vec::new();
        let mut noise2 = 0.0;
        for _ in 0..400 {
            let v = (rng.uniform() * mesh.points.len() as f64) as usize;
            let p = mesh.points[v];
            // Gaussian noise of sd 3 (Box-Muller).
            let (u1, u2) = (rng.uniform().max(1e-300), rng.uniform());
            let e = 3.0 * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
            noise2 += e * e;
            controls.push(ScalarControl::soft(p, truth(p) + e).with_weight(0.5));
        }
        let rms_controls = (noise2 / controls.len() as f64).sqrt();
        let (values, _) = dsi_scalar(&mesh, &controls, &ScalarDsiOptions::default()).unwrap();
        // Error at the control points and over every vertex.
        let at_controls = (controls
            .iter()
            .map(|c| {
                let v = mesh.points.iter().position(|p| *p == c.point).unwrap();
                (values[v] - truth(c.point)).powi(2)
            })
            .sum::<f64>()
            / controls.len() as f64)
            .sqrt();
        let everywhere = (mesh
            .points
            .iter()
            .zip(&values)
            .map(|(p, v)| (v - truth(*p)).powi(2))
            .sum::<f64>()
            / values.len() as f64)
            .sqrt();
        eprintln!(
            "noisy controls: RMS error of the controls {rms_controls:.3}, of DSI at them \
             {at_controls:.3}, over every vertex {everywhere:.3}"
        );
        assert!(
            at_controls < 0.7 * rms_controls && everywhere < rms_controls,
            "RMS error of the controls {rms_controls:.3}, of DSI at them {at_controls:.3}, \
             over every vertex {everywhere:.3}"
        );
    }

    #[test]
    fn dsi_scalar_hard_controls_are_exact_and_soft_weights_pull() {
        let mut rng = SplitMix64::new(3);
        let mesh = tilted_grid(15, 15, 10.0, &mut rng);
        let field = |p: DVec3| ((p.x - 650_000.0) / 40.0).sin() * 10.0;
        let hard: Vec<ScalarControl> = [0usize, 14, 112, 210, 224]
            .iter()
            .map(|&v| ScalarControl::hard(mesh.points[v], field(mesh.points[v])))
            .collect();
        let (values, rep) = dsi_scalar(&mesh, &hard, &ScalarDsiOptions::default()).unwrap();
        assert_eq!(rep.hard, 5);
        for c in &hard {
            let v = mesh.points.iter().position(|p| *p == c.point).unwrap();
            assert!(
                (values[v] - c.value).abs() <= 1e-12 * (1.0 + c.value.abs()),
                "hard control at vertex {v}: {} vs {}",
                values[v],
                c.value
            );
        }
        // One soft control: the misfit shrinks as its weight grows.
        let p = mesh.points[100];
        let mut last = f64::INFINITY;
        for w in [0.01, 0.1, 1.0, 10.0, 100.0] {
            let mut cs = hard.clone();
            cs.push(ScalarControl::soft(p, 50.0).with_weight(w));
            let (_, rep) = dsi_scalar(&mesh, &cs, &ScalarDsiOptions::default()).unwrap();
            assert!(
                rep.max_misfit < last,
                "weight {w}: misfit {} after {last}",
                rep.max_misfit
            );
            last = rep.max_misfit;
        }
        assert!(last < 1.0, "weight 100 leaves {last}");
    }

    #[test]
    fn dsi_scalar_bad_input_is_an_error() {
        let mut rng = SplitMix64::new(1);
        let mesh = tilted_grid(5, 5, 10.0, &mut rng);
        let p = mesh.points[0];
        let e = dsi_scalar(
            &mesh,
            &[ScalarControl::soft(p, f64::NAN)],
            &Default::default(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("control 1") && e.contains("NaN"), "{e}");
        let two = [ScalarControl::hard(p, 1.0), ScalarControl::hard(p, 2.0)];
        let e = dsi_scalar(&mesh, &two, &Default::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("vertex 1"), "{e}");
        let e = dsi_scalar(&mesh, &[], &Default::default()).unwrap_err();
        assert!(matches!(e, SurfaceError::Unconstrained { .. }), "{e}");
    }
}
