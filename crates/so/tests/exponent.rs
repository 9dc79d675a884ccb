//! Exponents other than 2 are exact convex solves (power cones, or an LP at
//! p = 1), and they spread load as the closed form says: with two actuators
//! of optimal forces F1, F2 on one coordinate, p a_i^(p-1) = lambda F_i, so
//! a_i = tau F_i^(1/(p-1)) / sum_j F_j^(p/(p-1)).

use msk_so::{FrameOutcome, FrameSolver, FrameStatus, SoSystemBuilder, SolverChoice};

fn two_actuators(p: f64, choice: SolverChoice) -> [f64; 2] {
    let mut sb = SoSystemBuilder::new(&["elbow"], p);
    sb.add_actuator("strong", [0.0, 1.0], 1.0, &[0]).unwrap();
    sb.add_actuator("weak", [0.0, 1.0], 1.0, &[0]).unwrap();
    let sys = sb.build().unwrap();
    let mut f = sys.problem().frame();
    sys.set_actuator(&mut f, 0, &[0.04], 25000.0);
    sys.set_actuator(&mut f, 1, &[0.04], 6250.0);
    sys.set_generalized_forces(&mut f, &[300.0]);
    let mut fs = FrameSolver::new(sys.problem(), choice, 1e6).unwrap();
    let mut out = FrameOutcome::new(sys.problem());
    fs.solve(&f, &mut out).unwrap();
    assert_eq!(out.status, FrameStatus::Solved, "p = {p}");
    assert!(out.residual < 1e-8, "p = {p}: residual {}", out.residual);
    [out.solution.x[0], out.solution.x[1]]
}

fn closed_form(p: f64) -> [f64; 2] {
    let f = [1000.0f64, 250.0];
    let e = 1.0 / (p - 1.0);
    let den: f64 = f.iter().map(|fi| fi.powf(p * e)).sum();
    [300.0 * f[0].powf(e) / den, 300.0 * f[1].powf(e) / den]
}

#[test]
fn p3_spreads_load_by_the_square_root_of_strength() {
    let a2 = two_actuators(2.0, SolverChoice::Clarabel);
    let a3 = two_actuators(3.0, SolverChoice::Clarabel);
    // Interior-point solutions of a flat objective are accurate to about
    // the square root of the gap tolerance: 1e-9 for the QP, 1e-6 for the
    // power cones (the equality rows hold to 1e-8 either way).
    for (p, a, tol) in [(2.0, a2, 1e-9), (3.0, a3, 1e-6)] {
        let want = closed_form(p);
        for k in 0..2 {
            assert!((a[k] - want[k]).abs() < tol, "p = {p}: {a:?} vs {want:?}");
        }
    }
    // p = 2 shares in proportion to strength (4:1), p = 3 to its square
    // root (2:1): the weak actuator works twice as hard under p = 3.
    assert!((a2[0] / a2[1] - 4.0).abs() < 1e-6);
    assert!((a3[0] / a3[1] - 2.0).abs() < 1e-4);
    assert!(a3[1] > 1.8 * a2[1]);
    let s = two_actuators(2.0, SolverChoice::Structured);
    assert!((s[0] - a2[0]).abs() < 1e-9 && (s[1] - a2[1]).abs() < 1e-9);
}

#[test]
fn non_integer_exponent_matches_closed_form() {
    let a = two_actuators(1.5, SolverChoice::Auto);
    let want = closed_form(1.5);
    for k in 0..2 {
        assert!((a[k] - want[k]).abs() < 1e-7, "{a:?} vs {want:?}");
    }
}

#[test]
fn p1_puts_all_load_on_the_strongest_actuator() {
    let a = two_actuators(1.0, SolverChoice::Auto);
    assert!((a[0] - 0.3).abs() < 1e-8 && a[1].abs() < 1e-8, "{a:?}");
}

#[test]
fn structured_solver_refuses_other_exponents() {
    let mut sb = SoSystemBuilder::new(&["q"], 3.0);
    sb.add_actuator("m", [0.0, 1.0], 1.0, &[0]).unwrap();
    let sys = sb.build().unwrap();
    assert!(FrameSolver::new(sys.problem(), SolverChoice::Structured, 1e6).is_err());
}
