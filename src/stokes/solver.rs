//! The force- and torque-free (or externally forced) solve for the rigid motion of a deforming body.
//!
//! Unknowns: the traction `f_p` at every force point (2 per point in the plane) and the rigid velocity
//! `(U, W)` of the body's reference point. Equations: at every force point
//! `sum_q S(x_p, X_q) f_{p(q)} w / (8 pi mu) - U - W e_z x (x_p - o) = u_def(x_p) - u_bg(x_p)`, and
//! the balances `sum_q f_{p(q)} w = F_ext`, `sum_q (X_q - o) x f_{p(q)} w = T_ext` (`f` is the force on the
//! fluid, so the fluid pushes the body with `-sum f w`). The quadrature points of one force point are
//! symmetric about it on a straight link, so the torque row reduces exactly to `(l/n_f)(x_p - o) x f_p`.
//! In the `nodes` layout ([`super::layout`]) a force point at a hinge has quadrature points on two
//! links, so the balance rows sum over the quadrature points themselves.
//!
//! The saddle system (order `2 N_f + 3`, 83 for the default robots) is dense and non-symmetric; it is
//! assembled and LU-factorised in buffers owned by the solver, so a solve allocates nothing.

use crate::math::Elementary;

use super::body::LinkBody;
use super::discretization::{Discretization, PointLayout};
use super::kernel::{
    grouped_pressure, stokeslet, stokeslet_group_sums, stokeslet_near_far_group_sums,
    stokeslet_row, stokeslet_weighted_group_sums, weighted_group_pressure, INV_8PI,
};
use super::layout::NodePlan;
use super::walls::{matvec, matvec_t, WallMethod, WallScratch, Walls};
use crate::error::{Error, Result};
use crate::linalg::DenseLu;
use crate::simd::LANES;

/// How the current assembly eliminates the walls.
#[derive(Debug, Clone, Copy, PartialEq)]
enum WallPlan {
    /// Schur complement (the reference method).
    Schur,
    /// Krylov method, this solve forms the Schur complement and keeps its wall correction.
    Refresh,
    /// Krylov method: GMRES to this tolerance, preconditioned by the LU of the free-space matrix
    /// minus the kept wall correction.
    Gmres(f64),
}

/// Rigid motion of the reference point returned by a solve.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RigidMotion {
    /// Velocity of the reference point `origin`.
    pub velocity: [f64; 2],
    /// Rotation rate of the body (counter-clockwise positive).
    pub rotation_rate: f64,
}

/// What acts on the body besides its own deformation.
#[derive(Clone, Copy, Default)]
pub struct Forcing<'a> {
    /// Background flow `u_bg(x)` (undisturbed by the body), if any.
    pub background: Option<&'a dyn Fn([f64; 2]) -> [f64; 2]>,
    /// External force on the body (e.g. steric repulsion from a wall).
    pub force: [f64; 2],
    /// External torque on the body about its reference point.
    pub torque: f64,
    /// Fixed no-slip walls solved together with the body (Schur complement, `super::walls`).
    pub walls: Option<&'a Walls>,
}

/// Work counters of a solver.
#[derive(Debug, Clone, Copy, Default)]
pub struct SolveCounters {
    /// Number of solves performed.
    pub solves: u64,
    /// Solves with walls.
    pub wall_solves: u64,
    /// GMRES iterations over all Krylov wall solves.
    pub wall_iterations: u64,
    /// Krylov-method solves that formed the Schur complement to refresh the preconditioner.
    pub wall_refreshes: u64,
    /// GMRES solves that missed their tolerance and were redone with the Schur complement.
    pub wall_fallbacks: u64,
}

/// A regularized-Stokeslet solver with reusable buffers for one body size and discretisation.
#[derive(Debug, Clone)]
pub struct StokesSolver {
    disc: Discretization,
    links: usize,
    /// The points of the `nodes` layout (`None` for `centres`), for an open or a closed body.
    plan: Option<NodePlan>,
    /// Force point positions (x, y), link-major.
    fp: Vec<[f64; 2]>,
    /// Quadrature point coordinates, structure-of-arrays for vectorisation.
    qx: Vec<f64>,
    qy: Vec<f64>,
    /// Kernel-row scratch (s11, s12, s22; up to one entry per quadrature point) for the body-wall
    /// coupling blocks.
    s11: Vec<f64>,
    s12: Vec<f64>,
    s22: Vec<f64>,
    lu: DenseLu,
    /// Right-hand side, then solution.
    x: Vec<f64>,
    /// Solved tractions (force on the fluid per unit length) at force points.
    traction: Vec<[f64; 2]>,
    solved: bool,
    counters: SolveCounters,
    /// Schur-complement buffers, allocated by the first solve with walls.
    wall_scratch: Option<Box<WallScratch>>,
    /// How the last assembly eliminates the walls (then `wall_scratch.forces` holds the wall forces
    /// after the solve); `None` without walls.
    walls_used: Option<WallPlan>,
    /// Right-hand side kept by [`StokesSolver::factorize_kept`] for [`StokesSolver::resolve_in_flow`].
    rhs0: Vec<f64>,
    /// Scratch of [`StokesSolver::factorized_mobility`].
    unit: Vec<f64>,
}

