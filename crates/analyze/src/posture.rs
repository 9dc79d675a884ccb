//! Static symmetric trunk-flexion postures (thesis chapter 5, study 3).
//!
//! A total trunk flexion θ (degrees, 0 to 120 in the study) is divided
//! between the pelvis and the lumbar spine by the lumbopelvic ratio
//! `LPR = lumbar / pelvis` of Bruno et al. (2015), as the thesis describes
//! it (D-SI.3.1): about 2.5 at 12° of trunk flexion falling to 1.0 at 121°.
//! [`LUMBOPELVIC_RATIO`] holds those two points; the ratio is linear in θ
//! between them and held constant outside (so 2.5 below 12°, 1.0 above
//! 121°). Then `pelvis = θ / (1 + LPR)` and `lumbar = θ LPR / (1 + LPR)`.
//!
//! The lumbar flexion is distributed over the levels L5/S1 to L1/L2 in
//! proportion to per-level weights: a model whose L4/L5 to L1/L2 flexion
//! coordinates are coupled to `L5_S1_FE` by linear `CoordinateCouplerConstraint`s
//! (the project's lifting model) uses its own coupler slopes; a model with
//! independent levels (the FATLS-lineage cyclist model) gets
//! [`LUMBAR_WEIGHTS`], the lifting model's slopes (L5/S1 12.5 %, L4/L5
//! 18.5 %, L3/L4 20.4 %, L2/L3 23.1 %, L1/L2 25.5 %), so both models bend
//! alike. Thoracic levels stay at their defaults (the thorax moves rigidly
//! on L1). A model with an abdomen body (`Abs_FE`) gets the thesis' rule for
//! it (D-SI.3.1): abdomen flexion = lumbar flexion − pelvic flexion. The
//! hips flex with the pelvis (`hip_flexion_r/l`), so the thighs stay
//! vertical, as when standing; knees, ankles and arms keep their defaults
//! (the arms move with the thorax).
//!
//! Signs come from the kinematics, not from names: a coordinate's flexion
//! is the rotation of its child body about ground −z (OpenSim's x forward,
//! y up) per unit of coordinate at the default pose, so `pelvis_tilt`
//! (about +z) is negated and `L5_S1_FE` (about −z) is not. Every axis used
//! must be sagittal (|z component| > 0.99) or the model is refused, and
//! every coordinate moved must stay inside its range.
//!
//! [`compose`] returns the coordinates (radians or metres, one per model
//! coordinate, dependent coupled coordinates evaluated from their couplers)
//! and the split; [`to_table`] repeats them over `frames` rows (the
//! solvers' quintic splines need 6) for a static `.mot` in degrees.

use msk_formats::Table;
use msk_mechanics::kinematics::{update_positions, Data};
use msk_model::model::{Constraint, CoordIndex, Model, MotionType};

use crate::AnalysisError;

/// Lumbopelvic ratio (lumbar / pelvic flexion) against total trunk flexion
/// (degrees): Bruno et al. 2015 (J Biomech Eng 137:081003), the two points
/// the thesis quotes (D-SI.3.1), linear between them, constant outside.
pub const LUMBOPELVIC_RATIO: [(f64, f64); 2] = [(12.0, 2.5), (121.0, 1.0)];

/// The lumbar levels, caudal first, and their flexion coordinates.
pub const LUMBAR_LEVELS: [&str; 5] = ["L5_S1", "L4_L5", "L3_L4", "L2_L3", "L1_L2"];

/// Per-level weights of lumbar flexion for models without couplers: the
/// project's lifting model's `*_FE` couplers (L4/L5 = 1.48 L5/S1, ...).
pub const LUMBAR_WEIGHTS: [f64; 5] = [1.0, 1.48, 1.632, 1.848, 2.04];

/// The pelvis flexion coordinate.
const PELVIS: &str = "pelvis_tilt";
/// Hip flexion coordinates: set so that the thighs keep their default
/// orientation in ground (the pelvis rotates about the hips of a standing
/// subject, so the hanging legs need no hip moment).
const HIPS: [&str; 2] = ["hip_flexion_r", "hip_flexion_l"];
/// The abdomen flexion coordinate of FATLS-lineage models.
const ABDOMEN: &str = "Abs_FE";

/// The lumbopelvic ratio at total trunk flexion `theta_deg`.
pub fn lumbopelvic_ratio(theta_deg: f64) -> f64 {
    let [(t0, r0), (t1, r1)] = LUMBOPELVIC_RATIO;
    let s = ((theta_deg - t0) / (t1 - t0)).clamp(0.0, 1.0);
    r0 + s * (r1 - r0)
}

