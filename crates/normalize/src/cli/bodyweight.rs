//! Body-weight subcommands: fit, apply, test (chapter 5, C-SI.1, D-SI.4).

use super::{column, emit_data, emit_text, load, pick_columns, OutputArgs};
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use msk_normalize::apply::{Applied, ApplyOptions};
use msk_normalize::bodyweight::{normalize_and_test, Method};
use msk_normalize::fit::{power_fit, power_fit_loglog};
use msk_normalize::plot::{plot_svg, Series, Style};
use msk_normalize::report::{num, TextTable};
use msk_normalize::stats::{linregress, trend_through_origin};
use msk_normalize::table::OffsetTable;
use std::path::PathBuf;

/// Models fitted by `fit`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Model {
    /// y = a x (the BWDN assumption).
    Origin,
    /// y = a x + b (BWON).
    Linear,
    /// y = a x^b by nonlinear least squares (BWPCN).
    Power,
    /// y = a x^b by the log-log method (C-SI.1).
    Loglog,
    /// All of the above.
    All,
}

/// Arguments of `fit`.
#[derive(Debug, Args)]
pub struct FitArgs {
    /// Table with one row per subject: a body-weight column and force columns (e.g. one per task).
    input: PathBuf,
    /// Body-weight column (N).
    #[arg(long, default_value = "bw")]
    x: String,
    /// Force columns; default: all others.
    #[arg(long, value_delimiter = ',')]
    y: Vec<String>,
    /// Model to fit.
    #[arg(long, value_enum, default_value_t = Model::All)]
    model: Model,
    #[command(flatten)]
    out: OutputArgs,
}

/// Fits of force against body weight.
pub fn fit(a: FitArgs) -> Result<()> {
    a.out.check(&[a.input.as_path()], &[])?;
    let t = load(&a.input)?;
    let x = column(&t, &a.x)?;
    let ys = pick_columns(&t, &a.y, &[a.x.as_str()])?;
    let mut tt = TextTable::new(&[
        "column",
        "model",
        "a",
        "b",
        "r_squared",
        "p",
        "a_stderr",
        "b_stderr",
    ]);
    let want = |m: Model| a.model == m || a.model == Model::All;
    for c in &ys {
        let y = column(&t, c)?;
        let ctx = || {
            format!(
                "{}: fitting column '{c}' against '{}'",
                a.input.display(),
                a.x
            )
        };
        if want(Model::Origin) {
            let f = trend_through_origin(x, y).with_context(ctx)?;
            tt.row(vec![
                c.clone(),
                "y=ax".into(),
                num(f.slope),
                String::new(),
                num(f.r_squared),
                String::new(),
                num(f.slope_stderr),
                String::new(),
            ]);
        }
        if want(Model::Linear) {
            let f = linregress(x, y).with_context(ctx)?;
            tt.row(vec![
                c.clone(),
                "y=ax+b".into(),
                num(f.slope),
                num(f.intercept),
                num(f.r_squared),
                num(f.p),
                num(f.slope_stderr),
                num(f.intercept_stderr),
            ]);
        }
        if want(Model::Power) {
            let f = power_fit(x, y).with_context(ctx)?;
            tt.row(vec![
                c.clone(),
                "y=ax^b".into(),
                num(f.a),
                num(f.b),
                num(f.r_squared),
                num(f.p),
                num(f.a_stderr),
                num(f.b_stderr),
            ]);
        }
        if want(Model::Loglog) {
            let f = power_fit_loglog(x, y).with_context(ctx)?;
            tt.row(vec![
                c.clone(),
                "ln y=ln a+b ln x".into(),
                num(f.a),
                num(f.b),
                num(f.r_squared),
                num(f.p),
                String::new(),
                String::new(),
            ]);
        }
    }
    let notes = vec![
        "y=ax: R² is uncentred (1 - SSE/Σy²), no p (no intercept to compare with)".to_string(),
        "p: significance of the regression (t test of the slope; F test for the power curve)"
            .to_string(),
        "log-log: R² and p are those of the regression of ln y on ln x".to_string(),
    ];
    emit_text(&a.out, &tt, "Normalization fits", "Fits of spinal force (y) against body weight (x) for the normalizations of chapter 5.3.2: y = ax (BWDN), y = ax + b (BWON), y = ax^b (BWPCN, nonlinear least squares, and the log-log method of C-SI.1).", &[a.input.display().to_string()], &notes)
}

/// Normalization techniques on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Technique {
    /// BW Division Normalization, y / x.
    Bwdn,
    /// Standing Division Normalization, y / y_standing.
    Sdn,
    /// BW Offset Normalization, (y - b) / x.
    Bwon,
    /// BW Power Curve Normalization, y / x^b.
    Bwpcn,
}

