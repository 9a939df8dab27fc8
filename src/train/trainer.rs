//! A PPO training run over any [`TrainableEnv`], one iteration at a time, with checkpoints that resume
//! bit-for-bit (the PPO state and every environment's state are saved together) and a learning curve.
//!
//! The same type runs natively (rollouts on both cores through rayon) and in the browser worker.
//!
//! # Training checkpoint, version 2
//! ```text
//! {
//!   "format": "chemoswim-low-checkpoint" | "chemoswim-high-checkpoint", "version": 2,
//!   "config": {"env": {LowEnvConfig | HighEnvConfig}, "ppo": {PpoConfig}},
//!   "ppo": {the PPO checkpoint object of rl::weights, "format": "chemoswim-checkpoint";
//!           its "policy" a policy file whose meta holds the iteration and the deploy meta},
//!   "envs": [{the state of environment 0}, ..],     // config.ppo.num_envs of them
//!   "curve": [{"iteration": 1, "env_steps": .., "mean_reward": .., "entropy": ..,
//!              "metrics": [["name", value], ..]}, ..]
//! }
//! ```
//! Version 1, still read, held the same `ppo` object as a JSON string (its text).

use crate::error::{Error, Result};
use crate::rl::env::ContinuingEnv;
use crate::rl::ppo::{IterationStats, Ppo, PpoConfig};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// An environment a [`Trainer`] can build, save and restore.
pub trait TrainableEnv: ContinuingEnv + Sized {
    /// The environment's settings.
    type Config: Clone + PartialEq + std::fmt::Debug + Serialize + DeserializeOwned;
    /// Its saved state.
    type State: Serialize + DeserializeOwned;
    /// Checkpoint format tag.
    const KIND: &'static str;
    /// Builds environment number `index` of a run seeded with `seed`.
    fn build(config: &Self::Config, index: usize, seed: u64) -> Result<Self>;
    /// Saves the state.
    fn save(&self) -> Self::State;
    /// Restores a saved state.
    fn restore(&mut self, state: &Self::State) -> Result<()>;
    /// What a policy trained in this environment must carry to be deployed as trained (added to
    /// its `meta` by [`Trainer::policy_json`]; default: nothing).
    fn deploy_meta(_config: &Self::Config) -> serde_json::Map<String, serde_json::Value> {
        serde_json::Map::new()
    }
}

/// Everything that defines a training run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainConfig<C> {
    /// The environment.
    pub env: C,
    /// PPO settings (including the seed).
    pub ppo: PpoConfig,
}

/// One row of a learning curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurveRow {
    /// Iteration (1-based).
    pub iteration: u64,
    /// Environment steps so far.
    pub env_steps: u64,
    /// Mean reward per step.
    pub mean_reward: f64,
    /// Policy entropy.
    pub entropy: f64,
    /// Environment metrics (means over the rollout), in the environment's order.
    pub metrics: Vec<(String, f64)>,
}

impl CurveRow {
    fn from_stats(s: &IterationStats) -> Self {
        CurveRow {
            iteration: s.iteration,
            env_steps: s.env_steps,
            mean_reward: s.mean_reward,
            entropy: s.entropy,
            metrics: s.metrics.iter().map(|m| (m.name.clone(), m.mean)).collect(),
        }
    }

    /// Errors if a number of the row is not finite, naming it.
    pub fn ensure_finite(&self) -> Result<()> {
        let named = [("mean_reward", self.mean_reward), ("entropy", self.entropy)];
        for (name, v) in named
            .iter()
            .map(|(n, v)| (*n, *v))
            .chain(self.metrics.iter().map(|(n, v)| (n.as_str(), *v)))
        {
            if !v.is_finite() {
                return Err(Error::invalid(format!(
                    "iteration {}: {name} is {v} (the training diverged; a smaller learning_rate or reward scale may help)",
                    self.iteration
                )));
            }
        }
        Ok(())
    }

    /// The metric called `name` (0 if absent).
    pub fn metric(&self, name: &str) -> f64 {
        self.metrics
            .iter()
            .find(|(n, _)| n == name)
            .map(|m| m.1)
            .unwrap_or(0.0)
    }

