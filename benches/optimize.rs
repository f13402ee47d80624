//! The optimiser: the fastest steady straight for a default athlete from 8 starts (goal
//! ≤ 10 s on 2 cores).

use criterion::{Criterion, criterion_group, criterion_main};
use skater::optimize::{Athlete, Objective, OptimizeOptions, optimize};

fn max_speed(c: &mut Criterion) {
    let athlete = Athlete::parse(
        r#"{"format": "skater-athlete/1", "mass": 77, "leg_max": 1.05, "power_mean": 250, "power_peak": 1200}"#,
    )
    .expect("an athlete");
    let mut group = c.benchmark_group("optimize");
    group.sample_size(10);
    group.bench_function("max_speed", |b| {
        b.iter(|| {
            let found = optimize(
                &athlete,
                Objective::MaxSpeed,
                &OptimizeOptions::default(),
                &|| {},
            );
            let optimum = found.expect("an optimum");
            assert!(optimum.evaluation.mean_speed > 8.0);
            optimum.evaluations
        })
    });
    group.finish();
}

criterion_group!(benches, max_speed);
criterion_main!(benches);
