//! Acceptance 4: moment arms against central differences of the path
//! length, r = -dL/dq, for every muscle and coordinate of arm26, gait2354,
//! the cyclist model (2 couplers) and lfb_pose2sim (20 couplers) along a
//! smooth synthetic motion. A coordinate driven by a coupler is perturbed
//! through its root coordinate (the couplers move the whole group, as the
//! constraint does); its moment arm then equals the root's divided by
//! dq_k/dq_root. Differences whose perturbation changes the path's point
//! sequence (a conditional point or a wrap switching) are not comparable
//! and are counted, not compared; so are differences where steps h and
//! 2h disagree by more than 1e-8 (the length is not smooth there).
//!
//! Two methods are checked.
//!
//! `*_exact_moment_arms_*`: the exact method (`moment_arms_exact`, dual
//! numbers through OpenSim's wrap algorithms) on OpenSim's own lengths,
//! every muscle and coordinate, wrapped paths included, to 1e-7 (measured:
//! arm26 1.0e-10, gait2354 1.1e-10, cyclist 5.9e-10, lfb_pose2sim 2.8e-9 m;
//! none skipped for a point-sequence change). Where steps h and 2h
//! disagree (44 lfb latissimus cases over the Chest ellipsoids) the length
//! is smooth but has a large third derivative (1e5 m/rad^3: the central
//! differences' O(h^2) error is 2e-8 at h = 1e-6); those are compared with
//! Richardson's extrapolation (4 fd(h) - fd(2h))/3 instead, and what still
//! disagrees is counted as not smooth. They also print how far OpenSim's unit-tension moment arm is
//! from -dL/dq: equal to rounding (< 1e-15 m) on unwrapped paths, and on
//! wrapped ones up to 3.7e-4 m (arm26 TRIlong), 2.5e-2 m (cyclist TR3_l)
//! and 5.1e-2 m (lfb LD_L1_r over the Chest ellipsoid).
//!
//! The older `*_moment_arms_*` tests check the unit-tension method, which
//! is -dL/dq only where the length is stationary in the tangent points.
//! Wrapped paths are held to OpenSim's own testMomentArms tolerance (1e-3)
//! there: OpenSim's wrap lengths are not exactly stationary in the
//! tangent points (the cylinder places its tangent points in the plane
//! normal to the axis and joins them by a helix, so the path is not a
//! geodesic), so the unit-tension moment arm that OpenSim defines differs
//! from -dL/dq. On arm26's TRIlong over the 3 mm TRIlongglen
//! cylinder the difference is 1.2 %, with central differences converged
//! to 1e-9 for steps 1e-3..1e-7 (the length is smooth). lfb_pose2sim's
//! wrapped paths are printed only (see the note at its test).
//! OpenSim (4.4 and later) does not refine the tangent points of a
//! cylinder that is a path's only wrap, and with several wraps measures
//! straight segments to stale tangent points; its unit-tension moment arms
//! then differ from -dL/dq (cyclist TR3_l about L3_L4_FE: 2.5e-2 m;
//! gasmed_r about knee_angle_r: 3.4e-3 m). Those tests therefore evaluate
//! consistent tangent paths (`ApplyOptions::consistent_tangents`).

mod path_support;

use msk_mechanics::kinematics::{update_positions, Data};
use msk_mechanics::motion::{Motion, MotionOptions};
use msk_model::coupling::Coupling;
use msk_model::model::WrapShape;
use msk_model::osim;
use msk_model::Model;
use msk_muscle::path::{evaluate_path, moment_arms, moment_arms_exact, PathSet, PathWorkspace};
use msk_muscle::wrap::PathElement;
use msk_test_support::reference::reference_file;

const H: f64 = 1e-6;
const TOL: f64 = 1e-7;
/// OpenSim's testMomentArms tolerance, for paths that wrap.
const WRAPPED_TOL: f64 = 1e-3;

fn lengths(
    model: &Model,
    data: &mut Data,
    paths: &PathSet,
    ws: &mut PathWorkspace,
    q: &[f64],
    out: &mut Vec<(f64, Vec<PathElement>)>,
) {
    update_positions(model, data, q);
    out.clear();
    for p in &paths.paths {
        let l = evaluate_path(model, data, p, ws).length;
        out.push((l, ws.wrap_workspace().elements.clone()));
    }
}

