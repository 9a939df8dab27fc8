//! Fixed no-slip walls of the constricted channel (paper Fig. 6, Movies S12-S13).
//!
//! Geometry ([`ChannelGeometry`]): a channel `0 < y < H` whose bottom wall carries a cosine bump
//! `y = (H - d) (1 + cos(pi x / w)) / 2` for `|x| < w`, leaving a gap `d` under the top wall. The
//! paper's channel is `H = 2` (authors' code); the ameboid robot (diameter `L/pi`) uses the same channel
//! scaled by 1/2 so that its trips take a tractable time (the gap `d` is never scaled).
//!
//! Hydrodynamics ([`Walls`]): both walls are discretised with fixed regularized Stokeslets (blob size
//! equal to the local spacing, fine over the bump, coarse far from it) whose velocity is zero. The
//! walls never move, so the wall-wall block `A_ww` is inverted once per geometry. A body solve then
//! eliminates the wall forces: with `A_bw` (wall forces -> velocity at the body's force points) and
//! `A_wb` (body tractions -> velocity at the wall points), the body block becomes
//! `A_bb - A_bw A_ww^{-1} A_wb` and the wall forces are `f_w = -A_ww^{-1} A_wb f_b`, so the velocity at
//! every wall point vanishes to round-off. [`WallMethod`] chooses how: `Schur` forms that complement
//! with two GEMMs per solve (order `(2 N_w)^2 2 N_f`, ~40 MFlop; the reference), `Krylov` solves the
//! body system by GMRES with matvecs only, preconditioned by the free-space LU minus a kept earlier
//! wall correction, to relative residual 1e-10 (agreement with `Schur` < 5e-11, test
//! `gmres_wall_solve_matches_the_schur_complement`), and `Krylov32` (default) does the same with
//! the kept correction refreshed by single-precision GEMMs and the far part of the body-wall
//! coupling summed by a 3-point rule per force point (agreement with `Schur` < 1e-10 at the
//! closest approaches to every wall, test `single_precision_refresh_matches_the_schur_complement`;
//! cost: `chemoswim bench --scene constriction`, docs/channel.md).
//! The authors used a Blakelet image system for the flat bottom wall; here the flat parts are Stokeslets
//! too (simpler, same boundary condition).
//!
//! Steric repulsion ([`Steric`]): the force `F = a1 e^{-a2 d} / (1 - e^{-a2 d})` along the wall normal
//! on every node and force point closer than `cutoff` to a wall, with the authors' `a1 = 10`,
//! `a2 = 200` (per point, in the units of the solver: `mu = 1`, `L = 1`, hinge rate 1). The propulsive
//! and hinge forces per point are `O(0.005-0.05)`, so the force balances them at `d* = ln(a1/f)/a2 ~
//! 0.03`: the repulsion gives the links an effective thickness of ~0.03 L per side. The stiffness
//! where the body rests, `a2 F(d*) ~ a2 f`, does not depend on `a1` (a larger `a1` only moves `d*`
//! outwards), so the explicit integrator is as stable as with a weak force. (Up to commit ed51a27 the
//! default was `a1 = 0.05`, `d* ~ 0.005`, on the mistaken belief that `a1 = 10` was unstable; that thin
//! exclusion let the chain through `d = 0.2 L`.) The cutoff `0.08` is where the force has fallen to
//! `1e-6`. A step that would put a body point outside the
//! fluid is redone with finer substeps (the stiff force then acts in time), then with the hinges
//! stalled (rates scaled down to zero: the shape does not fit there), and undone only if even that
//! fails; a step that moves the centroid faster than the force can be resolved is treated the same
//! way (see `Swimmer::step`). So a robot can never pass through a wall, nor freeze against one.

use crate::math::Elementary;

use super::kernel::{stokeslet, INV_8PI};
use crate::error::{Error, Result};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::sync::Arc;

