//! The JavaScript-facing SDK (wasm-bindgen), compiled only for `wasm32`.
//!
//! A thin layer over [`crate::sim`], [`crate::scenes`] and [`crate::train`]: every call converts its arguments, calls the library and converts
//! the result back. Bulk data (node positions, pressures, sampled fields) crosses as `Float64Array`;
//! configs and metrics cross as plain objects through serde-wasm-bindgen. Every library error becomes a
//! JS `Error` carrying the library's message. A panic (a bug, never user input) is recorded by a hook
//! and printed with `console.error` before the instance traps, so that the worker runtime can report
//! it (`lastPanic()`) and start a fresh instance: a trapped instance must not be reused. The
//! crate's own browser calls go through `web-sys`; a scene or trainer started without a seed draws
//! one from the browser's entropy (`getrandom`, Web Crypto) and reports it in its `config()`.

use crate::math::Elementary;

use crate::{scenes, sim};

use std::sync::{Mutex, Once};
use wasm_bindgen::prelude::*;

static PANIC: Mutex<Option<String>> = Mutex::new(None);
static HOOK: Once = Once::new();

/// Installs the panic hook (idempotent; every entry point calls it).
fn hook() {
    HOOK.call_once(|| {
        std::panic::set_hook(Box::new(|info| {
            let msg = format!("chemoswim panicked: {info}");
            if let Ok(mut p) = PANIC.lock() {
                *p = Some(msg.clone());
            }
            web_sys::console::error_1(&JsValue::from_str(&msg));
        }));
    });
}

/// The message of the last panic, if any. After a panic the instance is dead: create a new one.
#[wasm_bindgen(js_name = lastPanic)]
pub fn last_panic() -> Option<String> {
    PANIC.lock().ok().and_then(|p| p.clone())
}

/// Deliberately panics (used by the tests of the crash handling).
#[wasm_bindgen(js_name = __panicForTest)]
pub fn panic_for_test() {
    hook();
    panic!("deliberate panic (test hook)");
}

/// A fresh seed from the browser's entropy (Web Crypto through `getrandom`), below 2^32 so that
/// it survives as a JS number and can be typed back in to replay the run.
fn entropy_seed() -> Result<u64, JsError> {
    getrandom::u32().map(u64::from).map_err(|e| {
        JsError::new(&format!(
            "could not draw a seed from the browser's entropy: {e}"
        ))
    })
}

fn err(e: crate::Error) -> JsError {
    JsError::new(&e.to_string())
}

fn to_js<T: serde::Serialize + ?Sized>(v: &T) -> Result<JsValue, JsError> {
    v.serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(|e| JsError::new(&format!("could not convert the result: {e}")))
}

fn json_from_js(what: &str, v: JsValue) -> Result<serde_json::Value, JsError> {
    if v.is_undefined() || v.is_null() {
        return Ok(serde_json::Value::Null);
    }
    // JSON has no NaN or Infinity: serde would turn them into null (constriction: NaN would mean
    // "no channel"), so they are refused here, by name
    check_numbers(what, &v, 0)?;
    serde_wasm_bindgen::from_value(v).map_err(|e| JsError::new(&format!("invalid {what}: {e}")))
}

/// Deepest nesting of a JS object handed to the library.
const MAX_DEPTH: usize = 64;

/// Errors if `v` holds a number that is not finite (naming its path) or is nested deeper than
/// [`MAX_DEPTH`] (e.g. a cyclic object).
fn check_numbers(path: &str, v: &JsValue, depth: usize) -> Result<(), JsError> {
    if depth > MAX_DEPTH {
        return Err(JsError::new(&format!(
            "{path}: nested more than {MAX_DEPTH} levels deep (a cyclic object?)"
        )));
    }
    if let Some(x) = v.as_f64() {
        if !x.is_finite() {
            return Err(JsError::new(&format!(
                "{path} is {x}: numbers must be finite"
            )));
        }
        return Ok(());
    }
    if js_sys::Array::is_array(v) {
        for (i, e) in js_sys::Array::from(v).iter().enumerate() {
            check_numbers(&format!("{path}[{i}]"), &e, depth + 1)?;
        }
    } else if let Some(a) = v.dyn_ref::<js_sys::Float64Array>() {
        if let Some(i) = a.to_vec().iter().position(|x| !x.is_finite()) {
            return Err(JsError::new(&format!(
                "{path}[{i}] is not finite: numbers must be finite"
            )));
        }
    } else if v.is_object() && !v.is_function() {
        for e in js_sys::Object::entries(v.unchecked_ref()).iter() {
            let pair = js_sys::Array::from(&e);
            let key = pair.get(0).as_string().unwrap_or_default();
            check_numbers(&format!("{path}.{key}"), &pair.get(1), depth + 1)?;
        }
    }
    Ok(())
}

