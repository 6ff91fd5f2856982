//! Interpolating orientations along a line.
//!
//! The stations tied to a trace give its orientation (a unit way-up normal) at a few
//! arc-length positions, the *controls*. [`interpolate_along`] fills in the orientation
//! at any position along the trace.
//!
//! The method and its guarantees are documented on [`Interpolation`]: by default a
//! shape-preserving C1 interpolation on the unit sphere, whose normals never leave the
//! angle their two neighbouring controls span; the former global C2 spline of the
//! components, which overshoots with unevenly spaced stations, is kept as an option.
//!
//! # Before and beyond the controls
//!
//! Controls at the same position (within 1e-9 m) are averaged. Before interpolating, the
//! polarity of (numerically) vertical planes — whose sign cannot be told from the
//! normal's z — is taken from the nearest non-vertical neighbour, so that the
//! interpolation never rotates through a half turn because of an arbitrary sign.
//!
//! Beyond the first and last control the orientation is extrapolated by
//! [`Extrapolation`]: held at the end value (the default), or decayed towards the mean
//! orientation of all controls over a distance.

use std::f64::consts::{FRAC_PI_2, PI};

use glam::DVec3;

use super::{OrientError, Orientation};
use crate::curve::{C2Spline, EndCondition};

/// How far (degrees) an orientation given by [`Interpolation::Spherical`] can lie outside
/// the angle its two neighbouring controls span: rounding only, the construction is
/// exact in exact arithmetic (see [`Interpolation`]).
pub const SPHERICAL_TOLERANCE_DEG: f64 = 1e-12;

/// Departures from the spanned angle larger than this (degrees) are worth a warning:
/// the pipeline reports them (see [`departures`]).
pub const DEPARTURE_WARN_DEG: f64 = 3.0;

/// Consecutive controls closer than this (radians) to a half turn apart are opposite.
const OPPOSITE_RAD: f64 = 1e-6;

/// The knot sequence the interpolation runs over (`arc-length` or `uniform` in the
/// pipeline file and on the command line).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[non_exhaustive]
pub enum KnotSpacing {
    /// Knots at the stations' arc-length positions (the default): the spline's
    /// parameter is distance along the line.
    #[default]
    ArcLength,
    /// Uniform knots 0, 1, 2, ... one per station; positions between stations map
    /// linearly in arc length.
    Uniform,
}

/// How the normals are interpolated between controls (`spherical` or `c2` in the
/// pipeline file and on the command line).
///
/// # Spherical (the default): shape-preserving interpolation on the sphere
///
/// Between two consecutive controls with normals `a` and `b` (the angle between them
/// `θab`), the normal follows a **spherical cubic Bézier** built by de Casteljau's
/// construction with slerps (great-circle interpolation) in place of straight lines:
/// its control points are `a`, `exp_a(h/3 · Ta)`, `exp_b(-h/3 · Tb)`, `b`, where `h` is
/// the span's knot length and `Ta`, `Tb` are the tangents (rates of rotation) at the
/// controls. The tangent at an interior control is the three-point (parabolic)
/// estimate from the geodesics to its neighbours, weighted by the spans' lengths, as in
/// a Hermite spline; at the first and last control it is the chord rate of the end
/// span (the geodesic to the neighbour over the span's length), so the rotation does not
/// pause at the end stations — a zero end tangent would hold the end orientation over
/// part of the end span, a bias towards the end station that no data asks for.
///
/// Each tangent is then shortened, never turned, until both Bézier control points it
/// produces lie in the **lens** of their span: the points whose angles to `a` and to
/// `b` are both at most `θab`. From the spherical law of cosines, a step of length `r`
/// from `a` at an angle `φ` to the geodesic towards `b` stays in the lens if and only
/// if `r <= θab` and `tan(r/2) <= tan(θab) · cos φ`; a tangent pointing away from
/// either neighbour (a turning point) becomes zero. For `θab < 90°` the lens is the
/// intersection of two caps smaller than a hemisphere, so it is geodesically convex, and
/// every point of the de Casteljau construction — a slerp of two points of the lens —
/// stays in it. Spans with `θab >= 90°` get zero tangents at both ends and follow the
/// great-circle arc. Hence:
///
/// - **Bound**: between consecutive controls `a`, `b`, every interpolated normal `n`
///   has `angle(n, a) <= θab + tol` and `angle(n, b) <= θab + tol`, with
///   `tol =` [`SPHERICAL_TOLERANCE_DEG`] (rounding only: the bound is exact in exact
///   arithmetic). No normal lies farther from either control than the two controls lie
///   from each other; in particular `n · a > 0` and `n · b > 0` whenever `a · b > 0`,
///   so polarity reverses only where a control does. (The bound is on the angles
///   between normals, not on dip alone: even the great-circle arc between two planes
///   of the same dip passes through gentler dips.)
/// - **Exact** at every control (to 1e-12) and **unit** everywhere (to 1e-12).
/// - **C1** in the knot parameter (arc length by default) between the first and the
///   last control, across every interior control: the Bézier's derivative at its ends
///   is `Ta` and `Tb`. At a turning point, or next to a span of 90° or more, the tangent
///   is zero (the rotation pauses), so the curve is C1 but not always G1 there. Into the
///   extrapolated ends the normal is continuous but its rate is not (it stops at the
///   end station, or starts the decay from rest). With [`KnotSpacing::Uniform`] it is
///   C1 in the station rank, not in metres.
///
/// Evaluation costs three fixed arcs and three slerps per position, O(n + m) for n
/// sorted positions and m controls (a span cursor; unsorted positions cost a binary
/// search each).
///
/// # Why not a C2 spline of the components (`C2`)
///
/// The former method, kept as an option bit for bit, interpolates the three components
/// of the normals with a global C2 cubic spline (natural ends) and renormalises. A C2
/// spline must match second derivatives at every control, so a short span next to a
/// long one forces a large curvature that the long span carries far out: with controls
/// at 0, 300 and 10 000 m (dips 30 toward 000, 12 toward 060, 30 toward 000) the normals
/// in the long span reach a dip of 57° toward 151, which no station says, and real data
/// reach near-vertical dips and reversed polarity. [`departures`] finds such places; the
/// pipeline warns where they exceed [`DEPARTURE_WARN_DEG`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[non_exhaustive]
pub enum Interpolation {
    /// Shape-preserving C1 interpolation on the unit sphere (the default): between two
    /// controls the normal stays within the angle they span (see above).
    #[default]
    Spherical,
    /// A global C2 cubic spline of the normals' components, renormalised (the former
    /// method). It overshoots with unevenly spaced controls.
    C2,
}

