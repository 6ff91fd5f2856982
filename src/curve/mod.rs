//! Curves for design-based interpretation: Bézier (rational or not), C1 Hermite,
//! C2 and rational C2 interpolating cubic B-splines, G2 ν-splines, NURBS, and sampling.
//!
//! Every curve here
//! - has an explicit parameter [`ParamCurve::domain`] on its own knot scale (a B-spline's
//!   parameters are its knots, rarely `[0, 1]`),
//! - is open or closed,
//! - exposes its piecewise Bézier form ([`ParamCurve::bezier_segments`]) and so its
//!   intermediate ("phantom") Bézier nodes ([`ParamCurve::intermediate_nodes`]), the
//!   spheres of the paper's figures,
//! - converts exactly to a [`Nurbs`] (degree, knots, homogeneous control points) that
//!   evaluates with de Boor's algorithm.
//!
//! The main operations are inherent methods too, so `spline.eval(t)` needs no trait
//! import. Pictures of every kind with its nodes and intermediate nodes are in
//! `docs/curves/` (regenerate with `cargo run --example curve_pictures`).
//!
//! | kind | type | passes through nodes | continuity |
//! |---|---|---|---|
//! | Bézier, any degree | [`Bezier`], [`RationalBezier`] | first and last | C∞ |
//! | C1 cubic (Hermite) | [`C1Spline`] | all | C1 (C0 where continuity ≠ 0) |
//! | C2 cubic | [`C2Spline`] | all | C2 |
//! | rational C2 cubic | [`RationalC2Spline`] | all | C2 (homogeneous) |
//! | G2 ν-spline | [`G2Spline`] | all | G2 (C2 when tensions are 0) |
//! | NURBS | [`Nurbs`] | — | per knot multiplicity |
//!
//! ```
//! use georibbon::curve::{parameterize, C2Spline, EndCondition, Parameterization};
//! use glam::DVec3;
//! let nodes = [DVec3::new(0.0, 0.0, 0.0), DVec3::new(1.0, 1.0, 0.0), DVec3::new(2.0, 0.0, 1.0)];
//! let t = parameterize(&nodes, Parameterization::ChordLength, false)?;
//! let s = C2Spline::interpolate(&t, &nodes, EndCondition::Natural)?;
//! assert!((s.eval(t[1]) - nodes[1]).length() < 1e-12);
//! // The same curve in one call, and many points at once (O(1) each when sorted).
//! let same = C2Spline::through(&nodes, Parameterization::ChordLength, EndCondition::Natural)?;
//! assert_eq!(same, s);
//! let pts = s.eval_many(&[0.0, 0.5, 1.0, 2.0]);
//! assert_eq!(pts[0], nodes[0]);
//! # Ok::<_, georibbon::Error>(())
//! ```

use glam::DVec3;

mod bezier;
mod c2;
mod compat;
mod g2;
mod hermite;
mod nurbs;
mod param;
mod pieces;
mod rational;
mod rational_c2;
mod sample;

pub use bezier::Bezier;
pub use c2::{C2Spline, EndCondition};
pub(crate) use compat::BandLu;
pub use compat::{basis_derivatives, find_span, greville, make_compatible};
pub use g2::G2Spline;
pub use hermite::{C1Options, C1Spline, Shape, TangentMethod};
pub use nurbs::Nurbs;
pub use param::{merge_duplicate_nodes, parameterize, Parameterization};
pub use rational::{RationalBezier, MAX_WEIGHT_RATIO};
pub use rational_c2::RationalC2Spline;
pub use sample::{
    arc_length, arc_length_between, nearest, polyline_arc_lengths, sample_by_arc_length,
    sample_by_count, sample_by_tolerance, Nearest, Sample, DEFAULT_ACCURACY, MAX_TOLERANCE_DEPTH,
};

