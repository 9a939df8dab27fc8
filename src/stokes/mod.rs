//! Regularized-Stokeslet hydrodynamics: kernels, the NEAREST discretisation and the rigid-motion solve.
//!
//! Flow is unbounded 3D Stokes flow with all bodies and forces in the plane `z = 0`, so every system is
//! `2M x 2M` (plus the rigid unknowns) rather than `3M x 3M`.

pub mod body;
pub mod discretization;
pub mod kernel;
pub mod layout;
pub mod solver;
pub mod walls;

pub use body::{Link, LinkBody};
pub use discretization::{Discretization, PointLayout};
pub use solver::{Forcing, RigidMotion, StokesSolver};
pub use walls::{ChannelGeometry, Steric, WallMethod, Walls};
