//! The messages a user reads when an input is broken: each case runs the real
//! `georibbon` binary on a copy of the demo with one thing broken, and checks the one
//! message it prints: exit status 2, the file named exactly once, the place 1-based
//! (feature, line) where there is one, no Rust debug text, no temporary file names, no
//! phrase said twice, and no output written.

mod common;

use std::path::{Path, PathBuf};

use georibbon::gis::{self, AttrValue, Trace};

/// A copy of the demo inputs in a fresh folder.
fn demo() -> tempfile::TempDir {
    // Not tempfile's default `.tmp` prefix: the messages must hold no `.tmp`.
    let tmp = tempfile::Builder::new()
        .prefix("georibbon-msgs-")
        .tempdir()
        .expect("tempdir");
    common::copy_demo(tmp.path());
    tmp
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// A phrase of at least 20 characters said twice: a `": "`-separated segment of the
/// message (at least 20 characters) that occurs again in another segment, or text
/// `X: X` with `X` at least 20 characters long. Returns the phrase.
fn doubled_phrase(msg: &str) -> Option<String> {
    const MIN: usize = 20;
    let segs: Vec<&str> = msg.split(": ").map(str::trim).collect();
    for (i, a) in segs.iter().enumerate() {
        if a.chars().count() < MIN {
            continue;
        }
        for (j, b) in segs.iter().enumerate() {
            if i != j && b.contains(a) {
                return Some((*a).to_string());
            }
        }
    }
    let chars: Vec<char> = msg.chars().collect();
    for p in 0..chars.len().saturating_sub(1) {
        if chars[p] != ':' || chars[p + 1] != ' ' {
            continue;
        }
        let mut len = MIN;
        while len <= p && p + 2 + len <= chars.len() {
            if chars[p - len..p] == chars[p + 2..p + 2 + len] {
                return Some(chars[p - len..p].iter().collect());
            }
            len += 1;
        }
    }
    None
}

#[test]
fn doubled_phrase_finds_what_it_should_and_nothing_else() {
    assert_eq!(
        doubled_phrase(
            "x.shp: No such file or directory (os error 2): No such file or directory (os error 2)"
        ),
        Some("No such file or directory (os error 2)".into())
    );
    assert_eq!(
        doubled_phrase("reading /tmp/abc/stations.csv: /tmp/abc/stations.csv: line 138: bad"),
        Some("/tmp/abc/stations.csv".into())
    );
    assert_eq!(
        doubled_phrase("failed to fill whole buffer: failed to fill whole buffer"),
        Some("failed to fill whole buffer".into())
    );
    assert_eq!(
        doubled_phrase("/tmp/a/traces.shp, feature 2: value \"steep\" is not a number"),
        None
    );
}

/// What a broken run must print, and where it must not write.
struct Want<'a> {
    /// Paths that must each appear exactly once in the message.
    files: Vec<PathBuf>,
    /// Further texts the message must hold (the place, the field, the value, the cause).
    holds: &'a [&'a str],
    /// Paths that must not exist after the run (the outputs).
    absent: Vec<PathBuf>,
}

