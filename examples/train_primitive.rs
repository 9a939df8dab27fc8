//! Train a lower-level skill through the library: PPO on the pressure reward teaches a four-hinge
//! flagellar chain to swim (the `propel` skill), then the learned policy is run as the forward
//! primitive F and its speed measured, as `chemoswim train low` and `chemoswim eval low` do.
//!
//! `cargo run --release --example train_primitive [-- ITERATIONS]` (default 20; 10-20 s on 2
//! cores). A short run only starts to learn (the reward and the speed in training rise about tenfold,
//! while the deterministic gait still runs into its joint limits): the full skill takes 300 iterations
//! (`scripts/train-pretrained.sh flagellar4-propel`, docs/training.md).
use chemoswim::control::{evaluate_primitive, pretrained, PrimitiveLibrary};
use chemoswim::env::{LowEnvConfig, Skill};
use chemoswim::train::{low_config, LowTrainer};
use chemoswim::{Result, Topology};

fn main() {
    // a bad argument is a usage error (exit 2), a failed run a runtime error (exit 1)
    let iterations: u64 = match std::env::args().nth(1).map(|s| s.parse::<u64>()) {
        None => 20,
        Some(Ok(n)) if (1..=10_000).contains(&n) => n,
        Some(_) => {
            eprintln!("train_primitive: ITERATIONS must be a whole number in 1..=10000; usage: [-- ITERATIONS]");
            std::process::exit(2);
        }
    };
    if let Err(e) = run(iterations) {
        eprintln!("train_primitive: {e}");
        std::process::exit(1);
    }
}

fn run(iterations: u64) -> Result<()> {
    // The crate's defaults for this robot: lambda = 10, 8 reset-free environments of 128 steps.
    let env = LowEnvConfig::new(Topology::Flagellar, 4, Skill::Propel);
    let mut trainer = LowTrainer::new(low_config(env, 1))?;
    println!("iteration  mean reward  forward velocity  rejected");
    for _ in 0..iterations {
        let row = trainer.iterate();
        println!(
            "{:>9}  {:>11.5}  {:>16.5}  {:>8.3}",
            row.iteration,
            row.mean_reward,
            row.metric("forward_velocity"),
            row.metric("rejected")
        );
    }
    // The learned policy is F (and, by reversing the hinge order, B); the turning primitives come
    // from the shipped reorientation policy.
    let propel = trainer.policy();
    let reorient = pretrained::load("flagellar4-reorient")?;
    let mut library = PrimitiveLibrary::flagellar(propel, reorient)?;
    let f = library.find("F")?;
    let eval = evaluate_primitive(&mut library, f, 500, 1)?;
    println!(
        "primitive F after {iterations} iterations: forward speed {:.5} L per unit time \
         (the shipped flagellar4-propel: about 0.022), {} of {} steps rejected",
        eval.forward_speed, eval.rejected_steps, eval.steps
    );
    Ok(())
}
