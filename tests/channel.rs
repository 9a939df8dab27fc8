//! The constricted channel (paper Fig. 6): grid Laplace solve, no-slip walls, steric exclusion,
//! free-space limit and the cost of a step with walls.
#![allow(clippy::disallowed_methods)] // test inputs and references, not the library's numerics

use chemoswim::control::pretrained;
use chemoswim::dynamics::WallStroke;
use chemoswim::field::grid::{channel_concentration, GridField, NodeKind};
use chemoswim::stokes::{ChannelGeometry, Forcing, LinkBody, StokesSolver, WallMethod, Walls};
use chemoswim::*;
use std::sync::Arc;
use std::time::Instant;
mod common;
use common::Lcg;

#[test]
fn laplace_straight_channel_is_linear_and_the_channel_field_is_bounded() {
    // C = 0 on the left column, C = 1 on the right column, no-flux top and bottom: linear in x.
    let (nx, ny, h) = (80, 20, 0.05);
    let f = GridField::solve(
        -2.0,
        0.0,
        h,
        nx,
        ny,
        |p| {
            if p[0] < -2.0 + h {
                NodeKind::Dirichlet(0.0)
            } else if p[0] > -2.0 + (nx - 1) as f64 * h {
                NodeKind::Dirichlet(1.0)
            } else {
                NodeKind::Fluid
            }
        },
        1e-10,
    )
    .unwrap();
    assert!(f.residual <= 1e-10);
    let (a, b) = (-2.0 + 0.5 * h, -2.0 + (nx as f64 - 0.5) * h);
    for x in [-1.9, -0.3, 0.77, 1.8] {
        for y in [0.03, 0.5, 0.97] {
            let c = f.at([x, y]);
            assert!((c - (x - a) / (b - a)).abs() < 1e-8, "C({x}, {y}) = {c}");
        }
    }
    // The channel: 0 <= C <= 1, rising from the far end through the gap to the patch.
    let g = chemoswim::scenario::Constriction::geometry_for(Topology::Flagellar, 0.3);
    let c = channel_concentration(&g).unwrap();
    let mut last = -1.0;
    for x in [-3.5f64, -2.0, -1.0, 0.0, 1.0, 1.6] {
        let y = if x.abs() < 0.5 { 1.85 } else { 1.0 };
        let v = c.at([x, y]);
        assert!((0.0..=1.0).contains(&v) && v > last, "C({x}) = {v}");
        last = v;
    }
    assert!((c.at(g.source) - 1.0).abs() < 1e-12);
}

fn chain_body(origin: [f64; 2], angle: f64, t: f64) -> (Robot, LinkBody) {
    let r = Robot::flagellar(9).unwrap();
    let theta: Vec<f64> = (0..9).map(|i| 0.4 * (i as f64 + t).sin()).collect();
    let rates: Vec<f64> = (0..9).map(|i| (0.7 * i as f64 + t).cos()).collect();
    let mut body = LinkBody::default();
    r.fill_body(origin, angle, &theta, &rates, &mut body);
    (r, body)
}

#[test]
fn no_slip_on_the_wall_points() {
    let g = chemoswim::scenario::Constriction::geometry_for(Topology::Flagellar, 0.3);
    let walls = Walls::for_channel(g).unwrap();
    let (r, body) = chain_body([-1.3, 1.75], -0.1, 0.3);
    let disc = SwimmerConfig::new(r).discretization;
    let mut s = StokesSolver::new(r.links(), disc).unwrap();
    let m = s
        .solve(
            &body,
            &Forcing {
                walls: Some(&walls),
                ..Default::default()
            },
        )
        .unwrap();
    let l = body.link_length;
    let mut worst: f64 = 0.0;
    for p in walls.points() {
        let u = s.velocity_at(*p, l, Some(&walls));
        worst = worst.max(u[0].abs().max(u[1].abs()));
    }
    assert!(worst < 1e-8, "wall velocity {worst:e}");
    // and the body's own no-slip still holds at its force points
    let fp: Vec<[f64; 2]> = s.force_points().to_vec();
    let (_, body_rates) = chain_body([-1.3, 1.75], -0.1, 0.3);
    let nf = disc.force_points_per_link;
    for (k, x) in fp.iter().enumerate() {
        let link = &body_rates.links[k / nf];
        let sarc = ((k % nf) as f64 + 0.5) * l / nf as f64;
        let ud = link.deformation_velocity(sarc);
        let o = body.origin;
        let want = [
            ud[0] + m.velocity[0] - m.rotation_rate * (x[1] - o[1]),
            ud[1] + m.velocity[1] + m.rotation_rate * (x[0] - o[0]),
        ];
        let u = s.velocity_at(*x, l, Some(&walls));
        assert!((u[0] - want[0]).abs() < 1e-3 && (u[1] - want[1]).abs() < 1e-3);
    }
    // the walls slow the body down near them
    let mut free = StokesSolver::new(r.links(), disc).unwrap();
    let mf = free.solve(&body, &Forcing::default()).unwrap();
    assert!(m.velocity != mf.velocity);
}

