//! Lab data in: cleaning by sensor profile, import maps over CSV and MATLAB files, refused
//! files, a motion-capture session through the whole tool, and (ignored, with
//! `SKATER_P4_DIR`) the public real straight. C3D and `.mat` files written by independent
//! writers (ezc3d, scipy, h5py) are checked in `tests/third_party/run.sh`.

mod common;

use common::{skater, stderr};
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, Normal};
use skater::recording::clean::{CleanOptions, clean};
use skater::recording::store::load;
use skater::recording::synth::{SynthOptions, synthesize};
use skater::recording::{Location, Recording, StreamId, Track};
use std::path::Path;

/// A track's samples as rows for [`clean`].
fn rows(track: &Track<3>) -> Vec<(f64, Option<[f64; 3]>)> {
    track
        .t
        .iter()
        .zip(&track.v)
        .map(|(t, v)| (*t, Some(*v)))
        .collect()
}

fn exact_session(mocap: bool) -> Recording {
    synthesize(&SynthOptions {
        straights: 6,
        noise: false,
        mocap,
        ..SynthOptions::default()
    })
    .unwrap()
}

#[test]
fn noise_free_motion_capture_with_landings_and_lift_offs_keeps_every_sample() {
    // 100 Hz markers on the body and both skates: the swing skate lifts and lands (kinks of
    // its path) four times a straight, the body sways from stroke to stroke. The outlier
    // rule, judged against the markers' 1 mm accuracy, removes nothing.
    let rec = exact_session(true);
    let mut total = 0;
    for loc in Location::ALL {
        let id = StreamId::Mocap(loc);
        let options = CleanOptions {
            remove_outliers: true,
            accuracy: id.accuracy().unwrap(),
            ..CleanOptions::default()
        };
        let cleaned = clean(rows(&rec.mocap[&loc]), &options);
        assert_eq!(
            cleaned.report.outliers, 0,
            "{id}: {:?}",
            cleaned.report.removed
        );
        total += cleaned.track.len();
    }
    assert!(total > 6 * 3 * 800, "{total} samples judged");
}

#[test]
fn reflections_go_and_clean_igps_samples_stay() {
    // iGPS-grade noise (σ 1.5 mm truncated at 6 mm, Table 9) on an exact session, and 2 % of
    // the samples thrown 5–50 cm off along a random axis (reflections): at least 95 % of them
    // are removed, at most 0.2 % of the clean samples.
    let rec = exact_session(false);
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(7);
    let normal = Normal::new(0.0, 0.0015).unwrap();
    let (mut injected, mut caught, mut clean_samples, mut false_alarms) = (0, 0, 0, 0);
    for loc in Location::ALL {
        let track = &rec.igps[&loc];
        let mut bad = Vec::new();
        let noisy: Vec<(f64, Option<[f64; 3]>)> = (track.t.iter().zip(&track.v))
            .map(|(t, v)| {
                let mut p = v.map(|x| {
                    let e: f64 = normal.sample(&mut rng);
                    x + e.clamp(-0.006, 0.006)
                });
                if rng.random::<f64>() < 0.02 {
                    let axis = rng.random_range(0..3);
                    let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
                    p[axis] += sign * rng.random_range(0.05..0.5);
                    bad.push(*t);
                }
                (*t, Some(p))
            })
            .collect();
        let options = CleanOptions {
            remove_outliers: true,
            accuracy: StreamId::Igps(loc).accuracy().unwrap(),
            ..CleanOptions::default()
        };
        let cleaned = clean(noisy, &options);
        let removed: Vec<f64> = cleaned.report.removed.iter().map(|r| r.t).collect();
        injected += bad.len();
        caught += bad.iter().filter(|t| removed.contains(t)).count();
        clean_samples += track.len() - bad.len();
        false_alarms += removed.iter().filter(|t| !bad.contains(t)).count();
    }
    assert!(injected > 50, "{injected} reflections");
    assert!(
        caught * 100 >= injected * 95,
        "{caught} of {injected} reflections removed"
    );
    assert!(
        false_alarms * 1000 <= clean_samples * 2,
        "{false_alarms} of {clean_samples} clean samples removed"
    );
}

