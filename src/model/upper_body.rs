//! The simulated vertical motion of the upper body (thesis 5.2.3): where no vertical data
//! exist (LPM is 2D) or a user asks for it, the height of B above the skate follows
//! `w(τ) = z_ave + a z_ave sin(2π (τ - t_d)/T)` over each stroke, τ the time into it.

use super::plan::{Stroke, StrokePlan};
use super::series::Series;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// The simulated vertical motion of B (5.2.3): one shape for the model input, the app's
/// what-if and the fit of `t_d` and `T`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulatedUpperBody {
    /// Amplitude `a` as a fraction of the mean height (default 0.07, the thesis' Table 17).
    pub amplitude: f64,
    /// Mean height `z_ave` [m]; `None` (default): the mean height of the motion it replaces
    /// (the measured mean for model input, each stroke's own mean in a plan).
    pub z_ave: Option<f64>,
    /// Period `T` [s]; `None` (default): each stroke's duration.
    pub period: Option<f64>,
    /// Delay `t_d` as a fraction of the period (default 0.25, which puts the lowest point at
    /// the stroke change, as fig. 24/25 show).
    pub phase: f64,
}

impl Default for SimulatedUpperBody {
    fn default() -> Self {
        Self::with_amplitude(0.07)
    }
}

impl SimulatedUpperBody {
    /// The thesis' motion with amplitude `a`: period one stroke, lowest at the stroke change.
    pub fn with_amplitude(amplitude: f64) -> Self {
        Self {
            amplitude,
            z_ave: None,
            period: None,
            phase: 0.25,
        }
    }

    /// `w` over a stroke of `duration` as a (T.1.1) series, around this motion's mean height,
    /// else `z_ave`; its period explicit only where one is set.
    pub fn series(&self, z_ave: f64, duration: f64) -> Series {
        let period = self.period.unwrap_or(duration);
        let mut w = sinusoid(
            self.amplitude,
            self.z_ave.unwrap_or(z_ave),
            period,
            self.phase * period,
        );
        w.period = self.period;
        w
    }
}

/// `z_ave + a z_ave sin(2π (τ - t_d)/T)` as a (T.1.1) series with period `T`, expanded as
/// `sin(2πτ/T) cos φ - cos(2πτ/T) sin φ` with `φ = 2π t_d / T`.
fn sinusoid(amplitude: f64, z_ave: f64, period: f64, t_d: f64) -> Series {
    let phi = TAU * t_d / period;
    let mut w = Series::constant(z_ave);
    w.a[0] = amplitude * z_ave * phi.cos();
    w.b[0] = -amplitude * z_ave * phi.sin();
    w.period = Some(period);
    w
}

impl Stroke {
    /// Mean height of B above the skate over the stroke, from the linear part of `w`.
    pub fn mean_height(&self) -> f64 {
        self.w.c0 + 0.5 * self.w.c1 * self.duration
    }
}

impl StrokePlan {
    /// The plan with every stroke's `w` replaced by `motion` around the stroke's own mean
    /// height.
    pub fn with_upper_body(&self, motion: &SimulatedUpperBody) -> StrokePlan {
        let mut plan = self.clone();
        for stroke in &mut plan.strokes {
            stroke.w = motion.series(stroke.mean_height(), stroke.duration);
        }
        plan
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_motion_is_lowest_at_the_stroke_change() {
        let w = SimulatedUpperBody::default().series(1.2, 1.4);
        let start = w.eval(0.0, 1.4);
        assert!((start.value - 1.2 * 0.93).abs() < 1e-12 && start.rate.abs() < 1e-12);
        assert!((w.eval(0.7, 1.4).value - 1.2 * 1.07).abs() < 1e-12);
        assert_eq!(w.period, None, "one stroke");
    }

    #[test]
    fn a_given_period_and_phase_move_the_lowest_point() {
        let motion = SimulatedUpperBody {
            period: Some(2.0),
            phase: 0.5,
            z_ave: Some(1.0),
            ..SimulatedUpperBody::default()
        };
        // Lowest where sin(2π (τ - t_d)/T) = -1: τ = t_d + 3T/4 = 1 + 1.5 (mod 2) = 0.5.
        let w = motion.series(5.0, 1.4);
        assert_eq!(w.period, Some(2.0));
        assert!((w.eval(0.5, 1.4).value - 0.93).abs() < 1e-12);
    }
}
