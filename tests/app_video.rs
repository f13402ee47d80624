//! The video pane, driven through egui_kittest: it shows the frame at the cursor, steps by
//! the clip's own frames with `,` and `.`, says where the clip has no frame, and a dragged
//! offset is saved into the recording.
#![cfg(feature = "app")]

mod common;

use common::clip::numbered_clip;
use egui::Key;
use egui_kittest::kittest::Queryable;
use skater::app::Session;
use skater::recording::store::{load, save};
use skater::video::frame_shown_at;

/// The bundled session with a 4 s, 30 fps numbered clip from 1.0 s, saved in `dir`.
fn session_with_clip(dir: &std::path::Path) -> std::path::PathBuf {
    session_with(dir, 120, 30.0)
}

/// The bundled session with `frames` of a numbered clip at `fps` from 1.0 s, saved in `dir`.
fn session_with(dir: &std::path::Path, frames: usize, fps: f64) -> std::path::PathBuf {
    let (mut rec, _) = load(&common::sample()).unwrap();
    let mut clip = numbered_clip(1.0, fps, frames, (320, 240), fps as u32);
    clip.camera = "side".into();
    rec.videos.push(clip);
    let path = dir.join("with-video.mcap");
    save(&rec, &path).unwrap();
    path
}

#[test]
fn the_pane_follows_the_cursor_and_steps_by_the_clips_frames() {
    let dir = tempfile::tempdir().unwrap();
    let path = session_with_clip(dir.path());
    let mut h = common::harness(Session::open(&path).unwrap());
    h.run();
    h.state_mut().timeline_mut().seek(2.0);
    h.run();
    h.get_by_label_contains("frame 31 of 120");
    h.key_press(Key::Period);
    h.run();
    let t = h.state().timeline().t;
    assert!((t - (1.0 + 31.0 / 30.0)).abs() < 1e-9, "{t}");
    h.get_by_label_contains("frame 32 of 120");
    for _ in 0..3 {
        h.key_press(Key::Comma);
        h.run();
    }
    h.get_by_label_contains("frame 29 of 120");
    let video = &h.state().session().recording().videos[0];
    assert_eq!(frame_shown_at(video, h.state().timeline().t), Some(28));
    // Past the clip's end the pane says where it runs.
    h.state_mut().timeline_mut().seek(6.0);
    h.run();
    h.get_by_label_contains("the clip runs from 1.00 to 5.00 s");
}

#[test]
fn a_changed_offset_is_saved_into_the_recording() {
    let dir = tempfile::tempdir().unwrap();
    let path = session_with_clip(dir.path());
    let mut h = common::harness(Session::open(&path).unwrap());
    h.run();
    // The offset typed into its field, as a coach would after reading the clap's frame.
    let field = h.get_by_label("Offset");
    field.click();
    h.run();
    h.get_by_label("Offset").type_text("1.5");
    h.run();
    h.key_press(Key::Enter);
    h.run();
    assert!(
        h.state().session().unsaved,
        "the offset change waits to be saved"
    );
    h.get_by_label("Save").click();
    h.run();
    let (rec, _) = load(&path).unwrap();
    assert_eq!(rec.videos[0].sync, "manual");
    assert!((rec.videos[0].offset - 1.5).abs() < 1e-9);
    assert!((rec.videos[0].frames[30].t - 2.5).abs() < 1e-6);
}

