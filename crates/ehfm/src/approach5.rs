//! Approach 5 (thesis 4.3.4.5): the box alone, tracked by its markers,
//! and the hand loads that move it.
//!
//! 1. [`box_model`]: the box on a free joint to ground (three body-fixed
//!    X-Y-Z rotations, then three translations), its markers at the
//!    corners; IK ([`msk_ik`]) tracks the box markers over the handling
//!    phase.
//! 2. The six coordinates are fitted with quintic GCVSPL splines
//!    (interpolating by default, GCV-smoothed on request) and the box
//!    kinematics follow from the model at any time: centre acceleration
//!    `a`, angular velocity `w` and acceleration `alpha` in ground.
//! 3. Required wrench at the centre of mass: `F = m (a - g)` (eq. 4.8) and
//!    `M = I alpha + w x I w` with `I = R I_box R^T` (eq. 4.9 **plus the
//!    gyroscopic term `w x I w`**, which the thesis omits; it vanishes only
//!    for a box that does not rotate).
//! 4. Handle forces and centres of pressure: [`crate::handles::solve`]
//!    (eq. 4.10), in the box frame.
//! 5. Forward simulation without feedback (B-SI.4): the box starts at the
//!    tracked state at t_1 and is driven by the handle forces (fixed in
//!    ground direction, applied at the CoPs fixed in the simulated box) and
//!    gravity; classical RK4 on position, velocity, unit quaternion and
//!    body angular velocity, with the forces recomputed at every stage
//!    time from the splines. Reported: each box marker's distance from the
//!    measured one at every frame.
//! 6. Hand loads: the opposite of each handle force on its hand, at the
//!    CoP in ground.

use std::path::Path;

use msk_formats::MarkerTable;
use msk_ik::{run, RunOptions, Tasks};
use msk_mechanics::kinematics::{self, Data};
use msk_model::model::Model;
use msk_model_builder::{ModelBuilder, Offset};
use msk_signal::gcvspl::{FitMode, Fitter, Spline};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

use crate::boxspec::BoxSpec;
use crate::handles::{solve, GripBounds, HandleForces};
use crate::loads::{HandLoad, HandLoads};
use crate::EhfmError;

/// The free-joint coordinates of the box model.
pub const BOX_COORDINATES: [&str; 6] = ["box_rx", "box_ry", "box_rz", "box_tx", "box_ty", "box_tz"];

/// The box-only model (JustBox.osim of the thesis).
pub fn box_model(spec: &BoxSpec, gravity: Vector3<f64>) -> Result<Model, EhfmError> {
    let mut b = ModelBuilder::new("box");
    b.set_gravity(gravity);
    let i = spec.inertia();
    b.add_body(
        "box",
        spec.mass,
        Vector3::zeros(),
        [i.x, i.y, i.z, 0.0, 0.0, 0.0],
    );
    b.add_free_joint(
        "box_free",
        "ground",
        Offset::identity(),
        "box",
        Offset::identity(),
        BOX_COORDINATES,
    );
    for (name, p) in &spec.markers {
        b.add_marker(name, "box", *p);
    }
    for c in &BOX_COORDINATES[3..] {
        b.set_coordinate_range(c, [-10.0, 10.0]);
    }
    b.build()
        .map_err(|e| EhfmError::Computation(format!("box model: {e}")))
}

/// Options of approach 5.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Grip bounds of eq. 4.10.
    pub bounds: GripBounds,
    /// Smoothing of the box coordinates (`ErrorVariance(0)` interpolates).
    pub smoothing: FitMode,
    /// RK4 steps per marker frame.
    pub substeps: usize,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            bounds: GripBounds::default(),
            smoothing: FitMode::ErrorVariance(0.0),
            substeps: 4,
        }
    }
}

