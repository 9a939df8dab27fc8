//! Concentration in a confined domain: a finite-difference Laplace solve on a uniform grid
//! (docs/model.md section 4), solved once per geometry and interpolated bilinearly.
//!
//! Nodes sit at cell centres `x0 + (i + 1/2) h`, `y0 + (j + 1/2) h`. Every node is either in the fluid
//! (unknown), in a wall (excluded), or Dirichlet (fixed value). The five-point Laplacian drops the
//! links to wall nodes and to the outer boundary, which is the no-flux condition (second-order for
//! walls on cell faces, a staircase for curved walls). The symmetric positive definite system is
//! solved by conjugate gradients with a Jacobi preconditioner to a relative residual of 1e-10.

use crate::error::{Error, Result};

/// What a grid node is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NodeKind {
    /// Fluid, unknown concentration.
    Fluid,
    /// Inside a wall (not part of the domain).
    Wall,
    /// Fixed concentration.
    Dirichlet(f64),
}

/// A solved field on a uniform grid.
#[derive(Debug, Clone, PartialEq)]
pub struct GridField {
    x0: f64,
    y0: f64,
    h: f64,
    nx: usize,
    ny: usize,
    values: Vec<f64>,
    in_domain: Vec<bool>,
    /// CG iterations used and the final relative residual.
    pub iterations: usize,
    /// Final relative residual `|r| / |b|`.
    pub residual: f64,
}

impl GridField {
    /// Solves Laplace's equation on the `nx x ny` cell-centred grid of spacing `h` over
    /// `[x0, x0 + nx h] x [y0, y0 + ny h]`, with `kind(x)` classifying every node.
    pub fn solve(
        x0: f64,
        y0: f64,
        h: f64,
        nx: usize,
        ny: usize,
        kind: impl Fn([f64; 2]) -> NodeKind,
        tolerance: f64,
    ) -> Result<Self> {
        if !(h > 0.0 && nx >= 2 && ny >= 2 && nx * ny <= 4_000_000) {
            return Err(Error::invalid(
                "grid: need h > 0, 2 <= nx, ny and at most 4e6 nodes",
            ));
        }
        let n = nx * ny;
        let mut kinds = Vec::with_capacity(n);
        for j in 0..ny {
            for i in 0..nx {
                let x = [x0 + (i as f64 + 0.5) * h, y0 + (j as f64 + 0.5) * h];
                kinds.push(kind(x));
            }
        }
        let mut values = vec![0.0; n];
        let neighbours = |k: usize| {
            let (i, j) = (k % nx, k / nx);
            let mut v = [usize::MAX; 4];
            if i > 0 {
                v[0] = k - 1;
            }
            if i + 1 < nx {
                v[1] = k + 1;
            }
            if j > 0 {
                v[2] = k - nx;
            }
            if j + 1 < ny {
                v[3] = k + nx;
            }
            v
        };
        // Unknowns: fluid nodes. Row k: sum over non-wall neighbours (u_k - u_nb) = 0.
        let mut diag = vec![0.0; n];
        let mut b = vec![0.0; n];
        for k in 0..n {
            if kinds[k] != NodeKind::Fluid {
                if let NodeKind::Dirichlet(v) = kinds[k] {
                    values[k] = v;
                }
                continue;
            }
            for nb in neighbours(k) {
                if nb == usize::MAX {
                    continue;
                }
                match kinds[nb] {
                    NodeKind::Wall => {}
                    NodeKind::Fluid => diag[k] += 1.0,
                    NodeKind::Dirichlet(v) => {
                        diag[k] += 1.0;
                        b[k] += v;
                    }
                }
            }
        }
        let apply = |u: &[f64], out: &mut [f64]| {
            for k in 0..n {
                if kinds[k] != NodeKind::Fluid {
                    out[k] = 0.0;
                    continue;
                }
                let mut s = diag[k] * u[k];
                for nb in neighbours(k) {
                    if nb != usize::MAX && kinds[nb] == NodeKind::Fluid {
                        s -= u[nb];
                    }
                }
                out[k] = s;
            }
        };
        // Preconditioned CG from u = 0 on the fluid nodes.
        let fluid = |k: usize| kinds[k] == NodeKind::Fluid && diag[k] > 0.0;
        let mut u = vec![0.0; n];
        let mut r = b.clone();
        let mut z: Vec<f64> = (0..n)
            .map(|k| if fluid(k) { r[k] / diag[k] } else { 0.0 })
            .collect();
        let mut p = z.clone();
        let mut ap = vec![0.0; n];
        let bnorm = b.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-300);
        let mut rz: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
        let mut iterations = 0;
        let mut residual = r.iter().map(|v| v * v).sum::<f64>().sqrt() / bnorm;
        while residual > tolerance && iterations < 20 * n {
            apply(&p, &mut ap);
            let pap: f64 = p.iter().zip(&ap).map(|(a, b)| a * b).sum();
            if pap <= 0.0 {
                break;
            }
            let alpha = rz / pap;
            for k in 0..n {
                u[k] += alpha * p[k];
                r[k] -= alpha * ap[k];
            }
            for k in 0..n {
                z[k] = if fluid(k) { r[k] / diag[k] } else { 0.0 };
            }
            let rz_new: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
            let beta = rz_new / rz;
            rz = rz_new;
            for k in 0..n {
                p[k] = z[k] + beta * p[k];
            }
            iterations += 1;
            residual = r.iter().map(|v| v * v).sum::<f64>().sqrt() / bnorm;
        }
        if residual.is_nan() || residual > tolerance {
            return Err(Error::invalid(format!(
                "grid Laplace solve did not converge (residual {residual:.2e} after {iterations} iterations)"
            )));
        }
        for k in 0..n {
            if kinds[k] == NodeKind::Fluid {
                values[k] = u[k];
            }
        }
        let in_domain = kinds.iter().map(|k| *k != NodeKind::Wall).collect();
        Ok(GridField {
            x0,
            y0,
            h,
            nx,
            ny,
            values,
            in_domain,
            iterations,
            residual,
        })
    }

    /// Bilinear interpolation at `x` over the domain nodes of the surrounding cell (wall nodes are
    /// left out and the weights renormalised; outside the grid the nearest edge value is used).
    pub fn at(&self, x: [f64; 2]) -> f64 {
        let fx = ((x[0] - self.x0) / self.h - 0.5).clamp(0.0, (self.nx - 1) as f64);
        let fy = ((x[1] - self.y0) / self.h - 0.5).clamp(0.0, (self.ny - 1) as f64);
        let i = (fx.floor() as usize).min(self.nx - 2);
        let j = (fy.floor() as usize).min(self.ny - 2);
        let (tx, ty) = (fx - i as f64, fy - j as f64);
        let mut acc = 0.0;
        let mut wsum = 0.0;
        for (di, dj, w) in [
            (0, 0, (1.0 - tx) * (1.0 - ty)),
            (1, 0, tx * (1.0 - ty)),
            (0, 1, (1.0 - tx) * ty),
            (1, 1, tx * ty),
        ] {
            let k = (j + dj) * self.nx + i + di;
            if self.in_domain[k] {
                acc += w * self.values[k];
                wsum += w;
            }
        }
        if wsum > 1e-12 {
            acc / wsum
        } else {
            // all four corners in a wall: the nearest domain node of the cell's neighbourhood
            let k = j * self.nx + i;
            self.values[k]
        }
    }

    /// Grid spacing.
    pub fn spacing(&self) -> f64 {
        self.h
    }
}