impl StokesSolver {
    /// A solver for bodies of `links` links with discretisation `disc` (validated here).
    pub fn new(links: usize, disc: Discretization) -> Result<Self> {
        if links == 0 {
            return Err(Error::invalid("a body needs at least one link"));
        }
        disc.validate(links)?;
        let (nf, nq) = (disc.force_points_per_link, disc.quadrature_points_per_link);
        // the nodes layout is planned for an open body until a closed one is assembled
        let plan = (disc.layout == PointLayout::Nodes).then(|| NodePlan::new(links, nf, nq, false));
        let nfp = disc.force_point_count(links, false);
        let nqp = plan.as_ref().map_or(links * nq, |p| p.quadrature.len());
        let n = 2 * nfp + 3;
        Ok(StokesSolver {
            disc,
            links,
            plan,
            fp: vec![[0.0; 2]; nfp],
            qx: vec![0.0; nqp],
            qy: vec![0.0; nqp],
            s11: vec![0.0; nqp],
            s12: vec![0.0; nqp],
            s22: vec![0.0; nqp],
            lu: DenseLu::new(n),
            x: vec![0.0; n],
            traction: vec![[0.0; 2]; nfp],
            solved: false,
            counters: SolveCounters::default(),
            wall_scratch: None,
            walls_used: None,
            rhs0: Vec::new(),
            unit: vec![0.0; n],
        })
    }

    /// The discretisation in use.
    pub fn discretization(&self) -> &Discretization {
        &self.disc
    }

    /// Number of links the solver is sized for.
    pub fn links(&self) -> usize {
        self.links
    }

    /// Solves for the rigid motion of `body` under `forcing`.
    pub fn solve(&mut self, body: &LinkBody, forcing: &Forcing) -> Result<RigidMotion> {
        self.assemble(body, forcing)?;
        self.factorize_and_solve()
    }

    /// Assembles the saddle system for `body` (first half of [`StokesSolver::solve`], public so that
    /// `chemoswim bench` can time the assembly and the factorisation separately).
    pub fn assemble(&mut self, body: &LinkBody, forcing: &Forcing) -> Result<()> {
        if body.links.len() != self.links {
            return Err(Error::invalid(format!(
                "solver sized for {} links got a body of {}",
                self.links,
                body.links.len()
            )));
        }
        self.solved = false;
        if self.plan.as_ref().is_some_and(|p| p.closed != body.closed) {
            self.replan(body.closed);
        }
        let nf = self.disc.force_points_per_link;
        let nq = self.disc.quadrature_points_per_link;
        let ratio = self.disc.ratio();
        let l = body.link_length;
        let w = l / nq as f64;
        let eps2 = self.disc.epsilon * self.disc.epsilon;
        let nfp = self.fp.len();
        let n = 2 * nfp + 3;
        let o = body.origin;

        // Points and right-hand side.
        match &self.plan {
            None => {
                for (j, link) in body.links.iter().enumerate() {
                    for c in 0..nf {
                        let s = (c as f64 + 0.5) * l / nf as f64;
                        let p = j * nf + c;
                        place_force_point(link, s, forcing, &mut self.fp[p], &mut self.x[2 * p..]);
                    }
                    for m in 0..nq {
                        let s = (m as f64 + 0.5) * l / nq as f64;
                        let q = link.point(s);
                        self.qx[j * nq + m] = q[0];
                        self.qy[j * nq + m] = q[1];
                    }
                }
            }
            Some(plan) => {
                for (p, site) in plan.force.iter().enumerate() {
                    let (link, s) = (&body.links[site.link], site.arclength(l, nf));
                    place_force_point(link, s, forcing, &mut self.fp[p], &mut self.x[2 * p..]);
                }
                for (e, site) in plan.quadrature.iter().enumerate() {
                    let q = body.links[site.link].point(site.arclength(l, nq));
                    self.qx[e] = q[0];
                    self.qy[e] = q[1];
                }
            }
        }
        self.x[2 * nfp] = forcing.force[0];
        self.x[2 * nfp + 1] = forcing.force[1];
        self.x[2 * nfp + 2] = forcing.torque;

        // Matrix: the Stokeslet block, LANES force points (rows) at a time (lanes past the last force
        // point repeat it and are not stored), then minus the rigid velocity of every force point.
        let scale = w * INV_8PI;
        let a = self.lu.matrix_mut();
        for p0 in (0..nfp).step_by(LANES) {
            let lane: [usize; LANES] = std::array::from_fn(|l| (p0 + l).min(nfp - 1));
            let (xs, ys) = (lane.map(|p| self.fp[p][0]), lane.map(|p| self.fp[p][1]));
            let rows = LANES.min(nfp - p0);
            let sink =
                |col: usize, t: [[f64; LANES]; 3]| store_block(a, n, p0, rows, col, t, scale);
            let (qx, qy) = (&self.qx, &self.qy);
            match &self.plan {
                None => stokeslet_group_sums(xs, ys, qx, qy, ratio, eps2, sink),
                Some(p) => {
                    stokeslet_weighted_group_sums(xs, ys, qx, qy, &p.factor, &p.offsets, eps2, sink)
                }
            }
        }
        for (p, &[xp, yp]) in self.fp.iter().enumerate() {
            let (row_x, rest) = a[2 * p * n..].split_at_mut(n);
            let row_y = &mut rest[..n];
            // - rigid velocity of the force point
            row_x[2 * nfp] = -1.0;
            row_x[2 * nfp + 1] = 0.0;
            row_x[2 * nfp + 2] = yp - o[1];
            row_y[2 * nfp] = 0.0;
            row_y[2 * nfp + 1] = -1.0;
            row_y[2 * nfp + 2] = -(xp - o[0]);
        }
        // Force and torque balance rows: in `centres` the quadrature points of a force point are
        // symmetric about it; in `nodes` they are summed (a hinge's lie on two links).
        let (fx_row, rest) = a[2 * nfp * n..].split_at_mut(n);
        let (fy_row, tq_row) = rest.split_at_mut(n);
        fx_row.fill(0.0);
        fy_row.fill(0.0);
        tq_row.fill(0.0);
        let wf = l / nf as f64;
        for (p, &[xp, yp]) in self.fp.iter().enumerate() {
            let (c, ax, ay) = match &self.plan {
                None => (wf, (xp - o[0]) * wf, (yp - o[1]) * wf),
                Some(plan) => plan.group(p).fold((0.0, 0.0, 0.0), |(c, ax, ay), e| {
                    let f = plan.factor[e] * w;
                    (
                        c + f,
                        ax + f * (self.qx[e] - o[0]),
                        ay + f * (self.qy[e] - o[1]),
                    )
                }),
            };
            fx_row[2 * p] = c;
            fy_row[2 * p + 1] = c;
            tq_row[2 * p] = -ay;
            tq_row[2 * p + 1] = ax;
        }
        self.walls_used = None;
        if let Some(walls) = forcing.walls {
            self.apply_walls(walls, scale);
        }
        Ok(())
    }

