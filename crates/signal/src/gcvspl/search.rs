//! GCVSPL's search for the smoothing parameter (the driver part of
//! `GCVSPL`), as a resumable state machine: it asks for the criterion at one
//! `p` at a time, so that a scalar fitter and the multi-column fitter
//! ([`super::lanes`]) walk exactly the same sequence of trials.
//!
//! The sequence is a halving bracket from `p = 1 / el`, an expanding bracket
//! by doubling, then a golden-section search, ending with a fit at the chosen
//! `p`. For interpolation (`ErrorVariance(0)`) the criterion is the mean
//! squared residual, which at small `p` is rounding noise: the bracket then
//! usually closes on noise and GCVSPL runs the full golden section (about 80
//! trials). Stopping early would change the chosen `p` and so the
//! coefficients in their last bits, so every trial is kept.

use super::fit::FitMode;

/// `EPS` passed by GCVSPL to `SPLC`: relative bound of `p * el`.
pub(crate) const EPS: f64 = 1e-15;
/// Golden ratio used by GCVSPL's section search (its literal).
const GOLDEN: f64 = 1.618033983;
/// Upper bound of the smoothing parameter at which the expanding search
/// stops: the double nearest the f2c literal `999999999999999.88`.
const P_MAX: f64 = 1.0e15 - 0.125;

/// The `p` SPLC really uses for a requested `p`, and the value it reports in
/// `WK(4)` (0 below its floor).
pub(crate) fn effective(p: f64, el: f64) -> (f64, f64) {
    let mut dp = p;
    let mut reported = p;
    let pel = p * el;
    if pel < EPS {
        dp = EPS / el;
        reported = 0.0;
    }
    if pel * EPS > 1.0 {
        dp = 1.0 / (el * EPS);
        reported = dp;
    }
    (dp, reported)
}

/// What the search needs next.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Request {
    /// The criterion at this `p`.
    Trial(f64),
    /// The search is over: fit at this `p` and keep the result.
    Final(f64),
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    /// Waiting for the criterion at `r2 = 2 / el`.
    First,
    /// Halving `r1` until the criterion rises.
    Halving,
    /// Doubling `r3` until the criterion rises.
    Expanding,
    /// First golden trial, at `r3`.
    GoldenStart3,
    /// Second golden trial, at `r4`; also any later trial at `r4`.
    Golden4,
    /// A later golden trial at `r3`.
    Golden3,
    /// Final fit requested.
    Done,
}

/// GCVSPL's driver state (`R1..R4`, `GF1..GF4`, `ALPHA`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Search {
    el: f64,
    phase: Phase,
    r1: f64,
    r2: f64,
    r3: f64,
    r4: f64,
    gf2: f64,
    gf3: f64,
    gf4: f64,
    alpha: f64,
}

impl Search {
    /// Start a search with scale `el`; returns the state and its first request.
    pub(crate) fn start(mode: FitMode, el: f64) -> (Self, Request) {
        let mut s = Self {
            el,
            phase: Phase::Done,
            r1: 0.0,
            r2: 0.0,
            r3: 0.0,
            r4: 0.0,
            gf2: 0.0,
            gf3: 0.0,
            gf4: 0.0,
            alpha: 0.0,
        };
        if let FitMode::SmoothingParameter(p) = mode {
            return (s, Request::Final(p));
        }
        s.r1 = 1.0 / el;
        s.r2 = s.r1 * 2.0;
        s.phase = Phase::First;
        (s, Request::Trial(s.r2))
    }

