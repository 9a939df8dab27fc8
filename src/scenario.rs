//! The paper's scenarios, one owner of their geometry: the sources (target first), the start, the
//! background flow, and the Fig. 6 constricted channel ([`Constriction`]: walls, concentration,
//! source patch and the success radius it sets). The trials (`chemotaxis`), the training
//! environment (`env::high`), the live simulation (`sim`) and the gallery's presets (`scenes`) all
//! take them from here.
//!
//! Two channels exist, one name each: the **constriction** (Fig. 6, [`Constriction`], a cosine bump
//! leaving a gap `d` under the top wall, a concentration patch past it) and the **straight channel**
//! of the lower-level training environment (`env::low`, parallel walls a gap `d` apart, no field).

use crate::error::{Error, Result};
use crate::field::grid::GridField;
use crate::field::{BackgroundFlow, Concentration, PointSource, SourcePath};
use crate::robot::Topology;
use crate::stokes::{ChannelGeometry, Walls};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// A scenario of the paper's Results.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind", deny_unknown_fields)]
pub enum Scenario {
    /// Target `Q = 1` at (4, 0).
    Static,
    /// Target at (4, 0) and a disturbing source of strength `qd` at (0, 4).
    Disturbed {
        /// `Q_d / Q`.
        qd: f64,
    },
    /// Target moving on a circle of radius 2 about the origin at speed `us`.
    Circle {
        /// `U_s`.
        us: f64,
    },
    /// Target on the figure-eight `L (sin wt, sin wt cos wt)` with `L w = us`.
    FigureEight {
        /// `U_s`.
        us: f64,
    },
    /// Cellular vortices of strength `uv` and cell size `cell` (the paper's: `L`), target at (4, 4).
    Vortex {
        /// `U_v`.
        uv: f64,
        /// Cell size (in `L`; 1 in the paper). Absent from older JSON: 1.
        #[serde(default = "unit_cell")]
        cell: f64,
    },
    /// The constricted channel of Fig. 6 (`Constriction::geometry_for`): start left of
    /// the constriction, target the centre of the `C = 1` source patch past it; success = centroid
    /// within the patch radius. JSON `{"kind": "constriction", "gap": d}`; the old kind
    /// `"channel"` is still read.
    #[serde(alias = "channel")]
    Constriction {
        /// Gap `d` left by the bump.
        gap: f64,
    },
}

/// The paper's vortex cell: one robot length.
fn unit_cell() -> f64 {
    1.0
}

impl Scenario {
    /// The paper's cellular vortices of strength `uv`, cell size `L`.
    pub fn vortex(uv: f64) -> Self {
        Scenario::Vortex {
            uv,
            cell: unit_cell(),
        }
    }

    /// This vortex scenario with cells of size `cell` (in `L`, 0.1 to 100). Any other scenario, or a
    /// bad size, is an error naming it.
    pub fn with_cell(self, cell: f64) -> Result<Self> {
        match self {
            Scenario::Vortex { uv, .. } if cell.is_finite() && (0.1..=100.0).contains(&cell) => {
                Ok(Scenario::Vortex { uv, cell })
            }
            Scenario::Vortex { .. } => Err(Error::invalid(format!(
                "vortex cell size must be a number from 0.1 to 100 (in L; got {cell})"
            ))),
            other => Err(Error::invalid(format!(
                "a cell size is a parameter of the vortex scenario only (this is {other:?})"
            ))),
        }
    }

    /// Parses a scenario name and its parameter (`qd`, `us`, `uv` or the constriction's `gap`;
    /// ignored for `static`). `channel` is the old name of `constriction`.
    pub fn parse(name: &str, value: Option<f64>) -> Result<Self> {
        let v = |default: f64| {
            let x = value.unwrap_or(default);
            if x.is_finite() && x >= 0.0 {
                Ok(x)
            } else {
                Err(Error::invalid(format!(
                    "scenario parameter must be a finite number >= 0 (got {x})"
                )))
            }
        };
        Ok(match name {
            "static" => Scenario::Static,
            "disturbed" => Scenario::Disturbed { qd: v(0.2)? },
            "circle" => Scenario::Circle { us: v(1e-3)? },
            "figure-eight" => Scenario::FigureEight { us: v(3e-4)? },
            "vortex" => Scenario::vortex(v(0.005)?),
            // "channel": the old name of the constriction, still accepted
            "constriction" | "channel" => Scenario::Constriction { gap: v(0.3)? },
            o => {
                return Err(Error::invalid(format!(
                    "unknown scenario \"{o}\" (expected static, disturbed, circle, figure-eight, vortex, constriction)"
                )))
            }
        })
    }

    /// The constriction's geometry for `robot`, if this is [`Scenario::Constriction`].
    pub fn constriction(&self, robot: Topology) -> Option<ChannelGeometry> {
        match *self {
            Scenario::Constriction { gap } => Some(Constriction::geometry_for(robot, gap)),
            _ => None,
        }
    }

