//! Coons patches between four boundary curves, and bicubic Bézier patch networks
//! through a grid of curves.

use glam::{DVec3, DVec4};

use super::{NurbsSurface, PatchError};
use crate::curve::{basis_derivatives, find_span, make_compatible, BandLu, Nurbs};

/// One rational Bézier patch of a surface: its parameter rectangle on the surface's
/// scale and its `(degree_u + 1) x (degree_v + 1)` homogeneous control points, `u`
/// fastest.
#[derive(Debug, Clone, PartialEq)]
pub struct BezierPatch {
    /// The `u` interval it covers.
    pub u: (f64, f64),
    /// The `v` interval it covers.
    pub v: (f64, f64),
    /// Degree in `u`.
    pub degree_u: usize,
    /// Degree in `v`.
    pub degree_v: usize,
    /// Homogeneous control points `(w x, w y, w z, w)`, `u` fastest.
    pub ctrl: Vec<DVec4>,
}

fn casteljau(pts: &mut [DVec4], t: f64) -> DVec4 {
    let n = pts.len();
    for r in 1..n {
        for i in 0..n - r {
            pts[i] = pts[i] * (1.0 - t) + pts[i + 1] * t;
        }
    }
    pts[0]
}

impl BezierPatch {
    /// The point at `(u, v)` on the surface's parameter scale (de Casteljau in
    /// homogeneous coordinates).
    pub fn eval(&self, u: f64, v: f64) -> DVec3 {
        let s = (u - self.u.0) / (self.u.1 - self.u.0);
        let t = (v - self.v.0) / (self.v.1 - self.v.0);
        let n = self.degree_u + 1;
        let mut col: Vec<DVec4> = (0..=self.degree_v)
            .map(|j| casteljau(&mut self.ctrl[j * n..(j + 1) * n].to_vec(), s))
            .collect();
        let h = casteljau(&mut col, t);
        h.truncate() / h.w
    }

    /// The Cartesian control point `(i, j)`.
    pub fn control_point(&self, i: usize, j: usize) -> DVec3 {
        let h = self.ctrl[j * (self.degree_u + 1) + i];
        h.truncate() / h.w
    }
}

/// Corners of four boundary curves that do not meet.
#[derive(Debug, Clone, PartialEq)]
pub struct CornerMismatch {
    /// Per corner that misses (curve `k`'s end against curve `k + 1`'s start, 0-based,
    /// the fourth against the first): the two curves, the two points and their
    /// distance.
    pub corners: Vec<(usize, usize, DVec3, DVec3, f64)>,
    /// The tolerance used.
    pub tolerance: f64,
}

impl std::fmt::Display for CornerMismatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the boundary curves do not meet at their corners (tolerance {} m): ",
            self.tolerance
        )?;
        for (n, (a, b, pa, pb, d)) in self.corners.iter().enumerate() {
            if n > 0 {
                write!(f, "; ")?;
            }
            write!(
                f,
                "curve {} ends at ({}, {}, {}) but curve {} starts at ({}, {}, {}), {} m apart",
                a + 1,
                mm(pa.x),
                mm(pa.y),
                mm(pa.z),
                b + 1,
                mm(pb.x),
                mm(pb.y),
                mm(pb.z),
                mm(*d)
            )?;
        }
        Ok(())
    }
}

/// Metres to the millimetre for a message, without trailing zeros (`110`, `4100700.25`).
fn mm(v: f64) -> String {
    // A distance under a millimetre keeps its own digits (never "0 m apart").
    if v.abs() < 1e-3 && v != 0.0 {
        return format!("{v:.1e}");
    }
    let t = format!("{:.3}", v + 0.0);
    let t = if t.contains('.') {
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        t
    };
    if t == "-0" {
        "0".to_string()
    } else {
        t
    }
}

/// The curve traversed the other way: `knots a + b - k` reversed, control points
/// reversed.
fn reversed(c: &Nurbs) -> Nurbs {
    let (a, b) = c.domain();
    let knots: Vec<f64> = c.knots().iter().rev().map(|k| a + b - k).collect();
    let ctrl: Vec<DVec4> = c.homogeneous().iter().rev().copied().collect();
    Nurbs::from_parts_unchecked(c.degree(), knots, ctrl)
}

fn ends(c: &Nurbs) -> (DVec3, DVec3) {
    let (a, b) = c.domain();
    (c.eval(a), c.eval(b))
}

