//! Stroke analysis on synthetic sessions, whose generating plan is the truth: the stroke
//! table, the stroke-normalised curves and two straights side by side.

mod common;

use common::synth;
use skater::model::example::SteadyStraight;
use skater::model::summary::time_to_cover;
use skater::model::{Params, StrokePlan, simulate};
use skater::model_input::Segmentation;
use skater::recording::Location;
use skater::recording::synth::{SynthOptions, synthesize};
use skater::replay::Replay;
use skater::strokes::normalised::{self, Quantity, band, curves, time_at};
use skater::strokes::side_by_side::{
    Path as BodyPath, Straight, SyncBy, Synced, differences, time_gap,
};
use skater::strokes::{Kinematics, StraightStrokes, Stroke};
use std::path::Path;

/// The table with strokes found where the forces cross (not from the stored events).
fn table(replay: &Replay) -> StraightStrokes {
    replay
        .stroke_table(0, Some(Segmentation::Forces))
        .expect("a straight")
        .expect("a table")
}

fn truth(replay: &Replay) -> &StrokePlan {
    &replay.recording.plans[0]
}

#[test]
fn the_stroke_table_matches_the_generating_plan() {
    let replay = Replay::new(synth::session(1, 1, false, Params::default()));
    let table = table(&replay);
    let plan = truth(&replay);
    let dt = 0.01;
    let complete: Vec<&Stroke> = table.complete_strokes().collect();
    assert!(complete.len() >= 4, "{} complete strokes", complete.len());
    for row in table.strokes.iter().filter(|r| r.measured.complete) {
        let s = &row.measured;
        let generated = (plan.strokes.iter())
            .find(|p| (p.t0 - s.start).abs() <= dt + 1e-9)
            .unwrap_or_else(|| panic!("no generated stroke starts near {}", s.start));
        assert_eq!(generated.side, s.side);
        let duration = s.figures.duration;
        assert!(
            (duration - generated.duration).abs() <= dt + 1e-9,
            "stroke at {:.2} s: {duration} s against {} s",
            s.start,
            generated.duration
        );
        let theta = generated.leg_at(generated.t1()).theta.value;
        let measured = s.figures.theta_takeoff.expect("a take-off heading");
        assert!(
            (measured - theta).abs() <= 0.01,
            "stroke at {:.2} s: θ {measured} against {theta}",
            s.start
        );
        let model = row.model.expect("a model stroke").figures;
        let (work, leg) = (s.figures.work.expect("work"), model.work.expect("leg work"));
        assert!(
            (work - leg).abs() <= 0.02 * leg.abs(),
            "stroke at {:.2} s: work {work:.1} J against the model's leg work {leg:.1} J",
            s.start
        );
        // A single-stance session: never both skates loaded.
        assert!(s.figures.double_stance.expect("forces") <= dt + 1e-9);
    }
    // The session's left and right statistics cover the complete strokes.
    let counted = table.measured.left.count + table.measured.right.count;
    assert_eq!(counted, complete.len());
}

#[test]
fn identical_strokes_have_no_spread_and_the_ends_map_to_0_and_100_percent() {
    let replay = Replay::new(synth::session(1, 1, false, Params::default()));
    let table = table(&replay);
    let plan = truth(&replay);
    let model = Kinematics::simulated(replay.straights[0].run.as_ref().unwrap());
    let strokes: Vec<(usize, Stroke)> = (table.strokes.iter().enumerate())
        .filter_map(|(k, r)| Some((k, r.model?)))
        .filter(|(_, s)| s.complete)
        .collect();
    for quantity in [Quantity::U, Quantity::V, Quantity::W, Quantity::Theta] {
        let all = curves(quantity, &strokes, &model, Some(plan));
        for side in [skater::model::Side::Left, skater::model::Side::Right] {
            let own: Vec<_> = all.iter().filter(|c| c.side == side).collect();
            assert!(own.len() >= 2, "{quantity:?}: {} strokes", own.len());
            let b = band(own.iter().copied());
            for (k, (mean, sd)) in b.mean.iter().zip(&b.sd).enumerate() {
                let (mean, sd) = (mean.expect("a mean"), sd.expect("an SD"));
                assert!(sd.abs() < 1e-12, "{quantity:?} {side:?} at {k} %: SD {sd}");
                for c in &own {
                    assert!((c.values[k].unwrap() - mean).abs() < 1e-12);
                }
            }
        }
        // The ends: 0 % is the stroke's start, 100 % its end.
        for (curve, (_, s)) in all.iter().zip(&strokes) {
            let generated = plan.strokes.iter().find(|p| p.t0 == s.start).unwrap();
            let at = |t: f64| {
                let leg = generated.leg_at(t);
                match quantity {
                    Quantity::U => leg.u.value,
                    Quantity::V => leg.v.value,
                    Quantity::W => leg.w.value,
                    _ => leg.theta.value,
                }
            };
            assert_eq!(curve.values[0], Some(at(generated.t0)));
            let last = curve.values[normalised::POINTS - 1].unwrap();
            assert!((last - at(generated.t1())).abs() < 1e-12);
        }
    }
    assert_eq!(time_at(2.0, 3.5, 0.0), 2.0);
    assert_eq!(time_at(2.0, 3.5, 100.0), 3.5);
}

