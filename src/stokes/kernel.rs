//! Regularized Stokeslet kernels of Cortez, Fauci & Medovikov (2005), restricted to the plane.
//!
//! With `d = x - y`, `r = |d|` and blob size `eps`, the velocity at `x` due to a point force `f` at `y`
//! is `S(x, y) f` with `S_ij = [delta_ij (r^2 + 2 eps^2) + d_i d_j] / (8 pi mu (r^2 + eps^2)^{3/2})`
//! and the pressure is `(f . d)(2 r^2 + 5 eps^2) / (8 pi (r^2 + eps^2)^{5/2})`. All points and forces lie
//! in `z = 0`, where the `z` velocity vanishes identically, so only the 2x2 in-plane block is needed.
//! `f` is the force exerted *on the fluid*.

use std::f64::consts::PI;

/// `1 / (8 pi)`, the Stokeslet prefactor for unit viscosity.
pub const INV_8PI: f64 = 1.0 / (8.0 * PI);

/// The in-plane 2x2 regularized Stokeslet `[s11, s12, s22]` (symmetric) for separation `(dx, dy)`,
/// without the `1/(8 pi mu)` prefactor.
#[inline(always)]
pub fn stokeslet(dx: f64, dy: f64, eps2: f64) -> [f64; 3] {
    let h = dx * dx + dy * dy + eps2;
    let inv = 1.0 / (h * h.sqrt());
    let base = h + eps2;
    [
        (base + dx * dx) * inv,
        dx * dy * inv,
        (base + dy * dy) * inv,
    ]
}

/// The pressure weight `(2 r^2 + 5 eps^2) / (8 pi (r^2 + eps^2)^{5/2})` that multiplies `f . d`.
#[inline(always)]
pub fn pressure_weight(dx: f64, dy: f64, eps2: f64) -> f64 {
    let r2 = dx * dx + dy * dy;
    let h = r2 + eps2;
    (2.0 * r2 + 5.0 * eps2) * INV_8PI / (h * h * h.sqrt())
}

/// Fills `s11, s12, s22` with the Stokeslet entries between `(xp, yp)` and every point `(qx[q], qy[q])`.
/// This is the inner loop of the assembly; it is written as independent lanes so that it vectorises, and
/// on x86-64 CPUs with AVX2 a copy compiled for AVX2 is used (same IEEE operations, same results).
pub fn stokeslet_row(xp: f64, yp: f64, qx: &[f64], qy: &[f64], eps2: f64, out: [&mut [f64]; 3]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            unsafe { stokeslet_row_avx2(xp, yp, qx, qy, eps2, out) };
            return;
        }
    }
    stokeslet_row_impl(xp, yp, qx, qy, eps2, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn stokeslet_row_avx2(
    xp: f64,
    yp: f64,
    qx: &[f64],
    qy: &[f64],
    eps2: f64,
    out: [&mut [f64]; 3],
) {
    stokeslet_row_impl(xp, yp, qx, qy, eps2, out)
}

#[inline(always)]
fn stokeslet_row_impl(xp: f64, yp: f64, qx: &[f64], qy: &[f64], eps2: f64, out: [&mut [f64]; 3]) {
    let [s11, s12, s22] = out;
    let n = qx
        .len()
        .min(qy.len())
        .min(s11.len())
        .min(s12.len())
        .min(s22.len());
    let (qx, qy) = (&qx[..n], &qy[..n]);
    let (s11, s12, s22) = (&mut s11[..n], &mut s12[..n], &mut s22[..n]);
    for q in 0..n {
        let dx = xp - qx[q];
        let dy = yp - qy[q];
        let h = dx * dx + dy * dy + eps2;
        let inv = 1.0 / (h * h.sqrt());
        let base = h + eps2;
        s11[q] = (base + dx * dx) * inv;
        s12[q] = dx * dy * inv;
        s22[q] = (base + dy * dy) * inv;
    }
}

/// Velocity at `x` induced by point forces `forces[k]` at `points[k]` (viscosity `mu`).
pub fn velocity_at(
    x: [f64; 2],
    points: &[[f64; 2]],
    forces: &[[f64; 2]],
    eps: f64,
    mu: f64,
) -> [f64; 2] {
    let eps2 = eps * eps;
    let mut u = [0.0; 2];
    for (y, f) in points.iter().zip(forces) {
        let s = stokeslet(x[0] - y[0], x[1] - y[1], eps2);
        u[0] += s[0] * f[0] + s[1] * f[1];
        u[1] += s[1] * f[0] + s[2] * f[1];
    }
    [u[0] * INV_8PI / mu, u[1] * INV_8PI / mu]
}

/// Pressure at `x` induced by point forces `forces[k]` at `points[k]`.
pub fn pressure_at(x: [f64; 2], points: &[[f64; 2]], forces: &[[f64; 2]], eps: f64) -> f64 {
    let eps2 = eps * eps;
    points
        .iter()
        .zip(forces)
        .map(|(y, f)| {
            let (dx, dy) = (x[0] - y[0], x[1] - y[1]);
            (f[0] * dx + f[1] * dy) * pressure_weight(dx, dy, eps2)
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn far_field_is_the_singular_stokeslet() {
        // At r >> eps the blob tends to the Oseen tensor (delta/r + d d / r^3)/(8 pi).
        let (dx, dy) = (3.0, 4.0);
        let s = stokeslet(dx, dy, 1e-12);
        let r: f64 = 5.0;
        assert!((s[0] - (1.0 / r + dx * dx / r.powi(3))).abs() < 1e-10);
        assert!((s[1] - dx * dy / r.powi(3)).abs() < 1e-10);
        let p = pressure_weight(dx, dy, 1e-12);
        assert!((p - 1.0 / (4.0 * PI * r.powi(3))).abs() < 1e-12);
    }

    #[test]
    fn regularized_value_at_the_blob_centre_is_finite() {
        // S(0) = 2 eps^2 / eps^3 = 2/eps on the diagonal.
        let eps = 0.01;
        let s = stokeslet(0.0, 0.0, eps * eps);
        assert!((s[0] - 2.0 / eps).abs() < 1e-9 && s[1] == 0.0);
    }
}
