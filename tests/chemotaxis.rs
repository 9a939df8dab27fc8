//! Higher level: coarse-to-refine navigation, reset-free training, trials, live drivers.
#![allow(clippy::disallowed_methods)] // test inputs and references, not the library's numerics

use chemoswim::control::pretrained;
use chemoswim::env::high::{HighEnvConfig, HighLevelEnv};
use chemoswim::eval::{
    run_trial_counts_reporting, run_trial_sets, run_trials, summarize, Scenario, TrialConfig,
};
use chemoswim::rl::env::ContinuingEnv;
use chemoswim::sim::{DriverConfig, Simulation};
use chemoswim::train::{high_config, HighTrainer};
use chemoswim::Topology;

#[test]
fn shipped_chemotaxis_policy_reaches_the_static_source() {
    let cfg = TrialConfig::new(Topology::Flagellar, 9, Scenario::Static);
    let s = summarize(&run_trials(&cfg, 16, 1).unwrap());
    assert_eq!(s.success_rate, 1.0, "{s:?}");
    let coarse = TrialConfig {
        controller: "coarse".into(),
        ..cfg
    };
    let c = summarize(&run_trials(&coarse, 16, 1).unwrap());
    assert!(
        s.mean_time_to_target.unwrap() < c.mean_time_to_target.unwrap_or(f64::INFINITY),
        "the learned adjustment beats the bare coarse selection ({s:?} vs {c:?})"
    );
}

#[test]
fn environment_is_reset_free_and_relocates_the_source() {
    let lib = pretrained::library(Topology::Flagellar, 9).unwrap();
    let mut config = HighEnvConfig::new(Topology::Flagellar, 9);
    config.source_distance = 2.0;
    let mut env = HighLevelEnv::new(config, lib, 3).unwrap();
    let mut m = [0.0; 3];
    let mut obs = vec![0.0; env.observation_size()];
    let mut last = env.swimmer_mut().centroid_and_heading().0;
    for _ in 0..800 {
        env.observe(&mut obs);
        assert!(obs.iter().all(|v| v.is_finite()));
        env.step(&[1.0], &mut m);
        let o = env.swimmer_mut().centroid_and_heading().0;
        // never teleported: each decision (5 control steps) moves the robot by less than 0.1 L
        assert!(((o[0] - last[0]).powi(2) + (o[1] - last[1]).powi(2)).sqrt() < 0.1);
        last = o;
    }
    assert!(env.reached() > 0, "the target was reached and relocated");
}

#[test]
fn in_the_channel_the_experimenter_moves_the_patch_to_the_other_end() {
    // reset-free training in the Fig. 6 channel: the robot starts left of the constriction; once
    // it reaches the source patch, the patch moves to the left end (the robot stays put) and the
    // concentration follows it
    let lib = pretrained::library(Topology::Flagellar, 9).unwrap();
    let mut config = HighEnvConfig::new(Topology::Flagellar, 9);
    config.constriction = Some(0.3);
    let g = chemoswim::scenario::Constriction::geometry_for(Topology::Flagellar, 0.3);
    let mut env = HighLevelEnv::new(config, lib, 3).unwrap();
    let c = env.swimmer_mut().centroid_and_heading().0;
    assert!(
        (c[0] - g.start[0]).hypot(c[1] - g.start[1]) < 1e-9,
        "starts at {c:?}"
    );
    assert_eq!(env.concentration().sources[0].position, g.source);
    let saved = env.parts();
    env.swimmer_mut().place(g.source, 0.0);
    let mut m = [0.0; 3];
    env.step(&[1.0], &mut m);
    assert_eq!(m[1], 1.0, "reached");
    assert_eq!(env.reached(), 1);
    let there = env.swimmer_mut().centroid_and_heading().0;
    assert!((there[0] - g.source[0]).abs() < 0.2, "never teleported");
    let mirrored = g.mirrored().source;
    assert_eq!(env.concentration().sources[0].position, mirrored);
    let conc = env.concentration();
    // the old patch is now as far up the gradient as the start was (C = 0.17)
    assert!(conc.at(mirrored, 0.0) > 0.99 && conc.at(g.source, 0.0) < 0.2);
    // a checkpoint restores the end the patch is at
    let after = env.parts();
    env.restore_parts(&saved).unwrap();
    assert_eq!(env.concentration().sources[0].position, g.source);
    env.restore_parts(&after).unwrap();
    assert_eq!(env.concentration().sources[0].position, mirrored);
    let mut bad = env.parts();
    bad.sources[0].position = [0.0, 1.0];
    assert!(env.restore_parts(&bad).is_err());
}

/// A higher-level run small enough for a test: 2 environments x 8 decisions per iteration.
fn small_high_config() -> chemoswim::train::HighTrainConfig {
    let mut config = high_config(HighEnvConfig::new(Topology::Flagellar, 9), 5);
    config.ppo.num_envs = 2;
    config.ppo.steps_per_env = 8;
    config.ppo.minibatch_size = 8;
    config
}

