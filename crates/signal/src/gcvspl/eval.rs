//! Evaluation of a GCVSPL spline and its derivatives (`SPLDER` and
//! `SEARCH` of Woltring 1986, as in Simbody's `gcvspl.cpp`).
//!
//! Outside `[x_1, x_n]` SPLDER evaluates the natural spline's end pieces,
//! polynomials of degree `m - 1`: no clamping, and derivatives of order `m`
//! and above are zero there. At `t >= x_n` it uses the right end piece, which
//! agrees with the last interval up to derivative order `2m - 2`.

use super::MAX_HALF_ORDER;

/// Interval `l` with `x_l <= t < x_{l+1}` (1-based), 0 left of `x_1`, `n`
/// at or right of `x_n`: what SEARCH returns from any starting guess.
fn interval(x: &[f64], t: f64) -> isize {
    let n = x.len();
    if t < x[0] {
        return 0;
    }
    if t >= x[n - 1] {
        return n as isize;
    }
    // Knots x_1..x_l are <= t.
    x.partition_point(|&xi| xi <= t) as isize
}

/// Derivative of order `ider` (0 = value) at `t` of the spline of half order
/// `m` with knots `x` and coefficients `c` (`SPLDER`). Requires
/// `1 <= m <= MAX_HALF_ORDER`, `x.len() == c.len() >= 2m`; NaN `t` gives NaN.
pub(crate) fn splder(ider: usize, m: usize, x: &[f64], c: &[f64], t: f64) -> f64 {
    debug_assert!((1..=MAX_HALF_ORDER).contains(&m) && x.len() == c.len());
    if t.is_nan() {
        return f64::NAN;
    }
    let m = m as isize;
    let ider = ider as isize;
    let n = x.len() as isize;
    let m2 = 2 * m;
    let k = m2 - ider;
    if k < 1 {
        return 0.0;
    }
    let l = interval(x, t);
    let xv = |i: isize| x[(i - 1) as usize];
    // Q(1:2m), 1-based.
    let mut q = [0.0f64; 2 * MAX_HALF_ORDER + 1];

    let npm = n + m;
    let k1 = k - 1;
    let nk = n - k;
    let lk1 = l - k + 1;
    let mut jl = l + 1;
    let ju = l + m2;
    let mut ii = n - m2;
    let mut ml = -l;
    for j in jl..=ju {
        q[(j + ml) as usize] = if j > m && j <= npm {
            c[(j - m - 1) as usize]
        } else {
            0.0
        };
    }

    if ider > 0 {
        // Divided differences of the coefficients, one order per pass.
        jl -= m2;
        ml += m2;
        for i in 1..=ider {
            jl += 1;
            ii += 1;
            let j1 = jl.max(1);
            let j2 = l.min(ii);
            let mi = m2 - i;
            let mut j = j2 + 1;
            for _ in j1..=j2 {
                j -= 1;
                let jm = (ml + j) as usize;
                q[jm] = (q[jm] - q[jm - 1]) / (xv(j + mi) - xv(j));
            }
            if jl < 1 {
                let mut j = ml + 1;
                for _ in (i + 1)..=ml {
                    j -= 1;
                    q[j as usize] = -q[(j - 1) as usize];
                }
            }
        }
        for j in 1..=k {
            q[j as usize] = q[(j + ider) as usize];
        }
    }

    // De Boor-like recursion to the value of the order-k piece at t.
    for i in 1..=k1 {
        let nki = nk + i;
        let mut ir = k;
        let mut jj = l;
        let ki = k - i;
        for _ in (nki + 1)..=l {
            let r = ir as usize;
            q[r] = q[r - 1] + (t - xv(jj)) * q[r];
            jj -= 1;
            ir -= 1;
        }
        let lk1i = lk1 + i;
        let j1 = lk1i.max(1);
        let j2 = l.min(nki);
        for _ in j1..=j2 {
            let xjki = xv(jj + ki);
            let r = ir as usize;
            let z = q[r];
            q[r] = z + (xjki - t) * (q[r - 1] - z) / (xjki - xv(jj));
            ir -= 1;
            jj -= 1;
        }
        if lk1i <= 0 {
            jj = ki;
            for _ in 1..=(1 - lk1i) {
                let r = ir as usize;
                q[r] += (xv(jj) - t) * q[r - 1];
                jj -= 1;
                ir -= 1;
            }
        }
    }

    let mut z = q[k as usize];
    if ider > 0 {
        for j in k..m2 {
            z *= j as f64;
        }
    }
    z
}