/// Put four boundary curves head to tail: the first as given or reversed (whichever
/// closes the loop better), each next one turned to start where the previous ends.
fn chain(curves: &[Nurbs]) -> (Vec<Nurbs>, f64) {
    let mut best: Option<(Vec<Nurbs>, f64)> = None;
    for first in [curves[0].clone(), reversed(&curves[0])] {
        let mut out = vec![first];
        for c in &curves[1..] {
            let end = ends(&out[out.len() - 1]).1;
            let (s, e) = ends(c);
            out.push(if (s - end).length() <= (e - end).length() {
                c.clone()
            } else {
                reversed(c)
            });
        }
        let gap: f64 = (0..4)
            .map(|k| (ends(&out[k]).1 - ends(&out[(k + 1) % 4]).0).length())
            .sum();
        if best.as_ref().is_none_or(|b| gap < b.1) {
            best = Some((out, gap));
        }
    }
    best.unwrap_or_default()
}

/// The bilinearly blended Coons patch of four boundary curves given in order around the
/// boundary (each may run either way: they are put head to tail, the first kept or
/// reversed). With the chained curves `A: P1 → P2`, `B: P2 → P3`, `C: P3 → P4`,
/// `D: P4 → P1`, `S(u, 0) = A`, `S(1, v) = B`, `S(u, 1) = C` reversed, `S(0, v) = D`
/// reversed (each on `[0, 1]`), and
/// `S = (1 - v) A(u) + v C̄(u) + (1 - u) D̄(v) + u B(v) - bilinear(P1, P2, P4, P3)`.
/// The result is one polynomial NURBS surface: the two ruled surfaces and the bilinear
/// one raised to a common degree and knot vectors and summed, so it reproduces its four
/// boundaries exactly (to rounding) and is the bilinear surface when they are straight.
///
/// # Errors
/// [`PatchError::WrongCurveCount`] unless 4 curves, [`PatchError::RationalBoundary`],
/// [`PatchError::Corners`] when a corner's two curve ends are farther apart than
/// `tolerance` (every such corner with its distance), and curve errors.
pub fn coons(curves: &[Nurbs], tolerance: f64) -> Result<NurbsSurface, PatchError> {
    if curves.len() != 4 {
        return Err(PatchError::WrongCurveCount { got: curves.len() });
    }
    if !(tolerance >= 0.0 && tolerance.is_finite()) {
        return Err(PatchError::InvalidOption {
            option: "corner tolerance",
            value: tolerance.to_string(),
            reason: "must be finite and >= 0",
        });
    }
    for (k, c) in curves.iter().enumerate() {
        let w0 = c.homogeneous()[0].w;
        if c.homogeneous().iter().any(|h| h.w != w0) {
            return Err(PatchError::RationalBoundary { curve: k });
        }
    }
    let (ch, _) = chain(curves);
    let mut bad = Vec::new();
    for k in 0..4 {
        let e = ends(&ch[k]).1;
        let s = ends(&ch[(k + 1) % 4]).0;
        let d = (e - s).length();
        if d > tolerance {
            bad.push((k, (k + 1) % 4, e, s, d));
        }
    }
    if !bad.is_empty() {
        return Err(PatchError::Corners(CornerMismatch {
            corners: bad,
            tolerance,
        }));
    }
    let uc = make_compatible(&[ch[0].clone(), reversed(&ch[2])])?;
    let vc = make_compatible(&[reversed(&ch[3]), ch[1].clone()])?;
    let (pu, pv) = (uc[0].degree(), vc[0].degree());
    let ku = uc[0].knots().to_vec();
    let kv = vc[0].knots().to_vec();
    let interior =
        |k: &[f64]| -> Vec<f64> { k.iter().copied().filter(|x| *x > 0.0 && *x < 1.0).collect() };
    let lin = vec![0.0, 0.0, 1.0, 1.0];
    let cart =
        |c: &Nurbs| -> Vec<DVec4> { c.control_points().iter().map(|p| p.extend(1.0)).collect() };
    // Ruled in v between A and C reversed.
    let mut r1 = cart(&uc[0]);
    r1.extend(cart(&uc[1]));
    let r1 = NurbsSurface::try_new(pu, 1, ku.clone(), lin.clone(), r1)?
        .elevated(0, pv - 1)?
        .refined(&[], &interior(&kv))?;
    // Ruled in u between D reversed and B.
    let (d0, d1) = (cart(&vc[0]), cart(&vc[1]));
    let r2: Vec<DVec4> = d0.iter().zip(&d1).flat_map(|(a, b)| [*a, *b]).collect();
    let r2 = NurbsSurface::try_new(1, pv, lin.clone(), kv.clone(), r2)?
        .elevated(pu - 1, 0)?
        .refined(&interior(&ku), &[])?;
    let (p00, p10) = (uc[0].control_points()[0], ends(&uc[0]).1);
    let (p01, p11) = (ends(&uc[1]).0, ends(&uc[1]).1);
    let t = NurbsSurface::try_new(
        1,
        1,
        lin.clone(),
        lin,
        vec![
            p00.extend(1.0),
            p10.extend(1.0),
            p01.extend(1.0),
            p11.extend(1.0),
        ],
    )?
    .elevated(pu - 1, pv - 1)?
    .refined(&interior(&ku), &interior(&kv))?;
    let ctrl: Vec<DVec4> = r1
        .control_points()
        .iter()
        .zip(r2.control_points())
        .zip(t.control_points())
        .map(|((a, b), c)| (*a + b - c).extend(1.0))
        .collect();
    NurbsSurface::try_new(pu, pv, ku, kv, ctrl)
}

