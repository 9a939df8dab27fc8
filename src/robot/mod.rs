//! The two articulated robots: the flagellar chain and the ameboid ring (docs/model.md section 2).
//!
//! A [`Robot`] is a description (topology, number of hinges, admissible angle box); the state
//! (position, orientation, joint angles) lives in the dynamics layer's `SwimmerState`. Both robots are
//! made of equal straight links whose orientations `psi` follow from a frame angle (`psi_0` for the
//! chain, `phi` for the ring) and the joint angles `theta`; everything the Stokes solver needs is
//! produced by [`Robot::fill_body`].

pub mod chain;
pub(crate) mod geometry;
pub mod ring;

use crate::error::{ensure_finite, Error, Result};
use crate::stokes::{Link, LinkBody};
use geometry::{e, e_perp};
use serde::{Deserialize, Serialize};

/// Largest number of hinges accepted (the solve grows as the cube of it).
pub const MAX_HINGES: usize = 200;

/// The robot's link topology.
#[cfg_attr(not(target_arch = "wasm32"), derive(clap::ValueEnum))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Topology {
    /// An open chain of `N + 1` links (a generalised Purcell swimmer).
    #[cfg_attr(
        not(target_arch = "wasm32"),
        value(help = "an open chain of N + 1 links")
    )]
    Flagellar,
    /// A closed ring of `N` links (an equilateral polygon).
    #[cfg_attr(not(target_arch = "wasm32"), value(help = "a closed ring of N links"))]
    Ameboid,
}

impl Topology {
    /// Parses `"flagellar"` or `"ameboid"`.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "flagellar" => Ok(Topology::Flagellar),
            "ameboid" => Ok(Topology::Ameboid),
            other => Err(Error::invalid(format!(
                "unknown robot \"{other}\" (expected \"flagellar\" or \"ameboid\")"
            ))),
        }
    }

    /// Hinges of the paper's robot of this topology (the gallery's, the shipped policies'): the
    /// chain N = 9, the ring N = 20.
    pub fn paper_hinges(self) -> usize {
        match self {
            Topology::Flagellar => 9,
            Topology::Ameboid => 20,
        }
    }

    /// The lowercase name.
    pub fn name(self) -> &'static str {
        match self {
            Topology::Flagellar => "flagellar",
            Topology::Ameboid => "ameboid",
        }
    }
}

/// Which admissible box the joint angles live in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AngleBox {
    /// Symmetric `[-theta_hat, theta_hat]^N` (chain propulsion, the ring).
    Symmetric,
    /// Asymmetric `[-theta_hat/2, theta_hat]^N` (chain reorientation).
    Reorientation,
    /// The mirror image `[-theta_hat, theta_hat/2]^N` (where the mirrored turning primitives run).
    ReorientationMirrored,
    /// Ring only: every hinge (exterior) angle within `theta_hat` of the regular polygon's,
    /// `|theta_i - theta_{i-1}| <= theta_hat` (cyclic), the authors' reading of the paper's bound
    /// (docs/model.md section 2). The link deviations `theta_i` themselves are not bounded.
    Hinges,
}

/// Which angles of the ring are boxed (docs/model.md section 2): the hinge angles `beta_i = 2 pi/N
/// + theta_i - theta_{i-1}` (`hinge`, the authors' and the default) or the link-orientation
/// deviations `theta_i` (`link`, the option). A policy trained under the hinge box observes the
/// hinge deviations `beta_i - 2 pi/N` ([`Robot::observe`]).
#[cfg_attr(not(target_arch = "wasm32"), derive(clap::ValueEnum))]
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RingBox {
    /// `|theta_i| <= pi/3`: the link deviations from the regular polygon (the option).
    #[cfg_attr(
        not(target_arch = "wasm32"),
        value(help = "|theta_i| <= pi/3, the link deviations")
    )]
    Link,
    /// `|beta_i - 2 pi/N| <= pi/3`: the hinge angles (the authors', the default).
    #[default]
    #[cfg_attr(
        not(target_arch = "wasm32"),
        value(help = "|beta_i - 2 pi/N| <= pi/3, the hinge angles (the authors', the default)")
    )]
    Hinge,
}

