//! Hostile input through the library API and the CLI's file inputs: misspelt fields, absurd sizes,
//! edited checkpoints, non-finite or runaway numbers. Each must be a clean error naming the
//! problem: no panic, no abort, no silently wrong result.

use chemoswim::env::low::{LowEnvConfig, Skill};
use chemoswim::probe::probe_json;
use chemoswim::rl::policy::Policy;
use chemoswim::rl::ppo::PpoConfig;
use chemoswim::sim::{SceneConfig, Simulation};
use chemoswim::train::{low_config, LowTrainer, TrainConfig};
use chemoswim::Topology;
use serde_json::{json, Value};
mod common;
use common::run as cli;

/// An edit of a JSON document.
type Edit = Box<dyn Fn(&mut Value)>;

fn small_ppo() -> Value {
    json!({"num_envs": 2, "steps_per_env": 8, "minibatch_size": 8, "hidden": [8], "update_epochs": 1})
}

fn small_trainer() -> LowTrainer {
    let mut c = low_config(LowEnvConfig::new(Topology::Flagellar, 3, Skill::Propel), 1);
    c.ppo = serde_json::from_value(small_ppo()).unwrap();
    let mut t = LowTrainer::new(c).unwrap();
    t.iterate_checked().unwrap();
    t
}

fn expect_err<T>(what: &str, r: chemoswim::Result<T>, needle: &str) {
    match r {
        Ok(_) => panic!("{what}: accepted"),
        Err(e) => {
            let m = e.to_string();
            assert!(m.contains(needle), "{what}: expected {needle:?} in {m:?}");
        }
    }
}

