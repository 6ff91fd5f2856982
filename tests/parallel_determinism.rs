//! The flow runs across traces, stations and objects on several threads; its outputs
//! must not depend on how many: the same bytes (GOCAD, CSV, the JSON report with its
//! warnings in order) with 1 thread and with 4, streamed or held in memory. And the map
//! cut into tiles gives, tile by tile, the same ribbons as whole (the basis of running
//! a country on several machines, BENCHMARKS.md "Beyond one machine").

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use georibbon::synthetic::{self, MapSpec, Tile};

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_georibbon")
}

/// Run `georibbon run PIPELINE --out-dir OUT` with `env` set; panics with stderr on
/// failure.
fn run(pipeline: &Path, out: &Path, env: &[(&str, &str)], args: &[&str]) {
    let mut c = Command::new(bin());
    c.arg("--quiet")
        .args(args)
        .arg("run")
        .arg(pipeline)
        .arg("--out-dir")
        .arg(out);
    c.env_remove("RAYON_NUM_THREADS");
    for (k, v) in env {
        c.env(k, v);
    }
    let o = c.output().unwrap();
    assert!(
        o.status.success(),
        "georibbon {args:?} run {} with {env:?}: {}",
        pipeline.display(),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Every file of a folder (name -> bytes), the report's own paths taken out.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        let mut bytes = std::fs::read(&p).unwrap();
        if name.ends_with(".json") {
            // The report lists the paths written, which name the folder.
            let text = String::from_utf8(bytes).unwrap();
            bytes = text.replace(&dir.display().to_string(), "OUT").into_bytes();
        }
        out.insert(name, bytes);
    }
    out
}

fn assert_same(a: &Path, b: &Path, what: &str) {
    let (fa, fb) = (files(a), files(b));
    assert_eq!(
        fa.keys().collect::<Vec<_>>(),
        fb.keys().collect::<Vec<_>>(),
        "{what}: the same files"
    );
    assert!(!fa.is_empty(), "{what}: files written in {}", a.display());
    for (name, bytes) in &fa {
        assert!(
            bytes == &fb[name],
            "{what}: {name} differs ({} vs {} bytes) between {} and {}",
            bytes.len(),
            fb[name].len(),
            a.display(),
            b.display()
        );
    }
}

#[test]
fn demo_pipeline_same_bytes_with_1_and_4_threads() {
    let tmp = tempfile::tempdir().unwrap();
    let pipeline = common::demo_dir().join("pipeline.toml");
    let one = tmp.path().join("one");
    let four = tmp.path().join("four");
    let flag = tmp.path().join("flag");
    run(&pipeline, &one, &[("RAYON_NUM_THREADS", "1")], &[]);
    run(&pipeline, &four, &[("RAYON_NUM_THREADS", "4")], &[]);
    run(
        &pipeline,
        &flag,
        &[("RAYON_NUM_THREADS", "1")],
        &["--threads", "3"],
    );
    assert_same(&one, &four, "demo, RAYON_NUM_THREADS=1 vs 4");
    assert_same(&one, &flag, "demo, 1 thread vs --threads 3");
}

/// A synthetic map of `traces` traces in `dir`, with its pipeline file (a report
/// too); returns the pipeline's path.
fn synthetic_map(dir: &Path, spec: &MapSpec, tile: Tile, dem: &Path, extra: &str) -> PathBuf {
    let traces = synthetic::traces(spec);
    let stations = synthetic::stations(spec, &traces);
    synthetic::write_vectors(dir, spec, &traces, &stations, tile).unwrap();
    let toml = format!(
        "{}report = \"report.json\"\n{extra}",
        synthetic::pipeline_toml(spec, dem)
    );
    let p = dir.join("pipeline.toml");
    std::fs::write(&p, toml).unwrap();
    p
}

