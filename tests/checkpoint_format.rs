//! The training checkpoint is one JSON document (version 2: the PPO checkpoint nested as the `ppo`
//! object). Version-1 files, which held the PPO checkpoint as a JSON string, still resume bit for
//! bit: the fixtures under `tests/fixtures/checkpoint-v1/` were written by `chemoswim train` before
//! version 2 (their README says how), and a run resumed from one continues exactly as the
//! uninterrupted run written then.

mod common;
use chemoswim::train::{HighTrainer, LowTrainer, CHECKPOINT_VERSION};
use common::{run, temp};
use serde_json::Value;

fn fixture(name: &str) -> String {
    let path = format!(
        "{}/tests/fixtures/checkpoint-v1/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// A version-1 checkpoint in the current layout: the PPO checkpoint parsed, version 2, the lower
/// level's straight channel under its current key.
fn as_version_2(v1: &str) -> Value {
    let mut v: Value = serde_json::from_str(v1).unwrap();
    assert_eq!(v["version"], 1);
    v["version"] = CHECKPOINT_VERSION.into();
    let ppo: Value = serde_json::from_str(v["ppo"].as_str().expect("v1: ppo is text")).unwrap();
    v["ppo"] = ppo;
    let high = v["format"] == "chemoswim-high-checkpoint";
    let env = v["config"]["env"].as_object_mut().unwrap();
    if let Some(c) = env.remove("channel") {
        let key = if high {
            "constriction"
        } else {
            "straight_channel"
        };
        env.insert(key.into(), c);
    }
    v
}

/// A version-1 checkpoint of `$dir` resumed for one iteration writes `checkpoint-2.json` in the
/// current layout, bit for bit; `$fresh`: so does a fresh run of two iterations (free space; in a
/// channel a resumed run matches an uninterrupted one to the wall solver's tolerance only).
macro_rules! resumes_bit_for_bit {
    ($trainer:ty, $dir:literal, $fresh:expr) => {{
        let half = fixture(concat!($dir, "/checkpoint-1.json"));
        let whole = fixture(concat!($dir, "/checkpoint-2.json"));
        // resumed from the version-1 file of iteration 1, one more iteration
        let mut t = <$trainer>::from_checkpoint_json(&half).unwrap();
        assert_eq!(t.iteration(), 1);
        t.iterate_checked().unwrap();
        let resumed: Value = serde_json::from_str(&t.checkpoint_json().unwrap()).unwrap();
        assert_eq!(
            resumed,
            as_version_2(&whole),
            "resumed = uninterrupted, bit for bit"
        );
        // the uninterrupted version-1 file itself reads back to the same document
        let again = <$trainer>::from_checkpoint_json(&whole).unwrap();
        let again: Value = serde_json::from_str(&again.checkpoint_json().unwrap()).unwrap();
        assert_eq!(again, resumed);
        if $fresh {
            // today's code from scratch gives the same two iterations
            let mut fresh = <$trainer>::new(t.config().clone()).unwrap();
            fresh.iterate_checked().unwrap();
            fresh.iterate_checked().unwrap();
            let fresh: Value = serde_json::from_str(&fresh.checkpoint_json().unwrap()).unwrap();
            assert_eq!(fresh, resumed, "the same numbers as before version 2");
        }
        t
    }};
}

#[test]
fn a_version_1_lower_level_checkpoint_resumes_bit_for_bit() {
    let t = resumes_bit_for_bit!(LowTrainer, "low", true);
    assert_eq!(t.config().env.straight_channel, None);
}

#[test]
fn a_version_1_higher_level_checkpoint_resumes_bit_for_bit() {
    let t = resumes_bit_for_bit!(HighTrainer, "high", true);
    assert_eq!(t.config().env.constriction, None);
}

#[test]
fn a_version_1_checkpoint_in_the_straight_channel_resumes_bit_for_bit() {
    // its config holds the straight channel under the old key, `channel`
    let t = resumes_bit_for_bit!(LowTrainer, "low-straight-channel", false);
    assert_eq!(t.config().env.straight_channel, Some(0.3));
}

#[test]
fn a_version_1_checkpoint_in_the_constriction_resumes_bit_for_bit() {
    // its config holds the constriction under the old key, `channel`
    let t = resumes_bit_for_bit!(HighTrainer, "high-constriction", false);
    assert_eq!(t.config().env.constriction, Some(0.3));
}

#[test]
fn a_checkpoint_is_one_document_with_the_ppo_state_nested() {
    let t = LowTrainer::from_checkpoint_json(&fixture("low/checkpoint-1.json")).unwrap();
    let text = t.checkpoint_json().unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["format"], "chemoswim-low-checkpoint");
    assert_eq!(v["version"], 2);
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    assert_eq!(
        keys,
        ["config", "curve", "envs", "format", "ppo", "version"]
    );
    assert!(v["ppo"].is_object(), "nested, not text");
    assert_eq!(v["ppo"]["format"], "chemoswim-checkpoint");
    assert_eq!(v["ppo"]["policy"]["format"], "chemoswim-policy");
    assert_eq!(v["ppo"]["iteration"], 1);
    // no JSON inside a string anywhere
    fn no_embedded_json(v: &Value) -> bool {
        match v {
            Value::String(s) => !s.trim_start().starts_with('{'),
            Value::Array(a) => a.iter().all(no_embedded_json),
            Value::Object(o) => o.values().all(no_embedded_json),
            _ => true,
        }
    }
    assert!(no_embedded_json(&v));
    // a version-2 file resumes to the same document
    let back = LowTrainer::from_checkpoint_json(&text).unwrap();
    assert_eq!(back.checkpoint_json().unwrap(), text);
    // a higher-level checkpoint is not a lower-level one, in either version
    let high = fixture("high/checkpoint-1.json");
    let e = LowTrainer::from_checkpoint_json(&high)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("expected format \"chemoswim-low-checkpoint\" version 1 or 2, got \"chemoswim-high-checkpoint\" version 1"),
        "{e}"
    );
}

