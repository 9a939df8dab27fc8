//! The wall guard of a swimmer: how far its body is from the walls, and moving a body that starts
//! too close off them.

use crate::math::Elementary;

use super::{Swimmer, WALL_MAX_SHIFT, WALL_MIN_CLEARANCE};

impl Swimmer {
    /// Smallest distance from the body (nodes and 8 points per link) to the walls, negative if a point
    /// is outside the fluid; exact below `reach`, otherwise at least `reach` (no walls: infinity).
    pub(super) fn wall_clearance(&mut self, reach: f64) -> f64 {
        let mut best = f64::INFINITY;
        self.for_guard_points(reach, |d, _| best = best.min(d));
        best
    }

    /// Calls `f(distance, normal)` for every point the wall guard checks (nodes and 8 points per
    /// link, at the current pose): the signed distance to the nearest wall (negative outside the
    /// fluid; exact below `reach`) and the wall normal there (into the fluid). No walls: no calls.
    pub(super) fn for_guard_points(&mut self, reach: f64, f: impl FnMut(f64, [f64; 2])) {
        if self.walls.is_none() {
            return;
        }
        self.rates.fill(0.0);
        self.fill_world_body();
        self.for_body_guard_points(reach, f);
    }

    /// [`Swimmer::for_guard_points`] of the body as `self.body` holds it.
    fn for_body_guard_points(&self, reach: f64, mut f: impl FnMut(f64, [f64; 2])) {
        let Some(w) = self.walls.as_deref() else {
            return;
        };
        let g = w.geometry();
        let l = self.body.link_length;
        for link in &self.body.links {
            for k in 0..=8 {
                let p = link.point(l * k as f64 / 8.0);
                let (d, n) = g.wall_distance(p, reach);
                f(if g.inside(p) { d } else { -d.abs() }, n);
            }
        }
    }

    /// Smallest clearance (as [`Swimmer::wall_clearance`] measures it, exact below `reach`) of the
    /// shapes this step samples and of its end shape, all placed at the start pose: with the rigid
    /// motion of the step bounded, whether the step can come within the steric force's reach.
    pub(super) fn path_clearance(&mut self, reach: f64) -> f64 {
        let mut best = f64::INFINITY;
        if self.walls.is_none() {
            return best;
        }
        let (o, a) = (self.state.origin, self.state.angle);
        for s in 0..self.samples_v.len() {
            self.fill_sample_body(s, o, a);
            self.for_body_guard_points(reach, |d, _| best = best.min(d));
        }
        self.rates.fill(0.0);
        let r = self.config.robot;
        r.fill_body(o, a, &self.theta_end, &self.rates, &mut self.body);
        self.for_body_guard_points(reach, |d, _| best = best.min(d));
        best
    }

    /// Whether a step near the walls has overshot the steric force, as the wall guard judges it:
    /// the centroid (at `before` when the step started) moved more than [`WALL_MAX_SHIFT`] (or is
    /// not a number), or a body point is nearer a wall than `floor`.
    pub(super) fn overshot(&mut self, before: [f64; 2], floor: f64) -> bool {
        let c = self.centroid_and_heading().0;
        beyond_shift(c, before) || self.wall_clearance(floor) < floor
    }

    /// Translates a body that is closer than [`WALL_MIN_CLEARANCE`] to the walls rigidly off them,
    /// along the mean wall normal of its points that are too close (weighted by how much too
    /// close), in up to 8 moves of at most [`WALL_MAX_SHIFT`]; returns the clearance after. A body
    /// squeezed between two walls may not fit: then it is left where the moves got it.
    pub(super) fn push_off_walls(&mut self) -> f64 {
        let target = WALL_MIN_CLEARANCE;
        for _ in 0..8 {
            let (mut dir, mut worst) = ([0.0f64; 2], f64::INFINITY);
            self.for_guard_points(target, |d, n| {
                if d < target {
                    dir[0] += (target - d) * n[0];
                    dir[1] += (target - d) * n[1];
                }
                worst = worst.min(d);
            });
            let norm = dir[0].dhypot(dir[1]);
            if worst >= target || norm == 0.0 {
                break;
            }
            let shift = (1.05 * (target - worst)).min(WALL_MAX_SHIFT) / norm;
            self.state.origin[0] += shift * dir[0];
            self.state.origin[1] += shift * dir[1];
        }
        self.wall_clearance(target)
    }
}

/// Whether `p` is farther than [`WALL_MAX_SHIFT`] from `before`, or not a number (a step that
/// made it so has overshot the steric force either way).
pub(super) fn beyond_shift(p: [f64; 2], before: [f64; 2]) -> bool {
    let d = (p[0] - before[0]).dhypot(p[1] - before[1]);
    d.is_nan() || d > WALL_MAX_SHIFT
}
