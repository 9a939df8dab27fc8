//! The integrators of a control step ([`super::Integrator`]): RK2 midpoint substeps, and the Gauss
//! scheme in free space, in a background flow and near walls (the module docs of
//! [`crate::dynamics`] say when each is used).

use crate::math::Elementary;

use super::{
    guard::beyond_shift, Integrator, Swimmer, FLOW_PASSES, PICARD_TOLERANCE, WALL_PASSES,
    WALL_SUBSTEPS_FINEST,
};
use crate::error::Result;
use crate::stokes::Forcing;

/// RK4 steps of a held-shape step's path ([`Swimmer::integrate_held`]): steric evaluations only,
/// no solve. At the guard's closest approach (`d = 0.012`) 50 and 400 give the same step to the
/// printed digits (`debug_contact_held`, lab/contact/README.md).
const HELD_RK4_STEPS: usize = 50;

impl Swimmer {
    /// Solve at the current world state with `self.rates` as the hinge rates; world velocity of `X_0`.
    pub(super) fn world_motion(&mut self) -> Result<([f64; 2], f64)> {
        let (force, torque) = self.steric_force();
        let flow = self.config.flow;
        let bg = move |x: [f64; 2]| flow.velocity(x);
        let forcing = Forcing {
            background: if flow.is_none() { None } else { Some(&bg) },
            force,
            torque,
            walls: self.walls.as_deref(),
        };
        let m = self.solver.solve(&self.body, &forcing)?;
        Ok((m.velocity, m.rotation_rate))
    }

    /// Fills `self.body` at the current world state (with `self.rates`) and sums the steric force
    /// of the walls on its nodes and force points, and its torque about `X_0` (zero without walls).
    fn steric_force(&mut self) -> ([f64; 2], f64) {
        self.fill_world_body();
        let (mut force, mut torque) = ([0.0; 2], 0.0);
        if let Some(w) = self.walls.as_deref() {
            let o = self.body.origin;
            self.config.robot.body_nodes(&self.body, &mut self.nodes);
            for x in &self.nodes {
                w.add_steric(*x, o, &mut force, &mut torque);
            }
            let nf = self.config.discretization.force_points_per_link;
            let l = self.body.link_length;
            for link in &self.body.links {
                for c in 0..nf {
                    let x = link.point((c as f64 + 0.5) * l / nf as f64);
                    w.add_steric(x, o, &mut force, &mut torque);
                }
            }
        }
        (force, torque)
    }

    /// The rigid velocity `M F(q) + r` of the held shape at pose `q` under the steric force, for
    /// the mobility `m` of [`Swimmer::integrate_held`] and the residual `r`.
    fn held_velocity(&mut self, q: [f64; 3], m: &[[f64; 3]; 3], r: [f64; 3]) -> [f64; 3] {
        self.set_pose(q);
        let (f, t) = self.steric_force();
        let ft = [f[0], f[1], t];
        std::array::from_fn(|i| (0..3).map(|k| m[i][k] * ft[k]).sum::<f64>() + r[i])
    }