#[test]
fn probe_refuses_misspelt_fields_open_rings_and_extreme_flows() {
    let ok = r#"{"robot":"flagellar","hinges":3,"angles":[0,0,0],"rates":[1,0,0]}"#;
    probe_json(ok).unwrap();
    for (input, needle) in [
        (
            r#"{"robot":"flagellar","hinges":3,"angles":[0,0,0],"rates":[1,0,0],"discretisation":{}}"#,
            "unknown field `discretisation`",
        ),
        (
            r#"{"robot":"flagellar","hinges":3,"angles":[0,0,0],"rates":[1,0,0],"backround":null}"#,
            "unknown field `backround`",
        ),
        (
            r#"{"robot":"flagellar","hinges":3,"angles":[0,0,0],"rates":[1,0,0],"discretization":{"force_points_per_link":2,"quadrature_points_per_link":4,"epsilon":0.01,"eps":1}}"#,
            "unknown field `eps`",
        ),
        (
            r#"{"robot":"flagellar","hinges":3,"angles":[0,0,0],"rates":[1,0,0],"discretization":{"force_points_per_link":2,"quadrature_points_per_link":4,"epsilon":0.01,"layout":"vertices"}}"#,
            "discretization.layout: unknown point layout \"vertices\"",
        ),
        (
            r#"{"robot":"flagellar","hinges":3,"angles":[0,0,0],"rates":[1,0,0],"background":{"cellular_vortex":{"strength":1e308,"cell":1}}}"#,
            "vortex strength",
        ),
        (
            r#"{"robot":"flagellar","hinges":3,"angles":[0,0,0],"rates":[1,0,0],"background":{"cellular_vortex":{"strength":0.1,"cell":1e-300}}}"#,
            "cell size",
        ),
        // a ring of 8 links whose last link leaves a gap of about 0.08 L
        (
            r#"{"robot":"ameboid","hinges":8,"angles":[0.5,0,0,0,0,0,0,0],"rates":[0,0,0,0,0,0,0,0]}"#,
            "the ring does not close",
        ),
    ] {
        expect_err(input, probe_json(input), needle);
    }
    // either layout may be named
    for layout in ["centres", "nodes"] {
        probe_json(&format!(r#"{{"robot":"flagellar","hinges":3,"angles":[0,0,0],"rates":[1,0,0],"discretization":{{"force_points_per_link":2,"quadrature_points_per_link":4,"epsilon":0.01,"layout":"{layout}"}}}}"#)).unwrap();
    }
    // a closed ring passes, an output that is not finite is refused by name
    let ring = r#"{"robot":"ameboid","hinges":8,"angles":[0,0,0,0,0,0,0,0],"rates":[0.1,-0.1,0.1,-0.1,0.1,-0.1,0.1,-0.1]}"#;
    let mut out = probe_json(ring).unwrap();
    out.ensure_finite().unwrap();
    out.pressure_at_nodes[3] = f64::NAN;
    expect_err("NaN pressure", out.ensure_finite(), "pressure_at_nodes[3]");
}

#[test]
fn ppo_configs_refuse_unknown_fields_and_absurd_sizes() {
    let env = LowEnvConfig::new(Topology::Flagellar, 3, Skill::Propel);
    let build = |ppo: Value| -> chemoswim::Result<LowTrainer> {
        let ppo: PpoConfig =
            serde_json::from_value(ppo).map_err(|e| chemoswim::Error::Parse(e.to_string()))?;
        LowTrainer::new(TrainConfig { env, ppo })
    };
    for (ppo, needle) in [
        (json!({"num_env": 2}), "unknown field `num_env`"),
        (json!({"hidden": [200000, 200000]}), "hidden[0] is 200000"),
        (
            json!({"steps_per_env": 1_000_000_000_000u64}),
            "steps_per_env must be at most",
        ),
        (json!({"num_envs": 1_000_000}), "num_envs must be at most"),
        (
            json!({"update_epochs": 1_000_000_000}),
            "update_epochs must be at most",
        ),
        (json!({"hidden": vec![8; 40]}), "hidden (number of layers)"),
        (
            json!({"num_envs": 1024, "steps_per_env": 1 << 20}),
            "num_envs * steps_per_env",
        ),
        (
            json!({"hidden": [4096, 4096, 4096], "num_envs": 64, "steps_per_env": 4096}),
            "GiB",
        ),
        (
            json!({"hidden": [2048, 2048], "num_envs": 8, "steps_per_env": 1024, "update_epochs": 100}),
            "one update would take",
        ),
        (json!({"learning_rate": 1e300}), "learning_rate must be in"),
        (json!({"init_log_std": 500}), "init_log_std"),
    ] {
        expect_err(&ppo.to_string(), build(ppo.clone()), needle);
    }
    // the bounds leave this crate's own settings alone
    build(small_ppo()).unwrap();
    let shipped: PpoConfig =
        serde_json::from_str(include_str!("../assets/ppo/high-channel.json")).unwrap();
    shipped.validate().unwrap();
    shipped
        .check_size(26, chemoswim::rl::env::ActionSpace::Discrete(3))
        .unwrap();
}

#[test]
fn edited_checkpoints_are_refused_not_panicking() {
    let t = small_trainer();
    let good: Value = serde_json::from_str(&t.checkpoint_json().unwrap()).unwrap();
    LowTrainer::from_checkpoint_json(&good.to_string()).unwrap();
    // the PPO checkpoint is a nested object (version 2)
    let inner = |f: Edit| -> Edit { Box::new(move |v: &mut Value| f(&mut v["ppo"])) };
    let cases: Vec<(Edit, &str)> = vec![
        // the environment count of the run, alone or with a matching list of environments
        (
            Box::new(|v| v["config"]["ppo"]["num_envs"] = 3.into()),
            "config.ppo disagrees",
        ),
        (
            Box::new(|v| {
                v["config"]["ppo"]["num_envs"] = 3.into();
                let e = v["envs"][0].clone();
                v["envs"].as_array_mut().unwrap().push(e);
            }),
            "config.ppo disagrees",
        ),
        (
            Box::new(|v| v["envs"].as_array_mut().unwrap().truncate(1)),
            "saved environments",
        ),
        // the learner's own config, consistently edited inside it
        (
            inner(Box::new(|p| {
                p["config"]["num_envs"] = 3.into();
                let r = p["env_rngs"][0].clone();
                p["env_rngs"].as_array_mut().unwrap().push(r);
            })),
            "config.ppo disagrees",
        ),
        (
            Box::new(|v| v["config"]["env"]["hinges"] = 4.into()),
            "observes",
        ),
        (
            Box::new(|v| v["config"]["ppo"]["hidden"] = json!([200000])),
            "hidden[0]",
        ),
        (
            Box::new(|v| v["config"]["ppo"]["stesp_per_env"] = 8.into()),
            "unknown field",
        ),
        (
            Box::new(|v| v["config"]["env"]["lamda"] = 1.into()),
            "unknown field",
        ),
        (Box::new(|v| v["extra"] = 1.into()), "unknown field"),
        (
            Box::new(|v| v["envs"][0]["swimmer"]["origin"] = json!([1e308, 0.0])),
            "state.origin",
        ),
        (
            Box::new(|v| v["envs"][0]["swimmer"]["angle"] = json!(1e300)),
            "state.angle",
        ),
        (
            Box::new(|v| v["envs"][1]["swimmer"]["theta"] = json!([0.0, 0.0])),
            "envs[1]",
        ),
        (
            Box::new(|v| v["envs"][0]["swimmer"]["spin"] = 0.into()),
            "unknown field",
        ),
        (
            inner(Box::new(|p| p["policy"]["obs_norm"]["bogus"] = 1.into())),
            "unknown field",
        ),
        (
            inner(Box::new(|p| p["adam_actor"]["m"] = json!([]))),
            "adam_actor",
        ),
        (
            inner(Box::new(|p| {
                p["policy"]["obs_norm"]["var"] = json!([0.0, 0.0, 0.0]);
                p["policy"]["obs_norm"]["epsilon"] = 0.into();
                p["policy"]["obs_norm"]["count"] = 5.into();
            })),
            "zero variance",
        ),
        // the nesting and the tags of the format
        (
            Box::new(|v| v["ppo"] = v["ppo"].to_string().into()),
            "ppo must be a JSON object",
        ),
        (
            Box::new(|v| {
                v["version"] = 1.into();
            }),
            "ppo must be a JSON string in version 1",
        ),
        (
            Box::new(|v| {
                v["version"] = 1.into();
                v["ppo"] = "{not json".into();
            }),
            "ppo (version 1: JSON text)",
        ),
        (
            Box::new(|v| v["ppo"] = json!([])),
            "ppo must be a JSON object",
        ),
        (
            Box::new(|v| v["ppo"] = json!({})),
            "checkpoint.ppo: missing string field \"format\"",
        ),
        (
            Box::new(|v| {
                v.as_object_mut().unwrap().remove("ppo");
            }),
            "missing field `ppo`",
        ),
        (
            inner(Box::new(|p| p["policy"]["version"] = 9.into())),
            "checkpoint.ppo.policy: unsupported version 9",
        ),
        (Box::new(|v| v["version"] = 3.into()), "version 1 or 2, got"),
        (
            Box::new(|v| v["version"] = "2".into()),
            "version 1 or 2, got",
        ),
        (
            Box::new(|v| v["version"] = json!(-1)),
            "version 1 or 2, got",
        ),
        (
            Box::new(|v| {
                v.as_object_mut().unwrap().remove("version");
            }),
            "missing field `version`",
        ),
        (Box::new(|v| v["format"] = 5.into()), "format is 5"),
    ];
    for (i, (edit, needle)) in cases.into_iter().enumerate() {
        let mut v = good.clone();
        edit(&mut v);
        let r = std::panic::catch_unwind(|| LowTrainer::from_checkpoint_json(&v.to_string()))
            .unwrap_or_else(|_| panic!("case {i} ({needle}) panicked"));
        expect_err(&format!("case {i}"), r, needle);
    }
}

#[test]
fn policies_refuse_inconsistent_meta_zero_variance_and_huge_sizes() {
    let good: Value = serde_json::from_str(
        &small_trainer()
            .policy_json(json!({"robot": "flagellar", "hinges": 3}))
            .unwrap(),
    )
    .unwrap();
    Policy::from_json(&good.to_string()).unwrap();
    let cases: Vec<(Edit, &str)> = vec![
        (
            Box::new(|v| v["meta"]["hinges"] = 9.into()),
            "meta.hinges is 9",
        ),
        (
            Box::new(|v| v["meta"]["hinges"] = "three".into()),
            "meta.hinges",
        ),
        (Box::new(|v| v["obs_nrom"] = Value::Null), "unknown field"),
        (
            Box::new(|v| v["actor"]["layers"][0]["scale"] = 1.into()),
            "unknown field",
        ),
        (
            Box::new(|v| {
                v["obs_norm"]["var"] = json!([0.0, 1.0, 1.0]);
                v["obs_norm"]["epsilon"] = 0.into();
            }),
            "obs_norm.var[0] + obs_norm.epsilon is 0",
        ),
        (
            Box::new(|v| v["observation_size"] = json!(1_000_000_000_000u64)),
            "expected 1000000000000",
        ),
        (
            Box::new(|v| v["hidden"] = json!([1_000_000_000_000u64])),
            "expected 1000000000000",
        ),
    ];
    for (edit, needle) in cases {
        let mut v = good.clone();
        edit(&mut v);
        let e = Policy::from_json(&v.to_string()).unwrap_err().to_string();
        assert!(e.contains(needle), "expected {needle:?} in {e:?}");
    }
}

#[test]
fn scenes_refuse_unknown_fields_extreme_numbers_and_runaway_steps() {
    let base = serde_json::to_value(SceneConfig::free(Topology::Flagellar, 3)).unwrap();
    let build = |edit: &dyn Fn(&mut Value)| -> chemoswim::Result<Simulation> {
        let mut v = base.clone();
        edit(&mut v);
        Simulation::new(SceneConfig::from_json(&v.to_string())?)
    };
    for (edit, needle) in [
        (
            Box::new(|v: &mut Value| {
                v["flow"] = json!({"cellular_vortex": {"strength": 1e308, "cell": 1.0}})
            }) as Edit,
            "vortex strength",
        ),
        (
            Box::new(|v| {
                v["flow"] = json!({"cellular_vortex": {"strength": 0.1, "cell": 1.0, "speed": 1}})
            }),
            "unknown field `speed`",
        ),
        (Box::new(|v| v["start"] = json!([1e308, 0.0])), "start[0]"),
        (
            Box::new(|v| v["sources"] = json!([{"position": [1e300, 0], "strength": 1}])),
            "source position",
        ),
        (
            Box::new(|v| v["sources"] = json!([{"position": [0, 0], "strength": 1, "colour": 1}])),
            "unknown field `colour`",
        ),
        (
            Box::new(
                |v| v["discretization"] = json!({"force_points_per_link": 2, "quadrature_points_per_link": 4, "epsilon": 0.01, "x": 1}),
            ),
            "unknown field `x`",
        ),
        (
            Box::new(|v| v["chanel_gap"] = json!(0.3)),
            "unknown field `chanel_gap`",
        ),
    ] {
        expect_err(needle, build(&*edit), needle);
    }
    let mut sim = build(&|_| {}).unwrap();
    expect_err("qd", sim.set_param("uv", 1e308), "vortex strength");
    expect_err("source", sim.set_source(0, 0.0, 0.0, 1.0), "out of range");
    // a robot carried past the coordinate bound by a strong flow: the step fails and is undone
    let mut sim = build(&|v| {
        v["start"] = json!([999_900.0, 0.0]);
        v["flow"] = json!({"cellular_vortex": {"strength": 1000.0, "cell": 400_000.0}});
    })
    .unwrap();
    let before = sim.metrics();
    expect_err("runaway", sim.step(1), "runaway state");
    let after = sim.metrics();
    assert_eq!(before.centroid, after.centroid);
    assert_eq!(before.steps, after.steps);
    let mut nodes = Vec::new();
    sim.nodes(&mut nodes);
    assert!(nodes.iter().all(|x| x.is_finite()));
}

fn assert_clean_error(what: &str, (code, _, err): (i32, String, String), needle: &str) {
    assert_eq!(code, 2, "{what}: exit {code}, stderr {err}");
    assert!(!err.contains("panicked"), "{what}: {err}");
    assert!(
        err.contains(needle),
        "{what}: expected {needle:?} in {err:?}"
    );
}

#[test]
fn cli_file_inputs_give_clean_errors() {
    let dir = std::env::temp_dir().join(format!("chemoswim-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = |n: &str| dir.join(n).to_string_lossy().into_owned();
    // probe on stdin
    assert_clean_error(
        "probe misspelt",
        cli(
            &["probe"],
            r#"{"robot":"flagellar","hinges":3,"angles":[0,0,0],"rates":[1,0,0],"backround":null}"#,
        ),
        "unknown field `backround`",
    );
    assert_clean_error(
        "probe open ring",
        cli(
            &["probe"],
            r#"{"robot":"ameboid","hinges":8,"angles":[0.5,0,0,0,0,0,0,0],"rates":[0,0,0,0,0,0,0,0]}"#,
        ),
        "does not close",
    );
    // --ppo FILE
    std::fs::write(path("bad-ppo.json"), r#"{"hidden": [200000, 200000]}"#).unwrap();
    std::fs::write(path("typo-ppo.json"), r#"{"num_env": 2}"#).unwrap();
    std::fs::write(path("small-ppo.json"), small_ppo().to_string()).unwrap();
    let run = path("run");
    for (file, needle) in [
        ("bad-ppo.json", "hidden[0]"),
        ("typo-ppo.json", "unknown field `num_env`"),
    ] {
        let f = path(file);
        assert_clean_error(
            file,
            cli(
                &[
                    "train",
                    "low",
                    "--robot",
                    "flagellar",
                    "--hinges",
                    "3",
                    "--iterations",
                    "1",
                    "--out",
                    &run,
                    "--ppo",
                    &f,
                ],
                "",
            ),
            needle,
        );
    }
    // a checkpoint edited before --resume
    let small = path("small-ppo.json");
    let (code, _, err) = cli(
        &[
            "train",
            "low",
            "--robot",
            "flagellar",
            "--hinges",
            "3",
            "--iterations",
            "1",
            "--out",
            &run,
            "--ppo",
            &small,
        ],
        "",
    );
    assert_eq!(code, 0, "{err}");
    let ckpt = dir.join("run").join("checkpoint.json");
    let good: Value = serde_json::from_str(&std::fs::read_to_string(&ckpt).unwrap()).unwrap();
    for (edit, needle) in [
        (
            Box::new(|v: &mut Value| {
                v["config"]["ppo"]["num_envs"] = 3.into();
                let e = v["envs"][0].clone();
                v["envs"].as_array_mut().unwrap().push(e);
            }) as Edit,
            "config.ppo disagrees",
        ),
        (
            Box::new(|v| v["envs"][0]["swimmer"]["origin"] = json!([1e308, 0.0])),
            "state.origin",
        ),
    ] {
        let mut v = good.clone();
        edit(&mut v);
        std::fs::write(&ckpt, v.to_string()).unwrap();
        assert_clean_error(
            needle,
            cli(
                &[
                    "train",
                    "low",
                    "--robot",
                    "flagellar",
                    "--hinges",
                    "3",
                    "--iterations",
                    "2",
                    "--out",
                    &run,
                    "--resume",
                ],
                "",
            ),
            needle,
        );
    }
    // --policy FILE whose normaliser has zero variance, or whose meta contradicts its layers
    let policy: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("run").join("policy.json")).unwrap(),
    )
    .unwrap();
    for (edit, needle) in [
        (
            Box::new(|v: &mut Value| {
                v["obs_norm"]["var"] = json!([0.0, 0.0, 0.0]);
                v["obs_norm"]["epsilon"] = 0.into();
            }) as Edit,
            "zero variance",
        ),
        (
            Box::new(|v| v["meta"]["hinges"] = 9.into()),
            "meta.hinges is 9",
        ),
    ] {
        let mut v = policy.clone();
        edit(&mut v);
        let f = path("edited-policy.json");
        std::fs::write(&f, v.to_string()).unwrap();
        assert_clean_error(
            needle,
            cli(
                &[
                    "eval",
                    "low",
                    "--robot",
                    "flagellar",
                    "--hinges",
                    "3",
                    "--primitive",
                    "F",
                    "--policy",
                    &f,
                    "--steps",
                    "10",
                ],
                "",
            ),
            needle,
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
