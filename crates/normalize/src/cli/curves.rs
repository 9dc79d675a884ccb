//! Subcommands on curves over a cycle: timenorm, peaks, xcorr, dtw-mean.

use super::{column, emit_data, emit_text, load, pick_columns, OutputArgs};
use anyhow::{Context, Result};
use clap::Args;
use msk_normalize::dtw::dtw_mean_of_subjects;
use msk_normalize::io::DataTable;
use msk_normalize::plot::{plot_figure, plot_svg, Figure, Series, Style};
use msk_normalize::report::{num, TextTable};
use msk_normalize::timenorm::{cycle_peaks, percent_axis, relative_difference, resample};
use msk_normalize::xcorr::xcorr_peak;
use std::path::PathBuf;

/// Arguments of `timenorm`.
#[derive(Debug, Args)]
pub struct TimenormArgs {
    /// Input table with a time column (.sto/.mot or CSV).
    input: PathBuf,
    /// Number of points over the cycle (101 in chapter 4, 601 in chapter 6).
    #[arg(short = 'n', long, default_value_t = 101)]
    points: usize,
    /// Start of the cycle (0 %), in the time unit of the file; default: first time.
    #[arg(long, allow_negative_numbers = true)]
    start: Option<f64>,
    /// End of the cycle (100 %); default: last time.
    #[arg(long, allow_negative_numbers = true)]
    end: Option<f64>,
    /// Name of the time column.
    #[arg(long, default_value = "time")]
    time_column: String,
    /// Columns to normalize (comma separated); default: all.
    #[arg(long, value_delimiter = ',')]
    columns: Vec<String>,
    #[command(flatten)]
    out: OutputArgs,
    /// SVG plot of the normalized curves.
    #[arg(long)]
    plot: Option<PathBuf>,
}

/// Time normalization to N points.
pub fn timenorm(a: TimenormArgs) -> Result<()> {
    a.out
        .check(&[a.input.as_path()], &[("--plot", a.plot.as_deref())])?;
    let t = load(&a.input)?;
    let time = column(&t, &a.time_column)?;
    let cols = pick_columns(&t, &a.columns, &[a.time_column.as_str()])?;
    let start = a.start.unwrap_or(time.first().copied().unwrap_or(0.0));
    let end = a.end.unwrap_or(time.last().copied().unwrap_or(0.0));
    let mut out = DataTable::new(&a.input);
    out.in_degrees = t.in_degrees;
    // The percent axis takes the place of time, so a .sto output stays a
    // valid storage file with "time" running 0 to 100.
    out.push("time", percent_axis(a.points));
    for c in &cols {
        let v = resample(time, column(&t, c)?, start, end, a.points)
            .with_context(|| format!("{}: column '{c}'", a.input.display()))?;
        out.push(c.clone(), v);
    }
    if let Some(p) = &a.plot {
        // Spinal loads (compression, shear, resultant, force columns) are
        // in newtons and get the 3400 N NIOSH compression limit.
        let labels = &out.labels[1..];
        let loads = !labels.is_empty()
            && labels.iter().all(|l| {
                ["compression", "shear", "resultant", "force"]
                    .iter()
                    .any(|k| l.contains(k))
            });
        let mut figure = Figure::new(
            "Time-normalized cycle",
            "cycle (%)",
            if loads {
                "force (N)"
            } else {
                "value (units of the input columns)"
            },
        );
        for i in 1..out.columns.len() {
            figure.line(&out.labels[i], &out.columns[0], &out.columns[i]);
        }
        if labels.iter().any(|l| l.contains("compression")) {
            figure.hline("NIOSH limit 3400 N", 3400.0);
        }
        plot_figure(p, &figure)?;
    }
    let inputs = vec![format!(
        "{} from {start} to {end}, {} points",
        a.input.display(),
        a.points
    )];
    emit_data(&a.out, &out, "Time normalization", "Curves resampled linearly to N points over the cycle, 0 to 100 % (thesis 4.4.1 and 6.3.4.1); the time column holds percent of cycle.", &inputs, &[])
}

/// Arguments of `peaks`.
#[derive(Debug, Args)]
pub struct PeaksArgs {
    /// Time-normalized cycle (output of timenorm).
    input: PathBuf,
    /// Columns to analyse; default: all but time.
    #[arg(long, value_delimiter = ',')]
    columns: Vec<String>,
    /// Reference column for the relative difference of maxima (Eq. 4.11, "Approach 1").
    #[arg(long)]
    reference: Option<String>,
    #[command(flatten)]
    out: OutputArgs,
}

