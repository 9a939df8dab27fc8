//! The SDK surface as seen from JavaScript, run in Node by `wasm-pack test --node` (see scripts/test.mjs).

use crate::wasm::{self as sdk, JsLowTrainer, JsSimulation};
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::wasm_bindgen_test;

fn message(e: wasm_bindgen::JsError) -> String {
    let v: JsValue = e.into();
    v.dyn_into::<js_sys::Error>()
        .expect("a JS Error")
        .message()
        .into()
}

fn obj(json: &str) -> JsValue {
    js_sys::JSON::parse(json).unwrap()
}

#[wasm_bindgen_test]
fn presets_and_version() {
    assert!(!sdk::version().is_empty());
    let list: js_sys::Array = sdk::presets().ok().unwrap().dyn_into().unwrap();
    assert!(list.length() >= 11);
    let first = list.get(0);
    let movie = js_sys::Reflect::get(&first, &"movie".into()).unwrap();
    assert_eq!(movie.as_string().unwrap(), "S1");
    assert!(sdk::preset("S4").is_ok());
}

#[wasm_bindgen_test]
fn simulation_steps_and_returns_typed_data() {
    let mut s = JsSimulation::from_preset("S1", JsValue::NULL).ok().unwrap();
    let n0 = s.nodes();
    s.step(5).ok().unwrap();
    let n1 = s.nodes();
    assert_eq!(n0.len(), 2 * 11);
    assert_ne!(n0, n1);
    assert_eq!(s.concentrations().len(), 11);
    assert_eq!(s.pressures().len(), 11);
    let m = s.metrics().ok().unwrap();
    let steps = js_sys::Reflect::get(&m, &"steps".into())
        .unwrap()
        .as_f64()
        .unwrap();
    assert_eq!(steps, 5.0);
    let grid = s
        .sample_concentration(-1.0, -1.0, 1.0, 1.0, 4, 3)
        .ok()
        .unwrap();
    assert_eq!(grid.len(), 12);
}

#[wasm_bindgen_test]
fn overrides_and_configs() {
    let s = JsSimulation::from_preset("S4", obj(r#"{"dt": 0.1}"#))
        .ok()
        .unwrap();
    let c = s.config().ok().unwrap();
    assert_eq!(
        js_sys::Reflect::get(&c, &"dt".into()).unwrap().as_f64(),
        Some(0.1)
    );
    assert!(JsSimulation::from_config(c).is_ok());
    let s = JsSimulation::from_preset("S4", obj(r#"{"wall_stroke": "rigid"}"#))
        .ok()
        .unwrap();
    let c = s.config().ok().unwrap();
    assert_eq!(
        js_sys::Reflect::get(&c, &"wall_stroke".into())
            .unwrap()
            .as_string()
            .as_deref(),
        Some("rigid")
    );
    let e = JsSimulation::from_preset("S4", obj(r#"{"wall_stroke": "stiff"}"#))
        .err()
        .unwrap();
    let m = message(e);
    assert!(m.contains("stiff") && m.contains("rigid"), "{m}");
}

#[wasm_bindgen_test]
fn errors_are_js_errors_with_messages() {
    let e = JsSimulation::from_preset("nope", JsValue::NULL)
        .err()
        .unwrap();
    assert!(message(e).contains("unknown scene"));
    let e = JsSimulation::from_config(obj(r#"{"robot": "flagellar"}"#))
        .err()
        .unwrap();
    assert!(message(e).contains("invalid scene config"));
    let e = JsSimulation::from_preset("S1", obj("[1, 2]"))
        .err()
        .unwrap();
    assert!(message(e).contains("overrides"));
    let mut s = JsSimulation::from_preset("S1", JsValue::NULL).ok().unwrap();
    assert!(message(s.set_action(&[0.0; 2]).err().unwrap()).contains("hinges"));
    assert!(message(s.set_action(&[f64::NAN; 9]).err().unwrap()).contains("finite"));
    assert!(message(s.set_driver(obj(r#"{"gait": "zigzag"}"#)).err().unwrap()).contains("zigzag"));
    assert!(message(s.set_param("nope", 1.0).err().unwrap()).contains("nope"));
    assert!(
        message(s.sample_vorticity(0.0, 0.0, 1.0, 1.0, 0, 1).err().unwrap()).contains("nx and ny")
    );
    assert!(message(s.step(usize::MAX).err().unwrap()).contains("at most"));
    assert!(message(sdk::probe("{").err().unwrap()).contains("parse"));
}

#[wasm_bindgen_test]
fn trainer_iterates() {
    let mut t = JsLowTrainer::create(obj(
        r#"{"hinges": 3, "ppo": {"num_envs": 2, "steps_per_env": 8, "minibatch_size": 8, "hidden": [4]}}"#,
    ))
    .ok()
    .unwrap();
    t.iterate().ok().unwrap();
    assert_eq!(t.iteration(), 1.0);
    assert!(t.policy_json().ok().unwrap().starts_with('{'));
    let e = JsLowTrainer::create(obj(r#"{"skill": "fly"}"#))
        .err()
        .unwrap();
    assert!(message(e).contains("invalid training config"));
    // the short form starts from the native defaults (the ring's rejection penalty) and takes
    // every environment key, at_bound included, which the policy then carries
    let t = JsLowTrainer::create(obj(
        r#"{"robot": "ameboid", "hinges": 6, "at_bound": "hold", "width_limit": 0.1,
            "ppo": {"num_envs": 1, "steps_per_env": 8, "minibatch_size": 8, "hidden": [4]}}"#,
    ))
    .ok()
    .unwrap();
    let c = t.inner.config();
    assert_eq!(c.env.rejection_penalty, 1.0);
    assert_eq!(c.env.width_limit, 0.1);
    assert_eq!(c.env.at_bound, crate::dynamics::AtBound::Hold);
    assert!(t
        .policy_json()
        .ok()
        .unwrap()
        .contains("\"at_bound\":\"hold\""));
    let e = JsLowTrainer::create(obj(
        r#"{"robot": "ameboid", "hinges": 6, "at_bound": "slide"}"#,
    ))
    .err()
    .unwrap();
    assert!(message(e).contains("slide"));
}
