//! One name per kind of channel: the **constriction** (the gap d of the Fig. 6 channel) and the
//! **straight channel** (its width, the lower-level environment's). The old names (`channel_gap`,
//! `channel`, the scenario kind `channel`) are still read and give the same configs and runs; what
//! is written uses the current names; every renamed field is listed in `chemoswim::renamed`.

use chemoswim::env::high::HighEnvConfig;
use chemoswim::env::low::{LowEnvConfig, Skill};
use chemoswim::eval::{Scenario, TrialConfig};
use chemoswim::renamed::{current_keys, RenamedKeys};
use chemoswim::scenes::preset_config;
use chemoswim::sim::{SceneConfig, Simulation};
use chemoswim::Topology;
use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::{json, Value};

/// For each renamed field of `T`: `config` with the field under its old key reads as with the
/// current one and writes the current key only; both keys at once are refused.
fn old_keys_read_and_current_ones_written<T>(config: &T, value: Value)
where
    T: Serialize + DeserializeOwned + RenamedKeys + PartialEq + std::fmt::Debug,
{
    assert!(!T::RENAMED.is_empty());
    for &(old, new) in T::RENAMED {
        let mut now = serde_json::to_value(config).unwrap();
        now[new] = value.clone();
        let read_now: T = serde_json::from_value(now.clone()).unwrap();
        let mut before = now.clone();
        let v = before.as_object_mut().unwrap().remove(new).unwrap();
        before[old] = v;
        let read_before: T = serde_json::from_value(before.clone()).unwrap();
        assert_eq!(read_before, read_now, "{old} -> {new}");
        let written = serde_json::to_value(&read_before).unwrap();
        assert_eq!(written[new], value, "{new} is written");
        assert!(written.get(old).is_none(), "{old} is not written");
        // in the text of a file, too
        let text = serde_json::to_string(&before).unwrap();
        assert_eq!(serde_json::from_str::<T>(&text).unwrap(), read_now);
        // both names of one field: serde's duplicate field, and current_keys names the two
        let mut both = now.clone();
        both[old] = value.clone();
        let e = serde_json::from_value::<T>(both.clone())
            .unwrap_err()
            .to_string();
        assert!(e.contains(&format!("duplicate field `{new}`")), "{e}");
        let e = current_keys::<T>(both.as_object_mut().unwrap(), "config").unwrap_err();
        assert!(
            e.to_string()
                .contains(&format!("`{old}` is the old name of `{new}`")),
            "{e}"
        );
        // current_keys puts an old key in its current name
        current_keys::<T>(before.as_object_mut().unwrap(), "config").unwrap();
        assert_eq!(before, now);
    }
}

#[test]
fn the_constriction_of_a_scene_was_channel_gap() {
    let scene = preset_config("flagellar-channel").unwrap();
    assert_eq!(scene.constriction, Some(0.3));
    old_keys_read_and_current_ones_written(&scene, json!(0.25));
    assert_eq!(SceneConfig::RENAMED, &[("channel_gap", "constriction")]);
    // a free scene writes no constriction at all
    let free = serde_json::to_value(SceneConfig::default()).unwrap();
    assert!(free.get("constriction").is_none() && free.get("channel_gap").is_none());
}

#[test]
fn the_constriction_of_the_higher_level_was_channel() {
    let mut env = HighEnvConfig::new(Topology::Flagellar, 9);
    env.constriction = Some(0.3);
    old_keys_read_and_current_ones_written(&env, json!(0.25));
    assert_eq!(HighEnvConfig::RENAMED, &[("channel", "constriction")]);
    // the training environment of the scenario
    let trained = Scenario::Constriction { gap: 0.3 }
        .training_config(Topology::Flagellar, 9)
        .unwrap();
    assert_eq!(trained, env);
}

#[test]
fn the_straight_channel_of_the_lower_level_was_channel() {
    let mut env = LowEnvConfig::new(Topology::Ameboid, 20, Skill::Propel);
    env.straight_channel = Some(0.159);
    old_keys_read_and_current_ones_written(&env, json!(0.2));
    assert_eq!(LowEnvConfig::RENAMED, &[("channel", "straight_channel")]);
    // free space writes the field as null, as the old name was
    let free =
        serde_json::to_value(LowEnvConfig::new(Topology::Flagellar, 9, Skill::Propel)).unwrap();
    assert_eq!(free["straight_channel"], Value::Null);
    assert!(free.get("channel").is_none());
}

#[test]
fn the_constriction_scenario_was_channel() {
    let now = Scenario::Constriction { gap: 0.3 };
    assert_eq!(
        serde_json::to_value(now).unwrap(),
        json!({"kind": "constriction", "gap": 0.3})
    );
    let old: Scenario = serde_json::from_value(json!({"kind": "channel", "gap": 0.3})).unwrap();
    assert_eq!(old, now);
    assert_eq!(Scenario::parse("channel", Some(0.3)).unwrap(), now);
    assert_eq!(Scenario::parse("constriction", Some(0.3)).unwrap(), now);
    assert_eq!(
        Scenario::parse("constriction", None).unwrap(),
        now,
        "default gap 0.3"
    );
    let e = Scenario::parse("channels", None).unwrap_err().to_string();
    assert!(e.contains("constriction"), "{e}");
    // the config of an `eval high --json` document written before the rename (lab/fig6-chain)
    let doc: Value =
        serde_json::from_str(include_str!("../lab/fig6-chain/rigid-0.3.json")).unwrap();
    let config: TrialConfig = serde_json::from_value(doc["config"].clone()).unwrap();
    assert_eq!(config.scenario, now);
    assert_eq!(config.controller, "flagellar9-channel");
    let written = serde_json::to_value(&config).unwrap();
    assert_eq!(written["scenario"]["kind"], "constriction");
    // the shipped policy trained there still loads, and the scenario still picks it
    assert_eq!(
        now.default_policy(Topology::Flagellar, 9),
        "flagellar9-channel"
    );
    chemoswim::control::pretrained::load("flagellar9-channel").unwrap();
}

#[test]
fn a_scene_with_the_old_key_runs_the_same_steps() {
    let now = preset_config("flagellar-channel").unwrap();
    let mut old = serde_json::to_value(&now).unwrap();
    let gap = old.as_object_mut().unwrap().remove("constriction").unwrap();
    old["channel_gap"] = gap;
    let old = SceneConfig::from_json(&old.to_string()).unwrap();
    assert_eq!(old, now);
    let run = |c: SceneConfig| {
        let mut s = Simulation::new(c).unwrap();
        s.step(3).unwrap();
        let mut nodes = Vec::new();
        s.nodes(&mut nodes);
        (nodes, s.config().clone())
    };
    let (a, ca) = run(old);
    let (b, cb) = run(now);
    assert_eq!(a, b, "bit for bit");
    assert_eq!(ca, cb);
    // set_param("gap") is the constriction's parameter
    let mut s = Simulation::new(cb).unwrap();
    s.set_param("gap", 0.28).unwrap();
    assert_eq!(s.config().constriction, Some(0.28));
    let mut free = Simulation::new(SceneConfig::default()).unwrap();
    let e = free.set_param("gap", 0.3).unwrap_err().to_string();
    assert!(e.contains("no constriction"), "{e}");
}
