//! What the integration tests share: the `skater` binary, the bundled session and the example
//! plan.
#![allow(dead_code)]

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the `skater` binary with `args`.
pub fn skater<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skater"))
        .args(args)
        .output()
        .expect("the skater binary runs")
}

/// A file of the repository.
pub fn repo_file(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// The bundled session, `recordings/sample.mcap`.
pub fn sample() -> PathBuf {
    repo_file("recordings/sample.mcap")
}

/// A copy of the bundled session in `dir` (for commands that write into it).
pub fn sample_copy(dir: &Path) -> String {
    let path = dir.join("s.mcap");
    std::fs::copy(sample(), &path).expect("the bundled session copies");
    path.to_string_lossy().into_owned()
}

/// Standard error of a finished command, as text.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}
