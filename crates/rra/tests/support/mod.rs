//! A synthetic trial with a known answer: a pelvis on a free joint and a
//! torso on a lumbar pin, moved by smooth analytic coordinates, with the
//! external load on the pelvis that inverse dynamics of the generating
//! model needs (so its residuals are zero). A model whose torso mass
//! centre is displaced then shows residuals RRA must remove.

#![allow(dead_code)]

use std::f64::consts::PI;

use msk_formats::external_loads::{ExternalForce, ExternalLoads};
use msk_formats::storage::Table;
use msk_mechanics::dynamics::{inverse_dynamics, AppliedForces, DynamicsData};
use msk_mechanics::kinematics::{frame_jacobian, update, Data};
use msk_mechanics::loads::LoadSet;
use msk_model::model::{Constraint, Force, ForceKind, Model, PointActuator, TorqueActuator};
use msk_model::Function;
use msk_model_builder::{ModelBuilder, Offset};
use msk_rra::setup::Task;
use nalgebra::{Matrix6, Vector3, Vector6};

pub const COORDS: [&str; 7] = [
    "pelvis_list",
    "pelvis_rotation",
    "pelvis_tilt",
    "pelvis_tx",
    "pelvis_ty",
    "pelvis_tz",
    "lumbar_extension",
];

/// The generating model; `torso_com` is the torso's mass centre.
pub fn model(torso_com: Vector3<f64>) -> Model {
    model_with(torso_com, false)
}

/// The slope of the coupler `upper_extension = SLOPE * lumbar_extension`.
pub const SLOPE: f64 = 0.6;

/// The model, with (`coupled`) a chest on the torso whose pin follows the
/// lumbar joint through an enforced CoordinateCouplerConstraint.
pub fn model_with(torso_com: Vector3<f64>, coupled: bool) -> Model {
    let mut b = ModelBuilder::new("rra_synthetic");
    b.add_body(
        "pelvis",
        11.0,
        Vector3::zeros(),
        [0.1, 0.09, 0.08, 0.0, 0.0, 0.0],
    );
    b.add_body("torso", 30.0, torso_com, [1.4, 0.3, 1.3, 0.0, 0.0, 0.0]);
    b.add_free_joint(
        "ground_pelvis",
        "ground",
        Offset::identity(),
        "pelvis",
        Offset::identity(),
        COORDS[..6].try_into().unwrap(),
    );
    b.add_pin_joint(
        "back",
        "pelvis",
        Offset::at(Vector3::new(-0.1, 0.08, 0.0)),
        "torso",
        Offset::identity(),
        "lumbar_extension",
    );
    if coupled {
        b.add_body(
            "chest",
            8.0,
            Vector3::new(0.0, 0.12, 0.0),
            [0.1, 0.05, 0.1, 0.0, 0.0, 0.0],
        );
        b.add_pin_joint(
            "upper",
            "torso",
            Offset::at(Vector3::new(0.0, 0.45, 0.0)),
            "chest",
            Offset::identity(),
            "upper_extension",
        );
    }
    let mut m = b.build().unwrap();
    if coupled {
        let lumbar = m.coordinate_index("lumbar_extension").unwrap();
        let upper = m.coordinate_index("upper_extension").unwrap();
        m.constraints.push(Constraint::CoordinateCoupler {
            name: "upper_follows_lumbar".into(),
            enforced: true,
            independent: vec![lumbar],
            dependent: upper,
            function: Function::Linear {
                slope: SLOPE,
                intercept: 0.0,
            },
            scale_factor: 1.0,
        });
    }
    m
}

/// The generating torso mass centre.
pub fn true_com() -> Vector3<f64> {
    Vector3::new(-0.03, 0.32, 0.0)
}

/// Coordinates, rates and accelerations at `t` (model order).
pub fn motion(t: f64) -> ([f64; 7], [f64; 7], [f64; 7]) {
    let w = 2.0 * PI;
    // (offset, slope, amplitude, frequency in Hz, phase)
    let spec: [(f64, f64, f64, f64, f64); 7] = [
        (0.0, 0.0, 0.03, 1.0, 0.2),
        (0.0, 0.0, 0.05, 1.0, 1.0),
        (0.02, 0.0, 0.04, 2.0, 0.0),
        (0.0, 1.2, 0.02, 2.0, 0.5),
        (0.92, 0.0, 0.015, 2.0, 0.0),
        (0.0, 0.0, 0.02, 1.0, 0.0),
        (-0.08, 0.0, 0.06, 1.0, 0.3),
    ];
    let mut q = [0.0; 7];
    let mut u = [0.0; 7];
    let mut a = [0.0; 7];
    for (k, (c, s, amp, f, ph)) in spec.iter().enumerate() {
        let x = w * f * t + ph;
        q[k] = c + s * t + amp * x.sin();
        u[k] = s + amp * w * f * x.cos();
        a[k] = -amp * (w * f) * (w * f) * x.sin();
    }
    (q, u, a)
}

/// The trial: kinematics table (radians) and the pelvis load table.
pub fn trial(rate: f64, duration: f64) -> (Table, Table) {
    trial_with(false, rate, duration)
}

