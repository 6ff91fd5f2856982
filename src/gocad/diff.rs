//! Semantic comparison of GOCAD objects, for golden-file tests: objects are paired by
//! kind and name, vertices by position (within a tolerance, so renumbered or reordered
//! copies agree), and topology, properties, header and CRS are compared through that
//! pairing.

use std::collections::{BTreeMap, HashMap};
use std::fmt;

use glam::DVec3;
use rstar::primitives::GeomWithData;
use rstar::RTree;

use super::model::{Metadata, Object, Property, PropertyClassHeader, Regions};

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

/// What [`diff_with`] compares and how closely.
#[derive(Debug, Clone, PartialEq, Default)]
#[non_exhaustive]
pub struct DiffOptions {
    /// Tolerance in metres for vertex positions (and property values). Default 0.
    pub tol: f64,
    /// Skip what is not geometry: header entries, geology keywords, property class
    /// headers, unmodelled lines, `REGION` lines and atom-region indicators,
    /// `BSTONE`/`BORDER`, and the property declarations other than element size and
    /// no-data value (unit, class, kind, subclass, legal range). The coordinate system,
    /// vertices, parts, triangles, segments and property values are still compared.
    pub ignore_metadata: bool,
}

impl DiffOptions {
    /// Set the tolerance in metres.
    pub fn with_tol(mut self, tol: f64) -> Self {
        self.tol = tol;
        self
    }
    /// Skip the metadata (see [`DiffOptions::ignore_metadata`]).
    pub fn with_ignore_metadata(mut self, yes: bool) -> Self {
        self.ignore_metadata = yes;
        self
    }
}

/// Compare `a` with `b`, everything, within `tol` metres: [`diff_with`] with
/// [`DiffOptions::with_tol`].
pub fn diff(a: &[Object], b: &[Object], tol: f64) -> Vec<Difference> {
    diff_with(a, b, &DiffOptions::default().with_tol(tol))
}

