//! Multi-layer perceptron with tanh hidden units and a linear output.
//!
//! Written by hand (no ML framework) because the crate must run inside a
//! browser Web Worker and the networks are tiny (tens of inputs, 64-wide).
//!
//! * All parameters live in **one flat `Vec<f64>`** (per layer: weights
//!   row-major `[out][in]` as in PyTorch's `nn.Linear`, then bias), so Adam,
//!   gradient-norm clipping and serialisation are simple loops.
//! * The single-observation forward pass ([`Mlp::forward`]) writes into a
//!   preallocated [`MlpWorkspace`] and allocates nothing: it runs once per env
//!   step.
//! * Minibatch training uses [`Mlp::forward_batch`] / [`Mlp::backward_batch`]
//!   with a [`BatchWorkspace`] that keeps the activations for hand-written
//!   backprop. Loops are ordered so that every inner loop walks contiguous
//!   memory; dot products use four fixed accumulators (deterministic order,
//!   hence identical on every platform, and ~3x faster than a naive sum).
//! * Initialisation is orthogonal (Gram–Schmidt QR of a Gaussian matrix, with
//!   the same shape convention as `torch.nn.init.orthogonal_`) with zero biases,
//!   as in CleanRL: gain √2 for hidden layers and a caller-chosen gain for the
//!   output layer (0.01 policy head, 1.0 value head).
//! * `tanh` is [`crate::math::tanh`], so results do not depend on the
//!   platform's libm.

use crate::math;
use crate::rng::Rng;

/// A fully connected network `sizes[0] -> sizes[1] -> … -> sizes[L]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Mlp {
    sizes: Vec<usize>,
    params: Vec<f64>,
    /// Offset of each layer's weight block in `params`.
    offsets: Vec<usize>,
}

/// Buffers for the allocation-free single-observation forward pass.
#[derive(Clone, Debug)]
pub struct MlpWorkspace {
    acts: Vec<Vec<f64>>,
}

/// Buffers for batched forward/backward passes (up to `capacity` rows).
#[derive(Clone, Debug)]
pub struct BatchWorkspace {
    capacity: usize,
    rows: usize,
    /// `acts[0]` = input copy, `acts[l+1]` = output of layer `l`.
    acts: Vec<Vec<f64>>,
    delta: Vec<f64>,
    delta_next: Vec<f64>,
}

#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    debug_assert_eq!(a.len(), b.len());
    let mut acc = [0.0f64; 4];
    let ca = a.chunks_exact(4);
    let cb = b.chunks_exact(4);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        acc[0] += x[0] * y[0];
        acc[1] += x[1] * y[1];
        acc[2] += x[2] * y[2];
        acc[3] += x[3] * y[3];
    }
    let mut tail = 0.0;
    for (x, y) in ra.iter().zip(rb) {
        tail += x * y;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

#[inline]
fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += alpha * xi;
    }
}

impl Mlp {
    /// Network with all parameters zero. `sizes` = `[inputs, hidden…, outputs]`.
    ///
    /// # Panics
    /// If fewer than two sizes are given or any size is zero.
    pub fn zeros(sizes: &[usize]) -> Mlp {
        assert!(
            sizes.len() >= 2,
            "an MLP needs at least input and output sizes"
        );
        assert!(sizes.iter().all(|&s| s > 0), "layer sizes must be positive");
        let mut offsets = Vec::with_capacity(sizes.len() - 1);
        let mut n = 0;
        for w in sizes.windows(2) {
            offsets.push(n);
            n += w[0] * w[1] + w[1];
        }
        Mlp {
            sizes: sizes.to_vec(),
            params: vec![0.0; n],
            offsets,
        }
    }

    /// CleanRL-style init: orthogonal weights (gain √2 on hidden layers,
    /// `output_gain` on the last layer), zero biases.
    pub fn orthogonal(sizes: &[usize], output_gain: f64, rng: &mut Rng) -> Mlp {
        let mut m = Mlp::zeros(sizes);
        let layers = m.num_layers();
        for l in 0..layers {
            let gain = if l + 1 == layers {
                output_gain
            } else {
                std::f64::consts::SQRT_2
            };
            let (n_in, n_out) = (m.sizes[l], m.sizes[l + 1]);
            let w = orthogonal_matrix(n_out, n_in, gain, rng);
            m.weights_mut(l).copy_from_slice(&w);
        }
        m
    }

