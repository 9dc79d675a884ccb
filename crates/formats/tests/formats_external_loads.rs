//! ExternalLoads XML on every reference file: data file resolution, column
//! matching against the data file, write/read round trip.

use msk_formats::external_loads::{read_external_loads, write_external_loads};
use msk_formats::storage::read_storage;
use msk_test_support::reference::{reference_dir, reference_file};

const FILES: &[&str] = &[
    "opensim-core/inversedynamics/subject01_walk1_grf.xml",
    "opensim-core/pathlengths_rajagopal_armless/subject_walk_armless_external_loads.xml",
    "opensim-core/external_loads/external-loads-in-subdir.xml",
    "opensim-core/staticopt_gait10dof_spring/externalForces.xml",
    "opensim-models/gait2392_so_jra/foot_floor_loads.xml",
    "opensim-models/gait2354/subject01_walk1_grf.xml",
    "opensim-models/rajagopal/ID/grf_walk.xml",
];

#[test]
fn every_reference_external_loads_file_reads_and_matches_its_data() {
    let Some(dir) = reference_dir("every_reference_external_loads_file_reads_and_matches_its_data")
    else {
        return;
    };
    // Every ExternalLoads file of the folder is in FILES.
    let out = std::process::Command::new("grep")
        .args(["-rl", "--include=*.xml", "<ExternalLoads"])
        .arg(&dir)
        .output()
        .unwrap();
    let found = String::from_utf8(out.stdout).unwrap();
    assert_eq!(found.lines().count(), FILES.len(), "{found}");
    let tmp = tempfile::tempdir().unwrap();
    for rel in FILES {
        let path = dir.join(rel);
        let loads = read_external_loads(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(!loads.forces.is_empty(), "{rel}");
        assert!(
            loads.datafile.is_file(),
            "{rel}: {}",
            loads.datafile.display()
        );
        let data = read_storage(&loads.datafile).unwrap_or_else(|e| panic!("{e}"));
        for f in &loads.forces {
            let cols = f
                .column_indices(&data)
                .unwrap_or_else(|e| panic!("{rel}: {e}"));
            let force = cols.force.expect("every reference force has a force");
            // Matched columns end in x, y, z in order.
            for (j, axis) in force.iter().zip(["x", "y", "z"]) {
                assert!(
                    data.labels[*j].ends_with(axis),
                    "{rel}: {}",
                    data.labels[*j]
                );
            }
        }
        let copy = tmp.path().join("copy.xml");
        let mut moved = loads.clone();
        moved.datafile = tmp.path().join("data").join("grf.mot");
        write_external_loads(&copy, &moved).unwrap();
        let text = std::fs::read_to_string(&copy).unwrap();
        assert!(text.contains("<datafile>data/grf.mot</datafile>"), "{text}");
        let back = read_external_loads(&copy).unwrap();
        assert_eq!(back.forces, loads.forces, "{rel}");
        assert_eq!(back.name, loads.name);
        assert_eq!(back.datafile, moved.datafile);
    }
}

#[test]
fn known_external_loads_contents() {
    let t = "known_external_loads_contents";
    let Some(p) = reference_file(
        t,
        "opensim-core/external_loads/external-loads-in-subdir.xml",
    ) else {
        return;
    };
    let l = read_external_loads(&p).unwrap();
    // Version 30000 with isDisabled=false, no torque identifier.
    assert_eq!(l.name, "PendulumExternalLoads");
    assert_eq!(l.datafile, p.parent().unwrap().join("forces-in-subdir.mot"));
    let f = &l.forces[0];
    assert!(f.applies_force && f.has_force() && f.has_point() && !f.has_torque());
    assert_eq!(f.force_expressed_in_body, "new_body");
    assert_eq!(f.data_source_name, "");
    let data = read_storage(&l.datafile).unwrap();
    let c = f.column_indices(&data).unwrap();
    assert_eq!(
        (c.force, c.point, c.torque),
        (Some([0, 1, 2]), Some([3, 4, 5]), None)
    );

    // Torque identifier with a trailing underscore, as in externalForces.xml.
    let p = reference_file(
        t,
        "opensim-core/staticopt_gait10dof_spring/externalForces.xml",
    )
    .unwrap();
    let l = read_external_loads(&p).unwrap();
    assert_eq!(l.forces.len(), 2);
    assert_eq!(l.forces[1].torque_identifier, "l_ground_torque_");
    let data = read_storage(&l.datafile).unwrap();
    let c = l.forces[1].column_indices(&data).unwrap();
    let torque: Vec<&str> = c
        .torque
        .unwrap()
        .iter()
        .map(|&j| data.labels[j].as_str())
        .collect();
    assert_eq!(
        torque,
        [
            "l_ground_torque_x",
            "l_ground_torque_y",
            "l_ground_torque_z"
        ]
    );

    // Data file in a sibling folder; legacy kinematics entries read and warned about.
    let p = reference_file(t, "opensim-models/rajagopal/ID/grf_walk.xml").unwrap();
    let l = read_external_loads(&p).unwrap();
    assert_eq!(
        l.datafile,
        p.parent().unwrap().join("../ExpData/grf_walk.mot")
    );
    assert_eq!(
        l.legacy_kinematics_file.as_deref(),
        Some("../IK/results_walk/ik_output_walk.mot")
    );
    assert_eq!(l.legacy_kinematics_cutoff, Some(6.0));
    assert_eq!(l.warnings.len(), 2, "{:?}", l.warnings);
}
