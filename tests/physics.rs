//! Physics-core acceptance tests (issue: physics core): reference speed, convergence, balances,
//! symmetries, covariance, closure, admissibility, pressure, integrator accuracy.
#![allow(clippy::disallowed_methods)] // test inputs and references, not the library's numerics

use chemoswim::gait::Gait;
mod common;
use chemoswim::gait::{run_gait, GaitMode};
use chemoswim::robot::ring;
use chemoswim::stokes::{kernel, Discretization, Forcing, LinkBody, StokesSolver};
use chemoswim::*;
use common::Lcg;

fn chain9() -> Robot {
    Robot::flagellar(9).unwrap()
}

fn solve(
    robot: &Robot,
    origin: [f64; 2],
    angle: f64,
    theta: &[f64],
    rates: &[f64],
) -> (LinkBody, StokesSolver, stokes::RigidMotion) {
    let disc = SwimmerConfig::new(*robot).discretization;
    let mut s = StokesSolver::new(robot.links(), disc).unwrap();
    let mut body = LinkBody::default();
    robot.fill_body(origin, angle, theta, rates, &mut body);
    let m = s.solve(&body, &Forcing::default()).unwrap();
    (body, s, m)
}

fn random_shape(robot: &Robot, rng: &mut Lcg) -> (Vec<f64>, Vec<f64>) {
    let (lo, hi) = robot.bounds();
    let theta: Vec<f64> = (0..robot.hinges)
        .map(|_| lo + 0.5 * (hi - lo) * (0.5 + rng.uniform()))
        .collect();
    let rates: Vec<f64> = (0..robot.hinges)
        .map(|_| 2.0 * rng.uniform() - 1.0)
        .collect();
    (theta, rates)
}

#[test]
fn sine_wave_speed_matches_the_independent_reference() {
    let c = SwimmerConfig::new(chain9());
    let run = run_gait(c, Gait::reference_sine(), 4.0, GaitMode::Continuous).unwrap();
    assert!(
        (run.mean_speed - 0.0227).abs() < 0.02 * 0.0227,
        "U = {}",
        run.mean_speed
    );
    let mut fine = c;
    fine.discretization.quadrature_points_per_link *= 2;
    let run2 = run_gait(fine, Gait::reference_sine(), 4.0, GaitMode::Continuous).unwrap();
    let rel = (run2.mean_speed - run.mean_speed).abs() / run.mean_speed;
    assert!(rel < 0.01, "doubling n_q changed U by {rel}");
}

#[test]
fn force_and_torque_balance_and_velocity_matching() {
    let mut rng = Lcg::new(7);
    for robot in [chain9(), Robot::ameboid(20).unwrap()] {
        let (mut theta, rates) = random_shape(&robot, &mut rng);
        if robot.topology == Topology::Ameboid {
            theta.iter_mut().for_each(|t| *t *= 0.3);
            ring::close(&mut theta);
        }
        let (body, s, m) = solve(&robot, [0.3, -0.2], 0.4, &theta, &rates);
        let (mut f, mut t) = ([0.0; 2], 0.0);
        let (mut pts, mut frc) = (vec![], vec![]);
        for (x, q) in s.quadrature_forces(body.link_length) {
            f[0] += q[0];
            f[1] += q[1];
            t += (x[0] - body.origin[0]) * q[1] - (x[1] - body.origin[1]) * q[0];
            pts.push(x);
            frc.push(q);
        }
        assert!(
            f[0].abs() < 1e-10 && f[1].abs() < 1e-10 && t.abs() < 1e-10,
            "{f:?} {t}"
        );
        // the flow at every force point equals the body velocity there
        let eps = s.discretization().epsilon;
        let nf = s.discretization().force_points_per_link;
        for (p, x) in s.force_points().iter().enumerate() {
            let link = &body.links[p / nf];
            let sarc = ((p % nf) as f64 + 0.5) * body.link_length / nf as f64;
            let d = link.deformation_velocity(sarc);
            let ub = [
                m.velocity[0] - m.rotation_rate * (x[1] - body.origin[1]) + d[0],
                m.velocity[1] + m.rotation_rate * (x[0] - body.origin[0]) + d[1],
            ];
            let u = kernel::velocity_at(*x, &pts, &frc, eps, 1.0);
            assert!((u[0] - ub[0]).abs() < 1e-10 && (u[1] - ub[1]).abs() < 1e-10);
        }
    }
}

