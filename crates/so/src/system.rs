//! Static optimization in generalized-force terms, independent of where the
//! numbers come from: the layer both a model and a hand-written problem
//! (the thesis problem sets, benchmarks) go through.
//!
//! One equality row per free coordinate k:
//! `sum_i r_ik F_opt,i a_i + sum_c J_ck lambda_c = tau_k`, with `r` the
//! actuator's moment arm (or 1 for a CoordinateActuator on k), `F_opt` its
//! optimal force, `lambda` constraint-force components (free variables) and
//! `tau` the inverse-dynamics generalized force the actuators must supply.

use crate::error::SoError;
use crate::problem::{Entry, FrameData, Problem, ProblemBuilder};

/// Handle of an actuator or constraint-force column in an [`SoSystem`].
#[derive(Debug, Clone)]
struct Column {
    var: usize,
    rows: Vec<usize>,
    entries: Vec<Entry>,
}

/// Builds an [`SoSystem`]; extensions reach the underlying
/// [`ProblemBuilder`] through [`SoSystemBuilder::problem_builder`] to add
/// inequality rows and slack variables.
pub struct SoSystemBuilder {
    builder: ProblemBuilder,
    n_rows: usize,
    actuators: Vec<Column>,
    constraints: Vec<Column>,
}

impl SoSystemBuilder {
    /// One equality row per name in `coordinates`; cost `|a|^exponent`.
    pub fn new<S: AsRef<str>>(coordinates: &[S], exponent: f64) -> Self {
        let mut builder = ProblemBuilder::new(exponent);
        for c in coordinates {
            builder.add_eq_row(c.as_ref());
        }
        Self {
            builder,
            n_rows: coordinates.len(),
            actuators: Vec::new(),
            constraints: Vec::new(),
        }
    }

    fn column(&mut self, var: usize, rows: &[usize]) -> Result<Column, SoError> {
        if let Some(&r) = rows.iter().find(|&&r| r >= self.n_rows) {
            return Err(SoError::Problem(format!(
                "row {r} outside the {} coordinate rows",
                self.n_rows
            )));
        }
        let entries = rows
            .iter()
            .map(|&r| self.builder.eq_entry(r, var))
            .collect();
        Ok(Column {
            var,
            rows: rows.to_vec(),
            entries,
        })
    }

    /// An actuator with control bounds and cost weight, acting on the
    /// coordinate rows `rows` (its structural moment-arm pattern); returns
    /// its actuator index.
    pub fn add_actuator(
        &mut self,
        name: &str,
        bounds: [f64; 2],
        weight: f64,
        rows: &[usize],
    ) -> Result<usize, SoError> {
        let var = self.builder.add_weighted_activation(name, bounds, weight);
        let c = self.column(var, rows)?;
        self.actuators.push(c);
        Ok(self.actuators.len() - 1)
    }

    /// A constraint-force component (free, zero cost) acting on `rows`;
    /// returns its constraint index.
    pub fn add_constraint_force(&mut self, name: &str, rows: &[usize]) -> Result<usize, SoError> {
        let var = self.builder.add_free(name);
        let c = self.column(var, rows)?;
        self.constraints.push(c);
        Ok(self.constraints.len() - 1)
    }

    /// The underlying builder, for inequality rows and slacks.
    pub fn problem_builder(&mut self) -> &mut ProblemBuilder {
        &mut self.builder
    }

    /// Freeze the pattern.
    pub fn build(self) -> Result<SoSystem, SoError> {
        Ok(SoSystem {
            problem: self.builder.build()?,
            actuators: self.actuators,
            constraints: self.constraints,
        })
    }
}

/// A frozen static-optimization system.
#[derive(Debug, Clone)]
pub struct SoSystem {
    problem: Problem,
    actuators: Vec<Column>,
    constraints: Vec<Column>,
}

impl SoSystem {
    /// The optimization problem.
    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    /// Number of actuators.
    pub fn n_actuators(&self) -> usize {
        self.actuators.len()
    }

    /// Variable index of actuator `i`.
    pub fn actuator_var(&self, i: usize) -> usize {
        self.actuators[i].var
    }

    /// Variable index of constraint-force component `c`.
    pub fn constraint_var(&self, c: usize) -> usize {
        self.constraints[c].var
    }

    /// Coordinate rows of actuator `i`, in the order
    /// [`SoSystem::set_actuator`] expects its moment arms.
    pub fn actuator_rows(&self, i: usize) -> &[usize] {
        &self.actuators[i].rows
    }

    /// Coordinate rows of constraint-force component `c`.
    pub fn constraint_rows(&self, c: usize) -> &[usize] {
        &self.constraints[c].rows
    }

    /// Actuator `i`'s column: `moment_arms[k] * optimal_force` on row
    /// `actuator_rows(i)[k]`.
    pub fn set_actuator(
        &self,
        frame: &mut FrameData,
        i: usize,
        moment_arms: &[f64],
        optimal_force: f64,
    ) {
        for (e, r) in self.actuators[i].entries.iter().zip(moment_arms) {
            frame.set_eq(*e, r * optimal_force);
        }
    }

    /// Actuator `i`'s column from a dense per-coordinate moment-arm vector.
    pub fn set_actuator_dense(
        &self,
        frame: &mut FrameData,
        i: usize,
        moment_arms: &[f64],
        optimal_force: f64,
    ) {
        let a = &self.actuators[i];
        for (e, &r) in a.entries.iter().zip(&a.rows) {
            frame.set_eq(*e, moment_arms[r] * optimal_force);
        }
    }

    /// Constraint-force component `c`'s column (`J_c` on its rows).
    pub fn set_constraint(&self, frame: &mut FrameData, c: usize, jacobian: &[f64]) {
        for (e, v) in self.constraints[c].entries.iter().zip(jacobian) {
            frame.set_eq(*e, *v);
        }
    }

    /// The generalized forces the actuators must supply (one per row).
    pub fn set_generalized_forces(&self, frame: &mut FrameData, tau: &[f64]) {
        frame.b.copy_from_slice(tau);
    }
}
