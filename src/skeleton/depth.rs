//! The depth line: where the structure lies at depth in every slicing plane, given as a
//! polyline or estimated from the limbs' dips.
//!
//! # The limbs of a plane
//! In each plane the cuts are sorted across the axis (the horizontal direction
//! perpendicular to it, to the right looking down the plunge). A cut belongs to the
//! *left* limb when its down-dip direction points to the right (towards the trough of a
//! syncline on its right), to the *right* limb when it points to the left. The rib runs
//! from the outermost left-limb cut to the outermost right-limb cut. A plane with fewer
//! than two cuts, with cuts of one limb only, or whose limbs dip away from each other
//! (the left limb's outermost cut to the right of the right limb's: an antiform, with no
//! trough between them) carries no rib: it is reported, never guessed.
//!
//! # The estimate (an interpretation)
//! Without a depth line, the depth in a plane is read from the limbs' dips alone. The
//! down-dip directions at the two surface points, projected into the plane, are two
//! rays; they meet at the **apex** `C`. The apex is the middle control point of de
//! Kemp's 3-point Bézier rib: the parabola from `A` (left surface point) to `B` (right)
//! tangent to both dips. Its point at `t = 1/2`, `(A + 2C + B) / 4`, is the **depth
//! point**: where that parabola, the simplest curve that leaves the ground the way both
//! limbs dip, lies between the limbs. (The apex itself lies well below any fold's
//! trough: for a cosine profile whose limbs crop out at phase `θ` from the trough, the
//! apex is `θ sin θ` amplitudes below the surface points where the trough is
//! `1 - cos θ`: 1.6 times as deep at `θ = 90°`. An interpolating rib through it
//! would be far too deep.)
//!
//! Planes whose rays are parallel or meet behind either surface point (they diverge), or
//! whose apex or depth point is not below both surface points, are rejected and reported.
//!
//! The depth points of the accepted planes are then **smoothed along the axis** by a
//! local linear least-squares fit (LOESS of degree 1): each point's in-plane
//! coordinates (across, up) are fitted, against plane position, by a straight line
//! weighted with the tricube kernel `(1 - (|Δs| / h)³)³` over a half-width
//! `h = DEPTH_SMOOTHING_SPACINGS` (3) times the median spacing of the accepted
//! planes (at least 1.5 times the distance to the nearest other plane), and the
//! point is rebuilt in its own plane (each point's coordinates are taken in its own
//! plane's frame, so along a curved axis they are relative to the curve). A straight
//! depth line (a cylindrical fold of
//! constant plunge) is reproduced exactly, ends included; the scatter of the limbs' dips
//! from plane to plane is averaged over about five planes. It remains an
//! interpretation: it knows nothing but the dips at the surface.

use glam::DVec3;

use super::slice::{Cut, ProfileFrame, SlicePlane};

/// The half-width of the smoothing window of estimated depth points, in median plane
/// spacings (see the module docs).
pub const DEPTH_SMOOTHING_SPACINGS: f64 = 3.0;

/// The two surface points a plane's rib joins.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RibEnds {
    /// The outermost cut on the left limb (where the rib starts).
    pub first: Cut,
    /// The outermost cut on the right limb (where the rib ends).
    pub last: Cut,
}

/// Why a plane carries no rib's ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum LimbProblem {
    TooFewCuts(usize),
    OneLimb { left: usize, right: usize },
    LimbsApart,
}

/// The rib's ends in a plane from its cuts (see the module docs).
pub(crate) fn select_limbs(
    frame: &ProfileFrame,
    plane: &SlicePlane,
    cuts: &[Cut],
) -> Result<RibEnds, LimbProblem> {
    if cuts.len() < 2 {
        return Err(LimbProblem::TooFewCuts(cuts.len()));
    }
    let across = |c: &Cut| (c.point - plane.origin).dot(frame.across);
    let mut first: Option<&Cut> = None;
    let mut last: Option<&Cut> = None;
    let (mut left, mut right) = (0, 0);
    for c in cuts {
        let side = c.direction.dot(frame.across);
        if side > 0.0 {
            left += 1;
            if first.is_none_or(|f| across(c) < across(f)) {
                first = Some(c);
            }
        } else if side < 0.0 {
            right += 1;
            if last.is_none_or(|l| across(c) > across(l)) {
                last = Some(c);
            }
        }
    }
    match (first, last) {
        (Some(f), Some(l)) if across(f) < across(l) => Ok(RibEnds {
            first: *f,
            last: *l,
        }),
        (Some(_), Some(_)) => Err(LimbProblem::LimbsApart),
        _ => Err(LimbProblem::OneLimb { left, right }),
    }
}