    /// The row as one flat JSON object `{iteration, env_steps, mean_reward, entropy, <metric>:
    /// value, ...}` (the SDK's learning-curve rows), with `speed` naming the lower level's
    /// `forward_velocity` metric (the paper's Fig. 2D-F axes) unless a metric is called so.
    pub fn to_json(&self) -> serde_json::Value {
        let mut m = serde_json::Map::new();
        m.insert("iteration".into(), self.iteration.into());
        m.insert("env_steps".into(), self.env_steps.into());
        m.insert("mean_reward".into(), self.mean_reward.into());
        m.insert("entropy".into(), self.entropy.into());
        for (name, v) in &self.metrics {
            m.insert(name.clone(), (*v).into());
        }
        if let Some((_, v)) = self.metrics.iter().find(|(n, _)| n == "forward_velocity") {
            m.entry("speed").or_insert((*v).into());
        }
        serde_json::Value::Object(m)
    }

    /// CSV header for rows with these metrics.
    pub fn csv_header(&self) -> String {
        let mut h = String::from("iteration,env_steps,mean_reward,entropy");
        for (n, _) in &self.metrics {
            h.push(',');
            h.push_str(n);
        }
        h
    }

    /// One CSV line.
    pub fn csv(&self) -> String {
        let mut s = format!(
            "{},{},{},{}",
            self.iteration, self.env_steps, self.mean_reward, self.entropy
        );
        for (_, v) in &self.metrics {
            s.push_str(&format!(",{v}"));
        }
        s
    }
}

/// A training run in progress.
pub struct Trainer<E: TrainableEnv> {
    config: TrainConfig<E::Config>,
    ppo: Ppo,
    envs: Vec<E>,
    curve: Vec<CurveRow>,
}

/// The version of the training checkpoints written (see the module docs).
pub const CHECKPOINT_VERSION: u32 = 2;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields, bound = "")]
struct Checkpoint<E: TrainableEnv> {
    format: String,
    version: u32,
    config: TrainConfig<E::Config>,
    /// The PPO checkpoint: an object (version 2), its JSON text (version 1).
    ppo: serde_json::Value,
    envs: Vec<E::State>,
    curve: Vec<CurveRow>,
}

/// The `format` and `version` tags of a training checkpoint, read before the rest so that another
/// file or version is named as such.
#[derive(Deserialize)]
struct Tags {
    format: Option<serde_json::Value>,
    version: Option<serde_json::Value>,
}

/// Errors unless the tags are `kind`'s, at version 1 or [`CHECKPOINT_VERSION`]; the version.
fn check_tags(text: &str, kind: &str) -> Result<u32> {
    let tags: Tags =
        serde_json::from_str(text).map_err(|e| Error::Parse(format!("checkpoint: {e}")))?;
    let expected = format!("expected format \"{kind}\" version 1 or {CHECKPOINT_VERSION}");
    let format = match &tags.format {
        Some(serde_json::Value::String(f)) => f.as_str(),
        Some(other) => {
            return Err(Error::Parse(format!(
                "checkpoint: format is {other}, {expected}"
            )))
        }
        None => {
            return Err(Error::Parse(format!(
                "checkpoint: missing field `format` ({expected})"
            )))
        }
    };
    let version = match &tags.version {
        Some(v) => v.as_u64().and_then(|v| u32::try_from(v).ok()),
        None => {
            return Err(Error::Parse(format!(
                "checkpoint: missing field `version` ({expected})"
            )))
        }
    };
    match version {
        Some(v @ (1 | CHECKPOINT_VERSION)) if format == kind => Ok(v),
        _ => Err(Error::Parse(format!(
            "checkpoint: {expected}, got \"{format}\" version {}",
            tags.version.unwrap_or_default()
        ))),
    }
}

/// The PPO checkpoint object of a training checkpoint of `version` (1: its JSON text).
fn ppo_object(version: u32, ppo: serde_json::Value) -> Result<serde_json::Value> {
    match (version, ppo) {
        (1, serde_json::Value::String(text)) => serde_json::from_str(&text)
            .map_err(|e| Error::Parse(format!("checkpoint: ppo (version 1: JSON text): {e}"))),
        (1, other) => Err(Error::Parse(format!(
            "checkpoint: ppo must be a JSON string in version 1 (the PPO checkpoint's text), got {}",
            json_kind(&other)
        ))),
        (_, v @ serde_json::Value::Object(_)) => Ok(v),
        (_, other) => Err(Error::Parse(format!(
            "checkpoint: ppo must be a JSON object (the PPO checkpoint), got {}",
            json_kind(&other)
        ))),
    }
}

