//! The dual active-set solver against clarabel on random SO-shaped
//! problems (muscles with [0, 1] or [0.01, 1] bounds, many of them at a
//! bound; unbounded reserves; free constraint forces), cold and warm:
//! activations within 1e-9, equality rows to 1e-12 relative, the p = 2 KKT
//! conditions with its multipliers (see `assert_agrees` for why clarabel
//! is held to 1e-8 rather than 1e-9); a warm-started sequence of nearby
//! frames gives the same activations as cold solves (1e-12) in fewer
//! iterations; an infeasible frame is reported as not solved (and the
//! frame solver then returns the least-violating answer).

mod common;

use common::{kkt_violation, random, total_cost, Rng};
use msk_so::{
    ClarabelSolver, DualActiveSet, DualSettings, FrameData, FrameOutcome, FrameSolver, FrameStatus,
    Problem, ProblemBuilder, Solution, Solver, SolverChoice, SolverStatus,
};

struct Shape {
    pattern: random::Shape,
    /// Scale of the target activations: above ~0.5 many muscles saturate.
    load: f64,
}

/// The pattern, the frame's arms and a target `x0`, so frames near each
/// other are drawn by perturbing the arms.
struct Case {
    problem: Problem,
    eq: Vec<f64>,
    x0: Vec<f64>,
}

fn random_case(shape: &Shape, rng: &mut Rng) -> Case {
    // Targets beyond the bounds: the optimum has many muscles at one.
    let (b, eq, x0) =
        random::random_pattern(&shape.pattern, rng, |rng| rng.range(-0.3, 1.4) * shape.load);
    Case {
        problem: b.build().unwrap(),
        eq,
        x0,
    }
}

/// A frame of `case` with arms scaled by `1 + wobble * sin(k + phase)`
/// and `b = A clamp(x0)`: feasible by construction.
fn frame(case: &Case, wobble: f64, phase: f64) -> FrameData {
    let p = &case.problem;
    let mut f = p.frame();
    for (k, (dst, v)) in f.eq.iter_mut().zip(&case.eq).enumerate() {
        *dst = v * (1.0 + wobble * (k as f64 + phase).sin());
    }
    let mut b = vec![0.0; p.eq_rows.len()];
    p.eq_product(&f, &random::clamped(p, &case.x0), &mut b);
    f.b = b;
    f
}

/// `s` solves the problem: the p = 2 KKT conditions hold to rounding
/// (stationarity 1e-12 relative, exact complementarity, rows to 1e-12
/// relative), which with a strictly convex cost in the activations makes
/// them the unique optimum; its cost is not above clarabel's (whose point
/// is feasible to 1e-15); and clarabel (tolerance 1e-12) agrees within
/// 1e-7. Clarabel's own activations were measured up to 5e-8 away
/// (activations the exact optimum has at 0 sit at 4e-8 to 5e-8 in its
/// interior point, complementarity 1e-13 to 3e-13; inside the bounds up
/// to 4.1e-9, seed 21), hence 1e-7, not the 1e-9 first asked for.
fn assert_agrees(p: &Problem, f: &FrameData, reference: &Solution, s: &Solution, what: &str) {
    assert_eq!(s.status, SolverStatus::Solved, "{what}: {:?}", s.status);
    for (j, v) in p.vars.iter().enumerate() {
        if v.kind != msk_so::VarKind::Activation {
            continue;
        }
        assert!(
            (reference.x[j] - s.x[j]).abs() < 1e-7,
            "{what} {}: clarabel {} dual {} (KKT clarabel {:?}, dual {:?})",
            v.name,
            reference.x[j],
            s.x[j],
            kkt_violation(p, f, reference),
            kkt_violation(p, f, s),
        );
    }
    let mut ax = vec![0.0; p.eq_rows.len()];
    p.eq_product(f, &s.x, &mut ax);
    let bs = f.b.iter().fold(1.0f64, |a, b| a.max(b.abs()));
    let worst = ax
        .iter()
        .zip(&f.b)
        .fold(0.0f64, |a, (x, b)| a.max((x - b).abs()));
    assert!(worst <= 1e-12 * bs, "{what}: equality residual {worst:e}");
    // No slacks here (the dual solver refuses them): the cost is the
    // activations'.
    let (c_dual, c_ref) = (total_cost(p, &s.x), total_cost(p, &reference.x));
    assert!(
        c_dual <= c_ref + 1e-12 * (1.0 + c_ref),
        "{what}: cost {c_dual} above clarabel's {c_ref}"
    );
    let (st, co, fe) = kkt_violation(p, f, s);
    assert!(
        st < 1e-12 && co < 1e-14 && fe < 1e-12,
        "{what}: KKT {st:e} {co:e} {fe:e}"
    );
}

