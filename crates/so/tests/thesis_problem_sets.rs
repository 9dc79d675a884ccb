//! Thesis appendix A-SI.2: two five-muscle problems with published answers,
//! solved through the same SoSystem path a model uses.

mod common;

use msk_so::{FrameOutcome, FrameSolver, FrameStatus, SoSystemBuilder, SolverChoice};

/// Rows: knee, hip adduction, hip flexion. Columns x, y, z, t, u with their
/// coefficients (the moment arms, F_opt = 1) in each row.
fn solve(hip_flexion_x: f64, choice: SolverChoice) -> (Vec<f64>, f64) {
    let rows = ["knee", "hip_adduction", "hip_flexion"];
    let mut sb = SoSystemBuilder::new(&rows, 2.0);
    let columns: [(&str, Vec<(usize, f64)>); 5] = [
        ("x", vec![(0, 1.0), (1, 1.0), (2, hip_flexion_x)]),
        ("y", vec![(0, 1.0)]),
        ("z", vec![(0, 1.0)]),
        ("t", vec![(1, 1.0)]),
        ("u", vec![(2, 1.0)]),
    ];
    for (name, col) in &columns {
        let r: Vec<usize> = col.iter().map(|c| c.0).collect();
        sb.add_actuator(name, [0.0, f64::INFINITY], 1.0, &r)
            .unwrap();
    }
    let sys = sb.build().unwrap();
    let mut frame = sys.problem().frame();
    for (i, (_, col)) in columns.iter().enumerate() {
        let arms: Vec<f64> = col.iter().map(|c| c.1).collect();
        sys.set_actuator(&mut frame, i, &arms, 1.0);
    }
    sys.set_generalized_forces(&mut frame, &[5.0, 10.0, 10.0]);
    let mut fs = FrameSolver::new(sys.problem(), choice, 1e6).unwrap();
    let mut out = FrameOutcome::new(sys.problem());
    fs.solve(&frame, &mut out).unwrap();
    assert_eq!(out.status, FrameStatus::Solved);
    let (stat, comp, feas) = common::kkt_violation(sys.problem(), &frame, &out.solution);
    assert!(
        stat < 1e-8 && comp < 1e-8 && feas < 1e-8,
        "KKT {stat:e} {comp:e} {feas:e}"
    );
    (out.solution.x.clone(), out.residual)
}

#[test]
fn problem_set_1_activates_only_rectus_femoris_among_knee_muscles() {
    for choice in [SolverChoice::Clarabel, SolverChoice::Structured] {
        let (x, res) = solve(1.0, choice);
        let want = [5.0, 0.0, 0.0, 5.0, 5.0];
        for (g, w) in x.iter().zip(&want) {
            assert!((g - w).abs() < 1e-6, "{choice:?}: {x:?}");
        }
        assert!(res < 1e-8);
    }
}

#[test]
fn problem_set_2_shares_the_knee_when_rectus_femoris_is_antagonist() {
    // Closed form: y = z = (5 - x)/2, t = 10 - x, u = 10 + x, and
    // d/dx [x^2 + (5-x)^2/2 + (10-x)^2 + (10+x)^2] = 7x - 5 = 0.
    let x0 = 5.0 / 7.0;
    let want = [x0, (5.0 - x0) / 2.0, (5.0 - x0) / 2.0, 10.0 - x0, 10.0 + x0];
    for choice in [SolverChoice::Clarabel, SolverChoice::Structured] {
        let (x, res) = solve(-1.0, choice);
        for (g, w) in x.iter().zip(&want) {
            assert!((g - w).abs() < 1e-6, "{choice:?}: {x:?}");
        }
        // The published rounding: 0.714, 2.143, 2.143, 9.286, 10.714.
        let published = [0.714, 2.143, 2.143, 9.286, 10.714];
        for (g, w) in x.iter().zip(&published) {
            assert!((g - w).abs() < 5e-4, "{x:?}");
        }
        assert!(res < 1e-8);
    }
}
