//! Every GOCAD file of the shared real-data folder reads, has the counts its README
//! states, and survives write + read with the same geometry, topology and properties.

use std::path::{Path, PathBuf};

use georibbon::gocad::{self, Object, ReadOptions, ZPositive};

mod common;

use common::realdata;

fn gocad_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if matches!(
                p.extension().and_then(|e| e.to_str()),
                Some("ts" | "pl" | "vs")
            ) {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

fn load(rel: &str) -> Option<Vec<Object>> {
    let dir = realdata()?;
    Some(gocad::read_path(&dir.join("gocad").join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}")))
}

#[test]
fn realdata_every_file_reads_and_roundtrips() {
    let Some(dir) = realdata() else {
        return;
    };
    let files = gocad_files(&dir.join("gocad"));
    assert!(
        files.len() >= 5,
        "expected at least 5 GOCAD files, found {files:?}"
    );
    for f in files {
        let bytes = std::fs::read(&f).unwrap();
        let out = gocad::read(&bytes[..], &ReadOptions::default())
            .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert!(!out.objects.is_empty(), "{}: no objects", f.display());
        let mut written = Vec::new();
        gocad::write(&mut written, &out.objects).unwrap();
        let back = gocad::read(&written[..], &ReadOptions::default())
            .unwrap_or_else(|e| panic!("{} rewritten: {e}", f.display()));
        assert_eq!(
            back.objects,
            out.objects,
            "{}: write+read changed it",
            f.display()
        );
        assert!(
            gocad::diff(&out.objects, &back.objects, 0.0).is_empty(),
            "{}: diff after round trip",
            f.display()
        );
    }
}

#[test]
fn realdata_ts_2props_counts() {
    let Some(objs) = load("opengeode_geosciencesio/ts-2props.ts") else {
        return;
    };
    assert_eq!(objs.len(), 1);
    let Object::TSurf(t) = &objs[0] else {
        panic!("not a TSurf")
    };
    assert_eq!(t.header.name, "test");
    assert_eq!(t.points.len(), 4);
    assert_eq!(objs[0].triangle_count(), 2);
    assert_eq!(t.parts[0].triangles, vec![[2, 1, 0], [3, 1, 2]]);
    assert_eq!(t.bstones, vec![0]);
    assert_eq!(t.borders.len(), 1);
    assert_eq!((t.borders[0].from, t.borders[0].to), (0, 1));
    let crs = t.crs.as_ref().unwrap();
    assert_eq!(crs.name, " Pdgm_Epic Local");
    assert_eq!(crs.zpositive, ZPositive::Depth);
    // ZPOSITIVE Depth: file z -44070.2578125 is elevation +44070.2578125.
    assert_eq!(t.points[0].z, 44070.2578125);
    assert_eq!(t.points[0].x, -745925.546875);
    let names: Vec<&str> = t.properties.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, [" default property", "def-prop"]);
    for p in &t.properties {
        assert_eq!(p.values, vec![-99999.0; 4], "{}", p.name);
        assert_eq!(p.no_data, Some(-99999.0));
        assert_eq!(p.unit.as_deref(), Some("unitless"));
        assert_eq!(p.kind.as_deref(), Some(" Real Number"));
        assert_eq!(
            p.subclass,
            Some(vec!["QUANTITY".to_string(), "Float".into()])
        );
    }
    assert_eq!(t.header.get("*solid*color"), Some("1 0.447059 0.337255 1"));
    assert_eq!(t.meta.class_headers.len(), 6);
    assert_eq!(t.meta.class_headers[4].name, "default property");
}

#[test]
fn realdata_closed_lines_counts() {
    let Some(objs) = load("opengeode_geosciencesio/closed_lines.pl") else {
        return;
    };
    let o = &objs[0];
    assert_eq!(o.kind(), "PLine");
    assert_eq!(o.name(), "xs+ls-ore-25");
    assert_eq!(o.part_count(), 74);
    assert_eq!(o.vertex_count(), 9395);
    assert_eq!(o.segment_count(), 9395);
    let Object::PLine(l) = o else { unreachable!() };
    // Every part is closed: its last segment returns to its first vertex.
    for (k, p) in l.parts.iter().enumerate() {
        let first = p.segments.first().unwrap()[0];
        let last = p.segments.last().unwrap()[1];
        assert_eq!(first, last, "part {k} not closed");
        assert_eq!(first, p.vertices.start, "part {k}");
    }
    assert_eq!(l.crs.as_ref().unwrap().name, "SKUA Local");
    assert_eq!(l.points[1].y, "6074550.2241210938".parse::<f64>().unwrap());
}

#[test]
fn realdata_points_vs_vector_property() {
    let Some(objs) = load("opengeode_geosciencesio/points.vs") else {
        return;
    };
    let Object::VSet(v) = &objs[0] else {
        panic!("not a VSet")
    };
    assert_eq!(v.points.len(), 6);
    assert_eq!(v.crs.as_ref().unwrap().axis_name, ["U", "V", "W"]);
    assert_eq!(v.meta.geological_feature.as_deref(), Some("Top_S1"));
    let p = &v.properties[0];
    assert_eq!((p.name.as_str(), p.esize), ("normal", 3));
    assert_eq!(p.values, vec![0.0; 18]);
    assert_eq!(
        p.subclass,
        Some(
            ["LINEARFUNCTION", "Float", "1", "0"]
                .map(String::from)
                .to_vec()
        )
    );
}

#[test]
fn realdata_ga_files() {
    let (Some(ts), Some(vs)) = (load("ga_earthsci/tsurf.ts"), load("ga_earthsci/vset.vs")) else {
        return;
    };
    assert_eq!(ts[0].vertex_count(), 3);
    assert_eq!(ts[0].triangle_count(), 1);
    assert!(ts[0].crs().is_none());
    assert_eq!(ts[0].points()[0].x, 147.99040361);
    assert_eq!(vs[0].vertex_count(), 20);
    assert_eq!(vs[0].crs().unwrap().zpositive, ZPositive::Depth);
    assert!(
        vs[0].points().iter().all(|p| p.z < 0.0),
        "Depth z must become negative elevation"
    );
    assert_eq!(vs[0].points()[0].z, -2040.474853515625);
}

/// Property declaration lines: regenerated from the properties, token spacing
/// normalised (`ESIZES 1  1` is written `ESIZES 1 1`).
const DECLARATIONS: [&str; 8] = [
    "PROPERTIES",
    "PROP_LEGAL_RANGES",
    "NO_DATA_VALUES",
    "PROPERTY_CLASSES",
    "PROPERTY_KINDS",
    "PROPERTY_SUBCLASSES",
    "ESIZES",
    "UNITS",
];

/// Every line of every real file outside the geometry appears in `gocad::write` of the
/// read objects (after trimming trailing whitespace and CR), so `convert` rewrites no
/// line it does not own. Allowed exceptions, each with its reason:
/// - blank lines and `#` comment lines: not kept (they carry no data);
/// - property declaration lines ([`DECLARATIONS`]): compared with runs of spaces
///   collapsed, since they are regenerated from the modelled properties.
#[test]
fn realdata_non_geometry_lines_kept_by_convert() {
    let Some(dir) = realdata() else {
        return;
    };
    let files = gocad_files(&dir.join("gocad"));
    assert!(
        files.len() >= 5,
        "expected at least 5 GOCAD files, found {files:?}"
    );
    const GEOMETRY: [&str; 11] = [
        "VRTX", "PVRTX", "ATOM", "PATOM", "TRGL", "SEG", "BSTONE", "BORDER", "ILINE", "TFACE",
        "END",
    ];
    let collapse = |s: &str| s.split_whitespace().collect::<Vec<_>>().join(" ");
    for f in files {
        let bytes = std::fs::read(&f).unwrap();
        let out = gocad::read(&bytes[..], &ReadOptions::default())
            .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        let mut written = Vec::new();
        gocad::write(&mut written, &out.objects).unwrap();
        let written = String::from_utf8(written).unwrap();
        let lines: Vec<&str> = written.lines().collect();
        let collapsed: Vec<String> = lines.iter().map(|l| collapse(l)).collect();
        let input = String::from_utf8_lossy(&bytes);
        let mut missing = Vec::new();
        for (no, raw) in input.lines().enumerate() {
            let l = raw.trim_end_matches(['\r', ' ', '\t']);
            let kw = l.split_whitespace().next().unwrap_or("");
            if GEOMETRY.contains(&kw) || l.trim().is_empty() || l.trim_start().starts_with('#') {
                continue;
            }
            let found = if DECLARATIONS.contains(&kw) {
                collapsed.contains(&collapse(l))
            } else {
                lines.contains(&l)
            };
            if !found {
                missing.push(format!("line {}: {l:?}", no + 1));
            }
        }
        assert!(
            missing.is_empty(),
            "{}: lines not in the converted output:\n{}\n--- output:\n{written}",
            f.display(),
            missing.join("\n")
        );
    }
}
