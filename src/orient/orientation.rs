//! Planar orientations (bedding, foliation, fault planes) as unit vectors.
//!
//! # Conventions
//! - Axes: x = east, y = north, z = up (right-handed).
//! - Azimuths are degrees clockwise from north, in `[0, 360)`.
//! - **Dip** is the angle below the horizontal, in `[0, 90]`; **dip direction** is the
//!   azimuth of the steepest descent.
//! - **Strike** follows the right-hand rule: looking along the strike, the plane dips to
//!   the right, so `dip direction = strike + 90°`.
//! - The stored vector is the plane's **way-up normal** (the younging direction for
//!   bedding): for an upright plane it points upward (`z >= 0`); for an *overturned*
//!   plane (the beds rotated past vertical) it points downward. Two records of the same
//!   plane — upright and overturned — therefore differ only in the sign of the normal.

use glam::DVec3;

use super::OrientError;

/// A plane's orientation with its polarity (way-up), stored as a unit normal.
///
/// ```
/// use georibbon::orient::Orientation;
/// // A bed striking north (000) and dipping 30 degrees east (right-hand rule).
/// let o = Orientation::from_strike_dip_deg(0.0, 30.0)?;
/// assert!((o.dip_direction_deg() - 90.0).abs() < 1e-12);
/// assert!((o.dip_deg() - 30.0).abs() < 1e-12);
/// // Its down-dip line points east and down.
/// let d = o.dip_vector();
/// assert!(d.x > 0.0 && d.z < 0.0);
/// # Ok::<_, georibbon::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orientation {
    normal: DVec3,
}

/// Planes steeper than this (degrees) are treated as vertical: their polarity cannot be
/// told from the sign of the normal's z component.
pub const VERTICAL_DIP_DEG: f64 = 89.999;

fn check_range(what: &'static str, value: f64, lo: f64, hi: f64) -> Result<(), OrientError> {
    if !value.is_finite() || value < lo || value > hi {
        return Err(OrientError::OutOfRange {
            what,
            value,
            min: lo,
            max: hi,
        });
    }
    Ok(())
}

impl Orientation {
    /// From dip and dip direction (azimuth of steepest descent), both in degrees, as an
    /// upright plane. `dip` must be in `[0, 90]` and `dip_direction` in `[0, 360]`.
    pub fn from_dip_direction_deg(dip: f64, dip_direction: f64) -> Result<Self, OrientError> {
        check_range("dip", dip, 0.0, 90.0)?;
        check_range("dip direction", dip_direction, 0.0, 360.0)?;
        let (sd, cd) = dip.to_radians().sin_cos();
        let (sa, ca) = dip_direction.to_radians().sin_cos();
        Ok(Self {
            normal: DVec3::new(sa * sd, ca * sd, cd),
        })
    }

    /// From strike (right-hand rule) and dip in degrees, as an upright plane.
    pub fn from_strike_dip_deg(strike: f64, dip: f64) -> Result<Self, OrientError> {
        check_range("strike", strike, 0.0, 360.0)?;
        Self::from_dip_direction_deg(dip, (strike + 90.0) % 360.0)
    }

    /// From any non-zero normal vector; its direction is taken as the way-up.
    pub fn from_normal(normal: DVec3) -> Result<Self, OrientError> {
        let len = normal.length();
        if !len.is_finite() || len < 1e-300 {
            return Err(OrientError::ZeroNormal {
                x: normal.x,
                y: normal.y,
                z: normal.z,
            });
        }
        Ok(Self {
            normal: normal / len,
        })
    }

    /// The same plane with the opposite polarity (upright <-> overturned).
    pub fn reversed(self) -> Self {
        Self {
            normal: -self.normal,
        }
    }

    /// This plane marked overturned when `overturned` is true (polarity reversed),
    /// unchanged otherwise.
    pub fn with_overturned(self, overturned: bool) -> Self {
        if overturned {
            self.reversed()
        } else {
            self
        }
    }

    /// The unit way-up normal.
    pub fn normal(&self) -> DVec3 {
        self.normal
    }

    /// The plane's normal pointing upward (`z >= 0`), whatever its polarity.
    pub fn upward_normal(&self) -> DVec3 {
        if self.normal.z < 0.0 {
            -self.normal
        } else {
            self.normal
        }
    }

    /// True when the way-up normal points downward: the plane is overturned.
    pub fn is_overturned(&self) -> bool {
        self.normal.z < 0.0
    }

    /// Dip in degrees, `[0, 90]`.
    pub fn dip_deg(&self) -> f64 {
        self.normal.z.abs().clamp(0.0, 1.0).acos().to_degrees()
    }

    /// Dip direction (azimuth of steepest descent) in degrees, `[0, 360)`. For a
    /// horizontal plane it is 0 by convention.
    pub fn dip_direction_deg(&self) -> f64 {
        let n = self.upward_normal();
        if n.x.hypot(n.y) < 1e-15 {
            return 0.0;
        }
        let a = n.x.atan2(n.y).to_degrees();
        let a = if a < 0.0 { a + 360.0 } else { a };
        if a >= 360.0 {
            0.0
        } else {
            a
        }
    }

