//! Model versus measurement: J responds to false input data, and a fit of the friction
//! constants recovers what steady-straight data determine (the total resistance).

mod common;

use common::synth;

use skater::compare::{Measurement, Positions};
use skater::fit::select::{input_replicates as replicates_of, straight_segments};
use skater::fit::{
    Bounded, Constant, Estimate, FitOptions, Fitter, Intervals, Segment, Start, Trial, Weighting,
    fit, objective, sensitivity,
};
use skater::model::example::SteadyStraight;
use skater::model::{Params, SimulatedUpperBody, StrokePlan, simulate};
use skater::model_input::{InputOptions, Stance, straight_input, stroke_plans};
use skater::recording::synth::{SynthOptions, synthesize};
use skater::recording::{Location, Recording};

fn truth() -> Params {
    Params {
        alpha: 0.1,
        k1: 0.30,
        mu: 0.006,
        ..Params::default()
    }
}

/// J of the model run on input built from `rec` (appendix T) with the true constants.
fn j_from_measured_input(rec: &Recording) -> f64 {
    let (t0, t1) = rec.straights()[0];
    let input = straight_input(rec, t0, t1, &InputOptions::new(truth())).unwrap();
    let run = simulate(&input.plan).unwrap();
    Measurement::new(rec, t0, t1).compare(&run, 0.0).j
}

/// `straights` noisy laps at speeds ±8 % apart, with their true stroke plans.
fn noisy_laps(seed: u64, straights: usize) -> Recording {
    synthesize(&SynthOptions {
        seed,
        straights,
        recipe: SteadyStraight {
            params: truth(),
            ..SteadyStraight::default()
        },
        noise: true,
        speed_spread: 0.08,
        mocap: false,
        double_stance: None,
        ..SynthOptions::default()
    })
    .unwrap()
}

/// Each straight of `rec` with its true plan, compared with the body track from `positions`.
fn lap_segments(rec: &Recording, positions: Positions) -> Vec<Segment> {
    rec.straights()
        .iter()
        .zip(&rec.plans)
        .map(|((t0, t1), plan)| Segment {
            plan: plan.clone(),
            measurement: Measurement::with_positions(rec, *t0, *t1, positions),
        })
        .collect()
}

/// Each straight of `rec` with the model input built from its measurement, the session at
/// once (as `skater fit` does).
fn measured_segments(rec: &Recording) -> Vec<Segment> {
    let straights = straight_segments(rec, truth(), Positions::Tracked, Stance::default());
    assert!(straights.left_out.is_empty(), "{:?}", straights.left_out);
    straights.segments.into_iter().map(|(_, s)| s).collect()
}

/// The model input of `rec`'s straights built again `count` times from the data with their
/// iGPS noise added once more, as `skater fit --input-replicates` does (other seeds).
fn input_replicates(rec: &Recording, count: u64) -> Vec<Vec<StrokePlan>> {
    let all: std::collections::BTreeSet<usize> = (0..rec.straights().len()).collect();
    (replicates_of(rec, (truth(), Stance::default()), 100..100 + count, &all).into_iter())
        .map(|plans| plans.into_values().collect())
        .collect()
}

/// Fit k1 and μ within their default bounds, from the default constants with the true α.
fn friction_fit() -> (Vec<Bounded>, Trial) {
    let constants = [Constant::K1, Constant::Mu]
        .iter()
        .map(|c| (*c, c.default_bounds()))
        .collect();
    let start = Trial {
        params: Params {
            alpha: truth().alpha,
            ..Params::default()
        },
        shift: 0.0,
        upper_body: None,
    };
    (constants, start)
}

#[test]
fn false_input_data_raise_j_monotonically() {
    // Thesis 5.5.1.3: `A cos(2πt/T)`, T = 140 ms, added to the skates' velocity in x and y
    // (their positions get its integral) corrupts the input (heading, u, v); the fit of the
    // input must not absorb it, so J has to grow with the amplitude A [m/s].
    let clean = synth::session(1, 1, false, truth());
    let mut last = j_from_measured_input(&clean);
    let period = 0.14;
    for amplitude in [0.2, 0.4, 0.8, 1.6] {
        let mut rec = clean.clone();
        for loc in [Location::LeftSkate, Location::RightSkate] {
            let track = rec.igps.get_mut(&loc).unwrap();
            for (t, p) in track.t.iter().zip(track.v.iter_mut()) {
                let shift = amplitude * period / std::f64::consts::TAU
                    * (std::f64::consts::TAU * t / period).sin();
                p[0] += shift;
                p[1] += shift;
            }
        }
        let j = j_from_measured_input(&rec);
        assert!(
            j > last,
            "amplitude {amplitude} m/s: J {j} not above {last}"
        );
        last = j;
    }
}