#[test]
fn a_warm_started_run_begins_from_the_given_policy() {
    let config = small_high_config();
    let general = pretrained::load("flagellar9-chemotaxis").unwrap();
    let mut t = HighTrainer::new(config.clone()).unwrap();
    assert_ne!(t.policy().actor().params(), general.actor().params());
    t.warm_start(&general).unwrap();
    assert_eq!(t.policy().actor().params(), general.actor().params());
    t.iterate();
    assert!(t.warm_start(&general).is_err(), "fresh runs only");
    // a policy of another shape is refused
    let mut fresh = HighTrainer::new(config).unwrap();
    let propel = pretrained::load("flagellar9-propel").unwrap();
    assert!(fresh.warm_start(&propel).is_err());
}

#[test]
fn trial_sets_in_one_pool_give_the_same_trials_as_one_by_one() {
    let cfgs: Vec<TrialConfig> = [Scenario::Static, Scenario::Disturbed { qd: 0.6 }]
        .into_iter()
        .map(|sc| TrialConfig {
            max_time: 20.0,
            ..TrialConfig::new(Topology::Flagellar, 9, sc)
        })
        .collect();
    let sets = run_trial_sets(&cfgs, 3, 7).unwrap();
    assert_eq!(sets.len(), 2);
    for (cfg, set) in cfgs.iter().zip(&sets) {
        let alone = run_trials(cfg, 3, 7).unwrap();
        assert_eq!(set.len(), 3);
        for (a, b) in set.iter().zip(&alone) {
            assert_eq!((a.seed, &a.trajectory), (b.seed, &b.trajectory));
        }
    }
    assert_ne!(sets[0][0].trajectory, sets[1][0].trajectory);
    // a count per configuration (Fig. 6 runs 10 chain and 4 ring trials in one pool)
    let counted = run_trial_counts_reporting(&cfgs, &[1, 3], 7, &|_, _| {}).unwrap();
    assert_eq!((counted[0].len(), counted[1].len()), (1, 3));
    assert_eq!(counted[0][0].trajectory, sets[0][0].trajectory);
    for (a, b) in counted[1].iter().zip(&sets[1]) {
        assert_eq!((a.seed, &a.trajectory), (b.seed, &b.trajectory));
    }
    let err = run_trial_counts_reporting(&cfgs, &[1], 7, &|_, _| {}).unwrap_err();
    assert!(
        err.to_string()
            .contains("1 trial counts for 2 configurations"),
        "{err}"
    );
}

#[test]
fn high_level_training_resumes_bit_for_bit() {
    let config = small_high_config();
    let mut straight = HighTrainer::new(config.clone()).unwrap();
    straight.iterate();
    straight.iterate();
    let mut a = HighTrainer::new(config).unwrap();
    a.iterate();
    let mut b = HighTrainer::from_checkpoint_json(&a.checkpoint_json().unwrap()).unwrap();
    b.iterate();
    assert_eq!(b.curve(), straight.curve());
}

#[test]
fn live_simulation_runs_primitives_and_chemotaxis_drivers() {
    let mut sim =
        Simulation::new(chemoswim::scenes::preset_config("flagellar-static").unwrap()).unwrap();
    sim.set_driver(DriverConfig::Chemotaxis("flagellar9-chemotaxis".into()))
        .unwrap();
    let d0 = sim.metrics().distance_to_target.unwrap();
    sim.step(400).unwrap();
    let d1 = sim.metrics().distance_to_target.unwrap();
    assert!(d1 < d0 - 0.5, "distance {d0} -> {d1}");
    sim.set_driver(DriverConfig::Primitive("B".into())).unwrap();
    sim.step(10).unwrap();
    assert!(sim.set_driver(DriverConfig::Primitive("X".into())).is_err());
    assert!(sim
        .set_driver(DriverConfig::Chemotaxis("ameboid20-chemotaxis".into()))
        .is_err());
    assert!(sim
        .set_driver(DriverConfig::Policy("flagellar9-propel".into()))
        .is_ok());
    assert!(sim
        .set_driver(DriverConfig::PolicyJson(
            serde_json::json!({"format": "nope"})
        ))
        .is_err());
}

