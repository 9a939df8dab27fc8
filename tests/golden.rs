//! The native build reproduces `tests/golden.json` (which the WASM test checks too).
//! Regenerate with `UPDATE_GOLDEN=1 cargo test --release --test golden`.

#[test]
fn native_matches_the_golden_values() {
    let now = chemoswim::golden::compute();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden.json");
    if std::env::var("UPDATE_GOLDEN").is_ok() {
        std::fs::write(path, serde_json::to_string_pretty(&now).unwrap()).unwrap();
    }
    let stored: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let d = chemoswim::golden::max_relative_difference(&now, &stored).expect("same shape");
    assert!(d < 1e-12, "native drifted from tests/golden.json by {d}");
    let sine = now["sine_speed"].as_f64().unwrap();
    assert!((sine - 0.0227).abs() < 0.02 * 0.0227);
}
