//! The `gdal` feature: traces and stations read through OGR from a GeoPackage and a
//! GeoJSON file the tests write, and DEMs read through GDAL, compared with the native
//! Shapefile and GeoTIFF readers on the same data (exact equality), and the whole
//! pipeline run on both paths (identical ribbons). Also the layer choice and the errors
//! of OGR sources (missing layer, wrong geometry, null geometry, empty layer, bad field).

#![cfg(feature = "gdal")]

mod common;

use std::path::{Path, PathBuf};

use gdal::raster::RasterCreationOptions;
use gdal::spatial_ref::SpatialRef;
use gdal::vector::{
    Feature, Geometry, LayerAccess, LayerOptions, OGRFieldType, OGRwkbGeometryType,
};
use gdal::{Dataset, DriverManager};
use georibbon::gis::{
    self, AttrValue, Dem, GeoTransform, Station, StationOptions, Trace, TraceOptions,
};
use georibbon::pipeline::{self, Config, NoProgress};

const EPSG: u32 = 28350;
const X0: f64 = 390_000.0;
const Y0: f64 = 6_460_000.0;

fn wkt() -> String {
    SpatialRef::from_epsg(EPSG)
        .and_then(|s| s.to_wkt())
        .expect("EPSG:28350 from GDAL's proj.db")
}

/// A 120 x 90 DEM of 10 m cells: z = 300 + 0.05 (x - X0) - 0.03 (y - Y0) + 20 sin,
/// with a 5 x 4 block of -9999 nodata in the south-east corner (away from the traces).
fn dem() -> Dem {
    let t = GeoTransform {
        x0: X0,
        y0: Y0 + 900.0,
        dx: 10.0,
        dy: -10.0,
    };
    let (nc, nr) = (120, 90);
    let mut data = Vec::with_capacity(nc * nr);
    for r in 0..nr {
        for c in 0..nc {
            let (x, y) = t.cell_centre(r, c);
            let z = if r >= nr - 4 && c >= nc - 5 {
                -9999.0
            } else {
                300.0 + 0.05 * (x - X0) - 0.03 * (y - Y0) + 20.0 * ((x - X0) / 170.0).sin()
            };
            data.push(z);
        }
    }
    Dem::new(nc, nr, t, data)
        .expect("dem")
        .with_nodata(Some(-9999.0))
        .with_epsg(Some(EPSG))
        .with_crs_wkt(Some(wkt()))
}

fn text(s: &str) -> AttrValue {
    AttrValue::Text(s.into())
}

/// Three fault/contact traces with id, horizon, dip and dip direction attributes
/// (coordinates multiples of 0.25 m: exact in every format).
fn traces() -> Vec<Trace> {
    let mk = |i: usize, id: &str, h: &str, dip: f64, dd: f64, pts: &[(f64, f64)]| Trace {
        id: id.into(),
        feature: i,
        part: 0,
        attrs: vec![
            ("id".into(), text(id)),
            ("horizon".into(), text(h)),
            ("dip".into(), AttrValue::Number(dip)),
            ("dip_dir".into(), AttrValue::Number(dd)),
        ],
        line: geo::LineString::from(
            pts.iter()
                .map(|&(x, y)| (X0 + x, Y0 + y))
                .collect::<Vec<_>>(),
        ),
        z: None,
    };
    vec![
        mk(
            0,
            "F1",
            "fault",
            70.0,
            135.5,
            &[(100.25, 100.0), (400.5, 350.75), (700.0, 600.0)],
        ),
        mk(
            1,
            "C1",
            "top_a",
            35.0,
            200.0,
            &[
                (150.0, 700.0),
                (500.25, 720.5),
                (900.0, 650.0),
                (1050.75, 800.0),
            ],
        ),
        mk(
            2,
            "C2",
            "top_a",
            40.5,
            210.25,
            &[(200.0, 450.0), (600.0, 480.0), (980.5, 420.25)],
        ),
    ]
}

