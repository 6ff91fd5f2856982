//! Interpolating a station's numeric field (a bed thickness, a metamorphic grade, an
//! assay) along a line, over arc length.
//!
//! The stations tied to a trace give the value at a few arc-length positions, the
//! *controls*. [`interpolate_scalar`] fills in the value at any position along the trace
//! with one of the [`ScalarInterpolation`] methods; by default a shape-preserving
//! monotone cubic (Fritsch–Carlson / PCHIP) that is exact at the controls and never
//! leaves the range of the two controls around a position. Beyond
//! [`ScalarOptions::reach`] metres from the nearest control a position has no value
//! (`None`), which the GOCAD writers turn into the no-data value.
//!
//! Lineations (plunge/trend, axial vectors) are interpolated on the unit sphere like the
//! normals, by [`interpolate_lineation`], which reuses [`super::interpolate_along`].

use glam::DVec3;

use super::{interpolate_along, AlongOptions, OrientError, Orientation, OrientedSample};

/// How a numeric station field is interpolated between controls along a line (`pchip`,
/// `linear` or `nearest` in the pipeline file and on the command line).
///
/// # Pchip (the default): monotone cubic Hermite, Fritsch–Carlson
///
/// On each span between controls `(s_k, y_k)` and `(s_{k+1}, y_{k+1})` (length `h_k`,
/// slope `δ_k = (y_{k+1} − y_k) / h_k`) the value is the cubic Hermite with end slopes
/// `d_k`, `d_{k+1}`: at an interior control `d_k = 0` where the neighbouring slopes
/// differ in sign or one is zero (a local extremum stays at the station), and else the
/// weighted harmonic mean `(w1 + w2) / (w1 / δ_{k−1} + w2 / δ_k)` with
/// `w1 = 2 h_k + h_{k−1}`, `w2 = h_k + 2 h_{k−1}` (Fritsch and Butland 1984, as in
/// SciPy's `PchipInterpolator`); at the ends the three-point estimate
/// `((2 h_0 + h_1) δ_0 − h_0 δ_1) / (h_0 + h_1)`, set to 0 if its sign differs from
/// `δ_0` and limited to `3 δ_0` where the data turn. Then `0 <= d / δ <= 3` at both
/// ends of every span, the condition of Fritsch and Carlson (1980) for a monotone
/// span. Hence:
///
/// - **Bound**: between two consecutive controls every value lies in
///   `[min(y_k, y_{k+1}), max(y_k, y_{k+1})]` (evaluated in Bernstein form, whose inner
///   coefficients `y_k + h d_k / 3` and `y_{k+1} − h d_{k+1} / 3` lie in that range, so
///   only rounding can step outside, by a few ulps).
/// - **Exact** at every control; **linear** data (all `δ` equal) are reproduced
///   exactly, in exact arithmetic, since every `d` is that slope.
/// - **C1** in arc length between the first and the last control.
///
/// # Linear and Nearest
///
/// `Linear` joins the controls by straight lines (C0, bounded, exact). `Nearest` takes
/// the value of the control nearest in arc length (the earlier one at a tie): steps,
/// for categories coded as numbers.
///
/// Beyond the first and last control every method holds the end value; combine with
/// [`ScalarOptions::reach`] to leave the far ends without a value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[non_exhaustive]
pub enum ScalarInterpolation {
    /// Monotone cubic (Fritsch–Carlson / PCHIP), the default: shape-preserving, exact at
    /// the controls, never outside the range of the two neighbouring controls.
    #[default]
    Pchip,
    /// Straight lines between the controls.
    Linear,
    /// The value of the nearest control (steps).
    Nearest,
}

impl ScalarInterpolation {
    /// The name used in the pipeline file and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ScalarInterpolation::Pchip => "pchip",
            ScalarInterpolation::Linear => "linear",
            ScalarInterpolation::Nearest => "nearest",
        }
    }
}

/// Options of [`interpolate_scalar`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub struct ScalarOptions {
    /// The interpolation between controls.
    pub interpolation: ScalarInterpolation,
    /// Positions farther than this (metres of arc length) from the nearest control have
    /// no value; `None` (the default): every position has one. Must be finite and >= 0.
    pub reach: Option<f64>,
}