    /// Re-plans the `nodes` layout for an open or closed body and resizes the buffers (allocates; only
    /// when a solver meets a body of the other kind).
    fn replan(&mut self, closed: bool) {
        let (nf, nq) = (
            self.disc.force_points_per_link,
            self.disc.quadrature_points_per_link,
        );
        let plan = NodePlan::new(self.links, nf, nq, closed);
        let (nfp, nqp) = (plan.force_points(), plan.quadrature.len());
        let n = 2 * nfp + 3;
        self.plan = Some(plan);
        self.fp = vec![[0.0; 2]; nfp];
        for v in [
            &mut self.qx,
            &mut self.qy,
            &mut self.s11,
            &mut self.s12,
            &mut self.s22,
        ] {
            *v = vec![0.0; nqp];
        }
        self.lu = DenseLu::new(n);
        self.x = vec![0.0; n];
        self.traction = vec![[0.0; 2]; nfp];
        self.wall_scratch = None;
        self.rhs0.clear();
        self.unit = vec![0.0; n];
    }

    /// Builds the body-wall coupling `A_bw`, `A_wb` (`scale = w / (8 pi)`); with
    /// [`WallMethod::Schur`] also eliminates the wall forces: body block `-= A_bw A_ww^{-1} A_wb`.
    fn apply_walls(&mut self, walls: &Walls, scale: f64) {
        let nfp = self.fp.len();
        let nw = walls.points().len();
        let n = 2 * nfp + 3;
        let ratio = self.disc.ratio();
        let eps2 = self.disc.epsilon * self.disc.epsilon;
        if !self.wall_scratch.as_ref().is_some_and(|s| s.fits(nw, nfp)) {
            self.wall_scratch = Some(Box::new(WallScratch::new(nw, nfp)));
        }
        let sc = self.wall_scratch.as_mut().expect("allocated above");
        let m = 2 * nfp;
        for (p, x) in self.fp.iter().enumerate() {
            sc.fpx[p] = x[0];
            sc.fpy[p] = x[1];
        }
        // A_bw (column-major, one column pair per wall point): velocity at the body's force points
        // per unit wall force (the kernel is even in the separation)
        let (wp, we2) = (walls.points(), walls.eps2());
        let abw = sc.abw.as_mut_slice();
        for (j, (y, e2)) in wp.iter().zip(we2).enumerate() {
            let (s11, s12, s22) = (
                &mut self.s11[..nfp],
                &mut self.s12[..nfp],
                &mut self.s22[..nfp],
            );
            stokeslet_row(y[0], y[1], &sc.fpx, &sc.fpy, *e2, [s11, s12, s22]);
            let (c0, c1) = abw[2 * j * m..(2 * j + 2) * m].split_at_mut(m);
            for p in 0..nfp {
                c0[2 * p] = self.s11[p] * INV_8PI;
                c0[2 * p + 1] = self.s12[p] * INV_8PI;
                c1[2 * p] = self.s12[p] * INV_8PI;
                c1[2 * p + 1] = self.s22[p] * INV_8PI;
            }
        }
        // A_wb^T (column-major, one column pair per wall point): velocity at the wall points per
        // unit body traction (NEAREST quadrature), LANES wall points at a time (lanes past the
        // last wall point repeat it and are not stored)
        let far = match walls.method {
            WallMethod::Krylov32 { far_groups, .. } if self.plan.is_none() && ratio >= 4 => {
                far_groups.filter(|r| r.is_finite() && *r > 0.0)
            }
            _ => None,
        };
        let (a, w0, w1) = far_group_rule(ratio);
        let (far_w, far2) = ([w1, w0, w1], far.unwrap_or(0.0).powi(2));
        if far.is_some() {
            // the 3-point rule of every group: its centre and +-a spacings along the link
            sc.far_x.resize(3 * nfp, 0.0);
            sc.far_y.resize(3 * nfp, 0.0);
            for c in 0..nfp {
                let (f, l) = (c * ratio, c * ratio + ratio - 1);
                let d = [self.qx[l] - self.qx[f], self.qy[l] - self.qy[f]];
                let step = a / (ratio - 1) as f64;
                let mid = [
                    0.5 * (self.qx[l] + self.qx[f]),
                    0.5 * (self.qy[l] + self.qy[f]),
                ];
                for (k, sg) in [-1.0, 0.0, 1.0].into_iter().enumerate() {
                    sc.far_x[3 * c + k] = mid[0] + sg * step * d[0];
                    sc.far_y[3 * c + k] = mid[1] + sg * step * d[1];
                }
            }
        }
        let sc = &mut **sc;
        let awb_t = sc.awb_t.as_mut_slice();
        for i0 in (0..nw).step_by(LANES) {
            let lane: [usize; LANES] = std::array::from_fn(|l| (i0 + l).min(nw - 1));
            let (xs, ys) = (lane.map(|i| wp[i][0]), lane.map(|i| wp[i][1]));
            let rows = LANES.min(nw - i0);
            let sink = |col: usize, [t11, t12, t22]: [[f64; LANES]; 3]| {
                for l in 0..rows {
                    let c0 = 2 * (i0 + l) * m;
                    let c1 = c0 + m;
                    awb_t[c0 + 2 * col] = t11[l] * scale;
                    awb_t[c0 + 2 * col + 1] = t12[l] * scale;
                    awb_t[c1 + 2 * col] = t12[l] * scale;
                    awb_t[c1 + 2 * col + 1] = t22[l] * scale;
                }
            };
            let (qx, qy) = (&self.qx, &self.qy);
            match &self.plan {
                None if far.is_some() => {
                    let (fx, fy) = (&sc.far_x[..], &sc.far_y[..]);
                    // a group is near if one of the lanes is within `far` of its centre
                    let near = |c: usize| {
                        let (cx, cy) = (fx[3 * c + 1], fy[3 * c + 1]);
                        lane.iter().any(|&i| {
                            let (dx, dy) = (wp[i][0] - cx, wp[i][1] - cy);
                            dx * dx + dy * dy < far2
                        })
                    };
                    let rule = (fx, fy, &far_w[..]);
                    stokeslet_near_far_group_sums(xs, ys, (qx, qy, ratio), rule, near, eps2, sink)
                }
                None => stokeslet_group_sums(xs, ys, qx, qy, ratio, eps2, sink),
                Some(p) => {
                    stokeslet_weighted_group_sums(xs, ys, qx, qy, &p.factor, &p.offsets, eps2, sink)
                }
            }
        }
        let (krylov, single) = match walls.method {
            WallMethod::Schur => (None, false),
            WallMethod::Krylov {
                tolerance,
                refresh_after,
            } => (Some((tolerance, refresh_after)), false),
            WallMethod::Krylov32 {
                tolerance,
                refresh_after,
                ..
            } => (Some((tolerance, refresh_after)), true),
        };
        let plan = match krylov {
            None => WallPlan::Schur,
            Some((tolerance, refresh_after)) => {
                if !sc
                    .inverse
                    .as_ref()
                    .is_some_and(|a| std::ptr::eq(&**a, walls.inverse()))
                {
                    sc.inverse = Some(walls.shared_inverse());
                    sc.has_reference = false;
                }
                let keep = sc.has_reference && sc.last_iterations <= refresh_after;
                if single && !keep {
                    // a fresh preconditioner in single precision; the solve is GMRES all the same
                    form_correction32(sc, walls.inverse32());
                    sc.has_reference = true;
                    sc.last_iterations = 0;
                    self.counters.wall_refreshes += 1;
                }
                if keep || single {
                    WallPlan::Gmres(tolerance)
                } else {
                    WallPlan::Refresh
                }
            }
        };
        if let WallPlan::Gmres(_) = plan {
            sc.free.clear();
            sc.free.extend_from_slice(self.lu.matrix_mut());
        } else {
            form_correction(sc, walls.inverse());
        }
        subtract_correction(&sc.corr, self.lu.matrix_mut(), n);
        self.walls_used = Some(plan);
    }

