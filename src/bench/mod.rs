//! `chemoswim bench`: control steps per second on one thread, and where the time goes.
//!
//! The benchmark's scene is here for every target: a robot with the default discretisation and
//! integrator, driven by the same travelling-wave actions ([`run_steps`]). Natively this module
//! also times it ([`run`], [`run_channel`]); WebAssembly has no clock of its own, so the SDK's
//! `benchSteps` runs [`run_steps`] and JavaScript times the calls.

#[cfg(not(target_arch = "wasm32"))]
mod timing;
#[cfg(not(target_arch = "wasm32"))]
pub use timing::*;

use crate::dynamics::{Swimmer, SwimmerConfig};
use crate::error::{Error, Result};
use crate::math::Elementary;
use crate::robot::{Robot, Topology};
use crate::sim::MAX_STEPS_PER_CALL;

/// The benchmark's action at control step `k` for a robot of `n` hinges: a travelling wave
/// `cos(2 pi i / n + 3 t)` at `t = 0.2 k`.
fn action_at(k: usize, n: usize, out: &mut [f64]) {
    let t = 0.2 * k as f64;
    for (i, a) in out.iter_mut().enumerate() {
        *a = (2.0 * std::f64::consts::PI * i as f64 / n as f64 + 3.0 * t).dcos();
    }
}

/// Runs `steps` (at most [`MAX_STEPS_PER_CALL`]) control steps of the benchmark's scene on a
/// `robot` (`"flagellar"` or `"ameboid"`) with `hinges` hinges, from its rest shape; returns the
/// number of Stokes solves. The SDK's `benchSteps`: a call blocks its thread, so a longer run is
/// made of several calls.
pub fn run_steps(robot: &str, hinges: usize, steps: usize) -> Result<u64> {
    let r = match Topology::parse(robot)? {
        Topology::Flagellar => Robot::flagellar(hinges),
        Topology::Ameboid => Robot::ameboid(hinges),
    }?;
    if steps > MAX_STEPS_PER_CALL {
        return Err(Error::refused(format!(
            "benchSteps: steps must be at most {MAX_STEPS_PER_CALL} (got {steps}); call it repeatedly"
        )));
    }
    let mut sw = Swimmer::new(SwimmerConfig::new(r))?;
    let mut a = vec![0.0; hinges];
    for k in 0..steps {
        action_at(k, hinges, &mut a);
        sw.step(&a)?;
    }
    Ok(sw.solves())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scene_runs_and_counts_its_solves() {
        assert_eq!(run_steps("flagellar", 3, 0).unwrap(), 0);
        let five = run_steps("flagellar", 3, 5).unwrap();
        assert!(five >= 5, "{five} solves in 5 steps");
        // deterministic: the same call, the same count; more steps, more solves
        assert_eq!(run_steps("flagellar", 3, 5).unwrap(), five);
        assert!(run_steps("flagellar", 3, 10).unwrap() > five);
        assert!(run_steps("ameboid", 6, 2).unwrap() >= 2);
    }

    #[test]
    fn bad_arguments_are_refused_by_name() {
        let e = run_steps("flagellar", 3, MAX_STEPS_PER_CALL + 1).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "benchSteps: steps must be at most 10000 (got {}); call it repeatedly",
                MAX_STEPS_PER_CALL + 1
            )
        );
        let e = run_steps("blob", 9, 1).unwrap_err().to_string();
        assert!(e.contains("blob"), "{e}");
        assert!(run_steps("flagellar", 0, 1).is_err());
    }

    #[test]
    fn the_wave_is_the_native_benchmarks() {
        let mut a = [0.0; 4];
        action_at(0, 4, &mut a);
        let want = [1.0, 0.0, -1.0, 0.0];
        for (x, w) in a.iter().zip(want) {
            assert!((x - w).abs() < 1e-12, "{a:?}");
        }
        action_at(5, 4, &mut a);
        assert!((a[0] - 3.0f64.dcos()).abs() < 1e-12);
    }
}