/// Run `args`, check the message against every rule and `want`; return the message.
fn fails(args: &[&str], want: Want) -> String {
    let out = common::georibbon(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let ctx = format!("georibbon {}\nstderr: {stderr}", args.join(" "));
    assert_eq!(out.status.code(), Some(2), "exit status: {ctx}");
    // The message: from "error: " to the end (warnings may come before it), one line.
    let at = stderr
        .find("error: ")
        .unwrap_or_else(|| panic!("no error line: {ctx}"));
    let msg = stderr[at..].trim_end();
    assert!(!msg.contains('\n'), "the message is one paragraph: {ctx}");
    for f in &want.files {
        let name = s(f);
        assert_eq!(
            msg.matches(name).count(),
            1,
            "the file {name} must be named exactly once: {ctx}"
        );
    }
    for h in want.holds {
        assert!(msg.contains(h), "the message lacks {h:?}: {ctx}");
    }
    for debug in ["{", "Error {", "kind:", "Some(", "RecordIndex", "panicked"] {
        assert!(!msg.contains(debug), "debug text {debug:?}: {ctx}");
    }
    for tmp in [".georibbon-", ".tmp"] {
        assert!(!msg.contains(tmp), "temporary file name {tmp:?}: {ctx}");
    }
    if let Some(p) = doubled_phrase(msg) {
        panic!("the phrase {p:?} is said twice: {ctx}");
    }
    for a in &want.absent {
        assert!(
            !a.exists(),
            "{} was written despite the error: {ctx}",
            a.display()
        );
    }
    println!("{msg}");
    msg.to_string()
}

/// `ribbon` on the demo inputs in `d` with `extra` arguments, writing `out`.
fn ribbon_args<'a>(d: &'a Path, stations: &'a str, out: &'a str) -> Vec<String> {
    vec![
        "ribbon".into(),
        "--traces".into(),
        s(&d.join("traces.shp")).into(),
        "--dem".into(),
        s(&d.join("dem.tif")).into(),
        "--stations".into(),
        stations.into(),
        "--buffer".into(),
        "100".into(),
        "--width".into(),
        "400".into(),
        "-o".into(),
        out.into(),
    ]
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

#[test]
fn missing_traces_file() {
    let tmp = demo();
    let d = tmp.path();
    let traces = d.join("nothere.shp");
    let out = d.join("o.pl");
    fails(
        &[
            "drape",
            "--traces",
            s(&traces),
            "--dem",
            s(&d.join("dem.tif")),
            "-o",
            s(&out),
        ],
        Want {
            files: vec![traces.clone()],
            holds: &["No such file or directory"],
            absent: vec![out.clone()],
        },
    );
}

#[test]
fn empty_shp_file() {
    let tmp = demo();
    let d = tmp.path();
    std::fs::write(d.join("traces.shp"), b"").unwrap();
    let out = d.join("o.pl");
    fails(
        &[
            "drape",
            "--traces",
            s(&d.join("traces.shp")),
            "--dem",
            s(&d.join("dem.tif")),
            "-o",
            s(&out),
        ],
        Want {
            files: vec![d.join("traces.shp")],
            holds: &["header"],
            absent: vec![out.clone()],
        },
    );
}

#[test]
fn truncated_shp_file() {
    let tmp = demo();
    let d = tmp.path();
    let p = d.join("traces.shp");
    let bytes = std::fs::read(&p).unwrap();
    // Past the 100-byte header and the first record header: inside feature 1.
    std::fs::write(&p, &bytes[..100 + 8 + 20]).unwrap();
    let out = d.join("o.ts");
    let st = d.join("stations.csv");
    let args = ribbon_args(d, s(&st), s(&out));
    fails(
        &strs(&args),
        Want {
            files: vec![p.clone()],
            holds: &["feature 1", "truncated"],
            absent: vec![out.clone()],
        },
    );
}

/// The byte offset of field `name` within a record of the `.dbf` (after the deletion
/// flag), its length, the header length and the record length.
fn dbf_field(dbf: &[u8], name: &str) -> (usize, usize, usize, usize) {
    let header = u16::from_le_bytes([dbf[8], dbf[9]]) as usize;
    let record = u16::from_le_bytes([dbf[10], dbf[11]]) as usize;
    let mut off = 1;
    let mut k = 32;
    while dbf[k] != 0x0d {
        let desc = &dbf[k..k + 32];
        let end = desc[..11].iter().position(|&b| b == 0).unwrap_or(11);
        let len = desc[16] as usize;
        if &desc[..end] == name.as_bytes() {
            return (off, len, header, record);
        }
        off += len;
        k += 32;
    }
    panic!("no field {name} in the .dbf");
}

#[test]
fn text_in_the_numeric_dip_field_of_a_dbf() {
    let tmp = demo();
    let d = tmp.path();
    let dbf_path = d.join("stations.dbf");
    let mut dbf = std::fs::read(&dbf_path).unwrap();
    let (off, len, header, record) = dbf_field(&dbf, "dip");
    // Record 3 (0-based 2): feature 3 to a user.
    let at = header + 2 * record + off;
    let text = format!("{:>len$}", "steep");
    dbf[at..at + len].copy_from_slice(text.as_bytes());
    std::fs::write(&dbf_path, &dbf).unwrap();
    let out = d.join("o.ts");
    let st = d.join("stations.shp");
    let args = ribbon_args(d, s(&st), s(&out));
    let msg = fails(
        &strs(&args),
        Want {
            // The message names the .dbf (where the value is), not the .shp as well.
            files: vec![dbf_path],
            holds: &["feature 3", "\"dip\"", "steep"],
            absent: vec![out.clone()],
        },
    );
    assert!(!msg.contains("DbaseError"), "{msg}");
}

#[test]
fn lines_given_as_stations() {
    let tmp = demo();
    let d = tmp.path();
    let out = d.join("o.ts");
    let lines = d.join("traces.shp");
    let mut args = ribbon_args(d, s(&lines), s(&out));
    // The traces are the demo's; the stations file is a second copy of them.
    let copy = d.join("lines.shp");
    for ext in ["shp", "shx", "dbf", "prj"] {
        std::fs::copy(lines.with_extension(ext), copy.with_extension(ext)).unwrap();
    }
    args[6] = s(&copy).into();
    fails(
        &strs(&args),
        Want {
            files: vec![copy],
            holds: &["stations must be points", "Polyline"],
            absent: vec![out.clone()],
        },
    );
}

#[test]
fn polygons_given_as_stations() {
    let tmp = demo();
    let d = tmp.path();
    let poly = d.join("areas.shp");
    let ring = geo::LineString::from(vec![
        (501_000.0, 4_101_000.0),
        (502_000.0, 4_101_000.0),
        (502_000.0, 4_102_000.0),
        (501_000.0, 4_101_000.0),
    ]);
    let t = Trace {
        id: "area".into(),
        feature: 0,
        part: 0,
        attrs: vec![("name".into(), AttrValue::Text("area".into()))],
        line: ring,
        z: None,
    };
    gis::write_traces(&poly, &[t], None).unwrap();
    // The traces writer writes a Polyline; make the file's shape type Polygon (5) in the
    // .shp's header and its record, as a GIS would write a closed area.
    let mut b = std::fs::read(&poly).unwrap();
    b[32..36].copy_from_slice(&5i32.to_le_bytes());
    b[108..112].copy_from_slice(&5i32.to_le_bytes());
    std::fs::write(&poly, &b).unwrap();
    let mut x = std::fs::read(poly.with_extension("shx")).unwrap();
    x[32..36].copy_from_slice(&5i32.to_le_bytes());
    std::fs::write(poly.with_extension("shx"), &x).unwrap();
    let out = d.join("o.ts");
    let args = ribbon_args(d, s(&poly), s(&out));
    fails(
        &strs(&args),
        Want {
            files: vec![poly],
            holds: &["stations must be points", "Polygon"],
            absent: vec![out.clone()],
        },
    );
}

#[test]
fn station_csv_in_latin1_is_refused_naming_the_line() {
    let tmp = demo();
    let d = tmp.path();
    let p = d.join("stations.csv");
    let text = std::fs::read_to_string(&p).unwrap();
    let mut bytes = Vec::new();
    for (k, line) in text.lines().enumerate() {
        if k == 3 {
            // Line 4: the id S003 becomes "S003\xe9" (Latin-1 'é').
            let (id, rest) = line.split_once(',').unwrap();
            bytes.extend_from_slice(id.as_bytes());
            bytes.push(0xe9);
            bytes.push(b',');
            bytes.extend_from_slice(rest.as_bytes());
        } else {
            bytes.extend_from_slice(line.as_bytes());
        }
        bytes.push(b'\n');
    }
    std::fs::write(&p, &bytes).unwrap();
    let out = d.join("o.ts");
    let args = ribbon_args(d, s(&p), s(&out));
    fails(
        &strs(&args),
        Want {
            files: vec![p.clone()],
            holds: &["line 4", "UTF-8"],
            absent: vec![out.clone()],
        },
    );
}

#[test]
fn output_folder_missing() {
    // `tie` writes into an existing folder only (as GDAL's tools do): the message names
    // the missing folder, not the hidden temporary file it would have written first.
    let tmp = demo();
    let d = tmp.path();
    let folder = d.join("no").join("such");
    let out = folder.join("ties.csv");
    let named = format!("the folder {} does not exist", s(&folder));
    fails(
        &[
            "tie",
            "--traces",
            s(&d.join("traces.shp")),
            "--stations",
            s(&d.join("stations.csv")),
            "--buffer",
            "100",
            "-o",
            s(&out),
        ],
        Want {
            files: vec![out.clone()],
            holds: &[&named],
            absent: vec![d.join("no")],
        },
    );
}

#[test]
fn output_folder_cannot_be_made() {
    // `ribbon` makes a missing output folder, but not under a file.
    let tmp = demo();
    let d = tmp.path();
    let folder = d.join("stations.csv").join("sub");
    let out = folder.join("x.ts");
    let st = d.join("stations.csv");
    let args = ribbon_args(d, s(&st), s(&out));
    fails(
        &strs(&args),
        Want {
            files: vec![],
            holds: &["stations.csv/sub", "ot a directory"],
            absent: vec![folder],
        },
    );
    // The folder itself a file: said so, not "File exists".
    let out = st.join("x.ts");
    let args = ribbon_args(d, s(&st), s(&out));
    let msg = fails(
        &strs(&args),
        Want {
            files: vec![st.clone()],
            holds: &["is a file, not a folder"],
            absent: vec![],
        },
    );
    assert!(!msg.contains("File exists"), "{msg}");
}

#[test]
fn output_path_is_a_folder() {
    let tmp = demo();
    let d = tmp.path();
    let out = d.join("a_folder.ts");
    std::fs::create_dir(&out).unwrap();
    let st = d.join("stations.csv");
    let args = ribbon_args(d, s(&st), s(&out));
    fails(
        &strs(&args),
        Want {
            files: vec![out.clone()],
            holds: &["is a folder"],
            absent: vec![],
        },
    );
    assert_eq!(
        std::fs::read_dir(&out).unwrap().count(),
        0,
        "nothing written into the folder"
    );
}

#[test]
fn width_zero_is_refused_in_command_line_terms() {
    let tmp = demo();
    let d = tmp.path();
    let out = d.join("o.ts");
    let st = d.join("stations.csv");
    let mut args = ribbon_args(d, s(&st), s(&out));
    args[10] = "0".into();
    let msg = fails(
        &strs(&args),
        Want {
            files: vec![],
            holds: &["--width 0", "> 0"],
            absent: vec![out.clone()],
        },
    );
    assert!(!msg.contains("pipeline file"), "{msg}");
}

#[test]
fn pipeline_with_a_typo_in_a_key() {
    let tmp = demo();
    let d = tmp.path();
    let p = d.join("pipeline.toml");
    let text = std::fs::read_to_string(&p).unwrap();
    std::fs::write(
        &p,
        text.replace("row_spacing = 50.0", "row_spaceing = 50.0"),
    )
    .unwrap();
    fails(
        &["run", s(&p)],
        Want {
            files: vec![p.clone()],
            holds: &[
                "line 44, column 1",
                "unknown field `row_spaceing`",
                "did you mean `row_spacing`?",
            ],
            absent: vec![d.join("out")],
        },
    );
}

#[test]
fn dem_that_is_a_csv() {
    let tmp = demo();
    let d = tmp.path();
    let dem = d.join("stations.csv");
    let out = d.join("o.pl");
    fails(
        &[
            "drape",
            "--traces",
            s(&d.join("traces.shp")),
            "--dem",
            s(&dem),
            "-o",
            s(&out),
        ],
        Want {
            files: vec![dem.clone()],
            holds: &["DEM"],
            absent: vec![out.clone()],
        },
    );
}

/// `drape` of `traces` on `dem` into `d/o.pl`, which must not be written.
fn drape_fails(d: &Path, traces: &Path, dem: &Path, want_files: Vec<PathBuf>, holds: &[&str]) {
    let out = d.join("o.pl");
    fails(
        &[
            "drape",
            "--traces",
            s(traces),
            "--dem",
            s(dem),
            "-o",
            s(&out),
        ],
        Want {
            files: want_files,
            holds,
            absent: vec![out.clone()],
        },
    );
}

#[test]
fn truncated_geotiff_dem() {
    let tmp = demo();
    let d = tmp.path();
    let dem = d.join("dem.tif");
    let bytes = std::fs::read(&dem).unwrap();
    std::fs::write(&dem, &bytes[..1000]).unwrap();
    let msg_holds = ["cut short"];
    drape_fails(
        d,
        &d.join("traces.shp"),
        &dem,
        vec![dem.clone()],
        &msg_holds,
    );
}

#[test]
fn csv_given_as_traces() {
    let tmp = demo();
    let d = tmp.path();
    let st = d.join("stations.csv");
    drape_fails(
        d,
        &st,
        &d.join("dem.tif"),
        vec![st.clone()],
        &["traces cannot be read from a CSV table", ".shp"],
    );
}

#[test]
fn empty_station_csv() {
    let tmp = demo();
    let d = tmp.path();
    let st = d.join("stations.csv");
    std::fs::write(&st, b"").unwrap();
    let out = d.join("o.ts");
    let args = ribbon_args(d, s(&st), s(&out));
    fails(
        &strs(&args),
        Want {
            files: vec![st.clone()],
            holds: &["empty", "header row"],
            absent: vec![out.clone()],
        },
    );
}

#[test]
fn missing_shx_beside_the_traces() {
    let tmp = demo();
    let d = tmp.path();
    std::fs::remove_file(d.join("traces.shx")).unwrap();
    let traces = d.join("traces.shp");
    drape_fails(
        d,
        &traces,
        &d.join("dem.tif"),
        vec![traces.clone(), d.join("traces.shx")],
        &["missing"],
    );
}

#[test]
fn points_given_as_traces() {
    let tmp = demo();
    let d = tmp.path();
    let st = d.join("stations.shp");
    // Symmetric to the stations message: what the role needs, what the file holds.
    let t = gis::read_shapefile(&st).expect("the demo's stations are a Shapefile");
    assert!(t.shape_type.starts_with("Point"), "{}", t.shape_type);
    let records = format!("{} record(s)", t.features.len());
    let holds = [
        "traces must be lines (PolylineZ/Polyline",
        "the file holds points",
        t.shape_type.as_str(),
        records.as_str(),
        "--stations",
    ];
    drape_fails(d, &st, &d.join("dem.tif"), vec![st.clone()], &holds);
    // The same through `ribbon --traces`.
    let out = d.join("o.ts");
    let csv = d.join("stations.csv");
    let mut args = ribbon_args(d, s(&csv), s(&out));
    args[2] = s(&st).into();
    fails(
        &strs(&args),
        Want {
            files: vec![st.clone()],
            holds: &holds,
            absent: vec![out],
        },
    );
}

#[test]
fn ribbon_without_an_orientation_source_speaks_flags() {
    let tmp = demo();
    let d = tmp.path();
    let out = d.join("o.ts");
    let msg = fails(
        &[
            "ribbon",
            "--traces",
            s(&d.join("traces.shp")),
            "--dem",
            s(&d.join("dem.tif")),
            "--width",
            "400",
            "-o",
            s(&out),
        ],
        Want {
            files: vec![],
            holds: &["--stations", "--trace-dip-field", "--from-geometry"],
            absent: vec![out.clone()],
        },
    );
    assert!(
        !msg.contains("inputs.stations") && !msg.contains("pipeline file"),
        "{msg}"
    );
}

#[test]
fn bad_number_in_a_station_csv_names_the_file_once() {
    let tmp = demo();
    let d = tmp.path();
    let st = d.join("stations.csv");
    let text = std::fs::read_to_string(&st).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    // Line 7: the dip cell (the 4th column) becomes "steep".
    let mut cells: Vec<String> = lines[6].split(',').map(String::from).collect();
    cells[3] = "steep".into();
    lines[6] = cells.join(",");
    std::fs::write(&st, lines.join("\n") + "\n").unwrap();
    let out = d.join("ties.csv");
    fails(
        &[
            "tie",
            "--traces",
            s(&d.join("traces.shp")),
            "--stations",
            s(&st),
            "--buffer",
            "100",
            "-o",
            s(&out),
        ],
        Want {
            files: vec![st.clone()],
            holds: &["line 7", "\"dip\"", "\"steep\"", "not a number"],
            absent: vec![out.clone()],
        },
    );
}

#[test]
fn missing_pipeline_file() {
    let tmp = demo();
    let p = tmp.path().join("nothere.toml");
    fails(
        &["run", s(&p)],
        Want {
            files: vec![p.clone()],
            holds: &["No such file or directory"],
            absent: vec![tmp.path().join("out")],
        },
    );
}

#[test]
fn tie_station_field_matching_no_trace_says_so_with_examples() {
    let tmp = demo();
    let d = tmp.path();
    let p = d.join("pipeline.toml");
    let text = std::fs::read_to_string(&p).unwrap();
    // The stations' `near` holds trace ids (top_B.1, ...); the traces' `horizon` holds
    // horizon names (top_A, ..., fault): no value matches.
    let text = text.replace(
        "# station_field = \"near\"\n# trace_field = \"name\"",
        "station_field = \"near\"\ntrace_field = \"horizon\"",
    );
    assert!(
        text.contains("\ntrace_field = \"horizon\""),
        "demo pipeline changed"
    );
    std::fs::write(&p, text).unwrap();
    let msg = fails(
        &["run", s(&p)],
        Want {
            files: vec![],
            holds: &[
                "tie.station_field \"near\"",
                "no station's value matches a trace's \"horizon\" value",
                "stations have \"",
                ".1\"",
                "traces have \"fault\", \"top_A\", \"top_B\"",
            ],
            absent: vec![d.join("out")],
        },
    );
    assert!(!msg.contains("lies within"), "{msg}");
}

#[test]
fn shared_trace_ids_give_unique_object_names_and_one_note() {
    let tmp = demo();
    let d = tmp.path();
    let p = d.join("traces.shp");
    let prj = std::fs::read_to_string(d.join("traces.prj")).unwrap();
    let mut ts = gis::read_traces(&p, &gis::TraceOptions::new()).unwrap();
    assert!(ts.len() >= 3, "{} demo traces", ts.len());
    for t in &mut ts {
        for (n, v) in &mut t.attrs {
            // `id` is the first of the detected id names (id, name, trace_id).
            if n == "id" {
                *v = AttrValue::Text("Jeerinah Formation".into());
            }
        }
    }
    gis::write_traces(&p, &ts, Some(&prj)).unwrap();
    let out = d.join("o.ts");
    let st = d.join("stations.csv");
    let args = ribbon_args(d, s(&st), s(&out));
    let run = common::georibbon(&strs(&args));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    let text = std::fs::read_to_string(&out).unwrap();
    let names: Vec<&str> = text
        .lines()
        .filter_map(|l| l.strip_prefix("name:"))
        .collect();
    let mut unique = names.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), names.len(), "names not unique: {names:?}");
    assert_eq!(names.len(), ts.len(), "one ribbon per trace: {names:?}");
    // Stable: each name carries its trace's 1-based feature number.
    for n in &names {
        assert!(
            n.starts_with("Jeerinah Formation (feature ") && n.ends_with(")_ribbon"),
            "{n}"
        );
    }
    assert_eq!(
        stderr.matches("shared by several ribbons").count(),
        1,
        "one note: {stderr}"
    );
}