/// Errors of curve construction and evaluation, sorted by who is at fault: the input
/// nodes/parameters/weights (usage), or an option that makes no sense.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CurveError {
    /// The curve kind needs more nodes than were given.
    #[error("a {kind} needs at least {needed} nodes, got {got}")]
    TooFewNodes {
        /// The curve kind, e.g. "closed C2 spline".
        kind: &'static str,
        /// The minimum number of nodes.
        needed: usize,
        /// The number given.
        got: usize,
    },
    /// A node has a NaN or infinite coordinate.
    #[error("node {index} has a non-finite coordinate ({x}, {y}, {z})")]
    NonFiniteNode {
        /// Index of the node (0-based).
        index: usize,
        /// Its x coordinate.
        x: f64,
        /// Its y coordinate.
        y: f64,
        /// Its z coordinate.
        z: f64,
    },
    /// Two consecutive nodes coincide, so their chord is zero and the parameterization
    /// would divide by zero. Use [`merge_duplicate_nodes`] to merge them explicitly.
    #[error(
        "nodes {} and {index} coincide at ({x}, {y}, {z}); remove or merge duplicate consecutive nodes",
        index - 1
    )]
    DuplicateNode {
        /// Index of the second of the two equal nodes.
        index: usize,
        /// Its x coordinate.
        x: f64,
        /// Its y coordinate.
        y: f64,
        /// Its z coordinate.
        z: f64,
    },
    /// The parameters are not finite and strictly increasing.
    #[error(
        "parameter {index} is {value}, not finite and greater than the previous one ({previous})"
    )]
    ParamsNotIncreasing {
        /// Index of the offending parameter.
        index: usize,
        /// The previous parameter value.
        previous: f64,
        /// The offending value.
        value: f64,
    },
    /// Two inputs that must have matching lengths do not.
    #[error("{what}: expected {expected} values, got {got}")]
    LengthMismatch {
        /// What was being matched, e.g. "parameters for 5 nodes".
        what: &'static str,
        /// The expected count.
        expected: usize,
        /// The count given.
        got: usize,
    },
    /// A weight is zero, negative or not finite.
    #[error("weight {index} is {weight}; weights must be finite and > 0")]
    NonPositiveWeight {
        /// Index of the weight.
        index: usize,
        /// The offending value.
        weight: f64,
    },
    /// The weight function of a rational curve vanishes (or changes sign) on the domain,
    /// so the curve runs off to infinity there: the weights are too unbalanced.
    #[error(
        "the weights are so unbalanced that the weight function reaches {weight:e} near t = {t} \
         (segment {segment}); the rational curve would diverge there"
    )]
    DivergentWeights {
        /// The segment (span) where it happens.
        segment: usize,
        /// A parameter where the weight function is (near) zero or negative.
        t: f64,
        /// The weight function's value there.
        weight: f64,
    },
    /// A tangent, tension or other shape value is not finite.
    #[error("{what} {index} is not finite: {value}")]
    NonFiniteValue {
        /// What it is, e.g. "clamped tangent" or "tension".
        what: &'static str,
        /// Index (node or end).
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// An option has a value outside its valid range.
    #[error("invalid {option} {value}: {reason}")]
    InvalidOption {
        /// The option's name.
        option: &'static str,
        /// The offending value, as text.
        value: String,
        /// Why it is invalid.
        reason: &'static str,
    },
    /// A NURBS knot vector or control net is inconsistent.
    #[error("invalid NURBS: {0}")]
    InvalidNurbs(String),
}

/// A parametric curve in 3D with an explicit domain.
///
/// All curves of this module implement it; the sampling functions ([`sample_by_count`],
/// [`arc_length`], [`nearest`], ...) take any `ParamCurve`.
pub trait ParamCurve {
    /// The parameter domain `(start, end)` on the curve's own knot scale.
    fn domain(&self) -> (f64, f64);
    /// The point at parameter `t`.
    fn eval(&self, t: f64) -> DVec3;
    /// The `order`-th derivative with respect to `t` (order 0 is the point).
    fn derivative(&self, t: f64, order: usize) -> DVec3;
    /// The span boundaries (breakpoints) from start to end, both included. Within a span
    /// the curve is one polynomial or rational piece.
    fn breakpoints(&self) -> Vec<f64>;
    /// Whether the curve is closed (its end joins its start).
    fn is_closed(&self) -> bool;
    /// The curve as rational Bézier pieces, one per span, each on its own `[0, 1]`;
    /// span `i` maps `[breakpoints[i], breakpoints[i+1]]` affinely onto it.
    fn bezier_segments(&self) -> Vec<RationalBezier>;
    /// The exact NURBS form of the curve.
    fn to_nurbs(&self) -> Nurbs;
    /// The points at many parameters, each exactly [`ParamCurve::eval`]'s. The splines
    /// override it with a cursor that walks the spans (O(1) per sorted parameter).
    fn eval_many(&self, ts: &[f64]) -> Vec<DVec3> {
        ts.iter().map(|&t| self.eval(t)).collect()
    }
    /// The unit tangent at `t` (zero where the curve has zero speed).
    fn unit_tangent(&self, t: f64) -> DVec3 {
        self.derivative(t, 1).normalize_or_zero()
    }
    /// The curvature vector at `t`: `C' × C'' × C' / |C'|⁴`, pointing to the centre of
    /// the osculating circle, of length 1/radius (zero where the speed is zero).
    fn curvature_vector(&self, t: f64) -> DVec3 {
        let d1 = self.derivative(t, 1);
        let d2 = self.derivative(t, 2);
        let l2 = d1.length_squared();
        if l2 == 0.0 {
            return DVec3::ZERO;
        }
        (d2 - d1 * (d1.dot(d2) / l2)) / l2
    }
    /// The curvature (1 / radius of the osculating circle) at `t`.
    fn curvature(&self, t: f64) -> f64 {
        self.curvature_vector(t).length()
    }
    /// The intermediate ("phantom") Bézier nodes: the inner control points of every
    /// Bézier piece, in order along the curve (the interpolated nodes are not included).
    fn intermediate_nodes(&self) -> Vec<DVec3> {
        let mut out = Vec::new();
        for seg in self.bezier_segments() {
            let pts = seg.control_points();
            if pts.len() > 2 {
                out.extend_from_slice(&pts[1..pts.len() - 1]);
            }
        }
        out
    }
}

