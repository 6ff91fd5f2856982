//! Interpolation of orientations along a line: the shape-preserving spherical method
//! against its stated bound on generated traces, the C2 option's overshoot, the decay
//! extrapolation, control distances and departures.

use georibbon::demo::SplitMix64;
use georibbon::orient::{
    control_distances, departures, interpolate_along, AlongOptions, Extrapolation, Interpolation,
    KnotSpacing, Orientation, OrientedSample, SPHERICAL_TOLERANCE_DEG,
};
use glam::DVec3;

/// Angle between unit vectors, radians in [0, π], with polarity.
fn ang(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

fn smp(s: f64, dip: f64, dd: f64) -> OrientedSample {
    OrientedSample {
        s,
        orientation: Orientation::from_dip_direction_deg(dip, dd).unwrap(),
    }
}

/// A normal tilted `tilt` degrees from up (past 90: overturned) towards azimuth `az`.
fn tilted(tilt: f64, az: f64) -> DVec3 {
    let (st, ct) = tilt.to_radians().sin_cos();
    let (sa, ca) = az.to_radians().sin_cos();
    DVec3::new(st * sa, st * ca, ct)
}

/// The three stations of the defect report: 0 m, 300 m and 10 km along a straight trace.
fn three_stations() -> [OrientedSample; 3] {
    [
        smp(0.0, 30.0, 0.0),
        smp(300.0, 12.0, 60.0),
        smp(10_000.0, 30.0, 0.0),
    ]
}

#[test]
fn spherical_three_uneven_stations_stay_within_their_span() {
    let samples = three_stations();
    let at: Vec<f64> = (0..=10_000).map(|i| i as f64).collect();
    let got = interpolate_along(&at, &samples, &AlongOptions::default()).unwrap();
    let mut max_dip: f64 = 0.0;
    for (s, o) in at.iter().zip(&got) {
        let dip = o.dip_deg();
        max_dip = max_dip.max(dip);
        assert!(
            (12.0 - 1e-9..=30.0 + 1e-9).contains(&dip),
            "spherical at s = {s}: dip {dip} outside [12, 30]"
        );
        assert!(!o.is_overturned(), "spherical at s = {s}: overturned {o:?}");
        // Dip directions between 000 and 060.
        let dd = o.dip_direction_deg();
        assert!(
            dd <= 60.0 + 1e-9 || dd >= 360.0 - 1e-9,
            "at s = {s}: dd {dd}"
        );
    }
    assert!(departures(&at, &samples, &got, SPHERICAL_TOLERANCE_DEG).is_empty());
    assert!((got[300].dip_deg() - 12.0).abs() < 1e-9);
}

#[test]
fn c2_three_uneven_stations_overshoot_and_departures_report_it() {
    let samples = three_stations();
    let at: Vec<f64> = (0..=10_000).map(|i| i as f64).collect();
    let opts = AlongOptions::default().with_interpolation(Interpolation::C2);
    let got = interpolate_along(&at, &samples, &opts).unwrap();
    let (worst_s, worst) = at
        .iter()
        .zip(&got)
        .max_by(|a, b| a.1.dip_deg().total_cmp(&b.1.dip_deg()))
        .unwrap();
    // The defect as reported: dip about 57 toward about 151 in the long span.
    assert!(
        (worst.dip_deg() - 57.0).abs() < 1.0 && (worst.dip_direction_deg() - 151.0).abs() < 2.0,
        "C2 worst at s = {worst_s}: dip {} toward {}",
        worst.dip_deg(),
        worst.dip_direction_deg()
    );
    let d = departures(&at, &samples, &got, georibbon::orient::DEPARTURE_WARN_DEG);
    assert_eq!(d.len(), 1, "{d:?}");
    assert_eq!((d[0].before, d[0].after), (300.0, 10_000.0), "{d:?}");
    assert!(d[0].excess_deg > 30.0, "{d:?}");
    // The reported excess is the real one at the reported position.
    let i = d[0].s as usize;
    let n = got[i].normal();
    let (a, b) = (
        samples[1].orientation.normal(),
        samples[2].orientation.normal(),
    );
    let want = (ang(n, a).max(ang(n, b)) - ang(a, b)).to_degrees();
    assert!((d[0].excess_deg - want).abs() < 1e-12, "{d:?} vs {want}");
}

/// A random trace: 2-12 controls at very uneven positions, dips 0-89 (some exactly 0),
/// dip directions within 120 degrees, and in some traces overturned controls — either a
/// consistent overturned limb (normals tilted past the horizontal, close to their
/// steep upright neighbours) or arbitrary reversals (spans of 90 degrees or more).
fn random_trace(rng: &mut SplitMix64) -> Vec<OrientedSample> {
    let m = 2 + (rng.uniform() * 11.0) as usize;
    let mode = rng.uniform();
    let az0 = rng.range(0.0, 360.0);
    let mut s = rng.range(-5000.0, 5000.0);
    let limb = (rng.uniform() * m as f64) as usize;
    let mut out = Vec::with_capacity(m);
    for i in 0..m {
        let az = az0 + rng.range(-60.0, 60.0);
        let mut tilt = if rng.uniform() < 0.1 {
            0.0
        } else {
            rng.range(0.0, 89.0)
        };
        if mode > 0.6 && mode <= 0.85 && i >= limb && i < limb + 3 {
            // Overturned limb: steep, past vertical.
            tilt = rng.range(91.0, 120.0);
        } else if mode > 0.85 && rng.uniform() < 0.3 {
            tilt = 180.0 - rng.range(0.0, 89.0);
        }
        let n = tilted(tilt, az);
        out.push(OrientedSample {
            s,
            orientation: Orientation::from_normal(n).unwrap(),
        });
        // Gaps from 1 cm to 10 km, log-uniform.
        s += 10f64.powf(rng.range(-2.0, 4.0));
    }
    // In any order.
    if rng.uniform() < 0.5 {
        out.reverse();
    }
    out
}

#[test]
fn spherical_generated_traces_keep_the_bound_and_are_c1() {
    let mut rng = SplitMix64::new(0x5eed_a10e);
    let fractions = [
        1e-12,
        1e-9,
        1e-6,
        1e-4,
        1e-3,
        0.01,
        0.05,
        0.1,
        0.2,
        0.3,
        0.4,
        0.5,
        0.6,
        0.7,
        0.8,
        0.9,
        0.95,
        0.99,
        0.999,
        1.0 - 1e-6,
        1.0 - 1e-9,
    ];
    let tol = SPHERICAL_TOLERANCE_DEG.to_radians();
    let mut max_excess: f64 = 0.0;
    let (mut spans, mut wide, mut c1_checks) = (0, 0, 0);
    for case in 0..500 {
        let samples = random_trace(&mut rng);
        let mut ctl: Vec<(f64, DVec3)> = samples
            .iter()
            .map(|s| (s.s, s.orientation.normal()))
            .collect();
        ctl.sort_by(|a, b| a.0.total_cmp(&b.0));
        let m = ctl.len();
        let (first, last) = (ctl[0], ctl[m - 1]);
        // Positions: the controls, many between each pair, random ones, beyond the ends.
        let mut at: Vec<f64> = ctl.iter().map(|c| c.0).collect();
        for w in ctl.windows(2) {
            let h = w[1].0 - w[0].0;
            at.extend(fractions.iter().map(|f| w[0].0 + f * h));
            at.extend((0..20).map(|_| w[0].0 + rng.uniform() * h));
        }
        at.extend([first.0 - 1e-3, first.0 - 1e4, last.0 + 0.5, last.0 + 1e5]);
        for knots in [KnotSpacing::ArcLength, KnotSpacing::Uniform] {
            let opts = AlongOptions::default().with_knots(knots);
            let got = interpolate_along(&at, &samples, &opts).unwrap();
            // The same values whatever the order of the positions (span cursor vs search).
            let rev: Vec<f64> = at.iter().rev().copied().collect();
            let got_rev = interpolate_along(&rev, &samples, &opts).unwrap();
            assert!(
                got.iter().eq(got_rev.iter().rev()),
                "case {case}: order matters"
            );
            for (&s, o) in at.iter().zip(&got) {
                let n = o.normal();
                let ctx = || format!("case {case} {knots:?} at s = {s}, controls {ctl:?}");
                assert!(
                    (n.length() - 1.0).abs() < 1e-12,
                    "{}: |n| = {}",
                    ctx(),
                    n.length()
                );
                if let Some(c) = ctl.iter().find(|c| c.0 == s) {
                    let d = (n - c.1).length();
                    assert!(d < 1e-12, "{}: off the control by {d}", ctx());
                } else if s < first.0 {
                    assert!((n - first.1).length() < 1e-12, "{}: not held", ctx());
                } else if s > last.0 {
                    assert!((n - last.1).length() < 1e-12, "{}: not held", ctx());
                } else {
                    let j = ctl.partition_point(|c| c.0 <= s);
                    let (a, b) = (ctl[j - 1].1, ctl[j].1);
                    let th = ang(a, b);
                    let excess = ang(n, a).max(ang(n, b)) - th;
                    max_excess = max_excess.max(excess);
                    assert!(
                        excess <= tol,
                        "{}: {excess:e} rad outside the span of {a:?} and {b:?}",
                        ctx()
                    );
                    if a.dot(b) > 0.0 {
                        assert!(
                            n.dot(a) > 0.0 && n.dot(b) > 0.0,
                            "{}: polarity flips",
                            ctx()
                        );
                    }
                    if knots == KnotSpacing::ArcLength
                        && s == ctl[j - 1].0 + 0.5 * (ctl[j].0 - ctl[j - 1].0)
                    {
                        spans += 1;
                        if th >= std::f64::consts::FRAC_PI_2 {
                            wide += 1;
                        }
                    }
                }
            }
            assert!(departures(&at, &samples, &got, SPHERICAL_TOLERANCE_DEG).is_empty());
        }
        // C1 in arc length: one-sided finite differences agree across every interior
        // control (at the ends the held extrapolation stops the rotation).
        let eval = |s: &[f64]| -> Vec<DVec3> {
            interpolate_along(s, &samples, &AlongOptions::default())
                .unwrap()
                .iter()
                .map(|o| o.normal())
                .collect()
        };
        for i in 1..m.saturating_sub(1) {
            let hl = if i > 0 {
                ctl[i].0 - ctl[i - 1].0
            } else {
                f64::INFINITY
            };
            let hr = if i + 1 < m {
                ctl[i + 1].0 - ctl[i].0
            } else {
                f64::INFINITY
            };
            let rate_l = if i > 0 {
                ang(ctl[i - 1].1, ctl[i].1) / hl
            } else {
                0.0
            };
            let rate_r = if i + 1 < m {
                ang(ctl[i].1, ctl[i + 1].1) / hr
            } else {
                0.0
            };
            let delta = 1e-6 * hl.min(hr);
            let s = ctl[i].0;
            let v = eval(&[s - delta, s, s + delta]);
            let (tl, tr) = ((v[1] - v[0]) / delta, (v[2] - v[1]) / delta);
            // The one-sided differences err by delta/2 |n''|, and |n''| of a span is
            // below 60 θ / h²; rounding adds about 1e-15 / delta.
            let bound = 30.0 * 1e-6 * (rate_l + rate_r) + 4e-15 / delta;
            assert!(
                (tl - tr).length() <= bound,
                "case {case}: kink at control {i} (s = {s}): left {tl:?} right {tr:?}, bound {bound:e}, controls {ctl:?}"
            );
            c1_checks += 1;
        }
    }
    eprintln!(
        "max excess {max_excess:e} rad over {spans} spans ({wide} of 90 degrees or more), \
         {c1_checks} C1 checks"
    );
    assert!(
        wide > 0 && spans > 2000,
        "the generator covers wide spans: {wide} of {spans}"
    );
}

#[test]
fn decay_reaches_the_mean_at_the_decay_distance_and_is_halfway_at_half() {
    let samples = three_stations();
    let normals: Vec<DVec3> = samples.iter().map(|s| s.orientation.normal()).collect();
    let mean = normals.iter().copied().sum::<DVec3>().normalize();
    let (first, last) = (normals[0], normals[2]);
    let d = 800.0;
    for method in [Interpolation::Spherical, Interpolation::C2] {
        let opts = AlongOptions::default()
            .with_interpolation(method)
            .with_extrapolation(Extrapolation::Decay)
            .with_decay_distance(d);
        let at = [
            -2.0 * d,
            -d,
            -d / 2.0,
            0.0,
            10_000.0,
            10_000.0 + d / 2.0,
            10_000.0 + d,
            10_000.0 + 3.0 * d,
        ];
        let got: Vec<DVec3> = interpolate_along(&at, &samples, &opts)
            .unwrap()
            .iter()
            .map(|o| o.normal())
            .collect();
        let ctx = format!("{method:?}, mean {mean:?}, got {got:?}");
        for i in [0, 1, 6, 7] {
            assert!(
                (got[i] - mean).length() < 1e-12,
                "{ctx}: at {} not the mean",
                at[i]
            );
        }
        assert!((got[3] - first).length() < 1e-12, "{ctx}");
        assert!((got[4] - last).length() < 1e-12, "{ctx}");
        for (n, end) in [(got[2], first), (got[5], last)] {
            let whole = ang(end, mean);
            assert!(whole > 1e-3, "{ctx}: the test needs a rotation");
            // On the great-circle arc, and halfway along it.
            assert!(
                (ang(end, n) + ang(n, mean) - whole).abs() < 1e-12,
                "{ctx}: off the arc"
            );
            assert!(
                (ang(end, n) - whole / 2.0).abs() < 1e-12,
                "{ctx}: not halfway"
            );
        }
    }
    // Between the end and the decay distance the rotation grows monotonically.
    let opts = AlongOptions::default()
        .with_extrapolation(Extrapolation::Decay)
        .with_decay_distance(d);
    // The decay starts and ends at rest (so it joins the held end smoothly). One-sided
    // differences over 1 mm err by 0.5 mm times the angular acceleration (at most
    // 6 × 0.3 rad / d² in the decay), far below the mid-decay speed of 1.5 × 0.3 / d.
    let delta = 1e-3;
    let speeds: Vec<f64> = [10_000.0, 10_000.0 + d - delta, 10_000.0 + d]
        .iter()
        .map(|&s| {
            let n = interpolate_along(&[s, s + delta], &samples, &opts).unwrap();
            ang(n[0].normal(), n[1].normal()) / delta
        })
        .collect();
    let mid = {
        let n = interpolate_along(
            &[10_000.0 + d / 2.0, 10_000.0 + d / 2.0 + delta],
            &samples,
            &opts,
        )
        .unwrap();
        ang(n[0].normal(), n[1].normal()) / delta
    };
    assert!(mid > 1.4 * ang(last, mean) / d, "mid-decay speed {mid}");
    for v in &speeds {
        assert!(*v < 1e-8, "speeds at the joins {speeds:?} vs {mid}");
    }
    let at: Vec<f64> = (0..=100).map(|i| 10_000.0 + i as f64 * d / 100.0).collect();
    let got = interpolate_along(&at, &samples, &opts).unwrap();
    for w in got.windows(2) {
        assert!(ang(last, w[1].normal()) >= ang(last, w[0].normal()) - 1e-15);
    }
}

#[test]
fn decay_holds_when_the_controls_cancel() {
    // Three normals 120 degrees apart summing to zero: no mean orientation, so hold.
    let h = 3f64.sqrt() / 2.0;
    let normals = [
        DVec3::Z,
        DVec3::new(h, 0.0, -0.5),
        DVec3::new(-h, 0.0, -0.5),
    ];
    let samples: Vec<OrientedSample> = normals
        .iter()
        .enumerate()
        .map(|(i, &n)| OrientedSample {
            s: 100.0 * i as f64,
            orientation: Orientation::from_normal(n).unwrap(),
        })
        .collect();
    let opts = AlongOptions::default()
        .with_extrapolation(Extrapolation::Decay)
        .with_decay_distance(50.0);
    let got = interpolate_along(&[-500.0, -25.0, 225.0, 900.0], &samples, &opts).unwrap();
    for (i, want) in [
        (0, normals[0]),
        (1, normals[0]),
        (2, normals[2]),
        (3, normals[2]),
    ] {
        assert!((got[i].normal() - want).length() < 1e-12, "{i}: {got:?}");
    }
    // A mean opposite the first normal (straight down, from two overturned controls):
    // the first end is held, the last decays to it.
    let normals = [
        DVec3::Z,
        DVec3::new(0.6, 0.0, -0.8),
        DVec3::new(-0.6, 0.0, -0.8),
    ];
    let samples: Vec<OrientedSample> = normals
        .iter()
        .enumerate()
        .map(|(i, &n)| OrientedSample {
            s: 100.0 * i as f64,
            orientation: Orientation::from_normal(n).unwrap(),
        })
        .collect();
    let got = interpolate_along(&[-500.0, 900.0], &samples, &opts).unwrap();
    assert!((got[0].normal() - DVec3::Z).length() < 1e-12, "{got:?}");
    assert!((got[1].normal() + DVec3::Z).length() < 1e-12, "{got:?}");
}

#[test]
fn control_distances_match_a_linear_scan() {
    let mut rng = SplitMix64::new(0xd157);
    for case in 0..300 {
        let m = (rng.uniform() * 20.0) as usize;
        let mut controls: Vec<f64> = (0..m).map(|_| rng.range(-1e4, 1e4)).collect();
        if m > 2 {
            controls[1] = controls[0]; // a duplicate
        }
        let mut at: Vec<f64> = (0..200).map(|_| rng.range(-2e4, 2e4)).collect();
        at.extend(controls.iter().copied()); // exactly at controls
        let got = control_distances(&at, &controls);
        assert_eq!(got.len(), at.len());
        for (s, d) in at.iter().zip(&got) {
            let want = controls
                .iter()
                .map(|c| (s - c).abs())
                .fold(f64::INFINITY, f64::min);
            assert_eq!(*d, want, "case {case} at {s}, controls {controls:?}");
        }
    }
    assert!(control_distances(&[1.0, -3.0], &[])
        .iter()
        .all(|d| d.is_infinite()));
    assert!(control_distances(&[f64::NAN], &[1.0])[0].is_nan());
    assert_eq!(control_distances(&[2.0], &[f64::NAN, 5.0]), vec![3.0]);
}

#[test]
fn departures_one_per_span_at_its_worst() {
    let up = Orientation::from_dip_direction_deg(0.0, 0.0).unwrap();
    let samples = [
        OrientedSample {
            s: 0.0,
            orientation: up,
        },
        OrientedSample {
            s: 10.0,
            orientation: up,
        },
        OrientedSample {
            s: 20.0,
            orientation: up,
        },
        OrientedSample {
            s: f64::NAN,
            orientation: up,
        }, // skipped
    ];
    let tilt = |deg: f64| Orientation::from_dip_direction_deg(deg, 45.0).unwrap();
    let at = [-1.0, 2.0, 5.0, 7.0, 10.0, 15.0, 25.0];
    let got = [
        tilt(50.0),
        tilt(10.0),
        tilt(20.0),
        tilt(15.0),
        tilt(40.0),
        tilt(1.0),
        tilt(60.0),
    ];
    let d = departures(&at, &samples, &got, 0.5);
    assert_eq!(d.len(), 2, "{d:?}");
    assert_eq!((d[0].s, d[0].before, d[0].after), (5.0, 0.0, 10.0), "{d:?}");
    assert!((d[0].excess_deg - 20.0).abs() < 1e-12, "{d:?}");
    assert_eq!(
        (d[1].s, d[1].before, d[1].after),
        (15.0, 10.0, 20.0),
        "{d:?}"
    );
    assert!((d[1].excess_deg - 1.0).abs() < 1e-12, "{d:?}");
    assert_eq!(departures(&at, &samples, &got, 25.0), vec![]);
    // A polarity reversal is an excess of 180 degrees.
    let d = departures(&[3.0], &samples, &[up.reversed()], 1.0);
    assert!((d[0].excess_deg - 180.0).abs() < 1e-12, "{d:?}");
    assert!(departures(&at, &samples[..1], &got, 0.0).is_empty());
}

#[test]
fn horizontal_controls_interpolate_like_any_other() {
    let samples = [
        smp(0.0, 0.0, 0.0),
        smp(100.0, 30.0, 45.0),
        smp(250.0, 0.0, 200.0),
    ];
    let at: Vec<f64> = (0..=250).map(|i| i as f64).collect();
    for method in [Interpolation::Spherical, Interpolation::C2] {
        let opts = AlongOptions::default().with_interpolation(method);
        let got = interpolate_along(&at, &samples, &opts).unwrap();
        for (s, o) in at.iter().zip(&got) {
            assert!(o.normal().is_finite() && (o.normal().length() - 1.0).abs() < 1e-12);
            if method == Interpolation::Spherical {
                assert!(o.dip_deg() <= 30.0 + 1e-9, "at {s}: {o:?}");
                // Horizontal to dip 30 toward 045: the dip direction stays 045.
                if *s > 0.0 && *s < 250.0 {
                    assert!((o.dip_direction_deg() - 45.0).abs() < 1e-9, "at {s}: {o:?}");
                }
            }
        }
        assert!((got[0].normal() - DVec3::Z).length() < 1e-15);
        assert!((got[250].normal() - DVec3::Z).length() < 1e-15);
    }
    // All horizontal: exactly up everywhere.
    let flat = [
        smp(0.0, 0.0, 0.0),
        smp(7.0, 0.0, 90.0),
        smp(9.0, 0.0, 300.0),
    ];
    let got = interpolate_along(&[-1.0, 3.0, 8.0, 20.0], &flat, &AlongOptions::default()).unwrap();
    assert!(got.iter().all(|o| o.normal() == DVec3::Z), "{got:?}");
}

#[test]
fn interpolate_along_rejects_bad_input_naming_it() {
    let ok = three_stations();
    let def = AlongOptions::default();
    let msg =
        |r: Result<Vec<Orientation>, georibbon::orient::OrientError>| r.unwrap_err().to_string();
    assert!(msg(interpolate_along(&[1.0], &[], &def)).contains("no orientation samples"));
    let mut nan = ok;
    nan[1].s = f64::NAN;
    assert!(msg(interpolate_along(&[1.0], &nan, &def)).contains("NaN"));
    let e = msg(interpolate_along(&[1.0, f64::INFINITY], &ok, &def));
    assert!(e.contains("inf") && e.contains("not finite"), "{e}");
    let e = msg(interpolate_along(&[f64::NAN], &ok, &def));
    assert!(e.contains("NaN"), "{e}");
    // Opposite neighbours: an error for both methods, naming the positions.
    let up = smp(0.0, 20.0, 10.0);
    let down = OrientedSample {
        s: 10.0,
        orientation: up.orientation.reversed(),
    };
    let e = msg(interpolate_along(&[5.0], &[up, down], &def));
    assert!(
        e.contains("opposite") && e.contains("s = 0.000 m and s = 10.000 m"),
        "{e}"
    );
    let c2 = def.with_interpolation(Interpolation::C2);
    let e = msg(interpolate_along(&[5.0], &[up, down], &c2));
    assert!(e.contains("opposite") && e.contains("s = 5.000 m"), "{e}");
    // Opposite at the same position.
    let same = OrientedSample { s: 0.0, ..down };
    let e = msg(interpolate_along(&[5.0], &[up, same], &def));
    assert!(e.contains("same position s = 0.000 m"), "{e}");
    // Decay needs a finite positive distance; Hold ignores it.
    for bad in [0.0, -5.0, f64::NAN, f64::INFINITY] {
        let opts = def
            .with_extrapolation(Extrapolation::Decay)
            .with_decay_distance(bad);
        let e = msg(interpolate_along(&[1.0], &ok, &opts));
        assert!(e.contains(&format!("decay distance {bad} m")), "{e}");
        assert!(interpolate_along(&[1.0], &ok, &def.with_decay_distance(bad)).is_ok());
    }
}

#[test]
fn interpolation_and_extrapolation_names() {
    let de = |s: &str| serde_json::from_str::<Interpolation>(&format!("{s:?}")).unwrap();
    assert_eq!(de("spherical"), Interpolation::Spherical);
    assert_eq!(de("c2"), Interpolation::C2);
    let de = |s: &str| serde_json::from_str::<Extrapolation>(&format!("{s:?}")).unwrap();
    assert_eq!(de("hold"), Extrapolation::Hold);
    assert_eq!(de("decay"), Extrapolation::Decay);
    assert_eq!(Interpolation::default(), Interpolation::Spherical);
    assert_eq!(Extrapolation::default(), Extrapolation::Hold);
    #[cfg(feature = "cli")]
    {
        use clap::ValueEnum;
        let names = |v: &[Interpolation]| -> Vec<String> {
            v.iter()
                .map(|x| x.to_possible_value().unwrap().get_name().to_string())
                .collect()
        };
        assert_eq!(names(Interpolation::value_variants()), ["spherical", "c2"]);
        let names: Vec<String> = Extrapolation::value_variants()
            .iter()
            .map(|x| x.to_possible_value().unwrap().get_name().to_string())
            .collect();
        assert_eq!(names, ["hold", "decay"]);
    }
}
