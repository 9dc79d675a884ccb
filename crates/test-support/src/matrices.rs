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
