//! Recordings: MCAP and CSV round trips, damaged files, the synthetic sensor statistics.

mod common;

use common::{skater, synth};
use skater::model::Params;
use skater::model::{Run, Side, simulate};
use skater::recording::store::{RecordingFile, encode, load, save};
use skater::recording::synth::{SynthOptions, synthesize};
use skater::recording::{Event, Location, Recording, Track};
use std::path::Path;
use std::process::Output;

fn assert_same_tracks<const N: usize>(name: &str, a: &Track<N>, b: &Track<N>) {
    assert_eq!(a.t.len(), b.t.len(), "{name}: sample count");
    for (i, (ta, tb)) in a.t.iter().zip(&b.t).enumerate() {
        assert!((ta - tb).abs() < 1e-12, "{name}[{i}]: t {ta} vs {tb}");
        assert_eq!(a.v[i], b.v[i], "{name}[{i}] at t = {ta}");
    }
}

fn assert_same_streams(a: &Recording, b: &Recording) {
    for (l, tr) in &a.igps {
        assert_same_tracks(&format!("igps {l:?}"), tr, &b.igps[l]);
    }
    for (l, tr) in &a.lpm {
        assert_same_tracks(&format!("lpm {l:?}"), tr, &b.lpm[l]);
    }
    for (s, tr) in &a.lean {
        assert_same_tracks(&format!("lean {s:?}"), tr, &b.lean[s]);
    }
    for (s, tr) in &a.force {
        assert_same_tracks(&format!("force {s:?}"), tr, &b.force[s]);
    }
}

#[test]
fn mcap_round_trip_keeps_everything() {
    let mut rec = synth::session(7, 2, true, Params::default());
    rec.events.push(Event::Bookmark {
        t: 3.25,
        label: "late push".into(),
    });
    rec.derived.insert(
        "model/speed".into(),
        Track {
            t: vec![0.0, 0.5],
            v: vec![[8.7], [8.6]],
        },
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.mcap");
    save(&rec, &path).unwrap();
    let (back, warnings) = load(&path).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    assert_same_streams(&rec, &back);
    assert_eq!(back.meta, rec.meta);
    assert_eq!(back.plans, rec.plans);
    assert_eq!(back.reports, rec.reports);
    assert_eq!(back.derived, rec.derived);
    // Event times are stored in nanoseconds.
    let mut events = rec.events.clone();
    events.sort_by(|a, b| a.t().total_cmp(&b.t()));
    assert_eq!(back.events.len(), events.len());
    for (a, b) in back.events.iter().zip(&events) {
        assert!((a.t() - b.t()).abs() < 1e-9, "{a:?} vs {b:?}");
        assert_eq!(std::mem::discriminant(a), std::mem::discriminant(b));
    }
}

#[test]
fn an_indexed_window_read_matches_the_full_read() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.mcap");
    save(&synth::session(3, 2, true, Params::default()), &path).unwrap();
    let mut file = RecordingFile::open(&path).unwrap();
    assert!(file.warnings.is_empty(), "{:?}", file.warnings);
    let full = file.read().unwrap();
    let part = file.read_window(47.0, 48.0).unwrap();
    let expected = full.window(47.0, 48.0);
    assert_same_streams(&expected, &part);
    assert!(
        part.force[&Side::Left].len() == 100,
        "{}",
        part.force[&Side::Left].len()
    );
    assert_eq!(part.meta, full.meta);
}