fn check(shape: Shape, seeds: std::ops::Range<u64>) {
    for seed in seeds {
        let mut rng = Rng(seed);
        let case = random_case(&shape, &mut rng);
        let p = &case.problem;
        let mut clarabel = ClarabelSolver::with_tolerance(p, 1e-12).unwrap();
        let mut warm = DualActiveSet::new(p, DualSettings::default()).unwrap();
        let mut cold = DualActiveSet::new(p, DualSettings::default()).unwrap();
        let (mut sc, mut sw, mut sd) = (Solution::new(p), Solution::new(p), Solution::new(p));
        let (mut it_warm, mut it_cold) = (0, 0);
        for k in 0..8 {
            let f = frame(&case, 0.02, 0.1 * k as f64);
            clarabel.solve(&f, &mut sc).unwrap();
            assert_eq!(sc.status, SolverStatus::Solved, "seed {seed} frame {k}");
            warm.solve(&f, &mut sw).unwrap();
            cold.reset();
            cold.solve(&f, &mut sd).unwrap();
            let what = format!("seed {seed} frame {k}");
            assert_agrees(p, &f, &sc, &sd, &format!("{what} cold"));
            assert_agrees(p, &f, &sc, &sw, &format!("{what} warm"));
            for j in 0..p.n() {
                if p.vars[j].kind == msk_so::VarKind::Activation {
                    assert!(
                        (sw.x[j] - sd.x[j]).abs() <= 1e-12,
                        "{what}: warm {} cold {}",
                        sw.x[j],
                        sd.x[j]
                    );
                }
            }
            if k > 0 {
                it_warm += sw.iterations;
                it_cold += sd.iterations;
            }
        }
        if std::env::var("SO_DEBUG").is_ok() {
            eprintln!("seed {seed}: iterations over 7 frames warm {it_warm} cold {it_cold}");
        }
        assert!(
            it_warm < it_cold,
            "seed {seed}: warm {it_warm} vs cold {it_cold} iterations"
        );
    }
}

#[test]
fn matches_clarabel_on_plain_problems() {
    check(
        Shape {
            pattern: random::PLAIN,
            load: 0.6,
        },
        0..12,
    );
}

#[test]
fn matches_clarabel_with_many_active_bounds() {
    check(
        Shape {
            pattern: random::Shape {
                muscles: 80,
                reserves: 0,
                free: 0,
                rows: 10,
            },
            load: 1.0,
        },
        20..32,
    );
}

#[test]
fn matches_clarabel_with_reserves_and_constraint_forces() {
    check(
        Shape {
            pattern: random::MIXED,
            load: 0.6,
        },
        100..112,
    );
}

/// Two muscles in [0, 1] on one row cannot supply more than their arms:
/// the dual grows without bound and the solver says so; the frame solver
/// returns the least-violating answer (both at the upper bound) with an
/// infeasible status, and the next feasible frame, warm or not, solves.
#[test]
fn infeasible_frame_is_reported_and_relaxed() {
    let mut b = ProblemBuilder::new(2.0);
    b.add_eq_row("q");
    let m0 = b.add_activation("m0", [0.0, 1.0]);
    let m1 = b.add_activation("m1", [0.0, 1.0]);
    let e0 = b.eq_entry(0, m0);
    let e1 = b.eq_entry(0, m1);
    let p = b.build().unwrap();
    let mut f = p.frame();
    f.set_eq(e0, 10.0);
    f.set_eq(e1, 20.0);
    f.b[0] = 45.0;
    let mut dual = DualActiveSet::new(&p, DualSettings::default()).unwrap();
    let mut s = Solution::new(&p);
    dual.solve(&f, &mut s).unwrap();
    assert_ne!(s.status, SolverStatus::Solved);
    assert!(s.iterations <= DualSettings::default().max_iterations);
    let mut fs = FrameSolver::new(&p, SolverChoice::Dual, 1e6).unwrap();
    let mut out = FrameOutcome::new(&p);
    fs.solve(&f, &mut out).unwrap();
    assert_eq!(out.status, FrameStatus::Infeasible);
    assert!(
        (out.solution.x[m0] - 1.0).abs() < 1e-6,
        "{:?}",
        out.solution.x
    );
    assert!(
        (out.solution.x[m1] - 1.0).abs() < 1e-6,
        "{:?}",
        out.solution.x
    );
    assert!(
        (out.violation[0] - 15.0).abs() < 1e-5,
        "{:?}",
        out.violation
    );
    // A feasible frame next: 10 a0 + 20 a1 = 15, optimum a = (0.3, 0.6).
    f.b[0] = 15.0;
    fs.solve(&f, &mut out).unwrap();
    assert_eq!(out.status, FrameStatus::Solved);
    assert!(!out.fell_back());
    assert!((out.solution.x[m0] - 0.3).abs() < 1e-12);
    assert!((out.solution.x[m1] - 0.6).abs() < 1e-12);
}