impl RingBox {
    /// The ring's [`AngleBox`].
    pub fn angle_box(self) -> AngleBox {
        match self {
            RingBox::Link => AngleBox::Symmetric,
            RingBox::Hinge => AngleBox::Hinges,
        }
    }

    /// The name (`"link"`, `"hinge"`).
    pub fn name(self) -> &'static str {
        match self {
            RingBox::Link => "link",
            RingBox::Hinge => "hinge",
        }
    }

    /// Parses [`RingBox::name`].
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "link" => Ok(RingBox::Link),
            "hinge" => Ok(RingBox::Hinge),
            other => Err(Error::invalid(format!(
                "unknown ring box \"{other}\" (expected \"link\" or \"hinge\")"
            ))),
        }
    }

    /// The ring box of an [`AngleBox`]: [`RingBox::Hinge`] for [`AngleBox::Hinges`], else
    /// [`RingBox::Link`] (the chain's boxes among them).
    pub fn of(angle_box: AngleBox) -> Self {
        match angle_box {
            AngleBox::Hinges => RingBox::Hinge,
            _ => RingBox::Link,
        }
    }

    /// This box for a robot of `topology`: refused for the chain, whose boxes follow its
    /// primitives (`--ring-box` is the ameboid robot's).
    pub fn for_robot(self, topology: Topology) -> Result<Self> {
        match topology {
            Topology::Ameboid => Ok(self),
            Topology::Flagellar => Err(Error::invalid(
                "--ring-box is the ameboid robot's (the chain's boxes follow its primitives)",
            )),
        }
    }
}

impl std::fmt::Display for RingBox {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What holds still during one control step under the dynamics' `AtBound::Hold`: hinges at
/// their box stops (`held`, empty: none) and, for the ring, vertex pairs at their minimum spacing
/// (`pairs`, `(i, j)` with `i < j`), which keep their distance; under the ring's hinge box, hinges
/// at their stops keep their hinge angle (`angles`: hinge `i` moves links `i - 1` and `i` alike).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Stops {
    /// Per hinge: held at its stop.
    pub held: Vec<bool>,
    /// Ring vertex pairs held at their distance.
    pub pairs: Vec<(usize, usize)>,
    /// Ring hinges (hinge box) whose angle `theta_i - theta_{i-1}` holds.
    pub angles: Vec<usize>,
}

impl Stops {
    /// Only hinges held.
    pub fn hinges(held: Vec<bool>) -> Self {
        Stops {
            held,
            ..Stops::default()
        }
    }

    /// Whether hinge `i` is held.
    pub fn is_held(&self, i: usize) -> bool {
        self.held.get(i).copied().unwrap_or(false)
    }

    /// Releases everything (keeps `n` hinge slots).
    pub fn clear(&mut self, n: usize) {
        self.held.clear();
        self.held.resize(n, false);
        self.pairs.clear();
        self.angles.clear();
    }

    /// Number of held hinges (held links and held hinge angles).
    pub fn held_count(&self) -> usize {
        self.held.iter().filter(|h| **h).count() + self.angles.len()
    }
}

/// [`Robot::observe`] for a robot in the box `angle_box`.
pub fn observe(angle_box: AngleBox, theta: &[f64], out: &mut [f64]) {
    let n = theta.len();
    match angle_box {
        AngleBox::Hinges => {
            for (i, o) in out.iter_mut().enumerate().take(n) {
                *o = theta[i] - theta[(i + n - 1) % n];
            }
        }
        _ => out.copy_from_slice(theta),
    }
}

/// A robot description.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Robot {
    /// Chain or ring.
    pub topology: Topology,
    /// Number of hinges `N`.
    pub hinges: usize,
    /// The admissible box of the joint angles.
    pub angle_box: AngleBox,
    /// The chain's `theta_hat` as a fraction of `2 pi/(N+1)` (default 1, not written out): a
    /// robot with a smaller stroke, every box shrunk alike ([`Robot::with_box_scale`]; the ring's
    /// is always 1).
    #[serde(default = "unit_scale", skip_serializing_if = "is_unit_scale")]
    pub box_scale: f64,
}

fn unit_scale() -> f64 {
    1.0
}

