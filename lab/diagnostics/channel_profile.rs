//! Diagnostic: where a channel trial spends its wall steps. Runs one Fig. 6 trial of the
//! flagellar robot or the ring (shipped primitives and the scenario's shipped higher-level policy; seeded, but
//! not with `eval high`'s seed stream: a profile, not a result) and prints, every 50 decisions, the
//! centroid, the wall time, the undone steps and the retries of the wall ladder, then a histogram of
//! retries per decision and the smallest wall clearance of the nodes after a decision (how far the
//! steric force keeps the body off the walls), and the solver's counters (solves per step, GMRES
//! iterations per wall solve, refreshes of the preconditioner).
//!
//! `cargo run --release --example debug_channel_profile -- [gap] [seed] [max_time] [policy] [stroke]
//! [robot] [primitives]` (default 0.2 1 400 flagellar9-channel rigid flagellar; policy: a shipped
//! name or a policy file; stroke: the `--wall-stroke`, compliant or rigid; robot: flagellar (N = 9)
//! or ameboid (N = 20); primitives: the ring's propulsion policy, a shipped name or a file).
//! `START="x,y,heading"` places the robot there instead of the channel's start, in the shape its
//! first primitive has after 400 steps in free space. `EVERY=n` prints every n decisions (50).
use chemoswim::control::pretrained;
use chemoswim::dynamics::WallStroke;
use chemoswim::env::high::{HighEnvConfig, HighLevelEnv};
use chemoswim::eval::{Scenario, TrialConfig};
use chemoswim::rl::env::ContinuingEnv;
use chemoswim::Topology;
use std::time::Instant;

fn arg<T: std::str::FromStr>(i: usize, default: T) -> T {
    match std::env::args().nth(i) {
        Some(s) => s.parse().unwrap_or_else(|_| {
            eprintln!("argument {i} (\"{s}\") is not a number; usage: [gap] [seed] [max_time]");
            std::process::exit(2)
        }),
        None => default,
    }
}

