//! Convergence on closed loops, checked from outside the solver.
//!
//! Two box-lift models (trunk on a free pelvis, two arms, a box cut into
//! halves welded to the hands, a WeldConstraint between the halves):
//!
//! - the 7-degree-of-freedom arms of `support::lift`: the weld's Jacobian
//!   has full rank, and the noisy solution must satisfy the first-order
//!   optimality condition on the loop directly: the marker-cost gradient
//!   projected onto the null space of the constraint Jacobian (both
//!   computed here from the kinematics) below 1e-8 of the gradient;
//! - 5-degree-of-freedom arms (spherical shoulder, elbow and wrist hinges
//!   about parallel axes, as the EHF&M lifting model) moving mirror-
//!   symmetrically: each arm misses the same relative twist, so the weld
//!   has rank 5 at every pose (checked), a degenerate constraint. Every
//!   frame must converge in a few iterations and recover the pose to 1e-8
//!   without noise; with noise, no feasible neighbour may be cheaper.
//!   Main's solver (Gauss-Newton in the first-order null space, then
//!   projection) recovers the noise-free pose (1.4e-10) but with noise
//!   stalls on the first frame (IterationLimit).

mod support;

use msk_fixtures::closed_loop::{lift_model_with, lift_pose_with, Arms};
use msk_formats::trc::{LengthUnit, MarkerTable};
use msk_ik::{run, FrameStatus, RunOptions, Tasks};
use msk_mechanics::kinematics::{self, body_frame_transform, Data};
use msk_model::model::{Constraint, Model};
use nalgebra::{DMatrix, DVector, Vector3};

/// The weld's frames (body, frame in body) of the model's first constraint.
fn weld_frames(model: &Model) -> [(usize, nalgebra::IsometryMatrix3<f64>); 2] {
    let Constraint::Weld { frame1, frame2, .. } = &model.constraints[0] else {
        panic!("the first constraint is the weld");
    };
    [
        (frame1.body, body_frame_transform(frame1)),
        (frame2.body, body_frame_transform(frame2)),
    ]
}

/// Weld residual (sin(angle) axis, then position difference, in ground)
/// and its Jacobian (frame Jacobian difference), 6 x n.
fn weld(model: &Model, data: &mut Data, q: &[f64]) -> (DVector<f64>, DMatrix<f64>) {
    kinematics::update_positions(model, data, q);
    let n = q.len();
    let [(b1, x1), (b2, x2)] = weld_frames(model);
    let (g1, g2) = (data.body_pose[b1] * x1, data.body_pose[b2] * x2);
    let r = (g2.rotation * g1.rotation.inverse()).into_inner();
    let mut c = DVector::zeros(6);
    c[0] = 0.5 * (r[(2, 1)] - r[(1, 2)]);
    c[1] = 0.5 * (r[(0, 2)] - r[(2, 0)]);
    c[2] = 0.5 * (r[(1, 0)] - r[(0, 1)]);
    let dp = g2.translation.vector - g1.translation.vector;
    c.rows_mut(3, 3).copy_from(&dp);
    let (mut j1, mut j2) = (vec![0.0; 6 * n], vec![0.0; 6 * n]);
    kinematics::frame_jacobian(model, data, b1, &x1.translation.vector, &mut j1);
    kinematics::frame_jacobian(model, data, b2, &x2.translation.vector, &mut j2);
    let jac = DMatrix::from_fn(6, n, |row, k| j2[6 * k + row] - j1[6 * k + row]);
    (c, jac)
}

/// Marker cost `sum |p - o|^2 / (2 N)` (the solver's, all weights 1) and
/// its gradient.
fn marker_cost(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    observed: &[[f64; 3]],
) -> (f64, DVector<f64>) {
    kinematics::update_positions(model, data, q);
    let n = q.len();
    let w = 1.0 / observed.len() as f64;
    let (mut cost, mut grad) = (0.0, DVector::zeros(n));
    let mut jac = vec![0.0; 3 * n];
    for (m, o) in model.markers.iter().zip(observed) {
        let e = kinematics::station_position(model, data, m.body, &m.location) - Vector3::from(*o);
        cost += 0.5 * w * e.norm_squared();
        kinematics::station_jacobian(model, data, m.body, &m.location, &mut jac);
        for k in 0..n {
            grad[k] += w * (0..3).map(|r| jac[3 * k + r] * e[r]).sum::<f64>();
        }
    }
    (cost, grad)
}