/// Recursively merges `over` into `base`: objects merge key by key, anything else replaces. An
/// object with a single key that is not the base's single key names another variant of a tagged
/// choice (`driver: {"gait": ...}` over `{"policy": ...}`, a flow): it replaces the base too.
fn merge(base: &mut serde_json::Value, over: serde_json::Value) {
    match (base, over) {
        (serde_json::Value::Object(b), serde_json::Value::Object(o))
            if !(b.len() == 1 && o.len() == 1 && b.keys().next() != o.keys().next()) =>
        {
            for (k, v) in o {
                merge(b.entry(k).or_insert(serde_json::Value::Null), v);
            }
        }
        (b, o) => *b = o,
    }
}

fn config_from_json(v: serde_json::Value) -> Result<sim::SceneConfig, JsError> {
    serde_json::from_value(v).map_err(|e| JsError::new(&format!("invalid scene config: {e}")))
}

/// The crate version.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

/// The scene presets (the paper's Movies S1-S13): `[{name, title, movie, description, config}]`.
#[wasm_bindgen]
pub fn presets() -> Result<JsValue, JsError> {
    hook();
    to_js(&scenes::presets())
}

/// Resolves a preset name or a movie id (`"S4"`) to the preset's config.
fn preset_config(name: &str) -> crate::Result<sim::SceneConfig> {
    match scenes::presets().into_iter().find(|p| p.movie == name) {
        Some(p) => Ok(p.config),
        None => scenes::preset_config(name),
    }
}

/// The config of the preset `name` (a preset name or a movie id such as `"S4"`).
#[wasm_bindgen]
pub fn preset(name: &str) -> Result<JsValue, JsError> {
    hook();
    to_js(&preset_config(name).map_err(err)?)
}

/// Names of the shipped pretrained policies (`assets/policies/<name>.json`).
#[wasm_bindgen(js_name = pretrainedNames)]
pub fn pretrained_names() -> Vec<String> {
    crate::policy::pretrained::names()
        .into_iter()
        .map(String::from)
        .collect()
}

/// Whether the weights of the shipped policy `name` are loaded into this instance.
#[wasm_bindgen(js_name = isPretrainedLoaded)]
pub fn is_pretrained_loaded(name: &str) -> bool {
    crate::policy::pretrained::is_available(name)
}

/// Hands this instance the JSON of the shipped policy `name` (the package keeps the weights out of
/// the `.wasm`; the SDK's `loadPretrained` fetches them and calls this).
#[wasm_bindgen(js_name = registerPretrained)]
pub fn register_pretrained(name: &str, json: &str) -> Result<(), JsError> {
    hook();
    crate::policy::pretrained::register(name, json).map_err(err)
}

/// One instantaneous Stokes solve (`chemoswim probe`): JSON text in, result object out.
#[wasm_bindgen]
pub fn probe(json: &str) -> Result<JsValue, JsError> {
    hook();
    to_js(&crate::probe::probe_json(json).map_err(err)?)
}

/// Runs `steps` control steps of the native benchmark's scene (`chemoswim bench`: default
/// discretisation and integrator, the same travelling-wave actions) on a `robot` ("flagellar" or
/// "ameboid") with `hinges` hinges; time it from JS.
#[wasm_bindgen(js_name = benchSteps)]
pub fn bench_steps(robot: &str, hinges: usize, steps: usize) -> Result<f64, JsError> {
    hook();
    let topology = crate::Topology::parse(robot).map_err(err)?;
    let r = match topology {
        crate::Topology::Flagellar => crate::Robot::flagellar(hinges),
        crate::Topology::Ameboid => crate::Robot::ameboid(hinges),
    }
    .map_err(err)?;
    if steps > MAX_STEPS {
        return Err(JsError::new(&format!(
            "benchSteps: steps must be at most {MAX_STEPS} (got {steps}); call it repeatedly"
        )));
    }
    let mut sw = crate::Swimmer::new(crate::SwimmerConfig::new(r)).map_err(err)?;
    let mut a = vec![0.0; hinges];
    for k in 0..steps {
        let t = 0.2 * k as f64;
        for (i, v) in a.iter_mut().enumerate() {
            *v = (2.0 * std::f64::consts::PI * i as f64 / hinges as f64 + 3.0 * t).dcos();
        }
        sw.step(&a).map_err(err)?;
    }
    Ok(sw.solves() as f64)
}