#[test]
fn buffer_zero_names_the_flag_not_the_pipeline_key() {
    let tmp = demo();
    let d = tmp.path();
    let out = d.join("o.ts");
    let st = d.join("stations.csv");
    let mut args = ribbon_args(d, s(&st), s(&out));
    args[8] = "0".into();
    let msg = fails(
        &strs(&args),
        Want {
            files: vec![],
            holds: &["--buffer 0: must be a distance > 0 metres"],
            absent: vec![out.clone()],
        },
    );
    assert!(!msg.contains("tie.buffer"), "{msg}");
}

/// No pipeline key (`section.key`, `[section] key`) and no "pipeline file" in a message
/// about command-line options.
fn assert_no_pipeline_terms(msg: &str) {
    assert!(!msg.contains("pipeline file"), "{msg}");
    for section in [
        "inputs.",
        "tie.",
        "ribbon.",
        "drape.",
        "orient.",
        "neighbours.",
        "skeleton.",
        "traces.",
        "[tie]",
        "[ribbon]",
        "[traces]",
        "[skeleton]",
        "[orient]",
    ] {
        assert!(!msg.contains(section), "pipeline key {section:?} in {msg}");
    }
}

#[test]
fn invalid_options_name_their_flags_on_the_command_line() {
    let tmp = demo();
    let d = tmp.path();
    let out = d.join("o.ts");
    let st = d.join("stations.csv");
    let cases: [(&[&str], &str); 9] = [
        (
            &["--row-spacing", "0"],
            "--row-spacing 0: must be a distance > 0 metres",
        ),
        (
            &["--up-width=-5"],
            "--up-width -5: must be a distance >= 0 metres",
        ),
        (
            &["--thickness", "0", "--solids-out", "/nonexistent/s.ts"],
            "--thickness 0: must be a thickness > 0 metres",
        ),
        (
            &["--neighbour-distance", "0"],
            "--neighbour-distance 0: must be a distance > 0 metres",
        ),
        (
            &["--extrapolation", "decay"],
            "--extrapolation \"decay\" needs --decay-distance (metres)",
        ),
        (
            &["--decay-distance", "0"],
            "--decay-distance 0: must be a distance > 0 metres",
        ),
        (
            &["--from-geometry", "--window", "0"],
            "--window 0: must be a distance > 0 metres",
        ),
        // Checked only once the DEM's cell size is known (while building).
        (&["--from-geometry", "--window", "5"], "--window 5: "),
        (
            &["--z-offset", "inf"],
            "--z-offset inf: must be a finite number of metres",
        ),
    ];
    for (extra, want) in cases {
        let mut args = ribbon_args(d, s(&st), s(&out));
        args.extend(extra.iter().map(|a| a.to_string()));
        let msg = fails(
            &strs(&args),
            Want {
                files: vec![],
                holds: &[want],
                absent: vec![out.clone()],
            },
        );
        let flag = want.split(' ').next().unwrap();
        assert!(msg.starts_with(&format!("error: {flag}")), "{msg}");
        assert_no_pipeline_terms(&msg);
    }
    // `skeleton` and `drape`.
    let p = |n: &str| s(&d.join(n)).to_string();
    let skel = [
        "skeleton",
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
        s(&out),
        "--slices",
        "1",
    ];
    let msg = fails(
        &skel,
        Want {
            files: vec![],
            holds: &["--slices 1: at least 2 planes make a surface"],
            absent: vec![out.clone()],
        },
    );
    assert_no_pipeline_terms(&msg);
    let pl = d.join("o.pl");
    let drape = [
        "drape",
        "--traces",
        &p("traces.shp"),
        "--dem",
        &p("dem.tif"),
        "-o",
        s(&pl),
        "--spacing",
        "0",
    ];
    let msg = fails(
        &drape,
        Want {
            files: vec![],
            holds: &["--spacing 0: must be a distance > 0 metres"],
            absent: vec![pl.clone()],
        },
    );
    assert_no_pipeline_terms(&msg);
}

