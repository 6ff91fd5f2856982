//! The structure's axis: given as trend/plunge, or estimated as the π-axis of the
//! way-up normals.

use glam::DVec3;

use super::SkeletonError;
use crate::orient::sym_eigen3;

/// A fold axis (a line), as trend and plunge in degrees.
///
/// `trend_deg` is the azimuth (clockwise from north, `[0, 360)`) of the axis's
/// horizontal projection in the direction it plunges; `plunge_deg` is its angle below
/// the horizontal, `[0, 90]`.
///
/// ```
/// use georibbon::skeleton::Axis;
/// let a = Axis::parse("020/10")?;
/// let d = a.direction();
/// assert!((d.z + 10f64.to_radians().sin()).abs() < 1e-12); // plunges downward
/// # Ok::<_, georibbon::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    /// Azimuth of the plunge direction, degrees clockwise from north, `[0, 360)`.
    pub trend_deg: f64,
    /// Angle below the horizontal, degrees, `[0, 90]`.
    pub plunge_deg: f64,
}

impl Axis {
    /// An axis from trend and plunge in degrees; trend in `[0, 360]` (360 is taken as
    /// 0), plunge in `[0, 90]`.
    ///
    /// # Errors
    /// [`SkeletonError::InvalidAxis`] naming the value out of range.
    pub fn new(trend_deg: f64, plunge_deg: f64) -> Result<Self, SkeletonError> {
        if !(trend_deg.is_finite() && (0.0..=360.0).contains(&trend_deg)) {
            return Err(SkeletonError::InvalidAxis {
                what: "trend",
                value: trend_deg,
                expected: "degrees in [0, 360]",
            });
        }
        if !(plunge_deg.is_finite() && (0.0..=90.0).contains(&plunge_deg)) {
            return Err(SkeletonError::InvalidAxis {
                what: "plunge",
                value: plunge_deg,
                expected: "degrees in [0, 90]",
            });
        }
        Ok(Self {
            trend_deg: trend_deg % 360.0,
            plunge_deg,
        })
    }

    /// Read `"TREND/PLUNGE"` in degrees, e.g. `"020/10"` or `"20.5/8"` (spaces allowed
    /// around the numbers).
    ///
    /// # Errors
    /// [`SkeletonError::AxisParse`] naming the text and what was wrong.
    pub fn parse(text: &str) -> Result<Self, SkeletonError> {
        let err = |reason: String| SkeletonError::AxisParse {
            text: text.to_string(),
            reason,
        };
        let mut parts = text.split('/');
        let (Some(t), Some(p), None) = (parts.next(), parts.next(), parts.next()) else {
            return Err(err("expected TREND/PLUNGE in degrees, e.g. 020/10".into()));
        };
        let num = |s: &str, what: &str| -> Result<f64, SkeletonError> {
            s.trim()
                .parse::<f64>()
                .map_err(|_| err(format!("{what} {:?} is not a number", s.trim())))
        };
        let (t, p) = (num(t, "trend")?, num(p, "plunge")?);
        Self::new(t, p).map_err(|e| err(e.to_string()))
    }

    /// The axis from a direction vector (either sense): the downward-plunging sense is
    /// taken (a horizontal axis trends into `[0, 180)`).
    ///
    /// # Errors
    /// [`SkeletonError::InvalidAxis`] for a zero or non-finite vector.
    pub fn from_direction(v: DVec3) -> Result<Self, SkeletonError> {
        let len = v.length();
        if !(len.is_finite() && len > 0.0) {
            return Err(SkeletonError::InvalidAxis {
                what: "direction length",
                value: len,
                expected: "a finite non-zero vector",
            });
        }
        let mut d = v / len;
        let horizontal = d.x.hypot(d.y);
        if d.z > 0.0 || (d.z == 0.0 && (d.x < 0.0 || (d.x == 0.0 && d.y < 0.0))) {
            d = -d;
        }
        let plunge = (-d.z).atan2(horizontal).to_degrees().clamp(0.0, 90.0);
        let mut trend = if horizontal < 1e-15 {
            0.0
        } else {
            d.x.atan2(d.y).to_degrees()
        };
        if trend < 0.0 {
            trend += 360.0;
        }
        if trend >= 360.0 {
            trend = 0.0;
        }
        Ok(Self {
            trend_deg: trend,
            plunge_deg: plunge,
        })
    }