fn stations() -> Vec<Station> {
    let mk = |i: usize, id: &str, x: f64, y: f64, dip: f64, dd: f64, ot: bool| Station {
        id: id.into(),
        x: X0 + x,
        y: Y0 + y,
        z: None,
        dip_deg: dip,
        dip_direction_deg: dd,
        overturned: ot,
        attrs: vec![("unit".into(), text("Ka"))],
        source: georibbon::gis::SourceRef::feature(Path::new("mem"), i),
    };
    vec![
        mk(0, "S1", 410.0, 360.0, 72.0, 130.0, false),
        mk(1, "S2", 520.0, 730.0, 33.5, 195.0, false),
        mk(2, "S3", 620.0, 470.0, 41.0, 215.0, true),
        mk(3, "S4", 5.0, 5.0, 10.0, 10.0, false),
    ]
}

/// A field value to write.
enum V<'a> {
    S(&'a str),
    F(f64),
    I(i32),
}

type Field<'a> = (&'a str, OGRFieldType::Type);

/// Write one layer into `ds`: each feature is an optional geometry and its values in
/// field order.
fn add_layer(
    ds: &mut Dataset,
    name: &str,
    ty: OGRwkbGeometryType::Type,
    fields: &[Field],
    feats: Vec<(Option<Geometry>, Vec<V>)>,
) {
    let srs = SpatialRef::from_epsg(EPSG).expect("srs");
    let layer = ds
        .create_layer(LayerOptions {
            name,
            srs: Some(&srs),
            ty,
            options: None,
        })
        .expect("create layer");
    layer.create_defn_fields(fields).expect("fields");
    for (g, vals) in feats {
        let mut f = Feature::new(layer.defn()).expect("feature");
        if let Some(g) = g {
            f.set_geometry(g).expect("geometry");
        }
        for (i, v) in vals.iter().enumerate() {
            match v {
                V::S(s) => f.set_field_string(i, s),
                V::F(x) => f.set_field_double(i, *x),
                V::I(n) => f.set_field_integer(i, *n),
            }
            .expect("set field");
        }
        f.create(&layer).expect("write feature");
    }
}

fn line(pts: &[geo::Coord<f64>]) -> Geometry {
    let mut g = Geometry::empty(OGRwkbGeometryType::wkbLineString).expect("line");
    for c in pts {
        g.add_point_2d((c.x, c.y));
    }
    g
}

fn point(x: f64, y: f64) -> Geometry {
    let mut g = Geometry::empty(OGRwkbGeometryType::wkbPoint).expect("point");
    g.add_point_2d((x, y));
    g
}

const TRACE_FIELDS: &[Field] = &[
    ("id", OGRFieldType::OFTString),
    ("horizon", OGRFieldType::OFTString),
    ("dip", OGRFieldType::OFTReal),
    ("dip_dir", OGRFieldType::OFTReal),
];

fn trace_feats(ts: &[Trace]) -> Vec<(Option<Geometry>, Vec<V<'_>>)> {
    ts.iter()
        .map(|t| {
            let a = |i: usize| &t.attrs[i].1;
            let (AttrValue::Text(h), AttrValue::Number(dip), AttrValue::Number(dd)) =
                (a(1), a(2), a(3))
            else {
                panic!("fixture attrs {:?}", t.attrs)
            };
            (
                Some(line(&t.line.0)),
                vec![V::S(&t.id), V::S(h), V::F(*dip), V::F(*dd)],
            )
        })
        .collect()
}

/// The data set both paths read: `traces.shp` (+ `.prj`), `stations.shp`, `dem.tif`
/// (+ `.prj`), and `map.gpkg` with layers `faults` (the traces), `stations`, `empty`
/// and `bad`; `dem.vrt` (a VRT of `dem.tif`, so read through GDAL).
struct Data {
    dir: tempfile::TempDir,
}

