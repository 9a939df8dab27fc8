//! The points of the `nodes` layout (docs/model.md section 3, "Point layouts"): which force and
//! quadrature points a body has, and which quadrature points carry which traction with what weight.
//!
//! Along the whole body, with arclength `s` from node `X_0` (the chain's rear tip; the ring goes round
//! the loop), force point `k` sits at `s = k l/n_f` and quadrature point `g` at `s = g l/n_q`. A chain
//! of `N_L` links has `N_L n_f + 1` force and `N_L n_q + 1` quadrature points (both tips); a ring has
//! `N_L n_f` and `N_L n_q` (its last point is its first). A hinge or tip carries one point, shared by the
//! links that meet there. Quadrature point `g` takes the traction of the force point nearest along the
//! arclength: with `r = n_q/n_f`, force point `k` for `|g - k r| < r/2`, and for `|g - k r| = r/2` (even
//! `r`) half of it from each of the two. Every quadrature point has the weight `l/n_q`.
//!
//! The plan only depends on the counts and on whether the body is closed; the solver turns it into
//! positions for every body it assembles.

use crate::math::Elementary;

use super::body::{Link, LinkBody};
use super::discretization::Discretization;
use super::solver::{Forcing, StokesSolver};
use crate::error::Result;

/// Drag anisotropy `xi_perp / xi_par` of a straight rigid rod of unit length made of `links` links,
/// in discretisation `disc`: the ratio of its speeds along and across itself under the same force.
/// This is what tells the layouts apart at a coarse quadrature (docs/model.md section 3).
pub fn straight_rod_drag_anisotropy(links: usize, disc: Discretization) -> Result<f64> {
    let l = 1.0 / links as f64;
    let body = LinkBody {
        link_length: l,
        // the centre, so that a force without torque about it pushes the rod without turning it
        origin: [0.5, 0.0],
        links: (0..links)
            .map(|j| Link {
                start: [j as f64 * l, 0.0],
                ..Link::default()
            })
            .collect(),
        closed: false,
    };
    let mut solver = StokesSolver::new(links, disc)?;
    let mut speed = |force: [f64; 2]| -> Result<f64> {
        let forcing = Forcing {
            force,
            ..Default::default()
        };
        let m = solver.solve(&body, &forcing)?;
        Ok(m.velocity[0].dhypot(m.velocity[1]))
    };
    let along = speed([1.0, 0.0])?;
    let across = speed([0.0, 1.0])?;
    Ok(along / across)
}

/// Where one point sits: on link `link`, at arclength `index * l / per_link` from the link's start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PointSite {
    /// The link.
    pub link: usize,
    /// Position along the link in units of the point spacing (`0 ..= per_link`; `per_link` only for
    /// the chain's front tip).
    pub index: usize,
}

impl PointSite {
    /// The site of global point `k` (spacing `l/per_link`) on a body of `links` links.
    fn of(k: usize, per_link: usize, links: usize) -> Self {
        let link = (k / per_link).min(links - 1);
        PointSite {
            link,
            index: k - link * per_link,
        }
    }

    /// Arclength from the link's start for a link of length `l` and `per_link` points per link.
    pub fn arclength(&self, l: f64, per_link: usize) -> f64 {
        self.index as f64 * l / per_link as f64
    }
}

/// The `nodes` layout of one body: force points, and for each force point the quadrature points that
/// carry its traction (a group, in arclength order) with their weight factors.
#[derive(Debug, Clone, PartialEq)]
pub struct NodePlan {
    /// Whether the body is a closed loop.
    pub closed: bool,
    /// Force points, in arclength order.
    pub force: Vec<PointSite>,
    /// Quadrature entries, grouped by force point: group `p` is `offsets[p] .. offsets[p + 1]`. A
    /// quadrature point at a tie appears in both groups.
    pub quadrature: Vec<PointSite>,
    /// Weight factor of every entry: 1, or 1/2 at a tie. The weight is `factor * l/n_q`.
    pub factor: Vec<f64>,
    /// Group offsets into `quadrature` (length `force.len() + 1`).
    pub offsets: Vec<usize>,
}

