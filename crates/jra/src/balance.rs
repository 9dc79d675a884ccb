//! Whether the forces msk-jra is given balance the motion it computes.
//!
//! Joint reactions from a force file are only meaningful when the forces
//! produce the motion: static optimization solves `sum_i r_i F_i = tau`
//! for the kinematics *it* computed. When msk-jra's kinematics differ
//! (another low-pass, another time range, another model or external
//! loads) the generalized forces no longer balance, and under kinematic
//! accelerations the difference goes into the joint reactions.
//!
//! Per frame, at msk-jra's kinematic accelerations, the unbalanced
//! generalized force of every free coordinate (not locked, not prescribed,
//! not the dependent side of a coupler) is
//!
//! ```text
//! u = (M qddot + C - G - f_passive - f_external) - f_actuators
//! ```
//!
//! projected through the enforced couplers as static optimization builds
//! its rows (`Coupling::project`), less the part an enforced weld or point
//! constraint could carry (its reaction is not in a force file: least
//! squares on the constraint's generalized-force columns). Over the trial,
//! per coordinate: the RMS and largest `|u|`, the RMS of what the motion
//! needs (`required`, the coordinate's typical moment) and of what the
//! reserve and residual actuators (every non-muscle actuator) supplied.
//!
//! A coordinate is **unbalanced** when its RMS exceeds both
//! [`RELATIVE_LIMIT`] of its required RMS and a floor scaled by the body
//! weight `W` (total mass times gravity): [`FORCE_FLOOR`] `x W` for a
//! translation, [`MOMENT_FLOOR`] `x W` (N m per N) for any other
//! coordinate (3.7 N and 0.74 N m for the 75 kg lifting model). On the
//! EHF&M fixtures as `tools/ehfm/Makefile` runs them (ID, SO and JRA at
//! 6 Hz) no coordinate comes near: the largest imbalance of the 30 runs is
//! 0.19 N RMS (pelvis_ty, where SO's resampled frames meet JRA's file
//! rows). With the reactions unfiltered on the same forces, 25 to 29 of
//! the 29 free coordinates are unbalanced in every run, by 5 % to 106 % of
//! what they need and 1.5 N m at the least (`tests/balance_ehfm.rs`).

use msk_mechanics::dense::{cholesky, cholesky_solve};
use msk_mechanics::kinematics::{frame_jacobian, Data};
use msk_model::coupling::Coupling;
use msk_model::model::{Constraint, CoordIndex, MotionType};
use msk_model::Model;
use nalgebra::Point3;

use crate::JraError;

/// Unbalanced RMS above this fraction of the coordinate's required RMS.
pub const RELATIVE_LIMIT: f64 = 0.05;
/// ... and above this fraction of the body weight, for translations (N).
pub const FORCE_FLOOR: f64 = 0.005;
/// ... and above this many metres times the body weight, for rotations (N m).
pub const MOMENT_FLOOR: f64 = 0.001;

/// A constraint whose reaction can balance generalized forces.
#[derive(Debug, Clone)]
struct Carrier {
    body1: usize,
    point1: nalgebra::Vector3<f64>,
    body2: usize,
    /// 6 for a weld (moment and force), 3 for a point constraint.
    components: usize,
}

/// The balance of one coordinate over a trial.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateBalance {
    /// The coordinate.
    pub coordinate: CoordIndex,
    /// RMS over frames of the unbalanced generalized force (N m or N).
    pub unbalanced_rms: f64,
    /// Largest `|unbalanced|` and the time it occurs.
    pub unbalanced_max: (f64, f64),
    /// RMS of the generalized force the motion needs.
    pub required_rms: f64,
    /// RMS of what the reserve and residual actuators supplied.
    pub reserve_rms: f64,
    /// The floor for this coordinate (N m or N).
    pub floor: f64,
}

impl CoordinateBalance {
    /// Whether the forces leave this coordinate unbalanced.
    pub fn is_unbalanced(&self) -> bool {
        self.unbalanced_rms > RELATIVE_LIMIT * self.required_rms && self.unbalanced_rms > self.floor
    }
}

/// The balance of every free coordinate over a trial.
#[derive(Debug, Clone, PartialEq)]
pub struct BalanceReport {
    /// Frames checked.
    pub frames: usize,
    /// Body weight (N).
    pub body_weight: f64,
    /// One entry per free coordinate, model order.
    pub coordinates: Vec<CoordinateBalance>,
}

