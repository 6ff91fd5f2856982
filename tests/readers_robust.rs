//! The readers on damaged input, on stable Rust (what CI runs; the cargo-fuzz targets in
//! fuzz/ explore further): seeded random mutations of valid files (truncation, flipped
//! bytes, inserted garbage, a 32-bit count overwritten, a chunk duplicated) fed to the
//! Shapefile, station CSV, points CSV, orientation text, ESRI ASCII grid and GeoTIFF
//! readers. Every input must give a value or an error, never a panic; every error
//! message must name its file, or say `(file unknown)` when read from memory; what is
//! accepted must hold its invariants (finite coordinates, dips in [0, 90], azimuths in
//! [0, 360)).

use std::io::Cursor;
use std::path::Path;

use georibbon::gis::{
    self, read_shapefile_from, read_stations_csv_from, AttrValue, Dem, DemLimits, GeoTransform,
    Station, StationOptions, Trace, TraceOptions,
};
use georibbon::orient::{parse_orientation, Notation};

/// SplitMix64: a small seeded generator, so every run mutates the same way.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// One to three random mutations of `v`.
fn mutate(rng: &mut Rng, v: &[u8]) -> Vec<u8> {
    let mut v = v.to_vec();
    for _ in 0..1 + rng.below(3) {
        match rng.below(6) {
            0 => {
                let cut = rng.below(v.len() + 1);
                v.truncate(cut);
            }
            1 => {
                for _ in 0..1 + rng.below(8) {
                    if !v.is_empty() {
                        let i = rng.below(v.len());
                        v[i] ^= 1 << rng.below(8);
                    }
                }
            }
            2 => {
                let at = rng.below(v.len() + 1);
                let junk: Vec<u8> = (0..1 + rng.below(16)).map(|_| rng.next() as u8).collect();
                v.splice(at..at, junk);
            }
            3 => {
                // A count or length overwritten: a huge, negative or zero 32-bit value.
                if v.len() >= 4 {
                    let i = rng.below(v.len() - 3);
                    let x = [u32::MAX, 0x7FFF_FFFF, 0x8000_0000, 0, 1 << 20][rng.below(5)];
                    let b = if rng.below(2) == 0 {
                        x.to_le_bytes()
                    } else {
                        x.to_be_bytes()
                    };
                    v[i..i + 4].copy_from_slice(&b);
                }
            }
            4 => {
                if !v.is_empty() {
                    let a = rng.below(v.len());
                    let b = (a + 1 + rng.below(64)).min(v.len());
                    let chunk = v[a..b].to_vec();
                    let at = rng.below(v.len() + 1);
                    v.splice(at..at, chunk);
                }
            }
            _ => {
                if !v.is_empty() {
                    let i = rng.below(v.len());
                    v[i] = b"0123456789.-,;/\r\n\t #NE\x00\xff"[rng.below(24)];
                }
            }
        }
    }
    v
}

