//! The kind of wave a gait sends along the body, read from a trace of node positions: in the body
//! frame (origin at the centroid, first axis along the direction of motion) every node's
//! displacement from its mean place, as an RMS along and across the direction of motion. A
//! transverse wave (the paper's chain) moves the nodes across, a longitudinal one (the paper's
//! ring) along.

use crate::math::Elementary;

use crate::error::{Error, Result};
use crate::robot::ring::ring_polarity;
use crate::robot::Topology;
use serde::Serialize;
use std::f64::consts::PI;

/// RMS displacement of the nodes from their mean body-frame places (in L).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Deformation {
    /// Along the direction of motion.
    pub along: f64,
    /// Across it.
    pub across: f64,
}

/// The centroid (the mean of the link midpoints) and the heading (the mean link orientation, each
/// link's within `pi` of the one before; for the ring less `pi (N - 1)/N`, as
/// [`crate::Robot::centroid_and_heading`]) of one shape: chain `nodes` = `X_0 .. X_{N+1}`, ring
/// `X_0 .. X_{N-1}`.
pub fn centroid_and_heading(topology: Topology, nodes: &[[f64; 2]]) -> ([f64; 2], f64) {
    let links = match topology {
        Topology::Flagellar => nodes.len() - 1,
        Topology::Ameboid => nodes.len(),
    };
    let mut c = [0.0; 2];
    let (mut sum, mut prev) = (0.0, None::<f64>);
    for j in 0..links {
        let (a, b) = (nodes[j], nodes[(j + 1) % nodes.len()]);
        c[0] += 0.5 * (a[0] + b[0]) / links as f64;
        c[1] += 0.5 * (a[1] + b[1]) / links as f64;
        let mut psi = (b[1] - a[1]).datan2(b[0] - a[0]);
        if let Some(p) = prev {
            psi = p + (psi - p + PI).rem_euclid(2.0 * PI) - PI;
        }
        prev = Some(psi);
        sum += psi;
    }
    let mut h = sum / links as f64;
    if topology == Topology::Ameboid {
        h -= PI * (links as f64 - 1.0) / links as f64;
    }
    (c, h)
}

/// The body-frame coordinates of every node over `frames` (node positions in the world frame, one
/// set per instant, all of the same robot): `[along, across]` the direction of motion, per frame and
/// node, less each node's mean over the frames.
///
/// The body frame has its origin at the centroid and turns with the heading
/// ([`centroid_and_heading`]), so a rigid motion moves no node in it. Its first axis is the
/// direction of motion: the chain's heading (rear to front); for the ring the heading turned by the
/// mean angle between the polarity of primitive `polarity` (0-based, [`ring_polarity`]) and the
/// heading over the frames. (The polarity itself, the rear-to-front vector of the two halves'
/// centres, swings with the stroke, by 15 degrees RMS for the shipped ring gait: as an axis it
/// would count that swing as deformation.)
pub fn body_frame_displacements(
    topology: Topology,
    frames: &[Vec<[f64; 2]>],
    polarity: usize,
) -> Result<Vec<Vec<[f64; 2]>>> {
    let n = frames.first().map_or(0, Vec::len);
    if frames.is_empty() || n < 3 || frames.iter().any(|f| f.len() != n) {
        return Err(Error::invalid(
            "deformation: needs at least one frame, all with the same number of nodes (at least 3)",
        ));
    }
    if topology == Topology::Ameboid && polarity >= n {
        return Err(Error::invalid(format!(
            "deformation: polarity {polarity} out of range for {n} nodes"
        )));
    }
    if frames.iter().flatten().flatten().any(|x| !x.is_finite()) {
        return Err(Error::invalid(
            "deformation: the node positions are not finite",
        ));
    }
    let poses: Vec<([f64; 2], f64)> = frames
        .iter()
        .map(|f| centroid_and_heading(topology, f))
        .collect();
    // the ring: the mean direction of the polarity relative to the heading
    let offset = match topology {
        Topology::Flagellar => 0.0,
        Topology::Ameboid => {
            let (mut s, mut c) = (0.0, 0.0);
            for (f, &(_, h)) in frames.iter().zip(&poses) {
                let p = ring_polarity(f, polarity);
                let a = p[1].datan2(p[0]) - h;
                s += a.dsin();
                c += a.dcos();
            }
            s.datan2(c)
        }
    };
    let mut body: Vec<Vec<[f64; 2]>> = frames
        .iter()
        .zip(&poses)
        .map(|(nodes, &(c, h))| {
            let d = [(h + offset).dcos(), (h + offset).dsin()];
            nodes
                .iter()
                .map(|p| {
                    let r = [p[0] - c[0], p[1] - c[1]];
                    [r[0] * d[0] + r[1] * d[1], r[1] * d[0] - r[0] * d[1]]
                })
                .collect()
        })
        .collect();
    let m = frames.len() as f64;
    let mut mean = vec![[0.0; 2]; n];
    for f in &body {
        for (a, p) in mean.iter_mut().zip(f) {
            a[0] += p[0] / m;
            a[1] += p[1] / m;
        }
    }
    for f in &mut body {
        for (p, a) in f.iter_mut().zip(&mean) {
            p[0] -= a[0];
            p[1] -= a[1];
        }
    }
    Ok(body)
}

