//! The result files carry OpenSim's names, headers and column order, and
//! the diagnostics say which coordinate was unbalanced.

use msk_formats::read_storage;
use msk_so::{FrameOutcome, FrameSolver, FrameStatus, SoSystemBuilder, SoTables, SolverChoice};

#[test]
fn activation_force_and_diagnostics_files() {
    let coords = ["hip", "knee"];
    let mut sb = SoSystemBuilder::new(&coords, 2.0);
    sb.add_actuator("A", [0.0, 1.0], 1.0, &[0]).unwrap();
    sb.add_actuator("B", [0.0, 1.0], 1.0, &[0, 1]).unwrap();
    let sys = sb.build().unwrap();
    let f_opt = [100.0, 50.0];
    let mut fs = FrameSolver::new(sys.problem(), SolverChoice::Auto, 1e6).unwrap();
    let mut out = FrameOutcome::new(sys.problem());
    let mut tables = SoTables::new(&["A", "B"], &coords);
    for (k, tau) in [[60.0, 20.0], [400.0, 20.0]].iter().enumerate() {
        let mut f = sys.problem().frame();
        sys.set_actuator(&mut f, 0, &[1.0], f_opt[0]);
        sys.set_actuator(&mut f, 1, &[1.0, 1.0], f_opt[1]);
        sys.set_generalized_forces(&mut f, tau);
        fs.solve(&f, &mut out).unwrap();
        let a = out.solution.x.clone();
        let forces = [a[0] * f_opt[0], a[1] * f_opt[1]];
        tables.push(k as f64 * 0.01, &a, &forces, &out).unwrap();
    }
    let dir = tempfile::tempdir().unwrap();
    let [act, force, diag] = tables.write(dir.path(), "trial", 10).unwrap();
    assert!(act.ends_with("trial_StaticOptimization_activation.sto"));
    let a = read_storage(&act).unwrap();
    let f = read_storage(&force).unwrap();
    let d = read_storage(&diag).unwrap();
    assert_eq!(a.labels, ["A", "B"]);
    assert_eq!(f.labels, ["A", "B"]);
    assert_eq!(a.name, "Static Optimization");
    // Frame 0: B alone balances the knee (a_B = 0.4), A supplies the rest
    // of the hip: 100 a_A = 60 - 20.
    assert!((a.row(0)[1] - 0.4).abs() < 1e-9 && (a.row(0)[0] - 0.4).abs() < 1e-9);
    assert!((f.row(0)[0] - 40.0).abs() < 1e-7);
    let status = d.column_index("status").unwrap();
    let hip = d.column_index("unbalanced_hip").unwrap();
    assert_eq!(d.row(0)[status], FrameStatus::Solved.code());
    // Frame 1: the hip needs 400 but A and B give at most 150 with the
    // knee balanced by B = 0.4: the hip is short by 400 - 100 - 20.
    assert_eq!(d.row(1)[status], FrameStatus::Infeasible.code());
    // (A tie between the two rows makes this L1 solution degenerate, so
    // the interior point lands within 1e-4 of it.)
    assert!((d.row(1)[hip] - 280.0).abs() < 1e-3, "{:?}", d.row(1));
}
