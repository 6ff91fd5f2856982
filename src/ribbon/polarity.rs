//! Keeping a ribbon's extension direction consistent along its trace.
//!
//! The way-up normals need no fixing here: the interpolation along the trace
//! ([`interpolate_along`](crate::orient::interpolate_along)) already takes the polarity
//! of vertical planes — whose sign cannot be told from the normal's z — from their
//! non-vertical neighbours before interpolating. What remains is the **extension direction**
//! (down-dip), if it were chosen vertex by vertex from the sign of its z: where the
//! trace runs down the dip the direction is nearly horizontal and noise would flip it,
//! making a Möbius twist. [`extension_directions`] instead fixes one sign for the whole
//! ribbon — the one that points into the ground on balance — and lets the continuous
//! normals carry it, so overturned limbs (whose way-up normal points down) still extend
//! downward.
//!
//! Polarity between neighbouring ribbons of one surface is checked, and set right, by
//! [`compare_neighbours`](super::compare_neighbours) and
//! [`align_neighbours`](super::align_neighbours).

use glam::DVec3;

use super::RibbonError;
use crate::orient::Orientation;

/// The unit direction, at every trace vertex, in which the ribbon extends down-dip:
/// within the local plane, perpendicular to the trace's tangent (projected into the
/// plane). One sign for the whole ribbon, chosen so that the directions point downward
/// on balance (weighted by their steepness). Where the plane is perpendicular to the
/// trace the direction of the nearest vertex that has one is used.
pub fn extension_directions(
    trace: &[DVec3],
    orientations: &[Orientation],
) -> Result<Vec<DVec3>, RibbonError> {
    let n = trace.len();
    let mut dirs: Vec<Option<DVec3>> = Vec::with_capacity(n);
    for i in 0..n {
        let prev = trace[i.saturating_sub(1)];
        let next = trace[(i + 1).min(n - 1)];
        let t = next - prev;
        let normal = orientations[i].normal();
        let t_in_plane = t - normal * t.dot(normal);
        let d = t_in_plane.cross(normal);
        let len = d.length();
        if len > 1e-9 * t.length().max(1e-300) && len.is_finite() {
            dirs.push(Some(d / len));
        } else {
            dirs.push(None);
        }
    }
    let known: Vec<usize> = (0..n).filter(|&i| dirs[i].is_some()).collect();
    if known.is_empty() {
        return Err(RibbonError::NoDirection);
    }
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let d = match dirs[i] {
            Some(d) => d,
            None => {
                let j = known
                    .iter()
                    .copied()
                    .min_by_key(|&j| j.abs_diff(i))
                    .unwrap_or(known[0]);
                dirs[j].unwrap_or(DVec3::NEG_Z)
            }
        };
        out.push(d);
    }
    // Downward on balance: sum of -z over all directions.
    let down: f64 = out.iter().map(|d| -d.z).sum();
    if down < 0.0 {
        for d in &mut out {
            *d = -*d;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extension_directions_go_down_dip_for_either_trace_sense() {
        // A trace running north on a plane dipping 40 E, digitised both ways.
        let o = Orientation::from_dip_direction_deg(40.0, 90.0).unwrap();
        let fwd: Vec<DVec3> = (0..5)
            .map(|i| DVec3::new(0.0, i as f64 * 10.0, 0.0))
            .collect();
        let rev: Vec<DVec3> = fwd.iter().rev().copied().collect();
        for tr in [&fwd, &rev] {
            let d = extension_directions(tr, &[o; 5]).unwrap();
            for v in &d {
                assert!(
                    (*v - o.dip_vector()).length() < 1e-12,
                    "{v:?} vs {:?}",
                    o.dip_vector()
                );
            }
        }
    }

    #[test]
    fn extension_directions_overturned_limb_still_goes_down() {
        // Upright limb dipping 60 E rotating through vertical into an overturned limb
        // dipping 70 W (way-up to the east and down).
        let seq = [
            Orientation::from_dip_direction_deg(60.0, 90.0).unwrap(),
            Orientation::from_dip_direction_deg(89.0, 90.0).unwrap(),
            Orientation::from_dip_direction_deg(70.0, 270.0)
                .unwrap()
                .with_overturned(true),
        ];
        let tr: Vec<DVec3> = (0..3)
            .map(|i| DVec3::new(0.0, i as f64 * 10.0, 0.0))
            .collect();
        let d = extension_directions(&tr, &seq).unwrap();
        for (v, o) in d.iter().zip(&seq) {
            assert!(v.z < 0.0, "{v:?} for {o:?}");
            assert!(
                (*v - o.dip_vector()).length() < 1e-9,
                "{v:?} vs {:?}",
                o.dip_vector()
            );
        }
    }
}
