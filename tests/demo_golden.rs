//! The demo pipeline end to end: outputs read back with the same counts, and are
//! byte-identical to the committed golden files.
//!
//! Regenerate the golden files on purpose with
//! `cargo run --release -- run testdata/demo/pipeline.toml --out-dir testdata/golden/demo`.

mod common;

use georibbon::gocad::{self, Object};
use georibbon::pipeline::{self, NoProgress};

#[test]
fn demo_outputs_match_golden_and_read_back() {
    let tmp = tempfile::tempdir().unwrap();
    let report = pipeline::run(
        &common::demo_dir().join("pipeline.toml"),
        Some(tmp.path()),
        &mut NoProgress,
    )
    .unwrap();
    // stations (VSet and id table), traces, ribbons, and the skeleton's surface, ribs,
    // rib nodes, depth line.
    assert_eq!(report.outputs.len(), 8, "{report:?}");
    assert!(report.ribbons >= 3, "{report:?}");
    assert!(
        report.untied >= 1,
        "the demo has stray stations: {report:?}"
    );

    // Read back with the project's own reader: identical counts.
    let vs = gocad::read_path(&tmp.path().join("stations.vs")).unwrap();
    let pl = gocad::read_path(&tmp.path().join("traces.pl")).unwrap();
    let ts = gocad::read_path(&tmp.path().join("ribbons.ts")).unwrap();
    assert_eq!(vs.len(), 1);
    assert!(matches!(vs[0], Object::VSet(_)));
    assert_eq!(vs[0].vertex_count(), report.tied);
    assert_eq!(pl.len(), 1);
    assert_eq!(pl[0].part_count(), report.traces);
    assert_eq!(ts.len(), report.ribbons);
    let tris: usize = ts.iter().map(|o| o.triangle_count()).sum();
    assert_eq!(tris, report.triangles);

    let surface = gocad::read_path(&tmp.path().join("surface.ts")).unwrap();
    assert_eq!(surface.len(), 1, "one skeleton surface");
    assert!(surface[0].triangle_count() > 0);
    let ribs = gocad::read_path(&tmp.path().join("ribs.pl")).unwrap();
    assert_eq!(ribs.len(), 1);
    assert!(ribs[0].part_count() >= 2, "{} ribs", ribs[0].part_count());

    let golden = common::root().join("testdata/golden/demo");
    for name in [
        "stations.vs",
        "stations_tied.csv",
        "traces.pl",
        "ribbons.ts",
        "surface.ts",
        "ribs.pl",
        "rib_nodes.vs",
        "depth_line.pl",
    ] {
        let got = std::fs::read(tmp.path().join(name)).unwrap();
        let want = std::fs::read(golden.join(name)).unwrap_or_else(|e| {
            panic!("golden file {} missing ({e}); regenerate with `cargo run --release -- run testdata/demo/pipeline.toml --out-dir testdata/golden/demo`", golden.join(name).display())
        });
        if got != want {
            let line = got
                .split(|&b| b == b'\n')
                .zip(want.split(|&b| b == b'\n'))
                .position(|(a, b)| a != b)
                .map(|i| i + 1);
            panic!(
                "{name} differs from the golden file (first differing line {line:?}, {} vs {} bytes); \
                 if the change is intended, regenerate with \
                 `cargo run --release -- run testdata/demo/pipeline.toml --out-dir testdata/golden/demo`",
                got.len(),
                want.len()
            );
        }
    }
}

#[test]
fn demo_shapefile_stations_and_ascii_dem_give_the_same_model() {
    // The demo ships the same stations as CSV and Point Shapefile, and the same DEM as
    // GeoTIFF and ESRI ASCII grid: every combination builds the same ribbons.
    let base = common::demo_dir();
    let mut cfg = pipeline::Config::from_path(&base.join("pipeline.toml")).unwrap();
    cfg.resolve_paths(&base);
    let a = pipeline::build(&cfg, &mut NoProgress).unwrap();
    cfg.inputs.stations = Some(base.join("stations.shp"));
    cfg.inputs.dem = base.join("dem.asc");
    let b = pipeline::build(&cfg, &mut NoProgress).unwrap();
    assert_eq!(a.ribbons.len(), b.ribbons.len());
    for (ra, rb) in a.ribbons.iter().zip(&b.ribbons) {
        assert_eq!(ra.trace, rb.trace);
        assert_eq!(
            ra.ribbon.points, rb.ribbon.points,
            "ribbon of trace {}",
            ra.trace
        );
    }
}
