//! Reference values computed by the same code natively and in WASM (`tests/golden.json`): the sine-wave
//! speed, one probe answer and the learning curve of a short lower-level PPO run. The native test
//! `tests/golden.rs` checks that the file matches the native build; the wasm test checks the WASM build
//! against the same file, so native and WASM agree to the stated tolerance.

use crate::env::low::{LowEnvConfig, Skill};
use crate::gait::Gait;
use crate::simulate::{run_gait, GaitMode};
use crate::train::{low_config, LowTrainer};
use crate::{Robot, SwimmerConfig, Topology};

/// The probe request of the golden values.
pub const PROBE_REQUEST: &str = r#"{"robot":"ameboid","hinges":8,"discretization":{"force_points_per_link":2,"quadrature_points_per_link":20,"epsilon":0.003},"angles":[0.1,-0.1,0.05,0,0,-0.05,0.02,-0.02],"rates":[0.5,-0.3,0.2,0.1,-0.4,0.3,-0.2,0.1],"background":{"cellular_vortex":{"strength":0.02,"cell":1.0}}}"#;

/// Computes the golden values.
pub fn compute() -> serde_json::Value {
    let c = SwimmerConfig::new(Robot::flagellar(9).expect("valid"));
    let sine = run_gait(c, Gait::reference_sine(), 2.0, GaitMode::Continuous)
        .expect("runs")
        .mean_speed;
    let probe = crate::probe::probe_json(PROBE_REQUEST).expect("valid request");
    let env = LowEnvConfig::new(Topology::Flagellar, 3, Skill::Propel);
    let mut config = low_config(env, 11);
    config.ppo.num_envs = 2;
    config.ppo.steps_per_env = 32;
    config.ppo.minibatch_size = 32;
    let mut t = LowTrainer::new(config).expect("valid config");
    let rewards: Vec<f64> = (0..3).map(|_| t.iterate().mean_reward).collect();
    let policy: serde_json::Value =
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

/// Largest relative difference between the numbers of two golden documents (`None` if shapes differ).
pub fn max_relative_difference(a: &serde_json::Value, b: &serde_json::Value) -> Option<f64> {
    use serde_json::Value::*;
    match (a, b) {
        (Number(x), Number(y)) => {
            let (x, y) = (x.as_f64()?, y.as_f64()?);
            Some((x - y).abs() / (1e-12 + x.abs().max(y.abs())))
        }
        (Array(x), Array(y)) if x.len() == y.len() => {
            x.iter().zip(y).try_fold(0.0_f64, |m, (p, q)| {
                Some(m.max(max_relative_difference(p, q)?))
            })
        }
        (Object(x), Object(y)) if x.len() == y.len() => x.iter().try_fold(0.0_f64, |m, (k, v)| {
            Some(m.max(max_relative_difference(v, y.get(k)?)?))
        }),
        _ => None,
    }
}
