//! The command tree (clap derive on the argument types of each subcommand) and its dispatch.

use super::failure::{Failure, Stage};
use super::{bench_cmd, eval_cmd, eval_high, repro_cmd, simulate_cmd, train_cmd};
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use std::io::Read;

const AFTER_HELP: &str = "\
Exit status: 0 done; 1 a runtime failure (a file that cannot be written, a solve that fails); \
2 a usage error (bad arguments or input files, refused before anything runs); 130 or 143: \
`train` stopped by SIGINT or SIGTERM after finishing its iteration and writing its checkpoint \
(continue with --resume; a second signal exits at once). Progress goes to stderr (bars on a \
terminal, plain lines otherwise), results to stdout. Reference: docs/cli.md.";

/// The `chemoswim` command line.
#[derive(Parser)]
#[command(
    name = "chemoswim",
    version,
    about = "Articulated microrobots in Stokes flow learning chemotaxis",
    after_help = AFTER_HELP
)]
pub struct Cli {
    /// Worker threads for rollouts and trials (default: one per core; results do not depend on it).
    #[arg(long, global = true, display_order = 900, value_parser = super::values::at_least_one)]
    pub threads: Option<usize>,
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Subcommand)]
pub enum Command {
    /// Run the paper's experiments and write tables and figures beside the paper's numbers.
    Repro(repro_cmd::ReproArgs),
    /// Evaluate a policy.
    Eval {
        #[command(subcommand)]
        level: EvalLevel,
    },
    /// Train a policy.
    Train {
        #[command(subcommand)]
        level: TrainLevel,
    },
    /// One instantaneous solve: JSON request on stdin, JSON answer on stdout (docs/cli.md).
    Probe,
    /// Control steps per second on one thread for the chain N=9 and the ring N=20.
    Bench(bench_cmd::BenchArgs),
    /// Run a prescribed gait on the flagellar chain; write a CSV trajectory and print the mean speed.
    Simulate(simulate_cmd::SimulateArgs),
}

/// `train low` and `train high`.
#[derive(Subcommand)]
pub enum TrainLevel {
    /// Lower level: learn a primitive skill (propulsion or reorientation) from the pressure reward.
    Low(train_cmd::LowArgs),
    /// Higher level: learn chemotaxis by adjusting the coarse choice of primitives.
    High(train_cmd::HighArgs),
}

/// `eval high` and `eval low`.
#[derive(Subcommand)]
pub enum EvalLevel {
    /// Chemotaxis trials in a scenario of the paper.
    High(eval_high::EvalHighArgs),
    /// Run one primitive (the shipped pretrained one unless --policy is given).
    Low(eval_cmd::EvalLowArgs),
}

impl Command {
    /// The name in error messages.
    pub fn name(&self) -> &'static str {
        match self {
            Command::Probe => "probe",
            Command::Bench(_) => "bench",
            Command::Simulate(_) => "simulate",
            Command::Train { .. } => "train",
            Command::Eval { .. } => "eval",
            Command::Repro(_) => "repro",
        }
    }

    /// Runs the command.
    pub fn run(self) -> Result<(), Failure> {
        match self {
            Command::Repro(a) => repro_cmd::run(a),
            Command::Eval { level } => match level {
                EvalLevel::High(a) => eval_high::run(a),
                EvalLevel::Low(a) => eval_cmd::run_low(a),
            },
            Command::Train { level } => match level {
                TrainLevel::Low(a) => train_cmd::run_low(a),
                TrainLevel::High(a) => train_cmd::run_high(a),
            },
            Command::Probe => {
                let mut s = String::new();
                std::io::stdin().read_to_string(&mut s)?;
                let out = chemoswim::probe::probe_json(&s)?;
                println!("{}", serde_json::to_string(&out)?);
                Ok(())
            }
            Command::Bench(a) => bench_cmd::run(a),
            Command::Simulate(a) => simulate_cmd::run(a),
        }
    }
}

/// `cmd` and its subcommands with every option that takes a value accepting a negative number
/// (`--vortex -0.01`; where a value must be positive, its parser says so).
fn negative_numbers(cmd: clap::Command) -> clap::Command {
    cmd.mut_args(|a| {
        if a.get_action().takes_values() {
            a.allow_negative_numbers(true)
        } else {
            a
        }
    })
    .mut_subcommands(negative_numbers)
}

/// Parses the command line.
fn parse() -> Result<Cli, clap::Error> {
    let mut cmd = negative_numbers(Cli::command());
    let matches = cmd.try_get_matches_from_mut(std::env::args_os())?;
    Cli::from_arg_matches(&matches).map_err(|e| e.format(&mut cmd))
}

/// Parses the command line, sizes the thread pool, runs the command and exits with its status.
pub fn main() {
    let cli = match parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() {
                super::failure::USAGE
            } else {
                0
            };
            let _ = e.print();
            std::process::exit(code);
        }
    };
    let name = cli.command.name();
    let result = threads(cli.threads).and_then(|()| cli.command.run());
    if let Err(f) = result {
        if !matches!(f, Failure::Interrupted(_)) {
            eprintln!("chemoswim {name}: {f}");
        }
        std::process::exit(f.code());
    }
}

/// Sizes rayon's global pool (`--threads`).
fn threads(n: Option<usize>) -> Result<(), Failure> {
    if let Some(n) = n {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| chemoswim::Error::Io(format!("--threads {n}: {e}")))
            .runtime()?;
    }
    Ok(())
}
