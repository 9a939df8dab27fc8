//! Value parsers and option groups shared by several subcommands (clap reports a bad value with
//! the option's name and exits with status 2).

use chemoswim::dynamics::WallStroke;
use chemoswim::eval::Scenario;
use chemoswim::stokes::{Discretization, PointLayout};
use chemoswim::{Error, RingBox, Robot, SwimmerConfig, Topology};
use clap::ValueEnum;

/// A finite number > 0.
pub fn positive(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        Ok(x) => Err(format!("must be a finite number > 0 (got {x})")),
        Err(e) => Err(e.to_string()),
    }
}

/// A finite number >= 0.
pub fn non_negative(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
        Ok(x) => Err(format!("must be a finite number >= 0 (got {x})")),
        Err(e) => Err(e.to_string()),
    }
}

/// A finite number (of either sign).
pub fn finite(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(x) => Err(format!("must be a finite number (got {x})")),
        Err(e) => Err(e.to_string()),
    }
}

/// A count >= 1.
pub fn at_least_one(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(0) => Err("must be at least 1".into()),
        Ok(n) => Ok(n),
        Err(e) => Err(e.to_string()),
    }
}

/// `--robot` and `--hinges`.
#[derive(clap::Args, Clone, Copy)]
pub struct RobotArgs {
    /// The robot.
    #[arg(long, value_enum)]
    pub robot: Topology,
    /// Hinges N.
    #[arg(long)]
    pub hinges: usize,
}

/// `--wall-stroke`, shared by the commands that run the channel.
#[derive(clap::Args, Clone, Copy)]
pub struct WallStrokeArg {
    /// How the stroke meets the walls in the channel.
    #[arg(long = "wall-stroke", value_enum, default_value_t = WallStroke::default())]
    pub wall_stroke: WallStroke,
}

/// `--layout`, shared by the commands that run the robots.
#[derive(clap::Args, Clone, Copy)]
pub struct LayoutArg {
    /// Point layout of the Stokes discretisation (docs/model.md section 3). Policies trained in
    /// either layout run in this one.
    #[arg(long, value_enum, default_value_t = PointLayout::default())]
    pub layout: PointLayout,
}

impl LayoutArg {
    /// Writes `"layout"` into `meta` when it is not the default (which is not written, as in the
    /// discretisation's JSON).
    pub fn record(&self, meta: &mut serde_json::Value) {
        if !self.layout.is_default() {
            meta["layout"] = self.layout.name().into();
        }
    }
}

/// `--ring-box`, shared by the commands that run the ring's primitives.
#[derive(clap::Args, Clone, Copy)]
pub struct RingBoxArg {
    /// Run the ring in this admissible box (default: the one its policy was trained in; what the
    /// policy observes stays as trained). Ameboid only.
    #[arg(long, value_enum)]
    pub ring_box: Option<RingBox>,
}

impl RingBoxArg {
    /// The box asked for, refused for the chain ([`RingBox::for_robot`]).
    pub fn for_robot(&self, robot: Topology) -> Result<Option<RingBox>, Error> {
        self.ring_box.map(|b| b.for_robot(robot)).transpose()
    }
}

/// `--layout`, `--nf` and `--nq`: the point layout and counts of the Stokes discretisation, shared
/// by the commands that train and run the robots (with `--layout nodes --nf 4 --nq 8`: the
/// authors' discretisation, docs/model.md section 3).
#[derive(clap::Args, Clone, Copy)]
pub struct PointsArg {
    #[command(flatten)]
    pub layout: LayoutArg,
    /// Force points per link (default: the robot's, 4 chain, 2 ring; alone, it takes its default
    /// --nq, the smallest multiple with a quadrature spacing of at most eps).
    #[arg(long, value_parser = at_least_one)]
    pub nf: Option<usize>,
    /// Quadrature points per link, a positive multiple of --nf.
    #[arg(long, value_parser = at_least_one)]
    pub nq: Option<usize>,
}

