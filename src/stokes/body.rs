//! A body as the Stokes solver sees it: straight links with their deformation velocity.
//!
//! The robots (the `robot` module) fill a [`LinkBody`]; the solver never needs to know whether the links
//! form a chain or a ring. Velocities are split into the unknown rigid motion of the reference point
//! `origin` (with a rotation about it) and the known deformation velocity of every link.

use crate::math::Elementary;

/// One straight link: start node, orientation and the deformation part of their rates.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Link {
    /// Start node position.
    pub start: [f64; 2],
    /// Orientation `psi` (the link points along `(cos psi, sin psi)`).
    pub psi: f64,
    /// Deformation velocity of the start node (rigid motion excluded).
    pub start_velocity: [f64; 2],
    /// Deformation angular rate of the link (rigid rotation excluded).
    pub psi_rate: f64,
}

impl Link {
    /// Position of the point at arclength `s` from the start.
    #[inline]
    pub fn point(&self, s: f64) -> [f64; 2] {
        let (sn, cs) = self.psi.dsin_cos();
        [self.start[0] + s * cs, self.start[1] + s * sn]
    }

    /// Deformation velocity of the point at arclength `s`.
    #[inline]
    pub fn deformation_velocity(&self, s: f64) -> [f64; 2] {
        let (sn, cs) = self.psi.dsin_cos();
        [
            self.start_velocity[0] - s * self.psi_rate * sn,
            self.start_velocity[1] + s * self.psi_rate * cs,
        ]
    }
}

/// A body of equal-length straight links and the reference point of its rigid motion.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LinkBody {
    /// Length of every link.
    pub link_length: f64,
    /// The reference point about which the rigid rotation is measured (node `X_0`).
    pub origin: [f64; 2],
    /// The links.
    pub links: Vec<Link>,
    /// Whether the links close into a loop (the ring): the last link ends at the first one's start.
    /// Only the `nodes` layout uses it (a closed body has no tips).
    pub closed: bool,
}