    /// The unit direction of the axis, plunging downward (`z <= 0`).
    pub fn direction(&self) -> DVec3 {
        let (st, ct) = self.trend_deg.to_radians().sin_cos();
        let (sp, cp) = self.plunge_deg.to_radians().sin_cos();
        DVec3::new(st * cp, ct * cp, -sp)
    }

    /// Angle between the two axes as lines (ignoring sense), degrees in `[0, 90]`.
    pub fn angle_to_deg(&self, other: &Axis) -> f64 {
        let (a, b) = (self.direction(), other.direction());
        a.cross(b).length().atan2(a.dot(b).abs()).to_degrees()
    }
}

/// The π-axis estimated from way-up normals (see [`estimate_axis`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisEstimate {
    /// The estimated axis (plunging downward).
    pub axis: Axis,
    /// Eigenvalues of the scatter matrix `Σ n nᵀ` of the unit normals, largest first,
    /// normalised to sum to 1 (dimensionless).
    pub eigenvalues: [f64; 3],
    /// How cylindrical the fold is: `1 - λ3 / λ2`, in `[0, 1]`. It is 1 when every
    /// normal lies exactly on one great circle (a perfect cylindrical fold: the normals
    /// are all perpendicular to the axis), and 0 when the normals spread as much
    /// along the axis as across it (no cylinder axis is defined; a cone or a dome).
    /// Values below ~0.9 mean the fold is not cylindrical over the traces used, and the
    /// slicing planes of one axis will not describe it well.
    pub cylindricity: f64,
}

