//! Prescribed strokes for the flagellar chain: travelling sine and triangle waves.
//!
//! Both are waves whose wavelength equals the body, sampled by the `N` hinges:
//! `theta_i(t) = A f(2 pi (i - 1)/N + w t)` for hinges `i = 1..N`, travelling from the front tip to the
//! rear, so the chain swims towards its front tip (node `X_{N+1}`). (With this sampling the sine wave
//! reproduces docs/model.md's independent reference `U = 0.0227`; sampling the phase at the hinge arclengths
//! `i/(N+1)` instead gives a 10% shorter wave and `U = 0.0261`.) The sine wave of docs/model.md section 6 has `A = 0.09 pi` and `w = 1/A`, so its
//! peak hinge rate is `Omega_hat`; the triangle wave moves every hinge at the full rate `Omega_hat`.

use crate::math::Elementary;

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A travelling-wave gait.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind", deny_unknown_fields)]
pub enum Gait {
    /// `theta_i = A sin(2 pi s_i + w t)` with `w = peak_rate / A`.
    Sine {
        /// Amplitude `A` (rad).
        amplitude: f64,
        /// Peak hinge rate `A w` (<= 1).
        peak_rate: f64,
    },
    /// `theta_i = A tri(2 pi s_i + w t)`, every hinge at the constant rate `rate` (<= 1).
    Triangle {
        /// Amplitude `A` (rad).
        amplitude: f64,
        /// Hinge rate magnitude.
        rate: f64,
    },
}

impl Gait {
    /// The sine wave of docs/model.md section 6: `A = 0.09 pi`, `w = 1/A`.
    pub fn reference_sine() -> Self {
        Gait::Sine {
            amplitude: 0.09 * PI,
            peak_rate: 1.0,
        }
    }

    /// The triangle wave at full hinge rate with amplitude `0.9 theta_hat` for `hinges` hinges.
    pub fn reference_triangle(hinges: usize) -> Self {
        Gait::Triangle {
            amplitude: 0.9 * 2.0 * PI / (hinges + 1) as f64,
            rate: 1.0,
        }
    }

    /// Parses `"sine"` or `"triangle"` into the reference gaits, with optional amplitude override.
    pub fn parse(name: &str, hinges: usize, amplitude: Option<f64>) -> Result<Self> {
        let g = match name {
            "sine" => Gait::reference_sine(),
            "triangle" => Gait::reference_triangle(hinges),
            other => {
                return Err(Error::invalid(format!(
                    "unknown gait \"{other}\" (expected \"sine\" or \"triangle\")"
                )))
            }
        };
        let g = match (g, amplitude) {
            (g, None) => g,
            (Gait::Sine { peak_rate, .. }, Some(a)) => Gait::Sine {
                amplitude: a,
                peak_rate,
            },
            (Gait::Triangle { rate, .. }, Some(a)) => Gait::Triangle { amplitude: a, rate },
        };
        g.validate()?;
        Ok(g)
    }

    /// Checks amplitude > 0 and rate in (0, 1].
    pub fn validate(&self) -> Result<()> {
        let (a, r) = match *self {
            Gait::Sine {
                amplitude,
                peak_rate,
            } => (amplitude, peak_rate),
            Gait::Triangle { amplitude, rate } => (amplitude, rate),
        };
        if !(a.is_finite() && a > 0.0 && r.is_finite() && r > 0.0 && r <= 1.0) {
            return Err(Error::invalid(format!(
                "gait amplitude must be > 0 and rate in (0, 1] (got amplitude {a}, rate {r})"
            )));
        }
        Ok(())
    }

    /// Angular frequency `w`.
    pub fn frequency(&self) -> f64 {
        match *self {
            Gait::Sine {
                amplitude,
                peak_rate,
            } => peak_rate / amplitude,
            Gait::Triangle { amplitude, rate } => 2.0 * PI * rate / (4.0 * amplitude),
        }
    }

    /// Period `2 pi / w`.
    pub fn period(&self) -> f64 {
        2.0 * PI / self.frequency()
    }

    /// Joint angles and hinge rates at time `t` for a chain with `theta.len()` hinges.
    pub fn shape(&self, t: f64, theta: &mut [f64], rates: &mut [f64]) {
        let n = theta.len();
        let w = self.frequency();
        for i in 0..n {
            let phase = 2.0 * PI * i as f64 / n as f64 + w * t;
            let (s, c) = phase.dsin_cos();
            match *self {
                Gait::Sine { amplitude, .. } => {
                    theta[i] = amplitude * s;
                    rates[i] = amplitude * w * c;
                }
                Gait::Triangle { amplitude, rate } => {
                    theta[i] = amplitude * (2.0 / PI) * s.clamp(-1.0, 1.0).dasin();
                    rates[i] = if c >= 0.0 { rate } else { -rate };
                }
            }
        }
    }

    /// The held action over `[t, t + dt]` that tracks the gait from the current angles `theta`:
    /// `a = clamp((theta*(t + dt) - theta) / dt)`.
    pub fn held_action(
        &self,
        t: f64,
        dt: f64,
        theta: &[f64],
        action: &mut [f64],
        scratch: &mut [f64],
    ) {
        self.shape(t + dt, action, scratch);
        for (a, th) in action.iter_mut().zip(theta) {
            *a = ((*a - th) / dt).clamp(-1.0, 1.0);
        }
    }
}

mod run;
pub use run::{run_gait, GaitMode, GaitRun, TrajectoryRow};
