//! VTP, PLY, DXF and glTF exports of the demo's golden ribbons, traces and stations, parsed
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

#[test]
fn ply_of_the_demo_has_vertices_faces_and_edges() {
    let objects = demo();
    let (n, _, segs, tris) = totals(&objects);
    let dir = tempfile::tempdir().unwrap();
    let bytes = std::fs::read(export_to(&objects, dir.path(), "ply")).unwrap();
    let end = b"end_header\n";
    let at = bytes
        .windows(end.len())
        .position(|w| w == end)
        .expect("end_header")
        + end.len();
    let header = std::str::from_utf8(&bytes[..at]).unwrap();
    let lines: Vec<&str> = header.lines().collect();
    assert_eq!(lines[..2], ["ply", "format binary_little_endian 1.0"]);
    assert!(
        header.contains(&format!("element vertex {n}\n")),
        "{header}"
    );
    assert!(header.contains(&format!(
        "element face {tris}\nproperty list uchar int vertex_indices\n"
    )));
    assert!(header.contains(&format!(
        "element edge {segs}\nproperty int vertex1\nproperty int vertex2\n"
    )));
    let vprops: Vec<&str> = lines
        .iter()
        .skip_while(|l| !l.starts_with("element vertex"))
        .skip(1)
        .take_while(|l| l.starts_with("property"))
        .map(|l| l.rsplit(' ').next().unwrap())
        .collect();
    assert_eq!(
        vprops,
        [
            "x",
            "y",
            "z",
            "dip",
            "dip_azimuth",
            "polarity",
            "down_dip",
            "control_distance",
            "source",
            "quality",
            // traces.pl
            "trace_index",
            // stations.vs
            "offset",
            "given_dip",
            "given_dip_azimuth",
            "station_index",
            "arc_length",
            "attr_x",
            "attr_y",
            "attr_dip",
            "attr_dip_direction",
            "attr_overturned"
        ]
    );
    let stride = 8 * vprops.len();
    let f64_at = |o: usize| f64::from_le_bytes(bytes[o..o + 8].try_into().unwrap());
    let i32_at = |o: usize| i32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    let all: Vec<glam::DVec3> = objects.iter().flat_map(|o| o.points().to_vec()).collect();
    for i in [0, 7, 20000, n - 1] {
        let o = at + i * stride;
        assert_eq!(
            [f64_at(o), f64_at(o + 8), f64_at(o + 16)],
            all[i].to_array(),
            "vertex {i}"
        );
    }
    // The last station's offset (its column of the last vertex) and a ribbon's NaN.
    let st = objects.last().unwrap();
    let off = st.properties().iter().find(|p| p.name == "offset").unwrap();
    let col = vprops.iter().position(|p| *p == "offset").unwrap();
    assert_eq!(
        f64_at(at + (n - 1) * stride + 8 * col),
        *off.values.last().unwrap()
    );
    assert!(f64_at(at + stride - 8).is_nan());
    let faces = at + n * stride;
    let Object::TSurf(t0) = &objects[0] else {
        panic!("first is a TSurf")
    };
    assert_eq!(bytes[faces], 3);
    let tri0 = t0.parts[0].triangles[0];
    assert_eq!(
        [i32_at(faces + 1), i32_at(faces + 5), i32_at(faces + 9)],
        tri0.map(|k| k as i32)
    );
    let edges = faces + 13 * tris;
    assert_eq!(bytes.len(), edges + 8 * segs, "file size");
    let Object::PLine(l) = &objects[4] else {
        panic!("fifth is the traces PLine")
    };
    let base: usize = objects[..4].iter().map(Object::vertex_count).sum();
    let s0 = l.parts[0].segments[0];
    assert_eq!(
        [i32_at(edges), i32_at(edges + 4)],
        [(s0[0] + base) as i32, (s0[1] + base) as i32]
    );
}

/// A DXF entity: type, layer, its other group pairs.
type Entity<'a> = (&'a str, &'a str, Vec<(u16, &'a str)>);