/// What the orientation does beyond the first and last control (`hold` or `decay` in
/// the pipeline file and on the command line).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[non_exhaustive]
pub enum Extrapolation {
    /// Hold the end control's orientation (the default).
    #[default]
    Hold,
    /// Rotate from the end control's normal along the great circle towards the mean
    /// orientation of all controls, reaching it at `AlongOptions::decay_distance`
    /// beyond the end and holding it past that. The fraction of the rotation at a
    /// distance `d` is the smoothstep `3u² - 2u³` of `u = d / decay_distance`, so the
    /// rotation starts and ends without a kink and is exactly halfway at half the
    /// distance. The mean is the normalised sum of the control normals (one per
    /// position, polarities as given after the vertical-plane alignment); if that sum
    /// is (numerically) zero, or the mean is opposite an end's normal, that end is held.
    Decay,
}

/// Options of [`interpolate_along`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub struct AlongOptions {
    /// The knot sequence.
    pub knots: KnotSpacing,
    /// The interpolation between controls.
    pub interpolation: Interpolation,
    /// The extrapolation beyond the end controls.
    pub extrapolation: Extrapolation,
    /// For [`Extrapolation::Decay`]: the distance beyond an end control, in metres, at
    /// which the mean orientation is reached. It must be finite and positive when Decay
    /// is used; the default 0 means unset and is rejected then. Ignored by Hold.
    pub decay_distance: f64,
}

impl AlongOptions {
    /// Use this knot sequence.
    pub fn with_knots(mut self, knots: KnotSpacing) -> Self {
        self.knots = knots;
        self
    }

    /// Use this interpolation between controls.
    pub fn with_interpolation(mut self, interpolation: Interpolation) -> Self {
        self.interpolation = interpolation;
        self
    }

    /// Use this extrapolation beyond the end controls.
    pub fn with_extrapolation(mut self, extrapolation: Extrapolation) -> Self {
        self.extrapolation = extrapolation;
        self
    }

    /// Reach the mean orientation this far (metres) beyond the end controls, for
    /// [`Extrapolation::Decay`].
    pub fn with_decay_distance(mut self, metres: f64) -> Self {
        self.decay_distance = metres;
        self
    }
}

/// An orientation known at arc-length position `s` along a line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrientedSample {
    /// Arc length along the line, in metres.
    pub s: f64,
    /// The orientation there.
    pub orientation: Orientation,
}