/// Box kinematics at one instant, ground frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxState {
    /// Centre position.
    pub position: Vector3<f64>,
    /// Centre velocity.
    pub velocity: Vector3<f64>,
    /// Centre acceleration.
    pub acceleration: Vector3<f64>,
    /// Orientation (box frame in ground).
    pub rotation: Matrix3<f64>,
    /// Angular velocity.
    pub omega: Vector3<f64>,
    /// Angular acceleration.
    pub alpha: Vector3<f64>,
}

/// The tracked box: IK result splined over the handling phase.
pub struct TrackedBox {
    model: Model,
    data: Data,
    splines: Vec<Spline>,
    /// The box.
    pub spec: BoxSpec,
    /// IK frame times (s).
    pub time: Vec<f64>,
    /// Largest IK marker RMS error over the frames (m).
    pub worst_rms: f64,
}

impl TrackedBox {
    /// Track the box markers of `markers` between `t1` and `t3`.
    pub fn track(
        spec: &BoxSpec,
        gravity: Vector3<f64>,
        markers: &MarkerTable,
        range: [f64; 2],
        smoothing: FitMode,
        source: &Path,
    ) -> Result<Self, EhfmError> {
        spec.marker_columns(&markers.marker_names)
            .map_err(|missing| {
                EhfmError::input(
                    source,
                    format!(
                        "box marker(s) {} not in the marker file",
                        missing.join(", ")
                    ),
                )
            })?;
        let model = box_model(spec, gravity)?;
        let markers = markers.to_meters();
        let names: Vec<String> = spec.markers.iter().map(|(n, _)| n.clone()).collect();
        let tasks = Tasks::resolve(
            &model,
            &markers.marker_names,
            &[],
            None,
            &source.display().to_string(),
            "-",
        )?;
        let _ = names;
        let options = RunOptions {
            time_range: Some(range),
            ..RunOptions::default()
        };
        let ik = run(
            &model,
            &markers,
            tasks,
            &options,
            &source.display().to_string(),
        )?;
        let n = model.coordinates.len();
        let frames = ik.times.len();
        if frames < 6 {
            return Err(EhfmError::input(
                source,
                format!("only {frames} box frames in the handling phase; need at least 6"),
            ));
        }
        let mut fitter = Fitter::new(5, &ik.times, None)
            .map_err(|e| EhfmError::Computation(format!("box coordinate splines: {e}")))?;
        let mut splines = Vec::with_capacity(n);
        let mut column = vec![0.0; frames];
        for k in 0..n {
            for (i, c) in column.iter_mut().enumerate() {
                *c = ik.q[i * n + k];
            }
            splines.push(
                fitter
                    .fit(&column, smoothing)
                    .map_err(|e| EhfmError::Computation(format!("box coordinate spline: {e}")))?,
            );
        }
        let worst_rms = ik.errors.iter().map(|e| e[1]).fold(0.0, f64::max);
        Ok(Self {
            data: Data::new(&model),
            model,
            splines,
            spec: spec.clone(),
            time: ik.times,
            worst_rms,
        })
    }

    /// The box model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Kinematics at `t` from the splines.
    pub fn state(&mut self, t: f64) -> BoxState {
        let mut q = [0.0; 6];
        let mut qd = [0.0; 6];
        let mut qdd = [0.0; 6];
        for (k, s) in self.splines.iter().enumerate() {
            q[k] = s.eval(t);
            qd[k] = s.derivative(t, 1);
            qdd[k] = s.derivative(t, 2);
        }
        kinematics::update(&self.model, &mut self.data, &q, &qd, &qdd);
        let d = &self.data;
        let com = kinematics::body_mass_center(&self.model, d, 1);
        BoxState {
            position: com.position,
            velocity: com.velocity,
            acceleration: com.acceleration,
            rotation: *d.body_pose[1].rotation.matrix(),
            omega: d.body_angular_velocity[1],
            alpha: d.body_angular_acceleration[1],
        }
    }

