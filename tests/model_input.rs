//! Appendix T on synthetic data: the leg extension recovered from noise-free synthetic
//! positions reproduces the generating plan, and re-simulating it reproduces the body track.

mod common;

use common::synth;
use skater::model::plan::Stroke;
use skater::model::{Side, SimulatedUpperBody, simulate};
use skater::model_input::{
    InputOptions, Segmentation, session_input, straight_input, straights, stroke_starts,
};
use skater::recording::Location;
use skater::recording::synth::{SynthOptions, synthesize};

#[test]
fn strokes_are_found_from_forces_and_from_kinematics() {
    let mut rec = synth::exact(2);
    let truth = rec.strokes();
    rec.events
        .retain(|e| !matches!(e, skater::recording::Event::Stroke { .. }));
    for (k, (t0, t1)) in straights(&rec).into_iter().enumerate() {
        let expected: Vec<(f64, Side)> = truth
            .iter()
            .copied()
            .filter(|(t, _)| (t0..t1).contains(t))
            .collect();
        let forces = stroke_starts(&rec, t0, t1, Segmentation::Forces).unwrap();
        assert_eq!(forces.len(), expected.len(), "straight {k}: {forces:?}");
        for (found, want) in forces.iter().zip(&expected) {
            assert_eq!(found.1, want.1);
            assert!(
                (found.0 - want.0).abs() < 1e-6,
                "force crossing at {} for {}",
                found.0,
                want.0
            );
        }
        let kinematics = stroke_starts(&rec, t0, t1, Segmentation::Kinematics).unwrap();
        assert_eq!(
            kinematics.len(),
            expected.len(),
            "straight {k}: {kinematics:?}"
        );
        // Take-off shows once the skate has lifted CONTACT_HEIGHT: a lag, never a lead.
        for (found, want) in kinematics.iter().skip(1).zip(expected.iter().skip(1)) {
            assert_eq!(found.1, want.1);
            let lag = found.0 - want.0;
            assert!(
                (0.0..0.15).contains(&lag),
                "take-off at {} for {}",
                found.0,
                want.0
            );
        }
    }
}

#[test]
fn leg_extension_is_recovered_from_noise_free_positions() {
    let rec = synth::exact(2);
    let spans = straights(&rec);
    assert_eq!(spans.len(), 2);
    let truth = rec.plans.clone();
    let mut options = InputOptions::new(truth[0].params);
    options.segmentation = Some(Segmentation::Forces);
    // Each straight alone, and both built together (templates pooled over the session).
    let alone = spans
        .iter()
        .map(|&(t0, t1)| straight_input(&rec, t0, t1, &options));
    let together = session_input(&rec, &spans, &options);
    for (k, input) in alone.chain(together).enumerate() {
        let k = k % spans.len();
        let input = input.expect("model input");
        let plan = &input.plan;
        assert_eq!(plan.strokes.len(), truth[k].strokes.len());
        // Compare the fitted and generating series on a fine grid inside every stroke.
        for (fitted, want) in plan.strokes.iter().zip(&truth[k].strokes) {
            assert_eq!(fitted.side, want.side);
            assert!(
                (fitted.t0 - want.t0).abs() < 1e-6
                    && (fitted.duration - want.duration).abs() < 1e-6
            );
            for i in 0..=100 {
                let t = want.t0 + want.duration * i as f64 / 100.0 * 0.999;
                let (a, b) = (fitted.leg_at(t), want.leg_at(t));
                for (name, x, y) in [
                    ("u", a.u.value, b.u.value),
                    ("v", a.v.value, b.v.value),
                    ("w", a.w.value, b.w.value),
                ] {
                    assert!(
                        (x - y).abs() < 1e-3,
                        "straight {k}, t = {t}: {name} {x} vs {y}"
                    );
                }
                let dtheta = (a.theta.value - b.theta.value).to_degrees();
                assert!(
                    dtheta.abs() < 0.1,
                    "straight {k}, t = {t}: theta off by {dtheta}°"
                );
            }
        }
        // Re-simulating the recovered plan reproduces the measured body track.
        let run = simulate(plan).expect("recovered plan simulates");
        let body = &rec.igps[&Location::Body];
        let mut worst: f64 = 0.0;
        for s in &run.samples {
            if let Some(p) = body.interpolate(s.t, 0.05) {
                worst = worst.max((p[0] - s.x_b).hypot(p[1] - s.y_b));
            }
        }
        assert!(worst < 0.01, "straight {k}: body track off by {worst} m");
    }
}