    /// Layer sizes `[inputs, hidden…, outputs]`.
    pub fn sizes(&self) -> &[usize] {
        &self.sizes
    }
    /// Number of inputs.
    pub fn input_size(&self) -> usize {
        self.sizes[0]
    }
    /// Number of outputs.
    pub fn output_size(&self) -> usize {
        *self.sizes.last().unwrap()
    }
    /// Number of affine layers.
    pub fn num_layers(&self) -> usize {
        self.sizes.len() - 1
    }
    /// All parameters, flat (see module docs for the layout).
    pub fn params(&self) -> &[f64] {
        &self.params
    }
    /// Mutable flat parameters.
    pub fn params_mut(&mut self) -> &mut [f64] {
        &mut self.params
    }
    /// Total number of parameters.
    pub fn num_params(&self) -> usize {
        self.params.len()
    }
    /// Weights of layer `l`, row-major `[out][in]`.
    pub fn weights(&self, l: usize) -> &[f64] {
        let o = self.offsets[l];
        &self.params[o..o + self.sizes[l] * self.sizes[l + 1]]
    }
    /// Mutable weights of layer `l`.
    pub fn weights_mut(&mut self, l: usize) -> &mut [f64] {
        let o = self.offsets[l];
        let n = self.sizes[l] * self.sizes[l + 1];
        &mut self.params[o..o + n]
    }
    /// Bias of layer `l`.
    pub fn bias(&self, l: usize) -> &[f64] {
        let o = self.offsets[l] + self.sizes[l] * self.sizes[l + 1];
        &self.params[o..o + self.sizes[l + 1]]
    }
    /// Mutable bias of layer `l`.
    pub fn bias_mut(&mut self, l: usize) -> &mut [f64] {
        let o = self.offsets[l] + self.sizes[l] * self.sizes[l + 1];
        let n = self.sizes[l + 1];
        &mut self.params[o..o + n]
    }

    /// Workspace for [`Mlp::forward`].
    pub fn workspace(&self) -> MlpWorkspace {
        MlpWorkspace {
            acts: self.sizes[1..].iter().map(|&s| vec![0.0; s]).collect(),
        }
    }

    /// Workspace for batches of up to `capacity` rows.
    pub fn batch_workspace(&self, capacity: usize) -> BatchWorkspace {
        let widest = *self.sizes.iter().max().unwrap();
        BatchWorkspace {
            capacity,
            rows: 0,
            acts: self
                .sizes
                .iter()
                .map(|&s| vec![0.0; s * capacity])
                .collect(),
            delta: vec![0.0; widest * capacity],
            delta_next: vec![0.0; widest * capacity],
        }
    }

