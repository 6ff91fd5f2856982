//! `[output] formats`: every pipeline output also in the export formats named, under
//! the same name with the format's extension; an unknown format is a clear error.

mod common;

use georibbon::export::Format;
use georibbon::gocad;
use georibbon::pipeline::{self, Config, NoProgress};

fn demo_config(out: &std::path::Path) -> Config {
    let base = common::demo_dir();
    let mut cfg = Config::from_path(&base.join("pipeline.toml")).unwrap();
    cfg.resolve_paths(&base);
    cfg.output.dir = out.to_path_buf();
    cfg
}

#[test]
fn the_demo_in_gocad_vtp_and_glb() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = demo_config(dir.path());
    cfg.output.formats = vec![Format::Gocad, Format::Vtp, Format::Glb];
    let report = pipeline::run_config(&cfg, &mut NoProgress).unwrap();
    let gocad_outputs: Vec<_> = report
        .outputs
        .iter()
        .filter(|p| Format::from_path(p) == Some(Format::Gocad))
        .collect();
    assert_eq!(gocad_outputs.len(), 7, "{:?}", report.outputs);
    // 7 outputs in 3 formats, and the tied stations' id table.
    assert_eq!(report.outputs.len(), 22, "{:?}", report.outputs);
    assert!(report
        .outputs
        .iter()
        .any(|p| p.ends_with("stations_tied.csv")));
    for p in gocad_outputs {
        let objects = gocad::read_path(p).unwrap();
        let n: usize = objects.iter().map(|o| o.vertex_count()).sum();
        let vtp = std::fs::read_to_string(p.with_extension("vtp")).unwrap();
        assert!(
            vtp.contains(&format!("NumberOfPoints=\"{n}\"")),
            "{:?}: {n} points expected in the .vtp",
            p
        );
        let glb = std::fs::read(p.with_extension("glb")).unwrap();
        assert_eq!(&glb[..4], b"glTF", "{p:?}.glb");
    }
}

#[test]
fn exports_only_and_bad_formats() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = demo_config(dir.path());
    cfg.output.formats = vec![Format::Dxf];
    let report = pipeline::run_config(&cfg, &mut NoProgress).unwrap();
    assert!(
        report
            .outputs
            .iter()
            .filter(|p| !p.ends_with("stations_tied.csv"))
            .all(|p| p.extension().is_some_and(|e| e == "dxf")),
        "only DXF written (besides the id table): {:?}",
        report.outputs
    );
    cfg.output.formats.clear();
    let e = pipeline::run_config(&cfg, &mut NoProgress).unwrap_err();
    assert!(e.to_string().contains("output.formats is empty"), "{e}");

    let toml = std::fs::read_to_string(common::demo_dir().join("pipeline.toml")).unwrap();
    let bad = toml.replace("[output]", "[output]\nformats = [\"gocad\", \"shp\"]");
    assert_ne!(bad, toml, "the demo has an [output] table");
    let e = toml::from_str::<Config>(&bad).unwrap_err().to_string();
    assert!(e.contains("shp") && e.contains("vtp"), "{e}");
}
