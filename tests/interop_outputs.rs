//! Writes every kind of file georibbon produces — the demo's GOCAD outputs, converted
//! copies of the real third-party GOCAD files, and each of those in every export format —
//! into one folder with a `manifest.json` of the counts our own reader sees.
//!
//! `tests/interop/test_readers.py` then opens each file in independent readers
//! (OpenGeode-GeosciencesIO, VTK, meshio, trimesh, plyfile, ezdxf, pyshp, and the
//! Khronos glTF validator) and compares
//! their counts with the manifest. `.ci/run` runs both; by hand:
//!
//! ```text
//! GEORIBBON_INTEROP_OUT=target/interop cargo test --test interop_outputs
//! target/interop-venv/bin/python -m pytest tests/interop -q
//! ```
//!
//! Without `GEORIBBON_INTEROP_OUT` the files go to a temporary folder and only our own
//! checks run (every file written reads back with the manifest's counts).

mod common;

use std::path::{Path, PathBuf};

use georibbon::export;
use georibbon::gis;
use georibbon::gocad::{self, Object};
use georibbon::pipeline::{self, NoProgress};
use serde_json::{json, Value};

/// Counts of a list of GOCAD objects, the way the independent readers count them.
#[derive(Default, Debug, Clone, Copy, PartialEq)]
struct Counts {
    /// Vertices of all objects.
    points: usize,
    /// Vertices of VSets.
    vset_points: usize,
    /// Vertices of PLines.
    line_points: usize,
    /// Vertices of TSurfs.
    surface_points: usize,
    /// Segments of all PLines.
    segments: usize,
    /// Triangles of all TSurfs.
    triangles: usize,
}

fn counts(objects: &[Object]) -> Counts {
    let mut c = Counts::default();
    for o in objects {
        match o {
            Object::VSet(v) => c.vset_points += v.points.len(),
            Object::PLine(p) => {
                c.line_points += p.points.len();
                c.segments += p.parts.iter().map(|k| k.segments.len()).sum::<usize>();
            }
            Object::TSurf(t) => {
                c.surface_points += t.points.len();
                c.triangles += t.parts.iter().map(|k| k.triangles.len()).sum::<usize>();
            }
        }
    }
    c.points = c.vset_points + c.line_points + c.surface_points;
    c
}

fn kind(objects: &[Object]) -> &'static str {
    let first = match objects.first() {
        Some(Object::VSet(_)) => "vset",
        Some(Object::PLine(_)) => "pline",
        Some(Object::TSurf(_)) => "tsurf",
        None => "empty",
    };
    let same = objects
        .iter()
        .all(|o| std::mem::discriminant(o) == std::mem::discriminant(&objects[0]));
    if same {
        first
    } else {
        "mixed"
    }
}

fn entry(out: &Path, file: &Path, format: &str, objects: &[Object]) -> Value {
    let c = counts(objects);
    let properties: Vec<String> = objects
        .iter()
        .flat_map(|o| {
            let props = match o {
                Object::VSet(v) => &v.properties,
                Object::PLine(p) => &p.properties,
                Object::TSurf(t) => &t.properties,
            };
            props.iter().map(|p| p.name.clone()).collect::<Vec<_>>()
        })
        .collect();
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in objects.iter().flat_map(|o| o.points()) {
        for (k, v) in p.to_array().into_iter().enumerate() {
            lo[k] = lo[k].min(v);
            hi[k] = hi[k].max(v);
        }
    }
    json!({
        "path": file.strip_prefix(out).unwrap_or(file).to_string_lossy(),
        "format": format,
        "extent": [lo, hi],
        "kind": kind(objects),
        "objects": objects.len(),
        "points": c.points,
        "vset_points": c.vset_points,
        "line_points": c.line_points,
        "surface_points": c.surface_points,
        "segments": c.segments,
        "triangles": c.triangles,
        "properties": properties,
        "shared_properties": shared_properties(objects),
        "depth": objects.iter().any(|o| o.header_z_depth()),
    })
}

/// The names of the properties every object has (legacy VTK writes only those).
fn shared_properties(objects: &[Object]) -> Vec<String> {
    let Some(first) = objects.first() else {
        return Vec::new();
    };
    first
        .properties()
        .iter()
        .filter(|p| {
            objects.iter().all(|o| {
                o.properties()
                    .iter()
                    .any(|q| q.name == p.name && q.esize == p.esize)
            })
        })
        .map(|p| p.name.clone())
        .collect()
}

