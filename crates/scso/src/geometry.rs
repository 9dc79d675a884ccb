//! The geometry of Potvin and Brown's simplified stability equation about
//! one joint axis: the muscle term GS and the external-work term EW.
//!
//! For a joint with centre `c` (the origin of its child frame M in
//! ground) and a unit axis `u`, a path point is on the **child side** when
//! its body is the joint's child body or one of its descendants, and on the
//! **parent side** otherwise.
//!
//! Muscle term, for a muscle whose current path (active points and wrap
//! tangent points, origin to insertion) has points on both sides:
//! - `A` is the last point before the first side change and `B` the first
//!   point after the last side change, so for a path that crosses the joint
//!   once, `A -> B` is the segment that spans the joint; for a path that
//!   crosses back and forth, `A -> B` spans every crossing.
//! - `l` is the length of the path from `A` to `B` (the portion that acts
//!   on the joint; for a two-point path `l = L`), `L` the whole path length.
//! - `A_perp`, `B_perp` are `A - c`, `B - c` without their components
//!   along `u`; `r_u = u . ((A - c) x e)`, `e = (B - A)/|B - A|`, the moment
//!   arm of the line `A -> B` about the axis.
//! - `GS = (A_perp . B_perp - r_u^2) / l + q r_u^2 / L` (m); the muscle
//!   stores `GS * F` (N m per rad^2) of stiffness about the axis.
//!
//! A muscle that does not cross the joint has GS = 0.
//!
//! External work, for a constant force `F` at a point `p`, `d = p - c`:
//! `EW = F . (u x (u x d)) = (F.u)(u.d) - F.d` (the second derivative of
//! the load's work under a small rotation about `u`). Gravity acts on the
//! bodies the [`InclusionSets`] algorithm chooses, at their mass centres;
//! an external point force counts when its body is included. External
//! torques are pure couples whose work is linear in the angle, so they add
//! nothing.

use msk_mechanics::kinematics::Data;
use msk_model::model::{BodyIndex, JointIndex, Model};
use nalgebra::{Matrix3, Point3, Vector3};

type V3 = Vector3<f64>;

/// A joint-fixed axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Axis {
    /// x.
    X,
    /// y.
    Y,
    /// z.
    Z,
}

impl Axis {
    /// Column index (0, 1, 2).
    pub fn index(self) -> usize {
        match self {
            Self::X => 0,
            Self::Y => 1,
            Self::Z => 2,
        }
    }

    /// Lower-case letter.
    pub fn letter(self) -> char {
        ['x', 'y', 'z'][self.index()]
    }

    /// Parse `x`, `y` or `z` (either case).
    pub fn parse(s: &str) -> Option<Self> {
        match s.trim() {
            "x" | "X" => Some(Self::X),
            "y" | "Y" => Some(Self::Y),
            "z" | "Z" => Some(Self::Z),
            _ => None,
        }
    }
}

/// Which frame the joint-fixed axes belong to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AxisFrame {
    /// The joint's parent frame F (fixed to the parent body). The default:
    /// for a spine joint, axes of the lower vertebra, as Potvin and Brown's
    /// inverted pendulum is resolved in the base segment.
    #[default]
    Parent,
    /// The joint's child frame M (fixed to the child body).
    Child,
    /// Ground axes.
    Ground,
}

/// Per joint, which bodies lie on its child side (the child body and its
/// descendants), and per body its ancestors; fixed per model.
#[derive(Debug, Clone)]
pub struct Topology {
    /// `child_side[j][b]`: body b is on joint j's child side.
    pub child_side: Vec<Vec<bool>>,
    /// `descendant[a][b]`: b is a or a descendant of a.
    descendant: Vec<Vec<bool>>,
}

impl Topology {
    /// The tree of `model`.
    pub fn new(model: &Model) -> Self {
        let nb = model.bodies.len();
        let mut descendant = vec![vec![false; nb]; nb];
        let mut child_side = vec![vec![false; nb]; model.joints.len()];
        for b in 0..nb {
            let mut x = b;
            descendant[x][b] = true;
            while let Some(j) = model.bodies[x].joint {
                child_side[j][b] = true;
                x = model.joints[j].parent_frame.body;
                descendant[x][b] = true;
            }
        }
        Self {
            child_side,
            descendant,
        }
    }

    /// Whether `b` is `a` or one of its descendants.
    pub fn is_descendant(&self, a: BodyIndex, b: BodyIndex) -> bool {
        self.descendant[a][b]
    }
}

