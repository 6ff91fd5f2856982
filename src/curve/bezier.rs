//! Non-rational Bézier curves of any degree (de Casteljau).

use glam::DVec3;

use super::{check_finite, CurveError, Nurbs, ParamCurve, RationalBezier};

/// A Bézier curve of degree `n - 1` with `n` control points, on the domain `[0, 1]`.
///
/// The curve starts at the first and ends at the last control point, is tangent to the
/// control polygon there, and lies in the convex hull of its control points (the
/// Bernstein basis is non-negative and sums to one, see [`Bezier::basis`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Bezier {
    ctrl: Vec<DVec3>,
}

impl Bezier {
    /// A Bézier curve with these control points.
    ///
    /// # Errors
    /// [`CurveError::TooFewNodes`] for fewer than 2 points, [`CurveError::NonFiniteNode`]
    /// for NaN or infinite coordinates.
    pub fn new(control_points: Vec<DVec3>) -> Result<Self, CurveError> {
        if control_points.len() < 2 {
            return Err(CurveError::TooFewNodes {
                kind: "Bézier curve",
                needed: 2,
                got: control_points.len(),
            });
        }
        check_finite(&control_points)?;
        Ok(Bezier {
            ctrl: control_points,
        })
    }

    /// A closed Bézier curve: the first control point is appended at the end, so the
    /// curve starts and ends at it.
    ///
    /// # Errors
    /// As [`Bezier::new`].
    pub fn new_closed(mut control_points: Vec<DVec3>) -> Result<Self, CurveError> {
        if let Some(&first) = control_points.first() {
            control_points.push(first);
        }
        Self::new(control_points)
    }

    /// The degree (number of control points minus one).
    pub fn degree(&self) -> usize {
        self.ctrl.len() - 1
    }

    /// The control points.
    pub fn control_points(&self) -> &[DVec3] {
        &self.ctrl
    }

    /// The domain, always `(0, 1)`.
    pub fn domain(&self) -> (f64, f64) {
        (0.0, 1.0)
    }

    /// The Bernstein basis of `degree` at `t`: `B_i(t) = C(n,i) t^i (1-t)^(n-i)`.
    pub fn basis(degree: usize, t: f64) -> Vec<f64> {
        // Triangle scheme (stable, no binomials).
        let mut b = vec![0.0; degree + 1];
        b[0] = 1.0;
        let s = 1.0 - t;
        for j in 1..=degree {
            let mut saved = 0.0;
            for k in 0..j {
                let tmp = b[k];
                b[k] = saved + s * tmp;
                saved = t * tmp;
            }
            b[j] = saved;
        }
        b
    }

    /// The point at `t` (de Casteljau). Outside `[0, 1]` the polynomial is extrapolated.
    pub fn eval(&self, t: f64) -> DVec3 {
        de_casteljau(&self.ctrl, t)
    }

    /// The `order`-th derivative at `t` (zero above the degree).
    pub fn derivative(&self, t: f64, order: usize) -> DVec3 {
        let d = diff_net(&self.ctrl, order);
        if d.is_empty() {
            DVec3::ZERO
        } else {
            de_casteljau(&d, t)
        }
    }

    /// Split at `t` into the pieces on `[0, t]` and `[t, 1]`, each reparameterized to
    /// `[0, 1]`.
    pub fn split(&self, t: f64) -> (Bezier, Bezier) {
        let (a, b) = split_net(&self.ctrl, t);
        (Bezier { ctrl: a }, Bezier { ctrl: b })
    }

    /// The same curve with degree one higher.
    pub fn elevate(&self) -> Bezier {
        Bezier {
            ctrl: elevate_net(&self.ctrl),
        }
    }

