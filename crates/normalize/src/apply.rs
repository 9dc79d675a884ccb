//! Body-weight normalization of a table of forces (thesis 5.3.2, D-SI.4):
//! one technique applied to chosen columns, as `msk-normalize apply` and
//! in-process chains (the Monte Carlo stage) use it. Reading the input
//! tables, the offset table and writing the result belong to the caller.

use crate::bodyweight::{bwdn, bwon, bwon_per_instant, bwpcn, sdn};
use crate::io::DataTable;
use crate::table::{OffsetTable, OutOfRange};
use crate::{NormalizeError, Result};

/// A normalization technique of chapter 5.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Technique {
    /// BW Division Normalization, y / x.
    Bwdn,
    /// Standing Division Normalization, y / y_standing.
    Sdn,
    /// BW Offset Normalization, (y - b) / x.
    Bwon,
    /// BW Power Curve Normalization, y / x^b.
    Bwpcn,
}

/// What to normalize and with which coefficients.
#[derive(Debug, Clone, Copy)]
pub struct ApplyOptions<'a> {
    /// The technique.
    pub technique: Technique,
    /// Force columns; empty: every column but time and the columns used below.
    pub columns: &'a [String],
    /// The subject's body weight (N), for a time series.
    pub bw: Option<f64>,
    /// The column holding each row's body weight (N), one row per subject.
    pub bw_column: Option<&'a str>,
    /// Coefficient b (BWON offset in N, BWPCN exponent).
    pub b: Option<f64>,
    /// BWON per instant: the offset table and the table holding the trunk
    /// flexion (degrees) at the forces' instants (the input if `None`).
    pub offsets: Option<(&'a OffsetTable, Option<&'a DataTable>)>,
    /// The trunk-flexion column (degrees, forward flexion positive as in
    /// the offset table) the offsets are looked up at.
    pub flexion_column: Option<&'a str>,
    /// The flexion column has forward flexion negative (a body-kinematics
    /// orientation): its values are negated first. A column mostly
    /// negative without this is refused, naming the option.
    pub flexion_negate: bool,
    /// Hold the table's end values outside its angles (else an error).
    pub clamp: bool,
    /// SDN: the column of standing forces (one row per subject).
    pub standing_column: Option<&'a str>,
    /// SDN: the subject's standing force (N), for a time series.
    pub standing: Option<f64>,
}

/// The normalized table and the body weights used, one per row.
#[derive(Debug, Clone)]
pub struct Applied {
    /// `time` (when the input has it) and the normalized columns.
    pub table: DataTable,
    /// Body weight per row (ones for SDN without a body weight).
    pub bw: Vec<f64>,
}

fn context(what: String) -> impl FnOnce(NormalizeError) -> NormalizeError {
    move |e| NormalizeError::Context {
        context: what,
        error: Box::new(e),
    }
}

/// The columns to analyse: those `named`, or every column of `t` but
/// `time` and `exclude`.
pub fn pick_columns(t: &DataTable, named: &[String], exclude: &[&str]) -> Result<Vec<String>> {
    let cols = if named.is_empty() {
        t.data_labels(exclude)
    } else {
        for n in named {
            t.column(n)?;
        }
        named.to_vec()
    };
    if cols.is_empty() {
        return Err(NormalizeError::InvalidInput {
            what: t.source.display().to_string(),
            message: "no data columns to analyse".into(),
        });
    }
    Ok(cols)
}

