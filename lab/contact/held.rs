//! Diagnostic: how accurate is the held-shape step (`Swimmer::integrate_held`: three wall solves)
//! against RK2 midpoint substeps (the null rungs took 20 and 80 before it: 40 and 160 solves)? The
//! chain (N = 9) in random bent shapes, its nearest node `d` below the top wall of the Fig. 6
//! channel (d = 0.3 L), takes one step of the null action with each scheme; prints the pose
//! difference from RK2 on 320 substeps and the solves per step, per clearance.
//!
//! `cargo run --release --example debug_contact_held -- [shapes] [seed]` (default 6 1).
#![allow(clippy::disallowed_methods)] // test inputs, not the library's numerics
use chemoswim::dynamics::{Integrator, Swimmer, SwimmerConfig};
use chemoswim::rng::Rng;
use chemoswim::scenario::Constriction;
use chemoswim::stokes::Walls;
use chemoswim::{Robot, SwimmerState, Topology};
use std::sync::Arc;

fn main() -> chemoswim::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let shapes: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(6);
    let seed: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let robot = Robot::flagellar(9)?;
    let g = Constriction::geometry_for(Topology::Flagellar, 0.3);
    let walls = Arc::new(Walls::for_channel(g)?);
    // (name, integrator): the default (Gauss) integrator takes the held-shape step near the
    // walls, a configured midpoint integrator its substeps
    let schemes: [(&str, Integrator); 5] = [
        ("RK2-320", Integrator::Midpoint { substeps: 320 }),
        ("held (3 solves)", Integrator::default()),
        ("RK2-5", Integrator::Midpoint { substeps: 5 }),
        ("RK2-20", Integrator::Midpoint { substeps: 20 }),
        ("RK2-80", Integrator::Midpoint { substeps: 80 }),
    ];
    let mut sw = Vec::new();
    for (_, integrator) in schemes {
        let mut c = SwimmerConfig::new(robot);
        c.integrator = integrator;
        let mut s = Swimmer::new(c)?;
        s.set_walls(Some(walls.clone()));
        sw.push(s);
    }
    let mut rng = Rng::new(seed);
    let mut nodes = Vec::new();
    let zero = vec![0.0; robot.hinges];
    for d in [0.012, 0.02, 0.03, 0.05] {
        let mut worst = vec![0.0f64; schemes.len()];
        let mut solves = vec![0u64; schemes.len()];
        for _ in 0..shapes {
            let theta: Vec<f64> = (0..robot.hinges)
                .map(|_| 0.6 * (2.0 * rng.uniform() - 1.0))
                .collect();
            let heading = 0.3 * (2.0 * rng.uniform() - 1.0);
            let mut s0 = sw[0].clone();
            s0.set_state(SwimmerState {
                origin: [-2.5, 1.0],
                angle: heading,
                theta,
                time: 0.0,
            })?;
            s0.node_positions(&mut nodes);
            let top = nodes.iter().map(|p| p[1]).fold(f64::MIN, f64::max);
            let mut start = s0.state().clone();
            start.origin[1] += g.height - d - top;
            let mut ends = Vec::new();
            for (i, s) in sw.iter_mut().enumerate() {
                s.set_state(start.clone())?;
                let n0 = s.solves();
                s.step(&zero)?;
                solves[i] += s.solves() - n0;
                ends.push(s.state().clone());
            }
            for (i, e) in ends.iter().enumerate() {
                let r = &ends[0];
                let diff = (e.angle - r.angle)
                    .abs()
                    .max((e.origin[0] - r.origin[0]).abs())
                    .max((e.origin[1] - r.origin[1]).abs());
                worst[i] = worst[i].max(diff);
            }
            let moved =
                (ends[0].origin[1] - start.origin[1]).abs() + (ends[0].angle - start.angle).abs();
            worst[0] = worst[0].max(moved);
        }
        let cells: Vec<String> = schemes
            .iter()
            .enumerate()
            .map(|(i, (name, ..))| {
                format!(
                    "{name} {:.1e} ({:.0})",
                    worst[i],
                    solves[i] as f64 / shapes as f64
                )
            })
            .collect();
        println!(
            "d = {d}: reference moved up to {:.1e}; worst difference (solves): {}",
            worst[0],
            cells[1..].join(", ")
        );
    }
    Ok(())
}
