//! The `nodes` point layout (docs/model.md section 3, "Point layouts"): its points, the assignment of
//! quadrature points to force points and their weights, the balances and velocity matching it solves
//! for both robots, the reference figures at the authors' 4/8, and its convergence to `centres`.
#![allow(clippy::disallowed_methods)] // test inputs and references, not the library's numerics

use chemoswim::gait::Gait;
use chemoswim::gait::{run_gait, GaitMode};
use chemoswim::robot::ring;
use chemoswim::stokes::layout::straight_rod_drag_anisotropy;
use chemoswim::stokes::{kernel, Discretization, Forcing, LinkBody, PointLayout, StokesSolver};
use chemoswim::*;
mod common;
use common::Lcg;

fn disc(nf: usize, nq: usize, layout: PointLayout) -> Discretization {
    Discretization {
        force_points_per_link: nf,
        quadrature_points_per_link: nq,
        epsilon: 0.0025,
        layout,
    }
}

/// A random admissible shape with random rates (ring: closed, small deviations).
fn shape(robot: &Robot, rng: &mut Lcg) -> (Vec<f64>, Vec<f64>) {
    let (lo, hi) = robot.bounds();
    let mut theta: Vec<f64> = (0..robot.hinges)
        .map(|_| lo + 0.5 * (hi - lo) * (0.5 + rng.uniform()))
        .collect();
    if robot.topology == Topology::Ameboid {
        theta.iter_mut().for_each(|t| *t *= 0.3);
        ring::close(&mut theta);
    }
    let rates = (0..robot.hinges)
        .map(|_| 2.0 * rng.uniform() - 1.0)
        .collect();
    (theta, rates)
}

/// The point at arclength `s` from `X_0` along the body's polyline (the ring wraps round).
fn along(body: &LinkBody, s: f64) -> [f64; 2] {
    let l = body.link_length;
    let j = ((s / l).floor() as usize).min(body.links.len() - 1);
    body.links[j].point(s - j as f64 * l)
}

fn solved(robot: Robot, d: Discretization, seed: u64) -> (LinkBody, StokesSolver, RigidMotion) {
    let (theta, rates) = shape(&robot, &mut Lcg::new(seed));
    let mut body = LinkBody::default();
    robot.fill_body([0.3, -0.2], 0.4, &theta, &rates, &mut body);
    let mut s = StokesSolver::new(robot.links(), d).unwrap();
    let m = s.solve(&body, &Forcing::default()).unwrap();
    (body, s, m)
}

use chemoswim::stokes::RigidMotion;

fn close(a: [f64; 2], b: [f64; 2], tol: f64) -> bool {
    (a[0] - b[0]).abs() < tol && (a[1] - b[1]).abs() < tol
}

