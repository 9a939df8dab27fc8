//! A small dense LU factorisation with partial pivoting, in place, allocation-free.
//!
//! The Stokes system with NEAREST quadrature is dense, non-symmetric and small (80x80 for the default
//! chain and ring), and it is factorised several times per control step. nalgebra's `LU` takes its
//! matrix by value, so reusing one buffer across solves is not possible without a copy and an
//! allocation; this row-major in-place version reuses one buffer and its inner loop is a contiguous
//! axpy that the compiler vectorises (SSE2 natively, simd128 on wasm). `chemoswim bench` compares it
//! with nalgebra's `LU` on the same matrix (see README, "Where the time goes").

use crate::error::{Error, Result};

/// An in-place LU factorisation `P A = L U` of a square row-major matrix.
#[derive(Debug, Clone)]
pub struct DenseLu {
    n: usize,
    a: Vec<f64>,
    piv: Vec<usize>,
}

impl DenseLu {
    /// Creates a workspace for `n x n` systems.
    pub fn new(n: usize) -> Self {
        DenseLu {
            n,
            a: vec![0.0; n * n],
            piv: vec![0; n],
        }
    }

    /// The order of the systems this workspace holds.
    pub fn order(&self) -> usize {
        self.n
    }

    /// Mutable row-major storage of the matrix to factorise; fill it, then call [`DenseLu::factorize`].
    pub fn matrix_mut(&mut self) -> &mut [f64] {
        &mut self.a
    }

    /// Factorises the matrix in place. Fails if a pivot is zero or not finite.
    pub fn factorize(&mut self) -> Result<()> {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU supports AVX2, checked just above.
                return unsafe { factorize_avx2(self.n, &mut self.a, &mut self.piv) };
            }
        }
        factorize_impl(self.n, &mut self.a, &mut self.piv)
    }

    /// Solves `A x = b` in place (`b` becomes `x`) with the factorisation from [`DenseLu::factorize`].
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let n = self.n;
        let a = &self.a;
        for k in 0..n {
            let p = self.piv[k];
            if p != k {
                b.swap(k, p);
            }
        }
        for i in 0..n {
            let row = &a[i * n..i * n + i];
            let s: f64 = row.iter().zip(&b[..i]).map(|(x, y)| x * y).sum();
            b[i] -= s;
        }
        for i in (0..n).rev() {
            let row = &a[i * n + i + 1..(i + 1) * n];
            let s: f64 = row.iter().zip(&b[i + 1..]).map(|(x, y)| x * y).sum();
            b[i] = (b[i] - s) / a[i * n + i];
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn factorize_avx2(n: usize, a: &mut [f64], piv: &mut [usize]) -> Result<()> {
    factorize_impl(n, a, piv)
}

/// Right-looking elimination with partial pivoting; the same IEEE operations whatever the SIMD width.
#[inline(always)]
fn factorize_impl(n: usize, a: &mut [f64], piv: &mut [usize]) -> Result<()> {
    for k in 0..n {
        // pivot search in column k
        let mut p = k;
        let mut best = a[k * n + k].abs();
        for i in k + 1..n {
            let v = a[i * n + k].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if best == 0.0 || !best.is_finite() {
            return Err(Error::Singular(format!(
                "pivot {k} of {n} is {best}: the discretised body is degenerate"
            )));
        }
        piv[k] = p;
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
        }
        let inv = 1.0 / a[k * n + k];
        let (top, bottom) = a.split_at_mut((k + 1) * n);
        let row_k = &top[k * n + k + 1..k * n + n];
        for i in 0..n - k - 1 {
            let row = &mut bottom[i * n..(i + 1) * n];
            let m = row[k] * inv;
            row[k] = m;
            if m != 0.0 {
                for (x, &y) in row[k + 1..].iter_mut().zip(row_k) {
                    *x -= m * y;
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_nonsymmetric_system() {
        let n = 5;
        let mut lu = DenseLu::new(n);
        let m: Vec<f64> = (0..n * n)
            .map(|k| ((k * 7 + 3) % 11) as f64 - 5.0 + if k % (n + 1) == 0 { 20.0 } else { 0.0 })
            .collect();
        lu.matrix_mut().copy_from_slice(&m);
        lu.factorize().unwrap();
        let x: Vec<f64> = (0..n).map(|i| i as f64 - 1.5).collect();
        let mut b: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| m[i * n + j] * x[j]).sum())
            .collect();
        lu.solve_in_place(&mut b);
        for i in 0..n {
            assert!((b[i] - x[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn singular_matrix_is_an_error() {
        let mut lu = DenseLu::new(2);
        lu.matrix_mut().copy_from_slice(&[1.0, 2.0, 2.0, 4.0]);
        assert!(matches!(lu.factorize(), Err(Error::Singular(_))));
    }
}
