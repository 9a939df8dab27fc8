//! Training presets for a short interactive budget (the in-browser trainer): few environments,
//! short rollouts, and, for the chain's lower level, hinges that hold at their limits.
//!
//! The CLI's defaults ([`low_config`], [`high_config`]) are tuned for long native runs of 1024
//! samples per iteration. Cut to the page's budget of 4 environments x 64 steps with the same update
//! (5 epochs of 64-sample minibatches, 4x as many gradient steps per sample), a chain N=9 drifts into
//! its joint limits within ~40 iterations. Under the model's rejection rule (docs/model.md section 2) a step
//! that would take any hinge out of its box is replaced by the null action; once the policy's mean
//! sits at the limits nearly every exploratory step is rejected, every rejected step earns the same
//! zero reward, the advantages vanish and the run never leaves (seed 1: 98 % of steps rejected from
//! iteration 40, 100 % at 100). With [`AtBound::Hold`] a hinge at its stop holds and the others go on,
//! so the robot keeps moving and the pressure reward keeps its gradient: the same budget reaches a
//! forward speed of 0.02 L per time unit in 50-65 iterations (13-17 thousand steps, seeds 1-4), where
//! the CLI's defaults at their own budget need ~100 iterations (100 thousand steps). The trained
//! policy records `at_bound: "hold"` and is driven with it (docs/training.md, "In the browser").
//!
//! The ring (ameboid N=20) keeps the rejection rule and its rejection penalty: holding, its policy
//! stops deforming (the reward falls from 0.08 to 0 within 80 iterations, seed 1) and it never swims,
//! while with rejection and the penalty the same budget steadily learns to stay admissible (reward
//! per step from -0.74 to -0.29 and rejected steps from 74 % to 32 % over 200 iterations), the
//! stage the CLI's run also goes through before it starts to swim (after ~130 thousand steps).

use super::high::{high_config, HighTrainConfig};
use super::low::{low_config, LowTrainConfig};
use crate::dynamics::AtBound;
use crate::env::high::HighEnvConfig;
use crate::env::low::{LowEnvConfig, Skill};
use crate::robot::Topology;

/// Which defaults a short-form training config starts from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Budget {
    /// This module's presets for a short interactive run (the default of the SDK's short form).
    Browser,
    /// The CLI's `train low` / `train high` defaults.
    Cli,
}

impl Budget {
    /// Parses `"browser"` or `"cli"`.
    pub fn parse(s: &str) -> crate::Result<Self> {
        match s {
            "browser" => Ok(Budget::Browser),
            "cli" => Ok(Budget::Cli),
            o => Err(crate::Error::invalid(format!(
                "unknown budget \"{o}\" (expected \"browser\" or \"cli\")"
            ))),
        }
    }

    /// The lower-level environment defaults for this budget.
    pub fn low_env(self, robot: Topology, hinges: usize, skill: Skill) -> LowEnvConfig {
        match self {
            Budget::Browser => browser_low_env(robot, hinges, skill),
            Budget::Cli => LowEnvConfig::new(robot, hinges, skill),
        }
    }

    /// The lower-level trainer defaults for this budget.
    pub fn low_config(self, env: LowEnvConfig, seed: u64) -> LowTrainConfig {
        match self {
            Budget::Browser => browser_low_config(env, seed),
            Budget::Cli => low_config(env, seed),
        }
    }

    /// The higher-level trainer defaults for this budget.
    pub fn high_config(self, env: HighEnvConfig, seed: u64) -> HighTrainConfig {
        match self {
            Budget::Browser => browser_high_config(env, seed),
            Budget::Cli => high_config(env, seed),
        }
    }
}

/// The lower-level environment of a browser run: the CLI's ([`LowEnvConfig::new`]), with hinges
/// that hold at their limits ([`AtBound::Hold`]) for the chain.
pub fn browser_low_env(robot: Topology, hinges: usize, skill: Skill) -> LowEnvConfig {
    let cli = LowEnvConfig::new(robot, hinges, skill);
    match robot {
        Topology::Flagellar => LowEnvConfig {
            at_bound: AtBound::Hold,
            ..cli
        },
        Topology::Ameboid => cli,
    }
}