/// Most points along one side of a sampled grid (the SDK's `MAX_GRID_SIDE`).
const MAX_GRID_SIDE: usize = 1024;
/// Most control steps of one `step(n)` or `benchSteps` call (the SDK's `MAX_STEPS_PER_CALL`): a
/// call blocks its thread, so longer runs are made of several calls (the worker does that).
const MAX_STEPS: usize = 10_000;

/// A running scene: a robot, its driver (gait, held action or policy), the fields and the walls.
#[wasm_bindgen(js_name = Simulation)]
pub struct JsSimulation {
    inner: sim::Simulation,
    buf: Vec<f64>,
}

#[wasm_bindgen(js_class = Simulation)]
impl JsSimulation {
    /// A simulation of the preset `name`, with `overrides` (an object deep-merged into its config;
    /// `driver` and any other tagged choice given as another variant replace the preset's).
    #[wasm_bindgen(js_name = fromPreset)]
    pub fn from_preset(name: &str, overrides: JsValue) -> Result<JsSimulation, JsError> {
        hook();
        let base = preset_config(name).map_err(err)?;
        let mut v = serde_json::to_value(&base).map_err(|e| JsError::new(&e.to_string()))?;
        let mut o = json_from_js("overrides", overrides)?;
        if !o.is_null() {
            let Some(fields) = o.as_object_mut() else {
                return Err(JsError::new("invalid overrides: expected an object"));
            };
            // an old key (`channel_gap`) overrides the preset's field of the current name
            crate::renamed::current_keys::<sim::SceneConfig>(fields, "invalid overrides")
                .map_err(err)?;
            // a driver is one choice: the override replaces it whole (a policy is never merged
            // into another)
            if let Some(d) = fields.remove("driver") {
                v["driver"] = d;
            }
            merge(&mut v, o);
        }
        Self::build(config_from_json(v)?)
    }

    /// A simulation of a full scene config object (as returned by `preset(name)` or `config()`).
    #[wasm_bindgen(js_name = fromConfig)]
    pub fn from_config(config: JsValue) -> Result<JsSimulation, JsError> {
        hook();
        let v = json_from_js("scene config", config)?;
        Self::build(config_from_json(v)?)
    }

    fn build(mut config: sim::SceneConfig) -> Result<JsSimulation, JsError> {
        if config.seed.is_none() {
            config.seed = Some(entropy_seed()?);
        }
        Ok(JsSimulation {
            inner: sim::Simulation::new(config).map_err(err)?,
            buf: Vec::new(),
        })
    }

    /// The scene config.
    pub fn config(&self) -> Result<JsValue, JsError> {
        to_js(self.inner.config())
    }

    /// Advances `n` control steps with the current driver (`1 <= n <=` [`MAX_STEPS`]).
    pub fn step(&mut self, n: usize) -> Result<(), JsError> {
        if n == 0 || n > MAX_STEPS {
            return Err(JsError::new(&format!(
                "step(n): n must be an integer in [1, {MAX_STEPS}] (got {n}): at most {MAX_STEPS} steps per call; call it repeatedly"
            )));
        }
        self.inner.step(n).map_err(err)
    }

    /// Switches to a held manual action (one entry per hinge, in [-1, 1]).
    #[wasm_bindgen(js_name = setAction)]
    pub fn set_action(&mut self, action: &[f64]) -> Result<(), JsError> {
        crate::error::ensure_finite("action", action).map_err(err)?;
        self.inner.set_action(action).map_err(err)
    }

    /// Switches the driver: `"idle"`, `{gait: "sine"|"triangle"}`, `{action: [...]}` (and the policy
    /// drivers of `chemoswim::sim::DriverConfig` as they land).
    #[wasm_bindgen(js_name = setDriver)]
    pub fn set_driver(&mut self, driver: JsValue) -> Result<(), JsError> {
        let v = json_from_js("driver", driver)?;
        self.inner.set_driver_json(&v.to_string()).map_err(err)
    }

    /// Node positions, flat `x0, y0, x1, y1, ...`.
    pub fn nodes(&mut self) -> Vec<f64> {
        self.inner.nodes(&mut self.buf);
        self.buf.clone()
    }

