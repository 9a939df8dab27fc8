//! Primitive policies: symmetry-derived primitives, their evaluation, and the shipped pretrained weights.

pub mod evaluate;
pub mod pretrained;
pub mod primitives;

pub use evaluate::{evaluate_primitive, PrimitiveEval};
pub use primitives::{PrimitiveLibrary, FLAGELLAR_PRIMITIVES};