    /// GMRES wall solve. `x` holds the right-hand side `b`, `wall_scratch.free` the assembled
    /// free-space system `K` and the solver's LU `P = K - E_0`, the free-space matrix minus the
    /// wall correction kept from the last formed Schur complement. With
    /// `E = [A_bw A_ww^{-1} A_wb, 0; 0, 0]` of this body, solves `M P^{-1} y = b` for `M = K - E`,
    /// then `x = P^{-1} y`; the wall forces `-A_ww^{-1} A_wb x_f` are the same combination of the
    /// per-iteration products. Returns `false` if `tol` was missed.
    fn gmres_solve(&mut self, tol: f64) -> bool {
        let n = self.x.len();
        let m = 2 * self.fp.len();
        let sc = self
            .wall_scratch
            .as_mut()
            .expect("walls_used implies scratch");
        let inv = sc
            .inverse
            .clone()
            .expect("Krylov assembly stores the inverse");
        let WallScratch {
            awb_t,
            abw,
            wall_a,
            wall_b,
            body,
            rhs,
            gmres,
            history,
            free,
            ..
        } = &mut **sc;
        let nw2 = wall_b.len();
        rhs.copy_from_slice(&self.x);
        let (k_mat, lu) = (&free[..], &self.lu);
        let mut it = 0;
        let rep = gmres.solve(rhs, &mut self.x, tol, |y, out| {
            body.copy_from_slice(y);
            lu.solve_in_place(body);
            matvec_t(awb_t, &body[..m], wall_a);
            let h = &mut history[it * nw2..(it + 1) * nw2];
            matvec(&inv, wall_a, h);
            it += 1;
            matvec(abw, h, &mut out[..m]);
            for (i, o) in out.iter_mut().enumerate() {
                let row = &k_mat[i * n..(i + 1) * n];
                let kz: f64 = row.iter().zip(body.iter()).map(|(a, b)| a * b).sum();
                *o = if i < m { kz - *o } else { kz };
            }
        });
        self.lu.solve_in_place(&mut self.x);
        // A_ww^{-1} A_wb x_f = sum_j c_j A_ww^{-1} A_wb (P^{-1} v_j)_f
        wall_b.fill(0.0);
        for (c, h) in gmres
            .coefficients(rep.iterations)
            .iter()
            .zip(history.chunks_exact(nw2))
        {
            for (w, v) in wall_b.iter_mut().zip(h) {
                *w += c * v;
            }
        }
        sc.last_iterations = rep.iterations;
        self.counters.wall_iterations += rep.iterations as u64;
        rep.residual <= tol
    }

