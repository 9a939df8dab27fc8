//! The fast wall solve ([`WallMethod::Krylov32`], the default) against the dense reference
//! ([`WallMethod::Schur`]) along paths of poses at the closest approach to each wall and in the
//! throat, and the wall distance's shortcut over the bump.
#![allow(clippy::disallowed_methods)] // test inputs and references, not the library's numerics

use chemoswim::stokes::{ChannelGeometry, Forcing, LinkBody, StokesSolver, WallMethod, Walls};
use chemoswim::*;
mod common;

/// Smallest distance from the body (its links sampled 9 times each) to the walls.
fn clearance(body: &LinkBody, g: &ChannelGeometry) -> f64 {
    let l = body.link_length;
    body.links
        .iter()
        .flat_map(|k| (0..=8).map(move |i| k.point(l * i as f64 / 8.0)))
        .map(|p| g.wall_distance(p, 1.0).0)
        .fold(f64::INFINITY, f64::min)
}

/// [`common::bent_body`] moved along `dir` until it is `gap` from the walls.
fn body_at(
    robot: Robot,
    g: &ChannelGeometry,
    (c, heading, amp): ([f64; 2], f64, f64),
    dir: [f64; 2],
    gap: f64,
) -> LinkBody {
    let fill =
        |shift: f64| common::bent_body(robot, c, heading, amp, [shift * dir[0], shift * dir[1]]);
    // bisection on the shift: clearance(0) > gap, clearance(hi) < gap
    let (mut lo, mut hi) = (0.0, 1.0);
    assert!(clearance(&fill(lo), g) > gap, "start pose {c:?} too close");
    while clearance(&fill(hi), g) >= gap {
        hi *= 2.0;
    }
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if clearance(&fill(mid), g) > gap {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    fill(lo)
}

/// The closest-approach poses: the chain and the ring `WALL_MIN_CLEARANCE` (the closest a step may
/// bring them) from the top wall, the flat bottom and the bump's flank; the chain in the throat
/// against either wall (the ring, wider than its gap, at the throat's mouth and past the bump).
fn closest_approaches() -> Vec<(String, Robot, ChannelGeometry, LinkBody)> {
    let pi = std::f64::consts::PI;
    let chain = Robot::flagellar(9).unwrap();
    let ring = Robot::ameboid(20).unwrap();
    let gc = chemoswim::scenario::Constriction::geometry_for(Topology::Flagellar, 0.3);
    let gr = chemoswim::scenario::Constriction::geometry_for(Topology::Ameboid, 0.5 / pi);
    let d = dynamics::WALL_MIN_CLEARANCE;
    let (up, down) = ([0.0, 1.0], [0.0, -1.0]);
    let flank = [0.7, -0.7];
    // (robot, channel, what, centroid, direction of approach); the chain lies along the walls
    let cases = [
        (chain, gc, "top wall", [-2.5, 1.0], up),
        (chain, gc, "flat bottom", [-2.5, 1.0], down),
        (chain, gc, "top wall in the throat", [0.0, 1.85], up),
        (chain, gc, "bump crest, in the throat", [0.0, 1.85], down),
        (chain, gc, "bump flank", [-1.2, 1.4], flank),
        (ring, gr, "top wall", [-1.25, 0.5], up),
        (ring, gr, "flat bottom", [-1.25, 0.5], down),
        (ring, gr, "top wall at the throat's mouth", [-0.4, 0.8], up),
        (ring, gr, "bump flank", [-0.6, 0.5], flank),
        (ring, gr, "floor past the bump", [0.6, 0.45], down),
    ];
    let mut out = Vec::new();
    for (robot, g, what, c, dir) in cases {
        let name = format!("{}: {what}", robot.topology.name());
        out.push((name, robot, g, body_at(robot, &g, (c, 0.0, 0.05), dir, d)));
    }
    out
}

/// `body` moved rigidly by `d`.
fn moved(body: &LinkBody, d: [f64; 2]) -> LinkBody {
    let mut b = body.clone();
    b.origin = [b.origin[0] + d[0], b.origin[1] + d[1]];
    for l in &mut b.links {
        l.start = [l.start[0] + d[0], l.start[1] + d[1]];
    }
    b
}

#[test]
fn single_precision_refresh_matches_the_schur_complement() {
    // Along a path of 8 poses per closest approach (the body drifting off the wall by up to 0.007,
    // as a step's substeps do), the default method's solves against the dense Schur complement:
    // rigid velocity and rotation rate, relative to the largest of them. Every solve runs GMRES,
    // some on a preconditioner refreshed in single precision, the others on the kept one.
    let mut worst: f64 = 0.0;
    let (mut refreshes, mut solves) = (0, 0);
    for (what, robot, g, body) in closest_approaches() {
        let disc = SwimmerConfig::new(robot).discretization;
        let fast = Walls::for_channel(g).unwrap();
        assert!(
            matches!(fast.method, WallMethod::Krylov32 { .. }),
            "the default"
        );
        let mut schur = fast.clone();
        schur.method = WallMethod::Schur;
        let mut sf = StokesSolver::new(robot.links(), disc).unwrap();
        let mut ss = StokesSolver::new(robot.links(), disc).unwrap();
        let normal = g.wall_distance(body.links[0].start, 1.0).1;
        for k in 0..8 {
            let s = 0.001 * k as f64;
            let b = moved(&body, [s * normal[0] + 0.5 * s, s * normal[1]]);
            let solve = |solver: &mut StokesSolver, w: &Walls| {
                let forcing = Forcing {
                    walls: Some(w),
                    force: [0.01, -0.02],
                    torque: 0.003,
                    ..Default::default()
                };
                solver.solve(&b, &forcing).unwrap()
            };
            let mf = solve(&mut sf, &fast);
            let ms = solve(&mut ss, &schur);
            let dv = common::motion_difference(mf, ms);
            worst = worst.max(dv);
            if k == 0 {
                eprintln!(
                    "{what}: clearance {:.4}, |dU|/|U| {dv:.1e}",
                    clearance(&b, &g)
                );
            }
        }
        let c = sf.counters();
        assert_eq!(c.wall_fallbacks, 0, "{what}: GMRES met its tolerance");
        refreshes += c.wall_refreshes;
        solves += c.wall_solves;
    }
    eprintln!("worst |dU|/|U| {worst:.1e}; {refreshes} of {solves} solves refreshed");
    assert!(
        refreshes > 0 && refreshes < solves,
        "both kinds of solve ran"
    );
    assert!(worst < 1e-8, "fast wall solve vs Schur: {worst:e}");
}

#[test]
fn the_wall_distance_over_the_bump_is_exact_below_its_reach() {
    // Points over the bump, from the bump itself to the top wall: below the reach the distance
    // (and the sign) agree with a brute-force search over 200000 points of the bottom wall and
    // the top wall; at or above it the result is an upper bound at least the reach.
    for gap in [0.3, 0.2, 1.0] {
        let g = ChannelGeometry::scaled(1.0, gap);
        let dense: Vec<[f64; 2]> = (0..=200_000)
            .map(|i| {
                let x = -1.2 + 2.4 * i as f64 / 200_000.0;
                [x, g.bottom(x)]
            })
            .collect();
        let mut below = 0;
        for i in 0..60 {
            for j in 0..40 {
                let x = -1.1 + 2.2 * i as f64 / 59.0;
                let p = [
                    x,
                    g.bottom(x) + (g.height - g.bottom(x)) * (j as f64 + 0.5) / 40.0,
                ];
                let truth = dense
                    .iter()
                    .map(|q| (p[0] - q[0]).hypot(p[1] - q[1]))
                    .fold(g.height - p[1], f64::min);
                for reach in [0.08, 0.2] {
                    let d = g.wall_distance(p, reach).0;
                    // the search measures 40 chords over +-reach: at most h^2 k / 8 inside the bump
                    let curvature = 0.5 * (g.height - g.gap) * std::f64::consts::PI.powi(2);
                    let tol = 1.5 * (reach / 20.0).powi(2) * curvature / 8.0 + 1e-9;
                    if truth < reach {
                        below += 1;
                        assert!(
                            (d - truth).abs() < tol,
                            "{p:?} reach {reach}: {d} vs {truth}"
                        );
                    } else {
                        assert!(
                            d >= reach - tol && d >= truth - tol,
                            "{p:?}: {d} vs {truth}"
                        );
                    }
                }
            }
        }
        assert!(below > 100, "points within reach: {below}");
    }
}
