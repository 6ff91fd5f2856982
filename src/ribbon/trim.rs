//! Trimming a ribbon where it folds over itself.
//!
//! A ribbon folds where its trace doubles back across the direction the rows take:
//! a contact that crosses a valley makes a V, and swept across the trace the two arms
//! extend over the same ground; a trace running back along the strike is swept by its
//! dip vectors over ground its first pass already covered. The strip then has a back
//! (triangles facing away from the way-up side) and two or three sheets lying on each
//! other. [`trim_folds`] removes triangles until one sheet is left.

use glam::DVec3;
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::RTree;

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
/// Candidate pairs are those whose bounding boxes, in a frame of the ribbon's mean
/// orientation and grown so that no overlapping pair is missed, intersect: found by
/// sorting the boxes along the strip's long axis and sweeping (a strip meets only its
/// neighbours along it), or, for a trace wound up on itself, by an R-tree self-join;
/// about O(n log n) for n triangles either way. Neighbours across a consistently wound
/// edge are never compared.
///
/// Afterwards no triangle faces away (`folded_triangles` is empty), no two triangles
/// overlap in the sense above, and the indices in `triangles` are unchanged (removed
/// triangles are dropped from `triangles`, the vertices all stay). Removal is by whole
/// triangles, so the cut between two sheets is a saw-tooth with gaps up to a triangle
/// wide. A ribbon without folds (no triangle facing away, no overlap) is left as it is,
/// bit for bit. Triangles with vertex indices out of range are left untouched.
///
/// ```
/// use georibbon::orient::Orientation;
/// use georibbon::ribbon::{build_ribbon, trim_folds, Extent, RibbonOptions};
/// use glam::DVec3;
/// // A trace running 200 m north, then back south 30 m further down a bed dipping 30 E:
/// // swept 150 m down the dip, the two passes lie on each other.
/// let o = Orientation::from_dip_direction_deg(30.0, 90.0)?;
/// let mut trace: Vec<DVec3> = (0..=10).map(|i| DVec3::new(0.0, 20.0 * i as f64, 0.0)).collect();
/// trace.extend((0..10).rev().map(|i| DVec3::new(0.0, 20.0 * i as f64 + 5.0, 0.0) + o.dip_vector() * 30.0));
/// let opts = RibbonOptions::default().with_extent(Extent::DownDip(150.0));
/// let mut r = build_ribbon(&trace, &vec![o; trace.len()], &opts)?;
/// let folded = r.folded_triangles.len();
/// assert!(folded > 0);
/// let report = trim_folds(&mut r);
/// // The return pass faces away: it is the back of the fold, and goes.
/// assert_eq!(report.triangles_removed, folded);
/// assert!(report.area_removed > 0.0);
/// assert!(r.folded_triangles.is_empty());
/// # Ok::<_, georibbon::Error>(())
/// ```
pub fn trim_folds(ribbon: &mut Ribbon) -> TrimReport {
    let pts = &ribbon.points;
    let rows = ribbon.rows.max(1);
    let n = ribbon.triangles.len();
    let mut state = vec![PENDING; n];
    let cols = ribbon.orientations.len();
    let mut away = 0;
    for (i, t) in ribbon.triangles.iter().enumerate() {
        if t.iter().any(|&v| v >= pts.len()) || t[0] / rows >= cols {
            state[i] = KEPT; // not ours to judge; never compared
        } else if faces_away(pts, *t, ribbon.orientations[t[0] / rows].normal()) {
            state[i] = REMOVED;
            away += 1;
        }
    }

    // Geometry of the remaining triangles: unit normals and separation tolerances.
    let mut normals = vec![DVec3::ZERO; n];
    let mut tol = vec![0.0; n];
    let mut sum = DVec3::ZERO;
    for (i, t) in ribbon.triangles.iter().enumerate() {
        if state[i] != PENDING {
            continue;
        }
        let [a, b, c] = t.map(|v| pts[v]);
        normals[i] = (b - a).cross(c - a).normalize();
        sum += normals[i];
        let v0 = t[0].min(t[1]).min(t[2]);
        let step = if v0 % rows + 1 < rows && v0 + 1 < pts.len() {
            (pts[v0 + 1] - pts[v0]).length()
        } else {
            (b - a).length().max((c - b).length()).max((a - c).length())
        };
        tol[i] = TRIM_MAX_SEPARATION * step;
    }

    let along: DVec3 = ribbon.directions.iter().sum();
    let frame = Frame::new(sum, along);
    let pairs = overlapping_pairs(
        &ribbon.triangles,
        pts,
        &normals,
        &tol,
        frame,
        Broad::Auto,
        |i| state[i] == PENDING,
    );
    if away == 0 && pairs.is_empty() {
        return TrimReport::default();
    }

    // Keep, nearest the trace row first and then along the trace, every triangle that
    // overlaps none already kept.
    let mut start = vec![0usize; n + 1];
    for &(i, j) in &pairs {
        start[i + 1] += 1;
        start[j + 1] += 1;
    }
    for k in 0..n {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut adjacent = vec![0usize; 2 * pairs.len()];
    for &(i, j) in &pairs {
        adjacent[fill[i]] = j;
        fill[i] += 1;
        adjacent[fill[j]] = i;
        fill[j] += 1;
    }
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
    for &i in &order {
        let hit = adjacent[start[i]..start[i + 1]]
            .iter()
            .any(|&j| state[j] == KEPT);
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

/// An orthonormal frame for the bounding boxes: z along the ribbon's mean normal, x
/// along its mean row direction, so that the boxes of its triangles are tight.
#[derive(Debug, Clone, Copy)]
struct Frame {
    x: DVec3,
    y: DVec3,
    z: DVec3,
}

impl Frame {
    /// From the sum of the normals and the sum of the row directions (any frame when
    /// they vanish or are parallel).
    fn new(normal: DVec3, along: DVec3) -> Self {
        let z = normal.try_normalize().unwrap_or(DVec3::Z);
        let x = (along - z * along.dot(z))
            .try_normalize()
            .unwrap_or_else(|| z.any_orthonormal_vector());
        Self {
            x,
            y: z.cross(x),
            z,
        }
    }
}

/// The pairs `(i, j)`, `i < j`, of live triangles that overlap (see [`trim_folds`]).
/// `normals` are their unit normals, `tol` their separation tolerances; `frame` is
/// where the bounding boxes are taken (any frame gives the same pairs).
fn overlapping_pairs(
    tris: &[[usize; 3]],
    pts: &[DVec3],
    normals: &[DVec3],
    tol: &[f64],
    frame: Frame,
    broad: Broad,
    live: impl Fn(usize) -> bool,
) -> Vec<(usize, usize)> {
    // Candidate pairs: bounding boxes in a frame of the ribbon's mean orientation (where
    // they are tight), each grown by G = half its tolerance plus its diameter times the
    // sine of half the angle tolerance along z, and by G sin(tilt + half angle) along x
    // and y. Two triangles whose projections onto the plane normal to the bisector m of
    // their normals overlap at q, with normals within the angle tolerance and vertex
    // intervals along m within the separation tolerance, have points above q whose
    // offset is along m and shorter than tol + (diam_a + diam_b) sin(angle / 2) <=
    // G_a + G_b: their grown boxes intersect, so no overlapping pair is missed.
    let Frame {
        x: fx,
        y: fy,
        z: fz,
    } = frame;
    let origin = pts.first().copied().unwrap_or(DVec3::ZERO);
    let local: Vec<DVec3> = pts
        .iter()
        .map(|p| {
            let d = *p - origin;
            DVec3::new(d.dot(fx), d.dot(fy), d.dot(fz))
        })
        .collect();
    let (sin_h, cos_h) = (0.5 * TRIM_MAX_ANGLE_DEG).to_radians().sin_cos();
    let mut boxes: Vec<Boxed> = Vec::new();
    for (i, t) in tris.iter().enumerate() {
        if !live(i) {
            continue;
        }
        let [a, b, c] = t.map(|v| local[v]);
        let diam = (b - a).length().max((c - b).length()).max((a - c).length());
        let grow = 0.5 * tol[i] + diam * sin_h;
        // The offset between the two triangles is along m, within half the angle
        // tolerance of this normal: its x and y parts are at most sin(tilt + half
        // angle) of it, the tilt being this normal's angle to the frame's z.
        let cos_t = normals[i].dot(fz).abs().min(1.0);
        let sin_t = (1.0 - cos_t * cos_t).sqrt();
        let sideways = if cos_t * cos_h - sin_t * sin_h <= 0.0 {
            1.0
        } else {
            (sin_t * cos_h + cos_t * sin_h).min(1.0)
        };
        let g = DVec3::new(grow * sideways, grow * sideways, grow);
        boxes.push(Boxed {
            lo: a.min(b).min(c) - g,
            hi: a.max(b).max(c) + g,
            index: i,
        });
    }
    let cos_max = TRIM_MAX_ANGLE_DEG.to_radians().cos();
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    let mut test = |i: usize, j: usize| {
        let (i, j) = (i.min(j), i.max(j));
        let (ti, tj) = (tris[i], tris[j]);
        // Neighbours across an edge, wound consistently and facing the same way,
        // lie on either side of it: they cannot overlap.
        if normals[i].dot(normals[j]) > 0.0 && shares_edge_reversed(ti, tj) {
            return;
        }
        if overlap(
            ti.map(|v| pts[v]),
            tj.map(|v| pts[v]),
            normals[i],
            normals[j],
            tol[i].min(tol[j]),
            cos_max,
        ) {
            pairs.push((i, j));
        }
    };
    // A strip is long and narrow: sorted along its long axis (the frame's x or y,
    // whichever gives fewer overlapping intervals), each box meets only the few boxes
    // that follow it within its own length. Should neither axis do (a trace wound up
    // on itself), an R-tree self-join.
    let candidates = |axis: usize, boxes: &mut Vec<Boxed>| -> usize {
        boxes.sort_unstable_by(|p, q| p.lo[axis].total_cmp(&q.lo[axis]));
        boxes
            .iter()
            .enumerate()
            .map(|(k, b)| boxes[k + 1..].partition_point(|q| q.lo[axis] <= b.hi[axis]))
            .sum()
    };
    let along_x = candidates(0, &mut boxes);
    let along_y = if broad == Broad::Tree {
        usize::MAX
    } else {
        candidates(1, &mut boxes)
    };
    let axis = if along_y <= along_x { 1 } else { 0 };
    if broad == Broad::Sweep || (broad == Broad::Auto && along_x.min(along_y) <= 64 * boxes.len()) {
        if axis == 0 {
            boxes.sort_unstable_by(|p, q| p.lo[0].total_cmp(&q.lo[0]));
        }
        for (k, b) in boxes.iter().enumerate() {
            for q in &boxes[k + 1..] {
                if q.lo[axis] > b.hi[axis] {
                    break;
                }
                if b.lo.cmple(q.hi).all() && q.lo.cmple(b.hi).all() {
                    test(b.index, q.index);
                }
            }
        }
    } else {
        let items: Vec<_> = boxes
            .iter()
            .map(|b| {
                GeomWithData::new(
                    Rectangle::from_corners(b.lo.to_array(), b.hi.to_array()),
                    b.index,
                )
            })
            .collect();
        let tree = RTree::bulk_load(items);
        for (x, y) in tree.intersection_candidates_with_other_tree(&tree) {
            if x.data < y.data {
                test(x.data, y.data);
            }
        }
    }
    pairs
}

/// A triangle's grown bounding box in the frame.
#[derive(Debug, Clone, Copy)]
struct Boxed {
    lo: DVec3,
    hi: DVec3,
    index: usize,
}

/// How [`overlapping_pairs`] finds candidates (the choice is for testing: all give the
/// same pairs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Broad {
    /// Sweep along the better axis unless the strip is wound up on itself.
    Auto,
    /// Always sweep.
    #[cfg_attr(not(test), allow(dead_code))]
    Sweep,
    /// Always the R-tree.
    #[cfg_attr(not(test), allow(dead_code))]
    Tree,
}

/// True when `a` and `b` share an edge, used in opposite directions.
fn shares_edge_reversed(a: [usize; 3], b: [usize; 3]) -> bool {
    (0..3).any(|k| {
        let (p, q) = (a[k], a[(k + 1) % 3]);
        (0..3).any(|l| b[l] == q && b[(l + 1) % 3] == p)
    })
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
    // Relative to one vertex, for precision at UTM coordinates.
    let o = a[0];
    let (a, b) = (a.map(|p| p - o), b.map(|p| p - o));
    let span = |t: &[DVec3; 3], axis: DVec3| {
        let h = t.map(|p| p.dot(axis));
        (h[0].min(h[1]).min(h[2]), h[0].max(h[1]).max(h[2]))
    };
    let ((alo, ahi), (blo, bhi)) = (span(&a, m), span(&b, m));
    if blo - ahi > tol || alo - bhi > tol {
        return false;
    }
    // Separating axes within the common plane: m x e is perpendicular, in that plane,
    // to the projection of edge e.
    let mut longest: f64 = 0.0;
    for t in [&a, &b] {
        for k in 0..3 {
            longest = longest.max((t[(k + 1) % 3] - t[k]).length_squared());
        }
    }
    let eps = TOUCH * longest.sqrt();
    for t in [&a, &b] {
        for k in 0..3 {
            let axis = m.cross(t[(k + 1) % 3] - t[k]);
            let len = axis.length();
            if len == 0.0 {
                continue;
            }
            let ((alo, ahi), (blo, bhi)) = (span(&a, axis), span(&b, axis));
            // The overlap along the axis, in units of its length.
            if ahi.min(bhi) - alo.max(blo) <= eps * len {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::orient::Orientation;
    use crate::ribbon::{build_ribbon, Extent, RibbonOptions, Sweep};
    use glam::DVec2;

    /// Independent oracle: do the interiors of two 2D triangles intersect? By signed
    /// areas (no separating axes): a proper crossing of two edges, a vertex strictly
    /// inside the other triangle, or a centroid strictly inside the other (containment,
    /// identical triangles). Signed areas within 1e-9 of the squared longest edge count
    /// as zero.
    fn oracle_overlap(a: [DVec2; 3], b: [DVec2; 3]) -> bool {
        let cross = |p: DVec2, q: DVec2, r: DVec2| (q - p).perp_dot(r - p);
        let mut l: f64 = 0.0;
        for t in [a, b] {
            for k in 0..3 {
                l = l.max((t[(k + 1) % 3] - t[k]).length());
            }
        }
        let tol = 1e-9 * l * l;
        let ccw = |t: [DVec2; 3]| {
            if cross(t[0], t[1], t[2]) < 0.0 {
                [t[0], t[2], t[1]]
            } else {
                t
            }
        };
        let (a, b) = (ccw(a), ccw(b));
        let opposite = |x: f64, y: f64| (x > tol && y < -tol) || (x < -tol && y > tol);
        for i in 0..3 {
            let (p1, p2) = (a[i], a[(i + 1) % 3]);
            for j in 0..3 {
                let (q1, q2) = (b[j], b[(j + 1) % 3]);
                if opposite(cross(p1, p2, q1), cross(p1, p2, q2))
                    && opposite(cross(q1, q2, p1), cross(q1, q2, p2))
                {
                    return true;
                }
            }
        }
        let inside = |v: DVec2, t: [DVec2; 3]| (0..3).all(|k| cross(t[k], t[(k + 1) % 3], v) > tol);
        let centroid = |t: [DVec2; 3]| (t[0] + t[1] + t[2]) / 3.0;
        a.iter().any(|&v| inside(v, b))
            || b.iter().any(|&v| inside(v, a))
            || inside(centroid(a), b)
            || inside(centroid(b), a)
    }

    /// All pairs of triangles of `r` whose projections onto the plane of `o` overlap.
    fn oracle_pairs(r: &Ribbon, o: Orientation) -> Vec<(usize, usize)> {
        let (s, d) = (o.strike_vector(), o.dip_vector());
        let origin = r.points[0];
        let flat: Vec<[DVec2; 3]> = r
            .triangles
            .iter()
            .map(|t| {
                t.map(|v| DVec2::new((r.points[v] - origin).dot(s), (r.points[v] - origin).dot(d)))
            })
            .collect();
        let mut out = Vec::new();
        for i in 0..flat.len() {
            for j in i + 1..flat.len() {
                if oracle_overlap(flat[i], flat[j]) {
                    out.push((i, j));
                }
            }
        }
        out
    }

    fn faces_away_count(r: &Ribbon) -> usize {
        r.triangles
            .iter()
            .filter(|t| faces_away(&r.points, **t, r.orientations[t[0] / r.rows].normal()))
            .count()
    }

    fn area(r: &Ribbon) -> f64 {
        r.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| r.points[v]);
                0.5 * (b - a).cross(c - a).length()
            })
            .sum()
    }

    /// Trim and check the invariants: nothing faces away, nothing overlaps, the
    /// report's counts and area match what went, the kept triangles are the original
    /// ones in their order.
    fn trim_and_check(mut r: Ribbon, o: Orientation, ctx: &str) -> (Ribbon, TrimReport) {
        let before = r.clone();
        let rep = trim_folds(&mut r);
        assert_eq!(
            faces_away_count(&r),
            0,
            "{ctx}: triangles face away after trimming"
        );
        assert!(r.folded_triangles.is_empty(), "{ctx}");
        let pairs = oracle_pairs(&r, o);
        assert!(
            pairs.is_empty(),
            "{ctx}: {} overlapping pairs, e.g. {:?}",
            pairs.len(),
            &pairs[..pairs.len().min(3)]
        );
        assert_eq!(
            rep.triangles_removed,
            before.triangles.len() - r.triangles.len(),
            "{ctx}"
        );
        let gone = area(&before) - area(&r);
        assert!(
            (rep.area_removed - gone).abs() <= 1e-9 * area(&before),
            "{ctx}: {rep:?} vs {gone}"
        );
        let mut k = 0;
        for t in &r.triangles {
            while before.triangles[k] != *t {
                k += 1;
            }
            k += 1;
        }
        assert_eq!(r.points, before.points, "{ctx}: vertices stay");
        (r, rep)
    }

    /// A bed dipping 30 E through (500000, 4100000, 1000); a valley running east (down
    /// the dip) whose floor falls 0.8 m/m, steeper than the bed, with walls rising
    /// 0.3 m/m: the contact, where the two surfaces meet, is x = 0.3 |y| / (0.8 - tan 30)
    /// — a V pointing up the valley, up-dip (the rule of Vs), its arms 1.35 m east per
    /// metre off the axis. Vertices 17.3 m apart (in y) on the south arm, 13.7 m on the
    /// north arm, so that no two columns are mirror images.
    fn valley_v() -> (Vec<DVec3>, Orientation) {
        let o = Orientation::from_dip_direction_deg(30.0, 90.0).unwrap();
        let tan = 30f64.to_radians().tan();
        let (x0, y0) = (500_000.0, 4_100_000.0);
        let plane = |x: f64| 1000.0 - tan * (x - x0);
        let topo = |x: f64, y: f64| 1000.0 - 0.8 * (x - x0) + 0.3 * (y - y0).abs();
        let mut ys: Vec<f64> = (0..18).map(|i| -300.0 + 17.3 * i as f64).collect();
        ys.push(0.0);
        ys.extend((1..22).map(|i| 13.7 * i as f64));
        let tr: Vec<DVec3> = ys
            .iter()
            .map(|&y| {
                let x = x0 + 0.3 * y.abs() / (0.8 - tan);
                DVec3::new(x, y0 + y, plane(x))
            })
            .collect();
        for p in &tr {
            assert!(
                (topo(p.x, p.y) - p.z).abs() < 1e-6,
                "the trace is on the topography"
            );
        }
        (tr, o)
    }

    #[test]
    fn trim_folds_v_across_a_valley_keeps_one_sheet() {
        let (tr, o) = valley_v();
        let n = tr.len();
        let opts = RibbonOptions::default()
            .with_extent(Extent::DownDip(200.0))
            .with_sweep(Sweep::AcrossTrace);
        let r = build_ribbon(&tr, &vec![o; n], &opts).unwrap();
        // The arms' rows converge inside the V and cross: the untrimmed ribbon
        // overlaps itself.
        let before = oracle_pairs(&r, o).len();
        assert!(before > 100, "the V does not overlap: {before} pairs");
        let (t, rep) = trim_and_check(r, o, "valley V");
        assert!(
            rep.area_removed > 0.0 && rep.triangles_removed > 0,
            "{rep:?}"
        );
        // Both arms keep the triangles next to their trace away from the apex.
        for c in [0, 5, n - 7, n - 2] {
            let kept = t
                .triangles
                .iter()
                .filter(|x| x[0].min(x[1]).min(x[2]) == c * t.rows)
                .count();
            assert_eq!(kept, 2, "column {c}: the row next to the trace was trimmed");
        }
    }

    /// A trace in the plane of `o`, given by (strike, down-dip) coordinates of its
    /// vertices, sampled every `step` metres along each leg.
    fn in_plane(o: Orientation, legs: &[(f64, f64)], step: f64) -> Vec<DVec3> {
        let origin = DVec3::new(500_000.0, 4_100_000.0, 1000.0);
        let (s, d) = (o.strike_vector(), o.dip_vector());
        let mut out = vec![origin + s * legs[0].0 + d * legs[0].1];
        for w in legs.windows(2) {
            let (a, b) = (DVec2::new(w[0].0, w[0].1), DVec2::new(w[1].0, w[1].1));
            let k = ((b - a).length() / step).ceil() as usize;
            for i in 1..=k {
                let p = a + (b - a) * (i as f64 / k as f64);
                out.push(origin + s * p.x + d * p.y);
            }
        }
        out
    }

    #[test]
    fn trim_folds_trace_doubling_back_keeps_the_nearer_sheet() {
        // Along the strike, back, and along again, 40 and 80 m further down the dip:
        // swept down the dip 200 m the three passes lie on each other.
        let o = Orientation::from_dip_direction_deg(30.0, 90.0).unwrap();
        let tr = in_plane(
            o,
            &[(0.0, 0.0), (300.0, 40.0), (20.0, 80.0), (320.0, 120.0)],
            9.7,
        );
        let n = tr.len();
        let r = build_ribbon(
            &tr,
            &vec![o; n],
            &RibbonOptions::default().with_extent(Extent::DownDip(200.0)),
        )
        .unwrap();
        assert!(!r.folded_triangles.is_empty(), "the return pass faces away");
        assert!(!oracle_pairs(&r, o).is_empty());
        let rows = r.rows;
        let (t, rep) = trim_and_check(r, o, "doubling back");
        assert!(rep.area_removed > 0.0, "{rep:?}");
        // The third pass, nearest its trace in the overlap, keeps its first rows whole:
        // every column of it but its first (where the turn folds) has both triangles
        // next to its trace.
        let third = tr
            .iter()
            .position(|p| (p - tr[0]).dot(o.dip_vector()) > 80.0 + 1e-6)
            .unwrap();
        for c in third + 1..n - 1 {
            let kept = t
                .triangles
                .iter()
                .filter(|x| x[0].min(x[1]).min(x[2]) == c * rows)
                .count();
            assert_eq!(kept, 2, "column {c} of the third pass lost its first row");
        }
    }

    /// The doubling back of [`trim_folds_trace_doubling_back_keeps_the_nearer_sheet`]
    /// with its third pass `gap` m off the plane of `o` and its plane dipping `tilt`
    /// degrees more.
    fn lifted_doubling_back(o: Orientation, gap: f64, tilt: f64) -> (Vec<DVec3>, Vec<Orientation>) {
        let legs = [(0.0, 0.0), (300.0, 40.0), (20.0, 80.0), (320.0, 120.0)];
        let first = in_plane(o, &legs[..2], 9.7);
        let rest = in_plane(o, &legs[1..], 9.7);
        let third_from = first.len() - 1
            + rest
                .iter()
                .position(|p| (*p - first[0]).dot(o.dip_vector()) > 80.0 + 1e-6)
                .unwrap();
        let mut tr = first.clone();
        tr.extend_from_slice(&rest[1..]);
        let n = tr.len();
        let turned =
            Orientation::from_dip_direction_deg(o.dip_deg() + tilt, o.dip_direction_deg()).unwrap();
        let mut orients = vec![o; n];
        for c in third_from - 1..n {
            tr[c] += o.normal() * gap;
            orients[c] = turned;
        }
        (tr, orients)
    }

    #[test]
    fn trim_folds_keeps_distinct_sheets() {
        // The same doubling back, but the third pass lies `gap` m off the plane of the
        // first (along the normal), or in a plane turned by `tilt` degrees: only the
        // return pass (facing away) goes when the sheets are distinct.
        let o = Orientation::from_dip_direction_deg(30.0, 90.0).unwrap();
        for (gap, tilt, distinct) in [
            (15.0, 0.0, true),
            (1.0, 0.0, false),
            (0.0, 20.0, true),
            (0.0, 3.0, false),
        ] {
            let (tr, orients) = lifted_doubling_back(o, gap, tilt);
            let r = build_ribbon(
                &tr,
                &orients,
                &RibbonOptions::default().with_extent(Extent::DownDip(200.0)),
            )
            .unwrap();
            let away = r.folded_triangles.len();
            assert!(away > 0);
            let mut t = r.clone();
            let rep = trim_folds(&mut t);
            let ctx = format!("gap {gap} m, tilt {tilt} deg");
            assert_eq!(faces_away_count(&t), 0, "{ctx}");
            if distinct {
                assert_eq!(
                    rep.triangles_removed, away,
                    "{ctx}: only the back of the fold goes"
                );
            } else {
                assert!(
                    rep.triangles_removed > away,
                    "{ctx}: the overlapping sheets were not trimmed"
                );
            }
        }
    }

    #[test]
    fn trim_folds_leaves_unfolded_ribbons_bit_for_bit() {
        // A straight trace; a gently curving one across a fold whose dip direction
        // turns through 60 degrees along it; the valley V swept down the dip (its arms
        // run the same way along the strike, so they cover different ground).
        let o = Orientation::from_dip_direction_deg(40.0, 120.0).unwrap();
        let straight: Vec<DVec3> = (0..40)
            .map(|i| DVec3::new(500_000.0, 4_100_000.0 + 10.0 * i as f64, 300.0))
            .collect();
        let curve: Vec<DVec3> = (0..60)
            .map(|i| {
                let a = i as f64 / 59.0;
                DVec3::new(
                    500_000.0 + 800.0 * a,
                    4_100_000.0 + 150.0 * (3.0 * a).sin(),
                    300.0 + 20.0 * a,
                )
            })
            .collect();
        let turning: Vec<Orientation> = (0..60)
            .map(|i| {
                Orientation::from_dip_direction_deg(20.0 + 30.0 * i as f64 / 59.0, 150.0 + i as f64)
                    .unwrap()
            })
            .collect();
        let (v, vo) = valley_v();
        let cases: Vec<(Vec<DVec3>, Vec<Orientation>, Sweep, &str)> = vec![
            (straight.clone(), vec![o; 40], Sweep::DipVector, "straight"),
            (straight, vec![o; 40], Sweep::AcrossTrace, "straight across"),
            (curve.clone(), turning.clone(), Sweep::DipVector, "curve"),
            (curve, turning, Sweep::AcrossTrace, "curve across"),
            (
                v.clone(),
                vec![vo; v.len()],
                Sweep::DipVector,
                "valley V down the dip",
            ),
        ];
        for (tr, os, sweep, name) in cases {
            let r = build_ribbon(
                &tr,
                &os,
                &RibbonOptions::default()
                    .with_extent(Extent::Both {
                        up: 30.0,
                        down: 150.0,
                    })
                    .with_row_spacing(20.0)
                    .with_sweep(sweep),
            )
            .unwrap();
            assert!(r.folded_triangles.is_empty(), "{name}");
            let mut t = r.clone();
            let rep = trim_folds(&mut t);
            assert_eq!(rep, TrimReport::default(), "{name}");
            assert_eq!(t, r, "{name}");
        }
    }

    #[test]
    fn trim_folds_candidate_search_misses_no_pair() {
        // The R-tree self-join with grown boxes and the edge-neighbour shortcut find
        // exactly the pairs an all-pairs scan finds, facing-away triangles included.
        let (v, vo) = valley_v();
        let o = Orientation::from_dip_direction_deg(30.0, 90.0).unwrap();
        let z = in_plane(
            o,
            &[(0.0, 0.0), (300.0, 40.0), (20.0, 80.0), (320.0, 120.0)],
            9.7,
        );
        let bend: Vec<DVec3> = (0..=20)
            .map(|i| {
                let a = std::f64::consts::PI * i as f64 / 20.0;
                DVec3::new(50.0 * a.cos(), 50.0 * a.sin(), 0.0)
            })
            .collect();
        let gentle = Orientation::from_dip_direction_deg(5.0, 180.0).unwrap();
        // Sheets 2 m apart at 4 degrees: the boxes must be grown to meet.
        let (lifted, lifted_o) = lifted_doubling_back(o, 2.0, 4.0);
        let cases = [
            (v.clone(), vec![vo; v.len()], Sweep::AcrossTrace, "valley V"),
            (
                z.clone(),
                vec![o; z.len()],
                Sweep::DipVector,
                "doubling back",
            ),
            (
                lifted,
                lifted_o,
                Sweep::DipVector,
                "doubling back, lifted and tilted",
            ),
            (
                bend.clone(),
                vec![gentle; bend.len()],
                Sweep::AcrossTrace,
                "tight bend",
            ),
        ];
        for (tr, ors, sweep, name) in cases {
            let opts = RibbonOptions::default()
                .with_extent(Extent::DownDip(200.0))
                .with_row_spacing(40.0)
                .with_sweep(sweep);
            let r = build_ribbon(&tr, &ors, &opts).unwrap();
            let n = r.triangles.len();
            let mut normals = vec![DVec3::ZERO; n];
            let mut tol = vec![0.0; n];
            let mut live = vec![false; n];
            for (i, t) in r.triangles.iter().enumerate() {
                let [a, b, c] = t.map(|k| r.points[k]);
                let nrm = (b - a).cross(c - a);
                if nrm.length() > 0.0 {
                    live[i] = true;
                    normals[i] = nrm.normalize();
                    let v0 = t[0].min(t[1]).min(t[2]);
                    tol[i] = TRIM_MAX_SEPARATION * (r.points[v0 + 1] - r.points[v0]).length();
                }
            }
            let sum: DVec3 = normals.iter().sum();
            let cos_max = TRIM_MAX_ANGLE_DEG.to_radians().cos();
            let mut brute = Vec::new();
            for i in 0..n {
                for j in i + 1..n {
                    if live[i]
                        && live[j]
                        && overlap(
                            r.triangles[i].map(|k| r.points[k]),
                            r.triangles[j].map(|k| r.points[k]),
                            normals[i],
                            normals[j],
                            tol[i].min(tol[j]),
                            cos_max,
                        )
                    {
                        brute.push((i, j));
                    }
                }
            }
            assert!(
                brute.len() > 10,
                "{name}: only {} overlapping pairs",
                brute.len()
            );
            // Every broad phase, in the ribbon's own frame and in an arbitrary one.
            let frames = [
                Frame::new(sum, r.directions.iter().sum()),
                Frame::new(DVec3::new(0.3, -0.5, 0.8), DVec3::X),
            ];
            for (f, frame) in frames.into_iter().enumerate() {
                for broad in [Broad::Auto, Broad::Sweep, Broad::Tree] {
                    let mut fast = super::overlapping_pairs(
                        &r.triangles,
                        &r.points,
                        &normals,
                        &tol,
                        frame,
                        broad,
                        |i| live[i],
                    );
                    fast.sort_unstable();
                    assert_eq!(fast, brute, "{name}, frame {f}, {broad:?}");
                }
            }
        }
    }
}
