//! How a swimmer steps: the integrator, the wall ladders of [`WallStroke`], what a step at the
//! joint box does ([`AtBound`]), and the constants of the wall guard.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// RK2 midpoint substeps per control step when walls are present and the configured integrator is
/// Gauss (the wall solve is position-dependent and the steric force is stiff).
pub const WALL_SUBSTEPS: usize = 5;

/// Finest substeps a step near a wall is refined to (by factors of 4 from [`WALL_SUBSTEPS`]) before
/// its hinges are stalled.
pub const WALL_SUBSTEPS_FINEST: usize = WALL_SUBSTEPS * 4;

/// The retry ladder of a control step near the walls: (midpoint substeps, hinge-rate scale). Rung 0
/// is the normal near-wall step. A step that ends too close to a wall (see [`WALL_MIN_CLEARANCE`]),
/// or moves the centroid by more than [`WALL_MAX_SHIFT`], is redone on the next rung: 4x finer
/// substeps (the stiff steric force then acts in time), then the hinges stalling (rates scaled by
/// 1/2, 1/4, 0: the shape does not fit there), and last the stalled body once more with 4x finer
/// substeps again (the steric force alone, resolved where it is stiffest). Past the last rung the
/// step is undone. With the Gauss integrator, a rung whose hinges hold (scale 0) below the last is
/// the three-solve held-shape step (`Swimmer::integrate_held`), and a finer rung whose hinges move
/// is the seven-solve split step (`Swimmer::integrate_split`), not their substeps.
pub const WALL_LADDER: [(usize, f64); 6] = [
    (WALL_SUBSTEPS, 1.0),
    (WALL_SUBSTEPS_FINEST, 1.0),
    (WALL_SUBSTEPS_FINEST, 0.5),
    (WALL_SUBSTEPS_FINEST, 0.25),
    (WALL_SUBSTEPS_FINEST, 0.0),
    (WALL_SUBSTEPS_FINEST * 4, 0.0),
];

/// The retry ladder of a [`WallStroke::Rigid`] stroke: the step is done in full, with 4x finer
/// substeps (with the Gauss integrator, the seven-solve split step, `Swimmer::integrate_split`),
/// or not at all (the null action of an inadmissible step: the hinges hold and the
/// steric force alone moves the body, by the three-solve held-shape step (`Swimmer::integrate_held`,
/// with the Gauss integrator) and then on 80 substeps). Past the last rung the step is undone. A full stroke on 80 substeps is not tried: in two blocked chain trials (d = 0.2 L and
/// 0.3 L, `debug_channel_profile`, lab/README.md) it fitted in 17 of 1359 steps that had failed on 20, and it
/// cost 80 substeps every time.
pub const RIGID_WALL_LADDER: [(usize, f64); 4] = [
    (WALL_SUBSTEPS, 1.0),
    (WALL_SUBSTEPS_FINEST, 1.0),
    (WALL_SUBSTEPS_FINEST, 0.0),
    (WALL_SUBSTEPS_FINEST * 4, 0.0),
];

/// How a robot's stroke meets the walls where its shape does not fit (a choice the paper leaves
/// open; its joints are rigid, so [`WallStroke::Rigid`] is the default).
#[cfg_attr(not(target_arch = "wasm32"), derive(clap::ValueEnum))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallStroke {
    /// The hinges slow to 1/2, 1/4 or 0 of their rates for a step that does not fit
    /// ([`WALL_LADDER`]), like motors stalling under load; the wave then goes on.
    #[cfg_attr(
        not(target_arch = "wasm32"),
        value(help = "hinges slow or stall where the shape does not fit the walls")
    )]
    Compliant,
    /// The stroke is done in full or not at all ([`RIGID_WALL_LADDER`]): every shape the robot takes
    /// is one its policy commands. Slower where the robot is blocked (each step climbs to the stall).
    #[default]
    #[cfg_attr(
        not(target_arch = "wasm32"),
        value(help = "the full stroke or none, as the paper's rigid joints (the default)")
    )]
    Rigid,
}

impl WallStroke {
    /// The retry ladder: (midpoint substeps, hinge-rate scale) per rung.
    pub fn ladder(self) -> &'static [(usize, f64)] {
        match self {
            WallStroke::Compliant => &WALL_LADDER,
            WallStroke::Rigid => &RIGID_WALL_LADDER,
        }
    }

    /// The name used by the CLI and configs.
    pub fn name(self) -> &'static str {
        match self {
            WallStroke::Compliant => "compliant",
            WallStroke::Rigid => "rigid",
        }
    }

    /// Whether this is the default ([`WallStroke::Rigid`]; a command line records a stroke that is not).
    pub fn is_default(&self) -> bool {
        *self == WallStroke::default()
    }
}

impl std::str::FromStr for WallStroke {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        parse_named(
            s,
            [WallStroke::Compliant, WallStroke::Rigid],
            WallStroke::name,
            "how the stroke meets the walls",
        )
    }
}

