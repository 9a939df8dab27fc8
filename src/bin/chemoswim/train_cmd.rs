//! `chemoswim train low`: run the lower-level trainer with progress, checkpoints, curves and provenance.

use chemoswim::chemotaxis::Scenario;
use chemoswim::dynamics::WallStroke;
use chemoswim::env::high::HighEnvConfig;
use chemoswim::env::low::{LowEnvConfig, Skill};
use chemoswim::field::BackgroundFlow;
use chemoswim::plot::{stacked, Series};
use chemoswim::rl::ppo::PpoConfig;
use chemoswim::stokes::ChannelGeometry;
use chemoswim::train::{high_config, low_config, CurveRow, TrainableEnv, Trainer};
use chemoswim::{Error, Topology};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

fn write(path: &Path, text: &str) -> Result<(), Error> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text).map_err(|e| Error::Io(format!("{}: {e}", tmp.display())))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::Io(format!("{}: {e}", path.display())))
}

/// The commit the binary runs from (best effort).
pub fn git_commit() -> String {
    std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown".into())
}

/// Writes the learning curve as CSV and SVG.
pub fn write_curve(dir: &Path, title: &str, curve: &[CurveRow]) -> Result<(), Error> {
    let mut csv = curve.first().map(CurveRow::csv_header).unwrap_or_default();
    csv.push('\n');
    for r in curve {
        csv.push_str(&r.csv());
        csv.push('\n');
    }
    write(&dir.join("curve.csv"), &csv)?;
    let colors = ["#c0392b", "#8e44ad", "#2471a3", "#117a65", "#b9770e"];
    fn series<'a>(
        curve: &[CurveRow],
        label: &'a str,
        f: &dyn Fn(&CurveRow) -> f64,
        color: &'a str,
    ) -> Series<'a> {
        Series {
            label,
            points: curve.iter().map(|r| [r.iteration as f64, f(r)]).collect(),
            color,
        }
    }
    let mut panels = vec![(
        vec![series(curve, "mean reward", &|r| r.mean_reward, "#333")],
        "reward",
    )];
    if let Some(first) = curve.first() {
        for (i, (name, _)) in first.metrics.iter().enumerate() {
            let color = colors[i % colors.len()];
            panels.push((
                vec![series(curve, name, &|r| r.metric(name), color)],
                name.as_str(),
            ));
        }
    }
    let svg = stacked(title, "PPO iteration", &panels);
    write(&dir.join("curve.svg"), &svg)
}

fn format_eta(s: f64) -> String {
    if !s.is_finite() {
        return "?".into();
    }
    let s = s as u64;
    format!("{}m{:02}s", s / 60, s % 60)
}

/// Options shared by every training run.
pub struct RunArgs {
    pub seed: u64,
    pub iterations: u64,
    pub out: PathBuf,
    pub resume: bool,
    pub checkpoint_every: u64,
    pub ppo: Option<PathBuf>,
    pub init: Option<String>,
}

/// Arguments of `train low`.
pub struct LowArgs {
    pub robot: String,
    pub hinges: usize,
    pub skill: String,
    pub width_limit: f64,
    pub width_penalty: f64,
    pub at_bound: chemoswim::dynamics::AtBound,
    pub channel: Option<f64>,
    pub run: RunArgs,
}

/// Arguments of `train high`.
pub struct HighArgs {
    pub robot: String,
    pub hinges: usize,
    pub scenario: Option<String>,
    pub value: Option<f64>,
    pub disturbance: f64,
    pub vortex: f64,
    pub cell: Option<f64>,
    pub wall_stroke: WallStroke,
    pub primitives: Vec<String>,
    pub run: RunArgs,
}

fn ppo_override(run: &RunArgs, ppo: &mut PpoConfig) -> Result<(), Error> {
    if let Some(p) = &run.ppo {
        let text = std::fs::read_to_string(p)
            .map_err(|e| Error::Io(format!("--ppo: {}: {e}", p.display())))?;
        *ppo = serde_json::from_str(&text)
            .map_err(|e| Error::Parse(format!("--ppo {}: {e}", p.display())))?;
    }
    ppo.seed = run.seed;
    Ok(())
}

