//! `skater batch`: a row per straight over a folder, bad files as rows with their errors
//! (pyarrow reads the Parquet in tests/third_party/check_batch.py).

mod common;

use common::{skater, stderr};

#[test]
fn a_folder_becomes_a_row_per_straight_and_a_row_per_bad_file_with_units_in_the_header() {
    let dir = tempfile::tempdir().unwrap();
    let season = dir.path().join("season");
    std::fs::create_dir(&season).unwrap();
    for seed in ["1", "2"] {
        let out = season.join(format!("s{seed}.mcap"));
        let made = skater(&[
            "synth",
            "--seed",
            seed,
            "--straights",
            "2",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(made.status.success(), "{}", stderr(&made));
    }
    std::fs::write(season.join("notes.txt"), "not a recording").unwrap();
    let csv = season.join("season.csv");
    // The output inside the folder is not read as an input, on the first run or the next.
    for _ in 0..2 {
        let run = skater(&[
            "batch",
            season.to_str().unwrap(),
            "--out",
            csv.to_str().unwrap(),
        ]);
        assert_eq!(
            run.status.code(),
            Some(1),
            "one file failed: {}",
            stderr(&run)
        );
        assert_eq!(stderr(&run).trim().lines().count(), 1, "{}", stderr(&run));
        let stdout = String::from_utf8_lossy(&run.stdout);
        assert!(
            stdout.contains("4 straights from 2 recordings; 1 file could not be read"),
            "{stdout}"
        );
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header = common::csv_header(&mut reader);
    for column in [
        "mean_speed [m/s]",
        "stroke_rate [1/min]",
        "push_off_angle [deg]",
        "missing_force [N]",
        "error",
    ] {
        assert!(
            header.contains(&column.to_owned()),
            "{column} in {header:?}"
        );
    }
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 5);
    let at = |name: &str| header.iter().position(|h| h == name).unwrap();
    let bad: Vec<&csv::StringRecord> = rows
        .iter()
        .filter(|r| r[at("straight")].is_empty())
        .collect();
    assert_eq!(bad.len(), 1);
    assert!(
        bad[0][at("file")].ends_with("notes.txt") && bad[0][at("error")].contains("not an MCAP")
    );
    for r in rows.iter().filter(|r| !r[at("straight")].is_empty()) {
        let speed: f64 = r[at("mean_speed [m/s]")].parse().unwrap();
        assert!((5.0..20.0).contains(&speed), "{speed}");
        let angle: f64 = r[at("push_off_angle [deg]")].parse().unwrap();
        assert!((0.0..30.0).contains(&angle), "{angle}");
        assert!(r[at("error")].is_empty());
    }
    // The season's page from the table.
    let page = dir.path().join("season.html");
    let made = skater(&[
        "report",
        "--season",
        csv.to_str().unwrap(),
        "--out",
        page.to_str().unwrap(),
    ]);
    assert!(made.status.success(), "{}", stderr(&made));
    let html = std::fs::read_to_string(&page).unwrap();
    assert_eq!(
        html.matches("<tr class=\"row\">").count(),
        4,
        "a row per straight"
    );
    assert_eq!(html.matches("<svg class=\"plot\"").count(), 6, "six trends");
    assert!(html.contains("1 file could not be read"));
    // Neither a .csv nor a .parquet: refused before anything is read.
    let wrong = skater(&[
        "batch",
        season.to_str().unwrap(),
        "--out",
        dir.path().join("t.xlsx").to_str().unwrap(),
    ]);
    assert_eq!(wrong.status.code(), Some(2));
}
