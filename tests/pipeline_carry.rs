//! Station fields carried along the ribbons (`[ribbon] carry`, `--carry-field`), the
//! lineation (`carry_lineation`) and the traces' fields (`carry_trace_fields`), on the
//! demo's traces, stations and DEM: checked against closed forms (a field linear in arc
//! length), against the neighbouring stations' range (random uneven data, fixed seeds),
//! the reach, and in the GOCAD file read back.

mod common;

use std::path::Path;

use georibbon::curve::polyline_arc_lengths;
use georibbon::gocad::{self, Object, DEFAULT_NO_DATA};
use georibbon::orient::ScalarInterpolation;
use georibbon::pipeline::{self, Config, Model, NoProgress};

/// The demo's configuration on the inputs in `d`, with `stations`.
fn config(d: &Path, stations: &Path) -> Config {
    let mut cfg = Config::new(d.join("traces.shp"), d.join("dem.tif"), 400.0)
        .with_stations(stations.to_path_buf(), 100.0);
    cfg.traces.id_field = Some("name".into());
    cfg.stations.id_field = Some("id".into());
    cfg.stations.dip_field = Some("dip".into());
    cfg.stations.overturned_field = Some("overturned".into());
    cfg
}

/// The demo's stations CSV with extra columns, one value per station from `extra`
/// (the station's 0-based row and its tie (trace, s) in `model`, if tied).
fn write_stations(
    d: &Path,
    name: &str,
    columns: &[&str],
    model: &Model,
    extra: &dyn Fn(usize, Option<(usize, f64)>) -> Vec<String>,
) -> std::path::PathBuf {
    let text = std::fs::read_to_string(d.join("stations.csv")).unwrap();
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        if i == 0 {
            out.push_str(&format!("{line},{}\n", columns.join(",")));
            continue;
        }
        let row = i - 1;
        let tie = model
            .tied
            .iter()
            .find(|t| t.index == row)
            .map(|t| (t.trace, t.s));
        out.push_str(&format!("{line},{}\n", extra(row, tie).join(",")));
    }
    let p = d.join(name);
    std::fs::write(&p, out).unwrap();
    p
}

fn demo() -> (tempfile::TempDir, Model) {
    let tmp = tempfile::tempdir().unwrap();
    common::copy_demo(tmp.path());
    let d = tmp.path();
    let model = pipeline::build(&config(d, &d.join("stations.csv")), &mut NoProgress).unwrap();
    (tmp, model)
}

/// The arc length of each column of ribbon `k` (its trace's vertices).
fn columns_s(model: &Model, k: usize) -> Vec<f64> {
    polyline_arc_lengths(&model.traces[model.ribbons[k].trace].points)
}

#[test]
fn a_field_linear_in_arc_length_comes_out_linear() {
    let (tmp, model) = demo();
    let d = tmp.path();
    // Per trace t: value = 10 + t + 0.0137 s.
    let f = |t: usize, s: f64| 10.0 + t as f64 + 0.0137 * s;
    let st = write_stations(d, "lin.csv", &["thick"], &model, &|_, tie| {
        vec![tie.map_or("5".into(), |(t, s)| format!("{:.17}", f(t, s)))]
    });
    for m in [ScalarInterpolation::Pchip, ScalarInterpolation::Linear] {
        let mut cfg = config(d, &st);
        cfg.ribbon.carry = vec!["thick".into()];
        cfg.ribbon.carry_interpolation = m;
        let got = pipeline::build(&cfg, &mut NoProgress).unwrap();
        let mut checked = 0;
        for (k, r) in got.ribbons.iter().enumerate() {
            let p = &r.carried.properties[0];
            assert_eq!(p.name, "attr_thick");
            let controls: Vec<f64> = got
                .tied
                .iter()
                .filter(|t| t.trace == r.trace)
                .map(|t| t.s)
                .collect();
            if controls.len() < 2 {
                continue;
            }
            let (lo, hi) = controls
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &s| {
                    (a.min(s), b.max(s))
                });
            for (c, s) in columns_s(&got, k).iter().enumerate() {
                if *s < lo || *s > hi {
                    continue;
                }
                let want = f(r.trace, *s);
                assert!(
                    (p.per_column[c] - want).abs() <= 1e-9,
                    "{m:?} ribbon {k} column {c} at s = {s}: {} vs {want}",
                    p.per_column[c]
                );
                checked += 1;
            }
        }
        assert!(
            checked > 100,
            "{m:?}: only {checked} columns between stations"
        );
    }
}

