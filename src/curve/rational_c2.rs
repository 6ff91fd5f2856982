//! Rational C2 interpolating splines: node weights as tension.

use glam::{DVec3, DVec4};

use super::c2::{cubic_c2_to_nurbs, open_slopes, periodic_slopes, End, EndCondition};
use super::pieces::{impl_param_curve_for_pieces, Pieces};
use super::rational::{check_weight_function, project_derivs};
use super::{check_spline_input, CurveError, Nurbs};

/// A rational C2 cubic interpolating spline: the homogeneous nodes `(w_i P_i, w_i)` run
/// through the C2 routine (same knots, same end conditions) and the result is projected
/// to `w = 1`. The curve passes through every node whatever the weights; equal weights
/// give exactly the [`super::C2Spline`]. The weights act as tension: raising `w_i` makes
/// the curve move faster near node `i` in parameter and hug the chords adjacent to it
/// more tightly, lowering it rounds the curve out there.
///
/// The weight function is itself a C2 cubic spline and can dip to zero between two
/// nodes when neighbouring weights are very unbalanced; that is detected at
/// construction ([`CurveError::DivergentWeights`]) instead of producing a curve that
/// runs off to infinity.
#[derive(Debug, Clone, PartialEq)]
pub struct RationalC2Spline {
    hom: Pieces<DVec4>,
    nodes: Vec<DVec3>,
    weights: Vec<f64>,
    closed: bool,
}

impl RationalC2Spline {
    /// Interpolate an open curve. Clamped end tangents are the projected curve's
    /// `dP/dt` (the weight function gets zero slope there).
    ///
    /// # Errors
    /// As [`super::C2Spline::interpolate`], plus [`CurveError::LengthMismatch`] and
    /// [`CurveError::NonPositiveWeight`] for the weights and
    /// [`CurveError::DivergentWeights`].
    pub fn interpolate(
        params: &[f64],
        points: &[DVec3],
        weights: &[f64],
        ends: EndCondition,
    ) -> Result<Self, CurveError> {
        check_spline_input("rational C2 spline", params, points, false)?;
        ends.check()?;
        let h = homogeneous(points, weights)?;
        let conv = |e: End<DVec3>, w: f64| match e {
            End::Natural => End::Natural,
            End::NotAKnot => End::NotAKnot,
            End::Bessel => End::Bessel,
            End::Slope(v) => End::Slope((v * w).extend(0.0)),
        };
        let (s, e) = ends.ends();
        let m = open_slopes(
            params,
            &h,
            conv(s, weights[0]),
            conv(e, weights[weights.len() - 1]),
            None,
        );
        Self::finish(
            Pieces::from_hermite(params.to_vec(), h, m, None, false),
            points,
            weights,
            false,
        )
    }

    /// Interpolate a closed (periodic) curve; `params` has `points.len() + 1` values.
    ///
    /// # Errors
    /// As [`RationalC2Spline::interpolate`], with at least 3 nodes.
    pub fn interpolate_closed(
        params: &[f64],
        points: &[DVec3],
        weights: &[f64],
    ) -> Result<Self, CurveError> {
        check_spline_input("closed rational C2 spline", params, points, true)?;
        let h = homogeneous(points, weights)?;
        let m = periodic_slopes(params, &h, None);
        Self::finish(
            Pieces::from_hermite(params.to_vec(), h, m, None, true),
            points,
            weights,
            true,
        )
    }

    fn finish(
        hom: Pieces<DVec4>,
        points: &[DVec3],
        weights: &[f64],
        closed: bool,
    ) -> Result<Self, CurveError> {
        for i in 0..hom.spans() {
            let b = hom.bezier(i);
            let w: Vec<f64> = b.iter().map(|q| q.w).collect();
            if let Err(CurveError::DivergentWeights { segment, t, weight }) =
                check_weight_function(&w, i)
            {
                let (a, bb) = (hom.knots[i], hom.knots[i + 1]);
                return Err(CurveError::DivergentWeights {
                    segment,
                    t: a + t * (bb - a),
                    weight,
                });
            }
        }
        Ok(RationalC2Spline {
            hom,
            nodes: points.to_vec(),
            weights: weights.to_vec(),
            closed,
        })
    }

    /// The point at `t`.
    pub fn eval(&self, t: f64) -> DVec3 {
        let h = self.hom.eval(t);
        h.truncate() / h.w
    }
    /// The `order`-th derivative at `t` (quotient rule on the homogeneous spline).
    pub fn derivative(&self, t: f64, order: usize) -> DVec3 {
        let t = self.hom.wrap(t);
        let i = self.hom.span(t);
        let hd: Vec<DVec4> = (0..=order).map(|k| self.hom.deriv_in(i, t, k)).collect();
        project_derivs(&hd)
    }
    /// Evaluate at many parameters.
    pub fn eval_many(&self, ts: &[f64]) -> Vec<DVec3> {
        self.hom
            .eval_many(ts)
            .into_iter()
            .map(|h| h.truncate() / h.w)
            .collect()
    }
    /// The domain.
    pub fn domain(&self) -> (f64, f64) {
        self.hom.domain()
    }
    /// The knots.
    pub fn knots(&self) -> &[f64] {
        &self.hom.knots
    }
    /// The nodes.
    pub fn nodes(&self) -> &[DVec3] {
        &self.nodes
    }
    /// The node weights.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }
    /// Whether the curve is closed.
    pub fn is_closed(&self) -> bool {
        self.closed
    }
    /// The exact NURBS: degree 3, simple interior knots, rational control points.
    pub fn to_nurbs(&self) -> Nurbs {
        cubic_c2_to_nurbs(&self.hom.knots, &self.hom.bezier_hom())
    }
}

