//! Decoding stored clips: every frame asked for, forwards, backwards or at random, is the
//! frame that was encoded there; the cache stays in its bound; the flash sync finds a known
//! offset within one frame.

mod common;

use common::clip::{flashed_clip, frame_number, numbered_clip, painted_clip};
use skater::video::sync::find_flash;
use skater::video::{ClipDecoder, DecodeWorker, decode::mean_luma, frame_shown_at, worker::AHEAD};
use std::time::Duration;

#[test]
fn random_seeks_show_exactly_the_frame_at_floor_of_time_since_offset_times_rate() {
    let (offset, fps) = (2.5, 30.0);
    let clip = numbered_clip(offset, fps, 300, (320, 240), 30);
    assert_eq!(clip.frames.iter().filter(|f| f.keyframe).count(), 10);
    let mut decoder = ClipDecoder::new(16 << 20).unwrap();
    // A fixed pseudo-random walk over the clip, forwards and backwards.
    let mut state = 0x2545_f491_u64;
    for _ in 0..60 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let t = offset + (state % 9_990) as f64 / 1000.0;
        let expected = ((t - offset) * fps).floor() as usize;
        let k = frame_shown_at(&clip, t).expect("inside the clip");
        assert_eq!(k, expected, "frame index at {t} s");
        let picture = decoder.picture(&clip, k).unwrap();
        assert_eq!((picture.width, picture.height), (320, 240));
        assert_eq!(frame_number(&picture), expected, "picture at {t} s");
    }
    let (_, bytes) = decoder.cached();
    assert!(bytes <= 16 << 20, "{bytes} bytes cached");
}

#[test]
fn the_decoding_thread_gives_the_frame_asked_for_and_decodes_the_next_ones_ahead() {
    let clip = numbered_clip(0.0, 25.0, 50, (320, 240), 25);
    let worker = DecodeWorker::new(&clip, 64 << 20).unwrap();
    let long = Duration::from_secs(20);
    let first = worker.picture(10, long).expect("decoded in time").unwrap();
    assert_eq!(frame_number(&first), 10);
    // While nothing else is asked for, the frames after it are decoded: 0–10 to reach it
    // from the keyframe, then AHEAD more.
    let until = std::time::Instant::now() + long;
    while worker.decoded() < 11 + AHEAD && std::time::Instant::now() < until {
        std::thread::sleep(Duration::from_millis(5));
    }
    assert_eq!(worker.decoded(), 11 + AHEAD);
    for k in 11..=10 + AHEAD {
        // Already there: no wait.
        let picture = worker
            .picture(k, Duration::ZERO)
            .expect("decoded ahead")
            .unwrap();
        assert_eq!(frame_number(&picture), k);
    }
    // A step back and a seek far off are decoded as asked; past the clip is an error.
    for k in [9, 3, 47] {
        assert_eq!(frame_number(&worker.picture(k, long).unwrap().unwrap()), k);
    }
    assert!(worker.picture(50, long).unwrap().is_err());
}

#[test]
fn stepping_back_through_a_group_of_pictures_decodes_it_a_few_times_not_once_a_step() {
    let clip = numbered_clip(0.0, 25.0, 50, (320, 240), 25);
    let mut decoder = ClipDecoder::new(64 << 20).unwrap();
    for k in (0..25).rev() {
        assert_eq!(frame_number(&decoder.picture(&clip, k).unwrap()), k);
    }
    // 25 + 16 + 7 (the last 8 frames on the way are kept), not a group per step (325).
    assert_eq!(decoder.decoded, 48, "frames decoded for 25 steps back");
    // Forward steps continue from the decoder's position.
    for k in 25..50 {
        assert_eq!(frame_number(&decoder.picture(&clip, k).unwrap()), k);
    }
    assert_eq!(decoder.decoded, 73);
}