/// Creates or resumes the run, iterates with a progress bar, writes checkpoints, curves, the policy
/// and its provenance.
fn drive<E: TrainableEnv>(
    run: &RunArgs,
    fresh: E::Config,
    mut ppo: PpoConfig,
    title: &str,
    mut meta: serde_json::Value,
    command_line: &str,
    progress: &dyn Fn(&CurveRow) -> String,
) -> Result<(), Error> {
    if run.iterations == 0 {
        return Err(Error::invalid("--iterations must be at least 1"));
    }
    if run.checkpoint_every == 0 {
        return Err(Error::invalid("--checkpoint-every must be at least 1"));
    }
    std::fs::create_dir_all(&run.out)
        .map_err(|e| Error::Io(format!("{}: {e}", run.out.display())))?;
    let ckpt = run.out.join("checkpoint.json");
    if run.resume && run.init.is_some() {
        return Err(Error::invalid(
            "--init starts a fresh run; a resumed run continues from its checkpoint",
        ));
    }
    let mut trainer = if run.resume {
        let text = std::fs::read_to_string(&ckpt)
            .map_err(|e| Error::Io(format!("--resume: {}: {e}", ckpt.display())))?;
        let t = Trainer::<E>::from_checkpoint_json(&text)?;
        if t.config().env != fresh {
            return Err(Error::invalid(
                "--resume: the checkpoint was made for another robot or setting",
            ));
        }
        t
    } else {
        ppo_override(run, &mut ppo)?;
        let mut t = Trainer::<E>::new(chemoswim::train::TrainConfig { env: fresh, ppo })?;
        if let Some(init) = &run.init {
            chemoswim::policy::pretrained::load_or_file(init)
                .and_then(|p| t.warm_start(&p))
                .map_err(|e| e.context(&format!("--init {init}")))?;
        }
        t
    };
    let start_iter = trainer.iteration();
    let tty = std::io::stderr().is_terminal();
    // the commit of the code that runs: read now, not at the end (the tree may move meanwhile)
    let commit = git_commit();
    let t0 = Instant::now();
    while trainer.iteration() < run.iterations {
        let row = trainer.iterate().clone();
        let done = trainer.iteration() - start_iter;
        let left = run.iterations - trainer.iteration();
        let rate = done as f64 / t0.elapsed().as_secs_f64();
        let line = format!(
            "iter {:>5}/{} reward {:>9.4} {} | {:.2} it/s ETA {}",
            row.iteration,
            run.iterations,
            row.mean_reward,
            progress(&row),
            rate,
            format_eta(left as f64 / rate)
        );
        if tty {
            eprint!("\r{line}");
        } else if row.iteration % 10 == 0 || left == 0 {
            eprintln!("{line}");
        }
        if trainer.iteration() % run.checkpoint_every == 0 || left == 0 {
            write(&ckpt, &trainer.checkpoint_json()?)?;
            write_curve(&run.out, title, trainer.curve())?;
        }
    }
    if tty {
        eprintln!();
    }
    let tail: Vec<&CurveRow> = trainer.curve().iter().rev().take(20).collect();
    let n = tail.len().max(1) as f64;
    let mut finals = serde_json::Map::new();
    finals.insert(
        "mean_reward".into(),
        (tail.iter().map(|r| r.mean_reward).sum::<f64>() / n).into(),
    );
    if let Some(first) = tail.first() {
        for (name, _) in &first.metrics {
            finals.insert(
                name.clone(),
                (tail.iter().map(|r| r.metric(name)).sum::<f64>() / n).into(),
            );
        }
    }
    let m = meta.as_object_mut().expect("meta is an object");
    m.insert("seed".into(), trainer.config().ppo.seed.into());
    m.insert("iterations".into(), trainer.iteration().into());
    m.insert(
        "env_steps".into(),
        trainer.curve().last().map(|r| r.env_steps).into(),
    );
    m.insert("command".into(), command_line.into());
    m.insert("commit".into(), commit.into());
    m.insert(
        "wall_time_s_this_session".into(),
        t0.elapsed().as_secs_f64().into(),
    );
    m.insert(
        "final_training_means_last_20_iterations".into(),
        finals.into(),
    );
    // what the policy needs to run as trained (as policy_json adds it), in the provenance too
    m.extend(E::deploy_meta(&trainer.config().env));
    write(
        &run.out.join("policy.json"),
        &trainer.policy_json(meta.clone())?,
    )?;
    write(
        &run.out.join("provenance.json"),
        &serde_json::to_string_pretty(&meta)?,
    )?;
    println!("{}", serde_json::to_string(&meta)?);
    let _ = std::io::stdout().flush();
    Ok(())
}