    /// The exact axis-aligned bounding box `(min, max)` of the curve on `[0, 1]`, from
    /// the end points and the roots of each coordinate's derivative.
    pub fn bbox(&self) -> (DVec3, DVec3) {
        let mut lo = self.ctrl[0].min(self.ctrl[self.ctrl.len() - 1]);
        let mut hi = self.ctrl[0].max(self.ctrl[self.ctrl.len() - 1]);
        let d = diff_net(&self.ctrl, 1);
        for axis in 0..3 {
            let c: Vec<f64> = d.iter().map(|p| p[axis]).collect();
            let mut roots = Vec::new();
            bernstein_roots(&c, &mut roots);
            for r in roots {
                let p = self.eval(r);
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        (lo, hi)
    }

    /// The bounding box of the control points (it contains the curve).
    pub fn control_bbox(&self) -> (DVec3, DVec3) {
        bbox_of(&self.ctrl)
    }

    /// As a rational Bézier curve with unit weights.
    pub fn to_rational(&self) -> RationalBezier {
        RationalBezier::from_homogeneous_unchecked(
            self.ctrl.iter().map(|p| p.extend(1.0)).collect(),
        )
    }

    /// The exact NURBS form (clamped knots `0^(n+1) 1^(n+1)`, unit weights).
    pub fn to_nurbs(&self) -> Nurbs {
        Nurbs::from_bezier_segments(&[0.0, 1.0], &[self.to_rational()])
    }
}

impl ParamCurve for Bezier {
    fn domain(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn eval(&self, t: f64) -> DVec3 {
        Bezier::eval(self, t)
    }
    fn derivative(&self, t: f64, order: usize) -> DVec3 {
        Bezier::derivative(self, t, order)
    }
    fn breakpoints(&self) -> Vec<f64> {
        vec![0.0, 1.0]
    }
    fn is_closed(&self) -> bool {
        self.ctrl[0] == self.ctrl[self.ctrl.len() - 1]
    }
    fn bezier_segments(&self) -> Vec<RationalBezier> {
        vec![self.to_rational()]
    }
    fn to_nurbs(&self) -> Nurbs {
        Bezier::to_nurbs(self)
    }
}

/// Bounding box of points.
pub(crate) fn bbox_of(p: &[DVec3]) -> (DVec3, DVec3) {
    p.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(a, b), &q| (a.min(q), b.max(q)),
    )
}

/// de Casteljau on any vector type.
pub(crate) fn de_casteljau<V>(ctrl: &[V], t: f64) -> V
where
    V: Copy + std::ops::Mul<f64, Output = V> + std::ops::Add<Output = V>,
{
    let mut w: Vec<V> = ctrl.to_vec();
    let s = 1.0 - t;
    for r in 1..w.len() {
        for i in 0..w.len() - r {
            w[i] = w[i] * s + w[i + 1] * t;
        }
    }
    w[0]
}

/// Control net of the `order`-th derivative (empty above the degree).
pub(crate) fn diff_net<V>(ctrl: &[V], order: usize) -> Vec<V>
where
    V: Copy + std::ops::Mul<f64, Output = V> + std::ops::Sub<Output = V>,
{
    let mut d = ctrl.to_vec();
    for _ in 0..order {
        if d.len() <= 1 {
            return Vec::new();
        }
        let n = (d.len() - 1) as f64;
        d = d.windows(2).map(|w| (w[1] - w[0]) * n).collect();
    }
    d
}

/// Split a control net at `t`.
pub(crate) fn split_net<V>(ctrl: &[V], t: f64) -> (Vec<V>, Vec<V>)
where
    V: Copy + std::ops::Mul<f64, Output = V> + std::ops::Add<Output = V>,
{
    let n = ctrl.len();
    let mut w = ctrl.to_vec();
    let mut left = Vec::with_capacity(n);
    let mut right = vec![w[n - 1]; n];
    left.push(w[0]);
    right[n - 1] = w[n - 1];
    let s = 1.0 - t;
    for r in 1..n {
        for i in 0..n - r {
            w[i] = w[i] * s + w[i + 1] * t;
        }
        left.push(w[0]);
        right[n - 1 - r] = w[n - 1 - r];
    }
    (left, right)
}

/// Degree elevation of a control net by one.
pub(crate) fn elevate_net<V>(ctrl: &[V]) -> Vec<V>
where
    V: Copy + std::ops::Mul<f64, Output = V> + std::ops::Add<Output = V>,
{
    let n = ctrl.len(); // degree n-1 -> n
    let m = n as f64;
    let mut out = Vec::with_capacity(n + 1);
    out.push(ctrl[0]);
    for i in 1..n {
        let a = i as f64 / m;
        out.push(ctrl[i - 1] * a + ctrl[i] * (1.0 - a));
    }
    out.push(ctrl[n - 1]);
    out
}

/// Roots on `[0, 1]` of the polynomial with Bernstein coefficients `c`, by recursive
/// subdivision (the variation-diminishing property: no sign change in the coefficients
/// means no root). Roots are located to about 1e-13 in `t`; a zero or touching
/// polynomial reports the points where it reaches zero.
pub(crate) fn bernstein_roots(c: &[f64], out: &mut Vec<f64>) {
    fn rec(c: &[f64], a: f64, b: f64, depth: u32, out: &mut Vec<f64>) {
        if c.iter().all(|&x| x > 0.0) || c.iter().all(|&x| x < 0.0) {
            return;
        }
        if depth >= 44 || b - a < 1e-13 {
            let m = 0.5 * (a + b);
            if out.last().is_none_or(|&l| m - l > 1e-10) {
                out.push(m);
            }
            return;
        }
        let (l, r) = split_net(c, 0.5);
        let m = 0.5 * (a + b);
        rec(&l, a, m, depth + 1, out);
        rec(&r, m, b, depth + 1, out);
    }
    if c.is_empty() {
        return;
    }
    rec(c, 0.0, 1.0, 0, out);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cubic() -> Bezier {
        Bezier::new(vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 3.0, -1.0),
            DVec3::new(3.0, -2.0, 2.0),
            DVec3::new(4.0, 1.0, 0.5),
        ])
        .unwrap()
    }