/// Interpolate the `samples` at every position of `at` (arc lengths along the same
/// line, in any order) with the method, knots and extrapolation of `opts`. Samples at
/// the same position (within 1e-9 m) are averaged.
///
/// Errors: no samples; a non-finite sample position or position; samples at the same
/// position with opposite orientations; consecutive controls with opposite orientations
/// (a polarity reversal no station marks; for [`Interpolation::C2`] only when a
/// position falls where the spline passes through zero); [`Extrapolation::Decay`] with
/// a decay distance that is not finite and positive.
///
/// ```
/// use georibbon::orient::{interpolate_along, AlongOptions, Orientation, OrientedSample};
/// let a = Orientation::from_dip_direction_deg(20.0, 90.0)?;
/// let b = Orientation::from_dip_direction_deg(40.0, 90.0)?;
/// let samples = [OrientedSample { s: 0.0, orientation: a }, OrientedSample { s: 100.0, orientation: b }];
/// let got = interpolate_along(&[0.0, 50.0, 100.0, 200.0], &samples, &AlongOptions::default())?;
/// // Two controls: the normal rotates along the great circle between them, so halfway
/// // it is exactly the halfway dip (the dip direction is shared).
/// assert!((got[1].dip_deg() - 30.0).abs() < 1e-9);
/// assert!((got[1].dip_direction_deg() - 90.0).abs() < 1e-9);
/// assert!((got[3].dip_deg() - 40.0).abs() < 1e-12); // held constant past the last station
/// # Ok::<_, georibbon::Error>(())
/// ```
pub fn interpolate_along(
    at: &[f64],
    samples: &[OrientedSample],
    opts: &AlongOptions,
) -> Result<Vec<Orientation>, OrientError> {
    if samples.is_empty() {
        return Err(OrientError::Interpolation(
            "no orientation samples to interpolate".into(),
        ));
    }
    if let Some(bad) = samples.iter().find(|s| !s.s.is_finite()) {
        return Err(OrientError::Interpolation(format!(
            "sample position {} is not finite",
            bad.s
        )));
    }
    if let Some(bad) = at.iter().find(|s| !s.is_finite()) {
        return Err(OrientError::Interpolation(format!(
            "position {bad} is not finite"
        )));
    }
    if opts.extrapolation == Extrapolation::Decay
        && !(opts.decay_distance.is_finite() && opts.decay_distance > 0.0)
    {
        return Err(OrientError::Interpolation(format!(
            "decay distance {} m must be finite and greater than 0 for the decay \
             extrapolation",
            opts.decay_distance
        )));
    }
    let merged = merge_samples(samples)?;
    let normals = resolve_vertical_polarity(&merged);
    let knots_s: Vec<f64> = merged.iter().map(|m| m.0).collect();
    if merged.len() == 1 {
        let o = Orientation::from_normal(normals[0])?;
        return Ok(vec![o; at.len()]);
    }
    let ends = Ends::new(&knots_s, &normals, opts);
    match opts.interpolation {
        Interpolation::C2 => c2_along(at, &knots_s, &normals, opts.knots, &ends),
        Interpolation::Spherical => spherical_along(at, &knots_s, &normals, opts.knots, &ends),
    }
}

/// The extrapolation beyond the first and last control.
struct Ends {
    s0: f64,
    s1: f64,
    first: DVec3,
    last: DVec3,
    /// The decay distance, metres (unused when both ends are held).
    decay_distance: f64,
    /// The orientation the first control decays to before it (`None`: held).
    first_target: Option<DVec3>,
    /// The orientation the last control decays to after it (`None`: held).
    last_target: Option<DVec3>,
}

impl Ends {
    fn new(knots_s: &[f64], normals: &[DVec3], opts: &AlongOptions) -> Self {
        let (first, last) = (normals[0], normals[normals.len() - 1]);
        let mean = match opts.extrapolation {
            Extrapolation::Hold => None,
            Extrapolation::Decay => {
                let sum: DVec3 = normals.iter().copied().sum();
                (sum.length() >= 1e-9).then(|| sum.normalize())
            }
        };
        // No great circle leads to the mean from an end opposite it: hold that end.
        let target = |end: DVec3| mean.filter(|&m| angle(end, m) < PI - OPPOSITE_RAD);
        Self {
            s0: knots_s[0],
            s1: knots_s[knots_s.len() - 1],
            first,
            last,
            decay_distance: opts.decay_distance,
            first_target: target(first),
            last_target: target(last),
        }
    }

    /// The normal at `s`, which must be at or before the first control.
    fn before(&self, s: f64) -> DVec3 {
        match self.first_target {
            Some(m) => decayed(self.first, m, (self.s0 - s) / self.decay_distance),
            None => self.first,
        }
    }

    /// The normal at `s`, which must be at or after the last control.
    fn after(&self, s: f64) -> DVec3 {
        match self.last_target {
            Some(m) => decayed(self.last, m, (s - self.s1) / self.decay_distance),
            None => self.last,
        }
    }

    /// The extrapolated normal at `s` when it lies at or beyond an end control; `None`
    /// strictly between the first and last control, where the interpolation applies.
    fn outside(&self, s: f64) -> Option<DVec3> {
        if s <= self.s0 {
            Some(self.before(s))
        } else if s >= self.s1 {
            Some(self.after(s))
        } else {
            None
        }
    }
}

/// From `end` towards `mean`, a fraction `u` (0 at the end, 1 and beyond at the mean) of
/// the decay distance along: smoothstep on the great circle.
fn decayed(end: DVec3, mean: DVec3, u: f64) -> DVec3 {
    if u <= 0.0 {
        end
    } else if u >= 1.0 {
        mean
    } else {
        slerp(end, mean, u * u * (3.0 - 2.0 * u))
    }
}