#[test]
fn invalid_options_in_a_pipeline_file_name_the_key_and_the_file() {
    let tmp = demo();
    let d = tmp.path();
    let text = std::fs::read_to_string(common::demo_dir().join("pipeline.toml")).unwrap();
    for (from, to, want) in [
        (
            "buffer = 100.0",
            "buffer = 0.0",
            "tie.buffer = 0: must be a distance > 0 metres",
        ),
        // Checked while building, once the DEM's cell size is known.
        (
            "knots = \"arc-length\"",
            "knots = \"arc-length\"\nfrom_geometry = true\nwindow = 5.0",
            "orient.window = 5: ",
        ),
    ] {
        assert!(text.contains(from), "the demo pipeline holds {from:?}");
        let p = d.join("broken.toml");
        std::fs::write(&p, text.replace(from, to)).unwrap();
        let out = d.join("out");
        let named = format!("pipeline file {}: {want}", s(&p));
        let msg = fails(
            &["run", s(&p), "--out-dir", s(&out)],
            Want {
                files: vec![p.clone()],
                holds: &[&named],
                absent: vec![out.clone()],
            },
        );
        assert!(!msg.contains("--"), "no flag for a pipeline key: {msg}");
        assert!(!msg.contains("invalid options"), "{msg}");
    }
}

