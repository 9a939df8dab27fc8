//! Golden values: the sine-wave speed, one probe answer and the learning curve and first weights of a
//! short lower-level PPO run, computed by the same code natively (`cargo test --test golden`) and in
//! WASM (`wasm-pack test --node`, which runs this file too) and compared with `tests/golden.json` bit
//! for bit: every elementary function goes through `chemoswim::math`, so the two targets agree
//! exactly. Regenerate the file (native only) with `UPDATE_GOLDEN=1 cargo test --test golden`.

use chemoswim::env::low::{LowEnvConfig, Skill};
use chemoswim::gait::Gait;
use chemoswim::gait::{run_gait, GaitMode};
use chemoswim::train::{low_config, LowTrainer};
use chemoswim::{Robot, SwimmerConfig, Topology};
use serde_json::Value;

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;

/// The probe request of the golden values.
const PROBE_REQUEST: &str = r#"{"robot":"ameboid","hinges":8,"discretization":{"force_points_per_link":2,"quadrature_points_per_link":20,"epsilon":0.003},"angles":[0.1,-0.1,0.05,0,0,-0.05,0.02,-0.02],"rates":[0.5,-0.3,0.2,0.1,-0.4,0.3,-0.2,0.1],"background":{"cellular_vortex":{"strength":0.02,"cell":1.0}}}"#;

/// The stored values (written by the native build).
const STORED: &str = include_str!("golden.json");

/// Computes the golden values.
fn compute() -> Value {
    let c = SwimmerConfig::new(Robot::flagellar(9).expect("valid"));
    let sine = run_gait(c, Gait::reference_sine(), 2.0, GaitMode::Continuous)
        .expect("runs")
        .mean_speed;
    let probe = chemoswim::probe::probe_json(PROBE_REQUEST).expect("valid request");
    let env = LowEnvConfig::new(Topology::Flagellar, 3, Skill::Propel);
    let mut config = low_config(env, 11);
    config.ppo.num_envs = 2;
    config.ppo.steps_per_env = 32;
    config.ppo.minibatch_size = 32;
    let mut t = LowTrainer::new(config).expect("valid config");
    let rewards: Vec<f64> = (0..3).map(|_| t.iterate().mean_reward).collect();
    let policy: Value =
        serde_json::from_str(&t.policy_json(serde_json::json!({})).expect("json")).expect("json");
    let first_weights: Vec<f64> = policy["actor"]["layers"][0]["weights"][0]
        .as_array()
        .map(|a| a.iter().filter_map(|v| v.as_f64()).collect())
        .unwrap_or_default();
    serde_json::json!({
        "sine_speed": sine,
        "probe_velocity": probe.velocity,
        "probe_rotation_rate": probe.rotation_rate,
        "probe_pressure": probe.pressure_at_nodes,
        "ppo_rewards": rewards,
        "ppo_first_weights": first_weights,
    })
}

/// The first place where two golden documents differ, as `path: a vs b` (numbers compared by their
/// bits, so `-0.0` differs from `0.0`); `None` when they are identical.
fn first_difference(path: &str, a: &Value, b: &Value) -> Option<String> {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (p, q) = (x.as_f64()?, y.as_f64()?);
            (p.to_bits() != q.to_bits()).then(|| format!("{path}: {p:e} vs {q:e}"))
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (p, q))| first_difference(&format!("{path}[{i}]"), p, q)),
        (Value::Object(x), Value::Object(y)) if x.len() == y.len() => {
            x.iter().find_map(|(k, v)| match y.get(k) {
                Some(w) => first_difference(&format!("{path}.{k}"), v, w),
                None => Some(format!("{path}.{k}: missing")),
            })
        }
        _ => Some(format!("{path}: different shapes")),
    }
}

#[test]
fn this_build_matches_the_golden_values_bit_for_bit() {
    let now = compute();
    #[cfg(not(target_arch = "wasm32"))]
    if std::env::var("UPDATE_GOLDEN").is_ok() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden.json");
        std::fs::write(path, serde_json::to_string_pretty(&now).unwrap() + "\n").unwrap();
        return;
    }
    let stored: Value = serde_json::from_str(STORED).expect("tests/golden.json is JSON");
    if let Some(d) = first_difference("", &now, &stored) {
        panic!(
            "{} differs from tests/golden.json at {d}",
            if cfg!(target_arch = "wasm32") {
                "the WASM build"
            } else {
                "the native build"
            }
        );
    }
    let sine = now["sine_speed"].as_f64().unwrap();
    assert!((sine - 0.0227).abs() < 0.02 * 0.0227);
}

#[test]
fn a_changed_last_bit_is_a_difference() {
    let now: Value = serde_json::from_str(STORED).expect("JSON");
    let mut edited = now.clone();
    let v = edited["sine_speed"].as_f64().unwrap();
    edited["sine_speed"] = serde_json::json!(f64::from_bits(v.to_bits() + 1));
    assert_eq!(first_difference("", &now, &now), None);
    assert_eq!(
        first_difference("", &now, &edited).map(|s| s.starts_with(".sine_speed")),
        Some(true)
    );
}
