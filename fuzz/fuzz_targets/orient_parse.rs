//! Fuzz the orientation-text parser (`120/45`, `N30E/45SE OT`, ...) in every notation,
//! and the azimuth parser: any text gives an orientation with dip in [0, 90] and dip
//! direction in [0, 360), or an error, never a panic.
#![no_main]

use georibbon::orient::{parse_azimuth_deg, parse_orientation, Notation};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    for n in [
        Notation::DipDirectionDip,
        Notation::DipDipDirection,
        Notation::StrikeDip,
    ] {
        if let Ok(o) = parse_orientation(&text, n) {
            assert!((0.0..=90.0).contains(&o.dip_deg()), "{text:?}: dip {}", o.dip_deg());
            assert!((0.0..360.0).contains(&o.dip_direction_deg()), "{text:?}");
        }
    }
    if let Ok(a) = parse_azimuth_deg(&text) {
        assert!(a.is_finite(), "{text:?}: {a}");
    }
});
