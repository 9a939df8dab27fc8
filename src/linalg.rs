//! A small dense LU factorisation with partial pivoting, in place, allocation-free.
//!
//! The Stokes system with NEAREST quadrature is dense, non-symmetric and small (80x80 for the default
//! chain and ring), and it is factorised several times per control step. nalgebra's `LU` takes its
//! matrix by value, so reusing one buffer across solves is not possible without a copy and an
//! allocation; this row-major in-place version reuses one buffer. Its inner loop is a contiguous
//! update of one row by four pivot rows at once, in [`crate::simd::F64x4`] packs (AVX2 natively,
//! explicit `f64x2` on wasm). `chemoswim bench` compares it
//! with nalgebra's `LU` on the same matrix (see docs/performance.md).

use crate::math::Elementary;

use crate::error::{Error, Result};
use crate::simd::{F64x4, Lanes, LANES};

/// An in-place LU factorisation `P A = L U` of a square row-major matrix.
#[derive(Debug, Clone)]
pub struct DenseLu {
    n: usize,
    a: Vec<f64>,
    piv: Vec<usize>,
    /// The pivot rows of one panel, packed for the trailing update (see [`pack_panel`]).
    packed: Vec<f64>,
}

impl DenseLu {
    /// Creates a workspace for `n x n` systems.
    pub fn new(n: usize) -> Self {
        DenseLu {
            n,
            a: vec![0.0; n * n],
            piv: vec![0; n],
            packed: vec![0.0; PANEL * n.next_multiple_of(LANES)],
        }
    }

    /// Mutable row-major storage of the matrix to factorise; fill it, then call [`DenseLu::factorize`].
    pub fn matrix_mut(&mut self) -> &mut [f64] {
        &mut self.a
    }

    /// Factorises the matrix in place. Fails if a pivot is zero or not finite.
    pub fn factorize(&mut self) -> Result<()> {
        let (n, a, piv, packed) = (self.n, &mut self.a, &mut self.piv, &mut self.packed);
        crate::simd::dispatch(
            #[inline(always)]
            || factorize_impl(n, a, piv, packed),
        )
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

/// Columns eliminated per pass over the trailing matrix.
const PANEL: usize = 4;

/// Right-looking elimination with partial pivoting, [`PANEL`] columns per pass over the trailing rows.
///
/// Eliminating columns `k, k + 1, ...` one at a time updates every trailing element once per column,
/// `x -= m_k u_k`. Here the columns of a panel are eliminated first (pivot search, multipliers and the
/// update of the panel's own columns), and then every trailing row receives the panel's updates in
/// one pass, `x = (((x - m_k u_k) - m_{k+1} u_{k+1}) - ...)`: a quarter of the loads and stores, and
/// the same IEEE operations in the same order as one column at a time, since a pivot search and the
/// multipliers of a column only need that column up to date, and a row swap commutes with the pending
/// row-local update (a pivot row receives its pending update when it is chosen). Zero multipliers are
/// skipped as in the column-at-a-time loop. Results are bit-identical whatever the SIMD width.
#[inline(always)]
fn factorize_impl(n: usize, a: &mut [f64], piv: &mut [usize], packed: &mut [f64]) -> Result<()> {
    for k in (0..n).step_by(PANEL) {
        let end = n.min(k + PANEL);
        for c in k..end {
            pivot(n, a, piv, c)?;
            let (top, bottom) = a.split_at_mut(c * n);
            let row_c = &mut bottom[..n];
            // the pending update of the new pivot row by the panel's earlier columns
            for (r, u) in top[k * n..].chunks_exact(n).enumerate() {
                let m = row_c[k + r];
                if m != 0.0 {
                    sub_scaled(&mut row_c[end..], m, &u[end..]);
                }
            }
            // multipliers of column c, update of the panel's later columns
            let (top, bottom) = a.split_at_mut((c + 1) * n);
            let u = &top[c * n + c + 1..c * n + end];
            let inv = 1.0 / top[c * n + c];
            for row in bottom.chunks_exact_mut(n) {
                let m = row[c] * inv;
                row[c] = m;
                if m != 0.0 {
                    for (x, y) in row[c + 1..end].iter_mut().zip(u) {
                        *x -= m * y;
                    }
                }
            }
        }
        if end == n {
            break;
        }
        // the panel's updates of the trailing rows, in one pass
        let (top, bottom) = a.split_at_mut(end * n);
        let u: [&[f64]; PANEL] = std::array::from_fn(|j| &top[(k + j) * n + end..(k + j + 1) * n]);
        pack_panel(u, packed);
        for row in bottom.chunks_exact_mut(n) {
            let (left, x) = row.split_at_mut(end);
            let m: [f64; PANEL] = left[k..].try_into().expect("panel width");
            if m.iter().all(|&m| m != 0.0) {
                sub_packed(x, m, packed);
            } else {
                for (&m, u) in m.iter().zip(u) {
                    if m != 0.0 {
                        sub_scaled(x, m, u);
                    }
                }
            }
        }
    }
    Ok(())
}

/// Result of a [`Gmres::solve`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GmresReport {
    /// Krylov iterations (operator applications) used.
    pub iterations: usize,
    /// Final relative residual `|b - A x| / |b|` (the Arnoldi estimate, exact in exact arithmetic).
    pub residual: f64,
}

/// Full (unrestarted) GMRES with modified Gram-Schmidt and Givens rotations, allocation-free after
/// construction. For systems small enough that `n + 1` Krylov vectors fit (the body system, order 83).
#[derive(Debug, Clone)]
pub struct Gmres {
    n: usize,
    v: Vec<f64>,
    h: Vec<f64>,
    cs: Vec<f64>,
    sn: Vec<f64>,
    g: Vec<f64>,
    w: Vec<f64>,
}

impl Gmres {
    /// A workspace for systems of order `n` (at most `n` iterations).
    pub fn new(n: usize) -> Self {
        Gmres {
            n,
            v: vec![0.0; (n + 1) * n],
            h: vec![0.0; (n + 1) * n],
            cs: vec![0.0; n],
            sn: vec![0.0; n],
            g: vec![0.0; n + 1],
            w: vec![0.0; n],
        }
    }