impl BalanceReport {
    /// The unbalanced coordinates.
    pub fn unbalanced(&self) -> impl Iterator<Item = &CoordinateBalance> {
        self.coordinates.iter().filter(|c| c.is_unbalanced())
    }

    /// The coordinate with the largest unbalanced RMS relative to its
    /// required RMS (floored), if any coordinate is checked.
    pub fn worst(&self) -> Option<&CoordinateBalance> {
        let ratio = |c: &CoordinateBalance| c.unbalanced_rms / c.required_rms.max(c.floor);
        self.coordinates
            .iter()
            .max_by(|a, b| ratio(a).total_cmp(&ratio(b)))
    }
}

/// Accumulates the balance frame by frame (allocation-free per frame).
#[derive(Debug, Clone)]
pub struct BalanceCheck {
    /// The free coordinates.
    rows: Vec<CoordIndex>,
    coupling: Coupling,
    carriers: Vec<Carrier>,
    /// Column-major `rows x components` generalized forces of the carriers.
    columns: Vec<f64>,
    normal: Vec<f64>,
    multipliers: Vec<f64>,
    jacobian1: Vec<f64>,
    jacobian2: Vec<f64>,
    generalized: Vec<f64>,
    /// The last frame's unbalanced force per row.
    projected: Vec<f64>,
    sum_unbalanced: Vec<f64>,
    max_unbalanced: Vec<(f64, f64)>,
    sum_required: Vec<f64>,
    sum_reserve: Vec<f64>,
    frames: usize,
    body_weight: f64,
}

impl BalanceCheck {
    /// The check for `model`: its free coordinates, couplers and the
    /// weld and point constraints that can carry a reaction.
    pub fn new(model: &Model) -> Result<Self, JraError> {
        let coupling = Coupling::new(model).map_err(|e| {
            JraError::InvalidModel(format!("model {:?}: coupler constraints: {e}", model.name))
        })?;
        let mut dependent = vec![false; model.coordinates.len()];
        let mut carriers = Vec::new();
        for c in &model.constraints {
            match c {
                Constraint::CoordinateCoupler {
                    enforced: true,
                    dependent: d,
                    ..
                } => dependent[*d] = true,
                Constraint::Weld {
                    enforced: true,
                    frame1,
                    frame2,
                    ..
                } => carriers.push(Carrier {
                    body1: frame1.body,
                    point1: frame1.translation,
                    body2: frame2.body,
                    components: 6,
                }),
                Constraint::Point {
                    enforced: true,
                    body1,
                    location1,
                    body2,
                    ..
                } => carriers.push(Carrier {
                    body1: *body1,
                    point1: *location1,
                    body2: *body2,
                    components: 3,
                }),
                _ => {}
            }
        }
        let rows: Vec<CoordIndex> = (0..model.coordinates.len())
            .filter(|&k| {
                let c = &model.coordinates[k];
                !c.locked && !c.prescribed && !dependent[k]
            })
            .collect();
        let n = model.coordinates.len();
        let m: usize = carriers.iter().map(|c| c.components).sum();
        let r = rows.len();
        let body_weight = model.total_mass() * model.gravity.norm();
        Ok(Self {
            coupling,
            carriers,
            columns: vec![0.0; r * m],
            normal: vec![0.0; m * m],
            multipliers: vec![0.0; m],
            jacobian1: vec![0.0; 6 * n],
            jacobian2: vec![0.0; 6 * n],
            generalized: vec![0.0; n],
            projected: vec![0.0; r],
            sum_unbalanced: vec![0.0; r],
            max_unbalanced: vec![(0.0, f64::NAN); r],
            sum_required: vec![0.0; r],
            sum_reserve: vec![0.0; r],
            frames: 0,
            body_weight,
            rows,
        })
    }

    /// The free coordinates checked, model order.
    pub fn rows(&self) -> &[CoordIndex] {
        &self.rows
    }

    /// The last frame's unbalanced force per free coordinate.
    pub fn last_frame(&self) -> &[f64] {
        &self.projected
    }

