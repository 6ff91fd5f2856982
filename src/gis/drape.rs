//! Draping (elevation correction): densify a map line to the DEM's resolution and give
//! every point the DEM's bilinear elevation.

use std::fmt;

use glam::DVec3;

use super::dem::{Dem, SampleError};

/// The spacing of the points inserted between a line's vertices.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub enum Spacing {
    /// The DEM cell size (the smaller of `dx`, `|dy|`); the default.
    #[default]
    CellSize,
    /// At most this many map units between consecutive points.
    Metres(f64),
    /// No densification: only the input vertices.
    None,
}

/// What to do with a point that is off the DEM or on nodata.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum InvalidPointPolicy {
    /// Fail with a [`DrapeError`] naming the point (the default).
    #[default]
    Error,
    /// Leave the point out of the draped line.
    Skip,
}

/// Options for [`drape`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub struct DrapeOptions {
    /// Densification spacing.
    pub spacing: Spacing,
    /// Off-DEM / nodata policy.
    pub invalid: InvalidPointPolicy,
}

impl DrapeOptions {
    /// Default options: spacing = cell size, errors on invalid points.
    pub fn new() -> Self {
        Self::default()
    }
    /// Set the spacing.
    pub fn with_spacing(mut self, spacing: Spacing) -> Self {
        self.spacing = spacing;
        self
    }
    /// Set the invalid-point policy.
    pub fn with_invalid(mut self, policy: InvalidPointPolicy) -> Self {
        self.invalid = policy;
        self
    }
}

/// Where on the input line a draped point lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinePosition {
    /// At input vertex `i` (0-based).
    Vertex(usize),
    /// Strictly between input vertices `i` and `i + 1` (an inserted point).
    Segment(usize),
}

impl fmt::Display for LinePosition {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LinePosition::Vertex(i) => write!(f, "input vertex {i}"),
            LinePosition::Segment(i) => write!(f, "between input vertices {i} and {}", i + 1),
        }
    }
}

/// Errors of [`drape`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DrapeError {
    /// A point could not be sampled (off the DEM, or nodata) under [`InvalidPointPolicy::Error`].
    #[error("{at}: {cause}")]
    Sample {
        /// Where on the input line.
        at: LinePosition,
        /// Why.
        #[source]
        cause: SampleError,
    },
    /// The line has no vertices.
    #[error("the line has no vertices")]
    EmptyLine,
    /// Every point was skipped (the whole line is off the DEM or on nodata).
    #[error("no point of the line is on valid DEM cells ({n} points tried)")]
    AllSkipped {
        /// The number of points tried.
        n: usize,
    },
    /// The spacing is not a positive finite number, or would insert too many points.
    #[error("invalid densification spacing {spacing}: {why}")]
    InvalidSpacing {
        /// The spacing.
        spacing: f64,
        /// Why it is rejected.
        why: &'static str,
    },
}

/// At most this many points are inserted into one segment.
const MAX_POINTS_PER_SEGMENT: f64 = 1e8;

/// Elevation of one map point: `(x, y, dem.sample_bilinear(x, y))`.
pub fn drape_point(dem: &Dem, x: f64, y: f64) -> Result<DVec3, SampleError> {
    dem.sample_bilinear(x, y).map(|z| DVec3::new(x, y, z))
}

