//! Fuzz the GIS readers that take untrusted files: the ESRI ASCII grid, the GeoTIFF
//! reader (GeoKeys, tiles, nodata) and the station CSV reader. The first byte picks the
//! reader; the rest is the file. Any input gives a value or an error, never a panic.
#![no_main]

use std::io::Write;

use georibbon::gis::{self, Dem, StationOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&which, body)) = data.split_first() else { return };
    let ext = match which % 3 {
        0 => "asc",
        1 => "tif",
        _ => "csv",
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join(format!("input.{ext}"));
    std::fs::File::create(&path)
        .and_then(|mut f| f.write_all(body))
        .expect("write input");
    match ext {
        "csv" => {
            if let Ok(st) = gis::read_stations_csv(&path, &StationOptions::new()) {
                for s in st {
                    assert!((0.0..=90.0).contains(&s.dip_deg), "dip {} accepted", s.dip_deg);
                    assert!((0.0..360.0).contains(&s.dip_direction_deg));
                    assert!(s.x.is_finite() && s.y.is_finite());
                }
            }
        }
        _ => {
            if let Ok(dem) = Dem::read_path(&path) {
                assert_eq!(dem.data.len(), dem.ncols * dem.nrows);
                // Sampling anywhere must not panic either.
                let e = dem.extent();
                let _ = dem.sample_bilinear((e.xmin + e.xmax) / 2.0, (e.ymin + e.ymax) / 2.0);
                let _ = dem.sample_bilinear(f64::NAN, 0.0);
            }
        }
    }
});
