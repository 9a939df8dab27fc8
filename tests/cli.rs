//! The native CLI: probe contract, error exits, bench keys, simulate.

use std::io::Write;
use std::process::{Command, Stdio};

fn run(args: &[&str], stdin: &str) -> (i32, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_chemoswim"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn probe_answers_the_contract() {
    let req = r#"{"robot":"ameboid","hinges":6,
        "discretization":{"force_points_per_link":3,"quadrature_points_per_link":30,"epsilon":0.004},
        "angles":[0,0,0,0,0,0],"rates":[0.1,-0.1,0.1,-0.1,0.1,-0.1],
        "background":{"cellular_vortex":{"strength":0.01,"cell":1.0}}}"#;
    let (code, out, err) = run(&["probe"], req);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["nodes"].as_array().unwrap().len(), 6);
    assert_eq!(v["pressure_at_nodes"].as_array().unwrap().len(), 6);
    assert_eq!(v["velocity"].as_array().unwrap().len(), 2);
    assert!(v["rotation_rate"].is_f64());
    assert_eq!(v["nodes"][0][0].as_f64(), Some(0.0));
    let chain = r#"{"robot":"flagellar","hinges":4,"angles":[0.1,0,0,0],"rates":[1,0,0,0],"background":null}"#;
    let (code, out, _) = run(&["probe"], chain);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["nodes"].as_array().unwrap().len(), 6);
}

#[test]
fn probe_refuses_bad_input_with_one_line_and_status_2() {
    let cases = [
        (
            r#"{"robot":"snake","hinges":4,"angles":[0,0,0,0],"rates":[0,0,0,0]}"#,
            "unknown robot",
        ),
        (
            r#"{"robot":"flagellar","hinges":1,"angles":[0],"rates":[0]}"#,
            "hinges",
        ),
        (
            r#"{"robot":"flagellar","hinges":3,"angles":[0,0],"rates":[0,0,0]}"#,
            "angles",
        ),
        (
            r#"{"robot":"flagellar","hinges":3,"angles":[0,0,0],"rates":[0,0]}"#,
            "rates",
        ),
        (
            r#"{"robot":"flagellar","hinges":3,"angles":[0,0,1e999],"rates":[0,0,0]}"#,
            "",
        ),
        (
            r#"{"robot":"flagellar","hinges":3,"discretization":{"force_points_per_link":2,"quadrature_points_per_link":4,"epsilon":0},"angles":[0,0,0],"rates":[0,0,0]}"#,
            "epsilon",
        ),
        (r#"not json"#, "parse"),
    ];
    for (input, needle) in cases {
        let (code, out, err) = run(&["probe"], input);
        assert_eq!(code, 2, "input {input}: {out}");
        assert!(out.is_empty());
        assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
        assert!(err.contains(needle), "{err} should mention {needle}");
    }
}

#[test]
fn bench_json_has_the_documented_keys() {
    let (code, out, err) = run(&["bench", "--json", "--seconds", "0.05"], "");
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["chain_steps_per_s"].as_f64().unwrap() > 0.0);
    assert!(v["ring_steps_per_s"].as_f64().unwrap() > 0.0);
}

#[test]
fn simulate_writes_a_csv_and_rejects_bad_arguments() {
    let dir = std::env::temp_dir().join(format!("chemoswim-sim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("t.csv");
    let (code, out, err) = run(
        &[
            "simulate",
            "--gait",
            "triangle",
            "--periods",
            "1",
            "--json",
            "--csv",
            csv.to_str().unwrap(),
        ],
        "",
    );
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["mean_speed"].as_f64().unwrap() > 0.03);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("time,centroid_x"));
    assert!(text.lines().count() > 10);
    let (code, _, err) = run(&["simulate", "--periods", "0"], "");
    assert_eq!(code, 2);
    assert!(err.contains("periods"));
    let (code, _, _) = run(&["simulate", "--hinges", "1"], "");
    assert_eq!(code, 2);
    let (code, _, _) = run(&["frobnicate"], "");
    assert_eq!(code, 2);
}

/// `base` followed by `args` exits with status 2 and an error containing `needle`.
fn assert_refused(base: &[&str], args: &[&str], needle: &str) {
    let mut a = base.to_vec();
    a.extend(args);
    let (code, _, err) = run(&a, "");
    assert_eq!(code, 2, "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: {err}");
}

#[test]
fn repro_refuses_bad_arguments_before_running_anything() {
    let out = std::env::temp_dir().join(format!("chemoswim-repro-{}", std::process::id()));
    let o = out.to_str().unwrap();
    for (args, needle) in [
        (vec!["--figure", "7"], "--figure 7"),
        (vec!["--trials", "0"], "--trials"),
        (vec!["--max-time=-1"], "--max-time"),
        (
            vec!["--figure", "6", "--robot", "ameboid", "--gap", "1.5"],
            "--gap 1.5",
        ),
        (vec!["--figure", "6", "--gap", "0"], "--gap 0"),
        (vec!["--wall-stroke", "stiff"], "--wall-stroke: \"stiff\""),
    ] {
        assert_refused(&["repro", "--out", o], &args, needle);
    }
}