fn is_unit_scale(s: &f64) -> bool {
    *s == 1.0
}

/// Smallest [`Robot::box_scale`]: below it the stroke is too small to swim in a run's time.
pub const MIN_BOX_SCALE: f64 = 0.05;

/// `scale` if it is a [`Robot::box_scale`] (finite, in [[`MIN_BOX_SCALE`], 1]).
pub fn check_box_scale(scale: f64) -> Result<f64> {
    if scale.is_finite() && (MIN_BOX_SCALE..=1.0).contains(&scale) {
        Ok(scale)
    } else {
        Err(Error::invalid(format!(
            "box_scale must be in [{MIN_BOX_SCALE}, 1] (got {scale})"
        )))
    }
}

impl Robot {
    /// A flagellar chain with `n >= 2` hinges and the symmetric (propulsion) box.
    pub fn flagellar(n: usize) -> Result<Self> {
        Self::new(Topology::Flagellar, n, AngleBox::Symmetric)
    }

    /// An ameboid ring with `n >= 3` hinges and the default hinge box ([`RingBox::Hinge`]).
    pub fn ameboid(n: usize) -> Result<Self> {
        Self::new(Topology::Ameboid, n, RingBox::default().angle_box())
    }

    /// A robot of the given topology, checking `N` and the box.
    pub fn new(topology: Topology, hinges: usize, angle_box: AngleBox) -> Result<Self> {
        let min = match topology {
            Topology::Flagellar => 2,
            Topology::Ameboid => 3,
        };
        if hinges < min || hinges > MAX_HINGES {
            return Err(Error::invalid(format!(
                "a {} robot needs between {min} and {MAX_HINGES} hinges (got {hinges})",
                topology.name()
            )));
        }
        match (topology, angle_box) {
            (Topology::Ameboid, AngleBox::Symmetric | AngleBox::Hinges)
            | (Topology::Flagellar, AngleBox::Symmetric)
            | (Topology::Flagellar, AngleBox::Reorientation)
            | (Topology::Flagellar, AngleBox::ReorientationMirrored) => {}
            (Topology::Ameboid, _) => {
                return Err(Error::invalid(
                    "the ameboid robot has the symmetric (link) or the hinge angle box",
                ))
            }
            (Topology::Flagellar, AngleBox::Hinges) => {
                return Err(Error::invalid(
                    "the hinge angle box is the ameboid robot's (the chain's joint angles are its hinge angles)",
                ))
            }
        }
        Ok(Robot {
            topology,
            hinges,
            angle_box,
            box_scale: 1.0,
        })
    }

    /// The same robot with another admissible box (chain only), its [`Robot::box_scale`] kept.
    pub fn with_box(self, angle_box: AngleBox) -> Result<Self> {
        Self::new(self.topology, self.hinges, angle_box)?.with_box_scale(self.box_scale)
    }

    /// The same robot with the chain's `theta_hat` scaled by `scale`, in
    /// [[`MIN_BOX_SCALE`], 1]: every box of the chain (propulsion and reorientation alike) shrinks
    /// by that factor, a robot with a smaller stroke (lab/slow-gait/: at 0.4 the chain swims at the
    /// paper's 0.017). The ring takes 1 only.
    pub fn with_box_scale(mut self, scale: f64) -> Result<Self> {
        check_box_scale(scale)?;
        if self.topology == Topology::Ameboid && scale != 1.0 {
            return Err(Error::invalid(
                "box_scale is the chain's (the ring's box is set by ring_box)",
            ));
        }
        self.box_scale = scale;
        Ok(self)
    }

    /// Number of links: `N + 1` (chain) or `N` (ring).
    pub fn links(&self) -> usize {
        match self.topology {
            Topology::Flagellar => self.hinges + 1,
            Topology::Ameboid => self.hinges,
        }
    }

    /// Link length `l = L / links` with `L = 1`.
    pub fn link_length(&self) -> f64 {
        1.0 / self.links() as f64
    }

    /// Number of nodes reported: `N + 2` (chain, tips included) or `N` (ring).
    pub fn nodes(&self) -> usize {
        match self.topology {
            Topology::Flagellar => self.hinges + 2,
            Topology::Ameboid => self.hinges,
        }
    }