impl ScalarOptions {
    /// Use this interpolation.
    pub fn with_interpolation(mut self, interpolation: ScalarInterpolation) -> Self {
        self.interpolation = interpolation;
        self
    }

    /// Leave positions farther than `metres` from every control without a value.
    pub fn with_reach(mut self, metres: f64) -> Self {
        self.reach = Some(metres);
        self
    }
}

/// A value known at arc-length position `s` along a line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScalarSample {
    /// Arc length along the line, metres.
    pub s: f64,
    /// The value there.
    pub value: f64,
}

/// Interpolate `samples` at every position of `at` (arc lengths along the same line, in
/// any order) with `opts`; `None` where a position lies beyond the reach. Samples at the
/// same position (within 1e-9 m) are averaged.
///
/// Errors ([`OrientError::Interpolation`]): no samples, a non-finite position or value,
/// a reach that is negative or not finite.
///
/// ```
/// use georibbon::orient::{interpolate_scalar, ScalarOptions, ScalarSample};
/// let samples = [
///     ScalarSample { s: 0.0, value: 10.0 },
///     ScalarSample { s: 100.0, value: 20.0 },
///     ScalarSample { s: 400.0, value: 50.0 },
/// ];
/// let opts = ScalarOptions::default().with_reach(150.0);
/// let got = interpolate_scalar(&[50.0, 250.0, 600.0], &samples, &opts)?;
/// // Linear data (slope 0.1 per metre) come out linear; 600 m is 200 m past the last
/// // station, beyond the reach.
/// assert!((got[0].unwrap() - 15.0).abs() < 1e-12);
/// assert!((got[1].unwrap() - 35.0).abs() < 1e-12);
/// assert_eq!(got[2], None);
/// # Ok::<_, georibbon::Error>(())
/// ```
pub fn interpolate_scalar(
    at: &[f64],
    samples: &[ScalarSample],
    opts: &ScalarOptions,
) -> Result<Vec<Option<f64>>, OrientError> {
    let bad = |m: String| OrientError::Interpolation(m);
    if samples.is_empty() {
        return Err(bad("no values to interpolate".into()));
    }
    if let Some(b) = samples
        .iter()
        .find(|s| !s.s.is_finite() || !s.value.is_finite())
    {
        return Err(bad(format!(
            "value {} at s = {} m is not a finite number at a finite position",
            b.value, b.s
        )));
    }
    if let Some(b) = at.iter().find(|s| !s.is_finite()) {
        return Err(bad(format!("position {b} is not finite")));
    }
    if let Some(r) = opts.reach {
        if !(r.is_finite() && r >= 0.0) {
            return Err(bad(format!(
                "reach {r} m must be a finite distance >= 0 metres"
            )));
        }
    }
    let (knots, values) = merge(samples);
    let slopes = match opts.interpolation {
        ScalarInterpolation::Pchip => pchip_slopes(&knots, &values),
        _ => Vec::new(),
    };
    let n = knots.len();
    let mut out = Vec::with_capacity(at.len());
    for &s in at {
        // The span [knots[j-1], knots[j]] holding s (clamped to the end spans).
        let j = knots.partition_point(|&k| k <= s);
        let nearest_distance = {
            let before = if j > 0 {
                s - knots[j - 1]
            } else {
                f64::INFINITY
            };
            let after = if j < n { knots[j] - s } else { f64::INFINITY };
            before.min(after)
        };
        if opts.reach.is_some_and(|r| nearest_distance > r) {
            out.push(None);
            continue;
        }
        let v = if j == 0 {
            values[0]
        } else if j == n {
            values[n - 1]
        } else {
            let (a, b) = (j - 1, j);
            let (s0, s1) = (knots[a], knots[b]);
            let (y0, y1) = (values[a], values[b]);
            let h = s1 - s0;
            let t = (s - s0) / h;
            match opts.interpolation {
                ScalarInterpolation::Nearest => {
                    if s - s0 <= s1 - s {
                        y0
                    } else {
                        y1
                    }
                }
                ScalarInterpolation::Linear => lerp(y0, y1, t),
                ScalarInterpolation::Pchip => {
                    let c1 = y0 + h * slopes[a] / 3.0;
                    let c2 = y1 - h * slopes[b] / 3.0;
                    bernstein(y0, c1, c2, y1, t)
                }
            }
        };
        out.push(Some(v));
    }
    Ok(out)
}

