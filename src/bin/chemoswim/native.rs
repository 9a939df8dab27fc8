//! The native command line (the binary is empty on wasm32, where the SDK is the interface).

use chemoswim::dynamics::WallStroke;
use chemoswim::gait::Gait;
use chemoswim::simulate::{run_gait, GaitMode};
use chemoswim::{Error, Robot, SwimmerConfig, Topology};
use clap::{Parser, Subcommand, ValueEnum};
use std::io::{Read, Write};

use super::{eval_cmd, eval_high, train_cmd};

#[derive(Parser)]
#[command(
    name = "chemoswim",
    version,
    about = "Articulated microrobots in Stokes flow learning chemotaxis"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum GaitName {
    Sine,
    Triangle,
}

#[derive(Clone, Copy, ValueEnum)]
enum Mode {
    Continuous,
    Held,
}

/// `--wall-stroke`, shared by the commands that run the channel.
#[derive(clap::Args)]
struct WallStrokeOpt {
    /// How the stroke meets the walls in the channel: "rigid" (the full stroke or none, as the
    /// paper's rigid joints) or "compliant" (hinges slow or stall where the shape does not fit).
    #[arg(long = "wall-stroke", default_value = "rigid")]
    wall_stroke: String,
}

impl WallStrokeOpt {
    fn parse(&self) -> Result<WallStroke, Error> {
        self.wall_stroke
            .parse()
            .map_err(|e: Error| e.context("--wall-stroke"))
    }
}

/// Options shared by every training run.
#[derive(clap::Args)]
struct RunOpts {
    /// Seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Total PPO iterations (a resumed run continues up to this count).
    #[arg(long, default_value_t = 300)]
    iterations: u64,
    /// Output folder (checkpoint.json, policy.json, curve.csv, curve.svg, provenance.json).
    #[arg(long)]
    out: std::path::PathBuf,
    /// Continue from OUT/checkpoint.json (bit-for-bit).
    #[arg(long)]
    resume: bool,
    /// Write a checkpoint every K iterations.
    #[arg(long, default_value_t = 10)]
    checkpoint_every: u64,
    /// PPO settings as a JSON file (fields of PpoConfig; missing fields take defaults).
    #[arg(long)]
    ppo: Option<std::path::PathBuf>,
    /// Start from this trained policy (a shipped name or a policy file) instead of fresh networks:
    /// fine-tuning, e.g. the general chemotaxis policy in the channel. Fresh runs only.
    #[arg(long)]
    init: Option<String>,
}

impl From<RunOpts> for train_cmd::RunArgs {
    fn from(o: RunOpts) -> Self {
        train_cmd::RunArgs {
            seed: o.seed,
            iterations: o.iterations,
            out: o.out,
            resume: o.resume,
            checkpoint_every: o.checkpoint_every,
            ppo: o.ppo,
            init: o.init,
        }
    }
}