#[test]
fn an_input_that_cannot_be_read() {
    // An unreadable file should be named with the cause. Tests often run as root, whom
    // permissions do not stop: then chmod 000 proves nothing, and the same I/O error
    // path (opening the file fails) is exercised with inputs that cannot be opened as a
    // file whoever runs: a folder given as the stations and as the DEM, and a path
    // through a file as the traces.
    let tmp = demo();
    let d = tmp.path();
    let out = d.join("o.ts");
    let locked = d.join("locked.csv");
    std::fs::copy(d.join("stations.csv"), &locked).unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o000)).unwrap();
    }
    if std::fs::File::open(&locked).is_err() {
        let args = ribbon_args(d, s(&locked), s(&out));
        fails(
            &strs(&args),
            Want {
                files: vec![locked.clone()],
                holds: &["ermission denied"],
                absent: vec![out.clone()],
            },
        );
    } else {
        eprintln!(
            "{}: readable despite mode 000 (root): not tested",
            locked.display()
        );
    }
    // A folder as the stations.
    let folder = d.join("stations_folder.csv");
    std::fs::create_dir(&folder).unwrap();
    let args = ribbon_args(d, s(&folder), s(&out));
    fails(
        &strs(&args),
        Want {
            files: vec![folder.clone()],
            holds: &["folder"],
            absent: vec![out.clone()],
        },
    );
    // A folder as the DEM.
    let dem_folder = d.join("dem_folder.tif");
    std::fs::create_dir(&dem_folder).unwrap();
    let st = d.join("stations.csv");
    let mut args = ribbon_args(d, s(&st), s(&out));
    args[4] = s(&dem_folder).into();
    fails(
        &strs(&args),
        Want {
            files: vec![dem_folder.clone()],
            holds: &["folder"],
            absent: vec![out.clone()],
        },
    );
    // A path through a file.
    let through = d.join("stations.csv").join("traces.shp");
    let mut args = ribbon_args(d, s(&st), s(&out));
    args[2] = s(&through).into();
    fails(
        &strs(&args),
        Want {
            files: vec![through.clone()],
            holds: &["ot a directory"],
            absent: vec![out.clone()],
        },
    );
}

