//! The playback clock: cursor, play/pause, speed, frame steps, a loop range, and where
//! playback goes at a straight's end ([`PlayMode`]). The clock runs on the wall clock the
//! window gives each frame, so that 1× is real time however fast frames come; when frames
//! come too slowly it says how fast playback really goes ([`Timeline::achieved_speed`]).

/// Slowest and fastest playback speed.
pub const SPEEDS: (f64, f64) = (0.1, 4.0);

/// Longest wall-clock step one frame may advance playback [s]: a longer pause (a dialog,
/// a hidden window) does not jump the cursor, and frames slower than this play slower than
/// asked (and say so).
pub const MAX_FRAME_STEP: f64 = 0.25;

/// Wall-clock time over which the achieved speed is measured [s].
const SPEED_WINDOW: f64 = 1.0;

/// Where playback goes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PlayMode {
    /// Stay on the straight under the cursor: playback loops over it (or stops at its end
    /// without repeat); Home and End go to its start and end.
    #[default]
    Straight,
    /// The whole session, straight after straight; the curves between them, where nothing
    /// was measured, are skipped.
    Session,
}

/// Where playback stands.
#[derive(Clone, Debug, PartialEq)]
pub struct Timeline {
    /// Cursor [s].
    pub t: f64,
    /// First and last time of the session [s].
    pub range: (f64, f64),
    pub playing: bool,
    /// Playback speed (1 = real time), within [`SPEEDS`].
    pub speed: f64,
    /// One frame [s]: the sample interval of the model and of the 100 Hz sensors.
    pub frame: f64,
    /// Playback repeats this span when set.
    pub loop_range: Option<(f64, f64)>,
    pub mode: PlayMode,
    /// Whether playback starts over at the end (of the straight, of the session).
    pub repeat: bool,
    /// The measured spans (the straights) in time order: what [`PlayMode`] plays.
    spans: Vec<(f64, f64)>,
    /// Wall-clock time of the last frame while playing.
    last_frame: Option<f64>,
    /// Playback time and wall-clock time since the speed was last measured.
    measuring: (f64, f64),
    achieved: Option<f64>,
}

impl Timeline {
    pub fn new(range: (f64, f64), frame: f64) -> Self {
        Self {
            t: range.0,
            range,
            playing: false,
            speed: 1.0,
            frame,
            loop_range: None,
            mode: PlayMode::default(),
            repeat: true,
            spans: Vec::new(),
            last_frame: None,
            measuring: (0.0, 0.0),
            achieved: None,
        }
    }

    /// The straights to play, as `(start, end)` [s]; spans outside the session or empty are
    /// left out.
    pub fn with_spans(mut self, spans: impl IntoIterator<Item = (f64, f64)>) -> Self {
        self.set_spans(spans);
        self
    }

    pub fn set_spans(&mut self, spans: impl IntoIterator<Item = (f64, f64)>) {
        let mut spans: Vec<(f64, f64)> = spans
            .into_iter()
            .filter(|(a, b)| a.is_finite() && b.is_finite() && b > a)
            .collect();
        spans.sort_by(|a, b| a.0.total_cmp(&b.0));
        self.spans = spans;
    }

    /// The straight playback stays on: the one under the cursor, else the next one, else
    /// the last.
    pub fn current_span(&self) -> Option<(f64, f64)> {
        let t = self.t;
        (self.spans.iter().find(|(_, b)| t <= *b + 1e-9))
            .or(self.spans.last())
            .copied()
    }

    /// Moves the cursor to `t` (clamped to the session).
    pub fn seek(&mut self, t: f64) {
        if t.is_finite() {
            self.t = t.clamp(self.range.0, self.range.1);
        }
    }

    pub fn toggle_play(&mut self) {
        if self.playing {
            self.pause();
            return;
        }
        if self.t >= self.end() - 1e-9 || self.t < self.start() - 1e-9 {
            self.t = self.start();
        } else if self.mode == PlayMode::Session && self.in_curve(self.t) {
            self.t = self.start_of_next_span(self.t).unwrap_or(self.t);
        }
        self.playing = true;
        self.last_frame = None;
        self.measuring = (0.0, 0.0);
        self.achieved = None;
    }

    pub fn pause(&mut self) {
        self.playing = false;
        self.last_frame = None;
        self.achieved = None;
    }

    /// Pauses and moves `frames` frames from the frame nearest to the cursor.
    pub fn step(&mut self, frames: i64) {
        self.pause();
        let index = ((self.t - self.range.0) / self.frame).round() + frames as f64;
        self.seek(self.range.0 + index * self.frame);
    }

