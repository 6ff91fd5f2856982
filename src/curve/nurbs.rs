//! NURBS curves: clamped knot vector, homogeneous control points, de Boor evaluation.

use glam::{DVec3, DVec4};

use super::rational::{check_weight_function, project_derivs};
use super::{CurveError, ParamCurve, RationalBezier};

/// A non-uniform rational B-spline curve: degree `p`, a clamped knot vector (first and
/// last knot repeated `p + 1` times, interior knots at most `p` times) and homogeneous
/// control points `(w x, w y, w z, w)`, `knots.len() == control.len() + p + 1`.
///
/// The domain is `[knots[p], knots[knots.len() - p - 1]]`. Evaluation is de Boor's
/// algorithm in 4D followed by projection to `w = 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct Nurbs {
    degree: usize,
    knots: Vec<f64>,
    ctrl: Vec<DVec4>,
}

impl Nurbs {
    /// A NURBS from its degree, knots and homogeneous control points.
    ///
    /// # Errors
    /// [`CurveError::InvalidNurbs`] when the degree is 0, the counts do not match, the
    /// knots are not finite and non-decreasing, the ends are not clamped, an interior
    /// knot is repeated more than `p` times, or a control point is not finite;
    /// [`CurveError::NonPositiveWeight`] for a weight <= 0.
    pub fn try_new(
        degree: usize,
        knots: Vec<f64>,
        control: Vec<DVec4>,
    ) -> Result<Self, CurveError> {
        let bad = |s: String| Err(CurveError::InvalidNurbs(s));
        if degree == 0 {
            return bad("degree must be at least 1".into());
        }
        if control.len() < degree + 1 {
            return bad(format!(
                "degree {degree} needs at least {} control points, got {}",
                degree + 1,
                control.len()
            ));
        }
        if knots.len() != control.len() + degree + 1 {
            return bad(format!(
                "{} control points of degree {degree} need {} knots, got {}",
                control.len(),
                control.len() + degree + 1,
                knots.len()
            ));
        }
        for (i, w) in knots.windows(2).enumerate() {
            if !(w[0].is_finite() && w[1].is_finite()) || w[1] < w[0] {
                return bad(format!(
                    "knots {i} and {} ({}, {}) are not finite and non-decreasing",
                    i + 1,
                    w[0],
                    w[1]
                ));
            }
        }
        let m = knots.len();
        if knots[..=degree].iter().any(|&k| k != knots[0])
            || knots[m - degree - 1..].iter().any(|&k| k != knots[m - 1])
        {
            return bad(format!(
                "the knot vector must be clamped (first and last knot repeated {} times)",
                degree + 1
            ));
        }
        if knots[degree] >= knots[m - degree - 1] {
            return bad("the domain is empty".into());
        }
        let mut run = 1;
        for i in degree + 1..m - degree - 1 {
            run = if knots[i] == knots[i - 1] { run + 1 } else { 1 };
            if run > degree {
                return bad(format!(
                    "interior knot {} is repeated more than {degree} times",
                    knots[i]
                ));
            }
        }
        for (index, c) in control.iter().enumerate() {
            if !c.is_finite() {
                return bad(format!("control point {index} is not finite: {c}"));
            }
            if c.w <= 0.0 {
                return Err(CurveError::NonPositiveWeight { index, weight: c.w });
            }
        }
        Ok(Nurbs {
            degree,
            knots,
            ctrl: control,
        })
    }

    /// A NURBS from Cartesian control points and weights.
    ///
    /// # Errors
    /// As [`Nurbs::try_new`], plus [`CurveError::LengthMismatch`].
    pub fn from_points(
        degree: usize,
        knots: Vec<f64>,
        points: &[DVec3],
        weights: &[f64],
    ) -> Result<Self, CurveError> {
        let hom = super::homogenize(points, weights, "weights, one per control point")?;
        Self::try_new(degree, knots, hom)
    }

