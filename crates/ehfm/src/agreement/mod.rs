//! Agreement of the approaches across tasks, from the joint reactions the
//! pipeline wrote (one `msk-jra --resultant --decompose` file per task and
//! approach, over the handling phase):
//!
//! - ICC(A,1) (thesis 4.4.1; McGraw and Wong 1996 case 2A, Shrout and
//!   Fleiss ICC(2,1)) of the frame maximum and the mean of a joint's
//!   reaction over the handling phase, tasks as subjects and approaches as
//!   raters, with its confidence interval
//!   ([`msk_normalize::icc::icc_a1`], checked against pingouin there),
//!   and beside it the consistency ICC(C,1)
//!   ([`msk_normalize::icc::MeanSquares::icc_consistency`]);
//! - per task, trend lines y = a x through the origin between the time
//!   series of a reference approach (x, approach 2 in D-SI.7) and each
//!   other approach (y), over the whole handling phase and its lifting and
//!   lowering halves ([`msk_normalize::stats::trend_through_origin`]), with
//!   the slope's t interval and whether it excludes 1;
//! - table D.2: per task, joint and half, the largest slope among
//!   approaches 3 to 5 and the safe limit adjusted by it, `limit / a_max`
//!   (3400 N / 1.08 = 3148 N in D-SI.7), plus the largest over all tasks.
//!
//! The series are the raw JRA frames, paired by time: every approach of a
//! task must have the same time samples over the window all of them cover
//! (they do when ID, SO and JRA ran on the same frames, as in
//! `tools/ehfm`), so nothing is interpolated and n is the frame count.
//! The halves split the window at its midpoint, as `compare`'s first and
//! last 50 of 101 normalized points do. The maximum and the mean for the
//! ICC are taken over the same frames (uniform sampling, so the mean is
//! the time average).
//!
//! The frames of a time series are serially correlated, so the slope
//! interval (n - 1 degrees of freedom, as for independent residuals) is
//! narrower than an honest one; it is the thesis' test, reported as such.
//! R² is the uncentred `1 - SSE / Σy²`, the usual figure for a regression
//! through the origin (it is not comparable with a centred R² and is close
//! to 1 whenever the forces are far from zero).

use std::path::Path;

use msk_normalize::error::NormalizeError;
use msk_normalize::icc::{Icc, IccEstimate, MeanSquares};
use msk_normalize::stats::uncertainty_limit;

use crate::EhfmError;

mod report;
mod series;
mod stats;

use series::{align, series};
pub use series::{joints_in, ApproachReactions, Quantity, Segment, TaskReactions, SEGMENTS};
use stats::check_alpha;
pub use stats::{icc_across_tasks, trend_line, TrendLine};

/// Relative difference under which two slopes tie in table D.2.
const SLOPE_TIE: f64 = 1e-9;

/// Settings of [`agreement`].
#[derive(Debug, Clone, PartialEq)]
pub struct AgreementOptions {
    /// Joints analysed; empty: every joint with a resultant column in the
    /// reference approach's file of the first task.
    pub joints: Vec<String>,
    /// The trend lines' x (approach 2 in D-SI.7).
    pub reference: u8,
    /// Approaches whose largest slope gives table D.2 (3, 4, 5).
    pub limit_approaches: Vec<u8>,
    /// Safety limit the slope adjusts (N; 3400 N compression).
    pub limit: f64,
    /// 1 - confidence level of the intervals.
    pub alpha: f64,
    /// Reaction whose maximum and mean enter the ICC (resultant, 4.4.1).
    pub icc_quantity: Quantity,
    /// Reaction of the trend lines and table D.2 (compression).
    pub trend_quantity: Quantity,
}

impl Default for AgreementOptions {
    fn default() -> Self {
        Self {
            joints: Vec::new(),
            reference: 2,
            limit_approaches: vec![3, 4, 5],
            limit: 3400.0,
            alpha: 0.05,
            icc_quantity: Quantity::Resultant,
            trend_quantity: Quantity::Compression,
        }
    }
}

/// Which summary of a task's series enters the ICC.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Statistic {
    /// The frame maximum over the handling phase.
    Max,
    /// The mean over the handling phase.
    Mean,
}

impl Statistic {
    /// Its name in the tables.
    pub fn name(self) -> &'static str {
        match self {
            Self::Max => "max",
            Self::Mean => "mean",
        }
    }
}

/// ICC(A,1) of one joint's maximum or mean reaction across tasks.
#[derive(Debug, Clone, PartialEq)]
pub struct IccResult {
    /// Joint.
    pub joint: String,
    /// Maximum or mean.
    pub statistic: Statistic,
    /// `values[task][approach]` (N).
    pub values: Vec<Vec<f64>>,
    /// ICC(A,1), its interval and F test (the thesis' statistic).
    pub icc: Icc,
    /// ICC(C,1), consistency, with its interval.
    pub consistency: IccEstimate,
}