/// The channel with a cosine constriction, and where the chemotaxis scenario puts robot and source.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelGeometry {
    /// Channel height `H` (walls at `y = 0` and `y = H`).
    pub height: f64,
    /// Gap `d` between the bump's top and the top wall.
    pub gap: f64,
    /// Half-width `w` of the cosine bump (centred at `x = 0`).
    pub bump_half_width: f64,
    /// Left end of the walls (also the `C = 0` boundary of the concentration).
    pub x_min: f64,
    /// Right end of the walls.
    pub x_max: f64,
    /// Where the robot's centroid starts (left of the constriction).
    pub start: [f64; 2],
    /// Centre of the `C = 1` source patch (right of the constriction).
    pub source: [f64; 2],
    /// Radius of the source patch (also the success radius).
    pub source_radius: f64,
}

impl ChannelGeometry {
    /// The paper's channel (`H = 2`, bump half-width 1, walls over `-4 < x < 4`, start at (-2, 1), source
    /// patch of radius 0.3 at (2, 1)) with every length but the gap multiplied by `scale`.
    pub fn scaled(scale: f64, gap: f64) -> Self {
        let s = scale;
        ChannelGeometry {
            height: 2.0 * s,
            gap,
            bump_half_width: s,
            x_min: -4.0 * s,
            x_max: 4.0 * s,
            start: [-2.0 * s, s],
            source: [2.0 * s, s],
            source_radius: 0.3 * s,
        }
    }

    /// The same channel with the robot's start and the source patch swapped end for end (`x -> -x`;
    /// the walls are symmetric): where an experimenter moves the source once the robot has reached
    /// it, so that reset-free training sends the robot back through the constriction.
    pub fn mirrored(&self) -> Self {
        ChannelGeometry {
            x_min: -self.x_max,
            x_max: -self.x_min,
            start: [-self.start[0], self.start[1]],
            source: [-self.source[0], self.source[1]],
            ..*self
        }
    }

    /// Checks the numbers (`0 < d < H`, a bump inside the walls, ...).
    pub fn validate(&self) -> Result<()> {
        let all = [
            self.height,
            self.gap,
            self.bump_half_width,
            self.x_min,
            self.x_max,
            self.source_radius,
        ];
        crate::error::ensure_finite("channel", &all)?;
        if !(self.height > 0.0 && self.gap > 0.0 && self.gap <= self.height) {
            return Err(Error::invalid(format!(
                "channel gap must be in (0, {}] (got {})",
                self.height, self.gap
            )));
        }
        if !(self.bump_half_width > 0.0
            && self.x_min < -self.bump_half_width
            && self.x_max > self.bump_half_width
            && self.source_radius > 0.0)
        {
            return Err(Error::invalid(
                "channel: the bump must lie inside the walls",
            ));
        }
        Ok(())
    }

    /// Height of the bottom wall at `x`.
    #[inline]
    pub fn bottom(&self, x: f64) -> f64 {
        self.bottom_from_cos(x, (PI * x / self.bump_half_width).dcos())
    }

    /// Height of the bottom wall at `x`, given `cos(pi x / w)`.
    #[inline]
    fn bottom_from_cos(&self, x: f64, c: f64) -> f64 {
        if x.abs() < self.bump_half_width {
            0.5 * (self.height - self.gap) * (1.0 + c)
        } else {
            0.0
        }
    }

    /// Slope of the bottom wall at `x`.
    #[inline]
    fn bottom_slope(&self, x: f64) -> f64 {
        let w = self.bump_half_width;
        if x.abs() < w {
            -0.5 * (self.height - self.gap) * PI / w * (PI * x / w).dsin()
        } else {
            0.0
        }
    }

    /// Largest `|slope|` of the bottom wall over `a <= x <= b`: `A |sin(pi x / w)|` over the part
    /// of the window on the bump, where `|sin|` rises from each zero to the peak at `x = +-w/2`
    /// (so the largest value is a peak inside the window, or one of its ends).
    fn largest_slope(&self, a: f64, b: f64) -> f64 {
        let w = self.bump_half_width;
        let (lo, hi) = (a.max(-w), b.min(w));
        if lo > hi {
            return 0.0;
        }
        let amplitude = 0.5 * (self.height - self.gap) * PI / w;
        let peak = (lo..=hi).contains(&(0.5 * w)) || (lo..=hi).contains(&(-0.5 * w));
        let sine = |x: f64| (PI * x / w).dsin().abs();
        amplitude * if peak { 1.0 } else { sine(lo).max(sine(hi)) }
    }

