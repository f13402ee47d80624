//! `skater optimize`: the fastest steady straight within an athlete's limits (thesis
//! 7.2.3). The plan it writes runs, keeps every limit, and more mean power buys speed.

mod common;

use common::{skater, stderr};
use skater::model::{StrokePlan, simulate};
use skater::optimize::{Athlete, Evaluation, Knobs, Objective, OptimizeOptions, optimize};

fn options() -> OptimizeOptions {
    OptimizeOptions {
        strokes: 6,
        starts: 4,
        no_switch_gain: false,
        ..OptimizeOptions::default()
    }
}

fn athlete(power_mean: f64) -> Athlete {
    Athlete::parse(&format!(
        r#"{{"format": "skater-athlete/1", "mass": 77, "leg_max": 1.05, "power_mean": {power_mean}, "power_peak": 1200}}"#
    ))
    .unwrap()
}

#[test]
fn the_optimum_runs_keeps_every_limit_and_more_mean_power_is_faster() {
    let mut speeds = Vec::new();
    for power in [200.0, 300.0] {
        let a = athlete(power);
        let optimum = optimize(&a, Objective::MaxSpeed, &options(), &|| {}).expect("an optimum");
        // The plan as written, run again by the model: every limit holds.
        let plan = optimum.knobs.plan(&a, 6);
        let e = Evaluation::of(&plan).expect("the plan runs");
        assert!(e.leg_reach <= a.leg_max + 1e-3, "{e:?}");
        assert!(e.peak_power <= a.power_peak * 1.001, "{e:?}");
        assert!(e.mean_power <= a.power_mean * 1.002, "{e:?}");
        assert!(e.least_vertical_force >= -1.0, "{e:?}");
        assert!(e.speed_drift.abs() <= 0.0101, "steady: {e:?}");
        // The energy balance closes: legs − friction + stroke changes = ΔE, within 1 %.
        assert!(e.energy_closing.abs() <= 0.01 * e.leg_work, "{e:?}");
        // It beats a naive search of the same limits over three of the knobs.
        let naive = naive_search(&a);
        eprintln!(
            "{power} W: the optimum {:.3} m/s against a naive grid's {naive:.3}",
            e.mean_speed
        );
        assert!(
            e.mean_speed > naive + 0.05,
            "{} against {naive}",
            e.mean_speed
        );
        assert!(
            optimum.active.iter().any(|c| c == "mean power"),
            "the mean power limits the speed: {:?}",
            optimum.margins
        );
        eprintln!("{power} W: {:.3} m/s, {:?}", e.mean_speed, optimum.knobs);
        speeds.push(e.mean_speed);
    }
    assert!(
        speeds[1] > speeds[0] + 0.1,
        "more mean power, faster: {speeds:?}"
    );
}

/// The fastest of a grid over stroke time, push-off angle and push strength (the other
/// knobs at the recipe's, the start speed from 7 to 12 m/s) that keeps every limit.
fn naive_search(a: &Athlete) -> f64 {
    let mut best: f64 = 0.0;
    for stroke_time in [0.8, 1.1, 1.4] {
        for theta in [0.08, 0.14, 0.2] {
            for push in [0.6, 1.0, 1.4] {
                for start_speed in [7.0, 8.5, 10.0, 11.5] {
                    let knobs = Knobs {
                        start_speed,
                        stroke_time,
                        theta,
                        push,
                        v_start: 0.15,
                        height: 0.9,
                        amplitude: 0.07,
                    };
                    let Some(e) = Evaluation::of(&knobs.plan(a, 6)) else {
                        continue;
                    };
                    let keeps = e.leg_reach <= a.leg_max
                        && e.peak_power <= a.power_peak
                        && e.mean_power <= a.power_mean
                        && e.least_vertical_force >= 0.0
                        && e.speed_drift.abs() <= 0.01;
                    if keeps {
                        best = best.max(e.mean_speed);
                    }
                }
            }
        }
    }
    best
}

#[test]
fn at_a_lower_speed_the_least_power_is_below_the_athletes_mean() {
    let a = athlete(250.0);
    let fastest = optimize(&a, Objective::MaxSpeed, &options(), &|| {}).expect("an optimum");
    let slower = 0.95 * fastest.evaluation.mean_speed;
    let cheapest =
        optimize(&a, Objective::MinPower(slower), &options(), &|| {}).expect("a technique");
    let e = cheapest.evaluation;
    assert!((e.mean_speed / slower - 1.0).abs() <= 0.0051, "{e:?}");
    assert!(e.mean_power < 0.95 * a.power_mean, "{e:?}");
}