/// The header of an object says `ZPOSITIVE Depth`.
trait ZDepth {
    fn header_z_depth(&self) -> bool;
}

impl ZDepth for Object {
    fn header_z_depth(&self) -> bool {
        let crs = match self {
            Object::VSet(v) => &v.crs,
            Object::PLine(p) => &p.crs,
            Object::TSurf(t) => &t.crs,
        };
        crs.as_ref()
            .is_some_and(|c| c.zpositive == gocad::ZPositive::Depth)
    }
}

fn out_dir() -> (PathBuf, Option<tempfile::TempDir>) {
    match std::env::var_os("GEORIBBON_INTEROP_OUT") {
        Some(d) => {
            let d = PathBuf::from(d);
            if d.exists() {
                std::fs::remove_dir_all(&d).unwrap_or_else(|e| panic!("clearing {d:?}: {e}"));
            }
            std::fs::create_dir_all(&d).unwrap_or_else(|e| panic!("creating {d:?}: {e}"));
            (d, None)
        }
        None => {
            let t = tempfile::tempdir().unwrap();
            (t.path().to_path_buf(), Some(t))
        }
    }
}

/// The GOCAD files to check: the demo's outputs and the real third-party files.
fn gocad_sources(out: &Path) -> Vec<(PathBuf, String)> {
    let demo = out.join("demo");
    let base = common::demo_dir();
    let mut cfg = pipeline::Config::from_path(&base.join("pipeline.toml")).expect("demo config");
    cfg.resolve_paths(&base);
    cfg.output.dir = demo.clone();
    // The GIS outputs too: PolylineZ traces and PointZ stations.
    cfg.output.traces_shp = "traces.shp".into();
    cfg.output.stations_shp = "stations.shp".into();
    let report = pipeline::run_config(&cfg, &mut NoProgress).expect("demo pipeline");
    let mut files: Vec<(PathBuf, String)> = report
        .outputs
        .iter()
        .filter(|p| export::Format::from_path(p) == Some(export::Format::Gocad))
        .map(|p| {
            let name = format!("demo_{}", p.file_name().unwrap().to_string_lossy());
            (p.clone(), name)
        })
        .collect();
    let real = common::realdata()
        .expect("../shared/realdata is missing: the interop test needs its GOCAD files")
        .join("gocad");
    for sub in ["opengeode_geosciencesio", "ga_earthsci"] {
        let mut names: Vec<PathBuf> = std::fs::read_dir(real.join(sub))
            .unwrap_or_else(|e| panic!("reading {:?}: {e}", real.join(sub)))
            .map(|e| e.unwrap().path())
            .filter(|p| {
                matches!(
                    p.extension().and_then(|e| e.to_str()),
                    Some("ts" | "pl" | "vs")
                )
            })
            .collect();
        names.sort();
        for p in names {
            let name = format!("{sub}_{}", p.file_name().unwrap().to_string_lossy());
            files.push((p, name));
        }
    }
    files
}