    /// Whether `p` is in the fluid (strictly between the walls).
    #[inline]
    pub fn inside(&self, p: [f64; 2]) -> bool {
        p[1] < self.height && p[1] > self.bottom(p[0])
    }

    /// Distance from `p` to the nearest wall and the wall normal there (pointing into the fluid),
    /// exact when the distance is below `cutoff` (otherwise an upper bound, normal unspecified).
    pub fn wall_distance(&self, p: [f64; 2], cutoff: f64) -> (f64, [f64; 2]) {
        let top = self.height - p[1];
        let mut best = (top, [0.0, -1.0]);
        // bottom: the vertical distance bounds the distance; a nearer point is within `cutoff` in x
        let vert = p[1] - self.bottom(p[0]);
        let n_at = |x: f64| {
            let s = self.bottom_slope(x);
            let k = 1.0 / (1.0 + s * s).sqrt();
            [-s * k, k]
        };
        if vert < best.0 {
            best = (vert, n_at(p[0]));
        }
        // Over the search window `p[0] +- cutoff` the bottom is Lipschitz with constant `s` (its
        // largest slope there), so it is at least `vert / sqrt(1 + s^2)` away. The search below
        // measures chords of the bump, at most `h^2 k / 8` inside it (`h` the chord, `k` the
        // largest curvature): when even the lower bound less that is `cutoff` or more, the search
        // could not return a distance below `cutoff`, and it is skipped (the same distances below
        // `cutoff`, the same decisions above it).
        let (m, w) = (40, self.bump_half_width);
        let curvature = 0.5 * (self.height - self.gap) * (PI / w).powi(2);
        let chord_gap = (2.0 * cutoff / m as f64).powi(2) * curvature / 8.0;
        let s = self.largest_slope(p[0] - cutoff, p[0] + cutoff);
        let far_above = vert / (1.0 + s * s).sqrt() >= cutoff + chord_gap;
        if p[0].abs() < w + cutoff && vert > 0.0 && !far_above {
            // the nearest point of the bottom is no farther than `vert`, so within `vert` in x: the
            // chords wholly outside `p[0] +- vert` cannot beat it and are not measured
            let h = 2.0 * cutoff / m as f64;
            let reach = vert.min(cutoff);
            let skip = (((cutoff - reach) / h).floor() as usize).min(m);
            let mut xa = p[0] - cutoff;
            for _ in 0..skip {
                xa += h;
            }
            // the bump's heights at the chords' ends by rotating `(cos, sin)` of `pi x / w` one
            // chord at a time (two `sin_cos` per search instead of one `cos` per chord)
            let k = PI / w;
            let (mut sn, mut cs) = (k * xa).dsin_cos();
            let (sh, ch) = (k * h).dsin_cos();
            let mut ya = self.bottom_from_cos(xa, cs);
            for _ in skip..m - skip {
                let xb = xa + h;
                (sn, cs) = (sn * ch + cs * sh, cs * ch - sn * sh);
                let yb = self.bottom_from_cos(xb, cs);
                let (ex, ey) = (xb - xa, yb - ya);
                let t =
                    (((p[0] - xa) * ex + (p[1] - ya) * ey) / (ex * ex + ey * ey)).clamp(0.0, 1.0);
                let (qx, qy) = (xa + t * ex, ya + t * ey);
                let d = ((p[0] - qx).powi(2) + (p[1] - qy).powi(2)).sqrt();
                if d < best.0 {
                    best = (d, n_at(qx));
                }
                xa = xb;
                ya = yb;
            }
        }
        if !self.inside(p) {
            best.0 = -best.0.abs();
        }
        best
    }

