//! Which coordinates are equality rows, and which rows each actuator can
//! act on (its structural moment-arm pattern, fixed per model).
//!
//! Rows are the free coordinates (not locked, not prescribed, not the
//! dependent side of an enforced CoordinateCouplerConstraint), as OpenSim's
//! `_accelerationIndices`. A muscle can have a moment arm about every
//! coordinate of the joints between the bodies its path touches (points
//! and wrap objects: joints on some but not all of their chains to
//! ground), plus the coordinates driving its moving or conditional points;
//! a dependent coordinate stands for the independent ones of its coupler.

use std::collections::BTreeSet;

use msk_model::model::{
    Constraint, CoordIndex, ForceKind, Model, PathPointKind, PointActuator, PointToPointActuator,
    TorqueActuator,
};

use crate::actuators::{Actuator, ActuatorKind};

/// Rows and actuator patterns of one model.
#[derive(Debug, Clone)]
pub struct Structure {
    /// Free coordinates, one equality row each, in model order.
    pub rows: Vec<CoordIndex>,
    /// Row of each coordinate (None for constrained ones).
    pub row_of: Vec<Option<usize>>,
    /// Rows of each actuator.
    pub actuator_rows: Vec<Vec<usize>>,
    /// Per coordinate: the independent coordinates of its coupler (empty
    /// for a coordinate no enforced coupler drives).
    pub independent: Vec<Vec<CoordIndex>>,
}

impl Structure {
    /// Rows a spatial force between bodies `a` and `b` can act on (the
    /// coordinates of the joints on one of their chains to ground only),
    /// as for a WeldConstraint's reaction.
    pub fn body_pair_rows(&self, model: &Model, a: usize, b: usize) -> Vec<usize> {
        let mut coords = BTreeSet::new();
        between(model, &BTreeSet::from([a, b]), &mut coords);
        self.coordinate_rows(coords)
    }

    fn coordinate_rows(&self, coords: BTreeSet<CoordIndex>) -> Vec<usize> {
        let mut out = BTreeSet::new();
        for c in coords {
            if let Some(r) = self.row_of[c] {
                out.insert(r);
            }
            for &i in &self.independent[c] {
                if let Some(r) = self.row_of[i] {
                    out.insert(r);
                }
            }
        }
        out.into_iter().collect()
    }
}

fn chain(model: &Model, mut body: usize) -> Vec<usize> {
    let mut out = Vec::new();
    while let Some(j) = model.bodies[body].joint {
        out.push(j);
        body = model.joints[j].parent_frame.body;
    }
    out
}

fn joint_coordinates(model: &Model, j: usize, into: &mut BTreeSet<CoordIndex>) {
    let joint = &model.joints[j];
    into.extend(joint.coordinates.iter().copied());
    for a in &joint.axes {
        into.extend(a.coordinates.iter().copied());
    }
}

/// Coordinates of the joints between `bodies` (on some but not all chains).
fn between(model: &Model, bodies: &BTreeSet<usize>, into: &mut BTreeSet<CoordIndex>) {
    if bodies.len() < 2 {
        return;
    }
    let mut count = vec![0usize; model.joints.len()];
    for &b in bodies {
        for j in chain(model, b) {
            count[j] += 1;
        }
    }
    for (j, &c) in count.iter().enumerate() {
        if c > 0 && c < bodies.len() {
            joint_coordinates(model, j, into);
        }
    }
}

/// The rows of the model and the pattern of each actuator.
pub fn structure(model: &Model, actuators: &[Actuator]) -> Structure {
    let nc = model.coordinates.len();
    let mut dependent: Vec<Vec<CoordIndex>> = vec![Vec::new(); nc];
    for c in &model.constraints {
        if let Constraint::CoordinateCoupler {
            enforced: true,
            independent,
            dependent: d,
            ..
        } = c
        {
            dependent[*d] = independent.clone();
        }
    }
    let mut row_of = vec![None; nc];
    let mut rows = Vec::new();
    for (k, c) in model.coordinates.iter().enumerate() {
        if !c.locked && !c.prescribed && dependent[k].is_empty() {
            row_of[k] = Some(rows.len());
            rows.push(k);
        }
    }
    let to_rows = |coords: BTreeSet<CoordIndex>| -> Vec<usize> {
        let mut out = BTreeSet::new();
        for c in coords {
            if let Some(r) = row_of[c] {
                out.insert(r);
            }
            for &i in &dependent[c] {
                if let Some(r) = row_of[i] {
                    out.insert(r);
                }
            }
        }
        out.into_iter().collect()
    };
    let actuator_rows = actuators
        .iter()
        .map(|a| {
            let mut coords = BTreeSet::new();
            match (&a.kind, &model.forces[a.force].kind) {
                (ActuatorKind::Coordinate(c), _) => {
                    coords.insert(*c);
                }
                (_, ForceKind::Muscle(m)) => {
                    let mut bodies: BTreeSet<usize> =
                        m.path.points.iter().map(|p| p.body).collect();
                    bodies.extend(
                        m.path
                            .wraps
                            .iter()
                            .map(|w| model.wrap_objects[w.wrap_object].body),
                    );
                    between(model, &bodies, &mut coords);
                    for p in &m.path.points {
                        match &p.kind {
                            PathPointKind::Conditional { coordinate, .. } => {
                                coords.insert(*coordinate);
                            }
                            PathPointKind::Moving { x, y, z, .. } => {
                                coords.extend([x, y, z].into_iter().flatten().map(|(c, _)| *c));
                            }
                            PathPointKind::Fixed => {}
                        }
                    }
                }
                (_, ForceKind::PointActuator(PointActuator { body, .. })) => {
                    for j in chain(model, *body) {
                        joint_coordinates(model, j, &mut coords);
                    }
                }
                (_, ForceKind::TorqueActuator(TorqueActuator { body_a, body_b, .. }))
                | (
                    _,
                    ForceKind::PointToPointActuator(PointToPointActuator {
                        body_a, body_b, ..
                    }),
                ) => {
                    between(model, &BTreeSet::from([*body_a, *body_b]), &mut coords);
                }
                _ => {}
            }
            to_rows(coords)
        })
        .collect();
    Structure {
        rows,
        row_of,
        actuator_rows,
        independent: dependent,
    }
}