/// Writes `text` to `dir/name` and returns the path as a string.
fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn an_import_map_takes_named_csv_columns_scaled_into_the_rink_frame() {
    // A lab CSV in millimetres with its own column names and a y-up frame: the map names
    // the columns, scales them to metres and turns the lab's axes into the rink's.
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "lab.csv",
        "time,BX,BY,BZ,Fn\n0.00,10,1100,-2000,700\n0.01,12,1101,-2100,\n0.02,14,1102,-2200,720\n",
    );
    let map = write(
        dir.path(),
        "map.json",
        r#"{"format": "skater-import-map/1", "mass": 70,
            "sources": [{"file": "lab.csv", "kind": "csv", "time": "time",
                         "frame": {"axes": "x=x,y=-z,z=y"},
                         "streams": [{"stream": "mocap/body", "x": "BX", "y": "BY", "z": "BZ", "scale": 0.001},
                                     {"stream": "force/left_skate", "f_n": "Fn"}]}]}"#,
    );
    let out = dir.path().join("s.mcap");
    let result = skater(&["import", "--map", &map, "--out", out.to_str().unwrap()]);
    assert!(result.status.success(), "{}", stderr(&result));
    let (rec, _) = load(&out).unwrap();
    assert_eq!(rec.meta.mass, 70.0);
    let body = &rec.mocap[&Location::Body];
    assert_eq!(body.t, vec![0.0, 0.01, 0.02]);
    assert_eq!(body.v[1], [0.012, 2.1, 1.101]);
    // A blank force cell is a gap; f_lat, not measured, is zero.
    let force = &rec.force[&skater::model::Side::Left];
    assert_eq!(force.t, vec![0.0, 0.02]);
    assert_eq!(force.v[1], [720.0, 0.0]);
    assert_eq!(rec.reports["force/left_skate"].missing, 1);
}

#[test]
fn bad_maps_and_lab_files_exit_2_with_one_line_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "lab.csv", "t,A\n0,1\n");
    let garbage = write(d, "bad.c3d", &"\u{7}P this is no C3D ".repeat(64));
    let short = write(d, "short.c3d", "\u{2}P");
    let mut hdf5 = b"MATLAB 7.3 MAT-file, Platform: GLNXA64".to_vec();
    hdf5.resize(512, b' ');
    hdf5.extend_from_slice(b"\x89HDF\r\n\x1a\n");
    hdf5.resize(2048, 0);
    std::fs::write(d.join("v73.mat"), &hdf5).unwrap();
    let written = std::cell::Cell::new(0);
    let map = |body: &str| {
        written.set(written.get() + 1);
        write(
            d,
            &format!("map{}.json", written.get()),
            &format!(r#"{{"format": "skater-import-map/1", "mass": 70, "sources": [{body}]}}"#),
        )
    };
    let out = d.join("out.mcap");
    let o = out.to_str().unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "--map".into(),
                map(
                    r#"{"file": "lab.csv", "kind": "csv", "streams": [{"stream": "gps/body", "x": "A"}]}"#,
                ),
            ],
            "unknown stream",
        ),
        (
            vec![
                "--map".into(),
                map(
                    r#"{"file": "lab.csv", "kind": "csv", "streams": [{"stream": "mocap/body", "x": "A", "y": "A"}]}"#,
                ),
            ],
            "`z` is missing",
        ),
        (
            vec![
                "--map".into(),
                map(
                    r#"{"file": "lab.csv", "kind": "csv", "streams": [{"stream": "force/left_skate", "f_n": "B"}]}"#,
                ),
            ],
            "no column `B` (the header has: t, A)",
        ),
        (
            vec![
                "--map".into(),
                map(
                    r#"{"file": "v73.mat", "kind": "mat", "rate": 100, "streams": [{"stream": "force/left_skate", "f_n": "B"}]}"#,
                ),
            ],
            "v7.3",
        ),
        (
            vec![
                "--c3d".into(),
                garbage.clone(),
                "--mass".into(),
                "70".into(),
            ],
            "C3D",
        ),
        (
            vec!["--c3d".into(), short, "--mass".into(), "70".into()],
            "C3D",
        ),
        (
            vec![
                "--c3d".into(),
                garbage,
                "--marker".into(),
                "knee=K".into(),
                "--mass".into(),
                "70".into(),
            ],
            "--marker",
        ),
    ];
    for (args, expected) in cases {
        let mut all = vec!["import".to_owned()];
        all.extend(args);
        all.extend(["--out".to_owned(), o.to_owned()]);
        let result = skater(&all);
        let text = stderr(&result);
        assert_eq!(result.status.code(), Some(2), "{all:?}: {text}");
        assert!(text.contains(expected), "{all:?}: {text}");
        assert_eq!(text.trim().lines().count(), 1, "{all:?}: {text}");
        assert!(!out.exists(), "{all:?} wrote {o}");
    }
}

