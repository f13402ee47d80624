//! Off-screen rendering (GL on llvmpipe in CI): what the frames show, checked in pixels.
#![cfg(feature = "render")]

mod common;

use common::synth;
use glam::Vec3;
use image::RgbaImage;
use skater::model::Params;
use skater::recording::Location;
use skater::render::Offscreen;
use skater::replay::Replay;
use skater::scene::camera::{CameraMode, CameraPose};
use skater::scene::{Color, Scene, ViewOptions, palette};
use std::path::Path;

/// Only the layers a test asks for.
fn bare() -> ViewOptions {
    ViewOptions {
        igps: false,
        lpm: false,
        model_track: false,
        glyphs: false,
        rink_markings: false,
        skater: false,
        legend: false,
        ..ViewOptions::default()
    }
}

fn rgb(c: Color) -> [f32; 3] {
    [c[0] * 255.0, c[1] * 255.0, c[2] * 255.0]
}

/// Pixels within `tolerance` (per channel, 0–255) of `color`.
fn matching(frame: &RgbaImage, color: Color, tolerance: f32) -> Vec<(u32, u32)> {
    let c = rgb(color);
    frame
        .enumerate_pixels()
        .filter(|(_, _, p)| (0..3).all(|k| (p[k] as f32 - c[k]).abs() <= tolerance))
        .map(|(x, y, _)| (x, y))
        .collect()
}

fn centroid(pixels: &[(u32, u32)]) -> glam::Vec2 {
    let n = pixels.len() as f32;
    pixels.iter().fold(glam::Vec2::ZERO, |acc, (x, y)| {
        acc + glam::Vec2::new(*x as f32, *y as f32)
    }) / n
}

/// A fixed camera high above `point`, the straight running to the right.
fn above(point: Vec3, height: f32) -> CameraPose {
    CameraPose {
        eye: point + Vec3::Z * height,
        target: point,
        up: Vec3::NEG_X,
        fov_y: 40f32.to_radians(),
    }
}

#[test]
fn ice_dominates_a_top_down_frame() {
    let replay = Replay::new(synth::exact(1));
    let mut gpu = Offscreen::new(480, 270).unwrap();
    let frame = gpu
        .render(&Scene::build(
            &replay,
            4.0,
            &ViewOptions {
                camera: CameraMode::Top,
                legend: false,
                ..ViewOptions::default()
            },
        ))
        .unwrap();
    let ice =
        matching(&frame, palette::ICE, 6.0).len() + matching(&frame, palette::TRACK, 6.0).len();
    let share = ice as f64 / (480.0 * 270.0);
    assert!(
        share > 0.8,
        "ice covers {:.0} % of the frame",
        share * 100.0
    );
}

#[test]
fn the_skater_moves_by_its_projected_displacement() {
    let replay = Replay::new(synth::exact(1));
    let (t1, t2) = (3.0, 3.5);
    let body = |t| {
        let s = replay.sample_at(t).unwrap();
        Vec3::new(s.x_b as f32, s.y_b as f32, s.z_b as f32)
    };
    let camera = above((body(t1) + body(t2)) * 0.5, 12.0);
    let (w, h) = (640.0, 360.0);
    let mut gpu = Offscreen::new(w as u32, h as u32).unwrap();
    let view = ViewOptions {
        skater: true,
        ..bare()
    };
    let mut found = Vec::new();
    for t in [t1, t2] {
        let mut scene = Scene::build(&replay, t, &view);
        scene.camera = camera;
        let frame = gpu.render(&scene).unwrap();
        // The upper-body marker is lit: take its orange hue over a range of brightness.
        let orange: Vec<(u32, u32)> = frame
            .enumerate_pixels()
            .filter(|(_, _, p)| {
                p[0] > 120 && p[0] as f32 > 1.6 * p[1] as f32 && p[1] as f32 > 2.0 * p[2] as f32
            })
            .map(|(x, y, _)| (x, y))
            .collect();
        assert!(orange.len() > 60, "marker visible: {} pixels", orange.len());
        found.push(centroid(&orange));
    }
    let expected =
        camera.project(body(t2), w, h).unwrap() - camera.project(body(t1), w, h).unwrap();
    let moved = found[1] - found[0];
    assert!(expected.length() > 100.0, "a real move: {expected}");
    assert!(
        (moved - expected).length() < 3.0,
        "moved {moved}, expected {expected}"
    );
}