/// The depth estimate of one plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DepthEstimate {
    /// Where the two down-dip rays meet.
    pub(crate) apex: DVec3,
    /// `(A + 2 apex + B) / 4`.
    pub(crate) depth: DVec3,
}

/// Why a plane's depth could not be estimated or used.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum DepthProblem {
    /// The rays are parallel or meet behind a surface point.
    Diverge,
    /// The point (apex or depth point) is not below both surface points.
    Above { depth_z: f64, surface_z: f64 },
}

/// The direction `d` projected into the plane, unit (or `None` when it is along the
/// axis).
pub(crate) fn in_plane(frame: &ProfileFrame, d: DVec3) -> Option<DVec3> {
    let [u, w] = frame.coords(d);
    let v = frame.across * u + frame.up * w;
    (v.length() > 1e-9).then(|| v.normalize())
}

/// Check that `p` lies below both rib ends.
pub(crate) fn check_below(ends: &RibEnds, p: DVec3) -> Result<(), DepthProblem> {
    let surface_z = ends.first.point.z.min(ends.last.point.z);
    if p.z < surface_z {
        Ok(())
    } else {
        Err(DepthProblem::Above {
            depth_z: p.z,
            surface_z,
        })
    }
}

/// The apex and depth point of one plane from its rib ends' dips (module docs).
pub(crate) fn estimate_depth(
    frame: &ProfileFrame,
    ends: &RibEnds,
) -> Result<DepthEstimate, DepthProblem> {
    let (a, b) = (ends.first.point, ends.last.point);
    let (Some(da), Some(db)) = (
        in_plane(frame, ends.first.direction),
        in_plane(frame, ends.last.direction),
    ) else {
        return Err(DepthProblem::Diverge);
    };
    // a + s da = b + r db, in the plane's (across, up) coordinates.
    let [au, aw] = frame.coords(da);
    let [bu, bw] = frame.coords(db);
    let [cu, cw] = frame.coords(b - a);
    let det = -au * bw + bu * aw;
    if det.abs() < 1e-12 {
        return Err(DepthProblem::Diverge);
    }
    let s = (-cu * bw + bu * cw) / det;
    let r = (au * cw - aw * cu) / det;
    if !(s > 0.0 && r > 0.0) {
        return Err(DepthProblem::Diverge);
    }
    let apex = a + da * s;
    check_below(ends, apex)?;
    let depth = (a + apex * 2.0 + b) * 0.25;
    check_below(ends, depth)?;
    Ok(DepthEstimate { apex, depth })
}

/// The crossing of the depth line with the plane nearest the midpoint of the rib's
/// ends, if any.
pub(crate) fn depth_from_line(plane: &SlicePlane, line: &[DVec3], ends: &RibEnds) -> Option<DVec3> {
    let mid = (ends.first.point + ends.last.point) * 0.5;
    super::slice::polyline_crossings(plane, line)
        .into_iter()
        .map(|(_, _, p)| p)
        .min_by(|p, q| (*p - mid).length().total_cmp(&(*q - mid).length()))
}

