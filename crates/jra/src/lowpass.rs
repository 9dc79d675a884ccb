//! Low-pass filtering of the coordinates before they are splined, as
//! `msk-id --lowpass` and `msk-so --lowpass` do (OpenSim's
//! `lowpass_cutoff_frequency_for_coordinates`): every column padded by
//! half its length (reflected and negated), resampled to the smallest step
//! when the steps are uneven, then the 3rd-order Butterworth filter run
//! forward and backward ([`msk_signal::filter`]), then splined back onto the
//! file's own (padded) times, so the frames are the file's rows. The padded rows stay in the
//! returned table so the spline has no end effects; the caller keeps the
//! frames to the original time range.

use std::path::Path;

use msk_formats::Table;
use msk_mechanics::motion::{lowpass_table, TableStepError};
use msk_signal::gcvspl::GcvSplineSet;

use crate::JraError;

fn input(path: &Path, message: String) -> JraError {
    JraError::Input {
        path: path.to_path_buf(),
        message,
    }
}

/// The filtered, padded copy of `table` (read from `path`), cutoff `fc` Hz.
pub fn lowpass(table: &Table, path: &Path, fc: f64) -> Result<Table, JraError> {
    if !(fc > 0.0 && fc.is_finite()) {
        return Err(JraError::Usage(format!(
            "low-pass cutoff {fc} Hz; expected a positive frequency"
        )));
    }
    if table.nrows() < 4 {
        return Err(input(
            path,
            format!(
                "{} rows; filtering needs at least 4 (6 for the spline)",
                table.nrows()
            ),
        ));
    }
    let filtered = match lowpass_table(table, fc) {
        Ok(f) => f,
        Err(TableStepError::Table(e)) => return Err(e.into()),
        Err(e) => return Err(input(path, e.to_string())),
    };
    if !filtered.resampled {
        return Ok(filtered.table);
    }
    // Back onto the file's own times, so the frames are its rows.
    let f = &filtered.table;
    let columns: Vec<Vec<f64>> = (0..f.ncols()).map(|j| f.column(j).collect()).collect();
    let set = GcvSplineSet::interpolate(5, &f.time, columns.iter().map(Vec::as_slice))
        .map_err(|e| input(path, format!("resampling back: {e}")))?;
    let columns: Vec<Vec<f64>> = set
        .splines()
        .iter()
        .map(|s| filtered.padded_time.iter().map(|&t| s.eval(t)).collect())
        .collect();
    let mut out = Table::new(table.name.clone(), table.labels.clone());
    out.in_degrees = table.in_degrees;
    let mut row = vec![0.0; columns.len()];
    for (i, &t) in filtered.padded_time.iter().enumerate() {
        for (r, c) in row.iter_mut().zip(&columns) {
            *r = c[i];
        }
        out.push_row(t, &row)?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(f: impl Fn(f64) -> f64) -> Table {
        let mut t = Table::new("q", vec!["a".into()]);
        for i in 0..240 {
            let x = i as f64 / 120.0;
            t.push_row(x, &[f(x)]).unwrap();
        }
        t
    }

    #[test]
    fn removes_content_above_the_cutoff_and_keeps_what_is_below() {
        let slow = |x: f64| (2.0 * std::f64::consts::PI * 0.5 * x).sin();
        let noisy = table(|x| slow(x) + 0.1 * (2.0 * std::f64::consts::PI * 40.0 * x).sin());
        let f = lowpass(&noisy, Path::new("q.mot"), 6.0).unwrap();
        assert_eq!(
            f.nrows(),
            240 + 2 * 120,
            "padded by half the length each side"
        );
        let worst = (0..f.nrows())
            .filter(|&i| (0.25..=1.75).contains(&f.time[i]))
            .map(|i| (f.row(i)[0] - slow(f.time[i])).abs())
            .fold(0.0, f64::max);
        // Away from the ends: the padding reflects about the end samples,
        // noise included, so the end values keep their noise.
        // A 40 Hz component is attenuated by the filter's gain squared
        // (about 1e-5 at 40/6 of the cutoff); 0.5 Hz passes nearly intact.
        assert!(worst < 2e-3, "worst deviation {worst}");
    }

    #[test]
    fn a_non_positive_cutoff_is_a_usage_error() {
        let e = lowpass(&table(|x| x), Path::new("q.mot"), 0.0).unwrap_err();
        assert!(matches!(e, JraError::Usage(_)), "{e}");
    }
}
