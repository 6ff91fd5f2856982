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
