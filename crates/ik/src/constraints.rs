//! Hard kinematic constraints: coupler elimination and loop closures.
//!
//! **Couplers** (`CoordinateCouplerConstraint`, `q_dep = s f(q_ind)`) are
//! eliminated: the solver's unknowns `z` are the coordinates that are
//! neither locked, prescribed nor dependent, and [`CoordinateMap::expand`]
//! computes every `q` from `z`, applying the couplers in dependency order
//! (a dependent may drive another coupler; the list and its order are
//! [`msk_model::coupler::enforced_couplers`]). Each coupler has one
//! independent coordinate, so every row of `dq/dz` has at most one
//! non-zero entry: [`CoordinateMap::column`] and [`CoordinateMap::factor`]
//! hold it, and a Jacobian with respect to `q` maps to `z` by adding
//! `factor[k]` times its column `k` into column `column[k]` (the chain
//! rule). Couplers therefore hold exactly (to rounding) at every iterate.
//!
//! **Welds and point constraints** close loops. [`LoopConstraints`]
//! evaluates their residual `c(q)` (point: `p2 - p1`; weld: origin
//! difference and `sin(angle) axis` of `R_G2 R_G1^T`, both in ground)
//! and the Jacobian with respect to `z` (the rows are `J2 - J1` of the
//! frame Jacobians; the rotation rows are exact at `c = 0`, which is where
//! Newton's projection converges). The solver enforces `c = 0` as an
//! equality constraint (see [`crate::solver`]); [`LoopCurvature`] gives
//! the derivatives of that Jacobian its SQP step needs.

use nalgebra::{IsometryMatrix3, Vector3};

use msk_mechanics::kinematics::{self, body_frame_transform, Data};
use msk_model::coupler::enforced_couplers;
pub use msk_model::coupler::Coupler;
use msk_model::model::{BodyIndex, Constraint, CoordIndex, Model};

use crate::error::IkError;

mod curvature;
pub use curvature::LoopCurvature;

/// How a coordinate is determined.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// An unknown of the solver (its index in `z`).
    Free(usize),
    /// Held at a value: locked (at its default) or prescribed (in time).
    Fixed,
    /// Computed from a coupler (index into [`CoordinateMap::couplers`]).
    Dependent(usize),
}

/// The map from the solver's unknowns `z` to all coordinates `q`.
#[derive(Debug, Clone)]
pub struct CoordinateMap {
    /// Role of each coordinate.
    pub roles: Vec<Role>,
    /// Coordinate of each unknown.
    pub free: Vec<CoordIndex>,
    /// Enforced couplers in evaluation order.
    pub couplers: Vec<Coupler>,
    /// Values of fixed coordinates (others are ignored).
    pub fixed_value: Vec<f64>,
    /// Per coordinate: the unknown its `dq/dz` row depends on, if any.
    pub column: Vec<Option<usize>>,
    /// Per coordinate: that entry of `dq/dz`.
    pub factor: Vec<f64>,
}

impl CoordinateMap {
    /// Classify the model's coordinates. Locked coordinates are held at
    /// their default value and prescribed ones at their function of time
    /// (see [`CoordinateMap::set_time`]).
    pub fn new(model: &Model) -> Result<Self, IkError> {
        let n = model.coordinates.len();
        let couplers = enforced_couplers(model)?;
        let mut roles = vec![Role::Fixed; n];
        let mut free = Vec::new();
        for (i, c) in couplers.iter().enumerate() {
            roles[c.dependent] = Role::Dependent(i);
        }
        for (k, coord) in model.coordinates.iter().enumerate() {
            if roles[k] == Role::Fixed && !coord.locked && !coord.prescribed {
                roles[k] = Role::Free(free.len());
                free.push(k);
            }
        }
        let fixed_value = model.coordinates.iter().map(|c| c.default_value).collect();
        Ok(Self {
            roles,
            free,
            couplers,
            fixed_value,
            column: vec![None; n],
            factor: vec![0.0; n],
        })
    }

    /// Number of unknowns.
    pub fn nfree(&self) -> usize {
        self.free.len()
    }