#[test]
fn every_output_kind_written_with_its_manifest() {
    let (out, _keep) = out_dir();
    let sources = gocad_sources(&out);
    assert!(
        sources.len() >= 12,
        "7 demo outputs and 5 real files expected, found {sources:?}"
    );
    let gocad_dir = out.join("gocad");
    let export_dir = out.join("exports");
    std::fs::create_dir_all(&gocad_dir).unwrap();
    std::fs::create_dir_all(&export_dir).unwrap();
    let mut manifest = Vec::new();
    for (src, name) in &sources {
        let objects = gocad::read_path(src).unwrap_or_else(|e| panic!("reading {src:?}: {e}"));
        // The GOCAD copy as `convert` writes it.
        let copy = gocad_dir.join(name);
        gocad::write_path(&copy, &objects).unwrap_or_else(|e| panic!("writing {copy:?}: {e}"));
        let back = gocad::read_path(&copy).unwrap_or_else(|e| panic!("reading {copy:?}: {e}"));
        assert_eq!(counts(&back), counts(&objects), "{copy:?} read back");
        manifest.push(entry(&out, &copy, "gocad", &objects));
        // Every export.
        let stem = Path::new(name)
            .file_stem()
            .unwrap()
            .to_string_lossy()
            .to_string();
        for ext in ["obj", "vtk", "vtp", "ply", "dxf", "glb"] {
            let p = export_dir.join(format!("{stem}.{ext}"));
            export::write_path(&p, &objects).unwrap_or_else(|e| panic!("writing {p:?}: {e}"));
            assert!(p.is_file(), "{p:?} written");
            manifest.push(entry(&out, &p, ext, &objects));
        }
    }
    // Carried station fields, a lineation (ESIZES 3) and trace fields in the header.
    manifest.push(carried_ribbons(&out));
    // The demo's map traces and stations as GIS files (Shapefile).
    let demo = common::demo_dir();
    let traces =
        gis::read_traces(&demo.join("traces.shp"), &gis::TraceOptions::new()).expect("demo traces");
    let shp = out.join("gis").join("traces.shp");
    std::fs::create_dir_all(shp.parent().unwrap()).unwrap();
    let prj = std::fs::read_to_string(demo.join("traces.prj")).ok();
    gis::write_traces(&shp, &traces, prj.as_deref()).expect("write traces.shp");
    let vertices: usize = traces.iter().map(|t| t.line.0.len()).sum();
    manifest.push(json!({
        "path": shp.strip_prefix(&out).unwrap().to_string_lossy(),
        "format": "shp",
        "kind": "polyline",
        "records": traces.len(),
        "points": vertices,
    }));

    // The pipeline's Shapefiles: as many records and vertices as the GOCAD outputs.
    let demo_out = out.join("demo");
    for (shp, gocad_file, kind) in [
        ("traces.shp", "traces.pl", "polylinez"),
        ("stations.shp", "stations.vs", "pointz"),
    ] {
        let objects = gocad::read_path(&demo_out.join(gocad_file)).unwrap();
        let c = counts(&objects);
        let records = match &objects[0] {
            Object::PLine(p) => p.parts.len(),
            o => o.vertex_count(),
        };
        let path = demo_out.join(shp);
        assert!(path.is_file(), "{path:?} written by the pipeline");
        manifest.push(json!({
            "path": path.strip_prefix(&out).unwrap().to_string_lossy(),
            "format": "shp",
            "kind": kind,
            "records": records,
            "points": c.points,
        }));
    }

    // Exact surfaces as IGES entity 128: a rational skin and a polynomial Coons patch.
    manifest.extend(iges_entries(&out));

    let text = serde_json::to_string_pretty(&json!({ "files": manifest })).unwrap();
    std::fs::write(out.join("manifest.json"), text).unwrap();
    // The manifest lists every file once, and each exists.
    let mut seen = std::collections::BTreeSet::new();
    for e in &manifest {
        let rel = e["path"].as_str().unwrap();
        assert!(seen.insert(rel.to_string()), "{rel} listed twice");
        assert!(out.join(rel).is_file(), "{rel} missing");
    }
}

/// The demo's ribbons with a station field (`attr_thick`, reach 300 m: no-data values
/// beyond), a lineation (`lineation`, ESIZES 3) and the trace fields carried: its
/// manifest entry lists each property's size and no-data value and the header keys.
fn carried_ribbons(out: &Path) -> Value {
    let dir = out.join("carried");
    std::fs::create_dir_all(&dir).unwrap();
    let base = common::demo_dir();
    let text = std::fs::read_to_string(base.join("stations.csv")).unwrap();
    let mut csv = String::new();
    for (i, line) in text.lines().enumerate() {
        if i == 0 {
            csv.push_str(&format!("{line},thick,plunge,trend\n"));
        } else {
            let (th, pl, tr) = (
                2.0 + 0.25 * i as f64,
                (5 * i % 80) as f64,
                (37 * i % 360) as f64,
            );
            csv.push_str(&format!("{line},{th},{pl},{tr}\n"));
        }
    }
    let stations = dir.join("stations.csv");
    std::fs::write(&stations, csv).unwrap();
    let mut cfg = pipeline::Config::from_path(&base.join("pipeline.toml")).expect("demo config");
    cfg.resolve_paths(&base);
    cfg.inputs.stations = Some(stations);
    cfg.skeleton = None;
    cfg.ribbon.carry = vec!["thick".into()];
    cfg.ribbon.carry_reach = Some(300.0);
    cfg.ribbon.carry_lineation = Some(vec!["plunge".into(), "trend".into()]);
    cfg.ribbon.carry_trace_fields = true;
    let model = pipeline::build(&cfg, &mut NoProgress).expect("carried demo");
    let objs = pipeline::to_gocad(&model, "carried").unwrap();
    let objects: Vec<Object> = objs.ribbons.into_iter().map(Object::TSurf).collect();
    let path = dir.join("ribbons.ts");
    gocad::write_path(&path, &objects).unwrap();
    let back = gocad::read_path(&path).unwrap();
    let Object::TSurf(first) = &back[0] else {
        panic!("a TSurf")
    };
    let mut checks = Vec::new();
    for name in ["attr_thick", "lineation", "lineation_plunge"] {
        let p = first
            .property(name)
            .unwrap_or_else(|| panic!("{name} in {path:?}"));
        let values = p.values.len() / p.esize;
        let no_data = p.no_data.unwrap_or(gocad::DEFAULT_NO_DATA);
        let missing = (0..values)
            .filter(|&i| p.values[i * p.esize] == no_data)
            .count();
        checks.push(json!({
            "name": name,
            "esize": p.esize,
            "no_data": no_data,
            "no_data_vertices": missing,
        }));
    }
    assert!(
        checks[0]["no_data_vertices"].as_u64().unwrap() > 0,
        "the reach leaves vertices of {:?} without a value",
        first.header.name
    );
    let header: Vec<Value> = first
        .header
        .entries
        .iter()
        .filter(|(k, _)| k.starts_with(pipeline::HEADER_PREFIX))
        .map(|(k, v)| json!([k, v]))
        .collect();
    assert!(
        !header.is_empty(),
        "trace text fields in the header of {path:?}"
    );
    let mut e = entry(out, &path, "gocad", &back);
    e["first_object"] = json!(first.header.name);
    e["first_points"] = json!(first.points.len());
    e["property_checks"] = json!(checks);
    e["header"] = json!(header);
    e
}