/// Smooth points lying in the given planes along the axis (module docs): returns the
/// smoothed points, each in its own plane. `frames` (each plane's profile frame),
/// `planes` and `points` have the same length; each point's (across, up) coordinates
/// are taken and rebuilt in its own plane's frame.
pub(crate) fn smooth_along_axis(
    frames: &[ProfileFrame],
    planes: &[SlicePlane],
    points: &[DVec3],
) -> Vec<DVec3> {
    let n = points.len();
    if n < 3 {
        return points.to_vec();
    }
    let pos: Vec<f64> = planes.iter().map(|p| p.position).collect();
    let uv: Vec<[f64; 2]> = planes
        .iter()
        .zip(points)
        .zip(frames)
        .map(|((pl, p), f)| f.coords(*p - pl.origin))
        .collect();
    let mut gaps: Vec<f64> = pos.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    gaps.sort_by(f64::total_cmp);
    let median = gaps[gaps.len() / 2];
    let base = DEPTH_SMOOTHING_SPACINGS * median;
    (0..n)
        .map(|i| {
            let nearest = (0..n)
                .filter(|&j| j != i)
                .map(|j| (pos[j] - pos[i]).abs())
                .fold(f64::INFINITY, f64::min);
            let h = base.max(1.5 * nearest);
            let (mut sw, mut sx, mut sxx) = (0.0, 0.0, 0.0);
            let (mut sy, mut sxy) = ([0.0; 2], [0.0; 2]);
            for j in 0..n {
                let x = pos[j] - pos[i];
                let q = (x.abs() / h).min(1.0);
                let w = (1.0 - q * q * q).powi(3);
                if w <= 0.0 {
                    continue;
                }
                sw += w;
                sx += w * x;
                sxx += w * x * x;
                for k in 0..2 {
                    sy[k] += w * uv[j][k];
                    sxy[k] += w * x * uv[j][k];
                }
            }
            // Weighted line fit y = c0 + c1 x, evaluated at x = 0: c0.
            let det = sw * sxx - sx * sx;
            let fit = |k: usize| {
                if det.abs() > 1e-12 * sw * sxx.max(1e-300) {
                    (sy[k] * sxx - sx * sxy[k]) / det
                } else {
                    sy[k] / sw
                }
            };
            planes[i].origin + frames[i].across * fit(0) + frames[i].up * fit(1)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame_and_plane() -> (ProfileFrame, SlicePlane) {
        // Axis north, horizontal: across = east, up = up.
        let frame = ProfileFrame::new(DVec3::Y);
        let plane = SlicePlane {
            origin: DVec3::ZERO,
            normal: DVec3::Y,
            position: 0.0,
        };
        (frame, plane)
    }

    fn cut_at(point: DVec3, direction: DVec3) -> Cut {
        Cut {
            trace: 0,
            segment: 0,
            t: 0.0,
            point,
            normal: DVec3::Z,
            direction: direction.normalize(),
        }
    }

    #[test]
    fn depth_estimate_meets_dip_rays_of_symmetric_limbs() {
        let (frame, plane) = frame_and_plane();
        assert!((frame.across - DVec3::X).length() < 1e-15 && frame.up == DVec3::Z);
        // Limbs at x = -100 and +100, both dipping 45 degrees towards each other: the
        // rays meet 100 m below them at x = 0; the parabola reaches half-way down.
        let cuts = [
            cut_at(DVec3::new(100.0, 0.0, 0.0), DVec3::new(-1.0, 0.0, -1.0)),
            cut_at(DVec3::new(-100.0, 0.0, 0.0), DVec3::new(1.0, 0.0, -1.0)),
            cut_at(DVec3::new(-60.0, 0.0, 0.0), DVec3::new(1.0, 0.0, -1.0)),
        ];
        let ends = select_limbs(&frame, &plane, &cuts).unwrap();
        assert_eq!(ends.first.point.x, -100.0, "outermost left cut");
        assert_eq!(ends.last.point.x, 100.0);
        let e = estimate_depth(&frame, &ends).unwrap();
        assert!(
            (e.apex - DVec3::new(0.0, 0.0, -100.0)).length() < 1e-9,
            "{e:?}"
        );
        assert!(
            (e.depth - DVec3::new(0.0, 0.0, -50.0)).length() < 1e-9,
            "{e:?}"
        );
    }

    #[test]
    fn depth_estimate_rejects_diverging_rays() {
        let (frame, plane) = frame_and_plane();
        // Parallel rays: the right limb's direction points up, parallel to the left's.
        let cuts = [
            cut_at(DVec3::new(-100.0, 0.0, 0.0), DVec3::new(1.0, 0.0, -1.0)),
            cut_at(DVec3::new(100.0, 0.0, 0.0), DVec3::new(-1.0, 0.0, 1.0)),
        ];
        let ends = select_limbs(&frame, &plane, &cuts).unwrap();
        assert_eq!(estimate_depth(&frame, &ends), Err(DepthProblem::Diverge));
        // The left ray dips 45 degrees, the right one (300 m lower) nearly flat: the
        // lines meet at x = 190.9, behind the right surface point.
        let cuts = [
            cut_at(DVec3::new(-100.0, 0.0, 0.0), DVec3::new(1.0, 0.0, -1.0)),
            cut_at(DVec3::new(100.0, 0.0, -300.0), DVec3::new(-1.0, 0.0, -0.1)),
        ];
        let ends = select_limbs(&frame, &plane, &cuts).unwrap();
        assert_eq!(estimate_depth(&frame, &ends), Err(DepthProblem::Diverge));
    }

    #[test]
    fn select_limbs_reports_one_limb_and_antiforms() {
        let (frame, plane) = frame_and_plane();
        let one = [
            cut_at(DVec3::new(-100.0, 0.0, 0.0), DVec3::new(1.0, 0.0, -1.0)),
            cut_at(DVec3::new(-50.0, 0.0, 0.0), DVec3::new(1.0, 0.0, -1.0)),
        ];
        assert_eq!(
            select_limbs(&frame, &plane, &one),
            Err(LimbProblem::OneLimb { left: 2, right: 0 })
        );
        assert_eq!(
            select_limbs(&frame, &plane, &one[..1]),
            Err(LimbProblem::TooFewCuts(1))
        );
        let anti = [
            cut_at(DVec3::new(-100.0, 0.0, 0.0), DVec3::new(-1.0, 0.0, -1.0)),
            cut_at(DVec3::new(100.0, 0.0, 0.0), DVec3::new(1.0, 0.0, -1.0)),
        ];
        assert_eq!(
            select_limbs(&frame, &plane, &anti),
            Err(LimbProblem::LimbsApart)
        );
    }

    #[test]
    fn depth_from_line_takes_crossing_nearest_the_ends_midpoint() {
        let (frame, plane) = frame_and_plane();
        let cuts = [
            cut_at(DVec3::new(-100.0, 0.0, 0.0), DVec3::new(1.0, 0.0, -1.0)),
            cut_at(DVec3::new(100.0, 0.0, 0.0), DVec3::new(-1.0, 0.0, -1.0)),
        ];
        let ends = select_limbs(&frame, &plane, &cuts).unwrap();
        // A line crossing the plane twice, at z = -80 and z = -900.
        let line = [
            DVec3::new(0.0, -10.0, -80.0),
            DVec3::new(0.0, 10.0, -80.0),
            DVec3::new(0.0, 10.0, -900.0),
            DVec3::new(0.0, -10.0, -900.0),
        ];
        let p = depth_from_line(&plane, &line, &ends).unwrap();
        assert!((p - DVec3::new(0.0, 0.0, -80.0)).length() < 1e-12, "{p:?}");
        assert!(depth_from_line(&plane, &line[..1], &ends).is_none());
        assert!(check_below(&ends, p).is_ok());
        assert_eq!(
            check_below(&ends, DVec3::new(0.0, 0.0, 5.0)),
            Err(DepthProblem::Above {
                depth_z: 5.0,
                surface_z: 0.0
            })
        );
    }

    #[test]
    fn smooth_along_axis_keeps_a_straight_line_and_damps_noise() {
        // Axis plunging: planes 100 m apart; the depth points on a straight line.
        let axis = DVec3::new(0.0, 10f64.to_radians().cos(), -10f64.to_radians().sin());
        let frame = ProfileFrame::new(axis);
        let planes: Vec<SlicePlane> = (0..12)
            .map(|k| SlicePlane {
                origin: axis * (100.0 * k as f64),
                normal: axis,
                position: 100.0 * k as f64,
            })
            .collect();
        let line: Vec<DVec3> = planes
            .iter()
            .map(|p| p.origin + frame.across * (3.0 + 0.02 * p.position) - frame.up * 200.0)
            .collect();
        let frames = vec![frame; planes.len()];
        let s = smooth_along_axis(&frames, &planes, &line);
        for (k, (a, b)) in line.iter().zip(&s).enumerate() {
            assert!((*a - *b).length() < 1e-9, "plane {k}: {a:?} -> {b:?}");
        }
        // Alternating noise of +-10 m in depth (the worst case for a smoother: the
        // highest frequency the planes carry) is damped to under 5% two planes or more
        // from the ends (measured: 0.26 m), and never amplified at the ends, where the
        // local line is fitted to one side only (measured: 5.2 m, 2.0 m).
        let noisy: Vec<DVec3> = line
            .iter()
            .enumerate()
            .map(|(k, p)| *p + frame.up * if k % 2 == 0 { 10.0 } else { -10.0 })
            .collect();
        let s = smooth_along_axis(&frames, &planes, &noisy);
        for (k, (a, b)) in line.iter().zip(&s).enumerate() {
            let dev = (*a - *b).length();
            let bound = if (2..10).contains(&k) { 0.5 } else { 10.0 };
            assert!(
                dev < bound,
                "plane {k}: {dev} m from the line, over {bound}"
            );
            assert!(
                planes[k].signed_distance(*b).abs() < 1e-9,
                "stays in its plane"
            );
        }
    }
}
