//! Surface patches: tensor-product NURBS surfaces made by skinning compatible section
//! curves (a skeleton's ribs), bilinearly blended Coons patches between four boundary
//! curves, bicubic Bézier patch networks through a grid of curves; their evaluation
//! (points, derivatives, normals, the closest point), adaptive tessellation to a
//! chordal tolerance, and the exact surface as IGES (entity 128) and Wavefront OBJ
//! free-form text.
//!
//! Conventions: `u` runs along the section curves (a rib's own parameter, mapped to
//! `[0, 1]`), `v` across them (`v_k` the `k`-th rib's parameter). Control points are
//! stored `u` fastest: point `(i, j)` is `homogeneous()[j * count_u + i]`, the order
//! IGES and OBJ list them in.
//!
//! ```
//! use georibbon::curve::Nurbs;
//! use georibbon::patch::{skin, SkinOptions};
//! use glam::DVec3;
//! // Three parallel straight sections lofted into a surface through all three.
//! let rib = |y: f64, z: f64| Nurbs::from_polyline(&[DVec3::new(0.0, y, 0.0), DVec3::new(10.0, y, z)]);
//! let ribs = [rib(0.0, 0.0)?, rib(5.0, 2.0)?, rib(10.0, 0.0)?];
//! let s = skin(&ribs, &SkinOptions::default())?;
//! assert!((s.surface.eval(1.0, s.v_params[1]) - DVec3::new(10.0, 5.0, 2.0)).length() < 1e-9);
//! # Ok::<_, georibbon::Error>(())
//! ```

use glam::{DVec3, DVec4};

use crate::curve::{basis_derivatives, find_span, CurveError, Nurbs};

mod coons;
mod skin;
mod tess;
mod write;

pub use coons::{bezier_network, coons, BezierPatch, CornerMismatch};
pub use skin::{skin, CrossParameterization, SkinOptions, Skinned};
pub use tess::{tessellate, Tessellation, MAX_TESSELLATION_DEPTH};
pub use write::{check_iges_name, write_iges, write_obj_freeform};

/// Errors of building surface patches.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PatchError {
    /// A curve operation failed (invalid curve, incompatible knots).
    #[error(transparent)]
    Curve(#[from] CurveError),
    /// The surface's degree, knots or control net are inconsistent.
    #[error("invalid NURBS surface: {0}")]
    InvalidSurface(String),
    /// Too few section curves for the chosen cross degree.
    #[error(
        "skinning needs at least {needed} section curves for cross degree {degree}, got {got}"
    )]
    TooFewSections {
        /// The number needed.
        needed: usize,
        /// The cross degree.
        degree: usize,
        /// The number given.
        got: usize,
    },
    /// Two consecutive section curves coincide, so no cross parameter can separate them.
    #[error("section curves {} and {} coincide (distance 0 between them)", first + 1, first + 2)]
    CoincidentSections {
        /// The first of the two (0-based; printed 1-based).
        first: usize,
    },
    /// The interpolation in homogeneous coordinates gave a non-positive weight.
    #[error(
        "skinning the rational sections gave control weight {weight} at control point ({}, {}) \
         (expected > 0): the sections' weights vary too much from one to the next",
        i + 1, j + 1
    )]
    NonPositiveWeight {
        /// Control point index along u (0-based).
        i: usize,
        /// Control point index across (0-based).
        j: usize,
        /// The weight.
        weight: f64,
    },
    /// A Coons patch needs exactly four boundary curves.
    #[error("a Coons patch needs exactly 4 boundary curves, got {got}")]
    WrongCurveCount {
        /// The number given.
        got: usize,
    },
    /// The four boundary curves do not meet at their corners.
    #[error("{0}")]
    Corners(CornerMismatch),
    /// A Coons patch from rational boundaries is not one NURBS surface.
    #[error(
        "boundary curve {} is rational (weights not all equal): a Coons patch is made from \
         polynomial curves (PLines, B-splines, Bézier curves)", curve + 1
    )]
    RationalBoundary {
        /// The curve (0-based; printed 1-based).
        curve: usize,
    },
    /// An option is out of range.
    #[error("{option} = {value}: {reason}")]
    InvalidOption {
        /// The option's name.
        option: &'static str,
        /// Its value, as text.
        value: String,
        /// What was expected.
        reason: &'static str,
    },
}

