//! Ameboid ring kinematics: `N` links, `psi_i = phi + 2 pi i/N + theta_i`, closure `sum e(psi_i) = 0`.
//!
//! The actuation `Omega = (I - C^+ C) a` (with a row of ones added to `C`, see [`project_rates`]) keeps the polygon closed to first order; [`close`] removes the
//! second-order drift after every step by a minimum-norm Newton projection of `theta` onto the closure
//! manifold, so the gap `|X_N - X_0|` stays at round-off level over any run.

use crate::math::Elementary;

use super::geometry::{dist2, segments_intersect};
use super::Stops;
use std::f64::consts::PI;

/// Orientation of link `i` of `n`.
#[inline]
pub fn orientation(phi: f64, i: usize, n: usize, theta_i: f64) -> f64 {
    phi + 2.0 * PI * i as f64 / n as f64 + theta_i
}

/// Link orientations of the ring.
pub fn orientations(phi: f64, theta: &[f64], psi: &mut [f64]) {
    let n = theta.len();
    for (i, (p, t)) in psi.iter_mut().zip(theta).enumerate() {
        *p = orientation(phi, i, n, *t);
    }
}

/// Joint angles of a flat ring of `n` links (`n` even, at least 10; `None` otherwise): two straight
/// sides of `(n - 6) / 2` links along the direction of link 0 at `phi = 0` (+x), joined by ends of
/// three links at 20, 90 and 160 degrees to the sides. It is `l (1 + 2 sin 20°) = 1.68 l` thick
/// (0.084 L for `N = 20`), closed to round-off (the shape is symmetric), and its front half for
/// primitive 1 is the +x end. Whether it lies inside the angle box depends on `n` (for `N = 20`
/// every link deviation is within 54 degrees, and every hinge within 52 degrees, of the regular
/// polygon's: inside both boxes); the caller checks admissibility.
pub fn flat_loop(n: usize) -> Option<Vec<f64>> {
    flat_loop_with_ends(n, [20.0, 90.0, 160.0])
}

/// [`flat_loop`] with ends of three links at `ends` degrees to the sides (the other end at 180
/// degrees more): closed for any `ends`, `l (sin e0 + sin e1 + sin e2)` thick. With `[13, 31,
/// 167]` and `N = 20` it is the flattest admissible ring we know, 0.048 L thick (its end links at
/// the angle bound; `cargo run --release --example debug_ring_width`).
pub fn flat_loop_with_ends(n: usize, ends: [f64; 3]) -> Option<Vec<f64>> {
    if n < 10 || n % 2 == 1 {
        return None;
    }
    let side = (n - 6) / 2;
    let first = side.div_ceil(2);
    let theta = (0..n)
        .map(|i| {
            // j: the link's place along the loop, starting at the +x end
            let j = (i + n - first) % n;
            let dir: f64 = if j < 3 {
                ends[j]
            } else if j < 3 + side {
                180.0
            } else if j < 6 + side {
                180.0 + ends[j - 3 - side]
            } else {
                360.0
            };
            let t = dir - 360.0 * i as f64 / n as f64;
            ((t + 180.0).rem_euclid(360.0) - 180.0).to_radians()
        })
        .collect();
    Some(theta)
}

/// Hinges whose sines and cosines [`project_rates`] keeps on the stack between its two passes (more
/// hinges are recomputed).
const KEPT: usize = 64;

