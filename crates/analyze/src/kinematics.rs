//! OpenSim's PointKinematics and BodyKinematics (`OpenSim/Analyses/PointKinematics.cpp`,
//! `BodyKinematics.cpp`) on a motion's frames.
//!
//! Positions come from q, velocities from q-dot and accelerations from
//! q-ddot of the motion (the coordinates' quintic spline, after the
//! optional low-pass). OpenSim's analyses realize accelerations by forward
//! dynamics under the model's forces instead; for a measured motion that
//! the model's forces do not reproduce the two differ, and the kinematic one
//! is what a motion-capture user means.
//!
//! Columns are the ones OpenSim constructs: `<point_name>_X/_Y/_Z`, and
//! `<body>_X/_Y/_Z/_Ox/_Oy/_Oz` plus `center_of_mass_X/_Y/_Z`. (OpenSim 4.6
//! itself writes PointKinematics columns as `state_0..2`: the analysis
//! builds its labels after allocating its storages; the intended labels
//! are kept here.)

use nalgebra::Vector3;

use super::{AnalysisError, Output};
use msk_formats::Table;
use msk_mechanics::kinematics::{self, Data};
use msk_mechanics::motion::Motion;
use msk_model::model::{BodyIndex, Model};
use msk_model::rotation::xyz_angles;

/// A body by name (or by a path ending in its name).
pub fn body_index(model: &Model, name: &str, what: &str) -> Result<BodyIndex, AnalysisError> {
    let short = name.rsplit('/').next().unwrap_or(name);
    model.body_index(short).ok_or_else(|| {
        let known: Vec<&str> = model.bodies.iter().map(|b| b.name.as_str()).collect();
        AnalysisError::Input(format!(
            "{what} {name:?} is not a body of the model (bodies: {})",
            known.join(", ")
        ))
    })
}

/// PointKinematics: a point fixed on a body.
#[derive(Debug, Clone, PartialEq)]
pub struct PointKinematics {
    /// The body the point is fixed on.
    pub body: BodyIndex,
    /// The point in the body's frame (m).
    pub point: Vector3<f64>,
    /// Express the results in this body's frame (`relative_to_body_name`).
    pub relative_to: Option<BodyIndex>,
    /// Name in the columns and files.
    pub point_name: String,
}

impl PointKinematics {
    /// From the analysis's properties; `relative_to` `none` (or absent) is ground.
    pub fn new(
        model: &Model,
        body: &str,
        point: [f64; 3],
        relative_to: Option<&str>,
        point_name: &str,
    ) -> Result<Self, AnalysisError> {
        let relative_to = match relative_to {
            Some(name) if !name.is_empty() && name != "none" => {
                Some(body_index(model, name, "relative_to_body_name")?)
            }
            _ => None,
        };
        Ok(Self {
            body: body_index(model, body, "body_name")?,
            point: Vector3::from(point),
            relative_to,
            point_name: point_name.to_string(),
        })
    }

    /// Position, velocity and acceleration tables (suffixes
    /// `<point>_pos|_vel|_acc`).
    pub fn run(&self, model: &Model, motion: &Motion) -> Result<Vec<Output>, AnalysisError> {
        let labels: Vec<String> = ["X", "Y", "Z"]
            .iter()
            .map(|a| format!("{}_{a}", self.point_name))
            .collect();
        let mut tables = [
            Table::new("PointPosition", labels.clone()),
            Table::new("PointVelocity", labels.clone()),
            Table::new("PointAcceleration", labels),
        ];
        let mut data = Data::new(model);
        for frame in 0..motion.len() {
            let (q, qdot, qddot) = (motion.q(frame), motion.qdot(frame), motion.qddot(frame));
            kinematics::update(model, &mut data, q, qdot, qddot);
            let mut p = kinematics::station_position(model, &data, self.body, &self.point);
            let mut v = kinematics::station_velocity(model, &data, self.body, &self.point);
            let mut a = kinematics::station_acceleration(model, &data, self.body, &self.point);
            if let Some(r) = self.relative_to {
                // As PointKinematics: the position becomes a station of the
                // other body; velocity and acceleration are only re-expressed.
                let pose = &data.body_pose[r];
                p = pose.inverse_transform_point(&p.into()).coords;
                v = pose.rotation.inverse_transform_vector(&v);
                a = pose.rotation.inverse_transform_vector(&a);
            }
            for (table, value) in tables.iter_mut().zip([p, v, a]) {
                table.push_row(motion.time[frame], value.as_slice())?;
            }
        }
        Ok(tables
            .into_iter()
            .zip(["pos", "vel", "acc"])
            .map(|(table, s)| Output::new(format!("{}_{s}", self.point_name), table))
            .collect())
    }
}

/// BodyKinematics: mass-centre positions, body-fixed XYZ angles and their
/// rates of bodies and of the whole body.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyKinematics {
    /// The bodies, in the order asked.
    pub bodies: Vec<BodyIndex>,
    /// Add the whole-body centre of mass (`all` or `center_of_mass`).
    pub center_of_mass: bool,
    /// Express velocities and accelerations in each body's frame.
    pub local: bool,
    /// Angles and angular rates in degrees.
    pub in_degrees: bool,
}

