//! `skater simulate`: the CSV it writes, and how it refuses bad input.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

const COLUMNS: &str = "t,side,x_b,y_b,z_b,vx_b,vy_b,vz_b,ax_b,ay_b,az_b,heading_b,x_s,y_s,vx_s,vy_s,lambda_lat,lambda_n,f_n,lean_deg,f_leg_x,f_leg_y,f_leg_z,p_h,p_h_abs,p_w,ke,pe";

fn example_plan() -> PathBuf {
    common::repo_file("assets/steady-straight.json")
}

use common::skater;

fn simulate(plan: &Path, out: &Path, summary: &Path) -> Output {
    skater(&[
        "simulate".as_ref(),
        plan.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
        "--summary".as_ref(),
        summary.as_os_str(),
    ])
}

#[test]
fn writes_one_row_per_sample_with_the_required_columns() {
    let dir = tempfile::tempdir().unwrap();
    let (out, summary) = (dir.path().join("run.csv"), dir.path().join("summary.json"));
    let result = simulate(&example_plan(), &out, &summary);
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );

    let mut reader = csv::Reader::from_path(&out).unwrap();
    let header = common::csv_header(&mut reader);
    let required: Vec<&str> = COLUMNS.split(',').collect();
    for name in &required {
        assert!(
            header.iter().any(|h| h == name),
            "column {name} missing from {header:?}"
        );
    }
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(
        rows.len(),
        841,
        "6 × 1.4 s at dt = 0.01 s, both ends included"
    );
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let t: Vec<f64> = rows.iter().map(|r| r[col("t")].parse().unwrap()).collect();
    for (n, t) in t.iter().enumerate() {
        assert!((t - n as f64 * 0.01).abs() < 1e-9);
    }
    // A sample on a stroke boundary belongs to the new stroke.
    assert_eq!(&rows[139][col("side")], "L");
    assert_eq!(&rows[140][col("side")], "R");
    // Full precision: values parse back to more digits than any fixed format would keep.
    let x: f64 = rows[500][col("x_b")].parse().unwrap();
    assert!(rows[500][col("x_b")].len() > 12, "{x}");

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    for key in [
        "mean_speed",
        "mean_f_n",
        "peak_f_n",
        "peak_lean_deg",
        "mean_p_h",
        "mean_p_h_abs",
        "mean_p_w",
    ] {
        assert!(summary[key].as_f64().is_some_and(f64::is_finite), "{key}");
    }
    assert_eq!(summary["strokes"].as_array().unwrap().len(), 6);
    assert!(summary["strokes"][0]["energy_residual"].is_number());
    assert!(summary["strokes"][0]["transition_loss"].is_number());
}

/// The example plan with one edit applied to its JSON.
fn edited(edit: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(example_plan()).unwrap()).unwrap();
    edit(&mut plan);
    plan.to_string()
}

fn assert_rejected(name: &str, text: &str, expected_in_message: &str) {
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("plan.json");
    std::fs::write(&plan, text).unwrap();
    let (out, summary) = (dir.path().join("run.csv"), dir.path().join("summary.json"));
    let result = simulate(&plan, &out, &summary);
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(2), "{name}: {stderr}");
    assert_eq!(
        stderr.trim_end().lines().count(),
        1,
        "{name}: one line, got {stderr}"
    );
    assert!(
        stderr.contains(expected_in_message),
        "{name}: {stderr:?} lacks {expected_in_message:?}"
    );
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        left,
        vec![std::ffi::OsString::from("plan.json")],
        "{name}: files left behind"
    );
}

#[test]
fn bad_plans_get_one_clear_line_exit_code_2_and_no_output() {
    use serde_json::json;
    assert_rejected(
        "malformed",
        "{\"format\": \"skater-stroke-plan/1\", ",
        "malformed JSON",
    );
    assert_rejected("not JSON", "NaN", "malformed JSON");
    assert_rejected("empty", "", "malformed JSON");
    assert_rejected(
        "unknown format",
        &edited(|p| p["format"] = json!("skater-stroke-plan/9")),
        "format",
    );
    assert_rejected(
        "no format",
        &edited(|p| {
            p.as_object_mut()
                .unwrap()
                .remove("format")
                .map(drop)
                .unwrap()
        }),
        "format",
    );
    assert_rejected(
        "gap between strokes",
        &edited(|p| p["strokes"][2]["t0"] = json!(2.9)),
        "strokes[2].t0",
    );
    assert_rejected(
        "same side twice",
        &edited(|p| p["strokes"][1]["side"] = json!("left")),
        "strokes[1].side",
    );
    assert_rejected(
        "unknown side",
        &edited(|p| p["strokes"][1]["side"] = json!("middle")),
        "strokes[1].side",
    );
    assert_rejected(
        "NaN mass",
        &edited(|p| p["params"]["mass"] = json!("NaN")),
        "params.mass",
    );
    assert_rejected(
        "zero mass",
        &edited(|p| p["params"]["mass"] = json!(0.0)),
        "params.mass",
    );
    assert_rejected(
        "negative duration",
        &edited(|p| p["strokes"][0]["duration"] = json!(-1.4)),
        "strokes[0].duration",
    );
    assert_rejected("zero dt", &edited(|p| p["dt"] = json!(0.0)), "dt");
    assert_rejected("tiny dt", &edited(|p| p["dt"] = json!(1e-12)), "dt");
    assert_rejected(
        "alpha 1",
        &edited(|p| p["params"]["alpha"] = json!(1.0)),
        "params.alpha",
    );
    assert_rejected(
        "negative alpha",
        &edited(|p| p["params"]["alpha"] = json!(-0.1)),
        "params.alpha",
    );
    assert_rejected(
        "negative mu",
        &edited(|p| p["params"]["mu"] = json!(-0.001)),
        "params.mu",
    );
    assert_rejected(
        "negative k1",
        &edited(|p| p["params"]["k1"] = json!(-0.28)),
        "params.k1",
    );
    let example = std::fs::read_to_string(example_plan()).unwrap();
    assert_rejected(
        "huge number",
        &example.replacen("\"mass\": 77.0", "\"mass\": 1e999", 1),
        "out of range",
    );
    assert_rejected(
        "string number",
        &edited(|p| p["strokes"][0]["v"]["c0"] = json!("0.1")),
        "strokes[0].v.c0",
    );
    assert_rejected(
        "short series",
        &edited(|p| p["strokes"][0]["w"]["a"] = json!([0.0, 1.0])),
        "strokes[0].w.a",
    );
    assert_rejected(
        "zero period",
        &edited(|p| p["strokes"][0]["v"]["period"] = json!(0.0)),
        "strokes[0].v.period",
    );
    assert_rejected(
        "no strokes",
        &edited(|p| p["strokes"] = json!([])),
        "strokes",
    );
    assert_rejected(
        "typo",
        &edited(|p| p["params"]["mas"] = json!(70.0)),
        "params",
    );
}

#[test]
fn a_missing_plan_is_bad_input_and_an_unwritable_output_fails_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let (out, summary) = (dir.path().join("run.csv"), dir.path().join("s.json"));
    let result = simulate(&dir.path().join("absent.json"), &out, &summary);
    assert_eq!(result.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&result.stderr).contains("absent.json"));

    let nowhere = dir.path().join("no/such/dir/run.csv");
    let result = simulate(&example_plan(), &nowhere, &summary);
    assert_eq!(result.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&result.stderr).contains("cannot write"));
    assert!(
        std::fs::read_dir(dir.path()).unwrap().next().is_none(),
        "nothing written"
    );
}
