//! The dual active-set solver with row multipliers pinned
//! (`DualActiveSet::set_fixed_multipliers`) or confined to intervals
//! (`DualActiveSet::set_multiplier_bounds`): a row whose multiplier
//! ranges over `[lo, hi]` is the exact penalty `hi max(s, 0) + lo min(s,
//! 0)` of its residual `s = b - A x`, and is enforced only where its
//! multiplier ends strictly inside. Checked against closed forms, against
//! the optimality conditions of the penalized problem, and against
//! clarabel on the same problem written with penalized slacks (msk-scso's
//! relaxed problem), cold and warm.

mod common;

use common::Rng;
use msk_so::{
    ClarabelSolver, DualActiveSet, DualSettings, FrameData, Problem, ProblemBuilder, Solution,
    Solver, SolverStatus,
};

const ALL: (f64, f64) = (f64::NEG_INFINITY, f64::INFINITY);

/// `a0 + a1 + a2 = 1` and `a0 - a2 = 0.3`, `a in [0, 1]`, unit weights:
/// `2 a = y0 [1, 1, 1] + y1 [1, 0, -1]`, so with both rows enforced
/// `y0 = 2/3` and `y1 = 0.3`.
fn three_muscles() -> (Problem, FrameData) {
    let mut b = ProblemBuilder::new(2.0);
    b.add_eq_row("sum");
    b.add_eq_row("diff");
    let a: Vec<usize> = (0..3)
        .map(|i| b.add_activation(format!("a{i}"), [0.0, 1.0]))
        .collect();
    let mut vals = Vec::new();
    for &j in &a {
        b.eq_entry(0, j);
        vals.push(1.0);
    }
    b.eq_entry(1, a[0]);
    vals.push(1.0);
    b.eq_entry(1, a[2]);
    vals.push(-1.0);
    let p = b.build().expect("problem");
    let mut f = p.frame();
    f.eq.copy_from_slice(&vals);
    f.b.copy_from_slice(&[1.0, 0.3]);
    (p, f)
}

/// With `y1` confined to `[lo, hi]`: the unconstrained 0.3 when it lies
/// inside (both rows met), else the nearer bound, where `a = ((2/3 + y1)
/// / 2, 1/3, (2/3 - y1) / 2)` and the diff row is off by `0.3 - y1`.
#[test]
fn bounded_multiplier_matches_closed_form() {
    let (p, f) = three_muscles();
    let mut d = DualActiveSet::new(&p, DualSettings::default()).expect("solver");
    let mut out = Solution::new(&p);
    for (bounds, y1) in [
        ((0.0, 0.2), 0.2),
        ((0.0, 1.0), 0.3),
        ((0.5, 1.0), 0.5),
        ((f64::NEG_INFINITY, 0.1), 0.1),
        ((0.4, f64::INFINITY), 0.4),
        (ALL, 0.3),
    ] {
        for warm in [false, true] {
            if !warm {
                d.reset();
            }
            d.set_multiplier_bounds(&[ALL, bounds]).expect("bounds");
            d.solve(&f, &mut out).expect("solve");
            let case = format!("bounds {bounds:?}, warm {warm}");
            assert_eq!(out.status, SolverStatus::Solved, "{case}");
            assert!(
                (out.y[0] - 2.0 / 3.0).abs() < 1e-12,
                "{case}: y0 {}",
                out.y[0]
            );
            assert!((out.y[1] - y1).abs() < 1e-12, "{case}: y1 {}", out.y[1]);
            let a = [(2.0 / 3.0 + y1) / 2.0, 1.0 / 3.0, (2.0 / 3.0 - y1) / 2.0];
            for i in 0..3 {
                assert!((out.x[i] - a[i]).abs() < 1e-12, "{case}: a{i} {}", out.x[i]);
            }
        }
    }
    // A bound at the optimum's multiplier holds the row met either way.
    d.set_multiplier_bounds(&[ALL, (0.3, 0.3)]).expect("pinned");
    d.solve(&f, &mut out).expect("solve");
    assert!((out.x[0] - out.x[2] - 0.3).abs() < 1e-12);
}

