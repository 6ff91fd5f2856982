//! Orientations from a trace's own shape (`orient::fit_plane_windows`, the rule of V's),
//! checked against closed forms, an independent quadrature, and the demo model's known
//! truth.
//!
//! # The demo thresholds, and why they are what they are
//! Each demo contact is draped on the demo DEM (bilinear, densified at the 20 m cell
//! size, as the pipeline does), fitted with 250 m windows (default criteria: planarity
//! at least 0.01, tilt at most 3°), the undefined windows interpolated from the defined
//! ones with `interpolate_along`, and a ribbon built 300 m down-dip (rows every 50 m).
//! Measured, for top_B.1 / top_C.1 (stations, from `tests/demo_fidelity.rs`, in
//! brackets):
//!
//! | measure                               | geometry      | stations     | threshold |
//! |---------------------------------------|---------------|--------------|-----------|
//! | windows defined                       | 47% / 42%     |              | > 30%     |
//! | normal angle, defined windows, median | 2.8° / 2.0°   |              | < 5°      |
//! | normal angle, all vertices, median    | 9.4° / 10.8°  |              | < 15°     |
//! | normal angle, all vertices, p90       | 25.5° / 25.3° |              | < 35°     |
//! | distance within 100 m, median         | 9.0 / 10.9 m  |              | < 15 m    |
//! | distance within 100 m, p90            | 32.7 / 31.1 m | (8.8 / 9.2)  | < 50 m    |
//! | distance within 300 m, median         | 17.6 / 18.9 m | (5.0 / 6.6)  | < 25 m    |
//! | within 300 m, p90 minus the oracle's  | 22.3 / 31.9 m | (1.6 / 7.5)  | < 50 m    |
//!
//! What the geometry can know, and so what it must achieve:
//! - **Fold vs window.** The fold (amplitude A = 800 m, wavelength 5 km, k = 2π / 5 km)
//!   has hinges of curvature A k² = 1.26e-3 /m (radius 790 m): across a 250 m window the
//!   true normal turns by up to 250 / 790 rad = 18°, so a fit in a hinge is an average
//!   over ±9°. The limbs are nearly planar (normals vary < 3° across a window); the
//!   defined windows, mostly there, must be good to a few degrees: median **< 5°**.
//! - **Relief.** Over the limbs a window of trace crosses tens of metres of relief (up
//!   to ~100 m), and the V's fix the plane. Around the fold noses the ground is low
//!   (5–30 m of relief within a window): there a trace is nearly a structure contour,
//!   and a contour bent by the fold lies in a horizontal plane — planar, small tilt,
//!   and wrong by the fold's plunge, 25°. About a tenth of the trace is like that, so
//!   the p90 of the angle is the plunge plus half the hinge turn: 25° + 9° ≈ **35°**.
//!   Most other vertices are on limbs, defined or interpolated from a defined neighbour
//!   at most a few hundred metres away: median **< 15°** (five times a station's
//!   noise, 3°).
//! - **The DEM cell.** With a 20 m cell the draped trace is within 3 m of its horizon
//!   (`demo::tests`) and the fits see no noise to speak of: the demo fault, a true
//!   plane, is recovered to **0.25°** (measured: max 0.11°) from its defined windows
//!   (76% of them; the rest are nearly straight stretches).
//! - **Ribbons.** A plane tilted by θ from the horizon is off by about d sin θ at d
//!   down-dip, on top of the curvature term the oracle ribbon (true orientation at every
//!   vertex) carries (p90 7 m within 100 m, 39 m within 300 m). Within 100 m the rows
//!   are at 50 and 100 m: with the median tilt (10°), 75 m x sin 10° = 13 m, median
//!   **< 15 m**; the p90 tilt (25°) at the 100 m row plus the oracle's 7 m, 100 m x
//!   sin 25° + 7 m = 49 m, p90 **< 50 m**. Within 300 m the limbs dominate the median
//!   (defined windows good to ~3°, interpolated ones to ~10°, at a median row of 175 m):
//!   **< 25 m**, twice the station allowance (12 m). The worst decile, in the nose
//!   zones, exceeds the oracle's p90 by less than **50 m**, twice the station allowance
//!   (25 m): a 10° tilt at 300 m.
//!
//! A ribbon with the dip direction turned by 180°, or a horizontal one (what one knows
//! with no information), fails these checks by far (`demo_wrong_orientations_fail_*`).
//!
//! # The window
//! 250 m. It must cover enough relief for V's (a few DEM cells: 250 m is 12 cells) yet
//! stay short next to the hinges' radius of curvature (790 m), over which the plane
//! changes. On the demo (worst of the two contacts; `demo_window_choice` checks it):
//!
//! | window | angle p90 | distance p90 within 300 m |
//! |--------|-----------|---------------------------|
//! | 150 m  | 26.5°     | 79.7 m                    |
//! | 250 m  | 25.5°     | 71.1 m                    |
//! | 500 m  | 46.1°     | 96.9 m                    |
//!
//! 200 and 300 m come out close to 250 m. Shorter windows hold too little relief
//! (fewer are defined, the gaps between them grow); at 500 m the hinges turn the
//! normal by 36° within a window. The default stays 500 m: real map traces carry
//! errors of metres to tens of metres that a longer window averages, and most folds
//! are more open than the demo's.

