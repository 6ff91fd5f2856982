//! Outputs are named for what they are: every output-writing command either writes the
//! format its output's extension names or refuses, naming the object kind and the right
//! extension (GOCAD: `.vs` VSet, `.pl` PLine, `.ts` TSurf; `.gp`/`.gocad` any) or the list
//! of extensions it writes; nothing is written when it refuses.

mod common;

use std::path::{Path, PathBuf};

use georibbon::export::{check_output_name, ExportError, Format};
use georibbon::gocad::{self, Object};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Run, expect exit status 2 and `wants` in the message; nothing in `dir` but `keep`.
fn refused(args: &[&str], wants: &[&str], dir: &Path, keep: &[&str]) {
    let o = common::georibbon(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "georibbon {args:?}: {err}");
    for w in wants {
        assert!(err.contains(w), "georibbon {args:?}: {w:?} not in {err}");
    }
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    let files = common::files_in(dir);
    let extra: Vec<&String> = files
        .iter()
        .filter(|f| !keep.contains(&f.as_str()))
        .collect();
    assert!(extra.is_empty(), "georibbon {args:?} wrote {extra:?}");
}

fn ok(args: &[&str]) {
    let o = common::georibbon(args);
    assert!(
        o.status.success(),
        "georibbon {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn demo(name: &str) -> PathBuf {
    common::demo_dir().join(name)
}

fn golden(name: &str) -> PathBuf {
    common::root().join("testdata/golden/demo").join(name)
}

const TSURF_AS_PL: [&str; 3] = [
    ".pl is the GOCAD extension of a PLine",
    "TSurf",
    "name it .ts",
];

#[test]
fn the_library_check_matches_kinds_and_lists_the_formats() {
    let p = Path::new("out/x.pl");
    assert_eq!(
        check_output_name(p, &["PLine"], &Format::ALL).unwrap(),
        Format::Gocad
    );
    for any in ["x.gp", "x.gocad", "x.GP"] {
        assert_eq!(
            check_output_name(Path::new(any), &["VSet", "TSurf"], &Format::ALL).unwrap(),
            Format::Gocad,
            "{any}"
        );
    }
    match check_output_name(p, &["TSurf"], &Format::ALL) {
        Err(ExportError::GocadKindMismatch {
            named, expected, ..
        }) => assert_eq!((named, expected), ("PLine", "ts")),
        other => panic!("{other:?}"),
    }
    // A mix of kinds belongs in .gp.
    match check_output_name(Path::new("x.ts"), &["TSurf", "PLine"], &Format::ALL) {
        Err(ExportError::GocadKindMismatch { expected, .. }) => assert_eq!(expected, "gp"),
        other => panic!("{other:?}"),
    }
    for (name, f) in [
        ("x.obj", Format::Obj),
        ("x.vtk", Format::Vtk),
        ("x.vtp", Format::Vtp),
        ("x.ply", Format::Ply),
        ("x.dxf", Format::Dxf),
        ("x.glb", Format::Glb),
        ("x.CSV", Format::Csv),
    ] {
        assert_eq!(
            check_output_name(Path::new(name), &["TSurf"], &Format::ALL).unwrap(),
            f
        );
    }
    let e = check_output_name(Path::new("x.shp"), &["TSurf"], &Format::ALL).unwrap_err();
    assert_eq!(
        e.to_string(),
        "x.shp: the extension .shp names no format this output is written in; name it with \
         one of: .ts, .gp, .gocad, .obj, .vtk, .vtp, .ply, .dxf, .glb, .csv"
    );
    let e = check_output_name(Path::new("noext"), &[], &[Format::Csv]).unwrap_err();
    assert!(
        e.to_string().contains("no extension") && e.to_string().ends_with(": .csv"),
        "{e}"
    );
    // A format the caller does not allow is refused like an unknown one.
    assert!(check_output_name(Path::new("x.obj"), &["PLine"], &[Format::Gocad]).is_err());
}

#[test]
fn drape_refuses_a_tsurf_extension_and_writes_csv_for_csv() {
    let tmp = tempfile::tempdir().unwrap();
    let t = demo("traces.shp");
    let d = demo("dem.tif");
    let out = tmp.path().join("x.ts");
    refused(
        &["drape", "--traces", s(&t), "--dem", s(&d), "-o", s(&out)],
        &[
            ".ts is the GOCAD extension of a TSurf",
            "PLine",
            "name it .pl",
        ],
        tmp.path(),
        &[],
    );
    let out = tmp.path().join("x.txt");
    refused(
        &["drape", "--traces", s(&t), "--dem", s(&d), "-o", s(&out)],
        &[".txt", ".pl, .gp, .gocad", ".csv", ".shp"],
        tmp.path(),
        &[],
    );
    // .csv is the export vertex table, not GOCAD text.
    let out = tmp.path().join("x.csv");
    ok(&[
        "-q",
        "drape",
        "--traces",
        s(&t),
        "--dem",
        s(&d),
        "-o",
        s(&out),
    ]);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.starts_with("object,kind,part,vertex,x,y,z"),
        "{}",
        &text[..80]
    );
    assert!(!text.contains("GOCAD"), "GOCAD text in a .csv");
    // Four traces: parts 0..=3 of one PLine.
    let parts: std::collections::BTreeSet<&str> = text
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').nth(2))
        .collect();
    assert_eq!(parts.len(), 4, "{parts:?}");
}

