//! `--quiet` prints nothing, warnings of one kind are summarised (`--verbose` lists
//! each), and `--report` / `[output] report` write a JSON report listing the same
//! warnings, on the demo (which has untied stations, so it warns).

mod common;

use std::path::Path;

use serde_json::Value;

fn run(args: &[&str]) -> (String, String) {
    let out = common::georibbon(args);
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "georibbon {args:?} failed: {stderr}");
    (stdout, stderr)
}

fn read_json(p: &Path) -> Value {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: not JSON: {e}\n{text}", p.display()))
}

/// The warnings of a report as (kind, message).
fn warnings_of(j: &Value) -> Vec<(String, String)> {
    j["warnings"]
        .as_array()
        .unwrap_or_else(|| panic!("no warnings array: {j}"))
        .iter()
        .map(|w| {
            (
                w["kind"].as_str().unwrap_or_default().to_string(),
                w["message"].as_str().unwrap_or_default().to_string(),
            )
        })
        .collect()
}

/// The `warning: ` lines of stderr, without the prefix.
fn warning_lines(stderr: &str) -> Vec<String> {
    stderr
        .lines()
        .filter_map(|l| l.strip_prefix("warning: "))
        .map(str::to_string)
        .collect()
}

#[test]
fn quiet_run_on_the_demo_prints_nothing() {
    let d = common::demo_dir();
    let tmp = tempfile::tempdir().unwrap();
    let p = d.join("pipeline.toml");
    let args = [
        "-q",
        "run",
        p.to_str().unwrap(),
        "--out-dir",
        tmp.path().to_str().unwrap(),
    ];
    let (stdout, stderr) = run(&args);
    assert!(
        stdout.is_empty() && stderr.is_empty(),
        "georibbon {args:?}: stdout {stdout:?}, stderr {stderr:?}"
    );
    assert!(
        tmp.path().join("ribbons.ts").exists(),
        "{:?}",
        common::files_in(tmp.path())
    );
    // The same run without -q does warn (so the test above means something).
    let (_, stderr) = run(&args[1..]);
    assert!(stderr.contains("warning: "), "{stderr}");
}

#[test]
fn report_lists_the_warnings_verbose_prints_and_the_counts() {
    let d = common::demo_dir();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let rep = tmp.path().join("run.json");
    let p = d.join("pipeline.toml");
    let (stdout, stderr) = run(&[
        "--verbose",
        "run",
        p.to_str().unwrap(),
        "--out-dir",
        out.to_str().unwrap(),
        "--report",
        rep.to_str().unwrap(),
    ]);
    let j = read_json(&rep);
    assert_eq!(j["command"], "run", "{j}");
    let ws = warnings_of(&j);
    let messages: Vec<String> = ws.iter().map(|(_, m)| m.clone()).collect();
    assert_eq!(
        warning_lines(&stderr),
        messages,
        "--verbose prints every warning of the report, in order"
    );
    assert!(ws.iter().all(|(k, _)| !k.is_empty()), "{ws:?}");
    // The untied stations: counted, listed by id, and warned about.
    let untied = j["untied_stations"].as_array().expect("untied_stations");
    assert!(!untied.is_empty(), "the demo has untied stations: {j}");
    assert_eq!(
        j["counts"]["untied"].as_u64(),
        Some(untied.len() as u64),
        "{j}"
    );
    let untied_warning = ws
        .iter()
        .find(|(k, _)| k == "untied")
        .unwrap_or_else(|| panic!("no untied warning: {ws:?}"));
    for id in untied {
        let id = id.as_str().expect("id text");
        assert!(untied_warning.1.contains(id), "{id} in {untied_warning:?}");
    }
    // The counts are those the summary line prints.
    let c = &j["counts"];
    let line = format!(
        "{} traces draped, {} stations tied ({} outside every buffer), {} ribbons ({} triangles",
        c["traces"], c["tied"], c["untied"], c["ribbons"], c["triangles"]
    );
    assert!(stdout.contains(&line), "{line:?} not in {stdout}");
    assert_eq!(
        stdout.contains("skeleton surface:"),
        c["surface_triangles"].as_u64() > Some(0),
        "{stdout} {c}"
    );
    // Every output listed was written, the report last; each is printed as written.
    let outs: Vec<&str> = j["outputs"]
        .as_array()
        .expect("outputs")
        .iter()
        .filter_map(Value::as_str)
        .collect();
    assert_eq!(outs.last(), Some(&rep.to_str().unwrap()), "{outs:?}");
    for o in &outs {
        assert!(Path::new(o).is_file(), "{o} listed but not written");
        assert!(stdout.contains(&format!("wrote {o}")), "{o}: {stdout}");
    }
    assert!(outs.len() >= 8, "{outs:?}");
}