#[test]
fn points_assignment_and_weights_follow_the_definition() {
    // chain 4/8 (even ratio: ties), ring 2/20 (the default counts) and ring 2/6 (odd ratio: none)
    for (robot, nf, nq) in [
        (Robot::flagellar(9).unwrap(), 4, 8),
        (Robot::ameboid(20).unwrap(), 2, 20),
        (Robot::ameboid(20).unwrap(), 2, 6),
    ] {
        let (body, s, _) = solved(robot, disc(nf, nq, PointLayout::Nodes), 3);
        let nl = robot.links();
        let closed = robot.topology == Topology::Ameboid;
        let tip = usize::from(!closed);
        let (hf, hq) = (1.0 / (nl * nf) as f64, 1.0 / (nl * nq) as f64);
        // force points at s = k L/(N_L n_f), both tips included on the chain
        let fp = s.force_points();
        assert_eq!(fp.len(), nl * nf + tip, "{robot:?}");
        for (k, x) in fp.iter().enumerate() {
            assert!(
                close(*x, along(&body, k as f64 * hf), 1e-12),
                "force point {k}"
            );
        }
        // quadrature points at s = g L/(N_L n_q); each carries l/n_q times the traction of the
        // nearest force point along the arclength, or half of each of two at a tie
        let nqp = nl * nq + tip;
        let mut carried = vec![[0.0; 2]; nqp];
        for (x, f) in s.quadrature_forces(body.link_length) {
            let g = (0..nqp)
                .find(|&g| close(x, along(&body, g as f64 * hq), 1e-12))
                .expect("a quadrature point off the grid");
            carried[g][0] += f[0];
            carried[g][1] += f[1];
        }
        let t = s.tractions();
        let w = body.link_length / nq as f64;
        let r = nq / nf;
        for (g, c) in carried.iter().enumerate() {
            // 2g against (2k + 1) r: below the midpoint between force points k and k+1, at it, above
            let k = g / r;
            let twice = 2 * (g - k * r);
            let wrap = |k: usize| if closed { k % (nl * nf) } else { k };
            let expect = match twice.cmp(&r) {
                std::cmp::Ordering::Less => [t[k][0] * w, t[k][1] * w],
                std::cmp::Ordering::Greater => {
                    let k1 = wrap(k + 1);
                    [t[k1][0] * w, t[k1][1] * w]
                }
                std::cmp::Ordering::Equal => {
                    let k1 = wrap(k + 1);
                    [
                        0.5 * (t[k][0] + t[k1][0]) * w,
                        0.5 * (t[k][1] + t[k1][1]) * w,
                    ]
                }
            };
            let scale = t
                .iter()
                .map(|v| v[0].abs().max(v[1].abs()))
                .fold(0.0, f64::max)
                * w;
            assert!(
                close(*c, expect, 1e-12 * scale),
                "{robot:?} {nf}/{nq} quadrature point {g}: {c:?} vs {expect:?}"
            );
        }
    }
}

#[test]
fn free_body_is_force_and_torque_free_and_matches_the_body_velocity() {
    for (robot, nf, nq) in [
        (Robot::flagellar(9).unwrap(), 4, 8),
        (Robot::flagellar(9).unwrap(), 4, 40),
        (Robot::ameboid(20).unwrap(), 2, 20),
    ] {
        let (body, s, m) = solved(robot, disc(nf, nq, PointLayout::Nodes), 11);
        let (mut f, mut tq) = ([0.0; 2], 0.0);
        let (mut pts, mut frc) = (vec![], vec![]);
        for (x, q) in s.quadrature_forces(body.link_length) {
            f[0] += q[0];
            f[1] += q[1];
            tq += (x[0] - body.origin[0]) * q[1] - (x[1] - body.origin[1]) * q[0];
            pts.push(x);
            frc.push(q);
        }
        assert!(
            f[0].abs() < 1e-10 && f[1].abs() < 1e-10 && tq.abs() < 1e-10,
            "{robot:?}: {f:?} {tq}"
        );
        // the flow at force point k (on link k / n_f, or the front tip) is the body velocity there
        let nl = robot.links();
        for (k, x) in s.force_points().iter().enumerate() {
            let j = (k / nf).min(nl - 1);
            let sarc = (k - j * nf) as f64 * body.link_length / nf as f64;
            let d = body.links[j].deformation_velocity(sarc);
            let ub = [
                m.velocity[0] - m.rotation_rate * (x[1] - body.origin[1]) + d[0],
                m.velocity[1] + m.rotation_rate * (x[0] - body.origin[0]) + d[1],
            ];
            let u = kernel::velocity_at(*x, &pts, &frc, 0.0025, 1.0);
            assert!(close(u, ub, 1e-10), "{robot:?} force point {k}");
        }
        // pressure from the solver equals the direct sum over the quadrature forces
        let x = [0.37, 0.21];
        let direct = kernel::pressure_at(x, &pts, &frc, 0.0025);
        let p = s.pressure_at(x, body.link_length);
        assert!(
            (p - direct).abs() < 1e-10 * direct.abs().max(1.0),
            "{p} {direct}"
        );
    }
}

