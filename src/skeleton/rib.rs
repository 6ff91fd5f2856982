//! Rib curves: in each slicing plane, from one limb's surface point through the depth
//! point to the other's.

use glam::DVec3;

use super::depth::{in_plane, RibEnds};
use super::slice::ProfileFrame;
use super::SkeletonError;
use crate::curve::{sample_by_arc_length, Bezier, C2Spline, EndCondition, Nurbs, RationalBezier};

/// Absolute accuracy of the ribs' arc-length sampling, metres.
pub const RIB_ACCURACY: f64 = 1e-6;

/// The curve of a rib (`spline` or `bezier` in the pipeline file and on the command
/// line).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[non_exhaustive]
pub enum RibKind {
    /// A C2 spline through the depth point, leaving the ground the way the ribbons do
    /// (the default).
    ///
    /// The C2 cubic spline interpolating the first surface point, the depth point and
    /// the last surface point (chord-length knots), with clamped end tangents along the
    /// down-dip directions projected into the plane. The end tangents are unit vectors: with chord-length knots the parameter runs at about
    /// unit speed (each span's knot interval is its chord), so a unit tangent is the
    /// chord length of the span per unit of knot interval, the scale at which the
    /// tangent neither flattens nor balloons the span.
    #[default]
    Spline,
    /// de Kemp's original rib: a 3-point Bézier with the depth point as its middle
    /// control point.
    ///
    /// The quadratic Bézier curve from the first surface point to the last with the
    /// depth point as its middle **control** point (optionally weighted: a rational
    /// Bézier). The curve does not reach that control
    /// point: with weight 1 it passes, at `t = 1/2`, through the midpoint of the control
    /// point and the midpoint of the ends, `(A + 2D + B) / 4`. Its end tangents point
    /// at the control point, so it meets the limbs along their dips only where the
    /// control point lies on both dip rays (the estimated apex: see
    /// [`SkeletonOptions`](super::SkeletonOptions)).
    Bezier,
}

/// A rib: the curve in one slicing plane, from the first surface point (left limb) to the
/// last (right limb).
#[derive(Debug, Clone, PartialEq)]
pub struct Rib {
    /// Index of its plane in [`Skeleton::planes`](super::Skeleton::planes).
    pub plane: usize,
    /// The curve's control nodes: for a spline the interpolated nodes (first surface
    /// point, depth point, last surface point); for a Bézier its three control points.
    pub nodes: Vec<DVec3>,
    /// The curve sampled at equal arc-length steps, first surface point to last.
    pub points: Vec<DVec3>,
    /// The surface points it joins (with the traces' normals and directions there).
    pub ends: RibEnds,
    /// The rib's exact curve as a NURBS (on the curve's own parameter), for skinning.
    pub curve: Nurbs,
}

/// The spline rib's curve (see [`RibKind::Spline`]): through `ends.first`, `depth`,
/// `ends.last`. A surface point whose down-dip direction is along the axis (no
/// direction within the plane) leaves along the chord to the depth point instead.
pub(crate) fn spline_rib_curve(
    frame: &ProfileFrame,
    ends: &RibEnds,
    depth: DVec3,
) -> Result<C2Spline, SkeletonError> {
    let (a, b) = (ends.first.point, ends.last.point);
    let start =
        in_plane(frame, ends.first.direction).unwrap_or_else(|| (depth - a).normalize_or_zero());
    let end = in_plane(frame, ends.last.direction)
        .map(|d| -d)
        .unwrap_or_else(|| (b - depth).normalize_or_zero());
    let t1 = (depth - a).length();
    let t2 = t1 + (b - depth).length();
    Ok(C2Spline::interpolate(
        &[0.0, t1, t2],
        &[a, depth, b],
        EndCondition::Clamped { start, end },
    )?)
}

