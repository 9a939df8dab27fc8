//! Diagnostic: the two point layouts (docs/model.md section 3, "Point layouts") side by side.
//!
//! 1. The N=9 chain's reference sine wave (`A = 0.09 pi`, `w = 1/A`, 4 periods) and the drag
//!    anisotropy `xi_perp/xi_par` of a straight 10-link rod, `n_f = 4`, `eps = 0.0025`, for
//!    `n_q = 8, 16, 40, 80` per link in `centres` and `nodes`.
//! 2. The shipped learned gaits (`flagellar9-propel`'s F primitive, `ameboid20-propel`'s primitive 1)
//!    at the default discretisation, refined 2x (`n_f` and `n_q` doubled), and in `nodes` at the
//!    default counts and at the authors' 4/8 per link.
//!
//! `cargo run --release --example debug_layout_convergence -- [steps]` (steps per learned-gait run,
//! default 500; the first fifth is a transient and not measured, as in `chemoswim eval low`).
use chemoswim::control::{evaluate_primitive_in, pretrained};
use chemoswim::gait::Gait;
use chemoswim::gait::{run_gait, GaitMode};
use chemoswim::stokes::layout::straight_rod_drag_anisotropy;
use chemoswim::stokes::{Discretization, PointLayout};
use chemoswim::*;

fn disc(nf: usize, nq: usize, layout: PointLayout) -> Discretization {
    Discretization {
        force_points_per_link: nf,
        quadrature_points_per_link: nq,
        epsilon: 0.0025,
        layout,
    }
}

fn main() -> Result<()> {
    let steps: usize = match std::env::args().nth(1) {
        None => 500,
        Some(s) => s
            .parse()
            .map_err(|_| Error::invalid(format!("steps must be a whole number (got \"{s}\")")))?,
    };
    let chain = Robot::flagellar(9)?;
    println!(
        "## Sine wave and straight-rod drag anisotropy (N = 9 chain, n_f = 4, eps = 0.0025)\n"
    );
    println!("| n_q | spacing / eps | U centres | U nodes | xi_perp/xi_par centres | nodes |");
    println!("|---|---|---|---|---|---|");
    for nq in [8, 16, 40, 80] {
        let mut row = format!("| {nq} | {:.2} |", 0.1 / nq as f64 / 0.0025);
        let mut aniso = String::new();
        for layout in [PointLayout::Centres, PointLayout::Nodes] {
            let mut c = SwimmerConfig::new(chain);
            c.discretization = disc(4, nq, layout);
            let u = run_gait(c, Gait::reference_sine(), 4.0, GaitMode::Continuous)?.mean_speed;
            row += &format!(" {u:.5} |");
            let a = straight_rod_drag_anisotropy(chain.links(), c.discretization)?;
            aniso += &format!(" {a:.3} |");
        }
        println!("{row}{aniso}");
    }

    println!("\n## Learned gaits ({steps} control steps, speed over the last 4/5)\n");
    println!("| gait | discretisation | layout | speed | forward speed | rotation rate |");
    println!("|---|---|---|---|---|---|");
    for (topology, hinges, primitive) in
        [(Topology::Flagellar, 9, "F"), (Topology::Ameboid, 20, "1")]
    {
        let robot = Robot::new(topology, hinges, AngleBox::Symmetric)?;
        let d0 = SwimmerConfig::new(robot).discretization;
        let (nf, nq) = (d0.force_points_per_link, d0.quadrature_points_per_link);
        let cases = [
            ("default", disc(nf, nq, PointLayout::Centres)),
            ("2x refined", disc(2 * nf, 2 * nq, PointLayout::Centres)),
            ("default counts", disc(nf, nq, PointLayout::Nodes)),
            ("authors' 4/8", disc(4, 8, PointLayout::Nodes)),
        ];
        let mut lib = pretrained::library(topology, hinges)?;
        let k = lib.find(primitive)?;
        for (label, d) in cases {
            let r = evaluate_primitive_in(&mut lib, k, steps, 1, Some(d))?;
            println!(
                "| {}{hinges} {primitive} | {label} ({}/{}) | {} | {:.5} | {:.5} | {:.5} |",
                topology.name(),
                d.force_points_per_link,
                d.quadrature_points_per_link,
                d.layout,
                r.speed,
                r.forward_speed,
                r.rotation_rate
            );
        }
    }
    Ok(())
}