#[test]
fn straight_rod_drag_anisotropy_is_the_reference_in_both_layouts() {
    // docs/model.md section 3: 1.43 (nodes, 4/8), 1.90 (centres, 4/8), 1.70 once converged
    let a = |nq, layout| straight_rod_drag_anisotropy(10, disc(4, nq, layout)).unwrap();
    let (nodes8, centres8) = (a(8, PointLayout::Nodes), a(8, PointLayout::Centres));
    assert!((nodes8 - 1.43).abs() < 0.01, "nodes 4/8: {nodes8}");
    assert!((centres8 - 1.90).abs() < 0.01, "centres 4/8: {centres8}");
    for nq in [40, 80] {
        let (n, c) = (a(nq, PointLayout::Nodes), a(nq, PointLayout::Centres));
        assert!(
            (n - 1.70).abs() < 0.015 && (c - 1.70).abs() < 0.015,
            "4/{nq}: {n} {c}"
        );
        assert!((n - c).abs() < 0.01 * c, "4/{nq}: nodes {n} centres {c}");
    }
}

#[test]
fn sine_wave_speeds_differ_at_4_8_and_agree_once_converged() {
    let speed = |nq, layout| {
        let mut c = SwimmerConfig::new(Robot::flagellar(9).unwrap());
        c.discretization = disc(4, nq, layout);
        run_gait(c, Gait::reference_sine(), 4.0, GaitMode::Continuous)
            .unwrap()
            .mean_speed
    };
    // docs/model.md section 3: 0.0311 centres, 0.0124 nodes at 4/8; 0.0226-0.0227 converged
    let (c8, n8) = (speed(8, PointLayout::Centres), speed(8, PointLayout::Nodes));
    assert!((c8 - 0.0311).abs() < 0.03 * 0.0311, "centres 4/8: {c8}");
    assert!((n8 - 0.0124).abs() < 0.03 * 0.0124, "nodes 4/8: {n8}");
    let (c40, n40) = (
        speed(40, PointLayout::Centres),
        speed(40, PointLayout::Nodes),
    );
    assert!(
        (n40 - c40).abs() < 0.03 * c40,
        "4/40: nodes {n40} centres {c40}"
    );
    assert!((n40 - 0.0227).abs() < 0.03 * 0.0227, "nodes 4/40: {n40}");
}

#[test]
fn swimmers_step_in_the_nodes_layout_in_free_space_and_in_flow() {
    // the ring re-plans the solver for a closed body; the flow uses the kept factorisation
    for robot in [Robot::flagellar(9).unwrap(), Robot::ameboid(20).unwrap()] {
        for flow in [
            field::BackgroundFlow::None,
            field::BackgroundFlow::cellular_vortex(0.01, 1.0).unwrap(),
        ] {
            let mut c = SwimmerConfig::new(robot);
            c.discretization.layout = PointLayout::Nodes;
            c.flow = flow;
            let mut sw = Swimmer::new(c).unwrap();
            let mut mid = c;
            mid.integrator = dynamics::Integrator::Midpoint { substeps: 40 };
            let mut sm = Swimmer::new(mid).unwrap();
            let a: Vec<f64> = (0..robot.hinges).map(|i| (i as f64).cos()).collect();
            for _ in 0..3 {
                sw.step(&a).unwrap();
                sm.step(&a).unwrap();
            }
            let (x, y) = (sw.state(), sm.state());
            let moved = x.origin[0].hypot(x.origin[1]);
            let gap = (x.origin[0] - y.origin[0]).hypot(x.origin[1] - y.origin[1]);
            assert!(moved > 1e-4, "{robot:?} did not move");
            assert!(gap < 1e-6, "{robot:?} {flow:?}: gauss vs midpoint {gap}");
        }
    }
}