#[test]
fn empty_gocad_file_given_to_convert() {
    let tmp = demo();
    let d = tmp.path();
    let empty = d.join("empty.ts");
    std::fs::write(&empty, "").unwrap();
    let out = d.join("e.vtk");
    fails(
        &["convert", s(&empty), s(&out)],
        Want {
            files: vec![empty.clone()],
            holds: &["no GOCAD object found", "nothing to convert"],
            absent: vec![out.clone()],
        },
    );
}

#[test]
fn trace_off_the_dem_names_the_vertex_1_based_and_what_to_do() {
    // Real data: the gemgis map's traces (local metres near 0) on the West Bijou DEM
    // (UTM): every vertex is off the DEM.
    let Some(traces) = common::realdata_file("map/gemgis_example01_local/interfaces1_lines.shp")
    else {
        return;
    };
    let Some(dem) = common::realdata_file("map/dem_ascii_grid/west_bijou_gully.asc") else {
        return;
    };
    let tmp = demo();
    let out = tmp.path().join("o.pl");
    fails(
        &[
            "drape",
            "--no-crs-check",
            "--traces",
            s(&traces),
            "--dem",
            s(&dem),
            "-o",
            s(&out),
        ],
        Want {
            files: vec![traces.clone(), dem.clone()],
            holds: &[
                "feature 1 part 1",
                "input vertex 1:",
                "is off the DEM",
                "--outside split",
                "--outside nearest",
            ],
            absent: vec![out.clone()],
        },
    );
}