/// Averaged parameters of a grid in one direction (chord length per line, averaged
/// over the lines) and knots of degree `p` by averaging.
fn grid_params(lines: &[Vec<DVec3>], p: usize) -> Result<(Vec<f64>, Vec<f64>), PatchError> {
    let n = lines[0].len();
    let mut t = vec![0.0; n];
    let mut used = 0;
    for l in lines {
        let total: f64 = l.windows(2).map(|w| (w[1] - w[0]).length()).sum();
        if total <= 0.0 {
            continue;
        }
        used += 1;
        let mut acc = 0.0;
        for i in 1..n {
            acc += (l[i] - l[i - 1]).length();
            t[i] += acc / total;
        }
    }
    if used == 0 {
        return Err(PatchError::InvalidOption {
            option: "grid",
            value: format!("{} lines", lines.len()),
            reason: "every line of the grid has length 0",
        });
    }
    for x in &mut t {
        *x /= used as f64;
    }
    t[n - 1] = 1.0;
    for i in 1..n {
        if t[i] <= t[i - 1] {
            return Err(PatchError::InvalidOption {
                option: "grid",
                value: format!("nodes {} and {}", i, i + 1),
                reason: "coincide on every line of the grid",
            });
        }
    }
    let mut knots = vec![0.0; p + 1];
    for j in 1..n - p {
        knots.push(t[j..j + p].iter().sum::<f64>() / p as f64);
    }
    knots.extend(std::iter::repeat_n(1.0, p + 1));
    Ok((t, knots))
}

fn interp_lu(t: &[f64], knots: &[f64], p: usize) -> Result<BandLu, PatchError> {
    let rows: Vec<(usize, Vec<f64>)> = t
        .iter()
        .map(|&x| {
            let s = find_span(knots, p, x);
            (s - p, basis_derivatives(knots, p, s, x, 0).swap_remove(0))
        })
        .collect();
    BandLu::factor(&rows)
        .ok_or_else(|| PatchError::InvalidSurface("singular grid interpolation".into()))
}

