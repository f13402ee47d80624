//! The centre of mass from the forces and a marker that is not it: on synthetic sessions
//! whose body stream is a thigh or pelvis marker (`synth --body-marker`), the estimate
//! against the truth's B, the fit with `--body com` against `--body marker`, storage and
//! refusals.

mod common;

use common::{skater, stderr};
use skater::centre_of_mass::{BodyChoice, Settings, estimate, with_body};
use skater::compare::measured_velocity;
use skater::model::example::SteadyStraight;
use skater::model::{Run, Side, simulate};
use skater::recording::store::{load, save};
use skater::recording::synth::{BodyMarker, SynthOptions, synthesize};
use skater::recording::{Location, Recording, Track};

fn options(seed: u64, mocap: bool, marker: BodyMarker, straights: usize) -> SynthOptions {
    SynthOptions {
        seed,
        straights,
        recipe: SteadyStraight {
            ..SynthOptions::bundled().recipe
        },
        mocap,
        speed_spread: 0.08,
        body_marker: marker,
        ..SynthOptions::default()
    }
}

fn session(seed: u64, mocap: bool, marker: BodyMarker) -> Recording {
    synthesize(&options(seed, mocap, marker, 2)).expect("synthesizes")
}

/// The truth's runs, on its fine grid.
fn truth_runs(rec: &Recording) -> Vec<Run> {
    (rec.plans.iter())
        .map(|p| {
            let mut fine = p.clone();
            fine.dt = 0.001;
            simulate(&fine).expect("truth runs")
        })
        .collect()
}

/// The truth's B position and horizontal velocity at `t`, within the inner strokes of a
/// straight: a synthetic straight's first and last strokes are not of a steady cycle (no
/// stroke before the first, where the other skate hangs under the hip; none after the last).
fn truth_at(rec: &Recording, runs: &[Run], t: f64) -> Option<([f64; 3], [f64; 2])> {
    let (_, run) = rec.plans.iter().zip(runs).find(|(p, _)| {
        let inner = &p.strokes[1..p.strokes.len() - 1];
        t >= inner[0].t0 && t < inner[inner.len() - 1].t1()
    })?;
    let x = (t - run.samples[0].t) / 0.001;
    let i = (x.floor() as usize).min(run.samples.len() - 2);
    let f = x - i as f64;
    let (a, b) = (&run.samples[i], &run.samples[i + 1]);
    let lerp = |p: f64, q: f64| p + f * (q - p);
    Some((
        [lerp(a.x_b, b.x_b), lerp(a.y_b, b.y_b), lerp(a.z_b, b.z_b)],
        [lerp(a.vx_b, b.vx_b), lerp(a.vy_b, b.vy_b)],
    ))
}

/// RMS distance per axis of `track` from the truth's B over the inner strokes, and the RMS
/// of its horizontal velocity's error [m, m/s].
fn errors(rec: &Recording, track: &Track<3>) -> ([f64; 3], f64) {
    let runs = truth_runs(rec);
    let (velocity, _) = measured_velocity(track);
    let mut sum = [0.0; 3];
    let mut n = 0.0;
    for (t, p) in track.t.iter().zip(&track.v) {
        let Some((q, _)) = truth_at(rec, &runs, *t) else {
            continue;
        };
        (0..3).for_each(|a| sum[a] += (p[a] - q[a]).powi(2));
        n += 1.0;
    }
    let (mut v_sum, mut v_n) = (0.0, 0.0);
    for (t, v) in velocity.t.iter().zip(&velocity.v) {
        let Some((_, q)) = truth_at(rec, &runs, *t) else {
            continue;
        };
        v_sum += (v[0] - q[0]).powi(2) + (v[1] - q[1]).powi(2);
        v_n += 1.0;
    }
    (sum.map(|s| (s / n).sqrt()), (v_sum / v_n).sqrt())
}

