//! Damaged and odd GIS inputs: a `.shp` cut in its header, in a record header, in a
//! record and at a record boundary; a `.dbf` with fewer records than the `.shp` (and one
//! cut short); a null shape; polygon rings; CRLF CSV line numbers; DEM limits. Each error
//! names the file and the feature (0-based, as `gis::Location` prints it) and the CLI
//! commands write nothing.

mod common;

use std::fs;
use std::path::{Path, PathBuf};

use georibbon::gis::{
    self, read_shapefile, read_stations_csv, read_stations_shp, read_traces, Dem, DemLimits,
    GeoTransform, GisError, StationOptions, Trace, TraceOptions,
};

fn trace(id: &str, pts: &[(f64, f64)]) -> Trace {
    Trace {
        id: id.into(),
        feature: 0,
        part: 0,
        attrs: vec![("grade".into(), gis::AttrValue::Number(1.5))],
        line: geo::LineString::from(pts.to_vec()),
        z: None,
    }
}

/// Three traces inside a 100 m x 100 m DEM; returns the `.shp` path.
fn three_traces(dir: &Path, name: &str) -> PathBuf {
    let p = dir.join(format!("{name}.shp"));
    let t = [
        trace("a", &[(10.0, 10.0), (20.0, 20.0), (30.0, 25.0)]),
        trace("b", &[(40.0, 10.0), (50.0, 60.0)]),
        trace(
            "c",
            &[(60.0, 70.0), (80.0, 80.0), (90.0, 30.0), (85.0, 20.0)],
        ),
    ];
    gis::write_traces(&p, &t, None).unwrap();
    p
}

fn dem(dir: &Path) -> PathBuf {
    let t = GeoTransform {
        x0: 0.0,
        y0: 100.0,
        dx: 10.0,
        dy: -10.0,
    };
    let d = Dem::new(10, 10, t, (0..100).map(f64::from).collect()).unwrap();
    let p = dir.join("dem.asc");
    d.write_asc(&p).unwrap();
    p
}

/// The byte offsets where each record of a `.shp` starts, and the file length.
fn record_starts(shp: &[u8]) -> Vec<usize> {
    let mut v = Vec::new();
    let mut at = 100;
    while at < shp.len() {
        v.push(at);
        let words = u32::from_be_bytes(shp[at + 4..at + 8].try_into().unwrap()) as usize;
        at += 8 + 2 * words;
    }
    v.push(at);
    v
}