/// Centre and axes (columns, in ground) of joint `j` at the state in `kin`.
pub fn joint_axes(kin: &Data, j: JointIndex, frame: AxisFrame) -> (V3, Matrix3<f64>) {
    let c = kin.joint_origin[j];
    let r = match frame {
        AxisFrame::Parent => *kin.x_gf[j].rotation.matrix(),
        AxisFrame::Child => *(kin.x_gf[j].rotation * kin.x_fm[j].rotation).matrix(),
        AxisFrame::Ground => Matrix3::identity(),
    };
    (c, r)
}

/// The muscle's crossing of a joint: `A`, `B` (in ground) and `l`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// Last point before the first side change.
    pub a: V3,
    /// First point after the last side change.
    pub b: V3,
    /// Path length from A to B.
    pub l: f64,
}

/// Where the current path `points` (on `bodies`) crosses the joint whose
/// child side is `child_side`; None when it stays on one side.
pub fn crossing(points: &[V3], bodies: &[BodyIndex], child_side: &[bool]) -> Option<Crossing> {
    let mut first = None;
    let mut last = 0;
    for i in 1..points.len() {
        if child_side[bodies[i]] != child_side[bodies[i - 1]] {
            first.get_or_insert(i - 1);
            last = i;
        }
    }
    let ia = first?;
    let l = (ia + 1..=last)
        .map(|i| (points[i] - points[i - 1]).norm())
        .sum();
    Some(Crossing {
        a: points[ia],
        b: points[last],
        l,
    })
}

/// `GS` of a crossing about the axis `u` through `c`, for stiffness
/// coefficient `q` and whole path length `length`.
pub fn geometric_stability(x: &Crossing, c: &V3, u: &V3, q: f64, length: f64) -> f64 {
    let a = x.a - c;
    let b = x.b - c;
    let a_perp = a - u * u.dot(&a);
    let b_perp = b - u * u.dot(&b);
    let ab = x.b - x.a;
    let n = ab.norm();
    let r = if n > 0.0 {
        u.dot(&a.cross(&ab)) / n
    } else {
        0.0
    };
    (a_perp.dot(&b_perp) - r * r) / x.l + q * r * r / length
}

/// `EW = (F.u)(u.d) - F.d` of force `f` at `p` about the axis `u` through `c`.
pub fn external_work(f: &V3, p: &V3, c: &V3, u: &V3) -> f64 {
    let d = p - c;
    f.dot(u) * u.dot(&d) - f.dot(&d)
}

/// The inclusion algorithm of the thesis (appendix A-SI.1, figure A.1):
/// which bodies' weight (and external loads) count in a joint's EW.
///
/// With P the joint's parent body and C its child body, and heights the
/// mass-centre positions along `-gravity`:
/// 1. if C is at least as high as P, C and all its descendants;
/// 2. otherwise C's side is dropped and P is chosen: P and all its
///    descendants (except C's side) are included, then each ancestor of the
///    last included body is included, with all its descendants (still
///    except C's side), as long as it is higher than that body. This is the
///    leg rule: for a knee, the thigh, the pelvis above it and the pelvis's
///    other descendants (trunk and the other leg, even its lower parts).
///
/// Ground has no mass and never counts.
#[derive(Debug, Clone)]
pub struct InclusionSets {
    /// `included[b]` for the last joint evaluated.
    pub included: Vec<bool>,
    height: Vec<f64>,
    /// Mass-centre positions in ground.
    position: Vec<V3>,
    mass: Vec<f64>,
}

impl InclusionSets {
    /// Workspace for `model`.
    pub fn new(model: &Model) -> Self {
        Self {
            included: vec![false; model.bodies.len()],
            height: vec![0.0; model.bodies.len()],
            position: vec![V3::zeros(); model.bodies.len()],
            mass: model.bodies.iter().map(|b| b.mass).collect(),
        }
    }

    /// Body mass-centre heights at the state in `kin` (call once per frame).
    pub fn update_heights(&mut self, model: &Model, kin: &Data) {
        let g = model.gravity;
        let up = if g.norm() > 0.0 {
            -g / g.norm()
        } else {
            V3::y()
        };
        for (b, body) in model.bodies.iter().enumerate() {
            let p = kin.body_pose[b] * Point3::from(body.mass_center);
            self.height[b] = up.dot(&p.coords);
            self.position[b] = p.coords;
        }
    }

