//! Named scene presets, one per movie of the paper (S1-S13), each an ordinary [`SceneConfig`].
//!
//! Settings follow the paper's Results and docs/model.md section 6: static target at (4,0) from (0,0), a
//! disturbing source at (0,4), a source moving on a circle of radius 2L (chain) or a figure-eight
//! (ring), cellular vortices with a target at (4,4), and a channel with a constriction.

use crate::error::{Error, Result};
use crate::robot::{AngleBox, Topology};
use crate::scenario::Scenario;
use crate::sim::{DriverConfig, SceneConfig};
use serde::Serialize;

/// A named preset.
#[derive(Debug, Clone, Serialize)]
pub struct ScenePreset {
    /// Stable identifier (used by the CLI, the SDK and the demo).
    pub name: String,
    /// Short human title.
    pub title: String,
    /// The paper movie it reproduces (`"S1"` .. `"S13"`).
    pub movie: String,
    /// What the scene shows and what drives the robot.
    pub description: String,
    /// The scene.
    pub config: SceneConfig,
}

/// A free-space scene of the gallery's robot of this topology, the paper's
/// ([`Topology::paper_hinges`]: chain N=9, ring N=20).
fn scene(robot: Topology) -> SceneConfig {
    SceneConfig::free(robot, robot.paper_hinges())
}

/// Chemotaxis with the gallery robot's shipped policy for `scenario` ([`Scenario::default_policy`],
/// the same one `eval high` and `repro` use).
fn chemo(robot: Topology, scenario: Scenario) -> DriverConfig {
    DriverConfig::Chemotaxis(scenario.default_policy(robot, robot.paper_hinges()))
}

fn preset(
    name: &str,
    title: &str,
    movie: &str,
    description: &str,
    config: SceneConfig,
) -> ScenePreset {
    ScenePreset {
        name: name.into(),
        title: title.into(),
        movie: movie.into(),
        description: description.into(),
        config,
    }
}

/// The gallery robot of this topology in `scenario`, driven by its shipped policy for it: the
/// scenario's sources, start and flow, or its constriction (the scene then takes start, target and
/// success radius from the channel, [`crate::sim::SceneConfig::constriction`]).
fn of(robot: Topology, scenario: Scenario) -> SceneConfig {
    let base = SceneConfig {
        driver: chemo(robot, scenario),
        ..scene(robot)
    };
    match scenario {
        Scenario::Constriction { gap } => SceneConfig {
            constriction: Some(gap),
            ..base
        },
        _ => SceneConfig {
            sources: scenario.sources(),
            start: scenario.start(),
            flow: scenario.flow(),
            ..base
        },
    }
}

