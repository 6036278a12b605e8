//! Helpers shared by the tests that run the real `mrimp` binary: the repository root, the
//! binary itself, per-test temporary directories and the outputs' text.
//!
//! Included with `#[path = "support/cli.rs"] mod cli;`; each test file uses a subset, hence
//! the `dead_code` allowance.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository root (the root package's manifest directory).
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Runs `mrimp` with `args` from the repository root, so relative robot and scenario paths
/// resolve as in the README.
pub fn mrimp(args: &[&str]) -> Output {
    match Command::new(env!("CARGO_BIN_EXE_mrimp"))
        .args(args)
        .current_dir(root())
        .output()
    {
        Ok(o) => o,
        Err(e) => panic!("cannot start mrimp: {e}"),
    }
}

/// `mrimp-<suite>-<tag>-<pid>` under the system temp dir, removed if it exists and not
/// created (for runs that must create their output directory themselves).
pub fn absent_dir(suite: &str, tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mrimp-{suite}-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// [`absent_dir`], then created empty.
pub fn empty_dir(suite: &str, tag: &str) -> PathBuf {
    let dir = absent_dir(suite, tag);
    let _ = std::fs::create_dir_all(&dir);
    dir
}

/// A process output stream as text.
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// `dir/summary.json`, or `Null` when it is missing or unreadable (the caller's assertion
/// then names what was expected).
pub fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap_or_default();
    serde_json::from_str(&text).unwrap_or(serde_json::Value::Null)
}
