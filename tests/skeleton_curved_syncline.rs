//! The skeleton of a synthetic non-cylindrical syncline whose trough curves in map view,
//! sliced along the trough curve, measured against the analytic horizon; and the same
//! data sliced with a straight axis, which does worse.
//!
//! # The model
//! The syncline of `tests/skeleton_syncline.rs` bent in map view: its trough runs along
//! a circular arc of radius `R` (centre `C` to the left of the trend at the map centre
//! `O`, where the trough trends `T = 20°`), plunging `P = 10°` along the arc. With
//! `x' = r - R` the horizontal distance across the trough (`r` the distance from `C`:
//! to the right looking along the trough) and `s = R φ` the arc length along it from
//! `O` (`φ` the angle about `C`),
//!
//! ```text
//! horizon:     z = z0 - s tan P + A (1 - cos(k x')),   A = 400 m, 2π/k = 3000 m, z0 = 600 m
//! topography:  z = 1000 m + the same three gentle hills (30-40 m high, 600-900 m wide)
//! ```
//!
//! so the profile across the trough (along a radius) is the same cosine everywhere; the
//! fold's axis turns by `2000 / R` radians across the map (`s` in ±1000 m). Each limb's
//! trace is found radius by radius (every 20 m of `s`) by bisection of horizon −
//! topography along `x'`, and draped on the analytic topography; orientations as in
//! that test (13 stations per limb, the analytic way-up normal, noise-free or turned by
//! 2.5° about a random axis, SplitMix64 with a fixed seed, interpolated along the trace).
//!
//! # What is measured
//! The skin's vertices' distances to the analytic horizon (the nearest point of the
//! surface, by a shrinking grid search over `(x', s)`), the coverage of the ground
//! between the limbs (a 25 m grid of `(x', s)`), and the triangles facing down, as in
//! `tests/skeleton_syncline.rs`. The slicing curve is the true trough line (a polyline
//! with vertices about every 10 m, 2.5 mm from the arc) over the traces' extent along
//! it: from the station whose plane passes through the traces' first vertex to the one
//! through their last (the planes tilt with the plunge, so the limbs, 400-560 m above
//! the trough, lie up to 100 m further along than the trough point of their plane:
//! the curve must be given where the planes cut the traces, as a straight axis is
//! spread over the traces' extent along it). The depth line is the trough line over
//! `s` in ±1000 m.
//!
//! # Thresholds (measured numbers in brackets)
//! **Along the trough curve.** Each plane is normal to the trough's tangent at its
//! station, so it contains the radius there: within it the horizon's profile is the
//! cosine of the cylindrical test, `A cos²P (1 - cos(k x'))` to first order. The
//! difference is the plunge's share along the plane's tilted up direction: in the
//! cylindrical case a point `w` up the plane lies `w sin P` further along the trough,
//! where the horizon is `w sin P tan P` lower; here that step along the arc is taken at
//! radius `R + x'`, so it covers `R / (R + x')` of the trough's arc length, and the
//! profile changes by `w sin P tan P x' / (R + x')`: under 400 · 0.03 · 1100 / 3900 =
//! 3.4 m at `R = 5 km` (`w` ≤ 400 m, `|x'|` ≤ 1100 m). The limbs crop out at the same
//! phases (64°-116°: the same trough depths under the same ground).
//!
//! The fold is not cylindrical, and the limbs' normals are not in the planes: the
//! horizon's slope along the arc at radius `r = R + x'` is `(R / r) tan P`, the
//! trough's `tan P`, so the unit normal leans out of the plane by
//! `β = sin P |x'| / (r |N|)` (`|N|` the length of `Z - ∇h`): at the down-plunge end's
//! inner limb (`x'` = 967 m at phase 116°, `r` = 4033 m, `|N|` = 1.27) β = 1.9°. The
//! down-dip direction projected into the plane is then off the section's tangent by
//! `δ ≈ sin P β / sin(dip)` = 0.53° (dip 38°). A spline rib leaves along it: `(4/27) L δ`
//! = 1.5 m for the longest span chord `L` ≈ 1120 m.
//!
//! So the rib's shape bounds of the cylindrical test hold with 3.4 + 1.5 = 4.9 m added:
//! noise-free median 6.2 + 4.9 = 11.1 m, p90 11.8 + 4.9 = 16.7 m, max 17 + 4.9 =
//! 21.9 m [measured: 1.28, 4.31, 7.11 m; the cylindrical test measures 1.58, 3.68,
//! 5.21 m]; with the 2.5° noise, the cylindrical test's noise allowance of 10 m more:
//! 21.1, 26.7, 31.9 m [measured: 2.53, 7.12, 14.70 m; cylindrical 2.44, 6.90, 13.28 m].
//!
//! **Estimated depth line along the curve** (noise-free): each plane's depth point must
//! follow the closed form of the cylindrical test for the plane's own cosine profile.
//! The lean δ turns both limbs' rays the same way (the inner and outer limbs lean
//! oppositely, and are mirror images), moving their apex sideways by up to
//! `2 L δ / sin γ` ≈ 2 · 1200 · 0.0092 / 0.97 = 23 m (`L` ≈ 1200 m from surface point to
//! apex, rays meeting at `γ` = 104°), the depth point by half of that, 11.4 m; with the
//! cylindrical test's 1.5 m and the 1.4 m the profile's tilt (`w sin P tan P x' / r`,
//! a slope of 0.0024) moves the trough sideways (`0.0024 / (A' k²)`): 15 m [measured:
//! 10.4 m worst, at the down-plunge end, across the axis (the depth points lie 2-10 m
//! towards the arc's centre); within 2.8 m in height]. A bias of the estimator on a
//! non-cylindrical fold (the surface dips are not the profile's tangents), not of the
//! slicing.
//!
//! Coverage: at least 0.85 as in the cylindrical test (19/21 of the arc between the
//! first and last ribs, less the corners the straight rib-to-rib edges cut off)
//! [measured: 0.880 in both runs]; every triangle faces up; no issue is reported (the planes meet `R` = 5 km from the trough,
//! far outside the 2.3 km wide fold).
//!
//! **Straight axis, same data and depth line.** A straight axis slices the bent fold
//! obliquely: the arc turns by 2000 / R = 23° across the map, so its chord is up to
//! 11.5° off the trough's direction at the map's ends, and the π-axis of the normals
//! averages the turning axis. Spread over the traces' extent along the straight axis,
//! the planes near the ends cut one limb only (the limbs curve away from a straight
//! line by the arc's sagitta, 100 m, and the ends of the two limbs lie at different
//! positions along the chord): those planes are lost, and with them the ends of the
//! surface. In the oblique planes that remain, the limbs' down-dip directions projected
//! into the plane are no longer the section's tangents and the section is stretched,
//! which adds to the rib's shape error. Asserted, in both runs: the straight axes
//! (given as the trough's chord, and estimated) skip at least 3 of the 20 planes
//! [measured: 4] and cover at least 0.05 less of the ground [measured: 0.78-0.79 vs
//! 0.88]; noise-free, where the shape error is not hidden by the dips' noise, their max
//! distance is at least 1.4 times the curve's [measured: 12.2 m (chord) and 11.3 m
//! (estimated) vs 7.1 m; p90 5.9 and 5.6 vs 4.3 m, median 1.75 and 1.79 vs 1.28 m].
//! With the 2.5° noise the distances are about the same [measured: max 18.1 and 15.4
//! vs 14.7 m, p90 7.3 and 8.3 vs 7.1 m], so only the lost planes and coverage are
//! asserted there.
//!
//! The numbers are printed (`cargo test --test skeleton_curved_syncline -- --nocapture`).

