//! Slicing planes normal to the axis (or to a curve's tangent), and where they cut the
//! traces.

use glam::DVec3;

use super::{SkeletonError, SkeletonTrace};

/// The default number of slicing planes.
pub const DEFAULT_PLANE_COUNT: usize = 20;

/// The most slicing planes [`slicing_planes`] makes.
pub const MAX_PLANES: usize = 100_000;

/// How many slicing planes, and where: exactly one of `spacing` and `count` is set
/// (by default `count = 20`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct SliceOptions {
    /// Distance between consecutive planes along the axis, metres (> 0). The planes are
    /// centred in the traces' extent along the axis.
    pub spacing: Option<f64>,
    /// Number of planes (>= 1), evenly spaced strictly inside the extent: plane `k` of
    /// `n` (from 1) lies `k / (n + 1)` of the way along it.
    pub count: Option<usize>,
}

impl Default for SliceOptions {
    fn default() -> Self {
        Self {
            spacing: None,
            count: Some(DEFAULT_PLANE_COUNT),
        }
    }
}

impl SliceOptions {
    /// Planes `metres` apart along the axis (clears `count`).
    pub fn with_spacing(mut self, metres: f64) -> Self {
        self.spacing = Some(metres);
        self.count = None;
        self
    }
    /// `count` evenly spaced planes (clears `spacing`).
    pub fn with_count(mut self, count: usize) -> Self {
        self.count = Some(count);
        self.spacing = None;
        self
    }
}

/// A slicing plane: the points `p` with `(p - origin) · normal = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlicePlane {
    /// A point of the plane, on the axis line through the reference point (see
    /// [`slicing_planes`]); along a curve, the curve's point at the station
    /// ([`slicing_planes_along`]).
    pub origin: DVec3,
    /// Unit normal: the axis direction (plunging downward); along a curve, its smoothed
    /// tangent (in the order of its vertices).
    pub normal: DVec3,
    /// Position of the plane along the axis, metres from the reference point (the
    /// first vertex of the first trace), increasing down the plunge; along a curve,
    /// the arc length from its first vertex.
    pub position: f64,
}

impl SlicePlane {
    /// Signed distance of `p` from the plane, metres (positive down the plunge, or
    /// along the curve).
    pub fn signed_distance(&self, p: DVec3) -> f64 {
        (p - self.origin).dot(self.normal)
    }
}

/// The in-plane frame of the profile planes of an axis: `across` is horizontal,
/// perpendicular to the axis and to the right looking down the plunge; `up` is the
/// upward vertical projected into the plane (for a vertical axis, north projected).
/// `(across, up, axis)` is right-handed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ProfileFrame {
    pub(crate) across: DVec3,
    pub(crate) up: DVec3,
}

impl ProfileFrame {
    pub(crate) fn new(axis: DVec3) -> Self {
        let mut up = DVec3::Z - axis * axis.z;
        if up.length() < 1e-9 {
            up = DVec3::Y - axis * axis.y;
        }
        let up = up.normalize();
        let across = axis.cross(up).normalize();
        Self { across, up }
    }
    /// `v` projected into the plane, as (across, up) components.
    pub(crate) fn coords(&self, v: DVec3) -> [f64; 2] {
        [v.dot(self.across), v.dot(self.up)]
    }
}

