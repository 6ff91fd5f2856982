//! Adaptive tessellation of a NURBS surface to a chordal tolerance.

use glam::{DVec3, DVec4};

use super::{breaks, NurbsSurface, PatchError};
use crate::surface::{SurfaceError, TriMesh};

/// The most times [`tessellate`] doubles the cells of one knot span in one direction
/// (at most 2^12 cells per span and direction).
pub const MAX_TESSELLATION_DEPTH: u32 = 12;

/// A triangulated surface with the parameters of its vertices.
#[derive(Debug, Clone, PartialEq)]
pub struct Tessellation {
    /// The vertices, exact surface points, `u` fastest on a grid.
    pub points: Vec<DVec3>,
    /// The `(u, v)` parameters of each vertex.
    pub params: Vec<(f64, f64)>,
    /// Triangles, counter-clockwise about `S_u × S_v` (or about its opposite when
    /// tessellated `flipped`).
    pub triangles: Vec<[usize; 3]>,
    /// Grid lines in `u` and in `v` (vertex `(a, b)` is `points[b * u_lines.len() + a]`).
    pub u_lines: Vec<f64>,
    /// Grid lines in `v`.
    pub v_lines: Vec<f64>,
    /// The largest bound on the distance of the surface to its triangles over all
    /// cells (at most the tolerance unless [`MAX_TESSELLATION_DEPTH`] was reached).
    pub bound: f64,
}

impl Tessellation {
    /// The triangles as a validated [`TriMesh`], for DSI and every writer.
    ///
    /// # Errors
    /// [`SurfaceError`] (not for a tessellation of a valid surface).
    pub fn to_mesh(&self) -> Result<TriMesh, SurfaceError> {
        TriMesh::new(self.points.clone(), self.triangles.clone())
    }
}

/// The control points of a Bézier curve restricted to `[s0, s1]` of `[0, 1]` (de
/// Casteljau twice).
fn restrict(pts: &[DVec4], s0: f64, s1: f64) -> Vec<DVec4> {
    let n = pts.len();
    // Left part [0, s1].
    let mut work = pts.to_vec();
    let mut left = Vec::with_capacity(n);
    for r in 0..n {
        left.push(work[0]);
        for i in 0..n - r - 1 {
            work[i] = work[i] * (1.0 - s1) + work[i + 1] * s1;
        }
    }
    if s0 <= 0.0 {
        return left;
    }
    // Right part of [0, s1] from s0 / s1.
    let t = s0 / s1;
    let mut work = left;
    let mut right = vec![DVec4::ZERO; n];
    for r in 0..n {
        right[n - 1 - r] = work[n - 1 - r];
        for i in 0..n - r - 1 {
            work[i] = work[i] * (1.0 - t) + work[i + 1] * t;
        }
    }
    right
}

/// Bound of one cell: `(total, along u, along v)`. `total` bounds the distance of every
/// point of the cell's surface to the cell's two triangles (see [`tessellate`]).
fn cell_bound(ctrl: &[DVec4], p: usize, q: usize) -> (f64, f64, f64) {
    let n = p + 1;
    let pt = |i: usize, j: usize| {
        let h = ctrl[j * n + i];
        h.truncate() / h.w
    };
    let (c00, c10, c01, c11) = (pt(0, 0), pt(p, 0), pt(0, q), pt(p, q));
    let mut dev: f64 = 0.0;
    let mut dev_u: f64 = 0.0;
    let mut dev_v: f64 = 0.0;
    for j in 0..=q {
        let t = j as f64 / q as f64;
        let (a, b) = (pt(0, j), pt(p, j));
        for i in 0..=p {
            let s = i as f64 / p as f64;
            let x = pt(i, j);
            let bil = (c00 * (1.0 - s) + c10 * s) * (1.0 - t) + (c01 * (1.0 - s) + c11 * s) * t;
            dev = dev.max((x - bil).length());
            dev_u = dev_u.max((x - a.lerp(b, s)).length());
        }
    }
    for i in 0..=p {
        let (a, b) = (pt(i, 0), pt(i, q));
        for j in 0..=q {
            dev_v = dev_v.max((pt(i, j) - a.lerp(b, j as f64 / q as f64)).length());
        }
    }
    let twist = (c00 - c10 - c01 + c11).length();
    (dev + 0.5 * twist, dev_u, dev_v)
}