/// The demo's stations CSV in `d` with a column `name` added, `value(row)` in each row
/// (0-based record), written to `file`; and the CSV line (1-based, the header is line 1)
/// of the first station the demo ties.
fn stations_with(
    d: &Path,
    file: &str,
    names: &[&str],
    value: &dyn Fn(usize) -> Vec<String>,
) -> (PathBuf, usize) {
    let st = d.join("stations.csv");
    let cfg = georibbon::pipeline::Config::new(d.join("traces.shp"), d.join("dem.tif"), 400.0)
        .with_stations(st.clone(), 100.0);
    let model = georibbon::pipeline::build(&cfg, &mut georibbon::pipeline::NoProgress).unwrap();
    let first = model
        .tied
        .iter()
        .map(|t| t.index)
        .min()
        .expect("a tied station");
    let text = std::fs::read_to_string(&st).unwrap();
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        let extra = if i == 0 {
            names.join(",")
        } else {
            value(i - 1).join(",")
        };
        out.push_str(&format!("{line},{extra}\n"));
    }
    let p = d.join(file);
    std::fs::write(&p, out).unwrap();
    (p, first + 2)
}

#[test]
fn text_in_a_carried_station_field_names_the_file_line_field_and_value() {
    let tmp = demo();
    let d = tmp.path();
    let (st, line) = stations_with(d, "carry.csv", &["thick"], &|_| vec!["12.5".into()]);
    // The first tied station's thickness becomes text.
    let text = std::fs::read_to_string(&st).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    lines[line - 1] = lines[line - 1].replace(",12.5", ",thick?");
    std::fs::write(&st, lines.join("\n") + "\n").unwrap();
    let out = d.join("o.ts");
    let mut args = ribbon_args(d, s(&st), s(&out));
    args.extend(["--carry-field".into(), "thick".into()]);
    let at = format!("line {line}");
    fails(
        &strs(&args),
        Want {
            files: vec![st.clone()],
            holds: &[&at, "field \"thick\"", "\"thick?\"", "is not a number"],
            absent: vec![out.clone()],
        },
    );
}

