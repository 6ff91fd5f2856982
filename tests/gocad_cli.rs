//! `georibbon convert` and `georibbon diff` end to end, through the binary.

use std::path::Path;
use std::process::Command;

use georibbon::gocad::{self, Object, TSurf};
use glam::DVec3;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_georibbon"))
}

mod common;

use common::realdata;

fn run(args: &[&Path]) -> (i32, String, String) {
    let out = bin().args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn surface() -> TSurf {
    let mut t = TSurf::from_triangles(
        "s",
        vec![
            DVec3::new(500000.0, 6500000.0, 10.0),
            DVec3::new(500010.0, 6500000.0, 11.0),
            DVec3::new(500010.0, 6500010.0, 12.0),
            DVec3::new(500000.0, 6500010.0, 13.0),
        ],
        vec![[0, 1, 2], [0, 2, 3]],
    );
    t.add_property("dip", 1, vec![10.0, 20.0, 30.0, 40.0])
        .unwrap();
    t.crs = Some(gocad::CoordinateSystem::new("UTM 33N"));
    t
}

fn diff_files(dir: &Path, a: &TSurf, b: &TSurf) -> (i32, String) {
    let (pa, pb) = (dir.join("a.ts"), dir.join("b.ts"));
    gocad::write_path(&pa, &[a.clone().into()]).unwrap();
    gocad::write_path(&pb, &[b.clone().into()]).unwrap();
    let (code, stdout, stderr) = run(&[Path::new("diff"), &pa, &pb]);
    (code, format!("{stdout}{stderr}"))
}

#[test]
fn cli_diff_finds_each_change_and_accepts_renumbering() {
    let dir = tempfile::tempdir().unwrap();
    let a = surface();
    let (code, out) = diff_files(dir.path(), &a, &a);
    assert_eq!(code, 0, "{out}");

    let mut moved = a.clone();
    moved.points[2].z += 0.5;
    let (code, out) = diff_files(dir.path(), &a, &moved);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("vertex 3 moved by 5.0"), "{out}");

    let mut flipped = a.clone();
    flipped.parts[0].triangles[0] = [0, 2, 1];
    let (code, out) = diff_files(dir.path(), &a, &flipped);
    assert_eq!(code, 1);
    assert!(out.contains("triangle 1 (TRGL 1 2 3) is flipped"), "{out}");

    let mut renamed = a.clone();
    renamed.properties[0].name = "dip_deg".into();
    let (code, out) = diff_files(dir.path(), &a, &renamed);
    assert_eq!(code, 1);
    assert!(out.contains("property 'dip' only in the first"), "{out}");
    assert!(
        out.contains("property 'dip_deg' only in the second"),
        "{out}"
    );

    let mut crs = a.clone();
    crs.crs = Some(gocad::CoordinateSystem::new("UTM 34N"));
    let (code, out) = diff_files(dir.path(), &a, &crs);
    assert_eq!(code, 1);
    assert!(out.contains("CRS NAME: 'UTM 33N' vs 'UTM 34N'"), "{out}");

    // Renumbered copy: the same file text with ids shifted by 100 and vertex lines
    // in reverse order.
    let mut text = Vec::new();
    gocad::write(&mut text, &[a.clone().into()]).unwrap();
    let text = String::from_utf8(text).unwrap();
    let mut vlines = Vec::new();
    let mut out_lines = Vec::new();
    for l in text.lines() {
        let mut t: Vec<String> = l.split(' ').map(String::from).collect();
        match t[0].as_str() {
            "PVRTX" => {
                t[1] = (t[1].parse::<u64>().unwrap() + 100).to_string();
                vlines.push(t.join(" "));
                continue;
            }
            "TRGL" => {
                for x in &mut t[1..] {
                    *x = (x.parse::<u64>().unwrap() + 100).to_string();
                }
            }
            "TFACE" => {
                out_lines.push(l.to_string());
                out_lines.push("@VERTICES@".into());
                continue;
            }
            _ => {}
        }
        out_lines.push(t.join(" "));
    }
    vlines.reverse();
    let renumbered = out_lines
        .join("\n")
        .replace("@VERTICES@", &vlines.join("\n"));
    let pb = dir.path().join("renumbered.ts");
    std::fs::write(&pb, renumbered).unwrap();
    let pa = dir.path().join("a.ts");
    gocad::write_path(&pa, &[a.into()]).unwrap();
    let (code, stdout, stderr) = run(&[Path::new("diff"), &pa, &pb]);
    assert_eq!(code, 0, "renumbered copy must agree: {stdout}{stderr}");

    // Tolerance.
    let (pa, pb) = (dir.path().join("a.ts"), dir.path().join("m.ts"));
    gocad::write_path(&pb, &[moved.into()]).unwrap();
    let (code, ..) = run(&[
        Path::new("diff"),
        &pa,
        &pb,
        Path::new("--tol"),
        Path::new("0.6"),
    ]);
    assert_eq!(code, 0);
}