/// `a` to `b` at fraction `t`, exact at both ends.
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    if t >= 1.0 {
        b
    } else {
        a + (b - a) * t
    }
}

/// The cubic in Bernstein form with coefficients `b0..b3` at `t` in [0, 1]: a convex
/// combination of the coefficients.
fn bernstein(b0: f64, b1: f64, b2: f64, b3: f64, t: f64) -> f64 {
    if t <= 0.0 {
        return b0;
    }
    if t >= 1.0 {
        return b3;
    }
    let u = 1.0 - t;
    u * u * u * b0 + 3.0 * u * u * t * b1 + 3.0 * u * t * t * b2 + t * t * t * b3
}

/// Sorted positions with the values averaged over samples within 1e-9 m.
fn merge(samples: &[ScalarSample]) -> (Vec<f64>, Vec<f64>) {
    let mut sorted: Vec<ScalarSample> = samples.to_vec();
    sorted.sort_by(|a, b| a.s.total_cmp(&b.s));
    let mut knots: Vec<f64> = Vec::new();
    let mut sums: Vec<(f64, usize)> = Vec::new();
    for smp in sorted {
        match knots.last() {
            Some(&k) if smp.s - k <= 1e-9 => {
                let last = sums.len() - 1;
                sums[last].0 += smp.value;
                sums[last].1 += 1;
            }
            _ => {
                knots.push(smp.s);
                sums.push((smp.value, 1));
            }
        }
    }
    let values = sums.iter().map(|(sum, n)| sum / *n as f64).collect();
    (knots, values)
}

/// The Fritsch–Carlson slopes at the knots (see [`ScalarInterpolation::Pchip`]).
fn pchip_slopes(knots: &[f64], values: &[f64]) -> Vec<f64> {
    let n = knots.len();
    if n < 2 {
        return vec![0.0; n];
    }
    let h: Vec<f64> = knots.windows(2).map(|w| w[1] - w[0]).collect();
    let delta: Vec<f64> = (0..n - 1)
        .map(|k| (values[k + 1] - values[k]) / h[k])
        .collect();
    if n == 2 {
        return vec![delta[0]; 2];
    }
    let mut d = vec![0.0; n];
    for k in 1..n - 1 {
        let (a, b) = (delta[k - 1], delta[k]);
        if a == b {
            // Equal slopes (linear data): the harmonic mean is that slope, exactly.
            d[k] = a;
        } else if a * b > 0.0 {
            let w1 = 2.0 * h[k] + h[k - 1];
            let w2 = h[k] + 2.0 * h[k - 1];
            d[k] = (w1 + w2) / (w1 / a + w2 / b);
        }
    }
    let end = |h0: f64, h1: f64, d0: f64, d1: f64| -> f64 {
        if d0 == d1 {
            return d0;
        }
        let e = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
        if e.signum() != d0.signum() || d0 == 0.0 {
            0.0
        } else if d0.signum() != d1.signum() && e.abs() > 3.0 * d0.abs() {
            3.0 * d0
        } else {
            e
        }
    };
    d[0] = end(h[0], h[1], delta[0], delta[1]);
    d[n - 1] = end(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
    d
}

/// A lineation (a line's plunge and trend) known at arc-length position `s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineationSample {
    /// Arc length along the line, metres.
    pub s: f64,
    /// Plunge below the horizontal, degrees in [0, 90].
    pub plunge_deg: f64,
    /// Trend (azimuth of the plunge direction, clockwise from north), degrees in
    /// [0, 360].
    pub trend_deg: f64,
}

/// The unit vector of a lineation, pointing down its plunge (x east, y north, z up).
///
/// Errors ([`OrientError::OutOfRange`]): a plunge outside [0, 90] degrees or a trend
/// outside [0, 360] degrees, or either not finite.
pub fn lineation_vector(plunge_deg: f64, trend_deg: f64) -> Result<DVec3, OrientError> {
    for (what, v, max) in [("plunge", plunge_deg, 90.0), ("trend", trend_deg, 360.0)] {
        if !(v.is_finite() && (0.0..=max).contains(&v)) {
            return Err(OrientError::OutOfRange {
                what,
                value: v,
                min: 0.0,
                max,
            });
        }
    }
    let (sp, cp) = plunge_deg.to_radians().sin_cos();
    let (st, ct) = trend_deg.to_radians().sin_cos();
    Ok(DVec3::new(st * cp, ct * cp, -sp))
}

