//! What every JSON file says about itself (the program, the input file, the units), and that
//! its numbers carry no float noise.

mod common;

use common::{repo_file, sample, skater};

/// Whether `text` holds a number with a run of seven 0s or 9s inside its digits (the float
/// noise of `1.4000000000000004` or `0.0279999999999996`).
fn float_noise(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i].is_ascii_digit() {
            let start = i;
            while i < bytes.len() && (bytes[i].is_ascii_digit() || bytes[i] == b'.') {
                i += 1;
            }
            let number = &text[start..i];
            if let Some((_, decimals)) = number.split_once('.') {
                let inner =
                    decimals.trim_end_matches(|c: char| c.is_ascii_digit() && c != '0' && c != '9');
                if decimals.len() > inner.len()
                    && (inner.contains("0000000") || inner.contains("9999999"))
                {
                    return Some(number.to_owned());
                }
            }
        }
        i += 1;
    }
    None
}

#[test]
fn every_json_output_says_its_program_input_and_units_without_float_noise() {
    let dir = tempfile::tempdir().unwrap();
    let s = sample();
    let s = s.to_str().unwrap();
    let out = |name: &str| dir.path().join(name).to_string_lossy().into_owned();
    let plan = repo_file("assets/steady-straight.json");
    let runs: Vec<(Vec<String>, String, &str)> = vec![
        (
            vec![
                "strokes".into(),
                s.into(),
                "--json".into(),
                out("strokes.json"),
            ],
            out("strokes.json"),
            "sample.mcap",
        ),
        (
            vec!["audit".into(), s.into(), "--json".into(), out("audit.json")],
            out("audit.json"),
            "sample.mcap",
        ),
        (
            vec![
                "fit".into(),
                s.into(),
                "--straight".into(),
                "2".into(),
                "--starts".into(),
                "1".into(),
                "--json".into(),
                out("fit.json"),
            ],
            out("fit.json"),
            "sample.mcap",
        ),
        (
            vec![
                "simulate".into(),
                plan.to_string_lossy().into_owned(),
                "--out".into(),
                out("run.csv"),
                "--summary".into(),
                out("summary.json"),
            ],
            out("summary.json"),
            "steady-straight.json",
        ),
    ];
    for (args, path, input) in runs {
        let result = skater(&args);
        assert!(
            result.status.success(),
            "{args:?}: {}",
            common::stderr(&result)
        );
        let text = std::fs::read_to_string(&path).unwrap();
        let json: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(json["program"]["name"], "skater", "{path}");
        assert_eq!(
            json["program"]["version"],
            env!("CARGO_PKG_VERSION"),
            "{path}"
        );
        assert_eq!(json["input"]["file"], input, "{path}");
        assert!(json["input"]["bytes"].as_u64().unwrap() > 0, "{path}");
        let units = json["units"].as_object().expect("units");
        assert!(
            units.len() >= 5 && units.values().all(|u| u.is_string()),
            "{path}"
        );
        assert_eq!(float_noise(&text), None, "{path}");
    }
    assert_eq!(
        float_noise("1.4000000000000004"),
        Some("1.4000000000000004".into())
    );
    assert_eq!(
        float_noise("0.0279999999999996"),
        Some("0.0279999999999996".into())
    );
    assert_eq!(float_noise("1000000.5 and 0.25"), None);
}
