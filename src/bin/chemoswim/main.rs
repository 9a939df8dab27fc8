//! The native `chemoswim` command line: probe, bench, simulate (and the trainers as they land).
//!
//! Every subcommand reports bad input as a one-line error on stderr with exit status 2.

#[cfg(target_arch = "wasm32")]
fn main() {}

#[cfg(not(target_arch = "wasm32"))]
mod eval_cmd;
#[cfg(not(target_arch = "wasm32"))]
mod eval_high;
#[cfg(not(target_arch = "wasm32"))]
mod native;
#[cfg(not(target_arch = "wasm32"))]
mod train_cmd;
#[cfg(not(target_arch = "wasm32"))]
fn main() {
    native::main()
}
