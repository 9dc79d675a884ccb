//! The static-optimization problem: a fixed sparsity pattern per model and
//! the values that change per frame.
//!
//! ```text
//! minimize    sum_i w_i |a_i|^p  +  sum_k c_k s_k
//! subject to  A x  = b          (one row per free coordinate)
//!             G x <= h          (rows appended by extensions, e.g. scso)
//!             lower <= x <= upper
//! ```
//! `x` holds activations `a` (cost `w |a|^p`), free variables (zero cost,
//! unbounded: closed-chain constraint forces) and slack variables (linear
//! cost `c`, own bounds). The pattern (which entries of `A` and `G` can be
//! non-zero) is declared once with [`ProblemBuilder`]; every frame fills a
//! [`FrameData`] of the same shape, so solvers keep their symbolic work and
//! nothing is allocated per frame.

use crate::error::SoError;

/// What a variable stands for, which decides its cost.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarKind {
    /// Actuator activation: cost `weight * |x|^p`.
    Activation,
    /// Free variable with zero cost (e.g. a constraint reaction component).
    Free,
    /// Slack: linear cost `linear_cost * x`.
    Slack,
}

/// One optimization variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Name (actuator name, or constraint and component).
    pub name: String,
    /// Kind.
    pub kind: VarKind,
    /// Lower bound (may be `-inf`).
    pub lower: f64,
    /// Upper bound (may be `+inf`).
    pub upper: f64,
    /// Cost weight of an activation; linear cost of a slack; 0 for free.
    pub cost: f64,
}

/// Handle of a structural non-zero of `A` or `G`: its index in
/// [`FrameData::eq`] or [`FrameData::ineq`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Entry(pub usize);

/// A sparse pattern stored by column, with the map from entry handles
/// (declaration order) to positions in the column-sorted storage.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Pattern {
    /// Column pointers (length n + 1).
    pub colptr: Vec<usize>,
    /// Row of each stored non-zero, sorted within a column.
    pub rowval: Vec<usize>,
    /// Entry handle of each stored non-zero.
    pub entry: Vec<usize>,
}

impl Pattern {
    fn from_entries(n: usize, entries: &[(usize, usize)]) -> Self {
        let mut order: Vec<usize> = (0..entries.len()).collect();
        order.sort_by_key(|&k| (entries[k].1, entries[k].0));
        let mut colptr = vec![0; n + 1];
        for &(_, c) in entries {
            colptr[c + 1] += 1;
        }
        for c in 0..n {
            colptr[c + 1] += colptr[c];
        }
        Self {
            colptr,
            rowval: order.iter().map(|&k| entries[k].0).collect(),
            entry: order,
        }
    }

    /// Stored non-zeros of column `j`: `(row, entry handle)`.
    pub fn column(&self, j: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        let r = self.colptr[j]..self.colptr[j + 1];
        self.rowval[r.clone()]
            .iter()
            .copied()
            .zip(self.entry[r].iter().copied())
    }
}

/// Declares the variables, rows and structural non-zeros once per model.
#[derive(Debug, Clone)]
pub struct ProblemBuilder {
    exponent: f64,
    vars: Vec<Variable>,
    eq_rows: Vec<String>,
    ineq_rows: Vec<String>,
    eq_entries: Vec<(usize, usize)>,
    ineq_entries: Vec<(usize, usize)>,
}

impl ProblemBuilder {
    /// An empty problem whose activations cost `|a|^exponent`.
    pub fn new(exponent: f64) -> Self {
        Self {
            exponent,
            vars: Vec::new(),
            eq_rows: Vec::new(),
            ineq_rows: Vec::new(),
            eq_entries: Vec::new(),
            ineq_entries: Vec::new(),
        }
    }

    /// Add an equality row (a free coordinate); returns its index.
    pub fn add_eq_row(&mut self, name: impl Into<String>) -> usize {
        self.eq_rows.push(name.into());
        self.eq_rows.len() - 1
    }

    /// Add an inequality row `g x <= h`; returns its index.
    pub fn add_ineq_row(&mut self, name: impl Into<String>) -> usize {
        self.ineq_rows.push(name.into());
        self.ineq_rows.len() - 1
    }

    fn push(&mut self, var: Variable) -> usize {
        self.vars.push(var);
        self.vars.len() - 1
    }

    /// Add an activation with control bounds and cost weight 1.
    pub fn add_activation(&mut self, name: impl Into<String>, bounds: [f64; 2]) -> usize {
        self.add_weighted_activation(name, bounds, 1.0)
    }

