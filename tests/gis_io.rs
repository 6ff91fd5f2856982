//! Shapefile and CSV readers and writers: round trips, field detection, and the error
//! messages for bad input (dip 120, NaN, missing .dbf/.shx, degenerate traces).

use std::fs;
use std::path::Path;

use georibbon::gis::{
    read_stations_csv, read_stations_shp, read_traces, write_stations_csv, write_stations_shp,
    write_traces, AttrValue, Dem, GeoTransform, GisError, Location, SourceRef, Station,
    StationOptions, Trace, TraceOptions,
};

const PRJ: &str = r#"PROJCS["WGS 84 / UTM zone 11N",GEOGCS["WGS 84",AUTHORITY["EPSG","4326"]],UNIT["metre",1],AUTHORITY["EPSG","32611"]]"#;

fn write(p: &Path, s: &str) {
    fs::write(p, s).unwrap();
}

fn station(i: usize, dip: f64, dd: f64, ovt: bool, z: Option<f64>) -> Station {
    Station {
        id: format!("S{i}"),
        x: 500000.25 + i as f64 * 10.5,
        y: 4100000.5 - i as f64 * 3.25,
        z,
        dip_deg: dip,
        dip_direction_deg: dd,
        overturned: ovt,
        attrs: vec![
            ("unit".into(), AttrValue::Text(format!("u{i}"))),
            ("qual".into(), AttrValue::Number(i as f64 * 0.5)),
        ],
        source: SourceRef {
            path: "mem".into(),
            location: Location::Index(i),
        },
    }
}

fn same_station(a: &Station, b: &Station) {
    assert_eq!(
        (
            &a.id,
            a.x,
            a.y,
            a.z,
            a.dip_deg,
            a.dip_direction_deg,
            a.overturned
        ),
        (
            &b.id,
            b.x,
            b.y,
            b.z,
            b.dip_deg,
            b.dip_direction_deg,
            b.overturned
        ),
        "written {a:?}\nread back {b:?}"
    );
}

#[test]
fn stations_csv_and_shp_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    for z in [None, Some(1234.5)] {
        let st: Vec<Station> = (0..6)
            .map(|i| station(i, 10.0 + i as f64 * 12.5, i as f64 * 59.75, i % 3 == 0, z))
            .collect();
        let c = dir.path().join("s.csv");
        write_stations_csv(&c, &st, Some(PRJ)).unwrap();
        let back = read_stations_csv(&c, &StationOptions::new()).unwrap();
        assert_eq!(back.len(), st.len());
        for (a, b) in st.iter().zip(&back) {
            same_station(a, b);
            assert_eq!(
                b.attrs
                    .iter()
                    .find(|(n, _)| n == "unit")
                    .map(|(_, v)| v.to_string()),
                Some(a.attrs[0].1.to_string())
            );
        }
        assert_eq!(
            back[2].source,
            SourceRef::line(&c, 4),
            "header is line 1, station 2 is line 4"
        );
        assert_eq!(fs::read_to_string(c.with_extension("prj")).unwrap(), PRJ);

        let s = dir.path().join("s.shp");
        write_stations_shp(&s, &st, Some(PRJ)).unwrap();
        let back = read_stations_shp(&s, &StationOptions::new()).unwrap();
        for (a, b) in st.iter().zip(&back) {
            same_station(a, b);
            assert_eq!(
                b.attrs[4],
                ("unit".to_string(), a.attrs[0].1.clone()),
                "{:?}",
                b.attrs
            );
            assert_eq!(
                b.attrs[5],
                ("qual".to_string(), a.attrs[1].1.clone()),
                "{:?}",
                b.attrs
            );
        }
        assert_eq!(
            georibbon::gis::Crs::beside(&s).unwrap().unwrap().epsg,
            Some(32611)
        );
    }
}

