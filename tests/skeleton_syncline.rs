//! The skeleton of a synthetic plunging syncline, measured against the analytic horizon.
//!
//! # The model
//! A cylindrical syncline whose axis trends `T = 20°` and plunges `P = 10°`: with
//! `x'` the horizontal distance across the axis (to the right looking along the trend)
//! and `y'` the horizontal distance along the trend from the map centre `O` (UTM-size
//! coordinates, so precision is exercised too),
//!
//! ```text
//! horizon:     z = z0 - y' tan P + A (1 - cos(k x')),   A = 400 m, 2π/k = 3000 m, z0 = 600 m
//! topography:  z = 1000 m + three gentle hills (30-40 m high, 600-900 m wide)
//! ```
//!
//! The trough line is `x' = 0` (it drops 176 m per km along the trend). At the map
//! centre the trough is 400 m below the ground, so the limbs crop out near the fold's
//! inflection (phase `k x' ≈ 90°`); across the map (`y'` in ±1000 m) the outcrop phase
//! runs from 64° (up-plunge end) to 116° (down-plunge end), and the limbs dip 37-40°
//! there.
//! Each limb's trace is found row by row (every 20 m of `y'`) by bisection of
//! horizon − topography along `x'`, and draped on the analytic topography.
//!
//! Orientations come as a geologist has them: 13 stations per limb (every 8th trace
//! vertex, ~170 m apart), each the analytic way-up normal turned by 2.5° about a random
//! axis perpendicular to it (SplitMix64, seed fixed), interpolated along the trace with the
//! default spherical interpolation; the down-dip directions are their dip vectors, as the
//! ribbon stage uses.
//!
//! # What is measured
//! - *Distance* of every skin vertex to the analytic horizon (exact: the horizon is a
//!   union of lines parallel to the axis; the distance is minimised over `x'`).
//! - *Coverage*: the fraction of the map area between the two limbs' traces (a 25 m
//!   grid of map points between the limbs, all rows) that lies under the skin's map
//!   projection. The slicing planes lie strictly inside the traces' extent along the
//!   axis (20 planes at `k/21` of it), so at most 19/21 = 0.905 of the axis length is
//!   between the first and last rib; the limbs' cuts are joined by straight rib-to-rib
//!   edges, which cut the corners of the curved outcrops a little.
//! - *Way-up*: every triangle must face upward (an upright syncline).
//!
//! # Thresholds (measured numbers in brackets)
//! In a plane normal to the axis the horizon's profile is the cosine
//! `z = zt + A' (1 - cos(k x'))` with `A' = A cos²P = 388 m` (moving within the inclined
//! plane also changes `y'`), and the limbs crop out at phases `θ` from 64° (up-plunge
//! end) to 116° (down-plunge end).
//!
//! **True depth line, noise-free stations** (the rib's own shape error). A rib is two
//! cubic spans, trough to limb, with the end points and the limb's tangent direction
//! exact. A cubic Hermite span interpolating a smooth profile misses it by at most
//! `h⁴ max|f⁗| / 384`, which for the cosine over a span `h = θ / k` is
//! `A' θ⁴ / 384`: 6.2 m at θ = 90° (the map centre), 11.8 m at 106° (reached by the
//! last fifth of the planes), 17.0 m at 116°. Bounds: median 6.2 m, p90 11.8 m, max
//! 17 m [measured: median 1.58 m, p90 3.68 m, max 5.21 m — the spline's free trough
//! tangent and chord-length speed do better than the worst-case bound].
//!
//! **True depth line, stations turned by 2.5°**: the interpolated tangent at a rib's end
//! is off by up to ~3.5° (two stations' errors combined); a tangent error `δ` moves a
//! cubic span by at most `max|t²(1 - t)| L δ = (4/27) L δ`, 10 m for the longest span
//! chord `L ≈ 1120 m` (down-plunge end). Bounds: the noise-free ones plus 10 m: median
//! 16 m, p90 22 m, max 27 m [measured: 2.44 m, 6.90 m, 13.28 m].
//!
//! **Estimated depth line** (an interpretation; noise-free stations, true axis): the
//! depth point is the midpoint of the parabola tangent to both limbs' dips, computed in
//! closed form here (`predicted_depth`); for symmetric limbs it lies above the cosine's
//! trough by `A' (1 - cos θ - θ sin θ / 2)`: 23 m at 64°, 83 m at 90°, 205 m at 116°.
//! The estimated depth points must match that closed form within 1.5 m (the residual
//! of smoothing a gently curved trend and of interpolating between stations)
//! [measured: within 0.9 m].
//!
//! **Estimated depth line and axis, stations turned by 2.5°**: the axis within 1.5° of
//! the truth (26 stations of 2.5° error; each limb's mean normal is uncertain by
//! ~2.5°/√13 = 0.7°, and the pole of the two limbs' great circle by about that over the
//! sine of the angle between the limbs' normals, ~60-100°: ~1°) [measured 0.84°,
//! cylindricity 0.9987]. The depth points within 50 m of the closed form: a ray turned
//! by `δ = 3.5°` moves the apex by `L δ / sin γ` along the other ray (`L ≤ 1000 m`
//! from the surface point, rays meeting at `γ ≥ 60°`): up to 70 m, the depth point half
//! of it, 35 m per limb, ~50 m for two independent limbs; neighbouring planes share
//! stations (planes ~95 m apart, stations ~170 m), so the smoothing over ±3 planes
//! averages only about three stations' errors [measured: 39.7 m worst, at the
//! down-plunge end, across the axis]. The skin is no further from the horizon than its
//! furthest depth point (the ribs' ends are exact; their middles are as far off as the
//! depth point): max below the largest closed-form bias plus 30 m of noise, p90 below
//! the bias, median below half of it (the bias is 195 m here: bounds 97, 195, 225 m)
//! [measured, spline ribs: 34.7, 119.9, 199.4 m; Bézier ribs: 32.9, 119.5, 199.8 m].
//!
//! **Coverage** at least 0.85 in every run: 19/21 = 0.905 of the axis length lies
//! between the first and last planes, less the corners the straight rib-to-rib edges cut
//! off the curved outcrops [measured: 0.870 with the true depth line and axis, 0.889
//! with the estimated axis, whose planes are slightly oblique to the map's rows].
//! Every triangle faces upward in every run [measured: none facing down].
//!
//! The numbers are printed (`cargo test --test skeleton_syncline -- --nocapture`).

