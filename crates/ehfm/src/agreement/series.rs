//! The approaches' joint reactions on a task: which column a quantity
//! is, the joints a file has, the segments of the handling phase, and the
//! frames the approaches share.

use std::path::{Path, PathBuf};

use msk_formats::Table;

use crate::compare::{column, resultant_column};
use crate::EhfmError;

/// Two approaches' frames are the same instant when their times differ by
/// less than this (s); the fixtures' frames are 5 to 10 ms apart.
const TIME_TOLERANCE: f64 = 1e-6;

/// Which reaction of a joint is compared.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// The force magnitude, `<joint>_on_<body>_in_<frame>_resultant`
    /// (thesis 4.4.1's "resultant force").
    Resultant,
    /// The compression, `<joint>_compression` (the quantity the 3400 N
    /// limit of D-SI.7 bounds).
    Compression,
}

impl Quantity {
    /// Its name in the tables.
    pub fn name(self) -> &'static str {
        match self {
            Self::Resultant => "resultant",
            Self::Compression => "compression",
        }
    }

    /// Its column of `table`, which was read from `path`.
    pub fn column(self, table: &Table, joint: &str, path: &Path) -> Result<Vec<f64>, EhfmError> {
        match self {
            Self::Compression => column(table, &format!("{joint}_compression"), path),
            Self::Resultant => resultant_column(table, joint, path),
        }
    }
}

/// The joints with a resultant column in `table`, in column order.
pub fn joints_in(table: &Table) -> Vec<String> {
    table
        .labels
        .iter()
        .filter(|l| l.ends_with("_resultant"))
        .filter_map(|l| l.split_once("_on_").map(|(j, _)| j.to_owned()))
        .collect()
}

/// Part of the handling phase a trend line is fitted over.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Segment {
    /// The whole window.
    Cycle,
    /// Before the window's midpoint.
    Lifting,
    /// After the window's midpoint.
    Lowering,
}

/// The three segments, in table order.
pub const SEGMENTS: [Segment; 3] = [Segment::Cycle, Segment::Lifting, Segment::Lowering];

impl Segment {
    /// Its name in the tables.
    pub fn name(self) -> &'static str {
        match self {
            Self::Cycle => "cycle",
            Self::Lifting => "lifting",
            Self::Lowering => "lowering",
        }
    }

    /// Whether time `t` of `window` belongs to it.
    pub fn contains(self, t: f64, window: [f64; 2]) -> bool {
        let mid = 0.5 * (window[0] + window[1]);
        match self {
            Self::Cycle => true,
            Self::Lifting => t < mid,
            Self::Lowering => t > mid,
        }
    }
}

/// One approach's joint reactions on a task.
#[derive(Debug, Clone)]
pub struct ApproachReactions {
    /// Approach number (1 to 5).
    pub approach: u8,
    /// Its `msk-jra --resultant --decompose` output.
    pub jra: Table,
    /// Where `jra` came from (for errors).
    pub path: PathBuf,
}

/// The approaches' joint reactions on one task.
#[derive(Debug, Clone)]
pub struct TaskReactions {
    /// Task (trial) name.
    pub trial: String,
    /// One entry per approach, in the same approach order for every task.
    pub runs: Vec<ApproachReactions>,
}

/// A task's rows paired across approaches: `rows[run][i]` is the row of
/// run `run` at `time[i]`.
pub(super) struct Aligned {
    pub(super) window: [f64; 2],
    pub(super) time: Vec<f64>,
    pub(super) rows: Vec<Vec<usize>>,
}

