//! The clips of a recording as pictures: decoding (OpenH264), a bounded cache of decoded
//! frames, the frame shown at a session time, and automatic sync from a flash.
//!
//! Data layer: nothing here draws; the renderer and the app put the pictures on screen.

pub mod cache;
pub mod decode;
pub mod sync;

use crate::recording::video::Video;
use std::sync::Arc;

pub use decode::ClipDecoder;

/// A decoded frame: `width`×`height` RGBA pixels, row by row from the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Picture {
    pub width: u32,
    pub height: u32,
    /// Shared, so that the cache, the screen and the decoder's buffer reuse hold one copy.
    pub rgba: Arc<Vec<u8>>,
}

/// Why a frame could not be shown.
#[derive(Debug, thiserror::Error)]
pub enum VideoError {
    #[error("frame {0} of a clip of {1} frames")]
    NoFrame(usize, usize),
    #[error("frame {0} has no keyframe before it to decode from")]
    NoKeyframe(usize),
    #[error("frame {0} does not decode as H.264 ({1})")]
    Decode(usize, String),
}

/// Half a microsecond: a time read back from an MCAP log time (whole nanoseconds) or
/// computed as offset + k/fps is on its frame's start, not a hair before it.
const ON_THE_FRAME: f64 = 5e-7;

/// The index of the frame shown at session time `t`: the last frame that starts at or before
/// `t`, while `t` lies within the clip (the last frame is shown for one frame period).
pub fn frame_shown_at(video: &Video, t: f64) -> Option<usize> {
    let frames = &video.frames;
    let first = frames.first()?;
    if !t.is_finite() || t + ON_THE_FRAME < first.t {
        return None;
    }
    let k = frames.partition_point(|f| f.t <= t + ON_THE_FRAME) - 1;
    let last = frames.len() - 1;
    (k < last || t < frames[last].t + frame_period(video)).then_some(k)
}

/// The clip's typical frame period [s] (the median step between frames; 1/30 s for a clip
/// of one frame).
pub fn frame_period(video: &Video) -> f64 {
    let mut steps: Vec<f64> = (video.frames.windows(2))
        .map(|w| w[1].t - w[0].t)
        .filter(|d| *d > 0.0)
        .collect();
    if steps.is_empty() {
        return 1.0 / 30.0;
    }
    steps.sort_by(f64::total_cmp);
    steps[steps.len() / 2]
}

/// The frame a step of `by` frames from the one shown at `t` lands on, and its start time:
/// frame steps go by the clip's own frames, whatever its rate.
pub fn step_frame(video: &Video, t: f64, by: i64) -> Option<(usize, f64)> {
    let last = video.frames.len().checked_sub(1)?;
    let from = match frame_shown_at(video, t) {
        Some(k) => k as i64,
        None if t < video.frames[0].t => -1,
        None => last as i64 + 1,
    };
    let k = (from + by).clamp(0, last as i64) as usize;
    Some((k, video.frames[k].t))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recording::video::VideoFrame;

    fn clip(offset: f64, fps: f64, n: usize) -> Video {
        Video {
            offset,
            frames: (0..n)
                .map(|k| VideoFrame {
                    t: offset + k as f64 / fps,
                    keyframe: k % 10 == 0,
                    data: Vec::new(),
                })
                .collect(),
            ..Video::default()
        }
    }

    #[test]
    fn the_frame_shown_is_floor_of_time_since_the_offset_times_the_rate() {
        let v = clip(1.25, 30.0, 300);
        for k in [0usize, 1, 29, 150, 299] {
            let t = 1.25 + k as f64 / 30.0;
            assert_eq!(frame_shown_at(&v, t), Some(k), "on frame {k}");
            assert_eq!(frame_shown_at(&v, t + 0.02), Some(k), "within frame {k}");
        }
        assert_eq!(frame_shown_at(&v, 1.2), None);
        assert_eq!(frame_shown_at(&v, 1.25 + 300.0 / 30.0 + 0.001), None);
        assert_eq!(frame_shown_at(&v, f64::NAN), None);
    }

    #[test]
    fn steps_go_by_the_clips_frames_and_stop_at_its_ends() {
        let v = clip(0.0, 25.0, 50);
        assert_eq!(step_frame(&v, 0.5, 1), Some((13, 13.0 / 25.0)));
        assert_eq!(step_frame(&v, 0.5, -1).map(|s| s.0), Some(11));
        assert_eq!(step_frame(&v, 0.0, -3).map(|s| s.0), Some(0));
        assert_eq!(step_frame(&v, 99.0, -1).map(|s| s.0), Some(49));
        assert_eq!(step_frame(&v, -5.0, 1).map(|s| s.0), Some(0));
    }
}
