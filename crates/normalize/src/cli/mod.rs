//! Command-line arguments and shared helpers of the binary.

mod agreement;
mod bodyweight;
mod collect;
mod curves;

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use msk_formats::atomic::write_atomic_bytes as write_atomic;
use msk_normalize::io::{read_table, write_table, DataTable};
use msk_normalize::report::{markdown, TextTable};
use std::path::{Path, PathBuf};

/// Normalization and statistics of spinal loads (thesis chapters 4 to 6).
///
/// Reads .sto/.mot or CSV tables (header row of column names), writes CSV
/// or .sto (chosen by the output extension; stdout when no output is
/// given), an optional Markdown report and SVG plot.
#[derive(Debug, Parser)]
#[command(name = "msk-normalize", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Time normalization: a curve to N points over a cycle, 0 to 100 % (4.4.1: 101 points; 6.3.4.1: 601).
    Timenorm(curves::TimenormArgs),
    /// Peaks per half of a normalized cycle (lifting: first N/2 points, lowering: last N/2) and the relative difference of maxima, Eq. 4.11.
    Peaks(curves::PeaksArgs),
    /// Fit y = ax (BWDN), y = ax + b (BWON), y = ax^b (BWPCN, nonlinear least squares) and its log-log form (C-SI.1), with R² and the significance of the regression.
    Fit(bodyweight::FitArgs),
    /// Apply a body-weight normalization: BWDN y/x, SDN y/y_standing, BWON (y - b)/x (b fixed or per instant from trunk flexion, table D.1, D-SI.4), BWPCN y/x^b.
    Apply(bodyweight::ApplyArgs),
    /// The success test of a normalization (5.3.2, tables C.1 to C.5): Pearson r between normalized force and body weight; successful when p >= 0.05.
    Test(bodyweight::TestArgs),
    /// ICC(A,1): two-way random effects, absolute agreement, single measure, 95 % CI (McGraw and Wong 1996; 4.4.1).
    Icc(agreement::IccArgs),
    /// Normalized cross-correlation, maximum over lags, as MATLAB's xcorr(x, y, 'coeff') (6.3.4.2).
    Xcorr(curves::XcorrArgs),
    /// Average curves by dynamic time warping: within each subject (one file each), then across subjects (6.3.4.2, Bender and Bergmann 2012).
    DtwMean(curves::DtwMeanArgs),
    /// Linear trends y = ax with the slope tested against 1 and the uncertainty limit threshold / largest slope (D-SI.6, D-SI.7).
    Trend(agreement::TrendArgs),
    /// Collect one column of many result files (one per subject and task, e.g. JRA of static tasks) into a subjects x tasks table for fit and test.
    Collect(collect::CollectArgs),
}

/// Output options shared by the subcommands.
#[derive(Debug, Args)]
pub struct OutputArgs {
    /// Result file (.csv, or .sto/.mot for curves); stdout when absent.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Also write a short Markdown report here.
    #[arg(long)]
    report: Option<PathBuf>,
}

impl OutputArgs {
    /// Refuse, before computing, an output (`--output`, `--report`, the
    /// `others` such as `--plot`) that is one of the run's `inputs`.
    pub fn check(&self, inputs: &[&Path], others: &[(&str, Option<&Path>)]) -> Result<()> {
        let inputs: Vec<(&str, &Path)> = inputs.iter().map(|&p| ("file", p)).collect();
        let outputs: Vec<(&str, &Path)> = [
            ("--output", self.output.as_deref()),
            ("--report", self.report.as_deref()),
        ]
        .into_iter()
        .chain(others.iter().copied())
        .filter_map(|(flag, p)| p.map(|p| (flag, p)))
        .collect();
        msk_cli::check_outputs(&inputs, &outputs)?;
        Ok(())
    }
}

/// Dispatches a parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Timenorm(a) => curves::timenorm(a),
        Command::Peaks(a) => curves::peaks(a),
        Command::Fit(a) => bodyweight::fit(a),
        Command::Apply(a) => bodyweight::apply(a),
        Command::Test(a) => bodyweight::test(a),
        Command::Icc(a) => agreement::icc(a),
        Command::Xcorr(a) => curves::xcorr(a),
        Command::DtwMean(a) => curves::dtw_mean(a),
        Command::Trend(a) => agreement::trend(a),
        Command::Collect(a) => collect::collect(a),
    }
}

/// Reads a table, naming the file in any error.
pub fn load(path: &Path) -> Result<DataTable> {
    read_table(path).with_context(|| format!("reading table {}", path.display()))
}

/// A column of a table, with the file named in the error.
pub fn column<'a>(t: &'a DataTable, name: &str) -> Result<&'a [f64]> {
    Ok(t.column(name)?)
}

/// The columns to analyse (the library's [`msk_normalize::apply::pick_columns`]).
pub fn pick_columns(t: &DataTable, named: &[String], exclude: &[&str]) -> Result<Vec<String>> {
    Ok(msk_normalize::apply::pick_columns(t, named, exclude)?)
}

/// Writes a result table (CSV to a file or stdout) and the optional report.
/// All outputs are computed before anything is written.
pub fn emit_text(
    out: &OutputArgs,
    table: &TextTable,
    title: &str,
    thesis: &str,
    inputs: &[String],
    notes: &[String],
) -> Result<()> {
    let report = out
        .report
        .as_ref()
        .map(|_| markdown(title, thesis, inputs, notes, table));
    match &out.output {
        Some(p) => write_atomic(p, table.to_csv().as_bytes())
            .map_err(msk_normalize::NormalizeError::from)?,
        None => msk_cli::print(&table.to_csv())?,
    }
    if let (Some(p), Some(r)) = (&out.report, report) {
        write_atomic(p, r.as_bytes()).map_err(msk_normalize::NormalizeError::from)?;
    }
    Ok(())
}

/// Writes a data table (CSV or .sto by extension, CSV to stdout) and the optional report.
pub fn emit_data(
    out: &OutputArgs,
    table: &DataTable,
    title: &str,
    thesis: &str,
    inputs: &[String],
    notes: &[String],
) -> Result<()> {
    match &out.output {
        Some(p) => write_table(p, table)?,
        None => msk_cli::print(&msk_normalize::io::to_csv(table))?,
    }
    if let Some(p) = &out.report {
        let r = markdown(
            title,
            thesis,
            inputs,
            notes,
            &msk_normalize::report::from_data(table),
        );
        write_atomic(p, r.as_bytes()).map_err(msk_normalize::NormalizeError::from)?;
    }
    Ok(())
}