/// A bicubic Bézier patch network through a grid of curves given by their nodes:
/// `rows[j][i]` is node `i` of curve `j` (every curve with the same number of nodes, at
/// least 2 curves of at least 2 nodes). The grid is interpolated by one tensor-product
/// B-spline (degree 3 each way, fewer where there are fewer nodes; parameters by
/// chord length averaged over the curves, knots by averaging), which passes through
/// every node, and cut into its Bézier patches: neighbouring patches share their edge
/// and are C2 across it (cubic B-spline continuity with simple knots), so G1 and C1
/// too. Returns the surface and its patches (`v` outer, `u` inner).
///
/// # Errors
/// [`PatchError::InvalidOption`] for a ragged or too small grid, a non-finite node, or
/// nodes that coincide on every curve.
pub fn bezier_network(rows: &[Vec<DVec3>]) -> Result<(NurbsSurface, Vec<BezierPatch>), PatchError> {
    let nv = rows.len();
    let nu = rows.first().map_or(0, Vec::len);
    if nv < 2 || nu < 2 || rows.iter().any(|r| r.len() != nu) {
        return Err(PatchError::InvalidOption {
            option: "grid",
            value: format!(
                "{nv} curves of {:?} nodes",
                rows.iter().map(Vec::len).collect::<Vec<_>>()
            ),
            reason: "at least 2 curves, each with the same number (at least 2) of nodes",
        });
    }
    if let Some((j, i)) = (0..nv)
        .flat_map(|j| (0..nu).map(move |i| (j, i)))
        .find(|&(j, i)| !rows[j][i].is_finite())
    {
        return Err(PatchError::InvalidOption {
            option: "grid",
            value: format!("curve {} node {}", j + 1, i + 1),
            reason: "every node must be finite",
        });
    }
    let (p, q) = (3.min(nu - 1), 3.min(nv - 1));
    let cols: Vec<Vec<DVec3>> = (0..nu)
        .map(|i| rows.iter().map(|r| r[i]).collect())
        .collect();
    let (tu, ku) = grid_params(rows, p)?;
    let (tv, kv) = grid_params(&cols, q)?;
    let lu_u = interp_lu(&tu, &ku, p)?;
    let lu_v = interp_lu(&tv, &kv, q)?;
    // Rows first (each curve), then the columns of the row control points.
    let mut r: Vec<Vec<DVec4>> = rows
        .iter()
        .map(|row| {
            let mut b: Vec<DVec4> = row.iter().map(|x| x.extend(1.0)).collect();
            lu_u.solve(&mut b);
            b
        })
        .collect();
    let mut ctrl = vec![DVec4::ZERO; nu * nv];
    for i in 0..nu {
        let mut b: Vec<DVec4> = r.iter().map(|row| row[i]).collect();
        lu_v.solve(&mut b);
        for (j, h) in b.iter().enumerate() {
            ctrl[j * nu + i] = h.truncate().extend(1.0);
        }
    }
    r.clear();
    let s = NurbsSurface::try_new(p, q, ku, kv, ctrl)?;
    let patches = s.bezier_patches();
    Ok((s, patches))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curve::{C2Spline, EndCondition, Parameterization};

    fn boundary() -> Vec<Nurbs> {
        let sp = |pts: &[DVec3]| {
            C2Spline::through(pts, Parameterization::ChordLength, EndCondition::Natural)
                .unwrap()
                .to_nurbs()
        };
        let (p1, p2, p3, p4) = (
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(100.0, 0.0, 10.0),
            DVec3::new(110.0, 80.0, 0.0),
            DVec3::new(-5.0, 90.0, 20.0),
        );
        vec![
            sp(&[p1, DVec3::new(50.0, -10.0, 15.0), p2]),
            // Given reversed: P3 -> P2, a polyline.
            Nurbs::from_polyline(&[p3, DVec3::new(105.0, 40.0, -5.0), p2]).unwrap(),
            sp(&[
                p3,
                DVec3::new(60.0, 95.0, 5.0),
                DVec3::new(30.0, 85.0, 12.0),
                p4,
            ]),
            sp(&[p4, DVec3::new(5.0, 45.0, -10.0), p1]),
        ]
    }

    fn curve_dist(c: &Nurbs, f: impl Fn(f64) -> DVec3, reverse: bool) -> f64 {
        let (a, b) = c.domain();
        (0..=400)
            .map(|k| {
                let s = k as f64 / 400.0;
                let t = if reverse {
                    b - s * (b - a)
                } else {
                    a + s * (b - a)
                };
                (c.eval(t) - f(s)).length()
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn coons_reproduces_its_four_boundaries() {
        let b = boundary();
        let s = coons(&b, 1e-9).unwrap();
        assert!(!s.is_rational());
        let d = [
            curve_dist(&b[0], |u| s.eval(u, 0.0), false),
            // B given P3 -> P2 is S(1, v) reversed.
            curve_dist(&b[1], |v| s.eval(1.0, v), true),
            curve_dist(&b[2], |u| s.eval(u, 1.0), true),
            curve_dist(&b[3], |v| s.eval(0.0, v), true),
        ];
        assert!(d.iter().all(|x| *x < 1e-12), "boundary errors {d:?}");
    }

    #[test]
    fn coons_of_straight_boundaries_is_the_bilinear_surface() {
        let (p00, p10, p11, p01) = (
            DVec3::new(500_000.0, 4_100_000.0, 300.0),
            DVec3::new(500_800.0, 4_100_100.0, 250.0),
            DVec3::new(500_900.0, 4_100_700.0, 420.0),
            DVec3::new(499_950.0, 4_100_600.0, 380.0),
        );
        // Straight edges with extra collinear vertices at uneven spacing, so the knots
        // are not the bilinear's.
        let line =
            |a: DVec3, b: DVec3, f: f64| Nurbs::from_polyline(&[a, a.lerp(b, f), b]).unwrap();
        let curves = [
            line(p00, p10, 0.3),
            line(p10, p11, 0.6),
            line(p11, p01, 0.5),
            line(p01, p00, 0.2),
        ];
        let s = coons(&curves, 1e-6).unwrap();
        let mut worst: f64 = 0.0;
        let mut rng = crate::demo::SplitMix64::new(3);
        for _ in 0..500 {
            let (u, v) = (rng.range(0.0, 1.0), rng.range(0.0, 1.0));
            let bil = p00 * ((1.0 - u) * (1.0 - v))
                + p10 * (u * (1.0 - v))
                + p01 * ((1.0 - u) * v)
                + p11 * (u * v);
            worst = worst.max((s.eval(u, v) - bil).length());
        }
        assert!(
            worst < 1e-8,
            "bilinear at UTM coordinates off by {worst:e} m"
        );
    }

    #[test]
    fn corner_messages_give_metres_to_the_millimetre() {
        for (v, want) in [
            (110.0, "110"),
            (505493.91379538644, "505493.914"),
            (-0.0001, "-1.0e-4"),
            (-0.0, "0"),
            (3905.2692243216297, "3905.269"),
            (0.25, "0.25"),
        ] {
            assert_eq!(mm(v), want, "{v}");
        }
    }

    #[test]
    fn coons_refuses_four_curves_that_do_not_meet_and_three_curves() {
        let mut b = boundary();
        let e = coons(&b[..3], 1e-6).unwrap_err();
        assert_eq!(
            e.to_string(),
            "a Coons patch needs exactly 4 boundary curves, got 3"
        );
        b[2] = Nurbs::from_polyline(&[DVec3::new(110.0, 80.0, 3.0), DVec3::new(-5.0, 90.0, 20.0)])
            .unwrap();
        let e = coons(&b, 0.5).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains(
                "curve 2 ends at (110, 80, 0) but curve 3 starts at (110, 80, 3), 3 m apart"
            ),
            "{msg}"
        );
    }

    #[test]
    fn bezier_network_passes_through_the_nodes_and_is_c1_across_edges() {
        let rows: Vec<Vec<DVec3>> = (0..5)
            .map(|j| {
                (0..6)
                    .map(|i| {
                        let (x, y) = (i as f64 * 20.0 + (j % 2) as f64 * 3.0, j as f64 * 25.0);
                        DVec3::new(x, y, (x / 30.0).sin() * 10.0 + (y / 40.0).cos() * 8.0)
                    })
                    .collect()
            })
            .collect();
        let (s, patches) = bezier_network(&rows).unwrap();
        assert_eq!(patches.len(), 3 * 2);
        assert!(patches.iter().all(|p| p.degree_u == 3 && p.degree_v == 3));
        // Through every node: find it by closest point.
        for row in &rows {
            for n in row {
                let c = s.closest_point(*n);
                assert!(c.distance < 1e-9, "node {n}: {c:?}");
            }
        }
        // C1 across every interior u edge: the derivative across from both sides.
        for w in patches.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            if a.v != b.v {
                continue;
            }
            for k in 0..=10 {
                let v = a.v.0 + (a.v.1 - a.v.0) * k as f64 / 10.0;
                let u = a.u.1;
                assert!((a.eval(u, v) - b.eval(u, v)).length() < 1e-9);
                let h = 1e-6;
                let da = (a.eval(u, v) - a.eval(u - h, v)) / h;
                let db = (b.eval(u + h, v) - b.eval(u, v)) / h;
                assert!(
                    (da - db).length() < 1e-3 * da.length().max(1.0),
                    "{da} vs {db}"
                );
            }
        }
    }
}
