//! OpenSim's coordinate pre-processing: padding, resampling and the
//! forward-backward 3rd-order Butterworth low-pass filter.
//!
//! Follows `Signal::Pad`, `Signal::LowpassIIR`, `Storage::pad`,
//! `Storage::lowpassIIR` and `Storage::resample` (opensim-core
//! `OpenSim/Common/Signal.cpp`, `Storage.cpp`), including their edge
//! handling: the first four outputs of each pass copy the input, and a
//! cutoff at or above half the sampling rate is lowered to 0.49 fs.

use crate::gcvspl::{GcvError, GcvSplineSet};

/// `Signal::Pad` (the `Array` version used by `Storage::pad`): prepend and
/// append `pad` points reflected about the end values and negated, so that
/// value and slope continue. A pad not smaller than the signal is applied
/// in several rounds, as OpenSim does.
pub fn pad(signal: &[f64], pad: usize) -> Vec<f64> {
    let mut s = signal.to_vec();
    if pad == 0 || s.is_empty() {
        return s;
    }
    let target = s.len() + 2 * pad;
    let mut p = pad;
    while s.len() < target {
        let size = s.len();
        if size < 2 {
            // Nothing to reflect: OpenSim would read out of bounds here.
            let v = s[0];
            return vec![v; target];
        }
        if p >= size {
            p = size - 1;
        }
        let mut out = Vec::with_capacity(size + 2 * p);
        out.extend((0..p).map(|i| 2.0 * s[0] - s[p - i]));
        out.extend_from_slice(&s);
        out.extend((0..p).map(|k| 2.0 * s[size - 1] - s[size - 2 - k]));
        s = out;
        p = (target - s.len()) / 2;
    }
    s
}

/// Coefficients of the 3rd-order Butterworth low-pass filter of
/// `Signal::LowpassIIR` (bilinear transform, pre-warped): numerator `a`,
/// denominator `b` with `b[0] = 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Butterworth3 {
    /// Numerator (feed-forward) coefficients.
    pub a: [f64; 4],
    /// Denominator (feedback) coefficients, `b[0] = 1`.
    pub b: [f64; 4],
    /// The cutoff actually used (Hz), after OpenSim's 0.49 fs clamp.
    pub cutoff: f64,
}

impl Butterworth3 {
    /// The filter for sample interval `dt` (s) and cutoff `fc` (Hz).
    pub fn new(dt: f64, fc: f64) -> Self {
        let fs = 1.0 / dt;
        let fc = if fc >= 0.5 * fs { 0.49 * fs } else { fc };
        let wc = 2.0 * std::f64::consts::PI * fc;
        let wa = (wc * dt / 2.0).tan();
        let (wa2, wa3) = (wa * wa, wa * wa * wa);
        let den = (wa + 1.0) * (wa * wa + wa + 1.0);
        Self {
            a: [wa3 / den, 3.0 * wa3 / den, 3.0 * wa3 / den, wa3 / den],
            b: [
                1.0,
                (3.0 * wa3 + 2.0 * wa2 - 2.0 * wa - 3.0) / den,
                (3.0 * wa3 - 2.0 * wa2 - 2.0 * wa + 3.0) / den,
                (wa - 1.0) * (wa2 - wa + 1.0) / den,
            ],
            cutoff: fc,
        }
    }

    /// One causal pass over `x` into `y`, with OpenSim's start: the first
    /// four outputs are the inputs, then the recursion from index 3.
    fn pass(&self, x: &[f64], y: &mut [f64]) {
        let n = x.len();
        let head = n.min(4);
        y[..head].copy_from_slice(&x[..head]);
        let (a, b) = (&self.a, &self.b);
        for i in 3..n {
            y[i] = a[0] * x[i] + a[1] * x[i - 1] + a[2] * x[i - 2] + a[3] * x[i - 3]
                - b[1] * y[i - 1]
                - b[2] * y[i - 2]
                - b[3] * y[i - 3];
        }
    }

