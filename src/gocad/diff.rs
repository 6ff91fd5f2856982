//! Semantic comparison of GOCAD objects, for golden-file tests: objects are paired by
//! kind and name, vertices by position (within a tolerance, so renumbered or reordered
//! copies agree), and topology, properties, header and CRS are compared through that
//! pairing.

use std::collections::{BTreeMap, HashMap};
use std::fmt;

use glam::DVec3;
use rstar::primitives::GeomWithData;
use rstar::RTree;

use super::model::{Object, Property};

/// At most this many differences of one kind are listed per object; the rest are
/// counted in one summary line.
const MAX_LISTED: usize = 10;

/// One difference between two sets of objects.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Difference {
    /// `kind 'name'` of the object concerned, or empty for the file level.
    pub object: String,
    /// What differs.
    pub message: String,
}

impl fmt::Display for Difference {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.object.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "{}: {}", self.object, self.message)
        }
    }
}

struct Out {
    object: String,
    list: Vec<Difference>,
}

impl Out {
    fn push(&mut self, message: String) {
        self.list.push(Difference {
            object: self.object.clone(),
            message,
        });
    }
    /// Push up to `MAX_LISTED` of `items` and a count of the rest.
    fn push_many(&mut self, what: &str, items: Vec<String>) {
        let n = items.len();
        for m in items.into_iter().take(MAX_LISTED) {
            self.push(m);
        }
        if n > MAX_LISTED {
            self.push(format!("... and {} more {what}", n - MAX_LISTED));
        }
    }
}

/// Compare `a` with `b`.
///
/// Objects are paired by kind and name (in order, for repeated names). Within a pair:
/// header entries (as a key → value map), CRS, geology keywords; vertices within `tol`
/// metres (first in order, else by nearest position, so a renumbered or reordered copy
/// agrees); triangles as oriented cycles and segments as unordered pairs of matched
/// vertices (vertices at the same position within `tol` are interchangeable), so a
/// flipped triangle is reported as such; parts, `BSTONE`s and `BORDER`s; properties by
/// name, with element size, no-data value, unit, class and values within `tol`.
///
/// An empty result means the files agree.
pub fn diff(a: &[Object], b: &[Object], tol: f64) -> Vec<Difference> {
    // A tolerance beyond any coordinate range would overflow tol²; cap it.
    let tol = if tol.is_finite() {
        tol.clamp(0.0, 1e150)
    } else {
        0.0
    };
    let mut out = Out {
        object: String::new(),
        list: Vec::new(),
    };
    let key = |o: &Object| (o.kind(), o.name().to_string());
    let mut used = vec![false; b.len()];
    for oa in a {
        let found = b
            .iter()
            .enumerate()
            .find(|(j, ob)| !used[*j] && key(ob) == key(oa))
            .map(|(j, _)| j);
        match found {
            Some(j) => {
                used[j] = true;
                out.object = format!("{} '{}'", oa.kind(), oa.name());
                diff_object(oa, &b[j], tol, &mut out);
            }
            None => {
                out.object = String::new();
                out.push(format!("{} '{}' only in the first", oa.kind(), oa.name()));
            }
        }
    }
    out.object = String::new();
    for (j, ob) in b.iter().enumerate() {
        if !used[j] {
            out.push(format!("{} '{}' only in the second", ob.kind(), ob.name()));
        }
    }
    out.list
}

