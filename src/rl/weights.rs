//! JSON policy files and training checkpoints.
//!
//! JSON because the files travel between a Rust process, a browser (Web Worker,
//! IndexedDB, downloads) and Python notebooks; one self-describing text format
//! serves all of them. Numbers are written with shortest round-trip formatting
//! and read with serde_json's `float_roundtrip` feature, so f64 values survive
//! exactly (needed for bit-for-bit resume). Loading never panics: the text is
//! parsed, the `format`/`version` tags are checked first (so that a wrong file
//! gets a clear message rather than "missing field"), then every shape and
//! number is validated, and the error names the field at fault.
//!
//! # Policy file, version 1
//! ```text
//! {
//!   "format": "chemoswim-policy",
//!   "version": 1,
//!   "observation_size": 9,
//!   "action_space": {"continuous": 3} | {"discrete": 4},
//!   "hidden": [64, 64],
//!   "activation": "tanh",                      // hidden layers; output layer is linear
//!   "obs_norm": null | {"mean": [..], "var": [..], "count": 1234.0,
//!                       "clip": 10.0, "epsilon": 1e-8},   // clip/epsilon optional
//!   "actor":  {"layers": [{"weights": [[..], ..], "bias": [..]}, ..]},
//!   "log_std": [..],                           // n entries (continuous), [] (discrete)
//!   "critic": null | {"layers": [..]},         // output size 1
//!   "meta": {..}                               // free-form provenance, optional
//! }
//! ```
//! `weights` of a layer is `[out][in]` (one row per output unit, PyTorch's
//! `nn.Linear.weight` layout); `bias` has `out` entries. Layer `l` maps
//! `sizes[l] -> sizes[l+1]` with `sizes = [observation_size, hidden.., outputs]`,
//! where outputs = n action means (continuous) or k logits (discrete). The actor
//! computes `y = W_L tanh(… tanh(W_1 x̂ + b_1) …) + b_L` on the normalised
//! observation `x̂ = clip((x − mean)/sqrt(var + epsilon), ±clip)` (identity if
//! `obs_norm` is null or `count` is 0).
//!
//! # Checkpoint file, version 1
//! ```text
//! {
//!   "format": "chemoswim-checkpoint", "version": 1,
//!   "config": {PpoConfig}, "iteration": 12,
//!   "policy": {policy file as above, critic required},
//!   "adam_actor": {Adam}, "adam_critic": {Adam}, "adam_log_std": {Adam},
//!   "rng": {"xoshiro256ss": ["<16 hex>", ×4]}, "env_rngs": [{..}, ..],
//!   "reward_centering": {"mean": 0.0, "initialised": false}
//! }
//! ```
//! A checkpoint holds the complete learner state; environments are owned by
//! the caller, who must save their state separately for an exact resume. A
//! training checkpoint (`train::trainer`, version 2) nests this object, as it
//! is, as its `ppo` field ([`Ppo::checkpoint_value`]).

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::rl::adam::Adam;
use crate::rl::env::ActionSpace;
use crate::rl::error::RlError;
use crate::rl::gae::RewardCentering;
use crate::rl::mlp::Mlp;
use crate::rl::normalize::RunningNorm;
use crate::rl::policy::Policy;
use crate::rl::ppo::{Ppo, PpoConfig};
use crate::rng::Rng;

