//! The JavaScript-facing SDK (wasm-bindgen), compiled only for `wasm32`.
//!
//! A thin layer over [`crate::sim`], [`crate::scenes`], [`crate::train`] and [`crate::bench`]:
//! every call converts its arguments, calls the library and converts the result back. It holds
//! no logic of its own (the config merges, the short-form training configs, the bench scene and
//! the argument limits are the library's, tested natively); what is here is the platform's: the
//! conversion of JS values (refusing what JSON cannot carry), the browser's entropy and the panic
//! hook. Bulk data (node positions, pressures, sampled fields) crosses as `Float64Array`;
//! configs and metrics cross as plain objects through serde-wasm-bindgen. Every library error becomes a
//! JS `Error` carrying the library's message. A panic (a bug, never user input) is recorded by a hook
//! and printed with `console.error` before the instance traps, so that the worker runtime can report
//! it (`lastPanic()`) and start a fresh instance: a trapped instance must not be reused. The
//! crate's own browser calls go through `web-sys`; a scene or trainer started without a seed draws
//! one from the browser's entropy (`getrandom`, Web Crypto) and reports it in its `config()`.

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
fn entropy_seed() -> crate::Result<u64> {
    getrandom::u32().map(u64::from).map_err(|e| {
        crate::Error::refused(format!(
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

/// A JS argument as JSON (`undefined` and `null`: JSON null).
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
/// [`MAX_DEPTH`] (e.g. a cyclic object): what JSON cannot carry is refused before the conversion.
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

/// The config of the preset `name` (a preset name or a movie id such as `"S4"`).
#[wasm_bindgen]
pub fn preset(name: &str) -> Result<JsValue, JsError> {
    hook();
    to_js(&scenes::resolve(name).map_err(err)?)
}

/// Names of the shipped pretrained policies (`assets/policies/<name>.json`).
#[wasm_bindgen(js_name = pretrainedNames)]
pub fn pretrained_names() -> Vec<String> {
    crate::control::pretrained::names()
        .into_iter()
        .map(String::from)
        .collect()
}

/// Whether the weights of the shipped policy `name` are loaded into this instance.
#[wasm_bindgen(js_name = isPretrainedLoaded)]
pub fn is_pretrained_loaded(name: &str) -> bool {
    crate::control::pretrained::is_available(name)
}

/// Hands this instance the JSON of the shipped policy `name` (the package keeps the weights out of
/// the `.wasm`; the SDK's `loadPretrained` fetches them and calls this).
#[wasm_bindgen(js_name = registerPretrained)]
pub fn register_pretrained(name: &str, json: &str) -> Result<(), JsError> {
    hook();
    crate::control::pretrained::register(name, json).map_err(err)
}

/// One instantaneous Stokes solve (`chemoswim probe`): JSON text in, result object out.
#[wasm_bindgen]
pub fn probe(json: &str) -> Result<JsValue, JsError> {
    hook();
    to_js(&crate::probe::probe_json(json).map_err(err)?)
}

/// Runs `steps` control steps of the native benchmark's scene ([`crate::bench::run_steps`]) on a
/// `robot` ("flagellar" or "ameboid") with `hinges` hinges; returns the Stokes solves. Time it
/// from JS.
#[wasm_bindgen(js_name = benchSteps)]
pub fn bench_steps(robot: &str, hinges: usize, steps: usize) -> Result<f64, JsError> {
    hook();
    Ok(crate::bench::run_steps(robot, hinges, steps).map_err(err)? as f64)
}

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
        let base = scenes::resolve(name).map_err(err)?;
        Self::build(
            base.with_overrides(json_from_js("overrides", overrides)?)
                .map_err(err)?,
        )
    }

    /// A simulation of a full scene config object (as returned by `preset(name)` or `config()`).
    #[wasm_bindgen(js_name = fromConfig)]
    pub fn from_config(config: JsValue) -> Result<JsSimulation, JsError> {
        hook();
        Self::build(
            sim::SceneConfig::from_value(json_from_js("scene config", config)?).map_err(err)?,
        )
    }

    /// The simulation of `config`, seeded from the browser's entropy when it has no seed.
    fn build(config: sim::SceneConfig) -> Result<JsSimulation, JsError> {
        let config = config.or_seed(entropy_seed).map_err(err)?;
        Ok(JsSimulation {
            inner: sim::Simulation::new(config).map_err(err)?,
            buf: Vec::new(),
        })
    }

    /// The scene config.
    pub fn config(&self) -> Result<JsValue, JsError> {
        to_js(self.inner.config())
    }

    /// Advances `n` control steps with the current driver (`1 <= n <=`
    /// [`sim::MAX_STEPS_PER_CALL`]).
    pub fn step(&mut self, n: usize) -> Result<(), JsError> {
        self.inner.step_checked(n).map_err(err)
    }

    /// Switches to a held manual action (one entry per hinge, in [-1, 1]).
    #[wasm_bindgen(js_name = setAction)]
    pub fn set_action(&mut self, action: &[f64]) -> Result<(), JsError> {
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
        let field = sim::SampledField::Concentration;
        self.inner
            .sample_checked(field, x0, y0, x1, y1, nx, ny, &mut self.buf)
            .map_err(err)?;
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
        let field = sim::SampledField::Vorticity;
        self.inner
            .sample_checked(field, x0, y0, x1, y1, nx, ny, &mut self.buf)
            .map_err(err)?;
        Ok(self.buf.clone())
    }

    /// Wall polylines to draw: `[[[x, y], ...], ...]` (empty in free space).
    pub fn walls(&self) -> Result<JsValue, JsError> {
        to_js(&self.inner.walls())
    }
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
                to_js(&self.inner.iterate_checked().map_err(err)?.to_json())
            }

            /// The learning curve so far.
            pub fn curve(&self) -> Result<JsValue, JsError> {
                to_js(
                    &self
                        .inner
                        .curve()
                        .iter()
                        .map(|r| r.to_json())
                        .collect::<Vec<_>>(),
                )
            }

            /// Iterations completed.
            pub fn iteration(&self) -> f64 {
                self.inner.iteration() as f64
            }

            /// The deployable policy as JSON text.
            #[wasm_bindgen(js_name = policyJson)]
            pub fn policy_json(&self) -> Result<String, JsError> {
                self.inner
                    .policy_json_trained_on("WebAssembly, in the browser")
                    .map_err(err)
            }

            /// A resumable checkpoint as JSON text.
            #[wasm_bindgen(js_name = checkpointJson)]
            pub fn checkpoint_json(&self) -> Result<String, JsError> {
                self.inner.checkpoint_json().map_err(err)
            }
        }
    };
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
    /// `rejection_penalty`, `width_limit`, `width_penalty`, `at_bound`, `straight_channel`,
    /// `layout`, `ring_box`; an unknown key is refused). `budget: "browser"` starts
    /// from `chemoswim::train::browser` (4 environments x 64 steps, hinges that hold at their
    /// limits), `"cli"` from the CLI's `train low` defaults. `ppo` is deep-merged into them.
    pub fn create(config: JsValue) -> Result<JsLowTrainer, JsError> {
        hook();
        let v = json_from_js("training config", config)?;
        let config = crate::train::low_config_from_json(v, entropy_seed).map_err(err)?;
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
    /// `success_radius`, `reward_scale`, `layout`, `ring_box`, ...; an unknown key is refused) may
    /// be given too. Needs the robot's pretrained primitives
    /// loaded (`loadPretrained`).
    pub fn create(config: JsValue) -> Result<JsHighTrainer, JsError> {
        hook();
        let v = json_from_js("training config", config)?;
        let config = crate::train::high_config_from_json(v, entropy_seed).map_err(err)?;
        Ok(JsHighTrainer {
            inner: crate::train::HighTrainer::new(config).map_err(err)?,
        })
    }
}

trainer_methods!(JsHighTrainer, "HighTrainer");

#[cfg(test)]
mod tests;
