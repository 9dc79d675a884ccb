//! A frame the actuators cannot balance: detected, solved as the
//! least-violating problem, and the violated coordinate reported with the
//! missing generalized force.

use msk_so::{FrameOutcome, FrameSolver, FrameStatus, SoSystemBuilder, SolverChoice};

#[test]
fn weak_coordinate_is_reported_with_its_deficit() {
    let mut sb = SoSystemBuilder::new(&["hip", "knee"], 2.0);
    sb.add_actuator("A", [0.0, 1.0], 1.0, &[0]).unwrap();
    sb.add_actuator("B", [0.0, 1.0], 1.0, &[0, 1]).unwrap();
    sb.add_actuator("C", [0.0, 1.0], 1.0, &[1]).unwrap();
    let sys = sb.build().unwrap();
    let mut f = sys.problem().frame();
    sys.set_actuator(&mut f, 0, &[1.0], 100.0);
    sys.set_actuator(&mut f, 1, &[1.0, 1.0], 50.0);
    sys.set_actuator(&mut f, 2, &[1.0], 100.0);
    sys.set_generalized_forces(&mut f, &[300.0, 80.0]);
    for choice in [SolverChoice::Clarabel, SolverChoice::Structured] {
        let mut fs = FrameSolver::new(sys.problem(), choice, 1e6).unwrap();
        let mut out = FrameOutcome::new(sys.problem());
        fs.solve(&f, &mut out).unwrap();
        assert_eq!(out.status, FrameStatus::Infeasible, "{choice:?}");
        let x = &out.solution.x;
        assert!(
            (x[0] - 1.0).abs() < 1e-7 && (x[1] - 1.0).abs() < 1e-7,
            "{choice:?} {x:?}"
        );
        assert!((x[2] - 0.3).abs() < 1e-7, "{choice:?} {x:?}");
        assert!(
            (out.violation[0] - 150.0).abs() < 1e-5,
            "{choice:?} {:?}",
            out.violation
        );
        assert!(
            out.violation[1].abs() < 1e-5,
            "{choice:?} {:?}",
            out.violation
        );
        // A feasible frame afterwards is solved normally by the same workspace.
        let mut g = f.clone();
        sys.set_generalized_forces(&mut g, &[120.0, 80.0]);
        fs.solve(&g, &mut out).unwrap();
        assert_eq!(out.status, FrameStatus::Solved, "{choice:?}");
        assert!(out.residual < 1e-8);
    }
}