/// With `y_diff = c` pinned, `a = clamp((y0 + [c, 0, -c]) / 2)` and only
/// the sum row holds: `c = 0.4` gives `y0 = 2/3`, all inside; `c = 1.5`
/// puts `a2` at 0 and `y0 = 0.25`. Unpinned again, both rows hold.
#[test]
fn pinned_multiplier_matches_closed_form() {
    let (p, f) = three_muscles();
    let mut d = DualActiveSet::new(&p, DualSettings::default()).expect("solver");
    let mut out = Solution::new(&p);
    for (c, y0, a) in [
        (
            0.4,
            2.0 / 3.0,
            [(2.0 / 3.0 + 0.4) / 2.0, 1.0 / 3.0, (2.0 / 3.0 - 0.4) / 2.0],
        ),
        (1.5, 0.25, [0.875, 0.125, 0.0]),
    ] {
        for warm in [false, true] {
            if !warm {
                d.reset();
            }
            d.set_fixed_multipliers(&[None, Some(c)]).expect("pin");
            d.solve(&f, &mut out).expect("solve");
            assert_eq!(out.status, SolverStatus::Solved, "c = {c}");
            assert!((out.y[0] - y0).abs() < 1e-12, "c = {c}: y0 {}", out.y[0]);
            assert_eq!(out.y[1], c);
            for i in 0..3 {
                assert!(
                    (out.x[i] - a[i]).abs() < 1e-12,
                    "c = {c}: a{i} {}",
                    out.x[i]
                );
            }
        }
    }
    d.set_fixed_multipliers(&[None, None]).expect("unpin");
    d.solve(&f, &mut out).expect("solve");
    assert_eq!(out.status, SolverStatus::Solved);
    assert!((out.x[0] + out.x[1] + out.x[2] - 1.0).abs() < 1e-12);
    assert!((out.x[0] - out.x[2] - 0.3).abs() < 1e-12);
    assert!(d.set_fixed_multipliers(&[None]).is_err());
}

#[test]
fn bad_bounds_are_refused() {
    let (p, _) = three_muscles();
    let mut d = DualActiveSet::new(&p, DualSettings::default()).expect("solver");
    assert!(d.set_multiplier_bounds(&[ALL]).is_err(), "length");
    assert!(
        d.set_multiplier_bounds(&[ALL, (1.0, 0.0)]).is_err(),
        "lo > hi"
    );
    assert!(
        d.set_multiplier_bounds(&[ALL, (f64::NAN, 1.0)]).is_err(),
        "NaN"
    );
    let inf = f64::INFINITY;
    assert!(
        d.set_multiplier_bounds(&[ALL, (inf, inf)]).is_err(),
        "empty"
    );
}

struct Penalized {
    /// Equality rows, the last `soft` of them bounded.
    dual: Problem,
    dual_frame: FrameData,
    /// The same with the soft rows as `A_k x - t_k <= b_k`, `t_k >= 0` at
    /// cost `cap`.
    slack: Problem,
    slack_frame: FrameData,
    rows: usize,
    soft: usize,
    muscles: usize,
    cap: f64,
}

/// `rows` equality rows met by a point inside the bounds, and `soft`
/// rows `A_k x <= b_k` penalized at `cap` per unit, their right-hand
/// sides moved from that point by -40 to 1: some rows slack, some met
/// exactly, and some (beyond what the muscles can make up at that cost)
/// capped.
fn random_penalized(rng: &mut Rng, rows: usize, soft: usize, muscles: usize) -> Penalized {
    let cap = rng.range(0.5, 20.0);
    let mut weights = Vec::new();
    let mut entries = Vec::new();
    let mut x0 = Vec::new();
    for i in 0..muscles {
        weights.push(rng.range(0.5, 2.0));
        x0.push(rng.range(0.05, 0.6));
        let start = (rng.uniform() * rows as f64) as usize;
        let span = 1 + (rng.uniform() * 3.0) as usize;
        for r in start..(start + span).min(rows) {
            entries.push((r, i, rng.range(-50.0, 50.0)));
        }
        for k in 0..soft {
            if rng.uniform() < 0.6 {
                entries.push((rows + k, i, rng.range(-5.0, 5.0)));
            }
        }
    }
    let mut b_rows = vec![0.0; rows + soft];
    for &(r, i, v) in &entries {
        b_rows[r] += v * x0[i];
    }
    for k in 0..soft {
        b_rows[rows + k] += rng.range(-40.0, 1.0);
    }
    let build = |slacks: bool| {
        let mut b = ProblemBuilder::new(2.0);
        for r in 0..rows {
            b.add_eq_row(format!("q{r}"));
        }
        for k in 0..soft {
            if slacks {
                b.add_ineq_row(format!("s{k}"));
            } else {
                b.add_eq_row(format!("s{k}"));
            }
        }
        let vars: Vec<usize> = weights
            .iter()
            .enumerate()
            .map(|(i, w)| b.add_weighted_activation(format!("m{i}"), [0.0, 1.0], *w))
            .collect();
        let mut eq = Vec::new();
        let mut ineq = Vec::new();
        for &(r, i, v) in &entries {
            if slacks && r >= rows {
                b.ineq_entry(r - rows, vars[i]);
                ineq.push(v);
            } else {
                b.eq_entry(r, vars[i]);
                eq.push(v);
            }
        }
        if slacks {
            for k in 0..soft {
                let t = b.add_slack(format!("t{k}"), [0.0, f64::INFINITY], cap);
                b.ineq_entry(k, t);
                ineq.push(-1.0);
            }
        }
        let p = b.build().expect("problem");
        let mut f = p.frame();
        f.eq.copy_from_slice(&eq);
        f.ineq.copy_from_slice(&ineq);
        if slacks {
            f.b.copy_from_slice(&b_rows[..rows]);
            f.h.copy_from_slice(&b_rows[rows..]);
        } else {
            f.b.copy_from_slice(&b_rows);
        }
        (p, f)
    };
    let (dual, dual_frame) = build(false);
    let (slack, slack_frame) = build(true);
    Penalized {
        dual,
        dual_frame,
        slack,
        slack_frame,
        rows,
        soft,
        muscles,
        cap,
    }
}