#[test]
fn repro_reports_each_trial_and_writes_the_report() {
    let out = std::env::temp_dir().join(format!("chemoswim-repro-small-{}", std::process::id()));
    let o = out.to_str().unwrap();
    let (code, _, err) = run(
        &[
            "repro",
            "--figure",
            "3",
            "--robot",
            "flagellar",
            "--trials",
            "2",
            "--max-time",
            "3",
            "--out",
            o,
        ],
        "",
    );
    assert_eq!(code, 0, "{err}");
    let trials = err
        .lines()
        .filter(|l| l.trim_start().starts_with("trial seed"))
        .count();
    assert_eq!(trials, 6, "3 cases of 2 trials, one line each:\n{err}");
    let report = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(report.contains("static source at (4,0)"), "{report}");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn train_high_refuses_bad_scenarios_before_training() {
    let out = std::env::temp_dir().join(format!("chemoswim-train-{}", std::process::id()));
    let o = out.to_str().unwrap();
    for (args, needle) in [
        (vec!["--scenario", "circle"], "moving sources"),
        (vec!["--scenario", "channel", "--value", "5"], "--value 5"),
        (vec!["--value", "0.3"], "--value needs --scenario"),
        (
            vec!["--scenario", "vortex", "--value", "0.1", "--vortex", "0.1"],
            "not both",
        ),
        (vec!["--scenario", "blob"], "unknown scenario"),
        (
            vec!["--scenario=channel", "--value=0.3", "--wall-stroke=soft"],
            "--wall-stroke: \"soft\"",
        ),
        (
            vec!["--primitives", "flagellar9-propel"],
            "made of 2 learned policies",
        ),
        (vec!["--primitives", "a.json,b.json"], "primitives"),
        (vec!["--cell", "2"], "--cell 2 needs a vortex"),
        (
            vec!["--scenario", "vortex", "--value", "0.1", "--cell", "0"],
            "--cell: vortex cell size must be a number from 0.1 to 100",
        ),
    ] {
        let base = [
            "train",
            "high",
            "--robot",
            "flagellar",
            "--hinges",
            "9",
            "--iterations",
            "1",
            "--out",
            o,
        ];
        assert_refused(&base, &args, needle);
    }
    assert!(!out.join("checkpoint.json").exists(), "nothing trained");
}

#[test]
fn train_low_refuses_a_bad_at_bound_or_channel_before_training() {
    let out = std::env::temp_dir().join(format!("chemoswim-train-low-{}", std::process::id()));
    let o = out.to_str().unwrap();
    let base = [
        "train",
        "low",
        "--robot",
        "ameboid",
        "--hinges",
        "20",
        "--iterations",
        "1",
        "--out",
        o,
    ];
    assert_refused(
        &base,
        &["--at-bound", "sideways"],
        "--at-bound: \"sideways\"",
    );
    assert_refused(
        &base,
        &["--channel", "0"],
        "--channel: channel gap must be in",
    );
    assert_refused(&base, &["--channel", "0.09"], "does not fit");
    assert!(!out.join("checkpoint.json").exists(), "nothing trained");
}

#[test]
fn eval_high_refuses_bad_arguments_before_running_trials() {
    for (args, needle) in [
        (vec!["--trials", "0"], "--trials"),
        (vec!["--scenario", "maze"], "maze"),
        (
            vec!["--scenario=channel", "--value=0.3", "--wall-stroke=stiff"],
            "--wall-stroke: \"stiff\"",
        ),
        (
            vec!["--primitives", "flagellar9-propel"],
            "made of 2 learned policies",
        ),
        (
            vec!["--primitives", "flagellar9-propel,/no/such/file.json"],
            "primitives",
        ),
        (
            vec!["--primitives", "flagellar4-propel,flagellar4-reorient"],
            "for 4 hinges, not 9",
        ),
        (
            vec!["--scenario", "static", "--cell", "2"],
            "--cell: a cell size is a parameter of the vortex scenario only",
        ),
        (
            vec!["--scenario", "vortex", "--cell", "nan"],
            "--cell: vortex cell size must be a number from 0.1 to 100",
        ),
    ] {
        assert_refused(
            &["eval", "high", "--robot", "flagellar", "--hinges", "9"],
            &args,
            needle,
        );
    }
}

#[test]
fn eval_high_reports_each_trial_as_it_finishes() {
    let (code, out, err) = run(
        &[
            "eval",
            "high",
            "--robot",
            "flagellar",
            "--hinges",
            "9",
            "--trials",
            "2",
            "--seed",
            "7",
            "--max-time",
            "4",
            "--json",
        ],
        "",
    );
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(v["trials"].as_array().unwrap().len(), 2);
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("trial seed"))
        .collect();
    assert_eq!(lines.len(), 2, "{err}");
    for seed in ["trial seed 7:", "trial seed 8:"] {
        assert!(lines.iter().any(|l| l.starts_with(seed)), "{err}");
    }
    assert!(lines.iter().any(|l| l.contains("[2 of 2 done")), "{err}");
    assert!(
        err.contains("not reached"),
        "4 time units are too short: {err}"
    );
}
