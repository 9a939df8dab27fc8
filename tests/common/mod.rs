//! Helpers shared by the integration tests.
#![allow(clippy::disallowed_methods)] // test inputs and references, not the library's numerics
#![allow(dead_code)]

/// A tiny deterministic generator for test inputs (independent of the crate's RNG).
pub struct Lcg(u64);

impl Lcg {
    pub fn new(seed: u64) -> Self {
        Lcg(seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407))
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The body of `robot` with joint angles `amp sin(i) theta_hat` and hinge rates `cos(0.7 i)`, its
/// centroid placed at `c` with heading `heading`, then moved rigidly by `shift`.
pub fn bent_body(
    robot: chemoswim::Robot,
    c: [f64; 2],
    heading: f64,
    amp: f64,
    shift: [f64; 2],
) -> chemoswim::stokes::LinkBody {
    use chemoswim::{Swimmer, SwimmerConfig};
    let mut sw = Swimmer::new(SwimmerConfig::new(robot)).unwrap();
    let mut s = sw.state().clone();
    for (i, t) in s.theta.iter_mut().enumerate() {
        *t = amp * (i as f64).sin() * robot.theta_hat();
    }
    sw.set_state(s).unwrap();
    sw.place(c, heading);
    let st = sw.state().clone();
    let rates: Vec<f64> = (0..robot.hinges).map(|i| (0.7 * i as f64).cos()).collect();
    let mut body = chemoswim::stokes::LinkBody::default();
    let o = [st.origin[0] + shift[0], st.origin[1] + shift[1]];
    robot.fill_body(o, st.angle, &st.theta, &rates, &mut body);
    body
}

/// Largest difference of velocity (as a vector) and rotation rate between two rigid motions,
/// relative to the larger of `b`'s speed and rotation rate.
pub fn motion_difference(
    a: chemoswim::stokes::RigidMotion,
    b: chemoswim::stokes::RigidMotion,
) -> f64 {
    let scale = b.velocity[0]
        .hypot(b.velocity[1])
        .max(b.rotation_rate.abs());
    (a.velocity[0] - b.velocity[0])
        .hypot(a.velocity[1] - b.velocity[1])
        .max((a.rotation_rate - b.rotation_rate).abs())
        / scale
}

/// Runs the `chemoswim` binary with `args` and `stdin`: (exit status, stdout, stderr).
pub fn run(args: &[&str], stdin: &str) -> (i32, String, String) {
    use std::io::Write;
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_chemoswim"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// A fresh temporary folder for the test `name`.
pub fn temp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("chemoswim-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A PPO file small enough for a training iteration to take a fraction of a second.
pub fn tiny_ppo(dir: &std::path::Path) -> String {
    let p = dir.join("ppo.json");
    std::fs::write(
        &p,
        r#"{"num_envs":2,"steps_per_env":16,"hidden":[8],"minibatch_size":16,"update_epochs":1}"#,
    )
    .unwrap();
    p.to_str().unwrap().to_string()
}