mod common;

use common::syncline::{measure, Stats, SynclineModel};
use georibbon::curve::polyline_arc_lengths;
use georibbon::demo::SplitMix64;
use georibbon::orient::{interpolate_along, AlongOptions, Orientation, OrientedSample};
use georibbon::skeleton::{
    build_skeleton, Axis, AxisChoice, RibKind, Skeleton, SkeletonIssue, SkeletonOptions,
    SkeletonTrace,
};
use glam::DVec3;

const TREND: f64 = 20.0;
const PLUNGE: f64 = 10.0;
const AMP: f64 = 400.0;
const WAVELENGTH: f64 = 3000.0;
const Z0: f64 = 600.0;
const NOISE_DEG: f64 = 2.5;

struct Model {
    origin: DVec3,
    /// Axis direction (plunging).
    axis: DVec3,
    /// Horizontal, along the trend.
    along: DVec3,
    /// Horizontal, across (to the right looking along the trend).
    across: DVec3,
}

impl SynclineModel for Model {
    fn distance(&self, p: DVec3) -> f64 {
        Model::distance(self, p)
    }
    fn outcrop(&self, s: f64, a: f64, b: f64) -> f64 {
        Model::outcrop(self, s, a, b)
    }
    fn map(&self, xp: f64, s: f64) -> DVec3 {
        Model::map(self, xp, s)
    }
}

