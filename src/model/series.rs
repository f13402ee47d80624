//! The per-stroke input parameterization of appendix T, (T.1.1):
//! `f(τ) = c0 + c1 τ + Σ_{k=1..5} (a_k sin(2πkτ/T) + b_k cos(2πkτ/T))`,
//! with its analytic first and second derivatives.

use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// Number of harmonics in the (T.1.1) series.
pub const HARMONICS: usize = 5;

/// One input coordinate (u, v, w or θ) over one stroke.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Series {
    /// Constant term.
    pub c0: f64,
    /// Linear rate [unit/s].
    pub c1: f64,
    /// Sine coefficients a_1..a_5.
    pub a: [f64; HARMONICS],
    /// Cosine coefficients b_1..b_5.
    pub b: [f64; HARMONICS],
    /// Period T of the harmonics [s]; `None` means the stroke's duration.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub period: Option<f64>,
}

/// A coordinate's value and its first two time derivatives at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Jet {
    /// The value.
    pub value: f64,
    /// Its first time derivative.
    pub rate: f64,
    /// Its second time derivative.
    pub accel: f64,
}

impl Series {
    /// A coordinate that stays at `value` for the whole stroke.
    pub fn constant(value: f64) -> Self {
        Self {
            c0: value,
            c1: 0.0,
            a: [0.0; HARMONICS],
            b: [0.0; HARMONICS],
            period: None,
        }
    }

    /// Evaluates the series and its derivatives at `tau` seconds into a stroke
    /// whose duration is `duration` (the default period).
    pub fn eval(&self, tau: f64, duration: f64) -> Jet {
        let omega = TAU / self.period.unwrap_or(duration);
        let (s1, c1) = (omega * tau).sin_cos();
        let (mut s, mut c) = (s1, c1);
        let mut jet = Jet {
            value: self.c0 + self.c1 * tau,
            rate: self.c1,
            accel: 0.0,
        };
        for k in 0..HARMONICS {
            let (ak, bk) = (self.a[k], self.b[k]);
            let w = omega * (k + 1) as f64;
            jet.value += ak * s + bk * c;
            jet.rate += w * (ak * c - bk * s);
            jet.accel -= w * w * (ak * s + bk * c);
            // sin/cos of the next harmonic by the angle-addition recurrence.
            (s, c) = (s * c1 + c * s1, c * c1 - s * s1);
        }
        jet
    }

    /// The same function of time with its origin `delta` seconds later: `f'(τ) = f(τ + δ)`,
    /// with the period made explicit (`duration` resolves the default).
    pub fn shifted(&self, delta: f64, duration: f64) -> Self {
        let period = self.period.unwrap_or(duration);
        let mut out = self.clone();
        out.c0 = self.c0 + self.c1 * delta;
        out.period = Some(period);
        for k in 0..HARMONICS {
            let (sin, cos) = (TAU * (k + 1) as f64 * delta / period).sin_cos();
            out.a[k] = self.a[k] * cos - self.b[k] * sin;
            out.b[k] = self.a[k] * sin + self.b[k] * cos;
        }
        out
    }

    /// All coefficients, for finiteness checks.
    pub(crate) fn coefficients(&self) -> impl Iterator<Item = f64> + '_ {
        [self.c0, self.c1]
            .into_iter()
            .chain(self.a)
            .chain(self.b)
            .chain(self.period)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_match_finite_differences() {
        let s = Series {
            c0: 0.3,
            c1: -0.2,
            a: [0.1, -0.05, 0.02, 0.01, -0.003],
            b: [-0.07, 0.03, -0.01, 0.004, 0.002],
            period: Some(2.8),
        };
        let (tau, h) = (0.37, 1e-5);
        let f = |t: f64| s.eval(t, 1.4);
        let jet = f(tau);
        let rate = (f(tau + h).value - f(tau - h).value) / (2.0 * h);
        let accel = (f(tau + h).rate - f(tau - h).rate) / (2.0 * h);
        assert!((jet.rate - rate).abs() < 1e-8, "{} vs {rate}", jet.rate);
        assert!((jet.accel - accel).abs() < 1e-7, "{} vs {accel}", jet.accel);
    }

    #[test]
    fn a_shifted_series_is_the_same_function_of_time() {
        let s = Series {
            c0: 0.2,
            c1: 0.3,
            a: [0.1, 0.02, 0.0, 0.01, 0.0],
            b: [0.05, 0.0, 0.03, 0.0, 0.02],
            period: None,
        };
        let shifted = s.shifted(0.17, 1.4);
        for tau in [0.0, 0.3, 0.9] {
            let (a, b) = (s.eval(tau + 0.17, 1.4), shifted.eval(tau, 1.23));
            assert!(
                (a.value - b.value).abs() < 1e-12
                    && (a.rate - b.rate).abs() < 1e-12
                    && (a.accel - b.accel).abs() < 1e-10
            );
        }
    }

    #[test]
    fn recurrence_matches_direct_trigonometry() {
        let mut s = Series::constant(0.0);
        s.a = [1.0, 2.0, 3.0, 4.0, 5.0];
        s.b = [5.0, 4.0, 3.0, 2.0, 1.0];
        let (tau, period) = (0.91, 1.4);
        let direct: f64 = (1..=5)
            .map(|k| {
                let x = TAU * k as f64 * tau / period;
                s.a[k - 1] * x.sin() + s.b[k - 1] * x.cos()
            })
            .sum();
        assert!((s.eval(tau, period).value - direct).abs() < 1e-12);
    }
}