/// One trend line of a task.
#[derive(Debug, Clone, PartialEq)]
pub struct TrendResult {
    /// Task.
    pub trial: String,
    /// Joint.
    pub joint: String,
    /// Part of the handling phase.
    pub segment: Segment,
    /// Approach on x (the reference).
    pub x: u8,
    /// Approach on y.
    pub y: u8,
    /// The fit.
    pub line: TrendLine,
}

/// A row of table D.2.
#[derive(Debug, Clone, PartialEq)]
pub struct SafeLimit {
    /// Task, or `None` for the largest slope over all tasks.
    pub trial: Option<String>,
    /// Joint.
    pub joint: String,
    /// Part of the handling phase.
    pub segment: Segment,
    /// The largest slope among the limit approaches.
    pub max_slope: f64,
    /// The approach it belongs to.
    pub approach: u8,
    /// `limit / max_slope` (N).
    pub adjusted_limit: f64,
}

/// The agreement of the approaches over the tasks.
#[derive(Debug, Clone, PartialEq)]
pub struct Agreement {
    /// The settings used (with the joints filled in).
    pub options: AgreementOptions,
    /// Tasks, in order.
    pub trials: Vec<String>,
    /// Approaches, in order.
    pub approaches: Vec<u8>,
    /// Per task, the window shared by its approaches (s) and its frames.
    pub windows: Vec<([f64; 2], usize)>,
    /// ICC of the maximum and the mean per joint.
    pub icc: Vec<IccResult>,
    /// Trend lines per task, joint, segment and y approach.
    pub trends: Vec<TrendResult>,
    /// Table D.2 per task (then all tasks), joint and segment.
    pub limits: Vec<SafeLimit>,
}

fn stats_err(path: &Path, what: String) -> impl Fn(NormalizeError) -> EhfmError + '_ {
    move |e| EhfmError::input(path, format!("{what}: {e}"))
}

/// Checks the approach lists and returns the runs' index of the reference.
fn check_approaches(tasks: &[TaskReactions], o: &AgreementOptions) -> Result<usize, EhfmError> {
    let first = &tasks[0];
    let approaches: Vec<u8> = first.runs.iter().map(|r| r.approach).collect();
    for t in tasks {
        let a: Vec<u8> = t.runs.iter().map(|r| r.approach).collect();
        if a != approaches {
            return Err(EhfmError::input(
                &t.trial,
                format!(
                    "approaches {a:?}, where task `{}` has {approaches:?}",
                    first.trial
                ),
            ));
        }
    }
    let listed = |a: u8, what: &str| {
        if approaches.contains(&a) {
            Ok(())
        } else {
            Err(EhfmError::input(
                &first.trial,
                format!("{what} approach {a} is not among the approaches {approaches:?}"),
            ))
        }
    };
    listed(o.reference, "the reference")?;
    if o.limit_approaches.is_empty() {
        return Err(EhfmError::input(&first.trial, "no approach for table D.2"));
    }
    for &a in &o.limit_approaches {
        listed(a, "table D.2's")?;
        if a == o.reference {
            return Err(EhfmError::input(
                &first.trial,
                format!("table D.2's approaches include the reference approach {a}"),
            ));
        }
    }
    if !(o.limit > 0.0 && o.limit.is_finite()) {
        return Err(EhfmError::input(
            &first.trial,
            format!("the safe limit must be positive, got {}", o.limit),
        ));
    }
    check_alpha(o.alpha).map_err(|e| EhfmError::input(&first.trial, e.to_string()))?;
    Ok(approaches
        .iter()
        .position(|&a| a == o.reference)
        .unwrap_or(0))
}

