//! `chemoswim probe`: one instantaneous Stokes solve for a given shape and hinge rates (docs/model.md
//! section 7, a MUST). Outside checks call it with shapes and discretisations not known in advance, so
//! every field is validated and every failure is a one-line message: an unknown (misspelt) field, a
//! ring whose polygon does not close (a gap above [`MAX_RING_GAP`]) and a result that is not finite
//! are errors too.

use crate::math::Elementary;

use crate::error::{ensure_finite, Error, Result};
use crate::field::BackgroundFlow;
use crate::robot::{Robot, Topology};
use crate::stokes::{Discretization, Forcing, LinkBody, PointLayout, StokesSolver};
use serde::{Deserialize, Serialize};

/// Largest closure gap `|X_N - X_0|` (in L) of a ring the probe accepts: 1% of the perimeter
/// (angles rounded to a few digits leave a gap well below it; a ring whose polygon is open does not).
pub const MAX_RING_GAP: f64 = 0.01;

/// Probe input.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeInput {
    /// `"flagellar"` or `"ameboid"`.
    pub robot: String,
    /// Number of hinges.
    pub hinges: usize,
    /// The discretisation (defaults of docs/model.md when absent; `layout` optional, default `centres`).
    #[serde(default)]
    pub discretization: Option<ProbeDiscretization>,
    /// Joint angles (chain `theta_1..theta_N`, ring `theta_0..theta_{N-1}`).
    pub angles: Vec<f64>,
    /// Hinge rates, used as given.
    pub rates: Vec<f64>,
    /// Background flow, or null.
    #[serde(default)]
    pub background: Option<ProbeBackground>,
}

/// The discretisation of the probe: [`Discretization`]'s fields and docs/model.md's optional `layout`
/// (`"centres"`, the default, or `"nodes"`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeDiscretization {
    /// Force points per link.
    pub force_points_per_link: usize,
    /// Quadrature points per link.
    pub quadrature_points_per_link: usize,
    /// Regularisation blob size.
    pub epsilon: f64,
    /// Point layout: `"centres"` (or absent) or `"nodes"`.
    #[serde(default)]
    pub layout: Option<String>,
}

impl ProbeDiscretization {
    fn to_discretization(&self) -> Result<Discretization> {
        let layout = match self.layout.as_deref() {
            None => PointLayout::Centres,
            Some(name) => {
                PointLayout::parse(name).map_err(|e| e.context("discretization.layout"))?
            }
        };
        Ok(Discretization {
            force_points_per_link: self.force_points_per_link,
            quadrature_points_per_link: self.quadrature_points_per_link,
            epsilon: self.epsilon,
            layout,
        })
    }
}

/// Background flow of the probe.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeBackground {
    /// Cellular vortices.
    pub cellular_vortex: VortexSpec,
}

/// Cellular vortex parameters.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VortexSpec {
    /// Strength `U_v`.
    pub strength: f64,
    /// Cell size (default 1).
    #[serde(default = "one")]
    pub cell: f64,
}

fn one() -> f64 {
    1.0
}

/// Probe output.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ProbeOutput {
    /// Centroid velocity (mean of link midpoints).
    pub velocity: [f64; 2],
    /// Rate of the mean link orientation.
    pub rotation_rate: f64,
    /// Pressure at every node.
    pub pressure_at_nodes: Vec<f64>,
    /// Node positions.
    pub nodes: Vec<[f64; 2]>,
}

/// Runs the probe on a parsed input.
pub fn probe(input: &ProbeInput) -> Result<ProbeOutput> {
    let topology = Topology::parse(&input.robot)?;
    let robot = Robot::new(topology, input.hinges, crate::robot::AngleBox::Symmetric)?;
    robot.check_angles("angles", &input.angles)?;
    if input.rates.len() != robot.hinges {
        return Err(Error::invalid(format!(
            "rates has {} entries but the robot has {} hinges",
            input.rates.len(),
            robot.hinges
        )));
    }
    ensure_finite("rates", &input.rates)?;
    if topology == Topology::Ameboid {
        let g = crate::robot::ring::closure_gap(&input.angles);
        let gap = g[0].dhypot(g[1]) * robot.link_length();
        if gap.is_nan() || gap > MAX_RING_GAP {
            return Err(Error::invalid(format!(
                "angles: the ring does not close (|X_N - X_0| = {gap:.3e} L, at most {MAX_RING_GAP} L allowed): \
                 the ring's angles must satisfy sum e(psi_i) = 0 (docs/model.md section 2)"
            )));
        }
    }
    let disc = match &input.discretization {
        Some(d) => d.to_discretization()?,
        None => crate::dynamics::SwimmerConfig::new(robot).discretization,
    };
    let flow = match input.background {
        None => BackgroundFlow::None,
        Some(b) => {
            BackgroundFlow::cellular_vortex(b.cellular_vortex.strength, b.cellular_vortex.cell)?
        }
    };
    let mut solver = StokesSolver::new(robot.links(), disc)?;
    let mut body = LinkBody::default();
    robot.fill_body([0.0, 0.0], 0.0, &input.angles, &input.rates, &mut body);
    let bg = move |x: [f64; 2]| flow.velocity(x);
    let forcing = Forcing {
        background: if flow.is_none() { None } else { Some(&bg) },
        ..Default::default()
    };
    let motion = solver.solve(&body, &forcing)?;
    let (velocity, rotation_rate) =
        robot.centroid_motion(&body, motion.velocity, motion.rotation_rate);
    let mut nodes = Vec::new();
    robot.body_nodes(&body, &mut nodes);
    let pressure_at_nodes = nodes
        .iter()
        .map(|x| solver.pressure_at(*x, body.link_length))
        .collect();
    let out = ProbeOutput {
        velocity,
        rotation_rate,
        pressure_at_nodes,
        nodes,
    };
    out.ensure_finite()?;
    Ok(out)
}

impl ProbeOutput {
    /// Errors if any number of the result is not finite (e.g. a near-singular solve or a huge
    /// background flow), naming the first such field.
    pub fn ensure_finite(&self) -> Result<()> {
        let flat_nodes: Vec<f64> = self.nodes.iter().flatten().copied().collect();
        for (name, v) in [
            ("velocity", &self.velocity[..]),
            ("rotation_rate", &[self.rotation_rate][..]),
            ("pressure_at_nodes", &self.pressure_at_nodes[..]),
            ("nodes", &flat_nodes[..]),
        ] {
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(Error::invalid(format!(
                    "the solve gave a non-finite result ({name}[{i}] = {}): the input is too extreme \
                     (background flow, rates or discretisation)",
                    v[i]
                )));
            }
        }
        Ok(())
    }
}

/// Parses a JSON probe request and runs it.
pub fn probe_json(text: &str) -> Result<ProbeOutput> {
    let input: ProbeInput =
        serde_json::from_str(text).map_err(|e| Error::Parse(format!("probe input: {e}")))?;
    probe(&input)
}