#[derive(Subcommand)]
enum TrainLevel {
    /// Lower level: learn a primitive skill (propulsion or reorientation) from the pressure reward.
    Low {
        /// "flagellar" or "ameboid".
        #[arg(long)]
        robot: String,
        /// Hinges N.
        #[arg(long)]
        hinges: usize,
        /// "propel" or "reorient".
        #[arg(long, default_value = "propel")]
        skill: String,
        /// Width (L) across the direction of motion above which the reward is cut (with
        /// --width-penalty): a narrow gait for a constriction.
        #[arg(long, default_value_t = 0.0)]
        width_limit: f64,
        /// Reward taken per L of width above --width-limit, every step (0: no width term).
        #[arg(long, default_value_t = 0.0)]
        width_penalty: f64,
        /// What a step that would take a hinge out of its box does: "reject" (the null action,
        /// model.md) or "hold" (those hinges hold, the others go on; recorded in the policy).
        #[arg(long, default_value = "reject")]
        at_bound: String,
        /// Train inside a straight channel of this gap d (in L; walls at y = 0 and d, the chain
        /// started straight and the ring flat along it) instead of free space.
        #[arg(long)]
        channel: Option<f64>,
        #[command(flatten)]
        run: RunOpts,
    },
    /// Higher level: learn chemotaxis by adjusting the coarse choice of primitives (shipped primitives).
    High {
        /// "flagellar" or "ameboid".
        #[arg(long)]
        robot: String,
        /// Hinges N (shipped primitives must exist for it).
        #[arg(long)]
        hinges: usize,
        /// Train in a scenario of the paper: static, disturbed (--value Q_d/Q), vortex (--value U_v)
        /// or channel (--value gap d: the Fig. 6 channel; the source patch moves to the other end
        /// once reached). Instead of --disturbance / --vortex.
        #[arg(long)]
        scenario: Option<String>,
        /// The scenario's parameter (see --scenario).
        #[arg(long)]
        value: Option<f64>,
        /// Strength of a disturbing source at a right angle during training (0: none).
        #[arg(long, default_value_t = 0.0)]
        disturbance: f64,
        /// Cellular-vortex strength during training (0: quiescent).
        #[arg(long, default_value_t = 0.0)]
        vortex: f64,
        /// Vortex cell size in L (with a vortex; default 1, the paper's).
        #[arg(long)]
        cell: Option<f64>,
        #[command(flatten)]
        wall_stroke: WallStrokeOpt,
        /// The learned policies the primitives derive from, shipped names or files, comma-separated
        /// (chain: propel,reorient; ring: propel). Default: the shipped ones.
        #[arg(long, value_delimiter = ',')]
        primitives: Vec<String>,
        #[command(flatten)]
        run: RunOpts,
    },
}

