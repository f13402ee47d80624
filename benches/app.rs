//! The app's live path for one straight (goal ≤ 16 ms, one frame at 60 Hz): a slider change
//! re-runs the model on the current straight, the panel's results are computed (summary,
//! residuals and J against the measurement) and the scene is rebuilt with the ghost.

use criterion::{Criterion, criterion_group, criterion_main};
use skater::app::{ModelPanel, Session};
use skater::model::Summary;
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

criterion_group!(benches, live);
criterion_main!(benches);