    /// Forward pass for one input; allocation-free. Returns the output slice.
    ///
    /// # Panics
    /// If `x.len() != input_size()` or the workspace belongs to another shape.
    pub fn forward<'w>(&self, x: &[f64], ws: &'w mut MlpWorkspace) -> &'w [f64] {
        assert_eq!(x.len(), self.sizes[0], "Mlp::forward: input length");
        assert_eq!(
            ws.acts.len(),
            self.num_layers(),
            "Mlp::forward: workspace shape"
        );
        let layers = self.num_layers();
        for l in 0..layers {
            let (prev, rest) = ws.acts.split_at_mut(l);
            let input: &[f64] = if l == 0 { x } else { &prev[l - 1] };
            let out = &mut rest[0];
            let n_in = self.sizes[l];
            let w = self.weights(l);
            let b = self.bias(l);
            let hidden = l + 1 < layers;
            for (o, out_o) in out.iter_mut().enumerate() {
                let z = b[o] + dot(&w[o * n_in..(o + 1) * n_in], input);
                *out_o = if hidden { math::tanh(z) } else { z };
            }
        }
        &ws.acts[layers - 1]
    }

    /// Batched forward pass over `rows` inputs stored row-major in `x`
    /// (`rows * input_size()` values). Keeps activations for [`Mlp::backward_batch`].
    /// Returns the `rows * output_size()` outputs.
    ///
    /// # Panics
    /// If `rows` exceeds the workspace capacity or `x` has the wrong length.
    pub fn forward_batch<'w>(
        &self,
        x: &[f64],
        rows: usize,
        ws: &'w mut BatchWorkspace,
    ) -> &'w [f64] {
        assert!(
            rows <= ws.capacity,
            "forward_batch: {rows} rows > capacity {}",
            ws.capacity
        );
        assert_eq!(x.len(), rows * self.sizes[0], "forward_batch: input length");
        ws.rows = rows;
        ws.acts[0][..x.len()].copy_from_slice(x);
        let layers = self.num_layers();
        for l in 0..layers {
            let (n_in, n_out) = (self.sizes[l], self.sizes[l + 1]);
            let (lo, hi) = ws.acts.split_at_mut(l + 1);
            let input = &lo[l][..rows * n_in];
            let out = &mut hi[0][..rows * n_out];
            let w = self.weights(l);
            let b = self.bias(l);
            let hidden = l + 1 < layers;
            for r in 0..rows {
                let xin = &input[r * n_in..(r + 1) * n_in];
                let yo = &mut out[r * n_out..(r + 1) * n_out];
                for (o, y) in yo.iter_mut().enumerate() {
                    let z = b[o] + dot(&w[o * n_in..(o + 1) * n_in], xin);
                    *y = if hidden { math::tanh(z) } else { z };
                }
            }
        }
        &ws.acts[layers][..rows * self.output_size()]
    }

    /// Backprop of the last [`Mlp::forward_batch`]: given `d_out` = ∂L/∂output
    /// (`rows * output_size()`), **adds** ∂L/∂params into `grad` (flat layout).
    ///
    /// # Panics
    /// On length mismatches.
    pub fn backward_batch(&self, d_out: &[f64], ws: &mut BatchWorkspace, grad: &mut [f64]) {
        let rows = ws.rows;
        assert_eq!(
            d_out.len(),
            rows * self.output_size(),
            "backward_batch: d_out length"
        );
        assert_eq!(grad.len(), self.params.len(), "backward_batch: grad length");
        let layers = self.num_layers();
        ws.delta[..d_out.len()].copy_from_slice(d_out);
        for l in (0..layers).rev() {
            let (n_in, n_out) = (self.sizes[l], self.sizes[l + 1]);
            let delta = &mut ws.delta[..rows * n_out];
            if l + 1 < layers {
                // through tanh: dz = dh * (1 - h²)
                for (d, h) in delta.iter_mut().zip(&ws.acts[l + 1][..rows * n_out]) {
                    *d *= 1.0 - h * h;
                }
            }
            let input = &ws.acts[l][..rows * n_in];
            let off = self.offsets[l];
            let (gw, rest) = grad[off..].split_at_mut(n_in * n_out);
            let gb = &mut rest[..n_out];
            for r in 0..rows {
                let xin = &input[r * n_in..(r + 1) * n_in];
                let dr = &delta[r * n_out..(r + 1) * n_out];
                for (o, &d) in dr.iter().enumerate() {
                    if d != 0.0 {
                        axpy(d, xin, &mut gw[o * n_in..(o + 1) * n_in]);
                        gb[o] += d;
                    }
                }
            }
            if l > 0 {
                let w = self.weights(l);
                let next = &mut ws.delta_next[..rows * n_in];
                next.fill(0.0);
                for r in 0..rows {
                    let dr = &delta[r * n_out..(r + 1) * n_out];
                    let nr = &mut next[r * n_in..(r + 1) * n_in];
                    for (o, &d) in dr.iter().enumerate() {
                        if d != 0.0 {
                            axpy(d, &w[o * n_in..(o + 1) * n_in], nr);
                        }
                    }
                }
                std::mem::swap(&mut ws.delta, &mut ws.delta_next);
            }
        }
    }
}