/// The π-axis of a set of way-up normals: the axis of the best-fit great circle, i.e. the
/// eigenvector of the scatter matrix `Σ n nᵀ` (of the normals made unit) with the
/// smallest eigenvalue, taken plunging downward. Polarity does not matter (`n nᵀ` is
/// the same for `-n`). The eigen-decomposition is the cyclic Jacobi solver the plane fits
/// of [`crate::orient`] use.
///
/// # Errors
/// [`SkeletonError::InvalidNormal`] for a zero or non-finite normal;
/// [`SkeletonError::TooFewNormals`] when there are fewer than two non-parallel normals
/// (`λ2 <= 1e-12` after normalisation: every normal lies on one line, and every great
/// circle through it fits).
pub fn estimate_axis(normals: &[DVec3]) -> Result<AxisEstimate, SkeletonError> {
    let mut m = [[0.0f64; 3]; 3];
    for (i, n) in normals.iter().enumerate() {
        let len = n.length();
        if !(len.is_finite() && len > 0.0) {
            return Err(SkeletonError::InvalidNormal {
                index: i,
                x: n.x,
                y: n.y,
                z: n.z,
            });
        }
        let u = (*n / len).to_array();
        for r in 0..3 {
            for c in 0..3 {
                m[r][c] += u[r] * u[c];
            }
        }
    }
    if normals.len() < 2 {
        return Err(SkeletonError::TooFewNormals {
            got: normals.len(),
            reason: "at least two non-parallel normals are needed",
        });
    }
    let e = sym_eigen3(m);
    let sum: f64 = e.values.iter().sum();
    let values = e.values.map(|v| v.max(0.0) / sum);
    if values[1] <= 1e-12 {
        return Err(SkeletonError::TooFewNormals {
            got: normals.len(),
            reason: "all normals are parallel, so no great circle (and no axis) is defined",
        });
    }
    let axis = Axis::from_direction(e.vectors[2])?;
    Ok(AxisEstimate {
        axis,
        eigenvalues: values,
        cylindricity: (1.0 - values[2] / values[1]).clamp(0.0, 1.0),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Normals of a cylindrical fold about `axis`: unit vectors perpendicular to it, at
    /// limb angles `angles` (degrees) from the upward normal.
    fn fold_normals(axis: DVec3, angles: &[f64]) -> Vec<DVec3> {
        let up = (DVec3::Z - axis * DVec3::Z.dot(axis)).normalize();
        let across = axis.cross(up);
        angles
            .iter()
            .map(|a| {
                let (s, c) = a.to_radians().sin_cos();
                up * c + across * s
            })
            .collect()
    }

    #[test]
    fn axis_direction_matches_trend_and_plunge() {
        for (t, p) in [(0.0, 0.0), (20.0, 10.0), (135.0, 45.0), (300.0, 89.0)] {
            let a = Axis::new(t, p).unwrap();
            let d = a.direction();
            assert!(
                (d.length() - 1.0).abs() < 1e-15 && d.z <= 0.0,
                "{t}/{p}: {d:?}"
            );
            let back = Axis::from_direction(d).unwrap();
            assert!(
                (back.trend_deg - t).abs() < 1e-9 && (back.plunge_deg - p).abs() < 1e-9,
                "{t}/{p}: back {back:?}"
            );
            // The opposite sense gives the same axis.
            assert!(Axis::from_direction(-d).unwrap().angle_to_deg(&a) < 1e-9);
        }
    }

    #[test]
    fn axis_parse_reads_and_names_bad_text() {
        let a = Axis::parse(" 020 / 10.5 ").unwrap();
        assert_eq!((a.trend_deg, a.plunge_deg), (20.0, 10.5));
        for bad in [
            "20", "20/10/5", "abc/10", "20/x", "400/10", "20/95", "20/-1", "",
        ] {
            let e = Axis::parse(bad).unwrap_err();
            let msg = e.to_string();
            assert!(
                matches!(e, SkeletonError::AxisParse { .. }) && msg.contains(&format!("{bad:?}")),
                "{bad:?}: {msg}"
            );
        }
        let msg = Axis::parse("20/95").unwrap_err().to_string();
        assert!(msg.contains("plunge") && msg.contains("95"), "{msg}");
    }

    #[test]
    fn estimate_axis_exact_for_noise_free_cylindrical_fold() {
        for (t, p) in [(20.0, 10.0), (200.0, 35.0), (90.0, 0.0), (5.0, 70.0)] {
            let truth = Axis::new(t, p).unwrap();
            let angles: Vec<f64> = (0..15).map(|i| -70.0 + 10.0 * i as f64).collect();
            let mut normals = fold_normals(truth.direction(), &angles);
            // Polarity does not matter: one limb overturned.
            normals[0] = -normals[0];
            let est = estimate_axis(&normals).unwrap();
            let d = est.axis.direction();
            assert!(
                (d - truth.direction()).length() < 1e-9,
                "axis {t}/{p}: got {:?}",
                est.axis
            );
            assert!(est.eigenvalues[2].abs() < 1e-12, "{t}/{p}: {est:?}");
            assert!((est.eigenvalues.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            assert!(est.eigenvalues[0] >= est.eigenvalues[1]);
            assert!((est.cylindricity - 1.0).abs() < 1e-9, "{est:?}");
        }
    }

    #[test]
    fn estimate_axis_cylindricity_zero_for_isotropic_normals() {
        // The three coordinate axes: λ1 = λ2 = λ3 = 1/3.
        let est = estimate_axis(&[DVec3::X, DVec3::Y, DVec3::Z]).unwrap();
        assert!(est.cylindricity.abs() < 1e-12, "{est:?}");
        for v in est.eigenvalues {
            assert!((v - 1.0 / 3.0).abs() < 1e-12, "{est:?}");
        }
    }

    #[test]
    fn estimate_axis_refuses_parallel_or_too_few_normals() {
        let n = DVec3::new(0.1, 0.2, 0.9).normalize();
        for normals in [vec![], vec![n], vec![n, -n, n * 2.0]] {
            let e = estimate_axis(&normals).unwrap_err();
            assert!(
                matches!(e, SkeletonError::TooFewNormals { .. }),
                "{normals:?}: {e}"
            );
        }
        let e = estimate_axis(&[n, DVec3::ZERO]).unwrap_err();
        assert!(e.to_string().contains("normal 1"), "{e}");
    }
}
