//! Mobilizer (multibody tree) order, as Simbody's MultibodyGraphMaker
//! builds it for OpenSim 4, checked against OpenSim's inverse-dynamics
//! output columns (`<coord>_moment` for rotational coordinates, `_force`
//! otherwise).

use msk_model::model::{Model, MotionType};
use msk_model::osim;
use msk_test_support::reference::reference_file;

fn columns(test: &str, rel: &str) -> Option<Vec<String>> {
    let path = reference_file(test, rel)?;
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().skip_while(|l| l.trim() != "endheader");
    lines.next();
    let header = lines.next().unwrap();
    Some(header.split('\t').skip(1).map(str::to_string).collect())
}

fn column_of(m: &Model, c: usize) -> String {
    let coord = &m.coordinates[c];
    let suffix = if coord.motion_type == MotionType::Rotational {
        "moment"
    } else {
        "force"
    };
    format!("{}_{suffix}", coord.name)
}

fn tree_columns(m: &Model) -> Vec<String> {
    m.tree_order
        .iter()
        .flat_map(|&j| m.joints[j].coordinates.iter().map(|&c| column_of(m, c)))
        .collect()
}

/// Every joint's parent body is reached before its child.
fn is_topological(m: &Model, order: &[usize]) -> bool {
    let mut reached = vec![false; m.bodies.len()];
    reached[0] = true;
    for &j in order {
        let (p, c) = (m.joints[j].parent_frame.body, m.joints[j].child_frame.body);
        if !reached[p] {
            return false;
        }
        reached[c] = true;
    }
    true
}

#[test]
fn arm26_tree_order_matches_inverse_dynamics_columns() {
    let test = "arm26_tree_order_matches_inverse_dynamics_columns";
    let Some(cols) = columns(
        test,
        "opensim-core/inversedynamics/std_arm26_InverseDynamics.sto",
    ) else {
        return;
    };
    let Some(path) = reference_file(test, "opensim-core/inversedynamics/arm26.osim") else {
        return;
    };
    let m = osim::read(&path).unwrap().model;
    assert_eq!(tree_columns(&m), cols);
}

#[test]
fn gait_subject01_columns_and_breadth_first_mobilizers() {
    let test = "gait_subject01_columns_and_breadth_first_mobilizers";
    let Some(cols) = columns(
        test,
        "opensim-core/inversedynamics/std_subject01_InverseDynamics.sto",
    ) else {
        return;
    };
    let Some(path) = reference_file(test, "opensim-core/inversedynamics/subject01.osim") else {
        return;
    };
    let m = osim::read(&path).unwrap().model;
    // Names and moment/force suffixes (the motion types) agree column by column
    // as a set: pelvis_tx/ty/tz are the only translational coordinates.
    let mut ours = tree_columns(&m);
    let mut theirs = cols.clone();
    ours.sort();
    theirs.sort();
    assert_eq!(ours, theirs);
    // That standard was written by OpenSim 2.x (2011), which numbered
    // mobilizers in BodySet order; it is a valid tree order.
    let file_order: Vec<usize> = (0..m.joints.len()).collect();
    assert!(is_topological(&m, &file_order));
    let file_columns: Vec<String> = file_order
        .iter()
        .flat_map(|&j| m.joints[j].coordinates.iter().map(|&c| column_of(&m, c)))
        .collect();
    assert_eq!(file_columns, cols);
    // OpenSim 4 goes through MultibodyGraphMaker::growTree, which adds
    // mobilizers level by level from ground (joint order within a level).
    assert!(is_topological(&m, &m.tree_order));
    let names: Vec<&str> = m
        .tree_order
        .iter()
        .map(|&j| m.joints[j].name.as_str())
        .collect();
    assert_eq!(
        names,
        [
            "ground_pelvis",
            "hip_r",
            "hip_l",
            "back",
            "knee_r",
            "knee_l",
            "ankle_r",
            "ankle_l",
            "subtalar_r",
            "subtalar_l",
            "mtp_r",
            "mtp_l"
        ]
    );
}

#[test]
fn every_tree_order_is_topological() {
    let test = "every_tree_order_is_topological";
    for rel in [
        "spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim",
        "opensim-models/rajagopal/Rajagopal2016.osim",
        "spine-models/lfb_pose2sim/Model_Pose2Sim_muscles_flex.osim",
    ] {
        let Some(path) = reference_file(test, rel) else {
            return;
        };
        let m = osim::read(&path).unwrap().model;
        assert_eq!(m.tree_order.len(), m.joints.len(), "{rel}");
        assert!(is_topological(&m, &m.tree_order), "{rel}");
    }
}
