//! The CLI's fidelity options: `--layout` on every command that runs the robots, the
//! discretisation overrides and the trace of `eval low`, the ring's `--ring-box` (on `eval low`,
//! `eval high`, `train high` and `repro`), Fig. 5's count of the trials that never left their
//! start cell, and `repro --figure higher` (the learned adjustment against the coarse pick alone).
#![allow(clippy::disallowed_methods)] // test inputs and references, not the library's numerics

mod common;
use chemoswim::control::deformation;
use chemoswim::Topology;
use common::{run, temp, tiny_ppo};
use serde_json::Value;

/// The provenance, policy and checkpoint a training run wrote to `out`.
fn run_records(out: &std::path::Path) -> [Value; 3] {
    ["provenance.json", "policy.json", "checkpoint.json"]
        .map(|f| json(&std::fs::read_to_string(out.join(f)).unwrap()))
}

/// `eval low` of the shipped N = 9 chain.
const EVAL_CHAIN: [&str; 6] = ["eval", "low", "--robot", "flagellar", "--hinges", "9"];

fn json(out: &str) -> Value {
    serde_json::from_str(out).unwrap_or_else(|e| panic!("{e}: {out}"))
}

#[test]
fn simulate_in_the_nodes_layout_gives_the_lab_sine_speed() {
    let sine = |layout: &str| {
        let (code, out, err) = run(
            &[
                "simulate", "--gait", "sine", "--layout", layout, "--nf", "4", "--nq", "8",
                "--json",
            ],
            "",
        );
        assert_eq!(code, 0, "{err}");
        json(&out)
    };
    let nodes = sine("nodes");
    // lab/layout/README.md: 0.01261 (docs/model.md: 0.0126, the authors' code 0.0126)
    let u = nodes["mean_speed"].as_f64().unwrap();
    assert_eq!(format!("{u:.4}"), "0.0126", "{nodes}");
    assert_eq!(nodes["discretization"]["layout"], "nodes");
    let centres = sine("centres");
    let c = centres["mean_speed"].as_f64().unwrap();
    assert_eq!(format!("{c:.4}"), "0.0313", "{centres}");
    // the default layout is not written, as in every discretisation JSON
    assert!(centres["discretization"].get("layout").is_none());
}

#[test]
fn a_bad_layout_is_refused_with_the_values_listed() {
    let o = temp("bad-layout");
    let o = o.to_str().unwrap();
    let robot = ["--robot", "ameboid", "--hinges", "20"];
    let cases: Vec<Vec<&str>> = vec![
        vec!["simulate"],
        [&["eval", "low"][..], &robot].concat(),
        [&["eval", "high"][..], &robot].concat(),
        [&["train", "low"][..], &robot, &["--out", o]].concat(),
        [&["train", "high"][..], &robot, &["--out", o]].concat(),
        vec!["repro", "--out", o],
    ];
    for base in cases {
        let args = [&base[..], &["--layout", "vertices"]].concat();
        let (code, _, err) = run(&args, "");
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(
            err.contains("invalid value 'vertices' for '--layout <LAYOUT>'")
                && err.contains("[possible values: centres, nodes]"),
            "{args:?}: {err}"
        );
        // and --help lists them
        let help = [&base[..], &["--help"]].concat();
        let (code, out, _) = run(&help, "");
        assert_eq!(code, 0);
        assert!(
            out.contains("--layout") && out.contains("nodes"),
            "{help:?}"
        );
    }
}

/// `eval low` of the shipped primitive with `extra` arguments, as JSON.
fn eval_low(robot: &str, hinges: &str, primitive: &str, extra: &[&str]) -> Value {
    let args = [
        &[
            "eval",
            "low",
            "--robot",
            robot,
            "--hinges",
            hinges,
            "--primitive",
            primitive,
            "--steps",
            "100",
            "--json",
        ][..],
        extra,
    ]
    .concat();
    let (code, out, err) = run(&args, "");
    assert_eq!(code, 0, "{args:?}: {err}");
    json(&out)
}