fn swimmer_in(g: ChannelGeometry, robot: Robot) -> Swimmer {
    let mut sw = Swimmer::new(SwimmerConfig::new(robot)).unwrap();
    sw.set_walls(Some(Arc::new(Walls::for_channel(g).unwrap())));
    sw
}

fn all_inside(sw: &mut Swimmer, g: &ChannelGeometry) -> bool {
    let mut nodes = Vec::new();
    sw.node_positions(&mut nodes);
    let n = nodes.len();
    let closed = sw.robot().topology == Topology::Ameboid;
    let segs = if closed { n } else { n - 1 };
    (0..segs).all(|i| {
        let (a, b) = (nodes[i], nodes[(i + 1) % n]);
        (0..=16).all(|k| {
            let t = k as f64 / 16.0;
            g.inside([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])])
        })
    })
}

/// Smallest distance from the body (nodes and 8 points per link, as the step's guard measures it)
/// to the walls.
fn clearance(sw: &mut Swimmer, g: &ChannelGeometry) -> f64 {
    let mut nodes = Vec::new();
    sw.node_positions(&mut nodes);
    let n = nodes.len();
    let segs = if sw.robot().topology == Topology::Ameboid {
        n
    } else {
        n - 1
    };
    let mut best = f64::INFINITY;
    for i in 0..segs {
        let (a, b) = (nodes[i], nodes[(i + 1) % n]);
        for k in 0..=8 {
            let t = k as f64 / 8.0;
            let p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
            best = best.min(g.wall_distance(p, 1.0).0);
        }
    }
    best
}

/// `steps` random actions, checking after each that every body point is in the fluid.
fn random_steps_stay_inside(
    sw: &mut Swimmer,
    g: &ChannelGeometry,
    steps: usize,
    rng: &mut Lcg,
    name: &str,
) {
    let mut a = vec![0.0; sw.robot().hinges];
    for _ in 0..steps {
        for v in a.iter_mut() {
            *v = 2.0 * rng.uniform() - 1.0;
        }
        sw.step(&a).unwrap();
        assert!(all_inside(sw, g), "{name} crossed a wall");
    }
}

#[test]
fn the_robot_never_crosses_a_wall() {
    // A chain pushed against the top wall and the bump by random actions; a ring in the gap.
    let mut rng = Lcg::new(7);
    let g = chemoswim::scenario::Constriction::geometry_for(Topology::Flagellar, 0.3);
    let mut sw = swimmer_in(g, Robot::flagellar(9).unwrap());
    sw.place([-0.8, 1.9], 0.15);
    assert!(all_inside(&mut sw, &g));
    random_steps_stay_inside(&mut sw, &g, 60, &mut rng, "chain");
    let g = chemoswim::scenario::Constriction::geometry_for(
        Topology::Ameboid,
        0.5 / std::f64::consts::PI,
    );
    let mut sw = swimmer_in(g, Robot::ameboid(20).unwrap());
    sw.place([-0.62, 0.175], 0.0);
    assert!(all_inside(&mut sw, &g));
    random_steps_stay_inside(&mut sw, &g, 30, &mut rng, "ring");
}

#[test]
fn far_from_the_walls_the_chain_moves_as_in_free_space() {
    // A wide straight channel (no bump: gap = height), the chain in the middle, 10 L from each wall.
    let g = ChannelGeometry {
        gap: 20.0,
        ..ChannelGeometry::scaled(10.0, 20.0)
    };
    let robot = Robot::flagellar(9).unwrap();
    let mut walled = swimmer_in(g, robot);
    let mut free = Swimmer::new(SwimmerConfig::new(robot)).unwrap();
    for sw in [&mut walled, &mut free] {
        sw.place([0.0, 10.0], 0.3);
    }
    let gait = chemoswim::gait::Gait::parse("triangle", 9, None).unwrap();
    let (mut a, mut scratch) = (vec![0.0; 9], vec![0.0; 9]);
    let (c0, _) = free.centroid_and_heading();
    for _ in 0..25 {
        for sw in [&mut walled, &mut free] {
            let t = sw.state().time;
            let th = sw.state().theta.clone();
            gait.held_action(t, 0.2, &th, &mut a, &mut scratch);
            sw.step(&a).unwrap();
        }
    }
    let (cw, hw) = walled.centroid_and_heading();
    let (cf, hf) = free.centroid_and_heading();
    let disp = ((cf[0] - c0[0]).powi(2) + (cf[1] - c0[1]).powi(2)).sqrt();
    let err = ((cw[0] - cf[0]).powi(2) + (cw[1] - cf[1]).powi(2)).sqrt();
    assert!(disp > 0.02, "the gait should move the chain (moved {disp})");
    assert!(
        err < 0.01 * disp,
        "walled {cw:?} vs free {cf:?} (moved {disp})"
    );
    assert!(
        (hw - hf).abs() < 0.01 * disp.max(0.1),
        "heading {hw} vs {hf}"
    );
}

fn ms_per_step(sw: &mut Swimmer, steps: usize) -> (f64, u64) {
    let n = sw.robot().hinges;
    let mut a = vec![0.0; n];
    let s0 = sw.solves();
    let t0 = Instant::now();
    for k in 0..steps {
        for (i, v) in a.iter_mut().enumerate() {
            *v = (0.6 * i as f64 + 0.6 * k as f64).cos();
        }
        sw.step(&a).unwrap();
    }
    (
        1e3 * t0.elapsed().as_secs_f64() / steps as f64,
        (sw.solves() - s0) / steps as u64,
    )
}

