//! Trimming a ribbon where it folds over itself.
//!
//! A ribbon folds where its trace doubles back across the direction the rows take:
//! a contact that crosses a valley makes a V, and swept across the trace the two arms
//! extend over the same ground; a trace running back along the strike is swept by its
//! dip vectors over ground its first pass already covered. The strip then has a back
//! (triangles facing away from the way-up side) and two or three sheets lying on each
//! other. [`trim_folds`] removes triangles until one sheet is left.

use glam::{DVec2, DVec3};
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{RTree, AABB};

use super::builder::faces_away;
use super::Ribbon;

/// Two triangles only count as overlapping when their normals are within this angle
/// (degrees, polarity ignored). Sheets of one folded ribbon lying on each other come
/// from nearby orientations; ten degrees leaves room for the orientation to vary along
/// the trace between the two passes, while the two limbs of a fold (which differ by
/// their interlimb angle's supplement, tens of degrees except in isoclinal folds) are
/// never confused.
pub const TRIM_MAX_ANGLE_DEG: f64 = 10.0;

/// Two triangles only count as overlapping when their separation along their common
/// normal (the gap between the intervals their vertices span along it) is at most this
/// fraction of the ribbon's local row spacing (the in-plane distance between the rows
/// of the triangle's column, the smaller of the two triangles'): 0.1, 5 m at the
/// default 50 m spacing. Closer sheets cannot be told apart at that resolution; farther
/// ones are distinct surfaces (the limbs of a tight fold traced by one contact) and
/// both are kept.
pub const TRIM_MAX_SEPARATION: f64 = 0.1;

/// Overlaps thinner than this fraction of the pair's longest edge are touching, not
/// overlapping: triangles sharing an edge or a vertex, or meeting along a line.
const TOUCH: f64 = 1e-9;

/// What [`trim_folds`] removed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrimReport {
    /// Number of triangles removed.
    pub triangles_removed: usize,
    /// Their total area, m².
    pub area_removed: f64,
}

const PENDING: u8 = 0;
const KEPT: u8 = 1;
const REMOVED: u8 = 2;

/// Remove the triangles where the ribbon folds over itself, keeping one sheet.
///
/// 1. Every triangle that faces away from the way-up side of its column's orientation
///    (the test of [`Ribbon::folded_triangles`]) is removed: it is the back of a fold,
///    the strip turned over. This is so even where the turned-over part covers ground
///    no other sheet does (the far end of a V's second arm, say): keeping it would
///    need rewinding it, and it would then meet the rest of the strip with an
///    inconsistent winding.
/// 2. Of the rest, two triangles overlap when they are nearly coplanar — normals within
///    [`TRIM_MAX_ANGLE_DEG`], separation along their common normal at most
///    [`TRIM_MAX_SEPARATION`] times the local row spacing — and their projections onto
///    the common plane (the plane normal to the bisector of their normals) share
///    interior (overlaps thinner than 1e-9 of the pair's longest edge are touching).
///    Triangles are visited nearest-to-their-trace first (by the number of rows
///    between the triangle and the trace row), then in the order along the trace, and
///    each is kept unless it overlaps one already kept. Where two sheets overlap, the
///    ground thus goes to the sheet whose trace is nearer: the ribbon is an
///    extrapolation of orientations measured at the trace, and the nearer trace
///    constrains the surface better; it also keeps every stretch of trace joined to
///    the first rows of its own ribbon, so that the trimmed ribbon still starts at the
///    contact everywhere it can. Ties go to the first along the trace.
///
/// Candidate pairs come from an R-tree of the triangles' bounding boxes (grown by the
/// separation tolerance), so the cost is O(n log n) for n triangles.
///
/// Afterwards no triangle faces away (`folded_triangles` is empty), no two triangles
/// overlap in the sense above, and the indices in `triangles` are unchanged (removed
/// triangles are dropped from `triangles`, the vertices all stay). Removal is by whole
/// triangles, so the cut between two sheets is a saw-tooth with gaps up to a triangle
/// wide. A ribbon without folds (no triangle facing away, no overlap) is left as it is,
/// bit for bit. Triangles with vertex indices out of range are left untouched.
pub fn trim_folds(ribbon: &mut Ribbon) -> TrimReport {
    let pts = &ribbon.points;
    let rows = ribbon.rows.max(1);
    let n = ribbon.triangles.len();
    let mut state = vec![PENDING; n];
    let cols = ribbon.orientations.len();
    for (i, t) in ribbon.triangles.iter().enumerate() {
        if t.iter().any(|&v| v >= pts.len()) || t[0] / rows >= cols {
            state[i] = KEPT; // not ours to judge; never compared
        } else if faces_away(pts, *t, ribbon.orientations[t[0] / rows].normal()) {
            state[i] = REMOVED;
        }
    }

    // Geometry of the remaining triangles.
    let mut normals = vec![DVec3::ZERO; n];
    let mut tol = vec![0.0; n];
    let mut items = Vec::new();
    for (i, t) in ribbon.triangles.iter().enumerate() {
        if state[i] != PENDING {
            continue;
        }
        let [a, b, c] = t.map(|v| pts[v]);
        normals[i] = (b - a).cross(c - a).normalize();
        let v0 = t[0].min(t[1]).min(t[2]);
        let step = if v0 % rows + 1 < rows && v0 + 1 < pts.len() {
            (pts[v0 + 1] - pts[v0]).length()
        } else {
            (b - a).length().max((c - b).length()).max((a - c).length())
        };
        tol[i] = TRIM_MAX_SEPARATION * step;
        let (lo, hi) = (a.min(b).min(c), a.max(b).max(c));
        items.push(GeomWithData::new(
            Rectangle::from_corners(lo.to_array(), hi.to_array()),
            i,
        ));
    }
    let tree = RTree::bulk_load(items);

    // Visiting order: by rows from the trace row, then along the trace.
    let r0 = ribbon.offsets.iter().position(|&o| o == 0.0).unwrap_or(0);
    let band = |i: usize| -> usize {
        let t = ribbon.triangles[i];
        let r = t[0].min(t[1]).min(t[2]) % rows;
        if r >= r0 {
            r - r0
        } else {
            r0 - 1 - r
        }
    };
    let mut order: Vec<usize> = (0..n).filter(|&i| state[i] == PENDING).collect();
    order.sort_by_key(|&i| band(i));

    let cos_max = TRIM_MAX_ANGLE_DEG.to_radians().cos();
    for &i in &order {
        let ti = ribbon.triangles[i].map(|v| pts[v]);
        let g = DVec3::splat(tol[i]);
        let (lo, hi) = (
            ti[0].min(ti[1]).min(ti[2]) - g,
            ti[0].max(ti[1]).max(ti[2]) + g,
        );
        let env = AABB::from_corners(lo.to_array(), hi.to_array());
        let hit = tree.locate_in_envelope_intersecting(&env).any(|cand| {
            let j = cand.data;
            j != i
                && state[j] == KEPT
                && overlap(
                    ti,
                    ribbon.triangles[j].map(|v| pts[v]),
                    normals[i],
                    normals[j],
                    tol[i].min(tol[j]),
                    cos_max,
                )
        });
        state[i] = if hit { REMOVED } else { KEPT };
    }

    let mut report = TrimReport::default();
    for (i, t) in ribbon.triangles.iter().enumerate() {
        if state[i] == REMOVED {
            let [a, b, c] = t.map(|v| pts[v]);
            report.triangles_removed += 1;
            report.area_removed += 0.5 * (b - a).cross(c - a).length();
        }
    }
    if report.triangles_removed > 0 {
        let mut k = 0;
        ribbon.triangles.retain(|_| {
            k += 1;
            state[k - 1] != REMOVED
        });
        ribbon.folded_triangles.clear();
    }
    report
}

