//! A stand-in for `crate::sim` (the scene layer), used only until `src/sim.rs` lands.
//!
//! It has the same names and signatures as `chemoswim::sim` so that `src/wasm/mod.rs` switches with a
//! one-line change (`use crate::sim;`). It only composes library types (a [`Swimmer`] driven by a
//! prescribed [`Gait`] or a held action, a [`Concentration`] and a [`BackgroundFlow`]); no physics here.
#![allow(missing_docs, dead_code)]

use crate::error::{Error, Result};
use crate::field::{BackgroundFlow, Concentration, PointSource};
use crate::gait::Gait;
use crate::robot::{Robot, Topology};
use crate::{Swimmer, SwimmerConfig};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SceneConfig {
    pub robot: String,
    pub hinges: usize,
    #[serde(default = "dt")]
    pub dt: f64,
    #[serde(default)]
    pub flow: BackgroundFlow,
    #[serde(default)]
    pub sources: Vec<PointSource>,
    #[serde(default)]
    pub start: [f64; 2],
    #[serde(default)]
    pub heading: f64,
    #[serde(default = "gait")]
    pub gait: String,
    #[serde(default = "radius")]
    pub target_radius: f64,
}
fn dt() -> f64 {
    0.2
}
fn gait() -> String {
    "sine".into()
}
fn radius() -> f64 {
    0.3
}

#[derive(Debug, Clone, Serialize)]
pub struct ScenePreset {
    pub name: String,
    pub title: String,
    pub movie: String,
    pub description: String,
    pub config: SceneConfig,
}

fn scene(robot: &str, hinges: usize, sources: Vec<PointSource>, flow: BackgroundFlow) -> SceneConfig {
    SceneConfig {
        robot: robot.into(),
        hinges,
        dt: 0.2,
        flow,
        sources,
        start: [0.0, 0.0],
        heading: 0.0,
        gait: "sine".into(),
        target_radius: 0.3,
    }
}

pub fn presets() -> Vec<ScenePreset> {
    let src = |x: f64, y: f64| vec![PointSource::fixed([x, y], 1.0)];
    let v = |s: f64| BackgroundFlow::CellularVortex { strength: s, cell: 1.0 };
    let none = BackgroundFlow::None;
    let list: Vec<(&str, &str, &str, SceneConfig)> = vec![
        ("flagellar-swim", "S1", "A flagellar robot self-propels with a transverse wave", scene("flagellar", 9, vec![], none)),
        ("flagellar-turn", "S2", "A flagellar robot reorients itself", scene("flagellar", 9, vec![], none)),
        ("ameboid-swim", "S3", "An ameboid robot self-propels with a longitudinal wave", scene("ameboid", 20, vec![], none)),
        ("flagellar-static-source", "S4", "A flagellar robot swims towards a stationary source", scene("flagellar", 9, src(-1.0, 0.0), none)),
        ("ameboid-static-source", "S5", "An ameboid robot swims towards a stationary source", scene("ameboid", 20, src(-1.0, 0.0), none)),
        ("flagellar-circle-source", "S6", "A flagellar robot chases a source on a circle", scene("flagellar", 9, src(-1.5, 0.5), none)),
        ("ameboid-figure-eight", "S7", "An ameboid robot chases a source on a figure-eight", scene("ameboid", 20, src(-1.5, 0.5), none)),
        ("flagellar-weak-vortex", "S8", "A flagellar robot in weak cellular vortices", scene("flagellar", 9, src(-2.0, 0.0), v(0.005))),
        ("flagellar-strong-vortex", "S9", "A flagellar robot in strong cellular vortices", scene("flagellar", 9, src(-2.0, 0.0), v(0.02))),
        ("ameboid-weak-vortex", "S10", "An ameboid robot in weak cellular vortices", scene("ameboid", 20, src(-2.0, 0.0), v(0.005))),
        ("ameboid-strong-vortex", "S11", "An ameboid robot in strong cellular vortices", scene("ameboid", 20, src(-2.0, 0.0), v(0.02))),
        ("flagellar-constriction", "S12", "A flagellar robot navigates a constriction", scene("flagellar", 9, src(-2.0, 0.0), none)),
        ("ameboid-constriction", "S13", "An ameboid robot squeezes through a constriction", scene("ameboid", 20, src(-2.0, 0.0), none)),
    ];
    list.into_iter()
        .map(|(name, movie, title, config)| ScenePreset {
            name: name.into(),
            title: title.into(),
            movie: movie.into(),
            description: format!("{title} (interim: driven by the prescribed sine gait, not a learned policy)"),
            config,
        })
        .collect()
}

