//! L-BFGS-B as SimTKmath runs it (`LBFGSBOptimizer`, `lbfgsb.cpp`).
//!
//! Simbody's Assembler hands an assembly with bounds and no constraints to
//! this optimizer: Byrd, Lu, Nocedal and Zhu's L-BFGS-B 2.1 (the ITK f2c
//! translation) with Sherman's changes. This is our own Rust code
//! following the same steps, so that the iterates and the stopping point
//! are the same:
//!
//! - the generalized Cauchy point along the projected steepest-descent
//!   path (`cauchy`, breakpoints in increasing order, with the
//!   `f'' >= eps f''_0` safeguard), the subspace minimisation over the
//!   variables free at that point and the 2.1 backtrack into the box
//!   (`subsm`), the line search of Moré and Thuente (`dcsrch`/`dcstep`,
//!   ftol 1e-3, gtol 0.9, xtol 0.1) with the first step and the largest
//!   step of `lnsrlb`, the update skip `s'y <= eps (-g's)`, and the
//!   restarts after a failed line search;
//! - Sherman's projected-gradient measure (`projgr`): the largest
//!   `|P(x - g) - x|_i max(1, |x_i|) / max(0.1, |f|)`, so `pgtol` is a
//!   relative test; and the relative-reduction test
//!   `f_old - f <= factr eps max(|f_old|, |f|, 1)` with `eps = 2^-52`.
//!
//! One difference of form, not of mathematics: the limited-memory matrix
//! `B` is kept dense (`theta I` updated by BFGS with the stored pairs,
//! which equals the compact form `theta I - W M W^T`), because the
//! assemblies solved here have a few dozen unknowns. Products with `B`
//! therefore round differently from the compact-form code in the last
//! bits only.

use msk_mechanics::dense::{cholesky, cholesky_solve};

mod line_search;

use line_search::{LineSearch, SearchStatus};

/// Machine epsilon as `dpmeps` finds it on IEEE doubles with rounding to
/// nearest (the smallest power of two with `1 + eps != 1`).
pub const EPSMCH: f64 = f64::EPSILON;

/// Settings (SimTKmath's defaults for the Assembler: history 50,
/// `factr` 1e7; `pgtol` is the Assembler's accuracy).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Number of correction pairs kept.
    pub history: usize,
    /// Relative reduction tolerance factor (`factr * eps`).
    pub factr: f64,
    /// Projected-gradient tolerance.
    pub pgtol: f64,
    /// Safety limit on iterations (SimTKmath's L-BFGS-B has none).
    pub max_iterations: usize,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            history: 50,
            factr: 1e7,
            pgtol: 1e-4,
            max_iterations: 10_000,
        }
    }
}

/// Why the iteration stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// `CONVERGENCE: NORM OF PROJECTED GRADIENT <= PGTOL`.
    ProjectedGradient,
    /// `CONVERGENCE: REL_REDUCTION_OF_F <= FACTR*EPSMCH`.
    RelativeReduction,
    /// `ABNORMAL_TERMINATION_IN_LNSRCH` (the point is the last accepted one).
    LineSearchFailed,
    /// The safety iteration limit.
    IterationLimit,
}

/// Outcome of [`minimize`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Report {
    /// Why it stopped.
    pub termination: Termination,
    /// Iterations (accepted line searches).
    pub iterations: usize,
    /// Objective and gradient evaluations.
    pub evaluations: usize,
    /// Objective at the returned point.
    pub f: f64,
    /// Projected-gradient measure at the returned point.
    pub projected_gradient: f64,
    /// Updates skipped for lack of curvature.
    pub skipped_updates: usize,
    /// Memory resets (failed line searches or factorisations).
    pub restarts: usize,
}

/// A smooth objective: returns `f(x)` and writes its gradient into `g`.
pub trait Objective {
    /// Value and gradient at `x`.
    fn evaluate(&mut self, x: &[f64], g: &mut [f64]) -> f64;
}

/// Bound kind per variable, as `nbd`: 0 none, 1 lower, 2 both, 3 upper.
fn bound_kind(l: f64, u: f64) -> u8 {
    match (l == f64::NEG_INFINITY, u == f64::INFINITY) {
        (true, true) => 0,
        (false, true) => 1,
        (false, false) => 2,
        (true, false) => 3,
    }
}