fn run_cli(args: &[&str]) -> (bool, String) {
    let o = common::georibbon(args);
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Reading the damaged Shapefile `p` fails in every reader and in `drape` and
/// `convert`, naming the damaged file (`p` or its `ext` sidecar) and `want` (the
/// feature), and nothing is written.
fn assert_refused(dir: &Path, p: &Path, ext: &str, want: &str, case: &str) {
    let damaged = p.with_extension(ext);
    let name = damaged.file_name().unwrap().to_str().unwrap();
    let named = |m: &str| m.contains(name) && m.contains(want);
    let e = read_traces(p, &TraceOptions::new())
        .unwrap_err()
        .to_string();
    assert!(named(&e), "{case}: read_traces: {e}");
    let e = read_stations_shp(p, &StationOptions::new())
        .unwrap_err()
        .to_string();
    assert!(named(&e), "{case}: read_stations_shp: {e}");
    let e = gis::shapefile_summary(p).unwrap_err().to_string();
    assert!(named(&e), "{case}: shapefile_summary: {e}");
    let dem = dem(dir);
    let out = dir.join(format!("{case}-draped.pl"));
    let (ok, err) = run_cli(&[
        "drape",
        "--traces",
        p.to_str().unwrap(),
        "--dem",
        dem.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(!ok && named(&err), "{case}: drape: {err}");
    assert!(!out.exists(), "{case}: drape wrote {}", out.display());
    let out = dir.join(format!("{case}-converted.pl"));
    let (ok, err) = run_cli(&["convert", p.to_str().unwrap(), out.to_str().unwrap()]);
    assert!(!ok && named(&err), "{case}: convert: {err}");
    assert!(!out.exists(), "{case}: convert wrote {}", out.display());
}

#[test]
fn truncated_shp_names_the_file_and_the_feature() {
    let dir = tempfile::tempdir().unwrap();
    let good = three_traces(dir.path(), "good");
    let bytes = fs::read(&good).unwrap();
    let starts = record_starts(&bytes);
    assert_eq!(starts.len(), 4, "3 records: {starts:?}");
    assert_eq!(*starts.last().unwrap(), bytes.len());
    // (cut length, what the message must name)
    let cuts = [
        (0, "truncated in the header"),
        (50, "truncated in the header"),
        (99, "truncated in the header"),
        (starts[0] + 4, "feature 1"),
        (starts[0] + 20, "feature 1"),
        (starts[1] + 8, "feature 2"),
        (starts[2] - 1, "feature 2"),
        (starts[2], "feature 3"),
        (starts[2] + 30, "feature 3"),
        (bytes.len() - 1, "feature 3"),
    ];
    for (k, (cut, want)) in cuts.into_iter().enumerate() {
        let case = format!("cut{k}");
        let p = dir.path().join(format!("{case}.shp"));
        fs::write(&p, &bytes[..cut]).unwrap();
        fs::copy(good.with_extension("shx"), p.with_extension("shx")).unwrap();
        fs::copy(good.with_extension("dbf"), p.with_extension("dbf")).unwrap();
        let e = read_shapefile(&p).unwrap_err();
        assert!(
            matches!(e, GisError::Damaged { .. }),
            "cut at {cut} of {}: {e}",
            bytes.len()
        );
        assert_refused(dir.path(), &p, "shp", want, &case);
    }
    // The untouched file reads: the cuts are what fails.
    assert_eq!(read_traces(&good, &TraceOptions::new()).unwrap().len(), 3);
}

#[test]
fn dbf_with_fewer_records_names_the_feature_without_one() {
    let dir = tempfile::tempdir().unwrap();
    let p = three_traces(dir.path(), "short_dbf");
    // A consistent .dbf of two records (from two traces) beside a .shp of three.
    let two = dir.path().join("two.shp");
    gis::write_traces(
        &two,
        &[
            trace("a", &[(10.0, 10.0), (20.0, 20.0)]),
            trace("b", &[(40.0, 10.0), (50.0, 60.0)]),
        ],
        None,
    )
    .unwrap();
    fs::copy(two.with_extension("dbf"), p.with_extension("dbf")).unwrap();
    let e = read_traces(&p, &TraceOptions::new())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("short_dbf.shp, feature 3")
            && e.contains("short_dbf.dbf holds 2 records for the 3 shapes"),
        "{e}"
    );
    assert_refused(dir.path(), &p, "shp", "feature 3", "short_dbf");

    // A .dbf whose header says 3 records but whose last record is cut off.
    let p = three_traces(dir.path(), "cut_dbf");
    let dbf = fs::read(p.with_extension("dbf")).unwrap();
    let cut = dbf.len() - 5;
    fs::write(p.with_extension("dbf"), &dbf[..cut]).unwrap();
    let e = read_traces(&p, &TraceOptions::new())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("cut_dbf.dbf, feature 3") && e.contains("truncated"),
        "{e}"
    );
    assert_refused(dir.path(), &p, "dbf", "feature 3", "cut_dbf");
}

#[test]
fn null_shape_is_an_error_naming_the_feature_in_every_reader() {
    let dir = tempfile::tempdir().unwrap();
    let two = dir.path().join("two.shp");
    gis::write_traces(
        &two,
        &[
            trace("a", &[(10.0, 10.0), (20.0, 20.0)]),
            trace("b", &[(40.0, 10.0), (50.0, 60.0)]),
        ],
        None,
    )
    .unwrap();
    // Replace the second feature (feature 2 to a user) by a null shape (record content: shape type 0).
    let bytes = fs::read(&two).unwrap();
    let starts = record_starts(&bytes);
    let mut shp = bytes[..starts[1]].to_vec();
    shp.extend_from_slice(&2u32.to_be_bytes());
    shp.extend_from_slice(&2u32.to_be_bytes());
    shp.extend_from_slice(&0i32.to_le_bytes());
    let words = (shp.len() / 2) as u32;
    shp[24..28].copy_from_slice(&words.to_be_bytes());
    let p = dir.path().join("with_null.shp");
    fs::write(&p, &shp).unwrap();
    fs::copy(two.with_extension("shx"), p.with_extension("shx")).unwrap();
    fs::copy(two.with_extension("dbf"), p.with_extension("dbf")).unwrap();
    let e = read_shapefile(&p).unwrap_err().to_string();
    assert!(
        e.contains("with_null.shp, feature 2") && e.contains("null shape"),
        "{e}"
    );
    for (what, e) in [
        ("traces", read_traces(&p, &TraceOptions::new()).unwrap_err()),
        (
            "stations",
            read_stations_shp(&p, &StationOptions::new()).unwrap_err(),
        ),
    ] {
        let e = e.to_string();
        assert!(
            e.contains("feature 2") && e.contains("null shape"),
            "{what}: {e}"
        );
    }
    let out = dir.path().join("o.pl");
    let (ok, err) = run_cli(&["convert", p.to_str().unwrap(), out.to_str().unwrap()]);
    assert!(
        !ok && err.contains("feature 2") && err.contains("null shape"),
        "{err}"
    );
    assert!(!out.exists());
    // `info` still summarises it (a null shape counts as a feature with no parts).
    let s = gis::shapefile_summary(&p).unwrap();
    assert_eq!((s.features, s.parts, s.vertices), (2, 1, 2));
}

#[test]
fn polygon_ring_keeps_its_closing_vertex_in_the_library_and_in_convert() {
    let dir = tempfile::tempdir().unwrap();
    // One polygon (a square ring, closed: 5 vertices), written with the shapefile crate,
    // and a one-record table from the library writer.
    let p = dir.path().join("ring.shp");
    let ring = vec![
        shapefile::Point::new(0.0, 0.0),
        shapefile::Point::new(0.0, 10.0),
        shapefile::Point::new(10.0, 10.0),
        shapefile::Point::new(10.0, 0.0),
        shapefile::Point::new(0.0, 0.0),
    ];
    let poly = shapefile::Polygon::new(shapefile::PolygonRing::Outer(ring));
    {
        let (shp, shx) = (
            fs::File::create(&p).unwrap(),
            fs::File::create(p.with_extension("shx")).unwrap(),
        );
        let mut w = shapefile::ShapeWriter::with_shx(shp, shx);
        w.write_shape(&poly).unwrap();
        w.finalize().unwrap();
    }
    let one = dir.path().join("one.shp");
    gis::write_traces(&one, &[trace("sq", &[(0.0, 0.0), (1.0, 1.0)])], None).unwrap();
    fs::copy(one.with_extension("dbf"), p.with_extension("dbf")).unwrap();

    let t = read_traces(&p, &TraceOptions::new()).unwrap();
    assert_eq!(t.len(), 1);
    let c = &t[0].line.0;
    assert_eq!(c.len(), 5, "closing vertex kept: {c:?}");
    assert_eq!(c.first(), c.last());

    let out = dir.path().join("ring.pl");
    let (ok, err) = run_cli(&["convert", p.to_str().unwrap(), out.to_str().unwrap()]);
    assert!(ok, "{err}");
    let o = georibbon::gocad::read_path(&out).unwrap();
    assert_eq!(
        (o[0].part_count(), o[0].vertex_count(), o[0].segment_count()),
        (1, 5, 4),
        "the ring is a closed line of 5 vertices (last = first) and 4 segments"
    );
    assert_eq!(o[0].points()[0], o[0].points()[4]);
    let grade = o[0]
        .properties()
        .iter()
        .find(|p| p.name == "grade")
        .unwrap();
    assert_eq!(
        grade.values,
        vec![1.5; 5],
        "a feature's attribute on each vertex"
    );
}

#[test]
fn crlf_csv_errors_report_the_files_own_line_numbers() {
    let dir = tempfile::tempdir().unwrap();
    // The bad dip (120) is on line 4 of the file, whatever the line ending: a comment,
    // the header, one good row, the bad row.
    let rows = [
        "# survey 2024",
        "x,y,dip,dip_direction",
        "1,2,30,90",
        "3,4,120,90",
    ];
    for (eol, name) in [("\n", "lf"), ("\r\n", "crlf"), ("\r", "cr")] {
        let p = dir.path().join(format!("{name}.csv"));
        fs::write(&p, rows.join(eol) + eol).unwrap();
        let e = read_stations_csv(&p, &StationOptions::new())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("{name}.csv, line 4"))
                && e.contains("\"dip\"")
                && e.contains("120"),
            "{name}: {e}"
        );
        // Rows read fine carry their line too.
        let ok = rows[..3].join(eol) + eol;
        fs::write(&p, ok).unwrap();
        let s = read_stations_csv(&p, &StationOptions::new()).unwrap();
        assert_eq!(
            s[0].source.to_string(),
            format!("{}, line 3", p.display()),
            "{name}"
        );
    }
}

