//! The skater a coach sees: the bundled session's skates stay within a leg's reach, its joint
//! fit identifies what it claims, and no drawn leg is ever longer than a leg.

mod common;

use common::{sample, skater};
use skater::model_input::{CONTACT_HEIGHT, ice_level};
use skater::recording::store::load;
use skater::recording::{Location, Recording};
use skater::replay::Replay;
use skater::scene::{Scene, ViewOptions};

/// Horizontal distances from the body to each measured skate sample, split into the samples
/// on the ice and those in the air (the skate sensor above its ice level by more than the
/// contact height).
fn skate_distances(rec: &Recording) -> (Vec<f64>, Vec<f64>) {
    let body = rec.positions(Location::Body).expect("a body track");
    let (mut ice, mut air) = (Vec::new(), Vec::new());
    for skate in [Location::LeftSkate, Location::RightSkate] {
        let track = rec.positions(skate).expect("a skate track");
        let level = ice_level(track).expect("skate samples");
        for (t, p) in track.t.iter().zip(&track.v) {
            let Some(b) = body.interpolate(*t, 0.1) else {
                continue;
            };
            let d = (p[0] - b[0]).hypot(p[1] - b[1]);
            if p[2] - level > CONTACT_HEIGHT {
                air.push(d);
            } else {
                ice.push(d);
            }
        }
    }
    (ice, air)
}

#[test]
fn the_bundled_skates_stay_within_a_legs_reach_of_the_body() {
    let (rec, _) = load(&sample()).unwrap();
    let (ice, air) = skate_distances(&rec);
    assert!(
        ice.len() > 300 && air.len() > 100,
        "{} / {}",
        ice.len(),
        air.len()
    );
    let farthest = |d: &[f64]| d.iter().copied().fold(0.0, f64::max);
    assert!(
        farthest(&ice) <= 1.2,
        "on the ice up to {:.2} m",
        farthest(&ice)
    );
    assert!(
        farthest(&air) <= 1.0,
        "in the air up to {:.2} m",
        farthest(&air)
    );
    // The swing skate comes back under the body: some air samples are close to it.
    assert!(
        air.iter().any(|&d| d < 0.3),
        "the swing never passes under the hip"
    );
}

#[test]
fn the_bundled_joint_fit_identifies_k1_and_mu() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("fit.json");
    let path = sample();
    let out = skater(&[
        "fit",
        path.to_str().unwrap(),
        "--joint",
        "--json",
        json.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", common::stderr(&out));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let constants = &report["segments"][0]["constants"];
    let value = |name: &str| constants[name]["value"].as_f64().unwrap();
    let truth = skater::model::Params::default();
    let (k1, mu) = (value("k1"), value("mu"));
    assert!(
        (k1 - truth.k1).abs() <= 0.1 * truth.k1,
        "k1 {k1} against {}",
        truth.k1
    );
    assert!(
        (mu - truth.mu).abs() <= 0.001,
        "mu {mu} against {}",
        truth.mu
    );
    for name in ["k1", "mu"] {
        assert_eq!(constants[name]["identifiable"], true, "{name}: {stdout}");
    }
}

/// How the legs of a session were drawn: how many, how many reached for a skate beyond the
/// leg, and how far beyond at most [m].
struct Reached {
    legs: usize,
    beyond: usize,
    farthest: f32,
}

/// Checks every leg of the scenes of `replay` over its straights, every 0.02 s: thigh and
/// shank never longer than their lengths, a skate beyond the leg always warned of.
fn legs_within_their_lengths(replay: &Replay) -> Reached {
    let view = ViewOptions::default();
    let mut beyond = 0;
    let mut legs = 0;
    let mut farthest: f32 = 0.0;
    for s in &replay.straights {
        let n = ((s.t1 - s.t0) / 0.02) as usize;
        for k in 0..=n {
            let scene = Scene::build(replay, s.t0 + k as f64 * 0.02, &view);
            for leg in &scene.legs {
                let thigh = (leg.knee - leg.hip).length();
                let shank = (leg.foot - leg.knee).length();
                let p = leg.proportions;
                assert!(thigh <= p.thigh + 1e-4, "thigh {thigh} of {}", p.thigh);
                assert!(shank <= p.shank + 1e-4, "shank {shank} of {}", p.shank);
                legs += 1;
                if leg.beyond > 0.0 {
                    beyond += 1;
                    farthest = farthest.max(leg.beyond);
                    let warned = (scene.labels.iter()).any(|l| l.text.contains("beyond the leg"));
                    assert!(warned, "a skate beyond reach without its warning");
                }
            }
        }
    }
    assert!(legs > 0, "no leg drawn");
    Reached {
        legs,
        beyond,
        farthest,
    }
}

#[test]
fn no_drawn_leg_is_longer_than_a_leg_on_the_bundled_session_or_with_a_skate_3_m_away() {
    let (rec, _) = load(&sample()).unwrap();
    let replay = Replay::new(rec.clone());
    let bundled = legs_within_their_lengths(&replay);
    // A skate placed 3 m to the side: its leg is drawn at full length, the rest dashed.
    let mut far = rec;
    let right = far.igps.get_mut(&Location::RightSkate).unwrap();
    for p in &mut right.v {
        p[0] += 3.0;
    }
    let far = legs_within_their_lengths(&Replay::new(far));
    // The shifted skate is measured in its swings (on the ice the model's skate is drawn).
    assert!(
        far.beyond * 10 > far.legs && far.farthest > 1.5,
        "{} of {} legs beyond reach, at most {} m",
        far.beyond,
        far.legs,
        far.farthest
    );
    // The bundled skater's legs reach their skates but for a few centimetres around some
    // push-offs of its fastest lap.
    assert!(
        bundled.beyond * 20 < bundled.legs && bundled.farthest < 0.08,
        "the bundled session reaches {} m beyond the leg in {} of {} legs",
        bundled.farthest,
        bundled.beyond,
        bundled.legs
    );
}

#[test]
fn between_straights_the_view_says_nothing_is_measured_and_draws_no_figure() {
    let (rec, _) = load(&sample()).unwrap();
    let replay = Replay::new(rec);
    let (a, b) = (&replay.straights[0], &replay.straights[1]);
    let curve = 0.5 * (a.t1 + b.t0);
    let scene = Scene::build(&replay, curve, &ViewOptions::default());
    assert!(scene.legs.is_empty(), "a figure in the curve");
    assert!(
        (scene.labels.iter()).any(|l| l.text == skater::scene::NOT_MEASURED),
        "no word of the curve"
    );
    let inside = Scene::build(&replay, a.t0 + 1.0, &ViewOptions::default());
    assert!(!inside.legs.is_empty());
    assert!(!(inside.labels.iter()).any(|l| l.text == skater::scene::NOT_MEASURED));
}
