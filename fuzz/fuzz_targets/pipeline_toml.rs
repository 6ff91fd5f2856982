//! Fuzz the pipeline-file parser: any text gives a configuration or an error naming the
//! problem, never a panic; an accepted configuration has valid distances.
#![no_main]

use std::path::Path;

use georibbon::pipeline::Config;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(cfg) = Config::from_toml(text, Path::new("fuzz.toml")) {
        if let Some(tie) = &cfg.tie {
            assert!(tie.buffer > 0.0 && tie.buffer.is_finite());
        }
        assert!(cfg.ribbon.row_spacing > 0.0);
        assert!(cfg.ribbon.width + cfg.ribbon.up_width > 0.0);
    }
});
