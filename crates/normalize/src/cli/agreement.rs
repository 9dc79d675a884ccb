//! Agreement subcommands: icc, trend (4.4.1, D-SI.7).

use super::{column, emit_text, load, pick_columns, OutputArgs};
use anyhow::{Context, Result};
use clap::Args;
use msk_normalize::icc::icc_a1;
use msk_normalize::report::{num, TextTable};
use msk_normalize::stats::{trend_through_origin, uncertainty_limit};
use std::path::PathBuf;

/// Arguments of `icc`.
#[derive(Debug, Args)]
pub struct IccArgs {
    /// Table with one row per target (e.g. task) and one column per rater (e.g. modelling approach).
    input: PathBuf,
    /// Rater columns; default: all but time.
    #[arg(long, value_delimiter = ',')]
    columns: Vec<String>,
    /// 1 - confidence level of the interval.
    #[arg(long, default_value_t = 0.05)]
    alpha: f64,
    #[command(flatten)]
    out: OutputArgs,
}

/// ICC(A,1).
pub fn icc(a: IccArgs) -> Result<()> {
    a.out.check(&[a.input.as_path()], &[])?;
    let t = load(&a.input)?;
    let cols = pick_columns(&t, &a.columns, &[])?;
    let raters = cols
        .iter()
        .map(|c| column(&t, c).map(<[f64]>::to_vec))
        .collect::<Result<Vec<_>>>()?;
    let i = icc_a1(&raters, a.alpha).with_context(|| format!("ICC of {}", a.input.display()))?;
    let mut tt = TextTable::new(&[
        "icc", "ci_low", "ci_high", "f", "df1", "df2", "p", "targets", "raters",
    ]);
    tt.row(vec![
        num(i.icc),
        num(i.ci_low),
        num(i.ci_high),
        num(i.f),
        num(i.df1),
        num(i.df2),
        num(i.p),
        i.n.to_string(),
        i.k.to_string(),
    ]);
    let notes = vec![
        format!("confidence level {} %", 100.0 * (1.0 - a.alpha)),
        format!("raters: {}", cols.join(", ")),
    ];
    emit_text(&a.out, &tt, "ICC(A,1)", "Intraclass correlation, single measure, absolute agreement, two-way random effects (McGraw and Wong 1996), as in thesis 4.4.1 (pingouin's ICC2, SPSS's two-way random absolute agreement single measures).", &[a.input.display().to_string()], &notes)
}

/// Arguments of `trend`.
#[derive(Debug, Args)]
pub struct TrendArgs {
    /// Table with the reference forces (x, e.g. Approach 2) and the compared forces (y columns).
    input: PathBuf,
    /// Reference column (x).
    #[arg(long)]
    x: String,
    /// Compared columns (y); default: all others but time.
    #[arg(long, value_delimiter = ',')]
    y: Vec<String>,
    /// Safety threshold for the uncertainty limit (e.g. 3400 N compression).
    #[arg(long, allow_negative_numbers = true)]
    threshold: Option<f64>,
    #[command(flatten)]
    out: OutputArgs,
}

/// Trends through the origin and the uncertainty limit.
pub fn trend(a: TrendArgs) -> Result<()> {
    a.out.check(&[a.input.as_path()], &[])?;
    let t = load(&a.input)?;
    let x = column(&t, &a.x)?;
    let ys = pick_columns(&t, &a.y, &[a.x.as_str()])?;
    let mut tt = TextTable::new(&[
        "column",
        "slope",
        "slope_stderr",
        "t_vs_1",
        "p_vs_1",
        "r_squared",
    ]);
    let mut slopes = Vec::new();
    for c in &ys {
        let r = trend_through_origin(x, column(&t, c)?)
            .with_context(|| format!("{}: trend of '{c}' on '{}'", a.input.display(), a.x))?;
        slopes.push(r.slope);
        tt.row(vec![
            c.clone(),
            num(r.slope),
            num(r.slope_stderr),
            num(r.t_vs_one),
            num(r.p_vs_one),
            num(r.r_squared),
        ]);
    }
    let mut notes = vec![
        "R² is uncentred (1 - SSE/Σy²), the usual figure for a zero-intercept trend line"
            .to_string(),
    ];
    if let Some(th) = a.threshold {
        let l = uncertainty_limit(th, &slopes)?;
        let max = slopes.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        notes.push(format!("uncertainty limit: {th} / {max} = {l}"));
        tt.row(vec![
            "uncertainty_limit".into(),
            num(l),
            String::new(),
            String::new(),
            String::new(),
            String::new(),
        ]);
    }
    emit_text(&a.out, &tt, "Linear trends y = ax", "Trend lines through the origin between forces of two approaches, slope tested against 1, and the uncertainty limit threshold / largest slope (thesis D-SI.6 and D-SI.7, e.g. 3400 N / 1.08 = 3148 N).", &[a.input.display().to_string()], &notes)
}