#[test]
fn compare_shows_bs_frame_under_as_at_bs_synced_time() {
    let dir = tempfile::tempdir().unwrap();
    // 80 s at 10 fps: every straight of the session.
    let path = session_with(dir.path(), 800, 10.0);
    let mut h = common::harness(Session::open(&path).unwrap());
    h.run();
    let straights: Vec<(f64, f64)> = (h.state().session().replay.straights.iter())
        .map(|s| (s.t0, s.t1))
        .collect();
    assert!(straights.len() >= 2);
    let t = straights[0].0 + 1.0;
    h.state_mut().timeline_mut().seek(t);
    {
        let compare = &mut h.state_mut().side_by_side;
        compare.open = true;
        compare.shown = true;
        compare.straight = 1;
    }
    h.run();
    h.run();
    let node = h.get_by_label_contains("B · camera side · frame");
    let text = node.value().unwrap_or_default();
    // B's time lies in B's straight, and the frame shown is the one at that time.
    let t_b: f64 = text
        .rsplit(" at ")
        .next()
        .unwrap()
        .trim_end_matches(" s")
        .parse()
        .unwrap();
    assert!(t_b > straights[1].0 - 0.5 && t_b < straights[1].1, "{text}");
    let frame: usize = text
        .split("frame ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(
        frame,
        ((t_b - 1.0) * 10.0 + 1e-6).floor() as usize + 1,
        "{text}"
    );
}

#[test]
fn bs_clip_alone_shows_when_only_bs_recording_has_video() {
    let dir = tempfile::tempdir().unwrap();
    let with_video = session_with(dir.path(), 800, 10.0);
    let mut h = common::harness(Session::open(&common::sample()).unwrap());
    h.run();
    assert!(h.query_by_label_contains("B · camera").is_none());
    {
        let compare = &mut h.state_mut().side_by_side;
        compare.load(&with_video).unwrap();
        compare.open = true;
        compare.shown = true;
        compare.straight = 1;
    }
    h.state_mut().timeline_mut().seek(1.0);
    h.run();
    h.run();
    h.get_by_label_contains("B · camera side · frame");
    assert!(
        h.query_by_label("Camera").is_none(),
        "A has no clip to choose"
    );
}

#[test]
fn an_exported_gif_has_the_panes_clip_left_of_the_view_and_the_plots_right_of_it() {
    use image::AnimationDecoder;
    let dir = tempfile::tempdir().unwrap();
    let path = session_with_clip(dir.path());
    let mut h = common::harness(Session::open(&path).unwrap());
    h.run();
    h.state_mut().timeline_mut().loop_range = Some((2.0, 2.4));
    h.get_by_label("File").click();
    h.run();
    h.get_by_label("Export loop as GIF").click();
    h.run();
    // The picker's Save (the pane has one for its offset): the picker is drawn last.
    h.get_all_by_label("Save")
        .last()
        .expect("the picker's Save")
        .click();
    let message = common::step_until_message(&mut h, "GIF saved", 1500);
    assert!(
        message.as_deref().is_some_and(|m| m.contains("GIF saved")),
        "{message:?}"
    );
    let gif = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "gif"))
        .expect("a GIF beside the recording");
    let file = std::io::BufReader::new(std::fs::File::open(&gif).unwrap());
    let frames: Vec<image::RgbaImage> = image::codecs::gif::GifDecoder::new(file)
        .unwrap()
        .into_frames()
        .map(|f| f.unwrap().into_buffer())
        .collect();
    assert_eq!(frames.len(), 11, "0.4 s at 25 frames per second, both ends");
    // The 320 × 240 clip at the view's 360 px is 480 wide; the view 640; the plots 400.
    let (first, last) = (&frames[0], &frames[10]);
    assert_eq!((first.width(), first.height()), (480 + 640 + 400, 360));
    // The clip's frames move on (frame 31 at 2.0 s, 43 at 2.4 s): its panel changes.
    let panel = |img: &image::RgbaImage| -> Vec<[u8; 4]> {
        (0..img.height())
            .flat_map(|y| (0..480).map(move |x| (x, y)))
            .map(|(x, y)| img.get_pixel(x, y).0)
            .collect()
    };
    let changed = panel(first)
        .iter()
        .zip(panel(last))
        .filter(|(a, b)| **a != *b)
        .count();
    assert!(
        changed > 1000,
        "{changed} pixels of the clip's panel change"
    );
}