    /// Concatenate Bézier pieces of one degree into a NURBS with interior knots of
    /// multiplicity `p` at the breakpoints (exact; consecutive pieces must share their
    /// junction point; each piece's weights are rescaled to match at the junction).
    pub(crate) fn from_bezier_segments(breaks: &[f64], segs: &[RationalBezier]) -> Nurbs {
        let p = segs[0].degree();
        let mut knots = vec![breaks[0]; p + 1];
        let mut ctrl: Vec<DVec4> = segs[0].homogeneous().to_vec();
        for (i, s) in segs.iter().enumerate().skip(1) {
            knots.extend(std::iter::repeat_n(breaks[i], p));
            let h = s.homogeneous();
            let scale = ctrl[ctrl.len() - 1].w / h[0].w;
            ctrl.extend(h[1..].iter().map(|q| *q * scale));
        }
        knots.extend(std::iter::repeat_n(breaks[segs.len()], p + 1));
        Nurbs {
            degree: p,
            knots,
            ctrl,
        }
    }

    pub(crate) fn from_parts_unchecked(degree: usize, knots: Vec<f64>, ctrl: Vec<DVec4>) -> Nurbs {
        Nurbs {
            degree,
            knots,
            ctrl,
        }
    }

    /// The degree.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The knot vector.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The homogeneous control points `(w x, w y, w z, w)`.
    pub fn homogeneous(&self) -> &[DVec4] {
        &self.ctrl
    }

    /// The Cartesian control points.
    pub fn control_points(&self) -> Vec<DVec3> {
        self.ctrl.iter().map(|h| h.truncate() / h.w).collect()
    }

    /// The weights.
    pub fn weights(&self) -> Vec<f64> {
        self.ctrl.iter().map(|h| h.w).collect()
    }

    /// The parameter domain `(knots[p], knots[m - p - 1])`.
    pub fn domain(&self) -> (f64, f64) {
        (
            self.knots[self.degree],
            self.knots[self.knots.len() - self.degree - 1],
        )
    }

    /// The knot span `k` (`knots[k] <= t < knots[k+1]`, `p <= k < n`) containing `t`;
    /// parameters outside the domain use the first or last span.
    pub fn find_span(&self, t: f64) -> usize {
        let n = self.ctrl.len();
        let p = self.degree;
        if t >= self.knots[n] {
            // last non-empty span
            let mut k = n - 1;
            while self.knots[k] == self.knots[k + 1] {
                k -= 1;
            }
            return k;
        }
        if t <= self.knots[p] {
            let mut k = p;
            while self.knots[k] == self.knots[k + 1] {
                k += 1;
            }
            return k;
        }
        // knots[p] < t < knots[n]
        let k = self.knots[p..=n].partition_point(|&u| u <= t) + p - 1;
        k.clamp(p, n - 1)
    }

    /// The non-zero B-spline basis functions at `t`: returns the span `k` and
    /// `N_{k-p..=k, p}(t)` (Cox–de Boor; they are non-negative and sum to 1 on the
    /// domain).
    pub fn basis_functions(&self, t: f64) -> (usize, Vec<f64>) {
        let p = self.degree;
        let k = self.find_span(t);
        let u = &self.knots;
        let mut n = vec![0.0; p + 1];
        let mut left = vec![0.0; p + 1];
        let mut right = vec![0.0; p + 1];
        n[0] = 1.0;
        for j in 1..=p {
            left[j] = t - u[k + 1 - j];
            right[j] = u[k + j] - t;
            let mut saved = 0.0;
            for r in 0..j {
                let tmp = n[r] / (right[r + 1] + left[j - r]);
                n[r] = saved + right[r + 1] * tmp;
                saved = left[j - r] * tmp;
            }
            n[j] = saved;
        }
        (k, n)
    }

    /// Homogeneous point at `t` by de Boor's algorithm.
    pub fn eval_homogeneous(&self, t: f64) -> DVec4 {
        let s = self.find_span(t);
        let p = self.degree;
        let mut d: Vec<DVec4> = self.ctrl[s - p..=s].to_vec();
        de_boor(&mut d, &self.knots, s, p, p, 0, t)
    }

    /// The point at `t` (de Boor, projected).
    pub fn eval(&self, t: f64) -> DVec3 {
        let h = self.eval_homogeneous(t);
        h.truncate() / h.w
    }