fn diff_object(a: &Object, b: &Object, tol: f64, out: &mut Out) {
    // Header: key -> value, order-insensitive.
    let ha: BTreeMap<&str, &str> = a
        .header()
        .entries
        .iter()
        .map(|(k, v)| (k.as_str(), v.as_str()))
        .collect();
    let hb: BTreeMap<&str, &str> = b
        .header()
        .entries
        .iter()
        .map(|(k, v)| (k.as_str(), v.as_str()))
        .collect();
    for (k, va) in &ha {
        match hb.get(k) {
            None => out.push(format!("header key '{k}' only in the first")),
            Some(vb) if vb != va => out.push(format!("header '{k}': '{va}' vs '{vb}'")),
            _ => {}
        }
    }
    for k in hb.keys() {
        if !ha.contains_key(k) {
            out.push(format!("header key '{k}' only in the second"));
        }
    }
    match (a.crs(), b.crs()) {
        (None, None) => {}
        (Some(_), None) => out.push("coordinate system only in the first".into()),
        (None, Some(_)) => out.push("coordinate system only in the second".into()),
        (Some(ca), Some(cb)) => {
            let fields: [(&str, String, String); 6] = [
                ("NAME", ca.name.clone(), cb.name.clone()),
                ("AXIS_NAME", ca.axis_name.join(" "), cb.axis_name.join(" ")),
                ("AXIS_UNIT", ca.axis_unit.join(" "), cb.axis_unit.join(" ")),
                (
                    "ZPOSITIVE",
                    ca.zpositive.as_str().into(),
                    cb.zpositive.as_str().into(),
                ),
                (
                    "PROJECTION",
                    format!("{:?}", ca.projection),
                    format!("{:?}", cb.projection),
                ),
                (
                    "DATUM",
                    format!("{:?}", ca.datum),
                    format!("{:?}", cb.datum),
                ),
            ];
            for (k, x, y) in fields {
                if x != y {
                    out.push(format!("CRS {k}: '{x}' vs '{y}'"));
                }
            }
            if ca.extra != cb.extra {
                out.push(format!("CRS other keys: {:?} vs {:?}", ca.extra, cb.extra));
            }
        }
    }
    let (ma, mb) = (a.meta(), b.meta());
    for (k, x, y) in [
        (
            "GEOLOGICAL_FEATURE",
            &ma.geological_feature,
            &mb.geological_feature,
        ),
        ("GEOLOGICAL_TYPE", &ma.geological_type, &mb.geological_type),
        (
            "STRATIGRAPHIC_POSITION",
            &ma.stratigraphic_position,
            &mb.stratigraphic_position,
        ),
    ] {
        if x != y {
            out.push(format!("{k}: {x:?} vs {y:?}"));
        }
    }
    if ma.class_headers != mb.class_headers {
        out.push("PROPERTY_CLASS_HEADER blocks differ".into());
    }
    if ma.extra_lines != mb.extra_lines {
        out.push(format!(
            "unmodelled lines differ ({} vs {})",
            ma.extra_lines.len(),
            mb.extra_lines.len()
        ));
    }

    // Vertices.
    let (pa, pb) = (a.points(), b.points());
    if pa.len() != pb.len() {
        out.push(format!("{} vertices vs {}", pa.len(), pb.len()));
    }
    let m = match_vertices(pa, pb, tol, out);

    // Topology, through the class of each vertex (coincident vertices of b share one).
    let class = coincident_classes(pb, tol);
    let map_a = |i: usize| m.map[i].map(|j| class[j]);
    match (a, b) {
        (Object::TSurf(ta), Object::TSurf(tb)) => {
            if ta.parts.len() != tb.parts.len() {
                out.push(format!(
                    "{} TFACE parts vs {}",
                    ta.parts.len(),
                    tb.parts.len()
                ));
            } else {
                for (k, (x, y)) in ta.parts.iter().zip(&tb.parts).enumerate() {
                    if x.triangles.len() != y.triangles.len() {
                        out.push(format!(
                            "TFACE {k}: {} triangles vs {}",
                            x.triangles.len(),
                            y.triangles.len()
                        ));
                    }
                }
            }
            let tris_b: Vec<[usize; 3]> = tb
                .parts
                .iter()
                .flat_map(|p| &p.triangles)
                .map(|t| t.map(|i| class[i]))
                .collect();
            let mut count: HashMap<[usize; 3], isize> = HashMap::new();
            for t in &tris_b {
                *count.entry(rotate(*t)).or_default() += 1;
            }
            let mut missing = Vec::new();
            let mut flipped = Vec::new();
            let mut unmatched_a = 0usize;
            for (n, t) in ta.parts.iter().flat_map(|p| &p.triangles).enumerate() {
                let Some(mapped) = t.iter().map(|&i| map_a(i)).collect::<Option<Vec<_>>>() else {
                    unmatched_a += 1;
                    continue;
                };
                let c = rotate([mapped[0], mapped[1], mapped[2]]);
                match count.get_mut(&c) {
                    Some(k) if *k > 0 => *k -= 1,
                    _ => {
                        let r = rotate([c[0], c[2], c[1]]);
                        match count.get_mut(&r) {
                            Some(k) if *k > 0 => {
                                *k -= 1;
                                flipped.push(format!(
                                    "triangle {n} {:?} is flipped (opposite winding) in the second",
                                    t
                                ));
                            }
                            _ => missing.push(format!("triangle {n} {t:?} not in the second")),
                        }
                    }
                }
            }
            out.push_many("flipped triangles", flipped);
            out.push_many("missing triangles", missing);
            if unmatched_a > 0 {
                out.push(format!("{unmatched_a} triangles use unmatched vertices"));
            }
            let extra: isize = count.values().filter(|&&k| k > 0).sum();
            if extra > 0 && unmatched_a == 0 {
                out.push(format!("{extra} triangles only in the second"));
            }
            let bs_a: Vec<Option<usize>> = {
                let mut v: Vec<_> = ta.bstones.iter().map(|&i| map_a(i)).collect();
                v.sort();
                v
            };
            let bs_b: Vec<Option<usize>> = {
                let mut v: Vec<_> = tb.bstones.iter().map(|&i| Some(class[i])).collect();
                v.sort();
                v
            };
            if bs_a != bs_b {
                out.push(format!(
                    "BSTONEs differ ({} vs {})",
                    ta.bstones.len(),
                    tb.bstones.len()
                ));
            }
            let mut br_a: Vec<_> = ta
                .borders
                .iter()
                .map(|x| (map_a(x.from), map_a(x.to)))
                .collect();
            let mut br_b: Vec<_> = tb
                .borders
                .iter()
                .map(|x| (Some(class[x.from]), Some(class[x.to])))
                .collect();
            br_a.sort();
            br_b.sort();
            if br_a != br_b {
                out.push(format!(
                    "BORDERs differ ({} vs {})",
                    ta.borders.len(),
                    tb.borders.len()
                ));
            }
        }
        (Object::PLine(la), Object::PLine(lb)) => {
            if la.parts.len() != lb.parts.len() {
                out.push(format!(
                    "{} ILINE parts vs {}",
                    la.parts.len(),
                    lb.parts.len()
                ));
            }
            let mut count: HashMap<[usize; 2], isize> = HashMap::new();
            for s in lb.parts.iter().flat_map(|p| &p.segments) {
                let s = s.map(|i| class[i]);
                *count.entry([s[0].min(s[1]), s[0].max(s[1])]).or_default() += 1;
            }
            let mut missing = Vec::new();
            for (n, s) in la.parts.iter().flat_map(|p| &p.segments).enumerate() {
                let (Some(x), Some(y)) = (map_a(s[0]), map_a(s[1])) else {
                    missing.push(format!("segment {n} {s:?} uses unmatched vertices"));
                    continue;
                };
                match count.get_mut(&[x.min(y), x.max(y)]) {
                    Some(k) if *k > 0 => *k -= 1,
                    _ => missing.push(format!("segment {n} {s:?} not in the second")),
                }
            }
            out.push_many("missing segments", missing);
            let extra: isize = count.values().filter(|&&k| k > 0).sum();
            if extra > 0 {
                out.push(format!("{extra} segments only in the second"));
            }
        }
        _ => {}
    }

    diff_properties(a.properties(), b.properties(), &m, tol, out);
}