impl Data {
    fn new() -> Data {
        let dir = tempfile::tempdir().expect("tmp");
        let d = dir.path();
        let w = wkt();
        gis::write_traces(&d.join("traces.shp"), &traces(), Some(&w)).expect("traces.shp");
        gis::write_stations_shp(&d.join("stations.shp"), &stations(), Some(&w))
            .expect("stations.shp");
        dem().write_geotiff(&d.join("dem.tif")).expect("dem.tif");
        let src = Dataset::open(d.join("dem.tif")).expect("open tif");
        let vrt = DriverManager::get_driver_by_name("VRT").expect("VRT driver");
        src.create_copy(&vrt, d.join("dem.vrt"), &RasterCreationOptions::new())
            .expect("dem.vrt");

        let gpkg = DriverManager::get_driver_by_name("GPKG").expect("GPKG driver");
        let mut ds = gpkg.create_vector_only(d.join("map.gpkg")).expect("gpkg");
        let ts = traces();
        add_layer(
            &mut ds,
            "faults",
            OGRwkbGeometryType::wkbLineString,
            TRACE_FIELDS,
            trace_feats(&ts),
        );
        let st = stations();
        add_layer(
            &mut ds,
            "stations",
            OGRwkbGeometryType::wkbPoint,
            &[
                ("id", OGRFieldType::OFTString),
                ("dip", OGRFieldType::OFTReal),
                ("dip_dir", OGRFieldType::OFTReal),
                ("overturned", OGRFieldType::OFTInteger),
                ("unit", OGRFieldType::OFTString),
            ],
            st.iter()
                .map(|s| {
                    (
                        Some(point(s.x, s.y)),
                        vec![
                            V::S(&s.id),
                            V::F(s.dip_deg),
                            V::F(s.dip_direction_deg),
                            V::I(s.overturned as i32),
                            V::S("Ka"),
                        ],
                    )
                })
                .collect(),
        );
        add_layer(
            &mut ds,
            "empty",
            OGRwkbGeometryType::wkbLineString,
            TRACE_FIELDS,
            vec![],
        );
        // Station "B2" (FID 2) has text in its dip field.
        add_layer(
            &mut ds,
            "bad",
            OGRwkbGeometryType::wkbPoint,
            &[
                ("id", OGRFieldType::OFTString),
                ("dip", OGRFieldType::OFTString),
                ("dip_dir", OGRFieldType::OFTReal),
            ],
            vec![
                (
                    Some(point(X0 + 1.0, Y0 + 1.0)),
                    vec![V::S("B1"), V::S("30"), V::F(10.0)],
                ),
                (
                    Some(point(X0 + 2.0, Y0 + 2.0)),
                    vec![V::S("B2"), V::S("steep"), V::F(10.0)],
                ),
            ],
        );
        ds.close().expect("close gpkg");
        Data { dir }
    }

    fn p(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }
}

fn layer(name: &str) -> TraceOptions {
    TraceOptions::new().with_layer(name)
}

#[test]
fn gpkg_traces_equal_the_shapefile_traces() {
    let d = Data::new();
    let shp = gis::read_traces(&d.p("traces.shp"), &TraceOptions::new()).expect("shp");
    let gpkg = gis::read_traces_from(&d.p("map.gpkg"), &layer("faults")).expect("gpkg");
    assert_eq!(shp.len(), 3, "{shp:?}");
    assert_eq!(gpkg.len(), shp.len());
    for (g, s) in gpkg.iter().zip(&shp) {
        // Both number features by their position in the file (not the GeoPackage FID).
        assert_eq!(g.feature, s.feature, "{g:?} vs {s:?}");
        let g = Trace {
            feature: s.feature,
            ..g.clone()
        };
        assert_eq!(&g, s, "GPKG trace vs Shapefile trace");
    }
    // And both equal what was written.
    assert_eq!(shp, traces());
}

#[test]
fn gpkg_stations_equal_the_shapefile_stations() {
    let d = Data::new();
    let opts = StationOptions::new();
    let (shp, _) = gis::read_stations_from(&d.p("stations.shp"), &opts).expect("shp");
    let (gpkg, _) = gis::read_stations_from(&d.p("map.gpkg"), &opts.clone().with_layer("stations"))
        .expect("gpkg");
    assert_eq!(gpkg.len(), 4);
    for (g, s) in gpkg.iter().zip(&shp) {
        assert_eq!(
            (
                &g.id,
                g.x,
                g.y,
                g.z,
                g.dip_deg,
                g.dip_direction_deg,
                g.overturned
            ),
            (
                &s.id,
                s.x,
                s.y,
                s.z,
                s.dip_deg,
                s.dip_direction_deg,
                s.overturned
            ),
            "GPKG station vs Shapefile station"
        );
        // Same fields in the same order; the DBF logical is a 0/1 integer in the GPKG.
        let names = |st: &Station| st.attrs.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
        assert_eq!(names(g), names(s));
        for ((n, gv), (_, sv)) in g.attrs.iter().zip(&s.attrs) {
            match (gv, sv) {
                (AttrValue::Number(x), AttrValue::Bool(b)) if n == "overturned" => {
                    assert_eq!(*x, f64::from(u8::from(*b)), "{}: {n}", g.id)
                }
                _ => assert_eq!(gv, sv, "{}: field {n}", g.id),
            }
        }
        assert!(
            g.source.to_string().contains("map.gpkg|layername=stations"),
            "{}",
            g.source
        );
    }
    assert!(gpkg[2].overturned, "S3 is overturned");
}

