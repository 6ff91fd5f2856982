//! G2 interpolating splines: Nielson's ν-splines with per-node tension.

use glam::DVec3;

use super::c2::{cubic_c2_to_nurbs, open_slopes, periodic_slopes, EndCondition};
use super::hermite::cubic_c1_to_nurbs;
use super::pieces::{impl_param_curve_for_pieces, pieces_curve_methods, Pieces};
use super::{check_spline_input, CurveError, Nurbs};

/// A ν-spline (Nielson 1974): piecewise cubic through the nodes, C1, with the second
/// derivative allowed to jump along the tangent, `P''(t_i+) - P''(t_i-) = ν_i P'(t_i)`.
/// The curvature vector is therefore continuous (G2), and `ν_i >= 0` is a tension at
/// node `i`: 0 everywhere gives exactly the [`super::C2Spline`]; large values pull the
/// curve towards the polygon of nodes around node `i` (shorter tangents there).
///
/// The tangents come from one tridiagonal solve: the C2 system with `ν_i h_{i-1} h_i /
/// 2` added to the diagonal of row `i`. End conditions are those of the C2 spline (the
/// tensions of the two end nodes of an open curve have no effect).
#[derive(Debug, Clone, PartialEq)]
pub struct G2Spline {
    pieces: Pieces<DVec3>,
    nodes: Vec<DVec3>,
    tensions: Vec<f64>,
    closed: bool,
}

fn check_tensions(n: usize, tensions: &[f64]) -> Result<(), CurveError> {
    if tensions.len() != n {
        return Err(CurveError::LengthMismatch {
            what: "tensions, one per node",
            expected: n,
            got: tensions.len(),
        });
    }
    for (i, &v) in tensions.iter().enumerate() {
        if !v.is_finite() {
            return Err(CurveError::NonFiniteValue {
                what: "tension",
                index: i,
                value: v,
            });
        }
        if v < 0.0 {
            return Err(CurveError::InvalidOption {
                option: "ν-spline tension",
                value: v.to_string(),
                reason: "must be >= 0",
            });
        }
    }
    Ok(())
}

impl G2Spline {
    /// Interpolate an open curve with per-node tensions `ν_i >= 0`.
    ///
    /// # Errors
    /// As [`super::C2Spline::interpolate`], plus [`CurveError::LengthMismatch`],
    /// [`CurveError::NonFiniteValue`] or [`CurveError::InvalidOption`] for the tensions.
    pub fn interpolate(
        params: &[f64],
        points: &[DVec3],
        tensions: &[f64],
        ends: EndCondition,
    ) -> Result<Self, CurveError> {
        check_spline_input("G2 spline", params, points, false)?;
        check_tensions(points.len(), tensions)?;
        ends.check()?;
        let (s, e) = ends.ends();
        let m = open_slopes(params, points, s, e, Some(tensions));
        Ok(G2Spline {
            pieces: Pieces::from_hermite(params.to_vec(), points.to_vec(), m, None, false),
            nodes: points.to_vec(),
            tensions: tensions.to_vec(),
            closed: false,
        })
    }

    /// Interpolate a closed curve; `params` has `points.len() + 1` values.
    ///
    /// # Errors
    /// As [`G2Spline::interpolate`], with at least 3 nodes.
    pub fn interpolate_closed(
        params: &[f64],
        points: &[DVec3],
        tensions: &[f64],
    ) -> Result<Self, CurveError> {
        check_spline_input("closed G2 spline", params, points, true)?;
        check_tensions(points.len(), tensions)?;
        let m = periodic_slopes(params, points, Some(tensions));
        Ok(G2Spline {
            pieces: Pieces::from_hermite(params.to_vec(), points.to_vec(), m, None, true),
            nodes: points.to_vec(),
            tensions: tensions.to_vec(),
            closed: true,
        })
    }

    pieces_curve_methods!(pieces);

    /// The nodes.
    pub fn nodes(&self) -> &[DVec3] {
        &self.nodes
    }
    /// The tensions.
    pub fn tensions(&self) -> &[f64] {
        &self.tensions
    }
    /// The exact NURBS: degree 3 with double interior knots (the curve is C1 in its
    /// parameter, G2 geometrically; simple knots where the tension is 0 would also do).
    pub fn to_nurbs(&self) -> Nurbs {
        if self.tensions.iter().all(|&v| v == 0.0) {
            return cubic_c2_to_nurbs(&self.pieces.knots, &self.pieces.bezier_hom());
        }
        cubic_c1_to_nurbs(&self.pieces.knots, &self.bezier_points(), |_| false)
    }
}

