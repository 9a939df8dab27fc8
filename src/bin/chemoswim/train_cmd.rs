//! `chemoswim train low` and `train high`: their arguments and the environment they configure
//! (the run itself, with checkpoints, curves and provenance, is [`super::train_run`]).

use super::failure::{Failure, Stage};
use super::train_run::{drive, RunOpts};
use super::values::{
    finite, non_negative, PointsArg, PrimitivesArg, RingBoxArg, RobotArgs, ScenarioKind,
    WallStrokeArg,
};
use chemoswim::dynamics::AtBound;
use chemoswim::env::high::HighEnvConfig;
use chemoswim::env::low::{LowEnvConfig, Skill};
use chemoswim::eval::Scenario;
use chemoswim::field::BackgroundFlow;
use chemoswim::train::{high_config, low_config};
use chemoswim::{Error, RingBox};

/// Arguments of `train low`.
#[derive(clap::Args)]
pub struct LowArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// The skill.
    #[arg(long, value_enum, default_value_t = Skill::Propel)]
    skill: Skill,
    /// Width (L) across the direction of motion above which the reward is cut (with
    /// --width-penalty): a narrow gait for a constriction.
    #[arg(long, default_value_t = 0.0, value_parser = non_negative)]
    width_limit: f64,
    /// Reward taken per L of width above --width-limit, every step (0: no width term).
    #[arg(long, default_value_t = 0.0, value_parser = non_negative)]
    width_penalty: f64,
    /// What a step that would take a hinge out of its box does (recorded in the policy).
    #[arg(long, value_enum, default_value_t = AtBound::default())]
    at_bound: AtBound,
    /// Train inside a straight channel of this width d (in L; walls at y = 0 and d, the chain
    /// started straight and the ring flat along it) instead of free space. `--channel` is its old
    /// name.
    #[arg(long, alias = "channel")]
    straight_channel: Option<f64>,
    /// The ring's admissible box: the link deviations or the hinge angles within pi/3 of the
    /// regular polygon's (under `hinge` the ring observes its hinge deviations; recorded in the
    /// policy; default: hinge, the authors'). Ameboid only.
    #[arg(long, value_enum)]
    ring_box: Option<RingBox>,
    /// The chain's angle boxes scaled by this, in [0.05, 1]: a robot with a smaller stroke
    /// (recorded in the policy, whose primitives then run in the scaled boxes; at 0.4 the chain
    /// swims at the paper's speed, docs/vortex.md). Flagellar only; default 1.
    #[arg(long, value_parser = finite)]
    box_scale: Option<f64>,
    #[command(flatten)]
    points: PointsArg,
    /// Reward taken every step per boxed angle near its stop: 0 at --stop-margin of the bound,
    /// rising quadratically to this at the stop (0: none; recorded in the policy). A barrier that
    /// lets the ring learn in the hinge box (lab/ring-hinge/). Default: 1 for the ring, 0 for the
    /// chain.
    #[arg(long, value_parser = non_negative)]
    stop_penalty: Option<f64>,
    /// The fraction of each bound, in [0, 1), from which --stop-penalty starts.
    #[arg(long, default_value_t = chemoswim::env::low::STOP_MARGIN, value_parser = finite)]
    stop_margin: f64,
    /// Reward taken every step per rad/time of the body's rotation rate (0: none; recorded in the
    /// policy). The pressure reward is indifferent to turning: fine-tuning the ring's gait with it
    /// (--init) makes it swim straight (lab/ring-straight/).
    #[arg(long, default_value_t = 0.0, value_parser = non_negative)]
    rotation_penalty: f64,
    #[command(flatten)]
    run: RunOpts,
}

