//! Helpers shared by the integration tests: model comparison.

#![allow(dead_code)]

use msk_model::model::{ForceKind, GeometryPath, Model, PathPointKind};

/// Largest differences between two models, by category (m or kg).
#[derive(Debug, Default)]
pub struct Diff {
    pub markers: (f64, String),
    pub mass_centers: (f64, String),
    pub masses: (f64, String),
    pub joint_frames: (f64, String),
    pub path_points: (f64, String),
    pub wraps: (f64, String),
    pub lengths: (f64, String),
    pub compared: [usize; 5],
    pub missing: Vec<String>,
}

fn worst(slot: &mut (f64, String), d: f64, what: impl FnOnce() -> String) {
    if d > slot.0 || d.is_nan() {
        *slot = (d, what());
    }
}

fn paths(model: &Model) -> Vec<(&str, &GeometryPath)> {
    model
        .forces
        .iter()
        .filter_map(|f| match &f.kind {
            ForceKind::Muscle(m) => Some((f.name.as_str(), &m.path)),
            ForceKind::Ligament { path, .. } => Some((f.name.as_str(), path)),
            _ => None,
        })
        .collect()
}

/// Compare `ours` with the reference `std` (markers, mass centres,
/// masses, joint frames, path points, wrap objects, muscle lengths).
pub fn compare(ours: &Model, std: &Model) -> Diff {
    let mut d = Diff::default();
    for m in &std.markers {
        match ours.markers.iter().find(|o| o.name == m.name) {
            Some(o) => {
                d.compared[0] += 1;
                let e = (o.location - m.location).amax();
                worst(&mut d.markers, e, || m.name.clone());
                if ours.bodies[o.body].name != std.bodies[m.body].name {
                    d.missing.push(format!("marker {} on another body", m.name));
                }
            }
            None => d.missing.push(format!("marker {}", m.name)),
        }
    }
    if ours.markers.len() != std.markers.len() {
        d.missing.push(format!(
            "marker count {} vs {}",
            ours.markers.len(),
            std.markers.len()
        ));
    }
    for b in &std.bodies[1..] {
        match ours.bodies.iter().find(|o| o.name == b.name) {
            Some(o) => {
                d.compared[1] += 1;
                worst(
                    &mut d.mass_centers,
                    (o.mass_center - b.mass_center).amax(),
                    || b.name.clone(),
                );
                worst(&mut d.masses, (o.mass - b.mass).abs(), || b.name.clone());
            }
            None => d.missing.push(format!("body {}", b.name)),
        }
    }
    for j in &std.joints {
        match ours.joints.iter().find(|o| o.name == j.name) {
            Some(o) => {
                d.compared[2] += 1;
                for (a, b) in [
                    (&o.parent_frame, &j.parent_frame),
                    (&o.child_frame, &j.child_frame),
                ] {
                    let e = (a.translation - b.translation)
                        .amax()
                        .max((a.orientation - b.orientation).amax());
                    worst(&mut d.joint_frames, e, || j.name.clone());
                }
                // Joint translation functions at the default pose.
                for (k, (ax, bx)) in o.axes.iter().zip(&j.axes).enumerate().skip(3) {
                    let q = |m: &Model, ax: &msk_model::model::TransformAxis| -> f64 {
                        let x = ax
                            .coordinates
                            .first()
                            .map_or(0.0, |&c| m.coordinates[c].default_value);
                        ax.function.value(x)
                    };
                    let e = (q(ours, ax) - q(std, bx)).abs();
                    worst(&mut d.joint_frames, e, || format!("{} axis {k}", j.name));
                }
            }
            None => d.missing.push(format!("joint {}", j.name)),
        }
    }
    let ours_paths = paths(ours);
    for (name, p) in paths(std) {
        let Some((_, o)) = ours_paths.iter().find(|(n, _)| *n == name) else {
            d.missing.push(format!("path {name}"));
            continue;
        };
        if o.points.len() != p.points.len() {
            d.missing.push(format!(
                "path {name}: {} vs {} points",
                o.points.len(),
                p.points.len()
            ));
            continue;
        }
        for (a, b) in o.points.iter().zip(&p.points) {
            d.compared[3] += 1;
            let e = match (&a.kind, &b.kind) {
                (
                    PathPointKind::Moving {
                        x: ax,
                        y: ay,
                        z: az,
                        ..
                    },
                    PathPointKind::Moving {
                        x: bx,
                        y: by,
                        z: bz,
                        ..
                    },
                ) => {
                    // OpenSim's test compares getLocation in the default pose.
                    let at = |m: &Model, f: &Option<(usize, msk_model::function::Function)>| {
                        f.as_ref()
                            .map(|(c, f)| f.value(m.coordinates[*c].default_value))
                    };
                    let mut e = 0.0f64;
                    for (fa, fb) in [(ax, bx), (ay, by), (az, bz)] {
                        if let (Some(va), Some(vb)) = (at(ours, fa), at(std, fb)) {
                            e = e.max((va - vb).abs());
                        }
                    }
                    e
                }
                _ => (a.location - b.location).amax(),
            };
            worst(&mut d.path_points, e, || format!("{name}/{}", b.name));
        }
    }
    for w in &std.wrap_objects {
        if let Some(o) = ours
            .wrap_objects
            .iter()
            .find(|o| o.name == w.name && ours.bodies[o.body].name == std.bodies[w.body].name)
        {
            d.compared[4] += 1;
            let mut e = (o.translation - w.translation).amax();
            use msk_model::model::WrapShape::*;
            e = e.max(match (&o.shape, &w.shape) {
                (
                    Cylinder {
                        radius: r1,
                        length: l1,
                    },
                    Cylinder {
                        radius: r2,
                        length: l2,
                    },
                ) => (r1 - r2).abs().max((l1 - l2).abs()),
                (Sphere { radius: r1 }, Sphere { radius: r2 }) => (r1 - r2).abs(),
                (Ellipsoid { dimensions: a }, Ellipsoid { dimensions: b }) => (a - b).amax(),
                (
                    Torus {
                        inner_radius: a1,
                        outer_radius: b1,
                    },
                    Torus {
                        inner_radius: a2,
                        outer_radius: b2,
                    },
                ) => (a1 - a2).abs().max((b1 - b2).abs()),
                _ => f64::NAN,
            });
            worst(&mut d.wraps, e, || w.name.clone());
        }
    }
    for f in &std.forces {
        let Some(o) = ours.forces.iter().find(|o| o.name == f.name) else {
            continue;
        };
        let e = match (&o.kind, &f.kind) {
            (ForceKind::Muscle(a), ForceKind::Muscle(b)) => (a.optimal_fiber_length
                - b.optimal_fiber_length)
                .abs()
                .max((a.tendon_slack_length - b.tendon_slack_length).abs()),
            (
                ForceKind::Ligament {
                    resting_length: a, ..
                },
                ForceKind::Ligament {
                    resting_length: b, ..
                },
            ) => (a - b).abs(),
            _ => continue,
        };
        worst(&mut d.lengths, e, || f.name.clone());
    }
    d
}

/// The MarkerPlacer's IK objective (Simbody's assembler objective:
/// weighted squared marker errors over twice the weight sum, plus half the
/// weighted squared coordinate errors) at pose `q`.
pub fn ik_objective(
    model: &Model,
    tasks: &msk_ik::Tasks,
    frame: &[nalgebra::Vector3<f64>],
    q: &[f64],
) -> f64 {
    use msk_mechanics::kinematics::{self, Data};
    let mut d = Data::new(model);
    kinematics::update_positions(model, &mut d, q);
    let (mut w, mut s) = (0.0, 0.0);
    for t in &tasks.markers {
        let o = frame[t.column];
        if !o.iter().all(|v| v.is_finite()) {
            continue;
        }
        let m = &model.markers[t.marker];
        let p = d.body_pose[m.body] * nalgebra::Point3::from(m.location);
        s += t.weight * (p.coords - o).norm_squared();
        w += t.weight;
    }
    let mut c = 0.0;
    for t in &tasks.coordinates {
        if let msk_ik::tasks::Target::Constant(r) = t.target {
            c += t.weight * (q[t.coordinate] - r).powi(2);
        }
    }
    s / (2.0 * w) + c / 2.0
}