fn path(k: &Kinematics, t: &StraightStrokes) -> BodyPath {
    BodyPath::new(&k.body, &k.body_velocity, t.t0, t.t1)
}

#[test]
fn one_straight_against_itself_differs_in_nothing() {
    let replay = Replay::new(synth::session(1, 1, false, Params::default()));
    let t = table(&replay);
    let k = Kinematics::measured(&replay.recording).unwrap();
    let d = differences((&t, &path(&k, &t)), (&t, &path(&k, &t)));
    assert_eq!(d.time, Some(0.0));
    assert_eq!(d.stroke_frequency, Some(0.0));
    assert_eq!(d.theta_takeoff, Some(0.0));
    assert_eq!(d.power, Some(0.0));
    assert!(
        time_gap(&path(&k, &t), &path(&k, &t), 1.0)
            .iter()
            .all(|g| g.1 == 0.0)
    );
}

#[test]
fn doubled_ice_friction_loses_the_time_whatif_predicts() {
    let base = Params::default();
    let doubled = Params {
        mu: 2.0 * base.mu,
        ..base
    };
    let (a, b) = (
        Replay::new(synth::session(1, 1, false, base)),
        Replay::new(synth::session(1, 1, false, doubled)),
    );
    let (ta, tb) = (table(&a), table(&b));
    let (ka, kb) = (
        Kinematics::measured(&a.recording).unwrap(),
        Kinematics::measured(&b.recording).unwrap(),
    );
    let d = differences((&ta, &path(&ka, &ta)), (&tb, &path(&kb, &tb)));
    // `skater whatif --set mu=…` on A: its plan re-run with μ doubled, over A's distance.
    let plan = truth(&a);
    let mut changed = plan.clone();
    changed.params = doubled;
    let (run_a, run_b) = (simulate(plan).unwrap(), simulate(&changed).unwrap());
    let distance = run_a.samples.last().unwrap().y_b - run_a.samples[0].y_b;
    let whatif = time_to_cover(&run_b, distance).unwrap().time
        - time_to_cover(&run_a, distance).unwrap().time;
    let measured = d.time.expect("a time difference");
    assert!(whatif > 0.05, "μ doubled loses time: {whatif}");
    assert!(
        (measured - whatif).abs() <= 0.01 * whatif,
        "side by side {measured:.4} s against whatif {whatif:.4} s"
    );
    // Synced by distance, B falls behind as the straight goes on.
    let gap = time_gap(&path(&ka, &ta), &path(&kb, &tb), 5.0);
    assert!(gap.len() > 10);
    assert!(gap.windows(2).all(|w| w[1].1 >= w[0].1 - 1e-6), "{gap:?}");
}

