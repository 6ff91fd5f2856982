//! The pipeline's orientation sources (stations, trace attributes, geometry), widths,
//! trimming, neighbours and solids, run end to end on small maps the tests write, and
//! its refusals of bad input (nothing written).

mod common;

use std::path::{Path, PathBuf};

use georibbon::gis::{self, AttrValue, Dem, GeoTransform, Trace};
use georibbon::gocad::{self, Object};
use georibbon::pipeline::{self, Config, NoProgress, OrientationSource};
use glam::DVec3;

const Z0: f64 = 500.0;

/// A flat DEM at `Z0` m: 200 x 200 cells of 10 m, corner at (0, 0).
fn flat_dem(dir: &Path) -> PathBuf {
    let t = GeoTransform {
        x0: 0.0,
        y0: 2000.0,
        dx: 10.0,
        dy: -10.0,
    };
    let dem = Dem::new(200, 200, t, vec![Z0; 200 * 200]).expect("dem");
    let p = dir.join("dem.asc");
    dem.write_asc(&p).expect("write dem");
    p
}

fn trace(id: &str, feature: usize, pts: &[(f64, f64)], attrs: &[(&str, AttrValue)]) -> Trace {
    let mut a = vec![("id".to_string(), AttrValue::Text(id.into()))];
    a.extend(attrs.iter().map(|(n, v)| (n.to_string(), v.clone())));
    Trace {
        id: id.into(),
        feature,
        part: 0,
        attrs: a,
        line: geo::LineString::from(pts.to_vec()),
        z: None,
    }
}

fn text(s: &str) -> AttrValue {
    AttrValue::Text(s.into())
}

/// Two faults as lines with text `dip` / `dip_dir` fields, as a survey's fault layer
/// carries them.
fn write_faults(dir: &Path, dip: [&str; 2], dd: [&str; 2]) -> PathBuf {
    let p = dir.join("faults.shp");
    let faults = [
        trace(
            "F1",
            0,
            &[(300.0, 200.0), (700.0, 600.0), (1100.0, 1000.0)],
            &[("dip", text(dip[0])), ("dip_dir", text(dd[0]))],
        ),
        trace(
            "F2",
            1,
            &[(1200.0, 300.0), (1500.0, 900.0), (1700.0, 1500.0)],
            &[("dip", text(dip[1])), ("dip_dir", text(dd[1]))],
        ),
    ];
    gis::write_traces(&p, &faults, None).expect("write faults");
    p
}

fn fault_config(dir: &Path, traces: PathBuf, width: f64) -> Config {
    let mut cfg = Config::new(traces, flat_dem(dir), width);
    cfg.traces.dip_field = Some("dip".into());
    cfg.traces.dip_direction_field = Some("dip_dir".into());
    cfg.output.dir = dir.join("out");
    cfg
}

fn tri_normal(p: &[DVec3], t: [usize; 3]) -> DVec3 {
    (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]])
}

