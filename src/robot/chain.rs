//! Flagellar chain kinematics: `N` hinges, `N + 1` links, `psi_j = psi_0 + sum_{i<=j} theta_i`.

use super::geometry::segments_intersect;

/// Link orientations of the chain.
pub fn orientations(psi0: f64, theta: &[f64], psi: &mut [f64]) {
    let mut acc = psi0;
    psi[0] = acc;
    for (p, t) in psi[1..].iter_mut().zip(theta) {
        acc += t;
        *p = acc;
    }
}

/// Deformation rates of the links: `psi_dot_j = sum_{i<=j} Omega_i` (link 0 is the frame link).
pub fn link_rates(rates: &[f64], out: &mut [f64]) {
    let mut acc = 0.0;
    out[0] = 0.0;
    for (o, r) in out[1..].iter_mut().zip(rates) {
        acc += r;
        *o = acc;
    }
}

/// Whether two non-adjacent links of the open polyline `nodes` intersect.
pub fn self_intersects(nodes: &[[f64; 2]]) -> bool {
    let links = nodes.len() - 1;
    for i in 0..links {
        for j in i + 2..links {
            if segments_intersect(nodes[i], nodes[i + 1], nodes[j], nodes[j + 1]) {
                return true;
            }
        }
    }
    false
}