/// The concentration of the constricted channel: no-flux walls (including the bump), `C = 0` on the
/// end away from the source patch (`x = x_min` for a patch right of the bump, `x = x_max` for
/// [`ChannelGeometry::mirrored`](crate::stokes::ChannelGeometry::mirrored)), `C = 1` on the
/// source patch; grid spacing `H / 100`.
pub fn channel_concentration(g: &crate::stokes::ChannelGeometry) -> Result<GridField> {
    g.validate()?;
    let h = g.height / 100.0;
    let nx = ((g.x_max - g.x_min) / h).round() as usize;
    let ny = 100;
    let source_right = g.source[0] > 0.5 * (g.x_min + g.x_max);
    let kind = |p: [f64; 2]| {
        let (dx, dy) = (p[0] - g.source[0], p[1] - g.source[1]);
        if p[1] <= g.bottom(p[0]) {
            NodeKind::Wall
        } else if dx * dx + dy * dy <= g.source_radius * g.source_radius {
            NodeKind::Dirichlet(1.0)
        } else if (source_right && p[0] < g.x_min + h) || (!source_right && p[0] > g.x_max - h) {
            NodeKind::Dirichlet(0.0)
        } else {
            NodeKind::Fluid
        }
    };
    GridField::solve(g.x_min, 0.0, h, nx, ny, kind, 1e-10)
}

/// Channel concentrations kept for reuse (the walls never change; a few geometries at most).
static CHANNEL_FIELDS: std::sync::Mutex<
    Vec<(crate::stokes::ChannelGeometry, std::sync::Arc<GridField>)>,
> = std::sync::Mutex::new(Vec::new());

/// How many channel concentrations [`shared_channel_concentration`] keeps.
const CHANNEL_FIELDS_KEPT: usize = 8;

/// [`channel_concentration`], solved once per geometry in this process and shared (every trial and
/// training environment in the same channel reads the same field; a solve takes ~1-2 s).
pub fn shared_channel_concentration(
    g: &crate::stokes::ChannelGeometry,
) -> Result<std::sync::Arc<GridField>> {
    let cached = |g: &crate::stokes::ChannelGeometry| {
        let kept = CHANNEL_FIELDS.lock().unwrap_or_else(|e| e.into_inner());
        kept.iter().find(|(k, _)| k == g).map(|(_, f)| f.clone())
    };
    if let Some(f) = cached(g) {
        return Ok(f);
    }
    let f = std::sync::Arc::new(channel_concentration(g)?);
    let mut kept = CHANNEL_FIELDS.lock().unwrap_or_else(|e| e.into_inner());
    if !kept.iter().any(|(k, _)| k == g) {
        if kept.len() == CHANNEL_FIELDS_KEPT {
            kept.remove(0);
        }
        kept.push((*g, f.clone()));
    }
    Ok(f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_channel_is_linear() {
        // C = 0 on the first column, 1 on the last: C is linear in x between their centres.
        let (nx, ny, h) = (60, 12, 0.1);
        let f = GridField::solve(
            0.0,
            0.0,
            h,
            nx,
            ny,
            |p| {
                if p[0] < h {
                    NodeKind::Dirichlet(0.0)
                } else if p[0] > (nx - 1) as f64 * h {
                    NodeKind::Dirichlet(1.0)
                } else {
                    NodeKind::Fluid
                }
            },
            1e-12,
        )
        .unwrap();
        let (a, b) = (0.5 * h, (nx as f64 - 0.5) * h);
        for x in [0.7, 2.0, 3.33, 5.5] {
            for y in [0.1, 0.6, 1.1] {
                let c = f.at([x, y]);
                assert!((c - (x - a) / (b - a)).abs() < 1e-9, "{x} {y} {c}");
            }
        }
    }
}
