//! The GIS readers on third-party files (../shared/realdata, see its README): GemGIS
//! example shapefiles and a tiled float32 GeoTIFF, and a landlab ESRI ASCII grid.
//!
//! Expected numbers come from the files' own headers and tags, from GDAL's statistics in
//! `raster1.tif.aux.xml`, and from raw values read with a few lines of Python `struct`
//! (uncompressed tiles at the offsets the TileOffsets tag gives) and `str.split` on the
//! ASCII grid.

use georibbon::gis::{
    read_stations_shp, read_traces, AttrValue, Dem, StationOptions, TraceOptions,
};

mod common;

use common::realdata_file as realdata;

#[test]
fn gemgis_interfaces_traces() {
    let Some(p) = realdata("map/gemgis_example01_local/interfaces1_lines.shp") else {
        return;
    };
    let t = read_traces(&p, &TraceOptions::new()).unwrap();
    assert_eq!(t.len(), 3, "{t:#?}");
    let verts: usize = t.iter().map(|t| t.line.0.len()).sum();
    assert_eq!(verts, 131, "README says 131 vertices");
    let names: Vec<&str> = t
        .iter()
        .map(|t| t.attrs.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>())
        .next()
        .unwrap();
    assert_eq!(names, ["id", "formation"]);
    // The id field is all '*' (null) in this file, so ids fall back to feature{N}.
    let ids: Vec<&str> = t.iter().map(|t| t.id.as_str()).collect();
    assert_eq!(ids, ["feature0", "feature1", "feature2"]);
    assert_eq!(t[0].attrs[1].1, AttrValue::Text("Sand1".into()));
    assert_eq!(t[1].attrs[1].1, AttrValue::Text("Ton".into()));
    assert!(t.iter().all(|t| t.z.is_none() && t.part == 0));
    let crs = georibbon::gis::Crs::beside(&p).unwrap().unwrap();
    assert_eq!(crs.name.as_deref(), Some("GCS_WGS_1984"));
}