/// Workspace sized once for `n` unknowns and `history` pairs.
struct Work {
    n: usize,
    nbd: Vec<u8>,
    iwhere: Vec<i8>,
    b: Vec<f64>,
    s: Vec<Vec<f64>>,
    y: Vec<Vec<f64>>,
    spare: Vec<Vec<f64>>,
    theta: f64,
    z: Vec<f64>,
    d: Vec<f64>,
    t: Vec<f64>,
    r: Vec<f64>,
    zc: Vec<f64>,
    bv: Vec<f64>,
    free: Vec<usize>,
    a: Vec<f64>,
    rhs: Vec<f64>,
    order: Vec<(f64, usize)>,
}

impl Work {
    fn new(n: usize, history: usize, l: &[f64], u: &[f64]) -> Self {
        let big = n.max(history);
        Self {
            n,
            nbd: l.iter().zip(u).map(|(&l, &u)| bound_kind(l, u)).collect(),
            iwhere: vec![0; n],
            b: vec![0.0; n * n],
            s: Vec::with_capacity(history),
            y: Vec::with_capacity(history),
            spare: Vec::new(),
            theta: 1.0,
            z: vec![0.0; n],
            d: vec![0.0; n],
            t: vec![0.0; n],
            r: vec![0.0; n],
            zc: vec![0.0; n],
            bv: vec![0.0; n],
            free: Vec::with_capacity(n),
            a: vec![0.0; big * big],
            rhs: vec![0.0; n],
            order: Vec::with_capacity(n),
        }
    }

    /// Forget the correction pairs (`col = 0, theta = 1`).
    fn reset_memory(&mut self) {
        self.spare.append(&mut self.s);
        self.spare.append(&mut self.y);
        self.theta = 1.0;
        self.rebuild_b();
    }

    /// Store `s = d`, `y = r` as the newest pair, dropping the oldest when
    /// `history` pairs are kept (`matupd`); buffers are recycled.
    fn push_pair(&mut self, history: usize) {
        if self.s.len() == history {
            let s = self.s.remove(0);
            let y = self.y.remove(0);
            self.spare.push(s);
            self.spare.push(y);
        }
        let n = self.n;
        let mut s = self.spare.pop().unwrap_or_else(|| vec![0.0; n]);
        let mut y = self.spare.pop().unwrap_or_else(|| vec![0.0; n]);
        s.copy_from_slice(&self.d);
        y.copy_from_slice(&self.r);
        self.s.push(s);
        self.y.push(y);
    }

    /// `B = theta I` updated by BFGS with the stored pairs, oldest first.
    fn rebuild_b(&mut self) {
        let n = self.n;
        self.b.fill(0.0);
        for i in 0..n {
            self.b[i * n + i] = self.theta;
        }
        for (s, y) in self.s.iter().zip(&self.y) {
            // bv = B s
            for i in 0..n {
                self.bv[i] = (0..n).map(|j| self.b[i * n + j] * s[j]).sum();
            }
            let sbs: f64 = s.iter().zip(&self.bv).map(|(a, b)| a * b).sum();
            let sy: f64 = s.iter().zip(y).map(|(a, b)| a * b).sum();
            for i in 0..n {
                for j in 0..n {
                    self.b[i * n + j] += y[i] * y[j] / sy - self.bv[i] * self.bv[j] / sbs;
                }
            }
        }
    }

    /// `v^T B w`.
    fn bform(&self, v: &[f64], w: &[f64]) -> f64 {
        let n = self.n;
        (0..n)
            .map(|i| v[i] * (0..n).map(|j| self.b[i * n + j] * w[j]).sum::<f64>())
            .sum()
    }

