//! Gauss-Legendre nodes and Lagrange interpolation on `[0, 1]`, for the fast time integrator.
//!
//! In free space the body-frame velocity of a swimmer depends on its shape and shape rate only, so over
//! one control step it is a smooth function of time that `K` samples at Gauss nodes determine to high
//! order. [`StepRule`] precomputes everything that integrates the rigid-body motion from those samples:
//! the Lagrange basis at the nodes of a finer Gauss rule and its running integrals.

use crate::math::Elementary;

/// Gauss-Legendre nodes and weights on `[0, 1]` with `n` points (Newton on the Legendre polynomial).
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n {
        // initial guess (Chebyshev-like), then Newton
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).dcos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            if n == 1 {
                p1 = z;
                p0 = 1.0;
            }
            dp = n as f64 * (z * p1 - p0) / (z * z - 1.0);
            let dz = p1 / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[n - 1 - i] = 0.5 * (1.0 + z);
        w[n - 1 - i] = 1.0 / ((1.0 - z * z) * dp * dp);
    }
    (x, w)
}

/// Lagrange basis polynomial `k` of `nodes` evaluated at `t`.
pub fn lagrange(nodes: &[f64], k: usize, t: f64) -> f64 {
    nodes
        .iter()
        .enumerate()
        .filter(|&(j, _)| j != k)
        .map(|(_, &xj)| (t - xj) / (nodes[k] - xj))
        .product()
}

/// Quadrature of the rigid motion over `[0, end]` (a fraction of the step) from the `K` samples.
#[derive(Debug, Clone)]
pub struct Segment {
    /// Fine quadrature weights on `[0, end]`.
    pub weights: Vec<f64>,
    /// `basis[m][k]` = `L_k(sigma_m)`.
    pub basis: Vec<Vec<f64>>,
    /// `integral[m][k]` = `int_0^{sigma_m} L_k`.
    pub integral: Vec<Vec<f64>>,
    /// `int_0^end L_k`.
    pub end_integral: Vec<f64>,
}

/// Precomputed quadrature for integrating a rigid motion over one step from `K` velocity samples.
#[derive(Debug, Clone)]
pub struct StepRule {
    /// Sample times (fractions of the step).
    pub nodes: Vec<f64>,
    /// Weights of the sample nodes (for averaging sampled scalars such as pressure).
    pub node_weights: Vec<f64>,
    /// `segments[s]` integrates over `[0, nodes[s]]`; the last one over the whole step `[0, 1]`.
    pub segments: Vec<Segment>,
}

impl StepRule {
    /// A rule with `k` samples and `m` fine points per segment.
    pub fn new(k: usize, m: usize) -> Self {
        let (nodes, node_weights) = gauss_legendre(k);
        let (fine, fine_weights) = gauss_legendre(m);
        let (g, gw) = gauss_legendre(k + 2);
        // int_0^s L_j = s * sum_g gw_g L_j(s * g_g), exact for degree k-1 polynomials
        let int_to = |s: f64, j: usize| {
            s * g
                .iter()
                .zip(&gw)
                .map(|(&x, &w)| w * lagrange(&nodes, j, s * x))
                .sum::<f64>()
        };
        let segment = |end: f64| {
            let sig: Vec<f64> = fine.iter().map(|f| f * end).collect();
            Segment {
                weights: fine_weights.iter().map(|w| w * end).collect(),
                basis: sig
                    .iter()
                    .map(|&s| (0..k).map(|j| lagrange(&nodes, j, s)).collect())
                    .collect(),
                integral: sig
                    .iter()
                    .map(|&s| (0..k).map(|j| int_to(s, j)).collect())
                    .collect(),
                end_integral: (0..k).map(|j| int_to(end, j)).collect(),
            }
        };
        let mut segments: Vec<Segment> = nodes.iter().map(|&t| segment(t)).collect();
        segments.push(segment(1.0));
        StepRule {
            nodes,
            node_weights,
            segments,
        }
    }

    /// Displacement (in the frame of angle `a0`, i.e. already rotated) and angle change over segment
    /// `seg`, for a step of length `dt` and body-frame samples `v[k] = [u, v, w]`.
    pub fn rigid_increment(&self, seg: usize, dt: f64, a0: f64, v: &[[f64; 3]]) -> ([f64; 2], f64) {
        let sg = &self.segments[seg];
        let mut dx = [0.0; 2];
        for (m, fw) in sg.weights.iter().enumerate() {
            let mut ang = a0;
            let mut vel = [0.0; 2];
            for (s, vs) in v.iter().enumerate() {
                ang += dt * vs[2] * sg.integral[m][s];
                vel[0] += vs[0] * sg.basis[m][s];
                vel[1] += vs[1] * sg.basis[m][s];
            }
            let (sn, cs) = ang.dsin_cos();
            dx[0] += fw * (cs * vel[0] - sn * vel[1]);
            dx[1] += fw * (sn * vel[0] + cs * vel[1]);
        }
        let dang: f64 = v
            .iter()
            .zip(&sg.end_integral)
            .map(|(vs, i)| vs[2] * i)
            .sum();
        ([dt * dx[0], dt * dx[1]], dt * dang)
    }
}
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        for n in 1..9 {
            let (x, w) = gauss_legendre(n);
            for p in 0..2 * n {
                let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(p as i32)).sum();
                assert!((q - 1.0 / (p as f64 + 1.0)).abs() < 1e-13, "n={n} p={p}");
            }
        }
    }
}
