//! Sampling curves: by count in parameter, by equal arc length, adaptively to a chordal
//! tolerance; arc length with a stated accuracy; the nearest point to a given point.

use glam::DVec3;

use super::RationalBezier;

use super::{CurveError, ParamCurve};

/// Default absolute accuracy (in coordinate units, e.g. metres) of arc lengths and
/// arc-length positions: 1e-9.
pub const DEFAULT_ACCURACY: f64 = 1e-9;

/// The deepest bisection [`sample_by_tolerance`] performs within one span.
pub const MAX_TOLERANCE_DEPTH: u32 = 18;

/// Arc length from the first vertex at every vertex of a 3D polyline, in its units
/// (`[0, 5, 17]` for the vertices `(0,0,0)`, `(3,4,0)`, `(3,4,12)`).
pub fn polyline_arc_lengths(points: &[DVec3]) -> Vec<f64> {
    let mut s = Vec::with_capacity(points.len());
    let mut acc = 0.0;
    for (i, p) in points.iter().enumerate() {
        if i > 0 {
            acc += (*p - points[i - 1]).length();
        }
        s.push(acc);
    }
    s
}

/// A point on a curve with its parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// The curve parameter.
    pub t: f64,
    /// The point `curve.eval(t)`.
    pub point: DVec3,
}

/// The nearest point on a curve to a query point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nearest {
    /// Parameter of the nearest point.
    pub t: f64,
    /// The nearest point.
    pub point: DVec3,
    /// Its distance to the query point.
    pub distance: f64,
}

fn check_count(count: usize) -> Result<(), CurveError> {
    if count < 2 {
        return Err(CurveError::InvalidOption {
            option: "sample count",
            value: count.to_string(),
            reason: "must be at least 2",
        });
    }
    Ok(())
}

fn check_positive(option: &'static str, v: f64) -> Result<(), CurveError> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(CurveError::InvalidOption {
            option,
            value: v.to_string(),
            reason: "must be finite and > 0",
        })
    }
}

/// `count` samples at equal parameter steps from the start to the end of the domain,
/// both included (for a closed curve the last sample repeats the first point).
///
/// # Errors
/// [`CurveError::InvalidOption`] when `count < 2`.
pub fn sample_by_count<C: ParamCurve + ?Sized>(
    curve: &C,
    count: usize,
) -> Result<Vec<Sample>, CurveError> {
    check_count(count)?;
    let (a, b) = curve.domain();
    let ts: Vec<f64> = (0..count)
        .map(|k| {
            if k + 1 == count {
                b
            } else {
                a + (b - a) * k as f64 / (count - 1) as f64
            }
        })
        .collect();
    let points = curve.eval_many(&ts);
    Ok(ts
        .into_iter()
        .zip(points)
        .map(|(t, point)| Sample { t, point })
        .collect())
}