/// What kind of JSON value `v` is, for errors.
fn json_kind(v: &serde_json::Value) -> &'static str {
    match v {
        serde_json::Value::Null => "null",
        serde_json::Value::Bool(_) => "a boolean",
        serde_json::Value::Number(_) => "a number",
        serde_json::Value::String(_) => "a string",
        serde_json::Value::Array(_) => "an array",
        serde_json::Value::Object(_) => "an object",
    }
}

impl<E: TrainableEnv> Trainer<E> {
    /// Starts a run.
    pub fn new(config: TrainConfig<E::Config>) -> Result<Self> {
        config.ppo.validate()?;
        let envs = (0..config.ppo.num_envs)
            .map(|i| E::build(&config.env, i, config.ppo.seed))
            .collect::<Result<Vec<_>>>()?;
        let ppo = Ppo::for_env(config.ppo.clone(), &envs[0])?;
        Ok(Trainer {
            config,
            ppo,
            envs,
            curve: Vec::new(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &TrainConfig<E::Config> {
        &self.config
    }

    /// Runs one PPO iteration (rollout of every environment, then the update).
    pub fn iterate(&mut self) -> &CurveRow {
        let stats = self.ppo.iterate(&mut self.envs);
        self.curve.push(CurveRow::from_stats(&stats));
        self.curve.last().expect("just pushed")
    }

    /// [`Trainer::iterate`], then an error if a number of the new curve row is not finite (the
    /// training diverged: every later row would be meaningless).
    pub fn iterate_checked(&mut self) -> Result<&CurveRow> {
        self.iterate().ensure_finite()?;
        Ok(self.curve.last().expect("just pushed"))
    }

    /// The learning curve so far.
    pub fn curve(&self) -> &[CurveRow] {
        &self.curve
    }

    /// Iterations completed.
    pub fn iteration(&self) -> u64 {
        self.ppo.iteration()
    }

    /// The environments.
    pub fn envs(&self) -> &[E] {
        &self.envs
    }

    /// Starts a fresh run from the networks of a trained policy ([`Ppo::warm_start`]).
    pub fn warm_start(&mut self, policy: &crate::rl::policy::Policy) -> Result<()> {
        if self.ppo.iteration() > 0 {
            return Err(crate::error::Error::invalid(
                "a warm start applies to a fresh run only",
            ));
        }
        Ok(self.ppo.warm_start(policy)?)
    }

    /// The deployable policy as JSON, with `meta` (provenance) attached and what the environment
    /// needs to run it as trained ([`TrainableEnv::deploy_meta`]).
    pub fn policy_json(&self, mut meta: serde_json::Value) -> Result<String> {
        if let Some(m) = meta.as_object_mut() {
            m.extend(E::deploy_meta(&self.config.env));
        }
        Ok(self.ppo.policy_json(meta)?)
    }

    /// [`Trainer::policy_json`] with the provenance `{trained_with: "chemoswim <version>
    /// (<platform>)", iterations}` (the SDK's: platform `"WebAssembly, in the browser"`).
    pub fn policy_json_trained_on(&self, platform: &str) -> Result<String> {
        self.policy_json(serde_json::json!({
            "trained_with": format!("chemoswim {} ({platform})", env!("CARGO_PKG_VERSION")),
            "iterations": self.iteration(),
        }))
    }

    /// The deployable policy.
    pub fn policy(&self) -> crate::rl::policy::Policy {
        self.ppo.policy()
    }

    /// A checkpoint (PPO state, every environment, the curve) as JSON. The policy in its PPO state
    /// carries the deploy meta ([`TrainableEnv::deploy_meta`]) beside its iteration.
    pub fn checkpoint_json(&self) -> Result<String> {
        let c = Checkpoint::<E> {
            format: E::KIND.into(),
            version: CHECKPOINT_VERSION,
            config: self.config.clone(),
            // the policy inside runs as trained when lifted out, as `policy_json`'s does
            ppo: self
                .ppo
                .checkpoint_value(E::deploy_meta(&self.config.env))?,
            envs: self.envs.iter().map(E::save).collect(),
            curve: self.curve.clone(),
        };
        Ok(serde_json::to_string(&c)?)
    }

    /// Restores a run from [`Trainer::checkpoint_json`] (version 2, or version 1 with the PPO
    /// checkpoint as text; both resume bit for bit).
    pub fn from_checkpoint_json(text: &str) -> Result<Self> {
        let version = check_tags(text, E::KIND)?;
        let c: Checkpoint<E> =
            serde_json::from_str(text).map_err(|e| Error::Parse(format!("checkpoint: {e}")))?;
        // the learner first: its own config must be the run's, before anything is built from it
        c.config.ppo.validate()?;
        let ppo = Ppo::from_checkpoint_value(ppo_object(version, c.ppo)?, "checkpoint.ppo")?;
        if ppo.config() != &c.config.ppo {
            return Err(Error::invalid(format!(
                "checkpoint: config.ppo disagrees with the learner's own config in {} (was the file edited?)",
                differing_fields(&c.config.ppo, ppo.config())
            )));
        }
        if c.envs.len() != c.config.ppo.num_envs {
            return Err(Error::invalid(format!(
                "checkpoint: {} saved environments, but config.ppo.num_envs is {}",
                c.envs.len(),
                c.config.ppo.num_envs
            )));
        }
        if let Some(row) = c.curve.iter().find(|r| r.ensure_finite().is_err()) {
            return Err(row
                .ensure_finite()
                .unwrap_err()
                .context("checkpoint: curve"));
        }
        let mut t = Trainer::<E>::new(c.config)?;
        let env = &t.envs[0];
        if env.observation_size() != ppo.observation_size()
            || env.action_space() != ppo.action_space()
        {
            return Err(Error::invalid(format!(
                "checkpoint: the learner observes {} values with {:?}, the configured environment {} with {:?}",
                ppo.observation_size(),
                ppo.action_space(),
                env.observation_size(),
                env.action_space()
            )));
        }
        t.ppo = ppo;
        for (i, (e, s)) in t.envs.iter_mut().zip(&c.envs).enumerate() {
            e.restore(s)
                .map_err(|err| err.context(&format!("checkpoint: envs[{i}]")))?;
        }
        t.curve = c.curve;
        Ok(t)
    }
}

/// The top-level fields in which two serialisable values differ, comma-separated.
fn differing_fields<T: Serialize>(a: &T, b: &T) -> String {
    let (a, b) = (serde_json::to_value(a), serde_json::to_value(b));
    match (a, b) {
        (Ok(serde_json::Value::Object(a)), Ok(serde_json::Value::Object(b))) => {
            let names: Vec<&str> = a
                .iter()
                .filter(|(k, v)| b.get(k.as_str()) != Some(v))
                .map(|(k, _)| k.as_str())
                .collect();
            names.join(", ")
        }
        _ => "its value".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::low::{LowEnvConfig, Skill};
    use crate::robot::Topology;
    use crate::train::{low_config, LowTrainer};

    fn row(metrics: &[(&str, f64)]) -> CurveRow {
        CurveRow {
            iteration: 3,
            env_steps: 96,
            mean_reward: 0.5,
            entropy: 1.25,
            metrics: metrics.iter().map(|(n, v)| (n.to_string(), *v)).collect(),
        }
    }

    #[test]
    fn a_curve_row_is_one_flat_object_with_speed_for_the_forward_velocity() {
        let r = row(&[("forward_velocity", 0.02), ("rejected", 0.1)]);
        assert_eq!(
            r.to_json(),
            serde_json::json!({"iteration": 3, "env_steps": 96, "mean_reward": 0.5, "entropy": 1.25,
                "forward_velocity": 0.02, "rejected": 0.1, "speed": 0.02})
        );
        // no forward velocity (the higher level), no speed; a metric called speed is kept
        let high = row(&[("distance_to_target", 2.0)]).to_json();
        assert!(high.get("speed").is_none() && high["distance_to_target"] == 2.0);
        let own = row(&[("speed", 1.0), ("forward_velocity", 0.02)]).to_json();
        assert_eq!(own["speed"], 1.0);
    }

    #[test]
    fn a_policy_carries_its_platform_and_iterations() {
        let mut c = low_config(LowEnvConfig::new(Topology::Flagellar, 3, Skill::Propel), 1);
        (c.ppo.num_envs, c.ppo.steps_per_env, c.ppo.minibatch_size) = (1, 8, 8);
        c.ppo.hidden = vec![4];
        let mut t = LowTrainer::new(c).unwrap();
        t.iterate_checked().unwrap();
        let p: serde_json::Value =
            serde_json::from_str(&t.policy_json_trained_on("a test").unwrap()).unwrap();
        let meta = &p["meta"];
        assert_eq!(
            meta["trained_with"],
            format!("chemoswim {} (a test)", env!("CARGO_PKG_VERSION"))
        );
        assert_eq!(meta["iterations"], 1);
    }
}