fn asc(dir: &Path, name: &str, ncols: usize, nrows: usize, values: bool) -> PathBuf {
    let mut s = format!("ncols {ncols}\nnrows {nrows}\nxllcorner 0\nyllcorner 0\ncellsize 1\n");
    if values {
        for _ in 0..nrows {
            s.push_str(&vec!["1"; ncols].join(" "));
            s.push('\n');
        }
    }
    let p = dir.join(name);
    fs::write(&p, s).unwrap();
    p
}

#[test]
fn dem_over_a_limit_is_refused_from_its_header_before_allocating() {
    let dir = tempfile::tempdir().unwrap();
    // A header claiming 4e12 cells and no values: refused by the default cell limit from
    // the header (reading values first would say "0 values", allocating would abort).
    let huge = asc(dir.path(), "huge.asc", 2_000_000, 2_000_000, false);
    let e = Dem::read_path(&huge).unwrap_err();
    let m = e.to_string();
    assert!(matches!(e, GisError::LimitExceeded { .. }), "{m}");
    assert!(m.contains("huge.asc") && m.contains("2000000"), "{m}");
    // A small header over custom limits: the limit error, not the missing values.
    let small = asc(dir.path(), "small.asc", 20, 20, false);
    for (limits, want) in [
        (DemLimits::default().with_max_cells(399), "limit of 399"),
        (DemLimits::default().with_max_dimension(19), "limit of 19"),
        (DemLimits::default().with_max_file_bytes(10), "limit of 10"),
    ] {
        let m = Dem::read_with_limits(&small, &limits)
            .unwrap_err()
            .to_string();
        assert!(
            m.contains("small.asc") && m.contains(want),
            "{limits:?}: {m}"
        );
    }
    // Exactly at the limits it reads.
    let full = asc(dir.path(), "full.asc", 20, 20, true);
    let limits = DemLimits::default()
        .with_max_cells(400)
        .with_max_dimension(20);
    assert_eq!(
        Dem::read_with_limits(&full, &limits).unwrap().data.len(),
        400
    );
    // GeoTIFF: the dimensions are checked before the image is decoded.
    let d = Dem::read_path(&full).unwrap();
    let tif = dir.path().join("full.tif");
    d.write_geotiff(&tif).unwrap();
    let m = Dem::read_with_limits(&tif, &DemLimits::default().with_max_cells(399))
        .unwrap_err()
        .to_string();
    assert!(m.contains("full.tif") && m.contains("20 x 20 cells"), "{m}");
    assert_eq!(Dem::read_with_limits(&tif, &limits).unwrap(), d);
    // The stream readers take the same limits and say the file is unknown.
    let m = Dem::read_asc(
        fs::File::open(&small).unwrap(),
        &DemLimits::default().with_max_cells(10),
    )
    .unwrap_err()
    .to_string();
    assert!(m.starts_with("(file unknown)"), "{m}");
}