/// The slicing planes normal to `axis_dir` across the traces' extent along it.
///
/// The positions are the projections of the traces' vertices onto the axis direction
/// (metres from the first vertex of the first trace), so the planes are the profile
/// planes of the fold and are defined for any plunge, vertical included (where planes
/// normal to the trend would not be). Every plane lies strictly inside the extent
/// `[min, max]` of those projections: `count` planes at
/// `min + k (max - min) / (count + 1)` for `k = 1..=count`, or planes `spacing` apart
/// centred in the extent (as many as fit strictly inside it; at least one, in the
/// middle).
///
/// # Errors
/// [`SkeletonError::InvalidOption`] when `spacing` and `count` are both or neither set,
/// `spacing` is not finite and > 0, `count` is 0, or more than [`MAX_PLANES`] planes
/// would be made; [`SkeletonError::InvalidAxis`] for a zero or non-finite
/// `axis_dir`; [`SkeletonError::NoExtent`] when the traces have no vertex, or no
/// extent along the axis.
pub fn slicing_planes(
    axis_dir: DVec3,
    traces: &[SkeletonTrace],
    opts: &SliceOptions,
) -> Result<Vec<SlicePlane>, SkeletonError> {
    let len = axis_dir.length();
    if !(len.is_finite() && len > 0.0) {
        return Err(SkeletonError::InvalidAxis {
            what: "direction length",
            value: len,
            expected: "a finite non-zero vector",
        });
    }
    let d = axis_dir / len;
    let Some(reference) = traces.iter().find_map(|t| t.points.first().copied()) else {
        return Err(SkeletonError::NoExtent { extent: 0.0 });
    };
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in traces.iter().flat_map(|t| &t.points) {
        let s = (*p - reference).dot(d);
        lo = lo.min(s);
        hi = hi.max(s);
    }
    let extent = hi - lo;
    if !(extent.is_finite() && extent > 0.0) {
        return Err(SkeletonError::NoExtent { extent });
    }
    let positions = station_positions(lo, extent, opts)?;
    Ok(positions
        .into_iter()
        .map(|position| SlicePlane {
            origin: reference + d * position,
            normal: d,
            position,
        })
        .collect())
}

/// The slicing planes along a curve (a fold's hinge or trough trace, say): normal to
/// its tangent at stations along it, for folds whose axis is not straight.
///
/// The stations are placed along the curve's arc length `L` (metres, from its first
/// vertex) as [`slicing_planes`] places them along the axis, with `[0, L]` as the
/// extent: `count` stations at `k L / (count + 1)`, or stations `spacing` apart centred
/// in it; all strictly inside the curve. Each plane's origin is the curve's point at
/// its station, its `position` the station's arc length, and its normal the curve's
/// **smoothed** unit tangent there: the chord between the curve's points half a
/// station spacing before and after the station (clamped to the curve's ends), so that
/// a digitised polyline's kinks do not twist the planes. On a straight curve the
/// planes are those of [`slicing_planes`] with its direction as the axis; on a circular
/// arc the chord is parallel to the tangent at the station. The normal points along
/// the curve in the order of its vertices (give the curve down the plunge to have the
/// limbs' left and right as [`slicing_planes`] has them; either way the skin is the
/// same).
///
/// Repeated consecutive vertices are allowed (they add no length).
///
/// ```
/// use georibbon::skeleton::{slicing_planes_along, SliceOptions};
/// use glam::DVec3;
/// // A trough trace curving through a quarter circle of radius 5 km about the origin,
/// // digitised every degree.
/// let curve: Vec<DVec3> = (0..=90)
///     .map(|d| {
///         let a = (d as f64).to_radians();
///         DVec3::new(5000.0 * a.cos(), 5000.0 * a.sin(), 0.0)
///     })
///     .collect();
/// let planes = slicing_planes_along(&curve, &SliceOptions::default().with_count(5))?;
/// for p in &planes {
///     // Each plane contains the radius through its origin: its normal is the tangent.
///     assert!(p.normal.dot(p.origin.normalize()).abs() < 1e-3);
/// }
/// # Ok::<_, georibbon::Error>(())
/// ```
///
/// # Errors
/// [`SkeletonError::InvalidOption`] (option `axis curve`) for a non-finite vertex
/// (naming it), a curve with fewer than 2 distinct vertices, a station where the
/// smoothed tangent vanishes (the curve doubles back on itself within a station
/// spacing), and the slice options' errors as in [`slicing_planes`].
pub fn slicing_planes_along(
    curve: &[DVec3],
    opts: &SliceOptions,
) -> Result<Vec<SlicePlane>, SkeletonError> {
    if let Some((i, p)) = curve.iter().enumerate().find(|(_, p)| !p.is_finite()) {
        return Err(SkeletonError::InvalidOption {
            option: "axis curve",
            value: format!("vertex {i} = {p}"),
            reason: "every vertex must be finite",
        });
    }
    let s = crate::curve::polyline_arc_lengths(curve);
    let length = s.last().copied().unwrap_or(0.0);
    // Finite vertices: the length is finite and >= 0.
    if length <= 0.0 {
        let mut distinct = curve.to_vec();
        distinct.dedup();
        return Err(SkeletonError::InvalidOption {
            option: "axis curve",
            value: format!("{} vertices ({} distinct)", curve.len(), distinct.len()),
            reason: "a slicing curve needs at least 2 distinct vertices",
        });
    }
    let positions = station_positions(0.0, length, opts)?;
    let step = match (opts.spacing, opts.count) {
        (Some(d), _) => d,
        (None, Some(n)) => length / (n + 1) as f64,
        (None, None) => length,
    };
    let half = 0.5 * step;
    let at = |t: f64| -> DVec3 {
        let t = t.clamp(0.0, length);
        // The last vertex whose arc length is <= t, and the next one.
        let i = s.partition_point(|&v| v <= t).clamp(1, s.len() - 1) - 1;
        let seg = s[i + 1] - s[i];
        if seg > 0.0 {
            curve[i].lerp(curve[i + 1], ((t - s[i]) / seg).clamp(0.0, 1.0))
        } else {
            curve[i + 1]
        }
    };
    positions
        .into_iter()
        .map(|position| {
            let chord = at(position + half) - at(position - half);
            let len = chord.length();
            if len <= 1e-9 * step {
                return Err(SkeletonError::InvalidOption {
                    option: "axis curve",
                    value: format!("station at {position:.3} m, chord {len} m"),
                    reason: "the curve doubles back on itself within a station spacing: no tangent",
                });
            }
            Ok(SlicePlane {
                origin: at(position),
                normal: chord / len,
                position,
            })
        })
        .collect()
}

