//! The ribs skinned into one exact NURBS surface (the alternative to the triangle loft):
//! the ribs' own curves made compatible and interpolated across, tessellated to a
//! chordal tolerance, wound to face the ribbons' way-up.

use super::rib::Rib;
use super::Skeleton;
use crate::patch::{skin, tessellate, PatchError, SkinOptions, Skinned, Tessellation};

/// The default chordal tolerance of the skin's tessellation, metres.
pub const DEFAULT_SKIN_TOLERANCE: f64 = 1.0;

/// A skeleton's NURBS skin.
#[derive(Debug, Clone, PartialEq)]
pub struct NurbsSkin {
    /// The skinned surface (`u` along each rib from its first surface point, `v`
    /// across the ribs in order along the axis) with each rib's cross parameter.
    pub skinned: Skinned,
    /// Its tessellation within the tolerance, triangles facing the way-up.
    pub tessellation: Tessellation,
    /// Whether the triangles are wound about `-S_u × S_v` (the surface's own normal
    /// points the other way from the ribbons' way-up).
    pub flipped: bool,
}

/// How much the surface normal agrees with the way-up of the rib `rib` (the traces'
/// normals at its ends interpolated along it, as the triangle loft uses) at the
/// rib's cross parameter `v`: the sum of the dot products at 11 points along it.
fn agreement(s: &crate::patch::NurbsSurface, rib: &Rib, v: f64) -> f64 {
    (0..=10)
        .map(|k| {
            let f = k as f64 / 10.0;
            let up = rib
                .ends
                .first
                .normal
                .lerp(rib.ends.last.normal, f)
                .normalize_or_zero();
            s.normal(f, v).dot(up)
        })
        .sum()
}

/// Skin a skeleton's ribs into a NURBS surface ([`skin`]: the ribs' exact curves, so a
/// rational Bézier rib gives a rational surface) and tessellate it to `tolerance`
/// metres, the triangles wound so that they face the ribbons' way-up on balance.
///
/// # Errors
/// The errors of [`skin`] and [`tessellate`].
pub fn nurbs_skin(
    skeleton: &Skeleton,
    opts: &SkinOptions,
    tolerance: f64,
) -> Result<NurbsSkin, PatchError> {
    let curves: Vec<_> = skeleton.ribs.iter().map(|r| r.curve.clone()).collect();
    let skinned = skin(&curves, opts)?;
    let agree: f64 = skeleton
        .ribs
        .iter()
        .zip(&skinned.v_params)
        .map(|(r, v)| agreement(&skinned.surface, r, *v))
        .sum();
    let flipped = agree < 0.0;
    let tessellation = tessellate(&skinned.surface, tolerance, flipped)?;
    Ok(NurbsSkin {
        skinned,
        tessellation,
        flipped,
    })
}

/// How the ribs are skinned (`--skin` on the command line).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[non_exhaustive]
pub enum SkinKind {
    /// The ribs' samples lofted into triangles, smoothed by DSI (the default).
    #[default]
    Triangles,
    /// One exact NURBS surface through the ribs' curves (`nurbs_skin`), tessellated
    /// to a tolerance.
    Nurbs,
}