#[test]
fn traces_round_trip_2d_and_z() {
    let dir = tempfile::tempdir().unwrap();
    let mk = |i: usize, z: bool| {
        let pts: Vec<(f64, f64)> = (0..5 + i)
            .map(|k| {
                (
                    1000.0 + k as f64 * 7.25,
                    2000.0 + (k * k) as f64 * 0.5 - i as f64,
                )
            })
            .collect();
        Trace {
            id: format!("T{i}"),
            feature: i,
            part: 0,
            attrs: vec![
                ("id".into(), AttrValue::Text(format!("T{i}"))),
                (
                    "kind".into(),
                    if i == 1 {
                        AttrValue::Null
                    } else {
                        AttrValue::Text("contact".into())
                    },
                ),
                ("age".into(), AttrValue::Number(i as f64 + 0.125)),
                ("fault".into(), AttrValue::Bool(i == 2)),
            ],
            z: z.then(|| pts.iter().map(|p| p.0 * 0.01).collect()),
            line: geo::LineString::from(pts),
        }
    };
    for z in [false, true] {
        let tr: Vec<Trace> = (0..3).map(|i| mk(i, z)).collect();
        let p = dir.path().join(format!("t{z}.shp"));
        write_traces(&p, &tr, Some(PRJ)).unwrap();
        let back = read_traces(&p, &TraceOptions::new()).unwrap();
        assert_eq!(back, tr, "z = {z}");
    }
    // Without an id attribute the writer adds one, and reading picks it up.
    let mut t = mk(0, false);
    t.attrs.clear();
    t.id = "lonely".into();
    let p = dir.path().join("n.shp");
    write_traces(&p, &[t], None).unwrap();
    let back = read_traces(&p, &TraceOptions::new()).unwrap();
    assert_eq!((back[0].id.as_str(), back[0].attrs.len()), ("lonely", 1));
    assert!(!p.with_extension("prj").exists());
}

#[test]
fn csv_detection_strike_overturned_semicolons_crlf() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("a.csv");
    write(
        &p,
        "# field book 3\r\nName;Easting;Northing;DIP;Strike;Overturned\r\nA;1;2;45;0;O\r\nB;3;4;10;300;n\r\nC;5;6;0;270;\r\nD;7;8;90;359;yes\r\n",
    );
    let s = read_stations_csv(&p, &StationOptions::new()).unwrap();
    let got: Vec<(&str, f64, f64, f64, bool)> = s
        .iter()
        .map(|s| {
            (
                s.id.as_str(),
                s.x,
                s.dip_deg,
                s.dip_direction_deg,
                s.overturned,
            )
        })
        .collect();
    assert_eq!(
        got,
        [
            ("A", 1.0, 45.0, 90.0, true),
            ("B", 3.0, 10.0, 30.0, false),
            ("C", 5.0, 0.0, 0.0, false),
            ("D", 7.0, 90.0, 89.0, true)
        ]
    );
    // Azimuth 360 is read as 0; a dip direction column wins over a strike column.
    write(&p, "x,y,dip,strike,dipdir\n0,0,30,10,360\n");
    assert_eq!(
        read_stations_csv(&p, &StationOptions::new()).unwrap()[0].dip_direction_deg,
        0.0
    );
}

fn csv_err(body: &str, opts: &StationOptions) -> (GisError, String) {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad_stations.csv");
    write(&p, body);
    let e = read_stations_csv(&p, opts).unwrap_err();
    let m = e.to_string();
    (e, m)
}

#[test]
fn csv_dip_120_names_file_line_field_value() {
    let (e, m) = csv_err(
        "id,x,y,dip,azimuth\nS1,0,0,30,90\nS2,1,1,120,90\n",
        &StationOptions::new(),
    );
    assert!(
        m.contains("bad_stations.csv")
            && m.contains("line 3")
            && m.contains("S2")
            && m.contains("\"dip\"")
            && m.contains("120")
            && m.contains("[0, 90]"),
        "{m}"
    );
    assert!(matches!(e, GisError::InvalidValue { .. }));
}