fn main() -> chemoswim::Result<()> {
    let (gap, seed, max_time) = (arg(1, 0.2), arg(2, 1u64), arg(3, 400.0));
    let policy = std::env::args().nth(4);
    let stroke: WallStroke = match std::env::args().nth(5) {
        Some(s) => s
            .parse()
            .map_err(|e: chemoswim::Error| e.context("stroke"))?,
        None => WallStroke::default(),
    };
    let robot = match std::env::args().nth(6) {
        Some(r) => Topology::parse(&r)?,
        None => Topology::Flagellar,
    };
    let primitives: Vec<String> = std::env::args().nth(7).into_iter().collect();
    let scenario = Scenario::Constriction { gap };
    let hinges = if robot == Topology::Flagellar { 9 } else { 20 };
    let cfg = TrialConfig::new(robot, hinges, scenario);
    let mut env_cfg = HighEnvConfig::new(cfg.robot, cfg.hinges);
    env_cfg.relocate = false;
    env_cfg.wall_stroke = stroke;
    let lib = pretrained::library_from(cfg.robot, cfg.hinges, &primitives)?;
    let mut rng = chemoswim::rng::Rng::new(seed);
    let mut env = HighLevelEnv::new(env_cfg, lib, rng.next_u64())?;
    let name = policy.unwrap_or(cfg.controller.clone());
    let mut policy = pretrained::load_or_file(&name)?;
    let g = scenario
        .constriction(cfg.robot)
        .ok_or_else(|| chemoswim::Error::invalid("not a channel"))?;
    // START="x,y,heading" places the robot there instead (a diagnostic of the approach)
    let heading = 2.0 * std::f64::consts::PI * rng.uniform();
    let (start, heading) = match std::env::var("START") {
        Ok(v) => {
            let f: Vec<f64> = v.split(',').filter_map(|x| x.trim().parse().ok()).collect();
            if f.len() != 3 {
                return Err(chemoswim::Error::invalid("START must be \"x,y,heading\""));
            }
            ([f[0], f[1]], f[2])
        }
        Err(_) => (g.start, heading),
    };
    if std::env::var("START").is_ok() {
        // the shape the gait has after 400 free steps (not the regular start shape, which the
        // walls there may not fit)
        let mut lib = pretrained::library_from(cfg.robot, cfg.hinges, &primitives)?;
        let mut sc = chemoswim::SwimmerConfig::new(*env.swimmer().robot());
        sc.at_bound = lib.at_bound();
        let mut free = chemoswim::Swimmer::new(sc)?;
        let mut a = vec![0.0; cfg.hinges];
        for _ in 0..400 {
            lib.act(0, &free.state().theta, &mut a);
            free.step(&a)?;
        }
        let mut st = env.swimmer().state().clone();
        st.theta.copy_from_slice(&free.state().theta);
        env.swimmer_mut().set_state(st)?;
    }
    env.swimmer_mut().place(start, heading);
    env.set_constriction(g)?;
    println!(
        "{name} in the d = {gap} channel, seed {seed}, {} stroke",
        stroke.name()
    );
    let (mut obs, mut metrics, mut action) = (vec![0.0; env.observation_size()], [0.0; 3], [1.0]);
    let (t0, mut last, mut hist, mut k) = (Instant::now(), 0, [0u64; 26], 0);
    // EVERY=n prints every n decisions (default 50)
    let every: u64 = std::env::var("EVERY")
        .ok()
        .and_then(|v| v.parse().ok())
        .filter(|n| *n > 0)
        .unwrap_or(50);
    let (mut nodes, mut closest) = (Vec::new(), f64::INFINITY);
    while env.swimmer().state().time < max_time {
        env.observe(&mut obs);
        policy.act_stochastic(&obs, &mut rng, &mut action);
        env.step(&action, &mut metrics);
        let r = env.swimmer().wall_refinements();
        hist[((r - last) as usize).min(25)] += 1;
        last = r;
        k += 1;
        env.swimmer_mut().node_positions(&mut nodes);
        for p in &nodes {
            closest = closest.min(g.wall_distance(*p, 1.0).0);
        }
        let arrived = metrics[0] < g.source_radius;
        if k % every == 0 || arrived {
            let c = env.swimmer_mut().centroid_and_heading().0;
            let (steps, undone) = env.swimmer().step_counts();
            println!(
                "t {:>5.0}  centroid ({:5.2}, {:4.2})  wall time {:6.1} s  steps {steps}  undone {undone}  retries {r}",
                env.swimmer().state().time,
                c[0],
                c[1],
                t0.elapsed().as_secs_f64()
            );
        }
        if arrived {
            println!("arrived");
            break;
        }
    }
    println!("decisions by retries in them (0, 1, ..., 25+): {hist:?}");
    println!("smallest node clearance from the walls after a decision: {closest:.4}");
    let c = env.swimmer().solve_counters();
    let (steps, _) = env.swimmer().step_counts();
    println!(
        "solves {} ({:.2} per step), wall solves {}, GMRES iterations per wall solve {:.2}, \
         refreshes {:.1}%, fallbacks {}",
        env.swimmer().solves(),
        env.swimmer().solves() as f64 / steps.max(1) as f64,
        c.wall_solves,
        c.wall_iterations as f64 / c.wall_solves.max(1) as f64,
        100.0 * c.wall_refreshes as f64 / c.wall_solves.max(1) as f64,
        c.wall_fallbacks
    );
    env.swimmer_mut().node_positions(&mut nodes);
    let at: Vec<String> = nodes
        .iter()
        .map(|p| {
            format!(
                "({:.3}, {:.3}) C {:.4}",
                p[0],
                p[1],
                env.concentration().at(*p, 0.0)
            )
        })
        .collect();
    println!(
        "nodes at the end, with the concentration there: {}",
        at.join("; ")
    );
    Ok(())
}
