//! Records the commit the crate is built from as `CHEMOSWIM_COMMIT` (the `provenance.json` of a
//! training run and the header of a `repro` report cite it): `git rev-parse HEAD` when the crate
//! is the top level of a git checkout, else `unknown` (a crate unpacked from a registry, or one
//! vendored inside another repository, does not record that repository's commit). A build from a
//! tree whose sources differ from that commit (`git status` shows a change under `src`, `assets`,
//! `Cargo.toml`, `Cargo.lock` or `build.rs`, untracked files under them included) records
//! `<commit>+modified`, so that a run made with uncommitted code does not claim a commit. Cargo
//! reruns this when `HEAD`, the branch it points to, the packed refs, the index or those sources
//! change.

use std::path::{Path, PathBuf};
use std::process::Command;

/// What the binary is built from: a change to any of these makes the build `+modified`.
const SOURCES: [&str; 5] = ["src", "assets", "Cargo.toml", "Cargo.lock", "build.rs"];

/// The trimmed stdout of `git args` run in `dir`, if it succeeds (and is not empty).
fn git(dir: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .current_dir(dir)
        .args(args)
        .output()
        .ok()?;
    let s = String::from_utf8(out.stdout).ok()?.trim().to_string();
    (out.status.success() && !s.is_empty()).then_some(s)
}

/// `path` as git printed it, relative to `dir` unless absolute.
fn resolve(dir: &Path, path: &str) -> PathBuf {
    let p = PathBuf::from(path);
    if p.is_absolute() {
        p
    } else {
        dir.join(p)
    }
}

/// Reruns this script when `path` changes (only if it exists: cargo would rerun it on every build
/// for a missing one, e.g. a branch that lives in `packed-refs` only).
fn watch(path: &Path) {
    if path.exists() {
        println!("cargo:rerun-if-changed={}", path.display());
    }
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    let top = git(&manifest, &["rev-parse", "--show-toplevel"]);
    let commit = match top {
        Some(top) if same(Path::new(&top), &manifest) => {
            if let Some(dir) = git(&manifest, &["rev-parse", "--git-dir"]) {
                let dir = resolve(&manifest, &dir);
                watch(&dir.join("HEAD"));
                // a worktree keeps HEAD of its own and the refs in the common directory
                let common = git(&manifest, &["rev-parse", "--git-common-dir"])
                    .map(|c| resolve(&manifest, &c))
                    .unwrap_or(dir.clone());
                watch(&common.join("packed-refs"));
                if let Some(branch) = git(&manifest, &["symbolic-ref", "-q", "HEAD"]) {
                    watch(&common.join(branch));
                }
                watch(&dir.join("index"));
            }
            for source in SOURCES {
                watch(&manifest.join(source));
            }
            match git(&manifest, &["rev-parse", "HEAD"]) {
                Some(head) => {
                    let mut status = vec!["status", "--porcelain", "--"];
                    status.extend(SOURCES);
                    // `git` gives None for an empty (clean) status
                    match git(&manifest, &status) {
                        Some(_) => format!("{head}+modified"),
                        None => head,
                    }
                }
                None => "unknown".into(),
            }
        }
        _ => "unknown".into(),
    };
    println!("cargo:rustc-env=CHEMOSWIM_COMMIT={commit}");
    // the sources whose change makes a build `+modified`, for the test that checks the suffix
    println!("cargo:rustc-env=CHEMOSWIM_SOURCES={}", SOURCES.join(" "));
}
