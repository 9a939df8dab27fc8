//! One training run of the CLI: create or resume (refusing options that contradict the
//! checkpoint), iterate with progress, append a `curve.csv` row per iteration, write checkpoints,
//! stop cleanly on SIGINT/SIGTERM, and write the policy and its provenance.

use super::failure::{Failure, Stage};
use super::progress::Progress;
use super::signals::{self, StopFlag};
use chemoswim::plot::{stacked, Series};
use chemoswim::rl::ppo::PpoConfig;
use chemoswim::train::{CurveRow, TrainConfig, TrainableEnv, Trainer};
use chemoswim::Error;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The seed of a fresh run without `--seed`.
const DEFAULT_SEED: u64 = 1;

/// Options shared by every training run.
#[derive(clap::Args)]
pub struct RunOpts {
    /// Seed (default: 1). A resumed run keeps its checkpoint's; a different one is refused.
    #[arg(long)]
    seed: Option<u64>,
    /// Total PPO iterations (a resumed run continues up to this count, which may not be below
    /// the checkpoint's).
    #[arg(long, default_value_t = 300, value_parser = clap::value_parser!(u64).range(1..))]
    iterations: u64,
    /// Output folder (checkpoint.json, policy.json, curve.csv, curve.svg, provenance.json).
    #[arg(long)]
    out: PathBuf,
    /// Continue from OUT/checkpoint.json, bit for bit (the checkpoint keeps its settings:
    /// --ppo, --init and a --seed that differs are refused).
    #[arg(long)]
    resume: bool,
    /// Write a checkpoint every K iterations (and at the end, and when stopped by a signal).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..))]
    checkpoint_every: u64,
    /// PPO settings as a JSON file (fields of PpoConfig; missing fields take defaults; fresh
    /// runs only).
    #[arg(long)]
    ppo: Option<PathBuf>,
    /// Start from this trained policy (a shipped name or a policy file) instead of fresh networks:
    /// fine-tuning, e.g. the general chemotaxis policy in the channel. Fresh runs only.
    #[arg(long)]
    init: Option<String>,
}

impl RunOpts {
    /// The seed of a fresh run.
    pub fn seed(&self) -> u64 {
        self.seed.unwrap_or(DEFAULT_SEED)
    }
}

/// Writes `text` to `path` whole (a temporary file renamed over it).
fn write(path: &Path, text: &str) -> Result<(), Error> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text).map_err(|e| Error::Io(format!("{}: {e}", tmp.display())))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::Io(format!("{}: {e}", path.display())))
}

/// `curve.csv`, one row appended (and flushed) per iteration.
struct CurveCsv {
    path: PathBuf,
    file: std::fs::File,
    header: bool,
}

impl CurveCsv {
    /// Starts the file with the rows of `curve` (a resumed run's checkpoint: rows an interrupted
    /// session appended after its last checkpoint are dropped, as that session's state is).
    fn create(dir: &Path, curve: &[CurveRow]) -> Result<Self, Error> {
        let path = dir.join("curve.csv");
        let mut text = String::new();
        if let Some(first) = curve.first() {
            text.push_str(&first.csv_header());
            text.push('\n');
        }
        for r in curve {
            text.push_str(&r.csv());
            text.push('\n');
        }
        write(&path, &text)?;
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .map_err(|e| Error::Io(format!("{}: {e}", path.display())))?;
        Ok(CurveCsv {
            path,
            file,
            header: !curve.is_empty(),
        })
    }

    /// Appends one row.
    fn append(&mut self, row: &CurveRow) -> Result<(), Error> {
        let mut text = String::new();
        if !self.header {
            text.push_str(&row.csv_header());
            text.push('\n');
            self.header = true;
        }
        text.push_str(&row.csv());
        text.push('\n');
        self.file
            .write_all(text.as_bytes())
            .and_then(|()| self.file.flush())
            .map_err(|e| Error::Io(format!("{}: {e}", self.path.display())))
    }
}

