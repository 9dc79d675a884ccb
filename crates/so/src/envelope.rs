//! Envelope (profile) Cholesky for the structured solver's normal matrix.
//!
//! The normal matrix `C H^-1 C'` of a musculoskeletal model is sparse in a
//! fixed pattern: a muscle couples only the coordinates it crosses, so the
//! legs, the arms and the spine form nearly separate blocks. Cholesky fill
//! stays inside the envelope (from each row's first non-zero to the
//! diagonal), so after a bandwidth-reducing ordering, chosen once per
//! pattern, the factorization skips everything left of the envelope while
//! keeping the contiguous, vectorisable dot products of the dense code.
//!
//! Storage: row-major `n x n` lower triangle in the permuted order; entries
//! left of a row's envelope are never read or written.

// Index loops mirror the algebra (several arrays share an index).

use std::collections::VecDeque;

use crate::dense::dot;

/// A symmetric ordering and the envelope it gives.
#[derive(Debug, Clone, PartialEq)]
pub struct Envelope {
    /// Original index of each permuted row.
    pub perm: Vec<usize>,
    /// Permuted index of each original row.
    pub inv: Vec<usize>,
    /// First stored column of each permuted row (its envelope start).
    pub first: Vec<usize>,
}

impl Envelope {
    /// The envelope of the pattern `adjacency` (lists of neighbours per
    /// row; the diagonal is implied) under the cheaper of the identity
    /// and a reverse Cuthill-McKee ordering, by the factorization's
    /// multiply-add count.
    pub fn new(adjacency: &[Vec<usize>]) -> Self {
        let n = adjacency.len();
        let identity = Self::with_order(adjacency, (0..n).collect());
        let rcm = Self::with_order(adjacency, reverse_cuthill_mckee(adjacency));
        if rcm.flops() < identity.flops() {
            rcm
        } else {
            identity
        }
    }

    /// The dense envelope (every row starts at column 0), identity order.
    pub fn dense(n: usize) -> Self {
        Self {
            perm: (0..n).collect(),
            inv: (0..n).collect(),
            first: vec![0; n],
        }
    }

    /// The envelope of `adjacency` under the ordering `perm`.
    pub fn with_order(adjacency: &[Vec<usize>], perm: Vec<usize>) -> Self {
        let n = adjacency.len();
        let mut inv = vec![0; n];
        for (p, &o) in perm.iter().enumerate() {
            inv[o] = p;
        }
        let first = (0..n)
            .map(|p| {
                adjacency[perm[p]]
                    .iter()
                    .map(|&o| inv[o])
                    .fold(p, usize::min)
            })
            .collect();
        Self { perm, inv, first }
    }

    /// Multiply-adds of one factorization.
    pub fn flops(&self) -> usize {
        let mut total = 0;
        for i in 0..self.first.len() {
            let fi = self.first[i];
            for j in fi..i {
                total += j - fi.max(self.first[j]) + 1;
            }
            total += i - fi + 1;
        }
        total
    }

    /// Stored entries of the factor.
    pub fn size(&self) -> usize {
        self.first.iter().enumerate().map(|(i, f)| i - f + 1).sum()
    }
}

/// Reverse Cuthill-McKee: breadth-first from a low-degree row of each
/// connected component, neighbours by increasing degree, reversed.
fn reverse_cuthill_mckee(adjacency: &[Vec<usize>]) -> Vec<usize> {
    let n = adjacency.len();
    let degree: Vec<usize> = adjacency.iter().map(Vec::len).collect();
    let mut seen = vec![false; n];
    let mut order = Vec::with_capacity(n);
    let mut by_degree: Vec<usize> = (0..n).collect();
    by_degree.sort_by_key(|&i| (degree[i], i));
    let mut queue = VecDeque::new();
    let mut next = Vec::new();
    for &start in &by_degree {
        if seen[start] {
            continue;
        }
        seen[start] = true;
        queue.push_back(start);
        while let Some(i) = queue.pop_front() {
            order.push(i);
            next.clear();
            next.extend(adjacency[i].iter().copied().filter(|&k| !seen[k]));
            next.sort_by_key(|&k| (degree[k], k));
            next.dedup();
            for &k in &next {
                seen[k] = true;
                queue.push_back(k);
            }
        }
    }
    order.reverse();
    order
}