/// Normalize the columns of `t` as `o` says.
pub fn apply(t: &DataTable, o: &ApplyOptions) -> Result<Applied> {
    let used: Vec<&str> = [o.bw_column, o.standing_column, o.flexion_column]
        .into_iter()
        .flatten()
        .collect();
    let cols = pick_columns(t, o.columns, &used)?;
    let rows = t.rows();
    let bw: Vec<f64> = match (o.bw_column, o.bw) {
        (Some(c), _) => t.column(c)?.to_vec(),
        (None, Some(v)) => {
            if !(v.is_finite() && v > 0.0) {
                return Err(NormalizeError::InvalidInput {
                    what: "--bw".into(),
                    message: format!("body weight must be a positive number of newtons, got {v}"),
                });
            }
            vec![v; rows]
        }
        (None, None) if o.technique == Technique::Sdn => vec![1.0; rows],
        (None, None) => {
            return Err(NormalizeError::InvalidInput {
                what: "apply".into(),
                message: "give the body weight: --bw N or --bw-column NAME".into(),
            })
        }
    };
    let offsets: Option<Vec<f64>> = match (o.offsets, o.technique) {
        (Some((table, flexion)), Technique::Bwon) => {
            let ft = flexion.unwrap_or(t);
            let fc = o
                .flexion_column
                .ok_or_else(|| NormalizeError::InvalidInput {
                    what: "apply --table".into(),
                    message: "needs --flexion-column (trunk flexion in degrees)".into(),
                })?;
            let sign = if o.flexion_negate { -1.0 } else { 1.0 };
            let angles: Vec<f64> = ft.column(fc)?.iter().map(|v| sign * v).collect();
            let negative = angles.iter().filter(|&&v| v < 0.0).count();
            if 2 * negative > angles.len() {
                return Err(NormalizeError::InvalidInput {
                    what: format!("{}: column '{fc}'", ft.source.display()),
                    message: format!(
                        "{negative} of {} flexion angles are negative; the offset table takes forward flexion as positive degrees (a body-kinematics orientation has it negative: {} --flexion-negate)",
                        angles.len(),
                        if o.flexion_negate { "drop" } else { "pass" }
                    ),
                });
            }
            let (lo, hi) = (table.angles[0], table.angles[table.angles.len() - 1]);
            let outside = angles.iter().filter(|&&v| v < lo || v > hi).count();
            if o.clamp && outside > 0 {
                eprintln!(
                    "msk-normalize: warning: {}: column '{fc}': {outside} of {} angles outside the table ({lo} to {hi} deg) held at the table's ends (--clamp)",
                    ft.source.display(),
                    angles.len()
                );
            }
            let angles = angles.as_slice();
            if angles.len() != rows {
                return Err(NormalizeError::LengthMismatch {
                    what: format!("forces in {} and flexion '{fc}'", t.source.display()),
                    left: rows,
                    right: angles.len(),
                });
            }
            let policy = if o.clamp {
                OutOfRange::Clamp
            } else {
                OutOfRange::Error
            };
            Some(
                table
                    .offsets_at(angles, policy)
                    .map_err(context(format!("offsets for flexion column '{fc}'")))?,
            )
        }
        (Some(_), _) => {
            return Err(NormalizeError::InvalidInput {
                what: "apply --table".into(),
                message: "an offset table only applies to --method bwon".into(),
            })
        }
        (None, _) => None,
    };
    let need_b = || {
        o.b.ok_or_else(|| NormalizeError::InvalidInput {
            what: "apply".into(),
            message: "BWON and BWPCN need --b (or --table for BWON)".into(),
        })
    };
    let mut out = DataTable::new(&t.source);
    if let Ok(time) = t.column("time") {
        out.push("time", time.to_vec());
    }
    for c in &cols {
        let y = t.column(c)?;
        let ctx = || context(format!("{}: normalizing column '{c}'", t.source.display()));
        let v = match o.technique {
            Technique::Bwdn => bwdn(y, &bw).map_err(ctx())?,
            Technique::Sdn => {
                let s: Vec<f64> = match (o.standing_column, o.standing) {
                    (Some(sc), _) => t.column(sc)?.to_vec(),
                    (None, Some(v)) => vec![v; rows],
                    _ => {
                        return Err(NormalizeError::InvalidInput {
                            what: "apply --method sdn".into(),
                            message: "needs --standing-column or --standing".into(),
                        })
                    }
                };
                sdn(y, &s).map_err(ctx())?
            }
            Technique::Bwon => match &offsets {
                Some(b) if o.bw_column.is_none() => bwon_per_instant(y, bw[0], b).map_err(ctx())?,
                Some(b) => y
                    .iter()
                    .zip(b)
                    .zip(&bw)
                    .map(|((y, b), x)| (y - b) / x)
                    .collect(),
                None => bwon(y, &bw, need_b()?).map_err(ctx())?,
            },
            Technique::Bwpcn => bwpcn(y, &bw, need_b()?).map_err(ctx())?,
        };
        out.push(c.clone(), v);
    }
    Ok(Applied { table: out, bw })
}
