//! The real `ggl` binary, run in temporary folders.

mod data_import;
mod data_prepare;
mod data_synth;
mod default_model;
mod eval;
mod no_model;
mod reconstruct;
mod scan_render;
mod train;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `ggl` binary cargo built for these tests.
pub fn ggl() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ggl"))
}

/// A file of the repository.
pub fn repo_file(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

/// A sparse scan of the torus asset (`ggl scan`, seed 0), written to `dir/scan.ply`.
pub fn torus_scan(dir: &Path) -> PathBuf {
    let scan = dir.join("scan.ply");
    let (out, _, stderr) = run(ggl()
        .args(["scan", "--mode", "sparse", "--input"])
        .arg(repo_file("assets/meshes/torus.ply"))
        .arg("--out")
        .arg(&scan));
    assert!(out.status.success(), "{stderr}");
    scan
}

/// Run and return the output, with stdout and stderr as text.
pub fn run(cmd: &mut Command) -> (Output, String, String) {
    let out = cmd.output().expect("ggl runs");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    (out, stdout, stderr)
}

/// Assert a failure with a one-line error that mentions `needle`, and no panic.
pub fn assert_clean_failure(out: &Output, stderr: &str, needle: &str) {
    assert!(
        !out.status.success(),
        "expected failure, got success; stderr: {stderr}"
    );
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    assert!(stderr.starts_with("error: "), "stderr: {stderr}");
    assert!(stderr.contains(needle), "stderr lacks {needle:?}: {stderr}");
    let line = stderr.lines().next().unwrap_or_default();
    let parts: Vec<&str> = line.split(": ").collect();
    assert!(
        parts.windows(2).all(|w| w[0] != w[1]),
        "a cause is printed twice: {stderr}"
    );
}