#[test]
fn a_vortex_scenario_carries_its_cell_size_into_the_flow_and_its_json() {
    use chemoswim::field::BackgroundFlow;
    let paper = Scenario::parse("vortex", Some(0.03)).unwrap();
    assert_eq!(paper, Scenario::vortex(0.03));
    assert_eq!(
        paper.flow(),
        BackgroundFlow::CellularVortex {
            strength: 0.03,
            cell: 1.0
        }
    );
    let wide = paper.with_cell(2.5).unwrap();
    assert_eq!(
        wide.flow(),
        BackgroundFlow::CellularVortex {
            strength: 0.03,
            cell: 2.5
        }
    );
    // the flow really has cells of that size: the x-velocity changes sign across x = cell
    let u = |x: f64| wide.flow().velocity([x, 0.0])[0];
    assert!(u(2.4) > 0.0 && u(2.6) < 0.0, "{} {}", u(2.4), u(2.6));
    // round trip, and JSON written before the cell size existed reads as the paper's cell
    let j = serde_json::to_string(&wide).unwrap();
    assert_eq!(serde_json::from_str::<Scenario>(&j).unwrap(), wide);
    let old: Scenario = serde_json::from_str(r#"{"kind":"vortex","uv":0.03}"#).unwrap();
    assert_eq!(old, paper);
    // the same trial (seeded) goes differently in other cells
    let run = |s: Scenario| {
        let cfg = TrialConfig {
            max_time: 20.0,
            ..TrialConfig::new(Topology::Flagellar, 9, s)
        };
        run_trials(&cfg, 1, 3).unwrap()[0].final_distance
    };
    let (d1, d2) = (
        run(Scenario::vortex(0.2)),
        run(Scenario::vortex(0.2).with_cell(2.0).unwrap()),
    );
    assert!((d1 - d2).abs() > 1e-3, "{d1} {d2}");
}

#[test]
fn bad_scenarios_and_controllers_are_refused() {
    assert!(Scenario::parse("maze", None).is_err());
    assert!(Scenario::parse("vortex", Some(f64::NAN)).is_err());
    for bad in [0.0, -1.0, 0.05, 101.0, f64::INFINITY, f64::NAN] {
        let e = Scenario::vortex(0.1)
            .with_cell(bad)
            .unwrap_err()
            .to_string();
        assert!(e.contains("cell size"), "{bad}: {e}");
    }
    let e = Scenario::Static.with_cell(2.0).unwrap_err().to_string();
    assert!(e.contains("vortex scenario only"), "{e}");
    let cfg = TrialConfig {
        controller: "no-such-policy".into(),
        ..TrialConfig::new(Topology::Flagellar, 9, Scenario::Static)
    };
    let e = run_trials(&cfg, 1, 1).unwrap_err().to_string();
    assert!(e.contains("no-such-policy"), "{e}");
}

#[test]
fn grid_sampling_matches_the_fields() {
    let sim = Simulation::new(chemoswim::scenes::preset_config("flagellar-vortex-strong").unwrap())
        .unwrap();
    let mut out = Vec::new();
    sim.sample_velocity(0.1, 0.2, 2.0, 3.0, 4, 3, &mut out);
    assert_eq!(out.len(), 2 * 4 * 3);
    let u = sim.config().flow.velocity([2.0, 3.0]);
    assert!((out[22] - u[0]).abs() < 1e-12 && (out[23] - u[1]).abs() < 1e-12);
    sim.sample_vorticity(0.1, 0.2, 2.0, 3.0, 4, 3, &mut out);
    assert_eq!(out.len(), 12);
    assert!((out[0] - sim.config().flow.vorticity([0.1, 0.2])).abs() < 1e-12);
    sim.sample_concentration(0.1, 0.2, 2.0, 3.0, 4, 3, &mut out);
    assert!((out[11] - sim.concentration().at([2.0, 3.0], 0.0)).abs() < 1e-12);
}

#[test]
fn every_scenario_has_a_shipped_higher_level_policy() {
    let pi = std::f64::consts::PI;
    for (robot, hinges, cases) in [
        (
            Topology::Flagellar,
            9,
            [
                (Scenario::Static, "flagellar9-static"),
                (Scenario::Disturbed { qd: 0.6 }, "flagellar9-chemotaxis"),
                (Scenario::Circle { us: 1e-3 }, "flagellar9-static"),
                (Scenario::vortex(0.1), "flagellar9-vortex"),
                (Scenario::Constriction { gap: 0.3 }, "flagellar9-channel"),
            ],
        ),
        (
            Topology::Ameboid,
            20,
            [
                // no quiescent- or vortex-trained ring policy is shipped: the general one stands in
                (Scenario::Static, "ameboid20-chemotaxis"),
                (Scenario::Disturbed { qd: 0.8 }, "ameboid20-chemotaxis"),
                (Scenario::FigureEight { us: 3e-4 }, "ameboid20-chemotaxis"),
                (Scenario::vortex(0.01), "ameboid20-chemotaxis"),
                (
                    Scenario::Constriction { gap: 0.5 / pi },
                    "ameboid20-chemotaxis",
                ),
            ],
        ),
    ] {
        for (scenario, name) in cases {
            assert_eq!(scenario.default_policy(robot, hinges), name);
            let cfg = TrialConfig {
                max_time: 2.0,
                ..TrialConfig::new(robot, hinges, scenario)
            };
            assert_eq!(cfg.controller, name);
            // loads, fits the robot's higher-level observation and runs
            run_trials(&cfg, 1, 1).unwrap();
        }
    }
    // no specific policy for N = 4: the general-purpose name (not shipped: a clear error)
    let cfg = TrialConfig::new(Topology::Flagellar, 4, Scenario::vortex(0.1));
    assert_eq!(cfg.controller, "flagellar4-chemotaxis");
}