    /// `theta_hat`: `2 pi/(N+1)` times [`Robot::box_scale`] (chain) or `pi/3` (ring).
    pub fn theta_hat(&self) -> f64 {
        match self.topology {
            Topology::Flagellar => {
                self.box_scale * 2.0 * std::f64::consts::PI / (self.hinges + 1) as f64
            }
            Topology::Ameboid => std::f64::consts::PI / 3.0,
        }
    }

    /// Lower and upper bound of every boxed angle (the joint angles; under [`AngleBox::Hinges`]
    /// the hinge deviations `theta_i - theta_{i-1}`, which is also what the robot observes).
    pub fn bounds(&self) -> (f64, f64) {
        let t = self.theta_hat();
        match self.angle_box {
            AngleBox::Symmetric | AngleBox::Hinges => (-t, t),
            AngleBox::Reorientation => (-t / 2.0, t),
            AngleBox::ReorientationMirrored => (-t, t / 2.0),
        }
    }

    /// Checks that `theta` has length `N` and finite entries.
    pub fn check_angles(&self, what: &str, theta: &[f64]) -> Result<()> {
        if theta.len() != self.hinges {
            return Err(Error::invalid(format!(
                "{what} has {} entries but the robot has {} hinges",
                theta.len(),
                self.hinges
            )));
        }
        ensure_finite(what, theta)
    }

    /// What a policy observes at joint angles `theta` (`out` of length `N`): the joint angles, or
    /// under [`AngleBox::Hinges`] the hinge deviations `theta_i - theta_{i-1}` (cyclic), the
    /// hinge angles' distance from the regular polygon's: what a hinge senses of itself, and
    /// unchanged by the uniform mode `theta_i + c` (a rotation of the whole ring).
    pub fn observe(&self, theta: &[f64], out: &mut [f64]) {
        observe(self.angle_box, theta, out);
    }

    /// Link orientations `psi` for frame angle `angle0` and joint angles `theta`.
    pub fn link_orientations(&self, angle0: f64, theta: &[f64], psi: &mut [f64]) {
        match self.topology {
            Topology::Flagellar => chain::orientations(angle0, theta, psi),
            Topology::Ameboid => ring::orientations(angle0, theta, psi),
        }
    }

    /// Deformation angular rates of the links for hinge rates `rates`.
    pub fn link_rates(&self, rates: &[f64], out: &mut [f64]) {
        match self.topology {
            Topology::Flagellar => chain::link_rates(rates, out),
            Topology::Ameboid => out.copy_from_slice(rates),
        }
    }

    /// Hinge rates `Omega = B a` for action `a` at shape `theta` (`Omega_hat = 1`): the identity for
    /// the chain, the closure-preserving projection `(I - C^+ C) a` for the ring. What `stops` holds
    /// stays still (hinges: `Omega_i = 0`; ring: the others are projected around them, and held
    /// vertex pairs keep their distance).
    pub fn actuate(&self, theta: &[f64], action: &[f64], stops: &Stops, rates: &mut [f64]) {
        match self.topology {
            Topology::Flagellar => {
                rates.copy_from_slice(action);
                for (r, _) in rates.iter_mut().zip(&stops.held).filter(|(_, h)| **h) {
                    *r = 0.0;
                }
            }
            Topology::Ameboid => ring::project_rates(theta, action, stops, rates),
        }
    }