    /// Total mass and mass moment `sum m p` (p the mass centres, after
    /// [`InclusionSets::update_heights`]) of the included bodies.
    pub fn included_mass(&self) -> (f64, V3) {
        let mut mass = 0.0;
        let mut moment = V3::zeros();
        for (b, &m) in self.mass.iter().enumerate() {
            if self.included[b] && m > 0.0 {
                mass += m;
                moment += self.position[b] * m;
            }
        }
        (mass, moment)
    }

    /// Height of body `b` (after [`InclusionSets::update_heights`]).
    pub fn height(&self, b: BodyIndex) -> f64 {
        self.height[b]
    }

    /// Fill [`InclusionSets::included`] for joint `j`.
    pub fn select(&mut self, model: &Model, topo: &Topology, j: JointIndex) {
        let joint = &model.joints[j];
        let (p, c) = (joint.parent_frame.body, joint.child_frame.body);
        let side = &topo.child_side[j];
        let h = &self.height;
        let inc = &mut self.included;
        if h[c] >= h[p] {
            inc.copy_from_slice(side);
        } else {
            inc.fill(false);
            let mut x = p;
            loop {
                for (b, v) in inc.iter_mut().enumerate() {
                    if topo.is_descendant(x, b) && !side[b] {
                        *v = true;
                    }
                }
                let Some(jx) = model.bodies[x].joint else {
                    break;
                };
                let y = model.joints[jx].parent_frame.body;
                if model.bodies[y].joint.is_none() || h[y] <= h[x] {
                    break;
                }
                x = y;
            }
        }
        inc[0] = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gravity_work_is_weight_times_height_about_horizontal_axes() {
        // EW_z = EW_x = m g h, EW_y = 0 (equations A.1, A.3, A.4).
        let f = V3::new(0.0, -9.81 * 10.0, 0.0);
        let p = V3::new(0.3, 0.7, -0.2);
        let c = V3::new(0.1, 0.2, 0.05);
        let h = 0.5;
        for (u, want) in [(V3::z(), 98.1 * h), (V3::x(), 98.1 * h), (V3::y(), 0.0)] {
            assert!((external_work(&f, &p, &c, &u) - want).abs() < 1e-12);
        }
    }

    #[test]
    fn external_work_is_second_derivative_of_load_work() {
        // The thesis defines EW = d2W/dtheta2 with W the work of the load
        // under a rotation about u: W(theta) = F . (R_u(theta) d - d).
        let f = V3::new(3.0, -7.0, 2.0);
        let d = V3::new(0.2, 0.4, -0.3);
        let u = V3::new(1.0, 2.0, 2.0).normalize();
        let w = |t: f64| {
            let r = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(u), t);
            f.dot(&(r * d))
        };
        let h = 1e-4;
        let d2w = (w(h) - 2.0 * w(0.0) + w(-h)) / (h * h);
        let ew = external_work(&f, &d, &V3::zeros(), &u);
        assert!((ew - d2w).abs() < 1e-6, "EW {ew} vs d2W {d2w}");
    }

    #[test]
    fn two_point_vertical_muscle_matches_closed_form() {
        // A vertical muscle at x = d from the joint, from y = -a to y = b:
        // about z, A.B - r^2 = -ab and r = d, so GS = -ab/l + q d^2/L.
        let (d, a, b, q) = (0.1, 0.15, 0.2, 5.0);
        let x = Crossing {
            a: V3::new(d, -a, 0.0),
            b: V3::new(d, b, 0.0),
            l: a + b,
        };
        let gs = geometric_stability(&x, &V3::zeros(), &V3::z(), q, a + b);
        let want = -a * b / (a + b) + q * d * d / (a + b);
        assert!((gs - want).abs() < 1e-14);
    }

    #[test]
    fn crossing_spans_first_to_last_side_change() {
        let pts = [
            V3::new(0.0, -1.0, 0.0),
            V3::new(0.0, -0.5, 0.0),
            V3::new(0.0, 0.5, 0.0),
            V3::new(0.0, 1.0, 0.0),
        ];
        let side = [false, true];
        let x = crossing(&pts, &[0, 0, 1, 1], &side).unwrap();
        assert_eq!(x.a, pts[1]);
        assert_eq!(x.b, pts[2]);
        assert!((x.l - 1.0).abs() < 1e-15);
        assert!(crossing(&pts, &[1, 1, 1, 1], &side).is_none());
    }
}
