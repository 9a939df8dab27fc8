//! The NEAREST discretisation of a body made of straight links (docs/model.md section 3, a MUST).
//!
//! Every link carries `n_f` force points at the centres of `n_f` equal sub-segments and `n_q`
//! quadrature points at the centres of `n_q` equal sub-segments (`n_q` a multiple of `n_f`). A
//! quadrature point carries the traction of the force point of its own link nearest to it (the one
//! whose sub-segment contains it), times the weight `l/n_q`. Decoupling the quadrature from the
//! unknowns (Smith 2018, "NEAREST") converges with `n_q` at a fixed, small number of unknowns.
//! That is the default [`PointLayout::Centres`]; [`PointLayout::Nodes`] is the authors' layout under the
//! same counts (points at the ends of sub-segments, see [`super::layout`]).

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Largest number of force points a body may have (keeps the dense system below ~100 MB).
pub const MAX_FORCE_POINTS: usize = 2000;

/// Where the force and quadrature points of a link sit (docs/model.md section 3, "Point layouts").
#[cfg_attr(not(target_arch = "wasm32"), derive(clap::ValueEnum))]
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PointLayout {
    /// Force and quadrature points at the centres of equal sub-segments of every link; a quadrature
    /// point carries the traction of the force point of its own link nearest to it, weight `l/n_q`.
    #[default]
    #[cfg_attr(
        not(target_arch = "wasm32"),
        value(help = "points at sub-segment centres (the default)")
    )]
    Centres,
    /// The authors' layout: force points at arclengths `k l/n_f` and quadrature points at `k l/n_q`
    /// along the whole body (hinges and tips carry one point shared by their links), every quadrature
    /// point takes the traction of the nearest force point along the arclength (a tie splits it
    /// evenly), all quadrature weights `l/n_q`.
    #[cfg_attr(
        not(target_arch = "wasm32"),
        value(help = "points at sub-segment ends, hinges and tips (the authors' layout)")
    )]
    Nodes,
}

impl PointLayout {
    /// Parses `"centres"` or `"nodes"`.
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "centres" => Ok(PointLayout::Centres),
            "nodes" => Ok(PointLayout::Nodes),
            other => Err(Error::invalid(format!(
                "unknown point layout \"{other}\" (expected \"centres\" or \"nodes\")"
            ))),
        }
    }

    /// The name [`PointLayout::parse`] reads (and serde writes).
    pub fn name(self) -> &'static str {
        match self {
            PointLayout::Centres => "centres",
            PointLayout::Nodes => "nodes",
        }
    }

    /// Whether this is the default layout (then serialisation leaves the field out, so configs and
    /// provenance written before the field existed read and write as before).
    pub fn is_default(&self) -> bool {
        *self == PointLayout::Centres
    }
}

impl std::str::FromStr for PointLayout {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        PointLayout::parse(s)
    }
}

impl std::fmt::Display for PointLayout {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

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
    /// Point layout (missing: [`PointLayout::Centres`]).
    #[serde(default, skip_serializing_if = "PointLayout::is_default")]
    pub layout: PointLayout,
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
            layout: PointLayout::Centres,
        }
    }

    /// This discretisation with the command-line overrides `--nf`, `--nq`, `--eps`, `--layout` applied
    /// for a body of `links` links, and checked. A new `n_f` without `n_q` takes the default `n_q` for
    /// it ([`Discretization::default_for`]); the layout is kept unless overridden.
    pub fn with_overrides(
        self,
        links: usize,
        nf: Option<usize>,
        nq: Option<usize>,
        epsilon: Option<f64>,
        layout: Option<PointLayout>,
    ) -> Result<Self> {
        let mut d = self;
        if let Some(nf) = nf {
            d.force_points_per_link = nf;
            if nq.is_none() {
                d = Discretization {
                    layout: d.layout,
                    ..Discretization::default_for(links, nf)
                };
                d.epsilon = self.epsilon;
            }
        }
        if let Some(nq) = nq {
            d.quadrature_points_per_link = nq;
        }
        if let Some(e) = epsilon {
            d.epsilon = e;
        }
        if let Some(l) = layout {
            d.layout = l;
        }
        d.validate(links)?;
        Ok(d)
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
        let total = self.force_point_count(links, false);
        if total > MAX_FORCE_POINTS {
            return Err(Error::invalid(format!(
                "{total} force points in total exceed the limit of {MAX_FORCE_POINTS}"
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

    /// Number of force points of a body of `links` links (`closed`: a ring). The nodes layout puts
    /// one more on an open chain (both tips).
    pub fn force_point_count(&self, links: usize, closed: bool) -> usize {
        let n = links * self.force_points_per_link;
        match self.layout {
            PointLayout::Nodes if !closed => n + 1,
            _ => n,
        }
    }

    /// Quadrature points per force point, `n_q / n_f`.
    pub fn ratio(&self) -> usize {
        self.quadrature_points_per_link / self.force_points_per_link
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_keep_what_they_do_not_name_and_are_checked() {
        let d = Discretization::default_for(10, 4);
        let n = d
            .with_overrides(10, None, Some(8), None, Some(PointLayout::Nodes))
            .unwrap();
        assert_eq!(
            (n.force_points_per_link, n.quadrature_points_per_link),
            (4, 8)
        );
        assert_eq!((n.epsilon, n.layout), (0.0025, PointLayout::Nodes));
        // a new n_f alone takes its default n_q and keeps the layout
        let m = n.with_overrides(10, Some(3), None, None, None).unwrap();
        assert_eq!(
            (m.quadrature_points_per_link, m.layout),
            (42, PointLayout::Nodes)
        );
        let e = d
            .with_overrides(10, None, Some(10), None, None)
            .unwrap_err();
        assert!(e.to_string().contains("multiple"), "{e}");
        assert!(d.with_overrides(10, None, None, Some(0.0), None).is_err());
        assert_eq!(d.force_point_count(10, false), 40);
        assert_eq!(n.force_point_count(10, false), 41);
        assert_eq!(n.force_point_count(10, true), 40);
    }
}