#[test]
fn time_per_step_with_walls() {
    let g = chemoswim::scenario::Constriction::geometry_for(Topology::Flagellar, 0.3);
    let t0 = Instant::now();
    let walls = Arc::new(Walls::for_channel(g).unwrap());
    let build = t0.elapsed().as_secs_f64();
    let robot = Robot::flagellar(9).unwrap();
    let mut sw = Swimmer::new(SwimmerConfig::new(robot)).unwrap();
    let (free_ms, _) = ms_per_step(&mut sw, 20);
    sw.set_walls(Some(walls.clone()));
    sw.place(g.start, 0.0);
    let (far_ms, far_solves) = ms_per_step(&mut sw, 10);
    sw.place([-0.8, 1.9], 0.15);
    let (near_ms, near_solves) = ms_per_step(&mut sw, 10);
    eprintln!(
        "walls: {} points, built in {build:.3} s; chain N=9 control step: free {free_ms:.2} ms, \
         walls far {far_ms:.1} ms ({far_solves} solves), near a wall {near_ms:.1} ms ({near_solves} solves)",
        walls.points().len(),
    );
    assert!(far_ms < 2000.0 && near_ms < 2000.0);
}

#[test]
fn channel_scenes_draw_walls_and_rebuild_on_gap() {
    for name in ["flagellar-channel", "ameboid-channel"] {
        let cfg = chemoswim::scenes::preset_config(name).unwrap();
        let mut sim = chemoswim::sim::Simulation::new(cfg).unwrap();
        let walls = sim.walls();
        assert_eq!(walls.len(), 2);
        let top = walls[0][0][1];
        let peak = |w: &Vec<Vec<[f64; 2]>>| w[1].iter().map(|p| p[1]).fold(0.0, f64::max);
        let d0 = top - peak(&walls);
        assert!((d0 - sim.config().constriction.unwrap()).abs() < 1e-3);
        sim.set_param("gap", 0.25).unwrap();
        let w2 = sim.walls();
        assert!((top - peak(&w2) - 0.25).abs() < 1e-3);
        sim.step(2).unwrap();
        let m = sim.metrics();
        assert!(m.distance_to_target.unwrap() > 0.5 && m.steps == 2);
    }
    let mut free = chemoswim::sim::Simulation::new(
        chemoswim::scenes::preset_config("flagellar-static").unwrap(),
    )
    .unwrap();
    assert!(free.walls().is_empty() && free.set_param("gap", 0.2).is_err());
    // the wall stroke is a scene field (JSON "wall_stroke"), handed to the swimmer
    let mut cfg = chemoswim::scenes::preset_config("flagellar-channel").unwrap();
    assert_eq!(cfg.wall_stroke, WallStroke::Rigid, "the default");
    let mut json = serde_json::to_value(&cfg).unwrap();
    assert_eq!(
        json["wall_stroke"], "rigid",
        "written out, even the default"
    );
    json["wall_stroke"] = "compliant".into();
    cfg = chemoswim::sim::SceneConfig::from_json(&json.to_string()).unwrap();
    let sim = chemoswim::sim::Simulation::new(cfg).unwrap();
    assert_eq!(sim.swimmer().config().wall_stroke, WallStroke::Compliant);
    json.as_object_mut().unwrap().remove("wall_stroke");
    cfg = chemoswim::sim::SceneConfig::from_json(&json.to_string()).unwrap();
    assert_eq!(cfg.wall_stroke, WallStroke::Rigid, "missing: the default");
    json["wall_stroke"] = "stiff".into();
    let e = chemoswim::sim::SceneConfig::from_json(&json.to_string())
        .unwrap_err()
        .to_string();
    assert!(e.contains("stiff") && e.contains("rigid"), "{e}");
}

/// Bodies near the walls of both channels, as (robot, geometry, centroid, heading, joint angles).
fn near_wall_bodies() -> Vec<(Robot, ChannelGeometry, LinkBody)> {
    let pi = std::f64::consts::PI;
    let mut out = Vec::new();
    let chain = Robot::flagellar(9).unwrap();
    let ring = Robot::ameboid(20).unwrap();
    let gc = chemoswim::scenario::Constriction::geometry_for(Topology::Flagellar, 0.3);
    let gr = chemoswim::scenario::Constriction::geometry_for(Topology::Ameboid, 0.5 / pi);
    let cases: [(Robot, ChannelGeometry, [f64; 2], f64, f64); 6] = [
        (chain, gc, [0.0, 1.85], 0.0, 0.05), // in the gap
        (chain, gc, [-0.8, 1.9], 0.15, 0.3), // against the top wall and the bump's flank
        (chain, gc, [-2.0, 1.0], 0.7, 0.4),  // mid-channel
        (ring, gr, [-0.3, 0.82], 0.0, 0.05), // against the top wall
        (ring, gr, [-0.42, 0.5], 0.3, 0.1),  // against the bump's flank
        (ring, gr, [0.6, 0.45], 0.0, 0.0),   // past the bump, near the floor
    ];
    for (robot, g, c, heading, amp) in cases {
        let body = common::bent_body(robot, c, heading, amp, [0.0, 0.0]);
        out.push((robot, g, body));
    }
    out
}

