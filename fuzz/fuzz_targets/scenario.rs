//! The scenario reader (parse + validate + sweep variants) on arbitrary text.
#![no_main]
use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let path = Path::new("fuzz.yaml");
        if let Ok(f) = mrimp::scenario::parse(text, path) {
            if let Some(s) = &f.sweep {
                for v in &s.values {
                    let _ = mrimp::scenario::with_sweep_value(&f, path, &s.parameter, *v);
                }
            }
        }
    }
});
