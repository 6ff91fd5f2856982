//! Solidifying a ribbon: a closed slab of constant thickness on its way-up side.
//!
//! A ribbon is a surface: seen in a 3D viewer its two sides look alike, so an overturned
//! or refolded limb is hard to tell from an upright one. Giving it a thickness on the
//! side its beds young towards shows the topology at a glance: the slab sits above an
//! upright limb and below an overturned one.
//!
//! The slab's **bottom** is the ribbon itself (its used vertices), its **top** the same
//! vertices moved by `thickness` along their column's way-up normal, and its **walls**
//! close every boundary edge of the ribbon (an edge used by exactly one triangle), so any
//! subset of a ribbon's triangles — several pieces, holes, pieces touching at a vertex —
//! gives a closed, consistently oriented surface with every triangle facing outward.

use std::collections::HashMap;

use glam::DVec3;

use super::{Ribbon, RibbonError};

/// A closed triangulated surface: the boundary of a solidified ribbon.
///
/// From [`solidify`], `points[..n]` are the ribbon's used vertices (in the order of their
/// indices in the ribbon; a vertex where pieces of the ribbon touch at that vertex only
/// appears once per piece) and `points[n..]` the same vertices moved to the top, in the
/// same order; triangles face outward.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Solid {
    /// Vertices, metres.
    pub points: Vec<DVec3>,
    /// Triangles as indices into `points`, counter-clockwise seen from outside.
    pub triangles: Vec<[usize; 3]>,
}

impl Solid {
    /// The enclosed volume in cubic metres, by the divergence theorem: the sum over the
    /// triangles of the signed volumes of the tetrahedra they span with a reference
    /// point. Positive when the triangles face outward, negative when they all face
    /// inward; meaningful only for a closed surface (see [`Solid::is_closed`]).
    ///
    /// The reference point is the centre of the bounding box, so that UTM-sized
    /// coordinates (northings near 1e7 m) lose no digits to cancellation.
    pub fn volume(&self) -> f64 {
        let Some(&first) = self.points.first() else {
            return 0.0;
        };
        let (lo, hi) = self
            .points
            .iter()
            .fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
        let c = (lo + hi) * 0.5;
        let mut six_v = 0.0;
        for t in &self.triangles {
            let (Some(a), Some(b), Some(d)) = (
                self.points.get(t[0]),
                self.points.get(t[1]),
                self.points.get(t[2]),
            ) else {
                continue;
            };
            six_v += (*a - c).dot((*b - c).cross(*d - c));
        }
        six_v / 6.0
    }

    /// True when the surface is closed and consistently oriented: every triangle has
    /// three distinct, existing vertices, every directed edge `(u, v)` occurs in exactly
    /// one triangle and its reverse `(v, u)` in exactly one other — so every undirected
    /// edge is shared by exactly two triangles which traverse it in opposite directions.
    /// An empty surface counts as closed.
    pub fn is_closed(&self) -> bool {
        let n = self.points.len();
        let mut directed: HashMap<(usize, usize), u32> =
            HashMap::with_capacity(3 * self.triangles.len());
        for t in &self.triangles {
            if t.iter().any(|&v| v >= n) || t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                return false;
            }
            for k in 0..3 {
                let e = (t[k], t[(k + 1) % 3]);
                let count = directed.entry(e).or_insert(0);
                *count += 1;
                if *count > 1 {
                    return false;
                }
            }
        }
        directed
            .keys()
            .all(|&(u, v)| directed.contains_key(&(v, u)))
    }
}

/// Why a ribbon's triangle cannot be used, for the caller to wrap into an error.
pub(crate) struct TriangleFault {
    /// Index of the triangle in `ribbon.triangles`.
    pub triangle: usize,
    /// What is wrong with it.
    pub reason: String,
}

impl TriangleFault {
    pub(crate) fn into_error(self) -> RibbonError {
        RibbonError::InvalidTriangle {
            triangle: self.triangle,
            reason: self.reason,
        }
    }
}

/// Check that every triangle of `ribbon` names three distinct vertices that exist and
/// whose columns have an orientation; return, for every vertex, whether a triangle
/// uses it.
pub(crate) fn used_vertices(ribbon: &Ribbon) -> Result<Vec<bool>, TriangleFault> {
    let n = ribbon.points.len();
    let mut used = vec![false; n];
    for (i, t) in ribbon.triangles.iter().enumerate() {
        for &v in t {
            if v >= n {
                return Err(TriangleFault {
                    triangle: i,
                    reason: format!("{t:?} names vertex {v}, but the ribbon has {n} vertices"),
                });
            }
            let column = v.checked_div(ribbon.rows).unwrap_or(usize::MAX);
            if column >= ribbon.orientations.len() {
                return Err(TriangleFault {
                    triangle: i,
                    reason: format!(
                        "{t:?} names vertex {v} of column {column}, but the ribbon has {} \
                         orientations ({} rows)",
                        ribbon.orientations.len(),
                        ribbon.rows
                    ),
                });
            }
            used[v] = true;
        }
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            return Err(TriangleFault {
                triangle: i,
                reason: format!("{t:?} repeats a vertex"),
            });
        }
    }
    Ok(used)
}