/// The agreement of the approaches over `tasks` (rules in the module docs).
pub fn agreement(
    tasks: &[TaskReactions],
    options: &AgreementOptions,
) -> Result<Agreement, EhfmError> {
    if tasks.len() < 2 {
        let named = tasks
            .first()
            .map_or("none".into(), |t| format!("`{}`", t.trial));
        return Err(EhfmError::input(
            "--trials",
            format!(
                "the ICC across tasks needs at least 2 tasks, got {} ({named})",
                tasks.len()
            ),
        ));
    }
    let reference = check_approaches(tasks, options)?;
    let approaches: Vec<u8> = tasks[0].runs.iter().map(|r| r.approach).collect();
    let mut options = options.clone();
    if options.joints.is_empty() {
        let r = &tasks[0].runs[reference];
        options.joints = joints_in(&r.jra);
        if options.joints.is_empty() {
            return Err(EhfmError::input(
                &r.path,
                "no `<joint>_on_<body>_in_<frame>_resultant` column (run msk-jra with --resultant)",
            ));
        }
    }
    let o = &options;
    let nj = o.joints.len();
    // summaries[joint][statistic][task][approach]
    let mut summaries = vec![[Vec::new(), Vec::new()]; nj];
    let mut trends = Vec::new();
    let mut windows = Vec::with_capacity(tasks.len());
    for task in tasks {
        let a = align(task)?;
        windows.push((a.window, a.time.len()));
        for (j, joint) in o.joints.iter().enumerate() {
            let (mut maxima, mut means) = (Vec::new(), Vec::new());
            for (run, rows) in task.runs.iter().zip(&a.rows) {
                let v = series(run, rows, joint, o.icc_quantity)?;
                maxima.push(v.iter().copied().fold(f64::NEG_INFINITY, f64::max));
                means.push(v.iter().sum::<f64>() / v.len() as f64);
            }
            summaries[j][0].push(maxima);
            summaries[j][1].push(means);
            let all: Vec<Vec<f64>> = task
                .runs
                .iter()
                .zip(&a.rows)
                .map(|(run, rows)| series(run, rows, joint, o.trend_quantity))
                .collect::<Result<_, _>>()?;
            for segment in SEGMENTS {
                let pick = |v: &[f64]| -> Vec<f64> {
                    v.iter()
                        .zip(&a.time)
                        .filter(|(_, t)| segment.contains(**t, a.window))
                        .map(|(v, _)| *v)
                        .collect()
                };
                let x = pick(&all[reference]);
                for (run, y_all) in task.runs.iter().zip(&all) {
                    if run.approach == o.reference {
                        continue;
                    }
                    let y = pick(y_all);
                    let what = format!(
                        "{joint} {} trend of approach {} on approach {} over the {} segment",
                        o.trend_quantity.name(),
                        run.approach,
                        o.reference,
                        segment.name()
                    );
                    let line = trend_line(&x, &y, o.alpha).map_err(stats_err(&run.path, what))?;
                    trends.push(TrendResult {
                        trial: task.trial.clone(),
                        joint: joint.clone(),
                        segment,
                        x: o.reference,
                        y: run.approach,
                        line,
                    });
                }
            }
        }
    }
    let mut icc = Vec::with_capacity(2 * nj);
    for (joint, s) in o.joints.iter().zip(summaries) {
        for (statistic, values) in [Statistic::Max, Statistic::Mean].into_iter().zip(s) {
            let what = format!(
                "ICC of the {joint} {} {}",
                statistic.name(),
                o.icc_quantity.name()
            );
            let err = |e: NormalizeError| EhfmError::input("--trials", format!("{what}: {e}"));
            let i = icc_across_tasks(&values, o.alpha).map_err(err)?;
            let consistency = MeanSquares::new(&values)
                .map_err(err)?
                .icc_consistency(o.alpha);
            icc.push(IccResult {
                joint: joint.clone(),
                statistic,
                values,
                icc: i,
                consistency,
            });
        }
    }
    let limits = safe_limits(&trends, tasks, o)?;
    Ok(Agreement {
        options,
        trials: tasks.iter().map(|t| t.trial.clone()).collect(),
        approaches,
        windows,
        icc,
        trends,
        limits,
    })
}

/// Table D.2 from the trend lines: per task (then over all tasks), joint
/// and segment, the largest slope among the limit approaches.
pub fn safe_limits(
    trends: &[TrendResult],
    tasks: &[TaskReactions],
    o: &AgreementOptions,
) -> Result<Vec<SafeLimit>, EhfmError> {
    let mut out = Vec::new();
    let trials: Vec<Option<&str>> = tasks
        .iter()
        .map(|t| Some(t.trial.as_str()))
        .chain([None])
        .collect();
    for trial in trials {
        for joint in &o.joints {
            for segment in SEGMENTS {
                // The first of equal slopes: approaches 3 and 4 give the
                // same L5/S1 reaction to 1e-8 N, and which of them wins by
                // rounding is noise.
                let best = trends
                    .iter()
                    .filter(|t| {
                        trial.is_none_or(|n| t.trial == n)
                            && t.joint == *joint
                            && t.segment == segment
                            && o.limit_approaches.contains(&t.y)
                    })
                    .fold(None::<&TrendResult>, |best, t| match best {
                        Some(b) if t.line.trend.slope <= b.line.trend.slope * (1.0 + SLOPE_TIE) => {
                            Some(b)
                        }
                        _ => Some(t),
                    });
                let Some(best) = best else { continue };
                let slope = best.line.trend.slope;
                let adjusted = uncertainty_limit(o.limit, &[slope]).map_err(|e| {
                    EhfmError::input(
                        trial.unwrap_or("--trials"),
                        format!("{joint} {}: table D.2: {e}", segment.name()),
                    )
                })?;
                out.push(SafeLimit {
                    trial: trial.map(str::to_owned),
                    joint: joint.clone(),
                    segment,
                    max_slope: slope,
                    approach: best.y,
                    adjusted_limit: adjusted,
                });
            }
        }
    }
    Ok(out)
}
