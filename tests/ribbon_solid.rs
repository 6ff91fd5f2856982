//! Solidified ribbons: closed, outward-facing slabs of the right volume, also after
//! triangles have been removed from the ribbon.

use std::collections::HashMap;

use georibbon::orient::Orientation;
use georibbon::ribbon::{
    build_ribbon, solidify, Extent, Ribbon, RibbonError, RibbonOptions, Solid,
};
use glam::DVec3;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

/// A straight trace along the strike of `o`, `columns` vertices `spacing` m apart, at
/// UTM-sized coordinates, swept `width` m down the dip in rows `row_spacing` apart.
fn planar(o: Orientation, columns: usize, spacing: f64, width: f64, row_spacing: f64) -> Ribbon {
    let start = DVec3::new(512_345.0, 6_543_210.0, 1_234.0);
    let trace: Vec<DVec3> = (0..columns)
        .map(|i| start + o.strike_vector() * (spacing * i as f64))
        .collect();
    let opts = RibbonOptions::default()
        .with_extent(Extent::DownDip(width))
        .with_row_spacing(row_spacing);
    build_ribbon(&trace, &vec![o; columns], &opts).expect("planar ribbon")
}

/// Relative tolerance of a planar slab's volume. The ribbon's vertices, at northings
/// near 6.5e6 m, are rounded to half a unit in the last place (4.7e-10 m), so the slab's
/// faces are off by about that much and its volume by about that over the thickness.
/// (For a 0.1 m slab that is ~5e-9, far inside the 1e-6 asked for.)
fn volume_tolerance(thickness: f64) -> f64 {
    1e-12 + 2.0 * f64::EPSILON * 6.6e6 / thickness
}

fn normal(s: &Solid, t: [usize; 3]) -> DVec3 {
    (s.points[t[1]] - s.points[t[0]]).cross(s.points[t[2]] - s.points[t[0]])
}

/// Counted directly: every undirected edge in exactly two triangles, every directed edge
/// in exactly one. Returns a description of the first failure.
fn edge_check(s: &Solid) -> Result<(), String> {
    let mut undirected: HashMap<(usize, usize), usize> = HashMap::new();
    let mut directed: HashMap<(usize, usize), usize> = HashMap::new();
    for t in &s.triangles {
        for k in 0..3 {
            let (u, v) = (t[k], t[(k + 1) % 3]);
            *undirected.entry((u.min(v), u.max(v))).or_default() += 1;
            *directed.entry((u, v)).or_default() += 1;
        }
    }
    if let Some((e, n)) = undirected.iter().find(|(_, &n)| n != 2) {
        return Err(format!("edge {e:?} is used by {n} triangles"));
    }
    if let Some((e, n)) = directed.iter().find(|(_, &n)| n != 1) {
        return Err(format!("directed edge {e:?} is used {n} times"));
    }
    Ok(())
}

/// The solid's bottom vertices are the ribbon's used vertices, each at least once (more
/// where pieces touch at a vertex only), and no unused one. Returns how many bottom
/// vertices repeat one.
fn check_vertices(r: &Ribbon, s: &Solid) -> Result<usize, String> {
    let mut used = vec![false; r.points.len()];
    for t in &r.triangles {
        for &v in t {
            used[v] = true;
        }
    }
    let key = |p: DVec3| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
    let at: HashMap<[u64; 3], usize> = r
        .points
        .iter()
        .enumerate()
        .map(|(i, p)| (key(*p), i))
        .collect();
    if s.points.len() % 2 != 0 {
        return Err(format!("{} points: not bottom and top", s.points.len()));
    }
    let mut seen = vec![0usize; r.points.len()];
    for p in &s.points[..s.points.len() / 2] {
        match at.get(&key(*p)) {
            Some(&v) if used[v] => seen[v] += 1,
            Some(&v) => return Err(format!("unused vertex {v} emitted")),
            None => return Err(format!("bottom point {p} is no ribbon vertex")),
        }
    }
    if let Some(v) = (0..used.len()).find(|&v| used[v] && seen[v] == 0) {
        return Err(format!("used vertex {v} missing"));
    }
    Ok(seen.iter().map(|&k| k.saturating_sub(1)).sum())
}

