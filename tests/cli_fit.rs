//! `skater fit` and `skater whatif`: reports, saving into the recording, refused arguments.

mod common;

use common::{sample_copy, skater};
use skater::recording::store::load;
use std::path::Path;

#[test]
fn fit_writes_the_report_and_saves_into_the_recording() {
    let dir = tempfile::tempdir().unwrap();
    let rec = sample_copy(dir.path());
    let json = dir.path().join("fit.json");
    let csv = dir.path().join("sens.csv");
    let out = skater(&[
        "fit",
        &rec,
        "--straight",
        "2",
        "--fit",
        "k1,mu",
        "--starts",
        "1",
        "--json",
        json.to_str().unwrap(),
        "--sensitivity",
        csv.to_str().unwrap(),
        "--save",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("Table 18") && stdout.contains("Table 24"),
        "{stdout}"
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(report["format"], "skater-fit/1");
    let segment = &report["segments"][0];
    assert_eq!(segment["kind"], "straight");
    assert_eq!(segment["index"], 1);
    let constants = segment["constants"].as_object().unwrap();
    assert_eq!(
        constants.keys().collect::<Vec<_>>(),
        ["k1", "mu"],
        "only the fitted constants"
    );
    for c in constants.values() {
        let (lo, value, hi) = (
            c["lo"].as_f64().unwrap(),
            c["value"].as_f64().unwrap(),
            c["hi"].as_f64().unwrap(),
        );
        assert!(lo <= value && value <= hi && c["identifiable"].is_boolean());
    }
    let split = &segment["power"]["split"];
    let sum: f64 = ["x", "y", "z"]
        .iter()
        .map(|k| split[k].as_f64().unwrap())
        .sum();
    assert!((sum - 1.0).abs() < 1e-9);
    for k in ["x_b", "y_b", "vx_b", "vy_b", "f_n"] {
        assert!(segment["residuals"][k].as_f64().unwrap() >= 0.0);
    }
    let sensitivity = std::fs::read_to_string(&csv).unwrap();
    assert!(
        sensitivity.starts_with("kind,index,constant,value,J\n")
            && sensitivity.lines().count() > 20
    );
    let (saved, _) = load(Path::new(&rec)).unwrap();
    assert!(saved.attachments.contains_key("fit.json"));
    let speed = &saved.derived["fit/speed"];
    assert!(speed.len() > 100 && speed.t.windows(2).all(|w| w[0] < w[1]));
}

#[test]
fn fit_of_all_strokes_pools_them_in_one_segment() {
    let dir = tempfile::tempdir().unwrap();
    let rec = sample_copy(dir.path());
    let json = dir.path().join("fit.json");
    let out = skater(&[
        "fit",
        &rec,
        "--strokes",
        "--fit",
        "k1,mu",
        "--starts",
        "1",
        "--intervals",
        "curvature",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let segments = report["segments"].as_array().unwrap();
    assert_eq!(segments.len(), 1);
    let pooled = &segments[0];
    assert_eq!(pooled["kind"], "strokes");
    // The sample's three straights hold 33 strokes; a stroke without body samples around its
    // start has no measured state to start from and is left out.
    let strokes = pooled["strokes"].as_u64().unwrap();
    assert!((24..=33).contains(&strokes), "{strokes} strokes");
    for name in ["k1", "mu"] {
        let c = &pooled["constants"][name];
        assert!(c["lo"].as_f64().unwrap() <= c["value"].as_f64().unwrap());
        assert!(c["value"].as_f64().unwrap() <= c["hi"].as_f64().unwrap());
    }
}

#[test]
fn whatif_reports_the_difference_at_the_end_of_the_straight() {
    let dir = tempfile::tempdir().unwrap();
    let rec = sample_copy(dir.path());
    let out = skater(&["whatif", &rec, "--set", "mu=+50%"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let line = stdout.lines().find(|l| l.starts_with("end speed")).unwrap();
    let difference: f64 = line.split_whitespace().last().unwrap().parse().unwrap();
    assert!(
        difference < 0.0,
        "more ice friction, lower end speed: {line}"
    );
    // The constants echoed, and the time lost over the base run's whole distance, past the
    // changed run's end.
    let mu = stdout
        .lines()
        .find(|l| l.starts_with("ice friction"))
        .unwrap();
    let values: Vec<f64> = (mu.split_whitespace().rev().take(3))
        .map(|v| v.parse().unwrap())
        .collect();
    assert!((values[1] / values[2] - 1.5).abs() < 1e-3, "{mu}");
    let time = stdout.lines().find(|l| l.starts_with("time for")).unwrap();
    assert!(time.contains("lost"), "{stdout}");
    assert!(stdout.contains("short of"), "{stdout}");
}

#[test]
fn bad_fit_and_whatif_arguments_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let rec = sample_copy(dir.path());
    let before = std::fs::read(&rec).unwrap();
    for (args, expected) in [
        (vec!["fit", &rec, "--fit", "gravity"], "--fit"),
        (vec!["fit", &rec, "--bounds", "k1=0.5:0.1"], "--bounds"),
        (
            vec!["fit", &rec, "--fit", "k1", "--bounds", "mu=0:0.01"],
            "not being fitted",
        ),
        (vec!["fit", &rec, "--straight", "9"], "--straight 9"),
        (vec!["fit", &rec, "--weighting", "loud"], "--weighting"),
        (vec!["fit", &rec, "--fit", "k1,phase"], "--simulated-w"),
        (
            vec!["fit", &rec, "--fit", "T", "--simulated-w", "2"],
            "--simulated-w",
        ),
        (vec!["whatif", &rec, "--set", "mu"], "--set"),
        (vec!["whatif", &rec, "--set", "alpha=1.5"], "alpha"),
        (
            vec!["whatif", "/no/such.mcap", "--set", "mu=0.01"],
            "/no/such.mcap",
        ),
    ] {
        let out = skater(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
    }
    assert_eq!(
        std::fs::read(&rec).unwrap(),
        before,
        "the recording is untouched"
    );
}