    /// The two walls as polylines to draw (top wall, then the bottom wall with the bump).
    pub fn polylines(&self) -> Vec<Vec<[f64; 2]>> {
        let top = vec![[self.x_min, self.height], [self.x_max, self.height]];
        let n = 400;
        let bottom = (0..=n)
            .map(|i| {
                let x = self.x_min + (self.x_max - self.x_min) * i as f64 / n as f64;
                [x, self.bottom(x)]
            })
            .collect();
        vec![top, bottom]
    }
}

/// Steric wall repulsion `F = a1 e^{-a2 d} / (1 - e^{-a2 d})` along the normal for `d < cutoff`
/// (default: the authors' `a1 = 10`, `a2 = 200`, cut off at `0.08` where `F = 1e-6`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Steric {
    /// `a1` (force per point).
    pub strength: f64,
    /// `a2` (inverse decay length).
    pub decay: f64,
    /// Range beyond which the force is zero.
    pub cutoff: f64,
}

impl Default for Steric {
    fn default() -> Self {
        Steric {
            strength: 10.0,
            decay: 200.0,
            cutoff: 0.08,
        }
    }
}

impl Steric {
    /// Magnitude at distance `d` (the force of `d -> 0`, capped at `d = 1e-4`, inside the wall).
    #[inline]
    pub fn magnitude(&self, d: f64) -> f64 {
        if d >= self.cutoff {
            return 0.0;
        }
        let e = (-self.decay * d.max(1e-4)).dexp();
        self.strength * e / (1.0 - e)
    }
}

/// How a body solve eliminates the wall forces (both exact; see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WallMethod {
    /// Form the Schur complement `A_bb - A_bw A_ww^{-1} A_wb` (two GEMMs, ~40 MFlop) and LU it:
    /// exact to round-off, the reference.
    Schur,
    /// GMRES on the body system, right-preconditioned by the LU of the free-space body matrix minus
    /// the wall correction `A_bw A_ww^{-1} A_wb` of an earlier solve (the wall correction changes
    /// slowly as the body moves, unlike the body's own near-singular block): one iteration is a
    /// matvec with `A_wb`, the precomputed `A_ww^{-1}` and `A_bw` (~0.4 MFlop). Stops at relative
    /// residual `tolerance` (falls back to the Schur complement if it cannot get there). A solve
    /// that follows one that needed more than `refresh_after` iterations (or the first solve) forms
    /// the Schur complement and keeps its wall correction for the next solves.
    Krylov {
        /// Relative residual of the body system at which GMRES stops.
        tolerance: f64,
        /// Iterations above which the next solve refreshes the preconditioner.
        refresh_after: usize,
    },
    /// [`WallMethod::Krylov`] with a cheaper refresh: the preconditioner's wall correction is formed
    /// with single-precision GEMMs from a single-precision copy of `A_ww^{-1}` (half its 2.4 MB of
    /// memory traffic, twice the flop rate), and every solve, a refreshing one included, is a GMRES
    /// solve of the double-precision system to `tolerance`. The preconditioner only steers GMRES,
    /// so its rounding (~1e-7 relative) costs no accuracy; the result agrees with
    /// [`WallMethod::Schur`] as closely as the Krylov method's (test
    /// `single_precision_refresh_matches_the_schur_complement`).
    Krylov32 {
        /// Relative residual of the body system at which GMRES stops.
        tolerance: f64,
        /// Iterations above which the next solve refreshes the preconditioner.
        refresh_after: usize,
        /// With `Some(r)`, the velocity a force point's group of quadrature points induces at a
        /// wall point `r` or more from the group's centre is summed by a 3-point rule exact to
        /// degree 5 in the arclength instead of over its `n_q / n_f` points (`centres` layout
        /// only): at `r = 0.2` within 2e-9 of the group sum, ~3 times fewer kernel evaluations
        /// for the coupling. `None` (or `r` not positive and finite): every group in full.
        #[serde(default)]
        far_groups: Option<f64>,
    },
}