#[test]
fn an_unknown_carried_field_lists_the_stations_fields() {
    let tmp = demo();
    let d = tmp.path();
    let st = d.join("stations.csv");
    let out = d.join("o.ts");
    let mut args = ribbon_args(d, s(&st), s(&out));
    args.extend(["--carry-field".into(), "thickness".into()]);
    fails(
        &strs(&args),
        Want {
            files: vec![st.clone()],
            holds: &[
                "no station has a field \"thickness\"",
                "dip_direction",
                "near",
            ],
            absent: vec![out.clone()],
        },
    );
}

#[test]
fn a_plunge_above_90_is_refused_naming_the_station_and_field() {
    let tmp = demo();
    let d = tmp.path();
    let (st, line) = stations_with(d, "lin.csv", &["plg", "trd"], &|_| {
        vec!["20".into(), "135".into()]
    });
    let text = std::fs::read_to_string(&st).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    lines[line - 1] = lines[line - 1].replace(",20,135", ",95,135");
    std::fs::write(&st, lines.join("\n") + "\n").unwrap();
    let out = d.join("o.ts");
    let mut args = ribbon_args(d, s(&st), s(&out));
    args.extend(["--carry-lineation".into(), "plg,trd".into()]);
    let at = format!("line {line}");
    fails(
        &strs(&args),
        Want {
            files: vec![st.clone()],
            holds: &[
                &at,
                "field \"plg\"",
                "\"95\"",
                "a plunge in [0, 90] degrees",
            ],
            absent: vec![out.clone()],
        },
    );
}

#[test]
fn a_carried_field_missing_at_some_stations_is_reported_not_fatal() {
    let tmp = demo();
    let d = tmp.path();
    let (st, _) = stations_with(d, "gaps.csv", &["thick"], &|row| {
        vec![if row % 2 == 0 {
            String::new()
        } else {
            "3".into()
        }]
    });
    let out = d.join("o.ts");
    let mut args = ribbon_args(d, s(&st), s(&out));
    args.extend(["--carry-field".into(), "thick".into()]);
    let o = common::georibbon(&strs(&args));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(
        stderr.contains("warning: carried field \"thick\": ")
            && stderr.contains("stations tied to a ribbon have no value"),
        "{stderr}"
    );
    assert!(out.is_file());
}

#[test]
fn dsi_values_with_text_name_the_file_line_and_column() {
    let tmp = demo();
    let d = tmp.path();
    // A small TSurf and a CSV of control values, one of them text.
    let ts = d.join("flat.ts");
    std::fs::write(
        &ts,
        "GOCAD TSurf 1\nHEADER {\nname:flat\n}\nTFACE\nVRTX 1 0 0 0\nVRTX 2 10 0 0\n\
         VRTX 3 0 10 0\nVRTX 4 10 10 0\nTRGL 1 2 4\nTRGL 1 4 3\nEND\n",
    )
    .unwrap();
    let values = d.join("grade.csv");
    std::fs::write(&values, "x,y,z,grade\n1,1,0,2.5\n9,9,0,high\n").unwrap();
    let out = d.join("o.ts");
    fails(
        &[
            "dsi",
            s(&ts),
            "-o",
            s(&out),
            "--property",
            "grade",
            "--values",
            s(&values),
        ],
        Want {
            files: vec![values.clone()],
            holds: &["line 3", "\"grade\"", "\"high\""],
            absent: vec![out.clone()],
        },
    );
}
