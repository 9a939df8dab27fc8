//! The NEAREST discretisation of a body made of straight links (docs/model.md section 3, a MUST).
//!
//! Every link carries `n_f` force points at the centres of `n_f` equal sub-segments and `n_q`
//! quadrature points at the centres of `n_q` equal sub-segments (`n_q` a multiple of `n_f`). A
//! quadrature point carries the traction of the force point of its own link nearest to it (the one
//! whose sub-segment contains it), times the weight `l/n_q`. Decoupling the quadrature from the
//! unknowns (Smith 2018, "NEAREST") converges with `n_q` at a fixed, small number of unknowns.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Largest number of force points a body may have (keeps the dense system below ~100 MB).
pub const MAX_FORCE_POINTS: usize = 2000;

/// Discretisation parameters of the regularized-Stokeslet solve (unknown JSON fields are refused).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Discretization {
    /// Force points (unknown tractions) per link, `n_f >= 1`.
    pub force_points_per_link: usize,
    /// Quadrature points per link, a positive multiple of `n_f`.
    pub quadrature_points_per_link: usize,
    /// Regularisation blob size `eps > 0` (in units of the contour length `L`).
    pub epsilon: f64,
}

impl Discretization {
    /// The default for a robot of `links` links of contour length 1: `eps = 0.0025`, and `n_q` so that
    /// the quadrature spacing `l/n_q` is at most `eps` (chain N=9: 4/40; ring N=20: 2/20).
    pub fn default_for(links: usize, force_points_per_link: usize) -> Self {
        let epsilon = 0.0025;
        let l = 1.0 / links as f64;
        let nf = force_points_per_link.max(1);
        let min_q = (l / epsilon - 1e-9).ceil() as usize;
        let nq = min_q.div_ceil(nf).max(1) * nf;
        Discretization {
            force_points_per_link: nf,
            quadrature_points_per_link: nq,
            epsilon,
        }
    }

    /// Checks the parameters for a body of `links` links.
    pub fn validate(&self, links: usize) -> Result<()> {
        let (nf, nq) = (self.force_points_per_link, self.quadrature_points_per_link);
        if nf == 0 {
            return Err(Error::invalid("force_points_per_link must be at least 1"));
        }
        if nq == 0 || nq % nf != 0 {
            return Err(Error::invalid(format!(
                "quadrature_points_per_link ({nq}) must be a positive multiple of force_points_per_link ({nf})"
            )));
        }
        if !(self.epsilon.is_finite() && self.epsilon > 0.0) {
            return Err(Error::invalid(format!(
                "epsilon must be a finite number > 0 (got {})",
                self.epsilon
            )));
        }
        if nf * links > MAX_FORCE_POINTS {
            return Err(Error::invalid(format!(
                "{} force points in total exceed the limit of {MAX_FORCE_POINTS}",
                nf * links
            )));
        }
        if nq * links > 50 * MAX_FORCE_POINTS {
            return Err(Error::invalid(format!(
                "{} quadrature points in total exceed the limit of {}",
                nq * links,
                50 * MAX_FORCE_POINTS
            )));
        }
        Ok(())
    }

    /// Quadrature points per force point, `n_q / n_f`.
    pub fn ratio(&self) -> usize {
        self.quadrature_points_per_link / self.force_points_per_link
    }
}
