//! The native timings of `chemoswim bench` (not in WebAssembly, which has no clock of its own:
//! there the SDK times [`super::run_steps`] from JavaScript).

use super::action_at;
use crate::dynamics::{Swimmer, SwimmerConfig};
use crate::error::Result;
use crate::math::Elementary;
use crate::robot::Robot;
use crate::stokes::Forcing;
use serde::Serialize;
use std::time::Instant;

/// Benchmark figures.
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    /// Chain N=9 control steps per second (default discretisation, Gauss integrator).
    pub chain_steps_per_s: f64,
    /// Ring N=20 control steps per second.
    pub ring_steps_per_s: f64,
    /// Chain: microseconds per Stokes solve, assembly part.
    pub chain_assembly_us: f64,
    /// Chain: microseconds per Stokes solve, LU factorisation and triangular solves.
    pub chain_factorize_us: f64,
    /// Ring: microseconds per Stokes solve, assembly.
    pub ring_assembly_us: f64,
    /// Ring: microseconds per Stokes solve, factorisation.
    pub ring_factorize_us: f64,
    /// Chain: nalgebra's LU on the same matrix, microseconds (for the choice of factorisation).
    pub chain_nalgebra_lu_us: f64,
    /// Stokes solves per control step (chain, ring).
    pub solves_per_step: [f64; 2],
    /// Reference RK2 midpoint with 40 substeps: chain control steps per second.
    pub chain_midpoint40_steps_per_s: f64,
}

fn steps_per_s(config: SwimmerConfig, min_seconds: f64) -> Result<(f64, f64)> {
    let mut sw = Swimmer::new(config)?;
    let n = config.robot.hinges;
    let mut a = vec![0.0; n];
    let start = Instant::now();
    let mut k = 0;
    while start.elapsed().as_secs_f64() < min_seconds || k < 20 {
        action_at(k, n, &mut a);
        sw.step(&a)?;
        k += 1;
    }
    let per_s = k as f64 / start.elapsed().as_secs_f64();
    Ok((per_s, sw.solves() as f64 / k as f64))
}

fn solve_split(config: SwimmerConfig, reps: usize) -> Result<(f64, f64, f64)> {
    let r = config.robot;
    let mut solver = crate::stokes::StokesSolver::new(r.links(), config.discretization)?;
    let mut body = crate::stokes::LinkBody::default();
    let theta: Vec<f64> = (0..r.hinges)
        .map(|i| 0.3 * (i as f64).dsin() * r.theta_hat())
        .collect();
    let rates: Vec<f64> = (0..r.hinges).map(|i| (i as f64).dcos()).collect();
    r.fill_body([0.0, 0.0], 0.0, &theta, &rates, &mut body);
    let f = Forcing::default();
    let t0 = Instant::now();
    for _ in 0..reps {
        solver.assemble(&body, &f)?;
    }
    let assembly = t0.elapsed().as_secs_f64() / reps as f64;
    let t1 = Instant::now();
    for _ in 0..reps {
        solver.assemble(&body, &f)?;
        solver.factorize_and_solve()?;
    }
    let full = t1.elapsed().as_secs_f64() / reps as f64;
    // nalgebra LU on the same matrix, for comparison
    let n = 2 * r.links() * config.discretization.force_points_per_link + 3;
    let m = nalgebra::DMatrix::<f64>::from_fn(n, n, |i, j| {
        if i == j {
            2.0 + (i as f64).dsin()
        } else {
            0.1 * ((i * 7 + j * 3) as f64).dcos()
        }
    });
    let b = nalgebra::DVector::<f64>::from_element(n, 1.0);
    let t2 = Instant::now();
    let mut acc = 0.0;
    for _ in 0..reps {
        let lu = m.clone().lu();
        acc += lu.solve(&b).map(|x| x[0]).unwrap_or(0.0);
    }
    let nalg = t2.elapsed().as_secs_f64() / reps as f64;
    std::hint::black_box(acc);
    Ok((assembly * 1e6, (full - assembly) * 1e6, nalg * 1e6))
}

/// Runs the benchmark for about `seconds` per case.
pub fn run(seconds: f64) -> Result<BenchReport> {
    let chain = SwimmerConfig::new(Robot::flagellar(9)?);
    let ring = SwimmerConfig::new(Robot::ameboid(20)?);
    let (c, cs) = steps_per_s(chain, seconds)?;
    let (r, rs) = steps_per_s(ring, seconds)?;
    let (ca, cf, cn) = solve_split(chain, 2000)?;
    let (ra, rf, _) = solve_split(ring, 2000)?;
    let mut mid = chain;
    mid.integrator = crate::dynamics::Integrator::Midpoint { substeps: 40 };
    let (m, _) = steps_per_s(mid, seconds.min(1.0))?;
    Ok(BenchReport {
        chain_steps_per_s: c,
        ring_steps_per_s: r,
        chain_assembly_us: ca,
        chain_factorize_us: cf,
        ring_assembly_us: ra,
        ring_factorize_us: rf,
        chain_nalgebra_lu_us: cn,
        solves_per_step: [cs, rs],
        chain_midpoint40_steps_per_s: m,
    })
}

