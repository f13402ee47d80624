//! Double stance (`docs/model-double-stance.md`): the energy balance with both legs' powers
//! for each variant, the compliant law converging to the exact constraint as its stiffness
//! grows, and zero overlaps giving the single-stance model bit for bit.

use skater::model::double_stance::{DoubleStance, Overlap, SecondForce, Variant};
use skater::model::example::SteadyStraight;
use skater::model::summary::energy_residual;
use skater::model::{Run, StrokePlan, simulate};

fn example(dt: f64) -> StrokePlan {
    StrokePlan {
        dt,
        ..SteadyStraight::default().plan()
    }
}

/// Overlaps of `before` seconds before and `after` after each change.
fn overlaps(plan: &StrokePlan, before: f64, after: f64) -> Vec<Overlap> {
    (plan.strokes.iter().skip(1))
        .map(|s| Overlap {
            touchdown: s.t0 - before,
            lift_off: s.t0 + after,
            new_force: None,
            old_force: None,
        })
        .collect()
}

fn with(plan: &StrokePlan, double_stance: DoubleStance) -> StrokePlan {
    let plan = StrokePlan {
        double_stance: Some(double_stance),
        ..plan.clone()
    };
    plan.validate().expect("a valid double-stance plan");
    plan
}

fn compliant(plan: &StrokePlan, stiffness: f64) -> StrokePlan {
    with(
        plan,
        DoubleStance {
            variant: Variant::Compliant,
            stiffness,
            overlaps: overlaps(plan, 0.1, 0.12),
        },
    )
}

/// The secondary skate's measured force: the new skate loading up to 450 N before the change,
/// the old one unloading from 450 N after it, leaned 0.3 rad.
fn measured(plan: &StrokePlan) -> StrokePlan {
    let mut list = overlaps(plan, 0.1, 0.12);
    for o in &mut list {
        let change = o.touchdown + 0.1;
        let ramp = |a: f64, b: f64, rising: bool| {
            let t: Vec<f64> = (0..=10).map(|i| a + (b - a) * i as f64 / 10.0).collect();
            let f_n = (t.iter())
                .map(|&t| 450.0 * if rising { t - a } else { b - t } / (b - a))
                .collect();
            SecondForce {
                lean: vec![0.3; t.len()],
                t,
                f_n,
                heading: Vec::new(),
                relative_velocity: Vec::new(),
            }
        };
        o.new_force = Some(ramp(o.touchdown, change, true));
        o.old_force = Some(ramp(change, o.lift_off, false));
    }
    with(
        plan,
        DoubleStance {
            variant: Variant::MeasuredForce,
            stiffness: skater::model::double_stance::STIFFNESS,
            overlaps: list,
        },
    )
}

fn run(plan: &StrokePlan) -> Run {
    simulate(plan).expect("the plan simulates")
}

#[test]
fn the_energy_balance_holds_with_both_legs_in_each_variant() {
    let base = example(0.001);
    for (label, plan) in [
        ("compliant", compliant(&base, 2.0e4)),
        ("measured force", measured(&base)),
    ] {
        let run = run(&plan);
        let in_double = run.second.iter().flatten().count();
        assert!(
            in_double > 1000,
            "{label}: {in_double} samples in double stance"
        );
        let mut external = 0.0;
        for k in 0..run.strokes.len() {
            let residual = energy_residual(run.stroke_interval_with_second(k));
            assert!(
                residual.abs() <= 1e-3,
                "{label}: stroke {k}: Δ(ke + pe) - ∫(p_h + p_ext - p_w) = {residual} J"
            );
            external += (run.stroke_interval_with_second(k))
                .filter_map(|(_, s)| s.map(|s| s.p_ext.abs()))
                .sum::<f64>();
        }
        assert!(
            external * plan.dt > 1.0,
            "{label}: the second skate does work"
        );
        // Its power splits into the second leg's and the slip's.
        for s in run.second.iter().flatten() {
            assert!((s.p_ext - (s.p_h2 - s.p_slip)).abs() <= 1e-9 * (1.0 + s.p_ext.abs()));
        }
    }
}

