//! Model speed: one straight must re-run well inside a frame; a fit re-runs it through its
//! schedule, with and without the forward sensitivities of its Jacobian.

use criterion::{Criterion, criterion_group, criterion_main};
use skater::model::example::SteadyStraight;
use skater::model::{Schedule, simulate};
use std::hint::black_box;

fn steady_straight(c: &mut Criterion) {
    let plan = SteadyStraight::default().plan();
    let mut group = c.benchmark_group("simulate");
    // 840 RK4 steps with input evaluation, projection and every output, kept in memory.
    group.bench_function("steady_straight", |b| {
        b.iter(|| simulate(black_box(&plan)).expect("example plan simulates"))
    });
    let schedule = Schedule::new(&plan).expect("example plan is valid");
    group.bench_function("schedule_run", |b| {
        b.iter(|| schedule.run(black_box(&plan.params), &plan.initial))
    });
    group.bench_function("schedule_run_with_tangents", |b| {
        b.iter(|| schedule.run_with_tangents(black_box(&plan.params), &plan.initial))
    });
    group.finish();
}

criterion_group!(benches, steady_straight);
criterion_main!(benches);
