//! The `proj` cargo feature: `ProjTransform` (src/gis/crs_proj.rs) against reference
//! coordinates computed by pyproj (tests/data/crs/proj_reference.csv, written by
//! tests/data/crs/proj_reference.py; its header names the pyproj and PROJ versions).
//!
//! Tolerances: 1e-6 m for projected outputs, 1e-9 degree (about 0.1 mm) for geographic
//! outputs. The reference comes from pyproj's bundled PROJ (9.5.1 when written) while this
//! test runs the system PROJ (Debian 12: 9.1.1), with another `proj.db`. On these pairs
//! both choose the same operation and no grid is involved (the CSV's last column names
//! it): WGS 84 <-> GDA94, GDA2020 and NZGD2000 are null transformations, OSGB36 <-> WGS 84
//! is the 7-parameter Helmert "OSGB36 to WGS 84 (6)" (EPSG:1314, about 2 m accurate) since
//! neither installation has the OSTN15 grid; with that grid installed
//! (`uk_os_OSTN15_NTv2_OSGBtoETRS.tif`) PROJ would legitimately differ from this reference
//! by up to a few metres and the 27700 rows would fail, which is the point: they pin the
//! operation as well as the arithmetic.
#![cfg(feature = "proj")]

// The crate-internal module itself (its items are pub(crate), out of reach of an
// integration test otherwise); its unit tests run here too.
#[path = "../src/gis/crs_proj.rs"]
mod crs_proj;

mod common;

use crs_proj::ProjTransform;

/// CRSs whose coordinates are degrees (the rest are metres).
const GEOGRAPHIC: &[&str] = &["EPSG:4326", "EPSG:4283", "EPSG:4277"];
const TOL_M: f64 = 1e-6;
const TOL_DEG: f64 = 1e-9;

struct Row {
    from: String,
    to: String,
    x: f64,
    y: f64,
    x_out: f64,
    y_out: f64,
    line: usize,
}

fn reference() -> Vec<Row> {
    let path = common::root().join("tests/data/crs/proj_reference.csv");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.starts_with('#') || line.starts_with("from,") || line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), 7, "{}:{}: {line}", path.display(), i + 1);
        let num = |s: &str| -> f64 {
            s.parse()
                .unwrap_or_else(|e| panic!("{}:{}: {s:?}: {e}", path.display(), i + 1))
        };
        rows.push(Row {
            from: f[0].to_string(),
            to: f[1].to_string(),
            x: num(f[2]),
            y: num(f[3]),
            x_out: num(f[4]),
            y_out: num(f[5]),
            line: i + 1,
        });
    }
    rows
}

fn tolerance(crs: &str) -> f64 {
    if GEOGRAPHIC.contains(&crs) {
        TOL_DEG
    } else {
        TOL_M
    }
}

/// Every reference row, one point at a time and all points of a pair at once; the batch
/// must give exactly the single-point numbers.
#[test]
fn agrees_with_pyproj_on_every_reference_pair() {
    let rows = reference();
    let pairs = [
        ("EPSG:4326", "EPSG:28350"),
        ("EPSG:4283", "EPSG:28350"),
        ("EPSG:28350", "EPSG:28351"),
        ("EPSG:4326", "EPSG:32611"),
        ("EPSG:32611", "EPSG:4326"),
        ("EPSG:4326", "EPSG:3857"),
        ("EPSG:27700", "EPSG:4326"),
        ("EPSG:4326", "EPSG:27700"),
        ("EPSG:2193", "EPSG:4326"),
        ("EPSG:7850", "EPSG:4326"),
    ];
    for (from, to) in pairs {
        let group: Vec<&Row> = rows
            .iter()
            .filter(|r| r.from == from && r.to == to)
            .collect();
        assert!(
            group.len() >= 3,
            "{from} -> {to}: only {} reference rows",
            group.len()
        );
        let t = ProjTransform::new(from, to).unwrap_or_else(|e| panic!("{from} -> {to}: {e}"));
        let tol = tolerance(to);
        let mut max = 0.0f64;
        let mut single = Vec::new();
        for r in &group {
            let (u, v) = t.apply(r.x, r.y).unwrap_or_else(|e| {
                panic!("line {}: {from} -> {to} ({}, {}): {e}", r.line, r.x, r.y)
            });
            let d = (u - r.x_out).abs().max((v - r.y_out).abs());
            assert!(
                d <= tol,
                "line {}: {from} -> {to} ({}, {}) gave ({u}, {v}), pyproj ({}, {}): off by {d:e} > {tol:e}",
                r.line,
                r.x,
                r.y,
                r.x_out,
                r.y_out
            );
            max = max.max(d);
            single.push((u, v));
        }
        let mut batch: Vec<(f64, f64)> = group.iter().map(|r| (r.x, r.y)).collect();
        t.apply_many(&mut batch)
            .unwrap_or_else(|e| panic!("{from} -> {to} batch: {e}"));
        assert_eq!(
            batch, single,
            "{from} -> {to}: apply_many differs from apply"
        );
        eprintln!(
            "{from} -> {to}: {} points, max |diff| vs pyproj {max:.3e} (tolerance {tol:e})",
            group.len()
        );
    }
}