/// Writes the learning curve as SVG.
fn write_curve_svg(dir: &Path, title: &str, curve: &[CurveRow]) -> Result<(), Error> {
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

/// The fields of two configs that differ, as "field: A in the checkpoint, B here".
fn differences<C: serde::Serialize>(checkpoint: &C, here: &C) -> Vec<String> {
    let (a, b) = (serde_json::to_value(checkpoint), serde_json::to_value(here));
    match (a, b) {
        (Ok(serde_json::Value::Object(a)), Ok(serde_json::Value::Object(b))) => a
            .iter()
            .filter(|(k, v)| b.get(*k) != Some(*v))
            .map(|(k, v)| {
                let h = b.get(k).cloned().unwrap_or(serde_json::Value::Null);
                format!("{k}: {v} in the checkpoint, {h} here")
            })
            .collect(),
        _ => vec!["the settings".into()],
    }
}

/// The run in OUT/checkpoint.json, if the options agree with it.
fn resume<E: TrainableEnv>(run: &RunOpts, fresh: &E::Config) -> Result<Trainer<E>, Error> {
    if run.init.is_some() {
        return Err(Error::invalid(
            "--init starts a fresh run; a resumed run continues from its checkpoint",
        ));
    }
    if let Some(p) = &run.ppo {
        return Err(Error::invalid(format!(
            "--ppo {}: a resumed run keeps the PPO settings of its checkpoint (--ppo is for a fresh run)",
            p.display()
        )));
    }
    let ckpt = run.out.join("checkpoint.json");
    let text = std::fs::read_to_string(&ckpt)
        .map_err(|e| Error::Io(format!("--resume: {}: {e}", ckpt.display())))?;
    let t = Trainer::<E>::from_checkpoint_json(&text).map_err(|e| e.context("--resume"))?;
    if t.config().env != *fresh {
        return Err(Error::invalid(format!(
            "--resume: the checkpoint was made for another robot or setting ({})",
            differences(&t.config().env, fresh).join("; ")
        )));
    }
    let seed = t.config().ppo.seed;
    if let Some(s) = run.seed.filter(|s| *s != seed) {
        return Err(Error::invalid(format!(
            "--seed {s}: the checkpoint's run has seed {seed} (a resumed run keeps it; omit --seed)"
        )));
    }
    if run.iterations < t.iteration() {
        return Err(Error::invalid(format!(
            "--iterations {}: the checkpoint has done {} iterations already",
            run.iterations,
            t.iteration()
        )));
    }
    Ok(t)
}

/// A fresh run.
fn fresh<E: TrainableEnv>(
    run: &RunOpts,
    env: E::Config,
    mut ppo: PpoConfig,
) -> Result<Trainer<E>, Error> {
    if let Some(p) = &run.ppo {
        let text = std::fs::read_to_string(p)
            .map_err(|e| Error::Io(format!("--ppo {}: {e}", p.display())))?;
        ppo = serde_json::from_str(&text)
            .map_err(|e| Error::Parse(format!("--ppo {}: {e}", p.display())))?;
    }
    ppo.seed = run.seed();
    let mut t = Trainer::<E>::new(TrainConfig { env, ppo })?;
    if let Some(init) = &run.init {
        chemoswim::control::pretrained::load_or_file(init)
            .and_then(|p| t.warm_start(&p))
            .map_err(|e| e.context(&format!("--init {init}")))?;
    }
    Ok(t)
}

/// Creates or resumes the run, iterates with progress until `--iterations` or a signal, writes
/// checkpoints, the curve, the policy and its provenance.
pub fn drive<E: TrainableEnv>(
    run: &RunOpts,
    env: E::Config,
    ppo: PpoConfig,
    title: &str,
    mut meta: serde_json::Value,
    progress_text: &dyn Fn(&CurveRow) -> String,
) -> Result<(), Failure> {
    let mut trainer = if run.resume {
        resume::<E>(run, &env).usage()?
    } else {
        fresh::<E>(run, env, ppo).usage()?
    };
    let start_iter = trainer.iteration();
    if run.resume {
        eprintln!(
            "resuming at iteration {start_iter} of {} (kept from the checkpoint: seed {} and the PPO settings)",
            run.iterations,
            trainer.config().ppo.seed
        );
    }
    std::fs::create_dir_all(&run.out)
        .map_err(|e| Error::Io(format!("{}: {e}", run.out.display())))
        .runtime()?;
    let ckpt = run.out.join("checkpoint.json");
    let stop = StopFlag::install().runtime()?;
    let mut csv = CurveCsv::create(&run.out, trainer.curve()).runtime()?;
    let progress = Progress::stderr();
    let bar = progress.bar(run.iterations, start_iter, "train");
    let t0 = Instant::now();
    while trainer.iteration() < run.iterations && stop.signal().is_none() {
        let row = trainer.iterate().clone();
        csv.append(&row).runtime()?;
        let done = trainer.iteration() - start_iter;
        let left = run.iterations - trainer.iteration();
        let text = format!("reward {:>9.4} {}", row.mean_reward, progress_text(&row));
        let rate = done as f64 / t0.elapsed().as_secs_f64();
        let line = format!(
            "iter {:>5}/{} {text} | {rate:.2} it/s ETA {}",
            row.iteration,
            run.iterations,
            format_eta(left as f64 / rate)
        );
        // on a terminal, the bar; else (and for the last one) the whole line
        if progress.drawn() {
            bar.step(text);
        }
        if !progress.drawn() || left == 0 {
            progress.line(&line);
        }
        if trainer.iteration() % run.checkpoint_every == 0 && left > 0 {
            write(&ckpt, &trainer.checkpoint_json().runtime()?).runtime()?;
            write_curve_svg(&run.out, title, trainer.curve()).runtime()?;
        }
    }
    bar.finish();
    write(&ckpt, &trainer.checkpoint_json().runtime()?).runtime()?;
    write_curve_svg(&run.out, title, trainer.curve()).runtime()?;
    finish(run, &trainer, &mut meta, t0)?;
    match stop.signal() {
        Some(s) if trainer.iteration() < run.iterations => {
            progress.line(&format!(
                "stopped by {} after iteration {} of {}: wrote {} and the policy so far; continue with --resume",
                signals::name(s),
                trainer.iteration(),
                run.iterations,
                ckpt.display()
            ));
            Err(Failure::Interrupted(s))
        }
        _ => Ok(()),
    }
}

/// Writes policy.json and provenance.json and prints the provenance.
fn finish<E: TrainableEnv>(
    run: &RunOpts,
    trainer: &Trainer<E>,
    meta: &mut serde_json::Value,
    t0: Instant,
) -> Result<(), Failure> {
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
    m.insert("command".into(), super::values::command_line().into());
    // the commit the binary was built from (not the repository the user happens to be in)
    m.insert("commit".into(), env!("CHEMOSWIM_COMMIT").into());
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
        &trainer.policy_json(meta.clone()).runtime()?,
    )
    .runtime()?;
    write(
        &run.out.join("provenance.json"),
        &serde_json::to_string_pretty(&meta)?,
    )
    .runtime()?;
    println!("{}", serde_json::to_string(&meta)?);
    let _ = std::io::stdout().flush();
    Ok(())
}