#[test]
fn gmres_wall_solve_matches_the_schur_complement() {
    // The Krylov method (default) against the Schur complement formed by GEMM: body velocity,
    // rotation rate, tractions and wall forces, at poses near the walls, (a) as the first solve
    // (the Schur complement is formed and kept) and (b) one RK2 substep later, where GMRES runs
    // preconditioned by the kept correction.
    let mut worst: f64 = 0.0;
    for (robot, g, body) in near_wall_bodies() {
        let disc = SwimmerConfig::new(robot).discretization;
        let krylov = Walls::for_channel(g).unwrap();
        let mut schur = krylov.clone();
        schur.method = WallMethod::Schur;
        let mut next = body.clone();
        next.origin[0] += 0.002;
        next.origin[1] -= 0.001;
        for l in &mut next.links {
            l.start[0] += 0.002;
            l.start[1] -= 0.001;
        }
        for tol in [1e-8, 1e-10, 1e-12] {
            let mut k = krylov.clone();
            k.method = WallMethod::Krylov {
                tolerance: tol,
                refresh_after: usize::MAX,
            };
            let mut sk = StokesSolver::new(robot.links(), disc).unwrap();
            let mut ss = StokesSolver::new(robot.links(), disc).unwrap();
            for b in [&body, &next] {
                let mk = sk
                    .solve(
                        b,
                        &Forcing {
                            walls: Some(&k),
                            ..Default::default()
                        },
                    )
                    .unwrap();
                let ms = ss
                    .solve(
                        b,
                        &Forcing {
                            walls: Some(&schur),
                            ..Default::default()
                        },
                    )
                    .unwrap();
                let dv = common::motion_difference(mk, ms);
                let rel_max = |a: &[[f64; 2]], b: &[[f64; 2]]| {
                    let s = b.iter().map(|v| v[0].hypot(v[1])).fold(0.0, f64::max);
                    a.iter()
                        .zip(b)
                        .map(|(x, y)| (x[0] - y[0]).hypot(x[1] - y[1]))
                        .fold(0.0, f64::max)
                        / s
                };
                let dt = rel_max(sk.tractions(), ss.tractions());
                let dw = rel_max(sk.wall_forces().unwrap(), ss.wall_forces().unwrap());
                eprintln!(
                    "{} tol {tol:e}: GMRES iterations {} (total), |dU|/|U| {dv:.1e}, tractions {dt:.1e}, wall forces {dw:.1e}",
                    robot.topology.name(),
                    sk.counters().wall_iterations
                );
                if tol == 1e-10 {
                    worst = worst.max(dv).max(dt).max(dw);
                }
            }
        }
    }
    assert!(worst < 1e-8, "GMRES vs Schur: {worst:e}");
}

#[test]
fn a_chain_swimming_into_the_gap_stalls_at_the_walls_but_never_freezes() {
    // The shipped forward primitive drives the chain into the d = 0.3 L gap. Its beat is wider than
    // the gap over part of the cycle, so the hinges must stall against the walls. Undoing such steps
    // outright froze the robot for good: the same angles gave the same action, and so the same
    // rejected step, forever.
    let g = chemoswim::scenario::Constriction::geometry_for(Topology::Flagellar, 0.3);
    let mut sw = swimmer_in(g, Robot::flagellar(9).unwrap());
    sw.place([-1.3, 1.8], 0.0);
    let mut lib = pretrained::library(Topology::Flagellar, 9).unwrap();
    let mut a = vec![0.0; 9];
    let mut last = sw.centroid_and_heading().0;
    let (mut rung, mut stalled) = (0, 0);
    for window in 0..6 {
        for _ in 0..25 {
            lib.act(0, &sw.state().theta, &mut a);
            let before = sw.wall_refinements();
            sw.step(&a).unwrap();
            assert!(all_inside(&mut sw, &g), "the chain crossed a wall");
            let d = clearance(&mut sw, &g);
            assert!(
                d >= 0.95 * chemoswim::dynamics::WALL_MIN_CLEARANCE,
                "a step ended {d} from a wall"
            );
            // a stalled motor recovers one rung per step: the step starts one rung below the last
            // and climbs one rung per retry
            let now = sw.wall_rung();
            let start = if rung > 0 { rung - 1 } else { 0 };
            let retries = sw.wall_refinements() - before;
            assert!(now + 1 >= rung, "rung {rung} -> {now}: recovered too fast");
            assert!(
                retries as usize == now - start
                    || now == chemoswim::dynamics::WALL_LADDER.len() - 1,
                "rung {rung} -> {now} in {retries} retries"
            );
            stalled += (now >= 2) as usize;
            rung = now;
        }
        let c = sw.centroid_and_heading().0;
        let moved = ((c[0] - last[0]).powi(2) + (c[1] - last[1]).powi(2)).sqrt();
        assert!(moved > 1e-3, "frozen in window {window} at {c:?}");
        last = c;
    }
    let (steps, rejected) = sw.step_counts();
    assert!(sw.wall_refinements() > 0, "the test must reach the walls");
    assert!(rejected * 10 < steps, "{rejected} of {steps} steps undone");
    assert!(stalled > 0, "the hinges must stall in the gap");
}

