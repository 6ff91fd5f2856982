//! Neighbouring ribbons of one surface: polarity compared, aligned, flipped.

use georibbon::demo::SplitMix64;
use georibbon::orient::Orientation;
use georibbon::ribbon::{
    align_neighbours, build_ribbon, compare_neighbours, Extent, NeighbourOptions, Ribbon,
    RibbonError, RibbonOptions, Sweep,
};
use glam::DVec3;

/// A bed dipping 30 degrees east, so its strike runs north.
fn bed() -> Orientation {
    Orientation::from_dip_direction_deg(30.0, 90.0).unwrap()
}

/// A ribbon on `o`'s plane through the origin: trace from y = `y0` to `y1` along the
/// strike (x = 0, z = 0) at 50 m, swept `width` m down the dip at 50 m rows.
fn along_strike(o: Orientation, y0: f64, y1: f64, width: f64) -> Ribbon {
    let n = ((y1 - y0) / 50.0).round() as usize + 1;
    let trace: Vec<DVec3> = (0..n)
        .map(|i| DVec3::new(0.0, y0 + (y1 - y0) * i as f64 / (n - 1) as f64, 0.0))
        .collect();
    let opts = RibbonOptions::default()
        .with_extent(Extent::DownDip(width))
        .with_row_spacing(50.0);
    build_ribbon(&trace, &vec![o; n], &opts).unwrap()
}

#[test]
fn neighbours_opposite_polarity_is_reported_at_the_closest_approach() {
    let o = bed();
    let a = along_strike(o, 0.0, 300.0, 200.0);
    // The same plane further north, reversed, and 190 m wide, so that only the two
    // traces' ends (y = 300 and y = 400) are 100 m apart: every other pair of vertices
    // is farther (its rows lie at 47.5 m steps, A's at 50 m).
    let b = along_strike(o.reversed(), 400.0, 700.0, 190.0);
    let pairs = compare_neighbours(&[&a, &b], &[3, 3], &NeighbourOptions::default()).unwrap();
    assert_eq!(pairs.len(), 1, "{pairs:?}");
    let p = pairs[0];
    assert_eq!((p.a, p.b, p.agree), (0, 1, false));
    assert!((p.distance - 100.0).abs() < 1e-9, "{p:?}");
    assert!(
        (p.at - DVec3::new(0.0, 350.0, 0.0)).length() < 1e-9,
        "{p:?}"
    );
    assert!((p.angle_deg - 180.0).abs() < 1e-6, "{p:?}");
    // The same polarity: reported, agreeing.
    let c = along_strike(o, 400.0, 700.0, 190.0);
    let pairs = compare_neighbours(&[&a, &c], &[3, 3], &NeighbourOptions::default()).unwrap();
    assert_eq!(pairs.len(), 1);
    assert!(
        pairs[0].agree && pairs[0].angle_deg.abs() < 1e-6,
        "{:?}",
        pairs[0]
    );
}

#[test]
fn neighbours_only_the_same_group_within_the_distance_are_compared() {
    let o = bed();
    let a = along_strike(o, 0.0, 300.0, 200.0);
    let b = along_strike(o.reversed(), 400.0, 700.0, 190.0);
    // Different surfaces: not compared.
    let pairs = compare_neighbours(&[&a, &b], &[3, 4], &NeighbourOptions::default()).unwrap();
    assert!(pairs.is_empty(), "{pairs:?}");
    // Closest approach 100 m: neighbours from a distance of 100 m on, not at 99.9 m.
    for (distance, want) in [(99.9, 0), (100.0 + 1e-9, 1), (150.0, 1)] {
        let opts = NeighbourOptions::default().with_distance(distance);
        let pairs = compare_neighbours(&[&a, &b], &[3, 3], &opts).unwrap();
        assert_eq!(pairs.len(), want, "distance {distance}: {pairs:?}");
    }
    // A ribbon is not its own neighbour; given twice, it is two ribbons 0 m apart.
    let pairs = compare_neighbours(&[&a], &[0], &NeighbourOptions::default()).unwrap();
    assert!(pairs.is_empty());
    let pairs = compare_neighbours(&[&a, &a], &[0, 0], &NeighbourOptions::default()).unwrap();
    assert_eq!(pairs.len(), 1);
    assert!(pairs[0].agree && pairs[0].distance == 0.0, "{:?}", pairs[0]);
}