    /// Pressure at every node, averaged over the last control step.
    pub fn pressures(&self) -> Vec<f64> {
        self.inner.node_pressures().to_vec()
    }

    /// Concentration at every node.
    pub fn concentrations(&mut self) -> Vec<f64> {
        self.inner.node_concentrations(&mut self.buf);
        self.buf.clone()
    }

    /// `{time, centroid, heading, speed, distance_to_target, success, steps, rejected_steps}`.
    pub fn metrics(&mut self) -> Result<JsValue, JsError> {
        to_js(&self.inner.metrics())
    }

    /// Sources now, flat `x, y, strength` per source.
    pub fn sources(&self) -> Vec<f64> {
        self.inner.sources().into_iter().flatten().collect()
    }

    /// Moves source `index` to `(x, y)` with `strength`.
    #[wasm_bindgen(js_name = setSource)]
    pub fn set_source(
        &mut self,
        index: usize,
        x: f64,
        y: f64,
        strength: f64,
    ) -> Result<(), JsError> {
        self.inner.set_source(index, x, y, strength).map_err(err)
    }

    /// Sets a live parameter: `"qd"`, `"uv"`, `"us"` or `"gap"`.
    #[wasm_bindgen(js_name = setParam)]
    pub fn set_param(&mut self, name: &str, value: f64) -> Result<(), JsError> {
        self.inner.set_param(name, value).map_err(err)
    }

    /// The concentration on an `nx` by `ny` grid over `[x0, x1] x [y0, y1]`, row-major from `y0`.
    #[wasm_bindgen(js_name = sampleConcentration)]
    #[allow(clippy::too_many_arguments)]
    pub fn sample_concentration(
        &mut self,
        x0: f64,
        y0: f64,
        x1: f64,
        y1: f64,
        nx: usize,
        ny: usize,
    ) -> Result<Vec<f64>, JsError> {
        check_grid(x0, y0, x1, y1, nx, ny)?;
        self.inner
            .sample_concentration(x0, y0, x1, y1, nx, ny, &mut self.buf);
        Ok(self.buf.clone())
    }

    /// The background-flow vorticity on a grid (as `sampleConcentration`).
    #[wasm_bindgen(js_name = sampleVorticity)]
    #[allow(clippy::too_many_arguments)]
    pub fn sample_vorticity(
        &mut self,
        x0: f64,
        y0: f64,
        x1: f64,
        y1: f64,
        nx: usize,
        ny: usize,
    ) -> Result<Vec<f64>, JsError> {
        check_grid(x0, y0, x1, y1, nx, ny)?;
        self.inner
            .sample_vorticity(x0, y0, x1, y1, nx, ny, &mut self.buf);
        Ok(self.buf.clone())
    }

    /// Wall polylines to draw: `[[[x, y], ...], ...]` (empty in free space).
    pub fn walls(&self) -> Result<JsValue, JsError> {
        to_js(&self.inner.walls())
    }
}

fn check_grid(x0: f64, y0: f64, x1: f64, y1: f64, nx: usize, ny: usize) -> Result<(), JsError> {
    if ![x0, y0, x1, y1].iter().all(|v| v.is_finite()) {
        return Err(JsError::new(
            "sample grid: the corners must be finite numbers",
        ));
    }
    if !(1..=MAX_GRID_SIDE).contains(&nx) || !(1..=MAX_GRID_SIDE).contains(&ny) {
        return Err(JsError::new(&format!(
            "sample grid: nx and ny must be integers in [1, {MAX_GRID_SIDE}] (got {nx} x {ny})"
        )));
    }
    Ok(())
}

/// A learning-curve row as a flat object: `{iteration, env_steps, mean_reward, entropy, <metric>: value,
/// ...}`, with `speed` naming the lower level's `forward_velocity` metric (the paper's Fig. 2D-F axes).
fn curve_row(r: &crate::train::CurveRow) -> serde_json::Value {
    let mut m = serde_json::Map::new();
    m.insert("iteration".into(), r.iteration.into());
    m.insert("env_steps".into(), r.env_steps.into());
    m.insert("mean_reward".into(), r.mean_reward.into());
    m.insert("entropy".into(), r.entropy.into());
    for (name, v) in &r.metrics {
        m.insert(name.clone(), (*v).into());
    }
    if let Some((_, v)) = r.metrics.iter().find(|(n, _)| n == "forward_velocity") {
        m.entry("speed").or_insert((*v).into());
    }
    serde_json::Value::Object(m)
}