#[test]
fn synced_times_go_to_the_same_distance_the_same_stroke_phase_and_back() {
    let base = Params::default();
    let slower = Params {
        mu: 2.0 * base.mu,
        ..base
    };
    let (a, b) = (
        Replay::new(synth::session(1, 1, false, base)),
        Replay::new(synth::session(1, 1, false, slower)),
    );
    let (ta, tb) = (table(&a), table(&b));
    let (ka, kb) = (
        Kinematics::measured(&a.recording).unwrap(),
        Kinematics::measured(&b.recording).unwrap(),
    );
    let synced = |by| Synced {
        by,
        a: Straight::new(path(&ka, &ta), &ta),
        b: Straight::new(path(&kb, &tb), &tb),
    };
    // By distance: B at the time it has covered what A has, and back to A's time.
    let by_distance = synced(SyncBy::Distance);
    let (pa, pb) = (&by_distance.a.path, &by_distance.b.path);
    let mut checked = 0;
    for i in 1..40 {
        let t_a = ta.t0 + 0.1 * i as f64;
        let Some(t_b) = by_distance.b_time(t_a) else {
            continue;
        };
        checked += 1;
        let (da, db) = (pa.covered_at(t_a).unwrap(), pb.covered_at(t_b).unwrap());
        assert!((da - db).abs() < 1e-9, "{da} m against {db} m");
        // μ doubled: B is slower, so it needs longer for the same distance.
        assert!(t_b - tb.t0 >= t_a - ta.t0 - 1e-9);
        let back = by_distance.a_time(t_b).unwrap();
        assert!((back - t_a).abs() < 1e-9, "{t_a} s -> {t_b} s -> {back} s");
    }
    assert!(checked > 20, "{checked} times synced");
    // By stroke: the same point of the same-numbered complete stroke.
    let by_stroke = synced(SyncBy::Stroke);
    let (sa, sb) = (&by_stroke.a.strokes, &by_stroke.b.strokes);
    assert!(sa.len() >= 3 && sb.len() >= 3);
    for j in 0..sa.len().min(sb.len()) {
        let (start_a, dur_a) = sa[j];
        let (start_b, dur_b) = sb[j];
        let t_b = by_stroke.b_time(start_a + 0.25 * dur_a).unwrap();
        assert!((t_b - (start_b + 0.25 * dur_b)).abs() < 1e-9);
    }
    // By time: the same time since each start; none past B's end.
    let by_time = synced(SyncBy::Time);
    let t_b = by_time.b_time(ta.t0 + 1.0).unwrap();
    assert!((t_b - tb.t0 - 1.0).abs() < 0.011);
    assert_eq!(by_time.b_time(ta.t1 + 100.0), None);
    assert_eq!(by_time.b_time(f64::NAN), None);
    // One straight against itself: every time maps to itself and it lies on itself.
    let same = Synced {
        by: SyncBy::Stroke,
        a: Straight::new(path(&ka, &ta), &ta),
        b: Straight::new(path(&ka, &ta), &ta),
    };
    assert_eq!(same.b_time(sa[1].0 + 0.1), Some(sa[1].0 + 0.1));
    assert_eq!(same.offset(0.0), [0.0; 3]);
}