/// `out = (I - C^+ C) a` with `C = [cos psi; sin psi; 1^T]`, `C^+ = C^T (C C^T)^{-1}`, then scaled
/// down so that `max |out_i| <= 1`.
///
/// The first two rows keep the polygon closed to first order (docs/model.md section 2). The row of ones
/// removes the uniform mode `Omega_i = c`, which changes no shape (it is a rigid rotation that the
/// hydrodynamics undoes at once through `phi`) but lets every `theta_i` drift together into the box
/// limit: without it, random actions are rejected in ~90% of steps after a few hundred steps. (The
/// authors' code adds the same row and the same rescaling.)
///
/// Hinges marked in `held` (empty: none) hold still (`out_i = 0`, a joint at its stop, see
/// `AtBound::Hold` in the dynamics), and the projection runs over the others: the
/// minimum-norm change of their rates that keeps the polygon closed with the held ones fixed. With
/// fewer than four free hinges the ring cannot deform and `out` is zero.
///
/// Vertex pairs in `stops.pairs` (at their minimum spacing) keep their distance too: each adds the
/// row `d |X_j - X_i|^2 / d theta` to `C` ([`project_rates_with_pairs`]).
pub fn project_rates(theta: &[f64], a: &[f64], stops: &Stops, out: &mut [f64]) {
    if !stops.pairs.is_empty() || !stops.angles.is_empty() {
        return project_rates_with_pairs(theta, a, stops, out);
    }
    let held = &stops.held[..];
    let n = theta.len();
    let is_held = |i: usize| held.get(i).copied().unwrap_or(false);
    if !held.is_empty() && held.iter().filter(|h| !**h).count() < 4 {
        out.iter_mut().for_each(|o| *o = 0.0);
        return;
    }
    // sines and cosines once (they dominate the ring's shape integration), kept for the second pass
    let mut kept = [(0.0, 0.0); KEPT];
    let sin_cos = |i: usize| orientation(0.0, i, n, theta[i]).dsin_cos();
    // Gram matrix G = C C^T (symmetric 3x3) and C a
    let mut g = [[0.0; 3]; 3];
    let mut ca = [0.0; 3];
    for i in 0..n {
        if is_held(i) {
            continue;
        }
        let (s, c) = sin_cos(i);
        if i < KEPT {
            kept[i] = (s, c);
        }
        let row = [c, s, 1.0];
        for r in 0..3 {
            ca[r] += row[r] * a[i];
            for q in 0..3 {
                g[r][q] += row[r] * row[q];
            }
        }
    }
    let y = solve3(g, ca);
    let mut max: f64 = 0.0;
    for (i, (o, ai)) in out.iter_mut().zip(a).enumerate().take(n) {
        if is_held(i) {
            *o = 0.0;
            continue;
        }
        let (s, c) = if i < KEPT { kept[i] } else { sin_cos(i) };
        *o = ai - (c * y[0] + s * y[1] + y[2]);
        max = max.max(o.abs());
    }
    if max > 1.0 {
        out.iter_mut().for_each(|o| *o /= max);
    }
}

/// [`project_rates`] with vertex pairs held at their distance: the rows of `C` are `cos psi`,
/// `sin psi`, `1` and, per pair `(i, j)` (`i < j`), the gradient of `|X_j - X_i|^2` (unit links:
/// `2 (X_j - X_i) . e_perp(psi_k)` for `i <= k < j`) and, per held hinge angle `i`
/// (`stops.angles`), `e_i - e_{i-1}` (cyclic), all over the free hinges; then
/// `out = (I - C^+ C) a` there, zero at held hinges, scaled so that `max |out_i| <= 1`. Rows that
/// leave no motion (a singular `C C^T`) give `out = 0`.
pub fn project_rates_with_pairs(theta: &[f64], a: &[f64], stops: &Stops, out: &mut [f64]) {
    let n = theta.len();
    let free = |i: usize| !stops.held.get(i).copied().unwrap_or(false);
    let m = 3 + stops.pairs.len() + stops.angles.len();
    // rows of C over all hinges (held columns zeroed), row-major m x n
    let mut rows = vec![0.0; m * n];
    let mut x = vec![[0.0f64; 2]; n + 1];
    let mut perp = vec![[0.0f64; 2]; n];
    for k in 0..n {
        let (s, c) = orientation(0.0, k, n, theta[k]).dsin_cos();
        x[k + 1] = [x[k][0] + c, x[k][1] + s];
        perp[k] = [-s, c];
        if free(k) {
            rows[k] = c;
            rows[n + k] = s;
            rows[2 * n + k] = 1.0;
        }
    }
    for (p, &(i, j)) in stops.pairs.iter().enumerate() {
        let d = [x[j][0] - x[i][0], x[j][1] - x[i][1]];
        for k in i..j {
            if free(k) {
                rows[(3 + p) * n + k] = 2.0 * (d[0] * perp[k][0] + d[1] * perp[k][1]);
            }
        }
    }
    for (q, &i) in stops.angles.iter().enumerate() {
        let r = (3 + stops.pairs.len() + q) * n;
        let before = (i + n - 1) % n;
        if free(i) {
            rows[r + i] += 1.0;
        }
        if free(before) {
            rows[r + before] -= 1.0;
        }
    }
    let mut lu = crate::linalg::DenseLu::new(m);
    let g = lu.matrix_mut();
    let mut y = vec![0.0; m];
    for r in 0..m {
        let rr = &rows[r * n..(r + 1) * n];
        y[r] = rr.iter().zip(a).map(|(u, v)| u * v).sum();
        for q in 0..m {
            g[r * m + q] = rr
                .iter()
                .zip(&rows[q * n..(q + 1) * n])
                .map(|(u, v)| u * v)
                .sum();
        }
    }
    // a pair whose row is (numerically) a combination of the others constrains nothing new, but
    // makes G singular: regularise slightly (relative to its scale)
    let scale = (0..m).map(|r| g[r * m + r]).fold(0.0f64, f64::max);
    for r in 0..m {
        g[r * m + r] += 1e-12 * scale.max(1e-300);
    }
    if lu.factorize().is_err() {
        out.iter_mut().for_each(|o| *o = 0.0);
        return;
    }
    lu.solve_in_place(&mut y);
    let mut max: f64 = 0.0;
    for k in 0..n {
        out[k] = if free(k) {
            a[k] - (0..m).map(|r| rows[r * n + k] * y[r]).sum::<f64>()
        } else {
            0.0
        };
        max = max.max(out[k].abs());
    }
    if !max.is_finite() {
        out.iter_mut().for_each(|o| *o = 0.0);
    } else if max > 1.0 {
        out.iter_mut().for_each(|o| *o /= max);
    }
}