#[test]
fn random_uneven_values_stay_within_their_neighbouring_stations() {
    let (tmp, model) = demo();
    let d = tmp.path();
    let mut seed = 0x15u64;
    let mut next = move || {
        // SplitMix64.
        seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = seed;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let values: Vec<f64> = (0..200)
        .map(|_| (next() - 0.5) * 10f64.powf(3.0 * next()))
        .collect();
    let st = write_stations(d, "rnd.csv", &["grade"], &model, &|row, _| {
        vec![format!("{:.17}", values[row])]
    });
    let mut cfg = config(d, &st);
    cfg.ribbon.carry = vec!["grade".into()];
    let got = pipeline::build(&cfg, &mut NoProgress).unwrap();
    let mut spans = 0;
    for (k, r) in got.ribbons.iter().enumerate() {
        let p = &r.carried.properties[0];
        let mut ctl: Vec<(f64, f64)> = got
            .tied
            .iter()
            .filter(|t| t.trace == r.trace)
            .map(|t| (t.s, values[t.index]))
            .collect();
        ctl.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (c, s) in columns_s(&got, k).iter().enumerate() {
            let v = p.per_column[c];
            let j = ctl.partition_point(|x| x.0 <= *s);
            let (lo, hi) = if j == 0 {
                (ctl[0].1, ctl[0].1)
            } else if j == ctl.len() {
                (ctl[j - 1].1, ctl[j - 1].1)
            } else {
                spans += 1;
                (ctl[j - 1].1.min(ctl[j].1), ctl[j - 1].1.max(ctl[j].1))
            };
            let tol = 1e-12 * lo.abs().max(hi.abs());
            assert!(
                v >= lo - tol && v <= hi + tol,
                "ribbon {k} column {c} at s = {s}: {v} outside [{lo}, {hi}] of its stations {ctl:?}"
            );
        }
    }
    assert!(spans > 100, "only {spans} columns between two stations");
}

#[test]
fn reach_gives_no_data_beyond_and_values_within() {
    let (tmp, model) = demo();
    let d = tmp.path();
    let st = write_stations(d, "reach.csv", &["thick"], &model, &|row, _| {
        vec![format!("{}", 1.0 + row as f64)]
    });
    let reach = 150.0;
    let mut cfg = config(d, &st);
    // Named twice, in another case: carried once, named as the file spells it.
    cfg.ribbon.carry = vec!["THICK".into(), "thick".into()];
    cfg.ribbon.carry_reach = Some(reach);
    let with = pipeline::build(&cfg, &mut NoProgress).unwrap();
    for r in &with.ribbons {
        let names: Vec<&str> = r
            .carried
            .properties
            .iter()
            .map(|p| p.name.as_str())
            .collect();
        assert_eq!(names, ["attr_thick"]);
    }
    cfg.ribbon.carry_reach = None;
    let without = pipeline::build(&cfg, &mut NoProgress).unwrap();
    let (mut beyond, mut within) = (0, 0);
    for (k, r) in with.ribbons.iter().enumerate() {
        let ctl: Vec<f64> = with
            .tied
            .iter()
            .filter(|t| t.trace == r.trace)
            .map(|t| t.s)
            .collect();
        let free = &without.ribbons[k].carried.properties[0].per_column;
        for (c, s) in columns_s(&with, k).iter().enumerate() {
            let dist = ctl
                .iter()
                .map(|x| (x - s).abs())
                .fold(f64::INFINITY, f64::min);
            let v = r.carried.properties[0].per_column[c];
            if dist > reach {
                assert_eq!(
                    v, DEFAULT_NO_DATA,
                    "ribbon {k} column {c}: {dist} m from a station"
                );
                beyond += 1;
            } else {
                assert_eq!(v, free[c], "ribbon {k} column {c}: {dist} m from a station");
                within += 1;
            }
        }
    }
    assert!(
        beyond > 10 && within > 10,
        "beyond {beyond}, within {within}"
    );
}

#[test]
fn missing_values_are_no_data_and_reported() {
    let (tmp, model) = demo();
    let d = tmp.path();
    // Every third tied station without a value; traces 0's stations none at all.
    let st = write_stations(d, "gaps.csv", &["thick"], &model, &|row, tie| match tie {
        Some((0, _)) => vec!["".into()],
        _ if row % 3 == 0 => vec!["".into()],
        _ => vec!["2.5".into()],
    });
    let mut cfg = config(d, &st);
    cfg.ribbon.carry = vec!["thick".into()];
    let got = pipeline::build(&cfg, &mut NoProgress).unwrap();
    let notes: Vec<String> = got
        .warnings
        .iter()
        .filter(|w| w.kind == pipeline::WarningKind::CarryMissing)
        .map(|w| w.message.clone())
        .collect();
    let used = got
        .tied
        .iter()
        .filter(|t| got.ribbons.iter().any(|r| r.trace == t.trace))
        .count();
    let missing = got
        .tied
        .iter()
        .filter(|t| got.ribbons.iter().any(|r| r.trace == t.trace))
        .filter(|t| t.trace == 0 || t.index % 3 == 0)
        .count();
    assert!(
        notes
            .iter()
            .any(|n| n.contains(&format!("{missing} of the {used} stations"))),
        "{notes:?}"
    );
    let r0 = got
        .ribbons
        .iter()
        .find(|r| r.trace == 0)
        .expect("a ribbon of trace 0");
    assert!(r0.carried.properties[0]
        .per_column
        .iter()
        .all(|&v| v == DEFAULT_NO_DATA));
    assert!(
        notes.iter().any(|n| n.contains("no-data value -99999")),
        "{notes:?}"
    );
}

#[test]
fn the_cli_writes_carried_properties_lineation_and_header_keys() {
    let (tmp, model) = demo();
    let d = tmp.path();
    let st = write_stations(
        d,
        "all.csv",
        &["thick", "plunge", "trend"],
        &model,
        &|row, _| {
            vec![
                format!("{}", 3.0 + row as f64 * 0.1),
                format!("{}", 10.0 + (row % 7) as f64),
                format!("{}", (170.0 + row as f64 * 3.0) % 360.0),
            ]
        },
    );
    let out = d.join("carried.ts");
    let o = common::georibbon(&[
        "ribbon",
        "--traces",
        d.join("traces.shp").to_str().unwrap(),
        "--dem",
        d.join("dem.tif").to_str().unwrap(),
        "--stations",
        st.to_str().unwrap(),
        "--buffer",
        "100",
        "--width",
        "400",
        "--trace-id-field",
        "name",
        "--carry-field",
        "thick",
        "--carry-lineation",
        "plunge,trend",
        "--carry-reach",
        "300",
        "--carry-trace-fields",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let objs = gocad::read_path(&out).unwrap();
    assert!(!objs.is_empty());
    let mut some_no_data = false;
    for obj in &objs {
        let Object::TSurf(ts) = obj else {
            panic!("not a TSurf")
        };
        let n = ts.points.len();
        let p = ts.property("attr_thick").expect("attr_thick");
        assert_eq!((p.esize, p.values.len()), (1, n));
        assert_eq!(p.no_data, Some(DEFAULT_NO_DATA));
        some_no_data |= p.values.contains(&DEFAULT_NO_DATA);
        let l = ts.property("lineation").expect("lineation");
        assert_eq!((l.esize, l.values.len()), (3, 3 * n));
        for v in l.values.chunks(3) {
            if v[0] == DEFAULT_NO_DATA {
                continue;
            }
            let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            assert!((len - 1.0).abs() < 1e-9 && v[2] <= 0.0, "{v:?}");
        }
        for name in ["lineation_plunge", "lineation_trend"] {
            assert!(ts.property(name).is_some(), "{name}");
        }
        // The trace's text fields in the header, kept by the reader.
        let kind = ts
            .header
            .get("*georibbon*kind")
            .expect("*georibbon*kind key");
        assert!(!kind.is_empty());
        assert!(ts.header.get("*georibbon*name").is_some());
    }
    assert!(
        some_no_data,
        "a reach of 300 m leaves some vertices without a value"
    );
}

#[test]
fn numeric_trace_fields_are_constant_properties_and_text_fields_header_keys() {
    let tmp = tempfile::tempdir().unwrap();
    common::copy_demo(tmp.path());
    let d = tmp.path();
    let mut traces =
        georibbon::gis::read_traces(&d.join("traces.shp"), &georibbon::gis::TraceOptions::new())
            .unwrap();
    for t in &mut traces {
        t.attrs.push((
            "throw".into(),
            georibbon::gis::AttrValue::Number(10.0 * (t.feature + 1) as f64),
        ));
    }
    let prj = std::fs::read_to_string(d.join("traces.prj")).unwrap();
    georibbon::gis::write_traces(&d.join("traces.shp"), &traces, Some(&prj)).unwrap();
    let mut cfg = config(d, &d.join("stations.csv"));
    cfg.ribbon.carry_trace_fields = true;
    let model = pipeline::build(&cfg, &mut NoProgress).unwrap();
    let objs = pipeline::to_gocad(&model, "t").unwrap();
    assert!(!objs.ribbons.is_empty());
    for (ts, mr) in objs.ribbons.iter().zip(&model.ribbons) {
        let t = &model.traces[mr.trace].trace;
        let want = 10.0 * (t.feature + 1) as f64;
        let p = ts.property("attr_throw").expect("attr_throw");
        assert!(
            p.values.iter().all(|&v| v == want),
            "{}: attr_throw should be {want} everywhere",
            ts.header.name
        );
        let horizon = t
            .attrs
            .iter()
            .find(|(n, _)| n == "horizon")
            .map(|(_, v)| v.to_string())
            .unwrap();
        assert_eq!(ts.header.get("*georibbon*horizon"), Some(horizon.as_str()));
        let kind = t
            .attrs
            .iter()
            .find(|(n, _)| n == "kind")
            .map(|(_, v)| v.to_string());
        assert_eq!(ts.header.get("*georibbon*kind"), kind.as_deref());
        // No text field becomes a property, no number a header key.
        assert!(ts.property("attr_horizon").is_none());
        assert!(ts.header.get("*georibbon*throw").is_none());
    }
}

#[test]
fn skeleton_surface_property_reproduces_a_linear_field_from_hard_controls() {
    let tmp = tempfile::tempdir().unwrap();
    common::copy_demo(tmp.path());
    let d = tmp.path();
    let mut cfg = Config::from_path(&d.join("pipeline.toml")).unwrap();
    cfg.resolve_paths(d);
    let first = pipeline::build(&cfg, &mut NoProgress).unwrap();
    let surface = &first
        .skeleton
        .as_ref()
        .expect("the demo's skeleton")
        .surface;
    // Hard controls at every 37th vertex: a linear function of map position.
    let f = |p: glam::DVec3| 2.0 + 0.001 * (p.x - 500_000.0) + 0.0005 * (p.y - 4_100_000.0);
    let mut csv = String::from("x,y,z,grade\n");
    let picked: Vec<usize> = (0..surface.points.len()).step_by(37).collect();
    for &v in &picked {
        let p = surface.points[v];
        csv.push_str(&format!(
            "{:.17},{:.17},{:.17},{:.17}\n",
            p.x,
            p.y,
            p.z,
            f(p)
        ));
    }
    std::fs::write(d.join("grade.csv"), csv).unwrap();
    let text = std::fs::read_to_string(d.join("pipeline.toml"))
        .unwrap()
        .replace(
        "[skeleton]\n",
        "[skeleton]\nproperty = \"grade\"\nproperty_values = \"grade.csv\"\nproperty_hard = true\n",
    );
    std::fs::write(d.join("pipeline.toml"), text).unwrap();
    let mut cfg = Config::from_path(&d.join("pipeline.toml")).unwrap();
    cfg.resolve_paths(d);
    let model = pipeline::build(&cfg, &mut NoProgress).unwrap();
    let sk = model.skeleton.as_ref().unwrap();
    assert_eq!(sk.surface.points, surface.points, "same surface");
    let (name, values) = sk.property.as_ref().expect("the surface's property");
    assert_eq!(name, "grade");
    for &v in &picked {
        let want = f(surface.points[v]);
        assert!(
            (values[v] - want).abs() <= 1e-9 * want.abs().max(1.0),
            "hard control at vertex {v}: {} vs {want}",
            values[v]
        );
    }
    // Between the controls (every 37th vertex) the linear function they sample is
    // reproduced (its affine trend is removed before the smoothing: the residual is 0).
    let truth: Vec<f64> = surface.points.iter().map(|&p| f(p)).collect();
    let (lo, hi) = truth
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let worst = values
        .iter()
        .zip(&truth)
        .map(|(v, t)| (v - t).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "skeleton property: worst error {worst:.3e} over a range of {:.3}",
        hi - lo
    );
    assert!(
        worst <= 1e-9,
        "worst error {worst} over a range [{lo}, {hi}]"
    );
    let objs = pipeline::to_gocad(&model, "demo").unwrap();
    let p = objs
        .skeleton
        .unwrap()
        .surface
        .property("grade")
        .cloned()
        .expect("written");
    assert_eq!(p.values.len(), surface.points.len());
}

#[test]
fn the_pipeline_file_reads_the_carry_keys() {
    let text = r#"
[inputs]
traces = "t.shp"
stations = "s.csv"
dem = "d.tif"
[tie]
buffer = 100.0
[ribbon]
width = 300.0
carry = ["thickness", "grade"]
carry_interpolation = "linear"
carry_reach = 250.0
carry_lineation = ["plunge", "trend"]
carry_trace_fields = true
"#;
    let cfg = Config::from_toml(text, Path::new("p.toml")).unwrap();
    assert_eq!(cfg.ribbon.carry, ["thickness", "grade"]);
    assert_eq!(cfg.ribbon.carry_interpolation, ScalarInterpolation::Linear);
    assert_eq!(cfg.ribbon.carry_reach, Some(250.0));
    assert_eq!(
        cfg.ribbon.carry_lineation.as_deref(),
        Some(&["plunge".to_string(), "trend".to_string()][..])
    );
    assert!(cfg.ribbon.carry_trace_fields);
    let bad = text.replace("carry_reach = 250.0", "carry_reach = -1.0");
    let e = Config::from_toml(&bad, Path::new("p.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("ribbon.carry_reach = -1"), "{e}");
    let bad = text.replace("[\"plunge\", \"trend\"]", "[\"plunge\"]");
    let e = Config::from_toml(&bad, Path::new("p.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("two station fields"), "{e}");
    let bad = text.replace("\"linear\"", "\"cubic\"");
    let e = Config::from_toml(&bad, Path::new("p.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("pchip"), "{e}");
}

#[test]
fn header_keys_with_spaces_and_colons_in_values_read_back() {
    let tmp = tempfile::tempdir().unwrap();
    let mut ts = georibbon::gocad::TSurf::from_triangles(
        "r_ribbon",
        vec![
            glam::DVec3::new(0.0, 0.0, 0.0),
            glam::DVec3::new(1.0, 0.0, 0.0),
            glam::DVec3::new(0.0, 1.0, 0.0),
        ],
        vec![[0, 1, 2]],
    );
    let entries = [
        ("*georibbon*unit", "Jeerinah Formation"),
        ("*georibbon*note", "upper member: pyritic shale"),
        ("*georibbon*age", "2630 Ma"),
    ];
    for (k, v) in entries {
        ts.header.set(k, v);
    }
    let p = tmp.path().join("h.ts");
    gocad::write_path(&p, &[Object::TSurf(ts)]).unwrap();
    let back = gocad::read_path(&p).unwrap();
    let Object::TSurf(b) = &back[0] else {
        panic!("a TSurf")
    };
    for (k, v) in entries {
        assert_eq!(
            b.header.get(k),
            Some(v),
            "{k} in\n{}",
            std::fs::read_to_string(&p).unwrap()
        );
    }
}