#[test]
fn solid_planar_ribbon_is_a_closed_outward_slab_of_width_length_thickness() {
    let (columns, spacing, width, row_spacing) = (7, 40.0, 300.0, 50.0);
    let length = spacing * (columns - 1) as f64;
    for dip in [0.0, 15.0, 45.0, 80.0, 90.0] {
        for overturned in [false, true] {
            for thickness in [0.5, 20.0] {
                let o = Orientation::from_dip_direction_deg(dip, 130.0)
                    .unwrap()
                    .with_overturned(overturned);
                let r = planar(o, columns, spacing, width, row_spacing);
                let s = solidify(&r, thickness).unwrap();
                let case = format!("dip {dip}, overturned {overturned}, thickness {thickness}");
                edge_check(&s).unwrap_or_else(|e| panic!("{case}: {e}"));
                assert!(s.is_closed(), "{case}");
                let want = width * length * thickness;
                let got = s.volume();
                assert!(
                    ((got - want) / want).abs() < volume_tolerance(thickness),
                    "{case}: volume {got}, want {want}"
                );
                // Vertex and triangle counts: both faces, and two triangles on each of
                // the 2 (columns - 1) + 2 (rows - 1) boundary edges.
                let n = r.points.len();
                assert_eq!(s.points.len(), 2 * n, "{case}");
                let boundary = 2 * (r.columns - 1) + 2 * (r.rows - 1);
                assert_eq!(
                    s.triangles.len(),
                    2 * r.triangles.len() + 2 * boundary,
                    "{case}"
                );
                // The bottom is the ribbon, the top the ribbon moved along the way-up.
                let up = o.normal();
                for k in 0..n {
                    assert_eq!(s.points[k], r.points[k], "{case}: bottom vertex {k}");
                    let off = s.points[k + n] - s.points[k] - up * thickness;
                    assert!(off.length() < 1e-6, "{case}: top vertex {k} off by {off}");
                }
                if overturned && dip < 90.0 {
                    assert!(s.points[n].z < s.points[0].z, "{case}: slab not below");
                }
                // Faces: top along the way-up, bottom against it, walls across the
                // plane and outward from the slab's centre (the slab is convex).
                let centre = s.points.iter().copied().sum::<DVec3>() / s.points.len() as f64;
                let (mut tops, mut bottoms, mut walls) = (0, 0, 0);
                for &t in &s.triangles {
                    let m = normal(&s, t).normalize();
                    let along = m.dot(up);
                    if t.iter().all(|&v| v >= n) {
                        tops += 1;
                        assert!((along - 1.0).abs() < 1e-9, "{case}: top {t:?} normal {m}");
                    } else if t.iter().all(|&v| v < n) {
                        bottoms += 1;
                        assert!(
                            (along + 1.0).abs() < 1e-9,
                            "{case}: bottom {t:?} normal {m}"
                        );
                    } else {
                        walls += 1;
                        assert!(along.abs() < 1e-9, "{case}: wall {t:?} normal {m}");
                        let mid = (s.points[t[0]] + s.points[t[1]] + s.points[t[2]]) / 3.0;
                        assert!(m.dot(mid - centre) > 0.0, "{case}: wall {t:?} faces in");
                    }
                }
                assert_eq!(
                    (tops, bottoms, walls),
                    (r.triangles.len(), r.triangles.len(), 2 * boundary),
                    "{case}"
                );
            }
        }
    }
}

/// Index of triangle `k` (0 or 1) of quad (column `c`, row `r`) in a freshly built
/// ribbon: the builder emits two triangles per quad, row by row within each column.
fn quad_triangle(r: &Ribbon, c: usize, row: usize, k: usize) -> usize {
    2 * (c * (r.rows - 1) + row) + k
}

