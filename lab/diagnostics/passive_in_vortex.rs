//! Diagnostic: how far the cellular vortices of Fig. 5 (cell size `L`) carry a robot that does not
//! swim (all hinge rates zero, shape held). A point tracer never leaves its cell (the streamlines are
//! closed); a body as long as a cell feels the flow averaged over neighbouring cells.
//!
//! `cargo run --release --example debug_passive_in_vortex -- [U_v/U] [time] [cell]` (default 3, 1000 and a
//! cell of `L`; starts and cells counted in units of the cell). For the
//! chain (straight, N = 9) and the ring (regular, N = 20), 8 starts spread over a cell with random
//! headings: cells visited and the largest distance from the start. `U` is the robot's forward speed
//! (0.0468 chain, 0.0054 ring; `chemoswim repro --quick`, Fig. 2 rows).
#![allow(clippy::disallowed_methods)] // test inputs and references, not the library's numerics
use chemoswim::rng::Rng;
use chemoswim::*;

fn arg(i: usize, default: f64) -> f64 {
    match std::env::args().nth(i) {
        Some(s) => s.parse().unwrap_or_else(|_| {
            eprintln!("argument {i} (\"{s}\") is not a number; usage: [U_v/U] [time] [cell]");
            std::process::exit(2)
        }),
        None => default,
    }
}

fn main() -> Result<()> {
    let (ratio, time, cell) = (arg(1, 3.0), arg(2, 1000.0), arg(3, 1.0));
    let cases = [
        ("chain N=9", Robot::flagellar(9)?, 0.0468),
        ("ring N=20", Robot::ameboid(20)?, 0.0054),
    ];
    let mut rng = Rng::new(7);
    for (name, robot, speed) in cases {
        let uv = ratio * speed;
        let mut cfg = SwimmerConfig::new(robot);
        cfg.flow = field::BackgroundFlow::cellular_vortex(uv, cell)?;
        let zero = vec![0.0; robot.hinges];
        let (mut cells_all, mut far_all) = (Vec::new(), Vec::new());
        for k in 0..8 {
            let mut sw = Swimmer::new(cfg)?;
            let start = [
                cell * (0.1 + 0.8 * (k % 4) as f64 / 3.0),
                cell * (0.25 + 0.5 * (k / 4) as f64),
            ];
            sw.place(start, 2.0 * std::f64::consts::PI * rng.uniform());
            let mut cells = std::collections::BTreeSet::new();
            let mut far: f64 = 0.0;
            while sw.state().time < time {
                sw.step(&zero)?;
                let c = sw.centroid_and_heading().0;
                cells.insert(((c[0] / cell).floor() as i64, (c[1] / cell).floor() as i64));
                far = far.max((c[0] - start[0]).hypot(c[1] - start[1]));
            }
            cells_all.push(cells.len());
            far_all.push(far);
        }
        println!(
            "{name}, U_v/U = {ratio} (U_v = {uv:.4}), cell {cell} L, t = {time}: cells visited {cells_all:?}, farthest from the start {}",
            far_all
                .iter()
                .map(|d| format!("{d:.2}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    Ok(())
}
