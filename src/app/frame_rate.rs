//! The frame rate the app achieves while it repaints continuously (playing, dragging, a
//! camera easing): the frames of the last second, shown over the 3D view so that a user sees
//! when the machine cannot keep up. Idle stretches (egui draws nothing until something
//! changes) start the count afresh instead of reading as a slow frame.

use std::collections::VecDeque;

/// A gap between frames longer than this [s] is idleness, not a frame.
const IDLE_GAP: f64 = 0.5;
/// The span of frames the figures cover [s].
const WINDOW: f64 = 1.0;
/// Fewer frames than this in the window give no figure.
const MIN_FRAMES: usize = 3;

/// The intervals between the last frames.
#[derive(Default)]
pub struct FrameRate {
    last: Option<f64>,
    intervals: VecDeque<f64>,
}

/// What the last second of frames achieved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameSummary {
    /// Frames per second over the window.
    pub fps: f64,
    /// The mean interval between frames [s].
    pub mean: f64,
    /// The longest interval between frames [s].
    pub worst: f64,
}

impl FrameRate {
    /// Notes a frame drawn at `now` [s, egui's input time].
    pub fn record(&mut self, now: f64) {
        match self.last {
            Some(last) if now - last > 0.0 && now - last <= IDLE_GAP => {
                self.intervals.push_back(now - last)
            }
            Some(last) if now - last <= 0.0 => return,
            _ => self.intervals.clear(),
        }
        self.last = Some(now);
        let mut span: f64 = self.intervals.iter().sum();
        while span > WINDOW {
            match self.intervals.pop_front() {
                Some(first) => span -= first,
                None => break,
            }
        }
    }

    /// The last second's figures, or `None` while too few frames came in a row.
    pub fn summary(&self) -> Option<FrameSummary> {
        if self.intervals.len() < MIN_FRAMES {
            return None;
        }
        let total: f64 = self.intervals.iter().sum();
        let mean = total / self.intervals.len() as f64;
        Some(FrameSummary {
            fps: 1.0 / mean,
            mean,
            worst: self.intervals.iter().copied().fold(0.0, f64::max),
        })
    }
}

impl FrameSummary {
    /// "58 fps (17.2 ms, worst 31 ms)".
    pub fn text(&self) -> String {
        format!(
            "{:.0} fps ({:.1} ms, worst {:.0} ms)",
            self.fps,
            self.mean * 1e3,
            self.worst * 1e3
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steady_frames_give_their_rate_and_idleness_starts_afresh() {
        let mut rate = FrameRate::default();
        for i in 0..200 {
            rate.record(10.0 + f64::from(i) / 60.0);
        }
        let s = rate.summary().expect("enough frames");
        assert!((s.fps - 60.0).abs() < 1e-6, "{s:?}");
        assert!((s.worst - 1.0 / 60.0).abs() < 1e-9);
        // Only the last second counts: 60 intervals.
        assert_eq!(rate.intervals.len(), 60);
        // A slow frame shows as the worst one.
        rate.record(10.0 + 199.0 / 60.0 + 0.1);
        assert!((rate.summary().unwrap().worst - 0.1).abs() < 1e-9);
        // A pause of a second is idleness: no figure until frames come again.
        rate.record(20.0);
        assert_eq!(rate.summary(), None);
        // The same time twice (two passes of one frame) is one frame.
        rate.record(20.0);
        assert!(rate.intervals.is_empty());
    }
}
