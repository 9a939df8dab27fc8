//! One chemotaxis trial with the shipped primitives and higher-level policy: the nine-hinge
//! flagellar chain starts at the origin and finds the source at (4, 0) while a disturbing source
//! of 0.2 Q sits at (0, 4) (the paper's Fig. 3B), the same trial `chemoswim eval high` runs.
//! Then the same trial under the coarse rule alone (no learned adjustment), for comparison.
//!
//! `cargo run --release --example chemotaxis_trial [-- SEED]` (default 1; a few seconds).
use chemoswim::eval::{run_trial, Scenario, TrialConfig};
use chemoswim::{Result, Topology};

fn main() {
    // a bad argument is a usage error (exit 2), a failed run a runtime error (exit 1)
    let seed: u64 = match std::env::args().nth(1).map(|s| s.parse()) {
        None => 1,
        Some(Ok(seed)) => seed,
        Some(Err(_)) => {
            eprintln!("chemotaxis_trial: SEED must be a whole number; usage: [-- SEED]");
            std::process::exit(2);
        }
    };
    if let Err(e) = run(seed) {
        eprintln!("chemotaxis_trial: {e}");
        std::process::exit(1);
    }
}

fn run(seed: u64) -> Result<()> {
    let scenario = Scenario::Disturbed { qd: 0.2 };
    let mut config = TrialConfig::new(Topology::Flagellar, 9, scenario);
    for controller in [config.controller.clone(), "coarse".to_string()] {
        config.controller = controller;
        let trial = run_trial(&config, seed)?;
        let outcome = match trial.time_to_target {
            Some(t) => format!("reached the target at t = {t:.0}"),
            None => format!("did not arrive by t = {}", config.max_time),
        };
        println!(
            "{:<22} seed {seed}: {outcome}, path {:.2} L, {} decisions, ends {:.2} L from the target",
            config.controller,
            trial.path_length,
            trial.trajectory.len().saturating_sub(1),
            trial.final_distance
        );
    }
    Ok(())
}