/// A tensor-product non-uniform rational B-spline surface: degrees `(p, q)`, clamped
/// knot vectors in `u` and `v`, and a `count_u x count_v` net of homogeneous control
/// points `(w x, w y, w z, w)` stored `u` fastest.
#[derive(Debug, Clone, PartialEq)]
pub struct NurbsSurface {
    degree_u: usize,
    degree_v: usize,
    knots_u: Vec<f64>,
    knots_v: Vec<f64>,
    count_u: usize,
    count_v: usize,
    ctrl: Vec<DVec4>,
}

/// The closest point on a surface to a query point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceNearest {
    /// Its `u` parameter.
    pub u: f64,
    /// Its `v` parameter.
    pub v: f64,
    /// The point.
    pub point: DVec3,
    /// Its distance to the query point.
    pub distance: f64,
}

fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

impl NurbsSurface {
    /// A surface from its degrees, knots and homogeneous control net (`u` fastest).
    ///
    /// # Errors
    /// [`PatchError::Curve`] for knot vectors a NURBS curve of that degree would refuse
    /// (not clamped, decreasing, wrong count), [`PatchError::InvalidSurface`] for a net
    /// of the wrong size, a non-finite control point or a weight <= 0.
    pub fn try_new(
        degree_u: usize,
        degree_v: usize,
        knots_u: Vec<f64>,
        knots_v: Vec<f64>,
        ctrl: Vec<DVec4>,
    ) -> Result<Self, PatchError> {
        let count_u = knots_u.len().saturating_sub(degree_u + 1);
        let count_v = knots_v.len().saturating_sub(degree_v + 1);
        // Knot checks of the curve type.
        Nurbs::try_new(degree_u, knots_u.clone(), vec![DVec4::W; count_u])?;
        Nurbs::try_new(degree_v, knots_v.clone(), vec![DVec4::W; count_v])?;
        if ctrl.len() != count_u * count_v {
            return Err(PatchError::InvalidSurface(format!(
                "{count_u} x {count_v} control points are needed, got {}",
                ctrl.len()
            )));
        }
        for (k, c) in ctrl.iter().enumerate() {
            if !c.is_finite() || c.w <= 0.0 {
                return Err(PatchError::InvalidSurface(format!(
                    "control point ({}, {}) is {c} (expected finite, weight > 0)",
                    k % count_u + 1,
                    k / count_u + 1
                )));
            }
        }
        Ok(NurbsSurface {
            degree_u,
            degree_v,
            knots_u,
            knots_v,
            count_u,
            count_v,
            ctrl,
        })
    }

    /// Degree in `u`.
    pub fn degree_u(&self) -> usize {
        self.degree_u
    }
    /// Degree in `v`.
    pub fn degree_v(&self) -> usize {
        self.degree_v
    }
    /// Knot vector in `u`.
    pub fn knots_u(&self) -> &[f64] {
        &self.knots_u
    }
    /// Knot vector in `v`.
    pub fn knots_v(&self) -> &[f64] {
        &self.knots_v
    }
    /// Number of control points along `u`.
    pub fn count_u(&self) -> usize {
        self.count_u
    }
    /// Number of control points along `v`.
    pub fn count_v(&self) -> usize {
        self.count_v
    }
    /// The homogeneous control net, `u` fastest.
    pub fn homogeneous(&self) -> &[DVec4] {
        &self.ctrl
    }
    /// The Cartesian control point `(i, j)`.
    pub fn control_point(&self, i: usize, j: usize) -> DVec3 {
        let h = self.ctrl[j * self.count_u + i];
        h.truncate() / h.w
    }
    /// The Cartesian control points, `u` fastest.
    pub fn control_points(&self) -> Vec<DVec3> {
        self.ctrl.iter().map(|h| h.truncate() / h.w).collect()
    }
    /// The weights, `u` fastest.
    pub fn weights(&self) -> Vec<f64> {
        self.ctrl.iter().map(|h| h.w).collect()
    }
    /// Whether the weights differ (otherwise the surface is a polynomial B-spline).
    pub fn is_rational(&self) -> bool {
        let w0 = self.ctrl[0].w;
        self.ctrl.iter().any(|h| h.w != w0)
    }
    /// The parameter domain `((u0, u1), (v0, v1))`.
    pub fn domain(&self) -> ((f64, f64), (f64, f64)) {
        let (p, q) = (self.degree_u, self.degree_v);
        (
            (self.knots_u[p], self.knots_u[self.knots_u.len() - p - 1]),
            (self.knots_v[q], self.knots_v[self.knots_v.len() - q - 1]),
        )
    }