/// Inputs per reader: 3000, or `GEORIBBON_ROBUST_ROUNDS` for a longer local run.
fn rounds() -> usize {
    std::env::var("GEORIBBON_ROBUST_ROUNDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3000)
}

fn assert_names(msg: &str, file: &str, input: &[u8]) {
    assert!(
        msg.contains(file),
        "error does not name {file}: {msg}\ninput: {:?}",
        String::from_utf8_lossy(input)
    );
}

fn check_station(s: &Station) {
    assert!(s.x.is_finite() && s.y.is_finite(), "{s:?}");
    assert!(s.z.is_none_or(f64::is_finite), "{s:?}");
    assert!((0.0..=90.0).contains(&s.dip_deg), "{s:?}");
    assert!((0.0..360.0).contains(&s.dip_direction_deg), "{s:?}");
}

fn check_traces(t: &[Trace]) {
    for t in t {
        assert!(t.line.0.len() >= 2, "{t:?}");
        assert!(t.line.0.iter().all(|c| c.x.is_finite() && c.y.is_finite()));
    }
}

/// Valid Shapefiles written by the library: Polyline, PolylineZ, Point, PointZ.
fn shapefiles(dir: &Path) -> Vec<(Vec<u8>, Vec<u8>)> {
    let tr = |id: &str, z: bool, pts: &[(f64, f64)]| Trace {
        id: id.into(),
        feature: 0,
        part: 0,
        attrs: vec![
            ("kind".into(), AttrValue::Text("fault".into())),
            ("dip".into(), AttrValue::Number(60.0)),
        ],
        line: geo::LineString::from(pts.to_vec()),
        z: z.then(|| (0..pts.len()).map(|i| 100.0 + i as f64).collect()),
    };
    let st = |id: &str, z: Option<f64>, dip: f64, dd: f64| Station {
        id: id.into(),
        x: 10.0 + dip,
        y: 20.0 + dd,
        z,
        dip_deg: dip,
        dip_direction_deg: dd,
        overturned: dip > 50.0,
        attrs: vec![("unit".into(), AttrValue::Text("Ksh".into()))],
        source: gis::SourceRef::feature(Path::new("mem"), 0),
    };
    let mut out = Vec::new();
    for (k, z) in [false, true].into_iter().enumerate() {
        let p = dir.join(format!("t{k}.shp"));
        gis::write_traces(
            &p,
            &[
                tr("a", z, &[(0.0, 0.0), (10.0, 5.0), (20.0, 5.0)]),
                tr("b", z, &[(1.0, 1.0), (2.0, 2.0)]),
            ],
            None,
        )
        .unwrap();
        out.push((
            std::fs::read(&p).unwrap(),
            std::fs::read(p.with_extension("dbf")).unwrap(),
        ));
        let p = dir.join(format!("s{k}.shp"));
        let zz = z.then_some(5.0);
        gis::write_stations_shp(
            &p,
            &[
                st("s1", zz, 30.0, 120.0),
                st("s2", zz, 60.0, 355.5),
                st("s3", zz, 0.0, 0.0),
            ],
            None,
        )
        .unwrap();
        out.push((
            std::fs::read(&p).unwrap(),
            std::fs::read(p.with_extension("dbf")).unwrap(),
        ));
    }
    // A Polygon (two rings) and a MultipointZ, written by the shapefile crate, each with
    // a one-record table.
    let one = dir.join("one.shp");
    gis::write_traces(&one, &[tr("r", false, &[(0.0, 0.0), (1.0, 1.0)])], None).unwrap();
    let dbf = std::fs::read(one.with_extension("dbf")).unwrap();
    let pt = shapefile::Point::new;
    let ring = |d: f64| {
        vec![
            pt(d, d),
            pt(d, 10.0 - d),
            pt(10.0 - d, 10.0 - d),
            pt(10.0 - d, d),
            pt(d, d),
        ]
    };
    let poly = shapefile::Polygon::with_rings(vec![
        shapefile::PolygonRing::Outer(ring(0.0)),
        shapefile::PolygonRing::Inner(ring(3.0).into_iter().rev().collect()),
    ]);
    let mpz = shapefile::MultipointZ::new(vec![
        shapefile::PointZ::new(115.5, -32.25, 10.0, 0.0),
        shapefile::PointZ::new(116.0, -31.5, 12.5, 0.0),
    ]);
    for name in ["poly.shp", "mpz.shp"] {
        let p = dir.join(name);
        let mut w = shapefile::ShapeWriter::with_shx(
            std::fs::File::create(&p).unwrap(),
            std::fs::File::create(p.with_extension("shx")).unwrap(),
        );
        if name == "poly.shp" {
            w.write_shape(&poly).unwrap();
        } else {
            w.write_shape(&mpz).unwrap();
        }
        w.finalize().unwrap();
        let shp = std::fs::read(&p).unwrap();
        read_shapefile_from(&shp[..], &dbf[..]).expect("seed reads");
        out.push((shp, dbf.clone()));
    }
    out
}

#[test]
fn shapefile_reader_survives_mutations() {
    let dir = tempfile::tempdir().unwrap();
    let seeds = shapefiles(dir.path());
    let mut rng = Rng(0x5348_5046);
    let (mut ok, mut err) = (0, 0);
    for round in 0..rounds() {
        let (shp, dbf) = &seeds[round % seeds.len()];
        let (shp, dbf) = match rng.below(3) {
            0 => (mutate(&mut rng, shp), dbf.clone()),
            1 => (shp.clone(), mutate(&mut rng, dbf)),
            _ => (mutate(&mut rng, shp), mutate(&mut rng, dbf)),
        };
        match read_shapefile_from(&shp[..], &dbf[..]) {
            Ok(t) => {
                ok += 1;
                let names: Vec<String> = t.fields.iter().map(|f| f.name.clone()).collect();
                assert!(t.features.iter().all(|f| f.attrs.len() <= names.len()));
                if let Ok(tr) = gis::traces_from_table(&t, &TraceOptions::new()) {
                    check_traces(&tr);
                }
                match gis::stations_from_table(&t, &StationOptions::new()) {
                    Ok(st) => st.iter().for_each(check_station),
                    Err(e) => assert_names(&e.to_string(), "(file unknown)", &shp),
                }
            }
            Err(e) => {
                err += 1;
                assert_names(&e.to_string(), "(file unknown)", &shp);
            }
        }
        // Every tenth input also from files: the error names the .shp or its .dbf.
        if round % 10 == 0 {
            let p = dir.path().join("m.shp");
            std::fs::write(&p, &shp).unwrap();
            std::fs::write(p.with_extension("dbf"), &dbf).unwrap();
            std::fs::write(p.with_extension("shx"), b"").unwrap();
            for e in [
                gis::read_traces(&p, &TraceOptions::new()).err(),
                gis::read_stations_shp(&p, &StationOptions::new()).err(),
                gis::shapefile_summary(&p).err(),
            ]
            .into_iter()
            .flatten()
            {
                let m = e.to_string();
                assert!(
                    m.contains(&p.display().to_string())
                        || m.contains(&p.with_extension("dbf").display().to_string()),
                    "{m}"
                );
            }
        }
    }
    // The mutations must exercise both outcomes.
    assert!(ok > 50 && err > 500, "ok {ok}, errors {err}");
}

const STATIONS_CSV: &str = "# stations\r\nid,x,y,z,dip,dip_direction,overturned,note\r\n\
s1,100.5,200,12,30,120,0,\"a, b\"\r\ns2,101,201.25,,60,355.5,1,c\r\ns3,102,202,13,0,0,no,\r\n";
const ORIENT_CSV: &str = "id;x;y;attitude\nA;1;2;120/45\nB;3;4;N30E/45SE OT\nC;5;6;045/30\n";
const POINTS_CSV: &str = "easting\tnorthing\televation\n1\t2\t3\n4.5\t5\t-6e2\n";

#[test]
fn csv_readers_survive_mutations() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = Rng(0x4353_5631);
    let orient_opts: Vec<StationOptions> = [Notation::DipDirectionDip, Notation::StrikeDip]
        .into_iter()
        .map(|n| StationOptions::new().with_orientation_field("attitude", n))
        .collect();
    let (mut ok, mut err) = (0, 0);
    for round in 0..rounds() {
        let seed = [STATIONS_CSV, ORIENT_CSV, POINTS_CSV][round % 3];
        let input = mutate(&mut rng, seed.as_bytes());
        let results: Vec<Result<Vec<Station>, gis::GisError>> = match round % 3 {
            0 => vec![read_stations_csv_from(&input[..], &StationOptions::new())],
            1 => orient_opts
                .iter()
                .map(|o| read_stations_csv_from(&input[..], o))
                .collect(),
            _ => {
                match gis::read_points_csv_from(&input[..]) {
                    Ok(p) => {
                        ok += 1;
                        assert!(p.iter().all(|p| p.is_finite()), "{p:?}");
                    }
                    Err(e) => {
                        err += 1;
                        assert_names(&e.to_string(), "(file unknown)", &input);
                    }
                }
                vec![]
            }
        };
        for r in results {
            match r {
                Ok(st) => {
                    ok += 1;
                    st.iter().for_each(check_station);
                    for s in &st {
                        assert!(s.source.to_string().starts_with("(file unknown), line "));
                    }
                }
                Err(e) => {
                    err += 1;
                    assert_names(&e.to_string(), "(file unknown)", &input);
                }
            }
        }
        if round % 10 == 0 {
            let p = dir.path().join("m.csv");
            std::fs::write(&p, &input).unwrap();
            let name = p.display().to_string();
            if let Err(e) = gis::read_stations_csv(&p, &StationOptions::new()) {
                assert_names(&e.to_string(), &name, &input);
            }
            if let Err(e) = gis::read_points_csv(&p) {
                assert_names(&e.to_string(), &name, &input);
            }
            if let Err(e) = gis::CsvTable::read_path(&p, &gis::CsvOptions::new()) {
                assert_names(&e.to_string(), &name, &input);
            }
        }
    }
    assert!(ok > 100 && err > 500, "ok {ok}, errors {err}");
}

