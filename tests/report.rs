//! `skater report`: a self-contained page of the bundled session (Chromium reads it in
//! tests/third_party/check_report.py).

mod common;

use common::{sample, skater, stderr};

#[test]
fn the_report_of_a_straight_is_one_page_with_its_strokes_plots_constants_and_nothing_external() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.html");
    let result = skater(&[
        "report".as_ref(),
        sample().as_os_str(),
        "--straight".as_ref(),
        "2".as_ref(),
        "--no-pictures".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(result.status.success(), "{}", stderr(&result));
    let page = std::fs::read_to_string(&out).unwrap();
    assert!(page.starts_with("<!DOCTYPE html>") && page.trim_end().ends_with("</html>"));
    assert_eq!(page.matches("<section class=\"straight\"").count(), 1);
    assert!(page.contains("Straight 2 ("), "numbered from 1");
    assert_eq!(
        page.matches("<tr class=\"stroke\">").count(),
        11,
        "a row per stroke"
    );
    assert!(page.matches("<svg class=\"plot\"").count() >= 4);
    assert!(page.contains("air friction k1") && page.contains("N s²/m²"));
    assert!(page.contains("Energy audit"));
    assert!(!page.contains("<img"), "--no-pictures");
    for external in ["src=\"http", "href=\"http", "<script", "<link"] {
        assert!(!page.contains(external), "{external}");
    }
    // A wrong straight: the one message with the valid range.
    let wrong = skater(&[
        "report".as_ref(),
        sample().as_os_str(),
        "--straight".as_ref(),
        "9".as_ref(),
        "--out".as_ref(),
        dir.path().join("x.html").as_os_str(),
    ]);
    assert_eq!(wrong.status.code(), Some(2));
    assert!(stderr(&wrong).contains("1–3"), "{}", stderr(&wrong));
    assert!(!dir.path().join("x.html").exists());
}

#[test]
fn a_recording_with_video_shows_its_frame_beside_each_take_off_picture() {
    let dir = tempfile::tempdir().unwrap();
    let (mut rec, _) = skater::recording::store::load(&sample()).unwrap();
    // 12 s of a numbered 4:3 clip from the session's start.
    let mut clip = common::clip::numbered_clip(0.0, 25.0, 300, (320, 240), 25);
    clip.camera = "side".into();
    rec.videos.push(clip);
    let input = dir.path().join("with-video.mcap");
    skater::recording::store::save(&rec, &input).unwrap();
    let out = dir.path().join("r.html");
    let result = skater(&[
        "report".as_ref(),
        input.as_os_str(),
        "--straight".as_ref(),
        "1".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(result.status.success(), "{}", stderr(&result));
    let page = std::fs::read_to_string(&out).unwrap();
    assert!(
        page.contains("Video: camera side"),
        "the header names the camera"
    );
    let pictures: Vec<&str> = (page.split("data:image/png;base64,").skip(1))
        .map(|p| &p[..p.find('"').unwrap()])
        .collect();
    assert!(!pictures.is_empty());
    use base64::Engine;
    for p in pictures {
        let png = base64::engine::general_purpose::STANDARD.decode(p).unwrap();
        let image = image::load_from_memory(&png).unwrap();
        // The 600 × 375 view with a 4:3 panel of 500 × 375 beside it.
        assert_eq!((image.width(), image.height()), (1100, 375));
    }
    // A second camera, 16:9, chosen by --camera: its panel beside the view; a camera the
    // recording lacks is refused with the ones it has.
    let mut wide = common::clip::numbered_clip(0.0, 25.0, 300, (320, 180), 25);
    wide.camera = "top".into();
    rec.videos.push(wide);
    skater::recording::store::save(&rec, &input).unwrap();
    let chosen = skater(&[
        "report".as_ref(),
        input.as_os_str(),
        "--straight".as_ref(),
        "1".as_ref(),
        "--camera".as_ref(),
        "top".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(chosen.status.success(), "{}", stderr(&chosen));
    let page = std::fs::read_to_string(&out).unwrap();
    let first = page.split("data:image/png;base64,").nth(1).unwrap();
    let png = base64::engine::general_purpose::STANDARD
        .decode(&first[..first.find('"').unwrap()])
        .unwrap();
    let image = image::load_from_memory(&png).unwrap();
    // 375 · 16/9 = 666.7, rounded down.
    assert_eq!((image.width(), image.height()), (600 + 666, 375));
    let wrong = skater(&[
        "report".as_ref(),
        input.as_os_str(),
        "--camera".as_ref(),
        "front".as_ref(),
        "--out".as_ref(),
        dir.path().join("w.html").as_os_str(),
    ]);
    assert_eq!(wrong.status.code(), Some(2));
    assert!(
        stderr(&wrong).contains("no clip of camera `front` (the recording has: side, top)"),
        "{}",
        stderr(&wrong)
    );
}