/// The one of `all` whose `name` is `s`, or an error naming `s`, the choices and `what` they set.
fn parse_named<T: Copy, const K: usize>(
    s: &str,
    all: [T; K],
    name: fn(T) -> &'static str,
    what: &str,
) -> Result<T> {
    all.into_iter().find(|v| name(*v) == s).ok_or_else(|| {
        let choices: Vec<String> = all.iter().map(|v| format!("\"{}\"", name(*v))).collect();
        Error::invalid(format!(
            "\"{s}\": expected {} ({what})",
            choices.join(" or ")
        ))
    })
}

/// Closest a step may bring a body point to a wall (nodes and 8 points per link). A body that
/// starts a step closer is first translated off the walls; if it cannot be (squeezed between two
/// walls), the step may not bring it nearer than 95% of where it started. The steric force there
/// (`F(0.01) = 1.6` per point with the default [`crate::stokes::Steric`]) is ~30x the strongest
/// hinge push, so a resolved step never gets this close (the body rests at ~0.03); a step that does
/// has overshot the stiff force, and it would leave the body where the force is too stiff for the
/// next step (a body at `d = 0.001` feels `F = 45`: every rung would overshoot, and the robot would
/// freeze).
pub const WALL_MIN_CLEARANCE: f64 = 0.01;

/// Largest centroid displacement in one control step near walls (0.25 L per unit time, ~5x the
/// chain's swimming speed). A step that moves farther has not resolved the stiff steric force (a body
/// squeezed between two walls can be shot across one) and is refined like one that crosses a wall.
pub const WALL_MAX_SHIFT: f64 = 0.05;

/// Most Picard passes per step in a background flow without walls (each a back-substitution per
/// sample; they stop earlier once converged to round-off).
pub const FLOW_PASSES: usize = 8;

/// Most Picard passes of a Gauss step with walls (each a full wall solve per sample).
pub const WALL_PASSES: usize = 3;

/// Position error (L) per step below which a Gauss step with walls stops after two Picard passes
/// instead of [`WALL_PASSES`] (estimated from the first two; see `Swimmer::integrate_samples_in_flow`).
pub const PICARD_TOLERANCE: f64 = 1e-9;

/// The time integrator of a control step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Integrator {
    /// Body-frame velocity sampled at `samples` Gauss nodes (in a background flow with a Picard
    /// predictor of the pose at the samples).
    Gauss {
        /// Number of Stokes solves per step.
        samples: usize,
    },
    /// RK2 midpoint with `substeps` substeps per control step (2 solves each).
    Midpoint {
        /// Substeps per control step.
        substeps: usize,
    },
}

impl Default for Integrator {
    fn default() -> Self {
        Integrator::Gauss { samples: 2 }
    }
}

/// What a control step does when its shape path would take a hinge out of the admissible box (a
/// choice docs/model.md section 2 makes for the paper: the whole step is replaced by the null action).
#[cfg_attr(not(target_arch = "wasm32"), derive(clap::ValueEnum))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AtBound {
    /// The step is replaced by the null action (docs/model.md section 2; the default).
    #[default]
    #[cfg_attr(
        not(target_arch = "wasm32"),
        value(help = "the step is replaced by the null action (the default)")
    )]
    Reject,
    /// Every hinge the path would take out of the box holds still for the step (a joint at its
    /// stop) and the others go on (ring: projected around the held ones to stay closed). Ring
    /// vertices the path would bring closer than `0.6 l` keep their distance instead (up to
    /// [`HOLD_MAX_PAIRS`] pairs, each one more row of the projection). A step whose shape would
    /// still cross itself is halved up to [`HOLD_HALVINGS`] times, and rejected only if even that
    /// does not fit. Near the edges of the admissible set the robot keeps moving
    /// instead of freezing, so a policy can learn gaits that live there (a narrow ring).
    #[cfg_attr(
        not(target_arch = "wasm32"),
        value(help = "the hinges at their stops hold for the step, the others go on")
    )]
    Hold,
}

impl AtBound {
    /// The name used by the CLI, configs and policy files.
    pub fn name(self) -> &'static str {
        match self {
            AtBound::Reject => "reject",
            AtBound::Hold => "hold",
        }
    }

    /// Whether this is the default ([`AtBound::Reject`]).
    pub fn is_default(&self) -> bool {
        *self == AtBound::default()
    }
}

impl std::str::FromStr for AtBound {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        parse_named(
            s,
            [AtBound::Reject, AtBound::Hold],
            AtBound::name,
            "what a step that leaves the joint box does",
        )
    }
}

/// How many times [`AtBound::Hold`] halves a step whose shape would cross itself before the step
/// is rejected (the last try is 1/8 of the step).
pub const HOLD_HALVINGS: usize = 3;

/// Most ring vertex pairs [`AtBound::Hold`] keeps at their distance in one step.
pub const HOLD_MAX_PAIRS: usize = 8;
