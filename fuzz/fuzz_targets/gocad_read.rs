//! Fuzz the GOCAD reader: any input gives objects or an error, never a panic, and
//! what was read writes and reads back to the same objects.
#![no_main]

use georibbon::gocad::{self, Limits, ReadOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let opts = ReadOptions::default().with_limits(
        Limits::default()
            .with_max_vertices(100_000)
            .with_max_elements(100_000)
            .with_max_line_length(1 << 16),
    );
    if let Ok(out) = gocad::read(data, &opts) {
        let mut w = Vec::new();
        if gocad::write(&mut w, &out.objects).is_ok() {
            let back = gocad::read(&w[..], &ReadOptions::default())
                .expect("what the writer wrote must read back");
            assert!(
                gocad::diff(&out.objects, &back.objects, 0.0).is_empty(),
                "write+read changed the objects (diff)"
            );
            assert!(back.objects == out.objects, "write+read changed the objects");
        }
    }
});