/// Solidify a ribbon: the closed slab `thickness` metres thick on the ribbon's way-up
/// side.
///
/// A ribbon is a surface whose two sides look alike in a 3D viewer, so an overturned or
/// refolded limb is hard to tell from an upright one; a slab on the side the beds young
/// towards shows it at a glance: it sits above an upright limb and below an overturned
/// one.
///
/// The bottom is the ribbon's used vertices (vertices no triangle uses are left out),
/// facing away from the way-up; the top is each of them moved by `thickness` times its
/// column's unit way-up normal, facing the way-up; a wall of two triangles closes each
/// boundary edge (a vertex where pieces of the ribbon touch at that vertex only is
/// emitted once per piece, so the walls meeting there stay apart). Every triangle faces
/// outward, and the result is closed ([`Solid::is_closed`]) for any subset of the
/// ribbon's triangles, so ribbons trimmed of their folds solidify too.
///
/// For a planar ribbon the volume is the ribbon's area times `thickness` (up to the
/// rounding of the coordinates). Folded triangles (those facing away from the way-up,
/// see [`Ribbon::folded_triangles`]) give pieces of slab turned inside out, which count
/// negatively in [`Solid::volume`]; where the slab is thicker than the radius of a
/// bend on its way-up side, the top crosses itself there. Neither stops the surface
/// being closed.
/// A ribbon with no triangles gives an empty solid.
///
/// Errors: [`RibbonError::InvalidOption`] unless `thickness` is finite and positive;
/// [`RibbonError::InvalidTriangle`] for a triangle naming a vertex the ribbon
/// does not have, or repeating one, or for an edge that is traversed twice in the
/// same direction or shared by more than two triangles (not an oriented surface, so no
/// closed slab can be built on it).
///
/// ```
/// use georibbon::orient::Orientation;
/// use georibbon::ribbon::{build_ribbon, solidify, Extent, RibbonOptions};
/// use glam::DVec3;
/// // 300 m along strike, 100 m down a 40-degree dip, 10 m thick.
/// let trace: Vec<DVec3> = (0..4).map(|i| DVec3::new(0.0, 100.0 * i as f64, 0.0)).collect();
/// let o = Orientation::from_dip_direction_deg(40.0, 90.0)?;
/// let ribbon = build_ribbon(&trace, &[o; 4], &RibbonOptions::default().with_extent(Extent::DownDip(100.0)))?;
/// let solid = solidify(&ribbon, 10.0)?;
/// assert!(solid.is_closed());
/// assert!((solid.volume() - 300.0 * 100.0 * 10.0).abs() < 1e-6);
/// # Ok::<_, georibbon::Error>(())
/// ```
pub fn solidify(ribbon: &Ribbon, thickness: f64) -> Result<Solid, RibbonError> {
    if !thickness.is_finite() || thickness <= 0.0 {
        return Err(RibbonError::InvalidOption {
            option: "thickness",
            value: thickness.to_string(),
            reason: "must be a finite thickness > 0 metres",
        });
    }
    used_vertices(ribbon).map_err(TriangleFault::into_error)?;
    let tris = &ribbon.triangles;
    // Directed edges of the ribbon (as wound, facing the way-up), each with the corner
    // (3 * triangle + k) it starts from.
    let mut directed: HashMap<(usize, usize), usize> = HashMap::with_capacity(3 * tris.len());
    for (i, t) in tris.iter().enumerate() {
        for k in 0..3 {
            let e = (t[k], t[(k + 1) % 3]);
            if directed.insert(e, 3 * i + k).is_some() {
                return Err(RibbonError::InvalidTriangle {
                    triangle: i,
                    reason: format!(
                        "{t:?} traverses the edge from vertex {} to {} in the same direction                          as another triangle (the triangles are not consistently wound, or                          more than two share the edge)",
                        e.0, e.1
                    ),
                });
            }
        }
    }
    // Corners of the triangles around one vertex that are linked through shared edges
    // form a fan; each fan becomes one vertex of the solid. A vertex where two pieces
    // of the ribbon touch only at that vertex thus gets one copy per piece, so that the
    // walls meeting there do not share their vertical edge four ways.
    let next = |c: usize| 3 * (c / 3) + (c % 3 + 1) % 3;
    let mut fans = Fans((0..3 * tris.len()).collect());
    for (&(u, w), &c) in &directed {
        if let Some(&d) = directed.get(&(w, u)) {
            // c starts at u and d ends there; d starts at w and c ends there.
            fans.join(c, next(d));
            fans.join(next(c), d);
        }
    }
    let vertex_of = |c: usize| tris[c / 3][c % 3];
    let mut corners: Vec<usize> = (0..3 * tris.len()).collect();
    corners.sort_unstable_by_key(|&c| (vertex_of(c), c));
    let mut fan_index = vec![usize::MAX; 3 * tris.len()];
    let mut bottom = Vec::new();
    for &c in &corners {
        let root = fans.root(c);
        if fan_index[root] == usize::MAX {
            fan_index[root] = bottom.len();
            bottom.push(vertex_of(c));
        }
    }
    let id = |fans: &mut Fans, c: usize| fan_index[fans.root(c)];
    let n = bottom.len();
    let mut points = Vec::with_capacity(2 * n);
    points.extend(bottom.iter().map(|&v| ribbon.points[v]));
    points.extend(bottom.iter().map(|&v| {
        let normal = ribbon.orientations[v / ribbon.rows].normal();
        ribbon.points[v] + normal * thickness
    }));
    let faces: Vec<[usize; 3]> = (0..tris.len())
        .map(|i| {
            [
                id(&mut fans, 3 * i),
                id(&mut fans, 3 * i + 1),
                id(&mut fans, 3 * i + 2),
            ]
        })
        .collect();
    let mut boundary: Vec<(usize, usize)> = Vec::new();
    for (&(u, w), &c) in &directed {
        if !directed.contains_key(&(w, u)) {
            boundary.push((id(&mut fans, c), id(&mut fans, next(c))));
        }
    }
    // Sorted, so the output does not depend on the hash map's order.
    boundary.sort_unstable();
    let mut triangles = Vec::with_capacity(2 * faces.len() + 2 * boundary.len());
    for t in &faces {
        // Bottom faces away from the way-up: reversed winding.
        triangles.push([t[0], t[2], t[1]]);
        // Top faces the way-up: the ribbon's winding.
        triangles.push([t[0] + n, t[1] + n, t[2] + n]);
    }
    for (a, b) in boundary {
        // The top traverses a' -> b', the bottom b -> a; the wall takes a -> b and
        // b' -> a', which orients it consistently with both, hence outward.
        triangles.push([a, b, b + n]);
        triangles.push([a, b + n, a + n]);
    }
    Ok(Solid { points, triangles })
}

