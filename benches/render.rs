//! Rendering speed on this machine's adapter (llvmpipe in CI): one 1280×720 off-screen frame
//! with readback (goal ≤ 10 ms; also with 4× MSAA, for comparison) and the scene build of
//! one frame (goal ≤ 1 ms).

use criterion::{Criterion, criterion_group, criterion_main};
use skater::recording::store::load;
use skater::render::Offscreen;
use skater::replay::Replay;
use skater::scene::{Scene, ViewOptions};
use std::hint::black_box;
use std::path::Path;

fn render(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings/sample.mcap");
    let replay = Replay::new(load(&path).expect("bundled recording").0);
    let view = ViewOptions::default();
    c.bench_function("scene/build", |b| {
        b.iter(|| Scene::build(black_box(&replay), black_box(3.9), &view))
    });
    let mut offscreen = Offscreen::new(1280, 720).expect("an adapter");
    eprintln!(
        "adapter: {} ({}× MSAA)",
        offscreen.gpu.describe(),
        offscreen.sample_count()
    );
    let scene = Scene::build(&replay, 3.9, &view);
    eprintln!(
        "scene: {} vertices, {} triangles, {} line segments, {} labels",
        scene.mesh.vertices.len(),
        scene.mesh.indices.len() / 3,
        scene.lines.segments.len(),
        scene.labels.len()
    );
    let mut group = c.benchmark_group("render");
    group.sample_size(20);
    group.bench_function("frame_1280x720", |b| {
        b.iter(|| offscreen.render(black_box(&scene)).expect("renders"))
    });
    let mut bare = scene.clone();
    bare.labels.clear();
    group.bench_function("frame_1280x720_without_labels", |b| {
        b.iter(|| offscreen.render(black_box(&bare)).expect("renders"))
    });
    let mut empty = bare.clone();
    empty.mesh = Default::default();
    empty.lines = Default::default();
    empty.translucent = Default::default();
    group.bench_function("frame_1280x720_empty", |b| {
        b.iter(|| offscreen.render(black_box(&empty)).expect("renders"))
    });
    let mut msaa = Offscreen::with_msaa(1280, 720, true).expect("an adapter");
    group.bench_function("frame_1280x720_msaa4", |b| {
        b.iter(|| msaa.render(black_box(&scene)).expect("renders"))
    });
    group.finish();
}

criterion_group!(benches, render);
criterion_main!(benches);