#[test]
fn gdal_dem_equals_the_native_geotiff_reader() {
    let d = Data::new();
    let native = Dem::read_path(&d.p("dem.tif")).expect("native");
    let via_gdal = Dem::read_gdal(&d.p("dem.tif")).expect("gdal");
    assert_eq!(native, dem(), "native reader round trip");
    assert_eq!(
        via_gdal, native,
        "GDAL vs native: transform, cells, nodata, CRS"
    );
    // A .vrt goes to GDAL by extension; with no .prj beside it the CRS is GDAL's.
    let vrt = Dem::read_path(&d.p("dem.vrt")).expect("vrt");
    assert_eq!(
        (
            vrt.ncols,
            vrt.nrows,
            vrt.transform,
            &vrt.data,
            vrt.nodata,
            vrt.epsg
        ),
        (
            native.ncols,
            native.nrows,
            native.transform,
            &native.data,
            native.nodata,
            Some(EPSG)
        )
    );
    let w = vrt.crs_wkt.as_deref().expect("GDAL's CRS");
    assert!(w.contains("28350") && w.contains("GDA94"), "{w}");
    assert_eq!(vrt.nodata_count(), 20);
    // f32 samples: the same cells once rounded to f32, nodata included.
    let p32 = d.p("dem32.tif");
    dem()
        .write_geotiff_with(&p32, gis::dem::TiffSampleType::F32)
        .expect("f32");
    assert_eq!(
        Dem::read_gdal(&p32).expect("gdal f32"),
        Dem::read_path(&p32).expect("native f32")
    );
}

#[test]
fn gdal_dem_without_prj_takes_the_crs_from_the_geokeys() {
    let d = Data::new();
    std::fs::remove_file(d.p("dem.prj")).expect("rm prj");
    let native = Dem::read_path(&d.p("dem.tif")).expect("native");
    let g = Dem::read_gdal(&d.p("dem.tif")).expect("gdal");
    assert_eq!((native.epsg, native.crs_wkt.as_deref()), (Some(EPSG), None));
    assert_eq!(g.epsg, Some(EPSG));
    assert!(
        g.crs_wkt
            .as_deref()
            .is_some_and(|w| w.contains("MGA zone 50")),
        "{:?}",
        g.crs_wkt
    );
    assert_eq!(
        (g.transform, &g.data, g.nodata),
        (native.transform, &native.data, native.nodata)
    );
}

