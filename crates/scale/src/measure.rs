//! Measurement-based scale factors (`ModelScaler::computeMeasurementScaleFactor`).
//!
//! For each marker pair, the experimental distance averaged over the
//! static trial's frames in the time range (`MarkerData::findFrameRange`:
//! from the last frame at or before the start to the first frame at or
//! after the end) is divided by the distance of the model markers in the
//! model's default pose; the measurement's factor is the mean over its
//! pairs, and it is written to the listed axes of the listed bodies.
//!
//! Differences from OpenSim, on purpose: a marker a measurement names that
//! is missing from the model or the trial is an error (OpenSim warns and
//! skips the measurement); frames where a pair's marker is missing are
//! left out of that pair's average (OpenSim's average turns NaN and the
//! measurement is skipped), and a pair with no usable frame is an error.

use nalgebra::Vector3;

use msk_formats::setup::Measurement;
use msk_formats::trc::MarkerTable;
use msk_mechanics::kinematics::{self, Data};
use msk_model::model::Model;

use crate::apply::default_pose;
use crate::error::ScaleError;
use crate::scale_set::ScaleSet;

/// One marker pair of a measurement.
#[derive(Debug, Clone, PartialEq)]
pub struct PairMeasure {
    /// The two markers.
    pub markers: [String; 2],
    /// Distance on the model in its default pose (m).
    pub model: f64,
    /// Mean experimental distance (m).
    pub experimental: f64,
    /// Frames averaged.
    pub frames: usize,
}

/// A measurement's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasureResult {
    /// Measurement name.
    pub name: String,
    /// Its pairs.
    pub pairs: Vec<PairMeasure>,
    /// Mean of `experimental / model` over the pairs.
    pub factor: f64,
}

/// `MarkerData::findFrameRange`: indices of the first and last frame averaged.
pub fn find_frame_range(
    time: &[f64],
    range: [f64; 2],
    source: &str,
) -> Result<(usize, usize), ScaleError> {
    let [t0, t1] = range;
    if time.is_empty() {
        return Err(ScaleError::input(source, "the static trial has no frames"));
    }
    if t0 > t1 {
        return Err(ScaleError::input(
            source,
            format!("time range {t0} to {t1}: start is after end"),
        ));
    }
    let n = time.len();
    if t1 < time[0] || t0 > time[n - 1] {
        return Err(ScaleError::input(
            source,
            format!(
                "time range {t0} to {t1} holds no frame of the static trial (data from {} to {} s)",
                time[0],
                time[n - 1]
            ),
        ));
    }
    let start = (0..n).rev().find(|&i| time[i] <= t0).unwrap_or(0);
    let end = (start..n).find(|&i| time[i] >= t1).unwrap_or(n - 1);
    Ok((start, end))
}

/// Measures distances between model markers in the default pose.
pub struct ModelMeasurer<'m> {
    model: &'m Model,
    data: Data,
}

impl<'m> ModelMeasurer<'m> {
    /// Pose `model` in its default configuration.
    pub fn new(model: &'m Model) -> Result<Self, ScaleError> {
        let q = default_pose(model)?;
        let mut data = Data::new(model);
        kinematics::update_positions(model, &mut data, &q);
        Ok(Self { model, data })
    }

    /// `ModelScaler::takeModelMeasurement`: `|m1 - m2|` with m2 expressed in m1's body.
    pub fn distance(&self, a: usize, b: usize) -> f64 {
        let (ma, mb) = (&self.model.markers[a], &self.model.markers[b]);
        let pb = self.data.body_pose[mb.body] * nalgebra::Point3::from(mb.location);
        let in_a = self.data.body_pose[ma.body].inverse() * pb;
        (ma.location - in_a.coords).norm()
    }
}

