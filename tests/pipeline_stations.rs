//! Stations through the whole pipeline, on small maps the tests write: the overshoot
//! case of uneven stations (spherical vs c2 and its warning), orientations written as
//! text in a notation, horizontal stations, and neighbouring ribbons of one surface
//! whose polarities disagree.

use std::path::{Path, PathBuf};

use georibbon::gis::{self, AttrValue, Dem, GeoTransform, Trace};
use georibbon::orient::{Interpolation, Notation, Orientation};
use georibbon::pipeline::{self, Config, Model, NoProgress};

/// A flat DEM at 500 m: 1200 x 300 cells of 10 m, corner at (0, 0).
fn flat_dem(dir: &Path) -> PathBuf {
    let t = GeoTransform {
        x0: 0.0,
        y0: 3000.0,
        dx: 10.0,
        dy: -10.0,
    };
    let dem = Dem::new(1200, 300, t, vec![500.0; 1200 * 300]).expect("dem");
    let p = dir.join("dem.asc");
    dem.write_asc(&p).expect("write dem");
    p
}

fn trace(id: &str, feature: usize, pts: &[(f64, f64)], horizon: &str) -> Trace {
    Trace {
        id: id.into(),
        feature,
        part: 0,
        attrs: vec![
            ("id".into(), AttrValue::Text(id.into())),
            ("horizon".into(), AttrValue::Text(horizon.into())),
        ],
        line: geo::LineString::from(pts.to_vec()),
        z: None,
    }
}

fn write(dir: &Path, traces: &[Trace], stations_csv: &str) -> (PathBuf, PathBuf) {
    let t = dir.join("traces.shp");
    gis::write_traces(&t, traces, None).expect("write traces");
    let s = dir.join("stations.csv");
    std::fs::write(&s, stations_csv).expect("write stations");
    (t, s)
}

fn config(dir: &Path, traces: PathBuf, stations: PathBuf) -> Config {
    let mut cfg = Config::new(traces, flat_dem(dir), 200.0).with_stations(stations, 20.0);
    cfg.output.dir = dir.join("out");
    cfg
}

/// A straight 10 km trace along y = 1000 with stations at 0 m (30 towards 000), 300 m
/// (12 towards 060) and 10 km (30 towards 000): the case where a C2 spline of the
/// normal's components overshoots to a dip of 57 towards 151.
fn uneven(dir: &Path) -> Config {
    let (t, s) = write(
        dir,
        &[trace("T", 0, &[(500.0, 1000.0), (10_500.0, 1000.0)], "H")],
        "id,x,y,dip,dip_direction\nA,500,1000,30,0\nB,800,1000,12,60\nC,10500,1000,30,0\n",
    );
    config(dir, t, s)
}

fn dips(model: &Model) -> (f64, f64) {
    model.ribbons[0]
        .ribbon
        .orientations
        .iter()
        .fold((f64::MAX, f64::MIN), |(lo, hi), o| {
            (lo.min(o.dip_deg()), hi.max(o.dip_deg()))
        })
}

#[test]
fn uneven_stations_never_overshoot_and_c2_is_warned_about_with_the_place() {
    let dir = tempfile::tempdir().expect("tmp");
    let mut cfg = uneven(dir.path());
    let model = pipeline::build(&cfg, &mut NoProgress).expect("build");
    let (lo, hi) = dips(&model);
    assert!(lo >= 12.0 - 1e-9 && hi <= 30.0 + 1e-9, "dips {lo}..{hi}");
    assert!(model.ribbons[0]
        .ribbon
        .orientations
        .iter()
        .all(|o| !o.is_overturned()));
    assert!(
        !model.warnings.iter().any(|w| w.message.contains("departs")),
        "{:?}",
        model.warnings
    );
    // The control distance grows to half the 9.7 km gap between B and C.
    let cd = &model.ribbons[0].control_distance;
    let max = cd.iter().copied().fold(0.0, f64::max);
    assert!((max - 4850.0).abs() < 10.0, "max control distance {max}");

    cfg.orient.interpolation = Interpolation::C2;
    let model = pipeline::build(&cfg, &mut NoProgress).expect("build");
    let (_, hi) = dips(&model);
    assert!(hi > 50.0, "the c2 spline overshoots here: max dip {hi}");
    let w = model
        .warnings
        .iter()
        .find(|w| w.message.contains("departs"))
        .unwrap_or_else(|| panic!("no departure warning: {:?}", model.warnings));
    assert!(
        w.message.contains("\"T\"") && w.message.contains("300.0") && w.message.contains("10000.0"),
        "{w}"
    );
}