    /// The control net as polylines: every row (constant `j`, along `u`) then every
    /// column (constant `i`, along `v`), for viewing.
    pub fn control_net_lines(&self) -> Vec<Vec<DVec3>> {
        let mut out = Vec::with_capacity(self.count_u + self.count_v);
        for j in 0..self.count_v {
            out.push(
                (0..self.count_u)
                    .map(|i| self.control_point(i, j))
                    .collect(),
            );
        }
        for i in 0..self.count_u {
            out.push(
                (0..self.count_v)
                    .map(|j| self.control_point(i, j))
                    .collect(),
            );
        }
        out
    }

    /// Homogeneous partial derivatives `A[k][l] = ∂^{k+l} S^w / ∂u^k ∂v^l`, `k + l <= d`.
    fn homogeneous_derivs(&self, u: f64, v: f64, d: usize) -> Vec<Vec<DVec4>> {
        let (p, q) = (self.degree_u, self.degree_v);
        let su = find_span(&self.knots_u, p, u);
        let sv = find_span(&self.knots_v, q, v);
        let nu = basis_derivatives(&self.knots_u, p, su, u, d);
        let nv = basis_derivatives(&self.knots_v, q, sv, v, d);
        let mut out = vec![vec![DVec4::ZERO; d + 1]; d + 1];
        let mut temp = vec![DVec4::ZERO; q + 1];
        for k in 0..=d.min(p) {
            for (s, t) in temp.iter_mut().enumerate() {
                let row = (sv - q + s) * self.count_u + su - p;
                *t = (0..=p).map(|r| self.ctrl[row + r] * nu[k][r]).sum();
            }
            for l in 0..=(d - k).min(q) {
                out[k][l] = (0..=q).map(|s| temp[s] * nv[l][s]).sum();
            }
        }
        out
    }

    /// Partial derivatives `S[k][l] = ∂^{k+l} S / ∂u^k ∂v^l` for `k + l <= d` (the
    /// rational quotient rule on the homogeneous ones; `S[0][0]` is the point).
    pub fn derivatives(&self, u: f64, v: f64, d: usize) -> Vec<Vec<DVec3>> {
        let a = self.homogeneous_derivs(u, v, d);
        let w = |k: usize, l: usize| a[k][l].w;
        let mut s = vec![vec![DVec3::ZERO; d + 1]; d + 1];
        for k in 0..=d {
            for l in 0..=d - k {
                let mut v = a[k][l].truncate();
                for j in 1..=l {
                    v -= s[k][l - j] * (binomial(l, j) * w(0, j));
                }
                for i in 1..=k {
                    v -= s[k - i][l] * (binomial(k, i) * w(i, 0));
                    let mut v2 = DVec3::ZERO;
                    for j in 1..=l {
                        v2 += s[k - i][l - j] * (binomial(l, j) * w(i, j));
                    }
                    v -= v2 * binomial(k, i);
                }
                s[k][l] = v / w(0, 0);
            }
        }
        s
    }

    /// The point at `(u, v)`.
    pub fn eval(&self, u: f64, v: f64) -> DVec3 {
        let h = self.homogeneous_derivs(u, v, 0)[0][0];
        h.truncate() / h.w
    }