#[test]
fn the_layout_reads_from_json_with_centres_as_default() {
    let d: Discretization = serde_json::from_str(
        r#"{"force_points_per_link":4,"quadrature_points_per_link":8,"epsilon":0.0025}"#,
    )
    .unwrap();
    assert_eq!(d.layout, PointLayout::Centres);
    // the default is not written, so configs serialise as before the field existed
    assert!(!serde_json::to_string(&d).unwrap().contains("layout"));
    let n = disc(4, 8, PointLayout::Nodes);
    let text = serde_json::to_string(&n).unwrap();
    assert!(text.contains(r#""layout":"nodes""#), "{text}");
    assert_eq!(serde_json::from_str::<Discretization>(&text).unwrap(), n);
    assert_eq!("nodes".parse::<PointLayout>().unwrap(), PointLayout::Nodes);
    let e = PointLayout::parse("vertices").unwrap_err().to_string();
    assert!(e.contains("vertices") && e.contains("nodes"), "{e}");
    // the probe: discretization.layout changes the answer; an unknown one is refused by name
    let req = |layout: &str| {
        format!(
            r#"{{"robot":"flagellar","hinges":9,"discretization":{{"force_points_per_link":4,
            "quadrature_points_per_link":8,"epsilon":0.0025{layout}}},"angles":[0.2,-0.1,0.3,0,0.1,
            -0.2,0.1,0,0.2],"rates":[1,0.5,-0.5,1,0,-1,0.3,0.2,-0.4],"background":null}}"#
        )
    };
    let c = probe::probe_json(&req("")).unwrap();
    let nd = probe::probe_json(&req(r#","layout":"nodes""#)).unwrap();
    let cc = probe::probe_json(&req(r#","layout":"centres""#)).unwrap();
    assert_eq!(c, cc);
    assert!((c.velocity[0] - nd.velocity[0]).abs() > 1e-4 * c.velocity[0].abs());
    assert_eq!(nd.nodes.len(), 11);
    let bad = probe::probe_json(&req(r#","layout":"vertices""#)).unwrap_err();
    assert!(bad.to_string().contains("vertices"), "{bad}");
}

#[test]
fn walls_see_the_nodes_layout_no_slip_on_the_walls_and_on_the_body() {
    use chemoswim::stokes::{WallMethod, Walls};
    let walls = Walls::for_channel(chemoswim::scenario::Constriction::geometry_for(
        Topology::Flagellar,
        0.3,
    ))
    .unwrap();
    let robot = Robot::flagellar(9).unwrap();
    let theta: Vec<f64> = (0..9).map(|i| 0.4 * (i as f64 + 0.3).sin()).collect();
    let rates: Vec<f64> = (0..9).map(|i| (0.7 * i as f64 + 0.3).cos()).collect();
    let mut body = LinkBody::default();
    robot.fill_body([-1.3, 1.75], -0.1, &theta, &rates, &mut body);
    let d = disc(4, 40, PointLayout::Nodes);
    let solve = |w: &Walls| {
        let mut s = StokesSolver::new(robot.links(), d).unwrap();
        let forcing = Forcing {
            walls: Some(w),
            ..Default::default()
        };
        let m = s.solve(&body, &forcing).unwrap();
        (s, m)
    };
    let (s, m) = solve(&walls);
    let l = body.link_length;
    let worst = walls
        .points()
        .iter()
        .map(|p| s.velocity_at(*p, l, Some(&walls)))
        .fold(0.0_f64, |a, u| a.max(u[0].abs()).max(u[1].abs()));
    assert!(worst < 1e-8, "wall velocity {worst:e}");
    for (k, x) in s.force_points().iter().enumerate() {
        let j = (k / 4).min(9);
        let ud = body.links[j].deformation_velocity((k - 4 * j) as f64 * l / 4.0);
        let o = body.origin;
        let want = [
            ud[0] + m.velocity[0] - m.rotation_rate * (x[1] - o[1]),
            ud[1] + m.velocity[1] + m.rotation_rate * (x[0] - o[0]),
        ];
        assert!(
            close(s.velocity_at(*x, l, Some(&walls)), want, 1e-3),
            "force point {k}"
        );
    }
    // the Krylov wall method solves the same system
    let mut krylov = walls.clone();
    krylov.method = WallMethod::Krylov {
        tolerance: 1e-12,
        refresh_after: usize::MAX,
    };
    let (_, mk) = solve(&krylov);
    let gap = (mk.velocity[0] - m.velocity[0]).hypot(mk.velocity[1] - m.velocity[1]);
    assert!(gap < 1e-8 * m.velocity[0].hypot(m.velocity[1]), "{gap:e}");
}
