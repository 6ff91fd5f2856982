//! Fuzz the Shapefile reader: the input is a `.shp` and its `.dbf`, split by the first
//! two bytes (little-endian length of the `.shp` part). Any input gives a table or an
//! error naming "(file unknown)", never a panic; traces and stations built from an
//! accepted table hold their invariants.
#![no_main]

use georibbon::gis::{self, StationOptions, TraceOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((len, body)) = data.split_first_chunk::<2>() else { return };
    let n = (u16::from_le_bytes(*len) as usize).min(body.len());
    let (shp, dbf) = body.split_at(n);
    match gis::read_shapefile_from(shp, dbf) {
        Ok(t) => {
            if let Ok(tr) = gis::traces_from_table(&t, &TraceOptions::new()) {
                for t in tr {
                    assert!(t.line.0.len() >= 2);
                    assert!(t.line.0.iter().all(|c| c.x.is_finite() && c.y.is_finite()));
                }
            }
            if let Ok(st) = gis::stations_from_table(&t, &StationOptions::new()) {
                for s in st {
                    assert!((0.0..=90.0).contains(&s.dip_deg));
                    assert!((0.0..360.0).contains(&s.dip_direction_deg));
                }
            }
        }
        Err(e) => assert!(e.to_string().contains("(file unknown)"), "{e}"),
    }
});