/// Non-adjacent vertex pairs `(i, j)`, `i < j`, of the closed polygon `nodes` (`X_0 .. X_N`) closer
/// than `0.6 l` (the spacing [`self_intersects`] refuses), appended to `out` if not there yet;
/// returns how many were added.
pub fn add_close_pairs(nodes: &[[f64; 2]], l: f64, out: &mut Vec<(usize, usize)>) -> usize {
    let n = nodes.len() - 1;
    let min2 = (0.6 * l) * (0.6 * l);
    let mut added = 0;
    for i in 0..n {
        for j in i + 2..n {
            if !(i == 0 && j == n - 1) && dist2(nodes[i], nodes[j]) < min2 && !out.contains(&(i, j))
            {
                out.push((i, j));
                added += 1;
            }
        }
    }
    added
}

/// Solves the symmetric positive definite 3x3 system `g y = b` (Cramer's rule).
fn solve3(g: [[f64; 3]; 3], b: [f64; 3]) -> [f64; 3] {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(g);
    let mut y = [0.0; 3];
    for (k, yk) in y.iter_mut().enumerate() {
        let mut m = g;
        for r in 0..3 {
            m[r][k] = b[r];
        }
        *yk = det(m) / d;
    }
    y
}

/// Closure gap `sum e(psi_i)` (in units of the link length).
pub fn closure_gap(theta: &[f64]) -> [f64; 2] {
    let n = theta.len();
    let mut g = [0.0; 2];
    for (i, t) in theta.iter().enumerate() {
        let (s, c) = orientation(0.0, i, n, *t).dsin_cos();
        g[0] += c;
        g[1] += s;
    }
    g
}

/// Projects `theta` back onto `sum e(psi_i) = 0` (minimum-norm Newton steps, to round-off).
#[allow(clippy::needless_range_loop)] // index `i` also sets the polygon angle 2 pi i / N
pub fn close(theta: &mut [f64]) {
    let n = theta.len();
    for _ in 0..8 {
        let g = closure_gap(theta);
        if g[0].abs() + g[1].abs() < 1e-15 * n as f64 {
            return;
        }
        // J = d g / d theta = [-sin psi; cos psi]
        let (mut j11, mut j12, mut j22) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let (s, c) = orientation(0.0, i, n, theta[i]).dsin_cos();
            j11 += s * s;
            j12 += -s * c;
            j22 += c * c;
        }
        let det = j11 * j22 - j12 * j12;
        let (y0, y1) = (
            (j22 * g[0] - j12 * g[1]) / det,
            (j11 * g[1] - j12 * g[0]) / det,
        );
        for i in 0..n {
            let (s, c) = orientation(0.0, i, n, theta[i]).dsin_cos();
            theta[i] -= -s * y0 + c * y1;
        }
    }
}

