//! What the integration tests share: the `skater` binary, the bundled session and the example
//! plan.
#![allow(dead_code)]

pub mod clip;
pub mod synth;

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

/// The column names of a CSV file being read.
pub fn csv_header<R: std::io::Read>(reader: &mut csv::Reader<R>) -> Vec<String> {
    let header = reader.headers().expect("a CSV header");
    header.iter().map(str::to_owned).collect()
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

/// The public real straight's files, where `SKATER_P4_DIR` says.
pub fn p4_map(dir: &Path) -> Option<String> {
    let p4 = std::env::var_os("SKATER_P4_DIR")?;
    let p4 = Path::new(&p4);
    let file = |name: &str| p4.join(name).to_string_lossy().replace('\\', "/");
    let path = dir.join("p4.json");
    std::fs::write(
        &path,
        format!(
            r#"{{"format": "skater-import-map/1", "mass": 81.0,
               "sources": [
                 {{"file": "{q}", "kind": "mat", "rate": 99.9033,
                   "streams": [{{"stream": "mocap/body", "x": "XB", "y": "YB", "z": "ZB",
                                 "point": "right thigh centre of gravity"}},
                               {{"stream": "mocap/left_skate", "x": "XLS", "y": "YLS", "z": "ZLS"}},
                               {{"stream": "mocap/right_skate", "x": "XRS", "y": "YRS", "z": "ZRS"}},
                               {{"stream": "xsens/left_skate", "roll": "LSroll", "unit": "rad"}},
                               {{"stream": "xsens/right_skate", "roll": "RSroll", "unit": "rad"}}]}},
                 {{"file": "{f}", "kind": "mat", "rate": 99.9033,
                   "streams": [{{"stream": "force/left_skate", "f_n": "LSFn", "f_lat": "LSFl"}},
                               {{"stream": "force/right_skate", "f_n": "RSFn", "f_lat": "RSFl"}}]}}]}}"#,
            q = file("Qualysis_data_P4.mat"),
            f = file("measured_forces_P4.mat"),
        ),
    )
    .expect("the map writes");
    Some(path.to_string_lossy().into_owned())
}

/// The public real straight imported into `dir` (`skater import --map`), where
/// `SKATER_P4_DIR` says.
pub fn p4_recording(dir: &Path) -> Option<PathBuf> {
    let map = p4_map(dir)?;
    let out = dir.join("p4.mcap");
    let result = skater(&[
        "import".as_ref(),
        "--map".as_ref(),
        OsStr::new(&map),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(result.status.success(), "{}", stderr(&result));
    Some(out)
}

/// The app over `session` in a kittest harness of `size` points (no window, no GPU).
#[cfg(feature = "app")]
pub fn harness_of_size(
    session: skater::app::Session,
    size: [f32; 2],
) -> egui_kittest::Harness<'static, skater::app::Viewer> {
    let viewer = skater::app::Viewer::new(session, skater::app::RecentFiles::default());
    egui_kittest::Harness::builder()
        .with_size(size)
        .build_ui_state(
            |ui, viewer: &mut skater::app::Viewer| viewer.ui(ui, None),
            viewer,
        )
}

/// [`harness_of_size`] at 1400 × 900.
#[cfg(feature = "app")]
pub fn harness(
    session: skater::app::Session,
) -> egui_kittest::Harness<'static, skater::app::Viewer> {
    harness_of_size(session, [1400.0, 900.0])
}

/// Steps `h` until the app's message contains `text`, at most `steps` steps 20 ms apart (a
/// running job keeps repainting: steps, not runs to a settled frame); the message then, or
/// the last one.
#[cfg(feature = "app")]
pub fn step_until_message(
    h: &mut egui_kittest::Harness<'_, skater::app::Viewer>,
    text: &str,
    steps: usize,
) -> Option<String> {
    for _ in 0..steps {
        h.step();
        if h.state().message().is_some_and(|m| m.text.contains(text)) {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    h.state().message().map(|m| m.text.clone())
}
