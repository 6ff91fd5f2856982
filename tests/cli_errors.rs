//! Bad input gets a clear one-paragraph error naming the file, the feature or line and
//! the field — and no output file. Each case runs the real `georibbon` binary on a copy
//! of the demo with one thing broken.

mod common;

use std::path::Path;

use georibbon::gis::{self, AttrValue, Trace};

/// Run `georibbon run` on `dir/pipeline.toml`; assert failure with every `needles` in
/// stderr, no panic, and nothing written into `dir/out`.
fn run_fails(dir: &Path, needles: &[&str]) -> String {
    let out = common::georibbon(&["run", dir.join("pipeline.toml").to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(
        out.status.code(),
        Some(2),
        "exit status {:?}; stderr: {stderr}",
        out.status
    );
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    assert!(
        !stderr.contains("RUST_BACKTRACE"),
        "backtrace hint: {stderr}"
    );
    for n in needles {
        assert!(stderr.contains(n), "stderr lacks {n:?}: {stderr}");
    }
    let written = common::files_in(&dir.join("out"));
    assert!(
        written.is_empty(),
        "files written despite the error: {written:?}"
    );
    stderr
}

fn demo_copy() -> tempfile::TempDir {
    let tmp = tempfile::tempdir().unwrap();
    common::copy_demo(tmp.path());
    tmp
}

/// Replace the value of `column` on CSV data line `line` (1-based file line).
fn edit_csv(path: &Path, line: usize, column: &str, value: &str) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let col = lines[0].split(',').position(|c| c == column).unwrap();
    let mut cells: Vec<String> = lines[line - 1].split(',').map(String::from).collect();
    cells[col] = value.to_string();
    lines[line - 1] = cells.join(",");
    std::fs::write(path, lines.join("\n") + "\n").unwrap();
}

#[test]
fn station_with_dip_120_is_named() {
    let tmp = demo_copy();
    edit_csv(&tmp.path().join("stations.csv"), 3, "dip", "120");
    run_fails(tmp.path(), &["stations.csv", "line 3", "dip", "120"]);
}

#[test]
fn nan_in_the_csv_is_named() {
    let tmp = demo_copy();
    edit_csv(&tmp.path().join("stations.csv"), 5, "x", "NaN");
    run_fails(tmp.path(), &["stations.csv", "line 5", "NaN"]);
}

#[test]
fn missing_dbf_is_named() {
    let tmp = demo_copy();
    std::fs::remove_file(tmp.path().join("traces.dbf")).unwrap();
    run_fails(tmp.path(), &["traces.dbf"]);
}

#[test]
fn unknown_pipeline_key_is_named() {
    let tmp = demo_copy();
    let p = tmp.path().join("pipeline.toml");
    let text = std::fs::read_to_string(&p).unwrap();
    std::fs::write(
        &p,
        text.replace("row_spacing = 50.0", "row_spacing = 50.0\ncolour = \"red\""),
    )
    .unwrap();
    run_fails(tmp.path(), &["pipeline.toml", "colour"]);
}

fn write_one_trace(dir: &Path, pts: Vec<(f64, f64)>) {
    let prj = std::fs::read_to_string(dir.join("traces.prj")).unwrap();
    let t = Trace {
        id: "bad_trace".into(),
        feature: 0,
        part: 0,
        attrs: vec![
            ("name".into(), AttrValue::Text("bad_trace".into())),
            ("kind".into(), AttrValue::Text("contact".into())),
            // The demo pipeline's [traces] horizon_field.
            ("horizon".into(), AttrValue::Text("top_B".into())),
        ],
        line: geo::LineString::from(pts),
        z: None,
    };
    gis::write_traces(&dir.join("traces.shp"), &[t], Some(&prj)).unwrap();
}

#[test]
fn trace_off_the_dem_is_named() {
    let tmp = demo_copy();
    // The DEM covers x 500000..508000, y 4100000..4105000; this trace runs off its east edge.
    write_one_trace(
        tmp.path(),
        vec![(507_000.0, 4_102_000.0), (509_500.0, 4_102_100.0)],
    );
    run_fails(
        tmp.path(),
        &["bad_trace", "traces.shp", "feature 1", "dem.tif"],
    );
}

#[test]
fn empty_trace_is_named() {
    let tmp = demo_copy();
    // A polyline whose only part has no length (its two vertices coincide), written with
    // the shapefile crate directly (georibbon's own writer refuses to write it).
    let path = tmp.path().join("traces.shp");
    let p = shapefile::Point::new(503_000.0, 4_102_000.0);
    let shape = shapefile::Polyline::with_parts(vec![vec![p, p]]);
    let mut table = shapefile::dbase::TableWriterBuilder::new()
        .add_character_field("name".try_into().unwrap(), 20)
        .build_with_file_dest(tmp.path().join("traces.dbf"))
        .unwrap();
    let mut rec = shapefile::dbase::Record::default();
    rec.insert(
        "name".into(),
        shapefile::dbase::FieldValue::Character(Some("empty_one".into())),
    );
    drop(table.write_record(&rec));
    drop(table);
    let mut w = shapefile::ShapeWriter::from_path(&path).unwrap();
    w.write_shape(&shape).unwrap();
    drop(w);
    run_fails(tmp.path(), &["traces.shp", "feature 1", "distinct"]);
}

#[test]
fn output_over_an_input_is_refused() {
    let tmp = demo_copy();
    let out = common::georibbon(&[
        "drape",
        "--traces",
        tmp.path().join("traces.shp").to_str().unwrap(),
        "--dem",
        tmp.path().join("dem.tif").to_str().unwrap(),
        "-o",
        tmp.path().join("dem.tif").to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("also an input"), "{stderr}");
    let dem = gis::Dem::read_path(&tmp.path().join("dem.tif")).unwrap();
    assert_eq!(
        (dem.ncols, dem.nrows),
        (400, 250),
        "the input DEM was damaged"
    );
}

#[test]
fn an_output_that_cannot_be_written_leaves_the_others_untouched() {
    // ribbons.ts is a folder: the run fails before any output is renamed into place.
    let tmp = demo_copy();
    std::fs::create_dir_all(tmp.path().join("out/ribbons.ts")).unwrap();
    let out = common::georibbon(&["run", tmp.path().join("pipeline.toml").to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("ribbons.ts") && stderr.contains("folder"),
        "{stderr}"
    );
    let files = common::files_in(&tmp.path().join("out"));
    assert!(files.is_empty(), "{files:?}");
}

#[test]
fn traces_whose_prj_is_wrong_are_refused_with_the_override_named() {
    let tmp = demo_copy();
    // WGS 84 geographic, where the DEM is UTM zone 11N and the coordinates are UTM
    // metres: reprojecting them as longitude/latitude fails.
    std::fs::write(
        tmp.path().join("traces.prj"),
        "GEOGCS[\"GCS_WGS_1984\",DATUM[\"D_WGS_1984\",SPHEROID[\"WGS_1984\",6378137.0,298.257223563]],PRIMEM[\"Greenwich\",0.0],UNIT[\"Degree\",0.0174532925199433]]",
    )
    .unwrap();
    run_fails(
        tmp.path(),
        &[
            "traces.shp",
            "GCS_WGS_1984",
            "WGS_1984_UTM_Zone_11N",
            "EPSG:32611",
            "traces_crs",
        ],
    );
    // Naming the traces' real CRS runs it.
    let p = tmp.path().join("pipeline.toml");
    let text = std::fs::read_to_string(&p).unwrap();
    std::fs::write(
        &p,
        text.replace(
            "dem = \"dem.tif\"",
            "dem = \"dem.tif\"\ntraces_crs = \"EPSG:32611\"",
        ),
    )
    .unwrap();
    let out = common::georibbon(&["-q", "run", p.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::write(&p, &text).unwrap();
    std::fs::remove_dir_all(tmp.path().join("out")).unwrap();
    // So does trusting the inputs.
    let p = tmp.path().join("pipeline.toml");
    let text = std::fs::read_to_string(&p).unwrap();
    std::fs::write(
        &p,
        text.replace("dem = \"dem.tif\"", "dem = \"dem.tif\"\ncrs_check = false"),
    )
    .unwrap();
    let out = common::georibbon(&["-q", "run", p.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