impl Model {
    fn new() -> Self {
        let (st, ct) = TREND.to_radians().sin_cos();
        let (sp, cp) = PLUNGE.to_radians().sin_cos();
        Self {
            origin: DVec3::new(500_000.0, 4_100_000.0, 0.0),
            axis: DVec3::new(st * cp, ct * cp, -sp),
            along: DVec3::new(st, ct, 0.0),
            across: DVec3::new(ct, -st, 0.0),
        }
    }
    fn k() -> f64 {
        2.0 * std::f64::consts::PI / WAVELENGTH
    }
    fn horizon_z(&self, xp: f64, yp: f64) -> f64 {
        Z0 - yp * PLUNGE.to_radians().tan() + AMP * (1.0 - (Self::k() * xp).cos())
    }
    fn map(&self, xp: f64, yp: f64) -> DVec3 {
        self.origin + self.across * xp + self.along * yp
    }
    fn topography(&self, p: DVec3) -> f64 {
        let d = p - self.origin;
        let hill = |cx: f64, cy: f64, s: f64, h: f64| {
            h * (-((d.x - cx).powi(2) + (d.y - cy).powi(2)) / (2.0 * s * s)).exp()
        };
        1000.0
            + hill(-600.0, 300.0, 400.0, 40.0)
            + hill(700.0, -500.0, 450.0, 35.0)
            + hill(200.0, 900.0, 300.0, 30.0)
    }
    /// The analytic way-up (upward) unit normal at map position (x', y').
    fn normal(&self, xp: f64) -> DVec3 {
        // F = z - horizon_z(x', y'): grad = Z + tanP along - A k sin(k x') across.
        (DVec3::Z + self.along * PLUNGE.to_radians().tan()
            - self.across * (AMP * Self::k() * (Self::k() * xp).sin()))
        .normalize()
    }
    /// The horizon's crossing with the ground on row y', between x' = a and b
    /// (horizon - topography changes sign between them).
    fn outcrop(&self, yp: f64, mut a: f64, mut b: f64) -> f64 {
        let g = |xp: f64| self.horizon_z(xp, yp) - self.topography(self.map(xp, yp));
        let ga = g(a);
        assert!(ga * g(b) < 0.0, "no outcrop on row {yp} in [{a}, {b}]");
        for _ in 0..80 {
            let m = 0.5 * (a + b);
            if (g(m) < 0.0) == (ga < 0.0) {
                a = m;
            } else {
                b = m;
            }
        }
        0.5 * (a + b)
    }
    /// Exact distance of `p` to the horizon: the horizon is the union of the lines
    /// parallel to the axis through its points at y' = 0.
    fn distance(&self, p: DVec3) -> f64 {
        let line_dist = |xp: f64| {
            let p0 = self.map(xp, 0.0) + DVec3::Z * self.horizon_z(xp, 0.0);
            let v = p - p0;
            (v - self.axis * v.dot(self.axis)).length()
        };
        let mut best = (f64::INFINITY, 0.0);
        let mut xp = -2000.0;
        while xp <= 2000.0 {
            let d = line_dist(xp);
            if d < best.0 {
                best = (d, xp);
            }
            xp += 5.0;
        }
        // Golden-section refinement around the coarse minimum.
        let (mut a, mut b) = (best.1 - 5.0, best.1 + 5.0);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..60 {
            let (c, d) = (b - g * (b - a), a + g * (b - a));
            if line_dist(c) < line_dist(d) {
                b = d;
            } else {
                a = c;
            }
        }
        line_dist(0.5 * (a + b)).min(best.0)
    }
    /// The true trough line, beyond the map on both ends.
    fn trough(&self) -> Vec<DVec3> {
        (-12..=12)
            .map(|i| {
                let yp = 100.0 * i as f64;
                self.map(0.0, yp) + DVec3::Z * self.horizon_z(0.0, yp)
            })
            .collect()
    }
}

