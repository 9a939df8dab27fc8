//! The chain with its angle boxes scaled (`box_scale`, a smaller stroke: docs/vortex.md, the
//! chain as slow as the paper's): the robot, the training config and its policy's record, the
//! primitive library, the higher level's robot and the scenes that run such a policy.
#![allow(clippy::disallowed_methods)] // test inputs and references, not the library's numerics

use chemoswim::control::primitives::policy_box_scale;
use chemoswim::control::{pretrained, PrimitiveLibrary};
use chemoswim::env::high::{HighEnvConfig, HighLevelEnv};
use chemoswim::env::low::{LowEnvConfig, Skill};
use chemoswim::sim::DriverConfig;
use chemoswim::*;

#[test]
fn a_scaled_chain_shrinks_every_box_and_refuses_bad_scales() {
    let chain = Robot::flagellar(9).unwrap();
    let slow = chain.with_box_scale(0.4).unwrap();
    assert_eq!(slow.theta_hat(), 0.4 * chain.theta_hat());
    for b in [AngleBox::Reorientation, AngleBox::ReorientationMirrored] {
        let (lo, hi) = slow.with_box(b).unwrap().bounds();
        let (lo1, hi1) = chain.with_box(b).unwrap().bounds();
        assert!((lo - 0.4 * lo1).abs() < 1e-15 && (hi - 0.4 * hi1).abs() < 1e-15);
    }
    // a stroke inside the full box but outside the scaled one is inadmissible there
    let theta = vec![0.6 * chain.theta_hat(); 9];
    let (mut psi, mut nodes) = (vec![0.0; 10], Vec::new());
    assert!(chain.is_admissible(&theta, &mut psi, &mut nodes));
    assert!(!slow.is_admissible(&theta, &mut psi, &mut nodes));
    for bad in [0.0, -0.4, 0.01, 1.5, f64::NAN, f64::INFINITY] {
        let e = chain.with_box_scale(bad).unwrap_err().to_string();
        assert!(e.contains("box_scale"), "{bad}: {e}");
    }
    let e = Robot::ameboid(20)
        .unwrap()
        .with_box_scale(0.5)
        .unwrap_err()
        .to_string();
    assert!(e.contains("chain"), "{e}");
    // the default is not written out, a scaled robot reads back as written
    let json = serde_json::to_value(chain).unwrap();
    assert!(json.get("box_scale").is_none(), "{json}");
    let back: Robot = serde_json::from_value(serde_json::to_value(slow).unwrap()).unwrap();
    assert_eq!(back, slow);
    // a swimmer configured with a bad scale is refused by its validation
    let mut c = SwimmerConfig::new(chain);
    c.robot.box_scale = 7.0;
    assert!(Swimmer::new(c).is_err());
}

#[test]
fn a_low_level_config_trains_in_the_scaled_box() {
    let mut env = LowEnvConfig::new(Topology::Flagellar, 9, Skill::Reorient);
    env.box_scale = Some(0.4);
    env.validate().unwrap();
    let r = env.robot().unwrap();
    assert_eq!(r.angle_box, AngleBox::Reorientation);
    assert_eq!(r.box_scale, 0.4);
    let mut ring = LowEnvConfig::new(Topology::Ameboid, 20, Skill::Propel);
    ring.box_scale = Some(0.4);
    let e = ring.validate().unwrap_err().to_string();
    assert!(e.contains("box_scale"), "{e}");
}

fn scaled(name: &str, scale: f64) -> Policy {
    let mut p = pretrained::load(name).unwrap();
    p.set_meta(serde_json::json!({ "box_scale": scale }))
        .unwrap();
    p
}

#[test]
fn a_library_runs_in_the_largest_box_its_policies_were_trained_in() {
    let propel = || pretrained::load("flagellar9-propel").unwrap();
    let reorient = || pretrained::load("flagellar9-reorient").unwrap();
    let shipped = PrimitiveLibrary::flagellar(propel(), reorient()).unwrap();
    assert_eq!(shipped.box_scale(), 1.0);
    let slow = PrimitiveLibrary::flagellar(
        scaled("flagellar9-propel", 0.4),
        scaled("flagellar9-reorient", 0.4),
    )
    .unwrap();
    assert_eq!(slow.box_scale(), 0.4);
    // a slow stroke beside the shipped turn: the shipped box, where both run as trained
    let hybrid = PrimitiveLibrary::flagellar(scaled("flagellar9-propel", 0.4), reorient()).unwrap();
    assert_eq!(hybrid.box_scale(), 1.0);
    // the higher level's robot is the library's
    let env = HighLevelEnv::new(HighEnvConfig::new(Topology::Flagellar, 9), slow, 1).unwrap();
    assert_eq!(env.swimmer().robot().box_scale, 0.4);
    // a bad record is refused, naming it; the ring takes none
    for bad in [
        serde_json::json!({"box_scale": "small"}),
        serde_json::json!({"box_scale": 0.0}),
        serde_json::json!({"box_scale": 2.0}),
    ] {
        let mut p = propel();
        p.set_meta(bad.clone()).unwrap();
        let e = policy_box_scale(&p).unwrap_err().to_string();
        assert!(e.contains("box_scale"), "{bad}: {e}");
        let e = PrimitiveLibrary::flagellar(p, reorient())
            .unwrap_err()
            .to_string();
        assert!(e.contains("box_scale"), "{bad}: {e}");
    }
    let mut ring = pretrained::load("ameboid20-propel").unwrap();
    let mut meta = ring.meta().clone();
    meta["box_scale"] = 0.5.into();
    ring.set_meta(meta).unwrap();
    let e = PrimitiveLibrary::ameboid(ring).unwrap_err().to_string();
    assert!(e.contains("box_scale"), "{e}");
}

#[test]
fn a_scene_runs_a_scaled_policy_in_its_box() {
    let p = scaled("flagellar9-propel", 0.4);
    let v: serde_json::Value = serde_json::from_str(&p.to_json().unwrap()).unwrap();
    let mut sim = Simulation::new(SceneConfig {
        driver: DriverConfig::PolicyJson(v),
        ..SceneConfig::free(Topology::Flagellar, 9)
    })
    .unwrap();
    assert_eq!(sim.swimmer().robot().box_scale, 0.4);
    sim.step(20).unwrap();
    let bound = sim.swimmer().robot().theta_hat();
    assert!(sim
        .swimmer()
        .state()
        .theta
        .iter()
        .all(|t| t.abs() <= bound + 1e-12));
    // back to a shipped driver: the shipped box
    sim.set_driver(DriverConfig::Primitive("F".into())).unwrap();
    assert_eq!(sim.swimmer().robot().box_scale, 1.0);
}