    /// Integrates `q' = M F(q) + r(q)` from `q0` over the control step on [`HELD_RK4_STEPS`]
    /// RK4 steps, the residual `r` quadratic in the pose's progress `s` along `q0 -> q1` (`r0`,
    /// `rm`, `r1` at `s = 0, 1/2, 1`; `r0` throughout when `q1 = q0`); leaves the end pose in the
    /// state.
    fn held_path(
        &mut self,
        q0: [f64; 3],
        m: &[[f64; 3]; 3],
        (r0, q1, rm, r1): ([f64; 3], [f64; 3], [f64; 3], [f64; 3]),
    ) {
        let h = self.config.dt / HELD_RK4_STEPS as f64;
        let d: [f64; 3] = std::array::from_fn(|i| q1[i] - q0[i]);
        let dd: f64 = d.iter().map(|x| x * x).sum();
        let r = |q: [f64; 3]| -> [f64; 3] {
            let s = if dd > 0.0 {
                (0..3).map(|i| (q[i] - q0[i]) * d[i]).sum::<f64>() / dd
            } else {
                0.0
            };
            // the quadratic through (0, r0), (1/2, rm), (1, r1)
            std::array::from_fn(|i| {
                r0[i]
                    + s * (4.0 * rm[i] - 3.0 * r0[i] - r1[i])
                    + 2.0 * s * s * (r0[i] + r1[i] - 2.0 * rm[i])
            })
        };
        let add = |q: [f64; 3], k: [f64; 3], c: f64| -> [f64; 3] {
            std::array::from_fn(|i| q[i] + c * k[i])
        };
        let mut q = q0;
        for _ in 0..HELD_RK4_STEPS {
            let k1 = self.held_velocity(q, m, r(q));
            let q2 = add(q, k1, 0.5 * h);
            let k2 = self.held_velocity(q2, m, r(q2));
            let q3 = add(q, k2, 0.5 * h);
            let k3 = self.held_velocity(q3, m, r(q3));
            let q4 = add(q, k3, h);
            let k4 = self.held_velocity(q4, m, r(q4));
            q = std::array::from_fn(|j| {
                q[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
            });
            // a force too stiff for these steps: stop where the wall guard will see the overshoot
            // (a pose moved beyond `WALL_MAX_SHIFT`, or not a number) and take the next rung
            if beyond_shift([q[0], q[1]], [q0[0], q0[1]]) {
                break;
            }
        }
        self.set_pose(q);
    }

    /// A step of the held shape (every hinge rate zero: a stalled, null or rejected step) near the
    /// walls in a quiescent fluid. The rigid velocity is then linear in the steric force and
    /// torque, `v = M(q) F(q)`: the stiffness is in `F` alone, while the mobility `M` (3x3, of the
    /// held shape with the walls) is smooth in the pose. So three solves replace the midpoint
    /// rung's `2 x substeps`: one at the start pose with a fresh preconditioner gives `M` from its
    /// factorisation ([`crate::stokes::StokesSolver::factorized_mobility`]) and the exact velocity;
    /// `q' = M F(q) + r` is integrated on [`HELD_RK4_STEPS`] RK4 steps of steric evaluations only
    /// (`r` the residual `v - M F` of that solve); two more solves, at the pose so predicted and
    /// halfway to it, give the residual there (the change of the mobility along the way), and the
    /// path is integrated again with the residual quadratic in the pose along the prediction.
    /// Against RK2 on 320 substeps it is about as close as the 20 midpoint substeps it replaces
    /// (within 1.5 times their difference, closer where the force is stiffest; test
    /// `held_steps_match_fine_midpoint`); the pressures are the mean of the start and end
    /// solves'.
    pub(super) fn integrate_held(&mut self) -> Result<()> {
        let q0 = self.pose();
        self.rates.fill(0.0);
        self.pressure_acc.fill(0.0);
        self.solver.refresh_walls_next();
        let m0 = self.world_motion()?;
        self.accumulate_pressure(0.5);
        let m = self.solver.factorized_mobility();
        let r0 = self.held_residual(q0, &m, m0);
        self.held_path(q0, &m, (r0, q0, r0, r0));
        let q1 = self.pose();
        if beyond_shift([q1[0], q1[1]], [q0[0], q0[1]]) {
            // overshot already (the guard undoes it): no solve at a pose the step cannot end at
            self.pressure.copy_from_slice(&self.pressure_acc);
            return Ok(());
        }
        let m1 = self.world_motion()?;
        self.accumulate_pressure(0.5);
        let r1 = self.held_residual(q1, &m, m1);
        let mid: [f64; 3] = std::array::from_fn(|i| 0.5 * (q0[i] + q1[i]));
        self.set_pose(mid);
        let mm = self.world_motion()?;
        let r_mid = self.held_residual(mid, &m, mm);
        self.held_path(q0, &m, (r0, q1, r_mid, r1));
        self.pressure.copy_from_slice(&self.pressure_acc);
        Ok(())
    }

    /// `v - M F(q)`: what the velocity `v` of a solve at pose `q` has beyond the mobility `m`
    /// applied to the steric force there.
    fn held_residual(&mut self, q: [f64; 3], m: &[[f64; 3]; 3], v: ([f64; 2], f64)) -> [f64; 3] {
        let f = self.held_velocity(q, m, [0.0; 3]);
        [v.0[0] - f[0], v.0[1] - f[1], v.1 - f[2]]
    }

    /// The pose `(X_0, frame angle)` as one vector, and setting it.
    fn pose(&self) -> [f64; 3] {
        [self.state.origin[0], self.state.origin[1], self.state.angle]
    }

    fn set_pose(&mut self, q: [f64; 3]) {
        self.state.origin = [q[0], q[1]];
        self.state.angle = q[2];
    }

    pub(super) fn accumulate_pressure(&mut self, weight: f64) {
        self.config.robot.body_nodes(&self.body, &mut self.nodes);
        let l = self.body.link_length;
        for (acc, x) in self.pressure_acc.iter_mut().zip(&self.nodes) {
            *acc += weight * self.solver.pressure_at(*x, l);
        }
    }

    /// A step near the walls (or on a configured midpoint integrator) on `substeps` midpoint
    /// substeps. With the Gauss integrator configured, a held shape (every action zero) in a
    /// quiescent fluid takes [`Swimmer::integrate_held`] instead, on every rung but the ladder's
    /// last (`4 x` [`WALL_SUBSTEPS_FINEST`] midpoint substeps, kept as the finest fallback).
    pub(super) fn integrate_near(
        &mut self,
        substeps: usize,
        guard: Option<([f64; 2], f64)>,
    ) -> Result<()> {
        let held = self.walls.is_some()
            && self.config.flow.is_none()
            && matches!(self.config.integrator, Integrator::Gauss { .. })
            && substeps < 4 * WALL_SUBSTEPS_FINEST
            && self.action.iter().all(|a| *a == 0.0);
        if held {
            self.integrate_held()
        } else {
            self.integrate_midpoint(substeps, guard)
        }
    }

    /// RK2 midpoint over one control step with the held action `self.action` (already admissible).
    /// With `guard = Some((centroid, floor))` (a step near the walls: the centroid at its start and
    /// the wall ladder's floor), the step stops at the first substep that ends with the centroid
    /// more than [`WALL_MAX_SHIFT`] from `centroid` or a body point nearer a wall than `floor`,
    /// leaving that state for the ladder to see and undo (its remaining substeps could not make the
    /// step acceptable to the wall guard's intent: it has already overshot the steric force).
    pub(super) fn integrate_midpoint(
        &mut self,
        substeps: usize,
        guard: Option<([f64; 2], f64)>,
    ) -> Result<()> {
        let r = self.config.robot;
        let h = self.config.dt / substeps as f64;
        self.pressure_acc.fill(0.0);
        if self.walls.is_some() && self.action.iter().all(|a| *a == 0.0) {
            // the hinges hold (a stalled or null step): every substep solves the same shape
            self.solver.refresh_walls_next();
        }
        for _ in 0..substeps {
            let save_o = self.state.origin;
            let save_a = self.state.angle;
            self.mid_a.copy_from_slice(&self.state.theta);
            r.actuate(
                &self.state.theta,
                &self.action,
                &self.stops,
                &mut self.rates,
            );
            let (u1, w1) = self.world_motion()?;
            // midpoint state
            for (t, w) in self.state.theta.iter_mut().zip(&self.rates) {
                *t += 0.5 * h * w;
            }
            self.state.origin = [save_o[0] + 0.5 * h * u1[0], save_o[1] + 0.5 * h * u1[1]];
            self.state.angle = save_a + 0.5 * h * w1;
            r.actuate(
                &self.state.theta,
                &self.action,
                &self.stops,
                &mut self.rates,
            );
            let (u2, w2) = self.world_motion()?;
            self.accumulate_pressure(1.0 / substeps as f64);
            self.state.origin = [save_o[0] + h * u2[0], save_o[1] + h * u2[1]];
            self.state.angle = save_a + h * w2;
            for ((t, t0), w) in self
                .state
                .theta
                .iter_mut()
                .zip(&self.mid_a)
                .zip(&self.rates)
            {
                *t = t0 + h * w;
            }
            if guard.is_some_and(|(before, floor)| self.overshot(before, floor)) {
                break;
            }
        }
        self.pressure.copy_from_slice(&self.pressure_acc);
        Ok(())
    }

    /// The Gauss scheme: solve in the body frame at the sampled shapes, integrate the rigid motion.
    pub(super) fn integrate_samples(&mut self) -> Result<()> {
        let k = self.samples_v.len();
        self.pressure_acc.fill(0.0);
        for s in 0..k {
            self.fill_sample_body(s, [0.0, 0.0], 0.0);
            let m = self.solver.solve(&self.body, &Forcing::default())?;
            self.samples_v[s] = [m.velocity[0], m.velocity[1], m.rotation_rate];
            let wgt = self.rule.node_weights[s];
            self.accumulate_pressure(wgt);
        }
        self.integrate_rigid_motion();
        Ok(())
    }

    /// The Gauss scheme with walls (and a background flow, if any), where the body velocity also
    /// depends on where the body is: a first pass solves at the start pose, the next ones at the poses
    /// the previous pass predicts at the sample times (a Picard iteration whose error shrinks by a
    /// factor ~`dt |dv/dx|` per pass). Each pass is a full solve per sample, so the passes stop as
    /// soon as the position error they leave is estimated below [`PICARD_TOLERANCE`]: after the
    /// second pass, the first two give the velocity's sensitivity to the pose (`|dv| / |dx|`,
    /// the change of the sample velocities over the change of the sample poses), and the error the
    /// second pass leaves is ~`dt^2 |dv|^2 / |dx|`; otherwise a third pass is taken (at most
    /// [`WALL_PASSES`]). Far from the walls two passes suffice (test
    /// `two_picard_passes_far_from_the_walls_match_three`).
    pub(super) fn integrate_samples_in_flow(&mut self) -> Result<()> {
        let k = self.samples_v.len();
        let (o0, a0) = (self.state.origin, self.state.angle);
        let (dt, l) = (self.config.dt, self.body.link_length);
        let flow = self.config.flow;
        let bg = move |x: [f64; 2]| flow.velocity(x);
        let walls = self.walls.clone();
        let forcing = Forcing {
            background: if flow.is_none() { None } else { Some(&bg) },
            walls: walls.as_deref(),
            ..Default::default()
        };
        for pass in 0..WALL_PASSES {
            self.prev_v.copy_from_slice(&self.samples_v);
            self.pressure_acc.fill(0.0);
            // largest change of a sample's pose and velocity from the last pass (angles and
            // rotation rates weighted by the link length)
            let (mut dx, mut dv): (f64, f64) = (0.0, 0.0);
            for s in 0..k {
                let (o, a) = self.predicted_pose(pass, s, o0, a0);
                self.fill_sample_body(s, o, a);
                let m = self.solver.solve(&self.body, &forcing)?;
                // store in the frame of the pose used, so the integration below is the free-space one
                let (sn, cs) = a.dsin_cos();
                let v = [
                    cs * m.velocity[0] + sn * m.velocity[1],
                    -sn * m.velocity[0] + cs * m.velocity[1],
                ];
                self.samples_v[s] = [v[0], v[1], m.rotation_rate];
                self.accumulate_pressure(self.rule.node_weights[s]);
                if pass == 1 {
                    let p = self.samples_v[s];
                    let q = self.prev_v[s];
                    dv = dv.max((p[0] - q[0]).dhypot(p[1] - q[1]) + l * (p[2] - q[2]).abs());
                    dx = dx.max((o[0] - o0[0]).dhypot(o[1] - o0[1]) + l * (a - a0).abs());
                }
            }
            if pass == 1 && (dv == 0.0 || dt * dt * dv * dv <= PICARD_TOLERANCE * dx) {
                break;
            }
        }
        self.integrate_rigid_motion();
        Ok(())
    }

    /// The Gauss scheme in a background flow without walls. The flow only enters the right-hand side
    /// and the body-frame matrix depends on the (prescribed) shape alone, so every sample is assembled
    /// and factorised once in the body frame; the Picard passes of [`Swimmer::integrate_samples_in_flow`]
    /// then cost one back-substitution each, and they are iterated to convergence (at most
    /// [`FLOW_PASSES`], stopping when no sample velocity changes by more than `1e-13`).
    pub(super) fn integrate_samples_in_flow_kept(&mut self) -> Result<()> {
        let r = self.config.robot;
        let k = self.samples_v.len();
        let (o0, a0) = (self.state.origin, self.state.angle);
        let flow = self.config.flow;
        let bg = move |x: [f64; 2]| flow.velocity(x);
        if self.sample_solvers.len() != k {
            self.sample_solvers = vec![self.solver.clone(); k];
        }
        for s in 0..k {
            self.fill_sample_body(s, [0.0, 0.0], 0.0);
            let solver = &mut self.sample_solvers[s];
            solver.assemble(&self.body, &Forcing::default())?;
            solver.factorize_kept()?;
        }
        for pass in 0..FLOW_PASSES {
            self.prev_v.copy_from_slice(&self.samples_v);
            let mut change: f64 = 0.0;
            for s in 0..k {
                let (o, a) = self.predicted_pose(pass, s, o0, a0);
                let m = self.sample_solvers[s].resolve_in_flow(o, a, &bg);
                let v = [m.velocity[0], m.velocity[1], m.rotation_rate];
                for (new, old) in v.iter().zip(&self.prev_v[s]) {
                    change = change.max((new - old).abs());
                }
                self.samples_v[s] = v;
            }
            if pass > 0 && change <= 1e-13 {
                break;
            }
        }
        self.pressure_acc.fill(0.0);
        let l = self.body.link_length;
        for s in 0..k {
            self.fill_sample_body(s, [0.0, 0.0], 0.0);
            r.body_nodes(&self.body, &mut self.nodes);
            let wgt = self.rule.node_weights[s];
            for (acc, x) in self.pressure_acc.iter_mut().zip(&self.nodes) {
                *acc += wgt * self.sample_solvers[s].pressure_at(*x, l);
            }
        }
        self.integrate_rigid_motion();
        Ok(())
    }

    /// Pose of Gauss sample `s` in Picard pass `pass` of a step that starts at `(o0, a0)`: the start
    /// pose in the first pass, then the pose the previous pass's velocities (`prev_v`) predict.
    pub(super) fn predicted_pose(
        &self,
        pass: usize,
        s: usize,
        o0: [f64; 2],
        a0: f64,
    ) -> ([f64; 2], f64) {
        if pass == 0 {
            return (o0, a0);
        }
        let (dx, da) = self
            .rule
            .rigid_increment(s, self.config.dt, a0, &self.prev_v);
        ([o0[0] + dx[0], o0[1] + dx[1]], a0 + da)
    }

    /// Fills `self.body` with the shape of Gauss sample `s` placed at `origin` with frame angle `angle`.
    pub(super) fn fill_sample_body(&mut self, s: usize, origin: [f64; 2], angle: f64) {
        let r = self.config.robot;
        let n = r.hinges;
        r.fill_body(
            origin,
            angle,
            &self.node_theta[s * n..(s + 1) * n],
            &self.node_rates[s * n..(s + 1) * n],
            &mut self.body,
        );
    }

    /// Integrates the rigid motion over the step from the body-frame samples in `samples_v`.
    pub(super) fn integrate_rigid_motion(&mut self) {
        self.pressure.copy_from_slice(&self.pressure_acc);
        let last = self.rule.segments.len() - 1;
        let (dx, da) =
            self.rule
                .rigid_increment(last, self.config.dt, self.state.angle, &self.samples_v);
        self.state.origin[0] += dx[0];
        self.state.origin[1] += dx[1];
        self.state.angle += da;
    }
}
