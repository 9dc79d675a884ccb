//! Speed coupling of coordinates tied by CoordinateCouplerConstraints, as
//! `MomentArmSolver::computeCouplingVector` obtains it with `projectU`.
//!
//! A coupler `q_d = s f(q_i)` makes `u_d = s f'(q_i) u_i`. Following the
//! couplers from a coordinate that no coupler drives (a root) gives a group
//! whose admissible speeds are one line, `u = t n`, with `n_j = dq_j/dq_root`.
//! Projecting `u = e_k` onto that line and dividing by `u_k`, as OpenSim
//! does, gives `c = n / n_k` whatever the projection's weights: the moment
//! arm about any member k of a group is `(n . f) / n_k`.

use crate::function::Function;
use crate::model::{Constraint, CoordIndex, Model};

/// A coupler structure OpenSim would accept that is not supported here, or
/// one OpenSim rejects.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CouplingError {
    /// A coupler with other than one independent coordinate.
    #[error("constraint {constraint:?}: couplers with {count} independent coordinates are not supported (one is)")]
    Independents {
        /// Constraint name.
        constraint: String,
        /// Number of independent coordinates.
        count: usize,
    },
    /// Two couplers drive one coordinate, or couplers form a loop.
    #[error("constraint {constraint:?}: coordinate {coordinate:?} is already driven by another coupler, or the couplers form a loop")]
    Driven {
        /// Constraint name.
        constraint: String,
        /// Coordinate name.
        coordinate: String,
    },
}

#[derive(Debug, Clone)]
struct Coupler {
    name: String,
    dependent: CoordIndex,
    independent: CoordIndex,
    scale: f64,
    function: Function,
}

/// Coupling vectors of every coordinate, refreshed per frame by
/// [`Coupling::update`] (no allocation).
#[derive(Debug, Clone)]
pub struct Coupling {
    couplers: Vec<Coupler>,
    /// Couplers in an order where each independent is computed first.
    order: Vec<usize>,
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
        let mut couplers = Vec::new();
        let mut driver: Vec<Option<usize>> = vec![None; n];
        for c in &model.constraints {
            let Constraint::CoordinateCoupler {
                name,
                enforced,
                independent,
                dependent,
                function,
                scale_factor,
            } = c
            else {
                continue;
            };
            if !enforced {
                continue;
            }
            if independent.len() != 1 {
                return Err(CouplingError::Independents {
                    constraint: name.clone(),
                    count: independent.len(),
                });
            }
            if driver[*dependent].is_some() || independent[0] == *dependent {
                return Err(CouplingError::Driven {
                    constraint: name.clone(),
                    coordinate: model.coordinates[*dependent].name.clone(),
                });
            }
            driver[*dependent] = Some(couplers.len());
            couplers.push(Coupler {
                name: name.clone(),
                dependent: *dependent,
                independent: independent[0],
                scale: *scale_factor,
                function: function.clone(),
            });
        }
        let mut root: Vec<CoordIndex> = (0..n).collect();
        let mut depth = vec![0usize; n];
        for k in 0..n {
            let mut j = k;
            let mut steps = 0;
            while let Some(c) = driver[j] {
                j = couplers[c].independent;
                steps += 1;
                if steps > n {
                    return Err(CouplingError::Driven {
                        constraint: couplers[c].name.clone(),
                        coordinate: model.coordinates[k].name.clone(),
                    });
                }
            }
            root[k] = j;
            depth[k] = steps;
        }
        let mut order: Vec<usize> = (0..couplers.len()).collect();
        order.sort_by_key(|&c| depth[couplers[c].dependent]);
        let mut members = vec![Vec::new(); n];
        for k in 0..n {
            if root[k] == k {
                members[k].push(k);
            }
        }
        for &c in &order {
            let d = couplers[c].dependent;
            members[root[d]].push(d);
        }
        Ok(Self {
            couplers,
            order,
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
        for &c in &self.order {
            let k = &self.couplers[c];
            q[k.dependent] = k.scale * k.function.value(q[k.independent]);
        }
    }

    /// Refresh the coupling factors at coordinates `q`.
    pub fn update(&mut self, q: &[f64]) {
        for &c in &self.order {
            let k = &self.couplers[c];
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