#[test]
fn csv_bad_values_are_errors_with_context() {
    for (body, field, value) in [
        ("id,x,y,dip,azimuth\nS1,0,NaN,30,90\n", "\"y\"", "NaN"),
        ("id,x,y,dip,azimuth\nS1,0,0,,90\n", "\"dip\"", "is empty"),
        ("id,x,y,dip,azimuth\nS1,0,0,steep,90\n", "\"dip\"", "steep"),
        ("id,x,y,dip,azimuth\nS1,0,0,30,inf\n", "\"azimuth\"", "inf"),
        // Azimuths in [-360, 720) are wrapped (issue 10); 720 and beyond are refused.
        ("id,x,y,dip,azimuth\nS1,0,0,30,720\n", "\"azimuth\"", "720"),
        (
            "id,x,y,dip,azimuth\nS1,0,0,30,-361\n",
            "\"azimuth\"",
            "-361",
        ),
        ("id,x,y,dip,azimuth\nS1,0,0,-1,10\n", "\"dip\"", "-1"),
        (
            "id,x,y,dip,azimuth,ovt\nS1,0,0,30,10,maybe\n",
            "\"ovt\"",
            "maybe",
        ),
    ] {
        let (_, m) = csv_err(body, &StationOptions::new());
        assert!(
            m.contains("line 2") && m.contains("S1") && m.contains(field) && m.contains(value),
            "{body:?} -> {m}"
        );
    }
    let (e, m) = csv_err("id,x,y,azimuth\nS1,0,0,90\n", &StationOptions::new());
    assert!(
        matches!(e, GisError::NoField { role: "dip", .. }) && m.contains("dip_angle"),
        "{m}"
    );
    let (_, m) = csv_err("id,x,y,dip\nS1,0,0,9\n", &StationOptions::new());
    assert!(m.contains("dip direction or strike"), "{m}");
    let (_, m) = csv_err("id,x,y,dip,azimuth\nS1,0,0,9\n", &StationOptions::new());
    assert!(m.contains("line 2"), "ragged row: {m}");
}

#[test]
fn shapefile_dip_120_names_feature() {
    let dir = tempfile::tempdir().unwrap();
    let mut st: Vec<Station> = (0..3)
        .map(|i| station(i, 30.0, 90.0, false, None))
        .collect();
    st[2].dip_deg = 120.0; // the writer does not validate angles
    let p = dir.path().join("st.shp");
    write_stations_shp(&p, &st, None).unwrap();
    let m = read_stations_shp(&p, &StationOptions::new())
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("st.shp")
            && m.contains("feature 3")
            && m.contains("S2")
            && m.contains("\"dip\"")
            && m.contains("120"),
        "{m}"
    );
}

#[test]
fn shapefile_missing_dbf_or_shx_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let t = Trace {
        id: "a".into(),
        feature: 0,
        part: 0,
        attrs: vec![],
        line: geo::LineString::from(vec![(0.0, 0.0), (1.0, 1.0)]),
        z: None,
    };
    for ext in ["dbf", "shx"] {
        let p = dir.path().join(format!("no_{ext}.shp"));
        write_traces(&p, std::slice::from_ref(&t), None).unwrap();
        fs::remove_file(p.with_extension(ext)).unwrap();
        let e = read_traces(&p, &TraceOptions::new()).unwrap_err();
        let m = e.to_string();
        assert!(matches!(e, GisError::MissingFile { .. }), "{m}");
        assert!(
            m.contains(&format!("no_{ext}.{ext}")) && m.contains("missing"),
            "{m}"
        );
        let e = read_stations_shp(&p, &StationOptions::new())
            .unwrap_err()
            .to_string();
        assert!(e.contains(&format!("no_{ext}.{ext}")), "{e}");
    }
    let m = read_traces(&dir.path().join("absent.shp"), &TraceOptions::new())
        .unwrap_err()
        .to_string();
    assert!(m.contains("absent.shp"), "{m}");
}

#[test]
fn degenerate_trace_names_feature_and_part() {
    let dir = tempfile::tempdir().unwrap();
    let line = |pts: Vec<(f64, f64)>, i: usize| Trace {
        id: format!("t{i}"),
        feature: i,
        part: 0,
        attrs: vec![],
        line: geo::LineString::from(pts),
        z: None,
    };
    let p = dir.path().join("deg.shp");
    write_traces(
        &p,
        &[
            line(vec![(0.0, 0.0), (1.0, 0.0)], 0),
            line(vec![(5.0, 5.0), (5.0, 5.0), (5.0, 5.0)], 1),
        ],
        None,
    )
    .unwrap();
    let e = read_traces(&p, &TraceOptions::new()).unwrap_err();
    let m = e.to_string();
    assert!(
        matches!(
            e,
            GisError::BadGeometry {
                feature: 1,
                part: Some(0),
                ..
            }
        ),
        "{m}"
    );
    assert!(
        m.contains("deg.shp")
            && m.contains("feature 2")
            && m.contains("part 1")
            && m.contains("2 distinct"),
        "{m}"
    );
}