/// Compare `a` with `b`.
///
/// Objects are paired by kind and name (in order, for repeated names). Within a pair:
/// header entries (as a key → value map), CRS, geology keywords, property class
/// headers (by class name, entry by entry), unmodelled lines; vertices within `tol`
/// metres (first in order, else by nearest position, so a renumbered or reordered copy
/// agrees); triangles as oriented cycles and segments as unordered pairs of matched
/// vertices (vertices at the same position within `tol` are interchangeable), so a
/// flipped triangle is reported as such; parts, `BSTONE`s and `BORDER`s; `REGION`
/// lines and atom-region indicators; properties by name, with element size, no-data
/// value, unit, class, kind, subclass, legal range and values within `tol`.
/// [`DiffOptions::ignore_metadata`] leaves out what is not geometry.
///
/// Messages speak GOCAD ids: a vertex is named by its 1-based place in the object's
/// file order (`vertex 3`), which is its `VRTX` id in files georibbon writes (ids
/// 1, 2, ... in order); triangles and segments by their 1-based number and their
/// `TRGL`/`SEG` line in those ids (`triangle 1 (TRGL 1 2 3)`).
///
/// An empty result means the files agree.
pub fn diff_with(a: &[Object], b: &[Object], opts: &DiffOptions) -> Vec<Difference> {
    // A tolerance beyond any coordinate range would overflow tol²; cap it.
    let tol = if opts.tol.is_finite() {
        opts.tol.clamp(0.0, 1e150)
    } else {
        0.0
    };
    let meta = !opts.ignore_metadata;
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
                diff_object(oa, &b[j], tol, meta, &mut out);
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

/// `TRGL a b c` / `SEG a b` in 1-based ids.
fn element(kw: &str, v: &[usize]) -> String {
    let mut s = kw.to_string();
    for i in v {
        s.push_str(&format!(" {}", i + 1));
    }
    s
}

fn diff_object(a: &Object, b: &Object, tol: f64, meta: bool, out: &mut Out) {
    if meta {
        diff_header(a, b, out);
    }
    diff_crs(a, b, out);
    if meta {
        diff_meta(a.meta(), b.meta(), out);
    }
    diff_geometry(a, b, tol, meta, out);
}

fn diff_header(a: &Object, b: &Object, out: &mut Out) {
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
}

fn diff_crs(a: &Object, b: &Object, out: &mut Out) {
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
}

fn diff_meta(ma: &Metadata, mb: &Metadata, out: &mut Out) {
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
    diff_class_headers(&ma.class_headers, &mb.class_headers, out);
    let only = |x: &[String], y: &[String]| -> Vec<String> {
        x.iter().filter(|l| !y.contains(l)).cloned().collect()
    };
    let (oa, ob) = (
        only(&ma.extra_lines, &mb.extra_lines),
        only(&mb.extra_lines, &ma.extra_lines),
    );
    out.push_many(
        "unmodelled lines only in the first",
        oa.iter()
            .map(|l| format!("unmodelled line only in the first: `{l}`"))
            .collect(),
    );
    out.push_many(
        "unmodelled lines only in the second",
        ob.iter()
            .map(|l| format!("unmodelled line only in the second: `{l}`"))
            .collect(),
    );
    if oa.is_empty() && ob.is_empty() && ma.extra_lines != mb.extra_lines {
        out.push("unmodelled lines in another order".into());
    }
}

/// Class headers by name; entries by key (in order when a key is repeated).
fn diff_class_headers(a: &[PropertyClassHeader], b: &[PropertyClassHeader], out: &mut Out) {
    for ca in a {
        let Some(cb) = b.iter().find(|c| c.name == ca.name) else {
            out.push(format!(
                "PROPERTY_CLASS_HEADER '{}' only in the first",
                ca.name
            ));
            continue;
        };
        let n = &ca.name;
        for (k, va) in &ca.entries {
            match cb.entries.iter().find(|(kb, _)| kb == k) {
                None => out.push(format!(
                    "PROPERTY_CLASS_HEADER '{n}': key '{k}' only in the first"
                )),
                Some((_, vb)) if vb != va => out.push(format!(
                    "PROPERTY_CLASS_HEADER '{n}' '{k}': '{va}' vs '{vb}'"
                )),
                _ => {}
            }
        }
        for (k, _) in &cb.entries {
            if !ca.entries.iter().any(|(ka, _)| ka == k) {
                out.push(format!(
                    "PROPERTY_CLASS_HEADER '{n}': key '{k}' only in the second"
                ));
            }
        }
    }
    for cb in b {
        if !a.iter().any(|c| c.name == cb.name) {
            out.push(format!(
                "PROPERTY_CLASS_HEADER '{}' only in the second",
                cb.name
            ));
        }
    }
}

fn diff_geometry(a: &Object, b: &Object, tol: f64, meta: bool, out: &mut Out) {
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
                            "TFACE {}: {} triangles vs {}",
                            k + 1,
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
                                    "triangle {} ({}) is flipped (opposite winding) in the second",
                                    n + 1,
                                    element("TRGL", t)
                                ));
                            }
                            _ => missing.push(format!(
                                "triangle {} ({}) not in the second",
                                n + 1,
                                element("TRGL", t)
                            )),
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
            if meta {
                diff_marks(ta, tb, &map_a, &class, out);
                diff_regions(
                    ta.regions.as_ref(),
                    tb.regions.as_ref(),
                    &map_a,
                    &class,
                    out,
                );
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
                    missing.push(format!(
                        "segment {} ({}) uses unmatched vertices",
                        n + 1,
                        element("SEG", s)
                    ));
                    continue;
                };
                match count.get_mut(&[x.min(y), x.max(y)]) {
                    Some(k) if *k > 0 => *k -= 1,
                    _ => missing.push(format!(
                        "segment {} ({}) not in the second",
                        n + 1,
                        element("SEG", s)
                    )),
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

    diff_properties(a.properties(), b.properties(), &m, tol, meta, out);
}

/// `BSTONE`s and `BORDER`s through the vertex matching, named by 1-based ids of the
/// object they are in.
fn diff_marks(
    ta: &super::model::TSurf,
    tb: &super::model::TSurf,
    map_a: &dyn Fn(usize) -> Option<usize>,
    class: &[usize],
    out: &mut Out,
) {
    // Multisets of matched classes; what is left over on either side is reported.
    let mut count: HashMap<Option<usize>, isize> = HashMap::new();
    for &i in &tb.bstones {
        *count.entry(Some(class[i])).or_default() += 1;
    }
    let mut only_a = Vec::new();
    for &i in &ta.bstones {
        match count.get_mut(&map_a(i)) {
            Some(k) if *k > 0 => *k -= 1,
            _ => only_a.push(format!("BSTONE {} only in the first", i + 1)),
        }
    }
    out.push_many("BSTONEs only in the first", only_a);
    let mut only_b = Vec::new();
    for &i in &tb.bstones {
        if let Some(k) = count.get_mut(&Some(class[i])) {
            if *k > 0 {
                *k -= 1;
                only_b.push(format!("BSTONE {} only in the second", i + 1));
            }
        }
    }
    out.push_many("BSTONEs only in the second", only_b);
    let mut count: HashMap<(Option<usize>, Option<usize>), isize> = HashMap::new();
    for x in &tb.borders {
        *count
            .entry((Some(class[x.from]), Some(class[x.to])))
            .or_default() += 1;
    }
    let mut only_a = Vec::new();
    for x in &ta.borders {
        match count.get_mut(&(map_a(x.from), map_a(x.to))) {
            Some(k) if *k > 0 => *k -= 1,
            _ => only_a.push(format!(
                "BORDER {} {} only in the first",
                x.from + 1,
                x.to + 1
            )),
        }
    }
    out.push_many("BORDERs only in the first", only_a);
    let mut only_b = Vec::new();
    for x in &tb.borders {
        if let Some(k) = count.get_mut(&(Some(class[x.from]), Some(class[x.to]))) {
            if *k > 0 {
                *k -= 1;
                only_b.push(format!(
                    "BORDER {} {} only in the second",
                    x.from + 1,
                    x.to + 1
                ));
            }
        }
    }
    out.push_many("BORDERs only in the second", only_b);
}