/// The ESRI `.prj` text ArcGIS writes for MGA zone 50 (no EPSG code in it) is the same CRS
/// as EPSG:28350: identical numbers as source and as target.
#[test]
fn esri_wkt_mga_zone_50_is_epsg_28350() {
    const ESRI: &str = r#"PROJCS["GDA_1994_MGA_Zone_50",GEOGCS["GCS_GDA_1994",DATUM["D_GDA_1994",SPHEROID["GRS_1980",6378137.0,298.257222101]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],PARAMETER["False_Easting",500000.0],PARAMETER["False_Northing",10000000.0],PARAMETER["Central_Meridian",117.0],PARAMETER["Scale_Factor",0.9996],PARAMETER["Latitude_Of_Origin",0.0],UNIT["Meter",1.0]]"#;
    let mga: Vec<(f64, f64)> = vec![
        (391000.0, 6466000.0),
        (780000.0, 7450000.0),
        (255991.13, 6811606.7),
    ];
    for target in ["EPSG:4283", "EPSG:4326", "EPSG:28351"] {
        let by_wkt = ProjTransform::new(ESRI, target)
            .unwrap_or_else(|e| panic!("ESRI WKT -> {target}: {e}"));
        let by_code = ProjTransform::new("EPSG:28350", target).unwrap();
        let tol = tolerance(target);
        for &(x, y) in &mga {
            let a = by_wkt.apply(x, y).unwrap();
            let b = by_code.apply(x, y).unwrap();
            let d = (a.0 - b.0).abs().max((a.1 - b.1).abs());
            assert!(
                d <= tol,
                "({x}, {y}) -> {target}: ESRI WKT {a:?}, EPSG:28350 {b:?}: off by {d:e}"
            );
        }
    }
    // As the target, from GDA94 longitude/latitude: the CSV's EPSG:4283 -> EPSG:28350 rows.
    let to_wkt = ProjTransform::new("EPSG:4283", ESRI).unwrap();
    for r in reference()
        .iter()
        .filter(|r| r.from == "EPSG:4283" && r.to == "EPSG:28350")
    {
        let (u, v) = to_wkt.apply(r.x, r.y).unwrap();
        let d = (u - r.x_out).abs().max((v - r.y_out).abs());
        assert!(
            d <= TOL_M,
            "line {}: ({}, {}) -> ESRI WKT ({u}, {v}), pyproj EPSG:28350 ({}, {})",
            r.line,
            r.x,
            r.y,
            r.x_out,
            r.y_out
        );
    }
}

/// OGC WKT2 whose axes are latitude first still takes (longitude, latitude).
#[test]
fn wkt2_latitude_first_crs_takes_lon_lat() {
    const GDA94_WKT2: &str = r#"GEOGCRS["GDA94",DATUM["Geocentric Datum of Australia 1994",ELLIPSOID["GRS 1980",6378137,298.257222101,LENGTHUNIT["metre",1]]],PRIMEM["Greenwich",0,ANGLEUNIT["degree",0.0174532925199433]],CS[ellipsoidal,2],AXIS["geodetic latitude (Lat)",north,ORDER[1],ANGLEUNIT["degree",0.0174532925199433]],AXIS["geodetic longitude (Lon)",east,ORDER[2],ANGLEUNIT["degree",0.0174532925199433]],ID["EPSG",4283]]"#;
    let t = ProjTransform::new(GDA94_WKT2, "EPSG:28350").unwrap();
    for r in reference()
        .iter()
        .filter(|r| r.from == "EPSG:4283" && r.to == "EPSG:28350")
    {
        let (u, v) = t.apply(r.x, r.y).unwrap();
        let d = (u - r.x_out).abs().max((v - r.y_out).abs());
        assert!(
            d <= TOL_M,
            "line {}: WKT2 GDA94 ({}, {}) -> ({u}, {v}), pyproj ({}, {})",
            r.line,
            r.x,
            r.y,
            r.x_out,
            r.y_out
        );
    }
}

