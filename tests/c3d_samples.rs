//! The C3D files of other projects' test suites (c3dio's `tests/`, ezc3d's `test/c3dFiles`;
//! never committed: `SKATER_C3D_SAMPLES` names a folder of them) read as `ezc3d` reads them:
//! per marker the same valid frames and first position, per analog channel the same
//! values; a file ezc3d refuses may be refused, with a reason. Needs ezc3d in the Python of
//! `SKATER_VENV` (default `/var/tmp/skater-venv`).

use serde_json::Value;
use skater::recording::import::{LabContents, read_lab_file};
use std::path::{Path, PathBuf};

/// Agreement with ezc3d on one file, in words for the table.
fn compare(ours: &LabContents, theirs: &Value) -> Result<String, String> {
    let mut markers = 0;
    let mut analogs = 0;
    for channel in theirs["channels"].as_array().into_iter().flatten() {
        let label = channel["label"].as_str().unwrap_or_default();
        let kind = channel["kind"].as_str().unwrap_or_default();
        // Channels by their place among those of their kind: labels may repeat.
        let place = if kind == "marker" { markers } else { analogs };
        let Some(mine) = (ours.channels.iter()).filter(|c| c.kind == kind).nth(place) else {
            return Err(format!("{kind} `{label}` missing"));
        };
        if mine.label.trim() != label.trim() {
            return Err(format!(
                "{kind} {}: `{}`, ezc3d `{label}`",
                place + 1,
                mine.label
            ));
        }
        let number = |v: &Value| v.as_f64();
        let (seen, samples) = (channel["seen"].as_u64(), channel["samples"].as_u64());
        if kind == "marker" && Some(mine.seen as u64) != seen {
            return Err(format!(
                "marker `{label}`: {} valid frames, ezc3d {seen:?}",
                mine.seen
            ));
        }
        if Some(mine.samples as u64) != samples {
            return Err(format!(
                "{kind} `{label}`: {} samples, ezc3d {samples:?}",
                mine.samples
            ));
        }
        let first: Option<Vec<f64>> = channel["first"]
            .as_array()
            .map(|a| a.iter().filter_map(number).collect());
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-4 * (1.0 + b.abs());
        let same_first = match (&mine.first, &first) {
            (Some(a), Some(b)) => a.len() == b.len() && a.iter().zip(b).all(|(x, y)| close(*x, *y)),
            (None, None) => true,
            _ => false,
        };
        if !same_first {
            return Err(format!(
                "{kind} `{label}`: first value {:?}, ezc3d {first:?}",
                mine.first
            ));
        }
        match kind {
            "marker" => markers += 1,
            _ => analogs += 1,
        }
    }
    Ok(format!(
        "{markers} markers, {analogs} analog channels as ezc3d"
    ))
}

#[test]
#[ignore = "needs SKATER_C3D_SAMPLES (other projects' C3D files) and ezc3d"]
fn other_projects_c3d_files_read_as_ezc3d_reads_them() {
    let dir = PathBuf::from(std::env::var("SKATER_C3D_SAMPLES").expect("SKATER_C3D_SAMPLES"));
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("c3d")))
        .collect();
    files.sort();
    let venv = std::env::var("SKATER_VENV").unwrap_or("/var/tmp/skater-venv".into());
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/third_party/ezc3d_contents.py");
    let out = std::process::Command::new(Path::new(&venv).join("bin/python"))
        .arg(script)
        .args(&files)
        .output()
        .expect("python with ezc3d runs");
    let lines: Vec<Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect();
    let (mut agree, mut differ, mut both_refuse, mut we_refuse, mut they_refuse) =
        (0, Vec::new(), 0, Vec::new(), 0);
    for file in &files {
        let name = file.file_name().unwrap().to_string_lossy();
        let theirs = lines
            .iter()
            .find(|l| l["file"].as_str() == Some(&*file.to_string_lossy()));
        let bytes = std::fs::read(file).unwrap();
        let ours = read_lab_file(file, &bytes);
        let verdict = match (&ours, theirs.filter(|t| t.get("error").is_none())) {
            (Ok(ours), Some(theirs)) => match compare(ours, theirs) {
                Ok(words) => {
                    agree += 1;
                    words
                }
                Err(e) => {
                    differ.push(format!("{name}: {e}"));
                    format!("DIFFERS: {e}")
                }
            },
            (Err(e), Some(_)) => {
                we_refuse.push(format!("{name}: {e}"));
                format!("REFUSED where ezc3d reads it: {e}")
            }
            (Err(e), None) => {
                both_refuse += 1;
                format!("refused, as by ezc3d: {e}")
            }
            (Ok(_), None) => {
                they_refuse += 1;
                let why = theirs
                    .and_then(|t| t["error"].as_str())
                    .unwrap_or("no output");
                format!("read; ezc3d refuses it ({why})")
            }
        };
        println!("{name:<70} {verdict}");
    }
    println!(
        "{} files: {agree} as ezc3d reads them, {} differ, {} refused that ezc3d reads, {both_refuse} refused by both, {they_refuse} read that ezc3d refuses",
        files.len(),
        differ.len(),
        we_refuse.len()
    );
    assert!(
        differ.is_empty() && we_refuse.is_empty(),
        "{differ:#?}\n{we_refuse:#?}"
    );
}
