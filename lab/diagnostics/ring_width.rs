//! Diagnostic: the width (smallest extent over all directions) of the ameboid ring while it swims
//! its shipped propulsion primitive in free space, against the Fig. 6 gaps, and its width across its
//! polarity (what the lower level's width term measures), with its speed; and how flat an admissible
//! ring can be (a flat loop with straight sides, its end links at the deviation bound, checked
//! with `Robot::is_admissible`).
//!
//! `cargo run --release --example debug_ring_width -- [propel-policy]` (a shipped name or a policy file;
//! default `ameboid20-propel`).
#![allow(clippy::disallowed_methods)] // test inputs and references, not the library's numerics
use chemoswim::control::{pretrained, PrimitiveLibrary};
use chemoswim::env::low::width_across;
use chemoswim::robot::ring::ring_polarity;
use chemoswim::*;

fn width(nodes: &[[f64; 2]]) -> f64 {
    (0..180)
        .map(|k| {
            let a = std::f64::consts::PI * k as f64 / 180.0;
            let (c, s) = (a.cos(), a.sin());
            let p: Vec<f64> = nodes.iter().map(|n| n[0] * c + n[1] * s).collect();
            p.iter().cloned().fold(f64::MIN, f64::max) - p.iter().cloned().fold(f64::MAX, f64::min)
        })
        .fold(f64::MAX, f64::min)
}

fn main() -> Result<()> {
    let name = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "ameboid20-propel".into());
    let mut lib = PrimitiveLibrary::ameboid(pretrained::load_or_file(&name)?)?;
    // the box the policy was trained in
    let robot = Robot::new(Topology::Ameboid, 20, lib.primitives()[0].angle_box)?;
    let mut sc = SwimmerConfig::new(robot);
    sc.at_bound = lib.at_bound();
    let mut sw = Swimmer::new(sc).unwrap();
    let mut a = vec![0.0; 20];
    let mut nodes = Vec::new();
    let (mut w, mut across, mut run) = (Vec::new(), Vec::new(), 0.0);
    for k in 0..3000 {
        let prim = (k / 200) % 20;
        sw.node_positions(&mut nodes);
        let dir = ring_polarity(&nodes, prim);
        let c0 = sw.centroid_and_heading().0;
        lib.act(prim, &sw.state().theta, &mut a);
        sw.step(&a)?;
        let c1 = sw.centroid_and_heading().0;
        sw.node_positions(&mut nodes);
        w.push(width(&nodes));
        // the first 40 steps of each primitive are its transient from the previous one's shape
        if k % 200 >= 40 {
            across.push(width_across(&nodes, dir));
            run += (c1[0] - c0[0]) * dir[0] + (c1[1] - c0[1]) * dir[1];
        }
    }
    let speed = run / (across.len() as f64 * sw.config().dt);
    across.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let m = across.len();
    w.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let pi = std::f64::consts::PI;
    println!(
        "ring width while swimming (3000 steps, primitives cycled): min {:.4}, 1% {:.4}, median {:.4}, max {:.4}; regular polygon {:.4}; gaps 0.5/pi = {:.4}, 0.4/pi = {:.4}",
        w[0], w[30], w[1500], w[2999], 1.0 / pi, 0.5 / pi, 0.4 / pi
    );
    println!(
        "{name}: width across the polarity min {:.4}, median {:.4}, 90% {:.4}, 99% {:.4}, max {:.4}; under 0.12 L in {:.0}% of steps; speed along it {speed:.5}",
        across[0],
        across[m / 2],
        across[m * 9 / 10],
        across[m * 99 / 100],
        across[m - 1],
        100.0 * across.iter().filter(|w| **w < 0.12).count() as f64 / m as f64
    );
    // the flattest ring: sides along 0 and pi, each end turned by three links at 13/31/167 degrees
    // (link i deviates from its polygon direction 18 i degrees by at most 60)
    let theta = robot::ring::flat_loop_with_ends(20, [13.0, 31.0, 167.0]).expect("N = 20 is even");
    let mut psi = vec![0.0; 20];
    for b in [RingBox::Link, RingBox::Hinge] {
        let r = Robot::new(Topology::Ameboid, 20, b.angle_box())?;
        if r.is_admissible(&theta, &mut psi, &mut nodes) {
            let w = width_across(&nodes, [1.0, 0.0]);
            println!(
                "flattest ring tried, {} box: admissible, width {w:.4}",
                b.name()
            );
        } else {
            println!("flattest ring tried, {} box: not admissible", b.name());
        }
    }
    Ok(())
}