#[test]
fn motion_is_linear_in_the_rates_and_reverses_with_them() {
    let r = chain9();
    let mut rng = Lcg::new(3);
    let (theta, r1) = random_shape(&r, &mut rng);
    let (_, r2) = random_shape(&r, &mut rng);
    let comb: Vec<f64> = r1.iter().zip(&r2).map(|(a, b)| 0.7 * a - 1.3 * b).collect();
    let neg: Vec<f64> = r1.iter().map(|a| -a).collect();
    let m1 = solve(&r, [0.0; 2], 0.0, &theta, &r1).2;
    let m2 = solve(&r, [0.0; 2], 0.0, &theta, &r2).2;
    let mc = solve(&r, [0.0; 2], 0.0, &theta, &comb).2;
    let mn = solve(&r, [0.0; 2], 0.0, &theta, &neg).2;
    for i in 0..2 {
        assert!((mc.velocity[i] - (0.7 * m1.velocity[i] - 1.3 * m2.velocity[i])).abs() < 1e-12);
        assert!((mn.velocity[i] + m1.velocity[i]).abs() < 1e-13);
    }
    assert!((mc.rotation_rate - (0.7 * m1.rotation_rate - 1.3 * m2.rotation_rate)).abs() < 1e-12);
    assert!((mn.rotation_rate + m1.rotation_rate).abs() < 1e-13);
    assert!(
        m1.velocity[0].abs() + m1.velocity[1].abs() > 1e-4,
        "the test shape must move"
    );
}

#[test]
fn mirrored_shape_mirrors_the_motion() {
    let mut rng = Lcg::new(11);
    for r in [chain9(), Robot::flagellar(3).unwrap()] {
        let (theta, rates) = random_shape(&r, &mut rng);
        let mt: Vec<f64> = theta.iter().map(|t| -t).collect();
        let mr: Vec<f64> = rates.iter().map(|t| -t).collect();
        let a = solve(&r, [0.0; 2], 0.0, &theta, &rates).2;
        let b = solve(&r, [0.0; 2], 0.0, &mt, &mr).2;
        assert!((a.velocity[0] - b.velocity[0]).abs() < 1e-12);
        assert!((a.velocity[1] + b.velocity[1]).abs() < 1e-12);
        assert!((a.rotation_rate + b.rotation_rate).abs() < 1e-12);
    }
}

#[test]
fn velocity_transforms_covariantly_under_rigid_motions() {
    let mut rng = Lcg::new(5);
    for r in [chain9(), Robot::ameboid(12).unwrap()] {
        let (mut theta, rates) = random_shape(&r, &mut rng);
        if r.topology == Topology::Ameboid {
            theta.iter_mut().for_each(|t| *t *= 0.3);
            ring::close(&mut theta);
        }
        let a = solve(&r, [0.0; 2], 0.0, &theta, &rates).2;
        let ang = 1.1;
        let b = solve(&r, [2.5, -7.0], ang, &theta, &rates).2;
        let (s, c) = f64::sin_cos(ang);
        let rot = [
            c * a.velocity[0] - s * a.velocity[1],
            s * a.velocity[0] + c * a.velocity[1],
        ];
        assert!((rot[0] - b.velocity[0]).abs() < 1e-11 && (rot[1] - b.velocity[1]).abs() < 1e-11);
        assert!((a.rotation_rate - b.rotation_rate).abs() < 1e-11);
    }
}

