//! The robot's controllers: symmetry-derived primitives, their evaluation, the shipped pretrained
//! weights, and the higher-level controller that sequences the primitives ([`HighController`]).

pub mod controller;
pub mod deformation;
pub mod evaluate;
pub mod pretrained;
pub mod primitives;

pub use controller::HighController;
pub use deformation::{body_frame_displacements, deformation, Deformation};
pub use evaluate::{evaluate_primitive, evaluate_primitive_in, PrimitiveEval};
pub use primitives::{PrimitiveLibrary, FLAGELLAR_PRIMITIVES};