/// The former method: a C2 spline of the components, renormalised.
fn c2_along(
    at: &[f64],
    knots_s: &[f64],
    normals: &[DVec3],
    knot_spacing: KnotSpacing,
    ends: &Ends,
) -> Result<Vec<Orientation>, OrientError> {
    let param = |s: f64| -> f64 {
        match knot_spacing {
            KnotSpacing::ArcLength => s,
            KnotSpacing::Uniform => {
                // Piecewise-linear map from arc length to station rank.
                let j = knots_s
                    .partition_point(|&k| k <= s)
                    .clamp(1, knots_s.len() - 1);
                let (a, b) = (knots_s[j - 1], knots_s[j]);
                (j - 1) as f64 + (s - a) / (b - a)
            }
        }
    };
    let knots: Vec<f64> = match knot_spacing {
        KnotSpacing::ArcLength => knots_s.to_vec(),
        KnotSpacing::Uniform => (0..knots_s.len()).map(|i| i as f64).collect(),
    };
    let spline = C2Spline::interpolate(&knots, normals, EndCondition::Natural)?;
    let mut out = Vec::with_capacity(at.len());
    for &s in at {
        let v = ends.outside(s).unwrap_or_else(|| spline.eval(param(s)));
        if v.length() < 1e-6 {
            return Err(OrientError::Interpolation(format!(
                "the orientations on either side of s = {s:.3} m are opposite (a polarity \
                 reversal between neighbouring stations); mark overturned stations or remove \
                 the contradiction"
            )));
        }
        out.push(Orientation::from_normal(v)?);
    }
    Ok(out)
}

/// The shape-preserving spherical interpolation (see the module docs).
fn spherical_along(
    at: &[f64],
    knots_s: &[f64],
    normals: &[DVec3],
    knot_spacing: KnotSpacing,
    ends: &Ends,
) -> Result<Vec<Orientation>, OrientError> {
    for (w, n) in knots_s.windows(2).zip(normals.windows(2)) {
        if angle(n[0], n[1]) > PI - OPPOSITE_RAD {
            return Err(OrientError::Interpolation(format!(
                "the orientations at s = {:.3} m and s = {:.3} m are opposite (a polarity \
                 reversal between neighbouring stations); mark overturned stations or remove \
                 the contradiction",
                w[0], w[1]
            )));
        }
    }
    let knots: Vec<f64> = match knot_spacing {
        KnotSpacing::ArcLength => knots_s.to_vec(),
        KnotSpacing::Uniform => (0..knots_s.len()).map(|i| i as f64).collect(),
    };
    let tangents = limited_tangents(&knots, normals);
    let spans: Vec<SphericalBezier> = (0..normals.len() - 1)
        .map(|i| {
            let h3 = (knots[i + 1] - knots[i]) / 3.0;
            SphericalBezier::new([
                normals[i],
                exp_map(normals[i], tangents[i] * h3),
                exp_map(normals[i + 1], tangents[i + 1] * -h3),
                normals[i + 1],
            ])
        })
        .collect();
    let last = knots_s.len() - 1;
    // Span cursor: sorted positions advance it by at most a step; others search.
    let mut j = 0usize;
    let mut out = Vec::with_capacity(at.len());
    for &s in at {
        let v = if let Some(v) = ends.outside(s) {
            v
        } else {
            // knots_s[j] <= s < knots_s[j + 1] with 0 <= j < last.
            if !(knots_s[j] <= s && s < knots_s[j + 1]) {
                if j + 2 <= last && knots_s[j + 1] <= s && s < knots_s[j + 2] {
                    j += 1;
                } else {
                    j = (knots_s.partition_point(|&k| k <= s) - 1).min(last - 1);
                }
            }
            let t = (s - knots_s[j]) / (knots_s[j + 1] - knots_s[j]);
            if t <= 0.0 {
                normals[j]
            } else {
                spans[j].eval(t)
            }
        };
        out.push(Orientation::from_normal(v)?);
    }
    Ok(out)
}

/// A spherical cubic Bézier: de Casteljau's construction with slerps. The first level
/// joins fixed pairs of control points, so its three arcs are set up once.
struct SphericalBezier {
    arcs: [Arc; 3],
}

impl SphericalBezier {
    fn new(p: [DVec3; 4]) -> Self {
        Self {
            arcs: [
                Arc::new(p[0], p[1]),
                Arc::new(p[1], p[2]),
                Arc::new(p[2], p[3]),
            ],
        }
    }

    /// The point at `t` in [0, 1].
    fn eval(&self, t: f64) -> DVec3 {
        let q = self.arcs.each_ref().map(|a| a.eval(t));
        let r = [slerp(q[0], q[1], t), slerp(q[1], q[2], t)];
        slerp(r[0], r[1], t)
    }
}

