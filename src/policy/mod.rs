//! Primitive policies: symmetry-derived primitives, their evaluation, and the shipped pretrained weights.

pub mod deformation;
pub mod evaluate;
pub mod pretrained;
pub mod primitives;

pub use deformation::{body_frame_displacements, deformation, Deformation};
pub use evaluate::{evaluate_primitive, evaluate_primitive_in, PrimitiveEval};
pub use primitives::{PrimitiveLibrary, FLAGELLAR_PRIMITIVES};
