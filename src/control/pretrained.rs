//! Pretrained policy weights shipped with the crate: compiled into native builds, fetched on demand
//! by the WebAssembly package (which keeps only their names and takes the JSON through [`register`]).
//!
//! Every file under `assets/policies/` was produced by `chemoswim train low` or `train high`
//! (`scripts/train-pretrained.sh`, `scripts/train-chemotaxis.sh`); the command, seed,
//! commit, wall time and final figures are in the file's `meta` and in the `.provenance.json` beside it.

use super::primitives::PrimitiveLibrary;
use crate::error::{Error, Result};
use crate::rl::env::ActionSpace;
use crate::rl::policy::Policy;
use crate::robot::Topology;
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

/// Declares the shipped policies: their names, and (natively, and in unit tests) their JSON
/// compiled into the binary.
macro_rules! shipped {
    ($($name:literal),+ $(,)?) => {
        /// Names of every shipped policy (the files `assets/policies/<name>.json`).
        pub const SHIPPED: &[&str] = &[$($name),+];

        /// The JSON compiled into this build, if any. The WebAssembly package leaves the weights
        /// out (they are 3/4 of its size); its JS side fetches them on demand and hands them to
        /// [`register`].
        fn embedded(name: &str) -> Option<&'static str> {
            #[cfg(any(not(target_arch = "wasm32"), test))]
            {
                [$(($name, include_str!(concat!("../../assets/policies/", $name, ".json")))),+]
                    .into_iter()
                    .find(|(n, _)| *n == name)
                    .map(|(_, t)| t)
            }
            #[cfg(all(target_arch = "wasm32", not(test)))]
            {
                let _ = name;
                None
            }
        }
    };
}

shipped!(
    "flagellar9-propel",
    "flagellar9-reorient",
    "ameboid20-propel",
    "flagellar4-propel",
    "flagellar4-reorient",
    "flagellar9-chemotaxis",
    "ameboid20-chemotaxis",
    "flagellar9-static",
    "flagellar9-vortex",
    "flagellar9-channel",
);

/// Declares a set of research policies: their names (`$list`) and, in native builds only, their
/// JSON (`assets/<$dir>/<name>.json`, found by `$find`). They are artefacts for `repro`'s variants;
/// the WebAssembly package and its npm tarball leave them out.
macro_rules! research {
    ($(#[$doc:meta])* $list:ident, $find:ident, $dir:literal: $($name:literal),+ $(,)?) => {
        $(#[$doc])*
        pub const $list: &[&str] = &[$($name),+];

        /// Their JSON, compiled into native builds.
        fn $find(name: &str) -> Option<&'static str> {
            #[cfg(not(target_arch = "wasm32"))]
            {
                [$(($name, include_str!(concat!("../../assets/", $dir, "/", $name, ".json")))),+]
                    .into_iter()
                    .find(|(n, _)| *n == name)
                    .map(|(_, t)| t)
            }
            #[cfg(target_arch = "wasm32")]
            {
                let _ = name;
                None
            }
        }
    };
}

research!(
    /// Names of the policies trained in the authors' discretisation ([`AUTHORS_SUFFIX`], the
    /// files `assets/authors/<name>.json`, for `repro --authors`); shipped in native builds only.
    AUTHORS, embedded_authors, "authors":
    "flagellar9-propel-authors",
    "flagellar9-reorient-authors",
    "ameboid20-propel-authors",
    "flagellar9-chemotaxis-authors",
    "ameboid20-chemotaxis-authors",
    "flagellar9-static-authors",
    "flagellar9-vortex-authors",
    "flagellar9-channel-authors",
);

research!(
    /// Names of the slow chain's policies (the files `assets/slow/<name>.json`, for `repro
    /// --slow`): its primitives trained with the boxes scaled by [`SLOW_BOX_SCALE`], a higher
    /// level over them, and one over the slow propulsion beside the shipped turn; shipped in
    /// native builds only.
    SLOW, embedded_slow, "slow":
    "flagellar9-propel-slow",
    "flagellar9-reorient-slow",
    "flagellar9-chemotaxis-slow",
    "flagellar9-chemotaxis-slowstroke",
);

/// The slow chain's box scale ([`crate::robot::Robot::with_box_scale`]): at 0.4 the chain swims at
/// the paper's speed (0.018 against 0.017; docs/vortex.md).
pub const SLOW_BOX_SCALE: f64 = 0.4;

/// The research policies compiled into this build (none in the WebAssembly package).
fn embedded_research(name: &str) -> Option<&'static str> {
    embedded_authors(name).or_else(|| embedded_slow(name))
}

