//! The steric contact steps near the walls (a quiescent fluid, the Gauss integrator configured):
//! the rigid velocity splits into `v = M F(q) + r`, the mobility `M` (3x3, of the body with the
//! walls) times the stiff steric force and torque `F`, plus the rest `r` (what the stroke and the
//! walls' hydrodynamics give). `M` and `r` vary on the wall blobs' scale, `F` on the force's
//! (`1 / a2 = 0.005`), so a few solves give `M` and `r` along the step while the stiff force is
//! integrated on [`CONTACT_RK4_STEPS`] RK4 steps of steric evaluations alone, which cost no solve.
//! - [`Swimmer::integrate_held`]: the held shape (a stalled, null or rejected step), three solves
//!   in place of a stall rung's 40.
//! - [`Swimmer::integrate_split`]: a stroke retried after the first rung overshot, seven solves in
//!   place of the finer rung's 40 (`2 x` [`super::WALL_SUBSTEPS_FINEST`]).

use super::{advance_shape, guard::beyond_shift, Swimmer};
use crate::error::Result;

/// RK4 steps of a contact step's path: steric evaluations only, no solve. At the guard's closest
/// approach (`d = 0.012`) 50 and 400 give the same held step to the printed digits
/// (`debug_contact_held`, lab/contact/README.md). Even, so that the path passes through the
/// middle of the step.
const CONTACT_RK4_STEPS: usize = 50;

/// Largest `h lambda` of an RK4 substep of a contact path (`lambda` the stiffness along its
/// direction; RK4 is stable to 2.78 on the real axis).
const CONTACT_STIFF_STEP: f64 = 1.5;

/// Picard passes of a split step after its prediction (two solves each): with one, the chain at
/// `d = 0.02` ended 5.8e-4 L from RK2 on 320 substeps, with two 1.7e-4 (RK2-20: 3.5e-4; test
/// `split_steps_match_fine_midpoint`); more passes do not move it.
const SPLIT_PASSES: usize = 2;

/// Most substeps an RK4 step of a contact path is split in.
const CONTACT_MAX_SUBSTEPS: usize = 256;

/// `M F + r` for the steric force and torque `ft`.
fn mobility_times(m: &[[f64; 3]; 3], ft: [f64; 3], r: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| (0..3).map(|k| m[i][k] * ft[k]).sum::<f64>() + r[i])
}

/// The quadratic through `(0, a)`, `(1/2, b)`, `(1, c)` at `s`.
fn quadratic(a: f64, b: f64, c: f64, s: f64) -> f64 {
    a + s * (4.0 * b - 3.0 * a - c) + 2.0 * s * s * (a + c - 2.0 * b)
}

impl Swimmer {
    /// The steric force and torque about `X_0` at pose `q` (the shape as the state holds it).
    fn steric_at(&mut self, q: [f64; 3]) -> [f64; 3] {
        self.set_pose(q);
        let (f, t) = self.steric_force();
        [f[0], f[1], t]
    }

