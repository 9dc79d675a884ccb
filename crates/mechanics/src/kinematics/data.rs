//! The per-thread kinematics workspace.

use std::ops::Range;

use nalgebra::{IsometryMatrix3, Rotation3, Translation3, Vector3, Vector6};

use msk_model::model::{BodyFrame, CoordIndex, Model};
use msk_model::rotation::rotation_xyz;

/// How far the workspace has been brought for the current state.
///
/// Each `update_*` stage needs the one before; calling a later stage, or a
/// query that needs it, on a workspace not brought that far panics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Stage {
    /// Nothing computed yet for the current state.
    Empty,
    /// Poses and Jacobian columns are valid.
    Positions,
    /// Velocities (and the velocity-product terms) are valid.
    Velocities,
    /// Accelerations are valid.
    Accelerations,
}

/// Every per-frame kinematic quantity of a [`Model`], allocated once by
/// [`Data::new`] and overwritten by the `update_*` functions.
///
/// Motion vectors are `[angular; linear]`. Joint quantities (`x_fm`,
/// `motion_subspace`) are expressed in the joint's parent frame F; body
/// quantities are expressed in ground, and the linear velocity and
/// acceleration are those of the body **origin** (not its mass centre).
///
/// Generalized speeds are the coordinate rates: `u = qdot`. For a Ball or
/// Free joint Simbody's speeds are the angular velocity instead; here the
/// three rotations are body-fixed Euler angles and their rates are the
/// speeds, as OpenSim's IK and ID use them (the Assembler converts every
/// Ball/Free joint to Euler angles).
#[derive(Debug, Clone)]
pub struct Data {
    /// Stage reached for the current state.
    pub stage: Stage,
    /// Generalized coordinates (rad or m), one per model coordinate.
    pub q: Vec<f64>,
    /// Coordinate rates.
    pub qdot: Vec<f64>,
    /// Coordinate accelerations.
    pub qddot: Vec<f64>,

    /// Per joint: transform of M in F.
    pub x_fm: Vec<IsometryMatrix3<f64>>,
    /// Per joint: pose of F in ground.
    pub x_gf: Vec<IsometryMatrix3<f64>>,
    /// Per joint: the columns of its motion subspace (a range into
    /// [`Data::motion_subspace`] and [`Data::column_coordinate`]).
    pub joint_columns: Vec<Range<usize>>,
    /// Motion subspace columns `d(omega_FM, v_FM)/dqdot_k` in F, one per
    /// (joint, coordinate) pair; `v_FM` is the velocity of M's origin.
    pub motion_subspace: Vec<Vector6<f64>>,
    /// The coordinate each motion-subspace column belongs to.
    pub column_coordinate: Vec<CoordIndex>,
    /// Per joint: relative velocity `(omega_FM, v_FM)` in F.
    pub v_fm: Vec<Vector6<f64>>,
    /// Per joint: relative acceleration at zero `qddot` (in F): the
    /// `d2f/dq2 qdot^2` terms and the rate of change of the rotation axes.
    pub a_fm_bias: Vec<Vector6<f64>>,
    /// Per joint: relative acceleration `(alpha_FM, a_FM)` in F.
    pub a_fm: Vec<Vector6<f64>>,

    /// Per motion-subspace column: angular velocity per unit rate, in ground.
    pub column_angular: Vec<Vector3<f64>>,
    /// Per motion-subspace column: velocity of the joint's M origin per
    /// unit rate, in ground.
    pub column_linear: Vec<Vector3<f64>>,
    /// Per joint: position of M's origin in ground (the reference point of
    /// [`Data::column_linear`]).
    pub joint_origin: Vec<Vector3<f64>>,

    /// Per body: pose in ground (`X_GB`).
    pub body_pose: Vec<IsometryMatrix3<f64>>,
    /// Per body: angular velocity in ground.
    pub body_angular_velocity: Vec<Vector3<f64>>,
    /// Per body: velocity of the body origin in ground.
    pub body_linear_velocity: Vec<Vector3<f64>>,
    /// Per body: angular acceleration in ground.
    pub body_angular_acceleration: Vec<Vector3<f64>>,
    /// Per body: acceleration of the body origin in ground.
    pub body_linear_acceleration: Vec<Vector3<f64>>,

    /// Per body: mass of the body and everything outboard of it.
    pub(crate) subtree_mass: Vec<f64>,
    /// Per body: first moment of mass (sum m x, in ground) of that subtree.
    pub(crate) subtree_moment: Vec<Vector3<f64>>,
    /// Per joint and axis: value, first and second derivative of the axis
    /// function at the current q.
    pub(crate) axis_eval: Vec<[[f64; 3]; 6]>,
    /// Per joint: rotation axes as carried by the preceding rotations (in F).
    pub(crate) axis_w: Vec<[Vector3<f64>; 3]>,
    /// Per joint: the model's axes, normalised (constant).
    pub(crate) unit_axes: Vec<[Vector3<f64>; 6]>,
    /// Per joint and axis: the motion-subspace column it drives (constant).
    pub(crate) axis_column: Vec<[Option<usize>; 6]>,
    /// Per joint: F in the parent body (constant).
    pub(crate) x_pf: Vec<IsometryMatrix3<f64>>,
    /// Per joint: the child body in M, `X_BM^-1` (constant).
    pub(crate) x_mb: Vec<IsometryMatrix3<f64>>,
}

