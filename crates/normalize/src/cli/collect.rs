//! `collect`: one value from each of many result files into a subjects by
//! tasks table, the input of `fit` and `test` (study 3: one JRA file per
//! body mass and flexion task, one table per lumbar level).

use super::{emit_data, load, OutputArgs};
use anyhow::{Context, Result};
use clap::Args;
use msk_normalize::io::DataTable;
use msk_normalize::NormalizeError;
use std::path::PathBuf;

/// Arguments of `collect`.
#[derive(Debug, Args)]
pub struct CollectArgs {
    /// Result files (.sto/.mot or CSV), row by row: the first row's tasks,
    /// then the second row's, ... (rows x tasks files). Each has one data
    /// row (a static task), whose value in --column is taken.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// The column taken from every file.
    #[arg(long)]
    column: String,
    /// Name of the row variable (the first output column).
    #[arg(long, default_value = "bw")]
    x: String,
    /// The row variable's values, one per row (e.g. body weights in N).
    #[arg(
        long,
        value_delimiter = ',',
        required = true,
        allow_negative_numbers = true
    )]
    rows: Vec<f64>,
    /// Task names, one output column each.
    #[arg(long, value_delimiter = ',', required = true)]
    tasks: Vec<String>,
    #[command(flatten)]
    out: OutputArgs,
}

/// Builds the table: column `x` with the row values, then one column per task.
pub fn collect(a: CollectArgs) -> Result<()> {
    let inputs: Vec<&std::path::Path> = a.inputs.iter().map(|p| p.as_path()).collect();
    a.out.check(&inputs, &[])?;
    let (nr, nt) = (a.rows.len(), a.tasks.len());
    if a.inputs.len() != nr * nt {
        anyhow::bail!(NormalizeError::InvalidInput {
            what: "collect".to_string(),
            message: format!(
                "{} files for {nr} rows x {nt} tasks (need {})",
                a.inputs.len(),
                nr * nt
            ),
        });
    }
    if a.tasks.iter().any(|t| t == &a.x) {
        anyhow::bail!(NormalizeError::InvalidInput {
            what: "collect".to_string(),
            message: format!("a task is named like the row column '{}'", a.x),
        });
    }
    let mut columns = vec![vec![0.0; nr]; nt];
    for (k, path) in a.inputs.iter().enumerate() {
        let t = load(path)?;
        if t.rows() != 1 {
            anyhow::bail!(NormalizeError::InvalidInput {
                what: path.display().to_string(),
                message: format!("{} data rows; a static task has one", t.rows()),
            });
        }
        let v = t
            .column(&a.column)
            .with_context(|| format!("{}: column '{}'", path.display(), a.column))?[0];
        columns[k % nt][k / nt] = v;
    }
    let mut table = DataTable::new("collect");
    table.push(a.x.clone(), a.rows.clone());
    for (name, values) in a.tasks.iter().zip(columns) {
        table.push(name.clone(), values);
    }
    let notes = vec![format!("column '{}' of {} files", a.column, a.inputs.len())];
    emit_data(
        &a.out,
        &table,
        "Collected results",
        "One value per subject and task, the layout of tables C.1 to C.5 before normalization (thesis 5.3.2).",
        &[],
        &notes,
    )
}