#[test]
fn dem_write_read_exact_and_nodata() {
    let dir = tempfile::tempdir().unwrap();
    let t = GeoTransform {
        x0: 500000.0,
        y0: 4100000.0,
        dx: 2.5,
        dy: -2.5,
    };
    let data: Vec<f64> = (0..12 * 7)
        .map(|i| 1000.0 + (i as f64 * 0.37).sin() * 123.456789012345)
        .collect();
    let mut d = Dem::new(12, 7, t, data)
        .unwrap()
        .with_nodata(Some(-9999.0))
        .with_crs_wkt(Some(PRJ.to_string()));
    d.data.set(5, -9999.0);
    assert_eq!(d.epsg, Some(32611));
    for name in ["d.asc", "d.tif"] {
        let p = dir.path().join(name);
        if name.ends_with("asc") {
            d.write_asc(&p).unwrap()
        } else {
            d.write_geotiff(&p).unwrap()
        }
        let back = Dem::read_path(&p).unwrap();
        assert_eq!(back, d, "{name}");
        assert_eq!(back.nodata_count(), 1);
    }
    // Non-square cells use dx/dy in the ASCII header.
    let d2 = Dem::new(
        3,
        2,
        GeoTransform {
            x0: 0.0,
            y0: 10.0,
            dx: 2.0,
            dy: -0.5,
        },
        vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
    )
    .unwrap();
    let p = dir.path().join("r.asc");
    d2.write_asc(&p).unwrap();
    assert!(fs::read_to_string(&p).unwrap().contains("dy "));
    assert_eq!(Dem::read_path(&p).unwrap(), d2);
    let e = Dem::read_path(&dir.path().join("x.png"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("x.png") && e.contains(".asc"), "{e}");
}

#[test]
fn ascii_grid_variants_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("c.asc");
    // xllcenter/yllcenter, CRLF, ragged spacing.
    write(&p, "NCOLS 3\r\nNROWS 2\r\nXLLCENTER 10\r\nYLLCENTER 20\r\nCELLSIZE 2\r\n   1   2 3\r\n4 5    6\r\n");
    let d = Dem::read_path(&p).unwrap();
    assert_eq!(
        d.transform,
        GeoTransform {
            x0: 9.0,
            y0: 23.0,
            dx: 2.0,
            dy: -2.0
        }
    );
    assert_eq!(d.sample_bilinear(10.0, 22.0), Ok(1.0), "top-left centre");
    assert_eq!(
        d.sample_bilinear(14.0, 20.0),
        Ok(6.0),
        "bottom-right centre"
    );
    for (body, want) in [
        (
            "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n",
            "3 values",
        ),
        (
            "ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n",
            "line 6",
        ),
        (
            "ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 x\n",
            "\"x\"",
        ),
        (
            "ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\n1 2\n",
            "cellsize",
        ),
        (
            "ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\nfoo 3\n1 2\n",
            "foo",
        ),
    ] {
        write(&p, body);
        let m = Dem::read_path(&p).unwrap_err().to_string();
        assert!(m.contains("c.asc") && m.contains(want), "{body:?} -> {m}");
    }
}

#[test]
fn points_csv_reads_xyz_and_names_bad_cells() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("line.csv");
    std::fs::write(
        &p,
        "# a depth line\nEasting;Northing;Elevation\n1;2;3\n4.5;5;-6\n",
    )
    .unwrap();
    let pts = georibbon::gis::read_points_csv(&p).unwrap();
    assert_eq!(
        pts,
        vec![
            glam::DVec3::new(1.0, 2.0, 3.0),
            glam::DVec3::new(4.5, 5.0, -6.0)
        ]
    );
    std::fs::write(&p, "x,y,z\n1,2,3\n4,five,6\n").unwrap();
    let e = georibbon::gis::read_points_csv(&p).unwrap_err().to_string();
    assert!(
        e.contains("line.csv") && e.contains("line 3") && e.contains("\"y\"") && e.contains("five"),
        "{e}"
    );
    std::fs::write(&p, "x,y\n1,2\n").unwrap();
    let e = georibbon::gis::read_points_csv(&p).unwrap_err().to_string();
    assert!(e.contains("z") && e.contains("x, y"), "{e}");
}