/// A GeoTIFF written by GDAL itself with the given geotransform and 3 x 2 cells 1..6.
fn gdal_tif(path: &Path, gt: [f64; 6]) {
    let drv = DriverManager::get_driver_by_name("GTiff").expect("GTiff");
    let mut ds = drv
        .create_with_band_type::<f64, _>(path, 3, 2, 1)
        .expect("create");
    ds.set_geo_transform(&gt).expect("gt");
    let mut b = ds.rasterband(1).expect("band");
    let mut buf = gdal::raster::Buffer::new((3, 2), vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    b.write((0, 0), (3, 2), &mut buf).expect("write");
}

#[test]
fn gdal_dem_refuses_a_rotated_grid_and_flips_a_south_up_one() {
    let d = Data::new();
    let rot = d.p("rotated.tif");
    gdal_tif(&rot, [X0, 10.0, 2.0, Y0, 1.0, -10.0]);
    let e = Dem::read_gdal(&rot).expect_err("rotated").to_string();
    for want in ["rotated.tif", "rotated or sheared", "north-up", "gdalwarp"] {
        assert!(e.contains(want), "missing {want:?} in: {e}");
    }
    let up = d.p("south_up.tif");
    gdal_tif(&up, [X0, 10.0, 0.0, Y0, 0.0, 10.0]);
    let g = Dem::read_gdal(&up).expect("south-up");
    assert_eq!(
        g.transform,
        GeoTransform {
            x0: X0,
            y0: Y0 + 20.0,
            dx: 10.0,
            dy: -10.0
        }
    );
    // Row 0 in the file is the southern one: it becomes the last row.
    assert_eq!(g.data, vec![4.0, 5.0, 6.0, 1.0, 2.0, 3.0]);
}

#[test]
fn pipeline_gives_identical_ribbons_from_gpkg_and_gdal_as_from_shp() {
    let d = Data::new();
    let out = |name: &str| d.p(name);
    let mut shp = Config::new(d.p("traces.shp"), d.p("dem.tif"), 250.0)
        .with_stations(d.p("stations.shp"), 60.0);
    shp.traces.dip_field = Some("dip".into());
    shp.traces.dip_direction_field = Some("dip_dir".into());
    shp.traces.horizon_field = Some("horizon".into());
    shp.output.dir = out("out_shp");
    let mut ogr = shp.clone();
    ogr.inputs.traces = d.p("map.gpkg");
    ogr.inputs.traces_layer = Some("faults".into());
    ogr.inputs.stations = Some(d.p("map.gpkg"));
    ogr.inputs.stations_layer = Some("stations".into());
    ogr.inputs.dem = d.p("dem.vrt");
    ogr.output.dir = out("out_ogr");

    let a = pipeline::build(&shp, &mut NoProgress).expect("shp build");
    let b = pipeline::build(&ogr, &mut NoProgress).expect("gpkg+gdal build");
    assert_eq!(a.ribbons.len(), 3, "one ribbon per trace: {:?}", a.warnings);
    assert_eq!(a.tied.len(), 3, "S4 is outside every buffer");
    assert_eq!(b.ribbons.len(), a.ribbons.len());
    for (ra, rb) in a.ribbons.iter().zip(&b.ribbons) {
        assert_eq!(ra.ribbon, rb.ribbon, "ribbon of trace {}", ra.trace);
        assert_eq!(
            (ra.trace, ra.source, &ra.quality, &ra.control_distance),
            (rb.trace, rb.source, &rb.quality, &rb.control_distance)
        );
    }
    for (ta, tb) in a.traces.iter().zip(&b.traces) {
        assert_eq!(ta.points, tb.points, "draped trace {}", ta.trace.id);
    }
    for (sa, sb) in a.tied.iter().zip(&b.tied) {
        assert_eq!(
            (
                &sa.station.id,
                sa.position,
                sa.orientation,
                sa.trace,
                sa.s,
                sa.offset
            ),
            (
                &sb.station.id,
                sb.position,
                sb.orientation,
                sb.trace,
                sb.s,
                sb.offset
            )
        );
    }
    assert_eq!(a.untied, b.untied);

    // Written out: the same ribbons file, byte for byte.
    pipeline::run_config(&shp, &mut NoProgress).expect("shp run");
    pipeline::run_config(&ogr, &mut NoProgress).expect("gpkg run");
    let ra = std::fs::read(out("out_shp/ribbons.ts")).expect("shp ribbons");
    let rb = std::fs::read(out("out_ogr/ribbons.ts")).expect("gpkg ribbons");
    assert!(ra.len() > 1000, "{} bytes", ra.len());
    assert!(
        ra == rb,
        "ribbons.ts differ between the SHP and GPKG+GDAL runs"
    );
}

#[test]
fn geojson_3d_multilinestrings_give_one_trace_per_part_with_z() {
    let d = Data::new();
    let p = d.p("lines.geojson");
    std::fs::write(
        &p,
        r#"{"type":"FeatureCollection","features":[
{"type":"Feature","properties":{"name":"M","dip":30},"geometry":{"type":"MultiLineString","coordinates":[[[1.5,2.25,10.5],[3.5,4.0,11.25],[3.5,4.0,11.25],[5.0,6.75,12.0]],[[7.0,8.0,1.0],[9.25,10.0,2.0]]]}},
{"type":"Feature","properties":{"name":"L","dip":null},"geometry":{"type":"LineString","coordinates":[[0.0,0.0,5.0],[100.0,0.0,6.0]]}}
]}"#,
    )
    .expect("write geojson");
    let ts = gis::read_traces_from(&p, &TraceOptions::new()).expect("geojson");
    type Row<'a> = (&'a str, usize, usize, Vec<(f64, f64)>, Option<&'a Vec<f64>>);
    let got: Vec<Row> = ts
        .iter()
        .map(|t| {
            (
                t.id.as_str(),
                t.feature,
                t.part,
                t.line.0.iter().map(|c| (c.x, c.y)).collect(),
                t.z.as_ref(),
            )
        })
        .collect();
    // The repeated vertex is dropped, as the Shapefile reader does.
    assert_eq!(
        got,
        vec![
            (
                "M.0",
                0,
                0,
                vec![(1.5, 2.25), (3.5, 4.0), (5.0, 6.75)],
                Some(&vec![10.5, 11.25, 12.0])
            ),
            (
                "M.1",
                0,
                1,
                vec![(7.0, 8.0), (9.25, 10.0)],
                Some(&vec![1.0, 2.0])
            ),
            (
                "L",
                1,
                0,
                vec![(0.0, 0.0), (100.0, 0.0)],
                Some(&vec![5.0, 6.0])
            ),
        ]
    );
    assert_eq!(
        ts[0].attrs,
        vec![
            ("name".to_string(), text("M")),
            ("dip".to_string(), AttrValue::Number(30.0))
        ]
    );
    assert_eq!(ts[2].attrs[1].1, AttrValue::Null);
    // No CRS member: GeoJSON is WGS 84 by definition, and OGR says so.
    let crs = gis::vector_crs(&p, None)
        .expect("crs")
        .expect("GeoJSON has a CRS");
    assert_eq!(crs.epsg, Some(4326), "{}", crs.wkt);
}