#[test]
fn cli_convert_gocad_to_each_format() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("in.ts");
    gocad::write_path(&src, &[surface().into()]).unwrap();
    for ext in ["ts", "obj", "vtk", "csv", "vtp", "ply", "dxf"] {
        let out = dir.path().join(format!("out.{ext}"));
        let (code, _, err) = run(&[Path::new("convert"), &src, &out]);
        assert_eq!(code, 0, "{ext}: {err}");
        let text = String::from_utf8_lossy(&std::fs::read(&out).unwrap()).into_owned();
        let must = match ext {
            "ts" => "PVRTX 3 500010 6500010 12 30",
            "obj" => "f 1 3 4",
            "vtk" => "POLYGONS 2 8",
            "vtp" => "NumberOfPolys=\"2\"",
            "ply" => "element face 2\n",
            "dxf" => "3DFACE\n  8\ns\n",
            _ => "s,TSurf,0,2,500010,6500010,12,30",
        };
        assert!(text.contains(must), "{ext} lacks {must:?}:\n{text}");
    }
    let back = gocad::read_path(&dir.path().join("out.ts")).unwrap();
    assert_eq!(back, vec![Object::TSurf(surface()).with_gocad_defaults()]);
}

#[test]
fn cli_convert_csv_to_vset_and_pline() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("st.csv");
    std::fs::write(
        &csv,
        "id,X,Y,Z,dip,name,trace\n1,10.5,20,3,30,a,t1\n2,11,21,4,,b,t1\n3,12,22,5,45,c,t2\n",
    )
    .unwrap();
    let vs = dir.path().join("st.vs");
    let (code, _, err) = run(&[Path::new("convert"), &csv, &vs]);
    assert_eq!(code, 0, "{err}");
    let o = gocad::read_path(&vs).unwrap();
    assert_eq!(o[0].kind(), "VSet");
    assert_eq!(o[0].name(), "st");
    assert_eq!(o[0].points()[0], DVec3::new(10.5, 20.0, 3.0));
    let dip = o[0].properties().iter().find(|p| p.name == "dip").unwrap();
    assert_eq!(dip.values, vec![30.0, -99999.0, 45.0]);
    assert_eq!(dip.no_data, Some(-99999.0));
    assert!(
        o[0].properties().iter().all(|p| p.name != "name"),
        "text column kept"
    );
    // Points as VTK vertex cells: the legacy keyword is VERTICES (VTK's reader does not
    // know VERTS and drops the points' cells).
    let vtk = dir.path().join("st.vtk");
    let (code, _, err) = run(&[Path::new("convert"), &vs, &vtk]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&vtk).unwrap();
    assert!(
        text.contains("\nVERTICES 3 6\n") && !text.contains("VERTS"),
        "{text}"
    );

    let pl = dir.path().join("tr.pl");
    let out = bin()
        .args([Path::new("convert"), &csv, &pl])
        .args(["--line-field", "trace"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let o = gocad::read_path(&pl).unwrap();
    assert_eq!(
        (o[0].kind(), o[0].part_count(), o[0].segment_count()),
        ("PLine", 2, 1)
    );
}

#[test]
fn cli_convert_shapefiles_from_realdata() {
    let Some(rd) = realdata() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let lines = rd.join("map/gemgis_example01_local/interfaces1_lines.shp");
    let pl = dir.path().join("traces.pl");
    let (code, _, err) = run(&[Path::new("convert"), &lines, &pl]);
    assert_eq!(code, 0, "{err}");
    let o = gocad::read_path(&pl).unwrap();
    assert_eq!(o[0].kind(), "PLine");
    assert_eq!(o[0].part_count(), 3, "3 contact traces");
    assert_eq!(o[0].vertex_count(), 131);
    assert_eq!(o[0].segment_count(), 131 - 3);

    let pts = rd.join("map/gemgis_example01_local/orientations1.shp");
    let vs = dir.path().join("st.vs");
    let (code, _, err) = run(&[Path::new("convert"), &pts, &vs]);
    assert_eq!(code, 0, "{err}");
    let o = gocad::read_path(&vs).unwrap();
    assert_eq!(o[0].vertex_count(), 8);
    let dip = o[0].properties().iter().find(|p| p.name == "dip").unwrap();
    assert!(dip.values.iter().all(|&d| d == 30.5), "{:?}", dip.values);
    let az = o[0]
        .properties()
        .iter()
        .find(|p| p.name == "azimuth")
        .unwrap();
    assert!(az.values.iter().all(|&d| d == 180.0), "{:?}", az.values);
}

#[test]
fn cli_errors_exit_2_with_line() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.ts");
    std::fs::write(&bad, "GOCAD TSurf 1\nTFACE\nVRTX 1 0 0\nEND\n").unwrap();
    let (code, _, err) = run(&[Path::new("convert"), &bad, &dir.path().join("o.ts")]);
    assert_eq!(code, 2);
    assert!(
        err.contains("bad.ts") && err.contains("line 3") && err.contains("VRTX 1 0 0"),
        "{err}"
    );
    assert!(!dir.path().join("o.ts").exists());
}

#[test]
fn cli_convert_keeps_regions_and_atom_region_indicators() {
    // A gOcad fault export with REGION lines and the indicator block between the
    // vertices and the triangles.
    let src_text = "GOCAD TSurf 1\nHEADER {\nname:fault_1\n}\nTFACE\nVRTX 1 0 0 -100\nVRTX 2 100 0 -100\nVRTX 3 0 100 -150\nVRTX 4 100 100 -150\nREGION Region_1 0\nBEGIN_ATOM_REGION_INDICATORS\nARI 1 0\nARI 2 0\nARI 3 0\nARI 4 0\nEND_ATOM_REGION_INDICATORS\nTRGL 1 2 3\nTRGL 2 4 3\nBSTONE 1\nBORDER 5 1 2\nEND\n";
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("fault.ts");
    std::fs::write(&src, src_text).unwrap();
    let out = dir.path().join("out.ts");
    let (code, _, err) = run(&[Path::new("convert"), &src, &out]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(text, src_text, "convert changed the file");
}