    /// Solves `A x = b` from `x = 0` until the relative residual is below `tol` (or after `n`
    /// iterations); `apply(v, out)` writes `A v` into `out`. `x` receives the solution.
    pub fn solve(
        &mut self,
        b: &[f64],
        x: &mut [f64],
        tol: f64,
        mut apply: impl FnMut(&[f64], &mut [f64]),
    ) -> GmresReport {
        let n = self.n;
        x[..n].fill(0.0);
        let beta = b[..n].iter().map(|v| v * v).sum::<f64>().sqrt();
        if beta == 0.0 {
            return GmresReport::default();
        }
        for (v, bi) in self.v[..n].iter_mut().zip(b) {
            *v = bi / beta;
        }
        self.g.fill(0.0);
        self.g[0] = beta;
        let mut k = 0;
        let mut residual = 1.0;
        while k < n && residual > tol {
            let (basis, rest) = self.v.split_at_mut((k + 1) * n);
            apply(&basis[k * n..], &mut self.w);
            // modified Gram-Schmidt against v_0..v_k; column k of H is h[k * (n + 1) ..]
            let hk = &mut self.h[k * (n + 1)..(k + 1) * (n + 1)];
            for (i, hi) in hk.iter_mut().enumerate().take(k + 1) {
                let vi = &basis[i * n..(i + 1) * n];
                let d: f64 = vi.iter().zip(&self.w).map(|(a, b)| a * b).sum();
                *hi = d;
                for (wj, vj) in self.w.iter_mut().zip(vi) {
                    *wj -= d * vj;
                }
            }
            let norm = self.w.iter().map(|v| v * v).sum::<f64>().sqrt();
            hk[k + 1] = norm;
            if norm > 0.0 {
                for (v, w) in rest[..n].iter_mut().zip(&self.w) {
                    *v = w / norm;
                }
            }
            // previous rotations, then a new one to zero h[k+1]
            for i in 0..k {
                let (a, b) = (hk[i], hk[i + 1]);
                hk[i] = self.cs[i] * a + self.sn[i] * b;
                hk[i + 1] = -self.sn[i] * a + self.cs[i] * b;
            }
            let (a, b) = (hk[k], hk[k + 1]);
            let r = a.dhypot(b);
            let (c, s) = if r == 0.0 { (1.0, 0.0) } else { (a / r, b / r) };
            self.cs[k] = c;
            self.sn[k] = s;
            hk[k] = r;
            hk[k + 1] = 0.0;
            self.g[k + 1] = -s * self.g[k];
            self.g[k] *= c;
            residual = self.g[k + 1].abs() / beta;
            k += 1;
            if norm == 0.0 {
                break; // happy breakdown: the Krylov space is invariant, the solution is exact
            }
        }
        // back substitution R y = g (y overwrites g), x = V y
        for i in (0..k).rev() {
            let mut s = self.g[i];
            for j in i + 1..k {
                s -= self.h[j * (n + 1) + i] * self.g[j];
            }
            self.g[i] = s / self.h[i * (n + 1) + i];
        }
        for j in 0..k {
            let yj = self.g[j];
            for (xi, vi) in x[..n].iter_mut().zip(&self.v[j * n..(j + 1) * n]) {
                *xi += yj * vi;
            }
        }
        GmresReport {
            iterations: k,
            residual,
        }
    }