#[test]
fn dxf_of_the_demo_has_one_layer_per_object_and_exact_coordinates() {
    let objects = demo();
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(export_to(&objects, dir.path(), "dxf")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len() % 2, 0, "group code/value pairs");
    let pairs: Vec<(u16, &str)> = lines
        .chunks(2)
        .map(|c| (c[0].trim().parse().unwrap(), c[1]))
        .collect();
    assert!(pairs
        .windows(2)
        .any(|w| w == [(9, "$ACADVER"), (1, "AC1009")]));
    assert_eq!(pairs.last(), Some(&(0, "EOF")));
    let layers: Vec<&str> = pairs
        .windows(2)
        .filter(|w| w[0] == (0, "LAYER") && w[1].0 == 2)
        .map(|w| w[1].1)
        .collect();
    assert_eq!(
        layers,
        [
            "0",
            "top_B_1_ribbon",
            "top_C_1_ribbon",
            "fault_F1_1_ribbon",
            "top_A_1_ribbon",
            "demo_traces",
            "demo_stations"
        ]
    );
    // Entities: (type, layer, group pairs up to the next entity).
    let ents_at = pairs
        .windows(2)
        .position(|w| w == [(0, "SECTION"), (2, "ENTITIES")])
        .unwrap()
        + 2;
    let mut ents: Vec<Entity> = Vec::new();
    for &(c, v) in &pairs[ents_at..] {
        if c == 0 {
            ents.push((v, "", Vec::new()));
        } else if let Some(e) = ents.last_mut() {
            if c == 8 {
                e.1 = v;
            } else {
                e.2.push((c, v));
            }
        }
    }
    let count = |t: &str, l: &str| ents.iter().filter(|e| e.0 == t && e.1 == l).count();
    for (o, l) in objects.iter().zip(&layers[1..]) {
        match o {
            Object::TSurf(_) => assert_eq!(count("3DFACE", l), o.triangle_count(), "{l}"),
            Object::PLine(_) => {
                // Segments = VERTEX count minus one per open POLYLINE.
                let v = count("VERTEX", l);
                let p = count("POLYLINE", l);
                assert_eq!(count("SEQEND", l), p, "{l}");
                assert_eq!(v - p, o.segment_count(), "{l}: {v} vertices, {p} polylines");
            }
            Object::VSet(_) => assert_eq!(count("POINT", l), o.vertex_count(), "{l}"),
        }
    }
    let xyz = |g: &[(u16, &str)], k: u16| -> [f64; 3] {
        let get = |c: u16| g.iter().find(|p| p.0 == c).unwrap().1.parse().unwrap();
        [get(10 + k), get(20 + k), get(30 + k)]
    };
    // First 3DFACE = first triangle of the first ribbon, fourth corner repeats the third.
    let Object::TSurf(t0) = &objects[0] else {
        panic!("first is a TSurf")
    };
    let f = ents.iter().find(|e| e.0 == "3DFACE").unwrap();
    let tri = t0.parts[0].triangles[0];
    for (k, &i) in tri.iter().enumerate() {
        assert_eq!(xyz(&f.2, k as u16), t0.points[i].to_array(), "corner {k}");
    }
    assert_eq!(xyz(&f.2, 3), t0.points[tri[2]].to_array());
    // First traces VERTEX = the PLine's first segment start; polyline flag 8 (3D).
    let Object::PLine(l) = &objects[4] else {
        panic!("fifth is the traces PLine")
    };
    let pl = ents.iter().find(|e| e.0 == "POLYLINE").unwrap();
    assert!(pl.2.contains(&(70, "8")) || pl.2.contains(&(70, "9")));
    let v = ents.iter().find(|e| e.0 == "VERTEX").unwrap();
    assert_eq!(xyz(&v.2, 0), l.points[l.parts[0].segments[0][0]].to_array());
    let p = ents.iter().rfind(|e| e.0 == "POINT").unwrap();
    assert_eq!(xyz(&p.2, 0), objects[5].points().last().unwrap().to_array());
}

/// A closed ring plus a branching part, a 3-component property and awkward names.
fn odd() -> Vec<Object> {
    use georibbon::gocad::{PLine, TSurf};
    use glam::DVec3;
    let mut l = PLine::from_polylines(
        "a&b <\"x\">",
        &[vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.1),
        ]],
    );
    l.parts[0].segments.push([2, 0]);
    l.add_property("n", 3, vec![0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0])
        .unwrap();
    l.add_property("3d-val", 1, vec![5.0, 6.0, 7.0]).unwrap();
    let t = TSurf::from_triangles(
        "a&b <\"x\">",
        vec![
            DVec3::new(0.1, 0.2, 0.30000000000000004),
            DVec3::new(1e-7, 2.0, 3.0),
            DVec3::new(123456789.123, 2.0, 3.0),
        ],
        vec![[0, 1, 2]],
    );
    vec![l.into(), t.into()]
}