/// `rows x cols` matrix (row-major) with orthonormal rows or columns (whichever
/// are fewer), scaled by `gain`; same convention as `torch.nn.init.orthogonal_`.
pub fn orthogonal_matrix(rows: usize, cols: usize, gain: f64, rng: &mut Rng) -> Vec<f64> {
    // Work on an m x n matrix with m >= n, orthonormalising its n columns.
    let (m, n) = if rows >= cols {
        (rows, cols)
    } else {
        (cols, rows)
    };
    // Column-major storage: column j is a[j*m..(j+1)*m].
    let mut a = vec![0.0; m * n];
    for j in 0..n {
        loop {
            for v in a[j * m..(j + 1) * m].iter_mut() {
                *v = rng.normal();
            }
            // Modified Gram–Schmidt, twice for numerical orthogonality.
            for _ in 0..2 {
                for k in 0..j {
                    let (done, cur) = a.split_at_mut(j * m);
                    let qk = &done[k * m..(k + 1) * m];
                    let col = &mut cur[..m];
                    let p = dot(qk, col);
                    axpy(-p, qk, col);
                }
            }
            let col = &mut a[j * m..(j + 1) * m];
            let norm = dot(col, col).sqrt();
            if norm > 1e-8 {
                col.iter_mut().for_each(|v| *v /= norm);
                break;
            }
        }
    }
    let mut out = vec![0.0; rows * cols];
    for j in 0..n {
        for i in 0..m {
            let v = gain * a[j * m + i];
            if rows >= cols {
                out[i * cols + j] = v; // Q is rows x cols
            } else {
                out[j * cols + i] = v; // Qᵀ
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn loss(m: &Mlp, x: &[f64], rows: usize, c: &[f64]) -> f64 {
        // L = Σ c ⊙ y + 0.5 Σ y²  (nonlinear in the output too)
        let mut ws = m.batch_workspace(rows);
        let y = m.forward_batch(x, rows, &mut ws);
        y.iter().zip(c).map(|(y, c)| c * y + 0.5 * y * y).sum()
    }

    #[test]
    fn gradients_match_central_finite_differences() {
        let mut rng = Rng::new(11);
        let mut m = Mlp::orthogonal(&[5, 7, 6, 3], 1.0, &mut rng);
        for b in m.params_mut() {
            *b += 0.1 * rng.normal(); // non-zero biases too
        }
        let rows = 4;
        let x: Vec<f64> = (0..rows * 5).map(|_| rng.normal()).collect();
        let c: Vec<f64> = (0..rows * 3).map(|_| rng.normal()).collect();
        let mut ws = m.batch_workspace(rows);
        let y = m.forward_batch(&x, rows, &mut ws).to_vec();
        let d_out: Vec<f64> = y.iter().zip(&c).map(|(y, c)| c + y).collect();
        let mut grad = vec![0.0; m.num_params()];
        m.backward_batch(&d_out, &mut ws, &mut grad);
        let h = 1e-5;
        let mut worst: f64 = 0.0;
        for (i, &g) in grad.iter().enumerate() {
            let orig = m.params()[i];
            m.params_mut()[i] = orig + h;
            let lp = loss(&m, &x, rows, &c);
            m.params_mut()[i] = orig - h;
            let lm = loss(&m, &x, rows, &c);
            m.params_mut()[i] = orig;
            let fd = (lp - lm) / (2.0 * h);
            let rel = (fd - g).abs() / (fd.abs().max(g.abs()).max(1e-3));
            worst = worst.max(rel);
        }
        assert!(worst < 1e-6, "worst relative gradient error {worst}");
    }

    #[test]
    fn single_and_batched_forward_agree() {
        let mut rng = Rng::new(12);
        let m = Mlp::orthogonal(&[9, 64, 64, 9], 0.01, &mut rng);
        let x: Vec<f64> = (0..3 * 9).map(|_| rng.normal()).collect();
        let mut bw = m.batch_workspace(3);
        let yb = m.forward_batch(&x, 3, &mut bw).to_vec();
        let mut ws = m.workspace();
        for r in 0..3 {
            let y = m.forward(&x[r * 9..(r + 1) * 9], &mut ws);
            assert_eq!(y, &yb[r * 9..(r + 1) * 9]);
        }
    }

    #[test]
    fn orthogonal_init_is_orthogonal() {
        let mut rng = Rng::new(13);
        for &(r, c) in &[(64usize, 9usize), (9, 64), (64, 64), (1, 64)] {
            let w = orthogonal_matrix(r, c, 1.0, &mut rng);
            let (small, big) = (r.min(c), r.max(c));
            for a in 0..small {
                for b in 0..small {
                    let mut s = 0.0;
                    for k in 0..big {
                        let (x, y) = if r >= c {
                            (w[k * c + a], w[k * c + b])
                        } else {
                            (w[a * c + k], w[b * c + k])
                        };
                        s += x * y;
                    }
                    let want = if a == b { 1.0 } else { 0.0 };
                    assert!((s - want).abs() < 1e-12, "{r}x{c}: <{a},{b}> = {s}");
                }
            }
        }
        let m = Mlp::orthogonal(&[4, 8, 2], 0.01, &mut rng);
        assert!(m.bias(0).iter().chain(m.bias(1)).all(|&b| b == 0.0));
        let row_norm: f64 = m.weights(1)[..8].iter().map(|w| w * w).sum::<f64>().sqrt();
        assert!((row_norm - 0.01).abs() < 1e-12);
    }

    /// `cargo test --release -- --ignored --nocapture bench_forward`
    #[test]
    #[ignore]
    fn bench_forward() {
        let mut rng = Rng::new(1);
        let m = Mlp::orthogonal(&[9, 64, 64, 9], 0.01, &mut rng);
        let mut ws = m.workspace();
        let mut x = vec![0.1; 9];
        let n = 200_000;
        let t = std::time::Instant::now();
        let mut acc = 0.0;
        for i in 0..n {
            x[i % 9] += 1e-3;
            acc += m.forward(&x, &mut ws)[0];
        }
        let ns = t.elapsed().as_nanos() as f64 / n as f64;
        println!("9-64-64-9 forward: {ns:.0} ns/call (checksum {acc})");
    }
}