pub fn preset(name: &str) -> Result<SceneConfig> {
    let all = presets();
    all.iter()
        .find(|p| p.name == name || p.movie == name)
        .map(|p| p.config.clone())
        .ok_or_else(|| {
            let names: Vec<_> = all.iter().map(|p| p.name.as_str()).collect();
            Error::invalid(format!("unknown scene \"{name}\" (expected one of {})", names.join(", ")))
        })
}

#[derive(Debug, Clone, Serialize)]
pub struct Metrics {
    pub time: f64,
    pub centroid: [f64; 2],
    pub heading: f64,
    pub speed: f64,
    pub distance_to_target: Option<f64>,
    pub success: bool,
    pub steps: u64,
    pub rejected_steps: u64,
}

enum Driver {
    Gait(Gait),
    Held(Vec<f64>),
}

pub struct Simulation {
    config: SceneConfig,
    swimmer: Swimmer,
    field: Concentration,
    driver: Driver,
    scratch: Vec<[f64; 2]>,
    last: ([f64; 2], f64),
    speed: f64,
}

impl Simulation {
    pub fn new(config: SceneConfig) -> Result<Simulation> {
        let topology = Topology::parse(&config.robot)?;
        let robot = match topology {
            Topology::Flagellar => Robot::flagellar(config.hinges)?,
            Topology::Ameboid => Robot::ameboid(config.hinges)?,
        };
        let mut sc = SwimmerConfig::new(robot);
        sc.dt = config.dt;
        sc.flow = config.flow;
        let mut swimmer = Swimmer::new(sc)?;
        let field = Concentration { sources: config.sources.clone() };
        field.validate()?;
        let driver = Driver::Gait(Gait::parse(&config.gait, config.hinges, None)?);
        swimmer.place(config.start, config.heading);
        let last = swimmer.centroid_and_heading();
        Ok(Simulation { config, swimmer, field, driver, scratch: Vec::new(), last, speed: 0.0 })
    }
    pub fn config(&self) -> &SceneConfig {
        &self.config
    }
    pub fn step(&mut self, n: usize) -> Result<()> {
        for _ in 0..n {
            match &self.driver {
                Driver::Gait(g) => {
                    let g = *g;
                    self.swimmer.step_prescribed(&|t, th, ra| g.shape(t, th, ra))?;
                }
                Driver::Held(a) => {
                    let a = a.clone();
                    self.swimmer.step(&a)?;
                }
            }
        }
        let now = self.swimmer.centroid_and_heading();
        let t = self.config.dt * n as f64;
        if n > 0 {
            self.speed = ((now.0[0] - self.last.0[0]).powi(2) + (now.0[1] - self.last.0[1]).powi(2)).sqrt() / t;
        }
        self.last = now;
        Ok(())
    }
    pub fn set_action(&mut self, a: &[f64]) -> Result<()> {
        self.swimmer.robot().check_angles("action", a)?;
        crate::error::ensure_finite("action", a)?;
        self.driver = Driver::Held(a.to_vec());
        Ok(())
    }
    pub fn set_driver_json(&mut self, json: &str) -> Result<()> {
        let v: serde_json::Value = serde_json::from_str(json)?;
        match v.get("gait").and_then(|g| g.as_str()) {
            Some(g) => {
                self.driver = Driver::Gait(Gait::parse(g, self.config.hinges, None)?);
                Ok(())
            }
            None => Err(Error::invalid(format!("unsupported driver {json} (interim build: only {{\"gait\": \"sine\"|\"triangle\"}})"))),
        }
    }
    pub fn nodes(&self, out: &mut Vec<f64>) {
        let mut sw = self.swimmer.clone();
        let mut pts = self.scratch.clone();
        sw.node_positions(&mut pts);
        out.clear();
        out.extend(pts.iter().flat_map(|p| [p[0], p[1]]));
    }
    pub fn node_pressures(&self) -> &[f64] {
        self.swimmer.node_pressures()
    }
    pub fn node_concentrations(&self, out: &mut Vec<f64>) {
        let mut xy = Vec::new();
        self.nodes(&mut xy);
        let t = self.swimmer.state().time;
        out.clear();
        out.extend(xy.chunks(2).map(|p| self.field.at([p[0], p[1]], t)));
    }
    pub fn metrics(&self) -> Metrics {
        let (c, h) = self.last;
        let t = self.swimmer.state().time;
        let d = self.field.sources.first().map(|s| {
            let p = s.position_at(t);
            ((c[0] - p[0]).powi(2) + (c[1] - p[1]).powi(2)).sqrt()
        });
        let (steps, rejected_steps) = self.swimmer.step_counts();
        Metrics {
            time: t,
            centroid: c,
            heading: h,
            speed: self.speed,
            distance_to_target: d,
            success: d.map_or(false, |d| d < self.config.target_radius),
            steps,
            rejected_steps,
        }
    }
    pub fn sources(&self) -> Vec<[f64; 3]> {
        let t = self.swimmer.state().time;
        self.field.sources.iter().map(|s| {
            let p = s.position_at(t);
            [p[0], p[1], s.strength]
        }).collect()
    }
    pub fn set_source(&mut self, index: usize, x: f64, y: f64, strength: f64) -> Result<()> {
        let n = self.field.sources.len();
        let s = self.field.sources.get_mut(index).ok_or_else(|| Error::invalid(format!("source index {index} out of range (the scene has {n} sources)")))?;
        let new = PointSource::fixed([x, y], strength);
        new.validate()?;
        *s = new;
        Ok(())
    }
    pub fn set_param(&mut self, name: &str, value: f64) -> Result<()> {
        match name {
            "uv" => {
                let cell = match self.config.flow { BackgroundFlow::CellularVortex { cell, .. } => cell, _ => 1.0 };
                let f = if value == 0.0 { BackgroundFlow::None } else { BackgroundFlow::cellular_vortex(value, cell)? };
                self.swimmer.set_flow(f)?;
                self.config.flow = f;
                Ok(())
            }
            "qd" => {
                let n = self.field.sources.len();
                if n < 2 { return Err(Error::invalid("this scene has no distractor source (qd)")); }
                self.field.sources[1].strength = value;
                Ok(())
            }
            other => Err(Error::invalid(format!("unknown parameter \"{other}\" (interim build supports \"uv\", \"qd\")"))),
        }
    }
    pub fn sample_concentration(&self, x0: f64, y0: f64, x1: f64, y1: f64, nx: usize, ny: usize, out: &mut Vec<f64>) {
        let t = self.swimmer.state().time;
        grid(x0, y0, x1, y1, nx, ny, out, |p| self.field.at(p, t));
    }
    pub fn sample_vorticity(&self, x0: f64, y0: f64, x1: f64, y1: f64, nx: usize, ny: usize, out: &mut Vec<f64>) {
        let f = self.swimmer.config().flow;
        grid(x0, y0, x1, y1, nx, ny, out, |p| f.vorticity(p));
    }
    pub fn walls(&self) -> Vec<Vec<[f64; 2]>> {
        Vec::new()
    }
}

fn grid(x0: f64, y0: f64, x1: f64, y1: f64, nx: usize, ny: usize, out: &mut Vec<f64>, f: impl Fn([f64; 2]) -> f64) {
    out.clear();
    for j in 0..ny {
        let y = if ny > 1 { y0 + (y1 - y0) * j as f64 / (ny - 1) as f64 } else { y0 };
        for i in 0..nx {
            let x = if nx > 1 { x0 + (x1 - x0) * i as f64 / (nx - 1) as f64 } else { x0 };
            out.push(f([x, y]));
        }
    }
}