    /// Integrates `q' = f(self, tau, q)` from `q0` over the control step (`tau` the fraction of
    /// it) on [`CONTACT_RK4_STEPS`] RK4 steps, each split in `2^k` substeps where the force is too
    /// stiff for it: the first two stages of a substep give the stiffness along its direction,
    /// `|k2 - k1| / |h k1 / 2|`, and a substep of `h` times it beyond [`CONTACT_STIFF_STEP`] is
    /// redone finer (no evaluation is added where it is not). Stops where the wall guard will see
    /// an overshoot (`overshot(self, tau, q)` after a step: a pose moved beyond
    /// [`super::WALL_MAX_SHIFT`], or not a number) and the ladder takes its next rung. Leaves the
    /// end pose in the state; returns the pose halfway (the start pose if it stopped before).
    fn contact_path<F, G>(&mut self, q0: [f64; 3], mut f: F, mut overshot: G) -> [f64; 3]
    where
        F: FnMut(&mut Self, f64, [f64; 3]) -> [f64; 3],
        G: FnMut(&mut Self, f64, [f64; 3]) -> bool,
    {
        let steps = CONTACT_RK4_STEPS;
        let h0 = self.config.dt / steps as f64;
        let add = |q: [f64; 3], k: [f64; 3], c: f64| -> [f64; 3] {
            std::array::from_fn(|i| q[i] + c * k[i])
        };
        let norm = |k: [f64; 3]| k.iter().map(|x| x * x).sum::<f64>().sqrt();
        let (mut q, mut half) = (q0, q0);
        for step in 0..steps {
            let start = q;
            let mut sub = 1usize;
            let mut i = 0;
            while i < sub {
                let h = h0 / sub as f64;
                let tau = (step as f64 + i as f64 / sub as f64) / steps as f64;
                let dtau = 1.0 / (steps * sub) as f64;
                let k1 = f(self, tau, q);
                let k2 = f(self, tau + 0.5 * dtau, add(q, k1, 0.5 * h));
                let lambda = norm(std::array::from_fn(|j| k2[j] - k1[j]))
                    / (0.5 * h * norm(k1)).max(f64::MIN_POSITIVE);
                if h * lambda > CONTACT_STIFF_STEP && sub < CONTACT_MAX_SUBSTEPS {
                    // too stiff for this substep: the whole step again, on twice the substeps
                    (q, sub, i) = (start, 2 * sub, 0);
                    continue;
                }
                let k3 = f(self, tau + 0.5 * dtau, add(q, k2, 0.5 * h));
                let k4 = f(self, tau + dtau, add(q, k3, h));
                q = std::array::from_fn(|j| {
                    q[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
                });
                i += 1;
            }
            if step + 1 == steps / 2 {
                half = q;
            }
            if overshot(self, (step + 1) as f64 / steps as f64, q) {
                break;
            }
        }
        self.set_pose(q);
        half
    }

    /// Integrates the held shape's `q' = M F(q) + r(q)` from `q0`, the residual `r` quadratic in
    /// the pose's progress `s` along `q0 -> q1` (`r0`, `rm`, `r1` at `s = 0, 1/2, 1`; `r0`
    /// throughout when `q1 = q0`); leaves the end pose in the state.
    fn held_path(
        &mut self,
        q0: [f64; 3],
        m: &[[f64; 3]; 3],
        (r0, q1, rm, r1): ([f64; 3], [f64; 3], [f64; 3], [f64; 3]),
    ) {
        let d: [f64; 3] = std::array::from_fn(|i| q1[i] - q0[i]);
        let dd: f64 = d.iter().map(|x| x * x).sum();
        let r = |q: [f64; 3]| -> [f64; 3] {
            let s = if dd > 0.0 {
                (0..3).map(|i| (q[i] - q0[i]) * d[i]).sum::<f64>() / dd
            } else {
                0.0
            };
            std::array::from_fn(|i| quadratic(r0[i], rm[i], r1[i], s))
        };
        self.contact_path(
            q0,
            |sw, _, q| {
                let ft = sw.steric_at(q);
                mobility_times(m, ft, r(q))
            },
            |_, _, q| beyond_shift([q[0], q[1]], [q0[0], q0[1]]),
        );
    }

    /// A step of the held shape (every hinge rate zero: a stalled, null or rejected step) near the
    /// walls in a quiescent fluid. The rigid velocity is then linear in the steric force and
    /// torque, `v = M(q) F(q)`: the stiffness is in `F` alone, while the mobility `M` (3x3, of the
    /// held shape with the walls) is smooth in the pose. So three solves replace the midpoint
    /// rung's `2 x substeps`: one at the start pose with a fresh preconditioner gives `M` from its
    /// factorisation ([`crate::stokes::StokesSolver::factorized_mobility`]) and the exact velocity;
    /// `q' = M F(q) + r` is integrated on [`CONTACT_RK4_STEPS`] RK4 steps of steric evaluations
    /// only (`r` the residual `v - M F` of that solve); two more solves, at the pose so predicted
    /// and halfway to it, give the residual there (the change of the mobility along the way), and
    /// the path is integrated again with the residual quadratic in the pose along the prediction.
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
        let f = mobility_times(m, self.steric_at(q), [0.0; 3]);
        [v.0[0] - f[0], v.0[1] - f[1], v.1 - f[2]]
    }