/// Tessellate a surface so that every point of it lies within `tolerance` of the
/// triangles, the guarantee the curve sampler gives for polylines.
///
/// The surface is cut into its rational Bézier patches; each knot span in `u` and in
/// `v` is divided into `2^k` equal cells (`k` per span and direction, the same for the
/// whole row or column of patches, so neighbouring cells share their vertices and the
/// mesh has no cracks), and a span is halved again until every cell passes this bound:
/// with `P_ij` the cell's Bézier control points, `L_ij` the bilinear interpolant of its
/// four corners at `(i/p, j/q)` and `c = P00 - P10 - P01 + P11` its twist,
/// `max |P_ij - L_ij| + |c| / 2 <= tolerance`. The cell's surface point is a convex
/// combination of the `P_ij` (positive weights), hence within `max |P_ij - L_ij|` of
/// the same combination of the `L_ij`, which lies within `|c| / 4` of the bilinear
/// surface, which lies within `|c| / 4` of the two triangles at the same parameters.
/// Cells are split along the diagonal from `(u0, v0)` to `(u1, v1)`; the vertices are
/// exact surface points. `flipped` winds the triangles about `-S_u × S_v`.
///
/// # Errors
/// [`PatchError::InvalidOption`] unless `tolerance` is finite and > 0.
pub fn tessellate(
    surface: &NurbsSurface,
    tolerance: f64,
    flipped: bool,
) -> Result<Tessellation, PatchError> {
    if !(tolerance > 0.0 && tolerance.is_finite()) {
        return Err(PatchError::InvalidOption {
            option: "tessellation tolerance",
            value: tolerance.to_string(),
            reason: "must be finite and > 0",
        });
    }
    let (p, q) = (surface.degree_u(), surface.degree_v());
    let patches = surface.bezier_patches();
    let bu = breaks(surface.knots_u(), p);
    let bv = breaks(surface.knots_v(), q);
    let (su, sv) = (bu.len() - 1, bv.len() - 1);
    let mut level_u = vec![0u32; su];
    let mut level_v = vec![0u32; sv];
    let mut bound: f64;
    loop {
        let mut more_u = vec![false; su];
        let mut more_v = vec![false; sv];
        bound = 0.0;
        for b in 0..sv {
            for a in 0..su {
                let patch = &patches[b * su + a];
                let (nu, nv) = (1usize << level_u[a], 1usize << level_v[b]);
                // Restrict in v per column of the patch, then in u per row.
                for cb in 0..nv {
                    let (t0, t1) = (cb as f64 / nv as f64, (cb + 1) as f64 / nv as f64);
                    let mut strip = vec![DVec4::ZERO; (p + 1) * (q + 1)];
                    for i in 0..=p {
                        let col: Vec<DVec4> =
                            (0..=q).map(|j| patch.ctrl[j * (p + 1) + i]).collect();
                        for (j, h) in restrict(&col, t0, t1).into_iter().enumerate() {
                            strip[j * (p + 1) + i] = h;
                        }
                    }
                    for ca in 0..nu {
                        let (s0, s1) = (ca as f64 / nu as f64, (ca + 1) as f64 / nu as f64);
                        let mut cell = Vec::with_capacity((p + 1) * (q + 1));
                        for j in 0..=q {
                            cell.extend(restrict(&strip[j * (p + 1)..(j + 1) * (p + 1)], s0, s1));
                        }
                        let (total, du, dv) = cell_bound(&cell, p, q);
                        bound = bound.max(total);
                        if total > tolerance {
                            let (ru, rv) = (du > tolerance / 4.0, dv > tolerance / 4.0);
                            more_u[a] |= ru || !rv;
                            more_v[b] |= rv || !ru;
                        }
                    }
                }
            }
        }
        let mut changed = false;
        for (l, m) in level_u.iter_mut().zip(&more_u) {
            if *m && *l < MAX_TESSELLATION_DEPTH {
                *l += 1;
                changed = true;
            }
        }
        for (l, m) in level_v.iter_mut().zip(&more_v) {
            if *m && *l < MAX_TESSELLATION_DEPTH {
                *l += 1;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    let lines = |br: &[f64], levels: &[u32]| {
        let mut out = vec![br[0]];
        for (k, l) in levels.iter().enumerate() {
            let n = 1usize << l;
            for c in 1..=n {
                out.push(if c == n {
                    br[k + 1]
                } else {
                    br[k] + (br[k + 1] - br[k]) * c as f64 / n as f64
                });
            }
        }
        out
    };
    let u_lines = lines(&bu, &level_u);
    let v_lines = lines(&bv, &level_v);
    let (mu, mv) = (u_lines.len(), v_lines.len());
    let mut points = Vec::with_capacity(mu * mv);
    let mut params = Vec::with_capacity(mu * mv);
    for &v in &v_lines {
        for &u in &u_lines {
            points.push(surface.eval(u, v));
            params.push((u, v));
        }
    }
    let mut triangles = Vec::with_capacity(2 * (mu - 1) * (mv - 1));
    for b in 0..mv - 1 {
        for a in 0..mu - 1 {
            let v00 = b * mu + a;
            let (v10, v01, v11) = (v00 + 1, v00 + mu, v00 + mu + 1);
            if flipped {
                triangles.push([v00, v11, v10]);
                triangles.push([v00, v01, v11]);
            } else {
                triangles.push([v00, v10, v11]);
                triangles.push([v00, v11, v01]);
            }
        }
    }
    Ok(Tessellation {
        points,
        params,
        triangles,
        u_lines,
        v_lines,
        bound,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demo::SplitMix64;

    fn dist_to_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
        (p - crate::surface::closest_on_triangle(p, a, b, c).1).length()
    }

    #[test]
    fn tessellation_stays_within_tolerance_at_random_points() {
        let s = crate::patch::tests::test_surface();
        let ((u0, u1), (v0, v1)) = s.domain();
        for tol in [0.5, 0.05] {
            let t = tessellate(&s, tol, false).unwrap();
            assert!(t.bound <= tol, "bound {}", t.bound);
            let mesh = t.to_mesh().unwrap();
            let mut rng = SplitMix64::new(11);
            let mut worst: f64 = 0.0;
            for _ in 0..300 {
                let (u, v) = (rng.range(u0, u1), rng.range(v0, v1));
                let x = s.eval(u, v);
                let d = mesh
                    .triangles
                    .iter()
                    .map(|tr| {
                        dist_to_triangle(
                            x,
                            mesh.points[tr[0]],
                            mesh.points[tr[1]],
                            mesh.points[tr[2]],
                        )
                    })
                    .fold(f64::INFINITY, f64::min);
                worst = worst.max(d);
            }
            assert!(
                worst <= tol,
                "tolerance {tol}: a surface point is {worst} from the mesh"
            );
            // Coarser tolerance, fewer triangles; the vertices are on the surface.
            for (x, (u, v)) in t.points.iter().zip(&t.params) {
                assert!((s.eval(*u, *v) - *x).length() < 1e-12);
            }
            eprintln!(
                "tolerance {tol}: {} triangles, worst {worst:.4}",
                t.triangles.len()
            );
        }
        let coarse = tessellate(&s, 0.5, false).unwrap();
        let fine = tessellate(&s, 0.05, false).unwrap();
        assert!(coarse.triangles.len() < fine.triangles.len());
        // Winding: counter-clockwise about S_u x S_v, or the other way when flipped.
        let flipped = tessellate(&s, 0.5, true).unwrap();
        for (tris, sign) in [(&coarse.triangles, 1.0), (&flipped.triangles, -1.0)] {
            for tr in tris.iter().step_by(7) {
                let (a, b, c) = (
                    coarse.points[tr[0]],
                    coarse.points[tr[1]],
                    coarse.points[tr[2]],
                );
                let n = (b - a).cross(c - a);
                let (u, v) = coarse.params[tr[0]];
                let (uc, vc) = coarse.params[tr[2]];
                let m = s.normal(0.5 * (u + uc), 0.5 * (v + vc));
                assert!(sign * n.dot(m) > 0.0, "triangle {tr:?}");
            }
        }
        assert!(tessellate(&s, 0.0, false).is_err());
    }
}