/// One composed posture.
#[derive(Debug, Clone, PartialEq)]
pub struct Posture {
    /// Requested total trunk flexion (degrees).
    pub total_deg: f64,
    /// Lumbopelvic ratio used.
    pub ratio: f64,
    /// Pelvic flexion (degrees).
    pub pelvis_deg: f64,
    /// Flexion of each lumbar level (name, degrees), caudal first.
    pub lumbar_deg: Vec<(String, f64)>,
    /// Abdomen flexion (degrees) when the model has `Abs_FE`.
    pub abdomen_deg: Option<f64>,
    /// Every model coordinate (rad or m).
    pub q: Vec<f64>,
}

impl Posture {
    /// Total lumbar flexion (degrees).
    pub fn lumbar_total_deg(&self) -> f64 {
        self.lumbar_deg.iter().map(|(_, d)| d).sum()
    }
}

/// How a model's coordinates carry the flexion.
#[derive(Debug, Clone)]
struct Map {
    /// (coordinate, flexion per unit coordinate: +1 or −1).
    pelvis: (CoordIndex, f64),
    /// Per level: (coordinate to set, or None when coupled; sign; weight).
    lumbar: Vec<(Option<CoordIndex>, f64, f64)>,
    abdomen: Option<(CoordIndex, f64)>,
    /// Hip flexion coordinates (and signs) that keep the thighs vertical.
    hips: Vec<(CoordIndex, f64)>,
}

fn input(msg: String) -> AnalysisError {
    AnalysisError::Input(msg)
}

fn coordinate(model: &Model, name: &str) -> Result<CoordIndex, AnalysisError> {
    model
        .coordinate_index(name)
        .ok_or_else(|| input(format!("model {}: no coordinate {name}", model.name)))
}

/// Flexion (rotation about ground −z) per unit of coordinate `c` at `q`.
fn flexion_sign(model: &Model, data: &Data, c: CoordIndex) -> Result<f64, AnalysisError> {
    let col = data
        .column_coordinate
        .iter()
        .position(|&k| k == c)
        .ok_or_else(|| {
            input(format!(
                "coordinate {} moves no joint",
                model.coordinates[c].name
            ))
        })?;
    let w = data.column_angular[col];
    if w.norm() < 1e-12 || (w.z / w.norm()).abs() < 0.99 {
        return Err(input(format!(
            "model {}: coordinate {} does not rotate about the sagittal axis (ground z) at the default pose: {:?}",
            model.name, model.coordinates[c].name, w
        )));
    }
    Ok(-w.z.signum())
}

/// The coupler making `dep` a linear function of `ind`: its slope.
fn coupler_slope(model: &Model, dep: CoordIndex, ind: CoordIndex) -> Option<f64> {
    model.constraints.iter().find_map(|c| match c {
        Constraint::CoordinateCoupler {
            enforced: true,
            independent,
            dependent,
            function,
            scale_factor,
            ..
        } if *dependent == dep && independent.as_slice() == [ind] => {
            let [f0, slope, _] = function.eval(0.0);
            (f0.abs() < 1e-12).then_some(slope * scale_factor)
        }
        _ => None,
    })
}

fn is_dependent(model: &Model, c: CoordIndex) -> bool {
    model.constraints.iter().any(|k| {
        matches!(k, Constraint::CoordinateCoupler { enforced: true, dependent, .. } if *dependent == c)
    })
}

fn map(model: &Model, data: &Data) -> Result<Map, AnalysisError> {
    let pelvis = coordinate(model, PELVIS)?;
    let pelvis = (pelvis, flexion_sign(model, data, pelvis)?);
    let base = coordinate(model, "L5_S1_FE")?;
    let mut lumbar = Vec::with_capacity(LUMBAR_LEVELS.len());
    for (k, level) in LUMBAR_LEVELS.iter().enumerate() {
        let c = coordinate(model, &format!("{level}_FE"))?;
        let sign = flexion_sign(model, data, c)?;
        if k == 0 {
            lumbar.push((Some(c), sign, 1.0));
        } else if is_dependent(model, c) {
            let slope = coupler_slope(model, c, base).ok_or_else(|| {
                input(format!(
                    "model {}: {level}_FE is coupled, but not linearly to L5_S1_FE through the origin",
                    model.name
                ))
            })?;
            lumbar.push((None, sign, slope * sign / lumbar[0].1));
        } else {
            lumbar.push((Some(c), sign, LUMBAR_WEIGHTS[k]));
        }
    }
    if lumbar.iter().any(|&(_, _, w)| !(w.is_finite() && w > 0.0)) {
        return Err(input(format!(
            "model {}: a lumbar level's coupler does not flex with L5/S1",
            model.name
        )));
    }
    let abdomen = match model.coordinate_index(ABDOMEN) {
        Some(c) if !is_dependent(model, c) => Some((c, flexion_sign(model, data, c)?)),
        _ => None,
    };
    let mut hips = Vec::new();
    for name in HIPS {
        if let Some(c) = model.coordinate_index(name) {
            if !is_dependent(model, c) {
                hips.push((c, flexion_sign(model, data, c)?));
            }
        }
    }
    Ok(Map {
        pelvis,
        lumbar,
        abdomen,
        hips,
    })
}