fn norm(v: [f64; 3]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

#[test]
fn behind_a_thigh_or_pelvis_marker_in_a_lab_the_estimate_is_the_centre_of_mass() {
    for marker in [BodyMarker::RightThigh, BodyMarker::Pelvis] {
        let rec = session(3, true, marker);
        let body = rec.positions(Location::Body).expect("body");
        let (before, v_before) = errors(&rec, body);
        let found = estimate(&rec, &Settings::default()).expect("estimates");
        let (after, v_after) = errors(&rec, &found.track.positions);
        eprintln!(
            "mocap, {marker}: marker {before:.4?} m, {v_before:.3} m/s RMS off; estimate {after:.4?} m, {v_after:.3} m/s"
        );
        assert!(norm(before) > 0.03, "the marker is not the centre of mass");
        assert!(norm(after) < 0.01, "{marker}: within 1 cm RMS: {after:?}");
        assert!(v_after < 0.05, "{marker}: within 0.05 m/s RMS: {v_after}");
        assert!(found.without_estimate <= 10, "{}", found.without_estimate);
    }
}

#[test]
fn with_field_sensors_the_lean_sensors_bias_limits_the_estimate_across_the_straight() {
    // iGPS at 30 Hz with gaps, Xsens lean with its 3–6° bias: along the straight and up the
    // estimate is the centre of mass to a centimetre; across it, the bias of the lean turns
    // a share of the normal force the wrong way in every stroke, which no marker can tell
    // from the swing (docs/centre-of-mass.md).
    let rec = session(3, false, BodyMarker::RightThigh);
    let body = rec.positions(Location::Body).expect("body");
    let (before, _) = errors(&rec, body);
    let found = estimate(&rec, &Settings::default()).expect("estimates");
    let (after, _) = errors(&rec, &found.track.positions);
    eprintln!("iGPS, thigh: marker {before:.4?} m RMS off; estimate {after:.4?} m");
    assert!(after[1] < 0.01 && after[2] < 0.01, "{after:?}");
    assert!(
        after[1] < before[1],
        "along the straight better than the marker"
    );
    // The error across is what the estimate says a lean bias does: its sensitivity to 1°
    // times the sensor's 3–6° bias.
    let per_degree = found.lean_sensitivity[0];
    eprintln!("a lean 1° off moves the estimate {per_degree:.4} m across");
    assert!(per_degree > 0.005, "{per_degree}");
    assert!(
        after[0] < 7.0 * per_degree + 0.01,
        "{after:?} against {per_degree} m/°"
    );
    assert!(found.track.method.contains_key("lean_1deg_moves_m"));
}

#[test]
fn the_fit_on_the_estimate_is_nearer_the_truth_than_on_the_thigh_marker() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("thigh.mcap");
    let rec = synthesize(&options(5, true, BodyMarker::RightThigh, 3)).expect("synthesizes");
    save(&rec, &path).unwrap();
    let fitted = |body: &str| {
        let json = dir.path().join(format!("{body}.json"));
        let out = skater(&[
            "fit",
            path.to_str().unwrap(),
            "--joint",
            "--fit",
            "k1,mu",
            "--body",
            body,
            "--json",
            json.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert!(
            (report["body_point"].as_str().unwrap()).contains("thigh"),
            "the report says which body point: {}",
            report["body_point"]
        );
        let c = &report["segments"][0]["constants"];
        let get = |k: &str, f: &str| c[k][f].as_f64().unwrap();
        (
            [get("k1", "value"), get("mu", "value")],
            [get("mu", "lo"), get("mu", "hi")],
            report["segments"][0]["residuals"]["x_b"].as_f64().unwrap(),
        )
    };
    let truth = rec.plans[0].params;
    let (marker, _, x_marker) = fitted("marker");
    let (com, mu_interval, x_com) = fitted("com");
    eprintln!(
        "truth k1 {} mu {}; --body marker {marker:.4?} (R x_b {x_marker:.4} m); --body com {com:.4?} (R x_b {x_com:.4} m), mu in {mu_interval:.4?}",
        truth.k1, truth.mu
    );
    let off = |x: [f64; 2]| (x[0] - truth.k1).abs() / truth.k1;
    assert!(
        off(com) < 0.05 && off(com) < off(marker),
        "k1 within 5 % of the truth on the estimate, nearer than on the marker: {com:?} against {marker:?}"
    );
    assert!(
        x_com < 0.5 * x_marker,
        "the model follows the estimate across the straight: R x_b {x_com} against {x_marker} m"
    );
}

#[test]
fn the_estimate_is_stored_read_back_and_taken_by_default_where_the_marker_is_not_the_centre_of_mass()
 {
    let mut rec = session(4, true, BodyMarker::Pelvis);
    assert_eq!(rec.meta.body_point("mocap/body"), "pelvis");
    let found = estimate(&rec, &Settings::default()).expect("estimates");
    rec.com = Some(found.track.clone());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pelvis.mcap");
    save(&rec, &path).unwrap();
    let (back, warnings) = load(&path).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    assert_eq!(back.com, rec.com, "positions and method read back");
    assert_eq!(back.meta.body_points, rec.meta.body_points);
    let (chosen, used) = with_body(&back, None).unwrap();
    assert_eq!(used.choice, BodyChoice::CentreOfMass);
    assert!(!used.estimated_now);
    assert_eq!(
        chosen.positions(Location::Body).unwrap(),
        &found.track.positions
    );
    let (_, used) = with_body(&back, Some(BodyChoice::Marker)).unwrap();
    assert_eq!(used.choice, BodyChoice::Marker);
    // A recording whose body stream is the centre of mass keeps its marker by default.
    let plain = session(4, true, BodyMarker::CentreOfMass);
    let (_, used) = with_body(&plain, None).unwrap();
    assert_eq!(used.choice, BodyChoice::Marker);
}

#[test]
fn without_force_skates_or_lean_the_estimate_is_refused_with_the_reason() {
    let mut rec = session(4, true, BodyMarker::RightThigh);
    rec.force.remove(&Side::Right);
    let e = estimate(&rec, &Settings::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("no force skate on the right skate"), "{e}");
    let mut rec = session(4, true, BodyMarker::RightThigh);
    rec.lean.clear();
    let e = with_body(&rec, Some(BodyChoice::CentreOfMass))
        .unwrap_err()
        .to_string();
    assert!(e.contains("lean"), "{e}");
    // The command line: one line, exit 2.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("no-lean.mcap");
    save(&rec, &path).unwrap();
    let out = skater(&["fit", path.to_str().unwrap(), "--body", "com"]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("lean"), "{err}");
}

/// The body's kinetic energy change over each stroke (from its horizontal velocity), by side.
fn energy_swing(rec: &Recording, track: &Track<3>) -> Vec<(Side, f64)> {
    use skater::model_input::{Segmentation, straights, stroke_starts};
    let (t0, t1) = straights(rec)[0];
    let starts = stroke_starts(rec, t0, t1, Segmentation::Forces).unwrap();
    let (velocity, _) = measured_velocity(track);
    let mass = rec.meta.params().mass;
    let energy = |t: f64| {
        velocity
            .interpolate(t, 0.1)
            .map(|v| 0.5 * mass * (v[0] * v[0] + v[1] * v[1]))
    };
    (starts.windows(2))
        .filter_map(|w| Some((w[0].1, energy(w[1].0 - 0.02)? - energy(w[0].0 + 0.02)?)))
        .collect()
}

#[test]
#[ignore = "needs the public real straight: SKATER_P4_DIR=…/Speed-skating-optimization"]
fn on_the_real_straight_the_estimate_takes_out_the_thighs_swing() {
    use skater::strokes::audit::audit_straights;
    let dir = tempfile::tempdir().unwrap();
    let path = common::p4_recording(dir.path()).expect("SKATER_P4_DIR");
    let (rec, _) = load(&path).unwrap();
    assert_eq!(
        rec.meta.body_point("mocap/body"),
        "right thigh centre of gravity"
    );
    let found = estimate(&rec, &Settings::default()).expect("P4 has force skates, lean and skates");
    let marker = rec.positions(Location::Body).unwrap().clone();
    eprintln!(
        "P4: swing taken out (RMS x/y/z) {:.4?} m; a lean 1° off moves it {:.4?} m",
        found.straights[0].swing_rms, found.lean_sensitivity
    );
    let (of_marker, of_estimate) = (
        energy_swing(&rec, &marker),
        energy_swing(&rec, &found.track.positions),
    );
    eprintln!("  body's ΔE per stroke, marker: {of_marker:.0?}");
    eprintln!("  body's ΔE per stroke, estimate: {of_estimate:.0?}");
    // On a steady straight the centre of mass gains and loses far less kinetic energy per
    // stroke than a thigh point swinging with its leg: the estimate swings less than the
    // marker it was made from (the size of the rest is in the note, not a threshold here).
    let mean_swing = |e: &[(skater::model::Side, f64)]| {
        e.iter().map(|(_, d)| d.abs()).sum::<f64>() / e.len().max(1) as f64
    };
    assert!(
        !of_estimate.is_empty() && mean_swing(&of_estimate) < mean_swing(&of_marker),
        "{of_estimate:?} against {of_marker:?}"
    );
    let author = skater::model::Params {
        k1: 0.15,
        mu: 0.003,
        alpha: 0.1,
        ..rec.meta.params()
    };
    let mut with_com = rec.clone();
    with_com
        .mocap
        .insert(Location::Body, found.track.positions.clone());
    for (name, r) in [("marker", &rec), ("estimate", &with_com)] {
        let audit = audit_straights(r, &[0], Default::default(), &author)
            .pop()
            .unwrap()
            .unwrap();
        eprintln!(
            "  audit at the author's constants on the {name}: {:?}",
            audit.missing_force_words()
        );
    }
    assert!(found.lean_sensitivity[0] > 0.0);
    assert!(found.straights[0].samples > 300);
}