#[test]
fn a_motion_capture_session_goes_through_plan_fit_render_and_rerun() {
    // Markers and force skates, no iGPS: the model input, the fit and the views take the
    // markers where iGPS would be.
    let dir = tempfile::tempdir().unwrap();
    let d = |name: &str| dir.path().join(name).to_string_lossy().into_owned();
    let run = |args: &[&str]| {
        let out = skater(args);
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    run(&[
        "synth",
        "--mocap",
        "--straights",
        "2",
        "--out",
        &d("m.mcap"),
    ]);
    let info = run(&["info", &d("m.mcap")]);
    assert!(
        info.contains("mocap/body") && !info.contains("igps/"),
        "{info}"
    );
    run(&[
        "plan",
        &d("m.mcap"),
        "--straight",
        "1",
        "--out",
        &d("plan.json"),
    ]);
    let fit = run(&[
        "fit",
        &d("m.mcap"),
        "--straight",
        "1",
        "--fit",
        "k1,mu",
        "--intervals",
        "curvature",
        "--input-replicates",
        "2",
    ]);
    assert!(fit.contains("straight 1"), "{fit}");
    let csv = run(&["export", &d("m.mcap"), "--csv", &d("csv")]);
    assert!(csv.contains("CSV files"), "{csv}");
    assert!(dir.path().join("csv/mocap_left_skate.csv").exists());
    #[cfg(feature = "render")]
    run(&[
        "render",
        &d("m.mcap"),
        "--time",
        "3",
        "--size",
        "160x90",
        "--out",
        &d("f.png"),
    ]);
    #[cfg(feature = "rerun")]
    {
        run(&["rerun", &d("m.mcap"), "--save", &d("m.rrd")]);
        assert!(std::fs::metadata(d("m.rrd")).unwrap().len() > 10_000);
    }
}

#[test]
#[ignore = "needs the public real straight: SKATER_P4_DIR=…/Speed-skating-optimization"]
fn the_real_straight_imports_cleans_lightly_and_fits() {
    let dir = tempfile::tempdir().unwrap();
    let map = common::p4_map(dir.path()).expect("SKATER_P4_DIR");
    let out = dir.path().join("p4.mcap");
    let o = out.to_str().unwrap();
    let result = skater(&["import", "--map", &map, "--out", o]);
    assert!(result.status.success(), "{}", stderr(&result));
    let (rec, _) = load(&out).unwrap();
    let (mut rows, mut removed, mut after_start) = (0, 0, 0);
    for loc in Location::ALL {
        let report = &rec.reports[&StreamId::Mocap(loc).path()];
        rows += report.rows;
        removed += report.outliers;
        // The first 50 ms of the export jump in all three markers at once (body y-speed
        // 7.3, 13.4, 9.0 m/s from frame to frame): removed as they should be.
        after_start += report.removed.iter().filter(|r| r.t > 0.05).count();
    }
    assert_eq!(rows, 3 * 420);
    assert!(
        after_start * 200 <= rows,
        "{after_start} of {rows} samples removed after the first 50 ms ({removed} in all)"
    );
    for args in [
        vec!["plan", o, "--straight", "1", "--out"],
        vec!["fit", o, "--intervals", "curvature", "--json"],
    ] {
        let mut all: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        all.push(dir.path().join("out.json").to_string_lossy().into_owned());
        let result = skater(&all);
        assert!(result.status.success(), "{all:?}: {}", stderr(&result));
    }
}

#[test]
#[ignore = "needs the public real straight: SKATER_P4_DIR=…/Speed-skating-optimization"]
fn the_real_straight_lands_on_the_home_straight_with_one_straight_and_four_strokes() {
    let dir = tempfile::tempdir().unwrap();
    let out = common::p4_recording(dir.path()).expect("SKATER_P4_DIR");
    let (rec, _) = load(&out).unwrap();
    // A lab capture: turned and moved onto the home straight, the transform kept.
    assert!(rec.meta.placement.is_some(), "no placement stored");
    let straight = f64::from(skater::scene::rink::Rink::default().straight);
    let body = &rec.mocap[&Location::Body];
    for p in &body.v {
        assert!(p[0].abs() < 2.0, "off the inner lane: {p:?}");
        assert!(
            (0.0..=straight).contains(&p[1]),
            "off the home straight: {p:?}"
        );
    }
    assert!(
        body.v.last().unwrap()[1] > body.v[0][1] + 30.0,
        "travels along +y"
    );
    let info = skater(&["info", out.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&info.stdout);
    assert!(text.contains("straights: 1 "), "{text}");
    assert!(text.contains(", 4 strokes"), "{text}");
    assert!(text.contains("placed on the home straight"), "{text}");
}