/// The lower-level PPO settings of a browser run: [`low_config`] with 4 environments x 64 steps
/// and 64-sample minibatches per iteration.
pub fn browser_low_config(env: LowEnvConfig, seed: u64) -> LowTrainConfig {
    let mut c = low_config(env, seed);
    c.ppo.num_envs = 4;
    c.ppo.steps_per_env = 64;
    c.ppo.minibatch_size = 64;
    c
}

/// The higher-level PPO settings of a browser run: [`high_config`] with 4 environments x 32
/// decisions, 32-sample minibatches and a learning rate of 1e-3.
///
/// Measured on the chain N=9 in the static scenario (10 trials, seeds 1-10, `chemoswim eval high`):
/// the coarse pick alone reaches the source in 271 time units on average; after 160 iterations of
/// this preset (20 thousand decisions) the policy takes 176, where the page's former budget (4 x 16
/// decisions, learning rate 3e-4, 4 epochs) still took 518 after 60 iterations and the CLI's
/// defaults 207 after 80 iterations (41 thousand decisions).
pub fn browser_high_config(env: HighEnvConfig, seed: u64) -> HighTrainConfig {
    let mut c = high_config(env, seed);
    c.ppo.num_envs = 4;
    c.ppo.steps_per_env = 32;
    c.ppo.minibatch_size = 32;
    c.ppo.learning_rate = 1e-3;
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::train::LowTrainer;

    #[test]
    fn budgets_parse_by_name_and_the_cli_budget_is_the_clis() {
        assert_eq!(Budget::parse("browser").unwrap(), Budget::Browser);
        let e = Budget::parse("phone").unwrap_err().to_string();
        assert!(e.contains("phone") && e.contains("browser"), "{e}");
        let env = LowEnvConfig::new(Topology::Flagellar, 9, Skill::Propel);
        assert_eq!(
            Budget::Cli.low_env(Topology::Flagellar, 9, Skill::Propel),
            env
        );
        assert_eq!(Budget::Cli.low_config(env, 3), low_config(env, 3));
        let b = Budget::Browser.low_env(Topology::Flagellar, 9, Skill::Propel);
        assert_eq!(b.at_bound, AtBound::Hold);
        let ring = Budget::Browser.low_env(Topology::Ameboid, 20, Skill::Propel);
        assert_eq!(
            ring,
            LowEnvConfig::new(Topology::Ameboid, 20, Skill::Propel)
        );
        let c = Budget::Browser.low_config(b, 3);
        assert_eq!((c.ppo.num_envs, c.ppo.steps_per_env), (4, 64));
        assert_eq!(c.ppo.seed, 3);
    }

    #[test]
    fn the_browser_preset_keeps_the_chain_moving_where_rejection_locks_it() {
        // 30 iterations of the page's budget (7680 steps): with rejection the chain N=9 is already
        // mostly rejected (seed 1: ~84 % in iterations 21-30); holding at the limits, no step is
        // rejected and it has begun to swim.
        let run = |at_bound| {
            let env = LowEnvConfig {
                at_bound,
                ..LowEnvConfig::new(Topology::Flagellar, 9, Skill::Propel)
            };
            let mut t = LowTrainer::new(browser_low_config(env, 1)).unwrap();
            for _ in 0..20 {
                t.iterate();
            }
            let (mut speed, mut rejected) = (0.0, 0.0);
            for _ in 0..10 {
                let r = t.iterate();
                speed += r.metric("forward_velocity") / 10.0;
                rejected += r.metric("rejected") / 10.0;
            }
            (speed, rejected)
        };
        let (speed_reject, rejected) = run(AtBound::Reject);
        let (speed_hold, held_rejected) = run(AtBound::Hold);
        assert!(
            rejected > 0.6,
            "rejection: {rejected} of the steps rejected"
        );
        assert!(held_rejected < 0.05, "hold: {held_rejected} rejected");
        assert!(
            speed_hold > 0.005 && speed_hold > 5.0 * speed_reject.abs(),
            "speed {speed_hold} (hold) vs {speed_reject} (reject)"
        );
    }
}