// 8-point Gauss–Legendre nodes and weights on [-1, 1].
const GL_X: [f64; 4] = [
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
const GL_W: [f64; 4] = [
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

fn gl8<C: ParamCurve + ?Sized>(c: &C, a: f64, b: f64) -> f64 {
    let m = 0.5 * (a + b);
    let r = 0.5 * (b - a);
    let mut s = 0.0;
    for k in 0..4 {
        s += GL_W[k]
            * (c.derivative(m - r * GL_X[k], 1).length()
                + c.derivative(m + r * GL_X[k], 1).length());
    }
    s * r
}

/// Arc length on `[a, b]` within one span, adaptive: an interval is accepted when the
/// 8-point rule on it and the sum over its halves agree to `tol`.
fn adaptive<C: ParamCurve + ?Sized>(
    c: &C,
    a: f64,
    b: f64,
    whole: f64,
    tol: f64,
    depth: u32,
) -> f64 {
    let m = 0.5 * (a + b);
    let l = gl8(c, a, m);
    let r = gl8(c, m, b);
    // Accept when the estimates agree, and also when they are not finite (NaN/inf
    // speeds would otherwise subdivide to the depth limit everywhere).
    let diff = (l + r - whole).abs();
    if diff <= tol || !diff.is_finite() || depth >= 40 {
        return l + r;
    }
    adaptive(c, a, m, l, tol * 0.5, depth + 1) + adaptive(c, m, b, r, tol * 0.5, depth + 1)
}

fn length_between<C: ParamCurve + ?Sized>(c: &C, a: f64, b: f64, tol: f64) -> f64 {
    if b <= a {
        return 0.0;
    }
    adaptive(c, a, b, gl8(c, a, b), tol, 0)
}

/// Cumulative arc length at every breakpoint.
fn cumulative<C: ParamCurve + ?Sized>(c: &C, br: &[f64], accuracy: f64) -> Vec<f64> {
    let per = accuracy / (br.len() - 1) as f64;
    let mut s = vec![0.0];
    for w in br.windows(2) {
        let l = length_between(c, w[0], w[1], per);
        s.push(s[s.len() - 1] + l);
    }
    s
}

/// The arc length of the curve over its domain.
///
/// # Accuracy
/// Gauss–Legendre (8 points) per span between breakpoints (where the curve is smooth),
/// subdivided adaptively until two successive estimates agree to the span's share of
/// `accuracy`; for the polynomial and rational pieces here the result is within
/// `accuracy` (absolute, coordinate units) of the true length.
///
/// # Errors
/// [`CurveError::InvalidOption`] when `accuracy` is not finite and > 0.
pub fn arc_length<C: ParamCurve + ?Sized>(curve: &C, accuracy: f64) -> Result<f64, CurveError> {
    check_positive("arc-length accuracy", accuracy)?;
    let br = curve.breakpoints();
    Ok(*cumulative(curve, &br, accuracy).last().unwrap_or(&0.0))
}

/// The arc length of the curve between parameters `t0 <= t1` (both clamped to the
/// domain), with the accuracy of [`arc_length`].
///
/// # Errors
/// [`CurveError::InvalidOption`] when `accuracy` is not finite and > 0 or `t0 > t1`.
pub fn arc_length_between<C: ParamCurve + ?Sized>(
    curve: &C,
    t0: f64,
    t1: f64,
    accuracy: f64,
) -> Result<f64, CurveError> {
    check_positive("arc-length accuracy", accuracy)?;
    if t0.is_nan() || t1.is_nan() || t0 > t1 {
        return Err(CurveError::InvalidOption {
            option: "parameter interval",
            value: format!("[{t0}, {t1}]"),
            reason: "needs t0 <= t1",
        });
    }
    let br = curve.breakpoints();
    let (a, b) = (br[0], br[br.len() - 1]);
    let (t0, t1) = (t0.clamp(a, b), t1.clamp(a, b));
    let mut cuts: Vec<f64> = vec![t0];
    cuts.extend(br.iter().copied().filter(|&x| x > t0 && x < t1));
    cuts.push(t1);
    let per = accuracy / (cuts.len() - 1) as f64;
    Ok(cuts
        .windows(2)
        .map(|w| length_between(curve, w[0], w[1], per))
        .sum())
}

/// `count` samples at equal arc-length steps from start to end (both included). Each
/// sample's arc-length position is within `accuracy` of `k L / (count - 1)`.
///
/// # Errors
/// [`CurveError::InvalidOption`] when `count < 2` or `accuracy` is not finite and > 0.
pub fn sample_by_arc_length<C: ParamCurve + ?Sized>(
    curve: &C,
    count: usize,
    accuracy: f64,
) -> Result<Vec<Sample>, CurveError> {
    check_count(count)?;
    check_positive("arc-length accuracy", accuracy)?;
    let br = curve.breakpoints();
    let cum = cumulative(curve, &br, accuracy * 0.25);
    let total = cum[cum.len() - 1];
    let mut out = Vec::with_capacity(count);
    let mut span = 0;
    for k in 0..count {
        let target = total * k as f64 / (count - 1) as f64;
        let t = if k == 0 {
            br[0]
        } else if k + 1 == count {
            br[br.len() - 1]
        } else {
            while span + 2 < cum.len() && cum[span + 1] < target {
                span += 1;
            }
            invert(
                curve,
                br[span],
                br[span + 1],
                target - cum[span],
                accuracy * 0.25,
            )
        };
        out.push(Sample {
            t,
            point: curve.eval(t),
        });
    }
    Ok(out)
}

/// Parameter `t` in `[a, b]` with arc length `s` from `a` (Newton with bisection
/// safeguard).
fn invert<C: ParamCurve + ?Sized>(c: &C, a: f64, b: f64, s: f64, tol: f64) -> f64 {
    let (mut lo, mut hi) = (a, b);
    let total = length_between(c, a, b, tol);
    if !(total > 0.0 && total.is_finite()) {
        return a;
    }
    let mut t = a + (b - a) * (s / total).clamp(0.0, 1.0);
    for _ in 0..100 {
        let f = length_between(c, a, t, tol) - s;
        if f.abs() <= tol {
            return t;
        }
        if f > 0.0 {
            hi = t;
        } else {
            lo = t;
        }
        let speed = c.derivative(t, 1).length();
        let mut next = if speed > 0.0 {
            t - f / speed
        } else {
            0.5 * (lo + hi)
        };
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - t).abs() <= f64::EPSILON * t.abs().max(1.0) {
            return next;
        }
        t = next;
    }
    t
}

/// Adaptive samples such that the polyline through them deviates from the curve by at
/// most `tolerance` (chordal deviation). The breakpoints (the nodes of interpolating
/// splines) are always included.
///
/// The bound is guaranteed, not estimated: each piece is a (rational) Bézier curve with
/// positive weights, so it lies in the convex hull of its control points, and its
/// distance to the chord — a convex function — is at most the largest distance of a
/// control point to the chord. A piece is halved (de Casteljau) until that bound is
/// within `tolerance`. The bound is conservative where the control polygon is far from
/// the curve, so there may be a few more samples than strictly needed.
///
/// Each span is split at most [`MAX_TOLERANCE_DEPTH`] times in a row (at most 2^18
/// pieces per span), so a tolerance below what that resolution reaches (e.g. below the
/// rounding noise of the coordinates) is not met rather than looping for ever.
///
/// # Errors
/// [`CurveError::InvalidOption`] when `tolerance` is not finite and > 0.
pub fn sample_by_tolerance<C: ParamCurve + ?Sized>(
    curve: &C,
    tolerance: f64,
) -> Result<Vec<Sample>, CurveError> {
    check_positive("chordal tolerance", tolerance)?;
    fn dist_to_segment(p: DVec3, a: DVec3, b: DVec3) -> f64 {
        let ab = b - a;
        let l2 = ab.length_squared();
        let u = if l2 > 0.0 {
            ((p - a).dot(ab) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (p - (a + ab * u)).length()
    }
    #[allow(clippy::too_many_arguments)]
    fn rec<C: ParamCurve + ?Sized>(
        c: &C,
        piece: &RationalBezier,
        a: f64,
        b: f64,
        tol: f64,
        depth: u32,
        out: &mut Vec<Sample>,
    ) {
        let cp = piece.control_points();
        let (pa, pb) = (cp[0], cp[cp.len() - 1]);
        let bound = cp[1..cp.len() - 1]
            .iter()
            .map(|&p| dist_to_segment(p, pa, pb))
            .fold(0.0, f64::max);
        if bound > tol && depth < MAX_TOLERANCE_DEPTH {
            let m = 0.5 * (a + b);
            let (left, right) = piece.split(0.5);
            rec(c, &left, a, m, tol, depth + 1, out);
            rec(c, &right, m, b, tol, depth + 1, out);
        } else {
            out.push(Sample {
                t: b,
                point: c.eval(b),
            });
        }
    }
    let br = curve.breakpoints();
    let pieces = curve.bezier_segments();
    if pieces.len() + 1 != br.len() {
        return Err(CurveError::InvalidOption {
            option: "tolerance",
            value: format!("{tolerance}"),
            reason: "the curve's Bézier pieces do not match its breakpoints",
        });
    }
    let mut out = vec![Sample {
        t: br[0],
        point: curve.eval(br[0]),
    }];
    for (w, piece) in br.windows(2).zip(&pieces) {
        rec(curve, piece, w[0], w[1], tolerance, 0, &mut out);
    }
    Ok(out)
}

/// The point of the curve (on its domain) nearest to `p`: a scan of every span at 16
/// parameters, then Newton on `(C(t) - p)·C'(t) = 0` from the best candidates, with the
/// domain ends as candidates too. `t` is found to about 1e-12 of the span length.
pub fn nearest<C: ParamCurve + ?Sized>(curve: &C, p: DVec3) -> Nearest {
    let br = curve.breakpoints();
    let mut best = Nearest {
        t: br[0],
        point: curve.eval(br[0]),
        distance: (curve.eval(br[0]) - p).length(),
    };
    let consider = |t: f64, best: &mut Nearest| {
        let q = curve.eval(t);
        let d = (q - p).length();
        if d < best.distance {
            *best = Nearest {
                t,
                point: q,
                distance: d,
            };
        }
    };
    let last = br[br.len() - 1];
    consider(last, &mut best);
    const N: usize = 16;
    for w in br.windows(2) {
        let (a, b) = (w[0], w[1]);
        let ds: Vec<f64> = (0..=N)
            .map(|k| (curve.eval(a + (b - a) * k as f64 / N as f64) - p).length_squared())
            .collect();
        for k in 0..=N {
            let is_min = (k == 0 || ds[k] <= ds[k - 1]) && (k == N || ds[k] <= ds[k + 1]);
            if !is_min {
                continue;
            }
            let mut t = a + (b - a) * k as f64 / N as f64;
            let (mut lo, mut hi) = (
                a + (b - a) * k.saturating_sub(1) as f64 / N as f64,
                a + (b - a) * (k + 1).min(N) as f64 / N as f64,
            );
            for _ in 0..50 {
                let q = curve.eval(t) - p;
                let d1 = curve.derivative(t, 1);
                let d2 = curve.derivative(t, 2);
                let f = q.dot(d1);
                let fp = d1.length_squared() + q.dot(d2);
                if f > 0.0 {
                    hi = hi.min(t);
                } else {
                    lo = lo.max(t);
                }
                let mut next = if fp > 0.0 {
                    t - f / fp
                } else {
                    0.5 * (lo + hi)
                };
                if !(next >= lo && next <= hi) {
                    next = 0.5 * (lo + hi);
                }
                let done = (next - t).abs() <= 1e-13 * (b - a);
                t = next;
                if done {
                    break;
                }
            }
            consider(t, &mut best);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curve::{Bezier, RationalBezier};

    #[test]
    fn polyline_arc_lengths_closed_form() {
        let p = [
            DVec3::ZERO,
            DVec3::new(3.0, 4.0, 0.0),
            DVec3::new(3.0, 4.0, 12.0),
        ];
        assert_eq!(polyline_arc_lengths(&p), vec![0.0, 5.0, 17.0]);
        assert!(polyline_arc_lengths(&[]).is_empty());
    }

    fn parabola() -> Bezier {
        // y = x² on x in [0, 1]: control points (0,0), (1/2, 0), (1, 1).
        Bezier::new(vec![
            DVec3::ZERO,
            DVec3::new(0.5, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
        ])
        .unwrap()
    }

    #[test]
    fn arc_length_of_parabola_at_accuracies() {
        // ∫0^1 sqrt(1 + 4x²) dx = sqrt(5)/2 + asinh(2)/4.
        let want = 5f64.sqrt() / 2.0 + 2f64.asinh() / 4.0;
        for acc in [1e-3, 1e-6, 1e-9, 1e-12] {
            let got = arc_length(&parabola(), acc).unwrap();
            assert!(
                (got - want).abs() <= acc,
                "accuracy {acc:e}: got {got} want {want}"
            );
        }
        assert!(arc_length(&parabola(), 0.0).is_err());
    }

    #[test]
    fn arc_length_sampling_on_circle_is_equal_angle() {
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let c = RationalBezier::new(
            &[DVec3::X * 2.0, DVec3::new(2.0, 2.0, 0.0), DVec3::Y * 2.0],
            &[1.0, s, 1.0],
        )
        .unwrap();
        let len = arc_length(&c, 1e-12).unwrap();
        assert!(
            (len - std::f64::consts::PI).abs() < 1e-12,
            "quarter circle r=2: {len}"
        );
        let smp = sample_by_arc_length(&c, 9, 1e-10).unwrap();
        for (k, q) in smp.iter().enumerate() {
            let ang = q.point.y.atan2(q.point.x);
            let want = std::f64::consts::FRAC_PI_2 * k as f64 / 8.0;
            assert!(
                (ang - want).abs() * 2.0 < 1e-9,
                "sample {k}: angle {ang} want {want}"
            );
        }
    }

    #[test]
    fn tolerance_sampling_meets_tolerance() {
        let c = parabola();
        for tol in [1e-2, 1e-4, 1e-6] {
            let smp = sample_by_tolerance(&c, tol).unwrap();
            for w in smp.windows(2) {
                for k in 1..10 {
                    let t = w[0].t + (w[1].t - w[0].t) * k as f64 / 10.0;
                    let p = c.eval(t);
                    let (a, b) = (w[0].point, w[1].point);
                    let u = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
                    let d = (p - (a + (b - a) * u)).length();
                    assert!(d <= tol * 1.0001, "tol {tol:e}: deviation {d:e} at t={t}");
                }
            }
            // Curvature of y=x² is at most 2: a chord of length L deviates ~ κL²/8, so
            // about 1/sqrt(4 tol) pieces are needed; check it is not wildly oversampled.
            assert!(
                smp.len() as f64 <= 4.0 * (1.0 / (4.0 * tol)).sqrt() + 4.0,
                "tol {tol:e}: {} samples",
                smp.len()
            );
        }
    }

    #[test]
    fn nearest_matches_dense_scan() {
        let c = Bezier::new(vec![
            DVec3::ZERO,
            DVec3::new(1.0, 3.0, 0.0),
            DVec3::new(3.0, -2.0, 1.0),
            DVec3::new(4.0, 1.0, 0.0),
        ])
        .unwrap();
        for q in [
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(-1.0, -1.0, 0.0),
            DVec3::new(5.0, 1.0, 2.0),
            DVec3::new(1.5, 1.0, 0.3),
        ] {
            let n = nearest(&c, q);
            let scan = (0..=100_000)
                .map(|k| (c.eval(k as f64 / 100_000.0) - q).length())
                .fold(f64::INFINITY, f64::min);
            assert!(
                n.distance <= scan + 1e-12 && n.distance > scan - 1e-6,
                "{q}: {} vs scan {scan}",
                n.distance
            );
            assert!((n.point - c.eval(n.t)).length() < 1e-15);
        }
    }

    #[test]
    fn degenerate_curve_samples_without_hanging() {
        let c = Bezier::new(vec![DVec3::ONE; 4]).unwrap();
        assert_eq!(arc_length(&c, 1e-9).unwrap(), 0.0);
        let s = sample_by_arc_length(&c, 5, 1e-9).unwrap();
        assert!(
            s.iter().all(|q| q.point == DVec3::ONE && q.t.is_finite()),
            "{s:?}"
        );
        // A point-curve is within any tolerance of its one chord: the two ends suffice.
        assert_eq!(sample_by_tolerance(&c, 1e-3).unwrap().len(), 2);
        assert_eq!(nearest(&c, DVec3::ZERO).distance, 3f64.sqrt());
    }

    #[test]
    fn sample_by_count_is_eval_at_each_parameter_for_every_spline() {
        use crate::curve::{
            parameterize, test_nodes, C1Options, C1Spline, C2Spline, EndCondition, G2Spline,
            Parameterization, RationalC2Spline,
        };
        let p = test_nodes();
        let w = [1.0, 1.5, 0.8, 1.0, 1.2, 1.0];
        let nu = [0.0, 5.0, 0.0, 20.0, 1.0, 0.0];
        let ends = EndCondition::NotAKnot;
        let o = parameterize(&p, Parameterization::ChordLength, false).unwrap();
        let c = parameterize(&p, Parameterization::ChordLength, true).unwrap();
        let curves: Vec<(&str, Box<dyn ParamCurve>)> = vec![
            ("c2", Box::new(C2Spline::interpolate(&o, &p, ends).unwrap())),
            (
                "c2 closed",
                Box::new(C2Spline::interpolate_closed(&c, &p).unwrap()),
            ),
            (
                "c1",
                Box::new(C1Spline::interpolate(&o, &p, &C1Options::default()).unwrap()),
            ),
            (
                "c1 closed",
                Box::new(C1Spline::interpolate_closed(&c, &p, &C1Options::default()).unwrap()),
            ),
            (
                "g2",
                Box::new(G2Spline::interpolate(&o, &p, &nu, ends).unwrap()),
            ),
            (
                "rational c2",
                Box::new(RationalC2Spline::interpolate(&o, &p, &w, ends).unwrap()),
            ),
            (
                "rational c2 closed",
                Box::new(RationalC2Spline::interpolate_closed(&c, &p, &w).unwrap()),
            ),
        ];
        for (what, curve) in &curves {
            let s = sample_by_count(curve.as_ref(), 157).unwrap();
            assert_eq!(s.len(), 157, "{what}");
            for q in &s {
                let e = curve.eval(q.t);
                let same = (q.point - e).to_array().iter().all(|d| *d == 0.0);
                assert!(same, "{what} at t = {}: {:?} vs eval {e:?}", q.t, q.point);
            }
        }
    }

    #[test]
    fn sample_by_count_ends() {
        let s = sample_by_count(&parabola(), 5).unwrap();
        assert_eq!(s.len(), 5);
        assert_eq!(s[0].t, 0.0);
        assert_eq!(s[4].t, 1.0);
        assert_eq!(s[2].point, parabola().eval(0.5));
        assert!(sample_by_count(&parabola(), 1).is_err());
    }
}