fn check(test: &str, relative: &str, frames: usize, wrapped_tol: Option<f64>) {
    check_edited(test, relative, frames, wrapped_tol, |_| {});
}

fn check_edited(
    test: &str,
    relative: &str,
    frames: usize,
    wrapped_tol: Option<f64>,
    edit: fn(&mut Model),
) {
    let Some(path) = reference_file(test, relative) else {
        return;
    };
    let mut model = osim::read(&path).expect("model").model;
    edit(&mut model);
    let paths = PathSet::new(&model).expect("paths");
    // The quintic speed splines need more rows than are checked.
    let table = path_support::synthetic_table(&model, 10, 1.0);
    let motion = Motion::from_table(&model, &table, &MotionOptions::default()).expect("motion");
    let mut coupling = Coupling::new(&model).expect("coupling");
    let n = model.coordinates.len();
    let mut data = Data::new(&model);
    let mut ws = PathWorkspace::new(&model);
    // OpenSim's tangent points make the length non-stationary in them (see
    // the module doc); use consistent ones so that the unit-tension moment
    // arm can be checked against -dL/dq.
    ws.wrap_options.consistent_tangents = true;
    let nm = paths.paths.len();
    let mut analytic = vec![0.0; nm * n];
    let mut wrapped = vec![false; nm];
    let (mut worst_wrapped, mut compared_wrapped) = (0.0f64, 0usize);
    let mut worst_wrapped_at = String::new();
    let mut row = vec![0.0; n];
    let (mut plus, mut minus) = (Vec::new(), Vec::new());
    let (mut plus2, mut minus2) = (Vec::new(), Vec::new());
    let mut rough = 0usize;
    let (mut worst, mut compared, mut skipped, mut coupled) = (0.0f64, 0usize, 0usize, 0usize);
    let mut worst_at = String::new();
    for i in (0..motion.len()).step_by(motion.len() / frames) {
        let q = motion.q(i).to_vec();
        update_positions(&model, &mut data, &q);
        coupling.update(&q);
        for (m, p) in paths.paths.iter().enumerate() {
            evaluate_path(&model, &data, p, &mut ws);
            wrapped[m] = ws
                .wrap_workspace()
                .elements
                .iter()
                .any(|e| matches!(e, PathElement::WrapStart(_)));
            moment_arms(&model, &data, p, &coupling, &mut ws, &mut row);
            analytic[m * n..(m + 1) * n].copy_from_slice(&row);
        }
        for k in 0..n {
            // Perturb k's root and move the group through the couplers.
            let group: Vec<(usize, f64)> = coupling.coupled(k).collect();
            let (root, root_per_k) = group[0];
            let mut at = |step: f64, out: &mut Vec<(f64, Vec<PathElement>)>| {
                let mut qs = q.clone();
                qs[root] += step;
                coupling.apply_positions(&mut qs);
                lengths(&model, &mut data, &paths, &mut ws, &qs, out);
            };
            at(H, &mut plus);
            at(-H, &mut minus);
            at(2.0 * H, &mut plus2);
            at(-2.0 * H, &mut minus2);
            if group.len() > 1 {
                coupled += 1;
            }
            for m in 0..nm {
                if plus[m].1 != minus[m].1 {
                    skipped += 1;
                    continue;
                }
                // dL/dq_k = dL/dq_root * dq_root/dq_k.
                let fd = -(plus[m].0 - minus[m].0) / (2.0 * H) * root_per_k;
                let fd2 = -(plus2[m].0 - minus2[m].0) / (4.0 * H) * root_per_k;
                // Steps h and 2h disagree: the length is not smooth here
                // (a wrap iteration count or an inside/outside switch).
                if (fd - fd2).abs() > 1e-8 {
                    rough += 1;
                    continue;
                }
                let d = (analytic[m * n + k] - fd).abs();
                let (worst, worst_at, compared) = if wrapped[m] {
                    (
                        &mut worst_wrapped,
                        &mut worst_wrapped_at,
                        &mut compared_wrapped,
                    )
                } else {
                    (&mut worst, &mut worst_at, &mut compared)
                };
                *compared += 1;
                if d > *worst {
                    *worst = d;
                    *worst_at = format!(
                        "{} about {} at frame {i}: analytic {:.9} fd {:.9}",
                        paths.paths[m].name,
                        model.coordinates[k].name,
                        analytic[m * n + k],
                        fd
                    );
                }
            }
        }
    }
    eprintln!(
        "{}: {nm} muscles x {n} coordinates x {frames} frames: {compared} compared ({coupled} coordinate-frames in coupler groups), {skipped} skipped (point sequence changed), {rough} skipped (length not smooth at 1e-6), unwrapped worst |r - r_fd| = {worst:.3e} m ({worst_at}); {compared_wrapped} wrapped, worst {worst_wrapped:.3e} m ({worst_wrapped_at})",
        model.name
    );
    assert!(compared + compared_wrapped > 0);
    assert!(worst < TOL, "worst {worst:e}: {worst_at}");
    let Some(wrapped_tol) = wrapped_tol else {
        return;
    };
    assert!(
        worst_wrapped < wrapped_tol,
        "worst wrapped {worst_wrapped:e}: {worst_wrapped_at}"
    );
}

