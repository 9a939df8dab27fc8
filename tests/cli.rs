//! The native CLI: probe contract, error exits, bench keys, simulate.

mod common;
use common::{run, temp, tiny_ppo};
use std::process::{Command, Stdio};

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
        (
            vec!["--figure", "7"],
            "invalid value '7' for '--figure <FIGURE>'",
        ),
        (vec!["--trials", "0"], "--trials"),
        (vec!["--max-time=-1"], "--max-time"),
        (
            vec!["--figure", "6", "--robot", "ameboid", "--gap", "1.5"],
            "--gap 1.5",
        ),
        (vec!["--figure", "6", "--gap", "0"], "--gap 0"),
        (
            vec!["--wall-stroke", "stiff"],
            "invalid value 'stiff' for '--wall-stroke",
        ),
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
        (
            vec!["--scenario", "constriction", "--value", "5"],
            "--value 5",
        ),
        // `channel`, the old name of the constriction, is still read
        (vec!["--scenario", "channel", "--value", "5"], "--value 5"),
        (vec!["--value", "0.3"], "--value needs --scenario"),
        (
            vec!["--scenario", "vortex", "--value", "0.1", "--vortex", "0.1"],
            "not both",
        ),
        (
            vec!["--scenario", "blob"],
            "invalid value 'blob' for '--scenario",
        ),
        (
            vec!["--scenario=channel", "--value=0.3", "--wall-stroke=soft"],
            "invalid value 'soft' for '--wall-stroke",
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
        "invalid value 'sideways' for '--at-bound",
    );
    assert_refused(
        &base,
        &["--straight-channel", "0"],
        "--straight-channel: straight_channel (its width) must be in",
    );
    // `--channel`, the old name of the flag, is still read
    for flag in ["--straight-channel", "--channel"] {
        assert_refused(&base, &[flag, "0.09"], "does not fit");
    }
    assert_refused(
        &base,
        &["--channel", "0"],
        "--straight-channel: straight_channel (its width) must be in",
    );
    assert!(!out.join("checkpoint.json").exists(), "nothing trained");
}