/// The hinge-rate scales of 160 forward steps (the first stall comes at step 134) of the chain pushed into the d = 0.3 L gap: each
/// step's change of the joint angles as a multiple of the full step `dt * clamp(a)` (the midpoint
/// substeps hold the rates, so the angles move along a straight line).
fn stroke_scales_in_the_gap(stroke: WallStroke) -> Vec<f64> {
    let g = chemoswim::scenario::Constriction::geometry_for(Topology::Flagellar, 0.3);
    let mut sw = swimmer_in(g, Robot::flagellar(9).unwrap());
    sw.set_wall_stroke(stroke);
    sw.place([-1.3, 1.8], 0.0);
    let mut lib = pretrained::library(Topology::Flagellar, 9).unwrap();
    let mut a = vec![0.0; 9];
    let dt = sw.config().dt;
    let mut scales = Vec::new();
    for _ in 0..160 {
        lib.act(0, &sw.state().theta, &mut a);
        let before = sw.state().theta.clone();
        sw.step(&a).unwrap();
        assert!(all_inside(&mut sw, &g), "the chain crossed a wall");
        let full: Vec<f64> = a.iter().map(|x| dt * x.clamp(-1.0, 1.0)).collect();
        let moved: Vec<f64> = sw
            .state()
            .theta
            .iter()
            .zip(&before)
            .map(|(x, y)| x - y)
            .collect();
        let norm: f64 = full.iter().map(|x| x * x).sum();
        let s = moved.iter().zip(&full).map(|(m, f)| m * f).sum::<f64>() / norm;
        let off = moved
            .iter()
            .zip(&full)
            .map(|(m, f)| (m - s * f).abs())
            .fold(0.0, f64::max);
        assert!(
            off < 1e-9,
            "the angles left the commanded direction by {off}"
        );
        scales.push(s);
    }
    scales
}

#[test]
fn a_rigid_stroke_is_done_in_full_or_not_at_all() {
    let near = |s: f64, v: f64| (s - v).abs() < 1e-9;
    let rigid = stroke_scales_in_the_gap(WallStroke::Rigid);
    assert!(
        rigid.iter().all(|&s| near(s, 0.0) || near(s, 1.0)),
        "rigid: a partial stroke {rigid:?}"
    );
    assert!(
        rigid.iter().any(|&s| near(s, 0.0)),
        "rigid: the test must reach a step that does not fit {rigid:?}"
    );
    // the default, compliant stroke slows the hinges instead in the same place
    let compliant = stroke_scales_in_the_gap(WallStroke::Compliant);
    assert!(
        compliant.iter().any(|&s| s > 1e-9 && s < 1.0 - 1e-9),
        "compliant: no slowed step {compliant:?}"
    );
    assert!("rigid".parse::<WallStroke>().unwrap() == WallStroke::Rigid);
    let e = "stiff".parse::<WallStroke>().unwrap_err().to_string();
    assert!(e.contains("stiff") && e.contains("rigid"), "{e}");
}

#[test]
fn a_body_left_too_close_to_a_wall_is_pushed_off_not_frozen() {
    // A body whose end sits 0.002 from the top wall (closer than any step may bring it; a checkpoint
    // of the old guard could hold such a state) feels F = 20 per point there, too stiff for any
    // rung of the ladder: every step was undone, and a whole training run froze. The first step
    // must move it off the wall (as the stiff force would within a fraction of a step), and no
    // later step may bring it back.
    let g = chemoswim::scenario::Constriction::geometry_for(Topology::Flagellar, 0.3);
    let mut sw = swimmer_in(g, Robot::flagellar(9).unwrap());
    let angle: f64 = 0.2;
    sw.place([-2.0, g.height - 0.002 - 0.5 * angle.sin()], angle);
    let start = clearance(&mut sw, &g);
    assert!(start > 0.0 && start < 0.003, "placed {start} from the wall");
    let mut lib = pretrained::library(Topology::Flagellar, 9).unwrap();
    let mut a = vec![0.0; 9];
    let floor = 0.95 * chemoswim::dynamics::WALL_MIN_CLEARANCE;
    for step in 0..10 {
        lib.act(0, &sw.state().theta, &mut a);
        sw.step(&a).unwrap();
        let d = clearance(&mut sw, &g);
        assert!(d >= floor, "step {step} ended {d} from the wall");
    }
    let (steps, rejected) = sw.step_counts();
    assert!(rejected < steps, "every step was undone: frozen");
}