/// The great-circle arc from unit `p` through the angle `theta` in the direction `u`
/// (a unit tangent at `p`, zero for a null arc).
struct Arc {
    p: DVec3,
    u: DVec3,
    theta: f64,
}

impl Arc {
    fn new(p: DVec3, q: DVec3) -> Self {
        let v = log_map(p, q);
        let theta = v.length();
        let u = if theta > 0.0 { v / theta } else { DVec3::ZERO };
        Self { p, u, theta }
    }

    /// The point a fraction `t` along: `slerp(p, q, t)`.
    fn eval(&self, t: f64) -> DVec3 {
        if t == 0.0 || self.theta == 0.0 {
            return self.p;
        }
        let (s, c) = (t * self.theta).sin_cos();
        (self.p * c + self.u * s).normalize()
    }
}

/// The tangent (rate of rotation per knot unit, in the tangent plane) at each control:
/// the end span's chord rate at the ends, the three-point estimate inside, shortened so
/// that both Bézier control points it makes stay in the lens of their span.
fn limited_tangents(knots: &[f64], normals: &[DVec3]) -> Vec<DVec3> {
    let m = normals.len();
    let mut out = vec![DVec3::ZERO; m];
    for i in 1..m.saturating_sub(1) {
        let (hl, hr) = (knots[i] - knots[i - 1], knots[i + 1] - knots[i]);
        let to_prev = log_map(normals[i], normals[i - 1]);
        let to_next = log_map(normals[i], normals[i + 1]);
        // The derivative at i of the parabola (per component, in the tangent plane)
        // through the three geodesic offsets.
        let g = (to_next * (hl / hr) - to_prev * (hr / hl)) / (hl + hr);
        let k = step_limit(to_next, g * (hr / 3.0)).min(step_limit(to_prev, g * (-hl / 3.0)));
        out[i] = g * k;
    }
    if m >= 2 {
        let h = knots[1] - knots[0];
        let d = log_map(normals[0], normals[1]);
        out[0] = d / h * step_limit(d, d / 3.0);
        let h = knots[m - 1] - knots[m - 2];
        let d = log_map(normals[m - 1], normals[m - 2]);
        out[m - 1] = -d / h * step_limit(d, d / 3.0);
    }
    out
}

/// The largest factor in [0, 1] by which the step `v` from a control `a` (in its tangent
/// plane) can be scaled so that `exp_a(k v)` stays in the lens of `a` and its neighbour
/// `b`, where `d = log_a(b)`. Zero when the span is 90° or more (or zero), or `v` does
/// not point towards `b`.
fn step_limit(d: DVec3, v: DVec3) -> f64 {
    let r = v.length();
    if r == 0.0 {
        return 1.0;
    }
    let theta = d.length();
    if !(theta > 1e-15 && theta < FRAC_PI_2) {
        return 0.0;
    }
    let cos_phi = v.dot(d) / (r * theta);
    if cos_phi.is_nan() || cos_phi <= 0.0 {
        return 0.0;
    }
    // Law of cosines: angle(exp_a(v), b) <= θ iff tan(r/2) <= tan θ cos φ.
    let r_max = theta.min(2.0 * (theta.tan() * cos_phi).atan());
    (r_max / r).min(1.0)
}

/// The angle between two unit vectors, radians in [0, π] (accurate near 0 and π).
fn angle(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

/// The logarithm map at unit `p`: the tangent vector at `p` along the geodesic to unit
/// `q`, as long as the angle between them (zero when `q` is `p` or `-p`).
fn log_map(p: DVec3, q: DVec3) -> DVec3 {
    let w = q - p * p.dot(q);
    let len = w.length();
    if len < 1e-300 {
        return DVec3::ZERO;
    }
    w * (angle(p, q) / len)
}

/// The exponential map at unit `p`: walk along the great circle in direction `v` (a
/// tangent vector at `p`) for the angle `|v|`.
fn exp_map(p: DVec3, v: DVec3) -> DVec3 {
    let r = v.length();
    if r == 0.0 {
        return p;
    }
    let (sr, cr) = r.sin_cos();
    (p * cr + v * (sr / r)).normalize()
}

/// Great-circle interpolation from unit `p` (at 0) to unit `q` (at 1), not opposite.
fn slerp(p: DVec3, q: DVec3, t: f64) -> DVec3 {
    if t == 0.0 {
        return p;
    }
    exp_map(p, log_map(p, q) * t)
}

/// For each position of `at`, the distance in metres to the nearest of `controls`
/// (positions in any order; NaN controls are ignored): `|s - nearest control|`,
/// `f64::INFINITY` when there are no controls, NaN for a NaN position. O((n + m) log m)
/// for n positions and m controls.
///
/// ```
/// use georibbon::orient::control_distances;
/// let d = control_distances(&[0.0, 4.0, 12.0], &[10.0, 3.0]);
/// assert_eq!(d, vec![3.0, 1.0, 2.0]);
/// assert!(control_distances(&[1.0], &[])[0].is_infinite());
/// ```
pub fn control_distances(at: &[f64], controls: &[f64]) -> Vec<f64> {
    let mut c: Vec<f64> = controls.iter().copied().filter(|x| !x.is_nan()).collect();
    c.sort_by(f64::total_cmp);
    at.iter()
        .map(|&s| {
            if s.is_nan() {
                return f64::NAN;
            }
            let j = c.partition_point(|&k| k < s);
            let mut d = f64::INFINITY;
            if let Some(&above) = c.get(j) {
                d = if above == s { 0.0 } else { above - s };
            }
            if j > 0 {
                d = d.min(s - c[j - 1]);
            }
            d
        })
        .collect()
}

/// A span between two consecutive controls where an interpolated orientation lies
/// outside the angle the two controls span (see [`departures`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Departure {
    /// The position of the worst departure in the span, metres along the line.
    pub s: f64,
    /// How far the orientation there lies outside the spanned angle, degrees:
    /// `max(angle(n, a), angle(n, b)) - angle(a, b)`, with polarity (angles in [0, 180]).
    pub excess_deg: f64,
    /// The position of the control before, metres.
    pub before: f64,
    /// The position of the control after, metres.
    pub after: f64,
}