#[test]
fn layer_choice_lists_the_layers_and_picks_the_named_one() {
    let d = Data::new();
    let p = d.p("map.gpkg");
    let e = gis::read_traces_from(&p, &TraceOptions::new())
        .expect_err("several layers")
        .to_string();
    for want in [
        "map.gpkg",
        "several layers",
        "--layer",
        "faults",
        "stations",
        "empty",
        "bad",
    ] {
        assert!(e.contains(want), "missing {want:?} in: {e}");
    }
    let e = gis::read_traces_from(&p, &layer("contacts"))
        .expect_err("no such layer")
        .to_string();
    for want in [
        "map.gpkg",
        "no layer \"contacts\"",
        "faults",
        "stations",
        "empty",
        "bad",
    ] {
        assert!(e.contains(want), "missing {want:?} in: {e}");
    }
    assert_eq!(
        gis::read_traces_from(&p, &layer("FAULTS"))
            .expect("case")
            .len(),
        3
    );
    let mut names = gis::layer_names(&p).expect("layers");
    names.sort();
    assert_eq!(names, ["bad", "empty", "faults", "stations"]);
    // The layer's CRS, as the CRS checks get it.
    let crs = gis::vector_crs(&p, Some("faults"))
        .expect("crs")
        .expect("some");
    assert_eq!(crs.epsg, Some(EPSG), "{}", crs.wkt);
    assert_eq!(
        gis::vector_crs(&d.p("traces.shp"), None)
            .expect("prj")
            .map(|c| c.epsg),
        Some(Some(EPSG))
    );
}