/// The two limbs' traces, rows every 20 m of y' in [-1000, 1000], with orientations
/// interpolated from noisy stations at every 8th vertex.
fn traces(m: &Model, noise_deg: f64, seed: u64) -> Vec<SkeletonTrace> {
    let mut rng = SplitMix64::new(seed);
    let rows: Vec<f64> = (0..=100).map(|i| -1000.0 + 20.0 * i as f64).collect();
    let mut out = Vec::new();
    for (a, b) in [(-1500.0, 0.0), (0.0, 1500.0)] {
        let xps: Vec<f64> = rows.iter().map(|&yp| m.outcrop(yp, a, b)).collect();
        let points: Vec<DVec3> = rows
            .iter()
            .zip(&xps)
            .map(|(&yp, &xp)| {
                let q = m.map(xp, yp);
                DVec3::new(q.x, q.y, m.topography(q))
            })
            .collect();
        let s = polyline_arc_lengths(&points);
        let mut stations = Vec::new();
        for i in (0..points.len()).step_by(8) {
            let n = m.normal(xps[i]);
            // Turn by noise_deg about a random axis perpendicular to n.
            let helper = if n.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
            let e1 = n.cross(helper).normalize();
            let e2 = n.cross(e1);
            let az = rng.range(0.0, 2.0 * std::f64::consts::PI);
            let axis = e1 * az.cos() + e2 * az.sin();
            let (sa, ca) = noise_deg.to_radians().sin_cos();
            let turned = n * ca + axis.cross(n) * sa;
            stations.push(OrientedSample {
                s: s[i],
                orientation: Orientation::from_normal(turned).unwrap(),
            });
        }
        let o = interpolate_along(&s, &stations, &AlongOptions::default()).unwrap();
        out.push(SkeletonTrace {
            normals: o.iter().map(|o| o.normal()).collect(),
            directions: o.iter().map(|o| o.dip_vector()).collect(),
            points,
        });
    }
    out
}

/// The estimator's closed form in one plane: the profile of the horizon in a plane
/// normal to the axis is the cosine `z = zt + A cos²P (1 - cos(k x'))` (moving within the
/// inclined plane changes y', which takes `A tan²P / (1 + tan²P)` off the relief); the
/// limbs' down-dip directions projected into the plane are its tangents at the ends, so
/// the estimated depth point is the tangent parabola's midpoint `(L + 2C + R) / 4`.
/// Returns (across offset from the trough, height above the trough) of the depth point
/// predicted for ends `zl`, `zr` metres above the trough.
fn predicted_depth(zl: f64, zr: f64) -> (f64, f64) {
    let a = AMP * PLUNGE.to_radians().cos().powi(2);
    let k = Model::k();
    let end = |h: f64, sign: f64| {
        let th = (1.0 - h / a).clamp(-1.0, 1.0).acos();
        let x = sign * th / k;
        (x, a * (1.0 - th.cos()), a * k * (k * x).sin())
    };
    let (xl, zl, sl) = end(zl, -1.0);
    let (xr, zr, sr) = end(zr, 1.0);
    // zl + sl (x - xl) = zr + sr (x - xr)
    let xc = (zr - zl + sl * xl - sr * xr) / (sl - sr);
    let zc = zl + sl * (xc - xl);
    ((xl + 2.0 * xc + xr) / 4.0, (zl + 2.0 * zc + zr) / 4.0)
}

/// Per rib: (measured, predicted) (across, up) offsets of the estimated depth point from
/// the true trough point in its plane.
fn depth_offsets(m: &Model, sk: &Skeleton) -> Vec<((f64, f64), (f64, f64))> {
    sk.ribs
        .iter()
        .zip(&sk.depth_points)
        .map(|(r, d)| {
            let plane = sk.planes[r.plane];
            let trough = |yp: f64| m.map(0.0, yp) + DVec3::Z * m.horizon_z(0.0, yp);
            let f0 = plane.signed_distance(trough(0.0));
            let f1 = plane.signed_distance(trough(1.0));
            let t = trough(-f0 / (f1 - f0));
            let meas = ((*d - t).dot(m.across), d.z - t.z);
            let pred = predicted_depth(r.ends.first.point.z - t.z, r.ends.last.point.z - t.z);
            (meas, pred)
        })
        .collect()
}