    /// The sources (target first; the channel: a marker of strength 0 at the flagellar channel's
    /// source patch, see [`Scenario::constriction`] for the robot's own).
    pub fn sources(&self) -> Vec<PointSource> {
        match *self {
            Scenario::Constriction { gap } => {
                let g = Constriction::geometry_for(Topology::Flagellar, gap);
                vec![PointSource::fixed(g.source, 0.0)]
            }
            Scenario::Static | Scenario::Vortex { .. } => {
                let y = if matches!(self, Scenario::Vortex { .. }) {
                    4.0
                } else {
                    0.0
                };
                vec![PointSource::fixed([4.0, y], 1.0)]
            }
            Scenario::Disturbed { qd } => vec![
                PointSource::fixed([4.0, 0.0], 1.0),
                PointSource::fixed([0.0, 4.0], qd),
            ],
            Scenario::Circle { us } => vec![PointSource {
                position: [2.0, 0.0],
                strength: 1.0,
                path: SourcePath::Circle {
                    center: [0.0, 0.0],
                    radius: 2.0,
                    speed: us,
                },
            }],
            Scenario::FigureEight { us } => vec![PointSource {
                position: [0.0, 0.0],
                strength: 1.0,
                path: SourcePath::FigureEight {
                    center: [0.0, 0.0],
                    size: 1.0,
                    speed: us,
                },
            }],
        }
    }

    /// Where the robot starts.
    pub fn start(&self) -> [f64; 2] {
        match self {
            Scenario::FigureEight { .. } => [0.0, -1.5],
            Scenario::Constriction { gap } => {
                Constriction::geometry_for(Topology::Flagellar, *gap).start
            }
            _ => [0.0, 0.0],
        }
    }

    /// The background flow.
    pub fn flow(&self) -> BackgroundFlow {
        match *self {
            Scenario::Vortex { uv, cell } if uv > 0.0 => {
                BackgroundFlow::CellularVortex { strength: uv, cell }
            }
            _ => BackgroundFlow::None,
        }
    }

    /// Whether the target moves (the trial then runs to the end and measures tracking).
    pub fn moving(&self) -> bool {
        matches!(self, Scenario::Circle { .. } | Scenario::FigureEight { .. })
    }
}

/// The constricted channel of Fig. 6 for one robot, entered here once: its geometry
/// ([`Constriction::geometry_for`], validated), its walls, its concentration (a grid Laplace solve
/// with `C = 1` on the source patch, shared per geometry) and the marker of the patch as the target.
#[derive(Debug, Clone)]
pub struct Constriction {
    geometry: ChannelGeometry,
    walls: Arc<Walls>,
    field: Arc<GridField>,
}

impl Constriction {
    /// The geometry of the constriction of gap `d` for `robot`, not yet validated: scale 1 for the
    /// flagellar robot (length `L`), 1/2 for the ameboid robot (diameter `L/pi`).
    pub fn geometry_for(robot: Topology, gap: f64) -> ChannelGeometry {
        match robot {
            Topology::Flagellar => ChannelGeometry::scaled(1.0, gap),
            Topology::Ameboid => ChannelGeometry::scaled(0.5, gap),
        }
    }

    /// The constriction of gap `d` for `robot` ([`Constriction::geometry_for`]).
    pub fn new(robot: Topology, gap: f64) -> Result<Self> {
        Self::from_geometry(Self::geometry_for(robot, gap))
    }

    /// The constriction of this geometry (validated; walls built, concentration solved).
    pub fn from_geometry(geometry: ChannelGeometry) -> Result<Self> {
        geometry.validate()?;
        Ok(Constriction {
            geometry,
            walls: Arc::new(Walls::for_channel(geometry)?),
            field: crate::field::grid::shared_channel_concentration(&geometry)?,
        })
    }

    /// The same channel with the start and the source patch swapped end for end (the walls are
    /// symmetric and stay; [`ChannelGeometry::mirrored`]).
    pub fn mirrored(&self) -> Result<Self> {
        let geometry = self.geometry.mirrored();
        Ok(Constriction {
            geometry,
            walls: self.walls.clone(),
            field: crate::field::grid::shared_channel_concentration(&geometry)?,
        })
    }

    /// The geometry.
    pub fn geometry(&self) -> &ChannelGeometry {
        &self.geometry
    }

    /// The walls (shared).
    pub fn walls(&self) -> Arc<Walls> {
        self.walls.clone()
    }

    /// The concentration grid (shared).
    pub fn field(&self) -> Arc<GridField> {
        self.field.clone()
    }

    /// Where the robot starts: left of the constriction.
    pub fn start(&self) -> [f64; 2] {
        self.geometry.start
    }

    /// The target: a marker source of strength 0 at the centre of the source patch (the
    /// concentration is the grid's).
    pub fn target(&self) -> PointSource {
        PointSource::fixed(self.geometry.source, 0.0)
    }

    /// The success radius: the target is reached within the source patch.
    pub fn radius(&self) -> f64 {
        self.geometry.source_radius
    }

    /// The concentration of the channel: the grid and the target marker.
    pub fn concentration(&self) -> Concentration {
        Concentration {
            sources: vec![self.target()],
            grid: Some(self.field()),
        }
    }
}