/// Whether two triangles (unit normals `na`, `nb`) overlap: nearly coplanar (normals
/// within the angle whose cosine is `cos_max`), within `tol` of each other along their
/// common normal, and with projections onto the common plane sharing interior.
fn overlap(a: [DVec3; 3], b: [DVec3; 3], na: DVec3, nb: DVec3, tol: f64, cos_max: f64) -> bool {
    let dot = na.dot(nb);
    if dot.abs() < cos_max {
        return false;
    }
    let m = if dot >= 0.0 { na + nb } else { na - nb }.normalize();
    let o = a[0];
    let along = |t: [DVec3; 3]| {
        let h = t.map(|p| (p - o).dot(m));
        (h[0].min(h[1]).min(h[2]), h[0].max(h[1]).max(h[2]))
    };
    let ((alo, ahi), (blo, bhi)) = (along(a), along(b));
    if blo - ahi > tol || alo - bhi > tol {
        return false;
    }
    let e1 = m.any_orthonormal_vector();
    let e2 = m.cross(e1);
    let flat = |t: [DVec3; 3]| t.map(|p| DVec2::new((p - o).dot(e1), (p - o).dot(e2)));
    interiors_overlap(flat(a), flat(b))
}

/// Separating-axis test of two 2D triangles: true when their interiors overlap by more
/// than [`TOUCH`] of the longest edge on every edge normal.
fn interiors_overlap(a: [DVec2; 3], b: [DVec2; 3]) -> bool {
    let mut longest: f64 = 0.0;
    for t in [&a, &b] {
        for k in 0..3 {
            longest = longest.max((t[(k + 1) % 3] - t[k]).length());
        }
    }
    let eps = TOUCH * longest;
    for t in [&a, &b] {
        for k in 0..3 {
            let e = t[(k + 1) % 3] - t[k];
            let len = e.length();
            if len == 0.0 {
                continue;
            }
            let axis = e.perp() / len;
            let span = |u: &[DVec2; 3]| {
                let d = u.map(|p| p.dot(axis));
                (d[0].min(d[1]).min(d[2]), d[0].max(d[1]).max(d[2]))
            };
            let ((alo, ahi), (blo, bhi)) = (span(&a), span(&b));
            if ahi.min(bhi) - alo.max(blo) <= eps {
                return false;
            }
        }
    }
    true
}