#[test]
fn multipoint_south_of_the_equator_reads_as_points() {
    // A Multipoint record has no part count: its point count follows the bounding box,
    // whose last double (ymax < 0 here) must not be taken for a count.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("mp.shp");
    let pts = vec![
        shapefile::Point::new(115.5, -32.25),
        shapefile::Point::new(116.0, -31.5),
        shapefile::Point::new(117.25, -30.75),
    ];
    {
        let (shp, shx) = (
            fs::File::create(&p).unwrap(),
            fs::File::create(p.with_extension("shx")).unwrap(),
        );
        let mut w = shapefile::ShapeWriter::with_shx(shp, shx);
        w.write_shape(&shapefile::Multipoint::new(pts.clone()))
            .unwrap();
        w.finalize().unwrap();
    }
    let one = dir.path().join("one.shp");
    gis::write_traces(&one, &[trace("m", &[(0.0, 0.0), (1.0, 1.0)])], None).unwrap();
    fs::copy(one.with_extension("dbf"), p.with_extension("dbf")).unwrap();
    let t = read_shapefile(&p).unwrap();
    let want: Vec<gis::Vertex> = pts
        .iter()
        .map(|q| gis::Vertex {
            x: q.x,
            y: q.y,
            z: None,
        })
        .collect();
    assert_eq!(t.features[0].geometry, gis::Geometry::Points(want));
    let out = dir.path().join("mp.vs");
    let (ok, err) = run_cli(&["convert", p.to_str().unwrap(), out.to_str().unwrap()]);
    assert!(ok, "{err}");
    let o = georibbon::gocad::read_path(&out).unwrap();
    assert_eq!(o[0].vertex_count(), 3);
    assert_eq!(o[0].points()[2].y, -30.75);
}
