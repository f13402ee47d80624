//! The clips of a recording as pictures: decoding (OpenH264), a bounded cache of decoded
//! frames, the frame shown at a session time, and automatic sync from a flash.
//!
//! Data layer: nothing here draws; the renderer and the app put the pictures on screen.

pub mod cache;
pub mod decode;
pub mod sync;
pub mod worker;

use crate::recording::video::Video;
use std::sync::Arc;

pub use decode::ClipDecoder;
pub use worker::DecodeWorker;

/// A decoded frame: `width`×`height` RGBA pixels, row by row from the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Picture {
    pub width: u32,
    pub height: u32,
    /// Shared, so that the cache, the screen and the decoder's buffer reuse hold one copy.
    pub rgba: Arc<Vec<u8>>,
}

impl Picture {
    /// The picture `factor` times smaller each way (rounded down), each pixel the mean of
    /// four samples of its `factor`×`factor` block: a preview's worth at a fraction of the
    /// pixels to convert and upload (`factor` 1: the picture itself).
    pub fn shrunk(&self, factor: u32) -> Picture {
        let f = factor.max(1) as usize;
        if f == 1 {
            return self.clone();
        }
        let (w, h) = (self.width as usize, self.height as usize);
        let (out_w, out_h) = ((w / f).max(1), (h / f).max(1));
        let mut rgba = vec![0u8; out_w * out_h * 4];
        // Samples at a quarter and three quarters of the block, each way.
        let (a, b) = (f / 4, (3 * f / 4).min(f - 1));
        let at = |x: usize, y: usize, c: usize| {
            u16::from(self.rgba[(y.min(h - 1) * w + x.min(w - 1)) * 4 + c])
        };
        for y in 0..out_h {
            for x in 0..out_w {
                let (x0, y0) = (x * f, y * f);
                for c in 0..4 {
                    let sum = at(x0 + a, y0 + a, c)
                        + at(x0 + b, y0 + a, c)
                        + at(x0 + a, y0 + b, c)
                        + at(x0 + b, y0 + b, c);
                    rgba[(y * out_w + x) * 4 + c] = (sum / 4) as u8;
                }
            }
        }
        Picture {
            width: out_w as u32,
            height: out_h as u32,
            rgba: Arc::new(rgba),
        }
    }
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
    (k < last || shown_until(video, frame_period(video)).is_some_and(|end| t < end)).then_some(k)
}

/// When the clip stops being shown: its last frame's start plus one frame `period` [s]
/// ([`frame_period`], which a caller showing the clip every frame works out once).
pub fn shown_until(video: &Video, period: f64) -> Option<f64> {
    video.frames.last().map(|f| f.t + period)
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
                    data: Default::default(),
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
    fn a_shrunk_picture_keeps_its_blocks_colours() {
        // 8 × 4 pixels: the left half red, the right half blue.
        let rgba: Vec<u8> = (0..32)
            .flat_map(|i| {
                if i % 8 < 4 {
                    [255, 0, 0, 255]
                } else {
                    [0, 0, 255, 255]
                }
            })
            .collect();
        let picture = Picture {
            width: 8,
            height: 4,
            rgba: Arc::new(rgba),
        };
        let small = picture.shrunk(4);
        assert_eq!((small.width, small.height), (2, 1));
        assert_eq!(&small.rgba[..], &[255, 0, 0, 255, 0, 0, 255, 255]);
        assert_eq!(picture.shrunk(1), picture);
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
