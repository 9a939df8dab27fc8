//! Diagnostic: the concentration of the ring's Fig. 6 channel (d = 0.5 L/pi) on a 0.1 x 0.05 L table
//! (`-` outside the fluid), and the bump height at a few x. The field rises monotonically from the
//! start side through the throat to the source patch at (1, 0.5).
//!
//! `cargo run --release --example debug_channel_field`
use chemoswim::eval::Scenario;
use chemoswim::field::grid::shared_channel_concentration;
use chemoswim::field::{Concentration, PointSource};
use chemoswim::Topology;
fn main() -> chemoswim::Result<()> {
    let g = Scenario::Constriction { gap: 0.15915494 }
        .constriction(Topology::Ameboid)
        .unwrap();
    // as the channel scenario senses it: the grid solve and a marker source of strength 0
    let c = &Concentration {
        sources: vec![PointSource::fixed(g.source, 0.0)],
        grid: Some(shared_channel_concentration(&g)?),
    };
    println!(
        "bottom at x: -0.4 {:.3} -0.3 {:.3} -0.2 {:.3} -0.1 {:.3} 0 {:.3}",
        g.bottom(-0.4),
        g.bottom(-0.3),
        g.bottom(-0.2),
        g.bottom(-0.1),
        g.bottom(0.0)
    );
    for yi in (0..=20).rev() {
        let y = yi as f64 * 0.05;
        let row: Vec<String> = (0..=16)
            .map(|xi| {
                let x = -0.8 + xi as f64 * 0.1;
                if g.inside([x, y]) {
                    format!("{:.3}", c.at([x, y], 0.0))
                } else {
                    "  -  ".into()
                }
            })
            .collect();
        println!("y {y:.2}: {}", row.join(" "));
    }
    Ok(())
}