#[test]
fn eval_low_runs_in_the_layout_and_discretisation_asked_for() {
    for (robot, hinges, primitive) in [("flagellar", "9", "F"), ("ameboid", "20", "1")] {
        let default = eval_low(robot, hinges, primitive, &[]);
        let named = eval_low(robot, hinges, primitive, &["--layout", "centres"]);
        assert_eq!(default, named, "centres is the default");
        let nodes = eval_low(robot, hinges, primitive, &["--layout", "nodes"]);
        assert_eq!(nodes["discretization"]["layout"], "nodes");
        let (a, b) = (
            default["forward_speed"].as_f64().unwrap(),
            nodes["forward_speed"].as_f64().unwrap(),
        );
        assert!((a - b).abs() > 1e-4 * a.abs(), "{robot}: {a} vs {b}");
        // the authors' 4/8 in their layout
        let authors = eval_low(
            robot,
            hinges,
            primitive,
            &["--layout", "nodes", "--nf", "4", "--nq", "8"],
        );
        let d = &authors["discretization"];
        assert_eq!(
            (
                &d["force_points_per_link"],
                &d["quadrature_points_per_link"]
            ),
            (&Value::from(4), &Value::from(8))
        );
        // --nf alone takes its default n_q (the smallest multiple with a spacing of at most eps)
        let refined = eval_low(robot, hinges, primitive, &["--nf", "8"]);
        let d = &refined["discretization"];
        let nq = d["quadrature_points_per_link"].as_u64().unwrap();
        assert!(nq % 8 == 0 && nq >= 40 / if robot == "ameboid" { 2 } else { 1 });
    }
}