/// Whether two slicing planes, `a` before `b` (by position, normals pointing from `a`
/// towards `b`), intersect within the extent of the points lying in them: whether a
/// point of `in_a` lies on or beyond `b`, or a point of `in_b` on or before `a`.
/// Returns the distance from `a`'s origin to the planes' line of intersection,
/// measured within `a` (metres), when they do.
pub(crate) fn planes_cross_within(
    a: &SlicePlane,
    b: &SlicePlane,
    in_a: &[DVec3],
    in_b: &[DVec3],
) -> Option<f64> {
    let crosses = in_a.iter().any(|p| b.signed_distance(*p) >= 0.0)
        || in_b.iter().any(|p| a.signed_distance(*p) <= 0.0);
    if !crosses {
        return None;
    }
    // Within a, the line is where b's signed distance vanishes; it changes at the rate
    // of b's normal projected into a.
    let rate = (b.normal - a.normal * a.normal.dot(b.normal)).length();
    Some(b.signed_distance(a.origin).abs() / rate)
}

/// The positions of the planes in `[lo, lo + extent]` (see [`slicing_planes`]).
fn station_positions(lo: f64, extent: f64, opts: &SliceOptions) -> Result<Vec<f64>, SkeletonError> {
    Ok(match (opts.spacing, opts.count) {
        (Some(_), Some(_)) | (None, None) => {
            return Err(SkeletonError::InvalidOption {
                option: "slices",
                value: format!("spacing {:?}, count {:?}", opts.spacing, opts.count),
                reason: "give exactly one of spacing and count",
            })
        }
        (None, Some(n)) => {
            if n == 0 || n > MAX_PLANES {
                return Err(SkeletonError::InvalidOption {
                    option: "count",
                    value: n.to_string(),
                    reason: "must be between 1 and 100000 planes",
                });
            }
            (1..=n)
                .map(|k| lo + extent * k as f64 / (n + 1) as f64)
                .collect()
        }
        (Some(s), None) => {
            if !(s.is_finite() && s > 0.0) {
                return Err(SkeletonError::InvalidOption {
                    option: "spacing",
                    value: s.to_string(),
                    reason: "must be a finite distance > 0 metres",
                });
            }
            let fit = extent / s;
            if fit > MAX_PLANES as f64 {
                return Err(SkeletonError::InvalidOption {
                    option: "spacing",
                    value: s.to_string(),
                    reason: "gives more than 100000 planes across the extent to slice",
                });
            }
            // The most planes n with (n - 1) s < extent, so that all are strictly inside.
            let mut n = (fit.ceil() as usize).max(1);
            while n > 1 && (n - 1) as f64 * s >= extent {
                n -= 1;
            }
            let first = lo + 0.5 * (extent - (n - 1) as f64 * s);
            (0..n).map(|k| first + k as f64 * s).collect()
        }
    })
}