    /// Zero-phase filtering: forward, then backward (`Signal::LowpassIIR`).
    pub fn filtfilt(&self, x: &[f64]) -> Vec<f64> {
        let n = x.len();
        let mut y = vec![0.0; n];
        self.pass(x, &mut y);
        y.reverse();
        let mut z = vec![0.0; n];
        self.pass(&y, &mut z);
        z.reverse();
        z
    }

    /// Gain of one pass at frequency `f` (Hz) for sample interval `dt`.
    pub fn gain(&self, f: f64, dt: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * f * dt;
        let z = |k: f64| (-(k * w)).sin_cos();
        let (mut nr, mut ni, mut dr, mut di) = (0.0, 0.0, 0.0, 0.0);
        for k in 0..4 {
            let (s, c) = z(k as f64);
            nr += self.a[k] * c;
            ni += self.a[k] * s;
            dr += self.b[k] * c;
            di += self.b[k] * s;
        }
        ((nr * nr + ni * ni) / (dr * dr + di * di)).sqrt()
    }
}

/// Smallest time step (`Storage::getMinTimeStep`); infinite below two rows.
pub fn min_time_step(time: &[f64]) -> f64 {
    time.windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min)
}

/// Whether `Storage::lowpassIIR` resamples: the average step exceeds the
/// smallest by more than machine epsilon (true of nearly every file whose
/// times are printed with a fixed number of decimals).
pub fn needs_resampling(time: &[f64]) -> bool {
    let n = time.len();
    if n < 2 {
        return false;
    }
    let avg = (time[n - 1] - time[0]) / (n - 1) as f64;
    avg - min_time_step(time) > f64::EPSILON
}

/// `Storage::resample(dt, 5)`: fit a quintic interpolating GCV spline to
/// each column and sample it from the first time, in steps of `dt`
/// accumulated as OpenSim adds them (`x += dt` while `x <= last`).
/// Returns the new times and columns.
pub fn resample(
    time: &[f64],
    columns: &[Vec<f64>],
    dt: f64,
) -> Result<(Vec<f64>, Vec<Vec<f64>>), GcvError> {
    const MAX_RESAMPLE_SIZE: f64 = 100_000.0;
    let (first, last) = (time[0], time[time.len() - 1]);
    let dt = if (last - first) / dt > MAX_RESAMPLE_SIZE {
        (last - first) / MAX_RESAMPLE_SIZE
    } else {
        dt
    };
    let set = GcvSplineSet::interpolate(5, time, columns.iter().map(Vec::as_slice))?;
    let mut new_time = Vec::new();
    let mut x = first;
    while x <= last {
        new_time.push(x);
        x += dt;
    }
    let new_columns = set
        .splines()
        .iter()
        .map(|s| new_time.iter().map(|&t| s.eval(t)).collect())
        .collect();
    Ok((new_time, new_columns))
}