#[derive(Subcommand)]
enum EvalLevel {
    /// Chemotaxis trials in a scenario of the paper.
    High {
        /// "flagellar" or "ameboid".
        #[arg(long)]
        robot: String,
        /// Hinges N.
        #[arg(long)]
        hinges: usize,
        /// static, disturbed, circle, figure-eight, vortex or channel.
        #[arg(long, default_value = "static")]
        scenario: String,
        /// The scenario's parameter: Q_d/Q (disturbed), U_s (circle, figure-eight), U_v (vortex), gap d (channel).
        #[arg(long)]
        value: Option<f64>,
        /// Vortex cell size in L (vortex only; default 1, the paper's).
        #[arg(long)]
        cell: Option<f64>,
        /// "coarse", a shipped higher-level policy name, or a policy file (default: the shipped one).
        #[arg(long)]
        controller: Option<String>,
        /// Number of trials.
        #[arg(long, default_value_t = 10)]
        trials: usize,
        /// Seed of the first trial.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Time limit of a trial.
        #[arg(long)]
        max_time: Option<f64>,
        #[command(flatten)]
        wall_stroke: WallStrokeOpt,
        /// The learned policies the primitives derive from, shipped names or files, comma-separated
        /// (chain: propel,reorient; ring: propel). Default: the shipped ones.
        #[arg(long, value_delimiter = ',')]
        primitives: Vec<String>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Run one primitive (the shipped pretrained one unless --policy is given).
    Low {
        /// "flagellar" or "ameboid".
        #[arg(long)]
        robot: String,
        /// Hinges N.
        #[arg(long)]
        hinges: usize,
        /// F, LF, LB, B, RB, RF (flagellar) or 1..N (ameboid polarity).
        #[arg(long, default_value = "F")]
        primitive: String,
        /// A policy JSON file (from `train low`).
        #[arg(long)]
        policy: Option<std::path::PathBuf>,
        /// Control steps (the first fifth is a transient and not measured).
        #[arg(long, default_value_t = 500)]
        steps: usize,
        /// Seed of the initial shape perturbation.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand)]
enum Command {
    /// Run the paper's experiments and write tables and figures beside the paper's numbers.
    Repro {
        /// A few trials per case (minutes) instead of 30.
        #[arg(long)]
        quick: bool,
        /// Only this figure (2, 3, 4, 5 or 6); repeat for several.
        #[arg(long)]
        figure: Vec<u32>,
        /// Output folder.
        #[arg(long, default_value = "results")]
        out: std::path::PathBuf,
        /// Trials per case (default 30, or 4 with --quick).
        #[arg(long)]
        trials: Option<usize>,
        /// Only this robot ("flagellar" or "ameboid").
        #[arg(long)]
        robot: Option<String>,
        /// Time limit of every trial (default 1000 flagellar, 5000 ameboid).
        #[arg(long)]
        max_time: Option<f64>,
        /// Fig. 6: this gap d in L (every robot; repeat for several) instead of the paper's.
        #[arg(long)]
        gap: Vec<f64>,
        #[command(flatten)]
        wall_stroke: WallStrokeOpt,
    },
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
    /// One instantaneous solve: JSON request on stdin, JSON answer on stdout (model.md section 7).
    Probe,
    /// Control steps per second on one thread for the chain N=9 and the ring N=20.
    Bench {
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
        /// Seconds per measurement.
        #[arg(long, default_value_t = 2.0)]
        seconds: f64,
        /// `free` (the default: free-space figures) or `channel` (the Fig. 6 channel: cost per step
        /// near and far from the walls with the Schur complement and with GMRES, per-solve split).
        #[arg(long, default_value = "free")]
        scene: String,
    },
    /// Run a prescribed gait on the flagellar chain; write a CSV trajectory and print the mean speed.
    Simulate {
        /// The gait.
        #[arg(long, value_enum, default_value = "sine")]
        gait: GaitName,
        /// Hinges of the chain.
        #[arg(long, default_value_t = 9)]
        hinges: usize,
        /// Gait amplitude in rad (default: 0.09 pi for sine, 0.9 theta_hat for triangle).
        #[arg(long)]
        amplitude: Option<f64>,
        /// Whole gait periods to run.
        #[arg(long, default_value_t = 10.0)]
        periods: f64,
        /// Continuous-time shape path, or a held action per control step.
        #[arg(long, value_enum, default_value = "continuous")]
        mode: Mode,
        /// Force points per link.
        #[arg(long)]
        nf: Option<usize>,
        /// Quadrature points per link.
        #[arg(long)]
        nq: Option<usize>,
        /// Regularisation epsilon.
        #[arg(long)]
        eps: Option<f64>,
        /// Write the trajectory CSV here.
        #[arg(long)]
        csv: Option<std::path::PathBuf>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
}

pub fn main() {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            std::process::exit(code);
        }
    };
    let name = match &cli.command {
        Command::Probe => "probe",
        Command::Bench { .. } => "bench",
        Command::Simulate { .. } => "simulate",
        Command::Train { .. } => "train",
        Command::Eval { .. } => "eval",
        Command::Repro { .. } => "repro",
    };
    if let Err(e) = run(cli.command) {
        eprintln!("chemoswim {name}: {e}");
        std::process::exit(2);
    }
}

fn run(command: Command) -> Result<(), Error> {
    match command {
        Command::Repro {
            quick,
            figure,
            out,
            trials,
            robot,
            max_time,
            gap,
            wall_stroke,
        } => {
            let robot = robot.as_deref().map(Topology::parse).transpose()?;
            let wall_stroke = wall_stroke.parse()?;
            if max_time.is_some_and(|t| !(t.is_finite() && t > 0.0)) {
                return Err(Error::invalid("--max-time must be a finite number > 0"));
            }
            if trials == Some(0) {
                return Err(Error::invalid("--trials must be at least 1"));
            }
            if let Some(f) = figure.iter().find(|f| !(2..=6).contains(*f)) {
                return Err(Error::invalid(format!(
                    "--figure {f}: expected 2, 3, 4, 5 or 6"
                )));
            }
            let opts = chemoswim::repro::ReproOptions {
                quick,
                figures: figure,
                trials,
                robot,
                max_time,
                gaps: gap,
                wall_stroke,
                commit: crate::train_cmd::git_commit(),
            };
            chemoswim::repro::run(&opts, &out, &|m| eprintln!("{m}"))?;
            println!("wrote {}/README.md", out.display());
        }
        Command::Eval { level } => match level {
            EvalLevel::High {
                robot,
                hinges,
                scenario,
                value,
                cell,
                controller,
                trials,
                seed,
                max_time,
                wall_stroke,
                primitives,
                json,
            } => eval_high::run(eval_high::EvalHighArgs {
                robot,
                hinges,
                scenario,
                value,
                cell,
                controller,
                trials,
                seed,
                max_time,
                wall_stroke: wall_stroke.parse()?,
                primitives,
                json,
            })?,
            EvalLevel::Low {
                robot,
                hinges,
                primitive,
                policy,
                steps,
                seed,
                json,
            } => eval_cmd::run_low(eval_cmd::EvalLowArgs {
                robot,
                hinges,
                primitive,
                policy,
                steps,
                seed,
                json,
            })?,
        },
        Command::Train { level } => match level {
            TrainLevel::Low {
                robot,
                hinges,
                skill,
                width_limit,
                width_penalty,
                at_bound,
                channel,
                run,
            } => {
                let line = std::env::args().collect::<Vec<_>>().join(" ");
                train_cmd::run_low(
                    train_cmd::LowArgs {
                        robot,
                        hinges,
                        skill,
                        width_limit,
                        width_penalty,
                        at_bound: at_bound
                            .parse()
                            .map_err(|e: Error| e.context("--at-bound"))?,
                        channel,
                        run: run.into(),
                    },
                    &line,
                )?;
            }
            TrainLevel::High {
                robot,
                hinges,
                scenario,
                value,
                disturbance,
                vortex,
                cell,
                wall_stroke,
                primitives,
                run,
            } => {
                let line = std::env::args().collect::<Vec<_>>().join(" ");
                train_cmd::run_high(
                    train_cmd::HighArgs {
                        robot,
                        hinges,
                        scenario,
                        value,
                        disturbance,
                        vortex,
                        cell,
                        wall_stroke: wall_stroke.parse()?,
                        primitives,
                        run: run.into(),
                    },
                    &line,
                )?;
            }
        },
        Command::Probe => {
            let mut s = String::new();
            std::io::stdin().read_to_string(&mut s)?;
            let out = chemoswim::probe::probe_json(&s)?;
            println!("{}", serde_json::to_string(&out)?);
        }
        Command::Bench {
            json,
            seconds,
            scene,
        } => {
            if !(seconds.is_finite() && seconds > 0.0 && seconds <= 600.0) {
                return Err(Error::invalid("--seconds must be in (0, 600]"));
            }
            match scene.as_str() {
                "free" => {}
                "channel" => {
                    let r = chemoswim::bench::run_channel(seconds)?;
                    if json {
                        println!("{}", serde_json::to_string_pretty(&r)?);
                    } else {
                        print_channel_bench(&r);
                    }
                    return Ok(());
                }
                o => {
                    return Err(Error::invalid(format!(
                        "--scene {o}: expected free or channel"
                    )))
                }
            }
            let r = chemoswim::bench::run(seconds)?;
            if json {
                println!("{}", serde_json::to_string_pretty(&r)?);
            } else {
                println!("chain N=9  : {:8.0} control steps/s ({:.1} solves/step; assembly {:.0} us + LU {:.0} us per solve; nalgebra LU {:.0} us)",
                    r.chain_steps_per_s, r.solves_per_step[0], r.chain_assembly_us, r.chain_factorize_us, r.chain_nalgebra_lu_us);
                println!("ring  N=20 : {:8.0} control steps/s ({:.1} solves/step; assembly {:.0} us + LU {:.0} us per solve)",
                    r.ring_steps_per_s, r.solves_per_step[1], r.ring_assembly_us, r.ring_factorize_us);
                println!(
                    "reference RK2 midpoint, 40 substeps, chain: {:.0} control steps/s",
                    r.chain_midpoint40_steps_per_s
                );
            }
        }
        Command::Simulate {
            gait,
            hinges,
            amplitude,
            periods,
            mode,
            nf,
            nq,
            eps,
            csv,
            json,
        } => {
            let robot = Robot::flagellar(hinges)?;
            let mut config = SwimmerConfig::new(robot);
            if let Some(nf) = nf {
                config.discretization.force_points_per_link = nf;
                if nq.is_none() {
                    config.discretization =
                        chemoswim::stokes::Discretization::default_for(robot.links(), nf);
                }
            }
            if let Some(nq) = nq {
                config.discretization.quadrature_points_per_link = nq;
            }
            if let Some(eps) = eps {
                config.discretization.epsilon = eps;
            }
            let name = match gait {
                GaitName::Sine => "sine",
                GaitName::Triangle => "triangle",
            };
            let g = Gait::parse(name, hinges, amplitude)?;
            let mode = match mode {
                Mode::Continuous => GaitMode::Continuous,
                Mode::Held => GaitMode::Held,
            };
            let run = run_gait(config, g, periods, mode)?;
            if let Some(path) = csv {
                let mut f = std::io::BufWriter::new(
                    std::fs::File::create(&path)
                        .map_err(|e| Error::Io(format!("{}: {e}", path.display())))?,
                );
                writeln!(
                    f,
                    "time,centroid_x,centroid_y,heading,pressure_front_minus_rear"
                )?;
                for r in &run.rows {
                    writeln!(
                        f,
                        "{},{},{},{},{}",
                        r.time, r.centroid[0], r.centroid[1], r.heading, r.pressure_difference
                    )?;
                }
            }
            if json {
                println!(
                    "{}",
                    serde_json::json!({
                        "gait": name, "hinges": hinges, "mean_speed": run.mean_speed,
                        "mean_rotation_rate": run.mean_rotation_rate, "duration": run.duration,
                        "period": g.period(), "discretization": config.discretization,
                    })
                );
            } else {
                println!("{name} gait, N={hinges}: mean speed {:.5} (over {:.2} time units), rotation rate {:.2e}",
                    run.mean_speed, run.duration, run.mean_rotation_rate);
            }
        }
    }
    Ok(())
}

fn print_channel_bench(r: &chemoswim::bench::ChannelBench) {
    for c in &r.channel {
        println!(
            "{} in the channel d = {:.4} ({} wall points, walls built in {:.0} ms; free space {:.2} ms/step)",
            c.robot, c.gap, c.wall_points, c.walls_build_ms, c.free_ms_per_step
        );
        for m in &c.methods {
            println!(
                "  {:6}: near the walls {:7.2} ms/step ({:.0} solves), far {:7.2} ms/step ({:.0} solves); {:.2} GMRES iterations per wall solve, {:.0}% of the solves form the Schur complement",
                m.method, m.near_ms_per_step, m.near_solves_per_step, m.far_ms_per_step, m.far_solves_per_step, m.iterations_per_solve, 100.0 * m.schur_fraction
            );
        }
        let s = &c.split;
        println!(
            "  one solve near the walls (us): body assembly {:.0}, wall coupling {:.0}, Schur GEMM {:.0}, LU {:.0}, GMRES {:.0} ({} iterations, previous substep's LU), steric {:.0}; solve with Schur {:.0}, with GMRES {:.0}; |GMRES - Schur| / |U| = {:.1e}",
            s.body_assembly_us, s.wall_coupling_us, s.schur_gemm_us, s.lu_us, s.gmres_us, s.gmres_iterations, s.steric_us, s.schur_solve_us, s.krylov_solve_us, s.krylov_vs_schur
        );
    }
}
