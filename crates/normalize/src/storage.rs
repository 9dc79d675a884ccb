//! `.sto`/`.mot` input and output through the model crate's storage
//! module (`msk_formats::storage`): this crate has no parser of its own.

use crate::error::{NormalizeError, Result};
use crate::io::DataTable;
use msk_formats::{read_storage, write_storage, FormatError, Precision, Table, WriteOptions};
use std::path::Path;

fn convert(e: FormatError) -> NormalizeError {
    match e {
        FormatError::Write { path, source } => NormalizeError::Write { path, source },
        other => NormalizeError::Storage(other.to_string()),
    }
}

/// Reads a storage file into a table whose first column is `time`.
pub fn read(path: &Path) -> Result<DataTable> {
    let t = read_storage(path).map_err(convert)?;
    let mut out = DataTable::new(path);
    out.in_degrees = t.in_degrees;
    out.push("time", t.time.clone());
    for (j, label) in t.labels.iter().enumerate() {
        out.push(label.clone(), t.column(j).collect());
    }
    Ok(out)
}

/// Writes a table whose first column is `time` as an OpenSim 4 storage
/// file (round-trip number format), atomically.
pub fn write(path: &Path, table: &DataTable) -> Result<()> {
    if table.labels.first().map(String::as_str) != Some("time") {
        return Err(NormalizeError::invalid(
            path.display().to_string(),
            "a .sto/.mot output needs a first column named 'time'; write CSV instead",
        ));
    }
    let name = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("msk-normalize");
    let mut t = Table::new(name, table.labels[1..].to_vec());
    t.in_degrees = table.in_degrees;
    let mut row = vec![0.0; table.labels.len() - 1];
    for r in 0..table.rows() {
        for (v, c) in row.iter_mut().zip(&table.columns[1..]) {
            *v = c[r];
        }
        t.push_row(table.columns[0][r], &row).map_err(convert)?;
    }
    let options = WriteOptions {
        precision: Precision::RoundTrip,
    };
    write_storage(path, &t, &options).map_err(convert)
}
