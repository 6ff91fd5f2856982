//! Interpolating orientations along a line.
//!
//! The stations tied to a trace give its orientation at a few arc-length positions. The
//! unit normals are interpolated component-wise with a C2 cubic spline (natural ends)
//! over a knot sequence — the arc lengths themselves, or uniform knots (one per station,
//! with the trace's vertices mapped between them linearly in arc length) — and each
//! result is renormalised. Beyond the first and last station the end orientation is
//! held constant: a spline extrapolated past its data swings without bound.
//!
//! Before interpolating, the polarity of (numerically) vertical planes — whose sign
//! cannot be told from the normal's z — is taken from the nearest non-vertical
//! neighbour, so that the interpolated normals never pass through zero because of an
//! arbitrary sign.

use glam::DVec3;

use super::{OrientError, Orientation};
use crate::curve::{C2Spline, EndCondition};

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

/// Options of [`interpolate_along`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub struct AlongOptions {
    /// The knot sequence.
    pub knots: KnotSpacing,
}

impl AlongOptions {
    /// Use this knot sequence.
    pub fn with_knots(mut self, knots: KnotSpacing) -> Self {
        self.knots = knots;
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
/// line, in any order). Samples at the same position (within 1e-9 m) are averaged.
///
/// ```
/// use georibbon::orient::{interpolate_along, AlongOptions, Orientation, OrientedSample};
/// let a = Orientation::from_dip_direction_deg(20.0, 90.0)?;
/// let b = Orientation::from_dip_direction_deg(40.0, 90.0)?;
/// let samples = [OrientedSample { s: 0.0, orientation: a }, OrientedSample { s: 100.0, orientation: b }];
/// let got = interpolate_along(&[0.0, 50.0, 100.0, 200.0], &samples, &AlongOptions::default())?;
/// assert!((got[1].dip_deg() - 30.0).abs() < 1e-9); // symmetric, so exactly halfway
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
    let merged = merge_samples(samples)?;
    let normals = resolve_vertical_polarity(&merged);
    let knots_s: Vec<f64> = merged.iter().map(|m| m.0).collect();
    if merged.len() == 1 {
        let o = Orientation::from_normal(normals[0])?;
        return Ok(vec![o; at.len()]);
    }
    let param = |s: f64| -> f64 {
        match opts.knots {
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
    let knots: Vec<f64> = match opts.knots {
        KnotSpacing::ArcLength => knots_s.clone(),
        KnotSpacing::Uniform => (0..knots_s.len()).map(|i| i as f64).collect(),
    };
    let spline = C2Spline::interpolate(&knots, &normals, EndCondition::Natural)?;
    let (s0, s1) = (knots_s[0], knots_s[knots_s.len() - 1]);
    let mut out = Vec::with_capacity(at.len());
    for &s in at {
        let v = if s <= s0 {
            normals[0]
        } else if s >= s1 {
            normals[normals.len() - 1]
        } else {
            spline.eval(param(s))
        };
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

/// Sort by position and average samples closer than 1e-9 m.
fn merge_samples(samples: &[OrientedSample]) -> Result<Vec<(f64, DVec3)>, OrientError> {
    let mut sorted: Vec<OrientedSample> = samples.to_vec();
    sorted.sort_by(|a, b| a.s.total_cmp(&b.s));
    let mut out: Vec<(f64, DVec3, usize)> = Vec::new();
    for smp in sorted {
        match out.last_mut() {
            Some(last) if (smp.s - last.0).abs() <= 1e-9 => {
                last.1 += smp.orientation.normal();
                last.2 += 1;
            }
            _ => out.push((smp.s, smp.orientation.normal(), 1)),
        }
    }
    out.into_iter()
        .map(|(s, sum, _)| {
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
        for knots in [KnotSpacing::ArcLength, KnotSpacing::Uniform] {
            let got = interpolate_along(&at, &samples, &AlongOptions::default().with_knots(knots))
                .unwrap();
            for (s, o) in at.iter().zip(&got) {
                assert!((o.normal().length() - 1.0).abs() < 1e-12);
                for sm in &samples {
                    if (s - sm.s).abs() < 1e-12 {
                        let d = (o.normal() - sm.orientation.normal()).length();
                        assert!(d < 1e-12, "{knots:?} at s={s}: off by {d}");
                    }
                }
            }
            // Held constant outside.
            assert_eq!(got[0], samples[0].orientation);
            assert_eq!(got[got.len() - 1], samples[2].orientation);
        }
    }

    #[test]
    fn interpolate_along_vertical_station_takes_neighbour_polarity() {
        // A vertical plane written with dip direction 270 between two stations dipping
        // east: its normal (-1, 0, 0) is flipped to (1, 0, 0), so the interpolation
        // rotates smoothly instead of passing through zero.
        let samples = [
            smp(0.0, 80.0, 90.0),
            smp(100.0, 90.0, 270.0),
            smp(200.0, 80.0, 90.0),
        ];
        let at: Vec<f64> = (0..=20).map(|i| i as f64 * 10.0).collect();
        let got = interpolate_along(&at, &samples, &AlongOptions::default()).unwrap();
        for w in got.windows(2) {
            assert!(w[0].normal().dot(w[1].normal()) > 0.99, "{w:?}");
        }
        assert!((got[10].normal() - DVec3::X).length() < 1e-12);
    }

    #[test]
    fn interpolate_along_opposite_neighbours_is_an_error() {
        let up = smp(0.0, 0.0, 0.0);
        let down = OrientedSample {
            s: 10.0,
            orientation: up.orientation.reversed(),
        };
        let e = interpolate_along(&[5.0], &[up, down], &AlongOptions::default()).unwrap_err();
        assert!(e.to_string().contains("opposite"), "{e}");
        assert!(interpolate_along(&[5.0], &[], &AlongOptions::default()).is_err());
    }
}