    /// Add an activation costing `weight * |a|^p`.
    pub fn add_weighted_activation(
        &mut self,
        name: impl Into<String>,
        bounds: [f64; 2],
        weight: f64,
    ) -> usize {
        self.push(Variable {
            name: name.into(),
            kind: VarKind::Activation,
            lower: bounds[0],
            upper: bounds[1],
            cost: weight,
        })
    }

    /// Add an unbounded variable with zero cost.
    pub fn add_free(&mut self, name: impl Into<String>) -> usize {
        self.push(Variable {
            name: name.into(),
            kind: VarKind::Free,
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            cost: 0.0,
        })
    }

    /// Declare `problem`'s variables, in its order (kinds, bounds, costs
    /// and names), to build a problem that extends or rearranges its rows.
    pub fn add_vars_of(&mut self, problem: &Problem) {
        for v in &problem.vars {
            match v.kind {
                VarKind::Activation => {
                    self.add_weighted_activation(v.name.clone(), [v.lower, v.upper], v.cost)
                }
                VarKind::Slack => self.add_slack(v.name.clone(), [v.lower, v.upper], v.cost),
                VarKind::Free => self.add_free(v.name.clone()),
            };
        }
    }

    /// Add a slack variable with bounds and a linear cost.
    pub fn add_slack(&mut self, name: impl Into<String>, bounds: [f64; 2], cost: f64) -> usize {
        self.push(Variable {
            name: name.into(),
            kind: VarKind::Slack,
            lower: bounds[0],
            upper: bounds[1],
            cost,
        })
    }

    /// Declare that `A[row, var]` may be non-zero.
    pub fn eq_entry(&mut self, row: usize, var: usize) -> Entry {
        self.eq_entries.push((row, var));
        Entry(self.eq_entries.len() - 1)
    }

    /// Declare that `G[row, var]` may be non-zero.
    pub fn ineq_entry(&mut self, row: usize, var: usize) -> Entry {
        self.ineq_entries.push((row, var));
        Entry(self.ineq_entries.len() - 1)
    }

    /// Check the declarations and freeze the pattern.
    pub fn build(self) -> Result<Problem, SoError> {
        let n = self.vars.len();
        if !(self.exponent >= 1.0 && self.exponent.is_finite()) {
            return Err(SoError::Problem(format!(
                "activation exponent {} must be a finite number >= 1",
                self.exponent
            )));
        }
        for v in &self.vars {
            if v.lower.is_nan() || v.upper.is_nan() || v.lower > v.upper {
                return Err(SoError::Problem(format!(
                    "variable {:?}: bounds [{}, {}] are not an interval",
                    v.name, v.lower, v.upper
                )));
            }
            if v.kind == VarKind::Activation && !(v.cost > 0.0 && v.cost.is_finite()) {
                return Err(SoError::Problem(format!(
                    "activation {:?}: cost weight {} must be positive",
                    v.name, v.cost
                )));
            }
        }
        for (what, rows, entries) in [
            ("equality", self.eq_rows.len(), &self.eq_entries),
            ("inequality", self.ineq_rows.len(), &self.ineq_entries),
        ] {
            let mut seen = std::collections::HashSet::new();
            for &(r, c) in entries.iter() {
                if r >= rows || c >= n {
                    return Err(SoError::Problem(format!(
                        "{what} entry ({r}, {c}) outside {rows} rows x {n} variables"
                    )));
                }
                if !seen.insert((r, c)) {
                    return Err(SoError::Problem(format!(
                        "{what} entry ({r}, {}) declared twice",
                        self.vars[c].name
                    )));
                }
            }
        }
        Ok(Problem {
            exponent: self.exponent,
            eq: Pattern::from_entries(n, &self.eq_entries),
            ineq: Pattern::from_entries(n, &self.ineq_entries),
            vars: self.vars,
            eq_rows: self.eq_rows,
            ineq_rows: self.ineq_rows,
        })
    }
}

/// A frozen problem pattern, shared by all frames and threads.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Activation exponent p.
    pub exponent: f64,
    /// Variables in declaration order.
    pub vars: Vec<Variable>,
    /// Equality row names.
    pub eq_rows: Vec<String>,
    /// Inequality row names.
    pub ineq_rows: Vec<String>,
    /// Pattern of `A`.
    pub eq: Pattern,
    /// Pattern of `G`.
    pub ineq: Pattern,
}

impl Problem {
    /// Number of variables.
    pub fn n(&self) -> usize {
        self.vars.len()
    }

    /// An all-zero frame of this shape.
    pub fn frame(&self) -> FrameData {
        FrameData {
            eq: vec![0.0; self.eq.rowval.len()],
            b: vec![0.0; self.eq_rows.len()],
            ineq: vec![0.0; self.ineq.rowval.len()],
            h: vec![0.0; self.ineq_rows.len()],
        }
    }

