//! Model speed: one straight must re-run well inside a frame.

use criterion::{Criterion, criterion_group, criterion_main};
use skater::model::example::SteadyStraight;
use skater::model::simulate;
use std::hint::black_box;

fn steady_straight(c: &mut Criterion) {
    let plan = SteadyStraight::default().plan();
    let mut group = c.benchmark_group("simulate");
    // 840 RK4 steps with input evaluation, projection and every output, kept in memory.
    group.bench_function("steady_straight", |b| {
        b.iter(|| simulate(black_box(&plan)).expect("example plan simulates"))
    });
    group.finish();
}

criterion_group!(benches, steady_straight);
criterion_main!(benches);
