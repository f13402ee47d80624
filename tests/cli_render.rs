//! `skater render`: stills, numbered sequences, GIFs, and refused arguments.
#![cfg(feature = "render")]

mod common;

use common::skater;
use std::ffi::OsString;
use std::process::Output;

fn render(args: &[&str]) -> Output {
    let mut all: Vec<OsString> = vec!["render".into(), common::sample().into()];
    all.extend(args.iter().map(OsString::from));
    skater(&all)
}

#[test]
fn writes_a_still_a_sequence_and_a_gif() {
    let dir = tempfile::tempdir().unwrap();
    let still = dir.path().join("still.png");
    let out = render(&[
        "--time",
        "3.9",
        "--size",
        "320x180",
        "--camera",
        "top",
        "--out",
        still.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        image::open(&still).unwrap().to_rgba8().dimensions(),
        (320, 180)
    );

    let frames = dir.path().join("frames");
    let gif = dir.path().join("loop.gif");
    let out = render(&[
        "--frames",
        "3.0:3.4:0.2",
        "--size",
        "160x90",
        "--out",
        frames.to_str().unwrap(),
        "--gif",
        gif.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut names: Vec<String> = std::fs::read_dir(&frames)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["frame_00000.png", "frame_00001.png", "frame_00002.png"]
    );
    let bytes = std::fs::read(&gif).unwrap();
    assert!(bytes.starts_with(b"GIF89a"));
}

#[test]
fn bad_arguments_exit_2_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out_png = dir.path().join("x.png");
    let o = out_png.to_str().unwrap();
    for (args, expected) in [
        (vec!["--time", "1", "--size", "10x10", "--out", o], "--size"),
        (vec!["--time", "1", "--size", "wide", "--out", o], "--size"),
        (vec!["--frames", "3:1:0.1", "--out", o], "--frames"),
        (vec!["--frames", "0:100000:0.001", "--out", o], "--frames"),
        (vec!["--time", "1"], "--out"),
        (vec!["--out", o], "--time"),
        (vec!["--time", "500", "--out", o], "outside the recording"),
        (vec!["--time", "-3", "--out", o], "outside the recording"),
        (
            vec!["--frames", "90:130:1", "--out", o],
            "outside the recording",
        ),
    ] {
        let out = render(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
    }
    let missing = skater(&["render", "/no/such.mcap", "--time", "1", "--out", o]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(
        std::fs::read_dir(dir.path()).unwrap().next().is_none(),
        "nothing written"
    );
}

/// Every whole second of the bundled session, straights and curves alike, and the times
/// that once crashed the app and `render --time` (in a curve, at a straight's end).
#[test]
fn every_whole_second_of_the_bundled_session_renders() {
    let (recording, _) = skater::recording::store::load(&common::sample()).unwrap();
    let (first, last) = recording.time_range().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let frames = dir.path().join("frames");
    let spec = format!("{}:{}:1", first.ceil(), last.floor());
    let out = render(&[
        "--frames",
        &spec,
        "--size",
        "96x54",
        "--out",
        frames.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", common::stderr(&out));
    let n = std::fs::read_dir(&frames).unwrap().count();
    assert_eq!(n, (last.floor() - first.ceil()) as usize + 1);
    for t in ["12", "15", "20", "25.3", "60", &format!("{last}")] {
        let png = dir.path().join(format!("at-{t}.png"));
        let out = render(&[
            "--time",
            t,
            "--size",
            "96x54",
            "--out",
            png.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "--time {t}: {}", common::stderr(&out));
        assert!(png.is_file());
    }
}