#[test]
fn the_command_writes_the_table_as_json_and_csv_and_refuses_a_missing_straight() {
    let dir = tempfile::tempdir().unwrap();
    let rec = Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings/sample.mcap");
    let (json, csv) = (dir.path().join("s.json"), dir.path().join("s.csv"));
    let run = |args: &[&std::ffi::OsStr]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_skater"))
            .arg("strokes")
            .arg(&rec)
            .args(args)
            .output()
            .unwrap()
    };
    let out = run(&[
        "--straight".as_ref(),
        "1".as_ref(),
        "--json".as_ref(),
        json.as_os_str(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let file: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(file["format"], "skater-strokes/1");
    let stroke = &file["straights"][0]["strokes"][2];
    for key in [
        "side",
        "start",
        "duration",
        "theta_takeoff",
        "glide",
        "push_off",
        "work",
    ] {
        assert!(!stroke[key].is_null(), "{key} missing in {stroke}");
        assert!(
            !stroke["model"][key].is_null(),
            "model {key} missing in {stroke}"
        );
    }
    let out = run(&["--csv".as_ref(), csv.as_os_str()]);
    assert!(out.status.success());
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("straight,stroke,side,complete,duration [s],"));
    // Numbered from 1, as --straight and the app count.
    assert!(text.lines().nth(1).unwrap().starts_with("1,1,"), "{text}");
    let out = run(&["--straight".as_ref(), "9".as_ref()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    // One message for a straight the recording lacks, with the valid range, in every
    // command that takes one.
    assert!(
        err.contains("--straight 9: the recording has straights 1–3"),
        "{err}"
    );
    let path = rec.to_string_lossy().into_owned();
    for args in [
        vec!["fit", &path, "--straight", "9"],
        vec!["audit", &path, "--straight", "9"],
        vec!["whatif", &path, "--straight", "9", "--set", "mu=+10%"],
        vec![
            "plan",
            &path,
            "--straight",
            "9",
            "--out",
            "/nonexistent/p.json",
        ],
        vec!["strokes", &path, "--straight", "0"],
    ] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_skater"))
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.contains(&format!(
                "--straight {}: the recording has straights 1–3",
                args[3]
            )),
            "{args:?}: {err}"
        );
    }
}

#[cfg(feature = "app")]
#[test]
fn the_overlays_are_drawn_off_screen_as_pictures_with_both_sides_in_their_colours() {
    use skater::scene::palette;
    use skater::strokes::normalised::Quantity;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("overlays");
    let rec = Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings/sample.mcap");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_skater"))
        .arg("strokes")
        .arg(&rec)
        .args(["--straight", "1", "--png"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    for quantity in Quantity::ALL {
        let path = out.join(format!("straight1-{}.png", quantity.key()));
        let picture = image::open(&path)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
            .to_rgba8();
        assert_eq!(picture.dimensions(), (1200, 700));
        // The mean lines are drawn in each side's colour, opaque.
        let of = |c: palette::Color| {
            let want = c.map(|x| (x * 255.0).round() as i32);
            (picture.pixels())
                .filter(|p| (0..3).all(|i| (i32::from(p[i]) - want[i]).abs() <= 6))
                .count()
        };
        let (left, right) = (of(palette::LEFT), of(palette::RIGHT));
        // Both sides where they differ (the leg extension may be the same on both, drawn
        // one over the other).
        let both = matches!(
            quantity,
            Quantity::Speed | Quantity::NormalForce | Quantity::Lean
        );
        assert!(
            (left > 300 && right > 300) || (!both && left + right > 300),
            "{}: {left} left and {right} right pixels",
            quantity.key()
        );
    }
}

#[test]
fn the_push_off_angle_holds_up_on_noisy_igps_sessions() {
    // iGPS grade (30 Hz, σ 1.5 mm, clustered gaps), the blade 0.17 rad outward in every
    // stroke: each inner stroke's push-off angle within 0.005 rad of it, and within about
    // two of its own standard errors (one chord or a local quadratic at the end was off by
    // up to 0.027 rad).
    let truth = 0.17;
    let (mut checked, mut missing, mut worst) = (0, 0, 0.0f64);
    for seed in [1, 2, 3] {
        let rec = synthesize(&SynthOptions {
            seed,
            straights: 2,
            recipe: SteadyStraight {
                theta: truth,
                ..SteadyStraight::default()
            },
            ..SynthOptions::default()
        })
        .unwrap();
        let replay = Replay::new(rec);
        for k in 0..replay.straights.len() {
            let table = replay.stroke_table(k, None).unwrap().unwrap();
            for s in table.complete_strokes() {
                let (theta, sd) = (s.figures.theta_takeoff, s.figures.theta_takeoff_sd);
                let (Some(theta), Some(sd)) = (theta, sd) else {
                    // Only where the sensor saw too little of the stroke's end.
                    let end = s.start + s.figures.duration;
                    let skate = replay.recording.positions(Location::skate(s.side)).unwrap();
                    let seen = skate.window(end - 0.5, end).len();
                    assert!(
                        seen < 4,
                        "seed {seed}: no push-off angle from {seen} samples"
                    );
                    missing += 1;
                    continue;
                };
                let error = theta - truth;
                assert!(
                    error.abs() < 0.005,
                    "seed {seed}, straight {k}, stroke at {:.2} s: θ {theta} (± {sd})",
                    s.start
                );
                assert!(sd > 0.0 && error.abs() < 3.0 * sd + 0.001, "{theta} ± {sd}");
                worst = worst.max(error.abs());
                checked += 1;
            }
        }
    }
    assert!(
        checked >= 20 && missing * 5 < checked,
        "{checked} strokes, {missing} unseen"
    );
    eprintln!("push-off angle: {checked} strokes ({missing} unseen), worst error {worst:.4} rad");
}