#[test]
fn many_warnings_of_one_kind_are_one_line_without_verbose() {
    let d = common::demo_dir();
    let tmp = tempfile::tempdir().unwrap();
    let rep = tmp.path().join("r.json");
    let p = d.join("pipeline.toml");
    let (_, stderr) = run(&[
        "run",
        p.to_str().unwrap(),
        "--out-dir",
        tmp.path().join("o").to_str().unwrap(),
        "--report",
        rep.to_str().unwrap(),
    ]);
    let ws = warnings_of(&read_json(&rep));
    let lines = warning_lines(&stderr);
    let mut expected = 0;
    let mut summarised = 0;
    let mut kinds: Vec<&str> = ws.iter().map(|(k, _)| k.as_str()).collect();
    kinds.dedup();
    kinds.sort();
    kinds.dedup();
    for k in kinds {
        let of: Vec<&String> = ws.iter().filter(|(x, _)| x == k).map(|(_, m)| m).collect();
        if of.len() > 3 {
            expected += 1;
            summarised += 1;
            let summary: Vec<&String> = lines
                .iter()
                .filter(|l| {
                    l.starts_with(&format!("{} ", of.len())) && l.ends_with("--verbose lists each")
                })
                .collect();
            assert!(
                !summary.is_empty(),
                "kind {k} ({} warnings): {lines:?}",
                of.len()
            );
            for m in of {
                assert!(
                    !lines.contains(m),
                    "{m} printed though its kind is summarised"
                );
            }
        } else {
            expected += of.len();
            for m in of {
                assert!(lines.contains(m), "{m} not printed: {lines:?}");
            }
        }
    }
    assert_eq!(lines.len(), expected, "{lines:?}");
    // The demo's 4 ribbons all fold over somewhere, and 40-odd skeleton planes are skipped.
    assert!(summarised >= 2, "{ws:?}");
    // A fold-over warning says what was measured, and names no cause it did not check
    // (the causes are listed in formats/pipeline.md).
    let folds: Vec<&String> = ws
        .iter()
        .filter(|(k, _)| k == "fold_over")
        .map(|(_, m)| m)
        .collect();
    assert!(!folds.is_empty(), "{ws:?}");
    for m in folds {
        assert!(m.contains(" triangles fold over"), "{m}");
        for cause in ["valley", "ridge", "because", "caused by"] {
            assert!(!m.contains(cause), "unchecked cause {cause:?}: {m}");
        }
    }
}