/// The plunge and trend (degrees) of a line along `v` (either sense: a line has no
/// sign): plunge in [0, 90], trend in [0, 360); a vertical line has trend 0.
pub fn plunge_trend_deg(v: DVec3) -> (f64, f64) {
    let v = if v.z > 0.0 { -v } else { v }.normalize();
    let plunge = (-v.z).clamp(0.0, 1.0).asin().to_degrees();
    if v.x.hypot(v.y) < 1e-15 {
        return (plunge, 0.0);
    }
    let t = v.x.atan2(v.y).to_degrees();
    (plunge, if t < 0.0 { t + 360.0 } else { t })
}

/// Interpolate lineations along a line at every position of `at`: unit vectors pointing
/// down the plunge (`z <= 0`), on the unit sphere by the orientations' interpolation
/// ([`interpolate_along`] with `opts`: by default the shape-preserving spherical one,
/// never farther from either neighbouring control than the two are from each other).
///
/// A lineation is an axial vector (a line has no sense): before interpolating, each
/// control takes the sense nearer its predecessor's (so lineations trending 001 and 179
/// at a plunge of 2 degrees are 4 degrees apart, not 176), and each result is given the
/// downward sense. Samples at the same position are averaged (after the sense is
/// chosen).
///
/// Errors: no samples, a plunge outside [0, 90] or a trend outside [0, 360] degrees
/// ([`OrientError::OutOfRange`]), and the errors of [`interpolate_along`].
pub fn interpolate_lineation(
    at: &[f64],
    samples: &[LineationSample],
    opts: &AlongOptions,
) -> Result<Vec<DVec3>, OrientError> {
    let mut sorted: Vec<(f64, DVec3)> = samples
        .iter()
        .map(|l| Ok((l.s, lineation_vector(l.plunge_deg, l.trend_deg)?)))
        .collect::<Result<_, OrientError>>()?;
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    for i in 1..sorted.len() {
        if sorted[i].1.dot(sorted[i - 1].1) < 0.0 {
            sorted[i].1 = -sorted[i].1;
        }
    }
    let oriented: Vec<OrientedSample> = sorted
        .iter()
        .map(|&(s, v)| {
            Ok(OrientedSample {
                s,
                orientation: Orientation::from_normal(v)?,
            })
        })
        .collect::<Result<_, OrientError>>()?;
    let got = interpolate_along(at, &oriented, opts)?;
    Ok(got
        .iter()
        .map(|o| {
            let v = o.normal();
            if v.z > 0.0 {
                -v
            } else {
                v
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demo::SplitMix64;

    const METHODS: [ScalarInterpolation; 3] = [
        ScalarInterpolation::Pchip,
        ScalarInterpolation::Linear,
        ScalarInterpolation::Nearest,
    ];

    fn samples(s: &[f64], v: &[f64]) -> Vec<ScalarSample> {
        s.iter()
            .zip(v)
            .map(|(&s, &value)| ScalarSample { s, value })
            .collect()
    }

    /// Uneven random controls: positions with gaps from 0.1 m to 1 km, values spread
    /// over several orders of magnitude.
    fn random_controls(rng: &mut SplitMix64, n: usize) -> Vec<ScalarSample> {
        let mut s = rng.uniform() * 100.0;
        let mut out = Vec::new();
        for _ in 0..n {
            let gap = 10f64.powf(-1.0 + 4.0 * rng.uniform());
            s += gap;
            let v = (rng.uniform() - 0.5) * 10f64.powf(3.0 * rng.uniform());
            out.push(ScalarSample { s, value: v });
        }
        out
    }

    #[test]
    fn scalar_linear_in_arc_length_is_reproduced() {
        let mut rng = SplitMix64::new(15);
        for case in 0..50 {
            let ctl = random_controls(&mut rng, 2 + case % 9);
            let (a, b) = (rng.uniform() * 1e3 - 500.0, rng.uniform() * 2.0 - 1.0);
            let ctl: Vec<ScalarSample> = ctl
                .iter()
                .map(|c| ScalarSample {
                    s: c.s,
                    value: a + b * c.s,
                })
                .collect();
            let (s0, s1) = (ctl[0].s, ctl[ctl.len() - 1].s);
            let at: Vec<f64> = (0..=500)
                .map(|i| s0 + (s1 - s0) * i as f64 / 500.0)
                .collect();
            for m in [ScalarInterpolation::Pchip, ScalarInterpolation::Linear] {
                let got =
                    interpolate_scalar(&at, &ctl, &ScalarOptions::default().with_interpolation(m))
                        .unwrap();
                for (s, v) in at.iter().zip(&got) {
                    let want = a + b * s;
                    assert!(
                        (v.unwrap() - want).abs() <= 1e-9,
                        "case {case} {m:?}: at s = {s} got {v:?}, want {want} (a {a}, b {b})"
                    );
                }
            }
        }
    }

    #[test]
    fn scalar_random_uneven_data_stay_within_neighbours_and_are_exact() {
        let mut rng = SplitMix64::new(1515);
        for case in 0..200 {
            let ctl = random_controls(&mut rng, 2 + case % 12);
            let (knots, values): (Vec<f64>, Vec<f64>) = ctl.iter().map(|c| (c.s, c.value)).unzip();
            for m in METHODS {
                let opts = ScalarOptions::default().with_interpolation(m);
                // Exact at the stations.
                let got = interpolate_scalar(&knots, &ctl, &opts).unwrap();
                for (k, g) in got.iter().enumerate() {
                    assert_eq!(
                        g.unwrap(),
                        values[k],
                        "case {case} {m:?}: station {k} at s = {}",
                        knots[k]
                    );
                }
                // Between stations, within the two neighbours' range.
                for w in 0..knots.len() - 1 {
                    let at: Vec<f64> = (1..40)
                        .map(|i| knots[w] + (knots[w + 1] - knots[w]) * i as f64 / 40.0)
                        .collect();
                    let got = interpolate_scalar(&at, &ctl, &opts).unwrap();
                    let (lo, hi) = (values[w].min(values[w + 1]), values[w].max(values[w + 1]));
                    let tol = 4.0 * f64::EPSILON * lo.abs().max(hi.abs());
                    for (s, g) in at.iter().zip(&got) {
                        let g = g.unwrap();
                        assert!(
                            g >= lo - tol && g <= hi + tol,
                            "case {case} {m:?}: at s = {s} value {g} outside [{lo}, {hi}] of \
                             the stations at {} and {}",
                            knots[w],
                            knots[w + 1]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn scalar_pchip_is_smooth_where_linear_has_kinks() {
        // Monotone data: the PCHIP derivative is continuous across the middle station;
        // measured by one-sided differences.
        let ctl = samples(&[0.0, 100.0, 130.0, 600.0], &[0.0, 10.0, 25.0, 30.0]);
        let e = 1e-4;
        let opts = ScalarOptions::default();
        let g = interpolate_scalar(&[130.0 - e, 130.0, 130.0 + e], &ctl, &opts).unwrap();
        let (l, r) = (
            (g[1].unwrap() - g[0].unwrap()) / e,
            (g[2].unwrap() - g[1].unwrap()) / e,
        );
        assert!((l - r).abs() < 1e-3, "left slope {l}, right slope {r}");
        // A local maximum stays at its station: flat there.
        let ctl = samples(&[0.0, 50.0, 300.0], &[0.0, 10.0, 2.0]);
        let g = interpolate_scalar(&[50.0 - e, 50.0 + e], &ctl, &opts).unwrap();
        assert!(g.iter().all(|v| v.unwrap() <= 10.0), "{g:?}");
    }

    #[test]
    fn scalar_reach_gives_none_beyond_and_exact_within() {
        let ctl = samples(&[100.0, 400.0], &[5.0, 8.0]);
        let opts = ScalarOptions::default().with_reach(50.0);
        let at = [
            0.0, 49.9, 50.0, 100.0, 150.0, 150.1, 249.0, 350.0, 400.0, 450.0, 451.0,
        ];
        let got = interpolate_scalar(&at, &ctl, &opts).unwrap();
        let want = [
            None,
            None,
            Some(5.0),
            Some(5.0),
            Some(5.5),
            None,
            None,
            Some(7.5),
            Some(8.0),
            Some(8.0),
            None,
        ];
        for ((s, g), w) in at.iter().zip(&got).zip(want) {
            match (g, w) {
                (None, None) => {}
                (Some(g), Some(w)) => assert!((g - w).abs() < 1e-12, "at {s}: {g} vs {w}"),
                _ => panic!("at s = {s}: got {g:?}, want {w:?}"),
            }
        }
        assert!(interpolate_scalar(&at, &ctl, &ScalarOptions::default().with_reach(-1.0)).is_err());
    }

    #[test]
    fn scalar_nearest_steps_halfway() {
        let ctl = samples(&[0.0, 10.0], &[1.0, 2.0]);
        let opts = ScalarOptions::default().with_interpolation(ScalarInterpolation::Nearest);
        let got = interpolate_scalar(&[4.9, 5.0, 5.1, -3.0, 30.0], &ctl, &opts).unwrap();
        let got: Vec<f64> = got.into_iter().map(Option::unwrap).collect();
        assert_eq!(got, [1.0, 1.0, 2.0, 1.0, 2.0]);
    }

    #[test]
    fn scalar_duplicates_average_and_bad_input_errs() {
        let ctl = samples(&[0.0, 0.0, 10.0], &[1.0, 3.0, 2.0]);
        let got = interpolate_scalar(&[0.0], &ctl, &ScalarOptions::default()).unwrap();
        assert_eq!(got[0], Some(2.0));
        assert!(interpolate_scalar(&[0.0], &[], &ScalarOptions::default()).is_err());
        let nan = samples(&[0.0], &[f64::NAN]);
        assert!(interpolate_scalar(&[0.0], &nan, &ScalarOptions::default()).is_err());
    }

    #[test]
    fn lineation_vector_round_trips_and_rejects_bad_angles() {
        for (p, t) in [(0.0, 10.0), (30.0, 200.0), (89.0, 359.0), (45.0, 0.0)] {
            let v = lineation_vector(p, t).unwrap();
            let (p2, t2) = plunge_trend_deg(v);
            assert!(
                (p - p2).abs() < 1e-9 && (t - t2).abs() < 1e-9,
                "{p}/{t} -> {p2}/{t2}"
            );
        }
        let e = lineation_vector(95.0, 10.0).unwrap_err().to_string();
        assert!(e.contains("plunge 95"), "{e}");
        assert!(lineation_vector(10.0, 400.0).is_err());
        assert!(lineation_vector(f64::NAN, 10.0).is_err());
    }

    #[test]
    fn lineation_axial_sense_and_bound() {
        // Trends 001 and 179 at plunge 2: 4 degrees apart as lines, interpolated through
        // the horizontal line trending 000/180, never through east-west.
        let ls = [
            LineationSample {
                s: 0.0,
                plunge_deg: 2.0,
                trend_deg: 1.0,
            },
            LineationSample {
                s: 100.0,
                plunge_deg: 2.0,
                trend_deg: 179.0,
            },
        ];
        let at: Vec<f64> = (0..=10).map(|i| i as f64 * 10.0).collect();
        let got = interpolate_lineation(&at, &ls, &AlongOptions::default()).unwrap();
        let a = lineation_vector(2.0, 1.0).unwrap();
        let b = -lineation_vector(2.0, 179.0).unwrap();
        let span = a.angle_between(b);
        for (s, v) in at.iter().zip(&got) {
            assert!(v.z <= 0.0, "at {s}: {v:?} not downward");
            let (da, db) = (
                v.angle_between(a).min(v.angle_between(-a)),
                v.angle_between(b).min(v.angle_between(-b)),
            );
            assert!(
                da <= span + 1e-9 && db <= span + 1e-9,
                "at {s}: {v:?} is {da} and {db} rad from the controls, {span} apart"
            );
        }
        let bad = [LineationSample {
            s: 0.0,
            plunge_deg: 120.0,
            trend_deg: 10.0,
        }];
        assert!(interpolate_lineation(&at, &bad, &AlongOptions::default()).is_err());
    }
}