/// The methods both trainer classes share (wasm-bindgen classes cannot be generic).
macro_rules! trainer_methods {
    ($js:ident, $class:literal) => {
        #[wasm_bindgen(js_class = $class)]
        impl $js {
            /// Resumes from `checkpointJson()` text.
            #[wasm_bindgen(js_name = fromCheckpointJson)]
            pub fn from_checkpoint_json(text: &str) -> Result<$js, JsError> {
                hook();
                Ok($js {
                    inner: crate::train::Trainer::from_checkpoint_json(text).map_err(err)?,
                })
            }

            /// The full configuration; `ppo.seed` is the run's seed (given, or drawn from the
            /// browser's entropy): pass it back as `seed` to replay the run.
            pub fn config(&self) -> Result<JsValue, JsError> {
                to_js(self.inner.config())
            }

            /// One PPO iteration; returns the learning-curve row
            /// `{iteration, env_steps, mean_reward, speed, ...}`.
            pub fn iterate(&mut self) -> Result<JsValue, JsError> {
                to_js(&curve_row(self.inner.iterate_checked().map_err(err)?))
            }

            /// The learning curve so far.
            pub fn curve(&self) -> Result<JsValue, JsError> {
                to_js(&self.inner.curve().iter().map(curve_row).collect::<Vec<_>>())
            }

            /// Iterations completed.
            pub fn iteration(&self) -> f64 {
                self.inner.iteration() as f64
            }

            /// The deployable policy as JSON text.
            #[wasm_bindgen(js_name = policyJson)]
            pub fn policy_json(&self) -> Result<String, JsError> {
                let meta = serde_json::json!({
                    "trained_with": format!("chemoswim {} (WebAssembly, in the browser)", env!("CARGO_PKG_VERSION")),
                    "iterations": self.inner.iteration(),
                });
                self.inner.policy_json(meta).map_err(err)
            }

            /// A resumable checkpoint as JSON text.
            #[wasm_bindgen(js_name = checkpointJson)]
            pub fn checkpoint_json(&self) -> Result<String, JsError> {
                self.inner.checkpoint_json().map_err(err)
            }
        }
    };
}

/// The short-form config `{..., seed, ppo}` to a full `{env, ppo}` trainer config: `env` holds the
/// environment keys with their `defaults`, `base` makes the default trainer config from it, and `ppo`
/// is deep-merged into the defaults. Without a `seed` (in either form) one is drawn from the
/// browser's entropy.
fn short_train_config<E, C>(
    v: serde_json::Value,
    defaults: serde_json::Value,
    base: impl FnOnce(E, u64) -> crate::train::TrainConfig<C>,
) -> Result<crate::train::TrainConfig<C>, JsError>
where
    E: serde::de::DeserializeOwned + crate::renamed::RenamedKeys,
    C: serde::Serialize + serde::de::DeserializeOwned,
{
    let bad = |e: &dyn std::fmt::Display| JsError::new(&format!("invalid training config: {e}"));
    let full = if v.get("env").is_some() {
        v
    } else {
        // an old key (`channel`) sets the environment's field of the current name
        let mut v = v;
        if let Some(o) = v.as_object_mut() {
            crate::renamed::current_keys::<E>(o, "invalid training config").map_err(err)?;
        }
        let mut env = defaults;
        for (k, d) in env.as_object_mut().expect("defaults are an object") {
            if let Some(x) = v.get(k.as_str()) {
                *d = x.clone();
            }
        }
        let env: E = serde_json::from_value(env).map_err(|e| bad(&e))?;
        let seed = match v.get("seed") {
            None | Some(serde_json::Value::Null) => entropy_seed()?,
            Some(s) => s
                .as_u64()
                .ok_or_else(|| bad(&"seed must be a non-negative integer"))?,
        };
        let mut full = serde_json::to_value(base(env, seed)).map_err(|e| bad(&e))?;
        if let Some(p) = v.get("ppo") {
            merge(&mut full["ppo"], p.clone());
        }
        full
    };
    let mut full = full;
    if full.get("ppo").is_some_and(|p| p.get("seed").is_none()) {
        full["ppo"]["seed"] = entropy_seed()?.into();
    }
    serde_json::from_value(full).map_err(|e| bad(&e))
}

/// The `budget` of a short-form training config (default: the browser's).
fn budget(v: &serde_json::Value) -> Result<crate::train::Budget, JsError> {
    match v.get("budget") {
        None => Ok(crate::train::Budget::Browser),
        Some(b) => b
            .as_str()
            .ok_or_else(|| "budget must be \"browser\" or \"cli\"".to_string())
            .and_then(|b| crate::train::Budget::parse(b).map_err(|e| e.to_string()))
            .map_err(|e| JsError::new(&format!("invalid training config: {e}"))),
    }
}

