//! The native `chemoswim` command line: train, evaluate, reproduce the paper, probe, bench,
//! simulate (the binary is empty on wasm32, where the SDK is the interface). Reference: docs/cli.md.

#[cfg(target_arch = "wasm32")]
fn main() {}

#[cfg(not(target_arch = "wasm32"))]
mod bench_cmd;
#[cfg(not(target_arch = "wasm32"))]
mod cli;
#[cfg(not(target_arch = "wasm32"))]
mod eval_cmd;
#[cfg(not(target_arch = "wasm32"))]
mod eval_high;
#[cfg(not(target_arch = "wasm32"))]
mod failure;
#[cfg(not(target_arch = "wasm32"))]
mod progress;
#[cfg(not(target_arch = "wasm32"))]
mod repro_cmd;
#[cfg(not(target_arch = "wasm32"))]
mod signals;
#[cfg(not(target_arch = "wasm32"))]
mod simulate_cmd;
#[cfg(not(target_arch = "wasm32"))]
mod train_cmd;
#[cfg(not(target_arch = "wasm32"))]
mod train_run;
#[cfg(not(target_arch = "wasm32"))]
mod values;

#[cfg(not(target_arch = "wasm32"))]
fn main() {
    cli::main()
}