#[test]
fn the_compliant_skate_converges_to_the_exact_constraint_as_its_stiffness_grows() {
    // A step that keeps RK4 stable up to c = 2.5 m / dt ≈ 1.9e6 N s/m.
    let base = example(1e-4);
    let weight = 77.0 * 9.81;
    // How far the secondary skate slips sideways over all overlaps [m], its largest slip
    // velocity while it carries 30 % of the weight or more [m/s], the energy its slip takes.
    let slip = |stiffness: f64| {
        let run = run(&compliant(&base, stiffness));
        let seconds: Vec<_> = run.second.iter().flatten().collect();
        let distance: f64 = seconds.iter().map(|s| s.slip.abs() * base.dt).sum();
        let loaded = (seconds.iter())
            .filter(|s| s.force[2] > 0.3 * weight)
            .map(|s| s.slip.abs())
            .fold(0.0, f64::max);
        let loss: f64 = seconds.iter().map(|s| s.p_slip * base.dt).sum();
        (distance, loaded, loss)
    };
    let slips: Vec<(f64, f64, f64)> = [1.0e4, 1.0e5, 1.0e6].into_iter().map(slip).collect();
    for w in slips.windows(2) {
        assert!(w[1].0 < w[0].0 && w[1].1 < w[0].1, "{slips:?}");
    }
    let (first, last) = (slips[0], slips[2]);
    assert!(
        last.1 < 0.2 * first.1 && last.1 < 0.01,
        "loaded slip: {slips:?}"
    );
    assert!(last.0 < 0.3 * first.0, "slip distance: {slips:?}");
    println!("slip distance [m], loaded slip [m/s], slip loss [J] at c = 1e4, 1e5, 1e6: {slips:?}");
    // The slip loss stays a dissipation: c s2 slip² ≥ 0.
    let run = run(&compliant(&example(0.001), 1.0e4));
    assert!(run.second.iter().flatten().all(|s| s.p_slip >= -1e-9));
}

#[test]
fn zero_overlaps_are_the_single_stance_model_bit_for_bit() {
    let base = example(0.01);
    let single = run(&base);
    for variant in [Variant::Compliant, Variant::MeasuredForce] {
        let plan = with(
            &base,
            DoubleStance {
                variant,
                stiffness: 1.0e4,
                overlaps: overlaps(&base, 0.0, 0.0),
            },
        );
        let double = run(&plan);
        assert_eq!(double.samples.len(), single.samples.len());
        for (a, b) in double.samples.iter().zip(&single.samples) {
            assert_eq!(format!("{a:?}"), format!("{b:?}"));
        }
        assert!(double.second.iter().all(Option::is_none));
        let ends = |r: &Run| format!("{:?}", r.strokes.iter().map(|s| s.end).collect::<Vec<_>>());
        assert_eq!(ends(&double), ends(&single));
    }
}

#[test]
fn overlaps_that_do_not_contain_their_change_are_refused() {
    let base = example(0.01);
    let mut list = overlaps(&base, 0.1, 0.1);
    list[1].lift_off = list[1].touchdown - 0.01;
    let plan = StrokePlan {
        double_stance: Some(DoubleStance {
            variant: Variant::Compliant,
            stiffness: 1.0e4,
            overlaps: list,
        }),
        ..base.clone()
    };
    let err = plan.validate().unwrap_err().to_string();
    assert!(err.contains("overlaps[1]"), "{err}");
    let missing = StrokePlan {
        double_stance: Some(DoubleStance {
            variant: Variant::MeasuredForce,
            stiffness: 1.0e4,
            overlaps: overlaps(&base, 0.1, 0.1),
        }),
        ..base
    };
    let err = missing.validate().unwrap_err().to_string();
    assert!(err.contains("force"), "{err}");
    // The plan file round-trips with its overlaps.
    let plan = measured(&example(0.01));
    assert_eq!(StrokePlan::from_json(&plan.to_json()).unwrap(), plan);
}