    /// Puts the shape of the contact path at `tau` (the fraction of the step) in the state:
    /// linear between the shapes of its grid (exact for the chain, whose joint angles are linear
    /// in time; the ring's grid is `dt / 100` apart).
    fn set_contact_shape_at(&mut self, tau: f64) {
        let n = self.config.robot.hinges;
        let grid = 2 * CONTACT_RK4_STEPS;
        let x = (tau * grid as f64).clamp(0.0, grid as f64);
        let j = (x.floor() as usize).min(grid - 1);
        let w = x - j as f64;
        let (a, b) = self.contact_theta[j * n..(j + 2) * n].split_at(n);
        for ((t, a), b) in self.state.theta.iter_mut().zip(a).zip(b) {
            *t = a + w * (b - a);
        }
    }

    /// Puts the shape of the contact path's time index `j`, and its hinge rates, in the state.
    fn set_contact_shape(&mut self, j: usize) {
        let r = self.config.robot;
        let n = r.hinges;
        self.state
            .theta
            .copy_from_slice(&self.contact_theta[j * n..(j + 1) * n]);
        r.actuate(
            &self.state.theta,
            &self.action,
            &self.stops,
            &mut self.rates,
        );
    }

    /// One solve of the split step at time index `j` and pose `q`: its mobility (of the solver's
    /// factorisation, the preconditioner's after a Krylov wall solve) and the residual `v - M F`;
    /// the node pressures go to `self.pressure_acc` (cleared first).
    fn split_solve(
        &mut self,
        j: usize,
        q: [f64; 3],
        steric: bool,
    ) -> Result<([[f64; 3]; 3], [f64; 3])> {
        self.set_contact_shape(j);
        self.set_pose(q);
        self.solver.refresh_walls_next();
        let (u, w) = self.world_motion_with(steric)?;
        let m = self.solver.factorized_mobility();
        if !steric {
            return Ok((m, [u[0], u[1], w]));
        }
        self.pressure_acc.fill(0.0);
        self.accumulate_pressure(1.0);
        let f = mobility_times(&m, self.steric_at(q), [0.0; 3]);
        Ok((m, [u[0] - f[0], u[1] - f[1], w - f[2]]))
    }

    /// Whether the body at `tau` (the fraction of the step) and pose `q` has its centroid beyond
    /// [`super::WALL_MAX_SHIFT`] from `centroid` (where the step started), as the wall guard
    /// judges a step (a stroke moves `X_0` by more than its centroid).
    fn split_overshot(&mut self, tau: f64, q: [f64; 3], centroid: [f64; 2]) -> bool {
        self.set_contact_shape_at(tau);
        self.set_pose(q);
        beyond_shift(self.centroid_and_heading().0, centroid)
    }

    /// The split step's path with `M` and `r` quadratic in time through their values at the
    /// start, the middle and the end of the step; returns the poses halfway and at the end
    /// (also left in the state).
    fn split_path(
        &mut self,
        (q0, centroid): ([f64; 3], [f64; 2]),
        m: &[[[f64; 3]; 3]; 3],
        r: &[[f64; 3]; 3],
    ) -> ([f64; 3], [f64; 3]) {
        let half = self.contact_path(
            q0,
            |sw, s, q| {
                let mj: [[f64; 3]; 3] = std::array::from_fn(|a| {
                    std::array::from_fn(|b| quadratic(m[0][a][b], m[1][a][b], m[2][a][b], s))
                });
                let rj: [f64; 3] = std::array::from_fn(|a| quadratic(r[0][a], r[1][a], r[2][a], s));
                sw.set_contact_shape_at(s);
                let ft = sw.steric_at(q);
                mobility_times(&mj, ft, rj)
            },
            |sw, s, q| sw.split_overshot(s, q, centroid),
        );
        (half, self.pose())
    }