#[test]
fn eval_low_refuses_a_bad_discretisation() {
    let base = EVAL_CHAIN;
    for (args, needle) in [
        (
            vec!["--nq", "10"],
            "--nq, --eps): quadrature_points_per_link (10) must be a positive multiple of force_points_per_link (4)",
        ),
        (vec!["--nf", "3", "--nq", "8"], "positive multiple"),
        (
            vec!["--eps", "0"],
            "invalid value '0' for '--eps <EPS>': must be a finite number > 0",
        ),
        (vec!["--nf", "0"], "invalid value '0' for '--nf <NF>'"),
        (vec!["--nf", "5000"], "exceed the limit"),
    ] {
        let all = [&base[..], &args].concat();
        let (code, _, err) = run(&all, "");
        assert_eq!(code, 2, "{all:?}: {err}");
        assert!(err.contains(needle), "{all:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1 + 2 * err.contains("For more") as usize);
    }
}

/// Reads a trace CSV: the header and the rows.
fn read_trace(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn the_trace_has_every_node_at_every_step_and_gives_the_deformation_reported() {
    let dir = temp("trace");
    for (topology, robot, hinges, primitive, polarity, nodes) in [
        (Topology::Flagellar, "flagellar", "9", "F", 0, 11),
        (Topology::Ameboid, "ameboid", "20", "3", 2, 20),
    ] {
        let path = dir.join(format!("{robot}.csv"));
        let r = eval_low(
            robot,
            hinges,
            primitive,
            &["--trace", path.to_str().unwrap()],
        );
        let (header, rows) = read_trace(&path);
        assert_eq!(header.len(), 1 + 2 * nodes);
        assert_eq!(
            (&header[0][..], &header[1][..], &header[2][..]),
            ("t", "x0", "y0")
        );
        assert_eq!(header.last().unwrap(), &format!("y{}", nodes - 1));
        // t = 0 and after each of the 100 steps, dt = 0.2 apart
        assert_eq!(rows.len(), 101);
        for (k, row) in rows.iter().enumerate() {
            assert_eq!(row.len(), header.len());
            assert!(
                (row[0] - 0.2 * k as f64).abs() < 1e-9,
                "row {k}: t = {}",
                row[0]
            );
        }
        // links of length 1/links in the world frame
        let links = if robot == "ameboid" { 20 } else { 10 };
        let last = rows.last().unwrap();
        let (a, b) = ([last[1], last[2]], [last[3], last[4]]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        assert!((len - 1.0 / links as f64).abs() < 1e-9, "{len}");
        // the library function on the measured window of the trace gives the reported figures
        let frames: Vec<Vec<[f64; 2]>> = rows
            .iter()
            .map(|r| (0..nodes).map(|j| [r[1 + 2 * j], r[2 + 2 * j]]).collect())
            .collect();
        let start = r["window_start"].as_u64().unwrap() as usize;
        let d = deformation(topology, &frames[start..], polarity).unwrap();
        let along = r["deformation_along"].as_f64().unwrap();
        let across = r["deformation_across"].as_f64().unwrap();
        assert!((d.along - along).abs() < 1e-12, "{d:?} vs {along}");
        assert!((d.across - across).abs() < 1e-12, "{d:?} vs {across}");
        assert!(along > 0.0 && across > 0.0);
        if topology == Topology::Flagellar {
            // the chain's gait is a transverse wave
            assert!(across > 1.5 * along, "{r}");
        }
    }
    // a trace that cannot be written is a runtime failure
    let bad = dir.join("no/such/folder/t.csv");
    let trace = ["--steps", "5", "--trace", bad.to_str().unwrap()];
    let (code, _, err) = run(&[&EVAL_CHAIN[..], &trace].concat(), "");
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("--trace"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn training_records_the_layout_and_the_ring_box_and_eval_runs_the_policy_so() {
    let dir = temp("train");
    let ppo = tiny_ppo(&dir);
    let out = dir.join("ring");
    let o = out.to_str().unwrap();
    let ring = [
        "train",
        "low",
        "--robot",
        "ameboid",
        "--hinges",
        "8",
        "--ring-box",
        "hinge",
    ];
    let first = [
        "--iterations",
        "1",
        "--layout",
        "nodes",
        "--ppo",
        &ppo,
        "--out",
        o,
    ];
    let (code, _, err) = run(&[&ring[..], &first].concat(), "");
    assert_eq!(code, 0, "{err}");
    let [provenance, policy, checkpoint] = run_records(&out);
    for meta in [&provenance, &policy["meta"]] {
        assert_eq!(meta["layout"], "nodes", "{meta}");
        assert_eq!(meta["ring_box"], "hinge", "{meta}");
    }
    assert_eq!(checkpoint["config"]["env"]["layout"], "nodes");
    assert_eq!(checkpoint["config"]["env"]["ring_box"], "hinge");
    // the policy inside the checkpoint runs in its box when lifted out
    assert_eq!(
        checkpoint["ppo"]["policy"]["meta"]["ring_box"], "hinge",
        "{}",
        checkpoint["ppo"]["policy"]["meta"]
    );
    // a resumed run with another layout is refused
    let again = ["--iterations", "2", "--resume", "--out", o];
    let (code, _, err) = run(&[&ring[..], &again].concat(), "");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("layout"), "{err}");
    // the policy runs in its box by default, in either layout, and in the link box when asked
    let file = out.join("policy.json");
    let f = file.to_str().unwrap();
    let trained = eval_low("ameboid", "8", "1", &["--policy", f]);
    assert!(
        trained["discretization"].get("layout").is_none(),
        "eval runs in centres unless told: {trained}"
    );
    let nodes = eval_low("ameboid", "8", "1", &["--policy", f, "--layout", "nodes"]);
    assert_eq!(nodes["discretization"]["layout"], "nodes");
    let hinge = eval_low("ameboid", "8", "1", &["--policy", f, "--ring-box", "hinge"]);
    assert_eq!(hinge, trained, "the policy's own box is the default");
    eval_low("ameboid", "8", "1", &["--policy", f, "--ring-box", "link"]);
    // a bad box is clap's usage error, listing the boxes
    let (code, _, err) = run(
        &[&ring[..6], &["--ring-box", "hinges", "--out", o]].concat(),
        "",
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("[possible values: link, hinge]"), "{err}");
    // the chain has no ring box
    let (code, _, err) = run(&[&EVAL_CHAIN[..], &["--ring-box", "hinge"]].concat(), "");
    assert_eq!(code, 2);
    assert!(err.contains("--ring-box is the ameboid robot's"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `train low --box-scale` trains the chain in its scaled boxes: recorded in the provenance, the
/// policy's meta and the checkpoint; a resume with another scale is refused; `eval low` runs the
/// policy in its box; bad scales are usage errors naming the option.
#[test]
fn training_records_the_box_scale_and_eval_runs_the_policy_in_it() {
    let dir = temp("box-scale");
    let ppo = tiny_ppo(&dir);
    let out = dir.join("slow");
    let o = out.to_str().unwrap();
    let chain = ["train", "low", "--robot", "flagellar", "--hinges", "4"];
    let first = [
        "--box-scale",
        "0.4",
        "--iterations",
        "1",
        "--ppo",
        &ppo,
        "--out",
        o,
    ];
    let (code, _, err) = run(&[&chain[..], &first].concat(), "");
    assert_eq!(code, 0, "{err}");
    let [provenance, policy, checkpoint] = run_records(&out);
    for meta in [&provenance, &policy["meta"]] {
        assert_eq!(meta["box_scale"], 0.4, "{meta}");
    }
    assert_eq!(checkpoint["config"]["env"]["box_scale"], 0.4);
    let again = [
        "--box-scale",
        "0.5",
        "--iterations",
        "2",
        "--resume",
        "--out",
        o,
    ];
    let (code, _, err) = run(&[&chain[..], &again].concat(), "");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("box_scale"), "{err}");
    // eval low runs a policy in its box: the shipped gait, recorded as trained at 0.4, is held
    // inside that bound (its strokes beyond it rejected), while as shipped it turns hinges well
    // beyond it
    let max_hinge = |policy: &std::path::Path| {
        let trace = dir.join("trace.csv");
        let (p, t) = (policy.to_str().unwrap(), trace.to_str().unwrap());
        let report = eval_low("flagellar", "9", "F", &["--policy", p, "--trace", t]);
        let (_, rows) = read_trace(&trace);
        let mut worst: f64 = 0.0;
        for row in &rows {
            let nodes: Vec<[f64; 2]> = row[1..].chunks(2).map(|c| [c[0], c[1]]).collect();
            for w in nodes.windows(3) {
                let a = (w[1][1] - w[0][1]).atan2(w[1][0] - w[0][0]);
                let b = (w[2][1] - w[1][1]).atan2(w[2][0] - w[1][0]);
                let turn = b - a;
                let tau = 2.0 * std::f64::consts::PI;
                worst = worst.max((turn - (turn / tau).round() * tau).abs());
            }
        }
        (worst, report["rejected_steps"].as_u64().unwrap())
    };
    let mut shipped = json(
        &chemoswim::control::pretrained::load("flagellar9-propel")
            .unwrap()
            .to_json()
            .unwrap(),
    );
    let file = dir.join("shipped.json");
    std::fs::write(&file, shipped.to_string()).unwrap();
    let full = max_hinge(&file);
    shipped["meta"]["box_scale"] = 0.4.into();
    std::fs::write(&file, shipped.to_string()).unwrap();
    let small = max_hinge(&file);
    let bound = 0.4 * 2.0 * std::f64::consts::PI / 10.0;
    assert!(full.0 > 1.5 * bound, "shipped gait: {full:?}");
    assert!(
        small.0 <= bound + 1e-9 && small.1 > 0,
        "largest hinge angle and rejected steps {small:?} in the box of {bound}"
    );
    for (bad, says) in [
        ("2", "box_scale must be in [0.05, 1]"),
        ("0", "box_scale must be in [0.05, 1]"),
        ("nan", "must be a finite number"),
    ] {
        let (code, _, err) = run(
            &[&chain[..], &["--box-scale", bad, "--out", o]].concat(),
            "",
        );
        assert_eq!(code, 2, "{err}");
        assert!(
            err.contains("--box-scale") && err.contains(says),
            "{bad}: {err}"
        );
    }
    let ring = ["train", "low", "--robot", "ameboid", "--hinges", "8"];
    let (code, _, err) = run(
        &[&ring[..], &["--box-scale", "0.5", "--out", o]].concat(),
        "",
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("box_scale is the chain's"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `train low --nf --nq` trains in the point counts asked for (the authors' 4/8 with `--layout
/// nodes`): recorded in the provenance, the policy's meta and the checkpoint; a resume with other
/// counts is refused, and a bad combination is a usage error naming the options.
#[test]
fn training_in_the_authors_discretisation_records_the_point_counts() {
    let dir = temp("train48");
    let ppo = tiny_ppo(&dir);
    let out = dir.join("chain");
    let o = out.to_str().unwrap();
    let chain = ["train", "low", "--robot", "flagellar", "--hinges", "9"];
    let counts = ["--layout", "nodes", "--nf", "4", "--nq", "8"];
    let first = ["--iterations", "1", "--ppo", &ppo, "--out", o];
    let (code, _, err) = run(&[&chain[..], &counts, &first].concat(), "");
    assert_eq!(code, 0, "{err}");
    let [provenance, policy, checkpoint] = run_records(&out);
    for meta in [&provenance, &policy["meta"], &checkpoint["config"]["env"]] {
        assert_eq!(meta["layout"], "nodes", "{meta}");
        assert_eq!(meta["force_points_per_link"], 4, "{meta}");
        assert_eq!(meta["quadrature_points_per_link"], 8, "{meta}");
    }
    // a resume with other counts is refused, naming the setting
    let again = [
        "--layout",
        "nodes",
        "--nf",
        "4",
        "--nq",
        "40",
        "--iterations",
        "2",
        "--resume",
        "--out",
        o,
    ];
    let (code, _, err) = run(&[&chain[..], &again].concat(), "");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("quadrature_points_per_link"), "{err}");
    // counts that do not fit are refused before anything runs
    let bad = ["--nf", "4", "--nq", "10", "--iterations", "1", "--out", o];
    let (code, _, err) = run(&[&chain[..], &bad].concat(), "");
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--nf / --nq") && err.contains("multiple"),
        "{err}"
    );
    assert!(!err.contains("invalid input: invalid input"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn eval_high_train_high_and_repro_run_the_ring_in_the_box_asked_for() {
    let dir = temp("ring-box-high");
    let ring = ["--robot", "ameboid", "--hinges", "20"];
    let chain = ["--robot", "flagellar", "--hinges", "9"];
    // eval high: the config records the box, and the trial runs in it (the shipped primitives
    // were trained in the hinge box, the default; to t = 100, long enough for the box to bite)
    let eval = |robot: &[&str], extra: &[&str]| {
        let quick = ["--trials", "1", "--max-time", "100", "--json"];
        run(&[&["eval", "high"][..], robot, &quick, extra].concat(), "")
    };
    let trial = |extra: &[&str]| {
        let (code, out, err) = eval(&ring, extra);
        assert_eq!(code, 0, "{extra:?}: {err}");
        json(&out)
    };
    let (default, link, hinge) = (
        trial(&[]),
        trial(&["--ring-box", "link"]),
        trial(&["--ring-box", "hinge"]),
    );
    assert!(default["config"].get("ring_box").is_none(), "{default}");
    assert_eq!(link["config"]["ring_box"], "link");
    assert_eq!(hinge["config"]["ring_box"], "hinge");
    assert_eq!(
        hinge["trials"], default["trials"],
        "the primitives' own box is the default"
    );
    assert_ne!(
        link["trials"][0]["path_length"], default["trials"][0]["path_length"],
        "the link box reaches the trial"
    );
    // train high: the environment and the provenance record it
    let ppo = tiny_ppo(&dir);
    let out = dir.join("high");
    let o = out.to_str().unwrap();
    let train = |robot: &[&str], o: &str| {
        let opts = [
            "--ring-box",
            "hinge",
            "--iterations",
            "1",
            "--ppo",
            &ppo,
            "--out",
            o,
        ];
        run(&[&["train", "high"][..], robot, &opts].concat(), "")
    };
    let (code, _, err) = train(&ring, o);
    assert_eq!(code, 0, "{err}");
    let checkpoint = json(&std::fs::read_to_string(out.join("checkpoint.json")).unwrap());
    assert_eq!(checkpoint["config"]["env"]["ring_box"], "hinge");
    let provenance = json(&std::fs::read_to_string(out.join("provenance.json")).unwrap());
    assert_eq!(provenance["ring_box"], "hinge", "{provenance}");
    // repro: Fig. 2's ring speed is measured in the box, and the report's command says so
    let report = |extra: &[&str], name: &str| {
        let out = dir.join(name);
        let args = ["repro", "--figure", "2", "--robot", "ameboid", "--out"];
        let (code, _, err) = run(&[&args[..], &[out.to_str().unwrap()], extra].concat(), "");
        assert_eq!(code, 0, "{err}");
        std::fs::read_to_string(out.join("README.md")).unwrap()
    };
    let (plain, boxed) = (
        report(&[], "plain"),
        report(&["--ring-box", "link"], "link"),
    );
    assert!(boxed.contains("--ring-box link"), "{boxed}");
    assert!(!plain.contains("--ring-box"), "{plain}");
    let speed = |r: &str| {
        r.lines()
            .find(|l| l.contains("forward speed U"))
            .unwrap_or_else(|| panic!("no speed row: {r}"))
            .to_string()
    };
    assert_ne!(speed(&plain), speed(&boxed));
    // the chain has no ring box: every command refuses it by name, before running anything
    let refused = |(code, _, err): (i32, String, String)| {
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("--ring-box is the ameboid robot's"), "{err}");
    };
    refused(eval(&chain, &["--ring-box", "hinge"]));
    refused(train(&chain, dir.join("chain").to_str().unwrap()));
    assert!(!dir.join("chain").join("checkpoint.json").exists());
    let repro_chain = dir.join("repro-chain");
    refused(run(
        &[
            "repro",
            "--figure",
            "2",
            "--robot",
            "flagellar",
            "--ring-box",
            "link",
            "--out",
            repro_chain.to_str().unwrap(),
        ],
        "",
    ));
    assert!(!repro_chain.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_stop_barrier_is_recorded_and_a_bad_margin_is_refused_by_name() {
    let dir = temp("barrier");
    let ppo = tiny_ppo(&dir);
    let out = dir.join("ring");
    let o = out.to_str().unwrap();
    let ring = ["train", "low", "--robot", "ameboid", "--hinges", "6"];
    let hinge = ["--ring-box", "hinge", "--stop-penalty", "1"];
    let first = ["--iterations", "1", "--ppo", &ppo, "--out", o];
    let (code, _, err) = run(&[&ring[..], &hinge, &first].concat(), "");
    assert_eq!(code, 0, "{err}");
    let policy = json(&std::fs::read_to_string(out.join("policy.json")).unwrap());
    let checkpoint = json(&std::fs::read_to_string(out.join("checkpoint.json")).unwrap());
    let env = &checkpoint["config"]["env"];
    assert_eq!(policy["meta"]["stop_penalty"], 1.0, "{policy}");
    assert_eq!(policy["meta"]["stop_margin"], 0.75);
    // the checkpoint's environment has the penalty; its default margin is not written out
    assert_eq!(env["stop_penalty"], 1.0, "{env}");
    assert!(env.get("stop_margin").is_none(), "{env}");
    let bad = [
        "--stop-penalty",
        "1",
        "--stop-margin",
        "1.5",
        "--iterations",
        "1",
        "--out",
        o,
    ];
    let (code, _, err) = run(&[&ring[..], &bad].concat(), "");
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--stop-margin") && err.contains("[0, 1)"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `eval high --json` of one trial of the shipped chain to t = 10, with `extra` options.
fn eval_high_short(extra: &[&str]) -> (i32, String, String) {
    let base = [
        "eval",
        "high",
        "--robot",
        "flagellar",
        "--hinges",
        "9",
        "--trials",
        "1",
        "--max-time",
        "10",
        "--json",
    ];
    run(&[&base[..], extra].concat(), "")
}

#[test]
fn eval_high_and_repro_run_in_the_layout_and_say_so() {
    let dir = temp("high");
    let trial = |layout: &str| {
        let (code, out, err) = eval_high_short(&["--layout", layout]);
        assert_eq!(code, 0, "{err}");
        json(&out)
    };
    let (c, n) = (trial("centres"), trial("nodes"));
    assert_eq!(n["config"]["layout"], "nodes");
    assert!(c["config"].get("layout").is_none());
    assert_ne!(c["trials"][0]["path_length"], n["trials"][0]["path_length"]);
    // repro: Fig. 2's speeds in the layout, and the command in the report
    let report = |layout: &str| {
        let out = dir.join(layout);
        let (code, _, err) = run(
            &[
                "repro",
                "--figure",
                "2",
                "--robot",
                "flagellar",
                "--layout",
                layout,
                "--out",
                out.to_str().unwrap(),
            ],
            "",
        );
        assert_eq!(code, 0, "{err}");
        std::fs::read_to_string(out.join("README.md")).unwrap()
    };
    let (rc, rn) = (report("centres"), report("nodes"));
    assert!(rn.contains("--layout nodes"), "{rn}");
    assert!(!rc.contains("--layout"), "{rc}");
    let row = |r: &str, case: &str| {
        r.lines()
            .find(|l| l.contains(case))
            .unwrap_or_else(|| panic!("no row {case}: {r}"))
            .to_string()
    };
    assert_ne!(row(&rc, "forward speed U"), row(&rn, "forward speed U"));
    // Fig. 2's wave: the shapes, and so the deformation, do not depend on the layout
    let wave = "wave: RMS node displacement along / across";
    assert_eq!(row(&rc, wave), row(&rn, wave));
    assert!(row(&rc, wave).contains("transverse"), "{rc}");
    let inset = std::fs::read_to_string(dir.join("nodes/fig2_flagellar_wave.svg")).unwrap();
    assert!(
        inset.contains("front node") && inset.matches("<path").count() == 2,
        "{inset}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn repro_fig5_counts_the_trials_that_never_left_their_start_cell() {
    let dir = temp("fig5");
    let o = dir.to_str().unwrap();
    let args = [
        "repro",
        "--quick",
        "--figure",
        "5",
        "--trials",
        "2",
        "--max-time",
        "10",
        "--out",
        o,
    ];
    let (code, _, err) = run(&args, "");
    assert_eq!(code, 0, "{err}");
    let doc = json(&std::fs::read_to_string(dir.join("results.json")).unwrap());
    let rows: Vec<&Value> = doc["rows"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["figure"] == "5")
        .collect();
    assert_eq!(
        rows.len(),
        2 * 3,
        "both robots at the quick run's three strengths"
    );
    for r in &rows {
        let trials = r["summary"]["trials"].as_u64().unwrap();
        assert_eq!(trials, 2);
        let never = r["never_left_start_cell"]
            .as_u64()
            .unwrap_or_else(|| panic!("{r}"));
        assert!(never <= trials, "{r}");
        // the count is that of the trials' own flags
        let stayed = r["trials"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|t| !t["left_start_cell"].as_bool().unwrap())
            .count();
        assert_eq!(never as usize, stayed, "{r}");
        let ours = r["ours"].as_str().unwrap();
        assert!(
            ours.contains(&format!("{never} of {trials} never left the start cell")),
            "{ours}"
        );
    }
    let md = std::fs::read_to_string(dir.join("README.md")).unwrap();
    assert!(md.contains("\"never left the start cell\" counts"), "{md}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn repro_higher_quick_runs_both_controllers_in_every_scenario_of_both_robots() {
    let dir = temp("higher");
    let o = dir.to_str().unwrap();
    let (code, out, err) = run(
        &[
            "repro",
            "--quick",
            "--figure",
            "higher",
            "--max-time",
            "10",
            "--out",
            o,
        ],
        "",
    );
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("README.md"), "{out}");
    let read = |name: &str| std::fs::read_to_string(dir.join(name)).unwrap();
    // higher.csv: a line per robot, scenario and controller; 4 trials (1 in the channel)
    let csv = read("higher.csv");
    let lines: Vec<Vec<String>> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let mut cells = Vec::new();
            let mut quoted = false;
            let mut cell = String::new();
            for ch in l.chars() {
                match ch {
                    '"' => quoted = !quoted,
                    ',' if !quoted => cells.push(std::mem::take(&mut cell)),
                    c => cell.push(c),
                }
            }
            cells.push(cell);
            cells
        })
        .collect();
    assert_eq!(lines.len(), 2 * 6 * 2, "{csv}");
    let scenarios = [
        "static",
        "disturbed",
        "vortex",
        "circle",
        "figure-eight",
        "channel",
    ];
    for robot in ["flagellar N=9", "ameboid N=20"] {
        for sc in scenarios {
            let of = |controller: &dyn Fn(&str) -> bool| {
                lines
                    .iter()
                    .filter(|l| l[0] == robot && l[1] == sc && controller(&l[3]))
                    .count()
            };
            assert_eq!(of(&|c| c == "coarse"), 1, "{robot} {sc}: {csv}");
            assert_eq!(
                of(&|c| c != "coarse" && c.contains('-')),
                1,
                "{robot} {sc}: {csv}"
            );
        }
    }
    for l in &lines {
        let want = if l[1] == "channel" { "1" } else { "4" };
        assert_eq!(l[4], want, "{l:?}");
    }
    // the ring has no policy trained in the channel: the table says so, and names the fallback
    let ring_channel = lines
        .iter()
        .find(|l| l[0] == "ameboid N=20" && l[1] == "channel" && l[3] != "coarse")
        .unwrap();
    assert_eq!(ring_channel[3], "ameboid20-chemotaxis");
    assert!(
        ring_channel[10].contains("no ameboid policy trained in the channel"),
        "{ring_channel:?}"
    );
    let md = read("higher.md");
    assert!(!md.contains("Partial"), "{md}");
    assert!(
        md.contains("| flagellar N=9 | static source at (4,0) | flagellar9-static"),
        "{md}"
    );
    assert_eq!(
        md.lines().filter(|l| l.starts_with("| ")).count(),
        1 + 12,
        "{md}"
    );
    // results.json: a row per controller with its trials, and the two controllers steer differently
    let json = json(&read("results.json"));
    let rows: Vec<&Value> = json["rows"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["figure"] == "higher")
        .collect();
    assert_eq!(rows.len(), 24);
    let paths = |case: &str| -> Vec<f64> {
        let row = rows
            .iter()
            .find(|r| r["case"].as_str().unwrap().starts_with(case))
            .unwrap_or_else(|| panic!("no row {case}"));
        row["trials"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| t["final_distance"].as_f64().unwrap())
            .collect()
    };
    let learned = paths("static source at (4,0): learned (flagellar9-static)");
    let coarse = paths("static source at (4,0): coarse pick alone");
    assert_eq!(learned.len(), 4);
    assert_ne!(
        learned, coarse,
        "the same trials with and without the adjustment"
    );
    let readme = read("README.md");
    assert!(readme.contains("--figure higher"), "{readme}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The primitives shipped in `assets/authors/` were trained in the authors' discretisation (`nodes`
/// at 4/8, their provenance and meta say so), and the chain's forward gait swims there and
/// converged as lab/layout/README.md reports (0.0260 and 0.0464, 500 steps from seed 1).
#[test]
fn the_authors_primitives_are_trained_at_nodes_4_8_and_swim_as_reported() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/authors");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| {
            let n = e.unwrap().file_name().into_string().unwrap();
            n.strip_suffix(".provenance.json").map(String::from)
        })
        .collect();
    names.sort();
    assert!(names.len() >= 2, "{names:?}");
    for name in &names {
        let prov = json(&std::fs::read_to_string(format!("{dir}/{name}.provenance.json")).unwrap());
        let policy = json(&std::fs::read_to_string(format!("{dir}/{name}.json")).unwrap());
        for meta in [&prov, &policy["meta"]] {
            assert_eq!(meta["layout"], "nodes", "{name}: {meta}");
            assert_eq!(meta["force_points_per_link"], 4, "{name}");
            assert_eq!(meta["quadrature_points_per_link"], 8, "{name}");
        }
        let cmd = prov["command"].as_str().unwrap();
        assert!(
            cmd.contains("--layout nodes --nf 4 --nq 8"),
            "{name}: {cmd}"
        );
        assert!(
            !cmd.contains("/tmp") && !cmd.starts_with('/'),
            "{name}: {cmd}"
        );
    }
    let propel = format!("{dir}/flagellar9-propel-authors.json");
    let speed = |extra: &[&str]| {
        let base = [
            "eval",
            "low",
            "--robot",
            "flagellar",
            "--hinges",
            "9",
            "--json",
        ];
        let args = [&base[..], &["--policy", &propel], extra].concat();
        let (code, out, err) = run(&args, "");
        assert_eq!(code, 0, "{err}");
        json(&out)["forward_speed"].as_f64().unwrap()
    };
    let theirs = speed(&["--layout", "nodes", "--nf", "4", "--nq", "8"]);
    let converged = speed(&[]);
    assert!((theirs - 0.02597).abs() < 2e-4, "at nodes 4/8: {theirs}");
    assert!((converged - 0.04641).abs() < 2e-4, "converged: {converged}");
}

#[test]
fn eval_high_and_repro_take_the_point_counts_and_repro_authors_runs_the_authors_policies() {
    let high = eval_high_short;
    let (code, out, err) = high(&["--layout", "nodes", "--nf", "4", "--nq", "8"]);
    assert_eq!(code, 0, "{err}");
    let at48 = json(&out);
    assert_eq!(at48["config"]["force_points_per_link"], 4, "{at48}");
    assert_eq!(at48["config"]["quadrature_points_per_link"], 8);
    let (_, out, _) = high(&["--layout", "nodes"]);
    let default = json(&out);
    assert!(default["config"].get("force_points_per_link").is_none());
    assert_ne!(
        at48["trials"][0]["path_length"],
        default["trials"][0]["path_length"]
    );
    let (code, _, err) = high(&["--nf", "3", "--nq", "8"]);
    assert_eq!(code, 2, "{err}");
    // --nq alone is checked against the chain's own 4 force points per link, before the run
    let (code, _, nq_err) = high(&["--nq", "6"]);
    assert_eq!(code, 2, "{nq_err}");
    assert!(nq_err.contains("--nf / --nq"), "{nq_err}");
    assert!(
        err.contains("--nf / --nq") && err.contains("multiple"),
        "{err}"
    );
    // repro --authors: Fig. 2's speed is the authors' chain at 4/8 (0.0260, results/README.md)
    let dir = temp("authors");
    let out = dir.join("fig2");
    let (code, _, err) = run(
        &[
            "repro",
            "--authors",
            "--figure",
            "2",
            "--robot",
            "flagellar",
            "--out",
            out.to_str().unwrap(),
        ],
        "",
    );
    assert_eq!(code, 0, "{err}");
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(readme.contains("--authors"), "{readme}");
    let row = readme
        .lines()
        .find(|l| l.contains("forward speed U"))
        .unwrap_or_else(|| panic!("{readme}"));
    assert!(row.contains("0.0260"), "{row}");
    let (code, _, err) = run(
        &[
            "repro",
            "--authors",
            "--layout",
            "nodes",
            "--out",
            out.to_str().unwrap(),
        ],
        "",
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--authors") && err.contains("--layout"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