/// Arguments of `apply`.
#[derive(Debug, Args)]
pub struct ApplyArgs {
    /// Forces: a time series of one subject (.sto/CSV) or one row per subject.
    input: PathBuf,
    /// Technique.
    #[arg(long, value_enum)]
    method: Technique,
    /// Force columns to normalize; default: all but time and the columns used below.
    #[arg(long, value_delimiter = ',')]
    columns: Vec<String>,
    /// Body weight of the subject (N), for a time series.
    #[arg(long, conflicts_with = "bw_column", allow_negative_numbers = true)]
    bw: Option<f64>,
    /// Column holding each row's body weight (N), for one row per subject.
    #[arg(long)]
    bw_column: Option<String>,
    /// Coefficient b (BWON offset in N, or BWPCN exponent).
    #[arg(long, allow_negative_numbers = true)]
    b: Option<f64>,
    /// BWON per instant: offset table, `d1` (thesis table D.1, L1/L2) or a CSV with columns angle,b.
    #[arg(long, conflicts_with = "b")]
    table: Option<String>,
    /// Table with the trunk flexion angle (degrees) at the same instants as the forces; default: the input.
    #[arg(long)]
    flexion_file: Option<PathBuf>,
    /// Column of trunk flexion in degrees, forward flexion positive as in
    /// the offset table. A body-kinematics orientation (the T1 or torso
    /// rotation about z) has forward flexion negative: pass --flexion-negate.
    #[arg(long)]
    flexion_column: Option<String>,
    /// The flexion column has forward flexion negative (a body-kinematics
    /// orientation): its values are negated before the table is read.
    #[arg(long)]
    flexion_negate: bool,
    /// Hold the end values of the table for angles outside it (default:
    /// error); the number of rows held is reported.
    #[arg(long)]
    clamp: bool,
    /// SDN: column of standing forces (one row per subject).
    #[arg(long, conflicts_with = "standing")]
    standing_column: Option<String>,
    /// SDN: the subject's standing force (N), for a time series.
    #[arg(long, allow_negative_numbers = true)]
    standing: Option<f64>,
    #[command(flatten)]
    out: OutputArgs,
    /// SVG plot of raw and normalized values.
    #[arg(long)]
    plot: Option<PathBuf>,
}

fn load_offset_table(spec: &str) -> Result<OffsetTable> {
    if let Some(t) = OffsetTable::builtin(spec) {
        return Ok(t);
    }
    let path = PathBuf::from(spec);
    let t = load(&path).with_context(|| {
        format!("'{spec}' is neither a built-in table (d1) nor a readable file")
    })?;
    let angles = column(&t, "angle")?.to_vec();
    let b = column(&t, "b")?.to_vec();
    Ok(OffsetTable::new(spec, angles, b)?)
}

/// Applies one normalization.
pub fn apply(a: ApplyArgs) -> Result<()> {
    a.out.check(
        &[Some(a.input.as_path()), a.flexion_file.as_deref()]
            .into_iter()
            .flatten()
            .collect::<Vec<_>>(),
        &[("--plot", a.plot.as_deref())],
    )?;
    let t = load(&a.input)?;
    let table = a.table.as_deref().map(load_offset_table).transpose()?;
    let flexion = match (&table, &a.flexion_file) {
        (Some(_), Some(p)) => Some(load(p)?),
        _ => None,
    };
    let options = ApplyOptions {
        technique: match a.method {
            Technique::Bwdn => msk_normalize::apply::Technique::Bwdn,
            Technique::Sdn => msk_normalize::apply::Technique::Sdn,
            Technique::Bwon => msk_normalize::apply::Technique::Bwon,
            Technique::Bwpcn => msk_normalize::apply::Technique::Bwpcn,
        },
        columns: &a.columns,
        bw: a.bw,
        bw_column: a.bw_column.as_deref(),
        b: a.b,
        offsets: table.as_ref().map(|t| (t, flexion.as_ref())),
        flexion_column: a.flexion_column.as_deref(),
        flexion_negate: a.flexion_negate,
        clamp: a.clamp,
        standing_column: a.standing_column.as_deref(),
        standing: a.standing,
    };
    let Applied { table: out, bw } = msk_normalize::apply::apply(&t, &options)?;
    if let Some(p) = &a.plot {
        let x: Vec<f64> = match t.column("time") {
            Ok(time) => time.to_vec(),
            Err(_) => bw.clone(),
        };
        let mut series = Vec::new();
        let start = usize::from(out.labels.first().is_some_and(|l| l == "time"));
        for i in start..out.columns.len() {
            series.push(Series {
                label: &out.labels[i],
                x: &x,
                y: &out.columns[i],
                faint: false,
            });
        }
        plot_svg(
            p,
            &format!("{:?} normalized", a.method).to_uppercase(),
            if start == 1 {
                "time"
            } else {
                "body weight (N)"
            },
            "normalized force",
            &series,
            if start == 1 {
                Style::Lines
            } else {
                Style::Points
            },
        )?;
    }
    let mut notes = vec![];
    if let Some(spec) = &a.table {
        notes.push(format!("b per instant from table {spec}, linear within the 10-degree range containing the flexion angle (D-SI.4)"));
    }
    emit_data(&a.out, &out, "Body-weight normalization", "Spinal forces normalized by BWDN (y/x), SDN (y/y_standing), BWON ((y - b)/x) or BWPCN (y/x^b), thesis 5.3.2 and D-SI.4.", &[a.input.display().to_string()], &notes)
}