    /// Strike by the right-hand rule, degrees `[0, 360)`.
    pub fn strike_deg(&self) -> f64 {
        (self.dip_direction_deg() + 270.0) % 360.0
    }

    /// Unit vector down the line of steepest descent within the plane (z <= 0). For a
    /// horizontal plane it is the zero-dip line towards the dip direction 0 (north).
    pub fn dip_vector(&self) -> DVec3 {
        let (sd, cd) = self.dip_deg().to_radians().sin_cos();
        let (sa, ca) = self.dip_direction_deg().to_radians().sin_cos();
        DVec3::new(sa * cd, ca * cd, -sd)
    }

    /// Unit horizontal vector along the strike (right-hand rule).
    pub fn strike_vector(&self) -> DVec3 {
        let (sa, ca) = self.strike_deg().to_radians().sin_cos();
        DVec3::new(sa, ca, 0.0)
    }

    /// True when the plane is (numerically) vertical, so that its polarity cannot be
    /// read from the normal's z sign.
    pub fn is_vertical(&self) -> bool {
        self.dip_deg() >= VERTICAL_DIP_DEG
    }

    /// Angle between the two planes in degrees, ignoring polarity, `[0, 90]`.
    pub fn angle_to_deg(&self, other: &Orientation) -> f64 {
        // atan2 of |cross| and |dot| stays accurate for nearly parallel planes, where
        // acos(dot) loses half the digits.
        let c = self.normal.cross(other.normal).length();
        let d = self.normal.dot(other.normal).abs();
        c.atan2(d).to_degrees()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orientation_round_trips_dip_and_direction() {
        for dip in [0.5, 10.0, 30.0, 45.0, 60.0, 89.0] {
            for dd in [0.0, 1.0, 45.0, 90.0, 179.0, 180.0, 270.0, 359.0] {
                let o = Orientation::from_dip_direction_deg(dip, dd).unwrap();
                assert!((o.dip_deg() - dip).abs() < 1e-9, "dip {dip} dd {dd}: {o:?}");
                let got = o.dip_direction_deg();
                let diff = ((got - dd + 540.0) % 360.0 - 180.0).abs();
                assert!(diff < 1e-9, "dip {dip} dd {dd}: got dd {got}");
                assert!((o.normal().length() - 1.0).abs() < 1e-15);
                let r = o.reversed();
                assert!(r.is_overturned());
                assert!((r.dip_deg() - dip).abs() < 1e-9);
                assert!(((r.dip_direction_deg() - dd + 540.0) % 360.0 - 180.0).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn orientation_right_hand_rule() {
        // Strike 045 dips to the right: south-east, dip direction 135.
        let o = Orientation::from_strike_dip_deg(45.0, 20.0).unwrap();
        assert!((o.dip_direction_deg() - 135.0).abs() < 1e-12);
        assert!((o.strike_deg() - 45.0).abs() < 1e-12);
        // The dip vector is perpendicular to the normal and to the strike vector,
        // and strike x dip points along the upward normal (right-handed frame).
        let (s, d, n) = (o.strike_vector(), o.dip_vector(), o.normal());
        assert!(s.dot(n).abs() < 1e-15 && d.dot(n).abs() < 1e-15 && s.dot(d).abs() < 1e-15);
        assert!((d.cross(s) - n).length() < 1e-12, "{:?}", d.cross(s));
        // Closed form of the normal for dip 20 towards 135.
        let (sd, cd) = 20f64.to_radians().sin_cos();
        let want = DVec3::new(
            sd * 135f64.to_radians().sin(),
            sd * 135f64.to_radians().cos(),
            cd,
        );
        assert!((n - want).length() < 1e-15);
    }

    #[test]
    fn orientation_rejects_out_of_range() {
        assert!(Orientation::from_dip_direction_deg(120.0, 10.0).is_err());
        assert!(Orientation::from_dip_direction_deg(-1.0, 10.0).is_err());
        assert!(Orientation::from_dip_direction_deg(10.0, f64::NAN).is_err());
        assert!(Orientation::from_dip_direction_deg(10.0, 361.0).is_err());
        assert!(Orientation::from_normal(DVec3::ZERO).is_err());
        let e = Orientation::from_dip_direction_deg(120.0, 10.0).unwrap_err();
        assert!(e.to_string().contains("120"), "{e}");
    }

    #[test]
    fn orientation_overturned_normal_points_down_and_keeps_plane() {
        // An overturned bed dipping 70 W youngs to the east and down.
        let o = Orientation::from_dip_direction_deg(70.0, 270.0)
            .unwrap()
            .with_overturned(true);
        assert!(o.normal().x > 0.0 && o.normal().z < 0.0, "{o:?}");
        assert!(o.dip_vector().x < 0.0, "still dips west");
    }
}