mod common;

use std::time::Instant;

use common::percentile;
use georibbon::curve::polyline_arc_lengths;
use georibbon::demo::{DemoModel, Grid, SplitMix64};
use georibbon::orient::{
    check_window, fit_plane_windows, interpolate_along, window_controls, AlongOptions,
    GeometryOptions, Orientation, WindowFit,
};
use georibbon::ribbon::{build_ribbon, Extent, Ribbon, RibbonOptions};
use glam::{DMat3, DVec3, EulerRot};
use proptest::prelude::*;

/// The window used on the demo (see the header).
const DEMO_WINDOW: f64 = 250.0;

// ---------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------

/// Drape a map line as the pipeline does: every segment densified to at most one cell,
/// z by bilinear interpolation of the DEM (points off the DEM's centres skipped).
fn drape(dem: &Grid, pts: &[(f64, f64)]) -> Vec<DVec3> {
    let mut out = Vec::new();
    let mut push = |x: f64, y: f64| {
        if let Some(z) = dem.bilinear(x, y) {
            out.push(DVec3::new(x, y, z));
        }
    };
    push(pts[0].0, pts[0].1);
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let n = ((b.0 - a.0).hypot(b.1 - a.1) / dem.cell).ceil().max(1.0) as usize;
        for k in 1..=n {
            let t = k as f64 / n as f64;
            push(a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
        }
    }
    out
}

fn distances(truth: &DemoModel, h: usize, r: &Ribbon, max_d: f64) -> Vec<f64> {
    common::distances_to_horizon(truth, h, r, max_d)
}

/// Defined windows as interpolation controls; the orientation at every vertex.
fn interpolate_fits(pts: &[DVec3], fits: &[WindowFit]) -> Vec<Orientation> {
    let controls = window_controls(fits);
    interpolate_along(
        &polyline_arc_lengths(pts),
        &controls,
        &AlongOptions::default(),
    )
    .expect("interpolating the defined windows")
}

/// How one demo contact comes out of the geometry method.
#[derive(Debug)]
struct Fidelity {
    name: String,
    defined: f64,
    defined_angle_med: f64,
    angle_med: f64,
    angle_p90: f64,
    near_med: f64,
    near_p90: f64,
    far_med: f64,
    far_p90: f64,
    oracle_far_p90: f64,
}

