//! Coordinate transformation between two CRSs, in pure Rust with `proj4rs`.
//!
//! Coordinates are always x = east (longitude), y = north (latitude), whatever axis
//! order a definition states; geographic coordinates are in the CRS's angular unit
//! (degrees), projected ones in its linear unit. Radians and units are handled here.

use super::crs::{Crs, CrsDef, CrsError, CrsKind};

/// A transformation from one CRS to another.
pub struct Transform {
    from: String,
    to: String,
    kind: Kind,
}

enum Kind {
    /// The two CRSs are the same.
    Identity,
    /// proj4rs.
    Proj4 {
        src: Box<proj4rs::Proj>,
        dst: Box<proj4rs::Proj>,
        /// Radians per unit of the source's angles (geographic source).
        src_angle: Option<f64>,
        /// Radians per unit of the target's angles (geographic target).
        dst_angle: Option<f64>,
    },
    /// PROJ itself (the `proj` feature), from `Crs::proj_text` of both CRSs.
    #[cfg(feature = "proj")]
    Proj(super::crs_proj::ProjTransform),
}

impl std::fmt::Debug for Transform {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Transform")
            .field("from", &self.from)
            .field("to", &self.to)
            .field("identity", &self.is_identity())
            .finish()
    }
}

struct Pt(f64, f64, f64);

impl proj4rs::transform::Transform for Pt {
    fn transform_coordinates<F: proj4rs::transform::TransformClosure>(
        &mut self,
        f: &mut F,
    ) -> proj4rs::errors::Result<()> {
        let (x, y, z) = f(self.0, self.1, self.2)?;
        self.0 = x;
        self.1 = y;
        self.2 = z;
        Ok(())
    }
}

fn proj_of(crs: &Crs, def: &CrsDef, from: &str, to: &str) -> Result<proj4rs::Proj, CrsError> {
    let s = def.proj4();
    proj4rs::Proj::from_proj_string(&s).map_err(|e| CrsError::Transform {
        from: from.to_string(),
        to: to.to_string(),
        reason: format!("proj4rs cannot use {} ({s}): {e}", crs.label()),
    })
}

impl Transform {
    /// The transformation from `from` to `to`: the identity when they are the same CRS
    /// ([`Crs::same_as`]), else PROJ when built with the `proj` feature (datum grids,
    /// WKT-only definitions, every projection PROJ has), else proj4rs
    /// ([`Transform::new_pure_rust`]). Errors name both CRSs (no silent pass-through).
    pub fn new(from: &Crs, to: &Crs) -> Result<Transform, CrsError> {
        #[cfg(feature = "proj")]
        {
            let (fl, tl) = (from.label(), to.label());
            if from.same_as(to) {
                return Ok(Transform {
                    from: fl,
                    to: tl,
                    kind: Kind::Identity,
                });
            }
            let t = super::crs_proj::ProjTransform::new(&from.proj_text(), &to.proj_text())
                .map_err(|reason| CrsError::Transform {
                    from: fl.clone(),
                    to: tl.clone(),
                    reason,
                })?;
            Ok(Transform {
                from: fl,
                to: tl,
                kind: Kind::Proj(t),
            })
        }
        #[cfg(not(feature = "proj"))]
        Transform::new_pure_rust(from, to)
    }

