//! The ring's two admissible boxes (docs/model.md section 2): the hinge angles `|theta_i -
//! theta_{i-1}| <= pi/3` (the authors', the default) and the link deviations `|theta_i| <= pi/3`
//! (the option), what the ring observes under each, holding at the hinge box, and policies (and
//! the scenes they drive) that keep their box.
#![allow(clippy::disallowed_methods)] // test inputs and references, not the library's numerics

use chemoswim::control::{pretrained, PrimitiveLibrary};
use chemoswim::env::low::{LowEnvConfig, LowLevelEnv, Skill};
use chemoswim::rl::env::ContinuingEnv;
use chemoswim::robot::ring;
use chemoswim::*;
mod common;
use common::Lcg;

fn ring_robot(n: usize, b: RingBox) -> Robot {
    Robot::new(Topology::Ameboid, n, b.angle_box()).unwrap()
}

fn admissible(r: &Robot, theta: &[f64]) -> bool {
    let (mut psi, mut nodes) = (vec![0.0; r.links()], Vec::new());
    r.is_admissible(theta, &mut psi, &mut nodes)
}

#[test]
fn the_boxes_bound_different_angles() {
    let (link, hinge) = (
        ring_robot(20, RingBox::Link),
        ring_robot(20, RingBox::Hinge),
    );
    // a regular polygon turned by 1.2 rad: every deviation outside the link box, no hinge bent
    let turned = vec![1.2; 20];
    assert!(!admissible(&link, &turned));
    assert!(admissible(&hinge, &turned));
    // a closed zigzag, deviations +-0.6: inside the link box, hinges bent by 1.2 > pi/3
    let zigzag: Vec<f64> = (0..20)
        .map(|i| if i % 2 == 0 { 0.6 } else { -0.6 })
        .collect();
    assert!(ring::closure_gap(&zigzag).iter().all(|g| g.abs() < 1e-12));
    assert!(admissible(&link, &zigzag));
    assert!(!admissible(&hinge, &zigzag));
    // the chain has no hinge box
    assert!(Robot::new(Topology::Flagellar, 9, AngleBox::Hinges).is_err());
    assert!(Robot::new(Topology::Ameboid, 9, AngleBox::Reorientation).is_err());
    assert_eq!(RingBox::parse("hinge").unwrap(), RingBox::Hinge);
    assert!(RingBox::parse("links").is_err());
}

#[test]
fn under_the_hinge_box_the_ring_observes_its_hinge_deviations() {
    let theta: Vec<f64> = (0..6).map(|i| 0.1 * i as f64).collect();
    let mut out = vec![0.0; 6];
    ring_robot(6, RingBox::Hinge).observe(&theta, &mut out);
    let want = [0.0 - 0.5, 0.1, 0.1, 0.1, 0.1, 0.1];
    for (o, w) in out.iter().zip(want) {
        assert!((o - w).abs() < 1e-12, "{out:?}");
    }
    ring_robot(6, RingBox::Link).observe(&theta, &mut out);
    assert_eq!(out, theta);
    // the environment observes so too
    // (the hinge box is the ring's default)
    let config = LowEnvConfig::new(Topology::Ameboid, 20, Skill::Propel);
    assert_eq!(config.robot().unwrap().angle_box, AngleBox::Hinges);
    let mut env = LowLevelEnv::new(config).unwrap();
    let mut m = vec![0.0; env.metric_names().len()];
    let mut rng = Lcg::new(2);
    for _ in 0..5 {
        let a: Vec<f64> = (0..20).map(|_| 2.0 * rng.uniform() - 1.0).collect();
        env.step(&a, &mut m);
    }
    let mut obs = vec![0.0; 20];
    env.observe(&mut obs);
    let t = &env.swimmer().state().theta;
    for i in 0..20 {
        assert!((obs[i] - (t[i] - t[(i + 19) % 20])).abs() < 1e-15);
    }
    assert!(obs.iter().sum::<f64>().abs() < 1e-12);
    // the chain keeps one box per skill
    for b in [RingBox::Hinge, RingBox::Link] {
        let chain = LowEnvConfig {
            ring_box: Some(b),
            ..LowEnvConfig::new(Topology::Flagellar, 9, Skill::Propel)
        };
        assert!(LowLevelEnv::new(chain).is_err());
    }
}

#[test]
fn holding_at_the_hinge_box_keeps_the_ring_inside_it_where_rejecting_stalls() {
    let mut rejected = [0u64; 2];
    let mut held = 0;
    for (k, at_bound) in [AtBound::Reject, AtBound::Hold].into_iter().enumerate() {
        let mut c = SwimmerConfig::new(ring_robot(20, RingBox::Hinge));
        c.at_bound = at_bound;
        let mut sw = Swimmer::new(c).unwrap();
        let r = *sw.robot();
        let mut rng = Lcg::new(7);
        // a biased walk: pushes hinges into their stops
        for s in 0..150 {
            let a: Vec<f64> = (0..20)
                .map(|i| (if i < 5 { 1.0 } else { -0.2 }) + 0.5 * (rng.uniform() - 0.5))
                .collect();
            let report = sw.step(&a).unwrap();
            held += report.held;
            let t = sw.state().theta.clone();
            assert!(admissible(&r, &t), "{at_bound:?} step {s}: left the box");
            let gap = ring::closure_gap(&t);
            assert!(gap[0].hypot(gap[1]) < 1e-9);
        }
        rejected[k] = sw.step_counts().1;
    }
    assert!(rejected[0] > 50, "rejecting: {rejected:?}");
    assert!(rejected[1] < rejected[0] / 2, "holding: {rejected:?}");
    assert!(held > 0);
}