#[test]
fn arm26_moment_arms_match_finite_differences() {
    check(
        "arm26_moment_arms_match_finite_differences",
        "opensim-core/staticopt_arm26/arm26.osim",
        5,
        Some(WRAPPED_TOL),
    );
}

#[test]
fn gait2354_moment_arms_match_finite_differences() {
    check(
        "gait2354_moment_arms_match_finite_differences",
        "opensim-models/gait2354/gait2354_simbody.osim",
        4,
        Some(WRAPPED_TOL),
    );
}

#[test]
fn cyclist_moment_arms_match_finite_differences() {
    check(
        "cyclist_moment_arms_match_finite_differences",
        "spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim",
        2,
        Some(WRAPPED_TOL),
    );
}

#[test]
fn lfb_pose2sim_moment_arms_match_finite_differences() {
    check(
        "lfb_pose2sim_moment_arms_match_finite_differences",
        "spine-models/lfb_pose2sim/Model_Pose2Sim_muscles_flex.osim",
        2,
        // Wrapped lfb paths (latissimus over the Chest ellipsoids) differ
        // from central differences by up to 5e-2 m on smooth lengths: the
        // ellipsoid's planar wrap is not stationary in the plane's
        // orientation, so OpenSim's unit-tension moment arm is not -dL/dq
        // there (wrap_ellipsoid.rs, planar_wrap_is_stationary_only_on_a_sphere).
        // Printed, not asserted.
        None,
    );
}

/// lfb_pose2sim with its Chest ellipsoids made spheres (0.13 m): the planar
/// wrap is then a geodesic and the wrapped moment arms meet OpenSim's
/// testMomentArms tolerance, so the model's 5e-2 m above comes from the
/// ellipsoid's plane, not from the moment-arm or coupler code.
#[test]
fn lfb_pose2sim_spherical_chest_moment_arms_match_finite_differences() {
    check_edited(
        "lfb_pose2sim_spherical_chest_moment_arms_match_finite_differences",
        "spine-models/lfb_pose2sim/Model_Pose2Sim_muscles_flex.osim",
        2,
        Some(WRAPPED_TOL),
        |model| {
            for w in &mut model.wrap_objects {
                if w.name.starts_with("Chest") {
                    w.shape = WrapShape::Ellipsoid {
                        dimensions: nalgebra::Vector3::repeat(0.13),
                    };
                }
            }
        },
    );
}

/// What [`check_exact`] measured on one model.
struct ExactFigures {
    /// Worst |r_exact - r_fd| over every compared muscle-coordinate-frame.
    worst: f64,
    worst_at: String,
    /// Worst |r_exact - r_fd| among wrapped paths.
    worst_wrapped: f64,
    /// Worst |r_unit_tension - r_exact| on unwrapped and wrapped paths.
    ut_unwrapped: f64,
    ut_wrapped: f64,
}