fn homogeneous(points: &[DVec3], weights: &[f64]) -> Result<Vec<DVec4>, CurveError> {
    super::homogenize(points, weights, "weights, one per node")
}

impl_param_curve_for_pieces!(RationalC2Spline, hom);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curve::{parameterize, C2Spline, Parameterization};

    fn nodes() -> Vec<DVec3> {
        crate::curve::test_nodes()[..5].to_vec()
    }

    #[test]
    fn rational_c2_passes_nodes_is_c2_and_equal_weights_give_c2() {
        let p = nodes();
        let t = parameterize(&p, Parameterization::ChordLength, false).unwrap();
        let w = [1.0, 3.0, 0.5, 2.0, 1.0];
        let r = RationalC2Spline::interpolate(&t, &p, &w, EndCondition::Natural).unwrap();
        for i in 0..p.len() {
            assert!((r.eval(t[i]) - p[i]).length() < 1e-12, "node {i}");
        }
        for i in 1..p.len() - 1 {
            for order in 1..=2 {
                let l = r.derivative(t[i] - 1e-9, order);
                let rr = r.derivative(t[i], order);
                assert!(
                    (l - rr).length() < 1e-5 * (1.0 + l.length()),
                    "order {order} jump at {i}: {l} {rr}"
                );
            }
        }
        let eq = RationalC2Spline::interpolate(&t, &p, &[2.5; 5], EndCondition::NotAKnot).unwrap();
        let c2 = C2Spline::interpolate(&t, &p, EndCondition::NotAKnot).unwrap();
        let nb = r.to_nurbs();
        for k in 0..=50 {
            let x = t[4] * k as f64 / 50.0;
            assert!(
                (eq.eval(x) - c2.eval(x)).length() < 1e-12,
                "equal weights at {x}"
            );
            assert!((nb.eval(x) - r.eval(x)).length() < 1e-12, "NURBS at {x}");
        }
        // Raising a node's weight pulls the adjacent spans towards their chords.
        let mid = |s: &RationalC2Spline| {
            let x = 0.5 * (t[1] + t[2]);
            let a = p[1];
            let b = p[2];
            let q = s.eval(x);
            let u = (q - a).dot(b - a) / (b - a).length_squared();
            (q - (a + (b - a) * u)).length()
        };
        let base = RationalC2Spline::interpolate(&t, &p, &[1.0; 5], EndCondition::Natural).unwrap();
        let heavy = RationalC2Spline::interpolate(
            &t,
            &p,
            &[1.0, 6.0, 6.0, 1.0, 1.0],
            EndCondition::Natural,
        )
        .unwrap();
        assert!(
            mid(&heavy) < mid(&base),
            "weights 6 at nodes 1,2: {} vs {}",
            mid(&heavy),
            mid(&base)
        );
    }

    #[test]
    fn rational_c2_closed_and_bad_weights() {
        let p = nodes();
        let t = parameterize(&p, Parameterization::ChordLength, true).unwrap();
        let r = RationalC2Spline::interpolate_closed(&t, &p, &[1.0, 2.0, 1.0, 0.5, 1.5]).unwrap();
        for i in 0..p.len() {
            assert!((r.eval(t[i]) - p[i]).length() < 1e-12);
        }
        assert!((r.eval(t[5]) - p[0]).length() < 1e-12);
        let to = parameterize(&p, Parameterization::ChordLength, false).unwrap();
        assert!(matches!(
            RationalC2Spline::interpolate(
                &to,
                &p,
                &[1.0, 0.0, 1.0, 1.0, 1.0],
                EndCondition::Natural
            ),
            Err(CurveError::NonPositiveWeight { index: 1, .. })
        ));
        assert!(matches!(
            RationalC2Spline::interpolate(&to, &p, &[1.0; 4], EndCondition::Natural),
            Err(CurveError::LengthMismatch { .. })
        ));
        // A tiny weight next to huge ones: the weight spline overshoots below zero.
        let r = RationalC2Spline::interpolate(
            &to,
            &p,
            &[1.0, 1000.0, 1e-3, 1000.0, 1.0],
            EndCondition::Natural,
        );
        match r {
            Err(CurveError::DivergentWeights { t: tt, weight, .. }) => {
                assert!(
                    tt > to[0] && tt < to[4] && weight < 1e-3,
                    "t={tt} w={weight}"
                );
            }
            other => panic!("expected DivergentWeights, got {other:?}"),
        }
    }
}
