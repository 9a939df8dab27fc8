//! The short-form training config of the SDK and the demo, resolved to a full trainer config.
//!
//! The short form is `{robot, hinges, skill, seed, budget, ppo, <environment keys>}` (lower level)
//! or `{robot, hinges, disturbance, flow, seed, budget, ppo, <environment keys>}` (higher level):
//! the environment keys take their defaults from the robot ([`Budget::low_env`],
//! [`HighEnvConfig::new`]), `budget` picks the trainer defaults ([`Budget`]: `"browser"` by
//! default, or `"cli"`), and `ppo` is deep-merged into them ([`crate::json::merge`]). A config
//! with an `env` key is a full `{env, ppo}` config and is taken as it is. A run without a seed (in
//! either form) gets the one a `draw` function gives (the SDK's: the browser's entropy).

use super::browser::Budget;
use super::high::HighTrainConfig;
use super::low::LowTrainConfig;
use super::trainer::TrainConfig;
use crate::env::high::HighEnvConfig;
use crate::env::low::Skill;
use crate::error::{Error, Result};
use crate::robot::Topology;
use serde_json::Value;

/// The keys of a short-form config that are not the environment's.
const SHORT_FORM_KEYS: [&str; 3] = ["seed", "budget", "ppo"];

/// Every error of a short-form config: `invalid training config: ...`.
fn bad(e: impl std::fmt::Display) -> Error {
    Error::refused(format!("invalid training config: {e}"))
}

/// The lower-level trainer config of a short-form (or full) config `v`; `draw` gives the seed of a
/// run started without one.
pub fn low_config_from_json(v: Value, draw: impl FnMut() -> Result<u64>) -> Result<LowTrainConfig> {
    let (topology, hinges) = robot_and_hinges(&v)?;
    let skill = match v.get("skill").and_then(|r| r.as_str()) {
        Some(s) => Skill::parse(s).map_err(bad)?,
        None => Skill::Propel,
    };
    let budget = budget(&v)?;
    let defaults = serde_json::to_value(budget.low_env(topology, hinges, skill))
        .map_err(|e| Error::refused(e.to_string()))?;
    resolve(v, defaults, |e, s| budget.low_config(e, s), draw)
}

/// The higher-level trainer config of a short-form (or full) config `v`; `draw` gives the seed of
/// a run started without one.
pub fn high_config_from_json(
    v: Value,
    draw: impl FnMut() -> Result<u64>,
) -> Result<HighTrainConfig> {
    let (topology, hinges) = robot_and_hinges(&v)?;
    let budget = budget(&v)?;
    let defaults = serde_json::to_value(HighEnvConfig::new(topology, hinges))
        .map_err(|e| Error::refused(e.to_string()))?;
    resolve(v, defaults, |e, s| budget.high_config(e, s), draw)
}

/// The short-form config `{..., seed, ppo}` to a full `{env, ppo}` trainer config: `env` holds the
/// environment keys with their `defaults`, `base` makes the default trainer config from it, and
/// `ppo` is deep-merged into the defaults. Without a `seed` (in either form) one is drawn.
fn resolve<E, C>(
    v: Value,
    defaults: Value,
    base: impl FnOnce(E, u64) -> TrainConfig<C>,
    mut draw: impl FnMut() -> Result<u64>,
) -> Result<TrainConfig<C>>
where
    E: serde::de::DeserializeOwned + crate::renamed::RenamedKeys,
    C: serde::Serialize + serde::de::DeserializeOwned,
{
    let mut full = if v.get("env").is_some() {
        v
    } else {
        // an old key (`channel`) sets the environment's field of the current name
        let mut v = v;
        if let Some(o) = v.as_object_mut() {
            crate::renamed::current_keys::<E>(o, "invalid training config")?;
        }
        // every key but the short form's own is the environment's: it replaces the default, or
        // sets a field the defaults do not write out (`layout`, `ring_box`); an unknown one is
        // refused by the environment's config
        let mut env = defaults;
        if let (Some(fields), Some(given)) = (env.as_object_mut(), v.as_object()) {
            for (k, x) in given {
                if !SHORT_FORM_KEYS.contains(&k.as_str()) {
                    fields.insert(k.clone(), x.clone());
                }
            }
        }
        let env: E = serde_json::from_value(env).map_err(bad)?;
        let seed = match v.get("seed") {
            None | Some(Value::Null) => draw()?,
            Some(s) => s
                .as_u64()
                .ok_or_else(|| bad("seed must be a non-negative integer"))?,
        };
        let mut full = serde_json::to_value(base(env, seed)).map_err(bad)?;
        if let Some(p) = v.get("ppo") {
            crate::json::merge(&mut full["ppo"], p.clone());
        }
        full
    };
    if full.get("ppo").is_some_and(|p| p.get("seed").is_none()) {
        full["ppo"]["seed"] = draw()?.into();
    }
    serde_json::from_value(full).map_err(bad)
}

