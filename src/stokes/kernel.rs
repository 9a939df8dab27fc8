//! Regularized Stokeslet kernels of Cortez, Fauci & Medovikov (2005), restricted to the plane.
//!
//! With `d = x - y`, `r = |d|` and blob size `eps`, the velocity at `x` due to a point force `f` at `y`
//! is `S(x, y) f` with `S_ij = [delta_ij (r^2 + 2 eps^2) + d_i d_j] / (8 pi mu (r^2 + eps^2)^{3/2})`
//! and the pressure is `(f . d)(2 r^2 + 5 eps^2) / (8 pi (r^2 + eps^2)^{5/2})`. All points and forces lie
//! in `z = 0`, where the `z` velocity vanishes identically, so only the 2x2 in-plane block is needed.
//! `f` is the force exerted *on the fluid*.
//!
//! The formulas are written once, generically over `Lanes`, and evaluated either one separation at
//! a time or four at a time in `F64x4` packs (explicit `f64x2` on wasm, AVX2 natively): the hot loops
//! of the solve, [`stokeslet_group_sums`] and [`grouped_pressure`], put independent sums in the lanes
//! and keep the order of every sum, so their results are bit-identical to the scalar loops.

use crate::simd::{dispatch, F64x4, Lanes, LANES};
use std::f64::consts::PI;

/// `1 / (8 pi)`, the Stokeslet prefactor for unit viscosity.
pub const INV_8PI: f64 = 1.0 / (8.0 * PI);

/// The in-plane 2x2 regularized Stokeslet `[s11, s12, s22]` (symmetric) for separation `(dx, dy)`,
/// without the `1/(8 pi mu)` prefactor.
#[inline(always)]
pub fn stokeslet(dx: f64, dy: f64, eps2: f64) -> [f64; 3] {
    stokeslet_lanes(dx, dy, eps2)
}

#[inline(always)]
fn stokeslet_lanes<V: Lanes>(dx: V, dy: V, eps2: V) -> [V; 3] {
    let h = dx * dx + dy * dy + eps2;
    let inv = V::splat(1.0) / (h * h.sqrt());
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
    pressure_weight_lanes(dx, dy, eps2)
}

#[inline(always)]
fn pressure_weight_lanes<V: Lanes>(dx: V, dy: V, eps2: V) -> V {
    let r2 = dx * dx + dy * dy;
    let h = r2 + eps2;
    (V::splat(2.0) * r2 + V::splat(5.0) * eps2) * V::splat(INV_8PI) / (h * h * h.sqrt())
}

/// Fills `s11, s12, s22` with the Stokeslet entries between `(xp, yp)` and every point `(qx[q], qy[q])`.
/// The loop has independent iterations, which LLVM vectorises (for AVX2 under `simd::dispatch`).
pub fn stokeslet_row(xp: f64, yp: f64, qx: &[f64], qy: &[f64], eps2: f64, out: [&mut [f64]; 3]) {
    dispatch(
        #[inline(always)]
        || {
            let [s11, s12, s22] = out;
            let points = qx.iter().zip(qy);
            for ((((x, y), a), b), c) in points.zip(s11).zip(s12).zip(s22) {
                [*a, *b, *c] = stokeslet(xp - x, yp - y, eps2);
            }
        },
    )
}

/// Sums of the Stokeslet over consecutive groups of `group` sources, for `LANES` targets at once:
/// for every group `c` (sources `c * group ..(c + 1) * group` of `qx, qy`) calls
/// `sink(c, [t11, t12, t22])`, where `t11[l]` is `sum_q s11(x[l] - qx[q], y[l] - qy[q])` summed in
/// source order (as `iter().sum()` would), and so on. This is the assembly of the NEAREST matrix: a
/// target is a force point, a group the quadrature points carrying one traction.
pub fn stokeslet_group_sums(
    x: [f64; LANES],
    y: [f64; LANES],
    qx: &[f64],
    qy: &[f64],
    group: usize,
    eps2: f64,
    sink: impl FnMut(usize, [[f64; LANES]; 3]),
) {
    let (none, all_near) = (&[][..], |_| true);
    stokeslet_near_far_group_sums(
        x,
        y,
        (qx, qy, group),
        (none, none, none),
        all_near,
        eps2,
        sink,
    )
}