/// Runs `train low`.
pub fn run_low(a: LowArgs, command_line: &str) -> Result<(), Error> {
    let robot = Topology::parse(&a.robot)?;
    let skill = Skill::parse(&a.skill)?;
    let mut env = LowEnvConfig::new(robot, a.hinges, skill);
    env.width_limit = a.width_limit;
    env.width_penalty = a.width_penalty;
    env.at_bound = a.at_bound;
    env.channel = a.channel;
    env.validate().map_err(|e| match a.channel {
        Some(_) if e.to_string().contains("channel") => e.context("--channel"),
        _ => e,
    })?;
    let ppo = low_config(env, a.run.seed).ppo;
    let title = format!("{} N={} {}: learning curve", a.robot, a.hinges, a.skill);
    let mut meta =
        serde_json::json!({"level": "low", "robot": a.robot, "hinges": a.hinges, "skill": a.skill});
    if env.width_penalty > 0.0 {
        meta["width_limit"] = env.width_limit.into();
        meta["width_penalty"] = env.width_penalty.into();
    }
    if let Some(d) = env.channel {
        meta["channel"] = d.into();
    }

    drive::<chemoswim::env::LowLevelEnv>(&a.run, env, ppo, &title, meta, command_line, &|r| {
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

/// Runs `train high`.
pub fn run_high(a: HighArgs, command_line: &str) -> Result<(), Error> {
    let robot = Topology::parse(&a.robot)?;
    let mut env = HighEnvConfig::new(robot, a.hinges);
    if !(a.disturbance.is_finite() && a.disturbance >= 0.0) {
        return Err(Error::invalid("--disturbance must be >= 0"));
    }
    let (mut disturbance, mut vortex) = (a.disturbance, a.vortex);
    match &a.scenario {
        None if a.value.is_some() => {
            return Err(Error::invalid("--value needs --scenario"));
        }
        None => {}
        Some(_) if disturbance != 0.0 || vortex != 0.0 => {
            return Err(Error::invalid(
                "give either --scenario (with --value) or --disturbance / --vortex, not both",
            ));
        }
        Some(name) => match Scenario::parse(name, a.value)? {
            Scenario::Static => {}
            Scenario::Disturbed { qd } => disturbance = qd,
            Scenario::Vortex { uv, .. } => vortex = uv,
            Scenario::Channel { gap } => {
                ChannelGeometry::for_robot(robot, gap)
                    .validate()
                    .map_err(|e| e.context(&format!("--scenario channel --value {gap}")))?;
                env.channel = Some(gap);
            }
            Scenario::Circle { .. } | Scenario::FigureEight { .. } => {
                return Err(Error::invalid(format!(
                    "--scenario {name}: moving sources are not a training scenario (reset-free \
                     training relocates a fixed source; the shipped pursuit policy is trained \
                     with --scenario static)"
                )));
            }
        },
    }
    env.disturbance = disturbance;
    env.wall_stroke = a.wall_stroke;
    if !a.primitives.is_empty() {
        // load them now: a bad name or file is refused before anything is trained
        chemoswim::policy::pretrained::library_from(robot, a.hinges, &a.primitives)?;
        env.primitives = a.primitives;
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
    let ppo = high_config(env.clone(), a.run.seed).ppo;
    let title = format!("{} N={} chemotaxis: learning curve", a.robot, a.hinges);
    let meta = serde_json::json!({"level": "high", "robot": a.robot, "hinges": a.hinges,
        "disturbance": disturbance, "vortex": vortex, "cell": cell, "channel_gap": env.channel,
        "wall_stroke": env.wall_stroke.name(), "primitives": env.primitives});
    drive::<chemoswim::env::high::HighLevelEnv>(
        &a.run,
        env,
        ppo,
        &title,
        meta,
        command_line,
        &|r| {
            format!(
                "distance {:>6.3} reached/step {:.4}",
                r.metric("distance_to_target"),
                r.metric("reached")
            )
        },
    )
}