/// `REGION` lines (in order) and atom-region indicators (through the vertex matching).
fn diff_regions(
    a: Option<&Regions>,
    b: Option<&Regions>,
    map_a: &dyn Fn(usize) -> Option<usize>,
    class: &[usize],
    out: &mut Out,
) {
    let empty = Regions::default();
    let (ra, rb) = (a.unwrap_or(&empty), b.unwrap_or(&empty));
    let line = |g: &super::model::Region| {
        if g.rest.is_empty() {
            format!("REGION {}", g.name)
        } else {
            format!("REGION {} {}", g.name, g.rest)
        }
    };
    if ra.regions != rb.regions {
        let la: Vec<String> = ra.regions.iter().map(line).collect();
        let lb: Vec<String> = rb.regions.iter().map(line).collect();
        out.push(format!("REGION lines differ: {la:?} vs {lb:?}"));
    } else if !ra.regions.is_empty() && ra.part != rb.part {
        out.push(format!(
            "REGION lines after TFACE {} vs {}",
            ra.part + 1,
            rb.part + 1
        ));
    }
    match (&ra.indicators, &rb.indicators) {
        (None, None) => {}
        (Some(_), None) => out.push("atom-region indicator block only in the first".into()),
        (None, Some(_)) => out.push("atom-region indicator block only in the second".into()),
        (Some(ia), Some(ib)) => {
            let mut count: HashMap<(Option<usize>, &str), isize> = HashMap::new();
            for x in ib {
                *count
                    .entry((Some(class[x.vertex]), x.rest.as_str()))
                    .or_default() += 1;
            }
            let mut only_a = Vec::new();
            for x in ia {
                match count.get_mut(&(map_a(x.vertex), x.rest.as_str())) {
                    Some(k) if *k > 0 => *k -= 1,
                    _ => only_a.push(format!("ARI {} {} only in the first", x.vertex + 1, x.rest)),
                }
            }
            out.push_many("atom-region indicators only in the first", only_a);
            let left: isize = count.values().filter(|&&k| k > 0).sum();
            if left > 0 {
                out.push(format!("{left} atom-region indicators only in the second"));
            }
        }
    }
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
                        "vertex {} moved by {:.6e} m: ({}, {}, {}) vs ({}, {}, {})",
                        i + 1,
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
                    "vertex {} ({}, {}, {}) has no counterpart within {tol} m (nearest {d:.6e} m)",
                    i + 1,
                    pa[i].x,
                    pa[i].y,
                    pa[i].z
                ),
                None => format!(
                    "vertex {} has no counterpart (second has no vertices)",
                    i + 1
                ),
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

fn diff_properties(
    a: &[Property],
    b: &[Property],
    m: &Matching,
    tol: f64,
    meta: bool,
    out: &mut Out,
) {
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
        if meta {
            for (what, x, y) in [
                ("unit", &pa.unit, &pb.unit),
                ("class", &pa.class, &pb.class),
                ("kind", &pa.kind, &pb.kind),
            ] {
                if x != y {
                    out.push(format!("property '{n}': {what} {x:?} vs {y:?}"));
                }
            }
            if pa.subclass != pb.subclass {
                out.push(format!(
                    "property '{n}': subclass {:?} vs {:?}",
                    pa.subclass, pb.subclass
                ));
            }
            if pa.legal_range != pb.legal_range {
                out.push(format!(
                    "property '{n}': legal range {:?} vs {:?}",
                    pa.legal_range, pb.legal_range
                ));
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
                bad.push(format!("property '{n}' vertex {}: {va:?} vs {vb:?}", i + 1));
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
            d.iter().any(|x| x.message.contains("vertex 3 moved")),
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
