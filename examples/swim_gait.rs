//! Swim a prescribed gait: a travelling sine wave on the nine-hinge flagellar chain, first through
//! the library's gait runner, then step by step with [`Swimmer::step`], the call a policy makes.
//!
//! `cargo run --release --example swim_gait` (about a second). Expected: the sine wave swims at
//! 0.02265 L per unit time in continuous time (the converged reference: 0.0227) and 0.0211 with
//! one held action per control step (docs/validation.md, "Prescribed gaits").
use chemoswim::gait::Gait;
use chemoswim::gait::{run_gait, GaitMode};
use chemoswim::{Result, Robot, Swimmer, SwimmerConfig};

fn main() {
    if let Err(e) = run() {
        eprintln!("swim_gait: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<()> {
    let config = SwimmerConfig::new(Robot::flagellar(9)?);
    let sine = Gait::reference_sine();

    // 1. The gait runner: whole periods, mean centroid speed.
    for mode in [GaitMode::Continuous, GaitMode::Held] {
        let run = run_gait(config, sine, 4.0, mode)?;
        println!(
            "sine wave, {mode:?}: U = {:.5} L per unit time",
            run.mean_speed
        );
    }

    // 2. The same held gait by hand: one action in [-1, 1]^N per control step of dt = 0.2.
    let mut swimmer = Swimmer::new(config)?;
    let n = config.robot.hinges;
    let (mut action, mut rates) = (vec![0.0; n], vec![0.0; n]);
    let mut theta = vec![0.0; n];
    sine.shape(0.0, &mut theta, &mut rates);
    let mut state = swimmer.state().clone();
    state.theta.copy_from_slice(&theta);
    swimmer.set_state(state)?;
    let (start, _) = swimmer.centroid_and_heading();
    let steps = (4.0 * sine.period() / config.dt).round() as usize;
    let mut rejected = 0;
    for _ in 0..steps {
        let t = swimmer.state().time;
        let theta = swimmer.state().theta.clone();
        sine.held_action(t, config.dt, &theta, &mut action, &mut rates);
        rejected += swimmer.step(&action)?.rejected as usize;
    }
    let (end, heading) = swimmer.centroid_and_heading();
    let distance = ((end[0] - start[0]).powi(2) + (end[1] - start[1]).powi(2)).sqrt();
    println!(
        "by hand: {steps} steps, {distance:.4} L in t = {:.1} (U = {:.5}), heading {heading:.3} rad, {rejected} steps rejected",
        swimmer.state().time,
        distance / swimmer.state().time
    );
    Ok(())
}
