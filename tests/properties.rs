//! Property tests: any time and any window a user can reach, on a measured track and on the
//! bundled session's scene, gives an answer and never a panic.

mod common;

use proptest::prelude::*;
use skater::recording::Track;

/// Strictly increasing times from positive steps, with values.
fn track() -> impl Strategy<Value = Track<2>> {
    prop::collection::vec((0.001f64..0.5, -10.0f64..10.0, -10.0f64..10.0), 0..60).prop_map(
        |steps| {
            let mut track = Track::default();
            let mut t = -1.0;
            for (dt, a, b) in steps {
                t += dt;
                track.push(t, [a, b]);
            }
            track
        },
    )
}

/// Any time a user can type: inside, outside, huge, infinite or not a number.
fn any_time() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -5.0f64..40.0,
        1 => prop::num::f64::ANY,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
    ]
}

/// Cases per property; failures are shown, not written into the source tree.
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config(256))]
    #[test]
    fn a_window_holds_exactly_the_samples_inside_it(track in track(), t0 in any_time(), t1 in any_time()) {
        let w = track.window(t0, t1);
        prop_assert_eq!(w.t.len(), w.v.len());
        prop_assert!(w.t.iter().all(|&t| t >= t0 && t < t1));
        let inside = track.t.iter().filter(|&&t| t >= t0 && t < t1).count();
        prop_assert_eq!(w.len(), inside);
        let coverage = track.coverage_in(t0, t1);
        prop_assert!((0.0..=1.0).contains(&coverage) || coverage.is_nan(), "coverage {}", coverage);
        for gap in track.gaps_in(t0, t1) {
            prop_assert!(gap.t0 <= gap.t1, "gap {:?}", gap);
        }
    }

    #[test]
    fn interpolation_stays_between_its_neighbours(track in track(), t in any_time(), max_gap in 0.0f64..1.0) {
        if let Some(v) = track.interpolate(t, max_gap) {
            let i = track.t.partition_point(|&s| s < t);
            let (a, b) = if track.t.get(i) == Some(&t) { (i, i) } else { (i - 1, i) };
            prop_assert!(track.t[b] - track.t[a] <= max_gap || a == b);
            for ((x, p), q) in v.iter().zip(track.v[a]).zip(track.v[b]) {
                let (lo, hi) = (p.min(q), p.max(q));
                prop_assert!(*x >= lo - 1e-9 && *x <= hi + 1e-9, "{} not in [{}, {}]", x, lo, hi);
            }
        } else {
            let outside = !t.is_finite()
                || track.t.first().is_none_or(|&f| t < f)
                || track.t.last().is_none_or(|&l| t > l);
            let across_a_gap = || {
                let i = track.t.partition_point(|&s| s < t);
                track.t[i] - track.t[i - 1] > max_gap
            };
            prop_assert!(outside || across_a_gap(), "no value at {} inside the track", t);
        }
    }

    #[test]
    fn a_recording_window_is_a_recording(t0 in any_time(), t1 in any_time()) {
        let w = sample().recording.window(t0, t1);
        if let Some((a, b)) = w.time_range() {
            prop_assert!(a >= t0 && b < t1);
        }
    }
}

#[cfg(feature = "render")]
mod scene {
    use super::*;
    use skater::scene::camera::CameraMode;
    use skater::scene::{Scene, ViewOptions};

    proptest! {
        #![proptest_config(config(96))]
        #[test]
        fn a_scene_builds_at_any_time_with_any_view(
            t in any_time(),
            trail in prop::option::of(0.01f64..20.0),
            camera in 0usize..4,
            layers in prop::array::uniform8(any::<bool>()),
        ) {
            let replay = sample();
            let view = ViewOptions {
                camera: CameraMode::ALL[camera],
                trail,
                igps: layers[0],
                mocap: layers[1],
                lpm: layers[2],
                model_track: layers[3],
                glyphs: layers[4],
                leg_force: layers[5],
                rink_markings: layers[6],
                skater: layers[7],
                ..ViewOptions::default()
            };
            let ghost = replay.straights.first().and_then(|s| s.run.as_ref().ok());
            let scene = Scene::build_with_ghost(replay, t, &view, ghost);
            prop_assert!(scene.mesh.indices.iter().all(|&i| (i as usize) < scene.mesh.vertices.len()));
            prop_assert!(scene.mesh.vertices.iter().all(|v| v.position.iter().all(|x| x.is_finite())));
            prop_assert!(scene.camera.eye.is_finite() && scene.camera.target.is_finite());
        }
    }
}

/// The bundled session, replayed once for all cases.
fn sample() -> &'static skater::replay::Replay {
    static REPLAY: std::sync::OnceLock<skater::replay::Replay> = std::sync::OnceLock::new();
    REPLAY.get_or_init(|| {
        let (recording, _) = skater::recording::store::load(&common::sample()).unwrap();
        skater::replay::Replay::new(recording)
    })
}
