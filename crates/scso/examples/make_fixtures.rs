//! Writes the trunk simulation setups of thesis chapter 3.3.4 into
//! `fixtures/scso/` (run from the workspace root:
//! `cargo run -p msk-scso --example make_fixtures`).
//!
//! Assumptions (the thesis does not give them):
//! - flexion and twist are shared equally by the two joints
//!   (`lumbar_pelvis`, `thorax_lumbar`); left twist is a positive rotation
//!   about +y (anterior turns towards -z, the left);
//! - simulation 1's 11.3 kg is held in the hands 0.35 m anterior and
//!   0.05 m above the thorax origin, fixed to the thorax (it follows flexion
//!   and twist);
//! - simulation 2's 52 kg trunk is lumped on the thorax (lumbar mass 0) at
//!   0.20 m above the lumbar-pelvic joint with no sagittal arm, upright; the
//!   loads act 0.30 m in front of the joint at heights H = 0..0.8 m.

use std::path::Path;

use msk_formats::{
    write_external_loads, write_storage, ExternalForce, ExternalLoads, Precision, Table,
    WriteOptions,
};

fn main() {
    let dir = Path::new("fixtures/scso");
    std::fs::create_dir_all(dir).expect("fixtures/scso");
    let opts = WriteOptions {
        precision: Precision::Fixed(8),
    };
    let coords = [
        "lumbar_pelvis_FE",
        "lumbar_pelvis_LB",
        "lumbar_pelvis_AR",
        "thorax_lumbar_FE",
        "thorax_lumbar_LB",
        "thorax_lumbar_AR",
    ];
    let labels: Vec<String> = coords.iter().map(|s| s.to_string()).collect();
    // Simulation 1: 8 static postures.
    let mut sim1 = Table::new("sim1_postures", labels.clone());
    sim1.in_degrees = true;
    let mut t = 0.0;
    for twist in [0.0, 10.0] {
        for flex in [0.0, 15.0, 30.0, 45.0] {
            let (f, a) = (flex / 2.0, twist / 2.0);
            sim1.push_row(t, &[f, 0.0, a, f, 0.0, a]).expect("row");
            t += 1.0;
        }
    }
    write_storage(&dir.join("sim1_postures.mot"), &sim1, &opts).expect("write");
    let g = 9.80665;
    let hand = |mass: f64, name: &str, body: &str, point_frame: &str, rows: &[(f64, [f64; 3])]| {
        let mut table = Table::new(
            name,
            [
                "load_vx", "load_vy", "load_vz", "load_px", "load_py", "load_pz",
            ]
            .iter()
            .map(|s| s.to_string())
            .collect(),
        );
        for (t, p) in rows {
            table
                .push_row(*t, &[0.0, -mass * g, 0.0, p[0], p[1], p[2]])
                .expect("row");
        }
        write_storage(&dir.join(format!("{name}.mot")), &table, &opts).expect("write");
        let mut f = ExternalForce::new("load", body);
        f.force_expressed_in_body = "ground".into();
        f.point_expressed_in_body = point_frame.into();
        f.force_identifier = "load_v".into();
        f.point_identifier = "load_p".into();
        let loads = ExternalLoads {
            name: name.into(),
            forces: vec![f],
            datafile: format!("{name}.mot").into(),
            legacy_kinematics_file: None,
            legacy_kinematics_cutoff: None,
            warnings: Vec::new(),
        };
        write_external_loads(&dir.join(format!("{name}.xml")), &loads).expect("write loads");
    };
    let rows1: Vec<(f64, [f64; 3])> = (0..8).map(|i| (i as f64, [0.35, 0.05, 0.0])).collect();
    hand(11.3, "sim1_load", "thorax", "thorax", &rows1);
    // Simulation 2: upright, 5 heights per load.
    let mut sim2 = Table::new("sim2_upright", labels);
    sim2.in_degrees = true;
    for i in 0..5 {
        sim2.push_row(i as f64, &[0.0; 6]).expect("row");
    }
    write_storage(&dir.join("sim2_upright.mot"), &sim2, &opts).expect("write");
    let loaded = msk_model::osim::read(Path::new("fixtures/models/trunk_2joint_12muscle.osim"))
        .expect("trunk fixture");
    let mut model = loaded.model;
    let joint_y = 1.0723760769672601; // ground_pelvis offset: the lumbar-pelvic joint in ground
    let rows2: Vec<(f64, [f64; 3])> = (0..5)
        .map(|i| (i as f64, [0.30, joint_y + 0.2 * i as f64, 0.0]))
        .collect();
    hand(4.5, "sim2_load_4p5kg", "thorax", "ground", &rows2);
    hand(9.0, "sim2_load_9kg", "thorax", "ground", &rows2);
    let lumbar = model.body_index("lumbar").expect("lumbar");
    let thorax = model.body_index("thorax").expect("thorax");
    let tl = model.joint_index("thorax_lumbar").expect("thorax_lumbar");
    let origin = model.joints[tl].parent_frame.translation;
    model.bodies[lumbar].mass = 0.0;
    model.bodies[thorax].mass = 52.0;
    model.bodies[thorax].mass_center = nalgebra::Vector3::new(0.0, 0.20, 0.0) - origin;
    model.name = "trunk_2joint_12muscle_sim2".into();
    msk_model::osim::write(&model, &dir.join("trunk_sim2.osim")).expect("write model");
}
