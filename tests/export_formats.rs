//! VTP, PLY and DXF exports of the demo's golden ribbons, traces and stations, parsed
//! back in Rust: counts, header fields and exact coordinates.

use std::path::{Path, PathBuf};

use georibbon::export;
use georibbon::gocad::{self, Object};

fn demo() -> Vec<Object> {
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("testdata/golden/demo");
    let mut all = Vec::new();
    for f in ["ribbons.ts", "traces.pl", "stations.vs"] {
        all.extend(gocad::read_path(&d.join(f)).unwrap());
    }
    all
}

fn export_to(objects: &[Object], dir: &Path, ext: &str) -> PathBuf {
    let p = dir.join(format!("demo.{ext}"));
    export::write_path(&p, objects).unwrap();
    p
}

fn totals(objects: &[Object]) -> (usize, usize, usize, usize) {
    let n = objects.iter().map(Object::vertex_count).sum();
    let verts = objects
        .iter()
        .filter(|o| matches!(o, Object::VSet(_)))
        .map(Object::vertex_count)
        .sum();
    let segs = objects.iter().map(Object::segment_count).sum();
    let tris = objects.iter().map(Object::triangle_count).sum();
    (n, verts, segs, tris)
}

/// The text between `<tag ...>` (after the opening tag's first line) and the next
/// `</DataArray>`, for the DataArray whose opening tag contains `key`.
fn data_array<'a>(xml: &'a str, key: &str) -> &'a str {
    let at = xml
        .find(key)
        .unwrap_or_else(|| panic!("no DataArray {key}"));
    let start = at + xml[at..].find('>').unwrap() + 1;
    let end = start + xml[start..].find("</DataArray>").unwrap();
    &xml[start..end]
}

fn attr(xml: &str, name: &str) -> usize {
    let key = format!("{name}=\"");
    let at = xml.find(&key).unwrap_or_else(|| panic!("no {name}")) + key.len();
    xml[at..at + xml[at..].find('"').unwrap()].parse().unwrap()
}

#[test]
fn vtp_of_the_demo_has_every_cell_point_and_array() {
    let objects = demo();
    let (n, verts, segs, tris) = totals(&objects);
    assert_eq!(
        (n, verts, segs, tris),
        (32777, 77, 3266, 52256),
        "demo totals"
    );
    let dir = tempfile::tempdir().unwrap();
    let xml = std::fs::read_to_string(export_to(&objects, dir.path(), "vtp")).unwrap();
    assert!(xml.contains(
        "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
    ));
    assert_eq!(attr(&xml, "NumberOfPoints"), n);
    assert_eq!(attr(&xml, "NumberOfVerts"), verts);
    assert_eq!(attr(&xml, "NumberOfLines"), segs);
    assert_eq!(attr(&xml, "NumberOfPolys"), tris);
    let pts: Vec<f64> = data_array(&xml, "Name=\"Points\"")
        .split_whitespace()
        .map(|s| s.parse().unwrap())
        .collect();
    assert_eq!(pts.len(), 3 * n);
    let all: Vec<glam::DVec3> = objects.iter().flat_map(|o| o.points().to_vec()).collect();
    for i in [0, 1, 15000, n - 78, n - 1] {
        assert_eq!(
            [pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]],
            all[i].to_array(),
            "point {i}"
        );
    }
    // Every property of any object is an array of n tuples; NaN where absent.
    for name in [
        "dip",
        "dip_azimuth",
        "polarity",
        "down_dip",
        "control_distance",
        "source",
        "quality",
        "offset",
    ] {
        let v: Vec<f64> = data_array(&xml, &format!("Name=\"{name}\""))
            .split_whitespace()
            .map(|s| s.parse().unwrap())
            .collect();
        assert_eq!(v.len(), n, "{name}");
    }
    let offset: Vec<f64> = data_array(&xml, "Name=\"offset\"")
        .split_whitespace()
        .map(|s| s.parse().unwrap())
        .collect();
    let st = objects.last().unwrap();
    let want = st
        .properties()
        .iter()
        .find(|p| p.name == "offset")
        .unwrap()
        .values[0];
    assert_eq!(offset[n - 77], want, "first station's offset");
    assert!(offset[0].is_nan(), "ribbons have no offset");
    let oi: Vec<usize> = data_array(&xml, "Name=\"object_index\"")
        .split_whitespace()
        .map(|s| s.parse().unwrap())
        .collect();
    assert_eq!(oi.len(), verts + segs + tris);
    // Cell data order: verts (stations, object 5), lines (traces, 4), polys (0..4).
    assert_eq!((oi[0], oi[verts], oi[verts + segs]), (5, 4, 0));
    let conn: Vec<usize> = data_array(&xml[xml.find("<Polys>").unwrap()..], "connectivity")
        .split_whitespace()
        .map(|s| s.parse().unwrap())
        .collect();
    let Object::TSurf(t0) = &objects[0] else {
        panic!("first is a TSurf")
    };
    assert_eq!(conn.len(), 3 * tris);
    assert_eq!(conn[..3], t0.parts[0].triangles[0]);
}