    /// Fills `body` with the links of the robot at `origin` (node `X_0`), frame angle `angle0`, joint
    /// angles `theta` and hinge rates `rates` (deformation only). No allocation once `body` has grown.
    pub fn fill_body(
        &self,
        origin: [f64; 2],
        angle0: f64,
        theta: &[f64],
        rates: &[f64],
        body: &mut LinkBody,
    ) {
        let n = self.links();
        body.link_length = self.link_length();
        body.origin = origin;
        body.closed = self.topology == Topology::Ameboid;
        body.links.resize(n, Link::default());
        // orientations and rates, stored in the links first
        let mut psi_acc = angle0;
        let mut rate_acc = 0.0;
        for j in 0..n {
            let (psi, rate) = match self.topology {
                Topology::Flagellar => {
                    if j > 0 {
                        psi_acc += theta[j - 1];
                        rate_acc += rates[j - 1];
                    }
                    (psi_acc, rate_acc)
                }
                Topology::Ameboid => (ring::orientation(angle0, j, n, theta[j]), rates[j]),
            };
            body.links[j].psi = psi;
            body.links[j].psi_rate = rate;
        }
        let l = body.link_length;
        let mut x = origin;
        let mut v = [0.0; 2];
        for link in body.links.iter_mut() {
            link.start = x;
            link.start_velocity = v;
            let d = e(link.psi);
            let dp = e_perp(link.psi);
            x = [x[0] + l * d[0], x[1] + l * d[1]];
            v = [
                v[0] + l * link.psi_rate * dp[0],
                v[1] + l * link.psi_rate * dp[1],
            ];
        }
    }

    /// Node positions (`X_0 .. X_{N+1}` for the chain, `X_0 .. X_{N-1}` for the ring) of `body`.
    pub fn body_nodes(&self, body: &LinkBody, out: &mut Vec<[f64; 2]>) {
        out.clear();
        out.extend(body.links.iter().map(|k| k.start));
        if self.topology == Topology::Flagellar {
            if let Some(last) = body.links.last() {
                out.push(last.point(body.link_length));
            }
        }
    }

    /// Whether `theta` is admissible: inside the box, no two non-adjacent links crossing, and (ring)
    /// no two vertices closer than `0.6 l`. `psi` is scratch of length `links()`, `nodes` scratch.
    pub fn is_admissible(&self, theta: &[f64], psi: &mut [f64], nodes: &mut Vec<[f64; 2]>) -> bool {
        let (lo, hi) = self.bounds();
        let n = theta.len();
        let boxed = |i: usize| match self.angle_box {
            AngleBox::Hinges => theta[i] - theta[(i + n - 1) % n],
            _ => theta[i],
        };
        if (0..n).any(|i| !(lo..=hi).contains(&boxed(i))) {
            return false;
        }
        self.link_orientations(0.0, theta, psi);
        let l = self.link_length();
        nodes.clear();
        let mut x = [0.0, 0.0];
        nodes.push(x);
        for &p in psi.iter() {
            let d = e(p);
            x = [x[0] + l * d[0], x[1] + l * d[1]];
            nodes.push(x);
        }
        let hit = match self.topology {
            Topology::Flagellar => chain::self_intersects(nodes),
            Topology::Ameboid => ring::self_intersects(nodes, l),
        };
        !hit
    }

    /// Position of the centroid (mean of link midpoints) and the heading (mean link orientation; for the
    /// ring `phi + mean(theta)`) of `body`.
    pub fn centroid_and_heading(&self, body: &LinkBody) -> ([f64; 2], f64) {
        let n = body.links.len() as f64;
        let mut c = [0.0; 2];
        let mut h = 0.0;
        for k in &body.links {
            let m = k.point(0.5 * body.link_length);
            c[0] += m[0];
            c[1] += m[1];
            h += k.psi;
        }
        h /= n;
        if self.topology == Topology::Ameboid {
            h -= std::f64::consts::PI * (n - 1.0) / n;
        }
        ([c[0] / n, c[1] / n], h)
    }

    /// Velocity of the centroid and rotation rate of the heading, given the rigid motion of `X_0`.
    pub fn centroid_motion(
        &self,
        body: &LinkBody,
        velocity: [f64; 2],
        rotation_rate: f64,
    ) -> ([f64; 2], f64) {
        let n = body.links.len() as f64;
        let o = body.origin;
        let mut u = [0.0; 2];
        let mut w = 0.0;
        for k in &body.links {
            let s = 0.5 * body.link_length;
            let m = k.point(s);
            let d = k.deformation_velocity(s);
            u[0] += velocity[0] - rotation_rate * (m[1] - o[1]) + d[0];
            u[1] += velocity[1] + rotation_rate * (m[0] - o[0]) + d[1];
            w += rotation_rate + k.psi_rate;
        }
        ([u[0] / n, u[1] / n], w / n)
    }
}
