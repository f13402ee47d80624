//! Fitting speed: what `skater fit` does on the bundled session by default (each straight,
//! model input built from the measurement, curvature intervals, 8 input replicates; goal
//! ≤ 1 s), one straight of it (≤ 0.3 s), the three straights jointly (≤ 0.6 s); α, k1 and μ
//! on one straight with its true plan, with curvature and with profile intervals (≤ 3 s);
//! and building a straight's model input from its measurement (appendix T), alone and with
//! the session's other straights, which every fit of measured input starts with.

use criterion::{Criterion, criterion_group, criterion_main};
use skater::compare::Measurement;
use skater::fit::select::Scope;
use skater::fit::session::{FitRequest, fit_recording};
use skater::fit::{Bounded, Constant, FitOptions, Intervals, Segment, Trial, fit};
use skater::model::Params;
use skater::model_input::{InputOptions, session_input, straight_input};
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
    let free: Vec<Bounded> = Constant::MODEL
        .iter()
        .map(|c| (*c, c.default_bounds()))
        .collect();
    let start = Trial {
        params: Params::default(),
        shift: 0.0,
        upper_body: None,
    };
    let mut group = c.benchmark_group("fit");
    group.sample_size(10);
    for (name, intervals) in [
        ("straight_alpha_k1_mu", Intervals::Curvature),
        ("straight_alpha_k1_mu_profiles", Intervals::Profile),
    ] {
        let options = FitOptions {
            intervals,
            ..FitOptions::default()
        };
        group.bench_function(name, |b| {
            b.iter(|| fit(&segments, start, &free, &options, |_| {}).expect("fits"))
        });
    }
    for (name, scope) in [
        ("session_default", Scope::EachStraight),
        ("straight_default", Scope::Straight(0)),
        ("joint3", Scope::Joint),
    ] {
        let request = FitRequest {
            scope,
            ..FitRequest::default()
        };
        group.bench_function(name, |b| {
            b.iter(|| fit_recording(&rec, None, &request, &|_| {}).expect("fits"))
        });
    }
    group.finish();
    let options = InputOptions::new(Params::default());
    let mut group = c.benchmark_group("model_input");
    group.bench_function("straight", |b| {
        b.iter(|| straight_input(&rec, t0, t1, &options).expect("model input"))
    });
    let spans = rec.straights();
    group.bench_function("session", |b| {
        b.iter(|| session_input(&rec, &spans, &options))
    });
    group.finish();
}

criterion_group!(benches, fitting);
criterion_main!(benches);