/// The suffix of a policy trained in the authors' discretisation (`PointLayout::Nodes` with
/// [`AUTHORS_POINTS`]) instead of the converged default: `flagellar9-propel-authors` is
/// `flagellar9-propel`'s counterpart.
pub const AUTHORS_SUFFIX: &str = "-authors";

/// Force and quadrature points per link of the authors' discretisation (docs/model.md section 3),
/// in the `nodes` layout.
pub const AUTHORS_POINTS: (usize, usize) = (4, 8);

/// The counterpart of the shipped policy `name` trained in the authors' discretisation.
pub fn authors_name(name: &str) -> String {
    format!("{name}{AUTHORS_SUFFIX}")
}

/// Policies handed over at run time (the WebAssembly build, see [`embedded`]).
static REGISTERED: Mutex<BTreeMap<String, Arc<str>>> = Mutex::new(BTreeMap::new());

fn registered(name: &str) -> Option<Arc<str>> {
    REGISTERED
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .get(name)
        .cloned()
}

/// Names of the shipped policies (natively also the research sets, [`AUTHORS`] and [`SLOW`]).
pub fn names() -> Vec<&'static str> {
    let research = AUTHORS.iter().chain(SLOW);
    let research = research.filter(|n| embedded_research(n).is_some());
    SHIPPED.iter().chain(research).copied().collect()
}

/// Whether `name` is a shipped policy (natively also one of [`AUTHORS`] and [`SLOW`]).
pub fn is_shipped(name: &str) -> bool {
    SHIPPED.contains(&name) || embedded_research(name).is_some()
}

fn unknown(name: &str) -> Error {
    Error::invalid(format!(
        "no pretrained policy \"{name}\" (shipped: {})",
        names().join(", ")
    ))
}

/// Hands the JSON of the shipped policy `name` to a build that does not embed the weights (the
/// WebAssembly package). The text is parsed and checked before it is kept.
pub fn register(name: &str, json: &str) -> Result<()> {
    if !SHIPPED.contains(&name) {
        return Err(unknown(name));
    }
    let p = Policy::from_json(json)
        .map_err(|e| Error::invalid(format!("pretrained policy \"{name}\": {e}")))?;
    check_shipped_shape(name, &p)?;
    REGISTERED
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .insert(name.to_string(), Arc::from(json));
    Ok(())
}

/// The robot, hinge count and level a shipped name stands for (`<robot><N>-<skill or training>`).
fn shipped_shape(name: &str) -> Option<(Topology, usize, bool)> {
    let (robot, kind) = name.split_once('-')?;
    // `propel-authors`, `propel-slow`: the kind is the first word
    let kind = kind.split('-').next().unwrap_or(kind);
    let digits = robot.trim_start_matches(|c: char| c.is_ascii_alphabetic());
    let topology = Topology::parse(&robot[..robot.len() - digits.len()]).ok()?;
    let hinges = digits.parse().ok()?;
    Some((topology, hinges, matches!(kind, "propel" | "reorient")))
}

/// Checks that `p` has the shape of the shipped policy `name`: a lower-level one observes the `N`
/// joint angles and acts on them; a higher-level one observes `N` angles, the node concentrations
/// and the primitives, and picks one of 3 adjustments. `meta.robot`/`meta.hinges`, when given,
/// must name the same robot.
fn check_shipped_shape(name: &str, p: &Policy) -> Result<()> {
    let Some((topology, n, low)) = shipped_shape(name) else {
        return Ok(());
    };
    let robot = crate::robot::Robot::new(topology, n, crate::robot::AngleBox::Symmetric)?;
    let (obs, space) = if low {
        (n, ActionSpace::Continuous(n))
    } else {
        let primitives = match topology {
            Topology::Flagellar => super::FLAGELLAR_PRIMITIVES.len(),
            Topology::Ameboid => n,
        };
        (n + robot.nodes() + primitives, ActionSpace::Discrete(3))
    };
    let meta_robot = p.meta().get("robot").and_then(|v| v.as_str());
    let meta_hinges = p.meta().get("hinges").and_then(|v| v.as_u64());
    if p.observation_size() != obs
        || p.action_space() != space
        || meta_robot.is_some_and(|r| r != topology.name())
        || meta_hinges.is_some_and(|h| h != n as u64)
    {
        return Err(Error::invalid(format!(
            "pretrained policy \"{name}\": these weights are not for the {} robot with {n} hinges \
             (they observe {} values with {:?}, meta robot {:?}, hinges {:?}; expected {obs} and {space:?})",
            topology.name(),
            p.observation_size(),
            p.action_space(),
            meta_robot,
            meta_hinges
        )));
    }
    Ok(())
}

