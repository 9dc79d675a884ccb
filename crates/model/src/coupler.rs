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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::builder::{ModelBuilder, Offset};
    use nalgebra::Vector3;

    /// A chain of four pin joints, coordinates a, b, c, d (0 to 3).
    fn chain(constraints: Vec<Constraint>) -> Model {
        let mut b = ModelBuilder::new("chain");
        let mut parent = "ground".to_string();
        for (i, q) in ["a", "b", "c", "d"].into_iter().enumerate() {
            let body = format!("link{i}");
            b.add_body(&body, 1.0, Vector3::zeros(), [0.1, 0.1, 0.1, 0.0, 0.0, 0.0]);
            b.add_pin_joint(
                &format!("pin{i}"),
                &parent,
                Offset::identity(),
                &body,
                Offset::identity(),
                q,
            );
            parent = body;
        }
        let mut model = b.build().unwrap();
        model.constraints = constraints;
        model
    }

    fn coupler(name: &str, independent: &[CoordIndex], dependent: CoordIndex) -> Constraint {
        Constraint::CoordinateCoupler {
            name: name.into(),
            enforced: true,
            independent: independent.to_vec(),
            dependent,
            function: Function::Linear {
                slope: 2.0,
                intercept: 0.5,
            },
            scale_factor: 3.0,
        }
    }

    /// b follows a, c follows b (a chain), d follows a; declared c first:
    /// the list puts the two one-step couplers (model order) before c's.
    #[test]
    fn chains_are_ordered_by_depth_then_model_order() {
        let mut off = coupler("off", &[0], 2);
        if let Constraint::CoordinateCoupler { enforced, .. } = &mut off {
            *enforced = false;
        }
        let model = chain(vec![
            coupler("c_of_b", &[1], 2),
            off,
            coupler("b_of_a", &[0], 1),
            coupler("d_of_a", &[0], 3),
        ]);
        let list = enforced_couplers(&model).unwrap();
        let names: Vec<&str> = list.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["b_of_a", "d_of_a", "c_of_b"]);
        let c = &list[2];
        assert_eq!((c.independent, c.dependent, c.scale), (1, 2, 3.0));
        assert_eq!(c.function.value(1.0), 2.5);
    }

    #[test]
    fn unsupported_and_inconsistent_couplers_are_errors() {
        let two = chain(vec![coupler("two", &[0, 1], 2)]);
        assert_eq!(
            enforced_couplers(&two),
            Err(CouplingError::Independents {
                constraint: "two".into(),
                count: 2
            })
        );
        let driven = |constraint: &str, coordinate: &str| {
            Err(CouplingError::Driven {
                constraint: constraint.into(),
                coordinate: coordinate.into(),
            })
        };
        let twice = chain(vec![coupler("x", &[0], 2), coupler("y", &[1], 2)]);
        assert_eq!(enforced_couplers(&twice), driven("y", "c"));
        let own = chain(vec![coupler("own", &[3], 3)]);
        assert_eq!(enforced_couplers(&own), driven("own", "d"));
        let cycle = chain(vec![coupler("x", &[0], 1), coupler("y", &[1], 0)]);
        assert!(matches!(
            enforced_couplers(&cycle),
            Err(CouplingError::Driven { .. })
        ));
    }
}