#[test]
fn orientation_parser_survives_mutations() {
    let seeds = [
        "120/45",
        "45/120",
        "N30E/45SE",
        "S10W 80 NW OT",
        "030/60 overturned",
        "359.9,0",
        "N90W/90N",
        "270/5 o",
        "090°/12°",
    ];
    let notations = [
        Notation::DipDirectionDip,
        Notation::DipDipDirection,
        Notation::StrikeDip,
    ];
    let mut rng = Rng(0x4F52_4945);
    let mut ok = 0;
    for round in 0..rounds() {
        let input = mutate(&mut rng, seeds[round % seeds.len()].as_bytes());
        let text = String::from_utf8_lossy(&input);
        for n in notations {
            if let Ok(o) = parse_orientation(&text, n) {
                ok += 1;
                let (dip, dd) = (o.dip_deg(), o.dip_direction_deg());
                assert!((0.0..=90.0).contains(&dip), "{text:?} {n:?}: dip {dip}");
                assert!((0.0..360.0).contains(&dd), "{text:?} {n:?}: dd {dd}");
            }
        }
    }
    assert!(ok > 100, "{ok} accepted");
}

fn dem_seeds(dir: &Path) -> (Vec<u8>, Vec<u8>) {
    let t = GeoTransform {
        x0: 500_000.0,
        y0: 7_000_000.0,
        dx: 25.0,
        dy: -25.0,
    };
    let d = Dem::new(
        6,
        4,
        t,
        (0..24).map(|i| 300.0 + f64::from(i) * 0.5).collect(),
    )
    .unwrap()
    .with_nodata(Some(-9999.0))
    .with_epsg(Some(28350));
    let (a, g) = (dir.join("d.asc"), dir.join("d.tif"));
    d.write_asc(&a).unwrap();
    d.write_geotiff(&g).unwrap();
    (std::fs::read(a).unwrap(), std::fs::read(g).unwrap())
}