/// Acceptance 4 with OpenSim's own lengths (no `consistent_tangents`): the
/// exact method (`moment_arms_exact`, dual numbers through the wrap code)
/// against central differences of the very same length function, for every
/// muscle and coordinate, wrapped paths included, with the skip rules of
/// [`check_edited`]. Also measures how far OpenSim's unit-tension moment arm
/// is from -dL/dq.
fn check_exact(test: &str, relative: &str, frames: usize) -> Option<ExactFigures> {
    let path = reference_file(test, relative)?;
    let model = osim::read(&path).expect("model").model;
    let paths = PathSet::new(&model).expect("paths");
    let table = path_support::synthetic_table(&model, 10, 1.0);
    let motion = Motion::from_table(&model, &table, &MotionOptions::default()).expect("motion");
    let mut coupling = Coupling::new(&model).expect("coupling");
    let n = model.coordinates.len();
    let mut data = Data::new(&model);
    let mut ws = PathWorkspace::new(&model);
    let nm = paths.paths.len();
    let mut exact = vec![0.0; nm * n];
    let mut wrapped = vec![false; nm];
    let (mut row, mut ut_row) = (vec![0.0; n], vec![0.0; n]);
    let (mut plus, mut minus) = (Vec::new(), Vec::new());
    let (mut plus2, mut minus2) = (Vec::new(), Vec::new());
    let mut f = ExactFigures {
        worst: 0.0,
        worst_at: String::new(),
        worst_wrapped: 0.0,
        ut_unwrapped: 0.0,
        ut_wrapped: 0.0,
    };
    let mut ut_wrapped_at = String::new();
    let (mut compared, mut compared_wrapped, mut skipped, mut rough) = (0usize, 0usize, 0, 0);
    let (mut extrapolated, mut worst_extrapolated) = (0usize, 0.0f64);
    for i in (0..motion.len()).step_by(motion.len() / frames) {
        let q = motion.q(i).to_vec();
        update_positions(&model, &mut data, &q);
        coupling.update(&q);
        for (m, p) in paths.paths.iter().enumerate() {
            evaluate_path(&model, &data, p, &mut ws);
            wrapped[m] = ws
                .wrap_workspace()
                .elements
                .iter()
                .any(|e| matches!(e, PathElement::WrapStart(_)));
            moment_arms(&model, &data, p, &coupling, &mut ws, &mut ut_row);
            moment_arms_exact(&model, &data, p, &coupling, &mut ws, &mut row);
            exact[m * n..(m + 1) * n].copy_from_slice(&row);
            for k in 0..n {
                let d = (ut_row[k] - row[k]).abs();
                if wrapped[m] {
                    if d > f.ut_wrapped {
                        f.ut_wrapped = d;
                        ut_wrapped_at = format!(
                            "{} about {} at frame {i}: unit tension {:.6} exact {:.6}",
                            p.name, model.coordinates[k].name, ut_row[k], row[k]
                        );
                    }
                } else {
                    f.ut_unwrapped = f.ut_unwrapped.max(d);
                }
            }
        }
        for k in 0..n {
            let group: Vec<(usize, f64)> = coupling.coupled(k).collect();
            let (root, root_per_k) = group[0];
            let mut at = |step: f64, out: &mut Vec<(f64, Vec<PathElement>)>| {
                let mut qs = q.clone();
                qs[root] += step;
                coupling.apply_positions(&mut qs);
                lengths(&model, &mut data, &paths, &mut ws, &qs, out);
            };
            at(H, &mut plus);
            at(-H, &mut minus);
            at(2.0 * H, &mut plus2);
            at(-2.0 * H, &mut minus2);
            for m in 0..nm {
                if plus[m].1 != minus[m].1 {
                    skipped += 1;
                    continue;
                }
                let fd = -(plus[m].0 - minus[m].0) / (2.0 * H) * root_per_k;
                let fd2 = -(plus2[m].0 - minus2[m].0) / (4.0 * H) * root_per_k;
                if (fd - fd2).abs() > 1e-8 {
                    // Either not smooth, or smooth with a large third
                    // derivative (steep ellipsoid wraps): then Richardson's
                    // extrapolation removes the O(h^2) error.
                    let richardson = (4.0 * fd - fd2) / 3.0;
                    let d = (exact[m * n + k] - richardson).abs();
                    if d < TOL {
                        extrapolated += 1;
                        worst_extrapolated = worst_extrapolated.max(d);
                    } else {
                        rough += 1;
                        if rough <= 3 {
                            eprintln!(
                                "  not smooth: {} about {} at frame {i}: fd(h) {fd:.9} fd(2h) {fd2:.9} exact {:.9}",
                                paths.paths[m].name, model.coordinates[k].name, exact[m * n + k]
                            );
                        }
                    }
                    continue;
                }
                let d = (exact[m * n + k] - fd).abs();
                if wrapped[m] {
                    compared_wrapped += 1;
                    f.worst_wrapped = f.worst_wrapped.max(d);
                } else {
                    compared += 1;
                }
                if d > f.worst {
                    f.worst = d;
                    f.worst_at = format!(
                        "{} about {} at frame {i}: exact {:.9} fd {:.9}",
                        paths.paths[m].name,
                        model.coordinates[k].name,
                        exact[m * n + k],
                        fd
                    );
                }
            }
        }
        // `lengths` left the workspace at a perturbed state; nothing below
        // reads it before the next frame re-evaluates.
    }
    eprintln!(
        "{} (OpenSim lengths, exact method): {nm} muscles x {n} coordinates x {frames} frames: {compared} unwrapped + {compared_wrapped} wrapped compared, {skipped} skipped (point sequence changed), {extrapolated} with steps h and 2h apart compared to Richardson's extrapolation (worst {worst_extrapolated:.2e} m), {rough} skipped (length not smooth at 1e-6); worst |r_exact - r_fd| = {:.3e} m ({}), wrapped {:.3e} m; |r_unit_tension - r_exact|: unwrapped {:.3e} m, wrapped {:.3e} m ({ut_wrapped_at})",
        model.name, f.worst, f.worst_at, f.worst_wrapped, f.ut_unwrapped, f.ut_wrapped
    );
    assert!(compared + compared_wrapped > 0);
    Some(f)
}

