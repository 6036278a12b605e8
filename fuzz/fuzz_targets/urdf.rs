//! The URDF loader on arbitrary text: it must return a model or an error, never panic or hang.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = mrimp_urdf::parse_urdf_str(text, "fuzz.urdf");
    }
});
