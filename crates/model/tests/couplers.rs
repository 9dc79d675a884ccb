//! The enforced coordinate couplers: evaluation order, and the errors for
//! unsupported and inconsistent ones.

use msk_model::coupler::*;
use msk_model::model::*;
use msk_model::Function;
use msk_model_builder::{ModelBuilder, Offset};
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