/// Singular values of the weld Jacobian, largest first.
fn weld_singular_values(model: &Model, q: &[f64]) -> Vec<f64> {
    let (_, jac) = weld(model, &mut Data::new(model), q);
    let mut s: Vec<f64> = jac
        .svd(false, false)
        .singular_values
        .iter()
        .copied()
        .collect();
    s.sort_by(|a, b| b.total_cmp(a));
    s
}

/// Newton projection onto the weld with a pseudo-inverse (this test's
/// own, independent of the solver's), run until the error stops falling:
/// on the degenerate weld it converges linearly but reaches ~1e-16, so a
/// projected neighbour is feasible far inside the solver's tolerance.
fn project(model: &Model, data: &mut Data, q: &mut [f64]) -> f64 {
    let mut err = f64::INFINITY;
    for _ in 0..500 {
        let (c, jac) = weld(model, data, q);
        let e = c.amax();
        if e < 1e-16 || e > 0.99 * err {
            return e.min(err);
        }
        err = e;
        let dq = jac.pseudo_inverse(1e-14).expect("pseudo-inverse") * c;
        for (v, d) in q.iter_mut().zip(dq.iter()) {
            *v -= d;
        }
    }
    err
}

fn markers(model: &Model, truth: &[Vec<f64>], sigma: f64) -> MarkerTable {
    let times: Vec<f64> = (0..truth.len()).map(|i| i as f64 * 0.05).collect();
    let mut noise = support::Noise::new(5);
    support::synthesize(model, &times, truth, sigma, &mut noise, LengthUnit::Meters)
}

fn solve(model: &Model, table: &MarkerTable) -> msk_ik::IkRun {
    solve_to(model, table, msk_ik::Settings::default().accuracy)
}

fn solve_to(model: &Model, table: &MarkerTable, accuracy: f64) -> msk_ik::IkRun {
    let tasks = Tasks::resolve(model, &table.marker_names, &[], None, "loop", "-").expect("tasks");
    let mut options = RunOptions::default();
    options.settings.accuracy = accuracy;
    run(model, table, tasks, &options, "loop").expect("IK runs")
}

/// The model with its default pose at `q` (the tool's first frame starts
/// there), slightly off so that the first frame is a real solve.
fn start_near(mut model: Model, q: &[f64]) -> Model {
    for (c, &v) in model.coordinates.iter_mut().zip(q) {
        c.default_value = v + 0.02;
    }
    model
}

/// The closed box lift with `arms` (the fixtures' builder) and body
/// markers, started near the first of its 11 true poses at `t = i dt`.
fn lift(arms: Arms, dt: f64) -> (Model, Vec<Vec<f64>>) {
    let mut model = lift_model_with(true, arms);
    support::add_body_markers(&mut model, 0.1);
    let truth: Vec<Vec<f64>> = (0..11)
        .map(|i| lift_pose_with(&model, i as f64 * dt, arms))
        .collect();
    (start_near(model, &truth[0]), truth)
}

/// The iterations of every frame, each of which must have converged.
fn converged_iterations(result: &msk_ik::IkRun) -> Vec<usize> {
    let iterations = result.reports.iter().enumerate().map(|(f, report)| {
        assert_eq!(report.status, FrameStatus::Converged, "frame {f}");
        report.iterations
    });
    iterations.collect()
}

/// Largest coordinate difference of the solved frames from `truth`.
fn worst_coordinate_error(result: &msk_ik::IkRun, truth: &[Vec<f64>]) -> f64 {
    let n = truth[0].len();
    let mut worst = 0.0f64;
    for (f, q_true) in truth.iter().enumerate() {
        for (a, b) in result.q[f * n..(f + 1) * n].iter().zip(q_true) {
            worst = worst.max((a - b).abs());
        }
    }
    worst
}

/// Warm-started frames (all but the first) take a handful of iterations.
fn assert_warm_frames_are_quick(iterations: &[usize]) {
    assert!(iterations[1..].iter().all(|&i| i <= 10), "{iterations:?}");
}

#[test]
fn degenerate_symmetric_weld_converges_and_recovers_the_pose() {
    let (model, truth) = lift(Arms::Five, 0.1);
    let mut data = Data::new(&model);
    for q in &truth {
        let s = weld_singular_values(&model, q);
        assert!(weld(&model, &mut data, q).0.amax() < 1e-12);
        assert!(s[5] < 1e-9 * s[0], "the weld is degenerate here: {s:?}");
    }
    let result = solve(&model, &markers(&model, &truth, 0.0));
    let iterations = converged_iterations(&result);
    let worst = worst_coordinate_error(&result, &truth);
    eprintln!(
        "degenerate weld, no noise: worst coordinate error {worst:.2e}, iterations {iterations:?}"
    );
    assert!(worst < 1e-8, "{worst}");
    assert_warm_frames_are_quick(&iterations);
}