#[test]
fn eval_high_refuses_bad_arguments_before_running_trials() {
    for (args, needle) in [
        (vec!["--trials", "0"], "--trials"),
        (vec!["--scenario", "maze"], "maze"),
        (
            vec!["--scenario=channel", "--value=0.3", "--wall-stroke=stiff"],
            "invalid value 'stiff' for '--wall-stroke",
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

/// A fresh temporary folder for one test.
/// `train low` of the 3-hinge chain into `out` with `extra` arguments.
fn train_low(out: &std::path::Path, extra: &[&str]) -> (i32, String, String) {
    let mut a = vec![
        "train",
        "low",
        "--robot",
        "flagellar",
        "--hinges",
        "3",
        "--out",
        out.to_str().unwrap(),
    ];
    a.extend(extra);
    run(&a, "")
}

/// A policy file without its `meta` (which holds the command line and wall time).
fn weights(dir: &std::path::Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("policy.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v.as_object_mut().unwrap().remove("meta");
    v
}

#[test]
fn help_lists_every_enumerated_value_and_a_typo_gets_a_suggestion() {
    for (args, values) in [
        (
            vec!["train", "low", "--help"],
            vec![
                "flagellar",
                "ameboid",
                "propel",
                "reorient",
                "reject",
                "hold",
            ],
        ),
        (
            vec!["train", "high", "--help"],
            vec![
                "static",
                "disturbed",
                "figure-eight",
                "vortex",
                "constriction",
                "compliant",
                "rigid",
            ],
        ),
        (
            vec!["eval", "high", "--help"],
            vec!["circle", "figure-eight", "rigid"],
        ),
        (
            vec!["simulate", "--help"],
            vec!["sine", "triangle", "continuous", "held"],
        ),
        (vec!["bench", "--help"], vec!["free", "constriction"]),
        (
            vec!["repro", "--help"],
            vec!["flagellar", "ameboid", "compliant"],
        ),
    ] {
        let (code, out, err) = run(&args, "");
        assert_eq!(code, 0, "{args:?}: {err}");
        for v in values {
            assert!(out.contains(v), "{args:?} should list {v}:\n{out}");
        }
    }
    let (code, _, err) = run(
        &["eval", "high", "--robot", "flagelar", "--hinges", "9"],
        "",
    );
    assert_eq!(code, 2);
    assert!(err.contains("a similar value exists: 'flagellar'"), "{err}");
    let (code, out, _) = run(&["--help"], "");
    assert_eq!(code, 0);
    assert!(out.contains("Exit status") && out.contains("130"), "{out}");
}

#[test]
fn usage_errors_exit_2_and_runtime_failures_exit_1() {
    let dir = temp("exit");
    let d = dir.to_str().unwrap();
    let bad = dir.join("bad.json");
    std::fs::write(&bad, "{not json").unwrap();
    // bad input files are usage errors
    let (code, _, err) = train_low(&dir.join("a"), &["--ppo", "/no/such/ppo.json"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--ppo /no/such/ppo.json"), "{err}");
    let (code, _, err) = train_low(&dir.join("a"), &["--ppo", bad.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--ppo"), "{err}");
    let (code, _, err) = train_low(&dir.join("none"), &["--resume"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--resume"), "{err}");
    // a file that cannot be written is a runtime failure
    let csv = format!("{d}/no/such/folder/t.csv");
    let (code, _, err) = run(&["simulate", "--periods", "0.5", "--csv", &csv], "");
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("--csv") && err.trim().lines().count() == 1,
        "{err}"
    );
    let blocker = dir.join("file");
    std::fs::write(&blocker, "").unwrap();
    let (code, _, err) = train_low(
        &blocker.join("out"),
        &["--iterations", "1", "--ppo", &tiny_ppo(&dir)],
    );
    assert_eq!(code, 1, "an output folder inside a file: {err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn numbers_may_be_negative_where_valid_and_get_a_clear_error_elsewhere() {
    let o = std::env::temp_dir().join(format!("chemoswim-neg-{}", std::process::id()));
    let o = o.to_str().unwrap();
    let high = [
        "train",
        "high",
        "--robot",
        "flagellar",
        "--hinges",
        "9",
        "--out",
        o,
    ];
    // a negative vortex strength is valid: the refusal comes from --cell, after it was read
    assert_refused(
        &high,
        &["--vortex", "-0.01", "--cell", "0"],
        "--cell: vortex cell size",
    );
    for (args, needle) in [
        (
            vec!["--seed", "-1"],
            "invalid value '-1' for '--seed <SEED>'",
        ),
        (
            vec!["--iterations", "-5"],
            "invalid value '-5' for '--iterations",
        ),
        (
            vec!["--disturbance", "-0.2"],
            "must be a finite number >= 0 (got -0.2)",
        ),
        (
            vec!["--scenario", "vortex", "--value", "-1"],
            "--value: scenario parameter must be a finite number >= 0",
        ),
    ] {
        assert_refused(&high, &args, needle);
    }
    let eval = ["eval", "high", "--robot", "flagellar", "--hinges", "9"];
    assert_refused(
        &eval,
        &["--max-time", "-1"],
        "must be a finite number > 0 (got -1)",
    );
    assert_refused(
        &["eval", "high", "--robot", "flagellar"],
        &["--hinges", "-9"],
        "invalid value '-9' for '--hinges",
    );
    assert_refused(&["simulate"], &["--amplitude", "-0.1"], "--amplitude");
    assert_refused(
        &["repro", "--out", o],
        &["--gap", "-0.3", "--figure", "6"],
        "--gap -0.3",
    );
}

#[test]
fn simulate_refuses_zero_points_and_scenarios_refuse_a_value_they_do_not_take() {
    assert_refused(
        &["simulate"],
        &["--nf", "0"],
        "invalid value '0' for '--nf <NF>': must be at least 1",
    );
    assert_refused(
        &["simulate"],
        &["--nq", "0"],
        "'--nq <NQ>': must be at least 1",
    );
    assert_refused(
        &["eval", "high", "--robot", "flagellar", "--hinges", "9"],
        &["--scenario", "static", "--value", "0.5"],
        "--value 0.5: the static scenario takes no parameter",
    );
    assert_refused(
        &["eval", "high", "--robot", "flagellar", "--hinges", "9"],
        &["--value", "0.5"],
        "the static scenario takes no parameter",
    );
    let o = std::env::temp_dir().join(format!("chemoswim-val-{}", std::process::id()));
    assert_refused(
        &[
            "train",
            "high",
            "--robot",
            "flagellar",
            "--hinges",
            "9",
            "--out",
            o.to_str().unwrap(),
        ],
        &["--scenario", "static", "--value", "1"],
        "the static scenario takes no parameter",
    );
    assert_refused(
        &["--threads", "0", "bench"],
        &[],
        "'--threads <THREADS>': must be at least 1",
    );
}

#[test]
fn resume_refuses_options_that_contradict_the_checkpoint() {
    let dir = temp("resume");
    let ppo = tiny_ppo(&dir);
    let out = dir.join("run");
    let (code, _, err) = train_low(&out, &["--iterations", "2", "--seed", "4", "--ppo", &ppo]);
    assert_eq!(code, 0, "{err}");
    let before = std::fs::read_to_string(out.join("checkpoint.json")).unwrap();
    for (args, needle) in [
        (
            vec!["--seed", "5"],
            "--seed 5: the checkpoint's run has seed 4",
        ),
        (
            vec!["--ppo", "/no/such/file.json"],
            "--ppo /no/such/file.json: a resumed run keeps the PPO settings",
        ),
        (
            vec!["--iterations", "1"],
            "--iterations 1: the checkpoint has done 2 iterations already",
        ),
        (
            vec!["--init", "flagellar9-propel"],
            "--init starts a fresh run",
        ),
    ] {
        let mut a = vec!["--resume"];
        a.extend(args.iter());
        let (code, _, err) = train_low(&out, &a);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    let (code, _, err) = run(
        &[
            "train",
            "low",
            "--robot",
            "flagellar",
            "--hinges",
            "4",
            "--out",
            out.to_str().unwrap(),
            "--resume",
        ],
        "",
    );
    assert_eq!(code, 2);
    assert!(err.contains("hinges: 3 in the checkpoint, 4 here"), "{err}");
    assert_eq!(
        before,
        std::fs::read_to_string(out.join("checkpoint.json")).unwrap(),
        "untouched"
    );
    // the same seed is no contradiction; what the checkpoint keeps is said
    let (code, _, err) = train_low(&out, &["--resume", "--seed", "4", "--iterations", "3"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("kept from the checkpoint: seed 4 and the PPO settings"),
        "{err}"
    );
    // not a terminal: whole lines, one per iteration, no bar or carriage return
    assert!(!err.contains('\r') && !err.contains('\x1b'), "{err:?}");
    assert_eq!(
        err.lines().filter(|l| l.starts_with("iter ")).count(),
        1,
        "{err}"
    );
    let curve = std::fs::read_to_string(out.join("curve.csv")).unwrap();
    assert_eq!(
        curve.lines().count(),
        4,
        "a header and a row per iteration:\n{curve}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn results_do_not_depend_on_threads_and_provenance_has_the_build_commit() {
    let dir = temp("threads");
    let ppo = tiny_ppo(&dir);
    // run from a folder outside the repository (a git repository of its own where git exists):
    // the commit recorded is the one the binary was built from
    let elsewhere = dir.join("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    let git = |args: &[&str]| {
        Command::new("git")
            .args(args)
            .current_dir(&elsewhere)
            .env("GIT_AUTHOR_NAME", "t")
            .env("GIT_AUTHOR_EMAIL", "t@t")
            .env("GIT_COMMITTER_NAME", "t")
            .env("GIT_COMMITTER_EMAIL", "t@t")
            .output()
    };
    let _ = git(&["init", "-q"]).and_then(|_| git(&["commit", "-q", "--allow-empty", "-m", "x"]));
    let mut curves = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.join(format!("t{threads}"));
        let o = out.to_str().unwrap();
        let out_ = Command::new(env!("CARGO_BIN_EXE_chemoswim"))
            .args([
                "--threads",
                threads,
                "train",
                "low",
                "--robot",
                "flagellar",
                "--hinges",
                "3",
            ])
            .args(["--iterations", "3", "--ppo", &ppo, "--out", o])
            .current_dir(&elsewhere)
            .output()
            .unwrap();
        assert!(
            out_.status.success(),
            "{}",
            String::from_utf8_lossy(&out_.stderr)
        );
        let prov: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("provenance.json")).unwrap())
                .unwrap();
        assert_eq!(prov["commit"], env!("CHEMOSWIM_COMMIT"), "{prov}");
        curves.push((
            std::fs::read_to_string(out.join("curve.csv")).unwrap(),
            std::fs::read_to_string(out.join("checkpoint.json")).unwrap(),
            weights(&out),
        ));
    }
    assert!(curves[0] == curves[1], "--threads 1 and 2 differ");
    let head = Command::new("git")
        .args(["rev-parse", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output();
    if let Some(h) = head.ok().filter(|h| h.status.success()) {
        let head = String::from_utf8_lossy(&h.stdout).trim().to_string();
        // a tree with uncommitted sources builds `<commit>+modified` (build.rs)
        let status = Command::new("git")
            .args(["status", "--porcelain", "--"])
            .args(env!("CHEMOSWIM_SOURCES").split(' '))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap();
        let built = match status.stdout.iter().all(u8::is_ascii_whitespace) {
            true => head,
            false => format!("{head}+modified"),
        };
        assert_eq!(env!("CHEMOSWIM_COMMIT"), built, "recorded at build time");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Iterations recorded in a run's checkpoint.
fn checkpoint_iterations(dir: &std::path::Path) -> usize {
    let text = std::fs::read_to_string(dir.join("checkpoint.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["curve"].as_array().unwrap().len()
}

/// Rows of a run's curve.csv (without the header).
fn curve_rows(dir: &std::path::Path) -> usize {
    let text = std::fs::read_to_string(dir.join("curve.csv")).unwrap_or_default();
    text.lines().count().saturating_sub(1)
}

#[cfg(unix)]
#[test]
fn a_signal_stops_training_after_its_iteration_and_resume_continues_bit_for_bit() {
    use std::io::BufRead;
    use std::os::unix::process::CommandExt;
    let dir = temp("signal");
    let ppo = tiny_ppo(&dir);
    let args = [
        "--iterations",
        "40",
        "--checkpoint-every",
        "1000",
        "--seed",
        "3",
    ];
    let reference = dir.join("reference");
    let mut a = args.to_vec();
    a.extend(["--ppo", &ppo]);
    let (code, _, err) = train_low(&reference, &a);
    assert_eq!(code, 0, "{err}");
    let out = dir.join("stopped");
    for (signal, status, name) in [
        (libc::SIGINT, 130, "SIGINT"),
        (libc::SIGTERM, 143, "SIGTERM"),
    ] {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_chemoswim"));
        cmd.args(["train", "low", "--robot", "flagellar", "--hinges", "3"])
            .args(args)
            .args(["--out", out.to_str().unwrap()]);
        if signal == libc::SIGINT {
            cmd.args(["--ppo", &ppo]);
        } else {
            cmd.arg("--resume");
        }
        // a background job of a non-interactive shell ignores SIGINT: the child gets the default
        unsafe {
            cmd.pre_exec(|| {
                libc::signal(libc::SIGINT, libc::SIG_DFL);
                libc::signal(libc::SIGTERM, libc::SIG_DFL);
                Ok(())
            });
        }
        let mut child = cmd
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut lines = std::io::BufReader::new(child.stderr.take().unwrap()).lines();
        let mut seen = String::new();
        let iteration = loop {
            let line = lines
                .next()
                .expect("a progress line before the end")
                .unwrap();
            seen.push_str(&line);
            seen.push('\n');
            if let Some(rest) = line.strip_prefix("iter") {
                let k: usize = rest
                    .trim_start()
                    .split('/')
                    .next()
                    .unwrap()
                    .parse()
                    .unwrap();
                break k;
            }
        };
        // no checkpoint has been written yet (every 1000), but every iteration has its row
        assert!(
            curve_rows(&out) >= iteration,
            "curve.csv is written as it goes"
        );
        assert_eq!(unsafe { libc::kill(child.id() as i32, signal) }, 0);
        for line in lines {
            seen.push_str(&line.unwrap());
            seen.push('\n');
        }
        let code = child.wait().unwrap().code();
        assert_eq!(code, Some(status), "{name}:\n{seen}");
        assert!(
            seen.contains(&format!("stopped by {name} after iteration")),
            "{seen}"
        );
        let kept = checkpoint_iterations(&out);
        assert!(
            kept >= iteration && kept < 40,
            "{name} at {iteration}: checkpoint at {kept}"
        );
        assert_eq!(curve_rows(&out), kept, "the curve ends with the checkpoint");
    }
    let (code, _, err) = train_low(&out, &["--resume", "--iterations", "40"]);
    assert_eq!(code, 0, "{err}");
    for file in ["checkpoint.json", "curve.csv"] {
        let a = std::fs::read(reference.join(file)).unwrap();
        let b = std::fs::read(out.join(file)).unwrap();
        assert!(
            a == b,
            "{file}: the stopped and resumed run differs from the uninterrupted one"
        );
    }
    assert_eq!(weights(&reference), weights(&out));
    let _ = std::fs::remove_dir_all(&dir);
}