    /// Update prescribed coordinates to time `t`.
    pub fn set_time(&mut self, model: &Model, t: f64) {
        for (k, c) in model.coordinates.iter().enumerate() {
            if c.prescribed && !c.locked && self.roles[k] == Role::Fixed {
                if let Some(f) = &c.prescribed_function {
                    self.fixed_value[k] = f.value(t);
                }
            }
        }
    }

    /// All coordinates from the unknowns, and `dq/dz` ([`Self::column`], [`Self::factor`]).
    pub fn expand(&mut self, z: &[f64], q: &mut [f64]) {
        for (k, role) in self.roles.iter().enumerate() {
            match *role {
                Role::Free(i) => {
                    q[k] = z[i];
                    self.column[k] = Some(i);
                    self.factor[k] = 1.0;
                }
                Role::Fixed => {
                    q[k] = self.fixed_value[k];
                    self.column[k] = None;
                    self.factor[k] = 0.0;
                }
                Role::Dependent(_) => {}
            }
        }
        for c in &self.couplers {
            let [v, d1, _] = c.function.eval(q[c.independent]);
            q[c.dependent] = c.scale * v;
            self.column[c.dependent] = self.column[c.independent];
            self.factor[c.dependent] = c.scale * d1 * self.factor[c.independent];
        }
    }

    /// The unknowns of a full coordinate vector.
    pub fn restrict(&self, q: &[f64], z: &mut [f64]) {
        for (i, &k) in self.free.iter().enumerate() {
            z[i] = q[k];
        }
    }

    /// Largest `|q_dep - s f(q_ind)|` over the couplers.
    pub fn coupler_error(&self, q: &[f64]) -> f64 {
        self.couplers
            .iter()
            .map(|c| (q[c.dependent] - c.scale * c.function.value(q[c.independent])).abs())
            .fold(0.0, f64::max)
    }

    /// Add `scale * jq[.., k]` (a row-major `rows x n` Jacobian in `q`) into
    /// `jz` (row-major `rows x m`, in `z`) by the chain rule.
    pub fn add_chain(&self, jq_row: &[f64], scale: f64, jz_row: &mut [f64]) {
        for (k, &v) in jq_row.iter().enumerate() {
            if let Some(c) = self.column[k] {
                jz_row[c] += scale * self.factor[k] * v;
            }
        }
    }
}

/// A loop-closing constraint in solver form.
#[derive(Debug, Clone)]
enum Loop {
    Weld {
        body1: BodyIndex,
        frame1: IsometryMatrix3<f64>,
        body2: BodyIndex,
        frame2: IsometryMatrix3<f64>,
    },
    Point {
        body1: BodyIndex,
        point1: Vector3<f64>,
        body2: BodyIndex,
        point2: Vector3<f64>,
    },
}

impl Loop {
    /// The two bodies and the points on them whose frame Jacobians make
    /// the rows (`J2 - J1`), and whether the rows include the angular ones.
    fn frames(&self) -> ([(BodyIndex, Vector3<f64>); 2], bool) {
        match self {
            Loop::Weld {
                body1,
                frame1,
                body2,
                frame2,
            } => (
                [
                    (*body1, frame1.translation.vector),
                    (*body2, frame2.translation.vector),
                ],
                true,
            ),
            Loop::Point {
                body1,
                point1,
                body2,
                point2,
            } => ([(*body1, *point1), (*body2, *point2)], false),
        }
    }
}

/// The enforced welds and point constraints of a model, with scratch space.
#[derive(Debug, Clone)]
pub struct LoopConstraints {
    items: Vec<(String, Loop)>,
    rows: usize,
    jac1: Vec<f64>,
    jac2: Vec<f64>,
    row_q: Vec<f64>,
}

