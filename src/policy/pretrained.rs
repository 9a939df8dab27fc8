//! Pretrained policy weights shipped inside the crate (and so inside the WASM package).
//!
//! Every file under `assets/policies/` was produced by `chemoswim train low` or `train high`
//! (`scripts/train-pretrained.sh`, `scripts/train-chemotaxis.sh`); the command, seed,
//! commit, wall time and final figures are in the file's `meta` and in the `.provenance.json` beside it.

use super::primitives::PrimitiveLibrary;
use crate::error::{Error, Result};
use crate::rl::policy::Policy;
use crate::robot::Topology;

/// `(name, JSON)` of every shipped policy.
pub const PRETRAINED: &[(&str, &str)] = &[
    (
        "flagellar9-propel",
        include_str!("../../assets/policies/flagellar9-propel.json"),
    ),
    (
        "flagellar9-reorient",
        include_str!("../../assets/policies/flagellar9-reorient.json"),
    ),
    (
        "ameboid20-propel",
        include_str!("../../assets/policies/ameboid20-propel.json"),
    ),
    (
        "flagellar4-propel",
        include_str!("../../assets/policies/flagellar4-propel.json"),
    ),
    (
        "flagellar4-reorient",
        include_str!("../../assets/policies/flagellar4-reorient.json"),
    ),
    (
        "flagellar9-chemotaxis",
        include_str!("../../assets/policies/flagellar9-chemotaxis.json"),
    ),
    (
        "ameboid20-chemotaxis",
        include_str!("../../assets/policies/ameboid20-chemotaxis.json"),
    ),
];

/// Names of the shipped policies.
pub fn names() -> Vec<&'static str> {
    PRETRAINED.iter().map(|(n, _)| *n).collect()
}

/// Loads the shipped policy `name`.
pub fn load(name: &str) -> Result<Policy> {
    let text = PRETRAINED
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
        .ok_or_else(|| {
            Error::invalid(format!(
                "no pretrained policy \"{name}\" (shipped: {})",
                names().join(", ")
            ))
        })?;
    Ok(Policy::from_json(text)?)
}

/// The primitive library of a robot from the shipped policies, if they exist for this `N`.
pub fn library(topology: Topology, hinges: usize) -> Result<PrimitiveLibrary> {
    match topology {
        Topology::Flagellar => PrimitiveLibrary::flagellar(
            load(&format!("flagellar{hinges}-propel"))?,
            load(&format!("flagellar{hinges}-reorient"))?,
        ),
        Topology::Ameboid => PrimitiveLibrary::ameboid(load(&format!("ameboid{hinges}-propel"))?),
    }
}