/// The scale factor of measurement `m` (`None` if it has no marker pairs,
/// as OpenSim skips such a measurement). `markers` must be in metres.
pub fn measure(
    measurer: &ModelMeasurer<'_>,
    markers: &MarkerTable,
    frames: (usize, usize),
    m: &Measurement,
    trial: &str,
) -> Result<Option<MeasureResult>, ScaleError> {
    let model = measurer.model;
    if m.marker_pairs.is_empty() {
        return Ok(None);
    }
    let mut pairs = Vec::with_capacity(m.marker_pairs.len());
    let mut sum = 0.0;
    for pair in &m.marker_pairs {
        let mut model_idx = [0usize; 2];
        let mut data_idx = [0usize; 2];
        for k in 0..2 {
            let name = &pair[k];
            model_idx[k] = model.marker_index(name).ok_or_else(|| {
                ScaleError::input(
                    format!("measurement {:?}", m.name),
                    format!(
                        "marker {name:?} is not in model {:?} (expected one of its {} markers, after the marker set file)",
                        model.name,
                        model.markers.len()
                    ),
                )
            })?;
            data_idx[k] = markers.marker_index(name).ok_or_else(|| {
                ScaleError::input(
                    format!("measurement {:?}", m.name),
                    format!("marker {name:?} is not in the static trial {trial}"),
                )
            })?;
        }
        let d_model = measurer.distance(model_idx[0], model_idx[1]);
        let (mut total, mut count) = (0.0, 0usize);
        for row in frames.0..=frames.1 {
            let f = markers.frame(row);
            let d: Vector3<f64> = Vector3::from(f[data_idx[1]]) - Vector3::from(f[data_idx[0]]);
            let d = d.norm();
            if d.is_finite() {
                total += d;
                count += 1;
            }
        }
        if count == 0 {
            return Err(ScaleError::input(
                trial,
                format!(
                    "measurement {:?}: markers {:?} and {:?} are never both present in frames {} to {} (times {} to {}); no usable frame",
                    m.name,
                    pair[0],
                    pair[1],
                    frames.0 + 1,
                    frames.1 + 1,
                    markers.time[frames.0],
                    markers.time[frames.1]
                ),
            ));
        }
        let experimental = total / count as f64;
        if d_model.is_nan() || d_model <= 0.0 {
            return Err(ScaleError::input(
                format!("measurement {:?}", m.name),
                format!(
                    "model markers {:?} and {:?} coincide in the default pose; cannot form a ratio",
                    pair[0], pair[1]
                ),
            ));
        }
        sum += experimental / d_model;
        pairs.push(PairMeasure {
            markers: pair.clone(),
            model: d_model,
            experimental,
            frames: count,
        });
    }
    Ok(Some(MeasureResult {
        name: m.name.clone(),
        factor: sum / m.marker_pairs.len() as f64,
        pairs,
    }))
}

/// `Measurement::applyScaleFactor`: write `factor` to the named axes of
/// the named bodies. Returns warnings for bodies or axes that match nothing.
pub fn apply_measurement(set: &mut ScaleSet, m: &Measurement, factor: f64) -> Vec<String> {
    let mut warnings = Vec::new();
    for b in &m.body_scales {
        for axis in &b.axes {
            let k = match axis.as_str() {
                "x" | "X" => 0,
                "y" | "Y" => 1,
                "z" | "Z" => 2,
                other => {
                    warnings.push(format!(
                        "measurement {:?}: body {:?}: axis {other:?} is not X, Y or Z; ignored",
                        m.name, b.name
                    ));
                    continue;
                }
            };
            if set.set_axis(&b.name, k, factor) == 0 {
                warnings.push(format!(
                    "measurement {:?}: body {:?} is not a frame of the model; ignored",
                    m.name, b.name
                ));
                break;
            }
        }
    }
    warnings
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_range_follows_marker_data() {
        let t = [0.0, 0.5, 1.0, 1.5, 2.0];
        // Last frame at or before the start, first at or after the end.
        assert_eq!(find_frame_range(&t, [0.7, 1.2], "x").unwrap(), (1, 3));
        assert_eq!(find_frame_range(&t, [1.0, 1.5], "x").unwrap(), (2, 3));
        // A window wholly before the data is refused (OpenSim would use frame 0).
        assert!(find_frame_range(&t, [-1.0, -1.0], "x").is_err());
        assert_eq!(find_frame_range(&t, [-1.0, 0.0], "x").unwrap(), (0, 0));
        assert!(find_frame_range(&t, [3.0, 4.0], "x").is_err());
        assert!(find_frame_range(&t, [1.0, 0.5], "x").is_err());
        assert!(find_frame_range(&[], [0.0, 1.0], "x").is_err());
    }
}