fn assert_exact(f: Option<ExactFigures>) {
    let Some(f) = f else {
        return;
    };
    assert!(f.worst < TOL, "worst {:e}: {}", f.worst, f.worst_at);
    // Unwrapped, the unit tension is -dL/dq too: the two methods meet to
    // rounding, which checks the seeding (Jacobians, MovingPathPoints,
    // couplers) against J^T F.
    assert!(
        f.ut_unwrapped < 1e-10,
        "unit tension vs exact {:e}",
        f.ut_unwrapped
    );
}

#[test]
fn arm26_exact_moment_arms_match_finite_differences() {
    assert_exact(check_exact(
        "arm26_exact_moment_arms_match_finite_differences",
        "opensim-core/staticopt_arm26/arm26.osim",
        5,
    ));
}

#[test]
fn gait2354_exact_moment_arms_match_finite_differences() {
    assert_exact(check_exact(
        "gait2354_exact_moment_arms_match_finite_differences",
        "opensim-models/gait2354/gait2354_simbody.osim",
        4,
    ));
}

#[test]
fn cyclist_exact_moment_arms_match_finite_differences() {
    assert_exact(check_exact(
        "cyclist_exact_moment_arms_match_finite_differences",
        "spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim",
        2,
    ));
}

/// lfb_pose2sim (20 couplers, latissimus over the Chest ellipsoids): the
/// exact method meets central differences on the ellipsoid wraps that the
/// unit tension misses by centimetres (see the note at
/// `lfb_pose2sim_moment_arms_match_finite_differences`).
#[test]
fn lfb_pose2sim_exact_moment_arms_match_finite_differences() {
    assert_exact(check_exact(
        "lfb_pose2sim_exact_moment_arms_match_finite_differences",
        "spine-models/lfb_pose2sim/Model_Pose2Sim_muscles_flex.osim",
        2,
    ));
}