    /// Factorises the assembled system and solves it (second half of [`StokesSolver::solve`]).
    pub fn factorize_and_solve(&mut self) -> Result<RigidMotion> {
        let nfp = self.fp.len();
        let m = 2 * nfp;
        let mut plan = self.walls_used;
        self.lu.factorize()?;
        if let Some(WallPlan::Gmres(tol)) = plan {
            if !self.gmres_solve(tol) {
                // form the Schur complement from the free-space matrix instead
                self.counters.wall_fallbacks += 1;
                let sc = self
                    .wall_scratch
                    .as_mut()
                    .expect("walls_used implies scratch");
                self.x.copy_from_slice(&sc.rhs);
                let inv = sc
                    .inverse
                    .clone()
                    .expect("Krylov assembly stores the inverse");
                form_correction(sc, &inv);
                let a = self.lu.matrix_mut();
                a.copy_from_slice(&sc.free);
                subtract_correction(&sc.corr, a, m + 3);
                self.lu.factorize()?;
                plan = Some(WallPlan::Refresh);
            }
        }
        if !matches!(plan, Some(WallPlan::Gmres(_))) {
            self.lu.solve_in_place(&mut self.x);
        }
        for p in 0..nfp {
            self.traction[p] = [self.x[2 * p], self.x[2 * p + 1]];
        }
        if let Some(plan) = plan {
            self.counters.wall_solves += 1;
            let sc = self
                .wall_scratch
                .as_mut()
                .expect("walls_used implies scratch");
            if plan == WallPlan::Refresh {
                self.counters.wall_refreshes += 1;
                sc.has_reference = true;
                sc.last_iterations = 0;
            }
            if !matches!(plan, WallPlan::Gmres(_)) {
                // A_ww^{-1} A_wb x_f with the GEMM's A_ww^{-1} A_wb
                matvec(&sc.t, &self.x[..m], &mut sc.wall_b);
            }
            // f_w = -A_ww^{-1} A_wb f_b
            for (f, w) in sc.forces.iter_mut().zip(sc.wall_b.chunks_exact(2)) {
                *f = [-w[0], -w[1]];
            }
        }
        self.solved = true;
        self.counters.solves += 1;
        Ok(RigidMotion {
            velocity: [self.x[2 * nfp], self.x[2 * nfp + 1]],
            rotation_rate: self.x[2 * nfp + 2],
        })
    }