#[test]
fn pressure_matches_a_direct_evaluation() {
    let r = chain9();
    let mut rng = Lcg::new(9);
    let (theta, rates) = random_shape(&r, &mut rng);
    let (body, s, _) = solve(&r, [0.1, 0.2], 0.3, &theta, &rates);
    let (pts, frc): (Vec<_>, Vec<_>) = s.quadrature_forces(body.link_length).unzip();
    let mut nodes = vec![];
    r.body_nodes(&body, &mut nodes);
    for x in nodes.iter().chain([[0.5, 0.9], [-0.3, 0.0]].iter()) {
        let direct = kernel::pressure_at(*x, &pts, &frc, s.discretization().epsilon);
        let p = s.pressure_at(*x, body.link_length);
        assert!(
            (direct - p).abs() < 1e-12 * (1.0 + direct.abs()),
            "{direct} vs {p}"
        );
    }
}

#[test]
fn gauss_integrator_matches_midpoint_with_40_substeps() {
    let mut rng = Lcg::new(21);
    for robot in [chain9(), Robot::ameboid(20).unwrap()] {
        let fast = SwimmerConfig::new(robot);
        let mut reference = fast;
        reference.integrator = Integrator::Midpoint { substeps: 40 };
        let mut a = Swimmer::new(fast).unwrap();
        let mut b = Swimmer::new(reference).unwrap();
        let mut moved = 0.0;
        for _ in 0..15 {
            let act: Vec<f64> = (0..robot.hinges)
                .map(|_| 2.0 * rng.uniform() - 1.0)
                .collect();
            b.set_state(a.state().clone()).unwrap();
            let o0 = a.state().origin;
            a.step(&act).unwrap();
            b.step(&act).unwrap();
            let (sa, sb) = (a.state(), b.state());
            moved += (sa.origin[0] - o0[0]).abs();
            let mut err = (sa.angle - sb.angle).abs();
            err = err
                .max((sa.origin[0] - sb.origin[0]).abs())
                .max((sa.origin[1] - sb.origin[1]).abs());
            for (x, y) in sa.theta.iter().zip(&sb.theta) {
                err = err.max((x - y).abs());
            }
            assert!(
                err < 1e-6,
                "{:?}: per-step difference {err}",
                robot.topology
            );
        }
        assert!(moved > 1e-4);
    }
}

#[test]
fn ring_stays_closed_and_admissible_over_ten_thousand_random_steps() {
    let robot = Robot::ameboid(20).unwrap();
    let mut sw = Swimmer::new(SwimmerConfig::new(robot)).unwrap();
    let mut rng = Lcg::new(1);
    let mut psi = vec![0.0; 20];
    let mut nodes = vec![];
    let mut worst: f64 = 0.0;
    let mut act = vec![0.0; 20];
    for k in 0..10_000 {
        // persistent random actions (resampled every 5 steps) explore large deformations
        if k % 5 == 0 {
            act.iter_mut().for_each(|a| *a = 2.0 * rng.uniform() - 1.0);
        }
        sw.step(&act).unwrap();
        let th = &sw.state().theta;
        let g = ring::closure_gap(th);
        worst = worst.max(robot.link_length() * (g[0] * g[0] + g[1] * g[1]).sqrt());
        assert!(
            robot.is_admissible(th, &mut psi, &mut nodes),
            "step {k} left the admissible set"
        );
    }
    assert!(worst < 1e-9, "closure error {worst}");
    let (steps, rejected) = sw.step_counts();
    assert!(
        rejected > 0 && rejected < steps,
        "the test must exercise rejection ({rejected}/{steps})"
    );
}

#[test]
fn chain_never_leaves_its_box_or_self_intersects() {
    for bx in [AngleBox::Symmetric, AngleBox::Reorientation] {
        let robot = Robot::flagellar(9).unwrap().with_box(bx).unwrap();
        let mut sw = Swimmer::new(SwimmerConfig::new(robot)).unwrap();
        let mut rng = Lcg::new(2);
        let mut psi = vec![0.0; 10];
        let mut nodes = vec![];
        let mut act = vec![0.0; 9];
        for k in 0..10_000 {
            if k % 4 == 0 {
                act.iter_mut().for_each(|a| *a = 2.0 * rng.uniform() - 1.0);
            }
            sw.step(&act).unwrap();
            assert!(robot.is_admissible(&sw.state().theta, &mut psi, &mut nodes));
        }
        let (_, rejected) = sw.step_counts();
        assert!(rejected > 0);
    }
}