#[test]
fn train_resume_continues_a_version_1_checkpoint_and_writes_version_2() {
    // the old flag, --channel, and the old scenario name, channel, as the runs were started
    let cases = [
        ("low", "train low --robot flagellar --hinges 3"),
        (
            "low-straight-channel",
            "train low --robot flagellar --hinges 3 --channel 0.3",
        ),
        (
            "high-constriction",
            "train high --robot flagellar --hinges 9 --scenario channel --value 0.3",
        ),
    ];
    for (dir, command) in cases {
        let out = temp(&format!("resume-v1-{dir}"));
        std::fs::write(
            out.join("checkpoint.json"),
            fixture(&format!("{dir}/checkpoint-1.json")),
        )
        .unwrap();
        let o = out.to_str().unwrap();
        let mut args: Vec<&str> = command.split(' ').collect();
        args.extend(["--seed", "7", "--iterations", "2", "--resume", "--out", o]);
        let (code, _, err) = run(&args, "");
        assert_eq!(code, 0, "{dir}: {err}");
        assert!(err.contains("resuming at iteration 1 of 2"), "{dir}: {err}");
        let written: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("checkpoint.json")).unwrap())
                .unwrap();
        let want = as_version_2(&fixture(&format!("{dir}/checkpoint-2.json")));
        assert_eq!(written, want, "{dir}: bit for bit, in version 2");
        // the current names go into the policy's provenance
        let policy: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("policy.json")).unwrap())
                .unwrap();
        let meta = &policy["meta"];
        match dir {
            "low-straight-channel" => assert_eq!(meta["straight_channel"], 0.3),
            "high-constriction" => assert_eq!(meta["constriction"], 0.3),
            _ => assert!(meta.get("straight_channel").is_none()),
        }
        for old in ["channel", "channel_gap"] {
            assert!(meta.get(old).is_none(), "{dir}: {old} in {meta}");
        }
        let _ = std::fs::remove_dir_all(&out);
    }
}
