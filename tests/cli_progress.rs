//! Progress bars: none on a stderr that is not a terminal (a log, a pipe) nor under
//! `-q`; on a terminal, each stage's count fits its bar (`N/M` with `N <= M`, `M` the
//! stage's real total) and files being written are shown by their bytes.
//!
//! The terminal case runs the binary under util-linux `script`, which gives it a
//! pseudo-terminal as stdout and stderr and copies what it draws to our pipe.

mod common;

use std::path::Path;
use std::process::Command;

/// The names of the stages the pipeline reports (see `pipeline::build`).
const STAGES: [&str; 5] = [
    "reading and draping traces",
    "reading stations",
    "tying stations",
    "orienting and building ribbons",
    "writing ",
];

fn ribbon_args(d: &Path, out: &Path, report: &Path) -> Vec<String> {
    let p = |n: &str| d.join(n).to_str().unwrap().to_string();
    [
        "ribbon",
        "--traces",
        &p("traces.shp"),
        "--dem",
        &p("dem.tif"),
        "--stations",
        &p("stations.csv"),
        "--buffer",
        "100",
        "--width",
        "400",
        "-o",
        out.to_str().unwrap(),
        "--stations-out",
        d.join("st.vs").to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

#[test]
fn no_bar_text_when_stderr_is_not_a_terminal() {
    let tmp = tempfile::tempdir().unwrap();
    common::copy_demo(tmp.path());
    let out = tmp.path().join("r.ts");
    let rep = tmp.path().join("r.json");
    let args = ribbon_args(tmp.path(), &out, &rep);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let run = common::georibbon(&args);
    let stderr = String::from_utf8_lossy(&run.stderr);
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "{stderr}");
    assert!(out.exists(), "the run wrote its output");
    for stage in STAGES {
        // `wrote ...` lines are the summary, not a bar.
        let bar_lines: Vec<&str> = stderr
            .lines()
            .chain(stdout.lines())
            .filter(|l| l.contains(stage) && !l.starts_with("wrote "))
            .collect();
        assert!(
            bar_lines.is_empty(),
            "bar text {stage:?} on a pipe: {bar_lines:?}\nstderr: {stderr}"
        );
    }
    assert!(
        !stderr.contains('\u{1b}'),
        "terminal escapes on a pipe: {stderr:?}"
    );
    // `convert` of a large-ish file neither.
    let vtp = tmp.path().join("r.vtp");
    let run = common::georibbon(&["convert", out.to_str().unwrap(), vtp.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert_eq!(
        stderr.lines().count(),
        1,
        "only the summary line on a pipe: {stderr:?}"
    );
}

/// Everything the binary drew on a pseudo-terminal, run through `script`.
fn on_a_terminal(args: &[String]) -> String {
    let mut cmd = String::from(env!("CARGO_BIN_EXE_georibbon"));
    for a in args {
        cmd.push_str(" '");
        cmd.push_str(a);
        cmd.push('\'');
    }
    let out = Command::new("script")
        .args(["-q", "-e", "-c", &cmd, "/dev/null"])
        .output()
        .expect("util-linux `script` runs the binary on a pseudo-terminal");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(out.status.success(), "{cmd}: {text}");
    text
}

/// Every `NAME N/M` a bar drew, as (name, N, M).
fn counts(text: &str) -> Vec<(String, u64, u64)> {
    let mut out = Vec::new();
    for stage in STAGES {
        let mut from = 0;
        while let Some(at) = text[from..].find(stage) {
            let start = from + at + stage.len();
            from = start;
            let rest = text[start..].trim_start();
            let num: String = rest
                .chars()
                .take_while(|c| c.is_ascii_digit() || *c == '/')
                .collect();
            if let Some((n, m)) = num.split_once('/') {
                if let (Ok(n), Ok(m)) = (n.parse(), m.parse()) {
                    out.push((stage.to_string(), n, m));
                }
            }
        }
    }
    out
}

#[test]
fn on_a_terminal_counts_fit_their_bars_and_writes_show_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    common::copy_demo(tmp.path());
    let out = tmp.path().join("r.ts");
    let rep = tmp.path().join("r.json");
    let text = on_a_terminal(&ribbon_args(tmp.path(), &out, &rep));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&rep).unwrap()).unwrap();
    let traces = report["counts"]["traces"].as_u64().unwrap();
    let stations =
        report["counts"]["tied"].as_u64().unwrap() + report["counts"]["untied"].as_u64().unwrap();
    let seen = counts(&text);
    assert!(!seen.is_empty(), "no bar drawn on a terminal: {text:?}");
    for (stage, n, m) in &seen {
        assert!(
            n <= m,
            "{stage} {n}/{m}: the count is past its bar: {text:?}"
        );
        let total = match stage.as_str() {
            "tying stations" => stations,
            "orienting and building ribbons" => traces,
            _ => panic!("{stage} shows a count but its total is unknown: {text:?}"),
        };
        assert_eq!(
            *m, total,
            "{stage} {n}/{m}: the bar's length is the stage's total"
        );
    }
    // A file being written is shown by its bytes, numbered among the outputs.
    let writes: Vec<&str> = text
        .split(['\r', '\n'])
        .filter(|l| l.contains("writing ") && l.contains("/2)"))
        .collect();
    assert!(
        writes.iter().any(|l| l.contains(" B") || l.contains("iB")),
        "no write shown by bytes: {text:?}"
    );
    // -q draws nothing, even on a terminal.
    let mut quiet = vec!["-q".to_string()];
    quiet.extend(ribbon_args(tmp.path(), &out, &rep));
    let text = on_a_terminal(&quiet);
    assert!(text.trim().is_empty(), "-q on a terminal drew {text:?}");
}