#[test]
fn ogr_errors_name_file_layer_feature_and_field() {
    let d = Data::new();
    let p = d.p("map.gpkg");
    let check = |e: String, wants: &[&str]| {
        for w in wants {
            assert!(e.contains(w), "missing {w:?} in: {e}");
        }
    };
    // Points read as traces: the first feature (FID 1) names the geometry type.
    check(
        gis::read_traces_from(&p, &layer("stations"))
            .expect_err("points")
            .to_string(),
        &[
            "map.gpkg|layername=stations",
            "feature 1",
            "POINT",
            "LineString",
        ],
    );
    check(
        gis::read_traces_from(&p, &layer("empty"))
            .expect_err("empty")
            .to_string(),
        &["map.gpkg|layername=empty", "no features"],
    );
    let so = |l: &str| StationOptions::new().with_layer(l);
    check(
        gis::read_stations_from(&p, &so("bad"))
            .expect_err("text dip")
            .to_string(),
        &[
            "map.gpkg|layername=bad",
            "feature 2",
            "B2",
            "\"dip\"",
            "\"steep\"",
        ],
    );
    check(
        gis::read_stations_from(&p, &so("faults"))
            .expect_err("lines")
            .to_string(),
        &[
            "layername=faults",
            "feature 1",
            "holds LINESTRING",
            "expected Point",
        ],
    );
    // A null geometry: the second feature (FID 1 in GeoJSON), feature 2 to a user.
    let gj = d.p("null.geojson");
    std::fs::write(
        &gj,
        r#"{"type":"FeatureCollection","features":[
{"type":"Feature","properties":{"dip":10,"dip_dir":20},"geometry":{"type":"Point","coordinates":[1,2]}},
{"type":"Feature","properties":{"dip":10,"dip_dir":20},"geometry":null}]}"#,
    )
    .expect("write");
    check(
        gis::read_stations_from(&gj, &StationOptions::new())
            .expect_err("null")
            .to_string(),
        &["null.geojson", "feature 2", "no geometry"],
    );
    // A missing named field lists the layer's fields.
    check(
        gis::read_stations_from(&p, &so("stations").with_dip_field("inclination"))
            .expect_err("field")
            .to_string(),
        &["layername=stations", "\"inclination\"", "dip_dir", "unit"],
    );
    // A missing file is an I/O error naming it.
    check(
        gis::read_traces_from(&d.p("nope.gpkg"), &TraceOptions::new())
            .expect_err("missing")
            .to_string(),
        &["nope.gpkg"],
    );
    check(
        Dem::read_path(&d.p("nope.vrt"))
            .expect_err("missing")
            .to_string(),
        &["nope.vrt"],
    );
}

#[test]
fn cli_ribbon_with_layers_writes_what_the_shapefile_run_writes() {
    let d = Data::new();
    let s = |p: PathBuf| p.to_string_lossy().into_owned();
    let run = |traces: &str, stations: &str, dem: &str, layers: &[&str], out: &str| {
        let mut args = vec![
            "ribbon",
            "--traces",
            traces,
            "--stations",
            stations,
            "--buffer",
            "60",
            "--dem",
            dem,
            "--width",
            "250",
            "--trace-dip-field",
            "dip",
            "--trace-dip-direction-field",
            "dip_dir",
            "--horizon-field",
            "horizon",
            "-q",
            "-o",
            out,
        ];
        args.extend_from_slice(layers);
        common::georibbon(&args)
    };
    let (gpkg, a, b) = (s(d.p("map.gpkg")), s(d.p("a.ts")), s(d.p("b.ts")));
    let o = run(
        &s(d.p("traces.shp")),
        &s(d.p("stations.shp")),
        &s(d.p("dem.tif")),
        &[],
        &a,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let layers = ["--layer", "faults", "--stations-layer", "stations"];
    let o = run(&gpkg, &gpkg, &s(d.p("dem.vrt")), &layers, &b);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (ra, rb) = (std::fs::read(&a).expect("a"), std::fs::read(&b).expect("b"));
    assert!(
        ra.len() > 1000 && ra == rb,
        "the two runs wrote different ribbons"
    );
    // Without --layer: exit 2, the layers listed, nothing written.
    let c = s(d.p("c.ts"));
    let o = run(&gpkg, &gpkg, &s(d.p("dem.vrt")), &[], &c);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    for want in ["map.gpkg", "several layers", "faults", "stations"] {
        assert!(err.contains(want), "missing {want:?} in: {err}");
    }
    assert!(!d.p("c.ts").exists());
}

#[test]
fn cli_info_lists_the_layers_of_a_geopackage() {
    let d = Data::new();
    let o = common::georibbon(&["info", &d.p("map.gpkg").to_string_lossy()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for want in [
        "vector source (GPKG), 4 layer(s)",
        "layer faults: Line String, 3 features",
        "layer stations: Point, 4 features",
        "layer empty: Line String, 0 features",
        "EPSG:28350",
        "fields: id (String), horizon (String), dip (Real), dip_dir (Real)",
    ] {
        assert!(out.contains(want), "missing {want:?} in:\n{out}");
    }
}