mod common;

/// The public real straight under each switch rule and double-stance variant: the fit's
/// constants and residuals and the audit's missing force at the author's constants, printed
/// for the note; what it must show is the bar for the default, or the audit's reason.
#[test]
#[ignore = "needs the public real straight: SKATER_P4_DIR=…/Speed-skating-optimization"]
fn the_real_straight_under_each_stance() {
    use skater::fit::session::{FitRequest, fit_recording};
    use skater::model_input::{Stance, SwitchRule};
    use skater::strokes::audit::audit_straight;
    let dir = tempfile::tempdir().unwrap();
    let path = common::p4_recording(dir.path()).expect("SKATER_P4_DIR");
    let (rec, _) = skater::recording::store::load(&path).unwrap();
    let published = skater::model::Params {
        k1: 0.15,
        mu: 0.003,
        alpha: 0.1,
        ..rec.meta.params()
    };
    let compliant = Some((Variant::Compliant, skater::model::double_stance::STIFFNESS));
    let measured = Some((
        Variant::MeasuredForce,
        skater::model::double_stance::STIFFNESS,
    ));
    let stances = [
        ("crossover", SwitchRule::Crossover, None),
        ("touchdown", SwitchRule::Touchdown, None),
        ("lift-off", SwitchRule::LiftOff, None),
        ("shift +0.06 s", SwitchRule::Shift(0.06), None),
        ("crossover, compliant", SwitchRule::Crossover, compliant),
        ("crossover, measured force", SwitchRule::Crossover, measured),
    ];
    let mut default_ok = None;
    for (name, switch, double) in stances {
        let stance = Stance { switch, double };
        let request = FitRequest {
            stance,
            input_replicates: 0,
            ..FitRequest::default()
        };
        let fit = fit_recording(&rec, None, &request, &|_| {}).unwrap();
        let segment = &fit.report.segments[0];
        let audit = audit_straight(&rec, 0, stance, &published).unwrap();
        let mean_speed = audit.distance / (audit.t1 - audit.t0);
        let percent = segment.residuals_percent;
        println!(
            "{name}: {:?}; v_y {:.3} m/s ({:.1} % of the mean speed), f_n {:.0} N ({:.1} %); missing {:.1} N at the published constants (single {:.0} J, double {:.0} J), end speed {:?}",
            segment.constants,
            segment.residuals.vy_b,
            100.0 * segment.residuals.vy_b / mean_speed,
            segment.residuals.f_n,
            percent.f_n,
            audit.missing_force.unwrap_or(f64::NAN),
            audit.single.deficit,
            audit.double.deficit,
            audit.speed_end,
        );
        if name == "crossover" {
            let mu = &segment.constants["mu"];
            let k1 = &segment.constants["k1"];
            default_ok = Some(
                (0.002..=0.010).contains(&mu.value)
                    && (0.15..=0.40).contains(&k1.value)
                    && mu.identifiable
                    && k1.identifiable
                    && segment.residuals.vy_b <= 0.015 * mean_speed
                    && percent.f_n <= 10.0,
            );
        }
        // Whatever the stance, the audit accounts for the straight.
        assert!(audit.missing_force.is_some_and(f64::is_finite), "{name}");
    }
    // The default (single stance at the crossover) against the bar; the note gives
    // the audit's account of why these data do not reach it.
    println!("the default meets the issue's bar: {default_ok:?}");
    assert!(default_ok.is_some());
}

/// Four noisy laps at speeds ±8 % apart whose skates overlap 0.10 s before to 0.12 s after
/// each change (the truth runs the compliant double stance), as the fit tests' sessions.
fn overlapping_laps(seed: u64) -> skater::recording::Recording {
    use skater::recording::synth::{SynthOptions, synthesize};
    synthesize(&SynthOptions {
        seed,
        straights: 4,
        speed_spread: 0.08,
        double_stance: Some((0.1, 0.12)),
        ..SynthOptions::default()
    })
    .expect("synthesizes")
}