    /// Factorises the assembled system and keeps its right-hand side, without solving: the first half
    /// of a solve that [`StokesSolver::resolve_in_flow`] then repeats for several background flows.
    /// Assemble with the body in its own frame and no background flow.
    pub fn factorize_kept(&mut self) -> Result<()> {
        if self.walls_used.is_some() {
            return Err(Error::invalid(
                "a kept factorisation cannot be reused with walls (they fix the frame)",
            ));
        }
        self.rhs0.clone_from(&self.x);
        self.lu.factorize()?;
        self.solved = false;
        self.counters.solves += 1;
        Ok(())
    }

    /// Solves the system factorised by [`StokesSolver::factorize_kept`] for the same body placed at
    /// `origin` with frame angle `angle` in the background flow `background` (a back-substitution:
    /// the Stokeslet matrix of a rigidly moved body is the rotated matrix of the body in its own frame,
    /// so only the right-hand side changes). Returns the rigid motion in the body's own frame; the
    /// tractions and [`StokesSolver::pressure_at`] are in that frame too.
    pub fn resolve_in_flow(
        &mut self,
        origin: [f64; 2],
        angle: f64,
        background: &dyn Fn([f64; 2]) -> [f64; 2],
    ) -> RigidMotion {
        let nfp = self.fp.len();
        let (sn, cs) = angle.dsin_cos();
        for (p, x) in self.fp.iter().enumerate() {
            let world = [
                origin[0] + cs * x[0] - sn * x[1],
                origin[1] + sn * x[0] + cs * x[1],
            ];
            let b = background(world);
            self.x[2 * p] = self.rhs0[2 * p] - (cs * b[0] + sn * b[1]);
            self.x[2 * p + 1] = self.rhs0[2 * p + 1] - (-sn * b[0] + cs * b[1]);
        }
        self.x[2 * nfp..].copy_from_slice(&self.rhs0[2 * nfp..]);
        self.lu.solve_in_place(&mut self.x);
        for p in 0..nfp {
            self.traction[p] = [self.x[2 * p], self.x[2 * p + 1]];
        }
        self.solved = true;
        RigidMotion {
            velocity: [self.x[2 * nfp], self.x[2 * nfp + 1]],
            rotation_rate: self.x[2 * nfp + 2],
        }
    }

    /// The rigid mobility of the last solve's body as its factorisation gives it: column `k` is the
    /// rigid motion (velocity of the reference point, rotation rate) under a unit external force
    /// along x (`k = 0`), y (`k = 1`) or a unit torque about the reference point (`k = 2`) with
    /// the shape held, by back-substitution (three triangular solves, no assembly). Exact without
    /// walls and after a Schur solve; after a Krylov wall solve it is the mobility of the
    /// preconditioner (the free-space matrix less the kept wall correction: within the rounding
    /// of a single-precision correction when that solve refreshed it). Zero before any solve.
    pub fn factorized_mobility(&mut self) -> [[f64; 3]; 3] {
        let mut m = [[0.0; 3]; 3];
        if !self.solved {
            return m;
        }
        let r = 2 * self.fp.len();
        for k in 0..3 {
            self.unit.fill(0.0);
            self.unit[r + k] = 1.0;
            self.lu.solve_in_place(&mut self.unit);
            for (i, row) in m.iter_mut().enumerate() {
                row[k] = self.unit[r + i];
            }
        }
        m
    }

    /// Tractions (force on the fluid per unit length) at the force points of the last solve.
    pub fn tractions(&self) -> &[[f64; 2]] {
        &self.traction
    }

    /// Force point positions of the last solve, link-major.
    pub fn force_points(&self) -> &[[f64; 2]] {
        &self.fp
    }