    /// The point and the first partial derivatives `(S, S_u, S_v)`.
    pub fn eval_with_partials(&self, u: f64, v: f64) -> (DVec3, DVec3, DVec3) {
        let d = self.derivatives(u, v, 1);
        (d[0][0], d[1][0], d[0][1])
    }

    /// The unit normal `S_u × S_v / |S_u × S_v|` (zero where the surface is singular).
    pub fn normal(&self, u: f64, v: f64) -> DVec3 {
        let (_, su, sv) = self.eval_with_partials(u, v);
        su.cross(sv).normalize_or_zero()
    }

    /// The closest point of the surface to `p`: the nearest of a grid of samples (four
    /// per knot span and direction, at least 16 each way) as the start, then Newton's
    /// method on `(S - p)·S_u = (S - p)·S_v = 0` (Gauss–Newton where the Hessian is not
    /// positive definite), kept inside the domain.
    pub fn closest_point(&self, p: DVec3) -> SurfaceNearest {
        let ((u0, u1), (v0, v1)) = self.domain();
        let spans_u = self.count_u - self.degree_u;
        let spans_v = self.count_v - self.degree_v;
        let (mu, mv) = ((4 * spans_u).max(16), (4 * spans_v).max(16));
        let mut best = (f64::INFINITY, u0, v0);
        for b in 0..=mv {
            let v = v0 + (v1 - v0) * b as f64 / mv as f64;
            for a in 0..=mu {
                let u = u0 + (u1 - u0) * a as f64 / mu as f64;
                let d = (self.eval(u, v) - p).length_squared();
                if d < best.0 {
                    best = (d, u, v);
                }
            }
        }
        let (_, mut u, mut v) = best;
        for _ in 0..50 {
            let s = self.derivatives(u, v, 2);
            let r = s[0][0] - p;
            let (su, sv) = (s[1][0], s[0][1]);
            let f = r.dot(su);
            let g = r.dot(sv);
            let (mut a, mut b, mut c) = (
                su.dot(su) + r.dot(s[2][0]),
                su.dot(sv) + r.dot(s[1][1]),
                sv.dot(sv) + r.dot(s[0][2]),
            );
            if !(a > 0.0 && a * c - b * b > 0.0) {
                a = su.dot(su);
                b = su.dot(sv);
                c = sv.dot(sv);
            }
            let det = a * c - b * b;
            if det.abs() < 1e-300 {
                break;
            }
            let du = -(c * f - b * g) / det;
            let dv = -(a * g - b * f) / det;
            let nu = (u + du).clamp(u0, u1);
            let nv = (v + dv).clamp(v0, v1);
            let done = (nu - u).abs() <= 1e-15 * (u1 - u0) && (nv - v).abs() <= 1e-15 * (v1 - v0);
            u = nu;
            v = nv;
            if done {
                break;
            }
        }
        let point = self.eval(u, v);
        SurfaceNearest {
            u,
            v,
            point,
            distance: (point - p).length(),
        }
    }

    /// Row `j` of the net as a curve in `u`.
    fn row(&self, j: usize) -> Nurbs {
        Nurbs::from_parts_unchecked(
            self.degree_u,
            self.knots_u.clone(),
            self.ctrl[j * self.count_u..(j + 1) * self.count_u].to_vec(),
        )
    }

    /// Column `i` of the net as a curve in `v`.
    fn column(&self, i: usize) -> Nurbs {
        Nurbs::from_parts_unchecked(
            self.degree_v,
            self.knots_v.clone(),
            (0..self.count_v)
                .map(|j| self.ctrl[j * self.count_u + i])
                .collect(),
        )
    }