/// Build the rib of plane `plane` of the given kind, sampled at `samples` points.
/// `middle` is the Bézier's middle control point (ignored by the spline, which passes
/// through `depth`); `weight` its rational weight (1: polynomial).
#[allow(clippy::too_many_arguments)]
pub(crate) fn build_rib(
    plane: usize,
    frame: &ProfileFrame,
    ends: RibEnds,
    depth: DVec3,
    middle: DVec3,
    kind: RibKind,
    weight: f64,
    samples: usize,
) -> Result<Rib, SkeletonError> {
    let (a, b) = (ends.first.point, ends.last.point);
    let (nodes, samples, curve) = match kind {
        RibKind::Spline => {
            let c = spline_rib_curve(frame, &ends, depth)?;
            (
                vec![a, depth, b],
                sample_by_arc_length(&c, samples, RIB_ACCURACY)?,
                c.to_nurbs(),
            )
        }
        RibKind::Bezier if weight == 1.0 => {
            let c = Bezier::new(vec![a, middle, b])?;
            (
                vec![a, middle, b],
                sample_by_arc_length(&c, samples, RIB_ACCURACY)?,
                c.to_nurbs(),
            )
        }
        RibKind::Bezier => {
            let c = RationalBezier::new(&[a, middle, b], &[1.0, weight, 1.0])?;
            (
                vec![a, middle, b],
                sample_by_arc_length(&c, samples, RIB_ACCURACY)?,
                c.to_nurbs(),
            )
        }
    };
    Ok(Rib {
        plane,
        nodes,
        points: samples.into_iter().map(|s| s.point).collect(),
        ends,
        curve,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::slice::Cut;

    fn ends() -> (ProfileFrame, RibEnds) {
        let frame = ProfileFrame::new(DVec3::Y);
        let cut = |point: DVec3, direction: DVec3| Cut {
            trace: 0,
            segment: 0,
            t: 0.0,
            point,
            normal: DVec3::Z,
            direction: direction.normalize(),
        };
        (
            frame,
            RibEnds {
                // The down-dip directions have a component along the axis (y), which
                // the rib drops.
                first: cut(DVec3::new(-300.0, 0.0, 20.0), DVec3::new(1.0, 0.3, -0.8)),
                last: cut(DVec3::new(250.0, 0.0, -10.0), DVec3::new(-1.0, -0.2, -1.1)),
            },
        )
    }

    #[test]
    fn rib_bezier_passes_through_ends_with_depth_as_middle_control() {
        let (frame, e) = ends();
        let depth = DVec3::new(0.0, 0.0, -400.0);
        for weight in [1.0, 2.5] {
            let r = build_rib(3, &frame, e, depth, depth, RibKind::Bezier, weight, 21).unwrap();
            assert_eq!(r.plane, 3);
            assert_eq!(r.nodes, vec![e.first.point, depth, e.last.point]);
            assert_eq!(r.points.len(), 21);
            assert!((r.points[0] - e.first.point).length() < 1e-9, "w {weight}");
            assert!((r.points[20] - e.last.point).length() < 1e-9, "w {weight}");
        }
        // Weight 1: the curve reaches (A + 2D + B) / 4 at t = 1/2, not D.
        let c = Bezier::new(vec![e.first.point, depth, e.last.point]).unwrap();
        let want = (e.first.point + depth * 2.0 + e.last.point) * 0.25;
        assert!((c.eval(0.5) - want).length() < 1e-9);
        let r = build_rib(0, &frame, e, depth, depth, RibKind::Bezier, 1.0, 201).unwrap();
        let closest = r
            .points
            .iter()
            .map(|p| (*p - depth).length())
            .fold(f64::INFINITY, f64::min);
        assert!(
            closest > 100.0,
            "the Bézier rib stays {closest} m from its control"
        );
    }

    #[test]
    fn rib_spline_interpolates_depth_and_leaves_along_clamped_tangents() {
        let (frame, e) = ends();
        let depth = DVec3::new(10.0, 0.0, -400.0);
        let c = spline_rib_curve(&frame, &e, depth).unwrap();
        let (t0, t2) = c.domain();
        let t1 = (depth - e.first.point).length();
        assert!((c.eval(t0) - e.first.point).length() < 1e-9);
        assert!((c.eval(t1) - depth).length() < 1e-9, "{:?}", c.eval(t1));
        assert!((c.eval(t2) - e.last.point).length() < 1e-9);
        // Leaves along the first down-dip direction projected into the plane (y
        // dropped), arrives up the last one, both at unit speed.
        let start = DVec3::new(1.0, 0.0, -0.8).normalize();
        let end = -DVec3::new(-1.0, 0.0, -1.1).normalize();
        let d0 = c.derivative(t0, 1);
        let d2 = c.derivative(t2, 1);
        assert!(
            (d0 - start).length() < 1e-9,
            "start tangent {d0:?} vs {start:?}"
        );
        assert!((d2 - end).length() < 1e-9, "end tangent {d2:?} vs {end:?}");
        let r = build_rib(0, &frame, e, depth, depth, RibKind::Spline, 1.0, 41).unwrap();
        assert_eq!(r.nodes, vec![e.first.point, depth, e.last.point]);
        assert!((r.points[0] - e.first.point).length() < 1e-9);
        assert!((r.points[40] - e.last.point).length() < 1e-9);
        // Every sample lies in the plane (y = 0).
        assert!(r.points.iter().all(|p| p.y.abs() < 1e-9));
    }
}