/// Cost of a control step in the constricted channel with one way of eliminating the walls.
#[derive(Debug, Clone, Serialize)]
pub struct ChannelMethodCost {
    /// `"schur"` (the reference: Schur complement by GEMM), `"krylov"` (GMRES, preconditioner
    /// refreshed by the double-precision Schur complement) or `"krylov32"` (GMRES, preconditioner
    /// refreshed in single precision: the default).
    pub method: String,
    /// Milliseconds per control step starting in the constriction (RK2 substeps near the walls).
    pub near_ms_per_step: f64,
    /// Stokes solves per control step there.
    pub near_solves_per_step: f64,
    /// Milliseconds per control step starting at the channel's start (far from the walls).
    pub far_ms_per_step: f64,
    /// Stokes solves per control step there.
    pub far_solves_per_step: f64,
    /// GMRES iterations per wall solve over both runs (0 for the Schur complement).
    pub iterations_per_solve: f64,
    /// Fraction of the wall solves that formed the Schur complement (1 for the Schur method; for
    /// `krylov32`, the fraction that refreshed the preconditioner in single precision).
    pub schur_fraction: f64,
}

/// Where the time of one Stokes solve with walls goes, at the near-wall pose (microseconds).
#[derive(Debug, Clone, Serialize)]
pub struct ChannelSolveSplit {
    /// Free-space assembly of the body system (kernel sums, rigid rows).
    pub body_assembly_us: f64,
    /// Kernel evaluations of the body-wall coupling `A_bw`, `A_wb` with the default method
    /// (`krylov32`: far quadrature groups by a 3-point rule).
    pub wall_coupling_us: f64,
    /// Schur: the two GEMMs `A_bw (A_ww^{-1} A_wb)` and the update of the body block (and the
    /// full coupling's extra kernel evaluations).
    pub schur_gemm_us: f64,
    /// LU of the (free-space or Schur) body system and its triangular solves.
    pub lu_us: f64,
    /// Default method: GMRES (matvecs with `A_wb`, `A_ww^{-1}`, `A_bw`, preconditioner solves) at
    /// the pose of the next RK2 substep, preconditioned by the wall correction of this pose.
    pub gmres_us: f64,
    /// Default method: GMRES iterations of that solve.
    pub gmres_iterations: usize,
    /// Steric force on the nodes and force points (done once per solve).
    pub steric_us: f64,
    /// Whole solve with the Schur complement (assembly + coupling + GEMM + LU); the Krylov method
    /// pays this when it refreshes its preconditioner.
    pub schur_solve_us: f64,
    /// Whole solve with the default method (assembly + coupling + GMRES), as for `gmres_us`.
    pub krylov_solve_us: f64,
    /// Largest relative difference of velocity and rotation rate, default method vs Schur, there.
    pub krylov_vs_schur: f64,
}

/// One robot in its Fig. 6 channel.
#[derive(Debug, Clone, Serialize)]
pub struct ChannelCase {
    /// Robot.
    pub robot: String,
    /// Gap `d` of the channel.
    pub gap: f64,
    /// Wall Stokeslets.
    pub wall_points: usize,
    /// Milliseconds to build the walls (`A_ww` and its inverse, once per geometry).
    pub walls_build_ms: f64,
    /// Milliseconds per control step in free space (reference).
    pub free_ms_per_step: f64,
    /// Per-step cost with each wall method.
    pub methods: Vec<ChannelMethodCost>,
    /// Per-solve split at the near-wall pose.
    pub split: ChannelSolveSplit,
}

/// The channel benchmark (`chemoswim bench --scene constriction`).
#[derive(Debug, Clone, Serialize)]
pub struct ChannelBench {
    /// Chain N=9 at d = 0.3 L, ring N=20 at d = 0.5 L/pi.
    pub channel: Vec<ChannelCase>,
}

/// Seconds per call of `f`: the best mean over batches of `batch` calls within about `min_seconds`
/// (the machine is shared: the best batch is the least disturbed one).
fn time_per<F: FnMut() -> Result<()>>(min_seconds: f64, batch: usize, mut f: F) -> Result<f64> {
    let start = Instant::now();
    let mut best = f64::INFINITY;
    while best.is_infinite() || start.elapsed().as_secs_f64() < min_seconds {
        let t = Instant::now();
        for _ in 0..batch {
            f()?;
        }
        best = best.min(t.elapsed().as_secs_f64() / batch as f64);
    }
    Ok(best)
}