    /// Generalized Cauchy point into `z`, updating `iwhere` (`cauchy`).
    fn cauchy(&mut self, x: &[f64], l: &[f64], u: &[f64], g: &[f64], sbgnrm: f64) {
        let n = self.n;
        self.z.copy_from_slice(x);
        if sbgnrm <= 0.0 {
            return;
        }
        let mut bnded = true;
        let mut nfree = n;
        let mut f1 = 0.0;
        self.order.clear();
        for i in 0..n {
            let neggi = -g[i];
            let nbd = self.nbd[i];
            let (mut tl, mut tu) = (0.0, 0.0);
            if self.iwhere[i] != 3 && self.iwhere[i] != -1 {
                if nbd <= 2 {
                    tl = x[i] - l[i];
                }
                if nbd >= 2 {
                    tu = u[i] - x[i];
                }
                let xlower = nbd <= 2 && tl <= 0.0;
                let xupper = nbd >= 2 && tu <= 0.0;
                self.iwhere[i] = 0;
                if xlower {
                    if neggi <= 0.0 {
                        self.iwhere[i] = 1;
                    }
                } else if xupper {
                    if neggi >= 0.0 {
                        self.iwhere[i] = 2;
                    }
                } else if neggi.abs() <= 0.0 {
                    self.iwhere[i] = -3;
                }
            }
            if self.iwhere[i] != 0 && self.iwhere[i] != -1 {
                self.d[i] = 0.0;
                continue;
            }
            self.d[i] = neggi;
            f1 -= neggi * neggi;
            if nbd <= 2 && nbd != 0 && neggi < 0.0 {
                self.order.push((tl / -neggi, i));
            } else if nbd >= 2 && neggi > 0.0 {
                self.order.push((tu / neggi, i));
            } else {
                nfree -= 1;
                if neggi.abs() > 0.0 {
                    bnded = false;
                }
            }
        }
        let nbreak = self.order.len();
        if nbreak == 0 && nfree == n {
            return;
        }
        let f2_org = -self.theta * f1;
        let mut f2 = self.bform(&self.d, &self.d);
        let mut dtm = -f1 / f2;
        let mut tsum = 0.0;
        // zc: the point on the path minus x (fixed components at their bounds).
        self.zc.fill(0.0);
        // The heap of `hpsolb` releases breakpoints smallest first.
        self.order
            .sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap_or(std::cmp::Ordering::Equal));
        let mut tj = 0.0;
        let mut reached_all = false;
        let mut k = 0;
        while k < nbreak {
            let tj0 = tj;
            let (tb, ibp) = self.order[k];
            tj = tb;
            let dt = tj - tj0;
            if dtm < dt {
                break;
            }
            tsum += dt;
            k += 1;
            let nleft = nbreak - k;
            for i in 0..n {
                self.zc[i] += dt * self.d[i];
            }
            let dibp = self.d[ibp];
            self.d[ibp] = 0.0;
            if dibp > 0.0 {
                self.zc[ibp] = u[ibp] - x[ibp];
                self.z[ibp] = u[ibp];
                self.iwhere[ibp] = 2;
            } else {
                self.zc[ibp] = l[ibp] - x[ibp];
                self.z[ibp] = l[ibp];
                self.iwhere[ibp] = 1;
            }
            if nleft == 0 && nbreak == n {
                reached_all = true;
                break;
            }
            // Slope and curvature of the model along the new direction.
            let gd: f64 = g.iter().zip(&self.d).map(|(a, b)| a * b).sum();
            f1 = gd + self.bform(&self.d, &self.zc);
            f2 = self.bform(&self.d, &self.d).max(EPSMCH * f2_org);
            if nleft > 0 {
                dtm = -f1 / f2;
            } else if bnded {
                dtm = 0.0;
            } else {
                dtm = -f1 / f2;
            }
        }
        if !reached_all {
            let dtm = dtm.max(0.0);
            tsum += dtm;
            for i in 0..n {
                self.z[i] += tsum * self.d[i];
            }
        }
    }

    /// Subspace minimisation from the Cauchy point `z` over the variables
    /// free there, then the backtrack into the box (`cmprlb` + `subsm`).
    /// False if the reduced matrix is not positive definite.
    fn subspace(&mut self, x: &[f64], l: &[f64], u: &[f64], g: &[f64]) -> bool {
        let n = self.n;
        self.free.clear();
        self.free.extend((0..n).filter(|&i| self.iwhere[i] <= 0));
        let nf = self.free.len();
        if nf == 0 || self.s.is_empty() {
            return true;
        }
        for ((zc, z), xi) in self.zc.iter_mut().zip(&self.z).zip(x) {
            *zc = z - xi;
        }
        for (a, &i) in self.free.iter().enumerate() {
            let bz: f64 = (0..n).map(|j| self.b[i * n + j] * self.zc[j]).sum();
            self.rhs[a] = -(g[i] + bz);
            for (c, &j) in self.free.iter().enumerate() {
                self.a[a * nf + c] = self.b[i * n + j];
            }
        }
        if !cholesky(&mut self.a[..nf * nf], nf) {
            return false;
        }
        cholesky_solve(&self.a[..nf * nf], nf, &mut self.rhs[..nf]);
        // The 2.1 backtrack: the largest alpha <= 1 keeping z + alpha du in
        // the box, with the variable that limits it put on its bound.
        let mut alpha: f64 = 1.0;
        let mut temp1 = alpha;
        let mut ibd = None;
        for a in 0..nf {
            let k = self.free[a];
            let dk = self.rhs[a];
            let nbd = self.nbd[k];
            if nbd != 0 {
                if dk < 0.0 && nbd <= 2 {
                    let temp2 = l[k] - self.z[k];
                    if temp2 >= 0.0 {
                        temp1 = 0.0;
                    } else if dk * alpha < temp2 {
                        temp1 = temp2 / dk;
                    }
                } else if dk > 0.0 && nbd >= 2 {
                    let temp2 = u[k] - self.z[k];
                    if temp2 <= 0.0 {
                        temp1 = 0.0;
                    } else if dk * alpha > temp2 {
                        temp1 = temp2 / dk;
                    }
                }
                if temp1 < alpha {
                    alpha = temp1;
                    ibd = Some(a);
                }
            }
        }
        if alpha < 1.0 {
            if let Some(a) = ibd {
                let k = self.free[a];
                let dk = self.rhs[a];
                if dk > 0.0 {
                    self.z[k] = u[k];
                    self.rhs[a] = 0.0;
                } else if dk < 0.0 {
                    self.z[k] = l[k];
                    self.rhs[a] = 0.0;
                }
            }
        }
        for a in 0..nf {
            let k = self.free[a];
            self.z[k] += alpha * self.rhs[a];
        }
        true
    }

    /// `theta S^T S + L D^-1 L^T` is positive definite (`formt`).
    fn middle_matrix_ok(&mut self) -> bool {
        let col = self.s.len();
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        for i in 0..col {
            for j in 0..=i {
                let mut v = self.theta * dot(&self.s[i], &self.s[j]);
                for k in 0..j {
                    v += dot(&self.s[i], &self.y[k]) * dot(&self.s[j], &self.y[k])
                        / dot(&self.s[k], &self.y[k]);
                }
                self.a[i * col + j] = v;
                self.a[j * col + i] = v;
            }
        }
        cholesky(&mut self.a[..col * col], col)
    }
}