/// All presets, in movie order.
#[allow(clippy::vec_init_then_push)] // one push per movie reads like the list of movies
pub fn presets() -> Vec<ScenePreset> {
    use Topology::{Ameboid, Flagellar};
    let chain = |driver: DriverConfig| SceneConfig {
        driver,
        ..scene(Flagellar)
    };
    let mut v = Vec::new();
    v.push(preset(
        "flagellar-propulsion",
        "Flagellar robot swims (transverse wave)",
        "S1",
        "N=9 chain propelling itself with its learned transverse bending wave (primitive F).",
        chain(DriverConfig::Primitive("F".into())),
    ));
    v.push(preset(
        "flagellar-reorientation",
        "Flagellar robot reorients",
        "S2",
        "N=9 chain turning left with its learned reorientation policy in the asymmetric box [-theta_hat/2, theta_hat] (primitive LF).",
        SceneConfig {
            angle_box: Some(AngleBox::Reorientation),
            ..chain(DriverConfig::Primitive("LF".into()))
        },
    ));
    v.push(preset(
        "ameboid-propulsion",
        "Ameboid robot swims (learned stroke)",
        "S3",
        "N=20 ring swimming straight with its learned stroke (polarity 1), fine-tuned against turning.",
        SceneConfig {
            driver: DriverConfig::Primitive("1".into()),
            ..scene(Ameboid)
        },
    ));
    v.push(preset(
        "flagellar-static",
        "Flagellar robot finds a static source",
        "S4",
        "Target Q at (4,0), start at the origin.",
        of(Flagellar, Scenario::Static),
    ));
    v.push(preset(
        "ameboid-static",
        "Ameboid robot finds a static source",
        "S5",
        "Target Q at (4,0), start at the origin.",
        of(Ameboid, Scenario::Static),
    ));
    v.push(preset(
        "flagellar-disturbed",
        "Flagellar robot with a disturbing source",
        "Fig. 3B",
        "Target Q at (4,0) and a disturbance Q_d = 0.2 Q at (0,4).",
        of(Flagellar, Scenario::Disturbed { qd: 0.2 }),
    ));
    v.push(preset(
        "flagellar-circle",
        "Flagellar robot chases a source on a circle",
        "S6",
        "Source moving on a circle of radius 2L at U_s = 1e-3.",
        of(Flagellar, Scenario::Circle { us: 1e-3 }),
    ));
    v.push(preset(
        "ameboid-figure-eight",
        "Ameboid robot chases a source on a figure-eight",
        "S7",
        "Source on the figure-eight r(t) = L (sin wt, sin wt cos wt), speed parameter L w = 3e-4 (the paper: w = 1/4000).",
        of(Ameboid, Scenario::FigureEight { us: 3e-4 }),
    ));
    for (name, movie, uv, robot) in [
        ("flagellar-vortex-weak", "S8", 0.005, Flagellar),
        ("flagellar-vortex-strong", "S9", 0.03, Flagellar),
        ("ameboid-vortex-weak", "S10", 0.0005, Ameboid),
        ("ameboid-vortex-strong", "S11", 0.005, Ameboid),
    ] {
        let kind = if robot == Flagellar {
            "Flagellar"
        } else {
            "Ameboid"
        };
        v.push(preset(
            name,
            &format!("{kind} robot in cellular vortices, U_v = {uv}"),
            movie,
            "Cellular vortices of cell size L; target at (4,4).",
            of(robot, Scenario::vortex(uv)),
        ));
    }
    for (name, movie, gap, robot, title) in [
        (
            "flagellar-channel",
            "S12",
            0.3,
            Flagellar,
            "Flagellar robot squeezes through a constriction (d = 0.3 L)",
        ),
        (
            "ameboid-channel",
            "S13",
            0.5 / std::f64::consts::PI,
            Ameboid,
            "Ameboid robot squeezes through a constriction (d = 0.5 L/pi)",
        ),
    ] {
        v.push(preset(
            name,
            title,
            movie,
            "Channel 0 < y < H (H = 2 L, ameboid: L) with a cosine bump leaving a gap d under the top wall; no-slip walls on the flow, steric repulsion, concentration from a grid Laplace solve with C = 1 on a patch past the constriction and C = 0 at the far left end. Driven by the shipped chemotaxis policy; set_param(\"gap\", d) rebuilds the channel.",
            of(robot, Scenario::Constriction { gap }),
        ));
    }
    v
}

/// The config of a preset named by its name or by its movie id (`"S4"`), as the SDK and the
/// element take them.
pub fn resolve(name: &str) -> Result<SceneConfig> {
    match presets().into_iter().find(|p| p.movie == name) {
        Some(p) => Ok(p.config),
        None => preset_config(name),
    }
}

/// The preset called `name`.
pub fn preset_config(name: &str) -> Result<SceneConfig> {
    let all = presets();
    all.iter()
        .find(|p| p.name == name)
        .map(|p| p.config.clone())
        .ok_or_else(|| {
            let names: Vec<&str> = all.iter().map(|p| p.name.as_str()).collect();
            Error::invalid(format!(
                "unknown scene \"{name}\" (known: {})",
                names.join(", ")
            ))
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_preset_resolves_by_name_or_movie_id() {
        assert_eq!(
            resolve("S4").unwrap(),
            preset_config("flagellar-static").unwrap()
        );
        assert_eq!(
            resolve("S13").unwrap(),
            preset_config("ameboid-channel").unwrap()
        );
        assert_eq!(
            resolve("flagellar-disturbed").unwrap(),
            preset_config("flagellar-disturbed").unwrap()
        );
        let e = resolve("S99").unwrap_err().to_string();
        assert!(
            e.starts_with("invalid input: unknown scene \"S99\" (known: flagellar-propulsion,"),
            "{e}"
        );
    }
}
