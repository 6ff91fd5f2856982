//! Skinning: the ribs lofted into triangles.

use glam::DVec3;

use super::rib::Rib;

/// A triangulated surface.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Skin {
    /// Vertices: rib `k`'s point `j` is `points[k * per_rib + j]`.
    pub points: Vec<DVec3>,
    /// Triangles as vertex indices, counter-clockwise seen from the way-up side.
    pub triangles: Vec<[usize; 3]>,
}

/// What lofting found, per strip between consecutive ribs `k` and `k + 1`.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct Loft {
    pub(crate) skin: Skin,
    /// Per strip: triangles (indices into `skin.triangles`) facing away from the way-up.
    pub(crate) facing_away: Vec<Vec<usize>>,
    /// Per strip: the number of pairs of edge-adjacent triangles whose normals point in
    /// opposite directions (the strip folds over: the ribs cross seen along the axis).
    pub(crate) folds: Vec<usize>,
}

fn tri_normal(p: &[DVec3], t: [usize; 3]) -> DVec3 {
    (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]])
}

/// The way-up reference at fraction `f` along a rib: its end normals interpolated.
fn way_up(rib: &Rib, f: f64) -> DVec3 {
    rib.ends
        .first
        .normal
        .lerp(rib.ends.last.normal, f)
        .normalize_or_zero()
}

/// Loft ribs that all have the same number of points (at least 2), in order along the
/// axis. Quad `(k, j)` is split along the same diagonal everywhere; one winding is
/// chosen for the whole surface, the one whose triangle normals agree on balance with
/// the way-up reference (the traces' normals at the rib's ends, interpolated linearly
/// along it by sample index, averaged over the strip's two ribs).
pub(crate) fn loft(ribs: &[Rib]) -> Loft {
    let m = ribs.first().map_or(0, |r| r.points.len());
    if ribs.len() < 2 || m < 2 || ribs.iter().any(|r| r.points.len() != m) {
        return Loft::default();
    }
    let points: Vec<DVec3> = ribs.iter().flat_map(|r| r.points.iter().copied()).collect();
    let mut triangles = Vec::with_capacity(2 * (ribs.len() - 1) * (m - 1));
    let mut refs = Vec::with_capacity(triangles.capacity());
    for k in 0..ribs.len() - 1 {
        for j in 0..m - 1 {
            let (a, b) = (k * m + j, k * m + j + 1);
            let (c, d) = ((k + 1) * m + j + 1, (k + 1) * m + j);
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
            let f = (j as f64 + 0.5) / (m - 1) as f64;
            let r = (way_up(&ribs[k], f) + way_up(&ribs[k + 1], f)).normalize_or_zero();
            refs.push(r);
            refs.push(r);
        }
    }
    let agree: f64 = triangles
        .iter()
        .zip(&refs)
        .map(|(t, r)| tri_normal(&points, *t).normalize_or_zero().dot(*r))
        .sum();
    if agree < 0.0 {
        for t in &mut triangles {
            t.swap(1, 2);
        }
    }
    let per_strip = 2 * (m - 1);
    let mut facing_away = vec![Vec::new(); ribs.len() - 1];
    let mut folds = vec![0; ribs.len() - 1];
    let normals: Vec<DVec3> = triangles.iter().map(|t| tri_normal(&points, *t)).collect();
    for (i, n) in normals.iter().enumerate() {
        let strip = i / per_strip;
        if n.dot(refs[i]) <= 0.0 {
            facing_away[strip].push(i);
        }
        // Edge-adjacent: the two of a quad, and the second of a quad with the first of
        // the next quad in the strip.
        if i % per_strip + 1 < per_strip && n.dot(normals[i + 1]) < 0.0 {
            folds[strip] += 1;
        }
    }
    Loft {
        skin: Skin { points, triangles },
        facing_away,
        folds,
    }
}

/// Whether a rib's way-up agrees with its ribbons at both ends: its surface normal
/// `T × axis` (`T` the rib's tangent, from first to last; `axis` its plane's normal) against the traces' normals
/// at its ends must have the same sign at both ends. Opposite signs mean that one end's
/// ribbon faces the other way from the surface the rib makes (an unmarked overturned
/// limb, or a rib that leaves one limb against its dip).
pub(crate) fn rib_way_up_agrees(rib: &Rib, axis: DVec3) -> bool {
    let p = &rib.points;
    let n = p.len();
    if n < 2 {
        return true;
    }
    let start = (p[1] - p[0]).cross(axis).dot(rib.ends.first.normal);
    let end = (p[n - 1] - p[n - 2]).cross(axis).dot(rib.ends.last.normal);
    start * end > 0.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::depth::RibEnds;
    use crate::skeleton::slice::Cut;

    /// A rib in the plane y = `y`: a parabola z = x² / 100 - 100 from x = -100 to 100,
    /// with upward way-up normals at its ends.
    fn parabola_rib(y: f64, normal_sign: f64) -> Rib {
        let points: Vec<DVec3> = (0..11)
            .map(|i| {
                let x = -100.0 + 20.0 * i as f64;
                DVec3::new(x, y, x * x / 100.0 - 100.0)
            })
            .collect();
        let cut = |p: DVec3, n: DVec3| Cut {
            trace: 0,
            segment: 0,
            t: 0.0,
            point: p,
            normal: n.normalize(),
            direction: DVec3::ZERO,
        };
        Rib {
            plane: 0,
            curve: crate::curve::Nurbs::from_polyline(&points).unwrap(),
            nodes: vec![],
            ends: RibEnds {
                first: cut(points[0], DVec3::new(1.0, 0.0, 0.5) * normal_sign),
                last: cut(points[10], DVec3::new(-1.0, 0.0, 0.5)),
            },
            points,
        }
    }

    #[test]
    fn loft_faces_way_up_whatever_the_rib_order() {
        for dir in [1.0, -1.0] {
            let ribs: Vec<Rib> = (0..4)
                .map(|k| parabola_rib(dir * 50.0 * k as f64, 1.0))
                .collect();
            let l = loft(&ribs);
            assert_eq!(l.skin.points.len(), 44);
            assert_eq!(l.skin.triangles.len(), 3 * 10 * 2);
            for t in &l.skin.triangles {
                let n = tri_normal(&l.skin.points, *t);
                assert!(n.z > 0.0, "axis sense {dir}: triangle {t:?} normal {n:?}");
            }
            assert!(
                l.facing_away.iter().all(|f| f.is_empty()),
                "{:?}",
                l.facing_away
            );
            assert_eq!(l.folds, vec![0, 0, 0]);
            assert!(ribs.iter().all(|r| rib_way_up_agrees(r, DVec3::Y * dir)));
        }
    }

    #[test]
    fn loft_reports_crossing_ribs_as_folds() {
        let mut ribs: Vec<Rib> = (0..3).map(|k| parabola_rib(50.0 * k as f64, 1.0)).collect();
        // Rib 1 reversed in its middle: seen along the axis it crosses its neighbours.
        ribs[1].points.swap(4, 6);
        let l = loft(&ribs);
        assert!(l.folds[0] > 0 && l.folds[1] > 0, "{:?}", l.folds);
        assert!(!l.facing_away[0].is_empty(), "{:?}", l.facing_away);
    }

    #[test]
    fn rib_way_up_disagrees_with_one_overturned_end() {
        let r = parabola_rib(0.0, -1.0);
        assert!(!rib_way_up_agrees(&r, DVec3::Y));
    }
}
