//! Golden files for the writer, compared byte for byte. Regenerate after an intended
//! change of the output with `GEORIBBON_BLESS=1 cargo test --test gocad_golden`.

use std::path::PathBuf;

use georibbon::gocad::{
    self, Border, CoordinateSystem, ILine, Object, PLine, Property, PropertyClassHeader,
    ReadOptions, TFace, TSurf, VSet, ZPositive,
};
use glam::DVec3;

fn golden(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("testdata/gocad")
        .join(name)
}

fn check(name: &str, objs: &[Object]) {
    let mut bytes = Vec::new();
    gocad::write(&mut bytes, objs).unwrap();
    let path = golden(name);
    if std::env::var_os("GEORIBBON_BLESS").is_some() {
        std::fs::write(&path, &bytes).unwrap();
    }
    let want = std::fs::read(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (run with GEORIBBON_BLESS=1 to create)",
            path.display()
        )
    });
    assert!(
        bytes == want,
        "{name} differs from the golden file:\n--- got\n{}\n--- want\n{}",
        String::from_utf8_lossy(&bytes),
        String::from_utf8_lossy(&want)
    );
    // And the golden file reads back to the objects, their property declarations
    // completed with gOcad's defaults by the writer.
    let back = gocad::read(&want[..], &ReadOptions::default()).unwrap();
    let completed: Vec<Object> = objs
        .iter()
        .cloned()
        .map(Object::with_gocad_defaults)
        .collect();
    assert_eq!(back.objects, completed, "{name}");
}

#[test]
fn golden_vset_stations_with_dip_properties() {
    let mut v = VSet::new(
        "stations",
        vec![
            DVec3::new(512345.678, 6543210.123456789, 245.5),
            DVec3::new(512400.0, 6543300.0, -12.25),
        ],
    );
    v.add_property("dip", 1, vec![30.5, 45.0]).unwrap();
    v.add_property("dip_azimuth", 1, vec![180.0, 92.25])
        .unwrap();
    v.properties[0].unit = Some("deg".into());
    v.properties[1].unit = Some("deg".into());
    v.properties[1].no_data = Some(-99999.0);
    v.crs = Some(
        CoordinateSystem::new("WGS 84 / UTM zone 33N")
            .with_projection("EPSG:32633")
            .with_datum("WGS84"),
    );
    v.header.set("*atoms*color", "1 0 0 1");
    v.meta.geological_feature = Some("Field stations".into());
    check("golden_vset.vs", &[v.into()]);
}

#[test]
fn golden_pline_two_parts_depth() {
    let mut l = PLine::from_polylines(
        "traces",
        &[
            vec![
                DVec3::new(0.0, 0.0, -100.0),
                DVec3::new(10.0, 0.0, -101.5),
                DVec3::new(20.0, 5.0, -102.0),
            ],
            vec![DVec3::new(0.0, 50.0, -90.0), DVec3::new(0.1, 60.0, -91.0)],
        ],
    );
    // A segment of part 1 that reaches back into part 0: written through an ATOM.
    l.parts[1].segments.push([4, 2]);
    l.crs = Some(CoordinateSystem::new("Local").with_zpositive(ZPositive::Depth));
    l.meta.geological_type = Some("boundary".into());
    check("golden_pline.pl", &[l.into()]);
}

#[test]
fn golden_tsurf_parts_borders_vector_property_and_second_object() {
    let pts = vec![
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(1.0, 0.0, 0.0),
        DVec3::new(0.0, 1.0, 0.0),
        DVec3::new(1.0, 1.0, 1e-7),
        DVec3::new(2.0, 1.0, 1.5e17),
    ];
    let mut t = TSurf::new("ribbon");
    t.points = pts;
    t.parts = vec![
        TFace::new(0..3, vec![[0, 1, 2]]),
        TFace::new(3..5, vec![[1, 3, 2], [1, 4, 3]]),
    ];
    t.bstones = vec![0];
    t.borders = vec![Border { from: 0, to: 1 }];
    let mut n = Property::new("normal", 3, [0.0, 0.0, 1.0].repeat(5));
    n.class = Some("vector3d".into());
    n.kind = Some("Length".into());
    n.subclass = Some(vec![
        "LINEARFUNCTION".into(),
        "Float".into(),
        "1".into(),
        "0".into(),
    ]);
    n.legal_range = Some(["**none**".into(), "1".into()]);
    t.properties.push(n);
    t.properties.push(Property::new(
        " spaced name",
        1,
        vec![1.0, 2.0, 3.0, 4.0, 5.0],
    ));
    let mut ch = PropertyClassHeader::new("vector3d");
    ch.entries.push(("kind".into(), "Length".into()));
    t.meta.class_headers.push(ch);
    t.meta.stratigraphic_position = Some("Jurassic 180".into());
    let tiny = TSurf::from_triangles(
        "tiny",
        vec![DVec3::ZERO, DVec3::X, DVec3::Y],
        vec![[0, 1, 2]],
    );
    check("golden_tsurf.ts", &[t.into(), tiny.into()]);
}

#[test]
fn golden_pline_explicit_ilines() {
    // Parts built as `ILine`s: one ILINE keyword per part, each owning the vertices of
    // its range; a segment back into an earlier part goes through an ATOM; a part
    // without segments (a lone vertex) stays a part.
    let mut l = PLine::new("ilines");
    l.points = vec![
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(1.0, 0.0, 0.0),
        DVec3::new(0.0, 2.0, 0.0),
        DVec3::new(1.0, 2.0, 0.5),
        DVec3::new(5.0, 5.0, 5.0),
    ];
    l.parts = vec![
        ILine::new(0..2, vec![[0, 1]]),
        ILine::new(2..4, vec![[2, 3], [3, 1]]),
        ILine::new(4..5, vec![]),
    ];
    let objs = [Object::PLine(l.clone())];
    check("golden_pline_ilines.pl", &objs);
    let text = std::fs::read_to_string(golden("golden_pline_ilines.pl")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.iter().filter(|s| **s == "ILINE").count(), 3, "{text}");
    // Part 1 names vertex 1 (id 2) through an ATOM with the next free id, 5.
    assert!(lines.contains(&"ATOM 5 2"), "{text}");
    assert!(lines.contains(&"SEG 4 5"), "{text}");
    let back = gocad::read(text.as_bytes(), &ReadOptions::default()).unwrap();
    let Object::PLine(r) = &back.objects[0] else {
        panic!("not a PLine: {:?}", back.objects[0])
    };
    assert_eq!(r.parts, l.parts, "{text}");
}