#[test]
fn a_fit_recovers_the_total_resistance_of_a_steady_straight() {
    let rec = synth::session(2, 1, true, truth());
    let (t0, t1) = rec.straights()[0];
    let measurement = Measurement::new(&rec, t0, t1);
    let plan = rec.plans[0].clone();
    let (constants, start) = friction_fit();
    let segments = [Segment { plan, measurement }];
    let f = fit(&segments, start, &constants, &FitOptions::default(), |_| {}).unwrap();
    let (j_truth, _) = objective(
        &segments,
        &Trial {
            params: truth(),
            shift: 0.0,
            upper_body: None,
        },
        Weighting::Precision,
    );
    assert!(
        f.comparison.j <= j_truth * (1.0 + 1e-9),
        "the optimum {} is no worse than the truth {j_truth}",
        f.comparison.j
    );
    // At steady speed air and ice friction trade off along k1 v² + μ m g = const: that sum is
    // what the data fix.
    let resistance = |p: &Params| p.k1 * 8.6f64.powi(2) + p.mu * p.mass * p.g;
    let (fitted, true_total) = (resistance(&f.trial.params), resistance(&truth()));
    assert!(
        (fitted / true_total - 1.0).abs() < 0.02,
        "resistance {fitted:.2} N vs {true_total:.2} N"
    );
    for (c, e) in &f.estimates {
        assert!(e.lo <= e.value && e.value <= e.hi, "{}: {e:?}", c.name());
    }
    assert!(f.evaluations > 10 && f.effective_samples >= 1.0);
}

#[test]
fn laps_at_different_speeds_separate_air_from_ice_friction() {
    // Two laps at different speeds, the true input, precision weighting: k1 (∝ v²) and μ
    // (constant) come apart, and the profile intervals (other constants re-fitted at every
    // point) contain the truth.
    let rec = noisy_laps(5, 2);
    let segments = lap_segments(&rec, Positions::Tracked);
    let (constants, start) = friction_fit();
    let f = fit(
        &segments,
        start,
        &constants,
        &FitOptions {
            starts: 2,
            intervals: Intervals::Profile,
            ..FitOptions::default()
        },
        |_| {},
    )
    .unwrap();
    for (c, e) in &f.estimates {
        let (t, tolerance) = match c {
            Constant::K1 => (truth().k1, 0.05 * truth().k1),
            _ => (truth().mu, 0.001),
        };
        assert!(
            (e.value - t).abs() < tolerance,
            "{}: {} vs truth {t}",
            c.name(),
            e.value
        );
        assert!(
            e.identifiable && e.lo <= e.value && e.value <= e.hi,
            "{}: {e:?}",
            c.name()
        );
    }
    // From the same optimum, the curvature of J gives the profiles' intervals.
    let quick = fit(
        &segments,
        f.trial,
        &constants,
        &FitOptions {
            starts: 1,
            intervals: Intervals::Curvature,
            ..FitOptions::default()
        },
        |_| {},
    )
    .unwrap();
    assert!(quick.profiles.is_empty() && quick.evaluations < f.evaluations / 5);
    for ((c, p), (_, q)) in f.estimates.iter().zip(&quick.estimates) {
        let (wp, wq) = (p.hi - p.lo, q.hi - q.lo);
        // Measured: the widths agree to 1e-4; stated: within a factor 1.25.
        assert!(
            q.identifiable && wq > wp / 1.25 && wq < wp * 1.25,
            "{}: profile {p:?}, curvature {q:?}",
            c.name()
        );
    }
    let curves = sensitivity(&segments, &quick.trial, &constants, Weighting::Precision);
    assert_eq!(curves.len(), 2);
    assert!(curves.iter().all(|(_, points)| points.len() == 21));
}