#[test]
fn a_frame_past_the_clip_or_a_damaged_frame_is_an_error_not_a_panic() {
    let mut clip = numbered_clip(0.0, 30.0, 10, (160, 128), 30);
    let mut decoder = ClipDecoder::new(1 << 20).unwrap();
    assert!(decoder.picture(&clip, 10).is_err());
    clip.frames[3].data = vec![0, 0, 0, 1, 0x41, 0xff, 0xff].into();
    for k in 0..10 {
        // Whatever OpenH264 makes of the damage, the call returns.
        let _ = decoder.picture(&clip, k);
    }
}

#[test]
fn the_flash_sync_finds_a_known_offset_within_one_frame() {
    // The clip's frame 37 is the first with the light on; the event was at 4.0 s.
    let clip = flashed_clip(0.0, 30.0, 90, (160, 128), 37);
    let luma = mean_luma(&clip).unwrap();
    assert_eq!(luma.len(), 90);
    let flash = find_flash(&luma).unwrap();
    assert!(flash.is_clear(), "{flash:?}");
    assert_eq!(flash.frame, 37);
    let event = 4.0;
    let offset = event - (clip.frames[flash.frame].t - clip.offset);
    assert!((offset - (4.0 - 37.0 / 30.0)).abs() < 1.0 / 30.0);
}

#[test]
fn the_stroke_rhythm_sync_finds_a_known_offset_within_one_frame() {
    // A side camera's skater, reduced to its strokes: a bright bar whose place follows the
    // difference of the bundled session's skate forces (it moves while the load passes from
    // one skate to the other, and stands while one skate carries it), with film grain; 8 s
    // of it from 2.4 s into the session's first straight (the force skates cover the
    // straights), at 30 fps. The sync knows neither the clip's start nor the forces' shape.
    let (rec, _) = skater::recording::store::load(&common::sample()).unwrap();
    let (fps, start, n) = (30.0, 2.4, 240);
    let force = |side, t: f64| rec.force[&side].interpolate(t, 0.1).map_or(0.0, |v| v[0]);
    let bar: Vec<usize> = (0..n)
        .map(|k| {
            let t = start + k as f64 / fps;
            let d = force(skater::model::Side::Left, t) - force(skater::model::Side::Right, t);
            (160.0 + d * 0.03).clamp(8.0, 311.0) as usize
        })
        .collect();
    let mut clip = painted_clip(0.0, fps, n, (320, 240), 30, |k, x, y| {
        let noise = ((x * 7 + y * 13 + k * 31) % 11) as u8;
        if x.abs_diff(bar[k]) < 6 && y > 40 {
            220
        } else {
            60 + noise
        }
    });
    let motion = skater::video::decode::motion_energy(&clip).unwrap();
    let find = |motion: &[f64], clip: &skater::recording::video::Video, near| {
        skater::video::sync::find_rhythm(clip, motion, &rec, near)
    };
    // Over the whole recording the best match is the true start, but this session's strokes
    // are alike: a stroke early or late matches nearly as well, and the finding says so.
    let anywhere = find(&motion, &clip, None).expect("forces");
    assert!(
        (anywhere.offset - start).abs() <= 1.0 / fps + 1e-9,
        "{anywhere:?}"
    );
    assert!(!anywhere.is_clear(), "{anywhere:?}");
    // Told roughly where (0.3 s off), the rhythm finds the frame, clearly.
    let rhythm = find(&motion, &clip, Some(start + 0.3)).expect("forces");
    assert!(rhythm.is_clear(), "{rhythm:?}");
    assert!(
        (rhythm.offset - start).abs() <= 1.0 / fps + 1e-9,
        "found {} s, truth {start} s: {rhythm:?}",
        rhythm.offset
    );
    // A clip that does not move: no clear match.
    clip = painted_clip(0.0, fps, n, (320, 240), 30, |k, x, y| {
        60 + ((x * 7 + y * 13 + k * 31) % 11) as u8
    });
    let still = skater::video::decode::motion_energy(&clip).unwrap();
    let found = find(&still, &clip, Some(start));
    assert!(found.as_ref().is_none_or(|r| !r.is_clear()), "{found:?}");
}