impl Default for WallMethod {
    fn default() -> Self {
        WallMethod::Krylov32 {
            tolerance: 1e-10,
            refresh_after: 6,
            far_groups: Some(0.2),
        }
    }
}

/// The channel walls as fixed regularized Stokeslets, with the inverse of their mutual block.
#[derive(Debug, Clone)]
pub struct Walls {
    geometry: ChannelGeometry,
    /// Steric repulsion parameters.
    pub steric: Steric,
    /// How body solves eliminate the wall forces.
    pub method: WallMethod,
    points: Vec<[f64; 2]>,
    eps2: Vec<f64>,
    /// `A_ww^{-1}` (order `2 N_w`, unknowns interleaved `x, y` per point), shared with the solvers'
    /// scratch so that a Krylov solve can apply it after the assembly.
    inverse: Arc<DMatrix<f64>>,
    /// `A_ww^{-1}` rounded to single precision (the preconditioner of [`WallMethod::Krylov32`]).
    inverse32: Arc<DMatrix<f32>>,
}

impl Walls {
    /// Walls of `geometry` with spacing `fine` over the bump (and `H/2` either side of it), growing
    /// linearly to `coarse` one channel height further out.
    pub fn new(geometry: ChannelGeometry, fine: f64, coarse: f64) -> Result<Self> {
        geometry.validate()?;
        if !(fine > 0.0 && coarse >= fine) {
            return Err(Error::invalid(
                "wall spacing must satisfy 0 < fine <= coarse",
            ));
        }
        let g = geometry;
        let spacing = |x: f64| {
            let t = ((x.abs() - g.bump_half_width - 0.5 * g.height) / g.height).clamp(0.0, 1.0);
            fine + (coarse - fine) * t
        };
        let mut points = Vec::new();
        let mut eps = Vec::new();
        // top wall
        let mut x = g.x_min;
        while x <= g.x_max + 1e-12 {
            let s = spacing(x);
            points.push([x, g.height]);
            eps.push(s);
            x += s;
        }
        // bottom wall, marching in arclength
        let mut x = g.x_min;
        while x <= g.x_max + 1e-12 {
            let s = spacing(x);
            points.push([x, g.bottom(x)]);
            eps.push(s);
            let m = g.bottom_slope(x);
            // a half step to evaluate the slope at the middle of the step
            let xm = x + 0.5 * s / (1.0 + m * m).sqrt();
            let mm = g.bottom_slope(xm);
            x += s / (1.0 + mm * mm).sqrt();
        }
        let nw = points.len();
        let mut a = DMatrix::<f64>::zeros(2 * nw, 2 * nw);
        for i in 0..nw {
            for j in 0..nw {
                let s = stokeslet(
                    points[i][0] - points[j][0],
                    points[i][1] - points[j][1],
                    eps[j] * eps[j],
                );
                a[(2 * i, 2 * j)] = s[0] * INV_8PI;
                a[(2 * i, 2 * j + 1)] = s[1] * INV_8PI;
                a[(2 * i + 1, 2 * j)] = s[1] * INV_8PI;
                a[(2 * i + 1, 2 * j + 1)] = s[2] * INV_8PI;
            }
        }
        let inverse = a
            .lu()
            .try_inverse()
            .ok_or_else(|| Error::Singular("the wall-wall Stokeslet block is singular".into()))?;
        Ok(Walls {
            geometry,
            steric: Steric::default(),
            method: WallMethod::default(),
            points,
            eps2: eps.iter().map(|e| e * e).collect(),
            inverse32: Arc::new(inverse.map(|v| v as f32)),
            inverse: Arc::new(inverse),
        })
    }

    /// The default walls of `geometry`: spacing `0.025 H` over the bump, `0.1 H` far from it
    /// (about 230 points for any gap).
    pub fn for_channel(geometry: ChannelGeometry) -> Result<Self> {
        let h = geometry.height;
        Self::new(geometry, 0.025 * h, 0.1 * h)
    }

    /// The geometry.
    pub fn geometry(&self) -> &ChannelGeometry {
        &self.geometry
    }

