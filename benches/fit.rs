//! Fitting speed: α, k1 and μ on one straight of the bundled session, profiles included.

use criterion::{Criterion, criterion_group, criterion_main};
use skater::compare::Measurement;
use skater::fit::{Bounded, Constant, FitOptions, Segment, Trial, fit};
use skater::model::Params;
use skater::recording::store::load;
use std::path::Path;

fn fitting(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings/sample.mcap");
    let rec = load(&path).expect("bundled recording").0;
    let (t0, t1) = rec.straights()[0];
    let segments = [Segment {
        plan: rec.plans[0].clone(),
        measurement: Measurement::new(&rec, t0, t1),
    }];
    let free: Vec<Bounded> = [Constant::Alpha, Constant::K1, Constant::Mu]
        .iter()
        .map(|c| (*c, c.default_bounds()))
        .collect();
    let start = Trial {
        params: Params::default(),
        shift: 0.0,
        vertical: None,
    };
    let mut group = c.benchmark_group("fit");
    group.sample_size(10);
    group.bench_function("straight_alpha_k1_mu", |b| {
        b.iter(|| fit(&segments, start, &free, &FitOptions::default(), |_| {}).expect("fits"))
    });
    group.finish();
}

criterion_group!(benches, fitting);
criterion_main!(benches);
