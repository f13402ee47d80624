//! The app's UI driven through egui_kittest (no window, no GPU): the model panel, the
//! timeline's keys, bookmarks saved into the recording, and a corrupt file.
#![cfg(feature = "app")]

mod common;

use egui::{Key, Modifiers};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use skater::app::{Session, Viewer};
use std::path::PathBuf;

fn bundled() -> PathBuf {
    common::sample()
}

use common::harness;

/// The end-of-straight speed the panel shows [m/s].
fn end_speed(h: &Harness<'_, Viewer>) -> f64 {
    let node = h.get_by_label_contains("End speed");
    let text = node.value().unwrap_or_default();
    text.split_whitespace()
        .nth(2)
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no speed in {text:?}"))
}

#[test]
fn dragging_mu_up_lowers_the_end_speed_and_keeps_a_ghost() {
    let mut h = harness(Session::open(&bundled()).unwrap());
    h.run();
    let before = end_speed(&h);
    let mu_before = h.state().session().overrides.params;
    assert!(mu_before.is_none(), "nothing changed yet");
    let rect = h
        .get_by_role_and_label(egui::accesskit::Role::Slider, "ice friction μ")
        .rect();
    h.drag_at(rect.left_center() + egui::vec2(0.3 * rect.width(), 0.0));
    h.run();
    h.hover_at(rect.left_center() + egui::vec2(0.8 * rect.width(), 0.0));
    h.run();
    h.drop_at(rect.left_center() + egui::vec2(0.8 * rect.width(), 0.0));
    h.run();
    let mu = h.state().session().overrides.params.expect("μ changed").mu;
    assert!(mu > 0.015, "the slider moved μ up to {mu}");
    let after = end_speed(&h);
    assert!(
        after < before - 0.05,
        "end speed {before} → {after} m/s with μ = {mu}"
    );
    assert!(
        h.state().session().ghost.is_some(),
        "the previous run stays as a ghost"
    );
    h.get_by_label_contains("change from the ghost");
    assert!(
        !h.state().session().replay.straights[0]
            .run
            .as_ref()
            .unwrap()
            .samples
            .is_empty()
    );
}

#[test]
fn space_toggles_play_and_the_arrow_steps_one_frame() {
    let mut h = harness(Session::open(&bundled()).unwrap());
    h.run();
    let t0 = h.state().timeline().t;
    h.key_press(Key::ArrowRight);
    h.run();
    let t1 = h.state().timeline().t;
    assert!((t1 - t0 - 0.01).abs() < 1e-9, "→ moved {t0} → {t1}");
    h.key_press(Key::ArrowLeft);
    h.run();
    assert!((h.state().timeline().t - t0).abs() < 1e-9);

    h.key_press(Key::Space);
    h.step();
    assert!(h.state().timeline().playing);
    for _ in 0..5 {
        h.step();
    }
    assert!(h.state().timeline().t > t0, "playing moves the cursor");
    h.key_press(Key::Space);
    h.step();
    assert!(!h.state().timeline().playing);
    let paused = h.state().timeline().t;
    h.run();
    assert_eq!(h.state().timeline().t, paused, "paused stays put");
}

#[test]
fn a_bookmark_survives_save_and_reopen() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("session.mcap");
    std::fs::copy(bundled(), &path).unwrap();
    let mut h = harness(Session::open(&path).unwrap());
    h.run();
    for _ in 0..7 {
        h.key_press(Key::ArrowRight);
    }
    h.run();
    let t = h.state().timeline().t;
    h.key_press(Key::B);
    h.run();
    h.get_by_label_contains("bookmark 1");
    h.key_press_modifiers(Modifiers::COMMAND, Key::S);
    h.run();
    assert!(!h.state().session().unsaved);
    let reopened = Session::open(&path).unwrap();
    assert_eq!(reopened.bookmarks(), vec![(t, "bookmark 1".to_owned())]);
    let h = harness(reopened);
    h.get_by_label_contains("bookmark 1");
}

#[test]
fn a_corrupt_file_shows_an_error_and_keeps_the_session() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.mcap");
    std::fs::write(&bad, b"\x89MCAP0\r\n this is not a recording").unwrap();
    let mut h = harness(Session::open(&bundled()).unwrap());
    h.run();
    h.key_press(Key::ArrowRight);
    h.run();
    let t = h.state().timeline().t;
    h.state_mut().open(&bad);
    h.run();
    let message = h.state().message().expect("an error is shown").clone();
    assert!(
        message.error && message.text.contains("bad.mcap"),
        "{message:?}"
    );
    h.get_by_label_contains("could not open the recording");
    assert_eq!(
        h.state().session().path.as_deref(),
        Some(bundled().as_path())
    );
    assert_eq!(h.state().timeline().t, t, "the cursor stays");
    h.get_by_label_contains("End speed");
}