    /// The wall Stokeslet positions.
    pub fn points(&self) -> &[[f64; 2]] {
        &self.points
    }

    /// Squared blob size of every wall Stokeslet.
    pub fn eps2(&self) -> &[f64] {
        &self.eps2
    }

    /// `A_ww^{-1}`.
    pub fn inverse(&self) -> &DMatrix<f64> {
        &self.inverse
    }

    pub(crate) fn shared_inverse(&self) -> Arc<DMatrix<f64>> {
        self.inverse.clone()
    }

    /// `A_ww^{-1}` in single precision.
    pub(crate) fn inverse32(&self) -> &DMatrix<f32> {
        &self.inverse32
    }

    /// Velocity at `x` induced by wall forces `forces` (one per wall point, force on the fluid).
    pub fn velocity_at(&self, x: [f64; 2], forces: &[[f64; 2]]) -> [f64; 2] {
        let mut u = [0.0; 2];
        for ((p, f), e2) in self.points.iter().zip(forces).zip(&self.eps2) {
            let s = stokeslet(x[0] - p[0], x[1] - p[1], *e2);
            u[0] += s[0] * f[0] + s[1] * f[1];
            u[1] += s[1] * f[0] + s[2] * f[1];
        }
        [u[0] * INV_8PI, u[1] * INV_8PI]
    }

    /// Adds the steric force of the walls on the body point `p` to `force` and its torque about `o`
    /// to `torque`; returns the distance to the nearest wall.
    #[inline]
    pub fn add_steric(
        &self,
        p: [f64; 2],
        o: [f64; 2],
        force: &mut [f64; 2],
        torque: &mut f64,
    ) -> f64 {
        let (d, n) = self.geometry.wall_distance(p, self.steric.cutoff);
        let m = self.steric.magnitude(d);
        if m > 0.0 {
            let f = [m * n[0], m * n[1]];
            force[0] += f[0];
            force[1] += f[1];
            *torque += (p[0] - o[0]) * f[1] - (p[1] - o[1]) * f[0];
        }
        d
    }
}

/// Scratch of the wall elimination, owned by the solver (allocated on the first solve with walls).
#[derive(Debug, Clone)]
pub(crate) struct WallScratch {
    /// `A_wb^T` (order `2 N_f x 2 N_w`, so that a wall point's entries are contiguous).
    pub awb_t: DMatrix<f64>,
    /// Schur: `A_wb`.
    pub awb: DMatrix<f64>,
    pub abw: DMatrix<f64>,
    /// Force point coordinates, structure-of-arrays.
    pub fpx: Vec<f64>,
    pub fpy: Vec<f64>,
    /// Schur: `A_ww^{-1} A_wb` (also gives the wall forces).
    pub t: DMatrix<f64>,
    /// Schur: `A_bw A_ww^{-1} A_wb`.
    pub corr: DMatrix<f64>,
    pub forces: Vec<[f64; 2]>,
    /// Krylov: `A_ww^{-1}` of the walls of the last assembly, and matvec buffers.
    pub inverse: Option<Arc<DMatrix<f64>>>,
    pub wall_a: Vec<f64>,
    pub wall_b: Vec<f64>,
    pub body: Vec<f64>,
    pub rhs: Vec<f64>,
    pub gmres: crate::linalg::Gmres,
    /// `A_ww^{-1} A_wb (P^{-1} v_j)_f` of every GMRES iteration `j` (for the wall forces).
    pub history: Vec<f64>,
    /// Krylov: the assembled free-space body matrix (row-major; the solver's LU holds `K - E_0`).
    pub free: Vec<f64>,
    /// Whether `corr` holds the wall correction of an earlier solve with these walls.
    pub has_reference: bool,
    /// GMRES iterations of the last Krylov solve.
    pub last_iterations: usize,
    /// Krylov32: `A_wb`, `A_bw`, `A_ww^{-1} A_wb` and the wall correction in single precision
    /// (allocated by the first single-precision refresh).
    pub single: Option<Box<SingleScratch>>,
    /// Krylov32 with far groups: the 3-point rule's nodes of every force point's group.
    pub far_x: Vec<f64>,
    pub far_y: Vec<f64>,
}