#[test]
fn straights_come_from_the_track_geometry_without_events() {
    let mut rec = synthesize(&SynthOptions {
        straights: 3,
        ..SynthOptions::default()
    })
    .unwrap();
    let truth = rec.straights();
    rec.events.clear();
    let found = straights(&rec);
    assert_eq!(found.len(), truth.len(), "{found:?}");
    for ((a0, a1), (b0, b1)) in found.iter().zip(&truth) {
        // The body sensor may miss the very start or end of a straight.
        assert!(
            (a0 - b0).abs() < 2.0 && (a1 - b1).abs() < 2.0,
            "{a0}–{a1} vs {b0}–{b1}"
        );
    }
}

#[test]
fn noisy_forces_still_cross_at_the_stroke_changes() {
    let mut rec = synthesize(&SynthOptions {
        seed: 21,
        straights: 3,
        ..SynthOptions::default()
    })
    .unwrap();
    let truth = rec.strokes();
    rec.events
        .retain(|e| !matches!(e, skater::recording::Event::Stroke { .. }));
    let mut found = Vec::new();
    for (t0, t1) in rec.straights() {
        found.extend(stroke_starts(&rec, t0, t1, Segmentation::Forces).unwrap());
    }
    assert_eq!(found.len(), truth.len(), "{found:?}");
    for (f, t) in found.iter().zip(&truth) {
        assert_eq!(f.1, t.1);
        // 100 Hz samples, force dropouts of up to 0.3 s.
        assert!((f.0 - t.0).abs() <= 0.31, "{} vs {}", f.0, t.0);
    }
    let exact = found
        .iter()
        .zip(&truth)
        .filter(|(f, t)| (f.0 - t.0).abs() < 0.011)
        .count();
    assert!(
        exact * 10 >= truth.len() * 8,
        "{exact} of {} within one sample",
        truth.len()
    );
}

#[test]
fn simulated_vertical_motion_is_lowest_at_the_stroke_change() {
    let rec = synth::exact(2);
    let (t0, t1) = straights(&rec)[0];
    let mut options = InputOptions::new(rec.plans[0].params);
    options.vertical = skater::model_input::Vertical::Simulated(SimulatedUpperBody {
        z_ave: Some(1.2),
        ..SimulatedUpperBody::with_amplitude(0.07)
    });
    let plan = straight_input(&rec, t0, t1, &options).unwrap().plan;
    for s in &plan.strokes {
        let w = |f: f64| s.leg_at(s.t0 + f * s.duration).w;
        assert!((w(0.0).value - 1.2 * 0.93).abs() < 1e-12 && w(0.0).rate.abs() < 1e-12);
        assert!((w(0.5).value - 1.2 * 1.07).abs() < 1e-12);
    }
}

