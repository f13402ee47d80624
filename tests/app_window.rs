//! The app's whole window drawn off screen, as eframe draws it (one pass over the window,
//! the 3D view painted into it by a callback, with the window's depth buffer): the skater
//! is in the 3D view and nowhere else, the view shows the sky and the ice, and its labels
//! are painted by egui on top.
#![cfg(feature = "app")]

use image::RgbaImage;
use skater::app::{CLEAR_COLOR, RecentFiles, Session, Viewer};
use skater::render::Offscreen;
use skater::scene::{Color, palette};
use std::path::Path;

const SIZE: [u32; 2] = [1600, 1000];

/// The bundled session's window after a few frames at `t` [s] (egui settles its layout
/// over the first frames).
fn window_at(t: f64) -> RgbaImage {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings/sample.mcap");
    let session = Session::open(&path).expect("bundled recording");
    let mut viewer = Viewer::new(session, RecentFiles::default());
    viewer.timeline_mut().seek(t);
    let mut target = Offscreen::new(SIZE[0], SIZE[1]).expect("an adapter");
    let window = target.window();
    let mut frame = None;
    for i in 0..3 {
        let input = egui::RawInput {
            time: Some(f64::from(i) / 60.0),
            ..Default::default()
        };
        let state = &window.state;
        frame = Some(
            target
                .render_window_frame(&window, input, CLEAR_COLOR, |ui| viewer.ui(ui, Some(state)))
                .expect("renders"),
        );
    }
    frame.expect("three frames")
}

fn near(pixel: &image::Rgba<u8>, color: Color, tolerance: f32) -> bool {
    (0..3).all(|i| (f32::from(pixel[i]) / 255.0 - color[i]).abs() <= tolerance)
}

/// How many pixels of `frame` in the columns `x0..x1` and rows `y0..y1` pass `test`.
fn count(
    frame: &RgbaImage,
    [x0, x1]: [u32; 2],
    [y0, y1]: [u32; 2],
    test: impl Fn(&image::Rgba<u8>) -> bool,
) -> usize {
    (frame.enumerate_pixels())
        .filter(|(x, y, p)| (x0..x1).contains(x) && (y0..y1).contains(y) && test(p))
        .count()
}

/// The upper body's orange at any lighting (its red, green and blue scaled alike): not the
/// finish line's red, the active skate's yellow or the second skater's gold.
fn orange(p: &image::Rgba<u8>) -> bool {
    let [r, g, b] = [p[0], p[1], p[2]].map(f32::from);
    r > 100.0 && g > 0.3 * r && g < 0.6 * r && b < 0.2 * r
}

#[test]
fn the_3d_view_is_drawn_into_the_windows_pass_between_the_panels() {
    let frame = window_at(3.9);
    if let Some(out) = std::env::var_os("SKATER_SAVE_WINDOW") {
        frame.save(out).expect("saves");
    }
    let [w, _] = SIZE;
    // Between the menu and the timeline, the model panel (~300 px) and the plots (~420 px).
    let (view, rows) = ([320, w - 450], [40, 860]);
    let left_panel = [0, 280];
    assert!(
        count(&frame, view, rows, orange) > 500,
        "no skater in the 3D view"
    );
    assert_eq!(
        count(&frame, left_panel, rows, orange),
        0,
        "the skater drawn over the panel"
    );
    let sky = count(&frame, view, rows, |p| near(p, palette::SKY, 0.02));
    assert!(sky > 10_000, "{sky} sky pixels in the 3D view");
    let ice = count(&frame, view, rows, |p| near(p, palette::ICE, 0.03));
    assert!(ice > 10_000, "{ice} ice pixels in the 3D view");
    // The panels are egui's dark theme, not the sky the pass was cleared to.
    let dark = count(&frame, left_panel, rows, |p| {
        p[0] < 40 && p[1] < 40 && p[2] < 40
    });
    assert!(dark > 100_000, "{dark} dark pixels in the model panel");
}