/// The trial of [`model_with`] (`coupled`: the chest's coordinate follows
/// the lumbar one and is a column of the kinematics).
pub fn trial_with(coupled: bool, rate: f64, duration: f64) -> (Table, Table) {
    let m = model_with(true_com(), coupled);
    let n = m.coordinates.len();
    let mut kin = Data::new(&m);
    let mut dynamics = DynamicsData::new(&m, &kin);
    let applied = AppliedForces::new(&m);
    let mut tau = vec![0.0; n];
    let mut jac = vec![0.0; 6 * n];
    let mut names: Vec<String> = COORDS.iter().map(|s| s.to_string()).collect();
    if coupled {
        names.push("upper_extension".into());
    }
    let mut q_table = Table::new("synthetic", names);
    let labels = ["ground_force_v", "ground_force_p", "ground_torque_"]
        .iter()
        .flat_map(|p| ["x", "y", "z"].map(|c| format!("{p}{c}")))
        .collect();
    let mut l_table = Table::new("loads", labels);
    let frames = (duration * rate).round() as usize + 1;
    for i in 0..frames {
        let t = i as f64 / rate;
        let (q7, u7, a7) = motion(t);
        let (mut q, mut u, mut a) = (q7.to_vec(), u7.to_vec(), a7.to_vec());
        if coupled {
            q.push(SLOPE * q7[6]);
            u.push(SLOPE * u7[6]);
            a.push(SLOPE * a7[6]);
        }
        update(&m, &mut kin, &q, &u, &a);
        inverse_dynamics(&m, &kin, &mut dynamics, &applied, &mut tau);
        // Ground-frame torque and force at the pelvis origin with J' w = tau_pelvis.
        let pelvis = m.body_index("pelvis").unwrap();
        frame_jacobian(&m, &kin, pelvis, &Vector3::zeros(), &mut jac);
        let mut jt = Matrix6::zeros();
        for k in 0..6 {
            for r in 0..6 {
                jt[(k, r)] = jac[6 * k + r];
            }
        }
        let rhs = Vector6::from_iterator(tau[..6].iter().copied());
        let w = jt.lu().solve(&rhs).unwrap();
        let p = kin.body_pose[pelvis].translation.vector;
        l_table
            .push_row(t, &[w[3], w[4], w[5], p.x, p.y, p.z, w[0], w[1], w[2]])
            .unwrap();
        q_table.push_row(t, &q).unwrap();
    }
    (q_table, l_table)
}

/// The load set of the trial for `model`.
pub fn loads(model: &Model, table: &Table) -> LoadSet {
    let mut f = ExternalForce::new("ground", "pelvis");
    f.force_identifier = "ground_force_v".into();
    f.point_identifier = "ground_force_p".into();
    f.torque_identifier = "ground_torque_".into();
    let loads = ExternalLoads {
        name: "synthetic".into(),
        datafile: "loads.mot".into(),
        forces: vec![f],
        legacy_kinematics_file: None,
        legacy_kinematics_cutoff: None,
        warnings: Vec::new(),
    };
    LoadSet::resolve(model, &loads, table, std::path::Path::new("synthetic.xml")).unwrap()
}

fn actuator(name: &str, kind: ForceKind) -> Force {
    let class = match kind {
        ForceKind::PointActuator(_) => "PointActuator",
        ForceKind::TorqueActuator(_) => "TorqueActuator",
        _ => "CoordinateActuator",
    };
    Force {
        name: name.into(),
        class: class.into(),
        applies_force: true,
        kind,
        extra: Vec::new(),
    }
}

/// `model` with gait2354's RRA actuators (residuals at the pelvis, a
/// coordinate actuator on the lumbar joint).
pub fn with_actuators(mut model: Model) -> Model {
    let pelvis = model.body_index("pelvis").unwrap();
    let inf = f64::INFINITY;
    for (name, dir, f0) in [
        ("FX", Vector3::x(), 4.0),
        ("FY", Vector3::y(), 8.0),
        ("FZ", Vector3::z(), 4.0),
    ] {
        model.forces.push(actuator(
            name,
            ForceKind::PointActuator(PointActuator {
                body: pelvis,
                point: Vector3::new(-0.07, 0.0, 0.0),
                point_is_global: false,
                direction: dir,
                force_is_global: true,
                optimal_force: f0,
                control: [-inf, inf],
            }),
        ));
    }
    for (name, axis) in [
        ("MX", Vector3::x()),
        ("MY", Vector3::y()),
        ("MZ", Vector3::z()),
    ] {
        model.forces.push(actuator(
            name,
            ForceKind::TorqueActuator(TorqueActuator {
                body_a: pelvis,
                body_b: 0,
                axis,
                torque_is_global: true,
                optimal_force: 2.0,
                control: [-inf, inf],
            }),
        ));
    }
    let lumbar = model.coordinate_index("lumbar_extension").unwrap();
    model.forces.push(actuator(
        "lumbar_extension",
        ForceKind::CoordinateActuator {
            coordinate: lumbar,
            optimal_force: 200.0,
            control: [-inf, inf],
        },
    ));
    model
}

/// gait2354's RRA task weights for these coordinates, kp 100, kv 20.
pub fn tasks() -> Vec<Task> {
    let weights = [500.0, 100.0, 1000.0, 20.0, 20.0, 20.0, 50.0];
    COORDS
        .iter()
        .zip(weights)
        .map(|(c, w)| Task {
            name: c.to_string(),
            coordinate: c.to_string(),
            weight: w,
            kp: 100.0,
            kv: 20.0,
            ka: 1.0,
        })
        .collect()
}