/// Evaluates every enforced single-argument coupler (in order) so that
/// dependent coordinates agree with their independent ones.
fn apply_couplers(model: &Model, q: &mut [f64]) {
    for c in &model.constraints {
        if let Constraint::CoordinateCoupler {
            enforced: true,
            independent,
            dependent,
            function,
            scale_factor,
            ..
        } = c
        {
            if let [ind] = independent.as_slice() {
                q[*dependent] = scale_factor * function.eval(q[*ind])[0];
            }
        }
    }
}

/// The posture of `model` at total trunk flexion `total_deg` (degrees).
pub fn compose(model: &Model, total_deg: f64) -> Result<Posture, AnalysisError> {
    if !total_deg.is_finite() {
        return Err(input(format!("trunk flexion {total_deg} is not a number")));
    }
    let mut q: Vec<f64> = model.coordinates.iter().map(|c| c.default_value).collect();
    apply_couplers(model, &mut q);
    let q0 = q.clone();
    let mut data = Data::new(model);
    update_positions(model, &mut data, &q);
    let m = map(model, &data)?;
    let ratio = lumbopelvic_ratio(total_deg);
    let pelvis_deg = total_deg / (1.0 + ratio);
    let lumbar_total = total_deg * ratio / (1.0 + ratio);
    let weights: f64 = m.lumbar.iter().map(|&(_, _, w)| w).sum();
    let lumbar_deg: Vec<(String, f64)> = LUMBAR_LEVELS
        .iter()
        .zip(&m.lumbar)
        .map(|(level, &(_, _, w))| (level.to_string(), lumbar_total * w / weights))
        .collect();
    let (pc, ps) = m.pelvis;
    q[pc] = model.coordinates[pc].default_value + ps * pelvis_deg.to_radians();
    for &(c, s) in &m.hips {
        q[c] = model.coordinates[c].default_value - s * pelvis_deg.to_radians();
    }
    for ((_, deg), &(c, s, _)) in lumbar_deg.iter().zip(&m.lumbar) {
        if let Some(c) = c {
            q[c] = model.coordinates[c].default_value + s * deg.to_radians();
        }
    }
    let abdomen_deg = m.abdomen.map(|(c, s)| {
        let d = lumbar_total - pelvis_deg;
        q[c] = model.coordinates[c].default_value + s * d.to_radians();
        d
    });
    apply_couplers(model, &mut q);
    // Every coordinate the posture moves stays inside its range (clamped or
    // not: a posture outside the model's ranges is not one it describes).
    for (c, coord) in model.coordinates.iter().enumerate() {
        let [lo, hi] = coord.range;
        if q[c] != q0[c] && !(lo..=hi).contains(&q[c]) {
            return Err(input(format!(
                "model {}: {} = {} at {total_deg}° of trunk flexion is outside its range [{lo}, {hi}]",
                model.name, coord.name, q[c]
            )));
        }
    }
    Ok(Posture {
        total_deg,
        ratio,
        pelvis_deg,
        lumbar_deg,
        abdomen_deg,
        q,
    })
}