#[test]
fn lpm_grade_positions_give_honest_intervals() {
    // The same two laps as above, compared with the LPM body track (2D, smoothed, ~130 mm
    // error, 170 mm bias) instead of iGPS: the intervals must widen to contain the truth, and
    // a constant the data cannot pin down is flagged rather than given a precise number.
    let rec = noisy_laps(5, 2);
    let (constants, start) = friction_fit();
    let options = FitOptions {
        starts: 2,
        ..FitOptions::default()
    };
    let igps = fit(
        &lap_segments(&rec, Positions::Tracked),
        start,
        &constants,
        &options,
        |_| {},
    )
    .unwrap();
    let lpm = fit(
        &lap_segments(&rec, Positions::Lpm),
        start,
        &constants,
        &options,
        |_| {},
    )
    .unwrap();
    for ((c, fine), (_, coarse)) in igps.estimates.iter().zip(&lpm.estimates) {
        let t = match c {
            Constant::K1 => truth().k1,
            _ => truth().mu,
        };
        assert!(
            coarse.lo <= t && t <= coarse.hi,
            "{}: LPM interval {coarse:?} misses the truth {t}",
            c.name()
        );
        assert!(
            coarse.hi - coarse.lo > 3.0 * (fine.hi - fine.lo),
            "{}: LPM {coarse:?} is not wider than iGPS {fine:?}",
            c.name()
        );
        let (lo, hi) = c.default_bounds();
        assert_eq!(
            coarse.identifiable,
            !(coarse.lo <= lo && coarse.hi >= hi),
            "the flag is set exactly where J is flat over the range"
        );
    }
}

#[test]
fn alpha_k1_and_mu_come_back_when_the_start_is_fitted() {
    // Four noisy laps at speeds ±8 % apart with their true leg extension, but each started
    // 0.15 m/s too fast and 5 cm off (what a one-sided estimate at a straight's first sample
    // gives): fitting the starts alongside, α, k1 and μ come back within the issue's
    // tolerances (α 0.05, k1 5 %, μ 0.001) for several seeds, their intervals contain the
    // truth; taking the start as measured biases them.
    let constants = synth::model_constants();
    let start = Trial {
        params: Params::default(),
        shift: 0.0,
        upper_body: None,
    };
    let options = |start| FitOptions {
        starts: 2,
        intervals: Intervals::Curvature,
        start,
        ..FitOptions::default()
    };
    for seed in [1, 2, 3] {
        let rec = noisy_laps(seed, 4);
        let mut segments = lap_segments(&rec, Positions::Tracked);
        for s in &mut segments {
            let i = &mut s.plan.initial;
            let speed = i.vx.hypot(i.vy);
            (i.vx, i.vy) = (i.vx * (speed + 0.15) / speed, i.vy * (speed + 0.15) / speed);
            i.x += 0.05;
        }
        let fitted = fit(
            &segments,
            start,
            &constants,
            &options(Start::Fitted),
            |_| {},
        )
        .unwrap();
        let measured = fit(
            &segments,
            start,
            &constants,
            &options(Start::Measured),
            |_| {},
        )
        .unwrap();
        for (c, e) in &fitted.estimates {
            let (t, tolerance) = synth::truth_and_tolerance(*c, &truth());
            assert!(
                (e.value - t).abs() < tolerance && e.lo <= t && t <= e.hi,
                "seed {seed}, {}: {e:?} vs truth {t}",
                c.name()
            );
        }
        for s in &fitted.starts {
            assert!(
                (s.speed + 0.15).abs() < 0.02 && (s.x + 0.05).abs() < 0.02,
                "seed {seed}: start offset {s:?}"
            );
        }
        let off = |f: &skater::fit::Fit| {
            f.estimates
                .iter()
                .map(|(c, e)| {
                    let (t, tolerance) = synth::truth_and_tolerance(*c, &truth());
                    (e.value - t).abs() / tolerance
                })
                .fold(0.0, f64::max)
        };
        assert!(
            off(&measured) > 1.0,
            "seed {seed}: with the start as measured the fit should miss: {:?}",
            measured.estimates
        );
    }
}

