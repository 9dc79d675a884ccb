//! Random streams that depend only on the seed and on which draw they
//! feed, never on the thread that asks for them: the stream of source `s`
//! in row `j` of design matrix `m` is seeded from `(seed, j, m, s)` through
//! SplitMix64, so a run gives the same numbers on 1 or 64 threads and in
//! any order. PCG-64 (O'Neill 2014, `rand_pcg::Pcg64`) is the generator;
//! normal variates come from the Box-Muller transform.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

/// Which of the two independent design matrices of Saltelli's scheme a
/// draw comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Matrix {
    /// Matrix A.
    A,
    /// Matrix B.
    B,
}

/// SplitMix64's finalizer (Steele, Lea and Flood 2014): a bijective mix
/// of 64 bits.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The stream of `source` in row `row` of `matrix` for `seed`.
pub fn stream(seed: u64, row: usize, matrix: Matrix, source: usize) -> Stream {
    let m = match matrix {
        Matrix::A => 0u64,
        Matrix::B => 1,
    };
    let mut h = mix(seed);
    for v in [row as u64, m, source as u64] {
        h = mix(h ^ v);
    }
    Stream {
        rng: Pcg64::seed_from_u64(h),
        spare: None,
    }
}

/// One random stream: uniform and standard normal variates.
#[derive(Debug, Clone)]
pub struct Stream {
    rng: Pcg64,
    spare: Option<f64>,
}

impl Stream {
    /// Uniform on [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.rng.random::<f64>()
    }

    /// Uniform on [lo, hi).
    pub fn between(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Standard normal (Box-Muller; the second variate of a pair is kept
    /// for the next call).
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        // 1 - u is in (0, 1], so the logarithm is finite.
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        let r = (-2.0 * u1.ln()).sqrt();
        let a = std::f64::consts::TAU * u2;
        self.spare = Some(r * a.sin());
        r * a.cos()
    }

    /// An index in `0..n` (n > 0), uniformly.
    pub fn index(&mut self, n: usize) -> usize {
        ((self.uniform() * n as f64) as usize).min(n.saturating_sub(1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_depend_on_every_part_of_their_key_and_repeat() {
        let a = stream(7, 3, Matrix::A, 2).uniform();
        assert_eq!(a, stream(7, 3, Matrix::A, 2).uniform());
        for other in [
            stream(8, 3, Matrix::A, 2),
            stream(7, 4, Matrix::A, 2),
            stream(7, 3, Matrix::B, 2),
            stream(7, 3, Matrix::A, 1),
        ] {
            assert_ne!(a, other.clone().uniform());
        }
    }

    #[test]
    fn normal_variates_have_unit_variance_and_zero_mean() {
        let mut s = stream(1, 0, Matrix::A, 0);
        let n = 200_000;
        let v: Vec<f64> = (0..n).map(|_| s.normal()).collect();
        let mean = v.iter().sum::<f64>() / n as f64;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        // Standard errors: 1/sqrt(n) = 0.0022 for the mean, sqrt(2/n) = 0.0032 for the variance.
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.015, "variance {var}");
        let tail = v.iter().filter(|&&x| x > 1.959_964).count() as f64 / n as f64;
        assert!((tail - 0.025).abs() < 0.002, "P(z > 1.96) = {tail}");
    }
}