    /// Required force and moment at the centre of mass, ground (eq. 4.8,
    /// 4.9 with the gyroscopic term).
    pub fn required_wrench(&self, s: &BoxState) -> (Vector3<f64>, Vector3<f64>) {
        let m = self.spec.mass;
        let i = s.rotation * self.spec.inertia_matrix() * s.rotation.transpose();
        (
            m * (s.acceleration - self.model.gravity),
            i * s.alpha + s.omega.cross(&(i * s.omega)),
        )
    }

    /// Handle forces (ground) and CoPs (box frame) at `t`.
    pub fn handle_forces(
        &mut self,
        t: f64,
        bounds: &GripBounds,
    ) -> Result<(BoxState, HandleForces), EhfmError> {
        let s = self.state(t);
        let (f, m) = self.required_wrench(&s);
        let rt = s.rotation.transpose();
        let h = solve(&(rt * f), &(rt * m), &self.spec.handle_r, &self.spec.handle_l, bounds).ok_or_else(|| {
            EhfmError::Computation(format!(
                "t = {t}: no centres of pressure within +-{:?} m of the handles balance the box moment {:?} N m with the force {:?} N (box frame)",
                bounds.delta.as_slice(),
                (rt * m).as_slice(),
                (rt * f).as_slice()
            ))
        })?;
        Ok((
            s,
            HandleForces {
                force: [s.rotation * h.force[0], s.rotation * h.force[1]],
                cop: h.cop,
            },
        ))
    }
}

/// Per-frame results of approach 5.
#[derive(Debug, Clone)]
pub struct Approach5 {
    /// Frame times (the handling phase's marker frames).
    pub time: Vec<f64>,
    /// Required force and moment at the centre of mass per frame (ground).
    pub wrench: Vec<(Vector3<f64>, Vector3<f64>)>,
    /// Handle forces on the box (ground) and CoPs (box frame) per frame.
    pub handles: Vec<HandleForces>,
    /// CoPs in ground per frame.
    pub cops_ground: Vec<[Vector3<f64>; 2]>,
    /// Forward-simulated box markers' distance from the measured ones,
    /// `frames x markers` (m).
    pub marker_distance: Vec<Vec<f64>>,
}

impl Approach5 {
    /// Largest marker distance over the cycle (m).
    pub fn worst_distance(&self) -> f64 {
        self.marker_distance
            .iter()
            .flatten()
            .cloned()
            .fold(0.0, f64::max)
    }

    /// The hand loads: minus each handle force on `bodies` (right, left)
    /// at the CoP, zero outside the handling frames.
    pub fn hand_loads(&self, bodies: [&str; 2]) -> HandLoads {
        let mut out = HandLoads {
            time: self.time.clone(),
            hands: Vec::new(),
        };
        for (k, b) in bodies.iter().enumerate() {
            out.hands.push(HandLoad {
                body: (*b).to_owned(),
                force: self.handles.iter().map(|h| -h.force[k]).collect(),
                point: self.cops_ground.iter().map(|c| c[k]).collect(),
            });
        }
        out
    }
}

struct Sim {
    p: Vector3<f64>,
    v: Vector3<f64>,
    q: UnitQuaternion<f64>,
    w: Vector3<f64>, // body frame
}