#[test]
fn input_from_igps_grade_data_keeps_the_skater_on_course() {
    // Noisy, gappy iGPS (67 % skate coverage): sparse strokes take the stroke template, the
    // series are chosen by BIC, short body gaps are bridged. The re-simulated straight keeps
    // the true mean speed and the measured lateral track.
    use skater::compare::Measurement;
    let rec = synthesize(&SynthOptions {
        seed: 1,
        straights: 3,
        ..SynthOptions::default()
    })
    .unwrap();
    for (k, (t0, t1)) in straights(&rec).into_iter().enumerate() {
        let input = straight_input(&rec, t0, t1, &InputOptions::new(rec.plans[k].params)).unwrap();
        let run = simulate(&input.plan).unwrap();
        let truth = simulate(&rec.plans[k]).unwrap();
        let (speed, true_speed) = (
            skater::model::Summary::of(&run).mean_speed,
            skater::model::Summary::of(&truth).mean_speed,
        );
        assert!(
            (speed - true_speed).abs() < 0.2,
            "straight {k}: mean speed {speed} vs {true_speed}"
        );
        let lateral = Measurement::new(&rec, t0, t1)
            .compare(&run, 0.0)
            .residuals
            .x_b;
        assert!(lateral < 0.05, "straight {k}: lateral residual {lateral} m");
    }
}

#[test]
fn the_heading_holds_up_to_the_stroke_ends_on_noisy_data() {
    // What the stroke change turns into speed depends on the blade headings right at the
    // ends of the strokes, where the skate lifts and there are samples on one side only.
    // Headings from the chords between consecutive samples stay within a few milliradians of
    // the truth there (a local fit of the skate velocity was off by up to 0.075 rad).
    let checked = at_stroke_ends(|seed, k, t, fitted, truth| {
        let error = fitted.leg_at(t).theta.value - truth.leg_at(t).theta.value;
        assert!(
            error.abs() < 0.004,
            "seed {seed}, straight {k}, t = {t:.2}: heading off by {error} rad"
        );
    });
    assert_eq!(
        checked, 144,
        "both ends of 3 seeds × 4 straights × 6 strokes"
    );
}

#[test]
fn the_rate_of_the_lateral_extension_holds_up_at_the_stroke_ends() {
    // At a stroke change the body keeps the velocity the old blade allowed, and the new blade
    // takes what it allows: the speed after the change moves by about 2 sin θ ≈ 0.3 times
    // any error in v̇ at the two ends. The skate sensor often misses those ends; the body's
    // velocity (which the no-slip constraint ties to v̇) and the straight's other strokes
    // fill them in; pooled over the whole session, each straight mapped onto them by a gain
    // of its own. RMS over 72 strokes 0.0099 m/s, worst 0.025 (templates of each straight
    // alone: 0.035 and 0.155; skate samples alone: 0.106 and 0.56).
    let mut errors = Vec::new();
    let checked = at_stroke_ends(|_, _, t, fitted, truth| {
        errors.push(fitted.leg_at(t).v.rate - truth.leg_at(t).v.rate)
    });
    assert_eq!(
        checked, 144,
        "both ends of 3 seeds × 4 straights × 6 strokes"
    );
    let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
    let worst = errors.iter().fold(0.0f64, |m, e| m.max(e.abs()));
    assert!(
        rms < 0.015 && worst < 0.04,
        "v̇ at the ends: RMS {rms}, worst {worst} m/s"
    );
}

/// Calls `check(seed, straight, t, fitted, truth)` at both ends of every stroke of the input
/// built from three seeds of four noisy laps at ±8 % (the whole session at once, as `skater
/// fit` builds it), with the stroke that generated it; returns how often it called.
fn at_stroke_ends(mut check: impl FnMut(u64, usize, f64, &Stroke, &Stroke)) -> usize {
    let mut calls = 0;
    for seed in [1, 2, 3] {
        let rec = synthesize(&SynthOptions {
            seed,
            straights: 4,
            speed_spread: 0.08,
            ..SynthOptions::default()
        })
        .unwrap();
        let inputs = session_input(
            &rec,
            &straights(&rec),
            &InputOptions::new(rec.plans[0].params),
        );
        for (k, input) in inputs.into_iter().enumerate() {
            let input = input.unwrap();
            for (fitted, truth) in input.plan.strokes.iter().zip(&rec.plans[k].strokes) {
                for t in [fitted.t0 + 1e-9, fitted.t1() - 1e-9] {
                    check(seed, k, t, fitted, truth);
                    calls += 1;
                }
            }
        }
    }
    calls
}