#[test]
fn neighbours_three_in_a_row_flip_the_one_that_disagrees() {
    let o = bed();
    let a = along_strike(o, 0.0, 300.0, 200.0);
    let b = along_strike(o, 400.0, 700.0, 190.0);
    let c = along_strike(o.reversed(), 800.0, 1100.0, 200.0);
    // With 150 m only the consecutive ribbons are neighbours (a chain); with 1000 m all
    // three are (a triangle).
    for (distance, npairs) in [(150.0, 2), (1000.0, 3)] {
        let opts = NeighbourOptions::default().with_distance(distance);
        let pairs = compare_neighbours(&[&a, &b, &c], &[1, 1, 1], &opts).unwrap();
        assert_eq!(pairs.len(), npairs, "distance {distance}: {pairs:?}");
        for p in &pairs {
            assert_eq!(p.agree, p.b != 2, "distance {distance}: {p:?}");
        }
        assert_eq!(
            align_neighbours(&pairs, 3, &[]),
            vec![2],
            "distance {distance}"
        );
        // The middle one disagreeing instead.
        let b_rev = along_strike(o.reversed(), 400.0, 700.0, 190.0);
        let c_ok = along_strike(o, 800.0, 1100.0, 200.0);
        let pairs = compare_neighbours(&[&a, &b_rev, &c_ok], &[1, 1, 1], &opts).unwrap();
        assert_eq!(
            align_neighbours(&pairs, 3, &[]),
            vec![1],
            "distance {distance}"
        );
        // A flagged (locked) ribbon that disagrees is left alone, and so are the two
        // others: each has one agreeing and at most one disagreeing neighbour.
        let pairs = compare_neighbours(&[&a, &b, &c], &[1, 1, 1], &opts).unwrap();
        let flips = align_neighbours(&pairs, 3, &[false, false, true]);
        assert!(flips.is_empty(), "distance {distance}: {flips:?}");
        // Flipping what align_neighbours says makes every pair agree.
        let mut ribbons = [a.clone(), b.clone(), c.clone()];
        for i in align_neighbours(&pairs, 3, &[]) {
            ribbons[i].flip_polarity();
        }
        let refs: Vec<&Ribbon> = ribbons.iter().collect();
        let pairs = compare_neighbours(&refs, &[1, 1, 1], &opts).unwrap();
        assert!(
            pairs.iter().all(|p| p.agree),
            "distance {distance}: {pairs:?}"
        );
    }
    // Different groups are never aligned with each other.
    let pairs =
        compare_neighbours(&[&a, &b, &c], &[1, 1, 2], &NeighbourOptions::default()).unwrap();
    assert!(align_neighbours(&pairs, 3, &[]).is_empty(), "{pairs:?}");
}

fn tri_normal(r: &Ribbon, t: [usize; 3]) -> DVec3 {
    (r.points[t[1]] - r.points[t[0]]).cross(r.points[t[2]] - r.points[t[0]])
}

#[test]
fn neighbours_flip_polarity_faces_the_new_way_up() {
    // A plain ribbon, and one folded on a tight bend (where some triangles face away).
    let o = Orientation::from_dip_direction_deg(48.0, 200.0).unwrap();
    let plain = along_strike(o, 0.0, 400.0, 300.0);
    let bend: Vec<DVec3> = (0..=10)
        .map(|i| {
            let a = std::f64::consts::PI * i as f64 / 10.0;
            DVec3::new(50.0 * a.cos(), 50.0 * a.sin(), 0.0)
        })
        .collect();
    let gentle = Orientation::from_dip_direction_deg(5.0, 180.0).unwrap();
    let folded = build_ribbon(
        &bend,
        &[gentle; 11],
        &RibbonOptions::default()
            .with_extent(Extent::DownDip(200.0))
            .with_sweep(Sweep::AcrossTrace),
    )
    .unwrap();
    assert!(!folded.folded_triangles.is_empty());
    for r in [plain, folded] {
        let mut f = r.clone();
        f.flip_polarity();
        assert_eq!(f.points, r.points, "the vertices do not move");
        assert_eq!(f.directions, r.directions);
        for (new, old) in f.orientations.iter().zip(&r.orientations) {
            assert_eq!(new.normal(), -old.normal());
        }
        let facing_away: Vec<usize> = f
            .triangles
            .iter()
            .enumerate()
            .filter(|(_, t)| tri_normal(&f, **t).dot(f.orientations[t[0] / f.rows].normal()) <= 0.0)
            .map(|(i, _)| i)
            .collect();
        assert_eq!(
            facing_away, f.folded_triangles,
            "folded triangles are the same set"
        );
        if f.folded_triangles.is_empty() {
            for t in &f.triangles {
                for &v in t {
                    let up = f.orientations[v / f.rows].normal();
                    assert!(
                        tri_normal(&f, *t).dot(up) > 0.0,
                        "{t:?} faces the old way-up"
                    );
                }
            }
        }
        f.flip_polarity();
        assert_eq!(f, r, "flipping twice gives the ribbon back");
    }
}

