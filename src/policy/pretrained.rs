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
    (
        "flagellar9-static",
        include_str!("../../assets/policies/flagellar9-static.json"),
    ),
    (
        "flagellar9-vortex",
        include_str!("../../assets/policies/flagellar9-vortex.json"),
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

/// What a higher-level policy was trained for: a quiescent fluid with one source, one with a
/// disturbing source at a right angle (also the general-purpose policy), or cellular vortices.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChemotaxisTraining {
    /// One source, quiescent fluid (`<robot><N>-static`).
    Quiescent,
    /// A target and a disturbing source (`<robot><N>-chemotaxis`).
    Disturbed,
    /// Cellular vortices (`<robot><N>-vortex`).
    Vortex,
}

/// The shipped higher-level policy for a robot trained under `training`, falling back to the
/// general-purpose `<robot><N>-chemotaxis` when no specific one is shipped for this `N`.
pub fn chemotaxis_policy(
    topology: Topology,
    hinges: usize,
    training: ChemotaxisTraining,
) -> String {
    let base = format!("{}{hinges}", topology.name());
    let suffix = match training {
        ChemotaxisTraining::Quiescent => "static",
        ChemotaxisTraining::Disturbed => "chemotaxis",
        ChemotaxisTraining::Vortex => "vortex",
    };
    let name = format!("{base}-{suffix}");
    if names().contains(&name.as_str()) {
        name
    } else {
        format!("{base}-chemotaxis")
    }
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