/// Factor in place the permuted symmetric matrix whose envelope is in `a`
/// (see the module notes) into `L` with `L L' = a`. A pivot that is not
/// positive (a dependent or empty row) is replaced by a huge value, which
/// makes the matching unknown zero, as in [`crate::dense::cholesky_in_place`].
pub fn factor(a: &mut [f64], n: usize, first: &[usize]) {
    for i in 0..n {
        let fi = first[i];
        let (done, rest) = a.split_at_mut(i * n);
        let row_i = &mut rest[..n];
        for j in fi..i {
            let k0 = fi.max(first[j]);
            let row_j = &done[j * n..j * n + j + 1];
            let s = row_i[j] - dot(&row_i[k0..j], &row_j[k0..j]);
            row_i[j] = s / row_j[j];
        }
        let diag = row_i[i];
        let s = diag - dot(&row_i[fi..i], &row_i[fi..i]);
        row_i[i] = if s > 1e-14 * diag.abs().max(f64::MIN_POSITIVE) && s > 0.0 {
            s.sqrt()
        } else {
            1e64
        };
    }
}

/// Factor in place `a = L S L'` with `S = diag(+1 for rows < positive,
/// -1 after)`: the saddle-point matrix `[M C; C' 0]` of an SPD `M` and a
/// full-column-rank `C` in the last rows (its Schur complement `-C'M^-1C`
/// is negative definite, so no pivoting is needed). Non-positive pivots
/// (relative to the row's own size) are replaced as in [`factor`].
pub fn factor_signed(a: &mut [f64], n: usize, first: &[usize], positive: usize) {
    let sign = |k: usize| if k < positive { 1.0 } else { -1.0 };
    let signed_dot = |x: &[f64], y: &[f64], offset: usize| {
        let split = positive.saturating_sub(offset).min(x.len());
        dot(&x[..split], &y[..split]) - dot(&x[split..], &y[split..])
    };
    for i in 0..n {
        let fi = first[i];
        let (done, rest) = a.split_at_mut(i * n);
        let row_i = &mut rest[..n];
        for j in fi..i {
            let k0 = fi.max(first[j]);
            let row_j = &done[j * n..j * n + j + 1];
            let s = row_i[j] - signed_dot(&row_i[k0..j], &row_j[k0..j], k0);
            row_i[j] = s / (sign(j) * row_j[j]);
        }
        let diag = row_i[i];
        let size = diag.abs().max(dot(&row_i[fi..i], &row_i[fi..i]));
        let s = sign(i) * (diag - signed_dot(&row_i[fi..i], &row_i[fi..i], fi));
        row_i[i] = if s > 1e-14 * size.max(f64::MIN_POSITIVE) && s > 0.0 {
            s.sqrt()
        } else {
            1e64
        };
    }
}

/// Solve `L S L' x = rhs` in place with the factor from [`factor_signed`].
pub fn solve_signed(l: &[f64], n: usize, first: &[usize], positive: usize, x: &mut [f64]) {
    for i in 0..n {
        let fi = first[i];
        let row = &l[i * n + fi..i * n + i];
        x[i] = (x[i] - dot(row, &x[fi..i])) / l[i * n + i];
    }
    for xi in x[positive.min(n)..].iter_mut() {
        *xi = -*xi;
    }
    for i in (0..n).rev() {
        let fi = first[i];
        x[i] /= l[i * n + i];
        let xi = x[i];
        let row = &l[i * n + fi..i * n + i];
        for (xk, lik) in x[fi..i].iter_mut().zip(row) {
            *xk -= lik * xi;
        }
    }
}