    /// The `order`-th derivative at `t`: derivative control points of the homogeneous
    /// curve in the span, de Boor on them, then the rational quotient rule.
    pub fn derivative(&self, t: f64, order: usize) -> DVec3 {
        let p = self.degree;
        let s = self.find_span(t);
        let u = &self.knots;
        let mut hd = Vec::with_capacity(order + 1);
        let mut pk: Vec<DVec4> = self.ctrl[s - p..=s].to_vec();
        let r1 = s - p;
        for k in 0..=order {
            if k > p {
                hd.push(DVec4::ZERO);
                continue;
            }
            if k > 0 {
                let q = p - k + 1;
                pk = (0..=p - k)
                    .map(|i| {
                        let den = u[r1 + i + p + 1] - u[r1 + i + k];
                        if den > 0.0 {
                            (pk[i + 1] - pk[i]) * (q as f64 / den)
                        } else {
                            DVec4::ZERO
                        }
                    })
                    .collect();
            }
            let mut d = pk.clone();
            hd.push(de_boor(&mut d, u, s, p, p - k, k, t));
        }
        project_derivs(&hd)
    }

    /// Insert the knot `t` once (Boehm); the curve is unchanged.
    ///
    /// # Errors
    /// [`CurveError::InvalidOption`] when `t` is outside the open domain or already has
    /// multiplicity `p`.
    pub fn insert_knot(&self, t: f64) -> Result<Nurbs, CurveError> {
        let (a, b) = self.domain();
        let p = self.degree;
        let mult = self.knots.iter().filter(|&&k| k == t).count();
        if !(t > a && t < b) || mult >= p {
            return Err(CurveError::InvalidOption {
                option: "knot to insert",
                value: t.to_string(),
                reason: "must lie inside the domain and have multiplicity below the degree",
            });
        }
        Ok(self.insert_unchecked(t))
    }

    pub(crate) fn insert_unchecked(&self, t: f64) -> Nurbs {
        let p = self.degree;
        let k = self.find_span(t);
        let u = &self.knots;
        let mut ctrl = Vec::with_capacity(self.ctrl.len() + 1);
        for i in 0..=self.ctrl.len() {
            let q = if i + p <= k {
                self.ctrl[i]
            } else if i > k {
                self.ctrl[i - 1]
            } else {
                let a = (t - u[i]) / (u[i + p] - u[i]);
                self.ctrl[i - 1] * (1.0 - a) + self.ctrl[i] * a
            };
            ctrl.push(q);
        }
        let mut knots = self.knots.clone();
        knots.insert(k + 1, t);
        Nurbs {
            degree: p,
            knots,
            ctrl,
        }
    }

    /// The distinct knot values of the domain, start and end included.
    pub fn breakpoints(&self) -> Vec<f64> {
        let (a, b) = self.domain();
        let mut out: Vec<f64> = Vec::new();
        for &k in &self.knots {
            if k >= a && k <= b && out.last() != Some(&k) {
                out.push(k);
            }
        }
        out
    }

    /// Bézier extraction: insert every interior knot up to multiplicity `p`; each span
    /// becomes one rational Bézier piece on `[0, 1]`.
    pub fn to_bezier_segments(&self) -> Vec<RationalBezier> {
        let p = self.degree;
        let mut c = self.clone();
        let br = self.breakpoints();
        for &t in &br[1..br.len() - 1] {
            let mult = c.knots.iter().filter(|&&k| k == t).count();
            for _ in mult..p {
                c = c.insert_unchecked(t);
            }
        }
        (0..br.len() - 1)
            .map(|j| RationalBezier::from_homogeneous_unchecked(c.ctrl[j * p..=j * p + p].to_vec()))
            .collect()
    }

    /// Check that the weight function stays positive and balanced on every span (always
    /// true for positive weights within [`super::MAX_WEIGHT_RATIO`]).
    ///
    /// # Errors
    /// [`CurveError::DivergentWeights`].
    pub fn check_weights(&self) -> Result<(), CurveError> {
        for (i, s) in self.to_bezier_segments().iter().enumerate() {
            check_weight_function(&s.weights(), i)?;
        }
        Ok(())
    }
}

/// de Boor on the local control points `d` (`q + 1` of them) of the degree-`q` curve
/// whose basis lives on the knots shifted by `k` (the `k`-th derivative curve of a
/// degree-`p` spline; `k = 0`, `q = p` for the curve itself), in span `s`.
fn de_boor(d: &mut [DVec4], u: &[f64], s: usize, p: usize, q: usize, k: usize, t: f64) -> DVec4 {
    for r in 1..=q {
        for j in (r..=q).rev() {
            let lo = u[j + s + k - p];
            let hi = u[j + 1 + s - r];
            let a = (t - lo) / (hi - lo);
            d[j] = d[j - 1] * (1.0 - a) + d[j] * a;
        }
    }
    d[q]
}