/// The optimality conditions of the penalized problem: stationarity with
/// the bound multipliers, the equality rows met, and each soft row's
/// multiplier `v = -y` in `[0, cap]` with `v = 0` where the row holds
/// with room, `v = cap` where it is violated, the row met exactly in
/// between. Returns the worst violation relative to each scale.
fn penalized_kkt(c: &Penalized, s: &Solution) -> f64 {
    let p = &c.dual;
    let f = &c.dual_frame;
    let mut ax = vec![0.0; c.rows + c.soft];
    p.eq_product(f, &s.x, &mut ax);
    let b_scale = f.b.iter().fold(1.0f64, |a, b| a.max(b.abs()));
    let mut worst: f64 = 0.0;
    for r in 0..c.rows {
        worst = worst.max((ax[r] - f.b[r]).abs() / b_scale);
    }
    for k in 0..c.soft {
        let r = c.rows + k;
        let (v, over) = (-s.y[r], (ax[r] - f.b[r]) / b_scale);
        assert!(
            (-1e-12..=c.cap * (1.0 + 1e-12)).contains(&v),
            "soft row {k}: v = {v} outside [0, {}]",
            c.cap
        );
        let inside = v > 1e-9 * c.cap && v < c.cap * (1.0 - 1e-9);
        worst = worst.max(if inside {
            over.abs()
        } else if v <= 1e-9 * c.cap {
            over.max(0.0)
        } else {
            (-over).max(0.0)
        });
    }
    for j in 0..c.muscles {
        let mut r = 0.0;
        let mut scale: f64 = 1.0;
        for (row, e) in p.eq.column(j) {
            r += f.eq[e] * s.y[row];
            scale = scale.max((f.eq[e] * s.y[row]).abs());
        }
        let g = 2.0 * p.vars[j].cost * s.x[j] - r - s.z_lower[j] + s.z_upper[j];
        worst = worst.max(g.abs() / scale);
    }
    worst
}

#[test]
fn penalized_rows_agree_with_clarabel_cold_and_warm() {
    let mut rng = Rng(0x5c50_2026);
    let mut states = [0usize; 3];
    for case in 0..40 {
        let (rows, soft, muscles) = (4 + case % 5, 1 + case % 4, 20 + 3 * (case % 7));
        let mut c = random_penalized(&mut rng, rows, soft, muscles);
        let mut reference = ClarabelSolver::new(&c.slack).expect("clarabel");
        let mut expected = Solution::new(&c.slack);
        let mut dual = DualActiveSet::new(&c.dual, DualSettings::default()).expect("dual");
        let mut bounds = vec![ALL; rows + soft];
        for b in &mut bounds[rows..] {
            // On v = -y of an equality row: y in [-cap, 0].
            *b = (-c.cap, 0.0);
        }
        dual.set_multiplier_bounds(&bounds).expect("bounds");
        let mut out = Solution::new(&c.dual);
        // Three frames drifting apart: the second and third start warm.
        for frame in 0..3 {
            if frame > 0 {
                for (v, d) in c.dual_frame.b.iter_mut().zip(c.slack_frame.b.iter_mut()) {
                    *v *= 1.0 + rng.range(-0.03, 0.03);
                    *d = *v;
                }
                for (k, h) in c.slack_frame.h.iter_mut().enumerate() {
                    *h += rng.range(-0.3, 0.3);
                    c.dual_frame.b[rows + k] = *h;
                }
            }
            reference
                .solve(&c.slack_frame, &mut expected)
                .expect("clarabel solve");
            assert_eq!(expected.status, SolverStatus::Solved, "case {case}");
            dual.solve(&c.dual_frame, &mut out).expect("dual solve");
            let label = format!("case {case} frame {frame} ({rows} rows, {soft} soft)");
            assert_eq!(out.status, SolverStatus::Solved, "{label}");
            let kkt = penalized_kkt(&c, &out);
            assert!(kkt < 1e-10, "{label}: KKT violation {kkt:e}");
            for j in 0..muscles {
                assert!(
                    (out.x[j] - expected.x[j]).abs() < 1e-6,
                    "{label}: m{j} dual {} clarabel {}",
                    out.x[j],
                    expected.x[j]
                );
            }
            for k in 0..soft {
                let v = -out.y[rows + k];
                states[if v <= 0.0 {
                    0
                } else if v >= c.cap {
                    2
                } else {
                    1
                }] += 1;
            }
        }
    }
    // The cases exercise every state: rows slack, enforced and capped.
    assert!(states.iter().all(|&n| n > 10), "states {states:?}");
    eprintln!("soft-row states (slack, enforced, capped): {states:?}");
}