#[test]
fn odd_names_vectors_and_rings_in_each_format() {
    let objects = odd();
    let dir = tempfile::tempdir().unwrap();
    let xml = std::fs::read_to_string(export_to(&objects, dir.path(), "vtp")).unwrap();
    assert!(
        xml.contains("Name=\"n\" NumberOfComponents=\"3\""),
        "esize 3:\n{xml}"
    );
    assert!(!xml.contains("<\"x\">"), "names escaped in XML:\n{xml}");
    let v: Vec<f64> = data_array(&xml, "Name=\"n\"")
        .split_whitespace()
        .map(|s| s.parse().unwrap())
        .collect();
    assert_eq!(v.len(), 3 * 6);
    assert_eq!(v[..3], [0.0, 0.0, 1.0]);
    assert!(v[9..].iter().all(|x| x.is_nan()), "TSurf lacks n: {v:?}");

    let ply = std::fs::read(export_to(&objects, dir.path(), "ply")).unwrap();
    let head = String::from_utf8_lossy(&ply[..400]);
    for p in ["n_0", "n_1", "n_2", "_3d_val"] {
        assert!(
            head.contains(&format!("property double {p}\n")),
            "{p}:\n{head}"
        );
    }

    let dxf = std::fs::read_to_string(export_to(&objects, dir.path(), "dxf")).unwrap();
    assert!(
        dxf.contains("  2\na_b___x__\n") && dxf.contains("  2\na_b___x___1\n"),
        "distinct layers:\n{dxf}"
    );
    assert!(dxf.contains("POLYLINE\n  8\na_b___x__\n 66\n1\n"));
    assert!(dxf.contains(" 70\n9\n"), "closed 3D polyline:\n{dxf}");
    assert_eq!(
        dxf.matches("VERTEX\n").count(),
        3,
        "ring start not repeated"
    );
    assert!(dxf.contains(" 11\n1e-7\n"), "full precision:\n{dxf}");
    assert!(dxf.contains(" 30\n0.30000000000000004\n"));
}

#[test]
fn a_dangling_index_is_an_error_not_a_panic() {
    use georibbon::gocad::TSurf;
    let t = TSurf::from_triangles("bad", vec![glam::DVec3::ZERO], vec![[0, 1, 2]]);
    let objects: Vec<Object> = vec![t.into()];
    let dir = tempfile::tempdir().unwrap();
    for ext in ["vtp", "ply", "dxf", "glb"] {
        let p = dir.path().join(format!("bad.{ext}"));
        let e = export::write_path(&p, &objects).unwrap_err();
        assert!(e.to_string().contains("'bad'"), "{ext}: {e}");
        assert!(!p.exists(), "{ext}: nothing written");
    }
}

#[test]
fn no_objects_give_valid_empty_files() {
    let dir = tempfile::tempdir().unwrap();
    let xml = std::fs::read_to_string(export_to(&[], dir.path(), "vtp")).unwrap();
    assert!(xml.contains("NumberOfPoints=\"0\"") && xml.ends_with("</VTKFile>\n"));
    let ply = std::fs::read_to_string(export_to(&[], dir.path(), "ply")).unwrap();
    assert!(
        ply.contains("element vertex 0\n") && ply.ends_with("end_header\n"),
        "{ply}"
    );
    let dxf = std::fs::read_to_string(export_to(&[], dir.path(), "dxf")).unwrap();
    assert!(dxf.ends_with("  0\nEOF\n"));
}

/// A parsed `.glb`: the JSON document and the binary chunk.
fn read_glb(bytes: &[u8]) -> (serde_json::Value, Vec<u8>) {
    let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().unwrap()) as usize;
    assert_eq!(&bytes[0..4], b"glTF", "magic");
    assert_eq!(u32_at(4), 2, "version");
    assert_eq!(u32_at(8), bytes.len(), "total length");
    let json_len = u32_at(12);
    assert_eq!(&bytes[16..20], b"JSON");
    assert_eq!(json_len % 4, 0, "JSON chunk padded to 4 bytes");
    let doc: serde_json::Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    let at = 20 + json_len;
    if at == bytes.len() {
        return (doc, Vec::new());
    }
    let bin_len = u32_at(at);
    assert_eq!(&bytes[at + 4..at + 8], b"BIN\0");
    assert_eq!(at + 8 + bin_len, bytes.len(), "BIN chunk ends the file");
    (doc, bytes[at + 8..].to_vec())
}

/// The f32 (or u32) values of accessor `i`.
fn accessor<T: Copy>(doc: &serde_json::Value, bin: &[u8], i: usize, f: fn([u8; 4]) -> T) -> Vec<T> {
    let acc = &doc["accessors"][i];
    let view = &doc["bufferViews"][acc["bufferView"].as_u64().unwrap() as usize];
    let width = match acc["type"].as_str().unwrap() {
        "SCALAR" => 1,
        "VEC2" => 2,
        "VEC3" => 3,
        "VEC4" => 4,
        t => panic!("type {t}"),
    };
    let n = acc["count"].as_u64().unwrap() as usize * width;
    let off = view["byteOffset"].as_u64().unwrap() as usize;
    assert_eq!(view["byteLength"].as_u64().unwrap() as usize, n * 4);
    (0..n)
        .map(|k| f(bin[off + 4 * k..off + 4 * k + 4].try_into().unwrap()))
        .collect()
}