#[test]
fn gemgis_topo_contours_with_id_field() {
    let Some(p) = realdata("map/gemgis_example01_local/topo1.shp") else {
        return;
    };
    let t = read_traces(&p, &TraceOptions::new().with_id_field("Z")).unwrap();
    assert_eq!(t.len(), 7);
    for tr in &t {
        let z = tr
            .attrs
            .iter()
            .find(|(n, _)| n == "Z")
            .map(|(_, v)| v.clone())
            .unwrap();
        assert_eq!(tr.id, z.to_string(), "id from the Z field");
    }
    let e = read_traces(&p, &TraceOptions::new().with_id_field("nope"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("nope") && e.contains("topo1.shp"), "{e}");
}

#[test]
fn gemgis_orientations_stations() {
    let Some(p) = realdata("map/gemgis_example01_local/orientations1.shp") else {
        return;
    };
    let s = read_stations_shp(&p, &StationOptions::new()).unwrap();
    assert_eq!(s.len(), 8);
    for (i, st) in s.iter().enumerate() {
        assert_eq!(
            (st.dip_deg, st.dip_direction_deg, st.overturned),
            (30.5, 180.0, false),
            "{st:?}"
        );
        assert_eq!(st.id, format!("station{i}"));
        assert!(st.x.is_finite() && st.y.is_finite() && st.z.is_none());
    }
    // Reading the azimuth column as a strike instead turns 180 into 270.
    let s = read_stations_shp(&p, &StationOptions::new().with_strike_field("azimuth")).unwrap();
    assert_eq!(s[0].dip_direction_deg, 270.0);
    // The file is Point, not Polyline.
    let e = read_traces(&p, &TraceOptions::new())
        .unwrap_err()
        .to_string();
    assert!(e.contains("Point") && e.contains("Polyline"), "{e}");
}

#[test]
fn gemgis_tiled_float32_geotiff() {
    let Some(p) = realdata("map/gemgis_example01_local/raster1.tif") else {
        return;
    };
    let d = Dem::read_path(&p).unwrap();
    assert_eq!((d.ncols, d.nrows), (250, 275));
    assert_eq!(d.transform.x0, -4.440892098500626e-16);
    assert_eq!(d.transform.y0, 1068.1031873661339);
    assert_eq!(
        (d.transform.dx, d.transform.dy),
        (3.8840115904223, -3.8840115904223)
    );
    assert_eq!(d.epsg, Some(4326));
    assert_eq!(
        d.nodata,
        Some(f64::from(-3.402823e38_f32)),
        "GDAL_NODATA rounded to f32"
    );
    // Raw f32 values read independently (Python struct on the tiles).
    for &((r, c), v) in &[
        ((0, 0), 482.82904052734375),
        ((10, 20), 545.2180786132812),
        ((137, 200), 448.01251220703125),
        ((274, 249), 361.7863464355469),
        ((200, 5), 365.9034118652344),
        ((0, 249), 622.057861328125),
        ((274, 0), 324.61444091796875),
    ] {
        assert_eq!(d.get(r, c), Some(v), "cell ({r}, {c})");
        let (x, y) = d.transform.cell_centre(r, c);
        assert_eq!(
            d.sample_bilinear(x, y),
            Ok(v),
            "centre of cell ({r}, {c}) at ({x}, {y})"
        );
    }
    // GDAL's statistics (aux.xml): min 254.24224853516, max 752.83227539063, mean 505.69833627574.
    let (lo, hi) = d.z_range().unwrap();
    assert!(
        (lo - 254.24224853516).abs() < 1e-9 && (hi - 752.83227539063).abs() < 1e-9,
        "{lo} {hi}"
    );
    let mean = d.data.iter().sum::<f64>() / d.data.len() as f64;
    assert!((mean - 505.69833627574).abs() < 1e-8, "mean {mean}");
    assert_eq!(d.nodata_count(), 0, "STATISTICS_VALID_PERCENT = 100");
}

#[test]
fn landlab_ascii_grid_right_aligned_nodata_zero() {
    let Some(p) = realdata("map/dem_ascii_grid/west_bijou_gully.asc") else {
        return;
    };
    let d = Dem::read_path(&p).unwrap();
    assert_eq!((d.ncols, d.nrows), (43, 89));
    assert_eq!(d.transform.x0, 559705.0);
    assert_eq!(
        d.transform.y0,
        4380220.0 + 89.0 * 3.0,
        "yllcorner + nrows * cellsize"
    );
    assert_eq!(d.cell_size(), (3.0, 3.0));
    assert_eq!(d.nodata, Some(0.0));
    assert_eq!(
        d.nodata_count(),
        2739,
        "README: 2,739 of 3,827 cells nodata"
    );
    assert_eq!(d.get(40, 20), Some(1704.8273383246528));
    assert_eq!(d.get(2, 26), Some(1725.327880859375), "first valid cell");
    assert_eq!(d.z_range(), Some((1680.7793918185764, 1725.4326307508682)));
    assert!(d.crs_wkt.is_none());
    let (x, y) = d.transform.cell_centre(0, 0);
    assert!(matches!(
        d.sample_bilinear(x, y),
        Err(georibbon::gis::SampleError::NoData { row: 0, col: 0, .. })
    ));
    let e = d.extent();
    assert!(d.sample_bilinear(e.xmin - 0.01, y).is_err());
}

#[test]
fn realdata_dem_round_trips_exactly() {
    let dir = tempfile::tempdir().unwrap();
    if let Some(p) = realdata("map/dem_ascii_grid/west_bijou_gully.asc") {
        let d = Dem::read_path(&p).unwrap();
        let a = dir.path().join("w.asc");
        d.write_asc(&a).unwrap();
        assert_eq!(Dem::read_path(&a).unwrap(), d, "ASCII -> ASCII");
        let t = dir.path().join("w.tif");
        d.write_geotiff(&t).unwrap();
        assert_eq!(Dem::read_path(&t).unwrap(), d, "ASCII -> GeoTIFF f64");
    }
    if let Some(p) = realdata("map/gemgis_example01_local/raster1.tif") {
        let d = Dem::read_path(&p).unwrap();
        let t = dir.path().join("r.tif");
        d.write_geotiff_with(&t, georibbon::gis::dem::TiffSampleType::F32)
            .unwrap();
        assert_eq!(
            Dem::read_path(&t).unwrap(),
            d,
            "float32 GeoTIFF -> float32 GeoTIFF"
        );
        let a = dir.path().join("r.asc");
        d.write_asc(&a).unwrap();
        let back = Dem::read_path(&a).unwrap();
        assert_eq!(back.data, d.data, "GeoTIFF -> ASCII values");
        let (t0, t1) = (back.transform, d.transform);
        assert!(
            (t0.y0 - t1.y0).abs() < 1e-9 && t0.x0 == t1.x0 && t0.dx == t1.dx,
            "{t0:?} vs {t1:?}"
        );
    }
}

#[test]
fn gemgis_traces_drape_on_their_dem_and_tie_stations() {
    use georibbon::gis::{drape, tie, DrapeOptions, TieOptions};
    let (Some(l), Some(r), Some(o)) = (
        realdata("map/gemgis_example01_local/interfaces1_lines.shp"),
        realdata("map/gemgis_example01_local/raster1.tif"),
        realdata("map/gemgis_example01_local/orientations1.shp"),
    ) else {
        return;
    };
    let dem = Dem::read_path(&r).unwrap();
    let traces = read_traces(&l, &TraceOptions::new()).unwrap();
    let cell = dem.cell_size().0;
    let mut draped = Vec::new();
    for t in &traces {
        let d = drape(&dem, &t.line, &DrapeOptions::new()).unwrap();
        assert!(d.len() >= t.line.0.len());
        for w in d.windows(2) {
            assert!(
                (w[1].truncate() - w[0].truncate()).length() <= cell * (1.0 + 1e-12),
                "{} gap",
                t.id
            );
        }
        for p in &d {
            assert_eq!(
                Ok(p.z),
                dem.sample_bilinear(p.x, p.y),
                "trace {} at {p:?}",
                t.id
            );
        }
        draped.push(d);
    }
    let st = read_stations_shp(&o, &StationOptions::new()).unwrap();
    let pts: Vec<(f64, f64)> = st.iter().map(|s| (s.x, s.y)).collect();
    let ties = tie(&draped, &pts, &TieOptions::new(1e6));
    assert!(
        ties.iter().all(|t| t.is_some()),
        "a huge buffer ties every station: {ties:?}"
    );
    for (s, t) in st.iter().zip(&ties) {
        let t = t.unwrap();
        let best = draped
            .iter()
            .flat_map(|l| l.iter())
            .map(|p| (p.x - s.x).hypot(p.y - s.y))
            .fold(f64::INFINITY, f64::min);
        assert!(
            t.offset <= best + 1e-9,
            "station {} offset {} > nearest vertex {best}",
            s.id,
            t.offset
        );
    }
}