/// The ribbon with only the triangles for which `keep(triangle index)` holds.
fn trimmed(r: &Ribbon, keep: impl Fn(usize) -> bool) -> Ribbon {
    let mut t = r.clone();
    t.triangles = r
        .triangles
        .iter()
        .enumerate()
        .filter(|&(i, _)| keep(i))
        .map(|(_, t)| *t)
        .collect();
    t
}

#[test]
fn solid_of_a_trimmed_ribbon_is_closed_with_the_kept_area_times_thickness() {
    let (spacing, row_spacing, thickness) = (40.0, 50.0, 7.5);
    let quad_area = spacing * row_spacing;
    for (dip, overturned) in [(35.0, false), (70.0, true)] {
        let o = Orientation::from_dip_direction_deg(dip, 250.0)
            .unwrap()
            .with_overturned(overturned);
        let r = planar(o, 9, spacing, 300.0, row_spacing);
        assert_eq!((r.columns, r.rows), (9, 7));
        // The triangles of a block of quads, of a whole band of columns, and all but
        // two quads touching at one corner.
        let hole: Vec<usize> = (3..5)
            .flat_map(|c| (2..4).flat_map(move |row| [(c, row, 0), (c, row, 1)]))
            .map(|(c, row, k)| quad_triangle(&r, c, row, k))
            .collect();
        let band: Vec<usize> = (0..r.rows - 1)
            .flat_map(|row| [(4, row, 0), (4, row, 1)])
            .map(|(c, row, k)| quad_triangle(&r, c, row, k))
            .collect();
        let corner: Vec<usize> = [(2, 2), (3, 3)]
            .iter()
            .flat_map(|&(c, row)| [quad_triangle(&r, c, row, 0), quad_triangle(&r, c, row, 1)])
            .collect();
        let cases = [
            ("a hole", trimmed(&r, |i| !hole.contains(&i)), 8 * 6 - 4, 0),
            (
                "two pieces",
                trimmed(&r, |i| !band.contains(&i)),
                8 * 6 - 6,
                0,
            ),
            (
                "two quads touching at a vertex",
                trimmed(&r, |i| corner.contains(&i)),
                2,
                1,
            ),
        ];
        for (what, t, quads, repeats) in cases {
            let case = format!("{what}, dip {dip}, overturned {overturned}");
            let s = solidify(&t, thickness).unwrap();
            edge_check(&s).unwrap_or_else(|e| panic!("{case}: {e}"));
            assert!(s.is_closed(), "{case}");
            let got = check_vertices(&t, &s).unwrap_or_else(|e| panic!("{case}: {e}"));
            assert_eq!(got, repeats, "{case}: vertices repeated");
            let want = quads as f64 * quad_area * thickness;
            let got = s.volume();
            assert!(
                ((got - want) / want).abs() < volume_tolerance(thickness),
                "{case}: volume {got}, want {want}"
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 64,
        rng_seed: RngSeed::Fixed(71_002_026),
        ..ProptestConfig::default()
    })]

    /// Any subset of a planar ribbon's triangles, any orientation and thickness: closed,
    /// only used vertices, volume = kept area x thickness.
    #[test]
    fn solid_of_any_triangle_subset_is_closed_with_its_area_times_thickness(
        dip in 0.0f64..=90.0,
        dip_direction in 0.0f64..360.0,
        overturned in any::<bool>(),
        thickness in 0.1f64..30.0,
        keep in prop::collection::vec(any::<bool>(), 11 * 10 * 2),
    ) {
        let o = Orientation::from_dip_direction_deg(dip, dip_direction)
            .unwrap()
            .with_overturned(overturned);
        let r = planar(o, 12, 25.0, 200.0, 20.0);
        prop_assert_eq!(r.triangles.len(), keep.len());
        let t = trimmed(&r, |i| keep[i]);
        let s = solidify(&t, thickness).unwrap();
        prop_assert!(edge_check(&s).is_ok(), "{:?}", edge_check(&s));
        prop_assert!(s.is_closed());
        prop_assert!(check_vertices(&t, &s).is_ok(), "{:?}", check_vertices(&t, &s));
        let want = t.triangles.len() as f64 * (25.0 * 20.0 / 2.0) * thickness;
        let got = s.volume();
        prop_assert!(
            (got - want).abs() <= volume_tolerance(thickness) * want,
            "{} triangles kept: volume {}, want {}", t.triangles.len(), got, want
        );
    }
}

