//! Diagnostic: can any stroke move the flat ameboid ring through a gap as narrow as the Fig. 6
//! throat (`d = 0.5 L/pi = 0.159 L`)? Neither learned gait moves in a straight channel of that gap
//! (`lab/straight-channel/`), and training one there would cost 6-8.5 hours of both cores.
//! This drives the flat ring (`robot::ring::flat_loop`) with a designed travelling wave on its two
//! straight sides, in free space, in the straight channel of `train low --channel`, or in the Fig. 6
//! channel itself (started flat in front of the throat, at the throat's height), and measures how it
//! moves. It is a test of the physics, not a primitive: nothing here is learned.
//!
//! The target shape is the flat loop plus `a sin(k x_i + w t)` on the hinges of the straight sides
//! (`x_i` the hinge's place along the flat loop, so the wave runs towards -x on both sides and the
//! ring swims towards +x; `mode` -1 flips its sign on the lower side: the two kinds of wave of a
//! pair of thin sheets). The action is proportional feedback onto the target's path (`Omega =
//! (theta*(t + dt) - theta) / dt`, clamped to the rate bound) through `Swimmer::step`: closure
//! projection, angle box, the walls' stroke ladder and steric force, as a learned policy's action.
//!
//! Steering (`bias`, `gain`): the upper side's wave is `1 + g` times, the lower side's `1 - g` times
//! the amplitude, `g = bias + gain (tilt + 10 rise)` (tilt: rotation since the start; rise: how far
//! the centroid is above its start), clamped to 0.9.
//!
//! `cargo run --release --example debug_ring_peristalsis -- WHERE [a] [waves per side] [mode] [steps]
//! [bias] [gain] [ENDS]` with WHERE `free`, `straight:D` or `fig6:D[:X]` (X: the centroid's start
//! along the channel, default -0.45, in front of the throat; always at the throat's height) (defaults 0.1, 1.5, -1, 600,
//! 0, 0, and ENDS `20,90,160`: the flat loop's end links in degrees, `13,31,167` for the flattest,
//! `robot::ring::flat_loop_with_ends`). Prints the centroid's
//! mean velocity along +x over the second half of the steps, the rejected steps and the extent
//! across x; in the Fig. 6 channel also where the centroid is every 500 steps and when it passed
//! the throat (x > 0).
#![allow(clippy::disallowed_methods)] // test inputs and references, not the library's numerics
use chemoswim::robot::ring::flat_loop_with_ends;
use chemoswim::stokes::Walls;
use chemoswim::*;
use std::sync::Arc;

fn arg(i: usize, default: f64) -> f64 {
    match std::env::args().nth(i) {
        Some(s) => s.parse().unwrap_or_else(|_| {
            eprintln!(
                "argument {i} (\"{s}\") is not a number; usage: WHERE [a] [waves] [mode] [steps] [bias] [gain] [ENDS]"
            );
            std::process::exit(2)
        }),
        None => default,
    }
}