/// Whether the weights of `name` are in this build or have been registered.
pub fn is_available(name: &str) -> bool {
    embedded(name).is_some() || embedded_research(name).is_some() || registered(name).is_some()
}

/// Loads the shipped policy `name`.
pub fn load(name: &str) -> Result<Policy> {
    if !is_shipped(name) {
        return Err(unknown(name));
    }
    if let Some(text) = embedded(name).or_else(|| embedded_research(name)) {
        return Ok(Policy::from_json(text)?);
    }
    match registered(name) {
        Some(text) => Ok(Policy::from_json(&text)?),
        None => Err(Error::invalid(format!(
            "pretrained policy \"{name}\" is not loaded: this WebAssembly build fetches the weights \
             on demand (assets/policies/{name}.json); call `await loadPretrained([\"{name}\"])` first"
        ))),
    }
}

/// A shipped policy by name, else the policy file at path `name` (native builds).
pub fn load_or_file(name: &str) -> Result<Policy> {
    if is_shipped(name) {
        return load(name);
    }
    let text = std::fs::read_to_string(name).map_err(|e| {
        Error::invalid(format!(
            "\"{name}\": not a shipped policy ({}) nor a readable file ({e})",
            names().join(", ")
        ))
    })?;
    Ok(Policy::from_json(&text)?)
}

/// The shipped policies a robot's primitive library is made of.
pub fn library_names(topology: Topology, hinges: usize) -> Vec<String> {
    match topology {
        Topology::Flagellar => vec![
            format!("flagellar{hinges}-propel"),
            format!("flagellar{hinges}-reorient"),
        ],
        Topology::Ameboid => vec![format!("ameboid{hinges}-propel")],
    }
}

/// What a higher-level policy was trained for: a quiescent fluid with one source, one with a
/// disturbing source at a right angle (also the general-purpose policy), cellular vortices, or the
/// constricted channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChemotaxisTraining {
    /// One source, quiescent fluid (`<robot><N>-static`).
    Quiescent,
    /// A target and a disturbing source (`<robot><N>-chemotaxis`).
    Disturbed,
    /// Cellular vortices (`<robot><N>-vortex`).
    Vortex,
    /// The constricted channel of Fig. 6 (`<robot><N>-channel`).
    Constriction,
}

/// The shipped higher-level policy for a robot trained under `training`, falling back to the
/// general-purpose `<robot><N>-chemotaxis` when no specific one is shipped for this `N`.
pub fn chemotaxis_policy(
    topology: Topology,
    hinges: usize,
    training: ChemotaxisTraining,
) -> String {
    trained_chemotaxis_policy(topology, hinges, training)
        .unwrap_or_else(|| format!("{}{hinges}-chemotaxis", topology.name()))
}

/// The shipped higher-level policy for a robot trained under exactly `training`, if there is one
/// (no fallback: `None` where [`chemotaxis_policy`] falls back to `<robot><N>-chemotaxis`).
pub fn trained_chemotaxis_policy(
    topology: Topology,
    hinges: usize,
    training: ChemotaxisTraining,
) -> Option<String> {
    let suffix = match training {
        ChemotaxisTraining::Quiescent => "static",
        ChemotaxisTraining::Disturbed => "chemotaxis",
        ChemotaxisTraining::Vortex => "vortex",
        ChemotaxisTraining::Constriction => "channel",
    };
    let name = format!("{}{hinges}-{suffix}", topology.name());
    is_shipped(&name).then_some(name)
}

/// The primitive library of a robot from the shipped policies, if they exist for this `N`.
pub fn library(topology: Topology, hinges: usize) -> Result<PrimitiveLibrary> {
    library_from(topology, hinges, &[])
}