    /// Advances playback to the wall-clock time `now` [s] of this frame (the window's clock;
    /// the first frame after play only starts the clock).
    pub fn advance_to(&mut self, now: f64) {
        if !self.playing || !now.is_finite() {
            self.last_frame = None;
            return;
        }
        let Some(last) = self.last_frame.replace(now) else {
            return;
        };
        let wall = (now - last).max(0.0);
        let before = self.t;
        self.advance_by(wall.min(MAX_FRAME_STEP));
        // Jumps (a loop, a skipped curve) are not playback speed.
        let played = if self.t >= before {
            (self.t - before).min(wall.min(MAX_FRAME_STEP) * self.speed)
        } else {
            wall.min(MAX_FRAME_STEP) * self.speed
        };
        self.measuring.0 += played;
        self.measuring.1 += wall;
        if self.measuring.1 >= SPEED_WINDOW {
            self.achieved = Some(self.measuring.0 / self.measuring.1);
            self.measuring = (0.0, 0.0);
        }
    }

    /// Playback speed over the last second of wall-clock time (1 = real time), once
    /// measured; lower than [`Timeline::speed`] when frames cannot keep up.
    pub fn achieved_speed(&self) -> Option<f64> {
        self.achieved.filter(|_| self.playing)
    }

    /// Advances by `wall_dt` seconds of real time while playing: wraps in the loop range,
    /// else plays as [`PlayMode`] says; stops at the end without repeat.
    pub fn advance_by(&mut self, wall_dt: f64) {
        if !self.playing || !wall_dt.is_finite() {
            return;
        }
        let t = self.t + wall_dt.max(0.0) * self.speed;
        if let Some((a, b)) = self.loop_range {
            self.t = if t > b || t < a { a } else { t };
            return;
        }
        let end = self.end();
        if t >= end {
            if self.repeat {
                self.t = self.start();
            } else {
                self.t = end;
                self.pause();
            }
            return;
        }
        self.t = match self.mode {
            PlayMode::Session if self.in_curve(t) => self.start_of_next_span(t).unwrap_or(t),
            _ => t,
        };
    }

    /// Whether `t` lies between straights (or before the first, after the last).
    fn in_curve(&self, t: f64) -> bool {
        !self.spans.is_empty() && !self.spans.iter().any(|(a, b)| t >= *a && t <= *b)
    }

    fn start_of_next_span(&self, t: f64) -> Option<f64> {
        self.spans.iter().map(|s| s.0).find(|a| *a > t)
    }

    pub fn set_speed(&mut self, speed: f64) {
        if speed.is_finite() {
            self.speed = speed.clamp(SPEEDS.0, SPEEDS.1);
        }
    }

    /// Starts the loop range at the cursor (`[`); its end stays after the start.
    pub fn set_loop_start(&mut self) {
        let end = self
            .loop_range
            .map_or(self.bounds().1, |(_, b)| b)
            .max(self.t + self.frame)
            .min(self.range.1);
        self.loop_range = (end > self.t).then_some((self.t, end));
    }

    /// Ends the loop range at the cursor (`]`); its start stays before the end.
    pub fn set_loop_end(&mut self) {
        let start = self
            .loop_range
            .map_or(self.bounds().0, |(a, _)| a)
            .min(self.t - self.frame)
            .max(self.range.0);
        self.loop_range = (start < self.t).then_some((start, self.t));
    }

    /// What playback covers without a loop: the current straight, or the measured part of
    /// the session (the whole session without straights).
    fn bounds(&self) -> (f64, f64) {
        let spans = (self.spans.first(), self.spans.last());
        match (self.mode, self.current_span(), spans) {
            (PlayMode::Straight, Some(span), _) => span,
            (PlayMode::Session, _, (Some(first), Some(last))) => (first.0, last.1),
            _ => self.range,
        }
    }

    /// Where Home goes: the loop start, else the start of what playback covers.
    pub fn start(&self) -> f64 {
        self.loop_range.map_or(self.bounds().0, |(a, _)| a)
    }

    /// Where End goes: the loop end, else the end of what playback covers.
    pub fn end(&self) -> f64 {
        self.loop_range.map_or(self.bounds().1, |(_, b)| b)
    }
}

/// The first of the sorted `times` after `t`.
pub fn next_after(times: &[f64], t: f64) -> Option<f64> {
    times.iter().copied().find(|&x| x > t + 1e-6)
}

