//! Acceptance 7: a path that cannot be evaluated is an error at load time
//! naming the muscle. The osim reader rejects names it cannot resolve (a
//! PathWrap naming a missing wrap object, a conditional point naming a
//! missing coordinate, a point on a missing body); `PathSet::new` rejects
//! what a programmatically built or edited model can still get wrong
//! (indices out of range, a wrap object on a body that does not exist, a
//! quadrant OpenSim does not accept).

use msk_model::model::{ForceKind, PathPointKind};
use msk_model::osim;
use msk_model::Model;
use msk_muscle::path::{PathError, PathSet};
use msk_test_support::reference::reference_file;

fn arm26(test: &str) -> Option<(String, Model)> {
    let path = reference_file(test, "opensim-core/staticopt_arm26/arm26.osim")?;
    let text = std::fs::read_to_string(&path).expect("read arm26");
    let model = osim::parse(&text, &path).expect("arm26").model;
    Some((text, model))
}

fn muscle_mut<'a>(model: &'a mut Model, name: &str) -> &'a mut msk_model::model::Muscle {
    let f = model
        .forces
        .iter_mut()
        .find(|f| f.name == name)
        .expect("muscle");
    match &mut f.kind {
        ForceKind::Muscle(m) => m,
        _ => panic!("{name} is not a muscle"),
    }
}

#[test]
fn reader_rejects_missing_wrap_object_naming_the_muscle() {
    let Some((text, _)) = arm26("reader_rejects_missing_wrap_object_naming_the_muscle") else {
        return;
    };
    let bad = text.replacen(
        "<wrap_object>TRI</wrap_object>",
        "<wrap_object>NOPE</wrap_object>",
        1,
    );
    assert_ne!(bad, text, "arm26 has a PathWrap on TRI");
    let e = osim::parse(&bad, "bad.osim".as_ref()).expect_err("must fail");
    let msg = e.to_string();
    eprintln!("{msg}");
    assert!(msg.contains("NOPE") && msg.contains("TRIlong"), "{msg}");
}

#[test]
fn reader_rejects_conditional_point_on_missing_coordinate_naming_the_muscle() {
    let test = "reader_rejects_conditional_point_on_missing_coordinate_naming_the_muscle";
    let Some(path) = reference_file(
        test,
        "opensim-core/pathlengths_gait1018/walk_gait1018_subject01.osim",
    ) else {
        return;
    };
    let text = std::fs::read_to_string(&path).expect("read");
    // The first ConditionalPathPoint's coordinate.
    let start = text
        .find("<ConditionalPathPoint")
        .expect("a conditional point");
    let rest = &text[start..];
    let (open, close) = ["<socket_coordinate>", "<coordinate>"]
        .iter()
        .find_map(|t| rest.find(t).map(|i| (i + t.len(), t.replace('<', "</"))))
        .expect("coordinate tag");
    let end = rest[open..].find(&close).expect("closing tag") + open;
    let bad = format!(
        "{}no_such_coordinate{}",
        &text[..start + open],
        &text[start + end..]
    );
    let e = osim::parse(&bad, "bad.osim".as_ref()).expect_err("must fail");
    let msg = e.to_string();
    eprintln!("{msg}");
    // The owner of the first conditional point in that file.
    let owner_start = text[..start]
        .rfind("<Millard2012EquilibriumMuscle name=\"")
        .expect("owner");
    let owner = text[owner_start..].split('"').nth(1).expect("name");
    assert!(
        msg.contains("no_such_coordinate") && msg.contains(owner),
        "{msg}"
    );
}

#[test]
fn path_set_rejects_wrap_object_on_missing_body() {
    let Some((_, mut model)) = arm26("path_set_rejects_wrap_object_on_missing_body") else {
        return;
    };
    assert!(PathSet::new(&model).is_ok());
    let w = muscle_mut(&mut model, "TRIlong").path.wraps[0].wrap_object;
    model.wrap_objects[w].body = model.bodies.len() + 3;
    let e = PathSet::new(&model).expect_err("must fail");
    eprintln!("{e}");
    assert!(
        matches!(&e, PathError::WrapBody { owner, .. } if owner == "TRIlong"),
        "{e}"
    );
    assert!(e.to_string().contains("TRIlong"));
}

#[test]
fn path_set_rejects_conditional_point_on_missing_coordinate() {
    let Some((_, mut model)) = arm26("path_set_rejects_conditional_point_on_missing_coordinate")
    else {
        return;
    };
    let n = model.coordinates.len();
    let m = muscle_mut(&mut model, "BIClong");
    m.path.points[1].kind = PathPointKind::Conditional {
        coordinate: n,
        range: [0.0, 1.0],
    };
    let e = PathSet::new(&model).expect_err("must fail");
    eprintln!("{e}");
    assert!(
        matches!(&e, PathError::PointCoordinate { owner, .. } if owner == "BIClong"),
        "{e}"
    );
}

#[test]
fn path_set_rejects_missing_wrap_object_and_bad_quadrant() {
    let Some((_, mut model)) = arm26("path_set_rejects_missing_wrap_object_and_bad_quadrant")
    else {
        return;
    };
    let count = model.wrap_objects.len();
    let mut bad = model.clone();
    muscle_mut(&mut bad, "TRIlat").path.wraps[0].wrap_object = count;
    let e = PathSet::new(&bad).expect_err("must fail");
    assert!(
        matches!(&e, PathError::WrapObject { owner, .. } if owner == "TRIlat"),
        "{e}"
    );
    let w = muscle_mut(&mut model, "TRIlat").path.wraps[0].wrap_object;
    model.wrap_objects[w].quadrant = "+w".into();
    let e = PathSet::new(&model).expect_err("must fail");
    eprintln!("{e}");
    assert!(
        e.to_string().contains("TRI") && e.to_string().contains("+w"),
        "{e}"
    );
}