/// Arguments of `train high`.
#[derive(clap::Args)]
pub struct HighArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Train in a scenario of the paper (static, disturbed, vortex or constriction; in the
    /// constriction the source patch moves to the other end once reached), instead of
    /// --disturbance / --vortex.
    #[arg(long, value_enum)]
    scenario: Option<ScenarioKind>,
    /// The scenario's parameter: Q_d/Q (disturbed), U_v (vortex), gap d (constriction).
    #[arg(long)]
    value: Option<f64>,
    /// Strength of a disturbing source at a right angle during training (0: none).
    #[arg(long, default_value_t = 0.0, value_parser = non_negative)]
    disturbance: f64,
    /// Cellular-vortex strength during training (0: quiescent; the sign sets the sense of rotation).
    #[arg(long, default_value_t = 0.0, value_parser = finite)]
    vortex: f64,
    /// Vortex cell size in L (with a vortex; default 1, the paper's).
    #[arg(long)]
    cell: Option<f64>,
    #[command(flatten)]
    wall_stroke: WallStrokeArg,
    #[command(flatten)]
    primitives: PrimitivesArg,
    #[command(flatten)]
    points: PointsArg,
    #[command(flatten)]
    ring_box: RingBoxArg,
    #[command(flatten)]
    run: RunOpts,
}