/// The RMS deformation along and across the direction of motion over `frames`: the RMS over frames
/// and nodes of [`body_frame_displacements`].
pub fn deformation(
    topology: Topology,
    frames: &[Vec<[f64; 2]>],
    polarity: usize,
) -> Result<Deformation> {
    let body = body_frame_displacements(topology, frames, polarity)?;
    let (mut along, mut across) = (0.0, 0.0);
    for p in body.iter().flatten() {
        along += p[0] * p[0];
        across += p[1] * p[1];
    }
    let count = (body.len() * body[0].len()) as f64;
    Ok(Deformation {
        along: (along / count).sqrt(),
        across: (across / count).sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chain of 10 links along +x whose nodes carry a travelling wave of amplitude `a` across
    /// (`transverse`) or along the chain, moved and turned rigidly by `t`.
    fn wave(t: f64, a: f64, transverse: bool) -> Vec<[f64; 2]> {
        let (angle, shift) = (0.3 + 0.01 * t, [0.02 * t, -0.01 * t]);
        (0..=10)
            .map(|j| {
                let s = j as f64 / 10.0;
                let w = a * (2.0 * PI * s - t).dsin();
                let (x, y) = if transverse { (s, w) } else { (s + w, 0.0) };
                [
                    shift[0] + x * angle.dcos() - y * angle.dsin(),
                    shift[1] + x * angle.dsin() + y * angle.dcos(),
                ]
            })
            .collect()
    }

    fn frames(a: f64, transverse: bool) -> Vec<Vec<[f64; 2]>> {
        // four whole periods
        (0..400)
            .map(|k| wave(k as f64 * 8.0 * PI / 400.0, a, transverse))
            .collect()
    }

    #[test]
    fn a_transverse_wave_deforms_across_and_a_longitudinal_one_along() {
        let a = 0.02;
        let t = deformation(Topology::Flagellar, &frames(a, true), 0).unwrap();
        let l = deformation(Topology::Flagellar, &frames(a, false), 0).unwrap();
        // a sine wave of amplitude a has an RMS of a / sqrt 2; the rigid motion is removed
        let rms = a / 2f64.sqrt();
        assert!((t.across - rms).abs() < 0.05 * rms, "{t:?}");
        assert!(t.along < 0.1 * t.across, "{t:?}");
        assert!((l.along - rms).abs() < 0.05 * rms, "{l:?}");
        assert!(l.across < 1e-12, "{l:?}");
    }

    #[test]
    fn a_rigid_motion_is_no_deformation_for_either_robot() {
        let ring: Vec<[f64; 2]> = (0..12)
            .map(|j| {
                let a = 2.0 * PI * j as f64 / 12.0;
                [0.15 * a.dcos(), 0.1 * a.dsin()]
            })
            .collect();
        let chain = wave(0.0, 0.05, true);
        for (topology, shape) in [(Topology::Ameboid, ring), (Topology::Flagellar, chain)] {
            let moved: Vec<Vec<[f64; 2]>> = (0..50)
                .map(|k| {
                    let (a, x) = (0.1 * k as f64, 0.03 * k as f64);
                    shape
                        .iter()
                        .map(|p| {
                            [
                                x + p[0] * a.dcos() - p[1] * a.dsin(),
                                p[0] * a.dsin() + p[1] * a.dcos(),
                            ]
                        })
                        .collect()
                })
                .collect();
            let d = deformation(topology, &moved, 3).unwrap();
            assert!(d.along < 1e-12 && d.across < 1e-12, "{topology:?} {d:?}");
        }
    }

    #[test]
    fn bad_traces_are_refused() {
        assert!(deformation(Topology::Flagellar, &[], 0).is_err());
        let f = vec![vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]], vec![[0.0, 0.0]]];
        assert!(deformation(Topology::Flagellar, &f, 0).is_err());
        let ring = vec![vec![[0.0, 0.0], [1.0, 0.0], [0.5, 1.0]]];
        assert!(deformation(Topology::Ameboid, &ring, 3).is_err());
        let nan = vec![vec![[0.0, 0.0], [f64::NAN, 0.0], [2.0, 0.0]]];
        assert!(deformation(Topology::Flagellar, &nan, 0).is_err());
    }
}