/// Drape a map line on a DEM.
///
/// The line is densified: every input vertex is kept, and each segment of map length `L`
/// gets `ceil(L / spacing) - 1` points inserted at equal steps, so consecutive points are
/// at most `spacing` apart. Every returned point's z is exactly
/// `dem.sample_bilinear(x, y)` (pixel-centre bilinear, see [`Dem`]). Points off the DEM
/// or on nodata fail with an error naming the input vertex or segment, or are skipped,
/// as [`DrapeOptions::invalid`] says.
pub fn drape(
    dem: &Dem,
    line: &geo::LineString<f64>,
    opts: &DrapeOptions,
) -> Result<Vec<DVec3>, DrapeError> {
    let pts = &line.0;
    if pts.is_empty() {
        return Err(DrapeError::EmptyLine);
    }
    let spacing = match opts.spacing {
        Spacing::CellSize => {
            let (dx, dy) = dem.cell_size();
            Some(dx.min(dy))
        }
        Spacing::Metres(s) => {
            if !(s.is_finite() && s > 0.0) {
                return Err(DrapeError::InvalidSpacing {
                    spacing: s,
                    why: "must be a positive finite number",
                });
            }
            Some(s)
        }
        Spacing::None => None,
    };
    let mut out = Vec::with_capacity(pts.len());
    let mut tried = 0usize;
    let mut push =
        |x: f64, y: f64, at: LinePosition, out: &mut Vec<DVec3>| -> Result<(), DrapeError> {
            tried += 1;
            match drape_point(dem, x, y) {
                Ok(p) => {
                    out.push(p);
                    Ok(())
                }
                Err(cause) => match opts.invalid {
                    InvalidPointPolicy::Error => Err(DrapeError::Sample { at, cause }),
                    InvalidPointPolicy::Skip => Ok(()),
                },
            }
        };
    push(pts[0].x, pts[0].y, LinePosition::Vertex(0), &mut out)?;
    for i in 1..pts.len() {
        let (a, b) = (pts[i - 1], pts[i]);
        if let Some(s) = spacing {
            let len = (b.x - a.x).hypot(b.y - a.y);
            let n = (len / s).ceil();
            if n > MAX_POINTS_PER_SEGMENT {
                return Err(DrapeError::InvalidSpacing {
                    spacing: s,
                    why: "more than 1e8 points in one segment",
                });
            }
            let n = n as usize;
            for k in 1..n {
                let t = k as f64 / n as f64;
                let (x, y) = (a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t);
                push(x, y, LinePosition::Segment(i - 1), &mut out)?;
            }
        }
        push(b.x, b.y, LinePosition::Vertex(i), &mut out)?;
    }
    if out.is_empty() {
        return Err(DrapeError::AllSkipped { n: tried });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gis::dem::GeoTransform;

    fn dem() -> Dem {
        let t = GeoTransform {
            x0: 0.0,
            y0: 100.0,
            dx: 10.0,
            dy: -10.0,
        };
        let data = (0..100)
            .map(|i| ((i % 10) * 3 + (i / 10) * 7) as f64)
            .collect();
        Dem::new(10, 10, t, data).unwrap().with_nodata(Some(-1.0))
    }

    #[test]
    fn drape_keeps_vertices_and_spacing_bound() {
        let d = dem();
        let line =
            geo::LineString::from(vec![(5.0, 95.0), (52.0, 60.0), (52.0, 61.0), (90.0, 10.0)]);
        let out = drape(&d, &line, &DrapeOptions::new()).unwrap();
        for c in &line.0 {
            assert!(
                out.iter().any(|p| p.x == c.x && p.y == c.y),
                "vertex {c:?} missing"
            );
        }
        for w in out.windows(2) {
            let l = (w[1].truncate() - w[0].truncate()).length();
            assert!(
                l <= 10.0 + 1e-9,
                "gap {l} > cell size between {:?} and {:?}",
                w[0],
                w[1]
            );
        }
        for p in &out {
            assert_eq!(p.z, d.sample_bilinear(p.x, p.y).unwrap(), "at {p:?}");
        }
        // Segment 0 has length hypot(47, 35) = 58.6 -> 6 steps -> 5 inserted points.
        assert_eq!(out[6].x, 52.0, "{out:?}");
    }

    #[test]
    fn drape_off_dem_names_vertex_or_segment() {
        let d = dem();
        let line = geo::LineString::from(vec![(5.0, 95.0), (50.0, 50.0), (150.0, 50.0)]);
        let e = drape(&d, &line, &DrapeOptions::new()).unwrap_err();
        assert!(
            matches!(
                e,
                DrapeError::Sample {
                    at: LinePosition::Segment(1),
                    cause: SampleError::OffDem { .. }
                }
            ),
            "{e}"
        );
        let e = drape(&d, &line, &DrapeOptions::new().with_spacing(Spacing::None)).unwrap_err();
        assert!(
            matches!(
                e,
                DrapeError::Sample {
                    at: LinePosition::Vertex(2),
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains("input vertex 2"), "{e}");
        let ok = drape(
            &d,
            &line,
            &DrapeOptions::new().with_invalid(InvalidPointPolicy::Skip),
        )
        .unwrap();
        assert!(ok.iter().all(|p| p.x <= 100.0), "{ok:?}");
    }

    #[test]
    fn drape_rejects_bad_spacing_and_empty() {
        let d = dem();
        let line = geo::LineString::from(vec![(5.0, 95.0), (50.0, 50.0)]);
        for s in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(
                matches!(
                    drape(
                        &d,
                        &line,
                        &DrapeOptions::new().with_spacing(Spacing::Metres(s))
                    ),
                    Err(DrapeError::InvalidSpacing { .. })
                ),
                "spacing {s}"
            );
        }
        assert_eq!(
            drape(&d, &geo::LineString::new(vec![]), &DrapeOptions::new()),
            Err(DrapeError::EmptyLine)
        );
    }
}