impl_param_curve_for_pieces!(G2Spline, pieces);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curve::{parameterize, C2Spline, Parameterization};

    fn nodes() -> Vec<DVec3> {
        crate::curve::test_nodes()
    }

    #[test]
    fn g2_zero_tension_is_the_c2_spline() {
        let p = nodes();
        for closed in [false, true] {
            let t = parameterize(&p, Parameterization::ChordLength, closed).unwrap();
            let (g, c) = if closed {
                (
                    G2Spline::interpolate_closed(&t, &p, &[0.0; 6]).unwrap(),
                    C2Spline::interpolate_closed(&t, &p).unwrap(),
                )
            } else {
                (
                    G2Spline::interpolate(&t, &p, &[0.0; 6], EndCondition::NotAKnot).unwrap(),
                    C2Spline::interpolate(&t, &p, EndCondition::NotAKnot).unwrap(),
                )
            };
            let (a, b) = g.domain();
            for k in 0..=300 {
                let x = a + (b - a) * k as f64 / 300.0;
                assert_eq!(g.eval(x), c.eval(x), "closed={closed} t={x}");
            }
        }
    }

    #[test]
    fn g2_curvature_vector_is_continuous_and_tension_tightens() {
        let p = nodes();
        let t = parameterize(&p, Parameterization::ChordLength, false).unwrap();
        let nu = [0.0, 5.0, 0.5, 20.0, 1.0, 0.0];
        let g = G2Spline::interpolate(&t, &p, &nu, EndCondition::Natural).unwrap();
        for i in 1..p.len() - 1 {
            let d1l = g.pieces.deriv_in(i - 1, t[i], 1);
            let d1r = g.pieces.deriv_in(i, t[i], 1);
            let d2l = g.pieces.deriv_in(i - 1, t[i], 2);
            let d2r = g.pieces.deriv_in(i, t[i], 2);
            assert!((d1l - d1r).length() < 1e-10, "C1 at {i}");
            // The jump of the second derivative is ν_i times the tangent.
            assert!(
                (d2r - d2l - d1r * nu[i]).length() < 1e-9 * (1.0 + d2r.length()),
                "ν jump at {i}"
            );
            let kl = d1l.cross(d2l) / d1l.length().powi(3);
            let kr = d1r.cross(d2r) / d1r.length().powi(3);
            assert!(
                (kl - kr).length() < 1e-9 * (1.0 + kl.length()),
                "curvature vector at {i}: {kl} {kr}"
            );
        }
        // Large tensions: spans approach their chords.
        let tight = G2Spline::interpolate(&t, &p, &[1e6; 6], EndCondition::Natural).unwrap();
        for i in 1..p.len() - 2 {
            let q = tight.eval(0.5 * (t[i] + t[i + 1]));
            let mid = (p[i] + p[i + 1]) * 0.5;
            assert!(
                (q - mid).length() < 1e-3 * (p[i + 1] - p[i]).length(),
                "span {i}: {q} vs {mid}"
            );
        }
        assert!(matches!(
            G2Spline::interpolate(&t, &p, &[-1.0; 6], EndCondition::Natural),
            Err(CurveError::InvalidOption { .. })
        ));
        assert!(matches!(
            G2Spline::interpolate(&t, &p, &[0.0; 5], EndCondition::Natural),
            Err(CurveError::LengthMismatch { .. })
        ));
    }

    #[test]
    fn g2_to_nurbs_exact() {
        let p = nodes();
        let t = parameterize(&p, Parameterization::ChordLength, false).unwrap();
        let g = G2Spline::interpolate(
            &t,
            &p,
            &[0.0, 2.0, 2.0, 2.0, 2.0, 0.0],
            EndCondition::Bessel,
        )
        .unwrap();
        let nb = g.to_nurbs();
        let (a, b) = g.domain();
        for k in 0..=100 {
            let x = a + (b - a) * k as f64 / 100.0;
            assert!((nb.eval(x) - g.eval(x)).length() < 1e-12, "t={x}");
        }
    }
}
