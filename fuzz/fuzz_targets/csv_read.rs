//! Fuzz the CSV readers: the station reader (separate angle columns, and one
//! orientation text column in each notation) and the points reader, from memory. Any
//! input gives values or an error naming "(file unknown)", never a panic.
#![no_main]

use georibbon::gis::{self, StationOptions};
use georibbon::orient::Notation;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut opts = vec![StationOptions::new()];
    for n in [
        Notation::DipDirectionDip,
        Notation::DipDipDirection,
        Notation::StrikeDip,
    ] {
        opts.push(StationOptions::new().with_orientation_field("attitude", n));
    }
    for o in &opts {
        match gis::read_stations_csv_from(data, o) {
            Ok(st) => {
                for s in st {
                    assert!(s.x.is_finite() && s.y.is_finite());
                    assert!((0.0..=90.0).contains(&s.dip_deg), "dip {}", s.dip_deg);
                    assert!((0.0..360.0).contains(&s.dip_direction_deg));
                }
            }
            Err(e) => assert!(e.to_string().contains("(file unknown)"), "{e}"),
        }
    }
    match gis::read_points_csv_from(data) {
        Ok(p) => assert!(p.iter().all(|p| p.is_finite())),
        Err(e) => assert!(e.to_string().contains("(file unknown)"), "{e}"),
    }
});
