//! Recording speed: a 1 h session of 1 M messages opens and indexes in ≤ 1 s, and a 1 s window
//! reads in ≤ 5 ms.

use criterion::{Criterion, criterion_group, criterion_main};
use skater::recording::store::{RecordingFile, save};
use skater::recording::{Location, Recording, Track};
use std::hint::black_box;

/// One hour of LPM positions at 100 Hz on body and both skates: 1.08 M messages.
fn hour_session() -> Recording {
    let mut rec = Recording::default();
    rec.meta.mass = 77.0;
    for (k, loc) in Location::ALL.into_iter().enumerate() {
        let mut track = Track::default();
        for i in 0..360_000 {
            let t = i as f64 / 100.0;
            track.push(t, [0.3 * (t + k as f64).sin(), 8.6 * t % 400.0]);
        }
        rec.lpm.insert(loc, track);
    }
    rec
}

fn recording(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("hour.mcap");
    save(&hour_session(), &path).expect("writes");
    let mut group = c.benchmark_group("recording");
    group.sample_size(10);
    group.bench_function("open_index_1M", |b| {
        b.iter(|| {
            let file = RecordingFile::open(black_box(&path)).expect("opens");
            assert!(file.message_count().is_some_and(|n| n >= 1_080_000));
            file
        })
    });
    let mut file = RecordingFile::open(&path).expect("opens");
    group.sample_size(50);
    group.bench_function("window_1s", |b| {
        b.iter(|| {
            let part = file.read_window(black_box(1800.0), 1801.0).expect("reads");
            assert_eq!(part.lpm[&Location::Body].len(), 100);
            part
        })
    });
    group.finish();
}

criterion_group!(benches, recording);
criterion_main!(benches);