    /// Apply a curve operation to every row (`along_u`) or column; the operation must
    /// give every row the same knots (it does when it depends only on the knots).
    fn map_curves(
        &self,
        along_u: bool,
        op: impl Fn(&Nurbs) -> Result<Nurbs, CurveError>,
    ) -> Result<NurbsSurface, PatchError> {
        let curves: Vec<Nurbs> = if along_u {
            (0..self.count_v)
                .map(|j| op(&self.row(j)))
                .collect::<Result<_, _>>()?
        } else {
            (0..self.count_u)
                .map(|i| op(&self.column(i)))
                .collect::<Result<_, _>>()?
        };
        let c0 = &curves[0];
        let n = c0.homogeneous().len();
        if along_u {
            let ctrl = curves
                .iter()
                .flat_map(|c| c.homogeneous().to_vec())
                .collect();
            NurbsSurface::try_new(
                c0.degree(),
                self.degree_v,
                c0.knots().to_vec(),
                self.knots_v.clone(),
                ctrl,
            )
        } else {
            let mut ctrl = vec![DVec4::ZERO; n * self.count_u];
            for (i, c) in curves.iter().enumerate() {
                for (j, h) in c.homogeneous().iter().enumerate() {
                    ctrl[j * self.count_u + i] = *h;
                }
            }
            NurbsSurface::try_new(
                self.degree_u,
                c0.degree(),
                self.knots_u.clone(),
                c0.knots().to_vec(),
                ctrl,
            )
        }
    }

    /// The same surface with its degrees raised by `tu` in `u` and `tv` in `v`.
    ///
    /// # Errors
    /// As [`Nurbs::elevated`].
    pub fn elevated(&self, tu: usize, tv: usize) -> Result<NurbsSurface, PatchError> {
        let s = if tu > 0 {
            self.map_curves(true, |c| c.elevated(tu))?
        } else {
            self.clone()
        };
        if tv > 0 {
            s.map_curves(false, |c| c.elevated(tv))
        } else {
            Ok(s)
        }
    }

    /// The same surface with the knots `add_u` inserted in `u` and `add_v` in `v`.
    ///
    /// # Errors
    /// As [`Nurbs::refined`].
    pub fn refined(&self, add_u: &[f64], add_v: &[f64]) -> Result<NurbsSurface, PatchError> {
        let s = if add_u.is_empty() {
            self.clone()
        } else {
            self.map_curves(true, |c| c.refined(add_u))?
        };
        if add_v.is_empty() {
            Ok(s)
        } else {
            s.map_curves(false, |c| c.refined(add_v))
        }
    }

    /// The rational Bézier patches of the surface, one per pair of non-empty knot spans,
    /// `v` span outer, `u` span inner (every interior knot inserted up to the degree).
    pub fn bezier_patches(&self) -> Vec<BezierPatch> {
        let (p, q) = (self.degree_u, self.degree_v);
        let extra = |knots: &[f64], deg: usize| {
            let m = knots.len();
            let mut add = Vec::new();
            let mut i = deg + 1;
            while i < m - deg - 1 {
                let v = knots[i];
                let mut mult = 0;
                while i < m - deg - 1 && knots[i] == v {
                    mult += 1;
                    i += 1;
                }
                add.extend(std::iter::repeat_n(v, deg - mult));
            }
            add
        };
        let s = self
            .refined(&extra(&self.knots_u, p), &extra(&self.knots_v, q))
            .unwrap_or_else(|_| self.clone());
        let bu = breaks(&s.knots_u, p);
        let bv = breaks(&s.knots_v, q);
        let mut out = Vec::with_capacity((bu.len() - 1) * (bv.len() - 1));
        for b in 0..bv.len() - 1 {
            for a in 0..bu.len() - 1 {
                let mut ctrl = Vec::with_capacity((p + 1) * (q + 1));
                for j in 0..=q {
                    for i in 0..=p {
                        ctrl.push(s.ctrl[(b * q + j) * s.count_u + a * p + i]);
                    }
                }
                out.push(BezierPatch {
                    u: (bu[a], bu[a + 1]),
                    v: (bv[b], bv[b + 1]),
                    degree_u: p,
                    degree_v: q,
                    ctrl,
                });
            }
        }
        out
    }
}

