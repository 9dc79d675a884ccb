//! Short Markdown reports: a title, what the thesis calls the analysis,
//! the inputs, and the result table.

use crate::io::DataTable;

/// A result table with text cells (labels, numbers, verdicts).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TextTable {
    /// Column headers.
    pub header: Vec<String>,
    /// Rows of cells, each as long as the header.
    pub rows: Vec<Vec<String>>,
}

impl TextTable {
    /// A table with the given headers and no rows.
    pub fn new(header: &[&str]) -> Self {
        TextTable {
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Appends a row.
    pub fn row(&mut self, cells: Vec<String>) {
        self.rows.push(cells);
    }

    /// CSV text (cells containing commas are quoted).
    pub fn to_csv(&self) -> String {
        let cell = |c: &String| {
            if c.contains(',') {
                format!("\"{c}\"")
            } else {
                c.clone()
            }
        };
        let mut s = self.header.iter().map(cell).collect::<Vec<_>>().join(",");
        s.push('\n');
        for r in &self.rows {
            s.push_str(&r.iter().map(cell).collect::<Vec<_>>().join(","));
            s.push('\n');
        }
        s
    }

    /// A Markdown table.
    pub fn to_markdown(&self) -> String {
        let mut s = format!("| {} |\n", self.header.join(" | "));
        s.push_str(&format!("|{}\n", "---|".repeat(self.header.len())));
        for r in &self.rows {
            s.push_str(&format!("| {} |\n", r.join(" | ")));
        }
        s
    }
}

/// Shortest round-trip text of a number, in exponent form when very small
/// or very large (p-values would otherwise print dozens of zeros).
pub fn num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && (v.abs() < 1e-4 || v.abs() >= 1e15) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// A Markdown report: title, thesis reference, inputs, notes and the table.
pub fn markdown(
    title: &str,
    thesis: &str,
    inputs: &[String],
    notes: &[String],
    table: &TextTable,
) -> String {
    let mut s = format!("# {title}\n\n{thesis}\n\n## Inputs\n\n");
    for i in inputs {
        s.push_str(&format!("- {i}\n"));
    }
    if !notes.is_empty() {
        s.push_str("\n## Notes\n\n");
        for n in notes {
            s.push_str(&format!("- {n}\n"));
        }
    }
    s.push_str("\n## Results\n\n");
    s.push_str(&table.to_markdown());
    s
}

/// A text table of a data table (for reporting curves).
pub fn from_data(t: &DataTable) -> TextTable {
    let mut tt = TextTable {
        header: t.labels.clone(),
        rows: Vec::new(),
    };
    for r in 0..t.rows() {
        tt.row(t.columns.iter().map(|c| num(c[r])).collect());
    }
    tt
}