    /// `A x` into `out` (length = equality rows).
    pub fn eq_product(&self, frame: &FrameData, x: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for (j, &xj) in x.iter().enumerate().take(self.n()) {
            for (r, e) in self.eq.column(j) {
                out[r] += frame.eq[e] * xj;
            }
        }
    }

    /// The same problem with two non-negative slacks on every equality row
    /// (`A x + s+ - s- = b`), each costing `penalty` per unit: always
    /// feasible when the bounds are, and its solution is the least-violating
    /// one (weighted L1) when `penalty` exceeds every multiplier.
    pub fn relaxed(&self, penalty: f64) -> Result<(Problem, usize), SoError> {
        let mut b = ProblemBuilder {
            exponent: self.exponent,
            vars: self.vars.clone(),
            eq_rows: self.eq_rows.clone(),
            ineq_rows: self.ineq_rows.clone(),
            eq_entries: self.eq.entries(),
            ineq_entries: self.ineq.entries(),
        };
        let first = b.vars.len();
        for r in 0..self.eq_rows.len() {
            let name = &self.eq_rows[r];
            let plus = b.add_slack(format!("{name}_excess"), [0.0, f64::INFINITY], penalty);
            let minus = b.add_slack(format!("{name}_deficit"), [0.0, f64::INFINITY], penalty);
            b.eq_entry(r, plus);
            b.eq_entry(r, minus);
        }
        Ok((b.build()?, first))
    }
}

impl Pattern {
    /// `(row, column)` of every entry in declaration order.
    pub(crate) fn entries(&self) -> Vec<(usize, usize)> {
        let mut out = vec![(0, 0); self.rowval.len()];
        for j in 0..self.colptr.len().saturating_sub(1) {
            for (r, e) in self.column(j) {
                out[e] = (r, j);
            }
        }
        out
    }
}

/// The values of one frame: entries of `A` and `G` by [`Entry`] handle and
/// the right-hand sides.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameData {
    /// Values of `A` by entry handle.
    pub eq: Vec<f64>,
    /// Right-hand side of the equality rows.
    pub b: Vec<f64>,
    /// Values of `G` by entry handle.
    pub ineq: Vec<f64>,
    /// Right-hand side of the inequality rows.
    pub h: Vec<f64>,
}

impl FrameData {
    /// Set an entry of `A`.
    pub fn set_eq(&mut self, e: Entry, value: f64) {
        self.eq[e.0] = value;
    }

    /// Set an entry of `G`.
    pub fn set_ineq(&mut self, e: Entry, value: f64) {
        self.ineq[e.0] = value;
    }
}

/// How a solver ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolverStatus {
    /// Converged to the requested tolerance.
    Solved,
    /// The constraints cannot be satisfied.
    PrimalInfeasible,
    /// The iteration limit was reached.
    MaxIterations,
    /// Anything else (numerical trouble, unbounded).
    Failed,
}

/// A solver's answer: primal values and the multipliers of the KKT
/// conditions `D x + q - A'y + G'v - z_lower + z_upper = 0` (for p = 2).
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// Variables.
    pub x: Vec<f64>,
    /// Equality multipliers.
    pub y: Vec<f64>,
    /// Inequality multipliers (>= 0).
    pub v: Vec<f64>,
    /// Lower-bound multipliers (>= 0; 0 where the bound is infinite).
    pub z_lower: Vec<f64>,
    /// Upper-bound multipliers (>= 0).
    pub z_upper: Vec<f64>,
    /// Status.
    pub status: SolverStatus,
    /// Iterations used.
    pub iterations: u32,
}

impl Solution {
    /// A zeroed solution for `problem`.
    pub fn new(problem: &Problem) -> Self {
        let n = problem.n();
        Self {
            x: vec![0.0; n],
            y: vec![0.0; problem.eq_rows.len()],
            v: vec![0.0; problem.ineq_rows.len()],
            z_lower: vec![0.0; n],
            z_upper: vec![0.0; n],
            status: SolverStatus::Failed,
            iterations: 0,
        }
    }
}

/// A solver bound to one problem pattern; each thread owns its own.
pub trait Solver {
    /// Solve one frame into `out` (sized by [`Solution::new`]).
    fn solve(&mut self, frame: &FrameData, out: &mut Solution) -> Result<(), SoError>;

    /// Forget any start kept from earlier frames: the next solve starts
    /// cold (solvers without warm starts ignore this).
    fn reset(&mut self) {}

    /// Start the next solve from these equality (`y`) and inequality
    /// (`v`) multipliers, e.g. another problem's solution of the same
    /// frame (solvers without warm starts ignore this).
    fn warm_start(&mut self, _y: &[f64], _v: &[f64]) {}
}
