//! Random SO-shaped problems: muscles (weighted, [0, 1] or [0.01, 1]
//! bounds) each spanning a run of 1-4 consecutive coordinate rows,
//! unbounded reserves, free constraint forces, and random inequality rows.

use msk_so::{Problem, ProblemBuilder};

use super::Rng;

/// How many of each kind of variable and row.
pub struct Shape {
    /// Muscles.
    pub muscles: usize,
    /// Unbounded reserves, one row each (round robin).
    pub reserves: usize,
    /// Free variables (constraint forces) on about 40 % of the rows.
    pub free: usize,
    /// Equality rows.
    pub rows: usize,
}

/// 60 muscles on 12 rows, nothing else.
pub const PLAIN: Shape = Shape {
    muscles: 60,
    reserves: 0,
    free: 0,
    rows: 12,
};

/// 80 muscles, 6 reserves and 6 constraint forces on 15 rows.
pub const MIXED: Shape = Shape {
    muscles: 80,
    reserves: 6,
    free: 6,
    rows: 15,
};

/// A builder holding the shape's equality rows and variables, the values
/// of its equality entries in declaration order, and a target `x0` (a
/// muscle's from `muscle_target`, drawn right after its weight).
pub fn random_pattern(
    shape: &Shape,
    rng: &mut Rng,
    mut muscle_target: impl FnMut(&mut Rng) -> f64,
) -> (ProblemBuilder, Vec<f64>, Vec<f64>) {
    let mut b = ProblemBuilder::new(2.0);
    for r in 0..shape.rows {
        b.add_eq_row(format!("q{r}"));
    }
    let mut eq = Vec::new();
    let mut x0 = Vec::new();
    for i in 0..shape.muscles {
        let lo = if i % 5 == 0 { 0.01 } else { 0.0 };
        let v = b.add_weighted_activation(format!("m{i}"), [lo, 1.0], rng.range(0.5, 2.0));
        x0.push(muscle_target(rng));
        let start = (rng.uniform() * shape.rows as f64) as usize;
        let span = 1 + (rng.uniform() * 4.0) as usize;
        for r in start..(start + span).min(shape.rows) {
            b.eq_entry(r, v);
            let f0 = rng.range(100.0, 2000.0);
            let arm = rng.range(0.01, 0.06) * if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
            eq.push(arm * f0);
        }
    }
    for k in 0..shape.reserves {
        let v = b.add_activation(format!("reserve{k}"), [f64::NEG_INFINITY, f64::INFINITY]);
        x0.push(rng.range(-1.0, 1.0));
        b.eq_entry(k % shape.rows, v);
        eq.push(rng.range(1.0, 10.0));
    }
    for k in 0..shape.free {
        let v = b.add_free(format!("lambda{k}"));
        x0.push(rng.range(-50.0, 50.0));
        for r in 0..shape.rows {
            if rng.uniform() < 0.4 {
                b.eq_entry(r, v);
                eq.push(rng.range(-1.0, 1.0));
            }
        }
    }
    (b, eq, x0)
}

/// Add `rows` inequality rows `g0..` on the first `columns` variables,
/// each entry present with probability `density` and valued uniformly in
/// `values`; returns the entries `(row, variable, value)` in declaration
/// order.
pub fn random_ineq_rows(
    b: &mut ProblemBuilder,
    rows: usize,
    columns: usize,
    density: f64,
    values: [f64; 2],
    rng: &mut Rng,
) -> Vec<(usize, usize, f64)> {
    let mut out = Vec::new();
    for r in 0..rows {
        b.add_ineq_row(format!("g{r}"));
        for j in 0..columns {
            if rng.uniform() < density {
                b.ineq_entry(r, j);
                out.push((r, j, rng.range(values[0], values[1])));
            }
        }
    }
    out
}

/// `x` clamped to each variable's bounds.
pub fn clamped(p: &Problem, x: &[f64]) -> Vec<f64> {
    p.vars
        .iter()
        .zip(x)
        .map(|(v, x)| x.clamp(v.lower, v.upper))
        .collect()
}