#[test]
fn dem_readers_survive_mutations() {
    let dir = tempfile::tempdir().unwrap();
    let (asc, tif) = dem_seeds(dir.path());
    // Small limits: a mutated header may claim a huge grid, which must be refused.
    let limits = DemLimits::default()
        .with_max_cells(10_000)
        .with_max_dimension(1_000);
    let mut rng = Rng(0x4445_4D31);
    let (mut ok, mut err) = (0, 0);
    for round in 0..rounds() {
        let tiff = round % 2 == 1;
        let input = mutate(&mut rng, if tiff { &tif } else { &asc });
        let r = if tiff {
            Dem::read_geotiff(Cursor::new(&input), &limits)
        } else {
            Dem::read_asc(&input[..], &limits)
        };
        match r {
            Ok(d) => {
                ok += 1;
                assert_eq!(d.data.len(), d.ncols * d.nrows);
                let e = d.extent();
                let _ = d.sample_bilinear((e.xmin + e.xmax) / 2.0, (e.ymin + e.ymax) / 2.0);
            }
            Err(e) => {
                err += 1;
                assert_names(&e.to_string(), "(file unknown)", &input);
            }
        }
        if round % 10 < 2 {
            let p = dir.path().join(if tiff { "m.tif" } else { "m.asc" });
            std::fs::write(&p, &input).unwrap();
            if let Err(e) = Dem::read_with_limits(&p, &limits) {
                assert_names(&e.to_string(), &p.display().to_string(), &input);
            }
        }
    }
    assert!(ok > 50 && err > 500, "ok {ok}, errors {err}");
}