#[test]
fn ribbon_refuses_mismatched_outputs_and_writes_obj_for_obj() {
    let tmp = tempfile::tempdir().unwrap();
    let (t, st, d) = (demo("traces.shp"), demo("stations.csv"), demo("dem.tif"));
    let base = [
        "ribbon",
        "--traces",
        s(&t),
        "--stations",
        s(&st),
        "--buffer",
        "100",
        "--dem",
        s(&d),
        "--width",
        "400",
    ];
    let pl = tmp.path().join("o.pl");
    let mut a = base.to_vec();
    a.extend(["-o", s(&pl)]);
    refused(&a, &TSURF_AS_PL, tmp.path(), &[]);
    let vs = tmp.path().join("s.ts");
    let ts = tmp.path().join("o.ts");
    let mut a = base.to_vec();
    a.extend(["-o", s(&ts), "--stations-out", s(&vs)]);
    refused(
        &a,
        &[
            ".ts is the GOCAD extension of a TSurf",
            "VSet",
            "name it .vs",
        ],
        tmp.path(),
        &[],
    );
    let tr = tmp.path().join("t.vs");
    let mut a = base.to_vec();
    a.extend(["-o", s(&ts), "--traces-out", s(&tr)]);
    refused(&a, &["VSet", "PLine", "name it .pl"], tmp.path(), &[]);
    let csv = tmp.path().join("o.txt");
    let mut a = base.to_vec();
    a.extend(["-o", s(&csv)]);
    refused(&a, &[".txt", ".ts, .gp, .gocad, .obj"], tmp.path(), &[]);
    // .obj is written as OBJ: one face per ribbon triangle of the .ts run.
    let obj = tmp.path().join("o.obj");
    let mut a = vec!["-q"];
    a.extend(base);
    a.extend(["-o", s(&obj)]);
    ok(&a);
    let mut a = vec!["-q"];
    a.extend(base);
    a.extend(["-o", s(&ts)]);
    ok(&a);
    let text = std::fs::read_to_string(&obj).unwrap();
    let faces = text.lines().filter(|l| l.starts_with("f ")).count();
    let tris: usize = gocad::read_path(&ts)
        .unwrap()
        .iter()
        .map(|o| match o {
            Object::TSurf(t) => t.parts.iter().map(|p| p.triangles.len()).sum(),
            _ => 0,
        })
        .sum();
    assert!(tris > 0);
    assert_eq!(faces, tris, "OBJ faces vs TSurf triangles");
}

#[test]
fn skeleton_refuses_mismatched_outputs() {
    let tmp = tempfile::tempdir().unwrap();
    let (t, st, d) = (demo("traces.shp"), demo("stations.csv"), demo("dem.tif"));
    let base = [
        "skeleton",
        "--traces",
        s(&t),
        "--stations",
        s(&st),
        "--dem",
        s(&d),
        "--buffer",
        "100",
        "--horizon-field",
        "horizon",
        "--horizon",
        "top_A",
        "--trace-id-field",
        "name",
        "--station-id-field",
        "id",
    ];
    let pl = tmp.path().join("s.pl");
    let mut a = base.to_vec();
    a.extend(["-o", s(&pl)]);
    refused(&a, &TSURF_AS_PL, tmp.path(), &[]);
    let ts = tmp.path().join("s.ts");
    let ribs = tmp.path().join("r.vs");
    let mut a = base.to_vec();
    a.extend(["-o", s(&ts), "--ribs-out", s(&ribs)]);
    refused(&a, &["VSet", "PLine", "name it .pl"], tmp.path(), &[]);
    let dl = tmp.path().join("d.ts");
    let mut a = base.to_vec();
    a.extend(["-o", s(&ts), "--depth-line-out", s(&dl)]);
    refused(&a, &["TSurf", "PLine", "name it .pl"], tmp.path(), &[]);
}