/// The primitive library of a robot from the learned policies `names` (shipped names or files:
/// chain `[propel, reorient]`, ring `[propel]`; empty: the shipped ones, [`library_names`]).
pub fn library_from(
    topology: Topology,
    hinges: usize,
    names: &[String],
) -> Result<PrimitiveLibrary> {
    let shipped = names.is_empty();
    let names = if shipped {
        library_names(topology, hinges)
    } else {
        names.to_vec()
    };
    let want = library_names(topology, hinges).len();
    if names.len() != want {
        return Err(Error::invalid(format!(
            "primitives: the {} library is made of {want} learned policies ({}), got {}",
            topology.name(),
            library_names(topology, hinges).join(", "),
            names.len()
        )));
    }
    // the shipped library: a robot without shipped weights says so ("no pretrained policy ...")
    let get = |n: &String| {
        if shipped {
            load(n)
        } else {
            load_or_file(n).map_err(|e| e.context("primitives"))
        }
    };
    let lib = match topology {
        Topology::Flagellar => PrimitiveLibrary::flagellar(get(&names[0])?, get(&names[1])?)?,
        Topology::Ameboid => PrimitiveLibrary::ameboid(get(&names[0])?)?,
    };
    if lib.hinges() != hinges {
        return Err(Error::invalid(format!(
            "primitives: the policies are for {} hinges, not {hinges}",
            lib.hinges()
        )));
    }
    Ok(lib)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(not(target_arch = "wasm32"))]
    #[test]
    fn every_policy_file_is_shipped_and_loads() {
        for (folder, list) in [("policies", SHIPPED), ("authors", AUTHORS), ("slow", SLOW)] {
            let dir = format!("{}/assets/{folder}", env!("CARGO_MANIFEST_DIR"));
            let mut files: Vec<String> = std::fs::read_dir(dir)
                .unwrap()
                .filter_map(|e| {
                    let name = e.unwrap().file_name().into_string().unwrap();
                    name.strip_suffix(".provenance.json").map(String::from)
                })
                .collect();
            files.sort();
            let mut shipped: Vec<String> = list.iter().map(|s| s.to_string()).collect();
            shipped.sort();
            assert_eq!(files, shipped, "assets/{folder}/*.provenance.json");
            for name in list {
                assert!(is_shipped(name) && is_available(name), "{name}");
                check_shipped_shape(name, &load(name).unwrap()).unwrap();
            }
        }
        for name in AUTHORS {
            let converged = name.strip_suffix(AUTHORS_SUFFIX).unwrap();
            assert!(
                SHIPPED.contains(&converged),
                "{name}: no converged counterpart"
            );
            let meta = load(name).unwrap().meta().clone();
            assert_eq!(meta["layout"], "nodes", "{name}");
            assert_eq!(meta["force_points_per_link"], AUTHORS_POINTS.0, "{name}");
            assert_eq!(
                meta["quadrature_points_per_link"], AUTHORS_POINTS.1,
                "{name}"
            );
        }
        // the slow chain's primitives were trained in its scaled boxes, the higher levels over
        // them (the slow stroke's beside the shipped turn)
        for name in &SLOW[..2] {
            let meta = load(name).unwrap().meta().clone();
            assert_eq!(meta["box_scale"], SLOW_BOX_SCALE, "{name}");
        }
        for (name, turn) in [
            (SLOW[2], "flagellar9-reorient-slow"),
            (SLOW[3], "flagellar9-reorient"),
        ] {
            let meta = load(name).unwrap().meta().clone();
            let want = serde_json::json!(["flagellar9-propel-slow", turn]);
            assert_eq!(meta["primitives"], want, "{name}");
        }
        // the authors' policies are not for the WebAssembly package's registry
        let text = embedded_authors(AUTHORS[0]).unwrap();
        let e = register(AUTHORS[0], text).unwrap_err().to_string();
        assert!(e.contains("no pretrained policy"), "{e}");
    }

    #[test]
    fn registering_checks_the_name_and_the_weights() {
        let e = register("flagellar9-nothing", "{}")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("no pretrained policy \"flagellar9-nothing\""),
            "{e}"
        );
        let e = register("flagellar9-propel", "{\"format\":")
            .unwrap_err()
            .to_string();
        assert!(e.contains("pretrained policy \"flagellar9-propel\""), "{e}");
        let e = load("ameboid7-propel").unwrap_err().to_string();
        assert!(e.contains("shipped: flagellar9-propel"), "{e}");
        let text = embedded("flagellar4-propel").unwrap();
        register("flagellar4-propel", text).unwrap();
        assert_eq!(
            load("flagellar4-propel").unwrap().to_json().unwrap(),
            Policy::from_json(text).unwrap().to_json().unwrap()
        );
    }
}