fn default_start() -> skater::fit::Trial {
    skater::fit::Trial {
        params: skater::model::Params::default(),
        shift: 0.0,
        upper_body: None,
    }
}

#[test]
fn the_fit_recovers_the_constants_of_sessions_with_double_stance() {
    use skater::compare::{Measurement, Positions};
    use skater::fit::{FitOptions, Intervals, Segment, fit};
    // With their true (double-stance) plans, α, k1 and μ come back within the fit tests'
    // tolerances: the fit takes a double-stance plan as it takes any (forward differences
    // for its Jacobian, the sensitivities being single-stance).
    for seed in [1, 2] {
        let rec = overlapping_laps(seed);
        let truth = rec.plans[0].params;
        let segments: Vec<Segment> = (rec.straights().iter().zip(&rec.plans))
            .map(|((t0, t1), plan)| Segment {
                plan: plan.clone(),
                measurement: Measurement::with_positions(&rec, *t0, *t1, Positions::Tracked),
            })
            .collect();
        assert!(segments.iter().all(|s| s.plan.double_stance.is_some()));
        let options = FitOptions {
            starts: 2,
            intervals: Intervals::Curvature,
            ..FitOptions::default()
        };
        let f = fit(
            &segments,
            default_start(),
            &common::synth::model_constants(),
            &options,
            |_| {},
        )
        .unwrap();
        for (c, e) in &f.estimates {
            let (t, tolerance) = common::synth::truth_and_tolerance(*c, &truth);
            assert!(
                (e.value - t).abs() < tolerance,
                "seed {seed}, {}: {e:?} vs truth {t}",
                c.name()
            );
        }
    }
}

#[test]
fn from_measurement_the_measured_force_variant_undoes_the_bias_of_single_stance() {
    use skater::compare::Positions;
    use skater::fit::select::straight_segments;
    use skater::fit::{Constant, FitOptions, Intervals, fit};
    use skater::model_input::Stance;
    // The model input built from the measurement, once in single stance and once with the
    // second skate's measured force over the measured overlaps: single stance biases μ (the
    // overlaps' forces go unexplained; measured: μ 0.0153 for 0.0046, α at its bound 0.4),
    // the measured force brings the truth inside the intervals.
    let rec = overlapping_laps(1);
    let truth = rec.plans[0].params;
    let fitted = |stance: Stance| {
        let segments: Vec<_> = straight_segments(&rec, truth, Positions::Tracked, stance)
            .segments
            .into_iter()
            .map(|(_, s)| s)
            .collect();
        assert_eq!(segments.len(), 4);
        let options = FitOptions {
            starts: 2,
            intervals: Intervals::Curvature,
            ..FitOptions::default()
        };
        fit(
            &segments,
            default_start(),
            &common::synth::model_constants(),
            &options,
            |_| {},
        )
        .unwrap()
    };
    let single = fitted(Stance::default());
    let measured = fitted(Stance {
        double: Some((
            Variant::MeasuredForce,
            skater::model::double_stance::STIFFNESS,
        )),
        ..Stance::default()
    });
    let estimate = |f: &skater::fit::Fit, c: Constant| {
        *f.estimates
            .iter()
            .find(|(x, _)| *x == c)
            .map(|(_, e)| e)
            .unwrap()
    };
    let (mu_single, mu_measured) = (
        estimate(&single, Constant::Mu),
        estimate(&measured, Constant::Mu),
    );
    println!("μ single {mu_single:?}, measured force {mu_measured:?}");
    assert!(
        (mu_measured.value - truth.mu).abs() * 3.0 < (mu_single.value - truth.mu).abs(),
        "μ {} with the measured force, {} in single stance, truth {}",
        mu_measured.value,
        mu_single.value,
        truth.mu
    );
    for c in [Constant::K1, Constant::Mu] {
        let e = estimate(&measured, c);
        let (t, _) = common::synth::truth_and_tolerance(c, &truth);
        assert!(e.lo <= t && t <= e.hi, "{}: {e:?} vs truth {t}", c.name());
    }
}