#[test]
fn an_unresolved_steric_kick_is_refined_never_taken() {
    // 400x the steric strength: a chain pressed against the top wall gets kicks the default
    // substeps cannot resolve. No step may move the centroid by more than WALL_MAX_SHIFT (it could
    // otherwise be shot across a wall: both ends of the jump are in the fluid).
    let g = chemoswim::scenario::Constriction::geometry_for(Topology::Flagellar, 0.3);
    let mut walls = Walls::for_channel(g).unwrap();
    walls.steric.strength *= 400.0;
    let mut sw = Swimmer::new(SwimmerConfig::new(Robot::flagellar(9).unwrap())).unwrap();
    sw.set_walls(Some(Arc::new(walls)));
    sw.place([-2.0, 1.93], 0.1);
    assert!(all_inside(&mut sw, &g));
    let mut rng = Lcg::new(3);
    let mut a = vec![0.0; 9];
    let mut largest: f64 = 0.0;
    for _ in 0..40 {
        a.iter_mut().for_each(|v| *v = 2.0 * rng.uniform() - 1.0);
        let c0 = sw.centroid_and_heading().0;
        sw.step(&a).unwrap();
        let c1 = sw.centroid_and_heading().0;
        largest = largest.max((c1[0] - c0[0]).hypot(c1[1] - c0[1]));
        assert!(all_inside(&mut sw, &g), "the chain crossed a wall");
    }
    assert!(
        largest <= chemoswim::dynamics::WALL_MAX_SHIFT,
        "a step moved the centroid by {largest}"
    );
    assert!(
        sw.wall_refinements() > 0,
        "the test must trigger refinement"
    );
}

#[test]
fn a_swimmer_restored_mid_stall_continues_where_it_was() {
    // A checkpoint must keep the stall rung: a swimmer restored with it continues like the original
    // (to the solver's tolerance: the GMRES preconditioner it keeps is rebuilt) at every stalled
    // step, and at some stalled step one restored without it takes a different step: it starts
    // on the first rung, whose 5 substeps either fit (another integrator than the split step the
    // original starts with) or overshoot first (ten solves more, and another preconditioner),
    // so a run resumed from a checkpoint without the rung would not continue bit for bit.
    let g = chemoswim::scenario::Constriction::geometry_for(Topology::Flagellar, 0.3);
    let robot = Robot::flagellar(9).unwrap();
    let walls = Arc::new(Walls::for_channel(g).unwrap());
    let make = || {
        let mut s = Swimmer::new(SwimmerConfig::new(robot)).unwrap();
        s.set_walls(Some(walls.clone()));
        s
    };
    let mut sw = make();
    sw.place([-1.3, 1.8], 0.0);
    let mut lib = pretrained::library(Topology::Flagellar, 9).unwrap();
    let mut a = vec![0.0; 9];
    let gap = |x: &Swimmer, y: &Swimmer| {
        let (p, q) = (x.state(), y.state());
        let mut d = (p.origin[0] - q.origin[0]).hypot(p.origin[1] - q.origin[1]);
        d = d.max((p.angle - q.angle).abs());
        p.theta
            .iter()
            .zip(&q.theta)
            .fold(d, |m, (u, v)| m.max((u - v).abs()))
    };
    let (mut stalled, mut differs) = (0, false);
    for _ in 0..600 {
        lib.act(0, &sw.state().theta, &mut a);
        if sw.wall_rung() < 2 {
            sw.step(&a).unwrap();
            continue;
        }
        stalled += 1;
        let (state, rung) = (sw.state().clone(), sw.wall_rung());
        let (mut kept, mut forgot) = (make(), make());
        kept.set_state(state.clone()).unwrap();
        kept.set_wall_rung(rung).unwrap();
        forgot.set_state(state).unwrap();
        let mut solves = Vec::new();
        for s in [&mut sw, &mut kept, &mut forgot] {
            let n0 = s.solves();
            s.step(&a).unwrap();
            solves.push(s.solves() - n0);
        }
        assert!(gap(&sw, &kept) < 1e-8, "restored: {:e}", gap(&sw, &kept));
        assert!(kept
            .set_wall_rung(chemoswim::dynamics::WALL_LADDER.len())
            .is_err());
        assert_eq!(solves[0], solves[1], "restored: another number of solves");
        if gap(&sw, &forgot) > 0.0 || solves[2] != solves[0] {
            differs = true;
            break;
        }
    }
    assert!(stalled > 0, "the hinges must stall");
    assert!(
        differs,
        "in {stalled} stalled steps, forgetting the rung never changed the step"
    );
}