/// Fit, interpolate, `tweak` the orientations (identity for the real thing), build the
/// ribbon, and measure every demo contact against its analytic horizon.
fn contact_fidelity(window: f64, tweak: impl Fn(Orientation) -> Orientation) -> Vec<Fidelity> {
    let truth = DemoModel::default();
    let dem = truth.dem();
    let opts = RibbonOptions::default()
        .with_extent(Extent::DownDip(300.0))
        .with_row_spacing(50.0);
    let mut out = Vec::new();
    for t in truth.traces(&dem) {
        let Some(h) = t.horizon else { continue };
        let pts = drape(&dem, &t.points);
        check_window(window, dem.cell).unwrap();
        let fits =
            fit_plane_windows(&pts, &GeometryOptions::default().with_window(window)).unwrap();
        let orientations: Vec<Orientation> = interpolate_fits(&pts, &fits)
            .into_iter()
            .map(&tweak)
            .collect();
        let true_o: Vec<Orientation> = pts.iter().map(|p| truth.fold.orientation(*p)).collect();
        let angles: Vec<f64> = orientations
            .iter()
            .zip(&true_o)
            .map(|(o, t)| o.angle_to_deg(t))
            .collect();
        let defined_angles: Vec<f64> = fits
            .iter()
            .zip(&true_o)
            .filter_map(|(f, t)| f.orientation.map(|o| o.angle_to_deg(t)))
            .collect();
        let ribbon = build_ribbon(&pts, &orientations, &opts).unwrap();
        let oracle = build_ribbon(&pts, &true_o, &opts).unwrap();
        let near = distances(&truth, h, &ribbon, 100.0);
        let far = distances(&truth, h, &ribbon, 300.0);
        out.push(Fidelity {
            name: t.name.clone(),
            defined: defined_angles.len() as f64 / fits.len() as f64,
            defined_angle_med: percentile(&defined_angles, 0.5),
            angle_med: percentile(&angles, 0.5),
            angle_p90: percentile(&angles, 0.9),
            near_med: percentile(&near, 0.5),
            near_p90: percentile(&near, 0.9),
            far_med: percentile(&far, 0.5),
            far_p90: percentile(&far, 0.9),
            oracle_far_p90: percentile(&distances(&truth, h, &oracle, 300.0), 0.9),
        });
    }
    out
}

/// Does `f` pass every threshold of the header? The failed checks, named.
fn failed_checks(f: &Fidelity) -> Vec<String> {
    let checks = [
        ("defined > 30%", f.defined > 0.3),
        (
            "defined-window angle median < 5°",
            f.defined_angle_med < 5.0,
        ),
        ("angle median < 15°", f.angle_med < 15.0),
        ("angle p90 < 35°", f.angle_p90 < 35.0),
        ("within 100 m median < 15 m", f.near_med < 15.0),
        ("within 100 m p90 < 50 m", f.near_p90 < 50.0),
        ("within 300 m median < 25 m", f.far_med < 25.0),
        (
            "within 300 m p90 < oracle + 50 m",
            f.far_p90 < f.oracle_far_p90 + 50.0,
        ),
    ];
    checks
        .iter()
        .filter(|(_, ok)| !ok)
        .map(|(name, _)| name.to_string())
        .collect()
}

/// A path along `u` in the plane through `p0` with unit normal `n`, wandering along
/// `v = n x u` by about `amp` metres.
fn wavy_on_plane(p0: DVec3, n: DVec3, count: usize, step: f64, amp: f64) -> Vec<DVec3> {
    let u = n.any_orthonormal_vector();
    let v = n.cross(u);
    (0..count)
        .map(|i| {
            let t = i as f64 * step;
            p0 + u * t + v * (amp * (t / 40.0).sin() + 0.3 * amp * (t / 17.0).cos())
        })
        .collect()
}

// ---------------------------------------------------------------------------------
// The demo: known truth
// ---------------------------------------------------------------------------------

#[test]
fn demo_contacts_from_geometry_lie_near_the_true_horizons() {
    let got = contact_fidelity(DEMO_WINDOW, |o| o);
    assert_eq!(got.len(), 3, "the three demo horizons have a contact trace");
    for f in &got {
        eprintln!(
            "{}: defined {:.0}%; normal angle defined median {:.2}°, all median {:.2}° p90 \
             {:.2}°; within 100 m median {:.2} m p90 {:.2} m; within 300 m median {:.2} m \
             p90 {:.2} m (oracle p90 {:.2} m)",
            f.name,
            100.0 * f.defined,
            f.defined_angle_med,
            f.angle_med,
            f.angle_p90,
            f.near_med,
            f.near_p90,
            f.far_med,
            f.far_p90,
            f.oracle_far_p90
        );
        let failed = failed_checks(f);
        assert!(failed.is_empty(), "{}: failed {failed:?}: {f:?}", f.name);
    }
}

