//! The SCSO solve by the default solver (`Auto` and `Dual`: the outer
//! active set of `msk_scso::active_set` on msk-so's dual solver,
//! warm-started from SO's solution or from the previous frame) and by the
//! relaxed problem's structured interior point (`Structured`) against
//! clarabel cold on every frame, on hip stability over gait2392's walk (x
//! and z at both hips, q = 15; 44 of 151 frames stability-infeasible): the same status
//! per frame; on the stable frames the default solver's solution meets
//! every row and costs no more than clarabel's (the objective is strictly
//! convex, so the cheaper of two feasible points is the nearer to the
//! optimum); on the others it leaves no larger total deficit.
//!
//! Clarabel is not the reference to 1e-8 here: it stops inside the
//! stability rows (margins up to 2.9e-3 N m at t = 1.78 where the
//! optimum has them at 0) at a cost 2.6e-4 above the optimum's 843.74,
//! which moves activations by up to 2.6e-3.

use clap::Parser;
use msk_scso::cli::{prepare, system, Args, Prepared};
use msk_scso::run::{run_trial, ScsoResult};
use msk_scso::{WarmStart, Workspace};
use msk_so::SolverChoice;
use msk_test_support::reference::reference_file;

fn run(p: &Prepared, solver: SolverChoice, warm: WarmStart) -> ScsoResult {
    let sys = system(p).unwrap();
    let mut ws = Workspace::new(&sys, solver, p.config.options.penalty).unwrap();
    ws.warm_start = warm;
    run_trial(&sys, &mut ws, &p.frames).unwrap()
}

/// Per frame: status, activation cost `sum a^2` (every weight is 1),
/// smallest margin relative to `1 + |EW|`, total deficit.
fn frames(r: &ScsoResult) -> Vec<(f64, f64, f64, f64)> {
    let (st, a) = (&r.stability, &r.scso.activation);
    let (ns, na) = (st.ncols(), a.ncols());
    let rows = (ns - 2) / 4;
    (0..st.nrows())
        .map(|f| {
            let s = &st.data[f * ns..(f + 1) * ns];
            let cost = a.data[f * na..(f + 1) * na].iter().map(|x| x * x).sum();
            let margin = (0..rows)
                .map(|k| s[2 + 4 * k] / (1.0 + s[4 + 4 * k].abs()))
                .fold(f64::INFINITY, f64::min);
            let deficit = (0..rows).map(|k| s[5 + 4 * k]).sum();
            (s[0], cost, margin, deficit)
        })
        .collect()
}

#[test]
fn default_solver_is_no_worse_than_clarabel_on_the_walk() {
    let Some(dir) = reference_file("scso_solver_agreement", "opensim-models/gait2392_so_jra")
    else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let setup = dir.join("setup_static_optimization.xml");
    let args = Args::parse_from([
        "msk-scso",
        "--setup",
        setup.to_str().unwrap(),
        "--joints",
        "hip_r,hip_l",
        "--axes",
        "x,z",
        "--q",
        "15",
        "--out-dir",
        tmp.path().to_str().unwrap(),
    ]);
    let p = prepare(&args).unwrap();
    let reference = frames(&run(&p, SolverChoice::Clarabel, WarmStart::Previous));
    let infeasible = reference.iter().filter(|f| f.0 == 1.0).count();
    assert!(
        infeasible > 0 && infeasible < reference.len(),
        "{infeasible}"
    );
    for (solver, warm) in [
        (SolverChoice::Auto, WarmStart::So),
        (SolverChoice::Auto, WarmStart::Previous),
        (SolverChoice::Dual, WarmStart::So),
        (SolverChoice::Dual, WarmStart::Previous),
        (SolverChoice::Structured, WarmStart::So),
    ] {
        let got = frames(&run(&p, solver, warm));
        let (mut gap, mut worst_margin): (f64, f64) = (0.0, 0.0);
        for (f, (g, c)) in got.iter().zip(&reference).enumerate() {
            assert_eq!(g.0, c.0, "{warm:?} frame {f}: status");
            if g.0 == 0.0 {
                assert!(g.2 >= -1e-9, "{warm:?} frame {f}: margin {}", g.2);
                assert!(
                    g.1 <= c.1 * (1.0 + 1e-9),
                    "{warm:?} frame {f}: cost {} > {}",
                    g.1,
                    c.1
                );
                gap = gap.max(c.1 - g.1);
                worst_margin = worst_margin.min(g.2);
            } else {
                assert!(
                    g.3 <= c.3 * (1.0 + 1e-6) + 1e-6,
                    "{warm:?} frame {f}: deficit {} > {}",
                    g.3,
                    c.3
                );
            }
        }
        println!(
            "{solver:?} from {warm:?}: {} frames ({infeasible} stability-infeasible, same status); stable frames: \
             clarabel's cost above ours by up to {gap:.2e}, our smallest relative margin {worst_margin:.1e}",
            got.len()
        );
    }
}
