//! The XML tree parser on arbitrary text; a parsed tree must re-parse
//! after being written.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use msk_formats::xml::Document;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(doc) = Document::parse(text, Path::new("fuzz.xml")) {
        let written = doc.root.to_document_string();
        let back = Document::parse(&written, Path::new("fuzz.xml"));
        assert!(back.is_ok(), "written XML does not re-parse: {back:?}\n{written}");
    }
});
