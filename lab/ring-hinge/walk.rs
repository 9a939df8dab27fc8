//! Diagnostic: how often the ring's steps are rejected in each admissible box (docs/model.md
//! section 2) when it is driven by noise alone, an untrained policy's actions: every action entry
//! `sigma * N(0, 1)`, the null action replacing a step that would leave the box, bring two
//! vertices closer than `0.6 l` or cross two links. Prints, per box, the rejected fraction in
//! successive windows of steps and, at the end, how many of the runs sit at the spacing limit
//! (closest non-adjacent vertices within 1% of `0.6 l`) and at a hinge or link stop (within 1%).
//!
//! `cargo run --release --example debug_ring_hinge_walk -- [sigma] [steps] [runs]` (defaults 0.2,
//! 1000, 4; N = 20).
#![allow(clippy::disallowed_methods)] // test inputs and references, not the library's numerics
use chemoswim::rng::Rng;
use chemoswim::*;

fn main() -> Result<()> {
    let arg = |k: usize, d: f64| {
        std::env::args()
            .nth(k)
            .and_then(|s| s.parse().ok())
            .unwrap_or(d)
    };
    let (sigma, steps, runs) = (arg(1, 0.2), arg(2, 1000.0) as usize, arg(3, 4.0) as usize);
    let n = 20;
    let window = (steps / 5).max(1);
    for ring_box in [RingBox::Link, RingBox::Hinge] {
        let robot = Robot::new(Topology::Ameboid, n, ring_box.angle_box())?;
        let mut rejected = vec![0usize; steps.div_ceil(window)];
        let (mut at_spacing, mut at_stop) = (0, 0);
        for run in 0..runs {
            let mut sw = Swimmer::new(SwimmerConfig::new(robot))?;
            let mut rng = Rng::new(run as u64 + 1);
            for s in 0..steps {
                let a: Vec<f64> = (0..n).map(|_| sigma * rng.normal()).collect();
                rejected[s / window] += sw.step(&a)?.rejected as usize;
            }
            let t = sw.state().theta.clone();
            let mut nodes = Vec::new();
            sw.node_positions(&mut nodes);
            let l = robot.link_length();
            let closest = (0..n)
                .flat_map(|i| (i + 2..n).map(move |j| (i, j)))
                .filter(|&(i, j)| !(i == 0 && j == n - 1))
                .map(|(i, j)| (nodes[i][0] - nodes[j][0]).hypot(nodes[i][1] - nodes[j][1]))
                .fold(f64::INFINITY, f64::min);
            at_spacing += (closest < 1.01 * 0.6 * l) as usize;
            let boxed = |i: usize| match ring_box {
                RingBox::Hinge => t[i] - t[(i + n - 1) % n],
                RingBox::Link => t[i],
            };
            at_stop += (0..n).any(|i| boxed(i).abs() > 0.99 * robot.theta_hat()) as usize;
        }
        let fractions: Vec<String> = rejected
            .iter()
            .map(|r| format!("{:.2}", *r as f64 / (window * runs) as f64))
            .collect();
        println!(
            "{ring_box} box, sigma {sigma}: rejected per {window} steps [{}]; at the end {at_spacing} of {runs} runs at the 0.6 l spacing, {at_stop} at a stop",
            fractions.join(", ")
        );
    }
    Ok(())
}
