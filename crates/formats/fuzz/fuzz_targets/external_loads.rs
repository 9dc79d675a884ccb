//! ExternalLoads XML parser on arbitrary text.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use msk_formats::external_loads::{external_loads_element, parse_external_loads};
use msk_formats::storage::Table;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(loads) = parse_external_loads(text, Path::new("dir/fuzz.xml")) {
        let table = Table::new(
            "t",
            ["fx", "fy", "fz", "px", "py", "pz", "tx"].map(String::from).to_vec(),
        );
        for f in &loads.forces {
            let _ = f.column_indices(&table);
        }
        let xml = external_loads_element(&loads, Some(Path::new("dir"))).to_document_string();
        let _ = parse_external_loads(&xml, Path::new("dir/fuzz.xml"));
    }
});