/// Where a slicing plane cuts a trace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cut {
    /// Index of the trace.
    pub trace: usize,
    /// The segment `(segment, segment + 1)` of the trace holding the cut.
    pub segment: usize,
    /// Position along the segment, `[0, 1]` (0 at vertex `segment`).
    pub t: f64,
    /// The cut point.
    pub point: DVec3,
    /// The way-up unit normal there, interpolated linearly between the segment's
    /// vertices and made unit again.
    pub normal: DVec3,
    /// The unit down-dip direction there, interpolated the same way.
    pub direction: DVec3,
}

/// The crossings of a polyline with a plane: (segment, t, point). A vertex on the plane
/// gives one crossing (at `t = 0` of the segment it starts, or `t = 1` of the last
/// segment), consecutive equal vertices on the plane one between them; a segment's
/// interior gives one where the signed distances change sign strictly.
pub(crate) fn polyline_crossings(plane: &SlicePlane, points: &[DVec3]) -> Vec<(usize, f64, DVec3)> {
    let f: Vec<f64> = points.iter().map(|p| plane.signed_distance(*p)).collect();
    let mut out: Vec<(usize, f64, DVec3)> = Vec::new();
    let n = points.len();
    for i in 0..n {
        if f[i] == 0.0 {
            let repeat = out
                .last()
                .is_some_and(|&(_, _, q)| q == points[i] && i > 0 && f[i - 1] == 0.0);
            if !repeat {
                let (seg, t) = if i + 1 < n || n < 2 {
                    (i, 0.0)
                } else {
                    (i - 1, 1.0)
                };
                out.push((seg, t, points[i]));
            }
        }
        if i + 1 < n && (f[i] < 0.0 && f[i + 1] > 0.0 || f[i] > 0.0 && f[i + 1] < 0.0) {
            let t = (f[i] / (f[i] - f[i + 1])).clamp(0.0, 1.0);
            out.push((i, t, points[i].lerp(points[i + 1], t)));
        }
    }
    out
}

/// Unit `a` to `b` interpolated at `t` (normalised linear interpolation); the nearer
/// end where they are opposite.
fn nlerp(a: DVec3, b: DVec3, t: f64) -> DVec3 {
    let v = a.lerp(b, t);
    if v.length() > 1e-12 {
        v.normalize()
    } else if t < 0.5 {
        a
    } else {
        b
    }
}