#[test]
fn holding_at_the_box_keeps_the_robots_admissible_and_moving() {
    // The same persistent random actions under both rules: with `AtBound::Hold` the robot never
    // leaves the admissible set either, but far fewer steps are rejected (the hinges at their stops
    // hold, the others go on), and a step with a held hinge leaves that hinge where it was.
    // (the ring in the link box, where a held hinge keeps its own angle; tests/ring_box.rs holds
    // at the hinge box)
    let ring = Robot::new(Topology::Ameboid, 20, AngleBox::Symmetric).unwrap();
    for (robot, period) in [(ring, 5), (chain9(), 4)] {
        let n = robot.hinges;
        let mut sws: Vec<Swimmer> = [AtBound::Reject, AtBound::Hold]
            .into_iter()
            .map(|b| {
                let mut c = SwimmerConfig::new(robot);
                c.at_bound = b;
                Swimmer::new(c).unwrap()
            })
            .collect();
        let mut rng = Lcg::new(3);
        let (mut psi, mut nodes) = (vec![0.0; robot.links()], vec![]);
        let mut act = vec![0.0; n];
        let (mut held_steps, mut worst) = (0, 0.0f64);
        for k in 0..4000 {
            if k % period == 0 {
                act.iter_mut().for_each(|a| *a = 2.0 * rng.uniform() - 1.0);
            }
            sws[0].step(&act).unwrap();
            let before = sws[1].state().theta.clone();
            let r = sws[1].step(&act).unwrap();
            let th = &sws[1].state().theta;
            assert!(
                robot.is_admissible(th, &mut psi, &mut nodes),
                "{:?} step {k} left the admissible set",
                robot.topology
            );
            if robot.topology == Topology::Ameboid {
                let g = ring::closure_gap(th);
                worst = worst.max(robot.link_length() * g[0].hypot(g[1]));
            }
            if r.held > 0 && !r.rejected {
                held_steps += 1;
                // ring: the re-closure moves every hinge at round-off level
                let still = before
                    .iter()
                    .zip(th)
                    .filter(|(a, b)| (*a - *b).abs() < 1e-6);
                assert!(still.count() >= r.held, "step {k}: {} held", r.held);
            }
        }
        assert!(worst < 1e-9, "closure error {worst}");
        let (steps, rejected_reject) = sws[0].step_counts();
        let (_, rejected_hold) = sws[1].step_counts();
        assert!(held_steps > steps / 10, "{held_steps} steps held a hinge");
        assert!(
            2 * rejected_hold < rejected_reject,
            "{:?}: rejected {rejected_hold} (hold) vs {rejected_reject} (reject) of {steps}",
            robot.topology
        );
        assert_eq!(sws[0].step(&act).unwrap().held, 0);
    }
}

#[test]
fn invalid_inputs_are_refused_with_messages() {
    assert!(Robot::flagellar(1)
        .unwrap_err()
        .to_string()
        .contains("hinges"));
    assert!(Robot::ameboid(2).is_err());
    let bad = Discretization {
        force_points_per_link: 4,
        quadrature_points_per_link: 10,
        epsilon: 0.0025,
        layout: Default::default(),
    };
    assert!(StokesSolver::new(10, bad)
        .unwrap_err()
        .to_string()
        .contains("multiple"));
    let mut sw = Swimmer::new(SwimmerConfig::new(chain9())).unwrap();
    assert!(sw
        .step(&[0.0; 3])
        .unwrap_err()
        .to_string()
        .contains("9 hinges"));
    assert!(sw
        .step(&[f64::NAN; 9])
        .unwrap_err()
        .to_string()
        .contains("finite"));
    let mut c = SwimmerConfig::new(chain9());
    c.dt = -1.0;
    assert!(Swimmer::new(c).is_err());
    let mut st = sw.state().clone();
    st.theta[0] = 3.0;
    assert!(sw
        .set_state(st)
        .unwrap_err()
        .to_string()
        .contains("admissible"));
}