/// Pixel length of the ice-force arrow, seen from the side at a fixed distance.
fn arrow_length(replay: &Replay, view: &ViewOptions, gpu: &mut Offscreen) -> f32 {
    let s = replay.sample_at(3.9).unwrap();
    let skate = Vec3::new(s.x_s as f32, s.y_s as f32, 0.0);
    let mut scene = Scene::build(replay, 3.9, view);
    scene.labels.clear();
    scene.camera = CameraPose {
        eye: skate + Vec3::new(0.0, -6.0, 0.8),
        target: skate + Vec3::new(0.0, 0.0, 0.8),
        up: Vec3::Z,
        fov_y: 40f32.to_radians(),
    };
    let frame = gpu.render(&scene).unwrap();
    let red = matching(&frame, palette::ICE_FORCE, 40.0);
    let top = red.iter().map(|p| p.1).min().unwrap();
    let bottom = red.iter().map(|p| p.1).max().unwrap();
    let left = red.iter().map(|p| p.0).min().unwrap();
    let right = red.iter().map(|p| p.0).max().unwrap();
    ((bottom - top) as f32).hypot((right - left) as f32)
}

#[test]
fn the_force_arrow_grows_with_the_force() {
    let mut gpu = Offscreen::new(640, 360).unwrap();
    let view = ViewOptions {
        glyphs: true,
        ..bare()
    };
    let light = Replay::with_params(
        synth::exact(1),
        Some(Params {
            mass: 60.0,
            ..Params::default()
        }),
    );
    let heavy = Replay::with_params(
        synth::exact(1),
        Some(Params {
            mass: 90.0,
            ..Params::default()
        }),
    );
    let (f_light, f_heavy) = (
        light.sample_at(3.9).unwrap().f_n,
        heavy.sample_at(3.9).unwrap().f_n,
    );
    let (l_light, l_heavy) = (
        arrow_length(&light, &view, &mut gpu),
        arrow_length(&heavy, &view, &mut gpu),
    );
    assert!(
        l_heavy > l_light * 1.2,
        "{l_light} px for {f_light:.0} N, {l_heavy} px for {f_heavy:.0} N"
    );
    let doubled = arrow_length(
        &light,
        &ViewOptions {
            force_scale: 2.0 / 1000.0,
            ..view
        },
        &mut gpu,
    );
    assert!(
        (doubled / l_light - 2.0).abs() < 0.25,
        "{doubled} px at twice the scale vs {l_light} px"
    );
}

#[test]
fn a_gap_in_the_igps_track_leaves_no_pixels() {
    let mut rec = synth::exact(1);
    rec.igps.retain(|loc, _| *loc == Location::Body);
    let body = rec.igps.get_mut(&Location::Body).unwrap();
    let keep: Vec<bool> = body.t.iter().map(|t| !(2.0..3.0).contains(t)).collect();
    let mut k = keep.iter();
    body.v.retain(|_| *k.next().unwrap());
    body.t.retain(|t| !(2.0..3.0).contains(t));
    let before = body.t.partition_point(|t| *t < 2.0) - 1;
    let (a, b) = (body.v[before], body.v[before + 1]);
    let (pa, pb) = (
        Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32),
        Vec3::new(b[0] as f32, b[1] as f32, b[2] as f32),
    );
    let replay = Replay::new(rec);
    let mut scene = Scene::build(
        &replay,
        3.5,
        &ViewOptions {
            igps: true,
            trail: None,
            ..bare()
        },
    );
    scene.camera = above((pa + pb) * 0.5, 20.0);
    let (w, h) = (640.0, 360.0);
    let frame = Offscreen::new(640, 360).unwrap().render(&scene).unwrap();
    let magenta = |x: f32, y: f32| {
        let p = frame.get_pixel(x as u32, y as u32);
        (0..3).all(|k| (p[k] as f32 - rgb(palette::IGPS)[k]).abs() < 40.0)
    };
    let (sa, sb) = (
        scene.camera.project(pa, w, h).unwrap(),
        scene.camera.project(pb, w, h).unwrap(),
    );
    assert!(
        sa.distance(sb) > 100.0,
        "the gap spans {} px",
        sa.distance(sb)
    );
    assert!(
        magenta(sa.x, sa.y) && magenta(sb.x, sb.y),
        "the samples around the gap are drawn"
    );
    let inside = (10..=90)
        .map(|k| sa.lerp(sb, k as f32 / 100.0))
        .filter(|p| magenta(p.x, p.y))
        .count();
    assert_eq!(inside, 0, "pixels drawn across the gap");
}

