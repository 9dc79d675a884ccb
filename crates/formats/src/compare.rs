//! OpenSim's regression metric, `Storage::compareColumnRMS`: the standard
//! is interpolated by a natural cubic GCV spline at the result's times over
//! the overlapping range, and the sum of squares is divided by the number
//! of intervals (N - 1), not N. Columns are matched by label.

use crate::Table;
use msk_signal::gcvspl::GcvSplineSet;

/// Per-column RMS of `result` against `standard`: `(label, rms)` for every
/// result column that the standard also has, in result order.
pub fn compare_column_rms(result: &Table, standard: &Table) -> Vec<(String, f64)> {
    let (rt, st) = (&result.time, &standard.time);
    if rt.is_empty() || st.len() < 4 {
        return Vec::new();
    }
    let t0 = rt[0].max(st[0]);
    let t1 = rt[rt.len() - 1].min(st[st.len() - 1]);
    let find = |t: f64| rt.iter().rposition(|&x| x <= t).unwrap_or(0);
    let mut start = find(t0);
    if rt[start] < t0 {
        start += 1;
    }
    let end = find(t1);
    let mut out = Vec::new();
    for (j, label) in result.labels.iter().enumerate() {
        let Some(k) = standard.column_index(label) else {
            continue;
        };
        let column: Vec<f64> = standard.column(k).collect();
        let Ok(set) = GcvSplineSet::interpolate(3, st, [column.as_slice()]) else {
            out.push((label.clone(), f64::NAN));
            continue;
        };
        let spline = &set.splines()[0];
        let sum: f64 = (start..=end)
            .map(|i| {
                let d = result.row(i)[j] - spline.eval(rt[i]);
                d * d
            })
            .sum();
        out.push((label.clone(), (sum / (end as f64 - start as f64)).sqrt()));
    }
    out
}