/// The `robot` and `hinges` of a short-form training config (defaults: flagellar, 9).
fn robot_and_hinges(v: &serde_json::Value) -> Result<(crate::Topology, usize), JsError> {
    let topology = match v.get("robot").and_then(|r| r.as_str()) {
        Some(r) => crate::Topology::parse(r)
            .map_err(|e| JsError::new(&format!("invalid training config: {e}")))?,
        None => crate::Topology::Flagellar,
    };
    let hinges = match v.get("hinges") {
        None => topology.paper_hinges(),
        Some(h) => h.as_u64().ok_or_else(|| {
            JsError::new("invalid training config: hinges must be a positive integer")
        })? as usize,
    };
    Ok((topology, hinges))
}

/// The lower-level (primitive-skill) PPO trainer, one iteration at a time.
#[wasm_bindgen(js_name = LowTrainer)]
pub struct JsLowTrainer {
    inner: crate::train::LowTrainer,
}

#[wasm_bindgen(js_class = LowTrainer)]
impl JsLowTrainer {
    /// Starts a run. `config` is a full `LowTrainConfig` (`{env, ppo}`), or the short form
    /// `{robot, hinges, skill, seed, budget, ppo}` (defaults: flagellar, 9, "propel", drawn from the
    /// browser's entropy, "browser") with any other environment key (`lambda`,
    /// `rejection_penalty`, `width_limit`, `width_penalty`, `at_bound`). `budget: "browser"` starts
    /// from `chemoswim::train::browser` (4 environments x 64 steps, hinges that hold at their
    /// limits), `"cli"` from the CLI's `train low` defaults. `ppo` is deep-merged into them.
    pub fn create(config: JsValue) -> Result<JsLowTrainer, JsError> {
        hook();
        let v = json_from_js("training config", config)?;
        let (topology, hinges) = robot_and_hinges(&v)?;
        let skill = match v.get("skill").and_then(|r| r.as_str()) {
            Some(s) => crate::env::low::Skill::parse(s)
                .map_err(|e| JsError::new(&format!("invalid training config: {e}")))?,
            None => crate::env::low::Skill::Propel,
        };
        let budget = budget(&v)?;
        let defaults = serde_json::to_value(budget.low_env(topology, hinges, skill))
            .map_err(|e| JsError::new(&e.to_string()))?;
        let config = short_train_config(v, defaults, |e, s| budget.low_config(e, s))?;
        Ok(JsLowTrainer {
            inner: crate::train::LowTrainer::new(config).map_err(err)?,
        })
    }
}

trainer_methods!(JsLowTrainer, "LowTrainer");

/// The higher-level (chemotaxis) PPO trainer over the shipped primitives, one iteration at a time.
#[wasm_bindgen(js_name = HighTrainer)]
pub struct JsHighTrainer {
    inner: crate::train::HighTrainer,
}

#[wasm_bindgen(js_class = HighTrainer)]
impl JsHighTrainer {
    /// Starts a run. `config` is a full `HighTrainConfig` (`{env, ppo}`), or the short form
    /// `{robot, hinges, disturbance, flow, seed, budget, ppo}` (defaults: flagellar, 9, 0, none,
    /// drawn from the browser's entropy, "browser": 4 environments x 32 decisions; "cli": the CLI's
    /// `train high` defaults); the other environment keys (`interval`, `source_distance`,
    /// `success_radius`, `reward_scale`) may be given too. Needs the robot's pretrained primitives
    /// loaded (`loadPretrained`).
    pub fn create(config: JsValue) -> Result<JsHighTrainer, JsError> {
        hook();
        let v = json_from_js("training config", config)?;
        let (topology, hinges) = robot_and_hinges(&v)?;
        let budget = budget(&v)?;
        let defaults = serde_json::to_value(crate::env::high::HighEnvConfig::new(topology, hinges))
            .map_err(|e| JsError::new(&e.to_string()))?;
        let config = short_train_config(v, defaults, |e, s| budget.high_config(e, s))?;
        Ok(JsHighTrainer {
            inner: crate::train::HighTrainer::new(config).map_err(err)?,
        })
    }
}

trainer_methods!(JsHighTrainer, "HighTrainer");

#[cfg(test)]
mod tests;
