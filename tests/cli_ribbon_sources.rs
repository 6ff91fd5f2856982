//! `georibbon ribbon` without stations, as a user runs it on a fault layer: orientations
//! from the traces' text attributes, and the refusals of bad input (exit status 2, one
//! clear message, nothing written).

mod common;

use std::path::{Path, PathBuf};

use georibbon::gis::{self, AttrValue, Dem, GeoTransform, Trace};
use georibbon::gocad::{self, Object};

fn text(s: &str) -> AttrValue {
    AttrValue::Text(s.into())
}

/// A flat DEM (200 x 200 cells of 10 m at 300 m) and a fault layer whose `dip` and
/// `dip_dir` fields are text; `dips` gives each fault's dip text, `widths` its width.
fn fault_map(dir: &Path, dips: [&str; 2], widths: [AttrValue; 2]) -> (PathBuf, PathBuf) {
    let t = GeoTransform {
        x0: 0.0,
        y0: 2000.0,
        dx: 10.0,
        dy: -10.0,
    };
    let dem = Dem::new(200, 200, t, vec![300.0; 40_000]).expect("dem");
    let dem_path = dir.join("dem.asc");
    dem.write_asc(&dem_path).expect("write dem");
    let lines = [
        vec![(300.0, 200.0), (700.0, 600.0), (1100.0, 1000.0)],
        vec![(1200.0, 300.0), (1500.0, 900.0), (1700.0, 1500.0)],
    ];
    let traces: Vec<Trace> = lines
        .iter()
        .zip(dips.iter().zip(widths))
        .enumerate()
        .map(|(i, (l, (dip, w)))| Trace {
            id: format!("F{}", i + 1),
            feature: i,
            part: 0,
            attrs: vec![
                ("name".into(), text(&format!("F{}", i + 1))),
                ("dip".into(), text(dip)),
                ("dip_dir".into(), text("45")),
                ("width".into(), w),
            ],
            line: geo::LineString::from(l.clone()),
            z: None,
        })
        .collect();
    let shp = dir.join("faults.shp");
    gis::write_traces(&shp, &traces, None).expect("write faults");
    (shp, dem_path)
}

fn args<'a>(shp: &'a str, dem: &'a str, out: &'a str, more: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec![
        "ribbon",
        "--traces",
        shp,
        "--dem",
        dem,
        "--trace-dip-field",
        "dip",
        "--trace-dip-direction-field",
        "dip_dir",
        "-o",
        out,
    ];
    v.extend_from_slice(more);
    v
}

#[test]
fn fault_layer_with_text_attributes_gives_vertical_ribbons() {
    let dir = tempfile::tempdir().expect("tmp");
    let n = || AttrValue::Number(250.0);
    let (shp, dem) = fault_map(dir.path(), ["90", "90"], [n(), n()]);
    let out = dir.path().join("faults.ts");
    let (s, d, o) = (
        shp.to_str().unwrap(),
        dem.to_str().unwrap(),
        out.to_str().unwrap(),
    );
    let r = common::georibbon(&args(s, d, o, &["--width", "400"]));
    let stdout = String::from_utf8_lossy(&r.stdout);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(
        stdout.contains("2 ribbons") && stdout.contains("2 from attributes"),
        "{stdout}"
    );
    assert!(
        !stdout.contains("stations tied"),
        "no stations were given: {stdout}"
    );
    let objs = gocad::read_path(&out).expect("read");
    assert_eq!(objs.len(), 2);
    for obj in &objs {
        let Object::TSurf(ts) = obj else {
            panic!("not a TSurf: {obj:?}")
        };
        let p = &ts.points;
        for t in ts.parts.iter().flat_map(|part| part.triangles.iter()) {
            let n = (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]).normalize();
            let tilt = n.z.abs().asin().to_degrees();
            assert!(
                tilt < 0.1,
                "{}: triangle {t:?} is {tilt} deg off vertical",
                ts.header.name
            );
        }
        let zmin = p.iter().map(|q| q.z).fold(f64::INFINITY, f64::min);
        assert!(
            (zmin - (300.0 - 400.0)).abs() < 1e-6,
            "{}: deepest z {zmin}",
            ts.header.name
        );
    }
}

fn fails(a: &[&str], out_dir: &Path, wants: &[&str]) {
    let before = common::files_in(out_dir);
    let r = common::georibbon(a);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{a:?}: {stderr}");
    for w in wants {
        assert!(stderr.contains(w), "{a:?}: missing {w:?} in: {stderr}");
    }
    assert!(
        !stderr.contains("Error {") && !stderr.contains("kind:"),
        "debug text: {stderr}"
    );
    assert_eq!(stderr.trim().lines().count(), 1, "one message: {stderr}");
    assert_eq!(common::files_in(out_dir), before, "{a:?} wrote something");
}

#[test]
fn bad_fault_input_is_refused_with_one_clear_message() {
    let dir = tempfile::tempdir().expect("tmp");
    let d = dir.path();
    let n = |v: f64| AttrValue::Number(v);
    let out = d.join("out.ts");
    let o = out.to_str().unwrap();

    let (shp, dem) = fault_map(d, ["90", "abc"], [n(250.0), n(250.0)]);
    let (s, m) = (shp.to_str().unwrap(), dem.to_str().unwrap());
    fails(
        &args(s, m, o, &["--width", "400"]),
        d,
        &[
            "faults.shp",
            "feature 2",
            "\"dip\"",
            "\"abc\"",
            "not a number",
        ],
    );

    let (shp, dem) = fault_map(d, ["90", "90"], [n(250.0), n(250.0)]);
    let (s, m) = (shp.to_str().unwrap(), dem.to_str().unwrap());
    fails(
        &args(
            s,
            m,
            o,
            &[
                "--width",
                "400",
                "--thickness",
                "-5",
                "--solids-out",
                "solids.ts",
            ],
        ),
        d,
        &["thickness", "-5", "> 0"],
    );
    fails(
        &args(
            s,
            m,
            o,
            &["--width", "400", "--from-geometry", "--window", "5"],
        ),
        d,
        &["window", "5 m", "drape spacing 10 m"],
    );

    let (shp, dem) = fault_map(d, ["90", "90"], [n(250.0), AttrValue::Null]);
    let (s, m) = (shp.to_str().unwrap(), dem.to_str().unwrap());
    fails(
        &args(s, m, o, &["--width-field", "width"]),
        d,
        &[
            "faults.shp",
            "feature 2",
            "\"width\"",
            "F2",
            "every trace needs a width",
        ],
    );
}