/// The Gauss step with walls (adaptive Picard passes) against RK2 midpoint with 40 substeps, far
/// from the walls and in the band near them where the steric force cannot reach the body within
/// a step (where the Gauss scheme now also runs): the same step from the same state, 10 random
/// actions per case. Steps that take the Gauss path (fewer solves than 5 midpoint substeps' 10)
/// must match the reference to `tol`; in the band, at least 3 of the 10 must (the others come within
/// the steric reach and run on 5 midpoint substeps, whose own error is reported, ~1e-6 to 3e-6).
#[test]
fn gauss_steps_with_walls_match_fine_midpoint() {
    let pi = std::f64::consts::PI;
    let chain = Robot::flagellar(9).unwrap();
    let ring = Robot::ameboid(20).unwrap();
    let gc = chemoswim::scenario::Constriction::geometry_for(Topology::Flagellar, 0.3);
    let gr = chemoswim::scenario::Constriction::geometry_for(Topology::Ameboid, 0.5 / pi);
    let mut rng = Lcg::new(41);
    // (robot, channel, what, centroid, heading, per-step tolerance)
    let cases = [
        (chain, gc, "far", gc.start, 0.2, 1e-6),
        (chain, gc, "near the top wall", [-2.5, 1.83], 0.0, 1e-6),
        (ring, gr, "far", gr.start, 0.0, 5e-6),
        (ring, gr, "near the top wall", [-1.25, 0.695], 0.0, 5e-6),
    ];
    for (robot, g, what, c, heading, tol) in cases {
        let walls = Arc::new(Walls::for_channel(g).unwrap());
        let mut a = Swimmer::new(SwimmerConfig::new(robot)).unwrap();
        let mut reference = SwimmerConfig::new(robot);
        reference.integrator = Integrator::Midpoint { substeps: 40 };
        let mut b = Swimmer::new(reference).unwrap();
        a.set_walls(Some(walls.clone()));
        b.set_walls(Some(walls));
        a.place(c, heading);
        let (mut gauss, mut midpoint): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
        for _ in 0..10 {
            let act: Vec<f64> = (0..robot.hinges)
                .map(|_| 2.0 * rng.uniform() - 1.0)
                .collect();
            b.set_state(a.state().clone()).unwrap();
            let s0 = a.solves();
            a.step(&act).unwrap();
            b.step(&act).unwrap();
            let (sa, sb) = (a.state(), b.state());
            let d = (sa.angle - sb.angle)
                .abs()
                .max((sa.origin[0] - sb.origin[0]).abs())
                .max((sa.origin[1] - sb.origin[1]).abs());
            match a.solves() - s0 < 10 {
                true => gauss.push(d),
                false => midpoint.push(d),
            }
        }
        let worst = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
        let name = format!("{:?} {what}", robot.topology);
        eprintln!(
            "{name}: {} Gauss steps, per-step difference {:.2e}; {} on 5 midpoint substeps, {:.2e}",
            gauss.len(),
            worst(&gauss),
            midpoint.len(),
            worst(&midpoint)
        );
        let least = if what == "far" { 10 } else { 3 };
        assert!(
            gauss.len() >= least,
            "{name}: only {} Gauss steps",
            gauss.len()
        );
        assert!(
            worst(&gauss) < tol,
            "{name}: per-step difference {}",
            worst(&gauss)
        );
    }
}

/// In `robot`'s Fig. 6 channel of gap 0.3: a swimmer on the default integrator, one on RK2 with
/// 20 substeps and one on RK2 with 320 (the reference), and the channel.
fn against_fine_midpoint(robot: Robot) -> ([Swimmer; 3], ChannelGeometry) {
    let g = chemoswim::scenario::Constriction::geometry_for(robot.topology, 0.3);
    let walls = Arc::new(Walls::for_channel(g).unwrap());
    let make = |integrator| {
        let mut c = SwimmerConfig::new(robot);
        c.integrator = integrator;
        let mut s = Swimmer::new(c).unwrap();
        s.set_walls(Some(walls.clone()));
        s
    };
    let swimmers = [
        make(Integrator::default()),
        make(Integrator::Midpoint { substeps: 20 }),
        make(Integrator::Midpoint { substeps: 320 }),
    ];
    (swimmers, g)
}

/// Largest difference of the pose (`X_0` and the frame angle) of `e` from `r`.
fn pose_difference(e: &SwimmerState, r: &SwimmerState) -> f64 {
    (e.angle - r.angle)
        .abs()
        .max((e.origin[0] - r.origin[0]).abs())
        .max((e.origin[1] - r.origin[1]).abs())
}

#[test]
fn held_steps_match_fine_midpoint() {
    // A step of a held shape (the null action) near a wall takes three solves
    // (`Swimmer::integrate_held`); it must be about as close to RK2 on 320 substeps as the 20
    // midpoint substeps (40 solves) of the null rung it replaces (within 1.5 times its
    // difference; closer where the force is stiffest). The chain in random bent shapes, its
    // nearest node `d` below the top wall: from the guard's closest approach (where one step
    // pushes it ~0.07 L off) to where the force has all but vanished.
    let robot = Robot::flagellar(9).unwrap();
    let ([mut held, mut rk20, mut fine], g) = against_fine_midpoint(robot);
    let mut rng = Lcg::new(7);
    let zero = vec![0.0; robot.hinges];
    let mut nodes = Vec::new();
    // (clearance, largest difference allowed)
    for (d, tol) in [(0.012, 1e-3), (0.02, 5e-4), (0.03, 5e-6)] {
        let (mut worst_held, mut worst_rk20, mut moved): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for _ in 0..3 {
            let theta: Vec<f64> = (0..robot.hinges)
                .map(|_| 0.6 * (2.0 * rng.uniform() - 1.0))
                .collect();
            let angle = 0.3 * (2.0 * rng.uniform() - 1.0);
            let state = SwimmerState {
                origin: [-2.5, 1.0],
                angle,
                theta,
                time: 0.0,
            };
            fine.set_state(state).unwrap();
            fine.node_positions(&mut nodes);
            let top = nodes.iter().map(|p| p[1]).fold(f64::MIN, f64::max);
            let mut start = fine.state().clone();
            start.origin[1] += g.height - d - top;
            let mut ends = Vec::new();
            for s in [&mut fine, &mut held, &mut rk20] {
                s.set_state(start.clone()).unwrap();
                let n0 = s.solves();
                let report = s.step(&zero).unwrap();
                assert!(!report.rejected, "d = {d}: the null step was undone");
                ends.push((s.state().clone(), s.solves() - n0));
            }
            assert_eq!(
                ends[1].1, 3,
                "d = {d}: the held step took {} solves",
                ends[1].1
            );
            worst_held = worst_held.max(pose_difference(&ends[1].0, &ends[0].0));
            worst_rk20 = worst_rk20.max(pose_difference(&ends[2].0, &ends[0].0));
            moved = moved.max((ends[0].0.origin[1] - start.origin[1]).abs());
        }
        eprintln!(
            "d = {d}: moved up to {moved:.1e}; held (3 solves) {worst_held:.1e}, RK2-20 (40) {worst_rk20:.1e}"
        );
        assert!(
            moved > 1e-4,
            "d = {d}: the steric force did not act ({moved})"
        );
        assert!(
            worst_held < tol && worst_held <= 1.5 * worst_rk20,
            "d = {d}: held {worst_held:e} against RK2-20 {worst_rk20:e} (tolerance {tol:e})"
        );
    }
}