#[test]
fn faults_from_text_attributes_give_vertical_ribbons_the_full_width_down() {
    let dir = tempfile::tempdir().expect("tmp");
    let width = 300.0;
    let cfg = fault_config(
        dir.path(),
        write_faults(dir.path(), ["90", "90"], ["45", "45"]),
        width,
    );
    let model = pipeline::build(&cfg, &mut NoProgress).expect("build");
    assert_eq!(model.ribbons.len(), 2, "one ribbon per fault");
    for mr in &model.ribbons {
        let r = &mr.ribbon;
        assert_eq!(mr.source, OrientationSource::Attribute);
        assert!(!r.triangles.is_empty());
        for t in &r.triangles {
            let n = tri_normal(&r.points, *t).normalize();
            // A vertical triangle has a horizontal normal.
            let tilt = n.z.abs().asin().to_degrees();
            assert!(
                tilt < 0.1,
                "triangle {t:?} of {} is {tilt} deg off vertical",
                mr.trace
            );
        }
        for c in 0..r.columns {
            let top = r.points[r.index(c, 0)];
            let bottom = r.points[r.index(c, r.rows - 1)];
            assert!((top.z - Z0).abs() < 1e-9, "trace on the DEM: {top}");
            let d = top - bottom;
            assert!(
                (d.z - width).abs() < 1e-6 && d.truncate().length() < 1e-6,
                "column {c}: bottom {bottom} is not {width} m straight below {top}"
            );
        }
        assert!(mr.control_distance.iter().all(|&d| d == 0.0));
    }
    // Written and read back: the ribbons carry their source code.
    pipeline::run_config(&cfg, &mut NoProgress).expect("run");
    let objs = gocad::read_path(&dir.path().join("out/ribbons.ts")).expect("read");
    assert_eq!(objs.len(), 2);
    for o in &objs {
        let Object::TSurf(ts) = o else {
            panic!("not a TSurf: {o:?}")
        };
        let src = ts
            .properties
            .iter()
            .find(|p| p.name == "source")
            .expect("source property");
        assert!(
            src.values.iter().all(|&v| v == 2.0),
            "source codes {:?}",
            &src.values[..4]
        );
    }
    assert!(
        !dir.path().join("out/stations.vs").exists(),
        "no stations, no VSet"
    );
}

#[test]
fn fault_attribute_placeholders_mean_no_value() {
    let dir = tempfile::tempdir().expect("tmp");
    let cfg = fault_config(
        dir.path(),
        write_faults(dir.path(), ["80", "-999"], ["120", ""]),
        200.0,
    );
    let model = pipeline::build(&cfg, &mut NoProgress).expect("build");
    assert_eq!(model.ribbons.len(), 1, "F2's -999 / empty give no ribbon");
    let o = model.ribbons[0].ribbon.orientations[0];
    assert!((o.dip_deg() - 80.0).abs() < 1e-9 && (o.dip_direction_deg() - 120.0).abs() < 1e-9);
    assert!(
        model
            .warnings
            .iter()
            .any(|w| w.message.contains("F2") && w.message.contains("no ribbon")),
        "{:?}",
        model.warnings
    );
}

fn run_err(cfg: &Config) -> String {
    let out = cfg.output.dir.clone();
    let e = pipeline::run_config(cfg, &mut NoProgress).expect_err("must fail");
    assert!(
        !out.exists(),
        "nothing may be written on error: {:?}",
        common::files_in(&out)
    );
    e.to_string()
}

#[test]
fn bad_trace_attribute_is_named_and_nothing_is_written() {
    let dir = tempfile::tempdir().expect("tmp");
    let cfg = fault_config(
        dir.path(),
        write_faults(dir.path(), ["90", "abc"], ["45", "45"]),
        200.0,
    );
    let e = run_err(&cfg);
    for want in [
        "faults.shp",
        "feature 2",
        "F2",
        "\"dip\"",
        "\"abc\"",
        "number",
    ] {
        assert!(e.contains(want), "missing {want:?} in: {e}");
    }
    let dir = tempfile::tempdir().expect("tmp");
    let cfg = fault_config(
        dir.path(),
        write_faults(dir.path(), ["90", "95"], ["45", "45"]),
        200.0,
    );
    let e = run_err(&cfg);
    assert!(e.contains("\"95\"") && e.contains("[0, 90]"), "{e}");
}

