//! [`Table`]: a time-indexed table of named `f64` columns (what `.sto` and
//! `.mot` files hold), stored row-major for cache-friendly frame access.

use super::FormatError;

/// A time series of named columns; time itself is not a column.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Table name (first header line of a `.sto`).
    pub name: String,
    /// Data column labels, time excluded.
    pub labels: Vec<String>,
    /// One time per row, non-decreasing.
    pub time: Vec<f64>,
    /// Row-major values, `nrows × labels.len()`.
    pub data: Vec<f64>,
    /// Whether rotational columns are in degrees (`inDegrees=yes`).
    pub in_degrees: bool,
    /// Free-text header lines, in file order.
    pub description: Vec<String>,
    /// Other `key=value` header entries, in file order.
    pub metadata: Vec<(String, String)>,
}

impl Table {
    /// An empty table with these data labels (time excluded).
    pub fn new(name: impl Into<String>, labels: Vec<String>) -> Self {
        Self {
            name: name.into(),
            labels,
            time: Vec::new(),
            data: Vec::new(),
            in_degrees: false,
            description: Vec::new(),
            metadata: Vec::new(),
        }
    }

    fn error(&self, message: impl Into<String>) -> FormatError {
        FormatError::Table {
            table: self.name.clone(),
            message: message.into(),
        }
    }

    /// Append a row. Fails if the width is wrong or time is NaN or decreases.
    pub fn push_row(&mut self, time: f64, values: &[f64]) -> Result<(), FormatError> {
        if values.len() != self.ncols() {
            return Err(self.error(format!(
                "row at time {time} has {} values, the table has {} columns",
                values.len(),
                self.ncols()
            )));
        }
        if time.is_nan() {
            return Err(self.error("row time is NaN"));
        }
        if let Some(&last) = self.time.last() {
            if time < last {
                return Err(self.error(format!(
                    "time decreases: {time} after {last} (row {})",
                    self.nrows()
                )));
            }
        }
        self.time.push(time);
        self.data.extend_from_slice(values);
        Ok(())
    }

    /// Number of rows.
    pub fn nrows(&self) -> usize {
        self.time.len()
    }

    /// Number of data columns (time excluded).
    pub fn ncols(&self) -> usize {
        self.labels.len()
    }

    /// Values of row `i`. Panics if `i >= nrows()`.
    pub fn row(&self, i: usize) -> &[f64] {
        let n = self.ncols();
        &self.data[i * n..(i + 1) * n]
    }

    /// Index of the column called `name`.
    ///
    /// An exact label match wins. Otherwise OpenSim 4 state paths and short
    /// names are matched both ways: `/jointset/hip_r/hip_flexion_r/value`
    /// ↔ `hip_flexion_r`, and `/jointset/…/c/speed` ↔ `c_u` (3.x naming).
    pub fn column_index(&self, name: &str) -> Option<usize> {
        if let Some(j) = self.labels.iter().position(|l| l == name) {
            return Some(j);
        }
        let key = short_state_name(name);
        self.labels.iter().position(|l| short_state_name(l) == key)
    }

    /// The values of column `j`, top to bottom (empty if `j` is out of range).
    pub fn column(&self, j: usize) -> impl Iterator<Item = f64> + '_ {
        let n = self.ncols();
        let start = if j < n { j } else { self.data.len() };
        self.data[start..].iter().step_by(n.max(1)).copied()
    }

    /// Linear interpolation of all columns at time `t` into `out`, clamped to
    /// the first/last row outside the time range. Does not allocate.
    ///
    /// Panics if `out.len() != ncols()`; an empty table yields NaN.
    pub fn interpolate_row(&self, t: f64, out: &mut [f64]) {
        assert_eq!(out.len(), self.ncols(), "interpolate_row: output width");
        let (i, w) = match self.bracket(t) {
            Some(b) => b,
            None => {
                out.fill(f64::NAN);
                return;
            }
        };
        let a = self.row(i);
        if w == 0.0 {
            out.copy_from_slice(a);
            return;
        }
        let b = self.row(i + 1);
        for ((o, &x), &y) in out.iter_mut().zip(a).zip(b) {
            *o = x + w * (y - x);
        }
    }

    /// Linearly interpolated value of column `j` at time `t` (clamped).
    pub fn value_at(&self, t: f64, j: usize) -> f64 {
        let n = self.ncols();
        if j >= n {
            return f64::NAN;
        }
        match self.bracket(t) {
            None => f64::NAN,
            Some((i, w)) => {
                let x = self.data[i * n + j];
                if w == 0.0 {
                    x
                } else {
                    x + w * (self.data[(i + 1) * n + j] - x)
                }
            }
        }
    }

    /// Row `i` and weight `w` such that the value is `row(i) + w·(row(i+1) − row(i))`.
    fn bracket(&self, t: f64) -> Option<(usize, f64)> {
        let n = self.nrows();
        let (&first, &last) = (self.time.first()?, self.time.last()?);
        if n == 1 || t <= first || t.is_nan() {
            return Some((0, 0.0));
        }
        if t >= last {
            return Some((n - 1, 0.0));
        }
        // First row with time > t; t lies in [time[i-1], time[i]).
        let i = self.time.partition_point(|&x| x <= t);
        let (t0, t1) = (self.time[i - 1], self.time[i]);
        let dt = t1 - t0;
        let w = if dt > 0.0 { (t - t0) / dt } else { 0.0 };
        Some((i - 1, w))
    }

    /// Fails on the first NaN or infinite value, naming its column and time.
    pub fn check_finite(&self) -> Result<(), FormatError> {
        let n = self.ncols().max(1);
        if let Some(k) = self.data.iter().position(|v| !v.is_finite()) {
            let (i, j) = (k / n, k % n);
            return Err(self.error(format!(
                "column {:?} is {} at time {} (row {})",
                self.labels[j],
                self.data[k],
                self.time[i],
                i + 1
            )));
        }
        if let Some(i) = self.time.iter().position(|t| !t.is_finite()) {
            return Err(self.error(format!("time is {} in row {}", self.time[i], i + 1)));
        }
        Ok(())
    }

    /// Multiply the given columns by `factor` (e.g. degrees to radians).
    pub fn scale_columns(&mut self, columns: &[usize], factor: f64) {
        let n = self.ncols();
        if n == 0 {
            return;
        }
        for row in self.data.chunks_exact_mut(n) {
            for &j in columns {
                if let Some(v) = row.get_mut(j) {
                    *v *= factor;
                }
            }
        }
    }
}

