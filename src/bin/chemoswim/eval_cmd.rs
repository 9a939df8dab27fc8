//! `chemoswim eval low`: run one primitive and print what it does.

use super::failure::{Failure, Stage};
use super::values::{at_least_one, DiscretizationArgs, RingBoxArg, RobotArgs};
use chemoswim::control::{evaluate_primitive_in, pretrained, PrimitiveEval, PrimitiveLibrary};
use chemoswim::rl::policy::Policy;
use chemoswim::{Error, Robot, SwimmerConfig, Topology};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Arguments of `eval low`.
#[derive(clap::Args)]
pub struct EvalLowArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// F, LF, LB, B, RB, RF (flagellar) or 1..N (ameboid polarity).
    #[arg(long, default_value = "F")]
    primitive: String,
    /// A policy JSON file (from `train low`).
    #[arg(long)]
    policy: Option<PathBuf>,
    /// Control steps (the first fifth is a transient and not measured).
    #[arg(long, default_value_t = 500, value_parser = at_least_one)]
    steps: usize,
    /// Seed of the initial shape perturbation.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    discretization: DiscretizationArgs,
    #[command(flatten)]
    ring_box: RingBoxArg,
    /// Write the trace here: a CSV with header `t,x0,y0,x1,y1,...`, one row per control step from
    /// t = 0 (and one after the last), every node in the world frame.
    #[arg(long)]
    trace: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Writes the trace of `r` to `path` (`t,x0,y0,...`).
fn write_trace(path: &Path, r: &PrimitiveEval) -> Result<(), Error> {
    let io = |e: std::io::Error| Error::Io(format!("--trace {}: {e}", path.display()));
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
    let n = r.nodes.first().map_or(0, Vec::len);
    let mut header = String::from("t");
    for j in 0..n {
        header.push_str(&format!(",x{j},y{j}"));
    }
    writeln!(f, "{header}").map_err(io)?;
    for (t, nodes) in r.times.iter().zip(&r.nodes) {
        let mut row = t.to_string();
        for p in nodes {
            row.push_str(&format!(",{},{}", p[0], p[1]));
        }
        writeln!(f, "{row}").map_err(io)?;
    }
    f.flush().map_err(io)
}

fn load_file(path: &PathBuf) -> Result<Policy, Error> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::Io(format!("--policy {}: {e}", path.display())))?;
    Policy::from_json(&text).map_err(|e| Error::Parse(format!("--policy {}: {e}", path.display())))
}

/// Runs `eval low`.
pub fn run_low(a: EvalLowArgs) -> Result<(), Failure> {
    let RobotArgs {
        robot: topology,
        hinges,
    } = a.robot;
    let mut lib = library(&a, topology, hinges).usage()?;
    if lib.hinges() != hinges {
        return Err(Error::invalid(format!(
            "the policy is for {} hinges, not {hinges}",
            lib.hinges(),
        ))
        .into());
    }
    let k = lib.find(&a.primitive).usage()?;
    if let Some(b) = a.ring_box.ring_box {
        lib.set_ring_box(b).usage()?;
    }
    let robot = Robot::new(topology, hinges, chemoswim::robot::AngleBox::Symmetric)?;
    let disc = a
        .discretization
        .apply(robot.links(), SwimmerConfig::new(robot).discretization)
        .usage()?;
    let r = evaluate_primitive_in(&mut lib, k, a.steps, a.seed, Some(disc))?;
    if let Some(path) = &a.trace {
        write_trace(path, &r).runtime()?;
    }
    if a.json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        println!(
            "{} N={hinges} primitive {}: speed {:.5}, forward speed {:.5}, rotation rate {:.5} rad/time, \
             rejected {} of {} steps; deformation along {:.4}, across {:.4} ({} layout, n_f {}, n_q {})",
            topology.name(), r.primitive, r.speed, r.forward_speed, r.rotation_rate, r.rejected_steps,
            r.steps, r.deformation_along, r.deformation_across, disc.layout,
            disc.force_points_per_link, disc.quadrature_points_per_link
        );
    }
    Ok(())
}

/// The primitives to run: the shipped ones, or those derived from `--policy`.
fn library(a: &EvalLowArgs, topology: Topology, hinges: usize) -> Result<PrimitiveLibrary, Error> {
    Ok(match (&a.policy, topology) {
        (None, _) => pretrained::library(topology, hinges).map_err(|e| {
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
                "flagellar{hinges}-{}",
                if turning { "propel" } else { "reorient" }
            ))
            .unwrap_or_else(|_| file.clone());
            if turning {
                PrimitiveLibrary::flagellar(other, file)?
            } else {
                PrimitiveLibrary::flagellar(file, other)?
            }
        }
    })
}
