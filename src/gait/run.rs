//! Running a prescribed gait and measuring the swimming speed (`chemoswim simulate`).

use crate::dynamics::{Swimmer, SwimmerConfig};
use crate::error::{Error, Result};
use crate::gait::Gait;
use crate::robot::Topology;
use serde::{Deserialize, Serialize};

/// How the gait drives the swimmer.
#[cfg_attr(not(target_arch = "wasm32"), derive(clap::ValueEnum))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GaitMode {
    /// The exact continuous-time shape path (rates vary within a control step).
    Continuous,
    /// The controller's view: a held action per control step tracking the gait.
    Held,
}

/// One row of a trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrajectoryRow {
    /// Time.
    pub time: f64,
    /// Centroid.
    pub centroid: [f64; 2],
    /// Heading (mean link orientation).
    pub heading: f64,
    /// Front-minus-rear tip pressure averaged over the step.
    pub pressure_difference: f64,
}

/// Result of a gait run.
#[derive(Debug, Clone, Serialize)]
pub struct GaitRun {
    /// Trajectory, one row per control step (row 0 is the start).
    pub rows: Vec<TrajectoryRow>,
    /// Mean centroid speed over whole periods (`|displacement| / time`).
    pub mean_speed: f64,
    /// Mean rotation rate (heading change / time).
    pub mean_rotation_rate: f64,
    /// Time integrated.
    pub duration: f64,
}

/// Runs `gait` on a chain for `periods` gait periods. In continuous mode the step is adjusted to a
/// whole number of steps per period (the nearest to `config.dt`), so the mean is over whole periods.
pub fn run_gait(
    config: SwimmerConfig,
    gait: Gait,
    periods: f64,
    mode: GaitMode,
) -> Result<GaitRun> {
    if config.robot.topology != Topology::Flagellar {
        return Err(Error::invalid(
            "prescribed gaits are defined for the flagellar robot",
        ));
    }
    gait.validate()?;
    if !(periods.is_finite() && periods > 0.0 && periods <= 1e5) {
        return Err(Error::invalid(format!(
            "periods must be in (0, 1e5] (got {periods})"
        )));
    }
    let mut config = config;
    if mode == GaitMode::Continuous {
        // a whole number of steps per period, so that the mean is over whole periods exactly
        let per = (gait.period() / config.dt).round().max(1.0);
        config.dt = gait.period() / per;
        if matches!(gait, Gait::Triangle { .. }) {
            // the triangle's rates jump inside a step: the Gauss samples assume a smooth path
            config.integrator = crate::dynamics::Integrator::Midpoint { substeps: 40 };
        }
    }
    let mut sw = Swimmer::new(config)?;
    let n = config.robot.hinges;
    let dt = config.dt;
    let mut theta = vec![0.0; n];
    let mut rates = vec![0.0; n];
    gait.shape(0.0, &mut theta, &mut rates);
    let mut st = sw.state().clone();
    st.theta.copy_from_slice(&theta);
    sw.set_state(st)
        .map_err(|e| Error::invalid(format!("the gait's initial shape: {e}")))?;
    let steps = ((periods * gait.period()) / dt).round().max(1.0) as usize;
    let mut rows = Vec::with_capacity(steps + 1);
    let row = |sw: &mut Swimmer| {
        let (c, h) = sw.centroid_and_heading();
        let p = sw.node_pressures();
        TrajectoryRow {
            time: sw.state().time,
            centroid: c,
            heading: h,
            pressure_difference: p[p.len() - 1] - p[0],
        }
    };
    rows.push(row(&mut sw));
    let mut action = vec![0.0; n];
    for _ in 0..steps {
        match mode {
            GaitMode::Continuous => sw.step_prescribed(&|t, th, ra| gait.shape(t, th, ra))?,
            GaitMode::Held => {
                let t = sw.state().time;
                gait.held_action(t, dt, &sw.state().theta.clone(), &mut action, &mut rates);
                sw.step(&action)?;
            }
        }
        rows.push(row(&mut sw));
    }
    let (first, last) = (rows[0], rows[rows.len() - 1]);
    let duration = last.time - first.time;
    let d = ((last.centroid[0] - first.centroid[0]).powi(2)
        + (last.centroid[1] - first.centroid[1]).powi(2))
    .sqrt();
    Ok(GaitRun {
        mean_speed: d / duration,
        mean_rotation_rate: (last.heading - first.heading) / duration,
        duration,
        rows,
    })
}
