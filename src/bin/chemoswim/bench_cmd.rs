//! `chemoswim bench`: control steps per second, in free space or in the Fig. 6 channel.

use super::failure::Failure;
use clap::ValueEnum;

/// Which figures `bench` measures.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BenchScene {
    /// Free space: the chain N=9 and the ring N=20.
    Free,
    /// The Fig. 6 constricted channel: cost per step near and far from the walls with the Schur
    /// complement and with GMRES, and the split of one solve. `channel` is its old name.
    #[value(alias = "channel")]
    Constriction,
}

/// Arguments of `bench`.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Seconds per measurement (at most 600).
    #[arg(long, default_value_t = 2.0, value_parser = super::values::positive)]
    seconds: f64,
    /// What to measure.
    #[arg(long, value_enum, default_value_t = BenchScene::Free)]
    scene: BenchScene,
}

/// Runs `bench`.
pub fn run(a: BenchArgs) -> Result<(), Failure> {
    if a.seconds > 600.0 {
        return Err(chemoswim::Error::invalid("--seconds must be in (0, 600]").into());
    }
    if a.scene == BenchScene::Constriction {
        let r = chemoswim::bench::run_channel(a.seconds)?;
        if a.json {
            println!("{}", serde_json::to_string_pretty(&r)?);
        } else {
            print_channel_bench(&r);
        }
        return Ok(());
    }
    let r = chemoswim::bench::run(a.seconds)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        println!("chain N=9  : {:8.0} control steps/s ({:.1} solves/step; assembly {:.0} us + LU {:.0} us per solve; nalgebra LU {:.0} us)",
            r.chain_steps_per_s, r.solves_per_step[0], r.chain_assembly_us, r.chain_factorize_us, r.chain_nalgebra_lu_us);
        println!("ring  N=20 : {:8.0} control steps/s ({:.1} solves/step; assembly {:.0} us + LU {:.0} us per solve)",
            r.ring_steps_per_s, r.solves_per_step[1], r.ring_assembly_us, r.ring_factorize_us);
        println!(
            "reference RK2 midpoint, 40 substeps, chain: {:.0} control steps/s",
            r.chain_midpoint40_steps_per_s
        );
    }
    Ok(())
}

fn print_channel_bench(r: &chemoswim::bench::ChannelBench) {
    for c in &r.channel {
        println!(
            "{} in the channel d = {:.4} ({} wall points, walls built in {:.0} ms; free space {:.2} ms/step)",
            c.robot, c.gap, c.wall_points, c.walls_build_ms, c.free_ms_per_step
        );
        for m in &c.methods {
            println!(
                "  {:6}: near the walls {:7.2} ms/step ({:.0} solves), far {:7.2} ms/step ({:.0} solves); {:.2} GMRES iterations per wall solve, {:.0}% of the solves form the Schur complement",
                m.method, m.near_ms_per_step, m.near_solves_per_step, m.far_ms_per_step, m.far_solves_per_step, m.iterations_per_solve, 100.0 * m.schur_fraction
            );
        }
        let s = &c.split;
        println!(
            "  one solve near the walls (us): body assembly {:.0}, wall coupling {:.0}, Schur GEMM {:.0}, LU {:.0}, GMRES {:.0} ({} iterations, previous substep's LU), steric {:.0}; solve with Schur {:.0}, with GMRES {:.0}; |GMRES - Schur| / |U| = {:.1e}",
            s.body_assembly_us, s.wall_coupling_us, s.schur_gemm_us, s.lu_us, s.gmres_us, s.gmres_iterations, s.steric_us, s.schur_solve_us, s.krylov_solve_us, s.krylov_vs_schur
        );
    }
}
