//! The app's live path for one straight (goal ≤ 16 ms, one frame at 60 Hz): a slider change
//! re-runs the model on the current straight, the panel's results are computed (summary,
//! residuals and J against the measurement) and the scene is rebuilt with the ghost. And one
//! whole frame of the app's window at 1600×1000 while it plays, drawn as eframe draws it
//! (UI, tessellation, the 3D view in the window's pass, egui's shapes) and read back, on
//! this machine's adapter (llvmpipe in CI): the window's work less its present.

use criterion::{Criterion, criterion_group, criterion_main};
use skater::app::{CLEAR_COLOR, ModelPanel, RecentFiles, Session, Viewer};
use skater::model::Summary;
use skater::render::Offscreen;
use skater::scene::{Scene, ViewOptions};
use std::hint::black_box;
use std::path::Path;

fn live(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings/sample.mcap");
    let mut session = Session::open(&path).expect("bundled recording");
    let mut panel = ModelPanel::recorded(&session, 0);
    let view = ViewOptions::default();
    session.comparison(0);
    let mut step = 0u32;
    c.bench_function("app/slider_to_scene", |b| {
        b.iter(|| {
            step += 1;
            panel.params.mu = 0.004 + 1e-4 * f64::from(step % 20);
            session.set_overrides(0, panel.overrides());
            let run = session.replay.straights[0].run.as_ref().expect("runs");
            black_box(Summary::of(run));
            black_box(session.comparison(0));
            Scene::build_with_ghost(&session.replay, 3.9, &view, session.ghost_of(0))
        })
    });
}

fn window_frame(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings/sample.mcap");
    let session = Session::open(&path).expect("bundled recording");
    let mut viewer = Viewer::new(session, RecentFiles::default());
    viewer.timeline_mut().seek(1.0);
    viewer.timeline_mut().toggle_play();
    let mut target = Offscreen::new(1600, 1000).expect("an adapter");
    let window = target.window();
    let mut time = 0.0;
    let mut group = c.benchmark_group("app");
    group.sample_size(20);
    group.bench_function("window_frame_1600x1000", |b| {
        b.iter(|| {
            time += 1.0 / 60.0;
            let input = egui::RawInput {
                time: Some(time),
                ..Default::default()
            };
            let state = &window.state;
            target
                .render_window_frame(&window, input, CLEAR_COLOR, |ui| viewer.ui(ui, Some(state)))
                .expect("renders")
        })
    });
    group.finish();
}

criterion_group!(benches, live, window_frame);
criterion_main!(benches);
