//! Background flows the swimmer is immersed in.

use crate::math::Elementary;

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Largest vortex strength `|U_v|` (in L per time unit; the paper's flows are below 0.1).
pub const MAX_FLOW_STRENGTH: f64 = 1e3;
/// Smallest vortex cell size (L).
pub const MIN_CELL: f64 = 1e-3;
/// Largest vortex cell size (L).
pub const MAX_CELL: f64 = 1e6;

/// An undisturbed background flow `u_bg(x)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum BackgroundFlow {
    /// Quiescent fluid.
    #[default]
    None,
    /// Cellular vortices `u = U_v sin(pi x/a) cos(pi y/a)`, `v = -U_v cos(pi x/a) sin(pi y/a)`.
    CellularVortex {
        /// Vortex strength `U_v`.
        strength: f64,
        /// Cell size `a` (the paper uses `a = L = 1`).
        cell: f64,
    },
}

impl BackgroundFlow {
    /// Cellular vortices of strength `strength` and cell size `cell`, validated.
    pub fn cellular_vortex(strength: f64, cell: f64) -> Result<Self> {
        let f = BackgroundFlow::CellularVortex { strength, cell };
        f.validate()?;
        Ok(f)
    }

    /// Checks the parameters: `|strength| <=` [`MAX_FLOW_STRENGTH`] and a cell size in
    /// [`MIN_CELL`, `MAX_CELL`] (beyond them the flow, or a step in it, is no longer finite).
    pub fn validate(&self) -> Result<()> {
        if let BackgroundFlow::CellularVortex { strength, cell } = *self {
            if !(strength.is_finite() && strength.abs() <= MAX_FLOW_STRENGTH) {
                return Err(Error::invalid(format!(
                    "vortex strength must be a finite number in [-{MAX_FLOW_STRENGTH}, {MAX_FLOW_STRENGTH}] (got {strength})"
                )));
            }
            if !(cell.is_finite() && (MIN_CELL..=MAX_CELL).contains(&cell)) {
                return Err(Error::invalid(format!(
                    "vortex cell size must be in [{MIN_CELL}, {MAX_CELL}] (got {cell})"
                )));
            }
        }
        Ok(())
    }

    /// Whether this is the quiescent fluid.
    pub fn is_none(&self) -> bool {
        matches!(self, BackgroundFlow::None)
    }

    /// Velocity at `x`.
    #[inline]
    pub fn velocity(&self, x: [f64; 2]) -> [f64; 2] {
        match *self {
            BackgroundFlow::None => [0.0, 0.0],
            BackgroundFlow::CellularVortex { strength, cell } => {
                let (sx, cx) = (PI * x[0] / cell).dsin_cos();
                let (sy, cy) = (PI * x[1] / cell).dsin_cos();
                [strength * sx * cy, -strength * cx * sy]
            }
        }
    }

    /// The vortex cell holding `x`: `(floor(x/a), floor(y/a))`. The cells are the squares between
    /// the lines `x = k a` and `y = k a`, on which the flow's normal component vanishes (the
    /// separatrices); `None` without vortices.
    pub fn vortex_cell(&self, x: [f64; 2]) -> Option<[i64; 2]> {
        match *self {
            BackgroundFlow::None => None,
            BackgroundFlow::CellularVortex { cell, .. } => {
                Some([(x[0] / cell).floor() as i64, (x[1] / cell).floor() as i64])
            }
        }
    }

    /// Vorticity `dv/dx - du/dy` at `x` (for drawing).
    pub fn vorticity(&self, x: [f64; 2]) -> f64 {
        match *self {
            BackgroundFlow::None => 0.0,
            BackgroundFlow::CellularVortex { strength, cell } => {
                let k = PI / cell;
                let (sx, _) = (k * x[0]).dsin_cos();
                let (sy, _) = (k * x[1]).dsin_cos();
                2.0 * strength * k * sx * sy
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_vortex_cells_are_bounded_by_the_lines_where_the_normal_flow_vanishes() {
        let f = BackgroundFlow::cellular_vortex(0.03, 0.5).unwrap();
        assert_eq!(f.vortex_cell([0.1, 0.2]), Some([0, 0]));
        assert_eq!(f.vortex_cell([-0.1, 0.7]), Some([-1, 1]));
        assert_eq!(f.vortex_cell([1.2, -1.2]), Some([2, -3]));
        // across x = a the x-velocity vanishes, across y = a the y-velocity
        assert!(f.velocity([0.5, 0.3])[0].abs() < 1e-12);
        assert!(f.velocity([0.3, 0.5])[1].abs() < 1e-12);
        assert_eq!(BackgroundFlow::None.vortex_cell([0.1, 0.2]), None);
    }

    #[test]
    fn vortex_is_divergence_free_and_vorticity_matches() {
        let f = BackgroundFlow::cellular_vortex(0.03, 1.0).unwrap();
        let h = 1e-5;
        let x = [0.37, -1.21];
        let du = |i: usize, j: usize| {
            let mut a = x;
            let mut b = x;
            a[j] += h;
            b[j] -= h;
            (f.velocity(a)[i] - f.velocity(b)[i]) / (2.0 * h)
        };
        assert!((du(0, 0) + du(1, 1)).abs() < 1e-9);
        assert!((du(1, 0) - du(0, 1) - f.vorticity(x)).abs() < 1e-8);
        assert!(BackgroundFlow::cellular_vortex(1.0, 0.0).is_err());
    }
}
