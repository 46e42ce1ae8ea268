//! What the CLI's test files share: the repository's root, its fixtures, and a run of the
//! binary from the root. Each test file uses some of them.
#![allow(dead_code)]

use std::path::PathBuf;

use assert_cmd::Command;

/// The repository's root, where the commands run.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A file under `fixtures/`, as an argument.
pub fn fixture(p: &str) -> String {
    root().join("fixtures").join(p).display().to_string()
}

/// `gaitcal ARGS` run from the root: its exit code, stdout and stderr.
pub fn gaitcal(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_gaitcal"))
        .current_dir(root())
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