/// Mean absolute difference per channel, and the share of pixels differing by more than 48.
fn difference(a: &RgbaImage, b: &RgbaImage) -> (f64, f64) {
    let (mut sum, mut far) = (0u64, 0usize);
    for (p, q) in a.pixels().zip(b.pixels()) {
        let d: Vec<u32> = (0..3).map(|k| p[k].abs_diff(q[k]) as u32).collect();
        sum += d.iter().map(|x| *x as u64).sum::<u64>();
        far += usize::from(d.iter().any(|x| *x > 48));
    }
    let n = (a.width() * a.height()) as f64;
    (sum as f64 / (3.0 * n), far as f64 / n)
}

#[test]
fn every_camera_matches_its_golden_image() {
    let replay = Replay::new(synth::exact(1));
    let mut gpu = Offscreen::new(640, 360).unwrap();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    for mode in CameraMode::ALL {
        let scene = Scene::build(
            &replay,
            3.9,
            &ViewOptions {
                camera: mode,
                ..ViewOptions::default()
            },
        );
        let frame = gpu.render(&scene).unwrap();
        let rects = gpu.label_rects(&scene);
        // The legend is there, in its colours.
        for item in skater::scene::legend::LEGEND.iter().take(2) {
            assert!(
                scene.labels.iter().any(|l| l.text == item.short),
                "{}: no legend line `{}`",
                mode.name(),
                item.short
            );
        }
        assert!(rects.len() >= 2, "{}: {} labels", mode.name(), rects.len());
        for (i, a) in rects.iter().enumerate() {
            for b in &rects[i + 1..] {
                assert!(
                    !a.overlaps(b),
                    "{}: labels {a:?} and {b:?} overlap",
                    mode.name()
                );
            }
        }
        let path = dir.join(format!("{}.png", mode.name()));
        if std::env::var_os("SKATER_UPDATE_GOLDEN").is_some() {
            // Writing the golden: there is nothing to compare it with.
            skater::render::export::save_png(&frame, &path).unwrap();
            continue;
        }
        let golden = image::open(&path)
            .unwrap_or_else(|e| {
                panic!("{}: {e} (SKATER_UPDATE_GOLDEN=1 writes it)", path.display())
            })
            .to_rgba8();
        assert_eq!(golden.dimensions(), frame.dimensions());
        let (mean, far) = difference(&golden, &frame);
        assert!(
            mean < 2.0 && far < 0.01,
            "{}: mean difference {mean:.2}, {:.2} % of pixels far off",
            mode.name(),
            far * 100.0
        );
    }
}

#[test]
fn an_srgb_target_shows_the_pixels_of_a_plain_one() {
    let replay = Replay::new(synth::exact(1));
    let mut scene = Scene::build(&replay, 3.9, &ViewOptions::default());
    // egui's translucent label boxes blend in linear light there by design; the scene's
    // shader is what is checked.
    scene.labels.clear();
    let plain = Offscreen::new(640, 360).unwrap().render(&scene).unwrap();
    let mut srgb =
        Offscreen::with_format(640, 360, wgpu::TextureFormat::Rgba8UnormSrgb, false).unwrap();
    let encoded = srgb.render(&scene).unwrap();
    // Blending (line edges, the ghost) happens in linear light on the sRGB target: edges
    // may differ a little, flat and lit colours not.
    let (mean, far) = difference(&plain, &encoded);
    assert!(
        mean < 1.0 && far < 0.005,
        "mean difference {mean:.2}, {:.2} % of pixels far off",
        far * 100.0
    );
    assert!(
        Offscreen::with_format(64, 64, wgpu::TextureFormat::Bgra8Unorm, false).is_err(),
        "a format the readback cannot take is refused"
    );
}