#[test]
fn gauss_in_flow_matches_midpoint() {
    let mut rng = Lcg::new(23);
    // (robot, U_v, tolerance per step): U_v = 0.25 is 5.3 U for the chain, 0.03 is 5.5 U for the ring
    // (the tops of Fig. 5C/F); 0.5 is 10.7 U, past the chain's extended range (U_v/U up to 10), where
    // the difference grows to 1.3e-5 per step. The chain's difference is the 2-sample interpolation's (it does not
    // shrink with more Picard passes or a finer reference). For the ring the reference's own RK2
    // integration of the constrained shape ODE differs from the Gauss scheme's RK4 by ~7e-6 per step
    // even as U_v -> 0, hence its looser bound.
    let ring = Robot::ameboid(20).unwrap();
    let cases = [
        (chain9(), 0.1, 1e-6),
        (chain9(), 0.25, 3e-6),
        (chain9(), 0.5, 2e-5),
        (ring, 0.03, 1e-5),
        (ring, 0.1, 1e-5),
    ];
    for (robot, strength, tol) in cases {
        let mut fast = SwimmerConfig::new(robot);
        fast.flow = field::BackgroundFlow::cellular_vortex(strength, 1.0).unwrap();
        let mut reference = fast;
        reference.integrator = Integrator::Midpoint { substeps: 40 };
        let mut a = Swimmer::new(fast).unwrap();
        let mut b = Swimmer::new(reference).unwrap();
        a.place([0.3, 0.2], 0.5);
        let mut worst: f64 = 0.0;
        for _ in 0..10 {
            let act: Vec<f64> = (0..robot.hinges)
                .map(|_| 2.0 * rng.uniform() - 1.0)
                .collect();
            b.set_state(a.state().clone()).unwrap();
            a.step(&act).unwrap();
            b.step(&act).unwrap();
            let (sa, sb) = (a.state(), b.state());
            worst = worst.max((sa.angle - sb.angle).abs());
            worst = worst
                .max((sa.origin[0] - sb.origin[0]).abs())
                .max((sa.origin[1] - sb.origin[1]).abs());
        }
        assert!(
            worst < tol,
            "{:?} at U_v = {strength}: per-step difference {worst}",
            robot.topology
        );
    }
}

/// The body-frame back-substitution used in background flows equals a full world-frame solve: same
/// rigid motion (rotated) and same pressures at the nodes.
#[test]
fn kept_factorisation_in_flow_matches_world_solve() {
    let mut rng = Lcg::new(31);
    let flow = field::BackgroundFlow::cellular_vortex(0.2, 1.0).unwrap();
    let bg = move |x: [f64; 2]| flow.velocity(x);
    for robot in [chain9(), Robot::ameboid(20).unwrap()] {
        let disc = SwimmerConfig::new(robot).discretization;
        let (theta, rates) = random_shape(&robot, &mut rng);
        let (o, a) = ([0.37, -0.81], 2.1);
        let mut world = StokesSolver::new(robot.links(), disc).unwrap();
        let mut body = LinkBody::default();
        robot.fill_body(o, a, &theta, &rates, &mut body);
        let forcing = Forcing {
            background: Some(&bg),
            ..Default::default()
        };
        let mw = world.solve(&body, &forcing).unwrap();
        let mut nodes = Vec::new();
        robot.body_nodes(&body, &mut nodes);
        let pw: Vec<f64> = nodes
            .iter()
            .map(|x| world.pressure_at(*x, body.link_length))
            .collect();

        let mut kept = StokesSolver::new(robot.links(), disc).unwrap();
        robot.fill_body([0.0, 0.0], 0.0, &theta, &rates, &mut body);
        kept.assemble(&body, &Forcing::default()).unwrap();
        kept.factorize_kept().unwrap();
        let mk = kept.resolve_in_flow(o, a, &bg);
        robot.body_nodes(&body, &mut nodes);
        let pk: Vec<f64> = nodes
            .iter()
            .map(|x| kept.pressure_at(*x, body.link_length))
            .collect();

        let (sn, cs) = a.sin_cos();
        let v = [
            cs * mk.velocity[0] - sn * mk.velocity[1],
            sn * mk.velocity[0] + cs * mk.velocity[1],
        ];
        let scale = mw.velocity[0].hypot(mw.velocity[1]);
        assert!(
            scale > 1e-3,
            "{:?}: the flow must move the body",
            robot.topology
        );
        assert!((v[0] - mw.velocity[0]).abs() < 1e-11 * scale.max(1.0));
        assert!((v[1] - mw.velocity[1]).abs() < 1e-11 * scale.max(1.0));
        assert!((mk.rotation_rate - mw.rotation_rate).abs() < 1e-11);
        let pmax = pw.iter().fold(0.0f64, |m, p| m.max(p.abs()));
        for (p, q) in pw.iter().zip(&pk) {
            assert!(
                (p - q).abs() < 1e-9 * pmax,
                "{:?}: pressure {p} vs {q}",
                robot.topology
            );
        }
        // a second placement reuses the factorisation
        let m2 = kept.resolve_in_flow([1.5, 0.5], -0.7, &bg);
        assert!(m2.rotation_rate.is_finite());
        assert_eq!(kept.counters().solves, 1);
    }
}