impl NodePlan {
    /// The plan for `links` links with `nf` force and `nq` quadrature points per link (`nq` a positive
    /// multiple of `nf`, checked by [`super::Discretization::validate`]); `closed` for a ring.
    pub fn new(links: usize, nf: usize, nq: usize, closed: bool) -> Self {
        let r = nq / nf;
        let (mf, mq) = (links * nf, links * nq);
        let nfp = if closed { mf } else { mf + 1 };
        let half = r / 2;
        let tie = r % 2 == 0;
        let mut plan = NodePlan {
            closed,
            force: (0..nfp).map(|k| PointSite::of(k, nf, links)).collect(),
            quadrature: Vec::with_capacity(mq + nfp),
            factor: Vec::with_capacity(mq + nfp),
            offsets: Vec::with_capacity(nfp + 1),
        };
        plan.offsets.push(0);
        for k in 0..nfp {
            let centre = (k * r) as isize;
            for d in -(half as isize)..=(half as isize) {
                let g = centre + d;
                let g = if closed {
                    g.rem_euclid(mq as isize)
                } else if g < 0 || g > mq as isize {
                    continue;
                } else {
                    g
                };
                let factor = if tie && d.unsigned_abs() == half {
                    0.5
                } else {
                    1.0
                };
                plan.quadrature.push(PointSite::of(g as usize, nq, links));
                plan.factor.push(factor);
            }
            plan.offsets.push(plan.quadrature.len());
        }
        plan
    }

    /// Number of force points.
    pub fn force_points(&self) -> usize {
        self.force.len()
    }

    /// The entries `offsets[p] .. offsets[p + 1]` of force point `p`.
    pub fn group(&self, p: usize) -> std::ops::Range<usize> {
        self.offsets[p]..self.offsets[p + 1]
    }

    /// The force point whose traction entry `e` carries.
    pub fn owner(&self, e: usize) -> usize {
        self.offsets.partition_point(|&o| o <= e) - 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_has_points_at_both_tips_and_splits_ties() {
        // 2 links, n_f = 2, n_q = 4: force points at s = 0, 1/4, ..., 1 (5), quadrature at s = g/8 (9)
        let p = NodePlan::new(2, 2, 4, false);
        assert_eq!(p.force_points(), 5);
        let sites: Vec<(usize, usize)> = p.force.iter().map(|s| (s.link, s.index)).collect();
        assert_eq!(sites, [(0, 0), (0, 1), (1, 0), (1, 1), (1, 2)]);
        // tip 0: g = 0 (1), g = 1 (tie, 1/2); interior 1: g = 1 (1/2), 2, 3 (1/2)
        assert_eq!(p.group(0), 0..2);
        assert_eq!(p.factor[0..2], [1.0, 0.5]);
        assert_eq!(p.factor[p.group(1)], [0.5, 1.0, 0.5]);
        assert_eq!(
            p.quadrature[p.group(4)].last(),
            Some(&PointSite { link: 1, index: 4 })
        );
        // every quadrature point is carried with total weight factor 1
        let mut total = [0.0; 9];
        for (e, s) in p.quadrature.iter().enumerate() {
            total[s.link * 4 + s.index] += p.factor[e];
        }
        assert!(total.iter().all(|&t| t == 1.0), "{total:?}");
        assert_eq!(p.owner(0), 0);
        assert_eq!(p.owner(2), 1);
        assert_eq!(p.owner(p.quadrature.len() - 1), 4);
    }

    #[test]
    fn ring_wraps_round_and_odd_ratios_have_no_ties() {
        let p = NodePlan::new(3, 1, 3, true);
        assert_eq!(p.force_points(), 3);
        assert_eq!(p.quadrature.len(), 9);
        assert!(p.factor.iter().all(|&f| f == 1.0));
        // force point 0 (node X_0) takes the last quadrature point of the last link and the first of
        // link 0
        let g0: Vec<(usize, usize)> = p.quadrature[p.group(0)]
            .iter()
            .map(|s| (s.link, s.index))
            .collect();
        assert_eq!(g0, [(2, 2), (0, 0), (0, 1)]);
    }
}