#[test]
fn degenerate_symmetric_weld_with_noise_reaches_a_local_minimum() {
    let (model, truth) = lift(Arms::Five, 0.1);
    let table = markers(&model, &truth, 0.001);
    let result = solve(&model, &table);
    let iterations = converged_iterations(&result);
    let n = model.coordinates.len();
    let nm = model.markers.len();
    let mut data = Data::new(&model);
    let mut worst_gain = f64::NEG_INFINITY;
    for f in 0..truth.len() {
        let q = result.q[f * n..(f + 1) * n].to_vec();
        assert!(weld(&model, &mut data, &q).0.amax() < 1e-9);
        let observed = &table.positions[f * nm..(f + 1) * nm];
        let (cost, _) = marker_cost(&model, &mut data, &q, observed);
        // No feasible neighbour (each coordinate moved by 1e-4 either way,
        // then projected by this test's Newton) is cheaper by more than
        // 1e-4 of the cost. Plain Newton on the degenerate direction
        // stalls at 1e-11..1e-10 of residual, inside the band
        // `sqrt(residual / curvature)` ~ 1e-5 rad wide, which alone is
        // worth up to ~5e-5 of the cost (measured 4.5e-5); a point that
        // is not stationary on the loop (|projected gradient| ~ |g| ~
        // 4e-5) loses ~|g| 1e-4 ~ 3e-3 of the cost.
        for k in 0..n {
            for h in [1e-4, -1e-4] {
                let mut p = q.clone();
                p[k] += h;
                let e = project(&model, &mut data, &mut p);
                assert!(e < 1e-10, "{e} k {k}");
                let (c, _) = marker_cost(&model, &mut data, &p, observed);
                worst_gain = worst_gain.max((cost - c) / cost);
            }
        }
    }
    eprintln!(
        "degenerate weld, 1 mm noise: iterations {iterations:?}, largest relative gain of a feasible neighbour {worst_gain:.2e}"
    );
    assert!(worst_gain < 1e-4, "{worst_gain}");
    assert_warm_frames_are_quick(&iterations);
}

#[test]
fn regular_weld_solution_is_stationary_on_the_loop() {
    let (model, truth) = lift(Arms::Seven, 0.05);
    for q in &truth {
        let s = weld_singular_values(&model, q);
        assert!(s[5] > 1e-3 * s[0], "the weld is regular here: {s:?}");
    }
    let n = model.coordinates.len();
    let nm = model.markers.len();
    let mut data = Data::new(&model);
    // No noise: the pose comes back.
    let result = solve(&model, &markers(&model, &truth, 0.0));
    converged_iterations(&result);
    let worst = worst_coordinate_error(&result, &truth);
    // Noise: first-order optimality on the loop.
    let table = markers(&model, &truth, 0.001);
    // The step test stops at accuracy / 100 per unknown: at the default
    // 1e-5 the projected gradient is left at up to 2.7e-8 of the gradient
    // (the remaining step is below 1e-7 rad); at 1e-9 it is 3.0e-9 here
    // (2.8e-9 to 7.0e-9 with other roundings of the curvature, see
    // `msk_ik::solver`; main's solver: 7.1e-8, its Gauss-Newton tail is
    // linear).
    let noisy = solve_to(&model, &table, 1e-9);
    let iterations = converged_iterations(&noisy);
    let mut worst_projected = 0.0f64;
    for f in 0..truth.len() {
        let q = &noisy.q[f * n..(f + 1) * n];
        let observed = &table.positions[f * nm..(f + 1) * nm];
        let (_, g) = marker_cost(&model, &mut data, q, observed);
        let (c, jac) = weld(&model, &mut data, q);
        assert!(c.amax() < 1e-9);
        let projector =
            DMatrix::identity(n, n) - jac.clone().pseudo_inverse(1e-12).expect("pinv") * &jac;
        let pg = (&projector * &g).norm() / g.norm();
        worst_projected = worst_projected.max(pg);
    }
    eprintln!(
        "regular weld: no-noise worst coordinate error {worst:.2e}; 1 mm noise: worst projected gradient {worst_projected:.2e} of the gradient, iterations {iterations:?}"
    );
    assert!(worst < 1e-8, "{worst}");
    assert!(worst_projected < 1e-8, "{worst_projected}");
}