/// The distinct knots of the domain of a clamped knot vector.
pub(crate) fn breaks(knots: &[f64], p: usize) -> Vec<f64> {
    let (a, b) = (knots[p], knots[knots.len() - p - 1]);
    let mut out: Vec<f64> = Vec::new();
    for &k in knots {
        if k >= a && k <= b && out.last() != Some(&k) {
            out.push(k);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rational biquadratic-by-cubic test surface.
    pub(crate) fn test_surface() -> NurbsSurface {
        let (p, q) = (2, 3);
        let ku = vec![0.0, 0.0, 0.0, 0.4, 1.0, 1.0, 1.0];
        let kv = vec![0.0, 0.0, 0.0, 0.0, 0.5, 2.0, 2.0, 2.0, 2.0];
        let (nu, nv) = (4, 5);
        let mut ctrl = Vec::new();
        for j in 0..nv {
            for i in 0..nu {
                let x = i as f64 * 10.0;
                let y = j as f64 * 7.0;
                let z = ((i * 3 + j * 5) % 7) as f64 - 3.0;
                let w = 1.0 + 0.3 * ((i + 2 * j) % 3) as f64;
                ctrl.push(DVec4::new(x * w, y * w, z * w, w));
            }
        }
        NurbsSurface::try_new(p, q, ku, kv, ctrl).unwrap()
    }

    #[test]
    fn patch_derivatives_match_finite_differences_and_normal_is_unit() {
        let s = test_surface();
        let h = 1e-6;
        for &(u, v) in &[(0.1, 0.2), (0.55, 1.3), (0.9, 1.9), (0.4, 0.5)] {
            let d = s.derivatives(u, v, 2);
            assert!((d[0][0] - s.eval(u, v)).length() < 1e-12);
            let fu = (s.eval(u + h, v) - s.eval(u - h, v)) / (2.0 * h);
            let fv = (s.eval(u, v + h) - s.eval(u, v - h)) / (2.0 * h);
            assert!(
                (d[1][0] - fu).length() < 1e-5 * fu.length().max(1.0),
                "Su at ({u},{v})"
            );
            assert!(
                (d[0][1] - fv).length() < 1e-5 * fv.length().max(1.0),
                "Sv at ({u},{v})"
            );
            let fuv =
                (s.derivatives(u + h, v, 1)[0][1] - s.derivatives(u - h, v, 1)[0][1]) / (2.0 * h);
            assert!(
                (d[1][1] - fuv).length() < 1e-4 * fuv.length().max(1.0),
                "Suv at ({u},{v})"
            );
            let n = s.normal(u, v);
            assert!((n.length() - 1.0).abs() < 1e-12 && n.dot(d[1][0]).abs() < 1e-9);
        }
    }

    #[test]
    fn patch_closest_point_finds_the_foot_of_an_offset_point() {
        let s = test_surface();
        for &(u, v) in &[(0.3, 0.7), (0.8, 1.5), (0.05, 0.1)] {
            let foot = s.eval(u, v);
            let q = foot + s.normal(u, v) * 0.5;
            let c = s.closest_point(q);
            assert!(c.distance <= 0.5 + 1e-9, "({u},{v}): {c:?}");
            // The residual is normal to the surface at the answer.
            let (_, su, sv) = s.eval_with_partials(c.u, c.v);
            let r = (q - c.point).normalize();
            assert!(r.dot(su.normalize()).abs() < 1e-8 && r.dot(sv.normalize()).abs() < 1e-8);
        }
    }

    #[test]
    fn patch_elevation_refinement_and_bezier_patches_keep_the_surface() {
        let s = test_surface();
        let e = s.elevated(1, 2).unwrap();
        let r = s.refined(&[0.2, 0.7, 0.7], &[1.0, 1.5]).unwrap();
        let patches = s.bezier_patches();
        assert_eq!(patches.len(), 2 * 2);
        let mut worst: f64 = 0.0;
        for a in 0..=40 {
            for b in 0..=40 {
                let (u, v) = (a as f64 / 40.0, 2.0 * b as f64 / 40.0);
                let x = s.eval(u, v);
                worst = worst.max((e.eval(u, v) - x).length());
                worst = worst.max((r.eval(u, v) - x).length());
                let p = patches
                    .iter()
                    .find(|p| u >= p.u.0 && u <= p.u.1 && v >= p.v.0 && v <= p.v.1)
                    .unwrap();
                worst = worst.max((p.eval(u, v) - x).length());
            }
        }
        assert!(worst < 1e-12, "moved {worst:e}");
    }
}
