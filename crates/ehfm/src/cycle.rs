//! The motion cycle (thesis 6.3.4.1, figure 4.1).
//!
//! The load is deemed to start and stop moving when the hand acceleration
//! crosses a threshold (0.6 m/s^2 by default). The signal is the mean of
//! the two hands' acceleration magnitudes, from either
//!
//! - the hand markers (RMC3, LMC3 by default), each coordinate fitted with
//!   Woltring's quintic GCV smoothing spline ([`msk_signal::gcvspl`]) and
//!   differentiated twice: the smoothing is chosen by generalized
//!   cross-validation, or from the marker noise when its standard
//!   deviation is given (GCVSPL mode 3); or
//! - an IK motion: the accelerations of the same markers as stations of
//!   the hand bodies, from the motion's GCV-splined q, qdot, qddot.
//!
//! The hands also accelerate while reaching for the box and after letting
//! it go, so which crossings bound the handling phase is decided by the
//! hand height: the grasp and the release are the first and last runs of
//! frames whose hand height is within `low_band` of its minimum. The load
//! comes on at the first upward crossing after the middle of the grasp run
//! and goes off at the last downward crossing before the middle of the
//! release run (crossing times interpolated linearly between frames). With
//! one low run only, the trial is a lift (hands end higher) or a lowering.

use std::path::Path;

use msk_formats::MarkerTable;
use msk_mechanics::kinematics::{self, Data};
use msk_mechanics::motion::Motion;
use msk_model::model::Model;
use msk_signal::gcvspl::{FitMode, Fitter};

use crate::EhfmError;

/// Options of the detection.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleOptions {
    /// Threshold on the mean hand acceleration magnitude (m/s^2).
    pub threshold: f64,
    /// Hand marker names, right then left (one name: a one-handed lift).
    pub hand_markers: Vec<String>,
    /// Marker noise standard deviation (m) for the smoothing spline;
    /// `None`: generalized cross-validation chooses the smoothing.
    pub noise_sd: Option<f64>,
    /// Degree of the smoothing spline (5: quintic; 7 also works).
    pub spline_degree: usize,
    /// Hand height band above its minimum that counts as "at the load" (m).
    pub low_band: f64,
}

impl Default for CycleOptions {
    fn default() -> Self {
        Self {
            threshold: 0.6,
            hand_markers: vec!["RMC3".into(), "LMC3".into()],
            noise_sd: None,
            spline_degree: 5,
            low_band: 0.02,
        }
    }
}

/// The hand signal the detection works on, one value per frame.
#[derive(Debug, Clone, PartialEq)]
pub struct HandSignal {
    /// Frame times (s).
    pub time: Vec<f64>,
    /// Mean hand acceleration magnitude (m/s^2).
    pub acceleration: Vec<f64>,
    /// Mean hand height (m, along -gravity).
    pub height: Vec<f64>,
}

/// The phases of a handling trial (figure 4.1), times in seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cycle {
    /// First frame time.
    pub start: f64,
    /// Load starts moving (0 % of the motion cycle, t_1).
    pub load_on: f64,
    /// Load stops moving (100 %, t_3).
    pub load_off: f64,
    /// Last frame time.
    pub end: f64,
    /// The lift: load on to the first downward crossing after it.
    pub lift: Option<[f64; 2]>,
    /// The lowering: the last upward crossing before load off to load off.
    pub lowering: Option<[f64; 2]>,
}

impl Cycle {
    /// The phases file `msk-ehfm cycle` writes: one `name start end` line
    /// per phase (seconds, 6 decimals): pre_handling, handling,
    /// post_handling, then lift and lowering when detected.
    pub fn phases_text(&self) -> String {
        let mut s = format!(
            "pre_handling {:.6} {:.6}\nhandling {:.6} {:.6}\npost_handling {:.6} {:.6}\n",
            self.start, self.load_on, self.load_on, self.load_off, self.load_off, self.end
        );
        if let Some(l) = self.lift {
            s += &format!("lift {:.6} {:.6}\n", l[0], l[1]);
        }
        if let Some(l) = self.lowering {
            s += &format!("lowering {:.6} {:.6}\n", l[0], l[1]);
        }
        s
    }