    /// A stroke near the walls (the hinges move) in a quiescent fluid, retried after the first
    /// rung's midpoint substeps overshot: [`Swimmer::integrate_held`] for a moving shape. The
    /// shape path is known before any solve, so it is sampled on the RK4 grid first. A solve at
    /// the start gives `M` and `r = v - M F`; two solves of the shapes halfway and at the end, at
    /// the start pose and without the steric force, give `r` (the velocity is linear in the force,
    /// so a shape the stroke presses into a wall there does not enter it) and `M` along the
    /// stroke; the path integrated with both quadratic in time predicts the poses halfway and at
    /// the end. Two solves there give `M` and `r = v - M F` at those times and poses, and the path
    /// is integrated again, [`SPLIT_PASSES`] times: seven solves, where the finer rung took `2 x`
    /// [`super::WALL_SUBSTEPS_FINEST`].
    /// Every solve forms its wall correction afresh, so each `M` is the body's with the walls
    /// (to the rounding of a single-precision correction); the residual takes up what it misses
    /// at the samples. The stiff force is integrated on steric evaluations alone, each RK4 step
    /// split where it is too stiff ([`Swimmer::contact_path`]), so a stroke that still overshoots
    /// does not fit, and the ladder goes on to its next rung (test
    /// `split_steps_match_fine_midpoint`). The pressures are Simpson's rule over the start's
    /// solve and the last two.
    pub(super) fn integrate_split(&mut self) -> Result<()> {
        let r = self.config.robot;
        let n = r.hinges;
        let q0 = self.pose();
        let grid = 2 * CONTACT_RK4_STEPS;
        let h = self.config.dt / grid as f64;
        self.contact_theta.resize((grid + 1) * n, 0.0);
        self.mid_a.copy_from_slice(&self.state.theta);
        for j in 0..=grid {
            if j > 0 {
                advance_shape(
                    &r,
                    &mut self.mid_a,
                    &self.action,
                    &self.stops,
                    h,
                    &mut self.rk,
                );
            }
            self.contact_theta[j * n..(j + 1) * n].copy_from_slice(&self.mid_a);
        }
        let np = self.pressure.len();
        self.contact_pressure.resize(3 * np, 0.0);
        self.set_contact_shape(0);
        let c0 = self.centroid_and_heading().0;
        let (m0, r0) = self.split_solve(0, q0, true)?;
        self.contact_pressure[..np].copy_from_slice(&self.pressure_acc);
        let (mut m, mut res) = ([m0; 3], [r0; 3]);
        // the prediction: `r` along the stroke at the start pose, from solves without the steric
        // force (`r` itself: the velocity is linear in the force), so that a shape the stroke
        // presses into a wall there does not enter it
        for (k, j) in [(1, CONTACT_RK4_STEPS), (2, grid)] {
            (m[k], res[k]) = self.split_solve(j, q0, false)?;
        }
        let (mut qh, mut q1) = self.split_path((q0, c0), &m, &res);
        // where the prediction overshot (`r` changes with the pose too), the samples are where
        // it stopped
        for _ in 0..SPLIT_PASSES {
            for (k, (j, q)) in [(1, (CONTACT_RK4_STEPS, qh)), (2, (grid, q1))] {
                (m[k], res[k]) = self.split_solve(j, q, true)?;
                self.contact_pressure[k * np..(k + 1) * np].copy_from_slice(&self.pressure_acc);
            }
            (qh, q1) = self.split_path((q0, c0), &m, &res);
        }
        self.set_contact_shape(grid);
        self.set_pose(q1);
        let p = &self.contact_pressure;
        for (i, out) in self.pressure.iter_mut().enumerate() {
            *out = (p[i] + 4.0 * p[np + i] + p[2 * np + i]) / 6.0;
        }
        Ok(())
    }

    /// The pose `(X_0, frame angle)` as one vector, and setting it.
    pub(super) fn pose(&self) -> [f64; 3] {
        [self.state.origin[0], self.state.origin[1], self.state.angle]
    }

    pub(super) fn set_pose(&mut self, q: [f64; 3]) {
        self.state.origin = [q[0], q[1]];
        self.state.angle = q[2];
    }
}