#[test]
fn neighbours_match_a_brute_force_search() {
    let mut rng = SplitMix64::new(0x6e65_6967);
    for case in 0..8 {
        // Short ribbons scattered over 2 km, of three surfaces, random polarity.
        let count = 30;
        let ribbons: Vec<Ribbon> = (0..count)
            .map(|_| {
                let o = Orientation::from_dip_direction_deg(
                    rng.range(10.0, 80.0),
                    rng.range(0.0, 360.0),
                )
                .unwrap()
                .with_overturned(rng.uniform() < 0.3);
                let start = DVec3::new(
                    rng.range(0.0, 2000.0),
                    rng.range(0.0, 2000.0),
                    rng.range(0.0, 100.0),
                );
                let step = o.strike_vector() * rng.range(20.0, 60.0);
                let trace: Vec<DVec3> = (0..2 + (rng.next_u64() % 5) as usize)
                    .map(|i| start + step * i as f64)
                    .collect();
                let opts = RibbonOptions::default()
                    .with_extent(Extent::DownDip(rng.range(50.0, 300.0)))
                    .with_row_spacing(40.0);
                build_ribbon(&trace, &vec![o; trace.len()], &opts).unwrap()
            })
            .collect();
        let groups: Vec<usize> = (0..count).map(|_| (rng.next_u64() % 3) as usize).collect();
        let distance = rng.range(50.0, 400.0);
        let refs: Vec<&Ribbon> = ribbons.iter().collect();
        let got = compare_neighbours(
            &refs,
            &groups,
            &NeighbourOptions::default().with_distance(distance),
        )
        .unwrap();
        let mut want = Vec::new();
        for a in 0..count {
            for b in a + 1..count {
                if groups[a] != groups[b] {
                    continue;
                }
                let mut best = (f64::INFINITY, DVec3::ZERO);
                for pa in &ribbons[a].points {
                    for pb in &ribbons[b].points {
                        if pa.distance(*pb) < best.0 {
                            best = (pa.distance(*pb), (*pa + *pb) / 2.0);
                        }
                    }
                }
                if best.0 <= distance {
                    want.push((a, b, best.0, best.1));
                }
            }
        }
        let ctx = format!("case {case}, distance {distance}");
        assert_eq!(
            got.iter().map(|p| (p.a, p.b)).collect::<Vec<_>>(),
            want.iter().map(|w| (w.0, w.1)).collect::<Vec<_>>(),
            "{ctx}"
        );
        assert!(!want.is_empty(), "{ctx}: no neighbours at all, a weak test");
        for (p, w) in got.iter().zip(&want) {
            assert!(
                (p.distance - w.2).abs() < 1e-9,
                "{ctx}: {p:?} vs brute force {}",
                w.2
            );
            // Agreement: the ribbons' (constant) way-up normals.
            let (na, nb) = (
                ribbons[p.a].orientations[0].normal(),
                ribbons[p.b].orientations[0].normal(),
            );
            assert_eq!(p.agree, na.dot(nb) > 0.0, "{ctx}: {p:?}");
            let angle = na.dot(nb).clamp(-1.0, 1.0).acos().to_degrees();
            assert!(
                (p.angle_deg - angle).abs() < 1e-6,
                "{ctx}: {p:?} vs {angle}"
            );
        }
    }
}

#[test]
fn neighbours_reject_bad_input() {
    let a = along_strike(bed(), 0.0, 300.0, 200.0);
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        let opts = NeighbourOptions::default().with_distance(bad);
        match compare_neighbours(&[&a], &[0], &opts) {
            Err(
                e @ RibbonError::InvalidOption {
                    option: "distance", ..
                },
            ) => {
                assert!(e.to_string().contains(&bad.to_string()), "{e}");
            }
            other => panic!("distance {bad}: {other:?}"),
        }
    }
    match compare_neighbours(&[&a, &a], &[0], &NeighbourOptions::default()) {
        Err(
            e @ RibbonError::GroupsMismatch {
                ribbons: 2,
                groups: 1,
            },
        ) => {
            assert!(
                e.to_string()
                    .contains("1 group ids were given for 2 ribbons"),
                "{e}"
            );
        }
        other => panic!("{other:?}"),
    }
    let mut broken = a.clone();
    broken.triangles[3] = [0, 1, broken.points.len() + 5];
    assert!(matches!(
        compare_neighbours(&[&a, &broken], &[0, 0], &NeighbourOptions::default()),
        Err(RibbonError::InvalidTriangle { triangle: 3, .. })
    ));
}