#[test]
fn split_steps_match_fine_midpoint() {
    // A stroke retried after the first rung's 5 midpoint substeps overshot takes the split
    // contact step (`Swimmer::integrate_split`, five solves) where it took 20 midpoint substeps
    // (40 solves); against RK2 on 320 substeps it must be about as close as they were where the
    // force is stiff (d <= 0.02; within twice their difference), and within a tolerance far under
    // what the guard resolves everywhere (farther out RK2-20 is within 1e-5, the split step's
    // interpolation in time within 5e-5). The
    // chain and the ring in random bent shapes under random strokes, their nearest node `d`
    // below the top wall: from the guard's closest approach to where the force has all but
    // vanished; the split step is reached as the ladder reaches it (the last step stalled, so
    // this one starts on the finer rung). Strokes that do not fit (stalled or rejected in any of
    // the three) are not compared.
    for (robot, hinges) in [(Topology::Flagellar, 9), (Topology::Ameboid, 20)] {
        let robot = match robot {
            Topology::Flagellar => Robot::flagellar(hinges).unwrap(),
            Topology::Ameboid => Robot::ameboid(hinges).unwrap(),
        };
        let ([mut split, mut rk20, mut fine], g) = against_fine_midpoint(robot);
        let mut rng = Lcg::new(11);
        let mut nodes = Vec::new();
        for (d, tol) in [(0.012, 2e-3), (0.02, 5e-4), (0.03, 5e-5), (0.05, 5e-5)] {
            let (mut worst_split, mut worst_rk20, mut moved): (f64, f64, f64) = (0.0, 0.0, 0.0);
            let mut compared = 0;
            for _ in 0..6 {
                let mut start = fine.state().clone();
                if robot.topology == Topology::Flagellar {
                    for t in start.theta.iter_mut() {
                        *t = 0.3 * (2.0 * rng.uniform() - 1.0);
                    }
                }
                start.origin = [-1.5 * g.height, 0.5 * g.height];
                start.angle = 0.3 * (2.0 * rng.uniform() - 1.0);
                fine.set_state(start).unwrap();
                fine.node_positions(&mut nodes);
                let top = nodes.iter().map(|p| p[1]).fold(f64::MIN, f64::max);
                let mut start = fine.state().clone();
                start.origin[1] += g.height - d - top;
                let action: Vec<f64> = (0..robot.hinges)
                    .map(|_| 2.0 * rng.uniform() - 1.0)
                    .collect();
                let mut ends = Vec::new();
                for (i, s) in [&mut fine, &mut split, &mut rk20].into_iter().enumerate() {
                    s.set_state(start.clone()).unwrap();
                    if i == 1 {
                        s.set_wall_rung(2).unwrap();
                    }
                    let n0 = s.solves();
                    let report = s.step(&action).unwrap();
                    ends.push((s.state().clone(), s.solves() - n0, report));
                }
                if ends.iter().any(|e| e.2.stalled || e.2.rejected) {
                    continue;
                }
                compared += 1;
                assert_eq!(
                    ends[1].1, 7,
                    "d = {d}: the split step took {} solves",
                    ends[1].1
                );
                worst_split = worst_split.max(pose_difference(&ends[1].0, &ends[0].0));
                worst_rk20 = worst_rk20.max(pose_difference(&ends[2].0, &ends[0].0));
                moved = moved.max((ends[0].0.origin[1] - start.origin[1]).abs());
            }
            eprintln!(
                "{:?} d = {d}: {compared} of 6 compared, moved up to {moved:.1e}; split (7 solves) {worst_split:.1e}, RK2-20 (40) {worst_rk20:.1e}",
                robot.topology
            );
            assert!(compared >= 3, "d = {d}: only {compared} strokes fitted");
            assert!(
                worst_split < tol && (d > 0.02 || worst_split <= 2.0 * worst_rk20),
                "{:?} d = {d}: split {worst_split:e} against RK2-20 {worst_rk20:e} (tolerance {tol:e})",
                robot.topology
            );
        }
    }
}