#[test]
fn orientations_written_as_text_in_a_notation() {
    let dir = tempfile::tempdir().expect("tmp");
    let tr = [trace("T", 0, &[(500.0, 1000.0), (1500.0, 1000.0)], "H")];
    for (notation, text, dip, dd) in [
        (Notation::DipDirectionDip, "120/45", 45.0, 120.0),
        (Notation::DipDipDirection, "45/120", 45.0, 120.0),
        (Notation::StrikeDip, "N30E/45SE", 45.0, 120.0),
        (Notation::StrikeDip, "030/45", 45.0, 120.0),
    ] {
        let (t, s) = write(
            dir.path(),
            &tr,
            &format!("id,x,y,attitude\nA,1000,1000,{text}\n"),
        );
        let mut cfg = config(dir.path(), t, s);
        cfg.stations.orientation_field = Some("attitude".into());
        cfg.stations.notation = notation;
        let model = pipeline::build(&cfg, &mut NoProgress).expect("build");
        let want = Orientation::from_dip_direction_deg(dip, dd).unwrap();
        let got = model.tied[0].orientation;
        assert!(
            got.angle_to_deg(&want) < 1e-9,
            "{notation:?} {text}: {got:?}"
        );
    }
    // A trailing OT marks it overturned; garbage is an error naming line, field, value.
    let (t, s) = write(dir.path(), &tr, "id,x,y,attitude\nA,1000,1000,120/45 OT\n");
    let mut cfg = config(dir.path(), t, s);
    cfg.stations.orientation_field = Some("attitude".into());
    let model = pipeline::build(&cfg, &mut NoProgress).expect("build");
    assert!(model.tied[0].orientation.is_overturned());
    let (t, s) = write(dir.path(), &tr, "id,x,y,attitude\nA,1000,1000,12O/45\n");
    let mut cfg = config(dir.path(), t, s);
    cfg.stations.orientation_field = Some("attitude".into());
    let e = pipeline::run_config(&cfg, &mut NoProgress)
        .expect_err("bad text")
        .to_string();
    for want in [
        "stations.csv",
        "line 2",
        "\"attitude\"",
        "12O/45",
        "dip-direction/dip",
    ] {
        assert!(e.contains(want), "missing {want:?} in: {e}");
    }
    assert!(!cfg.output.dir.exists());
}

#[test]
fn horizontal_station_extends_across_the_trace_and_is_reported() {
    let dir = tempfile::tempdir().expect("tmp");
    let (t, s) = write(
        dir.path(),
        &[trace("T", 0, &[(500.0, 1000.0), (1500.0, 1000.0)], "H")],
        "id,x,y,dip,dip_direction\nA,1000,1000,0,0\n",
    );
    let model = pipeline::build(&config(dir.path(), t, s), &mut NoProgress).expect("build");
    let r = &model.ribbons[0].ribbon;
    assert_eq!(r.horizontal_columns.len(), r.columns);
    for c in 0..r.columns {
        let (top, far) = (r.points[r.index(c, 0)], r.points[r.index(c, r.rows - 1)]);
        let d = far - top;
        // Across the east-running trace (north or south), horizontal, the full width.
        assert!(d.z.abs() < 1e-9 && d.x.abs() < 1e-9, "column {c}: {d}");
        assert!((d.y.abs() - 200.0).abs() < 1e-9, "column {c}: {d}");
    }
    assert!(
        model
            .warnings
            .iter()
            .any(|w| w.message.contains("horizontal")),
        "{:?}",
        model.warnings
    );
}

/// Three parallel north-running traces of one surface, 60 m apart, each with one
/// vertical station; the middle one written with the opposite dip direction, so its
/// way-up normal points the other way.
fn three_neighbours(dir: &Path, middle: &str) -> Config {
    let tr: Vec<Trace> = [("A", 1000.0), ("B", 1060.0), ("C", 1120.0)]
        .iter()
        .enumerate()
        .map(|(i, (id, x))| trace(id, i, &[(*x, 500.0), (*x, 1500.0)], "top_B"))
        .collect();
    let (t, s) = write(
        dir,
        &tr,
        &format!(
            "id,x,y,dip,dip_direction,overturned\nSA,1000,1000,90,90,0\nSB,1060,1000,{middle}\n\
             SC,1120,1000,90,90,0\n"
        ),
    );
    let mut cfg = config(dir, t, s);
    cfg.traces.horizon_field = Some("horizon".into());
    cfg
}

#[test]
fn neighbouring_ribbons_with_opposite_polarity_are_reported_and_aligned() {
    let dir = tempfile::tempdir().expect("tmp");
    let mut cfg = three_neighbours(dir.path(), "90,270,0");
    let model = pipeline::build(&cfg, &mut NoProgress).expect("build");
    let opposite: Vec<&pipeline::Warning> = model
        .warnings
        .iter()
        .filter(|w| w.message.contains("opposite way-up polarity"))
        .collect();
    assert_eq!(opposite.len(), 2, "A-B and B-C: {:?}", model.warnings);
    assert!(
        opposite
            .iter()
            .all(|w| w.message.contains("\"B\"") && w.message.contains("near (")),
        "{opposite:?}"
    );
    cfg.neighbours.align = true;
    let model = pipeline::build(&cfg, &mut NoProgress).expect("build");
    let flipped: Vec<&str> = model
        .ribbons
        .iter()
        .filter(|r| r.flipped)
        .map(|r| model.traces[r.trace].trace.id.as_str())
        .collect();
    assert_eq!(flipped, ["B"]);
    let nx: Vec<f64> = model
        .ribbons
        .iter()
        .map(|r| r.ribbon.orientations[0].normal().x)
        .collect();
    assert!(nx.iter().all(|&x| x > 0.99), "all face east now: {nx:?}");

    // The middle one marked overturned by the geologist: reported, never flipped.
    let dir = tempfile::tempdir().expect("tmp");
    let mut cfg = three_neighbours(dir.path(), "90,90,1");
    cfg.neighbours.align = true;
    let model = pipeline::build(&cfg, &mut NoProgress).expect("build");
    let b = model
        .ribbons
        .iter()
        .find(|r| model.traces[r.trace].trace.id == "B")
        .expect("B");
    assert!(b.locked && !b.flipped, "{:?}", model.warnings);
    assert!(b.ribbon.orientations[0].normal().x < -0.99);
    assert!(
        model.ribbons.iter().all(|r| !r.flipped),
        "{:?}",
        model.warnings
    );
}
