//! The page to send and the season table: the bundled session's report (goal ≤ 5 s,
//! ≤ 15 MB) and a batch over 100 recordings of the bundled session's size.

use criterion::{Criterion, criterion_group, criterion_main};
use rayon::prelude::*;
use skater::batch::{BatchOptions, columns, csv, rows_of};
use skater::recording::store::load;
use skater::replay::Replay;
use std::path::{Path, PathBuf};

fn sample() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings/sample.mcap")
}

fn report(c: &mut Criterion) {
    let mut group = c.benchmark_group("report");
    group.sample_size(10);
    let path = sample();
    group.bench_function("bundled", |b| {
        b.iter(|| {
            let (rec, _) = load(&path).expect("the bundled session");
            let replay = Replay::new(rec);
            let mut offscreen = skater::render::Offscreen::new(600, 375).expect("an adapter");
            let view = skater::scene::ViewOptions::default();
            let mut picture = |t: f64| {
                let frame = offscreen
                    .render(&skater::scene::Scene::build(&replay, t, &view))
                    .ok()?;
                skater::render::export::png_bytes(&frame).ok()
            };
            let page = skater::report::html(&replay, &path, None, None, &mut picture);
            assert!(page.len() < 15_000_000, "{} bytes", page.len());
            page
        })
    });
    group.finish();
}

fn batch(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temp dir");
    let files: Vec<PathBuf> = (0..100)
        .map(|k| {
            let file = dir.path().join(format!("s{k:03}.mcap"));
            std::fs::copy(sample(), &file).expect("copies");
            file
        })
        .collect();
    let mut group = c.benchmark_group("batch");
    group.sample_size(10);
    group.bench_function("100", |b| {
        b.iter(|| {
            let rows: Vec<_> = (files.par_iter())
                .flat_map(|f| rows_of(f, &BatchOptions::default()))
                .collect();
            assert_eq!(rows.len(), 300);
            csv(&columns(&rows)).expect("CSV")
        })
    });
    group.finish();
}

criterion_group!(benches, report, batch);
criterion_main!(benches);