#[test]
fn glb_of_the_demo_keeps_every_vertex_to_float32_about_the_origin() {
    let objects = demo();
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("demo.glb");
    let opts = export::GlbOptions::default().with_color_by("dip");
    georibbon::fsutil::write_atomic_streamed(&p, |w| export::write_glb(w, &objects, &opts))
        .unwrap();
    let (doc, bin) = read_glb(&std::fs::read(&p).unwrap());
    assert_eq!(doc["asset"]["version"], "2.0");
    let root = &doc["nodes"][0];
    let o = root["extras"]["georibbon_origin"].as_array().unwrap();
    let origin = glam::DVec3::new(
        o[0].as_f64().unwrap(),
        o[1].as_f64().unwrap(),
        o[2].as_f64().unwrap(),
    );
    let t: Vec<f64> = root["translation"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(
        t,
        vec![origin.x, origin.z, -origin.y],
        "translation = origin in y-up axes"
    );
    assert_eq!(origin, origin.round(), "origin in whole metres");
    let children = root["children"].as_array().unwrap();
    assert_eq!(children.len(), objects.len());
    for (k, o) in objects.iter().enumerate() {
        let node = &doc["nodes"][children[k].as_u64().unwrap() as usize];
        assert_eq!(node["name"], o.name());
        let mesh = &doc["meshes"][node["mesh"].as_u64().unwrap() as usize];
        let prim = &mesh["primitives"][0];
        let pos = accessor(
            &doc,
            &bin,
            prim["attributes"]["POSITION"].as_u64().unwrap() as usize,
            f32::from_le_bytes,
        );
        assert_eq!(pos.len(), 3 * o.vertex_count(), "{}", o.name());
        for (i, p) in o.points().iter().enumerate() {
            let back = origin
                + glam::DVec3::new(
                    pos[3 * i] as f64,
                    -(pos[3 * i + 2] as f64),
                    pos[3 * i + 1] as f64,
                );
            let d = *p - origin;
            // float32 keeps 24 bits of each offset from the origin.
            let tol = d.abs().max_element() * 2f64.powi(-24) + 1e-9;
            assert!(
                (back - *p).abs().max_element() <= tol,
                "{} vertex {i}: {p} -> {back} (tol {tol})",
                o.name()
            );
        }
        let (mode, want): (u64, Vec<u32>) = match o {
            Object::TSurf(t) => (
                4,
                t.parts
                    .iter()
                    .flat_map(|k| &k.triangles)
                    .flatten()
                    .map(|&i| i as u32)
                    .collect(),
            ),
            Object::PLine(l) => (
                1,
                l.parts
                    .iter()
                    .flat_map(|k| &k.segments)
                    .flatten()
                    .map(|&i| i as u32)
                    .collect(),
            ),
            Object::VSet(_) => (0, Vec::new()),
        };
        assert_eq!(prim["mode"].as_u64(), Some(mode), "{}", o.name());
        if mode != 0 {
            let idx = accessor(
                &doc,
                &bin,
                prim["indices"].as_u64().unwrap() as usize,
                u32::from_le_bytes,
            );
            assert_eq!(idx, want, "{} indices", o.name());
        }
        let has_dip = o.properties().iter().any(|p| p.name == "dip");
        assert_eq!(
            prim["attributes"].get("COLOR_0").is_some(),
            has_dip,
            "{}",
            o.name()
        );
        if has_dip {
            let dip = accessor(
                &doc,
                &bin,
                prim["attributes"]["_DIP"].as_u64().unwrap() as usize,
                f32::from_le_bytes,
            );
            let given = &o
                .properties()
                .iter()
                .find(|p| p.name == "dip")
                .unwrap()
                .values;
            for (a, b) in dip.iter().zip(given) {
                assert_eq!(*a, *b as f32, "{} dip", o.name());
            }
            let col = accessor(
                &doc,
                &bin,
                prim["attributes"]["COLOR_0"].as_u64().unwrap() as usize,
                f32::from_le_bytes,
            );
            assert!(
                col.iter().all(|c| (0.0..=1.0).contains(c)),
                "colours in 0..1"
            );
        }
    }
}

#[test]
fn glb_without_objects_is_a_valid_empty_scene() {
    let dir = tempfile::tempdir().unwrap();
    let (doc, bin) = read_glb(&std::fs::read(export_to(&[], dir.path(), "glb")).unwrap());
    assert!(bin.is_empty());
    assert_eq!(doc["scenes"][0]["nodes"][0], 0);
    assert!(doc.get("meshes").is_none());
}