    /// Feed the criterion of the last [`Request::Trial`]; get the next request.
    pub(crate) fn advance(&mut self, gf: f64) -> Request {
        match self.phase {
            Phase::First => {
                self.gf2 = gf;
                self.phase = Phase::Halving;
                Request::Trial(self.r1)
            }
            Phase::Halving => {
                if gf > self.gf2 {
                    self.r3 = self.r2 * 2.0;
                    self.phase = Phase::Expanding;
                    return Request::Trial(self.r3);
                }
                if effective(self.r1, self.el).1 <= 0.0 {
                    return self.finish(self.r1);
                }
                self.r2 = self.r1;
                self.gf2 = gf;
                self.r1 /= 2.0;
                Request::Trial(self.r1)
            }
            Phase::Expanding => {
                if gf > self.gf2 {
                    self.r2 = self.r3;
                    self.alpha = (self.r2 - self.r1) / GOLDEN;
                    self.r4 = self.r1 + self.alpha;
                    self.r3 = self.r2 - self.alpha;
                    self.phase = Phase::GoldenStart3;
                    return Request::Trial(self.r3);
                }
                if effective(self.r3, self.el).1 >= P_MAX {
                    return self.finish(self.r1);
                }
                if self.r3 * self.el * EPS > 1.0 {
                    // SPLC caps p at 1 / (el EPS), which is below P_MAX
                    // when el > 1: every later trial is the same fit, the
                    // criterion never rises and GCVSPL (and Simbody's
                    // gcvspl.c) would double r3 forever. Stop at the cap,
                    // where the criterion is lowest.
                    return self.finish(self.r3);
                }
                self.gf2 = gf;
                self.r3 *= 2.0;
                Request::Trial(self.r3)
            }
            Phase::GoldenStart3 => {
                self.gf3 = gf;
                self.phase = Phase::Golden4;
                Request::Trial(self.r4)
            }
            Phase::Golden4 => {
                self.gf4 = gf;
                self.golden_step()
            }
            Phase::Golden3 => {
                self.gf3 = gf;
                self.golden_step()
            }
            Phase::Done => Request::Final(self.r1),
        }
    }

    /// One pass of the golden-section loop with `gf3`, `gf4` known.
    fn golden_step(&mut self) -> Request {
        if self.gf3 <= self.gf4 {
            self.r2 = self.r4;
            if Self::converged(self.r1, self.r2) {
                return self.finish((self.r1 + self.r2) / 2.0);
            }
            self.r4 = self.r3;
            self.gf4 = self.gf3;
            self.alpha /= GOLDEN;
            self.r3 = self.r2 - self.alpha;
            self.phase = Phase::Golden3;
            Request::Trial(self.r3)
        } else {
            self.r1 = self.r3;
            if Self::converged(self.r1, self.r2) {
                return self.finish((self.r1 + self.r2) / 2.0);
            }
            self.r3 = self.r4;
            self.gf3 = self.gf4;
            self.alpha /= GOLDEN;
            self.r4 = self.r1 + self.alpha;
            self.phase = Phase::Golden4;
            Request::Trial(self.r4)
        }
    }

    fn converged(r1: f64, r2: f64) -> bool {
        let err = (r2 - r1) / (r1 + r2);
        err * err + 1.0 == 1.0 || err <= 1e-6
    }

    fn finish(&mut self, p: f64) -> Request {
        self.r1 = p;
        self.phase = Phase::Done;
        Request::Final(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Drive a search with a criterion of `p` to its final request.
    fn run(mode: FitMode, el: f64, criterion: impl Fn(f64) -> f64) -> (f64, usize) {
        let (mut s, mut req) = Search::start(mode, el);
        for trials in 0..10_000 {
            match req {
                Request::Trial(p) => req = s.advance(criterion(effective(p, el).0)),
                Request::Final(p) => return (p, trials),
            }
        }
        panic!("the search did not end");
    }

    #[test]
    fn a_criterion_falling_up_to_the_cap_of_p_ends_at_the_cap() {
        // el = 1.57e12 (a box coordinate of the ehfm fixtures) caps p at
        // 637, far below P_MAX: the capped trials all score the same.
        let el = 1.57e12;
        let (p, trials) = run(FitMode::ErrorVariance(1e-6), el, |p| -p);
        assert!(p * el * EPS > 1.0, "p {p}");
        assert!(trials < 100, "{trials} trials");
    }

    #[test]
    fn a_criterion_with_an_interior_minimum_is_found() {
        let el = 1.0;
        let (p, _) = run(FitMode::Gcv, el, |p| (p.ln() - 3.0f64.ln()).powi(2));
        assert!((p / 3.0 - 1.0).abs() < 1e-3, "p {p}");
    }
}