impl BodyKinematics {
    /// From the analysis's `bodies` list (`all`, `center_of_mass` or names).
    pub fn new(
        model: &Model,
        names: &[String],
        local: bool,
        in_degrees: bool,
    ) -> Result<Self, AnalysisError> {
        let mut bodies = Vec::new();
        let mut center_of_mass = false;
        for name in names {
            match name.as_str() {
                "all" => {
                    bodies = (1..model.bodies.len()).collect();
                    center_of_mass = true;
                    break;
                }
                "center_of_mass" => center_of_mass = true,
                other => bodies.push(body_index(model, other, "body")?),
            }
        }
        Ok(Self {
            bodies,
            center_of_mass,
            local,
            in_degrees,
        })
    }

    /// The three tables (suffixes `pos_global`, `vel_global|vel_bodyLocal`,
    /// `acc_global|acc_bodyLocal`).
    pub fn run(&self, model: &Model, motion: &Motion) -> Result<Vec<Output>, AnalysisError> {
        let mut labels = Vec::new();
        for &b in &self.bodies {
            let n = &model.bodies[b].name;
            for s in ["X", "Y", "Z", "Ox", "Oy", "Oz"] {
                labels.push(format!("{n}_{s}"));
            }
        }
        if self.center_of_mass {
            labels.extend(["X", "Y", "Z"].map(|s| format!("center_of_mass_{s}")));
        }
        let description = self.description(model);
        let mut tables = ["Positions", "Velocities", "Accelerations"].map(|name| {
            let mut t = Table::new(name, labels.clone());
            t.in_degrees = self.in_degrees;
            t.description = description.clone();
            t
        });
        let angle_scale = if self.in_degrees {
            180.0 / std::f64::consts::PI
        } else {
            1.0
        };
        let mut data = Data::new(model);
        let mut rows = [
            vec![0.0; labels.len()],
            vec![0.0; labels.len()],
            vec![0.0; labels.len()],
        ];
        for frame in 0..motion.len() {
            let (q, qdot, qddot) = (motion.q(frame), motion.qdot(frame), motion.qddot(frame));
            kinematics::update(model, &mut data, q, qdot, qddot);
            for (k, &b) in self.bodies.iter().enumerate() {
                let com = model.bodies[b].mass_center;
                let pose = &data.body_pose[b];
                let p = kinematics::station_position(model, &data, b, &com);
                let angles: [f64; 3] = xyz_angles(pose.rotation.matrix()).into();
                let mut v = kinematics::station_velocity(model, &data, b, &com);
                let mut w = data.body_angular_velocity[b];
                let mut a = kinematics::station_acceleration(model, &data, b, &com);
                let mut alpha = data.body_angular_acceleration[b];
                if self.local {
                    let r = &pose.rotation;
                    v = r.inverse_transform_vector(&v);
                    w = r.inverse_transform_vector(&w);
                    a = r.inverse_transform_vector(&a);
                    alpha = r.inverse_transform_vector(&alpha);
                }
                let i = 6 * k;
                rows[0][i..i + 3].copy_from_slice(p.as_slice());
                rows[1][i..i + 3].copy_from_slice(v.as_slice());
                rows[2][i..i + 3].copy_from_slice(a.as_slice());
                for j in 0..3 {
                    rows[0][i + 3 + j] = angles[j] * angle_scale;
                    rows[1][i + 3 + j] = w[j] * angle_scale;
                    rows[2][i + 3 + j] = alpha[j] * angle_scale;
                }
            }
            if self.center_of_mass {
                let com = kinematics::mass_center(model, &data);
                let i = 6 * self.bodies.len();
                rows[0][i..i + 3].copy_from_slice(com.position.as_slice());
                rows[1][i..i + 3].copy_from_slice(com.velocity.as_slice());
                rows[2][i..i + 3].copy_from_slice(com.acceleration.as_slice());
            }
            for (table, row) in tables.iter_mut().zip(&rows) {
                table.push_row(motion.time[frame], row)?;
            }
        }
        let frame = if self.local { "bodyLocal" } else { "global" };
        let suffixes = [
            "pos_global".to_string(),
            format!("vel_{frame}"),
            format!("acc_{frame}"),
        ];
        Ok(tables
            .into_iter()
            .zip(suffixes)
            .map(|(table, s)| Output::new(s, table))
            .collect())
    }

    /// `BodyKinematics::constructDescription`.
    fn description(&self, model: &Model) -> Vec<String> {
        let expressed = if self.local { "body-local" } else { "ground" };
        [
            "".to_string(),
            "This file contains the kinematics (positions and orientations,".to_string(),
            "velocities and angular velocities, or accelerations and angular accelerations)"
                .to_string(),
            format!("of the centers of mass of the body segments in model {}.", model.name),
            "".to_string(),
            "Body segment orientations are described using body-fixed X-Y-Z Euler angles."
                .to_string(),
            "".to_string(),
            format!("Angular velocities and accelerations are expressed in the {expressed} frame."),
            "".to_string(),
            "Units are S.I. units (seconds, meters, Newtons, ...)".to_string(),
            "If the header above contains a line with 'inDegrees', this indicates whether rotational values are in degrees (yes) or radians (no).".to_string(),
            "".to_string(),
        ]
        .into()
    }
}