/// Runs steps from `state` (re-placed there every 10 steps); ms per step, solves per step, GMRES
/// iterations and wall solves.
fn channel_steps(
    sw: &mut Swimmer,
    state: &crate::dynamics::SwimmerState,
    min_seconds: f64,
) -> Result<(f64, f64, u64, u64, u64)> {
    let n = sw.robot().hinges;
    let mut a = vec![0.0; n];
    let (s0, c0) = (sw.solves(), sw.solve_counters());
    let mut k = 0;
    let t = time_per(min_seconds, 10, || {
        if k % 10 == 0 {
            sw.set_state(state.clone())?;
        }
        action_at(k % 10, n, &mut a);
        sw.step(&a)?;
        k += 1;
        Ok(())
    })?;
    let c = sw.solve_counters();
    Ok((
        1e3 * t,
        (sw.solves() - s0) as f64 / k as f64,
        c.wall_iterations - c0.wall_iterations,
        c.wall_solves - c0.wall_solves,
        (c.wall_refreshes + c.wall_fallbacks) - (c0.wall_refreshes + c0.wall_fallbacks),
    ))
}

fn channel_case(
    topo: crate::robot::Topology,
    gap: f64,
    near: [f64; 2],
    seconds: f64,
) -> Result<ChannelCase> {
    use crate::stokes::{LinkBody, StokesSolver, WallMethod, Walls};
    use std::sync::Arc;
    let robot = match topo {
        crate::robot::Topology::Flagellar => Robot::flagellar(9)?,
        crate::robot::Topology::Ameboid => Robot::ameboid(20)?,
    };
    let config = SwimmerConfig::new(robot);
    let g = crate::scenario::Constriction::geometry_for(topo, gap);
    let t0 = Instant::now();
    let fast = Walls::for_channel(g)?;
    let walls_build_ms = 1e3 * t0.elapsed().as_secs_f64();
    let mut schur = fast.clone();
    schur.method = WallMethod::Schur;
    let mut krylov = fast.clone();
    krylov.method = WallMethod::Krylov {
        tolerance: 1e-10,
        refresh_after: 4,
    };
    let (free, _) = steps_per_s(config, seconds.min(0.5))?;
    // a slightly bent shape: at the near pose it sits a few eps from the walls
    let theta: Vec<f64> = (0..robot.hinges)
        .map(|i| 0.05 * (i as f64).dsin() * robot.theta_hat())
        .collect();
    let mut sw = Swimmer::new(config)?;
    let pose = |sw: &mut Swimmer, at: [f64; 2]| -> Result<crate::dynamics::SwimmerState> {
        let mut s = sw.state().clone();
        s.theta.copy_from_slice(&theta);
        sw.set_state(s)?;
        sw.place(at, 0.0);
        Ok(sw.state().clone())
    };
    let near_state = pose(&mut sw, near)?;
    let far_state = pose(&mut sw, g.start)?;
    let mut methods = Vec::new();
    for (name, w) in [("schur", &schur), ("krylov", &krylov), ("krylov32", &fast)] {
        sw.set_walls(Some(Arc::new(w.clone())));
        let (nm, ns, ni, nw, nr) = channel_steps(&mut sw, &near_state, seconds)?;
        let (fm, fs, fi, fw, fr) = channel_steps(&mut sw, &far_state, seconds)?;
        methods.push(ChannelMethodCost {
            method: name.into(),
            near_ms_per_step: nm,
            near_solves_per_step: ns,
            far_ms_per_step: fm,
            far_solves_per_step: fs,
            iterations_per_solve: (ni + fi) as f64 / (nw + fw).max(1) as f64,
            schur_fraction: if name == "schur" {
                1.0
            } else {
                (nr + fr) as f64 / (nw + fw).max(1) as f64
            },
        });
    }
    // the split of one solve at the near pose
    let mut body = LinkBody::default();
    let rates: Vec<f64> = (0..robot.hinges).map(|i| (i as f64).dcos()).collect();
    robot.fill_body(
        near_state.origin,
        near_state.angle,
        &near_state.theta,
        &rates,
        &mut body,
    );
    // one RK2 substep later (h = 0.04): the pose of the next solve of a control step
    let mut next = LinkBody::default();
    let h = config.dt / crate::dynamics::WALL_SUBSTEPS as f64;
    let theta_next: Vec<f64> = near_state
        .theta
        .iter()
        .zip(&rates)
        .map(|(t, r)| t + h * r)
        .collect();
    let o = near_state.origin;
    robot.fill_body(
        [o[0] + 0.05 * h, o[1] - 0.02 * h],
        near_state.angle + 0.1 * h,
        &theta_next,
        &rates,
        &mut next,
    );
    let mut solver = StokesSolver::new(robot.links(), config.discretization)?;
    let reps = 5;
    let min_s = (0.1 * seconds).min(0.5);
    let mut forcing = crate::stokes::Forcing::default();
    let body_assembly = time_per(min_s, reps, || solver.assemble(&next, &forcing))?;
    let free_solve = time_per(min_s, reps, || {
        solver.assemble(&next, &forcing)?;
        solver.factorize_and_solve().map(|_| ())
    })?;
    forcing.walls = Some(&schur);
    let schur_assembly = time_per(min_s, reps, || solver.assemble(&next, &forcing))?;
    let mut ms = Default::default();
    let schur_solve = time_per(min_s, reps, || {
        solver.assemble(&next, &forcing)?;
        ms = solver.factorize_and_solve()?;
        Ok(())
    })?;
    // GMRES at the next pose, preconditioned by the Schur LU of the near pose (never refreshed)
    let mut kept = fast.clone();
    if let WallMethod::Krylov32 {
        tolerance,
        far_groups,
        ..
    } = fast.method
    {
        kept.method = WallMethod::Krylov32 {
            tolerance,
            refresh_after: usize::MAX,
            far_groups,
        };
    }
    forcing.walls = Some(&kept);
    solver.assemble(&body, &forcing)?;
    solver.factorize_and_solve()?;
    let krylov_assembly = time_per(min_s, reps, || solver.assemble(&next, &forcing))?;
    let c0 = solver.counters();
    let mut mk = Default::default();
    let krylov_solve = time_per(min_s, reps, || {
        solver.assemble(&next, &forcing)?;
        mk = solver.factorize_and_solve()?;
        Ok(())
    })?;
    let c1 = solver.counters();
    let gmres_iterations = ((c1.wall_iterations - c0.wall_iterations)
        / (c1.wall_solves - c0.wall_solves).max(1)) as usize;
    let rel = |a: crate::stokes::RigidMotion, b: crate::stokes::RigidMotion| {
        let scale = b.velocity[0]
            .abs()
            .max(b.velocity[1].abs())
            .max(b.rotation_rate.abs());
        (a.velocity[0] - b.velocity[0])
            .abs()
            .max((a.velocity[1] - b.velocity[1]).abs())
            .max((a.rotation_rate - b.rotation_rate).abs())
            / scale
    };
    // steric: nodes and force points, as `Swimmer::step` does per solve
    let mut points = Vec::new();
    robot.body_nodes(&body, &mut points);
    let nf = config.discretization.force_points_per_link;
    for link in &body.links {
        for c in 0..nf {
            points.push(link.point((c as f64 + 0.5) * body.link_length / nf as f64));
        }
    }
    let steric = time_per(min_s, reps * 100, || {
        let (mut f, mut t) = ([0.0; 2], 0.0);
        for p in &points {
            krylov.add_steric(*p, body.origin, &mut f, &mut t);
        }
        std::hint::black_box((f, t));
        Ok(())
    })?;
    let us = 1e6;
    Ok(ChannelCase {
        robot: format!("{} N={}", topo.name(), robot.hinges),
        gap,
        wall_points: krylov.points().len(),
        walls_build_ms,
        free_ms_per_step: 1e3 / free,
        methods,
        split: ChannelSolveSplit {
            body_assembly_us: us * body_assembly,
            wall_coupling_us: us * (krylov_assembly - body_assembly),
            schur_gemm_us: us * (schur_assembly - krylov_assembly),
            lu_us: us * (free_solve - body_assembly),
            gmres_us: us * (krylov_solve - krylov_assembly),
            gmres_iterations,
            steric_us: us * steric,
            schur_solve_us: us * schur_solve,
            krylov_solve_us: us * krylov_solve,
            krylov_vs_schur: rel(mk, ms),
        },
    })
}

/// Runs the channel benchmark, about `seconds` per measurement: the chain N=9 in the d = 0.3 L
/// channel and the ring N=20 in its d = 0.5 L/pi channel, each with the Schur complement and GMRES,
/// starting in the constriction (near the walls) and at the channel's start (far from them).
pub fn run_channel(seconds: f64) -> Result<ChannelBench> {
    use crate::robot::Topology;
    let pi = std::f64::consts::PI;
    // chain: in the gap (bump top at y = 1.7, top wall at 2); ring: against the bump's left flank
    let chain = channel_case(Topology::Flagellar, 0.3, [0.0, 1.85], seconds)?;
    let ring = channel_case(Topology::Ameboid, 0.5 / pi, [-0.3, 0.82], seconds)?;
    Ok(ChannelBench {
        channel: vec![chain, ring],
    })
}