fn main() -> Result<()> {
    let place = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "straight:0.159".into());
    let (a, waves, mode, steps) = (
        arg(2, 0.1),
        arg(3, 1.5),
        arg(4, -1.0),
        arg(5, 600.0) as usize,
    );
    let (bias, gain) = (arg(6, 0.0), arg(7, 0.0));
    // WHERE is KIND, KIND:D or fig6:D:X (X: where the centroid starts along the channel)
    let parts: Vec<&str> = place.split(':').collect();
    let number = |k: usize, default: f64| match parts.get(k) {
        None => Ok(default),
        Some(v) => v
            .parse::<f64>()
            .map_err(|_| Error::invalid(format!("bad number \"{v}\" in \"{place}\""))),
    };
    let (kind, gap, x_start) = (parts[0].to_string(), number(1, 0.0)?, number(2, -0.45)?);
    let n = 20;
    let bad_ends = || Error::invalid("ENDS must be three angles in degrees, e.g. 13,31,167");
    let ends: Vec<f64> = std::env::args()
        .nth(8)
        .unwrap_or_else(|| "20,90,160".into())
        .split(',')
        .map(|e| e.parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| bad_ends())?;
    let ends: [f64; 3] = ends.try_into().map_err(|_| bad_ends())?;
    let flat = flat_loop_with_ends(n, ends).expect("N = 20 is even");
    // the stroke was designed in the link box (its flat ends sit at the edge of the hinge box)
    let ring = Robot::new(Topology::Ameboid, n, AngleBox::Symmetric)?;
    let mut sw = Swimmer::new(SwimmerConfig::new(ring))?;
    sw.set_state(SwimmerState {
        origin: [0.0, 0.0],
        angle: 0.0,
        theta: flat.clone(),
        time: 0.0,
    })?;
    // the flat shape's hinge places (node i is hinge i), centred
    let mut nodes = Vec::new();
    sw.node_positions(&mut nodes);
    let c = sw.centroid_and_heading().0;
    let x_rel: Vec<f64> = nodes.iter().map(|p| p[0] - c[0]).collect();
    let half = x_rel.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let upper: Vec<bool> = nodes.iter().map(|p| p[1] > c[1]).collect();
    // more than a link from either end: a hinge of a straight side (+1 upper, `mode` lower)
    let side: Vec<f64> = x_rel
        .iter()
        .zip(&upper)
        .map(|(x, up)| match (x.abs() < half - 0.06, up) {
            (false, _) => 0.0,
            (true, true) => 1.0,
            (true, false) => mode,
        })
        .collect();
    let start = match kind.as_str() {
        "free" => [0.0, 0.0],
        "straight" => {
            sw.set_walls(Some(Arc::new(env::low::straight_channel_walls(gap)?)));
            [0.0, 0.5 * gap]
        }
        "fig6" => {
            let g = chemoswim::scenario::Constriction::geometry_for(Topology::Ameboid, gap);
            sw.set_walls(Some(Arc::new(Walls::for_channel(g)?)));
            [x_start, g.height - 0.5 * gap]
        }
        o => {
            return Err(Error::invalid(format!(
                "WHERE must be free, straight:D or fig6:D[:X] (got \"{o}\")"
            )))
        }
    };
    sw.shift([start[0] - c[0], start[1] - c[1]]);
    let k = 2.0 * std::f64::consts::PI * waves / (2.0 * half);
    let w = 0.9 / a.max(1e-9); // |Omega| = a w: 0.9 of the rate bound
    let dt = sw.config().dt;
    let (mut star, mut act) = (vec![0.0; n], vec![0.0; n]);
    let (mut run, mut rejected, mut extent, mut count) = (0.0, 0.0, 0.0, 0.0);
    let mut passed = None;
    let h0 = sw.centroid_and_heading().1;
    let mut turn = 0.0;
    for s in 0..steps {
        let t = (s + 1) as f64 * dt;
        // steering: the upper side's wave (1 + g) times the lower side's (1 - g); g = bias, plus
        // gain times the tilt from the start and the height above the start (the diagnostic may
        // look at positions; a policy could not)
        let (cs, hs) = sw.centroid_and_heading();
        let g = (bias + gain * ((hs - h0) + 10.0 * (cs[1] - start[1]))).clamp(-0.9, 0.9);
        for i in 0..n {
            let lean = if upper[i] { 1.0 + g } else { 1.0 - g };
            star[i] = flat[i] + a * lean * side[i] * (k * x_rel[i] + w * t).sin();
            act[i] = ((star[i] - sw.state().theta[i]) / dt).clamp(-1.0, 1.0);
        }
        let x0 = cs[0];
        let r = sw.step(&act)?;
        let (c1, h1) = sw.centroid_and_heading();
        if passed.is_none() && start[0] < 0.0 && c1[0] > 0.0 {
            passed = Some(t);
        }
        if kind == "fig6" && (s + 1) % 500 == 0 {
            println!("  t = {t:.0}: centroid ({:.3}, {:.3})", c1[0], c1[1]);
        }
        if 2 * s >= steps {
            run += c1[0] - x0;
            turn += h1 - hs;
            rejected += r.rejected as u8 as f64;
            sw.node_positions(&mut nodes);
            extent += env::low::width_across(&nodes, [1.0, 0.0]);
            count += 1.0;
        }
    }
    let c1 = sw.centroid_and_heading().0;
    println!(
        "{place} ends {ends:?} a {a} waves/side {waves} mode {mode} bias {bias} gain {gain}, {steps} steps: velocity along +x {:.3e}, rotation rate {:.2e}, rejected {:.0}%, mean extent across x {:.4}, end ({:.3}, {:.3}){}",
        run / (count * dt),
        turn / (count * dt),
        100.0 * rejected / count,
        extent / count,
        c1[0],
        c1[1],
        match (kind.as_str(), passed) {
            ("fig6", Some(t)) => format!(", centroid past the throat (x > 0) at t = {t:.0}"),
            ("fig6", None) if start[0] < 0.0 => ", never past the throat".into(),
            _ => String::new(),
        }
    );
    Ok(())
}