#[test]
fn the_command_writes_a_plan_simulate_runs_and_a_summary_and_refuses_a_bad_athlete() {
    let dir = tempfile::tempdir().unwrap();
    let athlete = dir.path().join("a.json");
    std::fs::write(
        &athlete,
        r#"{"format": "skater-athlete/1", "mass": 70, "leg_max": 1.0, "power_mean": 230, "power_peak": 1000, "stroke_time": [0.9, 1.6]}"#,
    )
    .unwrap();
    let (plan, summary) = (dir.path().join("plan.json"), dir.path().join("s.json"));
    let out = skater(&[
        "optimize",
        "--athlete",
        athlete.to_str().unwrap(),
        "--out",
        plan.to_str().unwrap(),
        "--summary",
        summary.to_str().unwrap(),
        "--starts",
        "3",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let plan: StrokePlan = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    assert!(plan.strokes.len() >= 6);
    let t = plan.strokes[0].duration;
    assert!(
        (0.9..=1.6).contains(&t),
        "within the stroke-time bounds: {t}"
    );
    let run = simulate(&plan).expect("simulate runs the plan");
    // The summary's speed is that of the written plan's own run, within 0.5 %.
    let (first, last) = (&run.samples[0], run.samples.last().unwrap());
    let speed = (last.y_b - first.y_b) / (last.t - first.t);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(s["format"], "skater-optimum/1");
    let summary_speed = s["mean_speed"].as_f64().unwrap();
    assert!(
        (summary_speed / speed - 1.0).abs() < 0.005,
        "{summary_speed} against {speed}"
    );
    assert!(s["speed_over_v_star"].as_f64().unwrap() > 0.0);
    assert!(
        s["sensitivity"].as_array().unwrap().len() >= 12,
        "±10 % of each knob"
    );
    assert_eq!(s["units"]["mean_power"], "W");
    assert!(s["program"]["name"].is_string() && s["input"]["file"].is_string());
    // A bad athlete: one line, exit 2, nothing written.
    std::fs::write(&athlete, r#"{"format": "skater-athlete/1", "mass": 70, "leg_max": 3.0, "power_mean": 230, "power_peak": 1000}"#).unwrap();
    let other = dir.path().join("other.json");
    let out = skater(&[
        "optimize",
        "--athlete",
        athlete.to_str().unwrap(),
        "--out",
        other.to_str().unwrap(),
        "--summary",
        dir.path().join("s2.json").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("leg_max"), "{}", stderr(&out));
    assert_eq!(stderr(&out).trim().lines().count(), 1);
    assert!(!other.exists());
}

#[test]
fn from_a_measured_straight_the_summary_says_the_gain_at_its_power_and_each_figures_cost() {
    let dir = tempfile::tempdir().unwrap();
    let athlete = dir.path().join("a.json");
    std::fs::write(
        &athlete,
        r#"{"format": "skater-athlete/1", "mass": 70, "leg_max": 1.05, "power_mean": 500, "power_peak": 1200}"#,
    )
    .unwrap();
    let summary = dir.path().join("s.json");
    let out = skater(&[
        "optimize",
        "--athlete",
        athlete.to_str().unwrap(),
        "--out",
        dir.path().join("p.json").to_str().unwrap(),
        "--summary",
        summary.to_str().unwrap(),
        "--from",
        common::sample().to_str().unwrap(),
        "--straight",
        "2",
        "--starts",
        "2",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    let from = &s["from"];
    assert_eq!(from["straight"], 2);
    let measured_power = from["measured"]["mean_power"].as_f64().unwrap();
    // At the measured straight's power, not the athlete file's 500 W; its mass, 77 kg.
    assert!(
        (s["mean_power"].as_f64().unwrap() - measured_power).abs() < 0.01 * measured_power + 1.0
    );
    assert_eq!(s["athlete"]["mass"].as_f64(), Some(77.0));
    assert!(
        from["gain"].as_f64().unwrap() > -0.05,
        "the optimum is no slower: {}",
        from["gain"]
    );
    let changes = from["changes"].as_array().unwrap();
    assert!(changes.len() >= 2 && changes[0]["knob"].is_string());
    // Each figure held and the rest optimised again: no faster than the free optimum, and at
    // least as fast as the figure put in alone wherever that keeps the power limit.
    let speed = s["mean_speed"].as_f64().unwrap();
    let held = from["held"].as_array().unwrap();
    assert_eq!(held.len(), changes.len(), "{held:?}");
    for h in held {
        let held_speed = h["mean_speed"].as_f64().unwrap();
        assert!(
            held_speed <= speed + 0.02,
            "{h} faster than the optimum {speed}"
        );
        assert!(
            h["mean_power"].as_f64().unwrap() <= measured_power * 1.01 + 1.0,
            "{h}"
        );
        let alone = changes.iter().find(|c| c["knob"] == h["knob"]).unwrap();
        if alone["mean_power"].as_f64().unwrap() <= measured_power * 1.01 {
            assert!(
                held_speed >= alone["mean_speed"].as_f64().unwrap() - 0.02,
                "held {h} against alone {alone}"
            );
        }
    }
}