/// Pixels of `color` (within a tolerance) in row `y`: the line's width there.
fn width_in_row(frame: &RgbaImage, y: u32, color: Color) -> usize {
    let c = rgb(color);
    (0..frame.width())
        .filter(|&x| {
            let p = frame.get_pixel(x, y);
            (0..3).all(|k| (p[k] as f32 - c[k]).abs() <= 60.0)
        })
        .count()
}

#[test]
fn a_line_is_as_wide_in_pixels_near_the_camera_as_far_away() {
    // One polyline running away from the camera over the ice, 3 px wide, from 2 m to 60 m.
    let replay = Replay::new(synth::exact(1));
    let mut scene = Scene::build(&replay, 3.0, &bare());
    scene.mesh = Default::default();
    scene.labels.clear();
    let points: Vec<Vec3> = (0..=58)
        .map(|k| Vec3::new(0.0, 2.0 + k as f32, 0.0))
        .collect();
    let color = palette::MODEL_TRACK;
    scene.lines = Default::default();
    for pair in points.windows(2) {
        scene.lines.segments.push(skater::scene::LineSegment {
            a: pair[0],
            b: pair[1],
            color,
            width: 3.0,
        });
    }
    scene.camera = CameraPose {
        eye: Vec3::new(0.0, 0.0, 1.5),
        target: Vec3::new(0.0, 20.0, 0.0),
        up: Vec3::Z,
        fov_y: 50f32.to_radians(),
    };
    let mut gpu = Offscreen::new(320, 240).unwrap();
    let frame = gpu.render(&scene).unwrap();
    // Rows where the line is near (bottom of the frame) and far (towards the horizon).
    let rows: Vec<u32> = (0..240)
        .filter(|&y| width_in_row(&frame, y, color) > 0)
        .collect();
    assert!(rows.len() > 60, "the line covers {} rows", rows.len());
    let near = width_in_row(&frame, rows[rows.len() - 5], color);
    let far = width_in_row(&frame, rows[rows.len() / 4], color);
    assert!(
        (near as i64 - far as i64).abs() <= 1,
        "near {near} px, far {far} px"
    );
    assert!((2..=5).contains(&near), "near {near} px for a 3 px line");
}

#[test]
fn the_ghost_never_hides_the_current_skater() {
    let replay = Replay::new(synth::exact(1));
    let t = 3.2;
    let straight = replay.straight_at(t).unwrap();
    let mut ghost = straight.run.as_ref().unwrap().clone();
    // The previous run a little to the side: its body overlaps the current figure.
    for s in &mut ghost.samples {
        s.x_b += 0.12;
    }
    let view = ViewOptions {
        skater: true,
        ghost: true,
        ..bare()
    };
    let mut gpu = Offscreen::new(480, 270).unwrap();
    let camera = above(
        replay
            .sample_at(t)
            .map(|s| Vec3::new(s.x_b as f32, s.y_b as f32, 0.0))
            .unwrap(),
        4.0,
    );
    let mut frame = |ghost: Option<&skater::model::Run>| {
        let mut scene = Scene::build_with_ghost(&replay, t, &view, ghost);
        scene.camera = camera;
        gpu.render(&scene).unwrap()
    };
    let (alone, with_ghost) = (frame(None), frame(Some(&ghost)));
    let alpha = palette::GHOST[3];
    let suit = rgb(palette::SUIT);
    let mut skater_pixels = 0;
    let mut changed = 0;
    for (x, y, p) in alone.enumerate_pixels() {
        // The current skater's suit, lit or in shade: its blue hue.
        let is_suit = (p[2] as f32) > 1.4 * p[0] as f32 && (p[2] as f32 - suit[2]).abs() < 90.0;
        if !is_suit {
            continue;
        }
        skater_pixels += 1;
        let q = with_ghost.get_pixel(x, y);
        let change = (0..3)
            .map(|k| (p[k] as f32 - q[k] as f32).abs())
            .fold(0.0, f32::max);
        assert!(change <= alpha * 255.0 + 2.0, "({x}, {y}): {p:?} → {q:?}");
        changed += usize::from(change > 2.0);
    }
    assert!(
        skater_pixels > 300,
        "the skater shows: {skater_pixels} pixels"
    );
    assert!(changed > 0, "the ghost overlaps the skater somewhere");
}