/// A body that does not swim, at the centre of a vortex cell, turns with the fluid: the flow there
/// is a solid-body rotation at half the vorticity, `pi U_v / cell`, which any rigid body follows
/// exactly without forces. Checked for the chain and the ring (cells 20x the body, so the strain a
/// body of finite size feels is small), with the centroid staying at the centre.
#[test]
fn a_passive_body_at_a_cell_centre_turns_with_the_fluid() {
    let (uv, cell) = (0.05, 20.0);
    for robot in [chain9(), Robot::ameboid(20).unwrap()] {
        let mut cfg = SwimmerConfig::new(robot);
        cfg.flow = field::BackgroundFlow::cellular_vortex(uv, cell).unwrap();
        let mut sw = Swimmer::new(cfg).unwrap();
        let centre = [cell / 2.0, cell / 2.0];
        sw.place(centre, 0.3);
        let zero = vec![0.0; robot.hinges];
        let (_, h0) = sw.centroid_and_heading();
        for _ in 0..10 {
            sw.step(&zero).unwrap();
        }
        let (c, h1) = sw.centroid_and_heading();
        let want = 0.5 * cfg.flow.vorticity(centre) * 10.0 * cfg.dt;
        assert!(
            (want - std::f64::consts::PI * uv / cell * 2.0).abs() < 1e-12,
            "the flow's vorticity"
        );
        let turned = h1 - h0;
        assert!(
            (turned - want).abs() < 1e-3 * want.abs(),
            "{:?}: turned {turned}, the fluid {want}",
            robot.topology
        );
        let moved = (c[0] - centre[0]).hypot(c[1] - centre[1]);
        assert!(moved < 1e-3, "{:?}: drifted {moved}", robot.topology);
    }
}

/// Why the chain is not trapped in Fig. 5's vortices (`docs/vortex.md`): a straight chain that
/// does not swim, as long as a cell, follows the flow averaged over neighbouring cells, whose paths
/// are not closed, and is carried out of its cell; the ring (diameter L/pi) is not.
/// (`debug_passive_in_vortex`, lab/README.md, measures it over 8 starts.)
#[test]
fn the_flow_carries_a_passive_chain_out_of_its_cell_but_not_a_ring() {
    let uv = 0.14; // 3 U for the chain
    for (robot, leaves) in [(chain9(), true), (Robot::ameboid(20).unwrap(), false)] {
        let mut cfg = SwimmerConfig::new(robot);
        cfg.flow = field::BackgroundFlow::cellular_vortex(uv, 1.0).unwrap();
        let mut sw = Swimmer::new(cfg).unwrap();
        sw.place([0.1, 0.25], 1.0);
        let zero = vec![0.0; robot.hinges];
        let mut cells = std::collections::BTreeSet::new();
        while sw.state().time < 200.0 {
            sw.step(&zero).unwrap();
            let c = sw.centroid_and_heading().0;
            cells.insert((c[0].floor() as i64, c[1].floor() as i64));
        }
        assert_eq!(
            cells.len() > 2,
            leaves,
            "{:?} visited {} cells",
            robot.topology,
            cells.len()
        );
    }
}