/// Every cut of `plane` with the traces, in trace order and along each trace.
///
/// A plane may meet a trace several times (a trace bending back along the axis) or not
/// at all; each crossing is one cut. A vertex exactly on the plane is one cut (not one
/// per segment it ends). A trace's normals and directions are interpolated at the cut
/// (normalised linear interpolation between the segment's vertices); a trace whose
/// `normals` or `directions` are shorter than its `points` contributes no cut beyond
/// them (`build_skeleton` checks the lengths first).
pub fn cut(plane: &SlicePlane, traces: &[SkeletonTrace]) -> Vec<Cut> {
    let mut out = Vec::new();
    for (ti, tr) in traces.iter().enumerate() {
        for (segment, t, point) in polyline_crossings(plane, &tr.points) {
            let j = (segment + 1).min(tr.points.len() - 1);
            let (Some(&n0), Some(&n1), Some(&d0), Some(&d1)) = (
                tr.normals.get(segment),
                tr.normals.get(j),
                tr.directions.get(segment),
                tr.directions.get(j),
            ) else {
                continue;
            };
            out.push(Cut {
                trace: ti,
                segment,
                t,
                point,
                normal: nlerp(n0, n1, t),
                direction: nlerp(d0, d1, t),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace(points: Vec<DVec3>) -> SkeletonTrace {
        let n = points.len();
        SkeletonTrace {
            points,
            normals: vec![DVec3::Z; n],
            directions: vec![DVec3::X; n],
        }
    }

    fn plane_y(y: f64) -> SlicePlane {
        SlicePlane {
            origin: DVec3::new(0.0, y, 0.0),
            normal: DVec3::Y,
            position: y,
        }
    }

    #[test]
    fn slicing_planes_strictly_inside_extent() {
        let tr = trace(vec![DVec3::new(0.0, 0.0, 5.0), DVec3::new(3.0, 100.0, 5.0)]);
        let planes = slicing_planes(
            DVec3::Y,
            std::slice::from_ref(&tr),
            &SliceOptions::default(),
        )
        .unwrap();
        assert_eq!(planes.len(), 20);
        for (k, p) in planes.iter().enumerate() {
            let want = 100.0 * (k + 1) as f64 / 21.0;
            assert!((p.position - want).abs() < 1e-9, "plane {k}: {p:?}");
            assert!((p.origin.y - want).abs() < 1e-9 && p.normal == DVec3::Y);
        }
        // Spacing 30 m over 100 m: 4 planes (0..90 fits, 120 does not), centred.
        let opts = SliceOptions::default().with_spacing(30.0);
        let planes = slicing_planes(DVec3::Y, std::slice::from_ref(&tr), &opts).unwrap();
        let pos: Vec<f64> = planes.iter().map(|p| p.position).collect();
        assert_eq!(pos, vec![5.0, 35.0, 65.0, 95.0]);
        // Exactly 100/50: 50 apart would put planes on both ends; only 2 inside.
        let opts = SliceOptions::default().with_spacing(50.0);
        let pos: Vec<f64> = slicing_planes(DVec3::Y, std::slice::from_ref(&tr), &opts)
            .unwrap()
            .iter()
            .map(|p| p.position)
            .collect();
        assert_eq!(pos, vec![25.0, 75.0]);
    }

    #[test]
    fn slicing_planes_refuse_bad_options() {
        let tr = trace(vec![DVec3::ZERO, DVec3::new(0.0, 10.0, 0.0)]);
        let both = SliceOptions {
            spacing: Some(1.0),
            count: Some(3),
        };
        for (opts, word) in [
            (both, "exactly one"),
            (SliceOptions::default().with_count(0), "count"),
            (SliceOptions::default().with_spacing(-2.0), "-2"),
            (SliceOptions::default().with_spacing(1e-9), "100000"),
        ] {
            let e = slicing_planes(DVec3::Y, std::slice::from_ref(&tr), &opts).unwrap_err();
            assert!(e.to_string().contains(word), "{opts:?}: {e}");
        }
        // All vertices at one position along the axis: no extent.
        let e = slicing_planes(DVec3::X, &[tr], &SliceOptions::default()).unwrap_err();
        assert!(matches!(e, SkeletonError::NoExtent { .. }), "{e}");
    }

    #[test]
    fn slicing_planes_along_straight_curve_equal_axis_planes() {
        // Traces around an axis trending 20 and plunging 10 degrees; the curve is the
        // axis line over the traces' extent along it, with unevenly spaced and repeated
        // vertices.
        let d = crate::skeleton::Axis::new(20.0, 10.0).unwrap().direction();
        let side = d.cross(DVec3::Z).normalize();
        let tr = vec![
            trace(vec![
                DVec3::new(100.0, 200.0, 50.0) + side * 300.0,
                DVec3::new(100.0, 200.0, 50.0) + side * 280.0 + d * 900.0,
            ]),
            trace(vec![
                DVec3::new(100.0, 200.0, 50.0) - side * 250.0 + d * 40.0,
                DVec3::new(100.0, 200.0, 50.0) - side * 310.0 + d * 1130.0,
            ]),
        ];
        let reference = tr[0].points[0];
        let proj: Vec<f64> = tr
            .iter()
            .flat_map(|t| &t.points)
            .map(|p| (*p - reference).dot(d))
            .collect();
        let lo = proj.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = proj.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let curve: Vec<DVec3> = [0.0, 0.13, 0.13, 0.5, 0.52, 0.9, 1.0]
            .iter()
            .map(|f| reference + d * (lo + f * (hi - lo)))
            .collect();
        for opts in [
            SliceOptions::default(),
            SliceOptions::default().with_count(1),
            SliceOptions::default().with_spacing(70.0),
        ] {
            let straight = slicing_planes(d, &tr, &opts).unwrap();
            let along = slicing_planes_along(&curve, &opts).unwrap();
            assert_eq!(straight.len(), along.len(), "{opts:?}");
            for (k, (a, b)) in straight.iter().zip(&along).enumerate() {
                assert!(
                    (a.normal - b.normal).length() < 1e-9,
                    "{opts:?} plane {k}: normal {} vs {}",
                    a.normal,
                    b.normal
                );
                assert!(
                    (a.origin - b.origin).length() < 1e-9,
                    "{opts:?} plane {k}: origin {} vs {}",
                    a.origin,
                    b.origin
                );
                // Positions are arc lengths from the curve's start.
                assert!((a.position - lo - b.position).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn slicing_planes_along_smooth_a_zigzag_curve() {
        // A line along x digitised with +-2 m of zigzag every 10 m: each segment is
        // 21.8 degrees off the line; the smoothed tangent (a chord over one station
        // spacing, here about 108 m of arc and 100 m of x) is off by at most
        // atan(4 / 100) = 2.3 degrees.
        let curve: Vec<DVec3> = (0..=100)
            .map(|i| DVec3::new(10.0 * i as f64, if i % 2 == 0 { 2.0 } else { -2.0 }, 0.0))
            .collect();
        let seg = (curve[1] - curve[0]).normalize().angle_between(DVec3::X);
        assert!((seg.to_degrees() - 21.8).abs() < 0.1);
        let planes = slicing_planes_along(&curve, &SliceOptions::default().with_count(9)).unwrap();
        assert_eq!(planes.len(), 9);
        for p in &planes {
            let angle = p.normal.angle_between(DVec3::X).to_degrees();
            assert!(
                angle < 2.3,
                "plane at {} m: normal {} is {angle} deg off",
                p.position,
                p.normal
            );
            assert!((p.normal.length() - 1.0).abs() < 1e-12);
            // The origin is the curve's point at the station.
            assert!(p.origin.y.abs() <= 2.0 && (0.0..=1000.0).contains(&p.origin.x));
        }
    }

    #[test]
    fn slicing_planes_along_refuse_bad_curves() {
        let opts = SliceOptions::default();
        let p = DVec3::new(1.0, 2.0, 3.0);
        for (curve, words) in [
            (vec![], "0 vertices (0 distinct)"),
            (vec![p], "1 vertices (1 distinct)"),
            (vec![p, p, p], "3 vertices (1 distinct)"),
            (
                vec![p, DVec3::new(f64::NAN, 0.0, 0.0)],
                "vertex 1 = [NaN, 0, 0]",
            ),
            (
                vec![p, DVec3::new(1.0, f64::INFINITY, 0.0)],
                "vertex 1 = [1, inf, 0]",
            ),
        ] {
            let e = slicing_planes_along(&curve, &opts).unwrap_err();
            let text = e.to_string();
            assert!(
                text.contains("axis curve") && text.contains(words),
                "{curve:?}: {text}"
            );
        }
        // Out 100 m and straight back: the one station, at the turn, has no tangent.
        let back = vec![DVec3::ZERO, DVec3::new(100.0, 0.0, 0.0), DVec3::ZERO];
        let e = slicing_planes_along(&back, &SliceOptions::default().with_count(1)).unwrap_err();
        assert!(e.to_string().contains("doubles back"), "{e}");
        // The slice options are checked as for a straight axis.
        let e =
            slicing_planes_along(&back[..2], &SliceOptions::default().with_count(0)).unwrap_err();
        assert!(e.to_string().contains("count = 0"), "{e}");
    }

    #[test]
    fn planes_cross_within_finds_the_intersection_line() {
        // y = 0 and the plane through (0, 100) at 45 degrees: they meet along x = 100.
        let a = plane_y(0.0);
        let n = DVec3::new(1.0, 1.0, 0.0).normalize();
        let b = SlicePlane {
            origin: DVec3::new(0.0, 100.0, 0.0),
            normal: n,
            position: 100.0,
        };
        let narrow: Vec<DVec3> = (-5..=5)
            .map(|i| DVec3::new(15.0 * i as f64, 0.0, 0.0))
            .collect();
        assert_eq!(planes_cross_within(&a, &b, &narrow, &[b.origin]), None);
        let wide: Vec<DVec3> = (-5..=5)
            .map(|i| DVec3::new(30.0 * i as f64, 0.0, 0.0))
            .collect();
        let d = planes_cross_within(&a, &b, &wide, &[b.origin]).unwrap();
        assert!((d - 100.0).abs() < 1e-9, "{d}");
        // Parallel planes never cross.
        assert_eq!(
            planes_cross_within(
                &a,
                &plane_y(10.0),
                &wide,
                &wide
                    .iter()
                    .map(|p| *p + DVec3::Y * 10.0)
                    .collect::<Vec<_>>()
            ),
            None
        );
    }

    #[test]
    fn cut_plane_meets_trace_twice() {
        // A U-shaped trace: up the axis and back.
        let tr = trace(vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(0.0, 10.0, 0.0),
            DVec3::new(5.0, 10.0, 0.0),
            DVec3::new(5.0, 0.0, 0.0),
        ]);
        let cuts = cut(&plane_y(4.0), &[tr]);
        assert_eq!(cuts.len(), 2, "{cuts:?}");
        assert_eq!((cuts[0].segment, cuts[1].segment), (0, 2));
        assert!((cuts[0].point - DVec3::new(0.0, 4.0, 0.0)).length() < 1e-12);
        assert!((cuts[1].point - DVec3::new(5.0, 4.0, 0.0)).length() < 1e-12);
        assert!((cuts[0].t - 0.4).abs() < 1e-12 && (cuts[1].t - 0.6).abs() < 1e-12);
    }

    #[test]
    fn cut_vertex_on_plane_is_one_cut() {
        let pts = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 5.0, 0.0),
            DVec3::new(2.0, 10.0, 0.0),
        ];
        // Crossing through a vertex.
        let cuts = cut(&plane_y(5.0), &[trace(pts.clone())]);
        assert_eq!(cuts.len(), 1, "{cuts:?}");
        assert_eq!((cuts[0].segment, cuts[0].t), (1, 0.0));
        assert_eq!(cuts[0].point, pts[1]);
        // Touching at a vertex from either side: one cut.
        for sign in [1.0, -1.0] {
            let touch = vec![
                DVec3::new(0.0, 5.0 - 3.0 * sign, 0.0),
                DVec3::new(1.0, 5.0, 0.0),
                DVec3::new(2.0, 5.0 - 2.0 * sign, 0.0),
            ];
            let cuts = cut(&plane_y(5.0), &[trace(touch)]);
            assert_eq!(cuts.len(), 1, "touch from {sign}: {cuts:?}");
        }
        // The end vertices on the plane; a repeated vertex on the plane.
        let cuts = cut(&plane_y(0.0), &[trace(pts.clone())]);
        assert_eq!(cuts.len(), 1);
        assert_eq!((cuts[0].segment, cuts[0].t), (0, 0.0));
        let cuts = cut(&plane_y(10.0), &[trace(pts.clone())]);
        assert_eq!((cuts.len(), cuts[0].segment, cuts[0].t), (1, 1, 1.0));
        let rep = vec![pts[0], pts[1], pts[1], pts[2]];
        assert_eq!(cut(&plane_y(5.0), &[trace(rep)]).len(), 1);
        // A plane beyond the trace: no cut.
        assert!(cut(&plane_y(11.0), &[trace(pts)]).is_empty());
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(300))]

        /// Random walks on an integer grid (so vertices often lie exactly on the plane,
        /// and some repeat): every cut is on the plane and on its segment, and the
        /// count is the oracle's — on the walk with repeated consecutive vertices
        /// merged, one per vertex on the plane plus one per segment whose ends are
        /// strictly on opposite sides.
        #[test]
        fn cut_is_on_plane_once_per_crossing(
            steps in proptest::collection::vec((-2i32..=2, -2i32..=2), 1..40),
            y in -3i32..=3,
        ) {
            let mut p = DVec3::ZERO;
            let mut pts = vec![p];
            for (dx, dy) in &steps {
                p += DVec3::new(*dx as f64, *dy as f64, 0.5);
                pts.push(p);
            }
            let plane = plane_y(y as f64);
            let cuts = cut(&plane, &[trace(pts.clone())]);
            for c in &cuts {
                proptest::prop_assert!(plane.signed_distance(c.point).abs() < 1e-12, "{c:?}");
                let (a, b) = (pts[c.segment], pts[c.segment + 1]);
                proptest::prop_assert!((a.lerp(b, c.t) - c.point).length() < 1e-12);
                proptest::prop_assert!((0.0..=1.0).contains(&c.t));
            }
            let mut merged = pts.clone();
            merged.dedup();
            let f: Vec<f64> = merged.iter().map(|q| q.y - y as f64).collect();
            let want = f.iter().filter(|v| **v == 0.0).count()
                + f.windows(2).filter(|w| w[0] * w[1] < 0.0).count();
            proptest::prop_assert_eq!(cuts.len(), want, "walk {:?}, plane y = {}", pts, y);
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]

        /// Along any polyline (random vertices, some repeated): the stations increase
        /// strictly inside (0, L), each origin is the polyline's point at its arc
        /// length (on the polyline), and each normal is unit.
        #[test]
        fn slicing_planes_along_stations_on_the_curve(
            raw in proptest::collection::vec((-50i32..=50, -50i32..=50, -10i32..=10), 2..12),
            count in 1usize..30,
        ) {
            let curve: Vec<DVec3> = raw
                .iter()
                .map(|(x, y, z)| DVec3::new(*x as f64 * 10.0, *y as f64 * 10.0, *z as f64))
                .collect();
            let s = crate::curve::polyline_arc_lengths(&curve);
            let length = s[s.len() - 1];
            let planes = match slicing_planes_along(&curve, &SliceOptions::default().with_count(count)) {
                Ok(p) => p,
                // A curve of one distinct point, or doubling back over a station: refused.
                Err(e) => {
                    let text = e.to_string();
                    proptest::prop_assert!(
                        length == 0.0 || text.contains("doubles back"),
                        "{curve:?}: {text}"
                    );
                    return Ok(());
                }
            };
            proptest::prop_assert_eq!(planes.len(), count);
            for (k, p) in planes.iter().enumerate() {
                proptest::prop_assert!(p.position > 0.0 && p.position < length);
                if k > 0 {
                    proptest::prop_assert!(p.position > planes[k - 1].position);
                }
                proptest::prop_assert!((p.normal.length() - 1.0).abs() < 1e-12);
                // The origin lies on the segment holding its arc length.
                let i = s.partition_point(|&v| v <= p.position) - 1;
                let (a, b) = (curve[i], curve[i + 1]);
                let t = (p.position - s[i]) / (s[i + 1] - s[i]);
                proptest::prop_assert!(
                    (a.lerp(b, t) - p.origin).length() < 1e-9,
                    "{curve:?}: plane {k} at {} m: {} vs {}",
                    p.position,
                    p.origin,
                    a.lerp(b, t)
                );
            }
        }
    }

    #[test]
    fn cut_interpolates_normal_and_direction() {
        let a = DVec3::new(0.0, 0.0, 1.0);
        let b = DVec3::new(1.0, 0.0, 1.0).normalize();
        let tr = SkeletonTrace {
            points: vec![DVec3::ZERO, DVec3::new(0.0, 10.0, 0.0)],
            normals: vec![a, b],
            directions: vec![DVec3::X, DVec3::Y],
        };
        let c = cut(&plane_y(5.0), &[tr])[0];
        assert!((c.normal - (a + b).normalize()).length() < 1e-12, "{c:?}");
        assert!((c.direction - DVec3::new(1.0, 1.0, 0.0).normalize()).length() < 1e-12);
    }
}
