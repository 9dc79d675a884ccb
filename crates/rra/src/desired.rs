//! The desired kinematics as RRATool prepares them (`RRATool::run`):
//!
//! 1. the table padded by 60 rows each side (`Storage::pad(60)`, OpenSim's
//!    reflect-and-negate `Signal::Pad`, [`msk_signal::filter::pad`]);
//! 2. with `lowpass_cutoff_frequency >= 0`, resampled at the smallest step
//!    when the steps are uneven and low-passed by OpenSim's order-50
//!    windowed-sinc FIR filter (`Storage::lowpassFIR`, `Signal::LowpassFIR`:
//!    a Hamming-windowed sinc normalized to unit gain at DC, the signal
//!    padded by the order first) — RRA's filter, not the Butterworth of
//!    the other tools;
//! 3. the complete coordinate storage (`SimbodyEngine::formCompleteStorages`):
//!    one column per model coordinate in CoordinateSet order, zero for a
//!    coordinate without a column, degrees converted to radians, speeds
//!    as the first derivative of quintic interpolating GCV splines;
//! 4. the tracking functions: `qSet = GCVSplineSet(5, q)`,
//!    `uSet = GCVSplineSet(5, u)` and `uDotSet` the spline of `uSet`'s
//!    derivative sampled at the rows.
//!
//! The assembly `formCompleteStorages` runs per row is, for the enforced
//! coordinate couplers this crate supports, the couplers applied in chain
//! order to the coordinates and (through `f'`) to the speeds.

use msk_formats::storage::Table;
use msk_mechanics::motion::increasing_rows;
use msk_model::coupler::enforced_couplers;
use msk_model::model::{Model, MotionType};
use msk_signal::filter::{min_time_step, needs_resampling, pad, resample};
use msk_signal::gcvspl::GcvSplineSet;

use crate::RraError;

/// Rows added each side before filtering (`desiredKinStore->pad(60)`).
pub const PAD_ROWS: usize = 60;
/// Order of RRA's FIR filter.
pub const FIR_ORDER: usize = 50;

/// OpenSim's `Signal::LowpassFIR(M, T, f, N, sig, sigf)`: a symmetric
/// order-`m` windowed-sinc low-pass at `fc` Hz on samples spaced `dt`.
pub fn lowpass_fir(m: usize, dt: f64, fc: f64, signal: &[f64]) -> Vec<f64> {
    let n = signal.len();
    let s = pad(signal, m);
    let w = 2.0 * std::f64::consts::PI * fc;
    let mi = m as i64;
    let coef: Vec<f64> = (-mi..=mi)
        .map(|k| {
            let x = k as f64 * w * dt;
            let sinc = if x.abs() < 1e-8 { 1.0 } else { x.sin() / x };
            let hamming = 0.54 + 0.46 * (k as f64 * std::f64::consts::PI / m as f64).cos();
            sinc * dt * w / std::f64::consts::PI * hamming
        })
        .collect();
    let sum: f64 = coef.iter().sum();
    (0..n)
        .map(|i| {
            let mut acc = 0.0;
            for (j, c) in coef.iter().enumerate() {
                let k = j as i64 - mi;
                acc += c * s[(mi + i as i64 - k) as usize];
            }
            acc / sum
        })
        .collect()
}

/// The desired kinematics as functions of time.
#[derive(Debug, Clone)]
pub struct Desired {
    /// Times of the complete storage rows (padded, filtered).
    pub time: Vec<f64>,
    /// Per row, the coordinates (row-major, `n` per row, radians or metres).
    pub q_rows: Vec<f64>,
    /// Per row, the speeds.
    pub u_rows: Vec<f64>,
    /// Coordinate splines (`qSet`).
    pub q: GcvSplineSet,
    /// Speed splines (`uSet`).
    pub u: GcvSplineSet,
    /// Acceleration splines (`uDotSet`).
    pub udot: GcvSplineSet,
    /// Per model coordinate, whether the table had a column for it.
    pub has_column: Vec<bool>,
    /// First and last time of the data before padding.
    pub span: [f64; 2],
}

fn spline(
    degree: usize,
    time: &[f64],
    cols: &[Vec<f64>],
    what: &str,
) -> Result<GcvSplineSet, RraError> {
    GcvSplineSet::interpolate(degree, time, cols.iter().map(Vec::as_slice)).map_err(|e| {
        RraError::Input(format!(
            "desired kinematics: fitting the {what} splines: {e}"
        ))
    })
}