/// Where the orientations `got` (at the positions `at`, paired in order) leave the
/// angle spanned by the two consecutive controls around them by more than
/// `tolerance_deg`: one [`Departure`] per span, at its worst position, in position order.
///
/// The controls are made from `samples` as [`interpolate_along`] makes them (averaged at
/// the same position, vertical planes aligned); samples with a non-finite position, and
/// positions with opposite samples, are skipped. Only positions strictly between two
/// controls count. A polarity reversal shows as an excess near 180°.
pub fn departures(
    at: &[f64],
    samples: &[OrientedSample],
    got: &[Orientation],
    tolerance_deg: f64,
) -> Vec<Departure> {
    let finite: Vec<OrientedSample> = samples
        .iter()
        .copied()
        .filter(|s| s.s.is_finite())
        .collect();
    let merged: Vec<(f64, DVec3)> = merge_sums(&finite)
        .into_iter()
        .filter(|m| m.1.length() >= 1e-9)
        .map(|(s, sum)| (s, sum.normalize()))
        .collect();
    if merged.len() < 2 {
        return Vec::new();
    }
    let normals = resolve_vertical_polarity(&merged);
    let knots: Vec<f64> = merged.iter().map(|m| m.0).collect();
    let mut worst: Vec<Option<Departure>> = vec![None; knots.len() - 1];
    for (&s, o) in at.iter().zip(got) {
        let j = knots.partition_point(|&k| k <= s);
        if j == 0 || j >= knots.len() || s <= knots[j - 1] {
            continue;
        }
        let (a, b) = (normals[j - 1], normals[j]);
        let n = o.normal();
        let excess = (angle(n, a).max(angle(n, b)) - angle(a, b)).to_degrees();
        if excess > tolerance_deg && worst[j - 1].is_none_or(|w| excess > w.excess_deg) {
            worst[j - 1] = Some(Departure {
                s,
                excess_deg: excess,
                before: knots[j - 1],
                after: knots[j],
            });
        }
    }
    worst.into_iter().flatten().collect()
}

/// Sort by position and sum the normals of samples closer than 1e-9 m.
fn merge_sums(samples: &[OrientedSample]) -> Vec<(f64, DVec3)> {
    let mut sorted: Vec<OrientedSample> = samples.to_vec();
    sorted.sort_by(|a, b| a.s.total_cmp(&b.s));
    let mut out: Vec<(f64, DVec3)> = Vec::new();
    for smp in sorted {
        match out.last_mut() {
            Some(last) if (smp.s - last.0).abs() <= 1e-9 => last.1 += smp.orientation.normal(),
            _ => out.push((smp.s, smp.orientation.normal())),
        }
    }
    out
}

/// Sort by position and average samples closer than 1e-9 m.
fn merge_samples(samples: &[OrientedSample]) -> Result<Vec<(f64, DVec3)>, OrientError> {
    merge_sums(samples)
        .into_iter()
        .map(|(s, sum)| {
            if sum.length() < 1e-9 {
                Err(OrientError::Interpolation(format!(
                    "stations at the same position s = {s:.3} m have opposite orientations"
                )))
            } else {
                Ok((s, sum.normalize()))
            }
        })
        .collect()
}

