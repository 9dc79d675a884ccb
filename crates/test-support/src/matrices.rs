//! Test matrices for the dense solvers.

/// A random symmetric positive definite `n x n` matrix `B B' + 0.1 I`
/// (row-major), `B` uniform in [-0.5, 0.5) from a linear congruential
/// generator seeded with `seed`: the same matrix for the same arguments on
/// every machine.
pub fn random_spd(n: usize, seed: u64) -> Vec<f64> {
    let mut seed = seed;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let b: Vec<f64> = (0..n * n).map(|_| rnd()).collect();
    let mut a = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            a[i * n + j] = (0..n).map(|k| b[i * n + k] * b[j * n + k]).sum::<f64>()
                + if i == j { 0.1 } else { 0.0 };
        }
    }
    a
}

/// The plain row-by-row Cholesky factorisation of the symmetric positive
/// definite `a` (row-major `n x n`) in place into its lower triangle: the
/// reference the optimized dense factorisations equal bit for bit, and
/// the baseline of their bench. Returns false at a pivot that is not
/// positive and finite.
pub fn cholesky_rows(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if d <= 0.0 || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    true
}