/// [`stokeslet_group_sums`] where a group far from the targets is summed by a short weighted rule
/// instead: for group `c`, if `near(c)` the `group` sources of `qx, qy` as there, otherwise the
/// `k = far_w.len()` sources `c * k .. (c + 1) * k` of `far_x, far_y`, each times its weight
/// `far_w` (the same for every group).
#[allow(clippy::too_many_arguments)]
pub fn stokeslet_near_far_group_sums(
    x: [f64; LANES],
    y: [f64; LANES],
    (qx, qy, group): (&[f64], &[f64], usize),
    (far_x, far_y, far_w): (&[f64], &[f64], &[f64]),
    near: impl Fn(usize) -> bool,
    eps2: f64,
    mut sink: impl FnMut(usize, [[f64; LANES]; 3]),
) {
    dispatch(
        #[inline(always)]
        || {
            let (x, y, e2) = (
                F64x4::from_array(x),
                F64x4::from_array(y),
                F64x4::splat(eps2),
            );
            let k = far_w.len();
            for c in 0..qx.len() / group {
                let mut t = [F64x4::splat(-0.0); 3];
                if near(c) {
                    let r = c * group..(c + 1) * group;
                    for (&sx, &sy) in qx[r.clone()].iter().zip(&qy[r]) {
                        let s = stokeslet_lanes(x - F64x4::splat(sx), y - F64x4::splat(sy), e2);
                        t = [t[0] + s[0], t[1] + s[1], t[2] + s[2]];
                    }
                } else {
                    let r = c * k..(c + 1) * k;
                    for ((&sx, &sy), &w) in far_x[r.clone()].iter().zip(&far_y[r]).zip(far_w) {
                        let s = stokeslet_lanes(x - F64x4::splat(sx), y - F64x4::splat(sy), e2);
                        let f = F64x4::splat(w);
                        t = [t[0] + s[0] * f, t[1] + s[1] * f, t[2] + s[2] * f];
                    }
                }
                sink(c, t.map(F64x4::to_array));
            }
        },
    )
}

/// [`stokeslet_group_sums`] for groups of varying size with a weight factor per source: group `c` is
/// sources `offsets[c] .. offsets[c + 1]`, and `sink(c, t)` gets `t11[l] = sum_q factor[q] s11(...)`
/// and so on (the `nodes` layout, where a quadrature point at a tie carries half of each traction).
#[allow(clippy::too_many_arguments)]
pub fn stokeslet_weighted_group_sums(
    x: [f64; LANES],
    y: [f64; LANES],
    qx: &[f64],
    qy: &[f64],
    factor: &[f64],
    offsets: &[usize],
    eps2: f64,
    mut sink: impl FnMut(usize, [[f64; LANES]; 3]),
) {
    dispatch(
        #[inline(always)]
        || {
            let (x, y, e2) = (
                F64x4::from_array(x),
                F64x4::from_array(y),
                F64x4::splat(eps2),
            );
            for (c, w) in offsets.windows(2).enumerate() {
                let mut t = [F64x4::splat(-0.0); 3];
                for q in w[0]..w[1] {
                    let s = stokeslet_lanes(x - F64x4::splat(qx[q]), y - F64x4::splat(qy[q]), e2);
                    let f = F64x4::splat(factor[q]);
                    t = [t[0] + s[0] * f, t[1] + s[1] * f, t[2] + s[2] * f];
                }
                sink(c, t.map(F64x4::to_array));
            }
        },
    )
}

/// [`grouped_pressure`] for groups of varying size with a weight factor per source (the grouping of
/// [`stokeslet_weighted_group_sums`]): `sum_g sum_{q in g} factor[q] (f_g . d_q) w(d_q)`.
pub fn weighted_group_pressure(
    x: [f64; 2],
    qx: &[f64],
    qy: &[f64],
    factor: &[f64],
    offsets: &[usize],
    forces: &[[f64; 2]],
    eps2: f64,
) -> f64 {
    let mut p = 0.0;
    for (f, w) in forces.iter().zip(offsets.windows(2)) {
        let mut acc = 0.0;
        for q in w[0]..w[1] {
            let (dx, dy) = (x[0] - qx[q], x[1] - qy[q]);
            acc += factor[q] * (f[0] * dx + f[1] * dy) * pressure_weight(dx, dy, eps2);
        }
        p += acc;
    }
    p
}

/// Pressure at `x` of grouped sources: group `g` (sources `g * group ..(g + 1) * group` of `qx, qy`)
/// carries the force `forces[g]` at each of its sources. Returns
/// `sum_g sum_{q in g} (f_g . d_q) w(d_q)` with `d_q = x - q` and the weight of [`pressure_weight`],
/// summed in the order of the scalar double loop (inner sums per group, then over the groups); the
/// inner sums of `LANES` groups are computed at once.
pub fn grouped_pressure(
    x: [f64; 2],
    qx: &[f64],
    qy: &[f64],
    group: usize,
    forces: &[[f64; 2]],
    eps2: f64,
) -> f64 {
    let groups = forces.len().min(qx.len() / group).min(qy.len() / group);
    if groups == 0 {
        return 0.0;
    }
    dispatch(
        #[inline(always)]
        || {
            let (px, py, e2) = (F64x4::splat(x[0]), F64x4::splat(x[1]), F64x4::splat(eps2));
            let mut p = 0.0;
            for g0 in (0..groups).step_by(LANES) {
                // lanes past the last group repeat it and are not added
                let g: [usize; LANES] = std::array::from_fn(|l| (g0 + l).min(groups - 1));
                let fx = F64x4::from_array(g.map(|g| forces[g][0]));
                let fy = F64x4::from_array(g.map(|g| forces[g][1]));
                let mut acc = F64x4::splat(0.0);
                for m in 0..group {
                    let dx = px - F64x4::from_array(g.map(|g| qx[g * group + m]));
                    let dy = py - F64x4::from_array(g.map(|g| qy[g * group + m]));
                    acc = acc + (fx * dx + fy * dy) * pressure_weight_lanes(dx, dy, e2);
                }
                for a in &acc.to_array()[..LANES.min(groups - g0)] {
                    p += a;
                }
            }
            p
        },
    )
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