/// Signed extremes (max and min) per half and Eq. 4.11 (on the maxima).
pub fn peaks(a: PeaksArgs) -> Result<()> {
    a.out.check(&[a.input.as_path()], &[])?;
    let t = load(&a.input)?;
    let cols = pick_columns(&t, &a.columns, &[])?;
    let pct = percent_axis(t.rows());
    let context = |c: &str| format!("{}: column '{c}'", a.input.display());
    let reference = match &a.reference {
        Some(r) => Some(cycle_peaks(column(&t, r)?).with_context(|| context(r))?),
        None => None,
    };
    let mut tt = TextTable::new(&[
        "column",
        "max",
        "max_at_percent",
        "lifting_max",
        "lifting_at_percent",
        "lowering_max",
        "lowering_at_percent",
        "reldiff_lifting_percent",
        "reldiff_lowering_percent",
        "min",
        "min_at_percent",
        "lifting_min",
        "lifting_min_at_percent",
        "lowering_min",
        "lowering_min_at_percent",
    ]);
    for c in &cols {
        let p = cycle_peaks(column(&t, c)?).with_context(|| context(c))?;
        let (rl, rw) = match &reference {
            Some(r) => (
                num(relative_difference(p.lifting.value, r.lifting.value)?),
                num(relative_difference(p.lowering.value, r.lowering.value)?),
            ),
            None => (String::new(), String::new()),
        };
        tt.row(vec![
            c.clone(),
            num(p.whole.value),
            num(pct[p.whole.index]),
            num(p.lifting.value),
            num(pct[p.lifting.index]),
            num(p.lowering.value),
            num(pct[p.lowering.index]),
            rl,
            rw,
            num(p.whole_min.value),
            num(pct[p.whole_min.index]),
            num(p.lifting_min.value),
            num(pct[p.lifting_min.index]),
            num(p.lowering_min.value),
            num(pct[p.lowering_min.index]),
        ]);
    }
    let mut notes = vec![format!(
        "{} points: lifting = first {}, lowering = last {}; max and min are the signed extremes (a negative shear shows as its min)",
        t.rows(),
        t.rows() / 2,
        t.rows() / 2
    )];
    if let Some(r) = &a.reference {
        notes.push(format!(
            "relative difference = 100 (max - max of {r}) / max of {r}"
        ));
    }
    emit_text(&a.out, &tt, "Peaks and relative differences", "Maxima of the lifting and lowering halves of a normalized cycle and their relative difference against a reference, Eq. 4.11 of the thesis (4.4.1).", &[a.input.display().to_string()], &notes)
}

/// Arguments of `xcorr`.
#[derive(Debug, Args)]
pub struct XcorrArgs {
    /// Table holding x (and y unless --y-file is given).
    input: PathBuf,
    /// Column of the first curve (e.g. the implant average).
    #[arg(long)]
    x: String,
    /// Column of the second curve (e.g. a model average).
    #[arg(long)]
    y: String,
    /// Table holding y, when it is not in the first file.
    #[arg(long)]
    y_file: Option<PathBuf>,
    /// Largest lag considered (samples); default: all lags.
    #[arg(long)]
    max_lag: Option<usize>,
    #[command(flatten)]
    out: OutputArgs,
}

/// Normalized cross-correlation.
pub fn xcorr(a: XcorrArgs) -> Result<()> {
    a.out.check(
        &[Some(a.input.as_path()), a.y_file.as_deref()]
            .into_iter()
            .flatten()
            .collect::<Vec<_>>(),
        &[],
    )?;
    let tx = load(&a.input)?;
    let ty = match &a.y_file {
        Some(p) => load(p)?,
        None => tx.clone(),
    };
    let p = xcorr_peak(column(&tx, &a.x)?, column(&ty, &a.y)?, a.max_lag)
        .with_context(|| format!("cross-correlation of '{}' and '{}'", a.x, a.y))?;
    let mut tt = TextTable::new(&["x", "y", "coefficient", "lag", "at_zero_lag"]);
    tt.row(vec![
        a.x.clone(),
        a.y.clone(),
        num(p.coefficient),
        p.lag.to_string(),
        num(p.at_zero_lag),
    ]);
    emit_text(&a.out, &tt, "Cross-correlation", "Normalized cross-correlation as MATLAB's xcorr(x, y, 'coeff'), the coefficient of largest magnitude over lags (thesis 6.3.4.2).", &[a.input.display().to_string()], &[])
}

/// Arguments of `dtw-mean`.
#[derive(Debug, Args)]
pub struct DtwMeanArgs {
    /// One time-normalized table per subject; its columns are that subject's trials.
    #[arg(required = true)]
    subjects: Vec<PathBuf>,
    /// Trial columns to use in every file; default: all but time.
    #[arg(long, value_delimiter = ',')]
    columns: Vec<String>,
    #[command(flatten)]
    out: OutputArgs,
    /// SVG plot: trials in grey, the mean in colour.
    #[arg(long)]
    plot: Option<PathBuf>,
}

/// DTW average within subjects, then across subjects.
pub fn dtw_mean(a: DtwMeanArgs) -> Result<()> {
    a.out.check(
        &a.subjects.iter().map(|p| p.as_path()).collect::<Vec<_>>(),
        &[("--plot", a.plot.as_deref())],
    )?;
    let tables = a
        .subjects
        .iter()
        .map(|p| load(p))
        .collect::<Result<Vec<_>>>()?;
    let mut subjects = Vec::new();
    for t in &tables {
        let cols = pick_columns(t, &a.columns, &[])?;
        let trials = cols
            .iter()
            .map(|c| column(t, c).map(<[f64]>::to_vec))
            .collect::<Result<Vec<_>>>()?;
        subjects.push(trials);
    }
    let mean = dtw_mean_of_subjects(&subjects).context("DTW mean of the subjects' trials")?;
    let pct = percent_axis(mean.len());
    if let Some(p) = &a.plot {
        let mut series: Vec<Series> = subjects
            .iter()
            .flatten()
            .map(|c| Series {
                label: "trial",
                x: &pct,
                y: c,
                faint: true,
            })
            .collect();
        series.push(Series {
            label: "DTW mean",
            x: &pct,
            y: &mean,
            faint: false,
        });
        plot_svg(
            p,
            "DTW average curve",
            "cycle (%)",
            "value",
            &series,
            Style::Lines,
        )?;
    }
    let mut out = DataTable::new("dtw-mean");
    out.push("time", pct);
    out.push("dtw_mean", mean);
    let inputs: Vec<String> = a
        .subjects
        .iter()
        .zip(&subjects)
        .map(|(p, s)| format!("{} ({} trials)", p.display(), s.len()))
        .collect();
    emit_data(&a.out, &out, "DTW average curve", "Average curve by dynamic time warping: first within each subject, then across subjects (thesis 6.3.4.2, after Bender and Bergmann 2012); closest pairs merged first, time and amplitude averaged along the warping path.", &inputs, &[])
}