mod common;

use common::syncline::{check, measure, Stats, SynclineModel};
use georibbon::curve::polyline_arc_lengths;
use georibbon::demo::SplitMix64;
use georibbon::orient::{interpolate_along, AlongOptions, Orientation, OrientedSample};
use georibbon::skeleton::{
    build_skeleton, Axis, AxisChoice, Skeleton, SkeletonOptions, SkeletonTrace,
};
use glam::DVec3;

const TREND: f64 = 20.0;
const PLUNGE: f64 = 10.0;
const AMP: f64 = 400.0;
const WAVELENGTH: f64 = 3000.0;
const Z0: f64 = 600.0;
const NOISE_DEG: f64 = 2.5;
const RADIUS: f64 = 5000.0;

struct Model {
    origin: DVec3,
    /// Centre of the trough's arc.
    centre: DVec3,
    /// Horizontal, along the trend at the map centre.
    along: DVec3,
    /// Horizontal, across (to the right looking along the trend) at the map centre.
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
        let origin = DVec3::new(500_000.0, 4_100_000.0, 0.0);
        let across = DVec3::new(ct, -st, 0.0);
        Self {
            origin,
            centre: origin - across * RADIUS,
            along: DVec3::new(st, ct, 0.0),
            across,
        }
    }
    fn k() -> f64 {
        2.0 * std::f64::consts::PI / WAVELENGTH
    }
    fn horizon_z(&self, xp: f64, s: f64) -> f64 {
        Z0 - s * PLUNGE.to_radians().tan() + AMP * (1.0 - (Self::k() * xp).cos())
    }
    /// The unit radius at arc length `s`.
    fn radial(&self, s: f64) -> DVec3 {
        let (sp, cp) = (s / RADIUS).sin_cos();
        self.across * cp + self.along * sp
    }
    /// The map point (z = 0) at (x', s).
    fn map(&self, xp: f64, s: f64) -> DVec3 {
        self.centre + self.radial(s) * (RADIUS + xp)
    }
    /// (x', s) of a map point.
    fn coords(&self, p: DVec3) -> (f64, f64) {
        let v = DVec3::new(p.x - self.centre.x, p.y - self.centre.y, 0.0);
        let phi = v.dot(self.along).atan2(v.dot(self.across));
        (v.length() - RADIUS, RADIUS * phi)
    }
    fn surface(&self, xp: f64, s: f64) -> DVec3 {
        self.map(xp, s) + DVec3::Z * self.horizon_z(xp, s)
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
    /// The analytic way-up (upward) unit normal at (x', s).
    fn normal(&self, xp: f64, s: f64) -> DVec3 {
        // F = z - horizon_z: grad h = A k sin(k x') radial - (R / r) tanP tangential.
        let radial = self.radial(s);
        let tangential = DVec3::Z.cross(radial);
        let grad = radial * (AMP * Self::k() * (Self::k() * xp).sin())
            - tangential * (RADIUS / (RADIUS + xp) * PLUNGE.to_radians().tan());
        (DVec3::Z - grad).normalize()
    }
    /// The horizon's crossing with the ground on the radius at `s`, between x' = a and b.
    fn outcrop(&self, s: f64, mut a: f64, mut b: f64) -> f64 {
        let g = |xp: f64| self.horizon_z(xp, s) - self.topography(self.map(xp, s));
        let ga = g(a);
        assert!(ga * g(b) < 0.0, "no outcrop at s = {s} in [{a}, {b}]");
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
    /// Distance of `p` to the horizon: the nearest surface point lies within the
    /// vertical distance `ρ` of `p`, so within `ρ` of it in x' and `ρ R / (R - 1500)`
    /// in s; a 21 × 21 grid over that box, shrunk around its best point 10 times.
    fn distance(&self, p: DVec3) -> f64 {
        let (x0, s0) = self.coords(p);
        let rho = (p.z - self.horizon_z(x0, s0)).abs() + 1.0;
        let d = |xp: f64, s: f64| (self.surface(xp, s) - p).length();
        let (mut bx, mut bs, mut best) = (x0, s0, d(x0, s0));
        let (mut hx, mut hs) = (rho, rho * RADIUS / (RADIUS - 1500.0));
        for _ in 0..10 {
            let (cx, cs) = (bx, bs);
            for i in -10..=10 {
                for j in -10..=10 {
                    let (xp, s) = (cx + hx * i as f64 / 10.0, cs + hs * j as f64 / 10.0);
                    let v = d(xp, s);
                    if v < best {
                        (bx, bs, best) = (xp, s, v);
                    }
                }
            }
            hx *= 0.2;
            hs *= 0.2;
        }
        best
    }
    /// The true trough line over s in [-1000, 1000], vertices every 10 m (the depth
    /// line).
    fn trough(&self) -> Vec<DVec3> {
        self.trough_between(-1000.0, 1000.0)
    }
    /// The true trough line over s in [a, b], vertices about every 10 m.
    fn trough_between(&self, a: f64, b: f64) -> Vec<DVec3> {
        let n = ((b - a) / 10.0).ceil().max(1.0) as usize;
        (0..=n)
            .map(|i| self.surface(0.0, a + (b - a) * i as f64 / n as f64))
            .collect()
    }
    /// Where along the trough (s) the plane normal to it contains `v` (bisection of
    /// `(v - trough(s)) · tangent(s)`, which decreases with s near the map).
    fn station_of(&self, v: DVec3) -> f64 {
        let f = |s: f64| {
            let tangent = DVec3::Z.cross(self.radial(s)) - DVec3::Z * PLUNGE.to_radians().tan();
            (v - self.surface(0.0, s)).dot(tangent)
        };
        let (mut a, mut b) = (-2000.0, 2000.0);
        assert!(f(a) > 0.0 && f(b) < 0.0, "{v:?}");
        for _ in 0..80 {
            let m = 0.5 * (a + b);
            if f(m) > 0.0 {
                a = m;
            } else {
                b = m;
            }
        }
        0.5 * (a + b)
    }
    /// The slicing curve: the trough over the traces' extent along it (the stations
    /// whose planes pass through the outermost vertices), as a straight axis is spread
    /// over the traces' extent along it.
    fn slicing_curve(&self, traces: &[SkeletonTrace]) -> Vec<DVec3> {
        let st: Vec<f64> = traces
            .iter()
            .flat_map(|t| &t.points)
            .map(|v| self.station_of(*v))
            .collect();
        let lo = st.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = st.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        self.trough_between(lo, hi)
    }
}

/// The two limbs' traces, radii every 20 m of s in [-1000, 1000], with orientations
/// interpolated from stations at every 8th vertex, turned by `noise_deg`.
fn traces(m: &Model, noise_deg: f64, seed: u64) -> Vec<SkeletonTrace> {
    let mut rng = SplitMix64::new(seed);
    let rows: Vec<f64> = (0..=100).map(|i| -1000.0 + 20.0 * i as f64).collect();
    let mut out = Vec::new();
    for (a, b) in [(-1500.0, 0.0), (0.0, 1500.0)] {
        let xps: Vec<f64> = rows.iter().map(|&s| m.outcrop(s, a, b)).collect();
        let points: Vec<DVec3> = rows
            .iter()
            .zip(&xps)
            .map(|(&s, &xp)| {
                let q = m.map(xp, s);
                DVec3::new(q.x, q.y, m.topography(q))
            })
            .collect();
        let arc = polyline_arc_lengths(&points);
        let mut stations = Vec::new();
        for i in (0..points.len()).step_by(8) {
            let n = m.normal(xps[i], rows[i]);
            let helper = if n.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
            let e1 = n.cross(helper).normalize();
            let e2 = n.cross(e1);
            let az = rng.range(0.0, 2.0 * std::f64::consts::PI);
            let axis = e1 * az.cos() + e2 * az.sin();
            let (sa, ca) = noise_deg.to_radians().sin_cos();
            let turned = n * ca + axis.cross(n) * sa;
            stations.push(OrientedSample {
                s: arc[i],
                orientation: Orientation::from_normal(turned).unwrap(),
            });
        }
        let o = interpolate_along(&arc, &stations, &AlongOptions::default()).unwrap();
        out.push(SkeletonTrace {
            normals: o.iter().map(|o| o.normal()).collect(),
            directions: o.iter().map(|o| o.dip_vector()).collect(),
            points,
        });
    }
    out
}

fn report(label: &str, sk: &Skeleton, s: &Stats) {
    eprintln!(
        "{label}: {} ribs, {} issues; distance to horizon median {:.2} m, p90 {:.2} m, max {:.2} m; coverage {:.3}; triangles facing down {}",
        sk.ribs.len(),
        sk.issues.len(),
        s.median,
        s.p90,
        s.max,
        s.coverage,
        s.facing_down
    );
}

/// The straight axis through the trough's ends.
fn chord_axis(m: &Model) -> Axis {
    let t = m.trough();
    Axis::from_direction(t[t.len() - 1] - t[0]).unwrap()
}

/// Along the curve within `bounds`; a straight axis (given: the trough's chord, and
/// estimated) skipping at least 3 planes and covering at least 0.05 less of the ground,
/// and, with `max_margin`, with a max distance that many times larger.
fn run(noise_deg: f64, seed: u64, bounds: [f64; 3], max_margin: Option<f64>) {
    let m = Model::new();
    let tr = traces(&m, noise_deg, seed);
    let base = SkeletonOptions::default().with_depth_line(m.trough());
    let label = format!("noise {noise_deg} deg");
    let sk = build_skeleton(
        &tr,
        &base
            .clone()
            .with_axis(AxisChoice::Curve(m.slicing_curve(&tr))),
    )
    .unwrap();
    assert!(sk.issues.is_empty(), "{label}: {:?}", sk.issues);
    assert_eq!(sk.ribs.len(), 20);
    for p in &sk.depth_points {
        assert!(m.distance(*p) < 0.01, "{label}: depth point {p:?}");
    }
    let curve = measure(&m, &sk);
    report(&format!("{label}, along the trough curve"), &sk, &curve);
    check(&label, &curve, bounds, 0.85);
    for (name, axis) in [
        ("straight chord axis", AxisChoice::Given(chord_axis(&m))),
        ("estimated straight axis", AxisChoice::Auto),
    ] {
        let sk = build_skeleton(&tr, &base.clone().with_axis(axis)).unwrap();
        let s = measure(&m, &sk);
        report(&format!("{label}, {name} ({:?})", sk.axis), &sk, &s);
        assert_eq!(s.facing_down, 0, "{label}, {name}");
        assert!(
            sk.ribs.len() <= 17,
            "{label}, {name}: {} ribs, {:?}",
            sk.ribs.len(),
            sk.issues
        );
        assert!(
            s.coverage < curve.coverage - 0.05,
            "{label}, {name}: coverage {} vs {} along the curve",
            s.coverage,
            curve.coverage
        );
        if let Some(margin) = max_margin {
            assert!(
                s.max > margin * curve.max,
                "{label}, {name}: max {} not {margin} times the curve's {}",
                s.max,
                curve.max
            );
        }
    }
}

#[test]
fn skeleton_curved_syncline_noise_free() {
    run(0.0, 1, [11.1, 16.7, 21.9], Some(1.4));
}

#[test]
fn skeleton_curved_syncline_noisy_stations() {
    run(NOISE_DEG, 7, [21.1, 26.7, 31.9], None);
}

#[test]
fn skeleton_curved_syncline_model_distance_is_exact() {
    // A point 50 m off the horizon along its normal is 50 m from it (the horizon's
    // curvature radii, over 1 km, exceed 50 m); a point on it is 0 m away.
    let m = Model::new();
    for (xp, s) in [(0.0, 0.0), (-700.0, 300.0), (900.0, -800.0)] {
        let p = m.surface(xp, s);
        assert!(m.distance(p) < 1e-6, "({xp}, {s})");
        let q = p + m.normal(xp, s) * 50.0;
        let d = m.distance(q);
        assert!((d - 50.0).abs() < 1e-3, "({xp}, {s}): {d}");
    }
}

/// The estimator's closed form in a profile plane of the cosine (as in
/// `tests/skeleton_syncline.rs`): (across offset, height) of the depth point above the
/// trough for ends `zl`, `zr` metres above it.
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
    let xc = (zr - zl + sl * xl - sr * xr) / (sl - sr);
    let zc = zl + sl * (xc - xl);
    ((xl + 2.0 * xc + xr) / 4.0, (zl + 2.0 * zc + zr) / 4.0)
}