    /// Quadrature points of the last solve with the force each carries (`traction * l/n_q`).
    pub fn quadrature_forces(
        &self,
        link_length: f64,
    ) -> impl Iterator<Item = ([f64; 2], [f64; 2])> + '_ {
        let ratio = self.disc.ratio();
        let w = link_length / self.disc.quadrature_points_per_link as f64;
        (0..self.qx.len()).map(move |q| {
            let (p, c) = match &self.plan {
                None => (q / ratio, 1.0),
                Some(plan) => (plan.owner(q), plan.factor[q]),
            };
            let t = self.traction[p];
            ([self.qx[q], self.qy[q]], [t[0] * w * c, t[1] * w * c])
        })
    }

    /// Pressure at `x` from the last solve (zero before any solve).
    pub fn pressure_at(&self, x: [f64; 2], link_length: f64) -> f64 {
        if !self.solved {
            return 0.0;
        }
        let ratio = self.disc.ratio();
        let w = link_length / self.disc.quadrature_points_per_link as f64;
        let eps2 = self.disc.epsilon * self.disc.epsilon;
        let p = match &self.plan {
            None => grouped_pressure(x, &self.qx, &self.qy, ratio, &self.traction, eps2),
            Some(plan) => weighted_group_pressure(
                x,
                &self.qx,
                &self.qy,
                &plan.factor,
                &plan.offsets,
                &self.traction,
                eps2,
            ),
        };
        p * w
    }

    /// Forces of the wall Stokeslets (on the fluid) of the last solve, if it had walls.
    pub fn wall_forces(&self) -> Option<&[[f64; 2]]> {
        if self.walls_used.is_some() && self.solved {
            self.wall_scratch.as_ref().map(|s| &s.forces[..])
        } else {
            None
        }
    }

    /// Fluid velocity at `x` from the last solve: the body's quadrature forces plus, if the solve had
    /// `walls`, the wall forces (pass the same walls).
    pub fn velocity_at(&self, x: [f64; 2], link_length: f64, walls: Option<&Walls>) -> [f64; 2] {
        let eps2 = self.disc.epsilon * self.disc.epsilon;
        let mut u = [0.0; 2];
        for (q, f) in self.quadrature_forces(link_length) {
            let s = stokeslet(x[0] - q[0], x[1] - q[1], eps2);
            u[0] += (s[0] * f[0] + s[1] * f[1]) * INV_8PI;
            u[1] += (s[1] * f[0] + s[2] * f[1]) * INV_8PI;
        }
        if let (Some(w), Some(fw)) = (walls, self.wall_forces()) {
            let v = w.velocity_at(x, fw);
            u[0] += v[0];
            u[1] += v[1];
        }
        u
    }

    /// The next wall solve forms a fresh preconditioner ([`WallMethod::Krylov`] and
    /// [`WallMethod::Krylov32`]; no effect otherwise): worth it before a run of solves of one frozen
    /// shape, which the fresh correction then fits to the drift of its pose (GMRES needs ~2
    /// iterations instead of ~4-5 on a correction kept from another shape).
    pub fn refresh_walls_next(&mut self) {
        if let Some(sc) = self.wall_scratch.as_mut() {
            sc.has_reference = false;
        }
    }

    /// Counters since creation.
    pub fn counters(&self) -> SolveCounters {
        self.counters
    }
}

/// Stores the 2x2 blocks `t * scale` of force points `p0 .. p0 + rows` (lanes) and column group `col`
/// in the row-major order-`n` matrix `a`.
#[inline(always)]
fn store_block(
    a: &mut [f64],
    n: usize,
    p0: usize,
    rows: usize,
    col: usize,
    [t11, t12, t22]: [[f64; LANES]; 3],
    scale: f64,
) {
    for l in 0..rows {
        let r = 2 * (p0 + l) * n + 2 * col;
        a[r] = t11[l] * scale;
        a[r + 1] = t12[l] * scale;
        a[r + n] = t12[l] * scale;
        a[r + n + 1] = t22[l] * scale;
    }
}

/// Force point at arclength `s` of `link`: its position into `fp`, and the velocity it must match
/// (deformation minus background) into `rhs[0..2]`.
fn place_force_point(
    link: &super::body::Link,
    s: f64,
    forcing: &Forcing,
    fp: &mut [f64; 2],
    rhs: &mut [f64],
) {
    let x = link.point(s);
    *fp = x;
    let mut u = link.deformation_velocity(s);
    if let Some(bg) = forcing.background {
        let b = bg(x);
        u[0] -= b[0];
        u[1] -= b[1];
    }
    rhs[0] = u[0];
    rhs[1] = u[1];
}

/// The wall correction of the Schur complement: `t = A_ww^{-1} A_wb`, `corr = A_bw t` (nalgebra
/// GEMMs, ~40 MFlop for the default walls and bodies).
fn form_correction(sc: &mut WallScratch, inverse: &nalgebra::DMatrix<f64>) {
    sc.awb_t.transpose_to(&mut sc.awb);
    sc.t.gemm(1.0, inverse, &sc.awb, 0.0);
    sc.corr.gemm(1.0, &sc.abw, &sc.t, 0.0);
}