/// The posture as a static motion: every coordinate over `frames` rows
/// 0.01 s apart, rotations in degrees.
pub fn to_table(model: &Model, posture: &Posture, frames: usize) -> Table {
    let labels = model.coordinates.iter().map(|c| c.name.clone()).collect();
    let mut t = Table::new(format!("trunk_flexion_{}", posture.total_deg), labels);
    t.in_degrees = true;
    t.description.push(format!(
        "Static trunk flexion {} deg: pelvis {:.6} deg, lumbar {:.6} deg (lumbopelvic ratio {:.6}, Bruno et al. 2015)",
        posture.total_deg,
        posture.pelvis_deg,
        posture.lumbar_total_deg(),
        posture.ratio
    ));
    let row: Vec<f64> = model
        .coordinates
        .iter()
        .zip(&posture.q)
        .map(|(c, &v)| match c.motion_type {
            MotionType::Rotational => v.to_degrees(),
            _ => v,
        })
        .collect();
    for k in 0..frames {
        t.time.push(k as f64 * 0.01);
        t.data.extend_from_slice(&row);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use std::path::PathBuf;

    fn lifting() -> Model {
        let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/models/lifting_75kg.osim");
        msk_model::osim::read(&p).expect("lifting model").model
    }

    /// Rotation of `body` about ground −z between the default pose and `q`
    /// (degrees): the composed flexion as the kinematics see it.
    fn body_flexion(model: &Model, q: &[f64], body: &str) -> f64 {
        let b = model.body_index(body).expect("body");
        let mut data = Data::new(model);
        let mut q0: Vec<f64> = model.coordinates.iter().map(|c| c.default_value).collect();
        apply_couplers(model, &mut q0);
        update_positions(model, &mut data, &q0);
        let r0 = data.body_pose[b].rotation;
        update_positions(model, &mut data, q);
        let r = data.body_pose[b].rotation * r0.inverse();
        let (axis, angle) = r
            .axis_angle()
            .map(|(a, t)| (a.into_inner(), t))
            .unwrap_or((Vector3::z(), 0.0));
        assert!(
            angle < 1e-9 || axis.z.abs() > 1.0 - 1e-9,
            "not a sagittal rotation: {axis:?}"
        );
        -(axis.z * angle).to_degrees()
    }

    #[test]
    fn ratio_as_tabled() {
        assert_eq!(lumbopelvic_ratio(0.0), 2.5);
        assert_eq!(lumbopelvic_ratio(12.0), 2.5);
        assert_eq!(lumbopelvic_ratio(121.0), 1.0);
        assert_eq!(lumbopelvic_ratio(150.0), 1.0);
        assert!((lumbopelvic_ratio(66.5) - 1.75).abs() < 1e-12);
    }

    fn check(model: &Model, top: &str) {
        for k in 0..=12 {
            let total = 10.0 * k as f64;
            let p = compose(model, total).expect("posture");
            let sum = p.pelvis_deg + p.lumbar_total_deg();
            assert!(
                (sum - total).abs() < 1e-12,
                "{total}: pelvis + lumbar = {sum}"
            );
            if total > 0.0 {
                let r = p.lumbar_total_deg() / p.pelvis_deg;
                assert!(
                    (r - lumbopelvic_ratio(total)).abs() < 1e-12,
                    "{total}: ratio {r}"
                );
            }
            // The coordinates written carry that flexion: the rotation of the
            // pelvis and of the top lumbar body in ground.
            let pelvis = body_flexion(model, &p.q, "pelvis");
            assert!(
                (pelvis - p.pelvis_deg).abs() < 1e-9,
                "{total}: pelvis {pelvis}"
            );
            for femur in ["femur_r", "femur_l"] {
                let f = body_flexion(model, &p.q, femur);
                assert!(f.abs() < 1e-9, "{total}: {femur} flexed {f}");
            }
            let trunk = body_flexion(model, &p.q, top);
            assert!(
                (trunk - total).abs() < 1e-9,
                "{total}: {top} flexed {trunk}"
            );
        }
    }

    #[test]
    fn lifting_model_composes_the_requested_flexion() {
        let m = lifting();
        check(&m, "thorax");
        // Its couplers distribute the lumbar flexion: L1/L2 = 2.04 L5/S1.
        let p = compose(&m, 60.0).expect("posture");
        let l = &p.lumbar_deg;
        assert!((l[4].1 / l[0].1 - 2.04).abs() < 1e-12, "{l:?}");
        assert!(p.abdomen_deg.is_none());
    }

    #[test]
    fn cyclist_model_composes_the_requested_flexion() {
        let Some(path) = msk_test_support::reference::reference_file(
            "cyclist_model_composes_the_requested_flexion",
            "spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim",
        ) else {
            return;
        };
        let m = msk_model::osim::read(&path).expect("cyclist model").model;
        check(&m, "lumbar1");
        let p = compose(&m, 60.0).expect("posture");
        let w: f64 = LUMBAR_WEIGHTS.iter().sum();
        for ((_, d), wk) in p.lumbar_deg.iter().zip(LUMBAR_WEIGHTS) {
            assert!((d - p.lumbar_total_deg() * wk / w).abs() < 1e-12);
        }
        let abs = p.abdomen_deg.expect("Abs_FE");
        assert!((abs - (p.lumbar_total_deg() - p.pelvis_deg)).abs() < 1e-12);
    }

    #[test]
    fn refuses_a_model_without_the_coordinates() {
        let mut m = lifting();
        assert!(compose(&m, f64::NAN).is_err());
        for c in m.coordinates.iter_mut().filter(|c| c.name == "pelvis_tilt") {
            c.name = "tilt".into();
        }
        let e = compose(&m, 30.0).expect_err("no pelvis_tilt");
        assert!(e.to_string().contains("pelvis_tilt"), "{e}");
    }
}
