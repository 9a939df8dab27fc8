//! `chemoswim simulate`: a prescribed gait on the flagellar chain, its trajectory and mean speed.

use super::failure::Failure;
use super::values::{positive, DiscretizationArgs};
use chemoswim::gait::Gait;
use chemoswim::gait::{run_gait, GaitMode};
use chemoswim::{Error, Robot, SwimmerConfig};
use clap::ValueEnum;
use std::io::Write;
use std::path::PathBuf;

/// A reference gait.
#[derive(Clone, Copy, ValueEnum)]
pub enum GaitName {
    /// Travelling sine wave (amplitude 0.09 pi, peak hinge rate 1).
    Sine,
    /// Travelling triangle wave, every hinge at the full rate.
    Triangle,
}

/// Arguments of `simulate`.
#[derive(clap::Args)]
pub struct SimulateArgs {
    /// The gait.
    #[arg(long, value_enum, default_value_t = GaitName::Sine)]
    gait: GaitName,
    /// Hinges of the chain.
    #[arg(long, default_value_t = 9)]
    hinges: usize,
    /// Gait amplitude in rad (default: 0.09 pi for sine, 0.9 theta_hat for triangle).
    #[arg(long, value_parser = positive)]
    amplitude: Option<f64>,
    /// Whole gait periods to run.
    #[arg(long, default_value_t = 10.0, value_parser = positive)]
    periods: f64,
    /// The exact continuous-time shape path, or a held action per control step.
    #[arg(long, value_enum, default_value_t = GaitMode::Continuous)]
    mode: GaitMode,
    #[command(flatten)]
    discretization: DiscretizationArgs,
    /// Write the trajectory CSV here.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Runs `simulate`.
pub fn run(a: SimulateArgs) -> Result<(), Failure> {
    let robot = Robot::flagellar(a.hinges)?;
    let mut config = SwimmerConfig::new(robot);
    config.discretization = a
        .discretization
        .apply(robot.links(), config.discretization)?;
    let name = a
        .gait
        .to_possible_value()
        .expect("no value is skipped")
        .get_name()
        .to_string();
    let g = Gait::parse(&name, a.hinges, a.amplitude)?;
    let run = run_gait(config, g, a.periods, a.mode)?;
    if let Some(path) = a.csv {
        let io = |e: std::io::Error| Error::Io(format!("--csv {}: {e}", path.display()));
        let mut f = std::io::BufWriter::new(std::fs::File::create(&path).map_err(io)?);
        writeln!(
            f,
            "time,centroid_x,centroid_y,heading,pressure_front_minus_rear"
        )
        .map_err(io)?;
        for r in &run.rows {
            writeln!(
                f,
                "{},{},{},{},{}",
                r.time, r.centroid[0], r.centroid[1], r.heading, r.pressure_difference
            )
            .map_err(io)?;
        }
        f.flush().map_err(io)?;
    }
    if a.json {
        println!(
            "{}",
            serde_json::json!({
                "gait": name, "hinges": a.hinges, "mean_speed": run.mean_speed,
                "mean_rotation_rate": run.mean_rotation_rate, "duration": run.duration,
                "period": g.period(), "discretization": config.discretization,
            })
        );
    } else {
        println!(
            "{name} gait, N={}: mean speed {:.5} (over {:.2} time units), rotation rate {:.2e}",
            a.hinges, run.mean_speed, run.duration, run.mean_rotation_rate
        );
    }
    Ok(())
}
