//! Rational Bézier curves in homogeneous coordinates.

use glam::{DVec3, DVec4};

use super::bezier::{bernstein_roots, de_casteljau, diff_net, elevate_net, split_net};
use super::{CurveError, Nurbs, ParamCurve};

/// Largest accepted ratio between the largest and smallest value of a rational curve's
/// weight function on its domain. Beyond it the curve is numerically a pole: points far
/// from every control point, derivatives of order 1e12.
pub const MAX_WEIGHT_RATIO: f64 = 1e12;

/// A rational Bézier curve on `[0, 1]`, stored as homogeneous control points
/// `(w x, w y, w z, w)` and evaluated by de Casteljau in 4D, then projected to `w = 1`.
///
/// Construction checks that the weight function `w(t) = Σ B_i(t) w_i` stays positive on
/// `[0, 1]` and within [`MAX_WEIGHT_RATIO`]: where it reaches zero the curve runs off to
/// infinity (the divergence danger of rational curves).
#[derive(Debug, Clone, PartialEq)]
pub struct RationalBezier {
    hom: Vec<DVec4>,
}

impl RationalBezier {
    /// From Cartesian control points and their weights (all finite and > 0).
    ///
    /// # Errors
    /// [`CurveError::TooFewNodes`], [`CurveError::NonFiniteNode`],
    /// [`CurveError::LengthMismatch`], [`CurveError::NonPositiveWeight`],
    /// [`CurveError::DivergentWeights`] (weights more unbalanced than
    /// [`MAX_WEIGHT_RATIO`]).
    pub fn new(points: &[DVec3], weights: &[f64]) -> Result<Self, CurveError> {
        if points.len() < 2 {
            return Err(CurveError::TooFewNodes {
                kind: "rational Bézier curve",
                needed: 2,
                got: points.len(),
            });
        }
        super::check_finite(points)?;
        let hom = super::homogenize(points, weights, "weights, one per control point")?;
        Self::from_homogeneous(hom)
    }

    /// A closed rational Bézier curve: the first point and weight are appended at the
    /// end.
    ///
    /// # Errors
    /// As [`RationalBezier::new`].
    pub fn new_closed(points: &[DVec3], weights: &[f64]) -> Result<Self, CurveError> {
        let mut p = points.to_vec();
        let mut w = weights.to_vec();
        if let (Some(&a), Some(&b)) = (points.first(), weights.first()) {
            p.push(a);
            w.push(b);
        }
        Self::new(&p, &w)
    }

    /// From homogeneous control points `(w x, w y, w z, w)`. Individual weights may be
    /// negative as long as the weight function stays positive on `[0, 1]`.
    ///
    /// # Errors
    /// [`CurveError::TooFewNodes`], [`CurveError::NonFiniteNode`] (any non-finite
    /// component), [`CurveError::DivergentWeights`] when the weight function has a root
    /// on `[0, 1]`, is negative there, or varies by more than [`MAX_WEIGHT_RATIO`].
    pub fn from_homogeneous(hom: Vec<DVec4>) -> Result<Self, CurveError> {
        if hom.len() < 2 {
            return Err(CurveError::TooFewNodes {
                kind: "rational Bézier curve",
                needed: 2,
                got: hom.len(),
            });
        }
        for (index, h) in hom.iter().enumerate() {
            if !h.is_finite() {
                return Err(CurveError::NonFiniteNode {
                    index,
                    x: h.x,
                    y: h.y,
                    z: h.z,
                });
            }
        }
        let w: Vec<f64> = hom.iter().map(|h| h.w).collect();
        check_weight_function(&w, 0)?;
        Ok(RationalBezier { hom })
    }

    pub(crate) fn from_homogeneous_unchecked(hom: Vec<DVec4>) -> Self {
        RationalBezier { hom }
    }

    /// The degree.
    pub fn degree(&self) -> usize {
        self.hom.len() - 1
    }

    /// The homogeneous control points `(w x, w y, w z, w)`.
    pub fn homogeneous(&self) -> &[DVec4] {
        &self.hom
    }

    /// The Cartesian control points (projected to `w = 1`).
    pub fn control_points(&self) -> Vec<DVec3> {
        self.hom.iter().map(|h| h.truncate() / h.w).collect()
    }

