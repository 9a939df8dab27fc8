//! Running a primitive in the simulator and measuring what it does (`chemoswim eval low`).

use super::deformation::deformation;
use super::primitives::PrimitiveLibrary;
use crate::dynamics::{Swimmer, SwimmerConfig};
use crate::error::{Error, Result};
use crate::rng::Rng;
use crate::robot::ring::ring_polarity;
use crate::robot::{ring, Robot, Topology};
use crate::stokes::Discretization;
use serde::Serialize;

/// What a primitive did.
#[derive(Debug, Clone, Serialize)]
pub struct PrimitiveEval {
    /// Primitive name.
    pub primitive: String,
    /// Control steps run.
    pub steps: usize,
    /// Centroid displacement over the measurement window / its duration.
    pub speed: f64,
    /// Displacement along the rear-to-front axis (ring: the primitive's polarity) at the window start.
    pub forward_speed: f64,
    /// Mean heading rate over the window (rad per time unit, counter-clockwise positive).
    pub rotation_rate: f64,
    /// Steps replaced by the null action.
    pub rejected_steps: u64,
    /// Window start (the first fifth of the run is a transient and not measured).
    pub window_start: usize,
    /// RMS displacement of the nodes along the direction of motion in the body frame over the
    /// window ([`super::deformation::deformation`]: the frame turns with the heading, its axis is
    /// the chain's heading or the ring's mean polarity).
    pub deformation_along: f64,
    /// The same across the direction of motion.
    pub deformation_across: f64,
    /// The discretisation it ran in.
    pub discretization: Discretization,
    /// Centroid after every step.
    #[serde(skip)]
    pub centroids: Vec<[f64; 2]>,
    /// Time at the start and after every step (`steps + 1` entries, from 0).
    #[serde(skip)]
    pub times: Vec<f64>,
    /// Node positions (world frame) at the start and after every step, as [`Self::times`].
    #[serde(skip)]
    pub nodes: Vec<Vec<[f64; 2]>>,
}

/// The slightly perturbed straight (chain) or regular (ring, closed again) shape drawn with `seed`
/// that [`evaluate_primitive`] starts from: every angle a tenth of a uniform draw in the robot's box.
/// The Python `Swim-v0` environment starts from it on `reset(seed=...)`.
pub fn perturbed_shape(robot: &Robot, seed: u64) -> Vec<f64> {
    let mut rng = Rng::new(seed);
    let (lo, hi) = robot.bounds();
    let mut theta: Vec<f64> = (0..robot.hinges)
        .map(|_| 0.1 * (lo + (hi - lo) * rng.uniform()).clamp(lo, hi))
        .collect();
    if robot.topology == Topology::Ameboid {
        ring::close(&mut theta);
    }
    theta
}

/// Runs primitive `k` of `library` for `steps` control steps from a slightly perturbed straight (chain)
/// or regular (ring) shape drawn with `seed`, in the primitive's own admissible box.
pub fn evaluate_primitive(
    library: &mut PrimitiveLibrary,
    k: usize,
    steps: usize,
    seed: u64,
) -> Result<PrimitiveEval> {
    evaluate_primitive_in(library, k, steps, seed, None)
}

/// [`evaluate_primitive`] in the Stokes discretisation `discretization` (`None`: the default).
pub fn evaluate_primitive_in(
    library: &mut PrimitiveLibrary,
    k: usize,
    steps: usize,
    seed: u64,
    discretization: Option<Discretization>,
) -> Result<PrimitiveEval> {
    if steps < 5 {
        return Err(Error::invalid("--steps must be at least 5"));
    }
    if k >= library.len() {
        return Err(Error::invalid(format!("primitive index {k} out of range")));
    }
    let n = library.hinges();
    let prim = library.primitives()[k].clone();
    let robot =
        Robot::new(library.topology(), n, prim.angle_box)?.with_box_scale(prim.box_scale)?;
    let mut sc = SwimmerConfig::new(robot);
    sc.at_bound = library.at_bound();
    if let Some(d) = discretization {
        sc.discretization = d;
    }
    let mut sw = Swimmer::new(sc)?;
    let mut st = sw.state().clone();
    st.theta = perturbed_shape(&robot, seed);
    sw.set_state(st)?;
    let start = steps / 5;
    let mut action = vec![0.0; n];
    let mut nodes = Vec::new();
    let mut centroids = Vec::with_capacity(steps + 1);
    let mut times = Vec::with_capacity(steps + 1);
    let mut frames = Vec::with_capacity(steps + 1);
    let (mut c0, mut h0, mut t0, mut axis) = ([0.0; 2], 0.0, 0.0, [1.0, 0.0]);
    for s in 0..=steps {
        sw.node_positions(&mut nodes);
        frames.push(nodes.clone());
        times.push(sw.state().time);
        if s == start {
            let (c, h) = sw.centroid_and_heading();
            c0 = c;
            h0 = h;
            t0 = sw.state().time;
            axis = match robot.topology {
                Topology::Flagellar => {
                    let (a, b) = (nodes[0], nodes[n + 1]);
                    let d = [b[0] - a[0], b[1] - a[1]];
                    let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
                    [d[0] / l, d[1] / l]
                }
                Topology::Ameboid => ring_polarity(&nodes, k),
            };
        }
        if s == steps {
            break;
        }
        library.act(k, &sw.state().theta, &mut action);
        sw.step(&action)?;
        centroids.push(sw.centroid_and_heading().0);
    }
    let (c1, h1) = sw.centroid_and_heading();
    let dur = sw.state().time - t0;
    let d = [c1[0] - c0[0], c1[1] - c0[1]];
    let polarity = prim.transform.shift;
    let shape = deformation(robot.topology, &frames[start..], polarity)?;
    Ok(PrimitiveEval {
        primitive: prim.name,
        steps,
        speed: (d[0] * d[0] + d[1] * d[1]).sqrt() / dur,
        forward_speed: (d[0] * axis[0] + d[1] * axis[1]) / dur,
        rotation_rate: (h1 - h0) / dur,
        rejected_steps: sw.step_counts().1,
        window_start: start,
        deformation_along: shape.along,
        deformation_across: shape.across,
        discretization: sw.config().discretization,
        centroids,
        times,
        nodes: frames,
    })
}
