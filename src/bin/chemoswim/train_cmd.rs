//! `chemoswim train low`: run the lower-level trainer with progress, checkpoints, curves and provenance.

use chemoswim::env::low::{LowEnvConfig, Skill};
use chemoswim::plot::{stacked, Series};
use chemoswim::train::{CurveRow, LowTrainConfig, LowTrainer};
use chemoswim::{Error, Topology};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `train low`.
pub struct LowArgs {
    pub robot: String,
    pub hinges: usize,
    pub skill: String,
    pub seed: u64,
    pub iterations: u64,
    pub out: PathBuf,
    pub resume: bool,
    pub checkpoint_every: u64,
    pub ppo: Option<PathBuf>,
}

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
    let mut csv = String::from(CurveRow::CSV_HEADER);
    csv.push('\n');
    for r in curve {
        csv.push_str(&r.csv());
        csv.push('\n');
    }
    write(&dir.join("curve.csv"), &csv)?;
    let s = |f: fn(&CurveRow) -> f64, label: &'static str, color: &'static str| Series {
        label,
        points: curve.iter().map(|r| [r.iteration as f64, f(r)]).collect(),
        color,
    };
    let svg = stacked(
        title,
        "PPO iteration",
        &[
            (
                vec![s(|r| r.pressure_difference, "p_f - p_r", "#c0392b")],
                "pressure difference",
            ),
            (
                vec![s(|r| r.rotation_rate, "rotation rate", "#8e44ad")],
                "rotation rate",
            ),
            (
                vec![s(|r| r.speed, "forward speed", "#2471a3")],
                "speed (Omega L)",
            ),
        ],
    );
    write(&dir.join("curve.svg"), &svg)
}

fn format_eta(s: f64) -> String {
    if !s.is_finite() {
        return "?".into();
    }
    let s = s as u64;
    format!("{}m{:02}s", s / 60, s % 60)
}

/// Runs `train low`.
pub fn run_low(a: LowArgs, command_line: &str) -> Result<(), Error> {
    let robot = Topology::parse(&a.robot)?;
    let skill = Skill::parse(&a.skill)?;
    if a.iterations == 0 {
        return Err(Error::invalid("--iterations must be at least 1"));
    }
    if a.checkpoint_every == 0 {
        return Err(Error::invalid("--checkpoint-every must be at least 1"));
    }
    std::fs::create_dir_all(&a.out).map_err(|e| Error::Io(format!("{}: {e}", a.out.display())))?;
    let ckpt = a.out.join("checkpoint.json");
    let mut trainer = if a.resume {
        let text = std::fs::read_to_string(&ckpt)
            .map_err(|e| Error::Io(format!("--resume: {}: {e}", ckpt.display())))?;
        let t = LowTrainer::from_checkpoint_json(&text)?;
        let c = &t.config().env;
        if c.robot != robot || c.hinges != a.hinges || c.skill != skill {
            return Err(Error::invalid(
                "--resume: the checkpoint was made for another robot, hinges or skill",
            ));
        }
        t
    } else {
        let env = LowEnvConfig::new(robot, a.hinges, skill);
        let mut config = LowTrainConfig::new(env, a.seed);
        if let Some(p) = &a.ppo {
            let text = std::fs::read_to_string(p)
                .map_err(|e| Error::Io(format!("--ppo: {}: {e}", p.display())))?;
            config.ppo = serde_json::from_str(&text)
                .map_err(|e| Error::Parse(format!("--ppo {}: {e}", p.display())))?;
            config.ppo.seed = a.seed;
        }
        LowTrainer::new(config)?
    };
    let start_iter = trainer.iteration();
    let tty = std::io::stderr().is_terminal();
    let t0 = Instant::now();
    let title = format!("{} N={} {}: learning curve", a.robot, a.hinges, a.skill);
    while trainer.iteration() < a.iterations {
        let row = trainer.iterate();
        let done = trainer.iteration() - start_iter;
        let left = a.iterations - trainer.iteration();
        let rate = done as f64 / t0.elapsed().as_secs_f64();
        let line = format!(
            "iter {:>5}/{} reward {:>9.4} speed {:>8.5} rot {:>8.5} rejected {:>4.1}% | {:.2} it/s ETA {}",
            row.iteration,
            a.iterations,
            row.mean_reward,
            row.speed,
            row.rotation_rate,
            100.0 * row.rejected_fraction,
            rate,
            format_eta(left as f64 / rate)
        );
        if tty {
            eprint!("\r{line}");
        } else if row.iteration % 10 == 0 || left == 0 {
            eprintln!("{line}");
        }
        if trainer.iteration() % a.checkpoint_every == 0 || left == 0 {
            write(&ckpt, &trainer.checkpoint_json()?)?;
            write_curve(&a.out, &title, trainer.curve())?;
        }
    }
    if tty {
        eprintln!();
    }
    let wall = t0.elapsed().as_secs_f64();
    let last = trainer.curve().last().copied();
    let tail: Vec<&CurveRow> = trainer.curve().iter().rev().take(20).collect();
    let mean =
        |f: fn(&CurveRow) -> f64| tail.iter().map(|r| f(r)).sum::<f64>() / tail.len().max(1) as f64;
    let meta = serde_json::json!({
        "robot": a.robot, "hinges": a.hinges, "skill": a.skill, "seed": trainer.config().ppo.seed,
        "iterations": trainer.iteration(), "env_steps": last.map(|r| r.env_steps),
        "command": command_line, "commit": git_commit(),
        "wall_time_s_this_session": wall,
        "final_training_speed": mean(|r| r.speed), "final_training_rotation_rate": mean(|r| r.rotation_rate),
        "final_training_reward": mean(|r| r.mean_reward),
    });
    write(
        &a.out.join("policy.json"),
        &trainer.policy_json(meta.clone())?,
    )?;
    write(
        &a.out.join("provenance.json"),
        &serde_json::to_string_pretty(&meta)?,
    )?;
    println!("{}", serde_json::to_string(&meta)?);
    let _ = std::io::stdout().flush();
    Ok(())
}