/// `format` tag of policy files.
pub const POLICY_FORMAT: &str = "chemoswim-policy";
/// `format` tag of checkpoint files.
pub const CHECKPOINT_FORMAT: &str = "chemoswim-checkpoint";
/// Current version of both formats.
pub const FORMAT_VERSION: u64 = 1;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct LayerFile {
    weights: Vec<Vec<f64>>,
    bias: Vec<f64>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct NetFile {
    layers: Vec<LayerFile>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PolicyFile {
    format: String,
    version: u64,
    observation_size: usize,
    action_space: ActionSpace,
    hidden: Vec<usize>,
    activation: String,
    obs_norm: Option<RunningNorm>,
    actor: NetFile,
    log_std: Vec<f64>,
    critic: Option<NetFile>,
    #[serde(default = "empty_object")]
    meta: Value,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CheckpointFile {
    format: String,
    version: u64,
    config: PpoConfig,
    iteration: u64,
    policy: Value,
    adam_actor: Adam,
    adam_critic: Adam,
    adam_log_std: Adam,
    rng: Rng,
    env_rngs: Vec<Rng>,
    reward_centering: RewardCentering,
}

fn empty_object() -> Value {
    Value::Object(Default::default())
}

fn invalid<T>(what: &str, msg: String) -> Result<T, RlError> {
    Err(RlError::Invalid(format!("{what}: {msg}")))
}

fn net_to_file(m: &Mlp) -> NetFile {
    NetFile {
        layers: (0..m.num_layers())
            .map(|l| {
                let n_in = m.sizes()[l];
                LayerFile {
                    weights: m.weights(l).chunks(n_in).map(|r| r.to_vec()).collect(),
                    bias: m.bias(l).to_vec(),
                }
            })
            .collect(),
    }
}

fn check_finite(what: &str, name: &str, v: &[f64]) -> Result<(), RlError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => invalid(what, format!("{name}[{i}] is not a finite number")),
        None => Ok(()),
    }
}

fn net_from_file(what: &str, name: &str, f: &NetFile, sizes: &[usize]) -> Result<Mlp, RlError> {
    if f.layers.len() != sizes.len() - 1 {
        return invalid(
            what,
            format!(
                "{name} has {} layers, expected {} (hidden {:?} + output)",
                f.layers.len(),
                sizes.len() - 1,
                &sizes[1..sizes.len() - 1]
            ),
        );
    }
    // every shape is checked before the network is allocated (the sizes come from the file)
    for (l, layer) in f.layers.iter().enumerate() {
        let (n_in, n_out) = (sizes[l], sizes[l + 1]);
        let rows_ok = layer.weights.len() == n_out && layer.weights.iter().all(|r| r.len() == n_in);
        if !rows_ok || layer.bias.len() != n_out {
            return net_shape_error(what, name, l, layer, n_in, n_out);
        }
    }
    let mut m = Mlp::zeros(sizes);
    for (l, layer) in f.layers.iter().enumerate() {
        let n_in = sizes[l];
        for (o, row) in layer.weights.iter().enumerate() {
            check_finite(what, &format!("{name}.layers[{l}].weights[{o}]"), row)?;
            m.weights_mut(l)[o * n_in..(o + 1) * n_in].copy_from_slice(row);
        }
        check_finite(what, &format!("{name}.layers[{l}].bias"), &layer.bias)?;
        m.bias_mut(l).copy_from_slice(&layer.bias);
    }
    Ok(m)
}

/// The error naming the first wrong shape of layer `l`.
fn net_shape_error<T>(
    what: &str,
    name: &str,
    l: usize,
    layer: &LayerFile,
    n_in: usize,
    n_out: usize,
) -> Result<T, RlError> {
    if layer.weights.len() != n_out {
        return invalid(
            what,
            format!(
                "{name}.layers[{l}].weights has {} rows, expected {n_out}",
                layer.weights.len()
            ),
        );
    }
    if let Some((o, row)) = layer
        .weights
        .iter()
        .enumerate()
        .find(|(_, r)| r.len() != n_in)
    {
        return invalid(
            what,
            format!(
                "{name}.layers[{l}].weights[{o}] has length {}, expected {n_in}",
                row.len()
            ),
        );
    }
    invalid(
        what,
        format!(
            "{name}.layers[{l}].bias has length {}, expected {n_out}",
            layer.bias.len()
        ),
    )
}

fn parse_tagged(text: &str, format: &str, what: &str) -> Result<Value, RlError> {
    let v: Value = serde_json::from_str(text).map_err(|e| RlError::Json(format!("{what}: {e}")))?;
    check_tagged(v, format, what)
}

/// `v` if it is an object with these `format` and `version` tags, else an error naming the tag.
fn check_tagged(v: Value, format: &str, what: &str) -> Result<Value, RlError> {
    let obj = match v.as_object() {
        Some(o) => o,
        None => return invalid(what, "top level must be a JSON object".into()),
    };
    match obj.get("format").and_then(Value::as_str) {
        Some(f) if f == format => {}
        Some(f) => return invalid(what, format!("format is {f:?}, expected {format:?}")),
        None => {
            return invalid(
                what,
                format!("missing string field \"format\" (expected {format:?})"),
            )
        }
    }
    match obj.get("version").and_then(Value::as_u64) {
        Some(FORMAT_VERSION) => {}
        Some(n) => {
            return invalid(
                what,
                format!("unsupported version {n} (this build reads version {FORMAT_VERSION})"),
            )
        }
        None => return invalid(what, "missing integer field \"version\"".into()),
    }
    Ok(v)
}

fn policy_to_file(p: &Policy) -> PolicyFile {
    let sizes = p.actor().sizes();
    PolicyFile {
        format: POLICY_FORMAT.into(),
        version: FORMAT_VERSION,
        observation_size: p.observation_size(),
        action_space: p.action_space(),
        hidden: sizes[1..sizes.len() - 1].to_vec(),
        activation: "tanh".into(),
        obs_norm: p.obs_norm().cloned(),
        actor: net_to_file(p.actor()),
        log_std: p.log_std().to_vec(),
        critic: p.critic().map(net_to_file),
        meta: p.meta().clone(),
    }
}

fn policy_from_value(v: Value, what: &str) -> Result<(Policy, Vec<usize>), RlError> {
    let f: PolicyFile =
        serde_json::from_value(v).map_err(|e| RlError::Json(format!("{what}: {e}")))?;
    if f.observation_size == 0 {
        return invalid(what, "observation_size must be at least 1".into());
    }
    if f.action_space.actor_outputs() == 0 {
        return invalid(what, "action_space must have at least one action".into());
    }
    if let Some(i) = f.hidden.iter().position(|&h| h == 0) {
        return invalid(what, format!("hidden[{i}] is 0"));
    }
    if f.activation != "tanh" {
        return invalid(
            what,
            format!(
                "activation {:?} is not supported (only \"tanh\")",
                f.activation
            ),
        );
    }
    if !f.meta.is_object() {
        return invalid(what, "meta must be a JSON object".into());
    }
    // `meta` is free-form provenance, but `hinges`, when given, must agree with the layers
    if let Some(h) = f.meta.get("hinges") {
        let n = match h.as_u64() {
            Some(n) if n >= 1 => n as usize,
            _ => {
                return invalid(
                    what,
                    format!("meta.hinges is {h}, expected a positive integer"),
                )
            }
        };
        let fits = match f.action_space {
            ActionSpace::Continuous(k) => k == n,
            ActionSpace::Discrete(_) => n < f.observation_size,
        };
        if !fits {
            return invalid(
                what,
                format!(
                    "meta.hinges is {n}, but the layers are for observation size {} and {:?}",
                    f.observation_size, f.action_space
                ),
            );
        }
    }
    let mut actor_sizes = vec![f.observation_size];
    actor_sizes.extend_from_slice(&f.hidden);
    let mut critic_sizes = actor_sizes.clone();
    actor_sizes.push(f.action_space.actor_outputs());
    critic_sizes.push(1);
    let actor = net_from_file(what, "actor", &f.actor, &actor_sizes)?;
    let critic = match &f.critic {
        Some(c) => Some(net_from_file(what, "critic", c, &critic_sizes)?),
        None => None,
    };
    let want = match f.action_space {
        ActionSpace::Continuous(n) => n,
        ActionSpace::Discrete(_) => 0,
    };
    if f.log_std.len() != want {
        return invalid(
            what,
            format!(
                "log_std has length {}, expected {want} for {:?}",
                f.log_std.len(),
                f.action_space
            ),
        );
    }
    check_finite(what, "log_std", &f.log_std)?;
    if let Some(n) = &f.obs_norm {
        for (name, v) in [("obs_norm.mean", &n.mean), ("obs_norm.var", &n.var)] {
            if v.len() != f.observation_size {
                return invalid(
                    what,
                    format!(
                        "{name} has length {}, expected observation_size {}",
                        v.len(),
                        f.observation_size
                    ),
                );
            }
            check_finite(what, name, v)?;
        }
        if let Some(i) = n.var.iter().position(|&x| x < 0.0) {
            return invalid(what, format!("obs_norm.var[{i}] is negative"));
        }
        if n.count > 0.0 {
            // x / sqrt(var + epsilon) must be finite: a feature of zero variance needs epsilon > 0
            if let Some(i) = n.var.iter().position(|&x| x + n.epsilon <= 0.0) {
                return invalid(
                    what,
                    format!(
                        "obs_norm.var[{i}] + obs_norm.epsilon is 0 (zero variance with epsilon {}): \
                         the normalised observation would not be finite",
                        n.epsilon
                    ),
                );
            }
        }
        if !(n.count.is_finite() && n.count >= 0.0) {
            return invalid(
                what,
                format!("obs_norm.count must be finite and >= 0, got {}", n.count),
            );
        }
        if !(n.clip.is_finite() && n.clip > 0.0) {
            return invalid(
                what,
                format!("obs_norm.clip must be finite and > 0, got {}", n.clip),
            );
        }
        if !(n.epsilon.is_finite() && n.epsilon >= 0.0) {
            return invalid(
                what,
                format!(
                    "obs_norm.epsilon must be finite and >= 0, got {}",
                    n.epsilon
                ),
            );
        }
    }
    let hidden = f.hidden.clone();
    let p = Policy::new(
        f.observation_size,
        f.action_space,
        actor,
        f.log_std,
        critic,
        f.obs_norm,
        f.meta,
    )
    .map_err(|e| RlError::Invalid(format!("{what}: {e}")))?;
    Ok((p, hidden))
}

impl Policy {
    /// Serialises to the version-1 policy JSON (see module docs).
    pub fn to_json(&self) -> Result<String, RlError> {
        serde_json::to_string(&policy_to_file(self)).map_err(|e| RlError::Json(e.to_string()))
    }

    /// Parses and validates a policy JSON file. Never panics.
    pub fn from_json(text: &str) -> Result<Policy, RlError> {
        let what = "policy file";
        let v = parse_tagged(text, POLICY_FORMAT, what)?;
        Ok(policy_from_value(v, what)?.0)
    }
}

impl Ppo {
    /// Current policy as a policy JSON file with the given `meta` object.
    pub fn policy_json(&self, meta: Value) -> Result<String, RlError> {
        let mut p = self.policy();
        p.set_meta(meta)?;
        p.to_json()
    }

    /// Complete learner state as checkpoint JSON (see module docs).
    pub fn checkpoint_json(&self) -> Result<String, RlError> {
        serde_json::to_string(&self.checkpoint_value(serde_json::Map::new())?)
            .map_err(|e| RlError::Json(e.to_string()))
    }

    /// Complete learner state as the JSON object of [`Ppo::checkpoint_json`] (a training
    /// checkpoint nests it as its `ppo` object); its policy's `meta` is `meta` with the iteration.
    pub fn checkpoint_value(
        &self,
        mut meta: serde_json::Map<String, Value>,
    ) -> Result<Value, RlError> {
        let mut policy = self.policy();
        meta.insert("iteration".into(), self.iteration.into());
        policy.set_meta(Value::Object(meta))?;
        let policy = serde_json::to_value(policy_to_file(&policy))
            .map_err(|e| RlError::Json(e.to_string()))?;
        let file = CheckpointFile {
            format: CHECKPOINT_FORMAT.into(),
            version: FORMAT_VERSION,
            config: self.config.clone(),
            iteration: self.iteration,
            policy,
            adam_actor: self.adam_actor.clone(),
            adam_critic: self.adam_critic.clone(),
            adam_log_std: self.adam_log_std.clone(),
            rng: self.rng.clone(),
            env_rngs: self.slots.iter().map(|s| s.rng.clone()).collect(),
            reward_centering: self.centering.clone(),
        };
        serde_json::to_value(&file).map_err(|e| RlError::Json(e.to_string()))
    }

    /// Restores a learner from checkpoint JSON; training continues bit-for-bit.
    pub fn from_checkpoint_json(text: &str) -> Result<Ppo, RlError> {
        Self::from_checkpoint_value(
            parse_tagged(text, CHECKPOINT_FORMAT, "checkpoint")?,
            "checkpoint",
        )
    }

    /// Restores a learner from the JSON object of [`Ppo::checkpoint_value`]; `what` names it in
    /// errors (`"checkpoint.ppo"` inside a training checkpoint).
    pub fn from_checkpoint_value(v: Value, what: &str) -> Result<Ppo, RlError> {
        let v = check_tagged(v, CHECKPOINT_FORMAT, what)?;
        let f: CheckpointFile =
            serde_json::from_value(v).map_err(|e| RlError::Json(format!("{what}: {e}")))?;
        f.config.validate()?;
        let ptag = format!("{what}.policy");
        let ptag = ptag.as_str();
        let pv = check_tagged(f.policy, POLICY_FORMAT, ptag)?;
        let (policy, hidden) = policy_from_value(pv, ptag)?;
        if hidden != f.config.hidden {
            return invalid(
                what,
                format!(
                    "policy hidden {hidden:?} != config.hidden {:?}",
                    f.config.hidden
                ),
            );
        }
        let critic = match policy.critic() {
            Some(c) => c.clone(),
            None => return invalid(what, "policy.critic is required in a checkpoint".into()),
        };
        if policy.obs_norm().is_some() != f.config.obs_norm {
            return invalid(
                what,
                "policy.obs_norm presence disagrees with config.obs_norm".into(),
            );
        }
        if f.env_rngs.len() != f.config.num_envs {
            return invalid(
                what,
                format!(
                    "env_rngs has {} entries, config.num_envs is {}",
                    f.env_rngs.len(),
                    f.config.num_envs
                ),
            );
        }
        f.config
            .check_size(policy.observation_size(), policy.action_space())?;
        let actor = policy.actor().clone();
        for (name, a, n) in [
            ("adam_actor", &f.adam_actor, actor.num_params()),
            ("adam_critic", &f.adam_critic, critic.num_params()),
            ("adam_log_std", &f.adam_log_std, policy.log_std().len()),
        ] {
            if a.m.len() != n || a.v.len() != n {
                return invalid(
                    what,
                    format!(
                        "{name}.m/v have lengths {}/{}, expected {n}",
                        a.m.len(),
                        a.v.len()
                    ),
                );
            }
            let scalars = [a.lr, a.beta1, a.beta2, a.eps, a.beta1_pow, a.beta2_pow];
            check_finite(what, &format!("{name} scalars"), &scalars)?;
            check_finite(what, &format!("{name}.m"), &a.m)?;
            check_finite(what, &format!("{name}.v"), &a.v)?;
        }
        if !f.reward_centering.mean.is_finite() {
            return invalid(what, "reward_centering.mean is not finite".into());
        }
        Ok(Ppo::assemble(
            f.config,
            policy.observation_size(),
            policy.action_space(),
            actor,
            critic,
            policy.log_std().to_vec(),
            Some((f.adam_actor, f.adam_critic, f.adam_log_std)),
            policy.obs_norm().cloned(),
            f.reward_centering,
            f.rng,
            f.env_rngs,
            f.iteration,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::toy::{PointTarget, SignBandit};

    type Mutation = Box<dyn Fn(&mut Value)>;

    fn cfg() -> PpoConfig {
        PpoConfig {
            num_envs: 3,
            steps_per_env: 32,
            hidden: vec![8, 8],
            minibatch_size: 32,
            update_epochs: 2,
            reward_centering: true,
            ..PpoConfig::default()
        }
    }

    fn trained_policy_json() -> (Ppo, String) {
        let mut envs: Vec<PointTarget> = (0..3).map(PointTarget::new).collect();
        let mut ppo = Ppo::for_env(cfg(), &envs[0]).unwrap();
        ppo.iterate(&mut envs);
        let json = ppo.policy_json(serde_json::json!({"run": "test"})).unwrap();
        (ppo, json)
    }

    #[test]
    fn policy_roundtrip_is_exact_and_acts_identically() {
        let (ppo, json) = trained_policy_json();
        let mut a = ppo.policy();
        let mut b = Policy::from_json(&json).unwrap();
        assert_eq!(a.actor(), b.actor());
        assert_eq!(a.critic(), b.critic());
        assert_eq!(a.obs_norm(), b.obs_norm());
        assert_eq!(b.meta()["run"], "test");
        let (mut oa, mut ob) = ([0.0; 2], [0.0; 2]);
        a.act_deterministic(&[0.3, -0.2, 0.1, 0.0], &mut oa);
        b.act_deterministic(&[0.3, -0.2, 0.1, 0.0], &mut ob);
        assert_eq!(oa, ob);
        let v: Value = serde_json::from_str(&json).unwrap();
        assert_eq!(v["format"], "chemoswim-policy");
        assert_eq!(v["action_space"]["continuous"], 2);
        assert_eq!(
            v["actor"]["layers"][0]["weights"].as_array().unwrap().len(),
            8
        );
        assert_eq!(
            v["actor"]["layers"][0]["weights"][0]
                .as_array()
                .unwrap()
                .len(),
            4
        );
        // Discrete, without critic or obs_norm, round-trips too.
        let d = Ppo::new(
            PpoConfig {
                obs_norm: false,
                ..cfg()
            },
            2,
            ActionSpace::Discrete(3),
        )
        .unwrap();
        let mut v: Value = serde_json::from_str(&d.policy_json(empty_object()).unwrap()).unwrap();
        v["critic"] = Value::Null;
        let p = Policy::from_json(&v.to_string()).unwrap();
        assert_eq!(p.action_space(), ActionSpace::Discrete(3));
        assert!(p.critic().is_none() && p.obs_norm().is_none());
    }

    #[test]
    fn bad_policy_files_give_named_errors() {
        let (_, json) = trained_policy_json();
        let good: Value = serde_json::from_str(&json).unwrap();
        let cases: Vec<(Mutation, &str)> = vec![
            (
                Box::new(|v| v["format"] = "something-else".into()),
                "format",
            ),
            (
                Box::new(|v| v["version"] = 2.into()),
                "unsupported version 2",
            ),
            (
                Box::new(|v| {
                    v.as_object_mut()
                        .unwrap()
                        .remove("version")
                        .map(|_| ())
                        .unwrap()
                }),
                "version",
            ),
            (Box::new(|v| v["activation"] = "relu".into()), "activation"),
            (
                Box::new(|v| v["hidden"] = serde_json::json!([8])),
                "actor has 3 layers, expected 2",
            ),
            (
                Box::new(|v| v["observation_size"] = 5.into()),
                "actor.layers[0].weights[0] has length 4, expected 5",
            ),
            (
                Box::new(|v| v["actor"]["layers"][1]["bias"] = serde_json::json!([0.0])),
                "actor.layers[1].bias has length 1",
            ),
            (
                Box::new(|v| v["actor"]["layers"][2]["weights"][1][3] = "x".into()),
                "invalid type",
            ),
            (
                Box::new(|v| v["log_std"] = serde_json::json!([0.0])),
                "log_std has length 1, expected 2",
            ),
            (
                Box::new(|v| v["critic"]["layers"][2]["bias"] = serde_json::json!([0.0, 1.0])),
                "critic.layers[2].bias",
            ),
            (
                Box::new(|v| v["obs_norm"]["var"][2] = (-1.0).into()),
                "obs_norm.var[2] is negative",
            ),
            (
                Box::new(|v| v["obs_norm"]["mean"] = serde_json::json!([0.0])),
                "obs_norm.mean has length 1",
            ),
            (
                Box::new(|v| v["action_space"] = serde_json::json!({"continuous": 0})),
                "at least one action",
            ),
            (
                Box::new(|v| v["action_space"] = serde_json::json!({"weird": 2})),
                "unknown variant",
            ),
            (
                Box::new(|v| v["meta"] = serde_json::json!([1])),
                "meta must be a JSON object",
            ),
        ];
        for (mutate, needle) in cases {
            let mut v = good.clone();
            mutate(&mut v);
            let err = Policy::from_json(&v.to_string()).unwrap_err().to_string();
            assert!(err.contains(needle), "expected {needle:?} in {err:?}");
        }
        for (text, needle) in [
            ("", "malformed JSON"),
            ("[1,2]", "top level must be a JSON object"),
            (
                "{\"format\":\"chemoswim-policy\",\"version\":1}",
                "missing field",
            ),
            (
                "{\"format\":\"chemoswim-policy\",\"version\":1,\"x\":1e999}",
                "malformed JSON",
            ),
            (&json[..json.len() / 2], "malformed JSON"),
        ] {
            let err = Policy::from_json(text).unwrap_err().to_string();
            assert!(err.contains(needle), "expected {needle:?} in {err:?}");
        }
    }

    #[test]
    fn checkpoint_resume_is_bit_for_bit() {
        for discrete in [false, true] {
            let c = PpoConfig {
                obs_norm: !discrete,
                ..cfg()
            };
            if discrete {
                let mut e1: Vec<SignBandit> = (0..3).map(SignBandit::new).collect();
                let mut straight = Ppo::for_env(c, &e1[0]).unwrap();
                let mut e2 = e1.clone();
                let mut half = straight.clone();
                for _ in 0..4 {
                    straight.iterate(&mut e1);
                }
                half.iterate(&mut e2);
                half.iterate(&mut e2);
                let text = half.checkpoint_json().unwrap();
                drop(half);
                let mut resumed = Ppo::from_checkpoint_json(&text).unwrap();
                resumed.iterate(&mut e2);
                let s = resumed.iterate(&mut e2);
                assert_eq!(s.iteration, 4);
                assert_eq!(straight.actor().params(), resumed.actor().params());
                assert_eq!(straight.critic().params(), resumed.critic().params());
            } else {
                let mut e1: Vec<PointTarget> = (0..3).map(|i| PointTarget::new(i + 7)).collect();
                let mut straight = Ppo::for_env(c, &e1[0]).unwrap();
                let mut e2 = e1.clone();
                let mut half =
                    Ppo::from_checkpoint_json(&straight.checkpoint_json().unwrap()).unwrap();
                let mut s_straight = Vec::new();
                for _ in 0..4 {
                    s_straight.push(straight.iterate(&mut e1));
                }
                half.iterate(&mut e2);
                half.iterate(&mut e2);
                let text = half.checkpoint_json().unwrap();
                let env_text = serde_json::to_string(&e2).unwrap();
                drop((half, e2));
                let mut resumed = Ppo::from_checkpoint_json(&text).unwrap();
                let mut e3: Vec<PointTarget> = serde_json::from_str(&env_text).unwrap();
                resumed.iterate(&mut e3);
                let last = resumed.iterate(&mut e3);
                assert_eq!(last, s_straight[3]);
                assert_eq!(straight.actor().params(), resumed.actor().params());
                assert_eq!(straight.critic().params(), resumed.critic().params());
                assert_eq!(straight.log_std(), resumed.log_std());
                assert_eq!(straight.obs_norm(), resumed.obs_norm());
                assert_eq!(
                    straight.checkpoint_json().unwrap(),
                    resumed.checkpoint_json().unwrap()
                );
            }
        }
    }

    #[test]
    fn bad_checkpoints_give_named_errors() {
        let (ppo, policy_json) = trained_policy_json();
        let good: Value = serde_json::from_str(&ppo.checkpoint_json().unwrap()).unwrap();
        let err = Ppo::from_checkpoint_json(&policy_json)
            .unwrap_err()
            .to_string();
        assert!(err.contains("expected \"chemoswim-checkpoint\""), "{err}");
        let cases: Vec<(Mutation, &str)> = vec![
            (
                Box::new(|v| v["env_rngs"].as_array_mut().unwrap().truncate(1)),
                "env_rngs has 1 entries",
            ),
            (
                Box::new(|v| v["adam_actor"]["m"].as_array_mut().unwrap().truncate(1)),
                "adam_actor.m/v",
            ),
            (Box::new(|v| v["config"]["gamma"] = 2.0.into()), "gamma"),
            (
                Box::new(|v| v["config"]["hidden"] = serde_json::json!([8, 9])),
                "config.hidden",
            ),
            (
                Box::new(|v| v["policy"]["critic"] = Value::Null),
                "critic is required",
            ),
            (
                Box::new(|v| v["policy"]["version"] = 7.into()),
                "checkpoint.policy: unsupported version 7",
            ),
            (
                Box::new(|v| v["rng"]["xoshiro256ss"][0] = "nothex".into()),
                "bad RNG state word",
            ),
        ];
        for (mutate, needle) in cases {
            let mut v = good.clone();
            mutate(&mut v);
            let err = Ppo::from_checkpoint_json(&v.to_string())
                .unwrap_err()
                .to_string();
            assert!(err.contains(needle), "expected {needle:?} in {err:?}");
        }
    }
}