#[test]
fn skeleton_curved_syncline_estimated_depth_follows_local_profiles() {
    // Without a depth line, each plane's depth point is estimated in its own frame and
    // smoothed along the curve: it must follow the closed form of the plane's own
    // profile within 15 m (module docs: the tilt of the limbs' normals out of the
    // planes, up to 11.4 m; the cylindrical test's 1.5 m; the profile's tilt, 1.4 m);
    // the skin must face up with no issue.
    let m = Model::new();
    let tr = traces(&m, 0.0, 1);
    let curve = m.slicing_curve(&tr);
    let sk = build_skeleton(
        &tr,
        &SkeletonOptions::default().with_axis(AxisChoice::Curve(curve)),
    )
    .unwrap();
    assert!(sk.issues.is_empty(), "{:?}", sk.issues);
    assert_eq!(sk.ribs.len(), 20);
    let mut worst: f64 = 0.0;
    for (r, d) in sk.ribs.iter().zip(&sk.depth_points) {
        let plane = sk.planes[r.plane];
        // The plane's origin is on the trough; its across direction is the radius.
        let (xp, s) = m.coords(plane.origin);
        assert!(xp.abs() < 0.01, "origin {xp} m off the trough");
        let t = plane.origin;
        let meas = ((*d - t).dot(m.radial(s)), d.z - t.z);
        let pred = predicted_depth(r.ends.first.point.z - t.z, r.ends.last.point.z - t.z);
        let dev = (meas.0 - pred.0).hypot(meas.1 - pred.1);
        eprintln!(
            "plane at {:.0} m: depth point {meas:.1?} from the trough, closed form {pred:.1?}",
            plane.position
        );
        worst = worst.max(dev);
    }
    eprintln!("estimated depth points along the curve: worst {worst:.2} m from the closed form");
    assert!(worst < 15.0, "{worst}");
    assert_eq!(measure(&m, &sk).facing_down, 0);
}