    /// Add frame `t`: `kin` at its positions; `required`, `reserve` and
    /// `unbalanced` per model coordinate
    /// ([`crate::JointReaction::unbalanced`] and its siblings).
    pub fn add_frame(
        &mut self,
        model: &Model,
        kin: &Data,
        t: f64,
        required: &[f64],
        reserve: &[f64],
        unbalanced: &[f64],
    ) {
        self.coupling.update(&kin.q);
        for (i, &k) in self.rows.iter().enumerate() {
            self.projected[i] = self.coupling.project(k, unbalanced);
            let q = self.coupling.project(k, required);
            let s = self.coupling.project(k, reserve);
            self.sum_required[i] += q * q;
            self.sum_reserve[i] += s * s;
        }
        self.remove_constraint_share(model, kin);
        for (i, &u) in self.projected.iter().enumerate() {
            self.sum_unbalanced[i] += u * u;
            if self.frames == 0 || u.abs() > self.max_unbalanced[i].0 {
                self.max_unbalanced[i] = (u.abs(), t);
            }
        }
        self.frames += 1;
    }

    /// Subtract from `projected` its least-squares part in the span of the
    /// constraints' generalized-force columns (a little ridge keeps a
    /// degenerate weld solvable).
    fn remove_constraint_share(&mut self, model: &Model, kin: &Data) {
        let m = self.multipliers.len();
        if m == 0 {
            return;
        }
        let r = self.rows.len();
        let mut first = 0;
        for c in &self.carriers {
            let ground = kin.body_pose[c.body1] * Point3::from(c.point1);
            let p2 = kin.body_pose[c.body2].inverse() * ground;
            frame_jacobian(model, kin, c.body1, &c.point1, &mut self.jacobian1);
            frame_jacobian(model, kin, c.body2, &p2.coords, &mut self.jacobian2);
            let skip = 6 - c.components;
            for comp in 0..c.components {
                for (k, g) in self.generalized.iter_mut().enumerate() {
                    let at = 6 * k + skip + comp;
                    *g = self.jacobian1[at] - self.jacobian2[at];
                }
                let col = &mut self.columns[(first + comp) * r..(first + comp + 1) * r];
                for (v, &k) in col.iter_mut().zip(&self.rows) {
                    *v = self.coupling.project(k, &self.generalized);
                }
            }
            first += c.components;
        }
        let mut trace = 0.0;
        for a in 0..m {
            let ca = &self.columns[a * r..(a + 1) * r];
            for b in 0..=a {
                let cb = &self.columns[b * r..(b + 1) * r];
                let v: f64 = ca.iter().zip(cb).map(|(x, y)| x * y).sum();
                self.normal[a * m + b] = v;
                self.normal[b * m + a] = v;
            }
            trace += self.normal[a * m + a];
            self.multipliers[a] = ca.iter().zip(&self.projected).map(|(x, y)| x * y).sum();
        }
        let ridge = 1e-10 * (trace / m as f64).max(f64::MIN_POSITIVE);
        for a in 0..m {
            self.normal[a * m + a] += ridge;
        }
        if !cholesky(&mut self.normal, m) {
            return;
        }
        cholesky_solve(&self.normal, m, &mut self.multipliers);
        for a in 0..m {
            let l = self.multipliers[a];
            for (u, c) in self
                .projected
                .iter_mut()
                .zip(&self.columns[a * r..(a + 1) * r])
            {
                *u -= l * c;
            }
        }
    }

    /// The balance over the frames added so far.
    pub fn report(&self, model: &Model) -> BalanceReport {
        let n = self.frames.max(1) as f64;
        let coordinates = self
            .rows
            .iter()
            .enumerate()
            .map(|(i, &k)| {
                let floor = match model.coordinates[k].motion_type {
                    MotionType::Translational => FORCE_FLOOR,
                    _ => MOMENT_FLOOR,
                } * self.body_weight;
                CoordinateBalance {
                    coordinate: k,
                    unbalanced_rms: (self.sum_unbalanced[i] / n).sqrt(),
                    unbalanced_max: self.max_unbalanced[i],
                    required_rms: (self.sum_required[i] / n).sqrt(),
                    reserve_rms: (self.sum_reserve[i] / n).sqrt(),
                    floor,
                }
            })
            .collect();
        BalanceReport {
            frames: self.frames,
            body_weight: self.body_weight,
            coordinates,
        }
    }
}