/// Arguments of `test`.
#[derive(Debug, Args)]
pub struct TestArgs {
    /// Table with one row per subject: body weight and force columns (e.g. one per flexion task).
    input: PathBuf,
    /// Body-weight column (N).
    #[arg(long, default_value = "bw")]
    x: String,
    /// Force columns; default: all others (except --standing).
    #[arg(long, value_delimiter = ',')]
    y: Vec<String>,
    /// Column of standing forces for SDN (e.g. Flex 0); SDN is skipped without it.
    #[arg(long)]
    standing: Option<String>,
    #[command(flatten)]
    out: OutputArgs,
    /// SVG plot of the normalized values against body weight (first force column).
    #[arg(long)]
    plot: Option<PathBuf>,
}

/// The success test for every technique, as tables C.1 to C.5.
pub fn test(a: TestArgs) -> Result<()> {
    a.out
        .check(&[a.input.as_path()], &[("--plot", a.plot.as_deref())])?;
    let t = load(&a.input)?;
    let x = column(&t, &a.x)?;
    let mut exclude = vec![a.x.as_str()];
    if a.y.is_empty() {
        if let Some(s) = &a.standing {
            exclude.push(s.as_str());
        }
    }
    let ys = pick_columns(&t, &a.y, &exclude)?;
    let standing = match &a.standing {
        Some(s) => Some(column(&t, s)?),
        None => None,
    };
    let mut methods = vec![Method::Raw, Method::Bwdn];
    if standing.is_some() {
        methods.push(Method::Sdn);
    }
    methods.extend([Method::Bwon, Method::Bwpcn, Method::BwpcnLogLog]);
    let mut tt = TextTable::new(&["column", "method", "coefficient_b", "r", "p", "successful"]);
    let mut plotted: Vec<(String, Vec<f64>)> = Vec::new();
    for (k, c) in ys.iter().enumerate() {
        let y = column(&t, c)?;
        for &m in &methods {
            let o = normalize_and_test(m, x, y, standing)
                .with_context(|| format!("{}: {} of column '{c}'", a.input.display(), m.name()));
            match o {
                Ok(o) => {
                    tt.row(vec![
                        c.clone(),
                        m.name().into(),
                        o.coefficient.map(num).unwrap_or_default(),
                        num(o.correlation.r),
                        num(o.correlation.p),
                        if o.success { "yes" } else { "no" }.into(),
                    ]);
                    if k == 0 {
                        plotted.push((m.name().to_string(), o.normalized));
                    }
                }
                // SDN of the standing column itself is constant: N/A, as in table C.1.
                Err(_) if m == Method::Sdn && a.standing.as_deref() == Some(c.as_str()) => {
                    tt.row(vec![
                        c.clone(),
                        m.name().into(),
                        String::new(),
                        "N/A".into(),
                        "N/A".into(),
                        "N/A".into(),
                    ]);
                }
                Err(e) => return Err(e),
            }
        }
    }
    if let Some(p) = &a.plot {
        // Scale each technique to its mean so raw newtons and ratios share an axis.
        let scaled: Vec<(String, Vec<f64>)> = plotted
            .iter()
            .map(|(n, v)| {
                let m = v.iter().sum::<f64>() / v.len() as f64;
                (n.clone(), v.iter().map(|x| x / m).collect())
            })
            .collect();
        let series: Vec<Series> = scaled
            .iter()
            .map(|(n, v)| Series {
                label: n,
                x,
                y: v,
                faint: false,
            })
            .collect();
        plot_svg(
            p,
            &format!("{}: normalized / mean against body weight", ys[0]),
            "body weight (N)",
            "value / mean",
            &series,
            Style::Points,
        )?;
    }
    let notes = vec![
        "successful: no significant Pearson correlation with body weight (p >= 0.05)".to_string(),
        "BWON and BWPCN fit their coefficient b to the same data (y = ax + b; y = ax^b by nonlinear least squares, or by the log-log method)".to_string(),
    ];
    emit_text(&a.out, &tt, "Success test of body-weight normalizations", "Pearson correlation between normalized spinal forces and body weight; a normalization is unsuccessful when p < 0.05 (thesis 5.3.2, tables C.1 to C.5).", &[a.input.display().to_string()], &notes)
}