/// The transform of an offset frame in its body: translation, then
/// body-fixed X-Y-Z rotation (`Rotation::setRotationToBodyFixedXYZ`).
pub fn body_frame_transform(frame: &BodyFrame) -> IsometryMatrix3<f64> {
    let o = frame.orientation;
    let rotation = Rotation3::from_matrix_unchecked(rotation_xyz(&o));
    IsometryMatrix3::from_parts(Translation3::from(frame.translation), rotation)
}

impl Data {
    /// A workspace sized for `model`, at stage [`Stage::Empty`].
    ///
    /// The constant joint placements and normalised axes are cached here,
    /// so a `Data` must only be used with the model it was made for.
    pub fn new(model: &Model) -> Self {
        let n_joints = model.joints.len();
        let n_bodies = model.bodies.len();
        let n_coords = model.coordinates.len();

        let mut joint_columns = Vec::with_capacity(n_joints);
        let mut column_coordinate = Vec::new();
        let mut axis_column = Vec::with_capacity(n_joints);
        let mut unit_axes = Vec::with_capacity(n_joints);
        for joint in &model.joints {
            let start = column_coordinate.len();
            column_coordinate.extend_from_slice(&joint.coordinates);
            let mut columns = [None; 6];
            let mut axes = [Vector3::zeros(); 6];
            for (i, axis) in joint.axes.iter().enumerate() {
                let norm = axis.axis.norm();
                axes[i] = if norm > 0.0 {
                    axis.axis / norm
                } else {
                    axis.axis
                };
                // Functions take one argument; OpenSim rejects more.
                if let Some(&c) = axis.coordinates.first() {
                    let local = column_coordinate[start..].iter().position(|&k| k == c);
                    let column = match local {
                        Some(l) => start + l,
                        None => {
                            // An axis driven by a coordinate the joint does
                            // not list still moves the joint.
                            column_coordinate.push(c);
                            column_coordinate.len() - 1
                        }
                    };
                    columns[i] = Some(column);
                }
            }
            joint_columns.push(start..column_coordinate.len());
            axis_column.push(columns);
            unit_axes.push(axes);
        }
        let n_columns = column_coordinate.len();
        let identity = IsometryMatrix3::identity();
        Self {
            stage: Stage::Empty,
            q: vec![0.0; n_coords],
            qdot: vec![0.0; n_coords],
            qddot: vec![0.0; n_coords],
            x_fm: vec![identity; n_joints],
            x_gf: vec![identity; n_joints],
            joint_columns,
            motion_subspace: vec![Vector6::zeros(); n_columns],
            column_coordinate,
            v_fm: vec![Vector6::zeros(); n_joints],
            a_fm_bias: vec![Vector6::zeros(); n_joints],
            a_fm: vec![Vector6::zeros(); n_joints],
            column_angular: vec![Vector3::zeros(); n_columns],
            column_linear: vec![Vector3::zeros(); n_columns],
            joint_origin: vec![Vector3::zeros(); n_joints],
            body_pose: vec![identity; n_bodies],
            body_angular_velocity: vec![Vector3::zeros(); n_bodies],
            body_linear_velocity: vec![Vector3::zeros(); n_bodies],
            body_angular_acceleration: vec![Vector3::zeros(); n_bodies],
            body_linear_acceleration: vec![Vector3::zeros(); n_bodies],
            subtree_mass: vec![0.0; n_bodies],
            subtree_moment: vec![Vector3::zeros(); n_bodies],
            axis_eval: vec![[[0.0; 3]; 6]; n_joints],
            axis_w: vec![[Vector3::zeros(); 3]; n_joints],
            unit_axes,
            axis_column,
            x_pf: model
                .joints
                .iter()
                .map(|j| body_frame_transform(&j.parent_frame))
                .collect(),
            x_mb: model
                .joints
                .iter()
                .map(|j| body_frame_transform(&j.child_frame).inverse())
                .collect(),
        }
    }

    /// Panic unless the workspace has reached `needed` (a programming error:
    /// the caller skipped an `update_*` stage).
    pub fn require(&self, needed: Stage, what: &str) {
        assert!(
            self.stage >= needed,
            "kinematics: {what} needs stage {needed:?}, but the workspace is at {:?}",
            self.stage
        );
    }
}
