//! Chemical concentration fields sensed by the robots.
//!
//! Point sources in 3D free space give `C(r) = sum_s Q_s / (4 pi |r - r_s(t)|)`; a source may move on a
//! circle or a figure-eight at a prescribed speed. (The confined channel uses a grid Laplace solve,
//! `crate::field::grid`, when present.)

use crate::math::Elementary;

use crate::error::{ensure_bounded, Error, Result, MAX_COORDINATE};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The path a source follows.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum SourcePath {
    /// Fixed at `position`.
    Static,
    /// A circle of `radius` about `center` at speed `speed` (counter-clockwise), starting at angle 0.
    Circle {
        /// Centre of the circle.
        center: [f64; 2],
        /// Radius.
        radius: f64,
        /// Speed along the path `U_s`.
        speed: f64,
    },
    /// The paper's figure-eight `r(t) = c + a (sin(w t), sin(w t) cos(w t))` with `w = speed / a`
    /// (the paper: `a = L`, `w = 1/4000`, i.e. a path speed of order `3e-4`).
    FigureEight {
        /// Centre.
        center: [f64; 2],
        /// Half-width `a`.
        size: f64,
        /// Angular frequency parameter `w` is `speed / size`.
        speed: f64,
    },
}

/// Largest source strength `|Q|`.
pub const MAX_SOURCE_STRENGTH: f64 = 1e12;
/// Largest speed of a moving source (L per time unit).
pub const MAX_SOURCE_SPEED: f64 = 1e6;

/// A point source of strength `strength` whose position at time 0 is `position`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointSource {
    /// Position at time 0 (for `Static`, always).
    pub position: [f64; 2],
    /// Strength `Q`.
    pub strength: f64,
    /// How it moves.
    #[serde(default = "static_path")]
    pub path: SourcePath,
}

fn static_path() -> SourcePath {
    SourcePath::Static
}

impl PointSource {
    /// A fixed source.
    pub fn fixed(position: [f64; 2], strength: f64) -> Self {
        PointSource {
            position,
            strength,
            path: SourcePath::Static,
        }
    }

    /// Checks that every number is finite, positions within `MAX_COORDINATE` (1e6), the strength
    /// within [`MAX_SOURCE_STRENGTH`], sizes positive and speeds within [`MAX_SOURCE_SPEED`].
    pub fn validate(&self) -> Result<()> {
        let ok = self.position.iter().all(|v| v.is_finite()) && self.strength.is_finite();
        if !ok {
            return Err(Error::invalid(
                "source position and strength must be finite",
            ));
        }
        ensure_bounded("source position", &self.position, MAX_COORDINATE)?;
        ensure_bounded("source strength", &[self.strength], MAX_SOURCE_STRENGTH)?;
        if let SourcePath::Circle {
            center,
            radius: size,
            speed,
        }
        | SourcePath::FigureEight {
            center,
            size,
            speed,
        } = self.path
        {
            ensure_bounded("source path centre", &center, MAX_COORDINATE)?;
            ensure_bounded("source path size", &[size], MAX_COORDINATE)?;
            ensure_bounded("source path speed", &[speed], MAX_SOURCE_SPEED)?;
        }
        match self.path {
            SourcePath::Static => Ok(()),
            SourcePath::Circle {
                center,
                radius,
                speed,
            }
            | SourcePath::FigureEight {
                center,
                size: radius,
                speed,
            } => {
                if !(center.iter().all(|v| v.is_finite())
                    && radius.is_finite()
                    && radius > 0.0
                    && speed.is_finite())
                {
                    Err(Error::invalid(format!(
                        "moving source needs a finite centre, a size > 0 and a finite speed (got size {radius}, speed {speed})"
                    )))
                } else {
                    Ok(())
                }
            }
        }
    }

    /// Position at time `t`.
    pub fn position_at(&self, t: f64) -> [f64; 2] {
        match self.path {
            SourcePath::Static => self.position,
            SourcePath::Circle {
                center,
                radius,
                speed,
            } => {
                let a = speed * t / radius;
                [center[0] + radius * a.dcos(), center[1] + radius * a.dsin()]
            }
            SourcePath::FigureEight {
                center,
                size,
                speed,
            } => {
                let a = speed * t / size;
                let s = a.dsin();
                [center[0] + size * s, center[1] + size * s * a.dcos()]
            }
        }
    }
}

/// A superposition of point sources.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Concentration {
    /// The sources; the first one is the target.
    pub sources: Vec<PointSource>,
    /// A grid-solved field added to the sources (the confined channel), if any.
    #[serde(skip)]
    pub grid: Option<std::sync::Arc<crate::field::grid::GridField>>,
}

/// Concentration is capped at this distance from a source (the field is singular at the source).
pub const CORE_RADIUS: f64 = 1e-3;

impl Concentration {
    /// Checks every source.
    pub fn validate(&self) -> Result<()> {
        self.sources.iter().try_for_each(PointSource::validate)
    }

    /// Only these point sources.
    pub fn from_sources(sources: Vec<PointSource>) -> Self {
        Concentration {
            sources,
            grid: None,
        }
    }

    /// Concentration at `x`, time `t`.
    pub fn at(&self, x: [f64; 2], t: f64) -> f64 {
        let g = self.grid.as_ref().map_or(0.0, |g| g.at(x));
        g + self
            .sources
            .iter()
            .map(|s| {
                let p = s.position_at(t);
                let r = ((x[0] - p[0]).powi(2) + (x[1] - p[1]).powi(2))
                    .sqrt()
                    .max(CORE_RADIUS);
                s.strength / (4.0 * PI * r)
            })
            .sum::<f64>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_source_and_paths() {
        let c = Concentration::from_sources(vec![
            PointSource::fixed([4.0, 0.0], 1.0),
            PointSource::fixed([0.0, 4.0], 0.2),
        ]);
        let v = c.at([0.0, 0.0], 0.0);
        assert!((v - 1.2 / (16.0 * PI)).abs() < 1e-15);
        let circ = PointSource {
            position: [2.0, 0.0],
            strength: 1.0,
            path: SourcePath::Circle {
                center: [0.0, 0.0],
                radius: 2.0,
                speed: 1e-3,
            },
        };
        // a quarter turn takes (pi/2 * 2) / 1e-3
        let p = circ.position_at(PI / 1e-3);
        assert!(p[0].abs() < 1e-9 && (p[1] - 2.0).abs() < 1e-9);
        assert!(PointSource {
            strength: f64::NAN,
            ..circ
        }
        .validate()
        .is_err());
    }
}
