//! The integrators of a control step ([`super::Integrator`]): RK2 midpoint substeps, and the Gauss
//! scheme in free space, in a background flow and near walls (the module docs of
//! [`crate::dynamics`] say when each is used).

use crate::math::Elementary;

use super::{
    Integrator, Swimmer, FLOW_PASSES, PICARD_TOLERANCE, WALL_PASSES, WALL_SUBSTEPS,
    WALL_SUBSTEPS_FINEST,
};
use crate::error::Result;
use crate::stokes::Forcing;

impl Swimmer {
    /// Solve at the current world state with `self.rates` as the hinge rates; world velocity of `X_0`.
    pub(super) fn world_motion(&mut self) -> Result<([f64; 2], f64)> {
        self.world_motion_with(true)
    }

    /// [`Swimmer::world_motion`], with the steric force (`steric`) or without it.
    pub(super) fn world_motion_with(&mut self, steric: bool) -> Result<([f64; 2], f64)> {
        let (force, torque) = if steric {
            self.steric_force()
        } else {
            self.fill_world_body();
            ([0.0; 2], 0.0)
        };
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
    pub(super) fn steric_force(&mut self) -> ([f64; 2], f64) {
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

    pub(super) fn accumulate_pressure(&mut self, weight: f64) {
        self.config.robot.body_nodes(&self.body, &mut self.nodes);
        let l = self.body.link_length;
        for (acc, x) in self.pressure_acc.iter_mut().zip(&self.nodes) {
            *acc += weight * self.solver.pressure_at(*x, l);
        }
    }

    /// A step near the walls (or on a configured midpoint integrator) on `substeps` midpoint
    /// substeps. With the Gauss integrator configured, in a quiescent fluid, a contact step on
    /// every rung but the ladder's last (`4 x` [`WALL_SUBSTEPS_FINEST`] midpoint substeps, kept as
    /// the finest fallback) takes [`Swimmer::integrate_held`] where the shape is held (every action
    /// zero), and a stroke retried on a finer rung than the first takes [`Swimmer::integrate_split`]
    /// instead of the rung's substeps.
    pub(super) fn integrate_near(
        &mut self,
        substeps: usize,
        guard: Option<([f64; 2], f64)>,
    ) -> Result<()> {
        let contact = self.walls.is_some()
            && self.config.flow.is_none()
            && matches!(self.config.integrator, Integrator::Gauss { .. })
            && substeps < 4 * WALL_SUBSTEPS_FINEST;
        if contact && self.action.iter().all(|a| *a == 0.0) {
            self.integrate_held()
        } else if contact && substeps > WALL_SUBSTEPS {
            self.integrate_split()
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