#[test]
fn dsi_and_convert_refuse_a_tsurf_under_pl_and_write_vtp_and_vtk() {
    let tmp = tempfile::tempdir().unwrap();
    let surf = golden("surface.ts");
    let out = tmp.path().join("d.pl");
    refused(
        &["dsi", s(&surf), "-o", s(&out)],
        &TSURF_AS_PL,
        tmp.path(),
        &[],
    );
    // dsi writes the export format its extension names.
    let out = tmp.path().join("d.vtp");
    ok(&["-q", "dsi", s(&surf), "-o", s(&out)]);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains("<VTKFile type=\"PolyData\""),
        "{}",
        &text[..80]
    );
    std::fs::remove_file(&out).unwrap();
    let out = tmp.path().join("x.pl");
    refused(
        &["convert", s(&surf), s(&out)],
        &TSURF_AS_PL,
        tmp.path(),
        &[],
    );
    let out = tmp.path().join("x.shp");
    refused(
        &["convert", s(&surf), s(&out)],
        &[
            ".shp",
            ".ts, .gp, .gocad, .obj, .vtk, .vtp, .ply, .dxf, .glb, .csv",
        ],
        tmp.path(),
        &[],
    );
    // Traces (a PLine) under .vs.
    let out = tmp.path().join("x.vs");
    refused(
        &["convert", s(&golden("traces.pl")), s(&out)],
        &["VSet", "PLine", "name it .pl"],
        tmp.path(),
        &[],
    );
    let out = tmp.path().join("x.vtk");
    ok(&["-q", "convert", s(&surf), s(&out)]);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("# vtk DataFile"), "{}", &text[..40]);
    let out = tmp.path().join("x.gp");
    ok(&["-q", "convert", s(&surf), s(&out)]);
    assert_eq!(gocad::read_path(&out).unwrap().len(), 1);
}

#[test]
fn curve_refuses_a_tsurf_extension_and_tie_anything_but_csv() {
    let tmp = tempfile::tempdir().unwrap();
    let nodes = tmp.path().join("n.csv");
    std::fs::write(&nodes, "x,y,z\n0,0,0\n1,2,0.5\n3,2.5,1\n4,0,0\n").unwrap();
    let base = ["curve", "-i", s(&nodes), "--kind", "c2", "--samples", "5"];
    let out = tmp.path().join("c.ts");
    let mut a = base.to_vec();
    a.extend(["-o", s(&out)]);
    refused(
        &a,
        &[
            ".ts is the GOCAD extension of a TSurf",
            "PLine",
            "name it .pl",
        ],
        tmp.path(),
        &["n.csv"],
    );
    let out = tmp.path().join("c.obj");
    let mut a = base.to_vec();
    a.extend(["-o", s(&out)]);
    refused(
        &a,
        &[".obj", ".csv, .pl, .gp, .gocad"],
        tmp.path(),
        &["n.csv"],
    );
    let pl = tmp.path().join("c.pl");
    let vs = tmp.path().join("n.pl");
    let mut a = base.to_vec();
    a.extend(["-o", s(&pl), "--nodes-out", s(&vs)]);
    refused(
        &a,
        &["PLine", "VSet", "name it .vs"],
        tmp.path(),
        &["n.csv"],
    );

    let out = tmp.path().join("t.ts");
    refused(
        &[
            "tie",
            "--traces",
            s(&demo("traces.shp")),
            "--stations",
            s(&demo("stations.csv")),
            "--buffer",
            "100",
            "-o",
            s(&out),
        ],
        &[".ts", "one of: .csv"],
        tmp.path(),
        &["n.csv"],
    );
}

#[test]
fn run_refuses_an_output_name_of_the_wrong_kind_before_reading() {
    let tmp = tempfile::tempdir().unwrap();
    common::copy_demo(tmp.path());
    let p = tmp.path().join("pipeline.toml");
    let text = std::fs::read_to_string(&p).unwrap();
    let before = common::files_in(tmp.path());
    let keep: Vec<&str> = before.iter().map(String::as_str).collect();
    for (from, to, wants) in [
        (
            "ribbons = \"ribbons.ts\"",
            "ribbons = \"ribbons.pl\"",
            ["output.ribbons", "TSurf", "name it .ts"],
        ),
        (
            "stations = \"stations.vs\"",
            "stations = \"stations.txt\"",
            ["output.stations", ".txt", ".vs, .gp, .gocad"],
        ),
        (
            "depth_line = \"depth_line.pl\"",
            "depth_line = \"depth_line.vs\"",
            ["output.depth_line", "PLine", "name it .pl"],
        ),
    ] {
        assert!(text.contains(from), "{from}");
        std::fs::write(&p, text.replace(from, to)).unwrap();
        refused(&["run", s(&p)], &wants, tmp.path(), &keep);
    }
}