/// The lowercase name of a serde enum (`"propel"`).
fn name<T: serde::Serialize>(v: T) -> String {
    serde_json::to_value(v)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// Runs `train low`.
pub fn run_low(a: LowArgs) -> Result<(), Failure> {
    let RobotArgs { robot, hinges } = a.robot;
    let mut env = LowEnvConfig::new(robot, hinges, a.skill);
    env.width_limit = a.width_limit;
    env.width_penalty = a.width_penalty;
    env.at_bound = a.at_bound;
    env.straight_channel = a.straight_channel;
    env.layout = a.points.layout.layout;
    env.ring_box = a.ring_box;
    env.box_scale = a.box_scale;
    env.force_points_per_link = a.points.nf;
    env.quadrature_points_per_link = a.points.nq;
    if let Some(p) = a.stop_penalty {
        env.stop_penalty = p;
    }
    env.stop_margin = a.stop_margin;
    env.rotation_penalty = a.rotation_penalty;
    if let Ok(r) = env.robot() {
        a.points.check(r).usage()?;
    }
    env.validate()
        .map_err(|e| {
            let text = e.to_string();
            if a.straight_channel.is_some() && text.contains("straight_channel") {
                e.context("--straight-channel")
            } else if text.contains("stop_margin") {
                e.context("--stop-margin")
            } else if text.contains("box_scale") {
                e.context("--box-scale")
            } else {
                e
            }
        })
        .usage()?;
    let ppo = low_config(env, a.run.seed()).ppo;
    let skill = name(a.skill);
    let title = format!("{} N={hinges} {skill}: learning curve", robot.name());
    let mut meta = serde_json::json!({"level": "low", "robot": robot.name(), "hinges": hinges, "skill": skill});
    if env.width_penalty > 0.0 {
        meta["width_limit"] = env.width_limit.into();
        meta["width_penalty"] = env.width_penalty.into();
    }
    if let Some(d) = env.straight_channel {
        meta["straight_channel"] = d.into();
    }
    if env.stop_penalty > 0.0 {
        meta["stop_penalty"] = env.stop_penalty.into();
        meta["stop_margin"] = env.stop_margin.into();
    }
    if env.rotation_penalty > 0.0 {
        meta["rotation_penalty"] = env.rotation_penalty.into();
    }
    a.points.record(&mut meta);
    drive::<chemoswim::env::LowLevelEnv>(&a.run, env, ppo, &title, meta, &|r| {
        format!(
            "speed {:>8.5} rot {:>8.5} rejected {:>4.1}% held {:.2} width {:.3}",
            r.metric("forward_velocity"),
            r.metric("rotation_rate"),
            100.0 * r.metric("rejected"),
            r.metric("held"),
            r.metric("width")
        )
    })
}

/// The higher-level environment of `train high`, checked before anything is trained.
fn high_env(a: &HighArgs) -> Result<HighEnvConfig, Error> {
    let RobotArgs { robot, hinges } = a.robot;
    let mut env = HighEnvConfig::new(robot, hinges);
    let (mut disturbance, mut vortex) = (a.disturbance, a.vortex);
    match a.scenario {
        None if a.value.is_some() => {
            return Err(Error::invalid("--value needs --scenario"));
        }
        None => {}
        Some(_) if disturbance != 0.0 || vortex != 0.0 => {
            return Err(Error::invalid(
                "give either --scenario (with --value) or --disturbance / --vortex, not both",
            ));
        }
        Some(kind) => match kind.scenario(a.value, None)? {
            Scenario::Static => {}
            Scenario::Disturbed { qd } => disturbance = qd,
            Scenario::Vortex { uv, .. } => vortex = uv,
            Scenario::Constriction { gap } => {
                chemoswim::scenario::Constriction::geometry_for(robot, gap)
                    .validate()
                    .map_err(|e| e.context(&format!("--scenario constriction --value {gap}")))?;
                env.constriction = Some(gap);
            }
            Scenario::Circle { .. } | Scenario::FigureEight { .. } => {
                return Err(Error::invalid(format!(
                    "--scenario {}: moving sources are not a training scenario (reset-free \
                     training relocates a fixed source; the shipped pursuit policy is trained \
                     with --scenario static)",
                    kind_name(kind)
                )));
            }
        },
    }
    env.disturbance = disturbance;
    env.wall_stroke = a.wall_stroke.wall_stroke;
    env.layout = a.points.layout.layout;
    env.force_points_per_link = a.points.nf;
    env.quadrature_points_per_link = a.points.nq;
    a.points.check(chemoswim::Robot::new(
        robot,
        hinges,
        chemoswim::AngleBox::Symmetric,
    )?)?;
    env.ring_box = a.ring_box.for_robot(robot)?;
    if !a.primitives.primitives.is_empty() {
        // load them now: a bad name or file is refused before anything is trained
        chemoswim::control::pretrained::library_from(robot, hinges, &a.primitives.primitives)?;
        env.primitives = a.primitives.primitives.clone();
    }
    let cell = match a.cell {
        None => 1.0,
        Some(c) if vortex == 0.0 => {
            return Err(Error::invalid(format!(
                "--cell {c} needs a vortex (--scenario vortex or --vortex)"
            )))
        }
        Some(c) => {
            Scenario::vortex(vortex)
                .with_cell(c)
                .map_err(|e| e.context("--cell"))?;
            c
        }
    };
    if vortex != 0.0 {
        env.flow = BackgroundFlow::cellular_vortex(vortex, cell)?;
    }
    Ok(env)
}

/// The command-line name of a scenario kind.
fn kind_name(kind: ScenarioKind) -> String {
    use clap::ValueEnum;
    kind.to_possible_value()
        .map(|v| v.get_name().to_string())
        .unwrap_or_default()
}

/// Runs `train high`.
pub fn run_high(a: HighArgs) -> Result<(), Failure> {
    let env = high_env(&a).usage()?;
    let (robot, hinges) = (a.robot.robot, a.robot.hinges);
    let ppo = high_config(env.clone(), a.run.seed()).ppo;
    let title = format!("{} N={hinges} chemotaxis: learning curve", robot.name());
    let (vortex, cell) = match env.flow {
        BackgroundFlow::CellularVortex { strength, cell } => (strength, cell),
        _ => (0.0, a.cell.unwrap_or(1.0)),
    };
    let mut meta = serde_json::json!({"level": "high", "robot": robot.name(), "hinges": hinges,
        "disturbance": env.disturbance, "vortex": vortex, "cell": cell, "constriction": env.constriction,
        "wall_stroke": env.wall_stroke.name(), "primitives": env.primitives});
    a.points.record(&mut meta);
    if let Some(b) = env.ring_box {
        meta["ring_box"] = b.name().into();
    }
    drive::<chemoswim::env::high::HighLevelEnv>(&a.run, env, ppo, &title, meta, &|r| {
        format!(
            "distance {:>6.3} reached/step {:.4}",
            r.metric("distance_to_target"),
            r.metric("reached")
        )
    })
}