#[test]
fn many_traces_same_bytes_with_1_and_4_threads_streamed_or_not() {
    // More traces than one parallel batch (2048), so batches and the streamed writer's
    // chunks are crossed.
    let spec = MapSpec {
        traces: 2100,
        vertices: 8,
        stations: 4200,
        dem_cells: 200,
        cell: 25.0,
        seed: 7,
    };
    let tmp = tempfile::tempdir().unwrap();
    // A tiled GeoTIFF: the run samples it tile by tile (gis::TiledDem).
    let dem = tmp.path().join("dem.tif");
    synthetic::write_dem_tiled(&dem, &spec).unwrap();
    let streamed = synthetic_map(&tmp.path().join("s"), &spec, Tile::All, &dem, "");
    let held = synthetic_map(
        &tmp.path().join("m"),
        &spec,
        Tile::All,
        &dem,
        "\n[run]\nstream = false\n",
    );
    let (a, b, c) = (
        tmp.path().join("a"),
        tmp.path().join("b"),
        tmp.path().join("c"),
    );
    run(&streamed, &a, &[("RAYON_NUM_THREADS", "1")], &[]);
    run(&streamed, &b, &[("RAYON_NUM_THREADS", "4")], &[]);
    run(&held, &c, &[("RAYON_NUM_THREADS", "4")], &[]);
    assert_same(&a, &b, "2100 traces, streamed, 1 vs 4 threads");
    assert_same(
        &a,
        &c,
        "2100 traces, streamed (1 thread) vs held in memory (4)",
    );
    // The run did the work: every trace a ribbon, the stations tied.
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["counts"]["ribbons"], 2100, "{report}");
    assert_eq!(report["counts"]["tied"], 4200, "{report}");
}

/// The objects of a GOCAD file, by name (each object's text from its `GOCAD` line to
/// its `END`).
fn objects(path: &Path) -> BTreeMap<String, String> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut out = BTreeMap::new();
    for chunk in text.split_inclusive("\nEND\n") {
        let name = chunk
            .lines()
            .find_map(|l| l.strip_prefix("name:"))
            .unwrap_or_else(|| panic!("an object without a name in {}", path.display()))
            .to_string();
        assert!(
            out.insert(name.clone(), chunk.to_string()).is_none(),
            "{name} twice in {}",
            path.display()
        );
    }
    out
}

#[test]
fn a_map_cut_into_two_tiles_gives_the_ribbons_of_the_whole() {
    let spec = MapSpec {
        traces: 400,
        vertices: 15,
        stations: 2000,
        dem_cells: 200,
        cell: 25.0,
        seed: 11,
    };
    let half = spec.side() / 2;
    let tmp = tempfile::tempdir().unwrap();
    let dem = tmp.path().join("dem.tif");
    synthetic::write_dem_geotiff(&dem, &spec).unwrap();
    let mut ribbons = Vec::new();
    for (name, tile) in [
        ("whole", Tile::All),
        ("west", Tile::Columns(0, half)),
        ("east", Tile::Columns(half, spec.side())),
    ] {
        let p = synthetic_map(&tmp.path().join(name), &spec, tile, &dem, "");
        let out = tmp.path().join(format!("{name}-out"));
        run(&p, &out, &[], &[]);
        ribbons.push(objects(&out.join("ribbons.ts")));
    }
    let whole = &ribbons[0];
    assert_eq!(whole.len(), 400, "every trace has a ribbon");
    assert!(
        !ribbons[1].is_empty() && !ribbons[2].is_empty(),
        "both tiles have ribbons: {} and {}",
        ribbons[1].len(),
        ribbons[2].len()
    );
    let mut tiled = ribbons[1].clone();
    for (k, v) in &ribbons[2] {
        assert!(
            tiled.insert(k.clone(), v.clone()).is_none(),
            "{k} in both tiles"
        );
    }
    assert_eq!(
        whole.keys().collect::<Vec<_>>(),
        tiled.keys().collect::<Vec<_>>(),
        "the tiles' ribbons are the whole map's"
    );
    for (k, v) in whole {
        assert!(
            v == &tiled[k],
            "ribbon {k}: the tile's object differs from the whole's"
        );
    }
}