    /// Pre-handling phase.
    pub fn pre_handling(&self) -> [f64; 2] {
        [self.start, self.load_on]
    }
    /// Handling phase (the motion cycle).
    pub fn handling(&self) -> [f64; 2] {
        [self.load_on, self.load_off]
    }
    /// Post-handling phase.
    pub fn post_handling(&self) -> [f64; 2] {
        [self.load_off, self.end]
    }
    /// Whether the load is in the hands at `t`.
    pub fn is_handling(&self, t: f64) -> bool {
        t >= self.load_on && t <= self.load_off
    }
}

/// Hand signal from marker trajectories (`markers` in any unit; `up` is
/// the unit vertical, usually `-gravity / |gravity|`).
pub fn hand_signal_from_markers(
    markers: &MarkerTable,
    up: &nalgebra::Vector3<f64>,
    options: &CycleOptions,
    source: &Path,
) -> Result<HandSignal, EhfmError> {
    let markers = markers.to_meters();
    let n = markers.nframes();
    if n < 6 {
        return Err(EhfmError::input(
            source,
            format!("{n} frames are too few to differentiate twice (need at least 6)"),
        ));
    }
    let mode = match options.noise_sd {
        Some(sd) => FitMode::ErrorVariance(sd * sd),
        None => FitMode::Gcv,
    };
    let mut fitter = Fitter::new(options.spline_degree, &markers.time, None)
        .map_err(|e| EhfmError::input(source, format!("marker times: {e}")))?;
    let mut acc = vec![nalgebra::Vector3::zeros(); n];
    let mut out = HandSignal {
        time: markers.time.clone(),
        acceleration: vec![0.0; n],
        height: vec![0.0; n],
    };
    let hands = options.hand_markers.len() as f64;
    let mut column = vec![0.0; n];
    for name in &options.hand_markers {
        let k = markers.marker_index(name).ok_or_else(|| {
            EhfmError::input(
                source,
                format!("hand marker `{name}` is not in the marker file"),
            )
        })?;
        for axis in 0..3 {
            for (i, c) in column.iter_mut().enumerate() {
                *c = markers.frame(i)[k][axis];
                if !c.is_finite() {
                    return Err(EhfmError::input(
                        source,
                        format!(
                            "hand marker `{name}` is missing at frame {} (t = {}); fill gaps first",
                            i + 1,
                            markers.time[i]
                        ),
                    ));
                }
            }
            let spline = fitter
                .fit(&column, mode)
                .map_err(|e| EhfmError::Computation(format!("spline of `{name}`: {e}")))?;
            for (i, a) in acc.iter_mut().enumerate() {
                a[axis] = spline.derivative(markers.time[i], 2);
            }
        }
        for (i, a) in acc.iter().enumerate() {
            out.acceleration[i] += a.norm() / hands;
            out.height[i] += nalgebra::Vector3::from(markers.frame(i)[k]).dot(up) / hands;
        }
    }
    Ok(out)
}

/// Hand signal from a motion of `model`: the hand markers as stations of
/// their bodies, differentiated through the model's kinematics.
pub fn hand_signal_from_motion(
    model: &Model,
    motion: &Motion,
    options: &CycleOptions,
    source: &Path,
) -> Result<HandSignal, EhfmError> {
    let mut stations = Vec::new();
    for name in &options.hand_markers {
        let k = model.marker_index(name).ok_or_else(|| {
            EhfmError::input(
                source,
                format!("hand marker `{name}` is not in model `{}`", model.name),
            )
        })?;
        stations.push((model.markers[k].body, model.markers[k].location));
    }
    let g = model.gravity;
    let up = if g.norm() > 0.0 {
        -g / g.norm()
    } else {
        nalgebra::Vector3::y()
    };
    let mut data = Data::new(model);
    let n = motion.len();
    let mut out = HandSignal {
        time: motion.time.clone(),
        acceleration: vec![0.0; n],
        height: vec![0.0; n],
    };
    let hands = stations.len() as f64;
    for i in 0..n {
        kinematics::update(
            model,
            &mut data,
            motion.q(i),
            motion.qdot(i),
            motion.qddot(i),
        );
        for (b, p) in &stations {
            out.acceleration[i] +=
                kinematics::station_acceleration(model, &data, *b, p).norm() / hands;
            out.height[i] += kinematics::station_position(model, &data, *b, p).dot(&up) / hands;
        }
    }
    Ok(out)
}

