//! Rerun ingest speed: chunks as the gRPC server delivers them (Arrow messages) decoded into
//! measured samples (goal ≥ 1 M positions/s).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use re_sdk::log::{Chunk, ChunkId, TimeColumn};
use re_sdk_types::archetypes::Points3D;
use skater::rerun::ingest::Decoder;
use std::hint::black_box;

fn ingest(c: &mut Criterion) {
    let rows: u32 = 10_000;
    let t: Vec<f64> = (0..rows).map(|i| f64::from(i) / 30.0).collect();
    let p: Vec<[f32; 3]> = t.iter().map(|t| [0.1, 8.0 * *t as f32, 1.1]).collect();
    let time = TimeColumn::new_duration_secs("time", t.iter().copied());
    let indexes = [(*time.timeline().name(), time)].into_iter().collect();
    let components = Points3D::update_fields()
        .with_positions(p)
        .columns_of_unit_batches()
        .expect("serializes")
        .map(|c| (c.descriptor, c.list_array))
        .collect();
    let chunk = Chunk::from_auto_row_ids(
        ChunkId::new(),
        "skater/igps/upper_body".into(),
        indexes,
        components,
    )
    .expect("a chunk");
    let message = chunk.to_arrow_msg().expect("an Arrow message");
    let mut group = c.benchmark_group("ingest");
    group.throughput(Throughput::Elements(u64::from(rows)));
    group.bench_function("points3d_10k", |b| {
        let mut decoder = Decoder::default();
        let mut out = Vec::with_capacity(rows as usize);
        b.iter(|| {
            out.clear();
            let chunk = Chunk::from_arrow_msg(black_box(&message)).expect("decodes");
            decoder.chunk(&chunk, &mut out);
            out.len()
        })
    });
    group.finish();
}

criterion_group!(benches, ingest);
criterion_main!(benches);