impl PointsArg {
    /// Writes `"layout"`, `"force_points_per_link"` and `"quadrature_points_per_link"` into `meta`
    /// when they are not the defaults (which are not written).
    pub fn record(&self, meta: &mut serde_json::Value) {
        self.layout.record(meta);
        if let Some(nf) = self.nf {
            meta["force_points_per_link"] = nf.into();
        }
        if let Some(nq) = self.nq {
            meta["quadrature_points_per_link"] = nq.into();
        }
    }

    /// Checks the counts against `robot`'s default discretisation, as the run will apply them
    /// ([`SwimmerConfig::with_points`]; a usage error naming `--nf / --nq`).
    pub fn check(&self, robot: Robot) -> Result<(), Error> {
        SwimmerConfig::new(robot)
            .with_points(self.layout.layout, self.nf, self.nq)
            .map(|_| ())
            .map_err(|e| e.context("--nf / --nq"))
    }
}

/// `--nf`, `--nq`, `--eps` and `--layout`: overrides of the robot's default discretisation.
#[derive(clap::Args, Clone, Copy)]
pub struct DiscretizationArgs {
    #[command(flatten)]
    pub points: PointsArg,
    /// Regularisation epsilon (default 0.0025).
    #[arg(long, value_parser = positive)]
    pub eps: Option<f64>,
}

impl DiscretizationArgs {
    /// `base` (for a body of `links` links) with the overrides, checked (nq a positive multiple of
    /// nf; a bad combination is a usage error naming the options).
    pub fn apply(&self, links: usize, base: Discretization) -> Result<Discretization, Error> {
        let p = &self.points;
        base.with_overrides(links, p.nf, p.nq, self.eps, Some(p.layout.layout))
            .map_err(|e| e.context("the discretisation (--nf, --nq, --eps)"))
    }
}

/// `--primitives`, shared by the commands that run the higher level.
#[derive(clap::Args, Clone)]
pub struct PrimitivesArg {
    /// The learned policies the primitives derive from, shipped names or files, comma-separated
    /// (chain: propel,reorient; ring: propel). Default: the shipped ones.
    #[arg(long, value_delimiter = ',')]
    pub primitives: Vec<String>,
}

/// A scenario of the paper, named on the command line (`--scenario`); its parameter is `--value`.
#[derive(Clone, Copy, PartialEq, Eq, Debug, ValueEnum)]
pub enum ScenarioKind {
    /// Target source at (4, 0); takes no --value.
    Static,
    /// A disturbing source at (0, 4): --value Q_d/Q.
    Disturbed,
    /// Target moving on a circle of radius 2: --value U_s.
    Circle,
    /// Target moving on a figure-eight: --value U_s.
    FigureEight,
    /// Cellular vortices, target at (4, 4): --value U_v (and --cell).
    Vortex,
    /// The constricted channel of Fig. 6: --value gap d (in L). `channel` is its old name.
    #[value(alias = "channel")]
    Constriction,
}

impl ScenarioKind {
    /// The scenario with parameter `value` (its default if `None`) and vortex cell size `cell`.
    pub fn scenario(self, value: Option<f64>, cell: Option<f64>) -> Result<Scenario, Error> {
        if let (ScenarioKind::Static, Some(v)) = (self, value) {
            return Err(Error::invalid(format!(
                "--value {v}: the static scenario takes no parameter"
            )));
        }
        let name = self.to_possible_value().expect("no value is skipped");
        let mut s = Scenario::parse(name.get_name(), value).map_err(|e| e.context("--value"))?;
        if let Some(c) = cell {
            s = s.with_cell(c).map_err(|e| e.context("--cell"))?;
        }
        Ok(s)
    }
}

/// The command line as typed, recorded in provenance.
pub fn command_line() -> String {
    std::env::args().collect::<Vec<_>>().join(" ")
}