/// Whether two non-adjacent links of the closed polygon cross or two vertices come closer than `0.6 l`.
/// `nodes` holds `X_0 .. X_N` (the last equal to the first up to round-off).
pub fn self_intersects(nodes: &[[f64; 2]], l: f64) -> bool {
    let n = nodes.len() - 1;
    let min2 = (0.6 * l) * (0.6 * l);
    for i in 0..n {
        for j in i + 1..n {
            if dist2(nodes[i], nodes[j]) < min2 {
                return true;
            }
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            if !adjacent && segments_intersect(nodes[i], nodes[i + 1], nodes[j], nodes[j + 1]) {
                return true;
            }
        }
    }
    false
}

/// Links in the ring's front half: `N/2` (even) or `(N-1)/2` (odd).
pub fn front_half_links(n: usize) -> usize {
    n / 2
}

/// Unit polarity direction of the ring for primitive `k`: from the rear-half centre to the front-half
/// centre (link midpoints).
pub fn ring_polarity(nodes: &[[f64; 2]], k: usize) -> [f64; 2] {
    let n = nodes.len();
    let front = front_half_links(n);
    let mid = |j: usize| {
        let (a, b) = (nodes[(k + j) % n], nodes[(k + j + 1) % n]);
        [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]
    };
    let (mut f, mut r) = ([0.0; 2], [0.0; 2]);
    for j in 0..n {
        let m = mid(j);
        let (acc, _) = if j < front {
            (&mut f, ())
        } else {
            (&mut r, ())
        };
        acc[0] += m[0];
        acc[1] += m[1];
    }
    let d = [
        f[0] / front as f64 - r[0] / (n - front) as f64,
        f[1] / front as f64 - r[1] / (n - front) as f64,
    ];
    let len = (d[0] * d[0] + d[1] * d[1]).sqrt().max(1e-300);
    [d[0] / len, d[1] / len]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_loops_are_closed_and_as_thick_as_their_ends() {
        let l = 1.0 / 20.0;
        assert_eq!(flat_loop(20), flat_loop_with_ends(20, [20.0, 90.0, 160.0]));
        for ends in [
            [20.0, 90.0, 160.0],
            [18.0, 60.0, 162.0],
            [13.0, 31.0, 167.0],
        ] {
            let theta = flat_loop_with_ends(20, ends).unwrap();
            assert!(
                closure_gap(&theta).iter().all(|g| g.abs() < 1e-12),
                "{ends:?}"
            );
            let mut psi = vec![0.0; 20];
            orientations(0.0, &theta, &mut psi);
            // walk the polygon: its extent across the sides (along y)
            let (mut y, mut lo, mut hi) = (0.0f64, 0.0f64, 0.0f64);
            for p in &psi {
                y += l * p.dsin();
                lo = lo.min(y);
                hi = hi.max(y);
            }
            let thick = l * ends
                .iter()
                .map(|e: &f64| e.to_radians().dsin())
                .sum::<f64>();
            assert!(
                (hi - lo - thick).abs() < 1e-12,
                "{ends:?}: {} vs {thick}",
                hi - lo
            );
            // inside the link box; in the hinge box only where no end hinge turns by more than
            // pi/3 beyond the regular polygon's 18 degrees (the default ends: 52 degrees)
            let boxed = |b: crate::robot::AngleBox, psi: &mut [f64]| {
                let robot =
                    crate::robot::Robot::new(crate::robot::Topology::Ameboid, 20, b).unwrap();
                robot.is_admissible(&theta, psi, &mut Vec::new())
            };
            assert!(
                boxed(crate::robot::AngleBox::Symmetric, &mut psi),
                "{ends:?}"
            );
            let sharpest = [
                ends[0],
                ends[1] - ends[0],
                ends[2] - ends[1],
                180.0 - ends[2],
            ]
            .into_iter()
            .fold(0.0, f64::max);
            assert_eq!(
                boxed(crate::robot::AngleBox::Hinges, &mut psi),
                sharpest - 18.0 <= 60.0,
                "{ends:?}"
            );
        }
        assert!(flat_loop_with_ends(11, [20.0, 90.0, 160.0]).is_none());
    }

    #[test]
    fn held_hinges_hold_and_the_others_keep_the_ring_closed_to_first_order() {
        let n = 12;
        let theta: Vec<f64> = (0..n).map(|i| 0.3 * (i as f64 * 1.7).dsin()).collect();
        let a: Vec<f64> = (0..n).map(|i| (i as f64 * 2.3).dcos()).collect();
        let mut held = vec![false; n];
        held[2] = true;
        held[7] = true;
        let mut out = vec![0.0; n];
        project_rates(&theta, &a, &Stops::hinges(held.clone()), &mut out);
        assert_eq!((out[2], out[7]), (0.0, 0.0));
        let (mut c, mut s, mut sum) = (0.0, 0.0, 0.0);
        for (i, o) in out.iter().enumerate() {
            let (si, ci) = orientation(0.0, i, n, theta[i]).dsin_cos();
            c += o * ci;
            s += o * si;
            sum += o;
        }
        assert!(c.abs() + s.abs() + sum.abs() < 1e-12, "{c} {s} {sum}");
        assert!(out.iter().any(|o| o.abs() > 0.1));
        // no hinge held: the same as the plain projection
        let (mut plain, mut none) = (vec![0.0; n], vec![0.0; n]);
        project_rates(&theta, &a, &Stops::default(), &mut plain);
        project_rates(&theta, &a, &Stops::hinges(vec![false; 12]), &mut none);
        assert_eq!(plain, none);
        // a held vertex pair keeps its distance (to first order) and the ring stays closed
        let stops = Stops {
            held: held.clone(),
            pairs: vec![(1, 6), (4, 10)],
            angles: Vec::new(),
        };
        project_rates_with_pairs(&theta, &a, &stops, &mut out);
        assert_eq!((out[2], out[7]), (0.0, 0.0));
        assert!(out.iter().any(|o| o.abs() > 0.05));
        let nodes_at = |h: f64| {
            let t: Vec<f64> = theta.iter().zip(&out).map(|(t, o)| t + h * o).collect();
            let mut x = vec![[0.0f64; 2]; n + 1];
            for k in 0..n {
                let (s, c) = orientation(0.0, k, n, t[k]).dsin_cos();
                x[k + 1] = [x[k][0] + c, x[k][1] + s];
            }
            x
        };
        let h = 1e-6;
        let (xp, xm) = (nodes_at(h), nodes_at(-h));
        for &(i, j) in &stops.pairs {
            let d2 = |x: &[[f64; 2]]| dist2(x[i], x[j]);
            let rate = (d2(&xp) - d2(&xm)) / (2.0 * h);
            assert!(rate.abs() < 1e-7, "pair ({i}, {j}) moves at {rate}");
        }
        // (this theta is not closed itself: the end node must not move to first order)
        let x0 = nodes_at(0.0);
        let moved = (xp[n][0] - x0[n][0]).dhypot(xp[n][1] - x0[n][1]);
        assert!(moved / h < 1e-6, "closure moves at {}", moved / h);
        let mut pairs = Vec::new();
        // a thin loop: only vertices 1 and 4 face each other closer than 0.6 l (0 and 5 are adjacent)
        let thin = [
            [0.0, 0.0],
            [1.0, 0.0],
            [2.0, 0.0],
            [2.0, 0.5],
            [1.0, 0.5],
            [0.0, 0.5],
            [0.0, 0.0],
        ];
        assert_eq!(add_close_pairs(&thin, 1.0, &mut pairs), 1);
        assert_eq!(pairs, vec![(1, 4)]);
        assert_eq!(add_close_pairs(&thin, 1.0, &mut pairs), 0);
        // fewer than four free hinges: the ring cannot deform
        let mut most = vec![true; n];
        most[0] = false;
        most[5] = false;
        most[9] = false;
        project_rates(&theta, &a, &Stops::hinges(most), &mut out);
        assert!(out.iter().all(|o| *o == 0.0));
    }
}
