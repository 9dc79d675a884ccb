//! `.sto`/`.mot` input and output. The parser belongs to the model crate
//! (`msk_model::formats::storage`); until it lands on main this module
//! reports that storage files are not supported yet rather than growing a
//! second parser.

use crate::error::{NormalizeError, Result};
use crate::io::DataTable;
use std::path::Path;

/// Reads a storage file into a table (time as the first column, `time`).
pub fn read(path: &Path) -> Result<DataTable> {
    Err(NormalizeError::invalid(
        path.display().to_string(),
        "reading .sto/.mot needs msk_model::formats::storage, which this build does not have yet; convert to CSV",
    ))
}

/// Writes a table with a `time` column as a storage file.
pub fn write(path: &Path, _table: &DataTable) -> Result<()> {
    Err(NormalizeError::invalid(
        path.display().to_string(),
        "writing .sto/.mot needs msk_model::formats::storage, which this build does not have yet; write CSV",
    ))
}
