//! Property tests for orientations and ribbons on random inputs.

use georibbon::orient::{
    interpolate_along, AlongOptions, Interpolation, KnotSpacing, Orientation, OrientedSample,
    SPHERICAL_TOLERANCE_DEG,
};
use georibbon::ribbon::{build_ribbon, trim_folds, Extent, RibbonOptions, Sweep, WidthMode};
use glam::DVec3;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn orientation_round_trips(dip in 0.0f64..=89.9, dd in 0.0f64..360.0, ot in any::<bool>()) {
        let o = Orientation::from_dip_direction_deg(dip, dd).unwrap().with_overturned(ot);
        prop_assert!((o.normal().length() - 1.0).abs() < 1e-14);
        prop_assert!((o.dip_deg() - dip).abs() < 1e-9, "dip {} vs {}", o.dip_deg(), dip);
        if dip > 1e-6 {
            let diff = ((o.dip_direction_deg() - dd + 540.0) % 360.0 - 180.0).abs();
            prop_assert!(diff < 1e-8, "dd {} vs {}", o.dip_direction_deg(), dd);
        }
        prop_assert_eq!(o.is_overturned(), ot && dip < 90.0);
        // Strike (right-hand rule) gives the same plane.
        let s = Orientation::from_strike_dip_deg((dd + 270.0) % 360.0, dip).unwrap();
        prop_assert!(s.angle_to_deg(&o) < 1e-9);
        // The dip vector is in the plane, points down, and has the dip's plunge.
        let d = o.dip_vector();
        prop_assert!(d.dot(o.normal()).abs() < 1e-12);
        prop_assert!((-d.z - dip.to_radians().sin()).abs() < 1e-12);
    }

    #[test]
    fn interpolation_is_unit_and_hits_the_stations(
        raw in prop::collection::vec((0.0f64..80.0, 60.0f64..120.0), 1..8),
        uniform in any::<bool>(),
        c2 in any::<bool>(),
    ) {
        let samples: Vec<OrientedSample> = raw.iter().enumerate().map(|(i, (dip, dd))| OrientedSample {
            s: 37.0 * i as f64 + 5.0,
            orientation: Orientation::from_dip_direction_deg(*dip, *dd).unwrap(),
        }).collect();
        let at: Vec<f64> = (0..100).map(|i| i as f64 * 3.3).collect();
        let knots = if uniform { KnotSpacing::Uniform } else { KnotSpacing::ArcLength };
        let method = if c2 { Interpolation::C2 } else { Interpolation::Spherical };
        let opts = AlongOptions::default().with_knots(knots).with_interpolation(method);
        let got = interpolate_along(&at, &samples, &opts).unwrap();
        for o in &got {
            prop_assert!((o.normal().length() - 1.0).abs() < 1e-12);
        }
        let at_s: Vec<f64> = samples.iter().map(|s| s.s).collect();
        let hit = interpolate_along(&at_s, &samples, &opts).unwrap();
        for (h, s) in hit.iter().zip(&samples) {
            prop_assert!((h.normal() - s.orientation.normal()).length() < 1e-9);
        }
    }

    #[test]
    fn spherical_interpolation_stays_within_each_span(
        raw in prop::collection::vec((0.0f64..89.0, -60.0f64..60.0, -2.0f64..4.0, any::<bool>()), 2..10),
        dd0 in 0.0f64..360.0,
        fractions in prop::collection::vec(0.0f64..1.0, 1..30),
    ) {
        // Gaps of 1 cm to 10 km; overturned controls anywhere.
        let mut s = 0.0;
        let samples: Vec<OrientedSample> = raw.iter().map(|&(dip, dd, gap, ot)| {
            let smp = OrientedSample {
                s,
                orientation: Orientation::from_dip_direction_deg(dip, (dd0 + dd + 360.0) % 360.0)
                    .unwrap()
                    .with_overturned(ot),
            };
            s += 10f64.powf(gap);
            smp
        }).collect();
        let ang = |a: DVec3, b: DVec3| a.cross(b).length().atan2(a.dot(b));
        let mut at = Vec::new();
        let mut span = Vec::new();
        for (j, w) in samples.windows(2).enumerate() {
            for f in &fractions {
                at.push(w[0].s + f * (w[1].s - w[0].s));
                span.push(j);
            }
        }
        let got = interpolate_along(&at, &samples, &AlongOptions::default()).unwrap();
        for ((s, o), j) in at.iter().zip(&got).zip(&span) {
            let (a, b) = (samples[*j].orientation.normal(), samples[*j + 1].orientation.normal());
            let n = o.normal();
            let excess = (ang(n, a).max(ang(n, b)) - ang(a, b)).to_degrees();
            prop_assert!(excess <= SPHERICAL_TOLERANCE_DEG, "at {s}: {excess:e} degrees outside the span");
            prop_assert!((n.length() - 1.0).abs() < 1e-12);
            if a.dot(b) > 0.0 {
                prop_assert!(n.dot(a) > 0.0, "at {s}: polarity flips");
            }
        }
    }

    #[test]
    fn ribbon_rows_are_straight_in_plane_consistently_wound_and_at_depth(
        // Bends of at most 0.1 rad per 20 m: a radius of curvature above 200 m, more than
        // the ribbon's 120 m longest in-plane reach, so its rows cannot cross (see
        // `folded_triangles`).
        bends in prop::collection::vec(-0.1f64..0.1, 3..30),
        dip0 in 5.0f64..85.0,
        ddip in -30.0f64..30.0,
        dd0 in 0.0f64..360.0,
        ot in any::<bool>(),
        across in any::<bool>(),
        depth in any::<bool>(),
    ) {
        // A wiggly trace heading roughly along the strike of a plane that rotates along it.
        let strike = (dd0 + 270.0).to_radians();
        let mut heading = strike;
        let mut p = DVec3::new(500_000.0, 4_100_000.0, 1000.0);
        let mut trace = vec![p];
        for b in &bends {
            // Within 60 degrees of the strike: a trace that turns back on itself is
            // swept over by its own dip vectors.
            heading = (heading + b).clamp(strike - 1.05, strike + 1.05);
            p += DVec3::new(heading.sin(), heading.cos(), 0.05 * b) * 20.0;
            trace.push(p);
        }
        let n = trace.len();
        let orients: Vec<Orientation> = (0..n).map(|i| {
            let t = i as f64 / (n - 1) as f64;
            Orientation::from_dip_direction_deg((dip0 + ddip * t).clamp(1.0, 89.0), dd0).unwrap().with_overturned(ot)
        }).collect();
        // Along the dip: 30 m up, 120 m down. As depth: 3 m up and 12 m down, so that
        // the default cap (10 x) keeps every column within the same 30 m and 120 m.
        let (mode, extent, spacing) = if depth {
            (WidthMode::Depth, Extent::Both { up: 3.0, down: 12.0 }, 2.5)
        } else {
            (WidthMode::AlongDip, Extent::Both { up: 30.0, down: 120.0 }, 25.0)
        };
        let r = build_ribbon(&trace, &orients, &RibbonOptions::default()
            .with_extent(extent)
            .with_row_spacing(spacing)
            .with_width_mode(mode)
            .with_sweep(if across { Sweep::AcrossTrace } else { Sweep::DipVector })).unwrap();
        prop_assert_eq!(r.points.len(), r.rows * r.columns);
        prop_assert_eq!(r.down_dip.len(), r.points.len());
        prop_assert_eq!(r.triangles.len(), 2 * (r.rows - 1) * (r.columns - 1));
        prop_assert!(r.horizontal_columns.is_empty());
        // Each column is a straight row of vertices p + d * down_dip, d a unit vector in
        // the column's plane pointing down, the rows in the order of the offsets.
        for c in 0..r.columns {
            let d = r.directions[c];
            let nrm = r.orientations[c].normal();
            prop_assert!((d.length() - 1.0).abs() < 1e-12, "column {c}: |d| = {}", d.length());
            prop_assert!(d.dot(nrm).abs() < 1e-12, "column {c}: d off the plane by {}", d.dot(nrm));
            prop_assert!(d.z < 0.0, "column {c} extends upward: {:?}", d);
            if c > 0 {
                prop_assert!(d.dot(r.directions[c - 1]) > 0.0, "flip at column {c}");
            }
            let rate = -d.z;
            let capped = r.capped_columns.contains(&c);
            if depth {
                // Capped exactly where 10 x the extent is not enough.
                prop_assert_eq!(capped, rate < 0.1, "column {}: plunge rate {}", c, rate);
            } else {
                prop_assert!(!capped);
            }
            for k in 0..r.rows {
                let i = r.index(c, k);
                let s = r.down_dip[i];
                prop_assert_eq!(r.points[i], trace[c] + d * s, "vertex ({}, {})", c, k);
                if k > 0 {
                    prop_assert!(s > r.down_dip[i - 1], "rows out of order in column {c}");
                }
                let o = r.offsets[k];
                if !depth {
                    prop_assert_eq!(s, o);
                } else if !capped {
                    // Row k at exactly its depth below (height above) the trace vertex.
                    let got = trace[c].z - r.points[i].z;
                    prop_assert!((got - o).abs() <= 1e-9 * o.abs().max(1.0),
                        "column {c} row {k}: depth {got} want {o}");
                } else {
                    let ext = if o < 0.0 { 3.0 } else { 12.0 };
                    prop_assert!((s - o / ext * 10.0 * ext).abs() <= 1e-9 * s.abs(),
                        "capped column {c} row {k}: {s}");
                }
            }
        }
        // One winding: every interior edge is used once in each direction, every
        // directed edge at most once, and the boundary is the strip's outline.
        let mut edges = std::collections::HashMap::new();
        for t in &r.triangles {
            for k in 0..3 {
                *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0usize) += 1;
            }
        }
        prop_assert!(edges.values().all(|&m| m == 1), "a directed edge is used twice");
        let boundary = edges.keys().filter(|(a, b)| !edges.contains_key(&(*b, *a))).count();
        prop_assert_eq!(boundary, 2 * (r.rows - 1) + 2 * (r.columns - 1));
        let mut agree = 0;
        for t in &r.triangles {
            let [a, b, c] = t.map(|i| r.points[i]);
            let nrm = (b - a).cross(c - a);
            let col = t[0] / r.rows;
            if nrm.dot(r.orientations[col].normal()) > 0.0 { agree += 1; }
        }
        prop_assert_eq!(agree, r.triangles.len(), "every triangle faces the way-up side");
        prop_assert!(r.folded_triangles.is_empty());
        // Nothing to trim: the ribbon stays as it is, bit for bit.
        let mut t = r.clone();
        let rep = trim_folds(&mut t);
        prop_assert_eq!(rep.triangles_removed, 0);
        prop_assert!(t == r, "trim_folds changed an unfolded ribbon");
    }
}