/// Single-precision GEMM buffers of a [`WallMethod::Krylov32`] refresh.
#[derive(Debug, Clone)]
pub(crate) struct SingleScratch {
    pub awb: DMatrix<f32>,
    pub abw: DMatrix<f32>,
    pub t: DMatrix<f32>,
    pub corr: DMatrix<f32>,
}

impl WallScratch {
    pub fn new(nw: usize, nfp: usize) -> Self {
        WallScratch {
            awb_t: DMatrix::zeros(2 * nfp, 2 * nw),
            awb: DMatrix::zeros(2 * nw, 2 * nfp),
            fpx: vec![0.0; nfp],
            fpy: vec![0.0; nfp],
            abw: DMatrix::zeros(2 * nfp, 2 * nw),
            t: DMatrix::zeros(2 * nw, 2 * nfp),
            corr: DMatrix::zeros(2 * nfp, 2 * nfp),
            forces: vec![[0.0; 2]; nw],
            inverse: None,
            wall_a: vec![0.0; 2 * nw],
            wall_b: vec![0.0; 2 * nw],
            body: vec![0.0; 2 * nfp + 3],
            rhs: vec![0.0; 2 * nfp + 3],
            gmres: crate::linalg::Gmres::new(2 * nfp + 3),
            history: vec![0.0; (2 * nfp + 3) * 2 * nw],
            free: Vec::with_capacity((2 * nfp + 3) * (2 * nfp + 3)),
            has_reference: false,
            last_iterations: 0,
            single: None,
            far_x: Vec::new(),
            far_y: Vec::new(),
        }
    }

    pub fn fits(&self, nw: usize, nfp: usize) -> bool {
        self.forces.len() == nw && self.corr.nrows() == 2 * nfp
    }
}

/// `out = m v` for a column-major `m` (as nalgebra stores it), `out` of length `m.nrows()`.
pub(crate) fn matvec(m: &DMatrix<f64>, v: &[f64], out: &mut [f64]) {
    matvec_dispatch(m, v, out, false)
}

/// `out = m^T v` for a column-major `m`, `out` of length `m.ncols()`.
pub(crate) fn matvec_t(m: &DMatrix<f64>, v: &[f64], out: &mut [f64]) {
    matvec_dispatch(m, v, out, true)
}

/// On x86-64 CPUs with AVX2 a copy compiled for AVX2 is used (same IEEE operations, same results).
fn matvec_dispatch(m: &DMatrix<f64>, v: &[f64], out: &mut [f64], transpose: bool) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            unsafe { matvec_avx2(m, v, out, transpose) };
            return;
        }
    }
    matvec_impl(m, v, out, transpose)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn matvec_avx2(m: &DMatrix<f64>, v: &[f64], out: &mut [f64], transpose: bool) {
    matvec_impl(m, v, out, transpose)
}

#[inline(always)]
fn matvec_impl(m: &DMatrix<f64>, v: &[f64], out: &mut [f64], transpose: bool) {
    let rows = m.nrows();
    let cols = m.as_slice().chunks_exact(rows);
    if transpose {
        let v = &v[..rows];
        for (o, col) in out.iter_mut().zip(cols) {
            // four partial sums so that the reduction vectorises
            let mut acc = [0.0; 4];
            let (c4, v4) = (col.chunks_exact(4), v.chunks_exact(4));
            let (cr, vr) = (c4.remainder(), v4.remainder());
            for (a, b) in c4.zip(v4) {
                for k in 0..4 {
                    acc[k] += a[k] * b[k];
                }
            }
            let tail: f64 = cr.iter().zip(vr).map(|(a, b)| a * b).sum();
            *o = (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail;
        }
    } else {
        let out = &mut out[..rows];
        out.fill(0.0);
        for (col, &x) in cols.zip(v) {
            for (o, a) in out.iter_mut().zip(col) {
                *o += a * x;
            }
        }
    }
}
