//! The structured interior point and clarabel agree on random SO-shaped
//! problems (muscles with [0, 1] or [0.01, 1] bounds, unbounded reserves,
//! free constraint forces, extra inequality rows), and both satisfy the
//! p = 2 KKT conditions. The frame solver's structured path is held to
//! the same agreement: it guards its stopping tolerance (1e-10 or 1e-11
//! there put activations 4e-8 to 5e-8 away from clarabel's).

mod common;

use common::{ineq_product, kkt_violation, random, Rng};
use msk_so::{
    ClarabelSolver, FrameData, FrameOutcome, FrameSolver, IpmSettings, Problem, Solution, Solver,
    SolverChoice, SolverStatus, StructuredIpm,
};

struct Shape {
    pattern: random::Shape,
    ineq: usize,
}

fn random_problem(shape: &Shape, rng: &mut Rng) -> (Problem, FrameData) {
    let (mut b, eq_vals, x0) =
        random::random_pattern(&shape.pattern, rng, |rng| rng.range(0.05, 0.6));
    let ineq = random::random_ineq_rows(
        &mut b,
        shape.ineq,
        shape.pattern.muscles,
        0.1,
        [-1.0, 1.0],
        rng,
    );
    let p = b.build().unwrap();
    let mut f = p.frame();
    f.eq.copy_from_slice(&eq_vals);
    for (dst, &(_, _, v)) in f.ineq.iter_mut().zip(&ineq) {
        *dst = v;
    }
    let mut bx = vec![0.0; shape.pattern.rows];
    p.eq_product(&f, &x0, &mut bx);
    f.b = bx;
    let mut gx = vec![0.0; shape.ineq];
    ineq_product(&p, &f, &x0, &mut gx);
    for r in 0..shape.ineq {
        // Some rows active at x0, some loose.
        f.h[r] = gx[r] + if r % 2 == 0 { 0.0 } else { rng.range(0.0, 0.2) } - 0.05;
    }
    (p, f)
}

fn check(shape: Shape, seeds: std::ops::Range<u64>) {
    for seed in seeds {
        let mut rng = Rng(seed);
        let (p, f) = random_problem(&shape, &mut rng);
        let mut c = ClarabelSolver::with_tolerance(&p, 1e-12).unwrap();
        let mut s = StructuredIpm::new(&p, IpmSettings::default()).unwrap();
        let (mut sc, mut ss) = (Solution::new(&p), Solution::new(&p));
        c.solve(&f, &mut sc).unwrap();
        s.solve(&f, &mut ss).unwrap();
        if sc.status == SolverStatus::PrimalInfeasible {
            // The loosened inequality rows can make a draw infeasible; the
            // structured solver must then fail to converge too.
            assert_ne!(ss.status, SolverStatus::Solved, "seed {seed}");
            continue;
        }
        assert_eq!(sc.status, SolverStatus::Solved, "seed {seed}");
        assert_eq!(
            ss.status,
            SolverStatus::Solved,
            "seed {seed} ({} it)",
            ss.iterations
        );
        if std::env::var("SO_DEBUG").is_ok() {
            eprintln!(
                "seed {seed}: clarabel {:?} {} it, structured {:?} {} it",
                kkt_violation(&p, &f, &sc),
                sc.iterations,
                kkt_violation(&p, &f, &ss),
                ss.iterations
            );
        }
        let mut fs = FrameSolver::new(&p, SolverChoice::Structured, 1e6).unwrap();
        let mut fo = FrameOutcome::new(&p);
        fs.solve(&f, &mut fo).unwrap();
        assert!(!fo.fell_back(), "seed {seed}: frame solver fell back");
        let sf = &fo.solution;
        for (j, v) in p.vars.iter().enumerate() {
            let scale = 1.0f64.max(sc.x[j].abs());
            for (name, x) in [("structured", ss.x[j]), ("frame solver", sf.x[j])] {
                assert!(
                    (sc.x[j] - x).abs() < 1e-8 * scale,
                    "seed {seed} {}: clarabel {} {name} {x}",
                    v.name,
                    sc.x[j],
                );
            }
        }
        for (name, sol) in [("clarabel", &sc), ("structured", &ss), ("frame solver", sf)] {
            let (st, co, fe) = kkt_violation(&p, &f, sol);
            assert!(
                st < 1e-8 && co < 1e-8 && fe < 1e-8,
                "seed {seed} {name}: {st:e} {co:e} {fe:e}"
            );
        }
    }
}

#[test]
fn agree_on_plain_so_problems() {
    check(
        Shape {
            pattern: random::PLAIN,
            ineq: 0,
        },
        0..20,
    );
}

#[test]
fn agree_with_reserves_constraint_forces_and_inequalities() {
    check(
        Shape {
            pattern: random::MIXED,
            ineq: 8,
        },
        100..120,
    );
}