/// Run approach 5 on `markers` over the handling phase `range`.
pub fn run_approach5(
    spec: &BoxSpec,
    gravity: Vector3<f64>,
    markers: &MarkerTable,
    range: [f64; 2],
    options: &Options,
    source: &Path,
) -> Result<Approach5, EhfmError> {
    let mut tracked = TrackedBox::track(spec, gravity, markers, range, options.smoothing, source)?;
    let m_table = markers.to_meters();
    let columns = spec
        .marker_columns(&m_table.marker_names)
        .map_err(|missing| {
            EhfmError::input(
                source,
                format!(
                    "box marker(s) {} not in the marker file",
                    missing.join(", ")
                ),
            )
        })?;
    let times = tracked.time.clone();
    let mut out = Approach5 {
        time: times.clone(),
        wrench: Vec::with_capacity(times.len()),
        handles: Vec::with_capacity(times.len()),
        cops_ground: Vec::with_capacity(times.len()),
        marker_distance: Vec::with_capacity(times.len()),
    };
    for &t in &times {
        let (s, h) = tracked.handle_forces(t, &options.bounds)?;
        out.wrench.push(tracked.required_wrench(&s));
        out.cops_ground.push([
            s.position + s.rotation * h.cop[0],
            s.position + s.rotation * h.cop[1],
        ]);
        out.handles.push(h);
    }
    // Forward simulation.
    let s0 = tracked.state(times[0]);
    let mut sim = Sim {
        p: s0.position,
        v: s0.velocity,
        q: UnitQuaternion::from_matrix(&s0.rotation),
        w: s0.rotation.transpose() * s0.omega,
    };
    let inertia = spec.inertia_matrix();
    let inv = inertia
        .try_inverse()
        .ok_or_else(|| EhfmError::Computation("box inertia is singular".into()))?;
    let m = spec.mass;
    let bounds = options.bounds;
    let mut deriv = |t: f64,
                     q: &UnitQuaternion<f64>,
                     v: &Vector3<f64>,
                     w: &Vector3<f64>|
     -> Result<_, EhfmError> {
        let (_, h) = tracked.handle_forces(t, &bounds)?;
        let r = q.to_rotation_matrix();
        let f = h.force[0] + h.force[1] + m * gravity;
        let moment_g = (r * h.cop[0]).cross(&h.force[0]) + (r * h.cop[1]).cross(&h.force[1]);
        let mb = r.inverse() * moment_g;
        let wdot = inv * (mb - w.cross(&(inertia * w)));
        let qdot = q.quaternion() * Quaternion::from_parts(0.0, *w) * 0.5;
        Ok((*v, f / m, qdot, wdot))
    };
    let sub = options.substeps.max(1);
    let measure = |sim: &Sim, i: usize, out: &mut Approach5| {
        let frame = m_table.frame(m_table.nearest_row(times[i]).unwrap_or(0));
        let row: Vec<f64> = spec
            .markers
            .iter()
            .zip(&columns)
            .map(|((_, p), &k)| (sim.p + sim.q * p - Vector3::from(frame[k])).norm())
            .collect();
        out.marker_distance.push(row);
    };
    measure(&sim, 0, &mut out);
    for i in 1..times.len() {
        let h = (times[i] - times[i - 1]) / sub as f64;
        for k in 0..sub {
            let t = times[i - 1] + h * k as f64;
            let (p0, v0, q0, w0) = (sim.p, sim.v, *sim.q.quaternion(), sim.w);
            let unit = |q: Quaternion<f64>| UnitQuaternion::from_quaternion(q);
            let k1 = deriv(t, &sim.q, &v0, &w0)?;
            let k2 = deriv(
                t + h / 2.0,
                &unit(q0 + k1.2 * (h / 2.0)),
                &(v0 + k1.1 * (h / 2.0)),
                &(w0 + k1.3 * (h / 2.0)),
            )?;
            let k3 = deriv(
                t + h / 2.0,
                &unit(q0 + k2.2 * (h / 2.0)),
                &(v0 + k2.1 * (h / 2.0)),
                &(w0 + k2.3 * (h / 2.0)),
            )?;
            let k4 = deriv(
                t + h,
                &unit(q0 + k3.2 * h),
                &(v0 + k3.1 * h),
                &(w0 + k3.3 * h),
            )?;
            sim.p = p0 + (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0) * (h / 6.0);
            sim.v = v0 + (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1) * (h / 6.0);
            sim.q = unit(q0 + (k1.2 + k2.2 * 2.0 + k3.2 * 2.0 + k4.2) * (h / 6.0));
            sim.w = w0 + (k1.3 + 2.0 * k2.3 + 2.0 * k3.3 + k4.3) * (h / 6.0);
        }
        measure(&sim, i, &mut out);
    }
    Ok(out)
}