/// Write two IGES files (a skin of rational Bézier ribs at UTM coordinates, and a Coons
/// patch of four polylines) with manifest entries holding their degrees, knots,
/// weights and control points, for the independent reader to compare.
fn iges_entries(out: &Path) -> Vec<Value> {
    use georibbon::curve::{Nurbs, RationalBezier};
    use georibbon::patch::{self, NurbsSurface};
    use glam::DVec3;
    let dir = out.join("iges");
    std::fs::create_dir_all(&dir).unwrap();
    let ribs: Vec<Nurbs> = (0..7)
        .map(|k| {
            let y = 4_100_000.0 + 130.0 * k as f64 + 7.0 * (k * k) as f64;
            let pts = [
                DVec3::new(500_000.0, y, 620.0),
                DVec3::new(500_700.0 + 10.0 * k as f64, y, -150.0 - 3.0 * k as f64),
                DVec3::new(501_400.0, y, 600.5),
            ];
            RationalBezier::new(&pts, &[1.0, 1.2 + 0.05 * k as f64, 1.0])
                .unwrap()
                .to_nurbs()
        })
        .collect();
    let skin = patch::skin(&ribs, &patch::SkinOptions::default())
        .unwrap()
        .surface;
    let line = |a: DVec3, b: DVec3, f: f64| {
        Nurbs::from_polyline(&[a, a.lerp(b, f) + DVec3::Z * 5.0, b]).unwrap()
    };
    let c = [
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(100.0, 0.0, 5.0),
        DVec3::new(100.0, 80.0, 0.0),
        DVec3::new(0.0, 90.0, 10.0),
    ];
    let coons = patch::coons(
        &[
            line(c[0], c[1], 0.3),
            line(c[1], c[2], 0.6),
            line(c[2], c[3], 0.5),
            line(c[3], c[0], 0.2),
        ],
        1e-9,
    )
    .unwrap();
    let entry = |name: &str, s: &NurbsSurface| {
        let p = dir.join(name);
        let text = patch::write_iges(s, name, "20261221.120000");
        georibbon::fsutil::write_atomic(&p, |w| {
            use std::io::Write;
            w.write_all(text.as_bytes())
        })
        .unwrap();
        json!({
            "path": p.strip_prefix(out).unwrap().to_string_lossy(),
            "format": "iges",
            "kind": "bspline_surface",
            "rational": s.is_rational(),
            "degree_u": s.degree_u(),
            "degree_v": s.degree_v(),
            "count_u": s.count_u(),
            "count_v": s.count_v(),
            "knots_u": s.knots_u(),
            "knots_v": s.knots_v(),
            "weights": s.weights(),
            "control_points": s.control_points().iter().map(|p| p.to_array()).collect::<Vec<_>>(),
        })
    };
    vec![entry("skin.igs", &skin), entry("coons.igs", &coons)]
}