    /// The coefficients `y` of the last solution `x = sum_j y_j v_j` in the Krylov basis (`v_0 =
    /// b / |b|`, ...), for a caller that kept the images of the basis vectors; `iterations` as reported.
    pub fn coefficients(&self, iterations: usize) -> &[f64] {
        &self.g[..iterations]
    }
}

/// Partial pivoting for column `k`: finds the largest `|a[i][k]|`, `i >= k`, records it in `piv[k]`
/// and swaps the rows. Fails if that pivot is zero or not finite.
#[inline(always)]
fn pivot(n: usize, a: &mut [f64], piv: &mut [usize], k: usize) -> Result<()> {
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
        let (top, bottom) = a.split_at_mut(p * n);
        top[k * n..(k + 1) * n].swap_with_slice(&mut bottom[..n]);
    }
    Ok(())
}

/// Packs the trailing parts of the [`PANEL`] pivot rows `u` for [`sub_packed`]: for every chunk `c` of
/// [`LANES`] columns, `u[0][c], u[1][c], ...` one after the other (zero-padded past the end), so that
/// the update reads one contiguous stream.
#[inline(always)]
fn pack_panel(u: [&[f64]; PANEL], packed: &mut [f64]) {
    for (c, chunk) in packed[..u[0].len().div_ceil(LANES) * PANEL * LANES]
        .chunks_exact_mut(PANEL * LANES)
        .enumerate()
    {
        for (dst, row) in chunk.chunks_exact_mut(LANES).zip(u) {
            F64x4::load_partial(&row[c * LANES..]).store(dst.try_into().expect("exact chunk"));
        }
    }
}

/// `x = (((x - m[0] u[0]) - m[1] u[1]) - m[2] u[2]) - m[3] u[3]` element-wise, with the pivot rows `u`
/// packed by [`pack_panel`].
#[inline(always)]
fn sub_packed(x: &mut [f64], m: [f64; PANEL], packed: &[f64]) {
    let m = m.map(F64x4::splat);
    update_chunks(
        x,
        #[inline(always)]
        |c, mut v| {
            let u = &packed[c * PANEL * LANES..(c + 1) * PANEL * LANES];
            for (m, u) in m.iter().zip(u.chunks_exact(LANES)) {
                v = v - *m * F64x4::load(u.try_into().expect("exact chunk"));
            }
            v
        },
    )
}

/// `x -= m y` element-wise (one rank-1 update of one row).
#[inline(always)]
fn sub_scaled(x: &mut [f64], m: f64, y: &[f64]) {
    let m = F64x4::splat(m);
    update_chunks(
        x,
        #[inline(always)]
        |c, v| v - m * F64x4::load_partial(y.get(c * LANES..).unwrap_or_default()),
    )
}

/// Replaces every chunk `c` of [`LANES`] elements of `x` by `f(c, chunk)`; the last, partial chunk is
/// zero-padded and only its elements in `x` are written back.
#[inline(always)]
fn update_chunks(x: &mut [f64], mut f: impl FnMut(usize, F64x4) -> F64x4) {
    let mut chunks = x.chunks_exact_mut(LANES);
    let mut c = 0;
    for xc in &mut chunks {
        let xc: &mut [f64; LANES] = xc.try_into().expect("exact chunk");
        f(c, F64x4::load(xc)).store(xc);
        c += 1;
    }
    let rest = chunks.into_remainder();
    if !rest.is_empty() {
        f(c, F64x4::load_partial(rest)).store_partial(rest);
    }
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

    #[test]
    fn gmres_solves_a_nonsymmetric_system() {
        let n = 30;
        let m: Vec<f64> = (0..n * n)
            .map(|k| {
                0.05 * (((k * 7 + 3) % 11) as f64 - 5.0) + if k % (n + 1) == 0 { 2.0 } else { 0.0 }
            })
            .collect();
        let x: Vec<f64> = (0..n).map(|i| (i as f64).dsin()).collect();
        let b: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| m[i * n + j] * x[j]).sum())
            .collect();
        let mut g = Gmres::new(n);
        let mut y = vec![0.0; n];
        let rep = g.solve(&b, &mut y, 1e-13, |v, out| {
            for i in 0..n {
                out[i] = (0..n).map(|j| m[i * n + j] * v[j]).sum();
            }
        });
        assert!(rep.residual <= 1e-13 && rep.iterations <= n, "{rep:?}");
        for i in 0..n {
            assert!((y[i] - x[i]).abs() < 1e-11, "{} vs {}", y[i], x[i]);
        }
    }
}