#[test]
fn solid_of_a_curved_ribbon_is_closed_and_thin_slabs_have_the_first_order_volume() {
    // A trace bending through 60 degrees on a radius of 2 km, the dip steepening from 30
    // to 65 degrees and the dip direction turning with the trace.
    let trace: Vec<DVec3> = (0..=20)
        .map(|i| {
            let a = (i as f64 / 20.0) * 60f64.to_radians();
            DVec3::new(
                2000.0 * a.sin(),
                2000.0 * (1.0 - a.cos()),
                300.0 + 5.0 * i as f64,
            )
        })
        .collect();
    let orientations: Vec<Orientation> = (0..=20)
        .map(|i| {
            let f = i as f64 / 20.0;
            Orientation::from_dip_direction_deg(30.0 + 35.0 * f, 180.0 - 60.0 * f).unwrap()
        })
        .collect();
    let r = build_ribbon(&trace, &orientations, &RibbonOptions::default()).unwrap();
    assert!(r.folded_triangles.is_empty());
    // First-order volume: each triangle's area times the mean of its vertices' way-up
    // normals along its unit normal (the flux of the offset through the triangle).
    let first_order: f64 = r
        .triangles
        .iter()
        .map(|t| {
            let n = (r.points[t[1]] - r.points[t[0]]).cross(r.points[t[2]] - r.points[t[0]]);
            let mean = t
                .iter()
                .map(|&v| r.orientations[v / r.rows].normal())
                .sum::<DVec3>()
                / 3.0;
            0.5 * n.dot(mean)
        })
        .sum();
    let mut errors = Vec::new();
    for thickness in [1.0, 0.1, 0.01] {
        let s = solidify(&r, thickness).unwrap();
        edge_check(&s).unwrap_or_else(|e| panic!("thickness {thickness}: {e}"));
        assert!(s.is_closed());
        let rel = s.volume() / (first_order * thickness) - 1.0;
        errors.push(rel.abs());
    }
    // V(T) = a1 T + a2 T^2 + a3 T^3: the relative error falls tenfold with T.
    assert!(errors[0] < 1e-3, "relative errors {errors:?}");
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!((5.0..20.0).contains(&ratio), "relative errors {errors:?}");
    }
}

#[test]
fn solid_rejects_bad_thickness_and_bad_triangles() {
    let o = Orientation::from_dip_direction_deg(30.0, 90.0).unwrap();
    let r = planar(o, 3, 10.0, 20.0, 10.0);
    for bad in [-5.0, 0.0, f64::NAN, f64::INFINITY] {
        match solidify(&r, bad) {
            Err(e @ RibbonError::InvalidOption { option, .. }) => {
                assert_eq!(option, "thickness");
                let msg = e.to_string();
                assert!(msg.contains(&bad.to_string()), "thickness {bad}: {msg}");
            }
            other => panic!("thickness {bad}: {other:?}"),
        }
    }
    let mut out_of_range = r.clone();
    out_of_range.triangles[1][2] = r.points.len();
    assert!(matches!(
        solidify(&out_of_range, 1.0),
        Err(RibbonError::InvalidTriangle { triangle: 1, .. })
    ));
    // A triangle wound against its neighbours: no oriented surface.
    let mut wound = r.clone();
    wound.triangles[0].swap(1, 2);
    assert!(matches!(
        solidify(&wound, 1.0),
        Err(RibbonError::InvalidTriangle { .. })
    ));
    // No triangles left: an empty solid.
    let mut empty = r.clone();
    empty.triangles.clear();
    let s = solidify(&empty, 1.0).unwrap();
    assert!(s.points.is_empty() && s.triangles.is_empty());
}