#[test]
fn demo_wrong_orientations_fail_the_geometry_thresholds() {
    // The dip direction turned by 180° (wrong strike sense), and a horizontal plane
    // everywhere (no information): the thresholds above must reject both, so they
    // cannot pass by accident.
    let turned = contact_fidelity(DEMO_WINDOW, |o| {
        Orientation::from_dip_direction_deg(o.dip_deg(), (o.dip_direction_deg() + 180.0) % 360.0)
            .unwrap()
    });
    let flat = contact_fidelity(DEMO_WINDOW, |_| {
        Orientation::from_dip_direction_deg(0.0, 0.0).unwrap()
    });
    for f in turned.iter().chain(&flat) {
        let failed = failed_checks(f);
        eprintln!("{}: fails {failed:?}", f.name);
        assert!(
            failed.len() >= 5,
            "{}: a wrong orientation failed only {failed:?}: {f:?}",
            f.name
        );
    }
}

#[test]
fn demo_fault_trace_recovers_the_fault_plane() {
    // The fault is a true plane: the method's best case, with the demo's DEM and drape.
    let truth = DemoModel::default();
    let dem = truth.dem();
    let mut checked = 0;
    for t in truth.traces(&dem).iter().filter(|t| t.horizon.is_none()) {
        let pts = drape(&dem, &t.points);
        let fits =
            fit_plane_windows(&pts, &GeometryOptions::default().with_window(DEMO_WINDOW)).unwrap();
        let angles: Vec<f64> = fits
            .iter()
            .filter_map(|f| f.orientation.map(|o| o.angle_to_deg(&truth.fault)))
            .collect();
        let defined = angles.len() as f64 / fits.len() as f64;
        let worst = percentile(&angles, 1.0);
        eprintln!(
            "{}: defined {:.0}%, angle to the fault median {:.3}° max {worst:.3}°",
            t.name,
            100.0 * defined,
            percentile(&angles, 0.5)
        );
        assert!(
            defined > 0.6,
            "{}: only {defined} of the windows defined",
            t.name
        );
        assert!(
            worst < 0.25,
            "{}: a window is {worst}° off the fault",
            t.name
        );
        checked += 1;
    }
    assert!(checked > 0, "the demo has a fault trace");
}

#[test]
fn demo_window_choice() {
    // 250 m against 150 m (too little relief per window) and the 500 m default (the
    // hinges turn by 36° within a window): pooled over both contacts.
    // The choice is made for the two contacts around the demo's tight hinges (top_B,
    // top_C). top_A, added later on the eastern sheet, is printed but not pooled: there
    // the best window depends on the figure (p90 within 300 m: 500 m 53.8 m, 250 m
    // 77.5 m; angle p90: 150 m 22.5°, 250 m 24.6°) — the window suits the structure's
    // curvature and the traces' noise, which is why it is an option (real hand-digitised
    // traces want about 800 m: tests/pipeline_realdata.rs).
    let pooled = |w: f64| {
        let all = contact_fidelity(w, |o| o);
        for f in all.iter().filter(|f| f.name.starts_with("top_A")) {
            eprintln!(
                "{w} m window, {}: angle p90 {:.2}°, p90 within 300 m {:.2} m",
                f.name, f.angle_p90, f.far_p90
            );
        }
        let f: Vec<Fidelity> = all
            .into_iter()
            .filter(|f| f.name.starts_with("top_B") || f.name.starts_with("top_C"))
            .collect();
        assert_eq!(f.len(), 2, "top_B and top_C");
        let angle = f.iter().map(|f| f.angle_p90).fold(0.0, f64::max);
        let far = f.iter().map(|f| f.far_p90).fold(0.0, f64::max);
        (angle, far)
    };
    let (a250, d250) = pooled(DEMO_WINDOW);
    let (a150, d150) = pooled(150.0);
    let (a500, d500) = pooled(500.0);
    eprintln!(
        "worst angle p90 / worst p90 within 300 m: 150 m {a150:.2}° / {d150:.2} m, \
         {DEMO_WINDOW} m {a250:.2}° / {d250:.2} m, 500 m {a500:.2}° / {d500:.2} m"
    );
    // Far distances: 250 m clearly better than both; angles: clearly better than 500 m
    // (about the same as 150 m, which is not asserted).
    assert!(
        d250 < d150 - 5.0 && d250 < d500 - 5.0,
        "p90 within 300 m: {DEMO_WINDOW} m gives {d250} m, 150 m {d150} m, 500 m {d500} m"
    );
    assert!(
        a250 < a500 - 5.0,
        "angle p90: {DEMO_WINDOW} m gives {a250}°, 500 m {a500}°"
    );
}

