//! Diagnostic: the width (smallest extent over all directions) of the ameboid ring while it swims
//! its shipped propulsion primitive in free space, against the Fig. 6 gaps.
use chemoswim::policy::pretrained;
use chemoswim::*;

fn width(nodes: &[[f64; 2]]) -> f64 {
    (0..180)
        .map(|k| {
            let a = std::f64::consts::PI * k as f64 / 180.0;
            let (c, s) = (a.cos(), a.sin());
            let p: Vec<f64> = nodes.iter().map(|n| n[0] * c + n[1] * s).collect();
            p.iter().cloned().fold(f64::MIN, f64::max) - p.iter().cloned().fold(f64::MAX, f64::min)
        })
        .fold(f64::MAX, f64::min)
}

fn main() {
    let mut lib = pretrained::library(Topology::Ameboid, 20).unwrap();
    let robot = Robot::ameboid(20).unwrap();
    let mut sw = Swimmer::new(SwimmerConfig::new(robot)).unwrap();
    let mut a = vec![0.0; 20];
    let mut nodes = Vec::new();
    let mut w = Vec::new();
    for k in 0..3000 {
        let prim = (k / 200) % 20;
        lib.act(prim, &sw.state().theta, &mut a);
        sw.step(&a).unwrap();
        sw.node_positions(&mut nodes);
        w.push(width(&nodes));
    }
    w.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let pi = std::f64::consts::PI;
    println!(
        "ring width while swimming (3000 steps, primitives cycled): min {:.4}, 1% {:.4}, median {:.4}, max {:.4}; regular polygon {:.4}; gaps 0.5/pi = {:.4}, 0.4/pi = {:.4}",
        w[0], w[30], w[1500], w[2999], 1.0 / pi, 0.5 / pi, 0.4 / pi
    );
}
