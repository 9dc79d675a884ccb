//! Speed coupling of coordinates tied by CoordinateCouplerConstraints, as
//! `MomentArmSolver::computeCouplingVector` obtains it with `projectU`.
//!
//! A coupler `q_d = s f(q_i)` makes `u_d = s f'(q_i) u_i`. Following the
//! couplers from a coordinate that no coupler drives (a root) gives a group
//! whose admissible speeds are one line, `u = t n`, with `n_j = dq_j/dq_root`.
//! Projecting `u = e_k` onto that line and dividing by `u_k`, as OpenSim
//! does, gives `c = n / n_k` whatever the projection's weights: the moment
//! arm about any member k of a group is `(n . f) / n_k`.

use crate::coupler::{enforced_couplers, Coupler, CouplingError};
use crate::model::{CoordIndex, Model};

/// Coupling vectors of every coordinate, refreshed per frame by
/// [`Coupling::update`] (no allocation).
#[derive(Debug, Clone)]
pub struct Coupling {
    /// In evaluation order.
    couplers: Vec<Coupler>,
    /// Per coordinate: its group's root.
    root: Vec<CoordIndex>,
    /// Per root: the members of its group (root first); empty otherwise.
    members: Vec<Vec<CoordIndex>>,
    /// Per coordinate: dq_k / dq_root at the last update.
    factor: Vec<f64>,
}

impl Coupling {
    /// The coupling structure of the enforced coupler constraints of `model`.
    pub fn new(model: &Model) -> Result<Self, CouplingError> {
        let n = model.coordinates.len();
        let couplers = enforced_couplers(model)?;
        // In evaluation order each independent's root is known first.
        let mut root: Vec<CoordIndex> = (0..n).collect();
        for c in &couplers {
            root[c.dependent] = root[c.independent];
        }
        let mut members = vec![Vec::new(); n];
        for k in 0..n {
            if root[k] == k {
                members[k].push(k);
            }
        }
        for c in &couplers {
            members[root[c.dependent]].push(c.dependent);
        }
        Ok(Self {
            couplers,
            root,
            members,
            factor: vec![1.0; n],
        })
    }

    /// Whether the model has any enforced coupler.
    pub fn is_empty(&self) -> bool {
        self.couplers.is_empty()
    }

    /// Set every dependent coordinate of `q` from its coupler (in chain order).
    pub fn apply_positions(&self, q: &mut [f64]) {
        for k in &self.couplers {
            q[k.dependent] = k.scale * k.function.value(q[k.independent]);
        }
    }

    /// Refresh the coupling factors at coordinates `q`.
    pub fn update(&mut self, q: &[f64]) {
        for k in &self.couplers {
            let d = k.scale * k.function.eval(q[k.independent])[1];
            self.factor[k.dependent] = self.factor[k.independent] * d;
        }
    }

    /// `c^T f` for coordinate `k`: the moment arm about `k` from the
    /// generalized forces `f` of a unit tension.
    pub fn project(&self, k: CoordIndex, f: &[f64]) -> f64 {
        let members = &self.members[self.root[k]];
        if members.len() == 1 {
            return f[k];
        }
        let sum: f64 = members.iter().map(|&j| self.factor[j] * f[j]).sum();
        sum / self.factor[k]
    }

    /// The members of `k`'s coupler group (just `k` when uncoupled), with
    /// the current `dq_j / dq_k` of each.
    pub fn coupled(&self, k: CoordIndex) -> impl Iterator<Item = (CoordIndex, f64)> + '_ {
        let fk = self.factor[k];
        self.members[self.root[k]]
            .iter()
            .map(move |&j| (j, self.factor[j] / fk))
    }
}