#[test]
fn width_field_per_trace_and_missing_width_is_an_error() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = dir.path().join("faults.shp");
    let ts = [
        trace(
            "A",
            0,
            &[(300.0, 200.0), (700.0, 600.0)],
            &[
                ("dip", text("90")),
                ("dip_dir", text("45")),
                ("width", AttrValue::Number(120.0)),
            ],
        ),
        trace(
            "B",
            1,
            &[(1200.0, 300.0), (1500.0, 900.0)],
            &[
                ("dip", text("90")),
                ("dip_dir", text("45")),
                ("width", AttrValue::Number(250.0)),
            ],
        ),
    ];
    gis::write_traces(&p, &ts, None).expect("write");
    let mut cfg = fault_config(dir.path(), p.clone(), 0.0);
    cfg.traces.width_field = Some("width".into());
    let model = pipeline::build(&cfg, &mut NoProgress).expect("build");
    for (mr, want) in model.ribbons.iter().zip([120.0, 250.0]) {
        let r = &mr.ribbon;
        let d = r.points[r.index(0, 0)].z - r.points[r.index(0, r.rows - 1)].z;
        assert!(
            (d - want).abs() < 1e-6,
            "ribbon {} reaches {d} m, want {want}",
            mr.trace
        );
    }
    // One feature without a width.
    let ts2 = [ts[0].clone(), {
        let mut t = ts[1].clone();
        t.attrs[3].1 = AttrValue::Null;
        t
    }];
    gis::write_traces(&p, &ts2, None).expect("write");
    let e = run_err(&cfg);
    for want in ["feature 2", "\"width\"", "B"] {
        assert!(e.contains(want), "missing {want:?} in: {e}");
    }
}

#[test]
fn bad_options_are_refused_before_anything_is_read() {
    let dir = tempfile::tempdir().expect("tmp");
    let mut cfg = fault_config(
        dir.path(),
        write_faults(dir.path(), ["90", "90"], ["45", "45"]),
        200.0,
    );
    cfg.ribbon.thickness = Some(-5.0);
    let e = cfg.check().expect_err("negative thickness").to_string();
    assert!(e.contains("ribbon.thickness") && e.contains("-5"), "{e}");
    let e = run_err(&cfg);
    assert!(e.contains("thickness"), "{e}");

    // A geometry window shorter than the drape spacing (the DEM's 10 m cells).
    let mut cfg = fault_config(
        dir.path(),
        write_faults(dir.path(), ["", ""], ["", ""]),
        200.0,
    );
    cfg.orient.from_geometry = true;
    cfg.orient.window = Some(5.0);
    let e = run_err(&cfg);
    assert!(e.contains('5') && e.contains("10"), "{e}");
}

#[test]
fn solid_fault_ribbons_are_closed_slabs() {
    let dir = tempfile::tempdir().expect("tmp");
    let mut cfg = fault_config(
        dir.path(),
        write_faults(dir.path(), ["60", "60"], ["135", "135"]),
        200.0,
    );
    cfg.ribbon.thickness = Some(20.0);
    let report = pipeline::run_config(&cfg, &mut NoProgress).expect("run");
    assert!(
        report.outputs.iter().any(|p| p.ends_with("solids.ts")),
        "{:?}",
        report.outputs
    );
    let objs = gocad::read_path(&dir.path().join("out/solids.ts")).expect("read");
    assert_eq!(objs.len(), 2);
    for o in &objs {
        let Object::TSurf(ts) = o else {
            panic!("not a TSurf")
        };
        // Every undirected edge in exactly two triangles, once in each direction.
        let mut edges = std::collections::HashMap::new();
        for t in ts.parts.iter().flat_map(|p| p.triangles.iter()) {
            for k in 0..3 {
                *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0usize) += 1;
            }
        }
        for (&(a, b), &n) in &edges {
            assert_eq!(n, 1, "directed edge {a}-{b} used {n} times");
            assert_eq!(edges.get(&(b, a)), Some(&1), "edge {a}-{b} has no twin");
        }
    }
}

#[test]
fn a_field_the_traces_lack_is_named_with_the_fields_they_have() {
    let dir = tempfile::tempdir().expect("tmp");
    let mut cfg = fault_config(
        dir.path(),
        write_faults(dir.path(), ["90", "90"], ["45", "45"]),
        200.0,
    );
    cfg.traces.dip_field = Some("Dip_Angle".into());
    let e = run_err(&cfg);
    for want in [
        "faults.shp",
        "feature 1",
        "no field \"Dip_Angle\"",
        "dip, dip_dir",
    ] {
        assert!(e.contains(want), "missing {want:?} in: {e}");
    }
}
