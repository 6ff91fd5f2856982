//! The scripting contract: `drape`, `ribbon`, `run` and `info` on the demo data.

mod common;

use georibbon::gocad::{self, Object};

fn ok(args: &[&str]) -> String {
    let out = common::georibbon(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "georibbon {args:?} failed: {stderr}");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn drape_writes_a_pline_with_one_line_per_trace() {
    let d = common::demo_dir();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("draped.pl");
    let stdout = ok(&[
        "drape",
        "--traces",
        d.join("traces.shp").to_str().unwrap(),
        "--dem",
        d.join("dem.asc").to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    // top_B.1, top_C.1, fault_F1.1 and top_A.1.
    assert!(stdout.contains("4 traces draped"), "{stdout}");
    let objs = gocad::read_path(&out).unwrap();
    assert_eq!(objs.len(), 1);
    assert_eq!(objs[0].part_count(), 4);
    assert_eq!(
        objs[0].crs().map(|c| c.name.as_str()),
        Some("WGS_1984_UTM_Zone_11N")
    );
    // --quiet prints nothing.
    let q = common::georibbon(&[
        "--quiet",
        "drape",
        "--traces",
        d.join("traces.shp").to_str().unwrap(),
        "--dem",
        d.join("dem.tif").to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(q.status.success());
    assert!(q.stdout.is_empty() && q.stderr.is_empty(), "{q:?}");
}

#[test]
fn ribbon_command_matches_the_pipeline() {
    let d = common::demo_dir();
    let tmp = tempfile::tempdir().unwrap();
    let ts = tmp.path().join("r.ts");
    let vs = tmp.path().join("s.vs");
    ok(&[
        "ribbon",
        "--traces",
        d.join("traces.shp").to_str().unwrap(),
        "--stations",
        d.join("stations.csv").to_str().unwrap(),
        "--dem",
        d.join("dem.tif").to_str().unwrap(),
        "--buffer",
        "100",
        "--width",
        "400",
        "--dip-field",
        "dip",
        "--dip-direction-field",
        "dip_direction",
        "--trace-id-field",
        "name",
        "-o",
        ts.to_str().unwrap(),
        "--stations-out",
        vs.to_str().unwrap(),
    ]);
    // The same ribbons as the demo pipeline (whose golden file is checked elsewhere),
    // apart from the object names' prefix, which both take from the trace ids.
    let got = gocad::read_path(&ts).unwrap();
    let want = gocad::read_path(&common::root().join("testdata/golden/demo/ribbons.ts")).unwrap();
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(&want) {
        assert_eq!(g.name(), w.name());
        assert_eq!(g.points(), w.points(), "{}", g.name());
        assert_eq!(g.triangle_count(), w.triangle_count());
    }
    let st = gocad::read_path(&vs).unwrap();
    assert!(
        matches!(&st[0], Object::VSet(v) if v.properties.iter().any(|p| p.name == "dip_azimuth"))
    );
}

#[test]
fn strike_field_gives_the_same_ribbons_as_dip_direction() {
    // Stations written with strike (right-hand rule) instead of dip direction.
    let d = common::demo_dir();
    let tmp = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(d.join("stations.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    let cols: Vec<&str> = header.split(',').collect();
    let dd = cols.iter().position(|c| *c == "dip_direction").unwrap();
    let mut out = header.replace("dip_direction", "strike") + "\n";
    for l in lines {
        let mut cells: Vec<String> = l.split(',').map(String::from).collect();
        let v: f64 = cells[dd].parse().unwrap();
        cells[dd] = ((v + 270.0) % 360.0).to_string();
        out += &(cells.join(",") + "\n");
    }
    let st = tmp.path().join("strike.csv");
    std::fs::write(&st, out).unwrap();
    let run = |stations: &str, extra: &[&str], ts: &str| {
        let ts = tmp.path().join(ts);
        let mut args = vec![
            "ribbon",
            "--traces",
            d.join("traces.shp").to_str().unwrap().to_string().leak(),
            "--stations",
            stations.to_string().leak(),
            "--dem",
            d.join("dem.tif").to_str().unwrap().to_string().leak(),
            "--buffer",
            "100",
            "--width",
            "200",
            "-o",
            ts.to_str().unwrap().to_string().leak(),
        ];
        args.extend_from_slice(extra);
        ok(&args);
        gocad::read_path(&ts).unwrap()
    };
    let a = run(d.join("stations.csv").to_str().unwrap(), &[], "a.ts");
    let b = run(st.to_str().unwrap(), &["--strike-field", "strike"], "b.ts");
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        for (p, q) in x.points().iter().zip(y.points()) {
            assert!((*p - *q).length() < 1e-6, "{}: {p} vs {q}", x.name());
        }
    }
}

#[test]
fn info_describes_demo_outputs_and_inputs() {
    let d = common::demo_dir();
    let g = common::root().join("testdata/golden/demo");
    let ts = ok(&["info", g.join("ribbons.ts").to_str().unwrap()]);
    assert!(
        ts.contains("TSurf") && ts.contains("top_B.1_ribbon"),
        "{ts}"
    );
    let shp = ok(&["info", d.join("traces.shp").to_str().unwrap()]);
    assert!(shp.to_lowercase().contains("polyline"), "{shp}");
    let dem = ok(&["info", d.join("dem.tif").to_str().unwrap()]);
    assert!(dem.contains("400") && dem.contains("250"), "{dem}");
    let bad = common::georibbon(&["info", d.join("pipeline.toml").to_str().unwrap()]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn quiet_run_prints_nothing_even_with_warnings() {
    // The demo warns (untied stations, fold-overs); --quiet prints nothing but errors.
    let tmp = tempfile::tempdir().unwrap();
    let loud = common::georibbon(&[
        "run",
        common::demo_dir().join("pipeline.toml").to_str().unwrap(),
        "--out-dir",
        tmp.path().join("a").to_str().unwrap(),
    ]);
    assert!(loud.status.success());
    assert!(String::from_utf8_lossy(&loud.stderr).contains("warning:"));
    let q = common::georibbon(&[
        "-q",
        "run",
        common::demo_dir().join("pipeline.toml").to_str().unwrap(),
        "--out-dir",
        tmp.path().join("b").to_str().unwrap(),
    ]);
    assert!(q.status.success());
    assert!(q.stdout.is_empty() && q.stderr.is_empty(), "{q:?}");
    assert_eq!(
        common::files_in(&tmp.path().join("a")),
        common::files_in(&tmp.path().join("b"))
    );
}