/// The wall correction `corr = A_bw A_ww^{-1} A_wb` with single-precision GEMMs from `inverse`
/// (`A_ww^{-1}` rounded to `f32`): a preconditioner, not the operator.
fn form_correction32(sc: &mut WallScratch, inverse: &nalgebra::DMatrix<f32>) {
    let (m, nw2) = (sc.abw.nrows(), sc.abw.ncols());
    let single = sc.single.get_or_insert_with(|| {
        Box::new(super::walls::SingleScratch {
            awb: nalgebra::DMatrix::zeros(nw2, m),
            abw: nalgebra::DMatrix::zeros(m, nw2),
            t: nalgebra::DMatrix::zeros(nw2, m),
            corr: nalgebra::DMatrix::zeros(m, m),
        })
    });
    // A_wb^T and A_bw are both stored with a wall unknown per column
    let (awb_t, abw) = (sc.awb_t.as_slice(), sc.abw.as_slice());
    for (j, (src_t, src)) in awb_t.chunks_exact(m).zip(abw.chunks_exact(m)).enumerate() {
        for (i, (a, b)) in src_t.iter().zip(src).enumerate() {
            single.awb[(j, i)] = *a as f32;
            single.abw[(i, j)] = *b as f32;
        }
    }
    single.t.gemm(1.0, inverse, &single.awb, 0.0);
    single.corr.gemm(1.0, &single.abw, &single.t, 0.0);
    for (c, s) in sc.corr.iter_mut().zip(single.corr.iter()) {
        *c = *s as f64;
    }
}

/// Body block of the row-major order-`n` matrix `a` `-= corr`.
fn subtract_correction(corr: &nalgebra::DMatrix<f64>, a: &mut [f64], n: usize) {
    for c in 0..corr.ncols() {
        let col = corr.column(c);
        for (r, v) in col.iter().enumerate() {
            a[r * n + c] -= v;
        }
    }
}

/// The 3-point rule that stands for a group of `ratio` equally spaced quadrature points (spacing 1,
/// symmetric about the group's centre) seen from afar: nodes at `0` and `+-a`, weights `w0` and `w1`,
/// exact for polynomials of degree up to 5 in the arclength (the odd moments vanish by symmetry,
/// the 0th, 2nd and 4th are matched). Returns `(a, w0, w1)`.
fn far_group_rule(ratio: usize) -> (f64, f64, f64) {
    let c = 0.5 * (ratio as f64 - 1.0);
    let (s2, s4) = (0..ratio).fold((0.0, 0.0), |(s2, s4), m| {
        let s = m as f64 - c;
        (s2 + s * s, s4 + s.powi(4))
    });
    let w1 = s2 * s2 / (2.0 * s4);
    ((s4 / s2).sqrt(), ratio as f64 - 2.0 * w1, w1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_far_group_rule_matches_the_group_sum_away_from_it() {
        // a group of 10 quadrature points spaced 0.0025 (a force point's share of a link in both
        // default robots) seen from 64 directions at distance r: every Stokeslet entry of the
        // 3-point rule against the group sum, relative to the largest
        let (ratio, delta, eps2) = (10, 0.0025, 0.0025f64.powi(2));
        let (a, w0, w1) = far_group_rule(ratio);
        for r in [0.02, 0.03, 0.05, 0.075, 0.1, 0.15, 0.2] {
            let mut worst: f64 = 0.0;
            for k in 0..64 {
                let th = k as f64 * 0.1;
                let (x, y) = (r * th.dcos(), r * th.dsin());
                let full = (0..ratio).fold([0.0; 3], |acc, m| {
                    let s = (m as f64 - 4.5) * delta;
                    let v = stokeslet(x - s, y, eps2);
                    [acc[0] + v[0], acc[1] + v[1], acc[2] + v[2]]
                });
                let mut red = stokeslet(x, y, eps2).map(|v| v * w0);
                for sg in [-1.0, 1.0] {
                    let v = stokeslet(x - sg * a * delta, y, eps2);
                    for i in 0..3 {
                        red[i] += w1 * v[i];
                    }
                }
                let scale = full.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                for i in 0..3 {
                    worst = worst.max((red[i] - full[i]).abs() / scale);
                }
            }
            eprintln!("r {r}: {worst:.1e}");
            // the rule's error falls as r^-6; the default distance, 0.2, is within 2e-9
            if r >= 0.2 {
                assert!(worst < 2e-9, "r {r}: {worst:e}");
            }
            if r == 0.05 {
                assert!(worst > 1e-7, "the test sees the rule's error: {worst:e}");
            }
        }
    }
}
