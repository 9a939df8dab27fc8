//! Lower level: the shipped pretrained policies and the symmetry-derived primitives, verified in the
//! simulator; trainer smoke runs and bit-for-bit resume.

use chemoswim::control::{evaluate_primitive, pretrained};
use chemoswim::env::low::{LowEnvConfig, Skill};
use chemoswim::train::{low_config, LowTrainer};
use chemoswim::Topology;

#[test]
fn flagellar_primitives_swim_and_turn_as_named() {
    let mut lib = pretrained::library(Topology::Flagellar, 9).unwrap();
    let mut ev = |name: &str| {
        let k = lib.find(name).unwrap();
        evaluate_primitive(&mut lib, k, 300, 1).unwrap()
    };
    let f = ev("F");
    let b = ev("B");
    assert!(
        f.forward_speed >= 0.030,
        "F forward speed {}",
        f.forward_speed
    );
    assert!(b.forward_speed < 0.0, "B must swim backward");
    assert!(
        (b.speed - f.speed).abs() <= 0.05 * f.speed,
        "B {} vs F {}",
        b.speed,
        f.speed
    );
    assert!(
        f.rotation_rate.abs() < 0.1 * 0.039,
        "F should swim straight ({})",
        f.rotation_rate
    );
    let lf = ev("LF");
    let rf = ev("RF");
    let lb = ev("LB");
    let rb = ev("RB");
    assert!(
        lf.rotation_rate >= 0.039,
        "LF turns left at {}",
        lf.rotation_rate
    );
    assert!(
        rf.rotation_rate <= -0.039,
        "RF turns right at {}",
        rf.rotation_rate
    );
    assert!(
        (lf.rotation_rate + rf.rotation_rate).abs() < 0.05 * lf.rotation_rate,
        "RF mirrors LF"
    );
    // Backward turns: moving backward, LB veers to the robot's left (heading turns clockwise).
    assert!(lb.rotation_rate <= -0.039 && rb.rotation_rate >= 0.039);
    assert!((lb.rotation_rate + rb.rotation_rate).abs() < 0.05 * rb.rotation_rate);
    for e in [&f, &b, &lf, &rf, &lb, &rb] {
        assert!(
            e.rejected_steps < 30,
            "{} rejected {}",
            e.primitive,
            e.rejected_steps
        );
    }
}

#[test]
fn trainer_smoke_run_learns_and_resumes_bit_for_bit() {
    let env = LowEnvConfig::new(Topology::Flagellar, 3, Skill::Propel);
    let mut config = low_config(env, 7);
    config.ppo.num_envs = 2;
    config.ppo.steps_per_env = 64;
    let mut straight = LowTrainer::new(config.clone()).unwrap();
    for _ in 0..4 {
        straight.iterate();
    }
    let mut a = LowTrainer::new(config).unwrap();
    a.iterate();
    a.iterate();
    let ckpt = a.checkpoint_json().unwrap();
    let mut b = LowTrainer::from_checkpoint_json(&ckpt).unwrap();
    b.iterate();
    b.iterate();
    assert_eq!(b.curve(), straight.curve());
    let meta = serde_json::json!({});
    assert_eq!(
        b.policy_json(meta.clone()).unwrap(),
        straight.policy_json(meta).unwrap()
    );
    assert!(LowTrainer::from_checkpoint_json("{}").is_err());
    assert!(
        LowTrainer::from_checkpoint_json(&ckpt.replace("chemoswim-low-checkpoint", "other"))
            .is_err()
    );
}

#[test]
fn shipped_policies_load_and_bad_policy_files_are_refused() {
    for name in pretrained::names() {
        let p = pretrained::load(name).unwrap();
        // `chemoswim [--threads N] train ...`
        let command = p.meta()["command"].as_str().unwrap();
        let train = command.find(" train ");
        assert!(
            command.contains("chemoswim") && train > command.find("chemoswim"),
            "{name} has provenance: {command}"
        );
    }
    assert!(pretrained::load("nope")
        .unwrap_err()
        .to_string()
        .contains("shipped"));
    assert!(chemoswim::rl::policy::Policy::from_json("{\"format\":\"x\"}").is_err());
}

#[test]
fn a_policy_trained_to_hold_at_its_limits_runs_so_everywhere() {
    use chemoswim::control::PrimitiveLibrary;
    use chemoswim::dynamics::AtBound;
    use chemoswim::sim::{DriverConfig, Simulation};
    let with = |v: serde_json::Value| {
        let mut p = pretrained::load("ameboid20-propel").unwrap();
        let mut meta = p.meta().clone();
        meta["at_bound"] = v;
        p.set_meta(meta).unwrap();
        p
    };
    let shipped = pretrained::library(Topology::Ameboid, 20).unwrap();
    assert_eq!(shipped.at_bound(), AtBound::Reject);
    let hold = with("hold".into());
    assert_eq!(
        PrimitiveLibrary::ameboid(hold.clone()).unwrap().at_bound(),
        AtBound::Hold
    );
    for bad in [serde_json::json!("slide"), serde_json::json!(3)] {
        let e = PrimitiveLibrary::ameboid(with(bad))
            .unwrap_err()
            .to_string();
        assert!(e.contains("at_bound"), "{e}");
    }
    // a chain library whose two policies disagree is refused
    let mut reorient = pretrained::load("flagellar9-reorient").unwrap();
    let mut meta = reorient.meta().clone();
    meta["at_bound"] = "hold".into();
    reorient.set_meta(meta).unwrap();
    let propel = pretrained::load("flagellar9-propel").unwrap();
    let e = PrimitiveLibrary::flagellar(propel, reorient).unwrap_err();
    assert!(e.to_string().contains("different at_bound"), "{e}");
    // a scene driven by the policy runs its swimmer with it, and back
    let mut sim =
        Simulation::new(chemoswim::scenes::preset_config("ameboid-propulsion").unwrap()).unwrap();
    assert_eq!(sim.swimmer().config().at_bound, AtBound::Reject);
    let json: serde_json::Value = serde_json::from_str(&hold.to_json().unwrap()).unwrap();
    sim.set_driver(DriverConfig::PolicyJson(json)).unwrap();
    assert_eq!(sim.swimmer().config().at_bound, AtBound::Hold);
    sim.step(5).unwrap();
    sim.set_driver(DriverConfig::Primitive("P1".into()))
        .unwrap();
    assert_eq!(sim.swimmer().config().at_bound, AtBound::Reject);
    // a trainer with hold writes it into the policy (natively and in the browser alike)
    let mut env = LowEnvConfig::new(Topology::Ameboid, 6, Skill::Propel);
    env.at_bound = AtBound::Hold;
    let mut config = low_config(env, 3);
    config.ppo.num_envs = 1;
    config.ppo.steps_per_env = 16;
    let mut t = LowTrainer::new(config).unwrap();
    t.iterate();
    assert!(t.curve()[0].metric("held") >= 0.0);
    let text = t.policy_json(serde_json::json!({"note": "kept"})).unwrap();
    let p = chemoswim::rl::policy::Policy::from_json(&text).unwrap();
    assert_eq!(p.meta()["note"], "kept");
    assert_eq!(
        PrimitiveLibrary::ameboid(p).unwrap().at_bound(),
        AtBound::Hold
    );
}
