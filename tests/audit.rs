//! The propulsion audit (`skater audit`) on synthetic sessions, whose truth balances: at the
//! true constants the measured energy taken equals the model's leg work stroke by stroke; at
//! a wrong ice friction the missing force is the friction the model lacks.

use skater::model::Params;
use skater::model::example::SteadyStraight;
use skater::model_input::Stance;
use skater::recording::Recording;
use skater::recording::synth::{SynthOptions, synthesize};
use skater::strokes::audit::{Phase, audit_straight};

fn ideal(double_stance: Option<(f64, f64)>) -> Recording {
    synthesize(&SynthOptions {
        noise: false,
        straights: 1,
        recipe: SteadyStraight::default(),
        double_stance,
        ..SynthOptions::default()
    })
    .expect("synthesizes")
}

#[test]
fn at_the_true_constants_every_stroke_balances() {
    let rec = ideal(None);
    let truth = rec.plans[0].params;
    let audit = audit_straight(&rec, 0, Stance::default(), &truth).unwrap();
    let n = audit.strokes.len();
    assert!(n >= 5);
    // The first and last strokes end where the velocity fits see one side only.
    for s in &audit.strokes[1..n - 1] {
        for p in s.phases.iter().filter(|p| p.phase == Phase::Single) {
            let a = p.account.expect("covered");
            assert!(
                a.deficit.abs() <= 0.01 * a.required,
                "stroke {}: required {} J, model {} J",
                s.index,
                a.required,
                a.model_leg
            );
        }
    }
    let missing = audit.missing_force.unwrap();
    assert!(missing.abs() < 0.5, "{missing} N");
}

#[test]
fn a_wrong_ice_friction_shows_as_the_force_it_takes() {
    let rec = ideal(None);
    let truth = rec.plans[0].params;
    let doubled = Params {
        mu: 2.0 * truth.mu,
        ..truth
    };
    let at = |p: &Params| audit_straight(&rec, 0, Stance::default(), p).unwrap();
    let (base, wrong) = (at(&truth), at(&doubled));
    // The model run at μ doubled slows, its leg work is the input's; what the measurement
    // then needs over the straight is the truth's plus μ m g more, per metre.
    let extra = wrong.missing_force.unwrap() - base.missing_force.unwrap();
    let expected = truth.mu * truth.mass * truth.g;
    assert!(
        (extra - expected).abs() <= 0.05 * expected,
        "extra missing force {extra} N, μ m g = {expected} N"
    );
}

/// ∫ p_h and ∫ p_ext [J] over the samples where `run` has a secondary skate.
fn double_stance_work(run: &skater::model::Run, dt: f64) -> (f64, f64) {
    (run.samples.iter().zip(&run.second))
        .filter_map(|(s, x)| Some((s.p_h * dt, x.as_ref()?.p_ext * dt)))
        .fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1))
}

#[test]
fn the_measured_force_variant_recovers_the_second_skates_work() {
    use skater::model::double_stance::{STIFFNESS, Variant};
    use skater::model_input::{InputOptions, session_input};
    // The truth: the compliant double stance over 0.10 s before and 0.12 s after each change.
    let rec = ideal(Some((0.1, 0.12)));
    let truth_plan = &rec.plans[0];
    let truth = double_stance_work(&skater::model::simulate(truth_plan).unwrap(), truth_plan.dt);
    // The model input built from the measurement, the second skate's measured force applied.
    let stance = Stance {
        double: Some((Variant::MeasuredForce, STIFFNESS)),
        ..Stance::default()
    };
    let options = InputOptions {
        stance,
        ..InputOptions::new(truth_plan.params)
    };
    let plan = (session_input(&rec, &rec.straights(), &options).pop())
        .unwrap()
        .unwrap()
        .plan;
    let model = double_stance_work(&skater::model::simulate(&plan).unwrap(), plan.dt);
    assert!(
        truth.1 < -20.0,
        "the truth's second skate takes energy: {truth:?}"
    );
    for (what, m, t) in [
        ("leg", model.0, truth.0),
        ("second skate", model.1, truth.1),
    ] {
        assert!(
            (m - t).abs() <= 0.15 * t.abs(),
            "{what}: {m:.1} J from the measured force against {t:.1} J in the truth"
        );
    }
    // The audit sees the double stance and books the second skate's work there.
    let audit = audit_straight(&rec, 0, stance, &truth_plan.params).unwrap();
    assert!(audit.double.duration > 1.0, "{:?}", audit.double);
    assert!((audit.double.model_second - model.1).abs() < 0.2 * model.1.abs());
}