impl ParamCurve for Nurbs {
    fn domain(&self) -> (f64, f64) {
        Nurbs::domain(self)
    }
    fn eval(&self, t: f64) -> DVec3 {
        Nurbs::eval(self, t)
    }
    fn derivative(&self, t: f64, order: usize) -> DVec3 {
        Nurbs::derivative(self, t, order)
    }
    fn breakpoints(&self) -> Vec<f64> {
        Nurbs::breakpoints(self)
    }
    fn is_closed(&self) -> bool {
        let (a, b) = self.domain();
        self.eval(a) == self.eval(b)
    }
    fn bezier_segments(&self) -> Vec<RationalBezier> {
        self.to_bezier_segments()
    }
    fn to_nurbs(&self) -> Nurbs {
        self.clone()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A rational cubic with an interior knot of each kind (shared with `compat`'s tests).
    pub(crate) fn sample() -> Nurbs {
        let pts = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 2.0, 0.0),
            DVec3::new(2.0, -1.0, 1.0),
            DVec3::new(4.0, 0.5, 0.0),
            DVec3::new(5.0, 2.0, -1.0),
            DVec3::new(6.0, 0.0, 0.0),
        ];
        let w = [1.0, 0.5, 2.0, 1.0, 3.0, 1.0];
        Nurbs::from_points(
            3,
            vec![0.0, 0.0, 0.0, 0.0, 1.0, 2.5, 4.0, 4.0, 4.0, 4.0],
            &pts,
            &w,
        )
        .unwrap()
    }

    #[test]
    fn nurbs_basis_partition_of_unity_and_de_boor_agrees() {
        let c = sample();
        for k in 0..=400 {
            let t = 4.0 * k as f64 / 400.0;
            let (s, n) = c.basis_functions(t);
            let sum: f64 = n.iter().sum();
            assert!(
                (sum - 1.0).abs() < 1e-14 && n.iter().all(|&x| x >= -1e-15),
                "t={t} N={n:?}"
            );
            let h: DVec4 = (0..=3).map(|j| c.homogeneous()[s - 3 + j] * n[j]).sum();
            let via_basis = h.truncate() / h.w;
            assert!((via_basis - c.eval(t)).length() < 1e-13, "t={t}");
        }
    }

    #[test]
    fn nurbs_bezier_extraction_and_knot_insertion_preserve_curve() {
        let c = sample();
        let segs = c.to_bezier_segments();
        let br = c.breakpoints();
        assert_eq!(br, vec![0.0, 1.0, 2.5, 4.0]);
        let ins = c.insert_knot(1.7).unwrap();
        for (i, s) in segs.iter().enumerate() {
            for k in 0..=20 {
                let u = k as f64 / 20.0;
                let t = br[i] + u * (br[i + 1] - br[i]);
                let a = c.eval(t);
                assert!(
                    (s.eval(u) - a).length() < 1e-13,
                    "de Casteljau vs de Boor at t={t}"
                );
                assert!((ins.eval(t) - a).length() < 1e-13, "after insertion t={t}");
            }
        }
    }

    #[test]
    fn nurbs_derivatives_match_bezier_pieces() {
        let c = sample();
        let segs = c.to_bezier_segments();
        let br = c.breakpoints();
        for (i, s) in segs.iter().enumerate() {
            let h = br[i + 1] - br[i];
            for k in 0..=10 {
                let u = k as f64 / 10.0;
                let t = br[i] + u * h;
                if k == 10 {
                    continue; // the knot belongs to the next span
                }
                for order in 1..=4 {
                    let a = c.derivative(t, order);
                    let b = s.derivative(u, order) / h.powi(order as i32);
                    assert!(
                        (a - b).length() < 1e-9 * b.length().max(1.0),
                        "t={t} order={order}: {a} vs {b}"
                    );
                }
            }
        }
    }

    #[test]
    fn nurbs_rejects_invalid() {
        let p = vec![DVec4::W; 4];
        assert!(Nurbs::try_new(3, vec![0.0; 7], p.clone()).is_err());
        assert!(Nurbs::try_new(3, vec![0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0], p.clone()).is_ok());
        assert!(
            Nurbs::try_new(3, vec![0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0, 1.0], p.clone()).is_err()
        );
        let mut q = p.clone();
        q[2].w = -1.0;
        assert!(matches!(
            Nurbs::try_new(3, vec![0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0], q),
            Err(CurveError::NonPositiveWeight { index: 2, .. })
        ));
    }
}