// ---------------------------------------------------------------------------------
// Synthetic traces
// ---------------------------------------------------------------------------------

#[test]
fn fit_plane_windows_straight_stretch_is_undefined() {
    // A trace on a known plane: 1 km wavy, 2 km straight (along the strike, so still
    // in the plane), 1 km wavy. Windows wholly inside the straight stretch must be
    // undefined; all others either undefined or right. With 0.3 m of noise (in every
    // direction) the straight windows' scatter is as large as their width across the
    // trace: still undefined.
    let o = Orientation::from_dip_direction_deg(35.0, 140.0).unwrap();
    let (n, strike) = (o.normal(), o.strike_vector());
    let across = n.cross(strike);
    let p0 = DVec3::new(480_000.0, 6_900_000.0, 700.0);
    let step = 10.0;
    let mut pts = Vec::new();
    let mut straight = Vec::new();
    for i in 0..=400 {
        let t = i as f64 * step;
        let wiggle = if (1000.0..=3000.0).contains(&t) {
            0.0
        } else {
            let a = if t < 1000.0 { 1000.0 - t } else { t - 3000.0 };
            60.0 * (a / 40.0).sin().powi(2) + 20.0 * (a / 23.0).sin()
        };
        pts.push(p0 + strike * t + across * wiggle);
        straight.push((1000.0 + 0.5 * 500.0..=3000.0 - 0.5 * 500.0).contains(&t));
    }
    let mut rng = SplitMix64::new(2024);
    let noisy: Vec<DVec3> = pts
        .iter()
        .map(|p| *p + DVec3::new(rng.normal(), rng.normal(), rng.normal()) * 0.3)
        .collect();
    // Tolerances in degrees: 1e-7° is 1.7e-9 rad.
    for (label, trace, tol_deg) in [("exact", &pts, 1e-7), ("noisy", &noisy, 1.0)] {
        let fits = fit_plane_windows(trace, &GeometryOptions::default()).unwrap();
        let mut defined_wavy = 0;
        for (i, f) in fits.iter().enumerate() {
            if straight[i] {
                assert!(
                    f.orientation.is_none(),
                    "{label}: window {i} (s = {}) on the straight stretch defined: {f:?}",
                    f.s
                );
            } else if let Some(got) = f.orientation {
                defined_wavy += 1;
                let err = got.angle_to_deg(&o);
                assert!(err < tol_deg, "{label}: window {i} off by {err}°: {f:?}");
            }
        }
        assert!(
            defined_wavy > 100,
            "{label}: only {defined_wavy} wavy windows defined"
        );
    }
}

