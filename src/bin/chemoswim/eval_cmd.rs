//! `chemoswim eval low`: run one primitive and print what it does.

use chemoswim::policy::{evaluate_primitive, pretrained, PrimitiveLibrary};
use chemoswim::rl::policy::Policy;
use chemoswim::{Error, Topology};
use std::path::PathBuf;

/// Arguments of `eval low`.
pub struct EvalLowArgs {
    pub robot: String,
    pub hinges: usize,
    pub primitive: String,
    pub policy: Option<PathBuf>,
    pub steps: usize,
    pub seed: u64,
    pub json: bool,
}

fn load_file(path: &PathBuf) -> Result<Policy, Error> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::Io(format!("--policy {}: {e}", path.display())))?;
    Policy::from_json(&text).map_err(|e| Error::Parse(format!("--policy {}: {e}", path.display())))
}

/// Runs `eval low`.
pub fn run_low(a: EvalLowArgs) -> Result<(), Error> {
    let topology = Topology::parse(&a.robot)?;
    let mut lib = match (&a.policy, topology) {
        (None, _) => pretrained::library(topology, a.hinges).map_err(|e| {
            Error::invalid(format!(
                "{e}; pass --policy FILE for robots without shipped weights"
            ))
        })?,
        (Some(p), Topology::Ameboid) => PrimitiveLibrary::ameboid(load_file(p)?)?,
        (Some(p), Topology::Flagellar) => {
            // The file replaces the learned policy the primitive derives from; the other comes from the
            // shipped weights when they exist, else the file serves both.
            let file = load_file(p)?;
            let turning = !matches!(a.primitive.as_str(), "F" | "B" | "1" | "4");
            let other = pretrained::load(&format!(
                "flagellar{}-{}",
                a.hinges,
                if turning { "propel" } else { "reorient" }
            ))
            .unwrap_or_else(|_| file.clone());
            if turning {
                PrimitiveLibrary::flagellar(other, file)?
            } else {
                PrimitiveLibrary::flagellar(file, other)?
            }
        }
    };
    if lib.hinges() != a.hinges {
        return Err(Error::invalid(format!(
            "the policy is for {} hinges, not {}",
            lib.hinges(),
            a.hinges
        )));
    }
    let k = lib.find(&a.primitive)?;
    let r = evaluate_primitive(&mut lib, k, a.steps, a.seed)?;
    if a.json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        println!(
            "{} N={} primitive {}: speed {:.5}, forward speed {:.5}, rotation rate {:.5} rad/time, rejected {} of {} steps",
            a.robot, a.hinges, r.primitive, r.speed, r.forward_speed, r.rotation_rate, r.rejected_steps, r.steps
        );
    }
    Ok(())
}