/// Rotate an oriented triangle so its smallest index comes first.
fn rotate(t: [usize; 3]) -> [usize; 3] {
    let k = (0..3).min_by_key(|&k| t[k]).unwrap_or(0);
    [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
}

struct Matching {
    /// For each vertex of a, its vertex in b.
    map: Vec<Option<usize>>,
}

/// Euclidean distance within `tol` (false for non-finite points).
fn within(p: DVec3, q: DVec3, tol: f64) -> bool {
    p.distance(q) <= tol
}

fn match_vertices(pa: &[DVec3], pb: &[DVec3], tol: f64, out: &mut Out) -> Matching {
    // Same order (the common case): identity.
    if pa.len() == pb.len() && pa.iter().zip(pb).all(|(p, q)| within(*p, *q, tol)) {
        return Matching {
            map: (0..pa.len()).map(Some).collect(),
        };
    }
    // By position: each a vertex takes the nearest unused b vertex within tol.
    let tree = finite_tree(pb);
    let mut used = vec![false; pb.len()];
    let mut map = vec![None; pa.len()];
    let mut unmatched = Vec::new();
    for (i, p) in pa.iter().enumerate() {
        let mut best: Option<(f64, usize)> = None;
        if !p.is_finite() {
            unmatched.push(i);
            continue;
        }
        for c in tree.locate_within_distance(p.to_array(), tol * tol) {
            let j = c.data;
            if used[j] {
                continue;
            }
            let d = p.distance_squared(pb[j]);
            if best.is_none_or(|(bd, bj)| d < bd || (d == bd && j < bj)) {
                best = Some((d, j));
            }
        }
        match best {
            Some((_, j)) => {
                used[j] = true;
                map[i] = Some(j);
            }
            None => unmatched.push(i),
        }
    }
    // Report: with equal counts and few mismatches in order, as moved vertices.
    if pa.len() == pb.len() && !unmatched.is_empty() {
        let moved: Vec<usize> = (0..pa.len())
            .filter(|&i| !within(pa[i], pb[i], tol))
            .collect();
        if moved.len() <= unmatched.len().max(1) * 2 {
            let msgs = moved
                .iter()
                .map(|&i| {
                    format!(
                        "vertex {i} moved by {:.6e} m: ({}, {}, {}) vs ({}, {}, {})",
                        pa[i].distance(pb[i]),
                        pa[i].x,
                        pa[i].y,
                        pa[i].z,
                        pb[i].x,
                        pb[i].y,
                        pb[i].z
                    )
                })
                .collect();
            out.push_many("moved vertices", msgs);
            return Matching {
                map: (0..pa.len()).map(Some).collect(),
            };
        }
    }
    let msgs = unmatched
        .iter()
        .map(|&i| {
            let near = tree
                .nearest_neighbor(&pa[i].to_array())
                .map(|c| pa[i].distance(pb[c.data]));
            match near {
                Some(d) => format!(
                    "vertex {i} ({}, {}, {}) has no counterpart within {tol} m (nearest {d:.6e} m)",
                    pa[i].x, pa[i].y, pa[i].z
                ),
                None => format!("vertex {i} has no counterpart (second has no vertices)"),
            }
        })
        .collect();
    out.push_many("unmatched vertices", msgs);
    Matching { map }
}

/// An R-tree of the finite points of `p` (non-finite ones never match anything).
fn finite_tree(p: &[DVec3]) -> RTree<GeomWithData<[f64; 3], usize>> {
    RTree::bulk_load(
        p.iter()
            .enumerate()
            .filter(|(_, q)| q.is_finite())
            .map(|(j, q)| GeomWithData::new(q.to_array(), j))
            .collect(),
    )
}

/// For each vertex of `p`, the smallest index of a vertex at the same position
/// (within `tol`).
fn coincident_classes(p: &[DVec3], tol: f64) -> Vec<usize> {
    let tree = finite_tree(p);
    p.iter()
        .enumerate()
        .map(|(i, q)| {
            if !q.is_finite() {
                return i;
            }
            tree.locate_within_distance(q.to_array(), tol * tol)
                .map(|c| c.data)
                .min()
                .unwrap_or(i)
        })
        .collect()
}

fn diff_properties(a: &[Property], b: &[Property], m: &Matching, tol: f64, out: &mut Out) {
    for pa in a {
        let Some(pb) = b.iter().find(|p| p.name == pa.name) else {
            out.push(format!("property '{}' only in the first", pa.name));
            continue;
        };
        let n = &pa.name;
        if pa.esize != pb.esize {
            out.push(format!(
                "property '{n}': esize {} vs {}",
                pa.esize, pb.esize
            ));
            continue;
        }
        if pa.no_data != pb.no_data {
            out.push(format!(
                "property '{n}': no-data {:?} vs {:?}",
                pa.no_data, pb.no_data
            ));
        }
        for (what, x, y) in [
            ("unit", &pa.unit, &pb.unit),
            ("class", &pa.class, &pb.class),
            ("kind", &pa.kind, &pb.kind),
        ] {
            if x != y {
                out.push(format!("property '{n}': {what} {x:?} vs {y:?}"));
            }
        }
        let mut bad = Vec::new();
        for (i, j) in m.map.iter().enumerate() {
            let Some(j) = *j else { continue };
            let (Some(va), Some(vb)) = (pa.get(i), pb.get(j)) else {
                continue;
            };
            if va
                .iter()
                .zip(vb)
                .any(|(x, y)| !((x - y).abs() <= tol || x == y))
            {
                bad.push(format!("property '{n}' vertex {i}: {va:?} vs {vb:?}"));
            }
        }
        out.push_many("property value differences", bad);
    }
    for pb in b {
        if !a.iter().any(|p| p.name == pb.name) {
            out.push(format!("property '{}' only in the second", pb.name));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gocad::TSurf;

    fn square() -> TSurf {
        TSurf::from_triangles(
            "sq",
            vec![DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y],
            vec![[0, 1, 2], [0, 2, 3]],
        )
    }

    #[test]
    fn diff_identical_is_empty_and_reordered_agrees() {
        let a = square();
        assert!(diff(&[a.clone().into()], &[a.clone().into()], 0.0).is_empty());
        // Reverse the vertex order and renumber the triangles accordingly.
        let mut b = a.clone();
        b.points.reverse();
        for t in &mut b.parts[0].triangles {
            *t = t.map(|i| 3 - i);
        }
        let d = diff(&[a.into()], &[b.into()], 0.0);
        assert!(d.is_empty(), "{d:?}");
    }

    #[test]
    fn diff_flipped_triangle_reported() {
        let a = square();
        let mut b = a.clone();
        b.parts[0].triangles[1] = [0, 3, 2];
        let d = diff(&[a.into()], &[b.into()], 0.0);
        assert_eq!(d.len(), 1, "{d:?}");
        assert!(d[0].message.contains("flipped"), "{}", d[0]);
    }

    #[test]
    fn diff_moved_vertex_within_and_beyond_tol() {
        let a = square();
        let mut b = a.clone();
        b.points[2].z += 0.01;
        assert!(diff(&[a.clone().into()], &[b.clone().into()], 0.02).is_empty());
        let d = diff(&[a.into()], &[b.into()], 0.001);
        assert!(
            d.iter().any(|x| x.message.contains("vertex 2 moved")),
            "{d:?}"
        );
    }

    #[test]
    fn diff_non_finite_points_do_not_panic() {
        let a = square();
        let mut b = a.clone();
        b.points[1].x = f64::NAN;
        let d = diff(&[a.into()], &[b.into()], 0.0);
        assert!(!d.is_empty());
    }
}