/// The OSGB36 -> WGS 84 datum shift is applied: British National Grid to WGS 84 and to
/// OSGB36 longitude/latitude differ by the Helmert shift (of order 100 m across Great
/// Britain), not by zero. Forward then reverse closes to 1 mm, not better: EPSG:1314 is a
/// position-vector Helmert with the small-angle rotation matrix, and its reverse applies
/// the same formula with negated parameters, which is not its exact inverse (the
/// parameters themselves are only 2 m accurate).
#[test]
fn osgb36_datum_shift_is_applied() {
    let to_wgs = ProjTransform::new("EPSG:27700", "EPSG:4326").unwrap();
    let to_osgb = ProjTransform::new("EPSG:27700", "EPSG:4277").unwrap();
    let back = ProjTransform::new("EPSG:4326", "EPSG:27700").unwrap();
    for (e, n) in [
        (530000.0, 180000.0),
        (326000.0, 673000.0),
        (400000.0, 100000.0),
    ] {
        let w = to_wgs.apply(e, n).unwrap();
        let o = to_osgb.apply(e, n).unwrap();
        let lat = w.1.to_radians();
        let shift = (((w.0 - o.0) * lat.cos() * 111_320.0).powi(2)
            + ((w.1 - o.1) * 110_900.0).powi(2))
        .sqrt();
        assert!(
            (60.0..160.0).contains(&shift),
            "BNG ({e}, {n}): WGS 84 {w:?} vs OSGB36 {o:?}: shift {shift} m"
        );
        let (e2, n2) = back.apply(w.0, w.1).unwrap();
        let d = (e2 - e).abs().max((n2 - n).abs());
        assert!(
            d <= 1e-3,
            "BNG ({e}, {n}) -> WGS 84 {w:?} -> ({e2}, {n2}): round trip off by {d:e} m"
        );
        eprintln!("BNG ({e}, {n}): OSGB36 -> WGS 84 shift {shift:.2} m, round trip {d:.2e} m");
    }
}

/// The ESRI `.prj` files of the real data set (GCS_WGS_1984, no EPSG code) are EPSG:4326.
#[test]
fn realdata_esri_prj_is_wgs84() {
    let dir = common::realdata()
        .expect("../shared/realdata is missing")
        .join("map/gemgis_example01_local");
    for name in ["interfaces1_lines.prj", "orientations1.prj", "topo1.prj"] {
        let path = dir.join(name);
        let wkt =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let by_prj = ProjTransform::new(&wkt, "EPSG:32611")
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let by_code = ProjTransform::new("EPSG:4326", "EPSG:32611").unwrap();
        for (x, y) in [(-117.5, 34.0), (-115.2, 36.1)] {
            let (a, b) = (by_prj.apply(x, y).unwrap(), by_code.apply(x, y).unwrap());
            let d = (a.0 - b.0).abs().max((a.1 - b.1).abs());
            assert!(
                d <= TOL_M,
                "{}: ({x}, {y}) -> {a:?}, EPSG:4326 -> {b:?}",
                path.display()
            );
        }
    }
}

/// Bad definitions and impossible points are messages naming the CRSs, never panics.
#[test]
fn bad_definitions_are_messages_naming_them() {
    let cases = [
        (
            "EPSG:999999",
            "EPSG:4326",
            "the source CRS \"EPSG:999999\"",
            "no CRS with this code",
        ),
        (
            "EPSG:4326",
            "+proj=nonsense +ellps=GRS80",
            "the target CRS \"+proj=nonsense +ellps=GRS80\"",
            "not a valid PROJ string",
        ),
        (
            r#"PROJCS["Broken_Zone",GEOGCS["#,
            "EPSG:4326",
            "the source CRS \"Broken_Zone\" (WKT)",
            "not valid WKT",
        ),
        (
            "not a crs at all",
            "EPSG:28350",
            "the source CRS \"not a crs at all\"",
            "neither AUTHORITY:code",
        ),
        (
            "",
            "EPSG:28350",
            "the source CRS (empty definition)",
            "the definition is empty",
        ),
    ];
    for (from, to, named, why) in cases {
        let e = ProjTransform::new(from, to).expect_err(&format!("{from:?} -> {to:?} accepted"));
        assert!(
            e.contains(named),
            "{from:?} -> {to:?}: message does not name {named}: {e}"
        );
        assert!(
            e.contains(why),
            "{from:?} -> {to:?}: message does not say {why:?}: {e}"
        );
        let other = if named.contains("source") { to } else { from };
        assert!(
            e.contains(&format!("\"{other}\"")),
            "{from:?} -> {to:?}: message does not name {other}: {e}"
        );
        eprintln!("{e}");
    }
    // A point PROJ cannot transform: latitude 95.
    let t = ProjTransform::new("EPSG:4326", "EPSG:3857").unwrap();
    let e = t.apply(0.0, 95.0).expect_err("latitude 95 accepted");
    assert!(
        e.contains("(0, 95)") && e.contains("EPSG:4326") && e.contains("EPSG:3857"),
        "{e}"
    );
    let mut pts = vec![(0.0, 0.0), (10.0, 10.0), (0.0, 95.0)];
    let e = t
        .apply_many(&mut pts)
        .expect_err("latitude 95 accepted in a batch");
    assert!(e.starts_with("point 2:"), "{e}");
    assert_eq!(pts[1], (10.0, 10.0), "slice changed on error");
    eprintln!("{e}");
}