/// Why [`lowpass_padded`] cannot filter.
#[derive(Debug, thiserror::Error)]
pub enum FilterError {
    /// Two rows share a time (no step to filter with).
    #[error("times repeat (smallest step {0}); expected increasing times to filter")]
    RepeatedTimes(f64),
    /// The resampling spline could not be fitted.
    #[error("resampling: {0}")]
    Resample(#[from] GcvError),
}

/// Columns padded, resampled and low-passed the way every OpenSim tool
/// does before splining coordinates (`Storage::pad`, then
/// `Storage::lowpassIIR`).
#[derive(Debug, Clone, PartialEq)]
pub struct Padded {
    /// The padded times (resampled to the smallest step when the steps
    /// were uneven).
    pub time: Vec<f64>,
    /// The filtered columns at those times.
    pub columns: Vec<Vec<f64>>,
    /// The padded times before resampling (the file's rows extended by
    /// the padding).
    pub padded_time: Vec<f64>,
    /// Whether the columns were resampled.
    pub resampled: bool,
    /// The cutoff the filter used (lowered to 0.49 fs when needed);
    /// `None` when fewer than 4 samples left nothing to filter.
    pub cutoff: Option<f64>,
}

/// Pad `columns` (sampled at `time`) by half their length each side,
/// resample them to the smallest step when the steps are uneven, and run
/// the forward-backward 3rd-order Butterworth filter at `fc` Hz, as
/// OpenSim's AnalyzeTool, InverseDynamicsTool and JointReaction do.
/// Fewer than 4 samples are returned padded but unfiltered, as OpenSim's
/// `Signal::LowpassIIR` leaves them.
pub fn lowpass_padded(time: &[f64], columns: &[Vec<f64>], fc: f64) -> Result<Padded, FilterError> {
    let n_pad = time.len() / 2;
    let padded_time = pad(time, n_pad);
    let mut columns: Vec<Vec<f64>> = columns.iter().map(|c| pad(c, n_pad)).collect();
    let mut time = padded_time.clone();
    let mut dt = min_time_step(&time);
    if dt < f64::EPSILON {
        return Err(FilterError::RepeatedTimes(dt));
    }
    let resampled = needs_resampling(&time);
    if resampled {
        let (t, c) = resample(&time, &columns, dt)?;
        time = t;
        columns = c;
        // Resampling may have widened the step (the 100000-sample cap).
        dt = min_time_step(&time);
    }
    let mut cutoff = None;
    if time.len() >= 4 {
        let filter = Butterworth3::new(dt, fc);
        cutoff = Some(filter.cutoff);
        for c in &mut columns {
            *c = filter.filtfilt(c);
        }
    }
    Ok(Padded {
        time,
        columns,
        padded_time,
        resampled,
        cutoff,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lowpass_padded_pads_resamples_uneven_steps_and_reports_the_cutoff() {
        let time: Vec<f64> = (0..40).map(|i| i as f64 * 0.01).collect();
        let cols = vec![time.iter().map(|t| t * t).collect::<Vec<f64>>()];
        let even = lowpass_padded(&time, &cols, 6.0).unwrap();
        assert!(!even.resampled);
        assert_eq!(even.time.len(), 40 + 2 * 20);
        assert_eq!(even.padded_time, even.time);
        assert_eq!(even.cutoff, Some(6.0));
        // 80 Hz is above half of 100 Hz: lowered as OpenSim lowers it.
        let lowered = lowpass_padded(&time, &cols, 80.0).unwrap().cutoff;
        assert!(
            lowered.is_some_and(|c| (c - 49.0).abs() < 1e-9),
            "{lowered:?}"
        );
        let mut uneven = time.clone();
        uneven[7] += 0.004;
        let u = lowpass_padded(&uneven, &cols, 6.0).unwrap();
        assert!(u.resampled);
        assert_eq!(u.padded_time.len(), 80);
        assert!(u
            .time
            .windows(2)
            .all(|w| (w[1] - w[0] - 0.006).abs() < 1e-12));
        let mut repeated = time.clone();
        repeated[5] = repeated[4];
        assert!(matches!(
            lowpass_padded(&repeated, &cols, 6.0),
            Err(FilterError::RepeatedTimes(_))
        ));
    }

    #[test]
    fn pad_reflects_and_negates() {
        let p = pad(&[1.0, 2.0, 4.0, 7.0], 2);
        assert_eq!(p, vec![-2.0, 0.0, 1.0, 2.0, 4.0, 7.0, 10.0, 12.0]);
        // A time column continues linearly.
        let t = pad(&[0.0, 0.1, 0.2, 0.3], 2);
        let want = [-0.2, -0.1, 0.0, 0.1, 0.2, 0.3, 0.4, 0.5];
        assert!(
            t.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-15),
            "{t:?}"
        );
    }

    #[test]
    fn pad_larger_than_the_signal_runs_in_rounds() {
        let p = pad(&[0.0, 1.0, 3.0], 4);
        assert_eq!(p.len(), 11);
        assert_eq!(&p[4..7], &[0.0, 1.0, 3.0]);
    }

    #[test]
    fn unit_gain_at_dc_and_clamped_cutoff() {
        let f = Butterworth3::new(0.01, 6.0);
        let sum_a: f64 = f.a.iter().sum();
        let sum_b: f64 = f.b.iter().sum();
        assert!((sum_a / sum_b - 1.0).abs() < 1e-12);
        assert_eq!(Butterworth3::new(0.01, 80.0).cutoff, 49.0);
    }
}