#[test]
fn alpha_k1_and_mu_come_back_from_the_leg_extension_built_from_measurement() {
    // The whole pipeline: four noisy laps at ±8 % (iGPS σ 1.5 mm, 67 % coverage on the
    // skates and 82 % on the body, clustered gaps; noisy force skates), the leg extension
    // built from that measurement (appendix T, the skates' templates pooled over the
    // session), α, k1 and μ fitted from the default constants with the straights' starts:
    // within the tolerances (α 0.05, k1 5 %, μ 0.001) for five seeds. Found: α 0.072,
    // 0.101, 0.077, 0.110, 0.064; k1 0.310, 0.306, 0.303, 0.297, 0.299; μ 0.0052, 0.0056,
    // 0.0056, 0.0062, 0.0067. With templates of each straight alone, seed 2 gives k1 0.17.
    let start = Trial {
        params: Params::default(),
        shift: 0.0,
        upper_body: None,
    };
    let options = FitOptions {
        starts: 2,
        intervals: Intervals::Curvature,
        ..FitOptions::default()
    };
    for seed in 1..=5 {
        let rec = noisy_laps(seed, 4);
        let f = fit(
            &measured_segments(&rec),
            start,
            &synth::model_constants(),
            &options,
            |_| {},
        )
        .unwrap();
        for (c, e) in &f.estimates {
            let (t, tolerance) = synth::truth_and_tolerance(*c, &truth());
            assert!(
                (e.value - t).abs() < tolerance,
                "seed {seed}, {}: {e:?} vs truth {t}",
                c.name()
            );
        }
    }
}

#[test]
fn intervals_stay_honest_when_the_model_input_is_built_from_measurement() {
    // Four laps at ±8 %, the leg extension built from the noisy iGPS data: its error is not
    // measurement noise, and what the straights share of it (their templates are pooled over
    // the session) no leave-one-straight-out fit can see. Widened to the spread of refits
    // with the input built again from the data with their noise added once more (as `skater
    // fit` does by default), the intervals cover the truth as 95 % intervals should: of ten
    // (five seeds, k1 and μ) at least nine, and a miss by no more than a fifth of the
    // interval's width. With the true input the same intervals stay narrow.
    let (constants, start) = friction_fit();
    let options = FitOptions {
        starts: 1,
        intervals: Intervals::Curvature,
        ..FitOptions::default()
    };
    let mut misses = Vec::new();
    for seed in 1..=5 {
        let rec = noisy_laps(seed, 4);
        let measured = measured_segments(&rec);
        let mut fitter = Fitter::new(&measured, start, &constants, options).unwrap();
        let mut f = fitter.fit(|_| {}).unwrap();
        fitter.widen_to_input_spread(&mut f, &input_replicates(&rec, 4));
        for (c, e) in &f.estimates {
            let t = synth::truth_and_tolerance(*c, &truth()).0;
            let outside = (e.lo - t).max(t - e.hi);
            if outside > 0.0 {
                misses.push((seed, c.name(), *e, outside / (e.hi - e.lo)));
            }
        }
        let exact = fit(
            &lap_segments(&rec, Positions::Tracked),
            start,
            &constants,
            &options,
            |_| {},
        )
        .unwrap();
        let k1 = &exact.estimates[0].1;
        assert!(
            k1.identifiable && k1.hi - k1.lo < 0.03 && k1.lo <= 0.3 && 0.3 <= k1.hi,
            "seed {seed}, true input: {k1:?}"
        );
    }
    assert!(
        misses.len() <= 1 && misses.iter().all(|m| m.3 < 0.2),
        "intervals missing the truth (seed, constant, estimate, miss / width): {misses:?}"
    );
}