    /// The pure-Rust transformation (proj4rs, the default build): the identity when the
    /// two are the same CRS. Errors name both CRSs: a CRS without a definition, a
    /// projection proj4rs does not have, or a datum shift that neither CRS states.
    pub fn new_pure_rust(from: &Crs, to: &Crs) -> Result<Transform, CrsError> {
        let (fl, tl) = (from.label(), to.label());
        let err = |reason: String| CrsError::Transform {
            from: fl.clone(),
            to: tl.clone(),
            reason,
        };
        if from.same_as(to) {
            return Ok(Transform {
                from: fl,
                to: tl,
                kind: Kind::Identity,
            });
        }
        let a = from
            .definition
            .as_ref()
            .ok_or_else(|| err(format!("the CRS of the source ({fl}) could not be read")))?;
        let b = to
            .definition
            .as_ref()
            .ok_or_else(|| err(format!("the CRS of the target ({tl}) could not be read")))?;
        if !a.datum_shift_known(b) {
            return Err(err(format!(
                "no datum shift is known between {} and {} (neither definition states a \
                 TOWGS84 or a grid, and their ellipsoids differ); give a CRS with a \
                 TOWGS84, or use the proj feature",
                a.datum.as_deref().unwrap_or("the source datum"),
                b.datum.as_deref().unwrap_or("the target datum"),
            )));
        }
        for d in [a, b] {
            if let Some(g) = &d.nadgrids {
                if g != "@null" {
                    return Err(err(format!(
                        "the datum shift of {} needs the grid(s) {g}, which the pure-Rust \
                         transformation does not have; use the proj feature",
                        d.datum.as_deref().unwrap_or("a datum")
                    )));
                }
            }
        }
        let src = proj_of(from, a, &fl, &tl)?;
        let dst = proj_of(to, b, &fl, &tl)?;
        let geo = |d: &CrsDef| (d.kind == CrsKind::Geographic).then_some(d.angular_unit);
        Ok(Transform {
            kind: Kind::Proj4 {
                src: Box::new(src),
                dst: Box::new(dst),
                src_angle: geo(a),
                dst_angle: geo(b),
            },
            from: fl,
            to: tl,
        })
    }

    /// Whether this is the identity (the two CRSs are the same).
    pub fn is_identity(&self) -> bool {
        matches!(self.kind, Kind::Identity)
    }

    /// The source CRS's label.
    pub fn from_label(&self) -> &str {
        &self.from
    }

    /// The target CRS's label.
    pub fn to_label(&self) -> &str {
        &self.to
    }

    /// Transform one point: x = east (longitude), y = north (latitude).
    pub fn apply(&self, x: f64, y: f64) -> Result<(f64, f64), CrsError> {
        match &self.kind {
            Kind::Identity => Ok((x, y)),
            Kind::Proj4 {
                src,
                dst,
                src_angle,
                dst_angle,
            } => {
                let bad = |reason: String| CrsError::Point {
                    from: self.from.clone(),
                    to: self.to.clone(),
                    x,
                    y,
                    reason,
                };
                if !(x.is_finite() && y.is_finite()) {
                    return Err(bad("not a finite number".into()));
                }
                let mut p = match src_angle {
                    Some(u) => Pt(x * u, y * u, 0.0),
                    None => Pt(x, y, 0.0),
                };
                proj4rs::transform::transform(src, dst, &mut p).map_err(|e| bad(e.to_string()))?;
                let (ox, oy) = match dst_angle {
                    Some(u) => (p.0 / u, p.1 / u),
                    None => (p.0, p.1),
                };
                if !(ox.is_finite() && oy.is_finite()) {
                    return Err(bad("outside the domain of the projection".into()));
                }
                Ok((ox, oy))
            }
            #[cfg(feature = "proj")]
            Kind::Proj(t) => t.apply(x, y).map_err(|reason| CrsError::Point {
                from: self.from.clone(),
                to: self.to.clone(),
                x,
                y,
                reason,
            }),
        }
    }

    /// Transform points in place; the first failure is returned with its index.
    pub fn apply_all(&self, pts: &mut [(f64, f64)]) -> Result<(), (usize, CrsError)> {
        if self.is_identity() {
            return Ok(());
        }
        #[cfg(feature = "proj")]
        if let Kind::Proj(t) = &self.kind {
            let mut out = pts.to_vec();
            if t.apply_many(&mut out).is_ok() {
                pts.copy_from_slice(&out);
                return Ok(());
            }
            // Point by point below, to name the first one that fails.
        }
        for (i, p) in pts.iter_mut().enumerate() {
            *p = self.apply(p.0, p.1).map_err(|e| (i, e))?;
        }
        Ok(())
    }
}