    /// The weights.
    pub fn weights(&self) -> Vec<f64> {
        self.hom.iter().map(|h| h.w).collect()
    }

    /// The domain, always `(0, 1)`.
    pub fn domain(&self) -> (f64, f64) {
        (0.0, 1.0)
    }

    /// The point at `t`.
    pub fn eval(&self, t: f64) -> DVec3 {
        let h = de_casteljau(&self.hom, t);
        h.truncate() / h.w
    }

    /// The `order`-th derivative of the projected curve at `t` (quotient rule applied to
    /// the homogeneous derivatives).
    pub fn derivative(&self, t: f64, order: usize) -> DVec3 {
        let hd: Vec<DVec4> = (0..=order)
            .map(|k| {
                let d = diff_net(&self.hom, k);
                if d.is_empty() {
                    DVec4::ZERO
                } else {
                    de_casteljau(&d, t)
                }
            })
            .collect();
        project_derivs(&hd)
    }

    /// Split at `t` into the pieces on `[0, t]` and `[t, 1]`, each on `[0, 1]`.
    pub fn split(&self, t: f64) -> (RationalBezier, RationalBezier) {
        let (a, b) = split_net(&self.hom, t);
        (RationalBezier { hom: a }, RationalBezier { hom: b })
    }

    /// The same curve with degree one higher (elevation in homogeneous coordinates).
    pub fn elevate(&self) -> RationalBezier {
        RationalBezier {
            hom: elevate_net(&self.hom),
        }
    }

    /// A bounding box `(min, max)` of the curve on `[0, 1]` that is at most `tolerance`
    /// larger than the tight box on each side: the projected control points of pieces
    /// subdivided until each piece's control box exceeds its end points' box by less than
    /// `tolerance` (valid because the weight function is positive, so each piece lies in
    /// the convex hull of its projected control points).
    pub fn bbox(&self, tolerance: f64) -> (DVec3, DVec3) {
        fn rec(h: &[DVec4], tol: f64, depth: u32, lo: &mut DVec3, hi: &mut DVec3) {
            let pts: Vec<DVec3> = h.iter().map(|q| q.truncate() / q.w).collect();
            let (clo, chi) = super::bezier::bbox_of(&pts);
            let e0 = pts[0];
            let e1 = pts[pts.len() - 1];
            let (elo, ehi) = (e0.min(e1), e0.max(e1));
            let inside = clo.cmpge(*lo).all() && chi.cmple(*hi).all();
            if inside {
                return;
            }
            *lo = lo.min(elo);
            *hi = hi.max(ehi);
            if depth >= 40 || ((elo - clo).max_element() <= tol && (chi - ehi).max_element() <= tol)
            {
                *lo = lo.min(clo);
                *hi = hi.max(chi);
                return;
            }
            let (a, b) = split_net(h, 0.5);
            rec(&a, tol, depth + 1, lo, hi);
            rec(&b, tol, depth + 1, lo, hi);
        }
        let tol = if tolerance > 0.0 { tolerance } else { 1e-12 };
        let p0 = self.eval(0.0);
        let p1 = self.eval(1.0);
        let (mut lo, mut hi) = (p0.min(p1), p0.max(p1));
        rec(&self.hom, tol, 0, &mut lo, &mut hi);
        (lo, hi)
    }

    /// The exact NURBS form (clamped knots on `[0, 1]`).
    pub fn to_nurbs(&self) -> Nurbs {
        Nurbs::from_bezier_segments(&[0.0, 1.0], std::slice::from_ref(self))
    }
}