#[test]
fn the_input_rebuilt_with_its_noise_again_shows_a_bias_all_straights_share() {
    // Seed 1: the leg extension built from measurement is off at the stroke ends in the same
    // way on all four straights (the session's templates), so every straight, and every
    // leave-one-out fit, agrees on constants a little away from the truth (α, k1 and μ
    // fitted: k1 0.310 [0.304, 0.316], μ 0.0052 [0.0046, 0.0058]): falsely precise.
    // Refitting with the input rebuilt from the data with their noise added once more shows
    // how closely the input, and with it the constants, is determined: widened to that
    // spread (k1 [0.294, 0.326], μ [0.0038, 0.0066], α [0, 0.30]) they contain the truth.
    let constants = synth::model_constants();
    let (_, start) = friction_fit();
    let options = FitOptions {
        starts: 1,
        intervals: Intervals::Curvature,
        ..FitOptions::default()
    };
    let rec = noisy_laps(1, 4);
    let segments = measured_segments(&rec);
    let mut fitter = Fitter::new(&segments, start, &constants, options).unwrap();
    let mut f = fitter.fit(|_| {}).unwrap();
    let narrow_misses = (f.estimates.iter())
        .filter(|(c, e)| !(e.lo..=e.hi).contains(&synth::truth_and_tolerance(*c, &truth()).0))
        .count();
    fitter.widen_to_input_spread(&mut f, &input_replicates(&rec, 6));
    for (c, e) in &f.estimates {
        let t = synth::truth_and_tolerance(*c, &truth()).0;
        assert!(
            e.lo <= t && t <= e.hi,
            "{}: {e:?} misses the truth {t}",
            c.name()
        );
    }
    assert!(
        narrow_misses > 0,
        "without the input's spread some interval should miss the truth"
    );
}

#[test]
fn pooled_strokes_do_not_carry_the_input_errors_at_the_stroke_changes() {
    // Seed 2 with the input built straight by straight, off at the stroke ends alike on all
    // four straights (whole straights: k1 0.17, μ 0.017). Each stroke run from the measured
    // state at its start keeps such an error inside its stroke: the pooled strokes give the
    // same constants with the measured input as with the true one.
    let rec = noisy_laps(2, 4);
    let (constants, start) = friction_fit();
    let options = FitOptions {
        starts: 1,
        intervals: Intervals::Curvature,
        ..FitOptions::default()
    };
    let pooled = |plans: Vec<StrokePlan>| -> Vec<Segment> {
        (plans.iter())
            .flat_map(|plan| stroke_plans(&rec, plan))
            .map(|plan| Segment {
                measurement: Measurement::new(&rec, plan.t_start(), plan.t_end() - 1e-6),
                plan,
            })
            .collect()
    };
    let measured = pooled(
        (rec.straights().iter())
            .map(|&(t0, t1)| {
                (straight_input(&rec, t0, t1, &InputOptions::new(truth())).unwrap()).plan
            })
            .collect(),
    );
    let exact = pooled(rec.plans.clone());
    assert!(measured.len() >= 16 && measured.len() == exact.len());
    let [from_measured, from_truth] = [measured, exact].map(|segments| {
        fit(&segments, start, &constants, &options, |_| {})
            .unwrap()
            .estimates
    });
    // Both lie on the same k1–μ ridge (seed 2: k1 0.339 and 0.329, μ 0.0028 and 0.0036, each
    // ±0.09 and ±0.005): the strokes' insides fix the total resistance, the laps' speeds
    // the split, and the measured input moves neither by a tenth of its interval.
    let resistance = |e: &[(Constant, Estimate)]| {
        let (k1, mu) = (e[0].1.value, e[1].1.value);
        k1 * 8.6f64.powi(2) + mu * truth().mass * truth().g
    };
    let moved = resistance(&from_measured) - resistance(&from_truth);
    assert!(
        moved.abs() < 0.3,
        "resistance at 8.6 m/s moved by {moved} N"
    );
    for ((c, m), (_, t)) in from_measured.iter().zip(&from_truth) {
        assert!(
            (m.value - t.value).abs() < 0.1 * (t.hi - t.lo),
            "{}: {m:?} with the measured input, {t:?} with the true one",
            c.name()
        );
        let truth = synth::truth_and_tolerance(*c, &truth()).0;
        assert!(m.lo <= truth && truth <= m.hi, "{}: {m:?}", c.name());
    }
}

