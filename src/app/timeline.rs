//! The playback clock: cursor, play/pause, speed, frame steps and a loop range.

/// Slowest and fastest playback speed.
pub const SPEEDS: (f64, f64) = (0.1, 4.0);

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
        }
    }

    /// Moves the cursor to `t` (clamped to the session).
    pub fn seek(&mut self, t: f64) {
        if t.is_finite() {
            self.t = t.clamp(self.range.0, self.range.1);
        }
    }

    pub fn toggle_play(&mut self) {
        if !self.playing && self.t >= self.end() {
            self.t = self.start();
        }
        self.playing = !self.playing;
    }

    /// Pauses and moves `frames` frames from the frame nearest to the cursor.
    pub fn step(&mut self, frames: i64) {
        self.playing = false;
        let index = ((self.t - self.range.0) / self.frame).round() + frames as f64;
        self.seek(self.range.0 + index * self.frame);
    }

    /// Advances by `wall_dt` seconds of real time while playing; wraps in the loop range,
    /// stops at the end otherwise.
    pub fn advance(&mut self, wall_dt: f64) {
        if !self.playing || !wall_dt.is_finite() {
            return;
        }
        let t = self.t + wall_dt.max(0.0) * self.speed;
        match self.loop_range {
            Some((a, b)) if t > b || t < a => self.t = a,
            Some(_) => self.t = t,
            None if t >= self.range.1 => {
                self.t = self.range.1;
                self.playing = false;
            }
            None => self.t = t,
        }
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
            .map_or(self.range.1, |(_, b)| b)
            .max(self.t + self.frame)
            .min(self.range.1);
        self.loop_range = (end > self.t).then_some((self.t, end));
    }

    /// Ends the loop range at the cursor (`]`); its start stays before the end.
    pub fn set_loop_end(&mut self) {
        let start = self
            .loop_range
            .map_or(self.range.0, |(a, _)| a)
            .min(self.t - self.frame)
            .max(self.range.0);
        self.loop_range = (start < self.t).then_some((start, self.t));
    }

    /// Where Home goes: the loop start, else the session start.
    pub fn start(&self) -> f64 {
        self.loop_range.map_or(self.range.0, |(a, _)| a)
    }

    /// Where End goes: the loop end, else the session end.
    pub fn end(&self) -> f64 {
        self.loop_range.map_or(self.range.1, |(_, b)| b)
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
        tl.advance(0.25);
        tl.advance(0.25);
        assert!((tl.t - 3.0).abs() < 1e-12);
        tl.advance(0.01);
        assert_eq!(tl.t, 2.0);
        tl.loop_range = None;
        tl.seek(9.9);
        tl.advance(1.0);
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