#[test]
fn synth_export_import_gives_identical_series() {
    let dir = tempfile::tempdir().unwrap();
    let d = |name: &str| dir.path().join(name).to_string_lossy().into_owned();
    assert!(
        skater(&[
            "synth",
            "--seed",
            "5",
            "--straights",
            "2",
            "--out",
            &d("a.mcap")
        ])
        .status
        .success()
    );
    let out = skater(&["export", &d("a.mcap"), "--csv", &d("csv")]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut args = vec![
        "import".to_owned(),
        "--mass".into(),
        "77".into(),
        "--keep-outliers".into(),
        "--out".into(),
        d("b.mcap"),
    ];
    for (flag, file) in [
        ("--igps-body", "igps_body"),
        ("--igps-left", "igps_left_skate"),
        ("--igps-right", "igps_right_skate"),
        ("--lpm-body", "lpm_body"),
        ("--lpm-left", "lpm_left_skate"),
        ("--lpm-right", "lpm_right_skate"),
        ("--lean-left", "xsens_left_skate"),
        ("--lean-right", "xsens_right_skate"),
        ("--force-left", "force_left_skate"),
        ("--force-right", "force_right_skate"),
    ] {
        args.push(flag.into());
        args.push(d(&format!("csv/{file}.csv")));
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = skater(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (a, _) = load(&dir.path().join("a.mcap")).unwrap();
    let (b, _) = load(&dir.path().join("b.mcap")).unwrap();
    assert_same_streams(&a, &b);
    assert_eq!(b.reports["igps/body"].outliers, 0);
}

/// Writes `text` to a CSV and imports it as the iGPS body stream.
fn import_body(dir: &Path, text: &str, extra: &[&str]) -> (Output, std::path::PathBuf) {
    let csv = dir.join("body.csv");
    std::fs::write(&csv, text).unwrap();
    let out = dir.join("out.mcap");
    let mut args = vec![
        "import",
        "--mass",
        "77",
        "--igps-body",
        csv.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(extra);
    (skater(&args), out)
}

fn body_rows(t: impl Iterator<Item = f64>) -> String {
    let mut s = String::from("t,x,y,z\n");
    for t in t {
        s += &format!("{t},{},{},1.1\n", 0.01 * t, 8.7 * t);
    }
    s
}

#[test]
fn a_timestamp_reset_is_kept_apart_or_rebased_never_reordered() {
    let dir = tempfile::tempdir().unwrap();
    let first = (0..60).map(|k| k as f64 / 30.0);
    let second = (0..30).map(|k| k as f64 / 30.0);
    let text = body_rows(first.chain(second));
    let (out, path) = import_body(dir.path(), &text, &[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("kept apart"));
    let (rec, _) = load(&path).unwrap();
    assert_eq!(rec.igps[&Location::Body].len(), 60);
    assert_eq!(rec.unaligned.len(), 1);
    assert_eq!(rec.unaligned[0].positions.len(), 30);
    assert_eq!(rec.reports["igps/body"].resets.len(), 1);
    assert!((rec.reports["igps/body"].resets[0] - 59.0 / 30.0).abs() < 1e-9);

    let (out, path) = import_body(dir.path(), &text, &["--reset-gap", "0.5"]);
    assert!(out.status.success());
    let (rec, _) = load(&path).unwrap();
    let t = &rec.igps[&Location::Body].t;
    assert_eq!(t.len(), 90);
    assert!(t.windows(2).all(|w| w[0] < w[1]));
    assert!((t[60] - (59.0 / 30.0 + 0.5)).abs() < 1e-9);
    assert!(rec.unaligned.is_empty());
}

#[test]
fn nan_cells_blank_lines_and_duplicated_times_are_gaps_and_drops() {
    let dir = tempfile::tempdir().unwrap();
    let text = "t,x,y,z\n0,0,0,1.1\n\n0.0333,0.1,0.29,1.1\n0.0333,0.1,0.29,1.1\n0.0666,NaN,0.58,1.1\n0.1,0.2,,1.1\n0.1333,0.3,1.16,1.1\n";
    let (out, path) = import_body(dir.path(), text, &["--keep-outliers"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (rec, _) = load(&path).unwrap();
    assert_eq!(rec.igps[&Location::Body].t, vec![0.0, 0.0333, 0.1333]);
    let r = &rec.reports["igps/body"];
    assert_eq!((r.rows, r.missing, r.duplicates), (6, 2, 1));
}

fn assert_refused(out: &Output, path: &Path, expected: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(expected), "{stderr:?} lacks {expected:?}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(!path.exists(), "no output file");
    let leftovers: Vec<_> = std::fs::read_dir(path.parent().unwrap())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
}

#[test]
fn bad_csv_files_are_refused_with_a_clear_message() {
    let dir = tempfile::tempdir().unwrap();
    for (text, expected) in [
        ("", "empty file"),
        ("t,x,y,z\n", "no samples"),
        ("time,x,y\n0,1,2\n", "header must be `t,x,y,z`"),
        (
            "t,x,y,z\n0,1,2,3\n0.1,1,2\n",
            "line 3: 3 cells where the header has 4",
        ),
        ("t,x,y,z\n0,1,abc,3\n", "line 2, column `y`: not a number"),
        ("t,x,y,z\n-1,1,2,3\n", "time -1 s is negative"),
        ("t,x,y,z\n0,NaN,NaN,NaN\n", "no samples"),
        (
            "t [s],x [mm],y [mm],z [mm]\n0,1,2,3\n",
            "column `x` is in mm; this format takes m",
        ),
    ] {
        let (out, path) = import_body(dir.path(), text, &[]);
        assert_refused(&out, &path, expected);
    }
    let out = skater(&[
        "import",
        "--mass",
        "77",
        "--igps-body",
        "/no/such.csv",
        "--out",
        dir.path().join("o.mcap").to_str().unwrap(),
    ]);
    assert_refused(&out, &dir.path().join("o.mcap"), "/no/such.csv");
    let out = skater(&[
        "import",
        "--mass=-3",
        "--igps-body",
        "x.csv",
        "--out",
        dir.path().join("o.mcap").to_str().unwrap(),
    ]);
    assert_refused(&out, &dir.path().join("o.mcap"), "--mass");
}

#[test]
fn truncated_and_random_files_keep_what_is_intact_or_fail_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = encode(&synth::session(9, 2, true, Params::default())).unwrap();
    let whole = dir.path().join("whole.mcap");
    std::fs::write(&whole, &bytes).unwrap();
    let (full, _) = load(&whole).unwrap();

    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let (partial, warnings) = load(&cut).unwrap();
    assert!(!warnings.is_empty());
    let kept = partial.force[&Side::Left].len();
    assert!(
        kept > full.force[&Side::Left].len() / 3 && kept < full.force[&Side::Left].len(),
        "kept {kept}"
    );
    assert_eq!(partial.meta, full.meta, "metadata precedes the messages");
    assert_eq!(partial.plans, full.plans);
    let out = skater(&["info", cut.to_str().unwrap()]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("warning"));

    let random = dir.path().join("random.mcap");
    let noise: Vec<u8> = (0..4096u32)
        .map(|i| (i.wrapping_mul(2654435761) >> 13) as u8)
        .collect();
    std::fs::write(&random, noise).unwrap();
    let out = skater(&["info", random.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not an MCAP recording"));

    let mut header_only = bytes[..8].to_vec();
    header_only.extend([0xff; 20]);
    let broken = dir.path().join("broken.mcap");
    std::fs::write(&broken, header_only).unwrap();
    let out = skater(&[
        "export",
        broken.to_str().unwrap(),
        "--csv",
        dir.path().join("csv").to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!dir.path().join("csv").exists());
}

/// The ground truth behind a synthetic session: its attached plans, simulated finely.
fn truth_runs(rec: &Recording) -> Vec<Run> {
    rec.plans
        .iter()
        .map(|p| {
            let mut fine = p.clone();
            fine.dt = 0.001;
            simulate(&fine).unwrap()
        })
        .collect()
}

fn truth_at(runs: &[Run], t: f64) -> Option<&skater::model::Sample> {
    runs.iter().find_map(|r| {
        let t0 = r.samples[0].t;
        let i = ((t - t0) / 0.001).round();
        (i >= 0.0 && (i as usize) < r.samples.len() && ((t - t0) - i * 0.001).abs() < 1e-7)
            .then(|| &r.samples[i as usize])
    })
}

/// The true body position at any `t` inside a straight (linear between the 1 ms samples).
fn truth_body(runs: &[Run], t: f64) -> Option<[f64; 2]> {
    runs.iter().find_map(|r| {
        let x = (t - r.samples[0].t) / 0.001;
        let i = x.floor();
        if i < 0.0 || i as usize + 1 >= r.samples.len() {
            return None;
        }
        let (a, b, f) = (&r.samples[i as usize], &r.samples[i as usize + 1], x - i);
        Some([a.x_b + f * (b.x_b - a.x_b), a.y_b + f * (b.y_b - a.y_b)])
    })
}

fn stats(x: &[f64]) -> (f64, f64) {
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let sd = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt();
    (mean, sd)
}

#[test]
fn synthetic_sensors_match_the_thesis_figures() {
    let (mut body_cov, mut skate_cov) = (Vec::new(), Vec::new());
    for seed in [11, 12, 13] {
        let rec = synth::session(seed, 8, true, Params::default());
        let runs = truth_runs(&rec);
        let spans = rec.straights();
        let coverage = |tr: &Track<3>| {
            spans
                .iter()
                .map(|(a, b)| tr.coverage_in(*a, *b) * (b - a))
                .sum::<f64>()
                / spans.iter().map(|(a, b)| b - a).sum::<f64>()
        };
        body_cov.push(coverage(&rec.igps[&Location::Body]));
        skate_cov.push(coverage(&rec.igps[&Location::LeftSkate]));
        skate_cov.push(coverage(&rec.igps[&Location::RightSkate]));
        let gaps: Vec<f64> = spans
            .iter()
            .flat_map(|(a, b)| rec.igps[&Location::LeftSkate].gaps_in(*a, *b))
            .map(|g| g.duration())
            .collect();
        assert!(
            gaps.iter().all(|g| *g <= 3.0),
            "clustered gaps of 0.07–1.84 s: {gaps:?}"
        );

        // iGPS body noise against the truth (Table 9).
        let body = &rec.igps[&Location::Body];
        let err: Vec<f64> = body
            .t
            .iter()
            .zip(&body.v)
            .filter_map(|(t, p)| truth_body(&runs, *t).map(|b| p[0] - b[0]))
            .collect();
        let (mean, sd) = stats(&err);
        let max = err.iter().fold(0f64, |m, e| m.max(e.abs()));
        assert!(
            mean.abs() < 3e-4 && (0.0012..0.0018).contains(&sd) && max <= 0.0061,
            "iGPS error: mean {mean}, sd {sd}, max {max}"
        );
        // Ice reflections are removed from the skates: nothing 3 cm below the ice is left.
        for loc in [Location::LeftSkate, Location::RightSkate] {
            assert!(rec.igps[&loc].v.iter().all(|p| p[2] > -0.03));
            assert!(rec.reports[&format!("igps/{}", loc.name())].outliers > 0);
        }

        // LPM body: 170 mm bias, 130 mm smoothed noise (Table 8).
        let lpm = &rec.lpm[&Location::Body];
        let (ex, ey): (Vec<f64>, Vec<f64>) = lpm
            .t
            .iter()
            .zip(&lpm.v)
            .filter_map(|(t, p)| truth_body(&runs, *t).map(|b| (p[0] - b[0], p[1] - b[1])))
            .unzip();
        let ((mx, sx), (my, sy)) = (stats(&ex), stats(&ey));
        let bias = mx.hypot(my);
        assert!((0.12..0.22).contains(&bias), "LPM bias {bias}");
        assert!(
            (0.09..0.17).contains(&sx) && (0.09..0.17).contains(&sy),
            "LPM sd {sx}, {sy}"
        );
        let lag1 = ex
            .windows(2)
            .map(|w| (w[0] - mx) * (w[1] - mx))
            .sum::<f64>()
            / ex.iter().map(|e| (e - mx).powi(2)).sum::<f64>();
        assert!(
            lag1 > 0.9,
            "LPM noise is smoothed, lag-1 autocorrelation {lag1}"
        );

        // Xsens lean error about 5° (Table 12); force noise 42 N / 27 N RMS.
        for side in [Side::Left, Side::Right] {
            let lean = &rec.lean[&side];
            let err: Vec<f64> = lean
                .t
                .iter()
                .zip(&lean.v)
                .filter_map(|(t, v)| {
                    truth_at(&runs, *t)
                        .map(|s| v[0] - if s.side == side { s.lean_deg } else { 0.0 })
                })
                .collect();
            let mae = err.iter().map(|e| e.abs()).sum::<f64>() / err.len() as f64;
            assert!((2.5..8.0).contains(&mae), "lean mean error {mae}°");
            let force = &rec.force[&side];
            let (en, el): (Vec<f64>, Vec<f64>) = force
                .t
                .iter()
                .zip(&force.v)
                .filter_map(|(t, v)| {
                    truth_at(&runs, *t)
                        .map(|s| (v[0] - if s.side == side { s.f_n } else { 0.0 }, v[1]))
                })
                .unzip();
            let rms = |e: &[f64]| (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt();
            assert!(
                (38.0..46.0).contains(&rms(&en)) && (24.0..30.0).contains(&rms(&el)),
                "force noise {} / {}",
                rms(&en),
                rms(&el)
            );
            assert!(
                rec.reports[&format!("force/{}", Location::skate(side).name())].missing > 0,
                "dropouts"
            );
        }
    }
    let (body, _) = stats(&body_cov);
    let (skates, _) = stats(&skate_cov);
    assert!((0.76..0.88).contains(&body), "body coverage {body}");
    assert!((0.61..0.73).contains(&skates), "skate coverage {skates}");
}

#[test]
fn the_bundled_session_is_the_seeded_synthesis() {
    let bundled = common::sample();
    let bytes = std::fs::read(&bundled).unwrap();
    assert!(bytes.len() < 5 << 20);
    let (rec, warnings) = load(&bundled).unwrap();
    assert!(warnings.is_empty() && rec.meta.synthetic && rec.meta.notes.contains("SYNTHETIC"));
    // The seeded synthesis as stored (times in nanoseconds), decoded again.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("seed1.mcap");
    save(&synthesize(&SynthOptions::bundled()).unwrap(), &path).unwrap();
    let (expected, _) = load(&path).unwrap();
    assert!(
        rec == expected,
        "regenerate with `skater synth --bundled --out recordings/sample.mcap`"
    );
    assert_same_streams(&expected, &rec);
}

#[test]
fn synth_refuses_impossible_constants() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.mcap");
    let o = out.to_str().unwrap();
    for (args, expected) in [
        (vec!["synth", "--out", o, "--mu=-0.1"], "--mu"),
        (vec!["synth", "--out", o, "--alpha", "1.0"], "--alpha"),
        (vec!["synth", "--out", o, "--mass", "0"], "--mass"),
        (
            vec!["synth", "--out", o, "--speed-spread", "0.9"],
            "--speed-spread",
        ),
    ] {
        let result = skater(&args);
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert_eq!(result.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert!(!out.exists());
    }
}

#[test]
fn a_video_clip_round_trips_and_a_window_reads_only_its_frames() {
    use skater::recording::video::{Video, VideoFrame, is_idr};
    let (mut rec, _) = load(&common::sample()).unwrap();
    let access_unit = |k: usize| {
        let mut data = Vec::new();
        if k.is_multiple_of(10) {
            data.extend([0, 0, 0, 1, 0x67, 0x42, 0, 0x1e]); // SPS
            data.extend([0, 0, 0, 1, 0x68, 0xce, 0x3c, 0x80]); // PPS
            data.extend([0, 0, 0, 1, 0x65, 0x88, k as u8]); // IDR slice
        } else {
            data.extend([0, 0, 0, 1, 0x41, 0x9a, k as u8]); // non-IDR slice
        }
        data
    };
    let frames: Vec<VideoFrame> = (0..60usize)
        .map(|k| VideoFrame {
            t: 2.0 + k as f64 / 30.0,
            keyframe: k.is_multiple_of(10),
            data: access_unit(k).into(),
        })
        .collect();
    assert!(frames.iter().all(|f| is_idr(&f.data) == f.keyframe));
    rec.videos.push(Video {
        camera: "side".into(),
        format: "h264".into(),
        offset: 2.0,
        sync: "manual".into(),
        source: "clip.mp4".into(),
        width: 320,
        height: 240,
        frames,
    });
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("video.mcap");
    save(&rec, &path).unwrap();
    let (back, warnings) = load(&path).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    assert_eq!(back.videos.len(), 1);
    let (a, b) = (&rec.videos[0], &back.videos[0]);
    assert_eq!(
        (&b.camera, &b.format, b.width, b.height),
        (&a.camera, &a.format, 320, 240)
    );
    assert_eq!((b.offset, &b.sync, &b.source), (2.0, &a.sync, &a.source));
    for (x, y) in a.frames.iter().zip(&b.frames) {
        assert!((x.t - y.t).abs() < 1e-9);
        assert_eq!((x.keyframe, &x.data), (y.keyframe, &y.data));
    }
    let mut file = RecordingFile::open(&path).unwrap();
    let window = file.read_window(3.0, 3.5).unwrap();
    let shown = &window.videos[0].frames;
    assert_eq!(shown.len(), 15, "frames 30–44 of the clip");
    assert!(shown.iter().all(|f| (3.0..3.5).contains(&f.t)));
}