#[test]
fn the_phase_of_the_simulated_vertical_motion_comes_back() {
    // The synthetic straight's upper body moves as the simulated motion of 5.2.3 with t_d at a
    // quarter period (lowest at the stroke change, amplitude 7 %). With that motion in place
    // of the measured height and the other constants true, the phase fitted from 0.1 returns
    // to 0.25, through the normal force it shapes (λ_n = M_B (ẅ + g) + M_S g).
    let rec = synth::session(1, 1, false, truth());
    let (t0, t1) = rec.straights()[0];
    let segments = [Segment {
        plan: rec.plans[0].clone(),
        measurement: Measurement::new(&rec, t0, t1),
    }];
    let start = Trial {
        upper_body: Some(SimulatedUpperBody {
            phase: 0.1,
            ..SimulatedUpperBody::with_amplitude(0.07)
        }),
        ..Trial::new(truth())
    };
    let phase = [(Constant::Phase, Constant::Phase.default_bounds())];
    let options = FitOptions {
        intervals: Intervals::Curvature,
        ..FitOptions::default()
    };
    let f = fit(&segments, start, &phase, &options, |_| {}).unwrap();
    let fitted = f.trial.upper_body.unwrap().phase;
    assert!((fitted - 0.25).abs() < 0.005, "phase {fitted}");
    let e = f.estimates[0].1;
    assert!(e.identifiable && e.lo <= 0.25 && 0.25 <= e.hi, "{e:?}");
    // Without a vertical motion to fit, the fit refuses.
    assert!(fit(&segments, Trial::new(truth()), &phase, &options, |_| {}).is_err());
}

/// `straights` noisy laps of the spec's recipe at one speed (seed 1): their constants and
/// each straight's fit segment.
fn one_speed_laps(straights: usize) -> (Params, Vec<(usize, Segment)>) {
    let rec = synthesize(&SynthOptions {
        seed: 1,
        straights,
        ..SynthOptions::default()
    })
    .unwrap();
    let params = rec.meta.params();
    let segments = straight_segments(&rec, params, Positions::Tracked, Stance::default());
    (params, segments.segments)
}

/// α, k1 and μ fitted to `segment` from `params` (one start), their intervals by `intervals`.
fn estimates_of(
    segment: &Segment,
    params: Params,
    intervals: Intervals,
) -> Vec<(Constant, Estimate)> {
    let options = FitOptions {
        starts: 1,
        intervals,
        ..FitOptions::default()
    };
    let segments = [segment.clone()];
    fit(
        &segments,
        Trial::new(params),
        &synth::model_constants(),
        &options,
        |_| {},
    )
    .unwrap()
    .estimates
}

#[test]
fn curvature_and_profile_intervals_agree_where_j_is_flat_between_k1_and_mu() {
    // One straight at one speed (a noisy synthetic lap of the spec's recipe): J is flat
    // along k1 against μ, and the bounds (μ ≥ 0) end that valley. The profiles of J find k1
    // within about [0.10, 0.36]; the curvature, profiled within the same bounds, finds the
    // same interval (where its plain quadratic said NOT IDENTIFIABLE over [0.10, 0.60]).
    let (params, segments) = one_speed_laps(1);
    let segment = &segments[0].1;
    let (curvature, profile) = (
        estimates_of(segment, params, Intervals::Curvature),
        estimates_of(segment, params, Intervals::Profile),
    );
    for ((c, q), (_, p)) in curvature.iter().zip(&profile) {
        assert_eq!(
            q.identifiable,
            p.identifiable,
            "{}: {q:?} vs {p:?}",
            c.name()
        );
        let (wq, wp) = (q.hi - q.lo, p.hi - p.lo);
        assert!(
            wq > wp / 1.25 && wq < wp * 1.25,
            "{}: {q:?} vs {p:?}",
            c.name()
        );
    }
    let k1 = &curvature[1].1;
    assert!(k1.identifiable && k1.hi < 0.45, "{k1:?}");
}

#[test]
fn both_interval_methods_give_one_point_estimate() {
    // Laps at one speed, where J is flat along k1 against μ: the first descent can stop short
    // in that valley. Each method checks its intervals for a lower J and moves there, so the
    // default (curvature) and the profiles agree on the optimum within a tenth of the interval.
    let (params, segments) = one_speed_laps(3);
    for (k, segment) in segments.iter().skip(1) {
        let (curvature, profile) = (
            estimates_of(segment, params, Intervals::Curvature),
            estimates_of(segment, params, Intervals::Profile),
        );
        for ((c, q), (_, p)) in curvature.iter().zip(&profile) {
            let tenth = 0.1 * (q.hi - q.lo).max(p.hi - p.lo);
            assert!(
                (q.value - p.value).abs() <= tenth,
                "straight {k}, {}: {} (curvature) against {} (profile), a tenth of the interval {tenth}",
                c.name(),
                q.value,
                p.value
            );
        }
    }
}