fn check(label: &str, s: &Stats, bounds: [f64; 3], min_coverage: f64) {
    eprintln!(
        "{label}: distance to horizon median {:.2} m, p90 {:.2} m, max {:.2} m; coverage {:.3}; triangles facing down {}",
        s.median, s.p90, s.max, s.coverage, s.facing_down
    );
    common::syncline::check(label, s, bounds, min_coverage);
}

fn true_axis() -> Axis {
    Axis::new(TREND, PLUNGE).unwrap()
}

#[test]
fn skeleton_syncline_true_depth_line_noise_free_shape_error() {
    let m = Model::new();
    let tr = traces(&m, 0.0, 1);
    let opts = SkeletonOptions::default()
        .with_axis(AxisChoice::Given(true_axis()))
        .with_depth_line(m.trough());
    let sk = build_skeleton(&tr, &opts).unwrap();
    assert!(sk.issues.is_empty(), "{:?}", sk.issues);
    assert_eq!(sk.ribs.len(), 20);
    // The depth points are on the trough line.
    for p in &sk.depth_points {
        assert!(m.distance(*p) < 1e-6, "depth point {p:?}");
    }
    let spline = measure(&m, &sk);
    check("noise-free, true depth", &spline, [6.2, 11.8, 17.0], 0.85);

    // The original rib with the true trough point as its middle control point does not
    // reach it: its middle lies at (A + 2D + B) / 4, half-way between the trough and the
    // ends' midpoint, so it is too shallow by about half the trough's depth below the
    // ends (113-288 m here): why the spline is the default.
    let bezier = build_skeleton(&tr, &opts.clone().with_rib(RibKind::Bezier)).unwrap();
    let b = measure(&m, &bezier);
    eprintln!(
        "noise-free, true depth, Bézier ribs: median {:.2} m, p90 {:.2} m, max {:.2} m",
        b.median, b.p90, b.max
    );
    assert!(
        b.median > 10.0 * spline.median && b.max > 100.0,
        "Bézier {} {}",
        b.median,
        b.max
    );
}

#[test]
fn skeleton_syncline_true_depth_line_noisy_stations() {
    let m = Model::new();
    let tr = traces(&m, NOISE_DEG, 7);
    let opts = SkeletonOptions::default()
        .with_axis(AxisChoice::Given(true_axis()))
        .with_depth_line(m.trough());
    let sk = build_skeleton(&tr, &opts).unwrap();
    assert!(sk.issues.is_empty(), "{:?}", sk.issues);
    assert_eq!(sk.ribs.len(), 20);
    check(
        "noisy, true depth",
        &measure(&m, &sk),
        [16.0, 22.0, 27.0],
        0.85,
    );
}

#[test]
fn skeleton_syncline_estimated_depth_and_axis() {
    let m = Model::new();
    let tr = traces(&m, NOISE_DEG, 7);
    let sk = build_skeleton(&tr, &SkeletonOptions::default()).unwrap();
    let est = sk.axis_estimate.expect("estimated");
    let angle = sk.axis.angle_to_deg(&true_axis());
    eprintln!(
        "estimated axis {:.2}/{:.2} ({angle:.3} deg from the truth), eigenvalues {:?}, cylindricity {:.5}; {} ribs, issues {:?}",
        sk.axis.trend_deg, sk.axis.plunge_deg, est.eigenvalues, est.cylindricity, sk.ribs.len(), sk.issues
    );
    assert!(
        angle < 1.5,
        "axis {:?} is {angle} deg from the truth",
        sk.axis
    );
    assert!(est.cylindricity > 0.99, "{est:?}");
    assert!(
        sk.ribs.len() >= 18,
        "{} ribs: {:?}",
        sk.ribs.len(),
        sk.issues
    );
    let bad: Vec<&SkeletonIssue> = sk
        .issues
        .iter()
        .filter(|i| {
            matches!(
                i,
                SkeletonIssue::RibsCross { .. }
                    | SkeletonIssue::FacingAway { .. }
                    | SkeletonIssue::RibWayUp { .. }
            )
        })
        .collect();
    assert!(bad.is_empty(), "{bad:?}");
    // The depth points follow the estimator's closed form (the tangent parabola's
    // midpoint), up to the dip noise.
    let offsets = depth_offsets(&m, &sk);
    let mut worst: f64 = 0.0;
    for (k, (meas, pred)) in offsets.iter().enumerate() {
        let dev = (meas.0 - pred.0).hypot(meas.1 - pred.1);
        eprintln!("rib {k}: depth point {meas:.1?} from the trough, closed form {pred:.1?}");
        worst = worst.max(dev);
    }
    eprintln!("estimated depth points: worst {worst:.2} m from the closed form");
    assert!(worst < 50.0, "{worst}");
    // The skin: no further from the horizon than the highest depth point's bias (the
    // ribs' ends are exact, their middles as far off as the depth point), plus noise.
    let bias = offsets.iter().map(|(_, p)| p.1).fold(0.0, f64::max);
    eprintln!("largest closed-form bias {bias:.1} m");
    let bounds = [0.5 * bias, bias, bias + 30.0];
    check(
        "noisy, estimated depth and axis",
        &measure(&m, &sk),
        bounds,
        0.85,
    );

    // The original rib (3-point Bézier through the estimated depth point at t = 1/2).
    let sk = build_skeleton(&tr, &SkeletonOptions::default().with_rib(RibKind::Bezier)).unwrap();
    check(
        "noisy, estimated depth and axis, Bézier ribs",
        &measure(&m, &sk),
        bounds,
        0.85,
    );
}