impl ParamCurve for RationalBezier {
    fn domain(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn eval(&self, t: f64) -> DVec3 {
        RationalBezier::eval(self, t)
    }
    fn derivative(&self, t: f64, order: usize) -> DVec3 {
        RationalBezier::derivative(self, t, order)
    }
    fn breakpoints(&self) -> Vec<f64> {
        vec![0.0, 1.0]
    }
    fn is_closed(&self) -> bool {
        self.eval(0.0) == self.eval(1.0)
    }
    fn bezier_segments(&self) -> Vec<RationalBezier> {
        vec![self.clone()]
    }
    fn to_nurbs(&self) -> Nurbs {
        RationalBezier::to_nurbs(self)
    }
}

/// Check that the weight polynomial with Bernstein coefficients `w` is positive on
/// [0, 1] and not more unbalanced than [`MAX_WEIGHT_RATIO`]. `segment` names the piece in
/// the error; the reported `t` is on the piece's own [0, 1].
pub(crate) fn check_weight_function(w: &[f64], segment: usize) -> Result<(), CurveError> {
    let mut roots = Vec::new();
    bernstein_roots(w, &mut roots);
    if let Some(&t) = roots.first() {
        return Err(CurveError::DivergentWeights {
            segment,
            t,
            weight: de_casteljau(w, t),
        });
    }
    if w[0] < 0.0 {
        return Err(CurveError::DivergentWeights {
            segment,
            t: 0.0,
            weight: w[0],
        });
    }
    // All positive on [0,1]: min of w(t) >= min coefficient, max <= max coefficient.
    let (mn, mx) = w
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    if mn <= 0.0 || mx / mn > MAX_WEIGHT_RATIO {
        // Locate the smallest value of w(t) on a fine grid to report it.
        let (t, weight) = (0..=1000)
            .map(|k| {
                let t = k as f64 / 1000.0;
                (t, de_casteljau(w, t))
            })
            .fold((0.0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
        let max_val = (0..=1000)
            .map(|k| de_casteljau(w, k as f64 / 1000.0))
            .fold(f64::NEG_INFINITY, f64::max);
        if weight <= 0.0 || max_val / weight > MAX_WEIGHT_RATIO {
            return Err(CurveError::DivergentWeights { segment, t, weight });
        }
    }
    Ok(())
}

/// Derivatives of the projected curve `C = A / w` from the homogeneous derivatives
/// `h[k] = (A^(k), w^(k))`, k = 0..=order; returns `C^(order)`.
/// `C^(k) = (A^(k) - Σ_{i=1..k} C(k,i) w^(i) C^(k-i)) / w`.
pub(crate) fn project_derivs(h: &[DVec4]) -> DVec3 {
    let order = h.len() - 1;
    let w = h[0].w;
    let mut c: Vec<DVec3> = Vec::with_capacity(order + 1);
    for k in 0..=order {
        let mut v = h[k].truncate();
        let mut binom = 1.0;
        for i in 1..=k {
            binom = binom * (k - i + 1) as f64 / i as f64;
            v -= c[k - i] * (binom * h[i].w);
        }
        c.push(v / w);
    }
    c[order]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quarter_circle(r: f64) -> RationalBezier {
        let s = std::f64::consts::FRAC_1_SQRT_2;
        RationalBezier::new(
            &[
                DVec3::new(r, 0.0, 0.0),
                DVec3::new(r, r, 0.0),
                DVec3::new(0.0, r, 0.0),
            ],
            &[1.0, s, 1.0],
        )
        .unwrap()
    }

    #[test]
    fn rational_quadratic_reproduces_circular_arc() {
        // Arcs of several opening angles θ: middle weight cos(θ/2).
        for &theta in &[0.3f64, 1.0, std::f64::consts::FRAC_PI_2, 2.5] {
            let r = 3.7;
            let h = theta / 2.0;
            let p1 = DVec3::new(r / h.cos(), 0.0, 0.0);
            let pts = [
                DVec3::new(r * h.cos(), -r * h.sin(), 0.0),
                p1,
                DVec3::new(r * h.cos(), r * h.sin(), 0.0),
            ];
            let c = RationalBezier::new(&pts, &[1.0, h.cos(), 1.0]).unwrap();
            for k in 0..=50 {
                let t = k as f64 / 50.0;
                let p = c.eval(t);
                assert!(
                    (p.length() - r).abs() < 1e-12 * r,
                    "θ={theta} t={t} |p|={}",
                    p.length()
                );
                // Tangent is perpendicular to the radius; curvature is 1/r.
                let d1 = c.derivative(t, 1);
                let d2 = c.derivative(t, 2);
                assert!(p.dot(d1).abs() < 1e-11 * r * d1.length(), "θ={theta} t={t}");
                let kappa = d1.cross(d2).length() / d1.length().powi(3);
                assert!((kappa - 1.0 / r).abs() < 1e-11, "θ={theta} t={t} κ={kappa}");
                // The curvature vector points to the centre (the origin), length 1/r.
                let kv = ParamCurve::curvature_vector(&c, t);
                assert!(
                    (kv + p / (r * r)).length() < 1e-11,
                    "θ={theta} t={t} κ-vector {kv}"
                );
            }
        }
    }

    #[test]
    fn rational_derivative_matches_finite_difference() {
        let c = RationalBezier::new(
            &[
                DVec3::ZERO,
                DVec3::new(1.0, 2.0, 0.0),
                DVec3::new(3.0, 1.0, 1.0),
                DVec3::new(4.0, 0.0, 0.0),
            ],
            &[1.0, 3.0, 0.5, 2.0],
        )
        .unwrap();
        let h = 1e-5;
        for k in 1..10 {
            let t = k as f64 / 10.0;
            for order in 1..=3 {
                let fd =
                    (c.derivative(t + h, order - 1) - c.derivative(t - h, order - 1)) / (2.0 * h);
                let an = c.derivative(t, order);
                assert!(
                    (fd - an).length() < 1e-5 * an.length().max(1.0),
                    "t={t} order={order}: {fd} vs {an}"
                );
            }
        }
    }

    #[test]
    fn rational_split_elevate_bbox() {
        let c = quarter_circle(2.0);
        let (a, b) = c.split(0.4);
        let e = c.elevate();
        for k in 0..=10 {
            let u = k as f64 / 10.0;
            assert!((a.eval(u) - c.eval(0.4 * u)).length() < 1e-14);
            assert!((b.eval(u) - c.eval(0.4 + 0.6 * u)).length() < 1e-14);
            assert!((e.eval(u) - c.eval(u)).length() < 1e-14);
        }
        let (lo, hi) = c.bbox(1e-9);
        assert!(
            (lo - DVec3::ZERO).length() < 1e-9 && (hi - DVec3::new(2.0, 2.0, 0.0)).length() < 1e-9,
            "{lo} {hi}"
        );
    }

    #[test]
    fn rational_rejects_bad_weights() {
        let p = [DVec3::ZERO, DVec3::X, DVec3::Y];
        assert!(matches!(
            RationalBezier::new(&p, &[1.0, 0.0, 1.0]),
            Err(CurveError::NonPositiveWeight { index: 1, .. })
        ));
        assert!(matches!(
            RationalBezier::new(&p, &[1.0, -2.0, 1.0]),
            Err(CurveError::NonPositiveWeight { index: 1, weight }) if weight == -2.0
        ));
        assert!(matches!(
            RationalBezier::new(&p, &[1.0, f64::NAN, 1.0]),
            Err(CurveError::NonPositiveWeight { .. })
        ));
        assert!(matches!(
            RationalBezier::new(&p, &[1.0, 1e-14, 1e-14]),
            Err(CurveError::DivergentWeights { .. })
        ));
        // Homogeneous with a negative middle weight: w(t) = (1-t)² - 2·2t(1-t) + t², root near
        // t = 0.5 ± sqrt(3)/... ; it must be detected with w(t) ≈ 0 at the reported t.
        let hom = vec![
            DVec4::new(0.0, 0.0, 0.0, 1.0),
            DVec4::new(-2.0, 0.0, 0.0, -2.0),
            DVec4::new(0.0, 1.0, 0.0, 1.0),
        ];
        match RationalBezier::from_homogeneous(hom) {
            Err(CurveError::DivergentWeights { t, weight, .. }) => {
                let s = 1.0 - t;
                let w = s * s - 4.0 * t * s + t * t;
                assert!(w.abs() < 1e-10 && weight.abs() < 1e-10, "t={t} w={w}");
            }
            other => panic!("expected DivergentWeights, got {other:?}"),
        }
        // Negative middle weight but weight function positive: accepted.
        let ok = vec![
            DVec4::new(0.0, 0.0, 0.0, 1.0),
            DVec4::new(-0.2, 0.0, 0.0, -0.2),
            DVec4::new(0.0, 1.0, 0.0, 1.0),
        ];
        assert!(RationalBezier::from_homogeneous(ok).is_ok());
    }
}