/// Sherman's projected-gradient measure (`projgr`).
fn projected_gradient(nbd: &[u8], l: &[f64], u: &[f64], x: &[f64], f: f64, g: &[f64]) -> f64 {
    let fscale = 1.0 / f.abs().max(0.1);
    let mut norm: f64 = 0.0;
    for i in 0..x.len() {
        let mut gi = g[i];
        if nbd[i] != 0 {
            if gi < 0.0 {
                if nbd[i] >= 2 {
                    gi = gi.max(x[i] - u[i]);
                }
            } else if nbd[i] <= 2 {
                gi = gi.min(x[i] - l[i]);
            }
        }
        norm = norm.max(gi.abs() * fscale * x[i].abs().max(1.0));
    }
    norm
}

/// Minimise `objective` over the box `[l, u]` from `x` (overwritten with
/// the result), as SimTKmath's `LBFGSBOptimizer::optimize` does.
pub fn minimize(
    objective: &mut dyn Objective,
    x: &mut [f64],
    l: &[f64],
    u: &[f64],
    options: &Options,
) -> Report {
    let n = x.len();
    assert!(l.len() == n && u.len() == n, "bounds must match x");
    let mut w = Work::new(n, options.history, l, u);
    // `active`: project the start onto the box.
    let mut cnstnd = false;
    let mut boxed = true;
    for i in 0..n {
        let nbd = w.nbd[i];
        if nbd > 0 {
            if nbd <= 2 && x[i] <= l[i] {
                x[i] = l[i];
            } else if nbd >= 2 && x[i] >= u[i] {
                x[i] = u[i];
            }
        }
        if nbd != 2 {
            boxed = false;
        }
        if nbd == 0 {
            w.iwhere[i] = -1;
        } else {
            cnstnd = true;
            w.iwhere[i] = if nbd == 2 && u[i] - l[i] <= 0.0 { 3 } else { 0 };
        }
    }
    w.reset_memory();
    let tol = options.factr * EPSMCH;
    let mut g = vec![0.0; n];
    let mut f = objective.evaluate(x, &mut g);
    let mut report = Report {
        termination: Termination::IterationLimit,
        iterations: 0,
        evaluations: 1,
        f,
        projected_gradient: projected_gradient(&w.nbd, l, u, x, f, &g),
        skipped_updates: 0,
        restarts: 0,
    };
    if report.projected_gradient <= options.pgtol {
        report.termination = Termination::ProjectedGradient;
        return report;
    }
    let mut iter = 0usize;
    let mut search = LineSearch::default();
    while iter < options.max_iterations {
        // Search direction: Cauchy point, then subspace minimisation.
        if !cnstnd && !w.s.is_empty() {
            w.z.copy_from_slice(x);
            // Unconstrained with memory: z = x - B^-1 g via the subspace
            // solve over all variables.
            for v in w.iwhere.iter_mut() {
                *v = -1;
            }
        } else {
            w.cauchy(x, l, u, &g, report.projected_gradient);
        }
        if !w.subspace(x, l, u, &g) {
            w.reset_memory();
            report.restarts += 1;
            continue;
        }
        for ((d, z), xi) in w.d.iter_mut().zip(&w.z).zip(x.iter()) {
            *d = z - xi;
        }
        // `lnsrlb`.
        let dtd: f64 = w.d.iter().map(|v| v * v).sum();
        let dnorm = dtd.sqrt();
        let mut stpmx: f64 = 1e10;
        if cnstnd {
            if iter == 0 {
                stpmx = 1.0;
            } else {
                for i in 0..n {
                    let a1 = w.d[i];
                    let nbd = w.nbd[i];
                    if nbd == 0 {
                        continue;
                    }
                    if a1 < 0.0 && nbd <= 2 {
                        let a2 = l[i] - x[i];
                        if a2 >= 0.0 {
                            stpmx = 0.0;
                        } else if a1 * stpmx < a2 {
                            stpmx = a2 / a1;
                        }
                    } else if a1 > 0.0 && nbd >= 2 {
                        let a2 = u[i] - x[i];
                        if a2 <= 0.0 {
                            stpmx = 0.0;
                        } else if a1 * stpmx > a2 {
                            stpmx = a2 / a1;
                        }
                    }
                }
            }
        }
        let mut stp = if iter == 0 && !boxed {
            (1.0 / dnorm).min(stpmx)
        } else {
            1.0
        };
        w.t.copy_from_slice(x);
        w.r.copy_from_slice(&g);
        let fold = f;
        let mut ifun = 0usize;
        let mut gdold = 0.0;
        let mut gd;
        let mut failed = false;
        search.start = true;
        loop {
            gd = g.iter().zip(&w.d).map(|(a, b)| a * b).sum::<f64>();
            if ifun == 0 {
                gdold = gd;
                if gd >= 0.0 {
                    failed = true;
                    break;
                }
            }
            let status = search.step(f, gd, &mut stp, 0.0, stpmx);
            if status != SearchStatus::Evaluate {
                break;
            }
            ifun += 1;
            let iback = ifun - 1;
            if iback >= 20 {
                failed = true;
                break;
            }
            if stp == 1.0 {
                x.copy_from_slice(&w.z);
            } else {
                for ((xi, d), t) in x.iter_mut().zip(&w.d).zip(&w.t) {
                    *xi = stp * d + t;
                }
            }
            f = objective.evaluate(x, &mut g);
            report.evaluations += 1;
        }
        if failed {
            x.copy_from_slice(&w.t);
            g.copy_from_slice(&w.r);
            f = fold;
            if w.s.is_empty() {
                report.termination = Termination::LineSearchFailed;
                iter += 1;
                break;
            }
            w.reset_memory();
            report.restarts += 1;
            continue;
        }
        iter += 1;
        report.projected_gradient = projected_gradient(&w.nbd, l, u, x, f, &g);
        if report.projected_gradient <= options.pgtol {
            report.termination = Termination::ProjectedGradient;
            break;
        }
        let ddum = fold.abs().max(f.abs()).max(1.0);
        if fold - f <= tol * ddum {
            report.termination = Termination::RelativeReduction;
            break;
        }
        // The correction pair s = stp d, y = g - g_old.
        for (r, gi) in w.r.iter_mut().zip(&g) {
            *r = gi - *r;
        }
        let rr: f64 = w.r.iter().map(|v| v * v).sum();
        let (dr, ddum) = if stp == 1.0 {
            (gd - gdold, -gdold)
        } else {
            for v in w.d.iter_mut() {
                *v *= stp;
            }
            ((gd - gdold) * stp, -gdold * stp)
        };
        if dr <= EPSMCH * ddum {
            report.skipped_updates += 1;
            continue;
        }
        w.push_pair(options.history.max(1));
        w.theta = rr / dr;
        if !w.middle_matrix_ok() {
            w.reset_memory();
            report.restarts += 1;
            continue;
        }
        w.rebuild_b();
    }
    report.iterations = iter;
    report.f = f;
    report
}

#[cfg(test)]
mod tests;