/// At least `needed` nodes for a `kind`, all finite.
fn check_count_and_finite(
    points: &[DVec3],
    kind: &'static str,
    needed: usize,
) -> Result<(), CurveError> {
    if points.len() < needed {
        return Err(CurveError::TooFewNodes {
            kind,
            needed,
            got: points.len(),
        });
    }
    check_finite(points)
}

/// Check that every node is finite.
pub(crate) fn check_finite(points: &[DVec3]) -> Result<(), CurveError> {
    for (index, p) in points.iter().enumerate() {
        if !p.is_finite() {
            return Err(CurveError::NonFiniteNode {
                index,
                x: p.x,
                y: p.y,
                z: p.z,
            });
        }
    }
    Ok(())
}

/// The first checks of an interpolating spline through `points` at `params`: at least 2
/// nodes (3 when `closed`), all finite, and strictly increasing parameters, one per node
/// plus (when `closed`) the closing one. `kind` names the spline in the error.
pub(crate) fn check_spline_input(
    kind: &'static str,
    params: &[f64],
    points: &[DVec3],
    closed: bool,
) -> Result<(), CurveError> {
    check_count_and_finite(points, kind, if closed { 3 } else { 2 })?;
    if closed {
        check_params(
            params,
            points.len() + 1,
            "parameters, one per node plus the closing one",
        )
    } else {
        check_params(params, points.len(), "parameters, one per node")
    }
}

/// The homogeneous points `(w P, w)` of `points` with `weights` (one per point, each
/// finite and > 0). `what` names the weights in a length-mismatch error.
pub(crate) fn homogenize(
    points: &[DVec3],
    weights: &[f64],
    what: &'static str,
) -> Result<Vec<glam::DVec4>, CurveError> {
    if weights.len() != points.len() {
        return Err(CurveError::LengthMismatch {
            what,
            expected: points.len(),
            got: weights.len(),
        });
    }
    for (index, &w) in weights.iter().enumerate() {
        if !(w > 0.0 && w.is_finite()) {
            return Err(CurveError::NonPositiveWeight { index, weight: w });
        }
    }
    Ok(points
        .iter()
        .zip(weights)
        .map(|(p, &w)| (*p * w).extend(w))
        .collect())
}

/// Check nodes are finite, at least `needed`, and no two consecutive ones coincide.
pub(crate) fn check_nodes(
    points: &[DVec3],
    kind: &'static str,
    needed: usize,
    closed: bool,
) -> Result<(), CurveError> {
    check_count_and_finite(points, kind, needed)?;
    for i in 1..points.len() {
        if points[i] == points[i - 1] {
            let p = points[i];
            return Err(CurveError::DuplicateNode {
                index: i,
                x: p.x,
                y: p.y,
                z: p.z,
            });
        }
    }
    if closed && points.len() > 1 && points[0] == points[points.len() - 1] {
        let p = points[0];
        return Err(CurveError::DuplicateNode {
            index: points.len(),
            x: p.x,
            y: p.y,
            z: p.z,
        });
    }
    Ok(())
}

/// Check parameters: count `expected`, finite and strictly increasing.
pub(crate) fn check_params(
    params: &[f64],
    expected: usize,
    what: &'static str,
) -> Result<(), CurveError> {
    if params.len() != expected {
        return Err(CurveError::LengthMismatch {
            what,
            expected,
            got: params.len(),
        });
    }
    for (i, &t) in params.iter().enumerate() {
        let prev = if i == 0 {
            f64::NEG_INFINITY
        } else {
            params[i - 1]
        };
        if !t.is_finite() || t <= prev {
            return Err(CurveError::ParamsNotIncreasing {
                index: i,
                previous: prev,
                value: t,
            });
        }
    }
    Ok(())
}

/// The six nodes (a 3D zigzag) the unit tests of the spline files share.
#[cfg(test)]
pub(crate) fn test_nodes() -> Vec<DVec3> {
    vec![
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(1.0, 2.0, 0.5),
        DVec3::new(3.0, 2.5, 1.0),
        DVec3::new(4.0, 0.0, 0.0),
        DVec3::new(6.0, -1.0, 2.0),
        DVec3::new(7.5, 1.0, 1.0),
    ]
}
