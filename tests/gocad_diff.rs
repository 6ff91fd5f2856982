//! `gocad::diff_with` and `georibbon diff`: metadata (header entries, geology keywords,
//! class headers, regions, BSTONE/BORDER) is compared and can be ignored; messages name
//! vertices and elements by their 1-based GOCAD ids.

use std::path::Path;
use std::process::Command;

use georibbon::gocad::{self, DiffOptions, Difference, Object, ReadOptions};

/// A fault export in the shape gOcad writes it: header, geology keywords, a property
/// with a class header, REGION lines and an atom-region-indicator block, BSTONE and
/// BORDER.
const FAULT: &str = "GOCAD TSurf 1
HEADER {
name:fault_1
*solid*color:1 0 0 1
}
GEOLOGICAL_FEATURE F1
GEOLOGICAL_TYPE fault
PROPERTIES throw
PROP_LEGAL_RANGES **none** **none**
NO_DATA_VALUES -99999
PROPERTY_CLASSES throw
PROPERTY_KINDS Length
PROPERTY_SUBCLASSES QUANTITY Float
ESIZES 1
UNITS m
PROPERTY_CLASS_HEADER throw {
kind: Length
unit: m
low_clip: 0
}
TFACE
PVRTX 1 0 0 -100 5
PVRTX 2 100 0 -100 6
PVRTX 3 0 100 -150 7
PVRTX 4 100 100 -150 8
REGION Region_1 0
BEGIN_ATOM_REGION_INDICATORS
ARI 1 0
ARI 2 0
ARI 3 0
ARI 4 0
END_ATOM_REGION_INDICATORS
TRGL 1 2 3
TRGL 2 4 3
BSTONE 1
BORDER 5 1 2
END
";

fn objs(text: &str) -> Vec<Object> {
    gocad::read(text.as_bytes(), &ReadOptions::default())
        .unwrap_or_else(|e| panic!("{e}\n{text}"))
        .objects
}

fn messages(d: &[Difference]) -> Vec<String> {
    d.iter().map(|x| x.message.clone()).collect()
}

/// Each metadata edit of FAULT, with the message `diff` must give for it.
const METADATA_EDITS: [(&str, &str, &str); 8] = [
    (
        "*solid*color:1 0 0 1",
        "*solid*color:0 0 1 1",
        "header '*solid*color': '1 0 0 1' vs '0 0 1 1'",
    ),
    (
        "GEOLOGICAL_TYPE fault",
        "GEOLOGICAL_TYPE boundary",
        "GEOLOGICAL_TYPE: Some(\"fault\") vs Some(\"boundary\")",
    ),
    (
        "low_clip: 0",
        "low_clip: 2",
        "PROPERTY_CLASS_HEADER 'throw' 'low_clip': '0' vs '2'",
    ),
    (
        "REGION Region_1 0",
        "REGION Region_2 0",
        "REGION lines differ: [\"REGION Region_1 0\"] vs [\"REGION Region_2 0\"]",
    ),
    ("ARI 3 0", "ARI 3 1", "ARI 3 0 only in the first"),
    ("BSTONE 1", "BSTONE 2", "BSTONE 1 only in the first"),
    (
        "BORDER 5 1 2",
        "BORDER 5 2 4",
        "BORDER 1 2 only in the first",
    ),
    (
        "UNITS m",
        "UNITS ft",
        "property 'throw': unit Some(\"m\") vs Some(\"ft\")",
    ),
];

#[test]
fn diff_reports_each_metadata_change_and_ignores_it_on_request() {
    let a = objs(FAULT);
    assert!(gocad::diff(&a, &a, 0.0).is_empty());
    let geometry_only = DiffOptions::default().with_ignore_metadata(true);
    for (from, to, want) in METADATA_EDITS {
        assert!(FAULT.contains(from), "{from}");
        let b = objs(&FAULT.replace(from, to));
        let d = messages(&gocad::diff(&a, &b, 0.0));
        assert!(
            d.iter().any(|m| m == want),
            "{from} -> {to}: want {want:?} in {d:?}"
        );
        let g = gocad::diff_with(&a, &b, &geometry_only);
        assert!(g.is_empty(), "{from} -> {to} with ignore_metadata: {g:?}");
    }
}

#[test]
fn ignore_metadata_still_sees_geometry_and_values() {
    let a = objs(FAULT);
    let opts = DiffOptions::default().with_ignore_metadata(true);
    // A moved vertex (the 4th, id 4), a flipped triangle (the 2nd), a changed value.
    for (from, to, want) in [
        (
            "PVRTX 4 100 100 -150 8",
            "PVRTX 4 100 100 -151 8",
            "vertex 4 moved by 1.000000e0 m",
        ),
        (
            "TRGL 2 4 3",
            "TRGL 2 3 4",
            "triangle 2 (TRGL 2 4 3) is flipped (opposite winding) in the second",
        ),
        (
            "PVRTX 2 100 0 -100 6",
            "PVRTX 2 100 0 -100 6.5",
            "property 'throw' vertex 2: [6.0] vs [6.5]",
        ),
    ] {
        let b = objs(&FAULT.replace(from, to));
        let d = messages(&gocad::diff_with(&a, &b, &opts));
        assert!(
            d.iter().any(|m| m.starts_with(want)),
            "{from} -> {to}: want {want:?} in {d:?}"
        );
    }
    // The coordinate-system side of the header is geometry: still compared.
    let with_depth = FAULT.replace(
        "GEOLOGICAL_FEATURE F1",
        "GOCAD_ORIGINAL_COORDINATE_SYSTEM\nNAME x\nZPOSITIVE Elevation\nEND_ORIGINAL_COORDINATE_SYSTEM\nGEOLOGICAL_FEATURE F1",
    );
    let d = gocad::diff_with(&a, &objs(&with_depth), &opts);
    assert_eq!(
        messages(&d),
        vec!["coordinate system only in the second".to_string()]
    );
}

#[test]
fn cli_diff_ignore_metadata_flag() {
    let dir = tempfile::tempdir().unwrap();
    let (pa, pb) = (dir.path().join("a.ts"), dir.path().join("b.ts"));
    std::fs::write(&pa, FAULT).unwrap();
    std::fs::write(
        &pb,
        FAULT
            .replace("REGION Region_1 0", "REGION Region_9 0")
            .replace("BSTONE 1", "BSTONE 3"),
    )
    .unwrap();
    let run = |extra: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_georibbon"))
            .arg("diff")
            .args([&pa, &pb].map(|p| p.as_os_str()))
            .args(extra)
            .output()
            .unwrap();
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stdout).into_owned(),
        )
    };
    let (code, out) = run(&[]);
    assert_eq!(code, Some(1), "{out}");
    assert!(
        out.contains("TSurf 'fault_1': BSTONE 1 only in the first"),
        "{out}"
    );
    assert!(
        out.contains("TSurf 'fault_1': BSTONE 3 only in the second"),
        "{out}"
    );
    assert!(out.contains("REGION lines differ"), "{out}");
    let (code, out) = run(&["--ignore-metadata"]);
    assert_eq!(code, Some(0), "{out}");
    assert!(out.is_empty(), "{out}");
    assert!(Path::new(&pa).exists());
}