#[test]
fn skeleton_syncline_estimated_depth_matches_closed_form() {
    let m = Model::new();
    let tr = traces(&m, 0.0, 1);
    let opts = SkeletonOptions::default().with_axis(AxisChoice::Given(true_axis()));
    let sk = build_skeleton(&tr, &opts).unwrap();
    assert!(sk.issues.is_empty(), "{:?}", sk.issues);
    for (k, (meas, pred)) in depth_offsets(&m, &sk).iter().enumerate() {
        let dev = (meas.0 - pred.0).hypot(meas.1 - pred.1);
        assert!(
            dev < 1.5,
            "rib {k}: depth point {meas:?} vs closed form {pred:?}"
        );
    }
}

/// Distance from `p` to triangle `abc` (the library's closest point, tested against
/// brute force in `surface::dsi`).
fn dist_to_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    (p - georibbon::surface::closest_on_triangle(p, a, b, c).1).length()
}

/// Distances to the horizon of `n` points spread uniformly by area over a triangle
/// mesh: (median, p90, max).
fn mesh_distances(
    m: &Model,
    pts: &[DVec3],
    tris: &[[usize; 3]],
    n: usize,
    seed: u64,
) -> (f64, f64, f64) {
    let mut rng = SplitMix64::new(seed);
    let mut cum = Vec::with_capacity(tris.len());
    let mut acc = 0.0;
    for t in tris {
        acc += (pts[t[1]] - pts[t[0]])
            .cross(pts[t[2]] - pts[t[0]])
            .length();
        cum.push(acc);
    }
    let mut d: Vec<f64> = (0..n)
        .map(|_| {
            let k = cum
                .partition_point(|c| *c < rng.range(0.0, acc))
                .min(tris.len() - 1);
            let (mut a, mut b) = (rng.range(0.0, 1.0), rng.range(0.0, 1.0));
            if a + b > 1.0 {
                (a, b) = (1.0 - a, 1.0 - b);
            }
            let t = tris[k];
            let p = pts[t[0]] + (pts[t[1]] - pts[t[0]]) * a + (pts[t[2]] - pts[t[0]]) * b;
            m.distance(p)
        })
        .collect();
    d.sort_by(f64::total_cmp);
    (d[n / 2], d[n * 9 / 10], d[n - 1])
}