    /// Power form of the cubic above: B(t) = Σ C(3,i) t^i (1-t)^(3-i) P_i.
    fn closed_form(b: &Bezier, t: f64) -> DVec3 {
        let p = b.control_points();
        let s = 1.0 - t;
        p[0] * s * s * s + p[1] * 3.0 * t * s * s + p[2] * 3.0 * t * t * s + p[3] * t * t * t
    }

    #[test]
    fn bezier_eval_and_derivatives_match_closed_form() {
        let b = cubic();
        let p = b.control_points().to_vec();
        for k in 0..=10 {
            let t = k as f64 / 10.0;
            assert!((b.eval(t) - closed_form(&b, t)).length() < 1e-14, "t={t}");
            let s = 1.0 - t;
            let d1 = (p[1] - p[0]) * 3.0 * s * s
                + (p[2] - p[1]) * 6.0 * t * s
                + (p[3] - p[2]) * 3.0 * t * t;
            assert!((b.derivative(t, 1) - d1).length() < 1e-13, "t={t}");
            let d3 = (p[3] - p[2] * 3.0 + p[1] * 3.0 - p[0]) * 6.0;
            assert!((b.derivative(t, 3) - d3).length() < 1e-12, "t={t}");
            assert_eq!(b.derivative(t, 4), DVec3::ZERO);
        }
    }

    #[test]
    fn bezier_split_and_elevate_reproduce_curve() {
        let b = cubic();
        let (l, r) = b.split(0.3);
        let e = b.elevate();
        assert_eq!(e.degree(), 4);
        for k in 0..=20 {
            let u = k as f64 / 20.0;
            assert!((l.eval(u) - b.eval(0.3 * u)).length() < 1e-14, "left u={u}");
            assert!(
                (r.eval(u) - b.eval(0.3 + 0.7 * u)).length() < 1e-14,
                "right u={u}"
            );
            assert!((e.eval(u) - b.eval(u)).length() < 1e-14, "elevated u={u}");
        }
    }

    #[test]
    fn bezier_bbox_is_tight_and_contains_samples() {
        let b = cubic();
        let (lo, hi) = b.bbox();
        let mut slo = DVec3::splat(f64::INFINITY);
        let mut shi = DVec3::splat(f64::NEG_INFINITY);
        for k in 0..=20000 {
            let p = b.eval(k as f64 / 20000.0);
            assert!(
                p.cmpge(lo - 1e-12).all() && p.cmple(hi + 1e-12).all(),
                "{p} outside {lo} {hi}"
            );
            slo = slo.min(p);
            shi = shi.max(p);
        }
        assert!(
            (slo - lo).length() < 1e-7 && (shi - hi).length() < 1e-7,
            "{lo} {hi} vs {slo} {shi}"
        );
    }

    #[test]
    fn bernstein_roots_of_known_polynomial() {
        // (t - 0.25)(t - 0.7) in Bernstein form on [0,1]: power coeffs a0=0.175, a1=-0.95, a2=1.
        let c = [0.175, 0.175 - 0.95 / 2.0, 0.175 - 0.95 + 1.0];
        let mut r = Vec::new();
        bernstein_roots(&c, &mut r);
        assert_eq!(r.len(), 2, "{r:?}");
        assert!(
            (r[0] - 0.25).abs() < 1e-12 && (r[1] - 0.7).abs() < 1e-12,
            "{r:?}"
        );
    }

    #[test]
    fn bezier_closed_starts_and_ends_at_first_point() {
        let c = Bezier::new_closed(vec![DVec3::ZERO, DVec3::X, DVec3::Y]).unwrap();
        assert_eq!(c.degree(), 3);
        assert!(ParamCurve::is_closed(&c));
        assert_eq!(c.eval(0.0), DVec3::ZERO);
        assert!(c.eval(1.0).length() < 1e-15);
    }

    #[test]
    fn bezier_rejects_bad_input() {
        assert!(matches!(
            Bezier::new(vec![DVec3::ZERO]),
            Err(CurveError::TooFewNodes { .. })
        ));
        assert!(matches!(
            Bezier::new(vec![DVec3::ZERO, DVec3::new(f64::INFINITY, 0.0, 0.0)]),
            Err(CurveError::NonFiniteNode { index: 1, .. })
        ));
    }
}