pub(super) fn align(task: &TaskReactions) -> Result<Aligned, EhfmError> {
    let (mut start, mut end) = (f64::NEG_INFINITY, f64::INFINITY);
    for r in &task.runs {
        let (Some(&t0), Some(&t1)) = (r.jra.time.first(), r.jra.time.last()) else {
            return Err(EhfmError::input(&r.path, "no rows"));
        };
        start = start.max(t0);
        end = end.min(t1);
    }
    let Some(first) = task.runs.first() else {
        return Err(EhfmError::input(&task.trial, "no approach"));
    };
    if start >= end {
        return Err(EhfmError::input(
            &first.path,
            format!(
                "task `{}`: the approaches' joint reactions share no time span",
                task.trial
            ),
        ));
    }
    let inside = |t: f64| t >= start - TIME_TOLERANCE && t <= end + TIME_TOLERANCE;
    let rows_in = |table: &Table| -> Vec<usize> {
        (0..table.time.len())
            .filter(|&i| inside(table.time[i]))
            .collect()
    };
    let reference = rows_in(&first.jra);
    let time: Vec<f64> = reference.iter().map(|&i| first.jra.time[i]).collect();
    let mut rows = Vec::with_capacity(task.runs.len());
    for r in &task.runs {
        let own = rows_in(&r.jra);
        if own.len() != time.len() {
            return Err(EhfmError::input(
                &r.path,
                format!(
                    "{} frames in [{start}, {end}] where {} has {}: the approaches must share their time samples",
                    own.len(),
                    first.path.display(),
                    time.len()
                ),
            ));
        }
        for (&i, &t) in own.iter().zip(&time) {
            if (r.jra.time[i] - t).abs() > TIME_TOLERANCE {
                return Err(EhfmError::input(
                    &r.path,
                    format!(
                        "time {} at row {} where {} has {t}: the approaches must share their time samples",
                        r.jra.time[i],
                        i + 1,
                        first.path.display()
                    ),
                ));
            }
        }
        rows.push(own);
    }
    Ok(Aligned {
        window: [start, end],
        time,
        rows,
    })
}

pub(super) fn series(
    run: &ApproachReactions,
    rows: &[usize],
    joint: &str,
    quantity: Quantity,
) -> Result<Vec<f64>, EhfmError> {
    let column = quantity.column(&run.jra, joint, &run.path)?;
    let values: Vec<f64> = rows.iter().map(|&i| column[i]).collect();
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(EhfmError::input(
            &run.path,
            format!(
                "{joint} {}: non-finite value at row {}",
                quantity.name(),
                rows[i] + 1
            ),
        ));
    }
    Ok(values)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(approach: u8, t0: usize, t1: usize) -> ApproachReactions {
        let mut jra = Table::new("jra", vec!["L5_S1_compression".into()]);
        for i in t0..=t1 {
            let t = i as f64 * 0.01;
            jra.push_row(t, &[1000.0 + t]).unwrap();
        }
        ApproachReactions {
            approach,
            jra,
            path: PathBuf::from(format!("a{approach}.sto")),
        }
    }

    #[test]
    fn approaches_covering_different_spans_share_the_common_frames() {
        // Approach 3 starts a frame later and ends a frame later (its own
        // IK over the handling window): the window is [0.01, 1.00].
        let task = TaskReactions {
            trial: "x".into(),
            runs: vec![run(1, 0, 100), run(3, 1, 101)],
        };
        let a = align(&task).unwrap();
        assert_eq!(a.time.len(), 100);
        assert!((a.window[0] - 0.01).abs() < 1e-12 && (a.window[1] - 1.0).abs() < 1e-12);
        assert_eq!((a.rows[0][0], a.rows[1][0]), (1, 0));
        let c = series(&task.runs[1], &a.rows[1], "L5_S1", Quantity::Compression).unwrap();
        assert!((c[0] - 1000.01).abs() < 1e-12);
        assert!(series(&task.runs[1], &a.rows[1], "L5_S1", Quantity::Resultant).is_err());
    }

    #[test]
    fn the_halves_split_the_window_at_its_midpoint() {
        let w = [1.0, 3.0];
        assert!(Segment::Lifting.contains(1.99, w) && !Segment::Lifting.contains(2.0, w));
        assert!(Segment::Lowering.contains(2.01, w) && !Segment::Lowering.contains(2.0, w));
        assert!(Segment::Cycle.contains(2.0, w));
    }
}
