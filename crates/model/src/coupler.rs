//! Which coordinate follows which through which function: the enforced
//! `CoordinateCouplerConstraint`s of a model as couplers
//! `q[dependent] = scale * f(q[independent])`, checked and in evaluation
//! order. IK's coupler elimination (`msk_ik::constraints::CoordinateMap`)
//! and the speed coupling of the moment arms ([`crate::path::Coupling`])
//! are both built on [`enforced_couplers`].
//!
//! A dependent may drive another coupler (a chain); each coupler has one
//! independent coordinate. The list is ordered by the length of the chain
//! from a coordinate no coupler drives to each dependent (ties in model
//! order), so evaluating it front to back sets every independent before
//! the coupler that reads it.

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

/// One enforced coupler, `q[dependent] = scale * f(q[independent])`.
#[derive(Debug, Clone, PartialEq)]
pub struct Coupler {
    /// Constraint name.
    pub name: String,
    /// Dependent coordinate.
    pub dependent: CoordIndex,
    /// Independent coordinate.
    pub independent: CoordIndex,
    /// Coupling function.
    pub function: Function,
    /// Scale factor.
    pub scale: f64,
}

/// The enforced couplers of `model` in evaluation order (see the module
/// notes), or why they cannot be evaluated that way.
pub fn enforced_couplers(model: &Model) -> Result<Vec<Coupler>, CouplingError> {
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
            function: function.clone(),
            scale: *scale_factor,
        });
    }
    // Chain length to each coordinate; more steps than coordinates is a loop.
    let mut depth = vec![0usize; n];
    for (k, d) in depth.iter_mut().enumerate() {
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
        *d = steps;
    }
    // Stable: ties keep model order.
    couplers.sort_by_key(|c| depth[c.dependent]);
    Ok(couplers)
}