#[test]
fn fit_plane_windows_matches_a_dense_sampling_oracle() {
    // A long, unevenly sampled, non-planar trace at UTM coordinates: the sliding sums
    // (segments entering and leaving, the origin moving) must give the same fits as
    // each window integrated on its own by the midpoint rule on 1000 pieces per segment.
    let mut rng = SplitMix64::new(99);
    let mut pts = Vec::new();
    let mut t = 0.0f64;
    for _ in 0..3000 {
        pts.push(DVec3::new(
            530_000.0 + t + 40.0 * (t / 210.0).sin(),
            7_050_000.0 + 90.0 * (t / 330.0).cos() + 0.01 * t,
            900.0 + 55.0 * (t / 170.0).sin() + 15.0 * (t / 47.0).cos(),
        ));
        // Steps from 0 (a repeated vertex now and then) to 40 m.
        t += if rng.uniform() < 0.02 {
            0.0
        } else {
            rng.range(1.0, 40.0)
        };
    }
    let window = 300.0;
    let opts = GeometryOptions::default()
        .with_window(window)
        .with_max_tilt_deg(90.0)
        .with_min_planarity(0.0);
    let fits = fit_plane_windows(&pts, &opts).unwrap();
    let s = polyline_arc_lengths(&pts);
    let k = 1000;
    for i in (0..pts.len()).step_by(37) {
        let (a, b) = (s[i] - 0.5 * window, s[i] + 0.5 * window);
        let origin = pts[i];
        let (mut m0, mut m1, mut m2) = (0.0, DVec3::ZERO, DMat3::ZERO);
        for j in 0..pts.len() - 1 {
            let (u0, u1) = (s[j].max(a), s[j + 1].min(b));
            let l = s[j + 1] - s[j];
            if u1 <= u0 || l <= 0.0 {
                continue;
            }
            for q in 0..k {
                let u = u0 + (u1 - u0) * (q as f64 + 0.5) / k as f64;
                let p = pts[j] + (pts[j + 1] - pts[j]) * ((u - s[j]) / l) - origin;
                let w = (u1 - u0) / k as f64;
                m0 += w;
                m1 += p * w;
                m2 += DMat3::from_cols(p * p.x, p * p.y, p * p.z) * w;
            }
        }
        let c = m1 / m0;
        let cov = m2 * (1.0 / m0) - DMat3::from_cols(c * c.x, c * c.y, c * c.z);
        let f = &fits[i];
        assert!(
            (f.length - m0).abs() < 1e-6,
            "window {i}: length {} vs {m0}",
            f.length
        );
        assert!(
            (f.centroid - (origin + c)).length() < 1e-6,
            "window {i}: centroid {} vs {}",
            f.centroid,
            origin + c
        );
        // The fitted normal is the oracle covariance's least-variance direction: its
        // variance along the normal is the rms squared, and it is an eigenvector.
        let n = f.orientation.expect("defined").normal();
        let along = n.dot(cov * n);
        assert!(
            (along.max(0.0).sqrt() - f.rms).abs() < 1e-5 * f.spread[0],
            "window {i}: rms {} vs oracle {}",
            f.rms,
            along.sqrt()
        );
        let resid = (cov * n - n * along).length();
        assert!(
            resid < 1e-6 * f.spread[0] * f.spread[0],
            "window {i}: normal is not an oracle eigenvector (residual {resid})"
        );
        let trace = cov.x_axis.x + cov.y_axis.y + cov.z_axis.z;
        let spread2: f64 = f.spread.iter().map(|x| x * x).sum();
        assert!(
            (trace - spread2).abs() < 1e-6 * trace,
            "window {i}: total variance {spread2} vs oracle {trace}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Rigid motions move the fits with the trace: planes rotate with it; planarity,
    /// tilt, rms and the spreads do not change; planarity stays in [0, 1] and tilt in
    /// [0, 45].
    #[test]
    fn fit_plane_windows_is_rigid_motion_equivariant(
        seed in any::<u64>(),
        yaw in -3.2f64..3.2, pitch in -1.6f64..1.6, roll in -3.2f64..3.2,
        tx in -1e6f64..1e6, ty in -1e6f64..1e6, tz in -2e3f64..2e3,
    ) {
        let mut rng = SplitMix64::new(seed);
        let (fa, fb) = (rng.range(50.0, 400.0), rng.range(50.0, 400.0));
        let fc = rng.range(30.0, 200.0);
        let (aa, ab) = (rng.range(5.0, 80.0), rng.range(1.0, 40.0));
        let mut t = 0.0;
        let pts: Vec<DVec3> = (0..200)
            .map(|_| {
                t += rng.range(2.0, 30.0);
                let z = ab * (t / fb).cos() + 0.3 * ab * (t / fc).sin();
                DVec3::new(t, aa * (t / fa).sin(), z)
            })
            .collect();
        let r = DMat3::from_euler(EulerRot::ZXY, yaw, pitch, roll);
        let shift = DVec3::new(tx, ty, tz);
        let moved: Vec<DVec3> = pts.iter().map(|p| r * *p + shift).collect();
        let opts = GeometryOptions::default()
            .with_window(250.0)
            .with_max_tilt_deg(90.0)
            .with_min_planarity(0.0);
        let a = fit_plane_windows(&pts, &opts).unwrap();
        let b = fit_plane_windows(&moved, &opts).unwrap();
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            prop_assert!((0.0..=1.0).contains(&x.planarity), "planarity {}", x.planarity);
            prop_assert!(
                (0.0..=45.0 + 1e-12).contains(&x.tilt_deg) || x.tilt_deg == 90.0,
                "tilt {}", x.tilt_deg
            );
            let scale = x.spread[0];
            for k in 0..3 {
                prop_assert!((x.spread[k] - y.spread[k]).abs() < 1e-6 * scale.max(1.0),
                    "window {}: spread {:?} vs {:?}", i, x.spread, y.spread);
            }
            prop_assert!((x.planarity - y.planarity).abs() < 1e-6, "window {}", i);
            prop_assert!(
                (r * x.centroid + shift - y.centroid).length() < 1e-6,
                "window {}: centroid {} vs {}", i, r * x.centroid + shift, y.centroid
            );
            // The plane is well conditioned only when the two smallest spreads differ.
            if x.spread[1] - x.spread[2] > 1e-3 * scale {
                let (nx, ny) = (x.orientation.unwrap().normal(), y.orientation.unwrap().normal());
                let err = (r * nx).cross(ny).length();
                prop_assert!((x.tilt_deg - y.tilt_deg).abs() < 1e-3, "window {}", i);
                prop_assert!(
                    err < 1e-6,
                    "window {}: plane off by {} (spreads {:?})", i, err, x.spread
                );
            }
        }
    }
}

// ---------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------

#[test]
fn fit_plane_windows_errors_name_the_problem() {
    let o = Orientation::from_dip_direction_deg(20.0, 90.0).unwrap();
    let mut pts = wavy_on_plane(DVec3::new(5e5, 7e6, 100.0), o.normal(), 50, 10.0, 20.0);
    let opts = GeometryOptions::default();
    assert!(fit_plane_windows(&pts, &opts).is_ok());
    for w in [0.0, -1.0, f64::NAN] {
        let e = fit_plane_windows(&pts, &opts.with_window(w))
            .unwrap_err()
            .to_string();
        assert!(e.contains("window") && e.contains("> 0"), "window {w}: {e}");
    }
    pts[17].y = f64::NAN;
    let e = fit_plane_windows(&pts, &opts).unwrap_err().to_string();
    assert!(e.contains("vertex 17") && e.contains("NaN"), "{e}");
    let e = fit_plane_windows(&pts[..1], &opts).unwrap_err().to_string();
    assert!(e.contains("at least 2") && e.contains("got 1"), "{e}");
    // A window shorter than the drape spacing.
    let e = check_window(20.0, 30.0).unwrap_err().to_string();
    assert_eq!(
        e,
        "window 20 m is shorter than the drape spacing 30 m: a window must span several \
         trace vertices"
    );
    let e = check_window(12.5, 20.0).unwrap_err().to_string();
    assert!(e.contains("12.5 m") && e.contains("20 m"), "{e}");
    assert!(check_window(500.0, 20.0).is_ok());
    let e = georibbon::Error::from(check_window(-3.0, 20.0).unwrap_err()).to_string();
    assert!(e.contains("-3"), "{e}");
}

// ---------------------------------------------------------------------------------
// Performance
// ---------------------------------------------------------------------------------

/// `cargo test --release --test orient_geometry -- --ignored --nocapture`
#[test]
#[ignore]
fn fit_plane_windows_one_million_vertices() {
    let o = Orientation::from_dip_direction_deg(32.0, 75.0).unwrap();
    let p0 = DVec3::new(450_000.0, 6_800_000.0, 1200.0);
    let n = 1_000_000;
    let u = o.normal().any_orthonormal_vector();
    let v = o.normal().cross(u);
    let mut rng = SplitMix64::new(1);
    let mut t = 0.0;
    let pts: Vec<DVec3> = (0..n)
        .map(|_| {
            t += rng.range(5.0, 25.0);
            p0 + u * t + v * (50.0 * (t / 130.0).sin() + 20.0 * (t / 41.0).cos())
        })
        .collect();
    let opts = GeometryOptions::default();
    let start = Instant::now();
    let fits = fit_plane_windows(&pts, &opts).unwrap();
    let secs = start.elapsed().as_secs_f64();
    eprintln!(
        "fit_plane_windows: {n} vertices ({:.0} km of trace), window {} m: {secs:.3} s \
         ({:.0} ns per vertex)",
        t / 1000.0,
        opts.window,
        secs * 1e9 / n as f64
    );
    assert_eq!(fits.len(), n);
    let worst = fits
        .iter()
        .map(|f| {
            f.orientation
                .expect("defined")
                .normal()
                .cross(o.normal())
                .length()
        })
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "a window is off the plane by {worst} rad");
}