#[test]
fn pipeline_output_report_is_written_with_the_outputs() {
    let tmp = tempfile::tempdir().unwrap();
    common::copy_demo(tmp.path());
    let p = tmp.path().join("pipeline.toml");
    let mut text = std::fs::read_to_string(&p).unwrap();
    assert!(
        text.trim_end().ends_with("depth_line = \"depth_line.pl\""),
        "[output] is last"
    );
    text.push_str("report = \"report.json\"\n");
    std::fs::write(&p, &text).unwrap();
    let (stdout, _) = run(&["-q", "run", p.to_str().unwrap()]);
    assert!(stdout.is_empty(), "{stdout}");
    let rep = tmp.path().join("out").join("report.json");
    let j = read_json(&rep);
    let outs: Vec<String> = j["outputs"]
        .as_array()
        .expect("outputs")
        .iter()
        .filter_map(|v| v.as_str().map(str::to_string))
        .collect();
    assert_eq!(outs.last().map(Path::new), Some(rep.as_path()), "{outs:?}");
    for o in &outs {
        assert!(Path::new(o).is_file(), "{o} listed but not written");
    }
    assert!(j["counts"]["ribbons"].as_u64() > Some(0), "{j}");
    assert!(!warnings_of(&j).is_empty(), "{j}");

    // A report that is not .json is refused before anything is written.
    let bad = text.replace("report = \"report.json\"", "report = \"report.txt\"");
    std::fs::write(&p, bad).unwrap();
    let out2 = tmp.path().join("out2");
    let o = common::georibbon(&[
        "run",
        p.to_str().unwrap(),
        "--out-dir",
        out2.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("output.report") && err.contains(".json"),
        "{err}"
    );
    assert!(
        common::files_in(&out2).is_empty(),
        "{:?}",
        common::files_in(&out2)
    );
}

#[test]
fn tie_and_drape_write_reports() {
    let d = common::demo_dir();
    let tmp = tempfile::tempdir().unwrap();
    let rep = tmp.path().join("tie.json");
    let csv = tmp.path().join("ties.csv");
    let (stdout, stderr) = run(&[
        "--verbose",
        "tie",
        "--traces",
        d.join("traces.shp").to_str().unwrap(),
        "--stations",
        d.join("stations.csv").to_str().unwrap(),
        "--station-id-field",
        "id",
        "--buffer",
        "100",
        "-o",
        csv.to_str().unwrap(),
        "--report",
        rep.to_str().unwrap(),
    ]);
    let j = read_json(&rep);
    assert_eq!(j["command"], "tie");
    let messages: Vec<String> = warnings_of(&j).into_iter().map(|(_, m)| m).collect();
    assert_eq!(warning_lines(&stderr), messages);
    let c = &j["counts"];
    let line = format!("{} tied", c["tied"]);
    assert!(stdout.contains(&line), "{line} in {stdout}");
    let untied = j["untied_stations"].as_array().expect("untied_stations");
    assert_eq!(c["untied"].as_u64(), Some(untied.len() as u64), "{j}");
    // Each untied station has no row in the ties CSV; each tied one has one.
    let ties = std::fs::read_to_string(&csv).unwrap();
    for id in untied {
        let id = id.as_str().unwrap();
        assert!(
            !ties.lines().any(|l| l.split(',').next() == Some(id)),
            "untied {id} has a tie row"
        );
    }
    assert_eq!(
        j["outputs"],
        serde_json::json!([csv.to_str().unwrap(), rep.to_str().unwrap()])
    );

    let rep = tmp.path().join("drape.json");
    let pl = tmp.path().join("d.pl");
    let (stdout, _) = run(&[
        "drape",
        "--traces",
        d.join("traces.shp").to_str().unwrap(),
        "--dem",
        d.join("dem.tif").to_str().unwrap(),
        "-o",
        pl.to_str().unwrap(),
        "--report",
        rep.to_str().unwrap(),
    ]);
    let j = read_json(&rep);
    assert_eq!(j["command"], "drape");
    assert!(
        stdout.contains(&format!("{} traces draped", j["counts"]["traces"])),
        "{stdout} {j}"
    );
    assert_eq!(
        j["outputs"],
        serde_json::json!([pl.to_str().unwrap(), rep.to_str().unwrap()])
    );

    // --report must be .json, in a folder that exists; refused before writing.
    let o = common::georibbon(&[
        "drape",
        "--traces",
        d.join("traces.shp").to_str().unwrap(),
        "--dem",
        d.join("dem.tif").to_str().unwrap(),
        "-o",
        tmp.path().join("e.pl").to_str().unwrap(),
        "--report",
        tmp.path().join("r.txt").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(".json"), "{err}");
    assert!(!tmp.path().join("e.pl").exists());
}

/// Run `args` (which write `--report rep`), check that the report parses, names the
/// command, lists the outputs and exactly the warnings `--verbose` printed (non-empty:
/// each case is built to warn), in order; return those warnings.
fn report_matches_printed(args: &[&str], rep: &Path, command: &str) -> Vec<(String, String)> {
    let mut verbose = vec!["--verbose"];
    verbose.extend_from_slice(args);
    let (_, stderr) = run(&verbose);
    let printed = warning_lines(&stderr);
    assert!(
        !printed.is_empty(),
        "georibbon {verbose:?} printed no warning: {stderr}"
    );
    let j = read_json(rep);
    assert_eq!(j["command"], command, "{j}");
    let listed = warnings_of(&j);
    let messages: Vec<String> = listed.iter().map(|(_, m)| m.clone()).collect();
    assert_eq!(messages, printed, "georibbon {verbose:?}: report {j}");
    let outputs: Vec<&str> = j["outputs"]
        .as_array()
        .unwrap_or_else(|| panic!("no outputs: {j}"))
        .iter()
        .filter_map(Value::as_str)
        .collect();
    assert_eq!(outputs.last(), Some(&rep.to_str().unwrap()), "{j}");
    // -q prints nothing, and still writes the same report.
    std::fs::remove_file(rep).unwrap();
    let mut quiet = vec!["-q"];
    quiet.extend_from_slice(args);
    let (stdout, stderr) = run(&quiet);
    assert!(
        stdout.is_empty() && stderr.is_empty(),
        "georibbon {quiet:?}: {stdout:?} {stderr:?}"
    );
    assert_eq!(warnings_of(&read_json(rep)), listed, "georibbon {quiet:?}");
    listed
}

/// A 3x3 grid TSurf (one interior vertex, lifted) followed by an unknown body keyword
/// and a Voxet: the reader skips both, each with a warning.
const WARNING_TSURF: &str = "GOCAD TSurf 1\nHEADER {\nname:grid\n}\nTFACE\n\
VRTX 1 0 0 0\nVRTX 2 1 0 0\nVRTX 3 2 0 0\nVRTX 4 0 1 0\nVRTX 5 1 1 5\nVRTX 6 2 1 0\n\
VRTX 7 0 2 0\nVRTX 8 1 2 0\nVRTX 9 2 2 0\n\
TRGL 1 2 5\nTRGL 1 5 4\nTRGL 2 3 6\nTRGL 2 6 5\nTRGL 4 5 8\nTRGL 4 8 7\nTRGL 5 6 9\nTRGL 5 9 8\n\
FANCY_THING 3\nEND\nGOCAD Voxet 1\nHEADER {\nname:v\n}\nAXIS_O 0 0 0\nEND\n";

#[test]
fn dsi_report_lists_the_gocad_reading_warnings() {
    let tmp = tempfile::tempdir().unwrap();
    let inp = tmp.path().join("grid.ts");
    std::fs::write(&inp, WARNING_TSURF).unwrap();
    let out = tmp.path().join("smooth.ts");
    let rep = tmp.path().join("dsi.json");
    let args = [
        "dsi",
        inp.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--report",
        rep.to_str().unwrap(),
    ];
    let listed = report_matches_printed(&args, &rep, "dsi");
    assert_eq!(listed.len(), 2, "{listed:?}");
    for (kind, message) in &listed {
        assert_eq!(kind, "gocad", "{listed:?}");
        assert!(message.starts_with(inp.to_str().unwrap()), "{listed:?}");
    }
    assert!(
        listed[0].1.contains("line 23") && listed[0].1.contains("FANCY_THING"),
        "{listed:?}"
    );
    assert!(listed[1].1.contains("Voxet"), "{listed:?}");
    // The surface was smoothed: the lifted interior vertex came down.
    let text = std::fs::read_to_string(&out).unwrap();
    let v5 = text
        .lines()
        .find(|l| l.starts_with("VRTX 5 ") || l.starts_with("PVRTX 5 "))
        .unwrap_or_else(|| panic!("no vertex 5: {text}"));
    let z: f64 = v5.split_whitespace().nth(4).unwrap().parse().unwrap();
    assert!(z < 5.0, "{v5}");
}

#[test]
fn convert_report_lists_fields_not_kept_and_gocad_warnings() {
    let tmp = tempfile::tempdir().unwrap();
    let csv = tmp.path().join("pts.csv");
    std::fs::write(
        &csv,
        "x,y,z,rock,grade\n0,0,1,granite,2.5\n1,0,2,schist,3\n",
    )
    .unwrap();
    let out = tmp.path().join("pts.vs");
    let rep = tmp.path().join("convert.json");
    let args = [
        "convert",
        csv.to_str().unwrap(),
        out.to_str().unwrap(),
        "--report",
        rep.to_str().unwrap(),
    ];
    let listed = report_matches_printed(&args, &rep, "convert");
    assert_eq!(
        listed,
        vec![(
            "not_numeric".to_string(),
            "field 'rock' is not numeric; not kept as a property".to_string()
        )]
    );
    assert!(std::fs::read_to_string(&out)
        .unwrap()
        .contains("PROPERTIES grade"));
    // GOCAD input: the reader's warnings.
    let ts = tmp.path().join("grid.ts");
    std::fs::write(&ts, WARNING_TSURF).unwrap();
    let obj = tmp.path().join("grid.obj");
    let args = [
        "convert",
        ts.to_str().unwrap(),
        obj.to_str().unwrap(),
        "--report",
        rep.to_str().unwrap(),
    ];
    let listed = report_matches_printed(&args, &rep, "convert");
    assert_eq!(listed.len(), 2, "{listed:?}");
    assert!(listed.iter().all(|(k, _)| k == "gocad"), "{listed:?}");
}

#[test]
fn curve_report_lists_merged_nodes() {
    let tmp = tempfile::tempdir().unwrap();
    let csv = tmp.path().join("nodes.csv");
    // Lines 3 and 6 of the file repeat the node before them.
    std::fs::write(
        &csv,
        "x,y,z\n0,0,0\n0,0,0\n10,0,0\n20,5,0\n20,5,0.0001\n30,0,0\n",
    )
    .unwrap();
    let out = tmp.path().join("c.csv");
    let rep = tmp.path().join("curve.json");
    let args = [
        "curve",
        "-i",
        csv.to_str().unwrap(),
        "--kind",
        "c2",
        "--ends",
        "natural",
        "--merge-duplicates",
        "0.001",
        "--samples",
        "11",
        "-o",
        out.to_str().unwrap(),
        "--report",
        rep.to_str().unwrap(),
    ];
    let listed = report_matches_printed(&args, &rep, "curve");
    assert_eq!(listed.len(), 1, "{listed:?}");
    let (kind, message) = &listed[0];
    assert_eq!(kind, "merged_nodes");
    assert!(
        message.contains("2 node(s)") && message.contains("(lines 3, 6)"),
        "{message}"
    );
    let j = read_json(&rep);
    assert_eq!(j["outputs"][0], out.to_str().unwrap(), "{j}");
}

#[test]
fn info_prints_a_float32_nodata_in_its_shortest_form() {
    // Real data: the gemgis DEM's GDAL_NODATA is float32 -3.4028230607370965e38.
    let Some(dem) = common::realdata_file("map/gemgis_example01_local/raster1.tif") else {
        return;
    };
    let (stdout, _) = run(&["info", dem.to_str().unwrap()]);
    let line = stdout
        .lines()
        .find(|l| l.trim_start().starts_with("nodata:"))
        .unwrap_or_else(|| panic!("no nodata line: {stdout}"));
    let value = line.split_whitespace().nth(1).unwrap();
    assert_eq!(value, "-3.402823e38", "{line}");
    let cell = stdout
        .lines()
        .find(|l| l.trim_start().starts_with("cell size:"))
        .unwrap_or_else(|| panic!("no cell size line: {stdout}"));
    // 3.8840115904223 m, to a micrometre in a summary.
    assert!(cell.contains("3.884012 x 3.884012"), "{cell}");
}

#[test]
fn ribbon_and_skeleton_reports_list_the_warnings_they_print() {
    let tmp = tempfile::tempdir().unwrap();
    common::copy_demo(tmp.path());
    let p = |n: &str| tmp.path().join(n).to_str().unwrap().to_string();
    let rep = tmp.path().join("r.json");
    let common_args = [
        "--traces",
        &p("traces.shp"),
        "--stations",
        &p("stations.csv"),
        "--dem",
        &p("dem.tif"),
        "--buffer",
        "100",
        "--width",
        "400",
        "--report",
        rep.to_str().unwrap(),
    ];
    let ribbons = p("r.ts");
    let mut args = vec!["ribbon", "-o", &ribbons];
    args.extend(common_args);
    let listed = report_matches_printed(&args, &rep, "ribbon");
    // The demo's six far stations (S078..S083) are one warning; its ribbons fold over.
    assert!(
        listed
            .iter()
            .any(|(k, m)| k == "untied" && m.contains("S078")),
        "{listed:?}"
    );
    assert!(listed.iter().any(|(k, _)| k == "fold_over"), "{listed:?}");
    let surface = p("sk.ts");
    let depth = p("depth_line.csv");
    let mut args = vec![
        "skeleton",
        "-o",
        &surface,
        "--horizon-field",
        "horizon",
        "--horizon",
        "top_A",
        "--trace-id-field",
        "name",
        "--depth-line",
        &depth,
    ];
    args.extend(common_args);
    let listed = report_matches_printed(&args, &rep, "skeleton");
    assert!(listed.iter().any(|(k, _)| k == "untied"), "{listed:?}");
    let j = read_json(&rep);
    assert!(
        j["counts"]["surface_triangles"].as_u64().unwrap() > 0,
        "{j}"
    );
}
