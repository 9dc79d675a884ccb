//! `.sto`/`.mot` parser on arbitrary text; a parsed table must also survive
//! the table operations and a write/re-parse.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use msk_formats::storage::{parse_storage, write_storage_to, Precision, WriteOptions};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for name in ["fuzz.sto", "fuzz.mot"] {
        let Ok(table) = parse_storage(text, Path::new(name)) else {
            continue;
        };
        assert_eq!(table.data.len(), table.nrows() * table.ncols());
        let mut row = vec![0.0; table.ncols()];
        for t in [f64::NEG_INFINITY, 0.0, 0.5, 1e300, f64::NAN] {
            table.interpolate_row(t, &mut row);
        }
        let _ = table.check_finite();
        let _ = table.column(0).count();
        if let Some(first) = table.labels.first() {
            let _ = table.column_index(first);
        }
        let mut out = Vec::new();
        let options = WriteOptions { precision: Precision::RoundTrip };
        write_storage_to(&mut out, &table, &options).unwrap();
        let written = String::from_utf8(out).unwrap();
        // Labels with whitespace or odd names may not survive; parsing must not panic.
        let _ = parse_storage(&written, Path::new(name));
    }
});
