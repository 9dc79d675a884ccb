//! The dual active-set solver on a row that no activation inside its
//! bounds crosses (every muscle crossing it saturated at the current
//! multipliers) with a small residual: the dual is linear along that
//! row's multiplier up to the breakpoint where a muscle enters. The
//! regularized Newton step there is only a direction (residual over the
//! regularization, 4e-3 here for a breakpoint 1 away), and before the
//! flat-row line search the step cap of 1 made the multiplier crawl by
//! that much per iteration: the solver stalled (`MaxIterations` after 8
//! steps without progress) and the frame went to the interior point.
//! Now it moves to the breakpoint in one search and solves in a few
//! factorizations, at the same point as clarabel (activations within
//! 1e-9, equality rows to 1e-12 relative, p = 2 KKT conditions).

mod common;

use common::kkt_violation;
use msk_so::{
    ClarabelSolver, DualActiveSet, DualSettings, FrameData, Problem, ProblemBuilder, Solution,
    Solver, SolverStatus,
};

/// Row q0 carried by a strong muscle m0 (1000 N m per unit activation),
/// row q1 (1e-5 N m to balance) by m1 and m2 only, which also cross q0
/// weakly.
fn degenerate() -> (Problem, FrameData) {
    let mut b = ProblemBuilder::new(2.0);
    let q0 = b.add_eq_row("q0");
    let q1 = b.add_eq_row("q1");
    let m0 = b.add_activation("m0", [0.0, 1.0]);
    let m1 = b.add_activation("m1", [0.0, 1.0]);
    let m2 = b.add_activation("m2", [0.0, 1.0]);
    let entries = [
        (b.eq_entry(q0, m0), 1000.0),
        (b.eq_entry(q0, m1), 10.0),
        (b.eq_entry(q1, m1), 10.0),
        (b.eq_entry(q0, m2), 10.0),
        (b.eq_entry(q1, m2), 20.0),
    ];
    let problem = b.build().unwrap();
    let mut frame = problem.frame();
    for (e, v) in entries {
        frame.set_eq(e, v);
    }
    frame.b.copy_from_slice(&[100.0, 1e-5]);
    (problem, frame)
}

/// The dual solver from a start with q0's multiplier right and q1's far
/// on the side where m1 and m2 are at zero (as a previous frame that
/// needed no q1 moment can leave it): q1 is an empty row with the frame's
/// residual (1e-5 in [`degenerate`]). Asserts the solve ends in `status`.
fn solve_from_flat_start(
    problem: &Problem,
    frame: &FrameData,
    status: SolverStatus,
) -> (DualActiveSet, Solution) {
    let mut dual = DualActiveSet::new(problem, DualSettings::default()).unwrap();
    let mut out = Solution::new(problem);
    dual.warm_start(&[2e-4, -1.0], &[]);
    dual.solve(frame, &mut out).unwrap();
    assert_eq!(out.status, status, "{} iterations", out.iterations);
    (dual, out)
}

#[test]
fn flat_row_converges_in_the_dual_solver() {
    let (problem, frame) = degenerate();
    let mut reference = ClarabelSolver::new(&problem).unwrap();
    let mut expected = Solution::new(&problem);
    reference.solve(&frame, &mut expected).unwrap();
    assert_eq!(expected.status, SolverStatus::Solved);
    // Both weak muscles are needed on q1 (activations about 1e-7).
    assert!(
        expected.x[1] > 0.0 && expected.x[2] > 0.0,
        "{:?}",
        expected.x
    );

    let (mut dual, mut out) = solve_from_flat_start(&problem, &frame, SolverStatus::Solved);
    assert!(out.iterations <= 6, "{} factorizations", out.iterations);
    for j in 0..3 {
        assert!(
            (out.x[j] - expected.x[j]).abs() < 1e-9,
            "m{j}: dual {} clarabel {}",
            out.x[j],
            expected.x[j]
        );
    }
    let (stat, comp, feas) = kkt_violation(&problem, &frame, &out);
    assert!(
        stat < 1e-12 && comp < 1e-14 && feas < 1e-12,
        "{stat:e} {comp:e} {feas:e}"
    );

    // Cold, the least-norm start has every muscle inside: no flat row.
    dual.reset();
    dual.solve(&frame, &mut out).unwrap();
    assert_eq!(out.status, SolverStatus::Solved);
    for j in 0..3 {
        assert!((out.x[j] - expected.x[j]).abs() < 1e-9, "cold m{j}");
    }
}

/// A row whose crossing muscles are all saturated in the direction its
/// residual asks for: the search along it never meets a breakpoint, the
/// dual is unbounded, and the solver reports the frame as not solved
/// (the frame solver then solves the least-violating problem).
#[test]
fn flat_row_without_breakpoint_is_infeasible() {
    let (problem, mut frame) = degenerate();
    // q1 needs more than m1 and m2 can give at full activation (30).
    frame.b[1] = 40.0;
    let (mut dual, _) = solve_from_flat_start(&problem, &frame, SolverStatus::Failed);
    // The direction it failed along is a certificate: from any start the
    // dual rises without bound along it, on this frame and on one that
    // asks for even more; not on the feasible frame.
    let mut ray = [0.0; 2];
    assert!(dual.infeasibility_ray(&mut ray), "no ray kept");
    assert!(ray[1] != 0.0, "ray {ray:?}");
    for start in [[0.0, 0.0], [2e-4, -1.0], [1.0, 3.0]] {
        assert!(
            dual.proves_infeasible(&frame, &start, &ray),
            "from {start:?}"
        );
    }
    let mut more = frame.clone();
    more.b[1] = 60.0;
    assert!(dual.proves_infeasible(&more, &[0.0, 0.0], &ray));
    let (_, feasible) = degenerate();
    assert!(!dual.proves_infeasible(&feasible, &[0.0, 0.0], &ray));
    assert!(!dual.proves_infeasible(&frame, &[0.0, 0.0], &[0.0, 0.0]));
}