#[test]
fn f1_explains_the_screen_its_colours_and_the_keys() {
    let mut h = harness(Session::open(&bundled()).unwrap());
    h.run();
    let title = "Help: the screen and the keys";
    assert!(h.query_by_label(title).is_none());
    h.key_press(Key::F1);
    h.run();
    h.get_by_label(title);
    // The screen's parts, each colour of the legend, the warning, the keys.
    for (part, _) in skater::app::dialogs::SCREEN {
        h.get_by_label(part);
    }
    for item in &skater::scene::legend::LEGEND {
        h.get_by_label(item.name);
    }
    h.get_by_label_contains("beyond the leg's reach");
    h.get_by_label("Shift + Left / Right");
}

#[test]
fn closing_with_unsaved_bookmarks_asks_first() {
    let mut h = harness(Session::open(&bundled()).unwrap());
    h.run();
    h.key_press(Key::B);
    h.run();
    // The window's close button.
    h.input_mut()
        .viewports
        .entry(egui::ViewportId::ROOT)
        .or_default()
        .events
        .push(egui::ViewportEvent::Close);
    h.step();
    let commands = |h: &Harness<'_, Viewer>| {
        h.output()
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .map(|v| v.commands.clone())
            .unwrap_or_default()
    };
    assert!(commands(&h).contains(&egui::ViewportCommand::CancelClose));
    h.run();
    h.get_by_label("Save the bookmarks of this session before closing?");
    h.get_by_label("Discard").click();
    h.step();
    assert!(commands(&h).contains(&egui::ViewportCommand::Close));
}

#[test]
fn the_fit_runs_while_frames_keep_coming_and_its_save_is_the_fitted_preset() {
    use std::time::{Duration, Instant};
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("session.mcap");
    std::fs::copy(bundled(), &path).unwrap();
    let mut h = harness(Session::open(&path).unwrap());
    h.run();
    assert!(
        h.state().session().fit.is_none(),
        "the bundled session has no saved fit"
    );
    h.get_by_label("Fit this straight").scroll_to_me();
    h.run();
    h.get_by_label("Fit this straight").click();
    h.step();
    assert!(h.state().fitting());
    // The fit runs on its own thread: every frame comes at once while it works.
    let (started, mut frames) = (Instant::now(), 0);
    while h.state().fitting() {
        let frame = Instant::now();
        h.step();
        assert!(
            frame.elapsed() < Duration::from_secs(1),
            "a frame took {:?}",
            frame.elapsed()
        );
        frames += 1;
        assert!(
            started.elapsed() < Duration::from_secs(300),
            "the fit does not end"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(frames > 3, "{frames} frames while fitting");
    h.run();
    h.get_by_label("95 % interval");
    // Named as everywhere a person reads it: the first straight is straight 1.
    h.get_by_label_contains("straight 1, χ²");
    let report = h.state().session().fit.clone().expect("the fit is shown");
    let segment = &report.segments[0];
    let k1 = segment.constants["k1"].value;
    // Applied as the Fitted preset: the model runs with the fitted constants.
    let applied = h
        .state()
        .session()
        .overrides
        .params
        .expect("constants applied");
    assert_eq!(
        (applied.k1, applied.mu),
        (k1, segment.constants["mu"].value)
    );
    // Opening another file first asks about the unsaved fit, as about unsaved bookmarks.
    h.state_mut().open(&bundled());
    h.run();
    h.get_by_label_contains("Save the fit made here of this session before opening");
    h.get_by_label("Cancel").click();
    h.run();
    assert_eq!(h.state().session().path.as_deref(), Some(path.as_path()));
    assert!(h.state().session().fit_unsaved(), "the fit is still there");
    h.get_by_label("Save fit").scroll_to_me();
    h.run();
    h.get_by_label("Save fit").click();
    h.run();
    assert!(
        !h.state().session().fit_unsaved(),
        "{:?}",
        h.state().message()
    );
    // In the file now: the saved fit as `skater fit --save` writes it, and the Fitted preset.
    let reopened = Session::open(&path).unwrap();
    let saved = skater::fit::FitReport::saved(reopened.recording()).expect("a saved fit");
    assert_eq!(saved.segments[0].constants["k1"].value, k1);
    let (t0, t1) = (
        reopened.replay.straights[0].t0,
        reopened.replay.straights[0].t1,
    );
    let fitted = reopened.fitted_constants(t0, t1);
    assert!(
        fitted.contains(&(skater::fit::Constant::K1, k1)),
        "{fitted:?}"
    );
    assert!(reopened.recording().derived.contains_key("fit/speed"));
}