impl Desired {
    /// Prepare `table` (the desired kinematics file) for `model`;
    /// `cutoff < 0` leaves it unfiltered.
    pub fn new(model: &Model, table: &Table, cutoff: f64, file: &str) -> Result<Self, RraError> {
        let table = increasing_rows(table).map_err(|e| RraError::Input(format!("{file}: {e}")))?;
        if table.nrows() < 6 {
            return Err(RraError::Input(format!(
                "{file}: {} rows; expected at least 6 to spline the desired kinematics",
                table.nrows()
            )));
        }
        if let Err(e) = table.check_finite() {
            return Err(RraError::Input(format!("{file}: {e}")));
        }
        let span = [table.time[0], table.time[table.nrows() - 1]];
        let mut time = pad(&table.time, PAD_ROWS);
        let mut cols: Vec<Vec<f64>> = (0..table.ncols())
            .map(|j| pad(&table.column(j).collect::<Vec<f64>>(), PAD_ROWS))
            .collect();
        if cutoff >= 0.0 {
            let dt = min_time_step(&time);
            if dt < f64::EPSILON {
                return Err(RraError::Input(format!(
                    "{file}: times repeat; cannot filter"
                )));
            }
            if needs_resampling(&time) {
                let (t, c) = resample(&time, &cols, dt).map_err(|e| {
                    RraError::Input(format!("{file}: resampling before filtering: {e}"))
                })?;
                time = t;
                cols = c;
            }
            if time.len() < 2 * FIR_ORDER {
                return Err(RraError::Input(format!(
                    "{file}: {} rows after padding; OpenSim's FIR filter needs at least {}",
                    time.len(),
                    2 * FIR_ORDER
                )));
            }
            let dt = min_time_step(&time);
            for c in &mut cols {
                *c = lowpass_fir(FIR_ORDER, dt, cutoff, c);
            }
        }
        let n = model.coordinates.len();
        let mut has_column = vec![false; n];
        let mut q_cols: Vec<Vec<f64>> = Vec::with_capacity(n);
        for (k, c) in model.coordinates.iter().enumerate() {
            let path = format!("/jointset/{}/{}/value", model.joints[c.joint].name, c.name);
            let j = table
                .column_index(&c.name)
                .or_else(|| table.column_index(&path));
            has_column[k] = j.is_some();
            let scale = if table.in_degrees && c.motion_type == MotionType::Rotational {
                std::f64::consts::PI / 180.0
            } else {
                1.0
            };
            q_cols.push(match j {
                Some(j) => cols[j].iter().map(|v| v * scale).collect(),
                None => vec![0.0; time.len()],
            });
        }
        let rows = time.len();
        let couplers = enforced_couplers(model)
            .map_err(|e| RraError::Input(format!("model {:?}: {e}", model.name)))?;
        let q_temp = spline(5, &time, &q_cols, "coordinate")?;
        let mut u_cols = vec![vec![0.0; rows]; n];
        for (k, s) in q_temp.splines().iter().enumerate() {
            for (i, &t) in time.iter().enumerate() {
                u_cols[k][i] = s.derivative(t, 1);
            }
        }
        for i in 0..rows {
            for c in &couplers {
                let [v, d1, _] = c.function.eval(q_cols[c.independent][i]);
                q_cols[c.dependent][i] = c.scale * v;
                u_cols[c.dependent][i] = c.scale * d1 * u_cols[c.independent][i];
            }
        }
        let q = if couplers.is_empty() {
            q_temp
        } else {
            spline(5, &time, &q_cols, "coordinate")?
        };
        let u = spline(5, &time, &u_cols, "speed")?;
        let mut a_cols = vec![vec![0.0; rows]; n];
        for (k, s) in u.splines().iter().enumerate() {
            for (i, &t) in time.iter().enumerate() {
                a_cols[k][i] = s.derivative(t, 1);
            }
        }
        let udot = spline(5, &time, &a_cols, "acceleration")?;
        let mut q_rows = vec![0.0; rows * n];
        let mut u_rows = vec![0.0; rows * n];
        for i in 0..rows {
            for k in 0..n {
                q_rows[i * n + k] = q_cols[k][i];
                u_rows[i * n + k] = u_cols[k][i];
            }
        }
        Ok(Self {
            time,
            q_rows,
            u_rows,
            q,
            u,
            udot,
            has_column,
            span,
        })
    }

    /// Number of coordinates.
    pub fn n(&self) -> usize {
        self.q.len()
    }

    /// `Storage::findIndex(t)`: the last row whose time is not above `t`
    /// (0 when `t` precedes every row).
    pub fn find_index(&self, t: f64) -> usize {
        self.time.partition_point(|&x| x <= t).max(1) - 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine(f: f64, dt: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| (2.0 * std::f64::consts::PI * f * i as f64 * dt).sin())
            .collect()
    }

    fn amplitude(x: &[f64]) -> f64 {
        // The middle half, away from the padded ends.
        let n = x.len();
        x[n / 4..3 * n / 4]
            .iter()
            .fold(0.0f64, |a, v| a.max(v.abs()))
    }

    #[test]
    fn fir_keeps_dc_passes_slow_and_stops_fast_signals() {
        let dt = 0.01;
        let constant = lowpass_fir(FIR_ORDER, dt, 6.0, &[2.5; 300]);
        assert!(constant.iter().all(|v| (v - 2.5).abs() < 1e-12));
        let slow = lowpass_fir(FIR_ORDER, dt, 6.0, &sine(1.0, dt, 600));
        assert!(
            (amplitude(&slow) - 1.0).abs() < 0.02,
            "{}",
            amplitude(&slow)
        );
        let fast = lowpass_fir(FIR_ORDER, dt, 6.0, &sine(20.0, dt, 600));
        assert!(amplitude(&fast) < 0.02, "{}", amplitude(&fast));
        // A ramp stays a ramp (symmetric filter, reflected padding).
        let ramp: Vec<f64> = (0..300).map(|i| i as f64).collect();
        let r = lowpass_fir(FIR_ORDER, dt, 6.0, &ramp);
        assert!(r.iter().zip(&ramp).all(|(a, b)| (a - b).abs() < 1e-9));
    }
}
