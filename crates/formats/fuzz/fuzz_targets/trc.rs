//! `.trc` parser on arbitrary text.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use msk_formats::trc::{parse_trc, write_trc_to};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(t) = parse_trc(text, Path::new("fuzz.trc")) {
        assert_eq!(t.positions.len(), t.nframes() * t.nmarkers());
        let _ = t.nearest_row(0.5);
        let _ = t.to_meters();
        let mut out = Vec::new();
        write_trc_to(&mut out, &t, "fuzz.trc").unwrap();
        let _ = parse_trc(&String::from_utf8(out).unwrap(), Path::new("fuzz.trc"));
    }
});