/// The `budget` of a short-form config (default: the browser's).
fn budget(v: &Value) -> Result<Budget> {
    match v.get("budget") {
        None => Ok(Budget::Browser),
        Some(b) => b
            .as_str()
            .ok_or_else(|| "budget must be \"browser\" or \"cli\"".to_string())
            .and_then(|b| Budget::parse(b).map_err(|e| e.to_string()))
            .map_err(bad),
    }
}

/// The `robot` and `hinges` of a short-form config (defaults: flagellar, the paper's hinges).
fn robot_and_hinges(v: &Value) -> Result<(Topology, usize)> {
    let topology = match v.get("robot").and_then(|r| r.as_str()) {
        Some(r) => Topology::parse(r).map_err(bad)?,
        None => Topology::Flagellar,
    };
    let hinges = match v.get("hinges") {
        None => topology.paper_hinges(),
        Some(h) => h
            .as_u64()
            .ok_or_else(|| bad("hinges must be a positive integer"))? as usize,
    };
    Ok((topology, hinges))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::AtBound;
    use crate::env::low::LowEnvConfig;
    use crate::train::{browser_high_config, browser_low_config, high_config, low_config};
    use serde_json::json;

    const SEED: u64 = 77;
    fn seed() -> Result<u64> {
        Ok(SEED)
    }
    fn no_draw() -> Result<u64> {
        panic!("a seeded run draws no seed")
    }

    #[test]
    fn the_short_form_starts_from_the_budgets_defaults() {
        let c = low_config_from_json(json!({}), seed).unwrap();
        let env = Budget::Browser.low_env(Topology::Flagellar, 9, Skill::Propel);
        assert_eq!(c, browser_low_config(env, SEED));
        assert_eq!(c.env.at_bound, AtBound::Hold);
        let c = low_config_from_json(
            json!({"robot": "ameboid", "hinges": 6, "budget": "cli", "seed": 3, "skill": "propel"}),
            no_draw,
        )
        .unwrap();
        assert_eq!(
            c,
            low_config(LowEnvConfig::new(Topology::Ameboid, 6, Skill::Propel), 3)
        );
        assert_eq!(c.env.rejection_penalty, 1.0, "the ring's native default");
        let h = high_config_from_json(json!({"hinges": 9}), seed).unwrap();
        assert_eq!(
            h,
            browser_high_config(HighEnvConfig::new(Topology::Flagellar, 9), SEED)
        );
        let h = high_config_from_json(json!({"budget": "cli", "seed": 5}), no_draw).unwrap();
        assert_eq!(
            h,
            high_config(HighEnvConfig::new(Topology::Flagellar, 9), 5)
        );
    }

    #[test]
    fn environment_keys_and_ppo_override_the_defaults() {
        let c = low_config_from_json(
            json!({"robot": "ameboid", "hinges": 6, "at_bound": "hold", "width_limit": 0.1,
                   "ppo": {"num_envs": 1, "hidden": [4]}, "seed": 9}),
            no_draw,
        )
        .unwrap();
        assert_eq!(c.env.at_bound, AtBound::Hold);
        assert_eq!(c.env.width_limit, 0.1);
        assert_eq!((c.ppo.num_envs, c.ppo.hidden.clone()), (1, vec![4]));
        // the rest of ppo keeps the budget's defaults
        assert_eq!(c.ppo.steps_per_env, 64);
        assert_eq!(c.ppo.seed, 9);
        // a seed in ppo wins over the drawn one
        let c = low_config_from_json(json!({"ppo": {"seed": 11}}), seed).unwrap();
        assert_eq!(c.ppo.seed, 11);
    }

    #[test]
    fn the_fields_the_defaults_do_not_write_out_are_read_and_unknown_keys_refused() {
        use crate::robot::RingBox;
        use crate::stokes::PointLayout;
        let c = low_config_from_json(
            json!({"robot": "ameboid", "hinges": 6, "layout": "nodes", "ring_box": "link"}),
            seed,
        )
        .unwrap();
        assert_eq!(
            (c.env.layout, c.env.ring_box),
            (PointLayout::Nodes, Some(RingBox::Link))
        );
        let h = high_config_from_json(
            json!({"robot": "ameboid", "hinges": 20, "layout": "nodes", "ring_box": "hinge"}),
            seed,
        )
        .unwrap();
        assert_eq!(
            (h.env.layout, h.env.ring_box),
            (PointLayout::Nodes, Some(RingBox::Hinge))
        );
        for e in [
            low_config_from_json(json!({"hinges": 3, "lenght": 2}), seed).unwrap_err(),
            high_config_from_json(json!({"skill": "propel"}), seed).unwrap_err(),
        ] {
            let e = e.to_string();
            assert!(
                e.starts_with("invalid training config: unknown field"),
                "{e}"
            );
        }
    }

    #[test]
    fn a_full_config_is_taken_as_it_is_and_seeded_when_it_has_none() {
        let full = browser_low_config(
            Budget::Browser.low_env(Topology::Flagellar, 3, Skill::Propel),
            4,
        );
        let v = serde_json::to_value(&full).unwrap();
        assert_eq!(low_config_from_json(v.clone(), no_draw).unwrap(), full);
        let mut unseeded = v;
        unseeded["ppo"].as_object_mut().unwrap().remove("seed");
        let c = low_config_from_json(unseeded, seed).unwrap();
        assert_eq!(c.ppo.seed, SEED);
        assert_eq!(c.env, full.env);
    }

    #[test]
    fn bad_short_forms_name_what_is_wrong() {
        let msg = |v: Value| low_config_from_json(v, seed).unwrap_err().to_string();
        for (v, part) in [
            (json!({"skill": "fly"}), "fly"),
            (json!({"robot": "blob"}), "blob"),
            (json!({"hinges": 1.5}), "hinges must be a positive integer"),
            (
                json!({"budget": 3}),
                "budget must be \"browser\" or \"cli\"",
            ),
            (json!({"budget": "phone"}), "unknown budget \"phone\""),
            (json!({"seed": -1}), "seed must be a non-negative integer"),
            (
                json!({"robot": "ameboid", "hinges": 6, "at_bound": "slide"}),
                "slide",
            ),
            (json!({"ppo": {"nope": 1}}), "nope"),
        ] {
            let m = msg(v);
            assert!(
                m.starts_with("invalid training config: ") && m.contains(part),
                "{m}"
            );
        }
        let e = high_config_from_json(json!({"hinges": "nine"}), seed)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "invalid training config: hinges must be a positive integer"
        );
        let e = low_config_from_json(json!({}), || Err(Error::refused("no entropy")))
            .unwrap_err()
            .to_string();
        assert_eq!(e, "no entropy");
    }
}