/// The NURBS skin of the noise-free, true-depth skeleton against the triangle loft of
/// the same ribs (41 samples each), both sampled at 3000 points spread by area (the
/// NURBS through its tessellation at 0.05 m, so within 5 cm of the exact surface):
/// the loft's polygons cut the ribs' chords and its straight rib-to-rib edges the
/// curved outcrops, where the NURBS follows the ribs' exact curves and a cubic across
/// [measured: loft median 1.94 m, p90 3.78 m, max 4.97 m; NURBS median 1.30 m, p90
/// 3.46 m, max 4.53 m]. The 1 m tessellation is checked against the exact surface at
/// 300 random parameters, and faces upward everywhere.
#[test]
fn skeleton_syncline_nurbs_skin_against_the_triangle_loft() {
    use georibbon::patch::SkinOptions;
    use georibbon::skeleton::nurbs_skin;
    let m = Model::new();
    let tr = traces(&m, 0.0, 1);
    let opts = SkeletonOptions::default()
        .with_axis(AxisChoice::Given(true_axis()))
        .with_depth_line(m.trough());
    let sk = build_skeleton(&tr, &opts).unwrap();
    let loft = mesh_distances(&m, &sk.skin.points, &sk.skin.triangles, 3000, 5);
    let fine = nurbs_skin(&sk, &SkinOptions::default(), 0.05).unwrap();
    let t = &fine.tessellation;
    let nurbs = mesh_distances(&m, &t.points, &t.triangles, 3000, 5);
    eprintln!(
        "distance to the horizon: triangle loft median {:.3} m, p90 {:.3} m, max {:.3} m; \
         NURBS skin median {:.3} m, p90 {:.3} m, max {:.3} m ({} triangles at 0.05 m)",
        loft.0,
        loft.1,
        loft.2,
        nurbs.0,
        nurbs.1,
        nurbs.2,
        t.triangles.len()
    );
    assert!(
        nurbs.0 <= loft.0 && nurbs.1 <= loft.1 && nurbs.2 <= loft.2,
        "NURBS {nurbs:?} vs loft {loft:?}"
    );
    // The skin passes through every rib at the rib's own parameters: to rounding, which
    // at these UTM coordinates (northing 4.1e6 m, one ulp = 2^-31 m = 4.7e-10 m) is a
    // few ulps of each of the two de Boor evaluations compared (8 ulps = 3.7e-9 m
    // allowed); the 1e-9 bound at ordinary coordinates is `patch::skin`'s unit test.
    let ulp = 2f64.powi(-31);
    let s = &fine.skinned;
    for (rib, v) in sk.ribs.iter().zip(&s.v_params) {
        let (t0, t1) = rib.curve.domain();
        for k in 0..=100 {
            let f = k as f64 / 100.0;
            let d = (s.surface.eval(f, *v) - rib.curve.eval(t0 + f * (t1 - t0))).length();
            assert!(
                d < 8.0 * ulp,
                "rib of plane {}: {d:e} m off at {f}",
                rib.plane
            );
        }
    }
    // Tessellation to 1 m: within 1 m of the exact surface at random parameters.
    let coarse = nurbs_skin(&sk, &SkinOptions::default(), 1.0).unwrap();
    let ct = &coarse.tessellation;
    assert!(ct.bound <= 1.0, "bound {}", ct.bound);
    let mut rng = SplitMix64::new(9);
    let mut worst: f64 = 0.0;
    for _ in 0..300 {
        let (u, v) = (rng.range(0.0, 1.0), rng.range(0.0, 1.0));
        let x = s.surface.eval(u, v);
        let d = ct
            .triangles
            .iter()
            .map(|tr| dist_to_triangle(x, ct.points[tr[0]], ct.points[tr[1]], ct.points[tr[2]]))
            .fold(f64::INFINITY, f64::min);
        worst = worst.max(d);
    }
    eprintln!(
        "tessellation at 1 m: {} triangles, worst of 300 random surface points {worst:.3} m",
        ct.triangles.len()
    );
    assert!(
        worst <= 1.0,
        "a surface point is {worst} m from the 1 m tessellation"
    );
    let p = &ct.points;
    let down = ct
        .triangles
        .iter()
        .filter(|t| (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]).z <= 0.0)
        .count();
    assert_eq!(
        down, 0,
        "triangles facing down (flipped: {})",
        coarse.flipped
    );
}