/// Give vertical planes the polarity of their nearest non-vertical neighbour (in
/// position order); if every plane is vertical, propagate from the first.
fn resolve_vertical_polarity(merged: &[(f64, DVec3)]) -> Vec<DVec3> {
    let vertical = |n: DVec3| {
        let o = Orientation::from_normal(n);
        o.map(|o| o.is_vertical()).unwrap_or(false)
    };
    let mut normals: Vec<DVec3> = merged.iter().map(|m| m.1).collect();
    let anchors: Vec<usize> = (0..normals.len())
        .filter(|&i| !vertical(normals[i]))
        .collect();
    if anchors.is_empty() {
        for i in 1..normals.len() {
            if normals[i].dot(normals[i - 1]) < 0.0 {
                normals[i] = -normals[i];
            }
        }
        return normals;
    }
    for i in 0..normals.len() {
        if !vertical(normals[i]) {
            continue;
        }
        let nearest = anchors
            .iter()
            .copied()
            .min_by(|&a, &b| {
                (merged[a].0 - merged[i].0)
                    .abs()
                    .total_cmp(&(merged[b].0 - merged[i].0).abs())
            })
            .unwrap_or(i);
        if normals[i].dot(normals[nearest]) < 0.0 {
            normals[i] = -normals[i];
        }
    }
    normals
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demo::SplitMix64;

    const METHODS: [Interpolation; 2] = [Interpolation::Spherical, Interpolation::C2];

    fn smp(s: f64, dip: f64, dd: f64) -> OrientedSample {
        OrientedSample {
            s,
            orientation: Orientation::from_dip_direction_deg(dip, dd).unwrap(),
        }
    }

    #[test]
    fn interpolate_along_reproduces_samples_and_is_unit() {
        let samples = [
            smp(0.0, 10.0, 80.0),
            smp(120.0, 35.0, 100.0),
            smp(300.0, 60.0, 95.0),
        ];
        let at: Vec<f64> = (0..=40).map(|i| i as f64 * 10.0 - 50.0).collect();
        for method in METHODS {
            for knots in [KnotSpacing::ArcLength, KnotSpacing::Uniform] {
                let opts = AlongOptions::default()
                    .with_knots(knots)
                    .with_interpolation(method);
                let got = interpolate_along(&at, &samples, &opts).unwrap();
                for (s, o) in at.iter().zip(&got) {
                    assert!((o.normal().length() - 1.0).abs() < 1e-12);
                    for sm in &samples {
                        if (s - sm.s).abs() < 1e-12 {
                            let d = (o.normal() - sm.orientation.normal()).length();
                            assert!(d < 1e-12, "{method:?} {knots:?} at s={s}: off by {d}");
                        }
                    }
                }
                // Held constant outside.
                assert_eq!(got[0], samples[0].orientation);
                assert_eq!(got[got.len() - 1], samples[2].orientation);
            }
        }
    }

    #[test]
    fn interpolate_along_vertical_station_takes_neighbour_polarity() {
        // A vertical plane written with dip direction 270 between two stations dipping
        // east: its normal (-1, 0, 0) is flipped to (1, 0, 0), so the interpolation
        // rotates smoothly instead of through a half turn (or zero).
        let samples = [
            smp(0.0, 80.0, 90.0),
            smp(100.0, 90.0, 270.0),
            smp(200.0, 80.0, 90.0),
        ];
        let at: Vec<f64> = (0..=20).map(|i| i as f64 * 10.0).collect();
        for method in METHODS {
            let opts = AlongOptions::default().with_interpolation(method);
            let got = interpolate_along(&at, &samples, &opts).unwrap();
            for w in got.windows(2) {
                assert!(w[0].normal().dot(w[1].normal()) > 0.99, "{method:?}: {w:?}");
            }
            assert!((got[10].normal() - DVec3::X).length() < 1e-12, "{method:?}");
        }
    }

    #[test]
    fn interpolate_along_opposite_neighbours_is_an_error() {
        let up = smp(0.0, 0.0, 0.0);
        let down = OrientedSample {
            s: 10.0,
            orientation: up.orientation.reversed(),
        };
        for method in METHODS {
            let opts = AlongOptions::default().with_interpolation(method);
            let e = interpolate_along(&[5.0], &[up, down], &opts).unwrap_err();
            assert!(e.to_string().contains("opposite"), "{method:?}: {e}");
            assert!(interpolate_along(&[5.0], &[], &opts).is_err());
        }
    }

    #[test]
    fn interpolate_along_averages_samples_at_the_same_position() {
        let (a, b) = (smp(50.0, 10.0, 0.0), smp(50.0 + 1e-10, 30.0, 0.0));
        let want = (a.orientation.normal() + b.orientation.normal()).normalize();
        for method in METHODS {
            let opts = AlongOptions::default().with_interpolation(method);
            let got = interpolate_along(&[0.0, 50.0, 90.0], &[a, b], &opts).unwrap();
            for o in &got {
                assert!((o.normal() - want).length() < 1e-15, "{method:?}: {got:?}");
            }
            assert!(
                (got[1].dip_deg() - 20.0).abs() < 1e-12,
                "{method:?}: {got:?}"
            );
        }
    }

    #[test]
    fn step_limit_is_the_lens_boundary() {
        // The scaled step lands in the lens of a and b, and is as long as it can be:
        // 1e-9 further along the same direction leaves the lens (or 1 = unscaled).
        let mut rng = SplitMix64::new(11);
        let a = DVec3::Z;
        for case in 0..20_000 {
            let theta = rng.range(1e-6, FRAC_PI_2 - 1e-6);
            let b = DVec3::new(theta.sin(), 0.0, theta.cos());
            let d = log_map(a, b);
            let phi = rng.range(-PI, PI);
            let r = rng.range(0.0, 2.5 * theta);
            let v = DVec3::new(phi.cos(), phi.sin(), 0.0) * r;
            let k = step_limit(d, v);
            let ctx = format!("case {case}: theta {theta} phi {phi} r {r} -> k {k}");
            assert!((0.0..=1.0).contains(&k), "{ctx}");
            let p = exp_map(a, v * k);
            assert!(
                angle(p, a) <= theta + 1e-15,
                "{ctx}: {} from a",
                angle(p, a)
            );
            assert!(
                angle(p, b) <= theta + 1e-14,
                "{ctx}: {} from b",
                angle(p, b)
            );
            if k < 1.0 && k > 0.0 {
                let q = exp_map(a, v * (k * (1.0 + 1e-6)));
                let out = angle(q, a).max(angle(q, b)) - theta;
                assert!(out > 0.0, "{ctx}: not tight ({out:e})");
            }
            if phi.cos() <= 0.0 {
                assert_eq!(k, 0.0, "{ctx}: points away from b");
            }
        }
        // Spans of a quarter turn or more, and zero spans, take no step.
        let wide = log_map(DVec3::Z, DVec3::X);
        assert_eq!(step_limit(wide, wide * 0.1), 0.0);
        assert_eq!(step_limit(DVec3::ZERO, DVec3::X), 0.0);
        assert_eq!(step_limit(wide, DVec3::ZERO), 1.0);
    }

    #[test]
    fn spherical_uniform_rotation_keeps_its_rate() {
        // Controls 10 degrees apart on one great circle, 100 m apart: every tangent
        // (the ends' chord rates too) is the rate 10 degrees per 100 m along the circle,
        // so the interpolation is the uniform rotation itself between the end controls.
        let samples: Vec<OrientedSample> = (0..5)
            .map(|i| smp(100.0 * i as f64, 10.0 + 10.0 * i as f64, 120.0))
            .collect();
        let rate = 10f64.to_radians() / 100.0;
        let knots: Vec<f64> = samples.iter().map(|s| s.s).collect();
        let normals: Vec<DVec3> = samples.iter().map(|s| s.orientation.normal()).collect();
        let tangents = limited_tangents(&knots, &normals);
        let delta = 1e-4;
        for i in 0..5 {
            // Along the circle, towards the higher dips, at the rate.
            let along = if i < 4 {
                log_map(normals[i], normals[i + 1]).normalize() * rate
            } else {
                -log_map(normals[i], normals[i - 1]).normalize() * rate
            };
            let t = tangents[i];
            assert!(
                (t - along).length() < 1e-12 * rate,
                "at {i}: {t:?} vs {along:?}"
            );
            if i == 0 || i == 4 {
                continue;
            }
            // And the curve moves at that rate (a central difference across a control
            // of a uniform rotation errs only by rounding).
            let s = knots[i];
            let got =
                interpolate_along(&[s - delta, s + delta], &samples, &AlongOptions::default())
                    .unwrap();
            let speed = angle(got[0].normal(), got[1].normal()) / (2.0 * delta);
            let err = (speed - rate).abs();
            assert!(
                err <= 1e-9 * rate,
                "at {s}: speed {speed} vs {rate} (off {err:e})"
            );
        }
        let at: Vec<f64> = (0..=400).map(|i| i as f64).collect();
        let got = interpolate_along(&at, &samples, &AlongOptions::default()).unwrap();
        for (s, o) in at.iter().zip(&got) {
            assert!(
                (o.dip_direction_deg() - 120.0).abs() < 1e-9,
                "at {s}: {o:?}"
            );
            let want = 10.0 + s / 10.0;
            assert!(
                (o.dip_deg() - want).abs() < 1e-9,
                "at {s}: dip {}",
                o.dip_deg()
            );
        }
    }

    #[test]
    fn spherical_turning_point_pauses_and_stays_in_the_span() {
        // Out and back: the middle control is a turning point, its tangent is zero.
        let samples = [
            smp(0.0, 30.0, 0.0),
            smp(300.0, 12.0, 60.0),
            smp(10_000.0, 30.0, 0.0),
        ];
        let b = samples[1].orientation.normal();
        let delta = 1e-3;
        let got = interpolate_along(
            &[300.0 - delta, 300.0 + delta],
            &samples,
            &AlongOptions::default(),
        )
        .unwrap();
        for o in &got {
            // Zero tangent: the offset is second order in delta.
            assert!(angle(o.normal(), b) < 1e-9, "{got:?}");
        }
    }
}
