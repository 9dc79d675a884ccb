//! IPOPT's iteration summary (`OrigIterationOutput`), one line per
//! iteration, printed as IPOPT prints it so that a replay can be compared
//! with a log of OpenSim's (`file_print_level` 5 in an `ipopt.opt`).

use super::{Nlp, Solver};

/// One line of IPOPT's iteration summary (`OrigIterationOutput`).
#[derive(Debug, Clone, PartialEq)]
pub struct IterLog {
    /// Iteration number.
    pub iter: usize,
    /// Objective.
    pub objective: f64,
    /// Constraint violation (max norm).
    pub inf_pr: f64,
    /// Dual infeasibility (max norm).
    pub inf_du: f64,
    /// Barrier parameter.
    pub mu: f64,
    /// Max norm of the last primal step.
    pub d_norm: f64,
    /// Hessian perturbation (0: none).
    pub regu: f64,
    /// Dual step size.
    pub alpha_du: f64,
    /// Primal step size.
    pub alpha_pr: f64,
    /// Kind of accepted step (`f`, `h`, ...).
    pub alpha_char: char,
    /// Trial points in the line search.
    pub ls: usize,
    /// IPOPT's info string (mode switches, multiplier updates, ...).
    pub info: String,
}

impl std::fmt::Display for IterLog {
    /// IPOPT's `"%4d %14.7e %7.2e %7.2e %5.1f %7.2e %5s %7.2e %7.2e%c%3d %s"`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let regu = if self.regu == 0.0 {
            "   - ".to_string()
        } else {
            format!("{:5.1}", self.regu.log10())
        };
        write!(
            f,
            "{:4} {:>14} {:>7} {:>7} {:5.1} {:>7} {:>5} {:>7} {:>7}{}{:3} {}",
            self.iter,
            c_exp(self.objective, 7),
            c_exp(self.inf_pr, 2),
            c_exp(self.inf_du, 2),
            self.mu.log10(),
            c_exp(self.d_norm, 2),
            regu,
            c_exp(self.alpha_du, 2),
            c_exp(self.alpha_pr, 2),
            self.alpha_char,
            self.ls,
            self.info
        )
    }
}

/// C's `%.{prec}e`: at least two exponent digits.
pub(crate) fn c_exp(v: f64, prec: usize) -> String {
    let s = format!("{v:.prec$e}");
    match s.split_once('e') {
        Some((mantissa, e)) => {
            let (sign, digits) = match e.strip_prefix('-') {
                Some(d) => ('-', d),
                None => ('+', e),
            };
            format!("{mantissa}e{sign}{digits:0>2}")
        }
        None => s,
    }
}

impl<P: Nlp> Solver<'_, P> {
    /// Record the summary line of the current iterate.
    pub(crate) fn output_iteration(&mut self) {
        let d_norm = self.delta.as_ref().map_or(0.0, |d| d.x.amax());
        self.log.push(IterLog {
            iter: self.iter,
            objective: self.curr_ev.f,
            inf_pr: self.curr_ev.c.amax(),
            inf_du: self.curr_dual_infeasibility_max(),
            mu: self.mu,
            d_norm,
            regu: self.info.regu_x,
            alpha_du: self.info.alpha_dual,
            alpha_pr: self.info.alpha_primal,
            alpha_char: if self.info.alpha_char == '\0' {
                ' '
            } else {
                self.info.alpha_char
            },
            ls: self.info.ls_count,
            info: self.info.string.clone(),
        });
    }
}