impl LoopConstraints {
    /// The enforced loop constraints of `model`.
    pub fn new(model: &Model) -> Self {
        let mut items = Vec::new();
        let mut rows = 0;
        for c in &model.constraints {
            match c {
                Constraint::Weld {
                    name,
                    enforced: true,
                    frame1,
                    frame2,
                } => {
                    rows += 6;
                    items.push((
                        name.clone(),
                        Loop::Weld {
                            body1: frame1.body,
                            frame1: body_frame_transform(frame1),
                            body2: frame2.body,
                            frame2: body_frame_transform(frame2),
                        },
                    ));
                }
                Constraint::Point {
                    name,
                    enforced: true,
                    body1,
                    location1,
                    body2,
                    location2,
                } => {
                    rows += 3;
                    items.push((
                        name.clone(),
                        Loop::Point {
                            body1: *body1,
                            point1: *location1,
                            body2: *body2,
                            point2: *location2,
                        },
                    ));
                }
                _ => {}
            }
        }
        let n = model.coordinates.len();
        Self {
            items,
            rows,
            jac1: vec![0.0; 6 * n],
            jac2: vec![0.0; 6 * n],
            row_q: vec![0.0; n],
        }
    }

    /// Number of scalar constraint equations.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Names of the constraints, in row order (a weld has 6 rows, a point 3).
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.items.iter().map(|(n, _)| n.as_str())
    }

    /// Residuals `c` (length [`Self::rows`]) at the pose in `data`
    /// (positions stage).
    pub fn residual(&self, data: &Data, c: &mut [f64]) {
        let mut r = 0;
        for (_, item) in &self.items {
            match item {
                Loop::Weld {
                    body1,
                    frame1,
                    body2,
                    frame2,
                } => {
                    let g1 = data.body_pose[*body1] * frame1;
                    let g2 = data.body_pose[*body2] * frame2;
                    let dp = g2.translation.vector - g1.translation.vector;
                    let dr = rotation_error(&(g2.rotation * g1.rotation.inverse()));
                    c[r..r + 3].copy_from_slice(dr.as_slice());
                    c[r + 3..r + 6].copy_from_slice(dp.as_slice());
                    r += 6;
                }
                Loop::Point {
                    body1,
                    point1,
                    body2,
                    point2,
                } => {
                    let p1 = data.body_pose[*body1] * nalgebra::Point3::from(*point1);
                    let p2 = data.body_pose[*body2] * nalgebra::Point3::from(*point2);
                    c[r..r + 3].copy_from_slice((p2 - p1).as_slice());
                    r += 3;
                }
            }
        }
    }

    /// Residuals and their Jacobian with respect to the unknowns, row-major
    /// `rows x m` in `cz` (overwritten).
    pub fn evaluate(
        &mut self,
        model: &Model,
        data: &Data,
        map: &CoordinateMap,
        c: &mut [f64],
        cz: &mut [f64],
    ) {
        self.residual(data, c);
        cz.fill(0.0);
        let m = map.nfree();
        let n = model.coordinates.len();
        let mut r = 0;
        for (_, item) in &self.items {
            let ([(b1, p1), (b2, p2)], angular) = item.frames();
            kinematics::frame_jacobian(model, data, b1, &p1, &mut self.jac1);
            kinematics::frame_jacobian(model, data, b2, &p2, &mut self.jac2);
            let (first, count) = if angular { (0, 6) } else { (3, 3) };
            for i in 0..count {
                let row = first + i;
                for k in 0..n {
                    self.row_q[k] = self.jac2[6 * k + row] - self.jac1[6 * k + row];
                }
                map.add_chain(&self.row_q, 1.0, &mut cz[(r + i) * m..(r + i + 1) * m]);
            }
            r += count;
        }
    }
}

/// `sin(angle) * axis` of a rotation, from its skew part: zero exactly at
/// the identity and accurate to rounding near it (the angle from the trace
/// is not: `acos` loses half the digits and can return NaN), with
/// derivative `omega` there.
fn rotation_error(r: &nalgebra::Rotation3<f64>) -> Vector3<f64> {
    let m = r.matrix();
    0.5 * Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    )
}

/// Largest absolute entry (0 for an empty slice, NaN if any entry is NaN,
/// so that a NaN residual never passes a tolerance test).
pub fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a: f64, x| {
        if a.is_nan() || x.is_nan() {
            f64::NAN
        } else {
            a.max(x.abs())
        }
    })
}