/// Solve `L L' x = rhs` in place (permuted order) with the factor from
/// [`factor`].
pub fn solve(l: &[f64], n: usize, first: &[usize], x: &mut [f64]) {
    for i in 0..n {
        let fi = first[i];
        let row = &l[i * n + fi..i * n + i];
        x[i] = (x[i] - dot(row, &x[fi..i])) / l[i * n + i];
    }
    for i in (0..n).rev() {
        let fi = first[i];
        x[i] /= l[i * n + i];
        let xi = x[i];
        let row = &l[i * n + fi..i * n + i];
        for (xk, lik) in x[fi..i].iter_mut().zip(row) {
            *xk -= lik * xi;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dense::{cholesky_in_place, cholesky_solve};

    /// A banded-plus-blocks pattern scrambled by a fixed permutation, so
    /// the identity order has a wide envelope and RCM must find a narrow
    /// one; the factor must solve like the dense one.
    #[test]
    fn envelope_factor_matches_dense() {
        let n = 40;
        let scramble: Vec<usize> = (0..n).map(|i| (i * 17) % n).collect();
        let mut adj = vec![Vec::new(); n];
        let mut a = vec![0.0; n * n];
        let mut link = |i: usize, j: usize, v: f64, a: &mut [f64]| {
            let (si, sj) = (scramble[i], scramble[j]);
            adj[si].push(sj);
            adj[sj].push(si);
            a[si * n + sj] = v;
            a[sj * n + si] = v;
        };
        for i in 0..n {
            // Two independent chains of width 3: a block structure.
            for d in 1..=3 {
                if i + d < n && (i < 20) == (i + d < 20) {
                    link(i, i + d, 0.3 / d as f64, &mut a);
                }
            }
        }
        for i in 0..n {
            a[i * n + i] = 3.0 + (i % 3) as f64;
        }
        let env = Envelope::new(&adj);
        let dense = Envelope::dense(n);
        assert!(
            4 * env.flops() < dense.flops(),
            "RCM envelope {} vs dense {}",
            env.flops(),
            dense.flops()
        );
        let rhs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let mut l = a.clone();
        cholesky_in_place(&mut l, n);
        let mut x_dense = rhs.clone();
        cholesky_solve(&l, n, &mut x_dense);
        let mut p = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                p[env.inv[i] * n + env.inv[j]] = a[i * n + j];
            }
        }
        factor(&mut p, n, &env.first);
        let mut x: Vec<f64> = (0..n).map(|i| rhs[env.perm[i]]).collect();
        solve(&p, n, &env.first, &mut x);
        for i in 0..n {
            let got = x[env.inv[i]];
            assert!(
                (got - x_dense[i]).abs() < 1e-12,
                "{i}: {got} vs {}",
                x_dense[i]
            );
        }
        // And the solution satisfies the original system.
        for i in 0..n {
            let r: f64 = (0..n).map(|j| a[i * n + j] * x[env.inv[j]]).sum::<f64>() - rhs[i];
            assert!(r.abs() < 1e-12, "row {i}: residual {r}");
        }
    }

    /// `[M C; C' 0] x = b` with M SPD and C of full column rank, factored
    /// by [`factor_signed`] with the last two rows negative.
    #[test]
    fn signed_factor_solves_a_saddle_point_system() {
        let (m, nf) = (6, 2);
        let n = m + nf;
        let mut a = vec![0.0; n * n];
        for i in 0..m {
            a[i * n + i] = 4.0 + i as f64;
            if i + 1 < m {
                a[(i + 1) * n + i] = 1.0;
                a[i * n + i + 1] = 1.0;
            }
        }
        let c = [
            [1.0, 0.0, 2.0, 0.0, -1.0, 0.5],
            [0.0, 1.0, 1.0, 3.0, 0.0, 0.0],
        ];
        for f in 0..nf {
            for i in 0..m {
                a[(m + f) * n + i] = c[f][i];
                a[i * n + m + f] = c[f][i];
            }
        }
        let x_true: Vec<f64> = (0..n).map(|i| 1.0 - 0.3 * i as f64).collect();
        let b: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| a[i * n + j] * x_true[j]).sum())
            .collect();
        let mut l = a.clone();
        let first = vec![0; n];
        factor_signed(&mut l, n, &first, m);
        let mut x = b.clone();
        solve_signed(&l, n, &first, m, &mut x);
        for i in 0..n {
            assert!(
                (x[i] - x_true[i]).abs() < 1e-12,
                "{i}: {} vs {}",
                x[i],
                x_true[i]
            );
        }
    }
}
