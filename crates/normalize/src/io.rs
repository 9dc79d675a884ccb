//! Tables in and out: CSV (header row, numeric columns) and, through the
//! model crate's storage module, OpenSim `.sto`/`.mot`. Every write is
//! atomic: a temporary file in the target directory, renamed at the end.

use crate::error::{NormalizeError, Result};
use std::path::{Path, PathBuf};

/// Named numeric columns of equal length (a `.sto` time column included,
/// under the label `time`).
#[derive(Debug, Clone, PartialEq)]
pub struct DataTable {
    /// The file the table came from (for messages).
    pub source: PathBuf,
    /// Column labels.
    pub labels: Vec<String>,
    /// Columns, each as long as the table.
    pub columns: Vec<Vec<f64>>,
    /// Angles in degrees (the `inDegrees` header of a storage file).
    pub in_degrees: bool,
}

impl DataTable {
    /// An empty table to be filled with [`DataTable::push`].
    pub fn new(source: impl Into<PathBuf>) -> Self {
        DataTable {
            source: source.into(),
            labels: Vec::new(),
            columns: Vec::new(),
            in_degrees: false,
        }
    }

    /// Appends a column.
    pub fn push(&mut self, label: impl Into<String>, values: Vec<f64>) {
        self.labels.push(label.into());
        self.columns.push(values);
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// The column called `label`, or an error listing the labels there are.
    pub fn column(&self, label: &str) -> Result<&[f64]> {
        self.labels
            .iter()
            .position(|l| l == label)
            .map(|i| self.columns[i].as_slice())
            .ok_or_else(|| {
                NormalizeError::invalid(
                    self.source.display().to_string(),
                    format!(
                        "no column named '{label}'; the columns are: {}",
                        self.labels.join(", ")
                    ),
                )
            })
    }

    /// Labels other than the axis columns ([`is_axis_label`]) and those in
    /// `exclude`.
    pub fn data_labels(&self, exclude: &[&str]) -> Vec<String> {
        self.labels
            .iter()
            .filter(|l| !is_axis_label(l) && !exclude.contains(&l.as_str()))
            .cloned()
            .collect()
    }
}

/// Whether a column is an abscissa rather than data: `time`, or a percent
/// axis (`percent`, `percent_handling`, `percent_cycle`, … as
/// `msk-ehfm compare --curves` writes). Such columns are never taken as
/// trials or curves when no columns are named.
pub fn is_axis_label(label: &str) -> bool {
    label == "time" || label == "percent" || label.starts_with("percent_")
}

/// True for paths that name OpenSim storage files.
pub fn is_storage(path: &Path) -> bool {
    matches!(
        path.extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref(),
        Some("sto") | Some("mot")
    )
}

/// Reads a table; `.sto`/`.mot` through the storage reader, anything else as CSV.
pub fn read_table(path: &Path) -> Result<DataTable> {
    if is_storage(path) {
        return crate::storage::read(path);
    }
    let text = std::fs::read_to_string(path).map_err(|source| NormalizeError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    parse_csv(path, &text)
}

/// Parses CSV text: a header row of labels, then rows of numbers (an empty
/// cell is NaN; lines starting with `#` are comments).
pub fn parse_csv(path: &Path, text: &str) -> Result<DataTable> {
    let parse_err = |line: usize, message: String| NormalizeError::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, header) = lines.next().ok_or_else(|| {
        parse_err(
            0,
            "empty file, expected a header row of column names".into(),
        )
    })?;
    let labels: Vec<String> = header
        .split(',')
        .map(|s| s.trim().trim_matches('"').to_string())
        .collect();
    let mut columns = vec![Vec::new(); labels.len()];
    for (i, line) in lines {
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != labels.len() {
            return Err(parse_err(
                i + 1,
                format!(
                    "expected {} comma-separated values, found {}",
                    labels.len(),
                    cells.len()
                ),
            ));
        }
        for (c, cell) in cells.iter().enumerate() {
            let cell = cell.trim();
            let v = if cell.is_empty() {
                f64::NAN
            } else {
                cell.parse::<f64>().map_err(|_| {
                    parse_err(
                        i + 1,
                        format!("column '{}': expected a number, found '{cell}'", labels[c]),
                    )
                })?
            };
            columns[c].push(v);
        }
    }
    Ok(DataTable {
        source: path.to_path_buf(),
        labels,
        columns,
        in_degrees: false,
    })
}

/// CSV text of a table (shortest round-trip formatting of every number).
pub fn to_csv(table: &DataTable) -> String {
    let mut s = table.labels.join(",");
    s.push('\n');
    for r in 0..table.rows() {
        let row: Vec<String> = table
            .columns
            .iter()
            .map(|c| crate::report::num(c[r]))
            .collect();
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}

/// Writes a table as `.sto`/`.mot` or CSV according to the extension.
pub fn write_table(path: &Path, table: &DataTable) -> Result<()> {
    if is_storage(path) {
        return crate::storage::write(path, table);
    }
    Ok(msk_formats::atomic::write_atomic_bytes(
        path,
        to_csv(table).as_bytes(),
    )?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trip_is_exact() {
        let mut t = DataTable::new("x.csv");
        t.push("a", vec![0.1, 1.0 / 3.0, -2.5e-12]);
        t.push("b", vec![1.0, 2.0, 3.0]);
        let back = parse_csv(Path::new("x.csv"), &to_csv(&t)).unwrap();
        assert_eq!(back, t);
    }

    #[test]
    fn bad_cell_names_line_and_column() {
        let e = parse_csv(Path::new("f.csv"), "a,b\n1,2\n3,x\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "f.csv:3: column 'b': expected a number, found 'x'"
        );
    }
}
