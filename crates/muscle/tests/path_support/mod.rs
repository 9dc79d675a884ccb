//! Helpers shared by the path tests: evaluating every muscle along a
//! motion, OpenSim's regression metric, and smooth synthetic motions.
#![allow(dead_code)]

use msk_formats::storage::Table;
use msk_mechanics::kinematics::{update_positions, update_velocities, Data};
use msk_mechanics::motion::Motion;
use msk_model::Model;
use msk_muscle::path::{evaluate_path, PathSet, PathWorkspace};
use msk_signal::gcvspl::GcvSplineSet;

/// Muscle lengths per frame (row-major, frames x muscles).
pub fn lengths_along(model: &Model, paths: &PathSet, motion: &Motion) -> Vec<f64> {
    let mut data = Data::new(model);
    let mut ws = PathWorkspace::new(model);
    let mut out = Vec::with_capacity(motion.len() * paths.paths.len());
    for i in 0..motion.len() {
        update_positions(model, &mut data, motion.q(i));
        update_velocities(model, &mut data, motion.qdot(i));
        for p in &paths.paths {
            out.push(evaluate_path(model, &data, p, &mut ws).length);
        }
    }
    out
}

/// `Storage::compareColumnRMS`: the standard's column interpolated with
/// an interpolating cubic GCV spline at the result's times over the
/// overlapping range; sum of squares over N-1.
pub fn column_rms(result_time: &[f64], result: &[f64], std: &Table, std_col: usize) -> f64 {
    let column: Vec<f64> = std.column(std_col).collect();
    let spline = GcvSplineSet::interpolate(3, &std.time, [column.as_slice()]).expect("std spline");
    let t0 = result_time[0].max(std.time[0]);
    let t1 = result_time[result_time.len() - 1].min(std.time[std.time.len() - 1]);
    let start = result_time.iter().position(|&t| t >= t0).unwrap_or(0);
    let end = result_time.iter().rposition(|&t| t <= t1).unwrap_or(0);
    let mut sum = 0.0;
    let mut v = [0.0];
    for i in start..=end {
        spline.eval_into(result_time[i], 0, &mut v);
        let d = result[i] - v[0];
        sum += d * d;
    }
    (sum / (end - start).max(1) as f64).sqrt()
}

/// Largest absolute difference and largest RMS over the muscles, matching
/// the standard's columns by label (`label_of(muscle)`).
pub fn compare_lengths(
    motion: &Motion,
    paths: &PathSet,
    lengths: &[f64],
    std: &Table,
    label_of: impl Fn(&str) -> String,
) -> (f64, f64, usize) {
    let nm = paths.paths.len();
    let mut max_abs: f64 = 0.0;
    let mut max_rms: f64 = 0.0;
    let mut compared = 0;
    for (m, p) in paths.paths.iter().enumerate() {
        let Some(j) = std.column_index(&label_of(&p.name)) else {
            continue;
        };
        compared += 1;
        let result: Vec<f64> = (0..motion.len()).map(|i| lengths[i * nm + m]).collect();
        max_rms = max_rms.max(column_rms(&motion.time, &result, std, j));
        if std.nrows() == motion.len() {
            for (i, r) in result.iter().enumerate() {
                let d = (r - std.row(i)[j]).abs();
                if d > max_abs {
                    max_abs = d;
                }
            }
        }
    }
    (max_abs, max_rms, compared)
}

/// A smooth motion through each coordinate's range (a sinusoid about the
/// middle of the range, a third of the half-range wide, each coordinate at
/// its own frequency and phase), as a table of coordinate values in
/// radians/metres.
pub fn synthetic_table(model: &Model, frames: usize, duration: f64) -> Table {
    let labels: Vec<String> = model.coordinates.iter().map(|c| c.name.clone()).collect();
    let mut table = Table::new("synthetic", labels);
    let mut row = vec![0.0; model.coordinates.len()];
    for i in 0..frames {
        let t = duration * i as f64 / (frames - 1).max(1) as f64;
        for (k, c) in model.coordinates.iter().enumerate() {
            let [lo, hi] = c.range;
            let (mid, half) = if (hi - lo).is_finite() && hi > lo {
                (0.5 * (lo + hi), 0.5 * (hi - lo))
            } else {
                (c.default_value, 0.3)
            };
            let half = half.min(1.0);
            let w = 1.0 + 0.37 * (k % 7) as f64;
            row[k] = mid + half / 3.0 * (w * t + 0.5 * k as f64).sin();
        }
        table.push_row(t, &row).expect("row");
    }
    table
}
