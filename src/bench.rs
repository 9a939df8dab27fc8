//! `chemoswim bench`: control steps per second on one thread, and where the time goes.

use crate::dynamics::{Swimmer, SwimmerConfig};
use crate::error::Result;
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

fn action_at(k: usize, n: usize, out: &mut [f64]) {
    let t = 0.2 * k as f64;
    for (i, a) in out.iter_mut().enumerate() {
        *a = (2.0 * std::f64::consts::PI * i as f64 / n as f64 + 3.0 * t).cos();
    }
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
        .map(|i| 0.3 * (i as f64).sin() * r.theta_hat())
        .collect();
    let rates: Vec<f64> = (0..r.hinges).map(|i| (i as f64).cos()).collect();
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
            2.0 + (i as f64).sin()
        } else {
            0.1 * ((i * 7 + j * 3) as f64).cos()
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