/// `/jointset/j/c/value` → `c`, `/jointset/j/c/speed` → `c_u`, else unchanged.
fn short_state_name(label: &str) -> std::borrow::Cow<'_, str> {
    if label.starts_with('/') {
        let mut parts = label.rsplit('/');
        let last = parts.next().unwrap_or("");
        let coord = parts.next().unwrap_or("");
        if !coord.is_empty() {
            match last {
                "value" => return coord.into(),
                "speed" => return format!("{coord}_u").into(),
                _ => {}
            }
        }
    }
    label.into()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> Table {
        let mut t = Table::new("t", vec!["a".into(), "/jointset/hip/q/value".into()]);
        t.push_row(0.0, &[0.0, 10.0]).unwrap();
        t.push_row(1.0, &[2.0, 20.0]).unwrap();
        t.push_row(3.0, &[6.0, 0.0]).unwrap();
        t
    }

    #[test]
    fn interpolation_hand_case() {
        let t = table();
        let mut out = [0.0; 2];
        t.interpolate_row(0.25, &mut out);
        assert_eq!(out, [0.5, 12.5]);
        t.interpolate_row(2.0, &mut out);
        assert_eq!(out, [4.0, 10.0]);
        t.interpolate_row(1.0, &mut out);
        assert_eq!(out, [2.0, 20.0]);
        t.interpolate_row(-5.0, &mut out);
        assert_eq!(out, [0.0, 10.0]);
        t.interpolate_row(9.0, &mut out);
        assert_eq!(out, [6.0, 0.0]);
        assert_eq!(t.value_at(2.5, 0), 5.0);
        assert_eq!(t.value_at(2.5, 1), 5.0);
    }

    #[test]
    fn duplicate_times_do_not_divide_by_zero() {
        let mut t = Table::new("d", vec!["x".into()]);
        for (time, v) in [(0.0, 0.0), (1.0, 1.0), (1.0, 5.0), (2.0, 7.0)] {
            t.push_row(time, &[v]).unwrap();
        }
        assert!(t.value_at(1.0, 0).is_finite());
        assert_eq!(t.value_at(1.5, 0), 6.0);
    }

    #[test]
    fn state_paths_match_short_names() {
        let t = table();
        assert_eq!(t.column_index("q"), Some(1));
        assert_eq!(t.column_index("/jointset/hip/q/value"), Some(1));
        assert_eq!(t.column_index("/jointset/other/a/value"), Some(0));
        assert_eq!(t.column_index("q_u"), None);
        assert_eq!(t.column_index("b"), None);
    }

    #[test]
    fn push_row_checks() {
        let mut t = table();
        assert!(t.push_row(4.0, &[1.0]).is_err());
        let err = t.push_row(2.0, &[1.0, 1.0]).unwrap_err().to_string();
        assert!(err.contains("time decreases"), "{err}");
        assert_eq!(t.nrows(), 3);
    }

    #[test]
    fn check_finite_names_column_and_time() {
        let mut t = table();
        t.data[3] = f64::NAN;
        let err = t.check_finite().unwrap_err().to_string();
        assert!(
            err.contains("/jointset/hip/q/value") && err.contains("time 1"),
            "{err}"
        );
    }

    #[test]
    fn columns_and_scaling() {
        let mut t = table();
        assert_eq!(t.column(1).collect::<Vec<_>>(), [10.0, 20.0, 0.0]);
        assert_eq!(t.column(7).count(), 0);
        t.scale_columns(&[1], 0.5);
        assert_eq!(t.row(1), &[2.0, 10.0]);
    }
}
