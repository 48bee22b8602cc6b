//! Helpers shared by the integration tests.

// Each test file is its own crate and uses some of these.
#![allow(dead_code)]

use std::process::{Command, Output};

/// Runs the `sim` binary with `args`.
pub fn sim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sim"))
        .args(args)
        .output()
        .expect("sim runs")
}

/// A temporary folder holding one scenario file `name` with `toml`; the folder lives as long as
/// the returned guard.
pub fn scenario_file(name: &str, toml: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let file = dir.path().join(name);
    std::fs::write(&file, toml).expect("the scenario file is written");
    (dir, file)
}