fn crossing(s: &HandSignal, i: usize, threshold: f64) -> f64 {
    let (a0, a1) = (
        s.acceleration[i] - threshold,
        s.acceleration[i + 1] - threshold,
    );
    s.time[i] + (s.time[i + 1] - s.time[i]) * a0 / (a0 - a1)
}

fn up_after(s: &HandSignal, from: usize, thr: f64) -> Option<usize> {
    let a = &s.acceleration;
    (from..a.len().saturating_sub(1)).find(|&i| a[i] < thr && a[i + 1] >= thr)
}

fn down_before(s: &HandSignal, to: usize, thr: f64) -> Option<usize> {
    let a = &s.acceleration;
    (0..to.min(a.len().saturating_sub(1)))
        .rev()
        .find(|&i| a[i] >= thr && a[i + 1] < thr)
}

/// Detect the cycle in a hand signal (rules in the module docs).
pub fn detect(s: &HandSignal, options: &CycleOptions, source: &Path) -> Result<Cycle, EhfmError> {
    let n = s.time.len();
    let thr = options.threshold;
    let never = || {
        EhfmError::input(
            source,
            format!(
                "the hand acceleration never crosses the threshold {thr} m/s^2 around the grasp and release (max {:.3} m/s^2)",
                s.acceleration.iter().cloned().fold(0.0, f64::max)
            ),
        )
    };
    if n < 2 {
        return Err(never());
    }
    let min = s.height.iter().cloned().fold(f64::INFINITY, f64::min);
    let low: Vec<bool> = s
        .height
        .iter()
        .map(|h| *h <= min + options.low_band)
        .collect();
    let mut runs: Vec<[usize; 2]> = Vec::new();
    for (i, &is_low) in low.iter().enumerate() {
        if is_low {
            match runs.last_mut() {
                Some(r) if r[1] + 1 == i => r[1] = i,
                _ => runs.push([i, i]),
            }
        }
    }
    let (first, last) = match (runs.first(), runs.last()) {
        (Some(a), Some(b)) => (*a, *b),
        _ => return Err(never()),
    };
    let mid = |r: [usize; 2]| (r[0] + r[1]) / 2;
    let (on, off) = if runs.len() >= 2 {
        let on = up_after(s, mid(first), thr).ok_or_else(never)?;
        let off = down_before(s, mid(last), thr).ok_or_else(never)?;
        (on, off)
    } else {
        let before = s.height[..=first[0]].iter().sum::<f64>() / (first[0] + 1) as f64;
        let after = s.height[first[1]..].iter().sum::<f64>() / (n - first[1]) as f64;
        if after > before {
            (
                up_after(s, mid(first), thr).ok_or_else(never)?,
                down_before(s, n, thr).ok_or_else(never)?,
            )
        } else {
            (
                up_after(s, 0, thr).ok_or_else(never)?,
                down_before(s, mid(first), thr).ok_or_else(never)?,
            )
        }
    };
    if off <= on {
        return Err(never());
    }
    let load_on = crossing(s, on, thr);
    let load_off = crossing(s, off, thr);
    // The standing hold between lift and lowering is the longest run of
    // sub-threshold frames inside the handling phase.
    let mut hold: Option<[usize; 2]> = None;
    let mut i = on + 1;
    while i < off {
        if s.acceleration[i] < thr {
            let j = (i..=off).find(|&j| s.acceleration[j] >= thr).unwrap_or(off);
            if hold.is_none_or(|h| j - i > h[1] - h[0]) {
                hold = Some([i, j]);
            }
            i = j + 1;
        } else {
            i += 1;
        }
    }
    let lift_end = hold.map(|h| h[0] - 1);
    let lower_start = hold.map(|h| h[1] - 1);
    let two = runs.len() >= 2;
    Ok(Cycle {
        start: s.time[0],
        load_on,
        load_off,
        end: s.time[n - 1],
        lift: lift_end
            .filter(|_| two)
            .map(|i| [load_on, crossing(s, i, thr)]),
        lowering: lower_start
            .filter(|_| two)
            .map(|i| [crossing(s, i, thr), load_off]),
    })
}