/// Union-find over triangle corners.
struct Fans(Vec<usize>);

impl Fans {
    fn root(&mut self, mut c: usize) -> usize {
        while self.0[c] != c {
            self.0[c] = self.0[self.0[c]];
            c = self.0[c];
        }
        c
    }
    fn join(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.root(a), self.root(b));
        self.0[ra.max(rb)] = ra.min(rb);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(origin: DVec3, side: f64) -> Solid {
        let points = (0..8)
            .map(|i| {
                origin
                    + DVec3::new(
                        (i & 1) as f64 * side,
                        ((i >> 1) & 1) as f64 * side,
                        ((i >> 2) & 1) as f64 * side,
                    )
            })
            .collect();
        // Outward-facing quads (counter-clockwise seen from outside), split in two.
        let quads = [
            [0, 2, 3, 1], // z = 0, facing -z
            [4, 5, 7, 6], // z = 1, facing +z
            [0, 1, 5, 4], // y = 0, facing -y
            [2, 6, 7, 3], // y = 1, facing +y
            [0, 4, 6, 2], // x = 0, facing -x
            [1, 3, 7, 5], // x = 1, facing +x
        ];
        let triangles = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        Solid { points, triangles }
    }

    #[test]
    fn solid_volume_of_a_cube_at_utm_coordinates() {
        for (origin, side) in [
            (DVec3::ZERO, 1.0),
            (DVec3::new(500_000.0, 6_500_000.0, 1200.0), 3.0),
            (DVec3::new(-7.0, 2.0, -3.0), 0.01),
        ] {
            let c = cube(origin, side);
            assert!(c.is_closed(), "cube at {origin} not closed");
            let want = side.powi(3);
            let got = c.volume();
            assert!(
                ((got - want) / want).abs() < 1e-9,
                "cube of side {side} at {origin}: volume {got}, want {want}"
            );
            // Turned inside out: the same volume, negative.
            let inv = Solid {
                points: c.points.clone(),
                triangles: c.triangles.iter().map(|t| [t[0], t[2], t[1]]).collect(),
            };
            assert!(inv.is_closed());
            assert!(((inv.volume() + want) / want).abs() < 1e-9);
        }
    }

    #[test]
    fn solid_is_closed_rejects_open_inconsistent_and_bad_meshes() {
        let c = cube(DVec3::ZERO, 1.0);
        let mut open = c.clone();
        open.triangles.pop();
        assert!(!open.is_closed(), "a missing triangle leaves a hole");
        let mut flipped = c.clone();
        flipped.triangles[0].swap(1, 2);
        assert!(!flipped.is_closed(), "one triangle wound the wrong way");
        let mut doubled = c.clone();
        let extra = doubled.triangles[0];
        doubled.triangles.push([extra[0], extra[2], extra[1]]);
        doubled.triangles.push(extra);
        assert!(!doubled.is_closed(), "an edge shared by four triangles");
        let mut bad = c.clone();
        bad.triangles[0][0] = 8;
        assert!(!bad.is_closed(), "a vertex out of range");
        let mut degenerate = c;
        degenerate.triangles[0] = [0, 0, 1];
        assert!(!degenerate.is_closed(), "a repeated vertex");
        assert!(Solid::default().is_closed());
        assert_eq!(Solid::default().volume(), 0.0);
    }
}