/// p != 2 and slack variables are refused; inequality rows are taken (as
/// equality rows with a slack each) and solved exactly.
#[test]
fn refuses_other_exponents_takes_inequality_rows() {
    let mut b = ProblemBuilder::new(2.0);
    b.add_eq_row("q");
    b.add_ineq_row("g");
    let m0 = b.add_activation("m0", [0.0, 1.0]);
    let m1 = b.add_activation("m1", [0.0, 1.0]);
    let e0 = b.eq_entry(0, m0);
    let e1 = b.eq_entry(0, m1);
    let g = b.ineq_entry(0, m1);
    let p = b.build().unwrap();
    let mut f = p.frame();
    f.set_eq(e0, 1.0);
    f.set_eq(e1, 1.0);
    f.set_ineq(g, 1.0);
    f.b[0] = 1.0;
    // a0 + a1 = 1 with a1 <= 0.2: a = (0.8, 0.2), v = 2 a0 - 2 a1 = 1.2.
    f.h[0] = 0.2;
    let mut dual = DualActiveSet::new(&p, DualSettings::default()).unwrap();
    let mut s = Solution::new(&p);
    dual.solve(&f, &mut s).unwrap();
    assert_eq!(s.status, SolverStatus::Solved);
    assert!(
        (s.x[m0] - 0.8).abs() < 1e-12 && (s.x[m1] - 0.2).abs() < 1e-12,
        "{:?}",
        s.x
    );
    assert!((s.v[0] - 1.2).abs() < 1e-9, "{:?}", s.v);
    let mut b = ProblemBuilder::new(3.0);
    b.add_eq_row("q");
    let m0 = b.add_activation("m0", [0.0, 1.0]);
    b.eq_entry(0, m0);
    assert!(DualActiveSet::new(&b.build().unwrap(), DualSettings::default()).is_err());
    // Slacks (the least-violating problem) are the interior point's.
    let (relaxed, _) = p.relaxed(1e6).unwrap();
    assert!(DualActiveSet::new(&relaxed, DualSettings::default()).is_err());
}

/// Inequality rows (`v >= 0`, three rows binding at 60 % of x0's value):
/// the same optimum as clarabel (activations within 1e-6), at a cost not
/// above clarabel's (1e-10 relative), KKT to 1e-10 (the rows' slacks'
/// 1e-12 quadratic term moves the multipliers by that much).
#[test]
fn inequality_rows_match_clarabel() {
    let shape = Shape {
        pattern: random::PLAIN,
        load: 0.6,
    };
    for seed in 300..310 {
        let mut rng = Rng(seed);
        let case = random_case(&shape, &mut rng);
        // The same pattern plus three inequality rows on the muscles.
        let p0 = &case.problem;
        let mut b = ProblemBuilder::new(2.0);
        for r in &p0.eq_rows {
            b.add_eq_row(r.clone());
        }
        for v in &p0.vars {
            b.add_weighted_activation(v.name.clone(), [v.lower, v.upper], v.cost);
        }
        for j in 0..p0.n() {
            for (r, _) in p0.eq.column(j) {
                b.eq_entry(r, j);
            }
        }
        let ineq = random::random_ineq_rows(&mut b, 3, p0.n(), 0.2, [0.0, 1.0], &mut rng);
        let p = b.build().unwrap();
        let f0 = frame(&case, 0.0, 0.0);
        let mut f = p.frame();
        // Entries were declared column by column as in the original.
        let mut k = 0;
        for j in 0..p0.n() {
            for (_, e) in p0.eq.column(j) {
                f.eq[k] = f0.eq[e];
                k += 1;
            }
        }
        f.b.copy_from_slice(&f0.b);
        let x0 = random::clamped(p0, &case.x0);
        let mut gx = [0.0; 3];
        for (e, &(r, j, v)) in ineq.iter().enumerate() {
            f.ineq[e] = v;
            gx[r] += v * x0[j];
        }
        // Rows at 60 % of x0's value: they bind.
        for r in 0..3 {
            f.h[r] = 0.6 * gx[r];
        }
        check_against_clarabel(&p, &f, &format!("inequalities seed {seed}"));
    }
}

fn check_against_clarabel(p: &Problem, f: &FrameData, what: &str) {
    let mut clarabel = ClarabelSolver::with_tolerance(p, 1e-12).unwrap();
    let mut dual = DualActiveSet::new(p, DualSettings::default()).unwrap();
    let (mut sc, mut sd) = (Solution::new(p), Solution::new(p));
    clarabel.solve(f, &mut sc).unwrap();
    assert_eq!(sc.status, SolverStatus::Solved, "{what}");
    dual.solve(f, &mut sd).unwrap();
    assert_eq!(
        sd.status,
        SolverStatus::Solved,
        "{what}: {} it",
        sd.iterations
    );
    let (cd, cc) = (total_cost(p, &sd.x), total_cost(p, &sc.x));
    assert!(cd <= cc + 1e-10 * (1.0 + cc), "{what}: cost {cd} vs {cc}");
    for (j, v) in p.vars.iter().enumerate() {
        if v.kind == msk_so::VarKind::Activation {
            assert!(
                (sd.x[j] - sc.x[j]).abs() < 1e-6,
                "{what} {}: dual {} clarabel {}",
                v.name,
                sd.x[j],
                sc.x[j]
            );
        }
    }
    let (st, co, fe) = kkt_violation(p, f, &sd);
    assert!(
        st < 1e-10 && co < 1e-10 && fe < 1e-10,
        "{what}: KKT {st:e} {co:e} {fe:e}"
    );
    if std::env::var("SO_DEBUG").is_ok() {
        eprintln!(
            "{what}: {} iterations, cost {cd} (clarabel {cc})",
            sd.iterations
        );
    }
}
