//! Diagnostic: does the pressure reward care which way the ring turns? The ring's propulsion
//! primitive `P` (polarity 1, front half links 0..N/2-1) and its mirror image `M P M`, where
//! `M: theta_j -> -theta_{(N/2 - 1 - j) mod N}` reflects the ring across the axis through the
//! middles of its front and rear halves (the link order reversed so the polygon stays
//! counter-clockwise; both halves map onto themselves, so the front-minus-rear reward is the same
//! function of the mirrored state). Runs each from the regular polygon, and alternations that
//! switch between them every `K` steps, and prints per run the mean front-minus-rear pressure (the
//! reward per step without its penalties, over `lambda`), the forward speed along the polarity,
//! the mean rotation rate, the turning radius `v / |omega|`, and the net displacement over the path
//! length.
//!
//! `cargo run --release --example debug_ring_mirror -- [steps] [policy] [symmetric]` (default
//! 500 `ameboid20-propel`; a shipped name or a policy file). With `symmetric`, every action is
//! first projected onto the mirror-symmetric actions, `a -> (a + M a) / 2` (how the policy of
//! `symmetric.patch` was trained): the ring then stays mirror-symmetric and cannot turn.
#![allow(clippy::disallowed_methods)] // measurements, not the library's numerics
use chemoswim::control::{pretrained, PrimitiveLibrary};
use chemoswim::env::low::front_rear_pressure;
use chemoswim::robot::ring::ring_polarity;
use chemoswim::*;

/// `M`: the mirror of joint angles or rates across the axis of polarity 1.
fn mirror(x: &[f64], out: &mut [f64]) {
    let n = x.len();
    for (j, o) in out.iter_mut().enumerate() {
        *o = -x[(n / 2 + n - 1 - j) % n];
    }
}

fn main() -> Result<()> {
    let steps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(500);
    let name = std::env::args()
        .nth(2)
        .unwrap_or_else(|| "ameboid20-propel".into());
    let symmetric = std::env::args().nth(3).as_deref() == Some("symmetric");
    let mut lib = PrimitiveLibrary::ameboid(pretrained::load_or_file(&name)?)?;
    // the box the policy was trained in
    let robot = Robot::new(Topology::Ameboid, 20, lib.primitives()[0].angle_box)?;
    let n = robot.hinges;
    // (name, steps per switch: 0 = P only, usize::MAX = M P M only)
    let runs: [(&str, usize); 6] = [
        ("P", 0),
        ("M P M", usize::MAX),
        ("alternate 10", 10),
        ("alternate 25", 25),
        ("alternate 50", 50),
        ("alternate 100", 100),
    ];
    let how = if symmetric {
        ", actions made symmetric"
    } else {
        ""
    };
    println!("{name}, {steps} steps from the regular polygon{how}");
    for (label, every) in runs {
        let mut sc = SwimmerConfig::new(robot);
        sc.at_bound = lib.at_bound();
        let mut sw = Swimmer::new(sc)?;
        let dt = sw.config().dt;
        let (mut a, mut tm, mut am) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut nodes = Vec::new();
        let (c_start, h_start) = sw.centroid_and_heading();
        let (mut pd, mut forward, mut path) = (0.0, 0.0, 0.0);
        for k in 0..steps {
            let mirrored = match every {
                0 => false,
                usize::MAX => true,
                e => (k / e) % 2 == 1,
            };
            sw.node_positions(&mut nodes);
            let dir = ring_polarity(&nodes, 0);
            let c0 = sw.centroid_and_heading().0;
            if mirrored {
                mirror(&sw.state().theta, &mut tm);
                lib.act(0, &tm, &mut am);
                mirror(&am, &mut a);
            } else {
                lib.act(0, &sw.state().theta, &mut a);
            }
            if symmetric {
                mirror(&a, &mut tm);
                for (x, m) in a.iter_mut().zip(&tm) {
                    *x = 0.5 * (*x + m);
                }
            }
            sw.step(&a)?;
            let c1 = sw.centroid_and_heading().0;
            let (pf, pr) = front_rear_pressure(sw.robot(), sw.node_pressures());
            pd += pf - pr;
            forward += (c1[0] - c0[0]) * dir[0] + (c1[1] - c0[1]) * dir[1];
            path += (c1[0] - c0[0]).hypot(c1[1] - c0[1]);
        }
        let (c_end, h_end) = sw.centroid_and_heading();
        let t = steps as f64 * dt;
        let (v, w) = (forward / t, (h_end - h_start) / t);
        let net = (c_end[0] - c_start[0]).hypot(c_end[1] - c_start[1]);
        let radius = match v / w.abs() {
            r if r < 1e4 => format!("{r:.2} L"),
            r => format!("{r:.1e} L"),
        };
        println!(
            "{label:>14}: pressure difference {:.6}  forward {v:.5}  rotation {w:+.2e}  radius {radius}  net / path {:.3}",
            pd / steps as f64,
            net / path
        );
    }
    Ok(())
}