#[test]
fn a_policy_trained_in_the_hinge_box_records_it_and_its_primitives_run_in_it() {
    // a ring policy whose meta names no box is from before the hinge box became the default:
    // trained in the link box
    let mut p = pretrained::load("ameboid20-propel").unwrap();
    p.set_meta(serde_json::json!({})).unwrap();
    let mut lib = PrimitiveLibrary::ameboid(p.clone()).unwrap();
    assert_eq!(lib.ring_box(), RingBox::Link);
    assert_eq!(lib.primitives()[3].angle_box, AngleBox::Symmetric);
    p.set_meta(serde_json::json!({"ring_box": "hinge"}))
        .unwrap();
    let mut hinge = PrimitiveLibrary::ameboid(p.clone()).unwrap();
    assert_eq!(hinge.ring_box(), RingBox::Hinge);
    assert!(hinge
        .primitives()
        .iter()
        .all(|q| q.angle_box == AngleBox::Hinges));
    // primitive k sees the hinge deviations of the shape turned by k
    let theta: Vec<f64> = (0..20).map(|i| (0.7 * i as f64).sin() * 0.3).collect();
    let k = 4;
    let turned: Vec<f64> = (0..20).map(|j| theta[(j + k) % 20]).collect();
    let deviations: Vec<f64> = (0..20).map(|j| turned[j] - turned[(j + 19) % 20]).collect();
    let (mut got, mut want) = (vec![0.0; 20], vec![0.0; 20]);
    hinge.act(k, &theta, &mut got);
    p.act_deterministic(&deviations, &mut want);
    for j in 0..20 {
        assert_eq!(got[(j + k) % 20], want[j]);
    }
    // the link-box library sees theta itself: another action
    let mut link = vec![0.0; 20];
    lib.act(k, &theta, &mut link);
    assert_ne!(link, got);
    // --ring-box: the box changes, the observation does not
    hinge.set_ring_box(RingBox::Link).unwrap();
    assert_eq!(hinge.ring_box(), RingBox::Hinge);
    assert_eq!(hinge.primitives()[0].angle_box, AngleBox::Symmetric);
    p.set_meta(serde_json::json!({"ring_box": 3})).unwrap();
    let e = PrimitiveLibrary::ameboid(p.clone())
        .unwrap_err()
        .to_string();
    assert!(e.contains("ring_box"), "{e}");
    let chain = pretrained::load("flagellar9-propel").unwrap();
    let mut boxed = pretrained::load("flagellar9-reorient").unwrap();
    boxed
        .set_meta(serde_json::json!({"ring_box": "hinge"}))
        .unwrap();
    let e = PrimitiveLibrary::flagellar(chain, boxed)
        .unwrap_err()
        .to_string();
    assert!(e.contains("hinge box"), "{e}");
}

#[test]
fn a_ring_scene_runs_in_the_box_its_policy_was_trained_in_and_observes_as_trained() {
    use chemoswim::sim::DriverConfig;
    let mut p = pretrained::load("ameboid20-propel").unwrap();
    let scene = |p: &Policy, angle_box: Option<AngleBox>| {
        let v: serde_json::Value = serde_json::from_str(&p.to_json().unwrap()).unwrap();
        Simulation::new(SceneConfig {
            angle_box,
            driver: DriverConfig::PolicyJson(v),
            ..SceneConfig::free(Topology::Ameboid, 20)
        })
        .unwrap()
    };
    for (meta, want) in [
        (serde_json::json!({"ring_box": "hinge"}), AngleBox::Hinges),
        // no box recorded: a policy from before the hinge box was the default
        (serde_json::json!({}), AngleBox::Symmetric),
    ] {
        p.set_meta(meta).unwrap();
        let mut sim = scene(&p, None);
        assert_eq!(sim.swimmer().robot().angle_box, want);
        // what the scene does: the policy acting on what it was trained to observe
        let mut sw = Swimmer::new(*sim.swimmer().config()).unwrap();
        sw.set_state(sim.swimmer().state().clone()).unwrap();
        let (mut obs, mut a) = (vec![0.0; 20], vec![0.0; 20]);
        for _ in 0..3 {
            sw.robot().observe(&sw.state().theta, &mut obs);
            p.act_deterministic(&obs, &mut a);
            sw.step(&a).unwrap();
        }
        sim.step(3).unwrap();
        assert_eq!(sim.swimmer().state().theta, sw.state().theta);
        // a box given in the scene wins (the observation stays as trained)
        let given = scene(&p, Some(AngleBox::Symmetric));
        assert_eq!(given.swimmer().robot().angle_box, AngleBox::Symmetric);
    }
    // no learned driver: the ring's default, the hinge box
    let idle = Simulation::new(SceneConfig::free(Topology::Ameboid, 20)).unwrap();
    assert_eq!(idle.swimmer().robot().angle_box, AngleBox::Hinges);
    assert!(serde_json::to_value(idle.config())
        .unwrap()
        .get("angle_box")
        .is_none());
    // a shape outside the new box is refused, and the swimmer keeps its box and state
    let zigzag: Vec<f64> = (0..20)
        .map(|i| if i % 2 == 0 { 0.6 } else { -0.6 })
        .collect();
    let mut sw = Swimmer::new(SwimmerConfig::new(ring_robot(20, RingBox::Link))).unwrap();
    let mut state = sw.state().clone();
    state.theta = zigzag.clone();
    sw.set_state(state).unwrap();
    let e = sw.set_angle_box(AngleBox::Hinges).unwrap_err().to_string();
    assert!(e.contains("outside"), "{e}");
    assert_eq!(sw.robot().angle_box, AngleBox::Symmetric);
    assert_eq!(sw.state().theta, zigzag);
}