/// The last of the sorted `times` before `t`.
pub fn previous_before(times: &[f64], t: f64) -> Option<f64> {
    times.iter().rev().copied().find(|&x| x < t - 1e-6)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_straights() -> Timeline {
        let mut tl = Timeline::new((0.0, 30.0), 0.01).with_spans([(2.0, 8.0), (20.0, 26.0)]);
        tl.seek(7.0);
        tl
    }

    #[test]
    fn on_a_straight_playback_loops_over_it_or_stops_at_its_end() {
        let mut tl = two_straights();
        tl.toggle_play();
        tl.advance_by(0.5);
        assert_eq!(tl.t, 7.5);
        tl.advance_by(0.6);
        assert_eq!(
            (tl.t, tl.playing),
            (2.0, true),
            "back to the straight's start"
        );
        tl.repeat = false;
        tl.seek(7.9);
        tl.advance_by(0.2);
        assert_eq!((tl.t, tl.playing), (8.0, false), "stops at its end");
        tl.toggle_play();
        assert_eq!(tl.t, 2.0, "play at the end starts the straight over");
        assert_eq!((tl.start(), tl.end()), (2.0, 8.0));
    }

    #[test]
    fn through_the_session_playback_skips_the_curves() {
        let mut tl = two_straights();
        tl.mode = PlayMode::Session;
        tl.toggle_play();
        tl.advance_by(1.5);
        assert_eq!(tl.t, 20.0, "the curve 8–20 s is skipped");
        tl.advance_by(3.0);
        assert_eq!(tl.t, 23.0);
        tl.repeat = false;
        tl.advance_by(5.0);
        assert_eq!((tl.t, tl.playing), (26.0, false));
        tl.seek(12.0);
        tl.toggle_play();
        assert_eq!(tl.t, 20.0, "play from a curve starts at the next straight");
    }

    #[test]
    fn playback_keeps_to_the_wall_clock_and_says_when_frames_cannot_keep_up() {
        let mut tl = Timeline::new((0.0, 100.0), 0.01);
        tl.toggle_play();
        // 60 frames a second for two seconds: real time.
        for i in 0..=120 {
            tl.advance_to(10.0 + f64::from(i) / 60.0);
        }
        assert!((tl.t - 2.0).abs() < 1e-9, "{}", tl.t);
        assert!((tl.achieved_speed().unwrap() - 1.0).abs() < 1e-9);
        // Two frames a second: each step is held to MAX_FRAME_STEP, so 0.5× — and said.
        for i in 1..=6 {
            tl.advance_to(12.0 + f64::from(i) * 0.5);
        }
        let achieved = tl.achieved_speed().unwrap();
        assert!((achieved - MAX_FRAME_STEP / 0.5).abs() < 1e-9, "{achieved}");
        tl.toggle_play();
        assert_eq!(tl.achieved_speed(), None);
    }

    #[test]
    fn a_frame_step_lands_on_the_frame_grid() {
        let mut tl = Timeline::new((0.0, 10.0), 0.01);
        tl.seek(1.004);
        tl.step(1);
        assert!((tl.t - 1.01).abs() < 1e-12);
        tl.step(-3);
        assert!((tl.t - 0.98).abs() < 1e-12);
        tl.seek(0.0);
        tl.step(-1);
        assert_eq!(tl.t, 0.0);
    }

    #[test]
    fn playback_wraps_in_the_loop_and_stops_at_the_end() {
        let mut tl = Timeline::new((0.0, 10.0), 0.01);
        tl.seek(2.0);
        tl.set_loop_start();
        tl.seek(3.0);
        tl.set_loop_end();
        assert_eq!(tl.loop_range, Some((2.0, 3.0)));
        tl.toggle_play();
        assert_eq!(tl.t, 2.0, "play at the loop end starts over");
        tl.set_speed(2.0);
        tl.advance_by(0.25);
        tl.advance_by(0.25);
        assert!((tl.t - 3.0).abs() < 1e-12);
        tl.advance_by(0.01);
        assert_eq!(tl.t, 2.0);
        tl.loop_range = None;
        tl.repeat = false;
        tl.seek(9.9);
        tl.advance_by(1.0);
        assert_eq!((tl.t, tl.playing), (10.0, false));
        tl.set_speed(100.0);
        assert_eq!(tl.speed, SPEEDS.1);
    }

    #[test]
    fn loop_ends_keep_their_order() {
        let mut tl = Timeline::new((0.0, 10.0), 0.01);
        tl.seek(5.0);
        tl.set_loop_end();
        assert_eq!(tl.loop_range, Some((0.0, 5.0)));
        tl.seek(7.0);
        tl.set_loop_start();
        assert_eq!(tl.loop_range, Some((7.0, 7.01)));
    }

    #[test]
    fn neighbours_skip_the_current_time() {
        let times = [1.0, 2.0, 3.0];
        assert_eq!(next_after(&times, 2.0), Some(3.0));
        assert_eq!(previous_before(&times, 2.0), Some(1.0));
        assert_eq!(next_after(&times, 3.0), None);
    }
}
