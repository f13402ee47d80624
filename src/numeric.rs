//! Small numerical tools the data layers share: medians and robust spreads, the white-noise
//! level of a sampled signal, local least-squares polynomials in time, runs of samples
//! that no gap interrupts, and linear interpolation between sorted samples.

use nalgebra::{DMatrix, DVector, SVD};
use std::ops::Range;

/// Factor that turns a median absolute deviation into a standard deviation for normal data.
pub const MAD_TO_SD: f64 = 1.4826;

/// The median (the upper one of an even count), reordering `values`; `None` when empty.
pub fn median(values: &mut [f64]) -> Option<f64> {
    let mid = values.len() / 2;
    (!values.is_empty()).then(|| *values.select_nth_unstable_by(mid, f64::total_cmp).1)
}

/// Robust centre and spread of `values`: the median and [`MAD_TO_SD`] times the median
/// absolute deviation from it (zeros when empty). Reorders `values`.
pub fn robust_centre_spread(values: &mut [f64]) -> (f64, f64) {
    let centre = median(values).unwrap_or(0.0);
    let mut deviations: Vec<f64> = values.iter().map(|v| (v - centre).abs()).collect();
    (centre, MAD_TO_SD * median(&mut deviations).unwrap_or(0.0))
}

/// White-noise level of a sampled signal: from the second differences `x_i - (interpolated
/// neighbours)` of consecutive samples, robustly (median absolute deviation), so that the
/// signal's own smooth motion and its few jumps do not count.
pub fn noise_level(t: &[f64], x: impl Fn(usize) -> f64) -> f64 {
    let mut d: Vec<f64> = (1..t.len().saturating_sub(1))
        .filter_map(|i| {
            let (h0, h1) = (t[i] - t[i - 1], t[i + 1] - t[i]);
            if h0 <= 0.0 || h1 <= 0.0 || h0.max(h1) > 2.0 * h0.min(h1) {
                return None;
            }
            let (w0, w1) = (h1 / (h0 + h1), h0 / (h0 + h1));
            Some((x(i) - w0 * x(i - 1) - w1 * x(i + 1)) / (1.0 + w0 * w0 + w1 * w1).sqrt())
        })
        .collect();
    d.iter_mut().for_each(|x| *x = x.abs());
    MAD_TO_SD * median(&mut d).unwrap_or(0.0)
}

/// Mean and sample standard deviation (n - 1; 0 for one value); `None` without values.
pub fn mean_sd(values: &[f64]) -> Option<(f64, f64)> {
    if values.is_empty() {
        return None;
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    Some((mean, var.sqrt()))
}

/// A least-squares polynomial `Σ_k c_k (t - t0)^k` through samples at given times, set up
/// once for its times (the SVD of the design matrix) and then solved for any values there:
/// the local fits that differentiate positions, bridge short gaps and predict a sample from
/// its neighbours.
pub struct LocalPolynomial {
    svd: SVD<f64, nalgebra::Dyn, nalgebra::Dyn>,
    samples: usize,
}

impl LocalPolynomial {
    /// The polynomial of `degree` in `t - t0` through samples at `times`; `None` with fewer
    /// samples than coefficients.
    pub fn new(times: &[f64], t0: f64, degree: usize) -> Option<Self> {
        let columns = degree + 1;
        if times.len() < columns {
            return None;
        }
        let design = DMatrix::from_fn(times.len(), columns, |r, c| (times[r] - t0).powi(c as i32));
        Some(Self {
            svd: design.svd(true, true),
            samples: times.len(),
        })
    }

    /// The coefficients `c_0, c_1, …` for `values` at the times (value, rate, half the
    /// curvature at `t0`, …); `None` where the fit fails.
    pub fn coefficients(&self, values: impl Iterator<Item = f64>) -> Option<DVector<f64>> {
        let b = DVector::from_iterator(self.samples, values);
        self.svd.solve(&b, 1e-12).ok()
    }

    /// The weights `w_i` with which coefficient `k` is `Σ_i w_i y_i` of the values `y_i`
    /// (row `k` of the pseudo-inverse of the design matrix); empty where the fit is singular.
    pub fn weights(&self, k: usize) -> Vec<f64> {
        let (Some(u), Some(v_t)) = (self.svd.u.as_ref(), self.svd.v_t.as_ref()) else {
            return Vec::new();
        };
        (0..self.samples)
            .map(|i| {
                (0..self.svd.singular_values.len())
                    .map(|j| v_t[(j, k)] / self.svd.singular_values[j] * u[(i, j)])
                    .sum()
            })
            .collect()
    }

    /// Standard deviation of coefficient `k` per unit noise of the values:
    /// `sqrt([(AᵀA)⁻¹]_kk) = sqrt(Σ_j V_kj² / s_j²)`; infinite where the fit is singular.
    pub fn coefficient_sd(&self, k: usize) -> f64 {
        let Some(v_t) = self.svd.v_t.as_ref() else {
            return f64::INFINITY;
        };
        (0..self.svd.singular_values.len())
            .map(|j| (v_t[(j, k)] / self.svd.singular_values[j]).powi(2))
            .sum::<f64>()
            .sqrt()
    }
}

/// Index ranges of the runs of samples at `t` that no gap interrupts (an interval over 1.5
/// `period`s; no period: never), each of two samples or more: what a line may join.
pub fn unbroken_runs(t: &[f64], period: Option<f64>) -> Vec<Range<usize>> {
    let limit = period.map_or(f64::INFINITY, |p| 1.5 * p);
    let mut runs: Vec<Range<usize>> = Vec::new();
    for i in 0..t.len() {
        match runs.last_mut() {
            Some(run) if t[i] - t[i - 1] <= limit => run.end = i + 1,
            _ => runs.push(i..i + 1),
        }
    }
    runs.retain(|r| r.len() > 1);
    runs
}

/// A round step (1, 2 or 5 × 10ⁿ) over `span` drawn across `pixels` with marks at least
/// `spacing` pixels apart.
pub fn round_step(span: f64, pixels: f32, spacing: f32) -> f64 {
    let most = (f64::from(pixels) / f64::from(spacing)).max(1.0);
    let raw = (span / most).max(1e-9);
    let magnitude = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * magnitude)
        .find(|step| *step >= raw * (1.0 - 1e-12))
        .unwrap_or(10.0 * magnitude)
}

/// Decimals that show a value on a grid of `step` (each mark differently).
pub fn tick_decimals(step: f64) -> usize {
    (-step.log10().floor()).clamp(0.0, 4.0) as usize
}

/// The step of a value axis `pixels` high over `span`: a round step with labels about 32
/// pixels apart, but small enough for at least three marks on any plot.
pub fn axis_step(span: f64, pixels: f32) -> f64 {
    let step = round_step(span, pixels, 32.0);
    if span / step >= 3.0 {
        return step;
    }
    // The largest round step (1, 2 or 5 × 10ⁿ) that fits three times into the span.
    let most = (span / 3.0).max(1e-12);
    let magnitude = 10f64.powf(most.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * magnitude)
        .find(|s| *s <= most * (1.0 + 1e-12))
        .unwrap_or(magnitude)
}

/// What [`bracket`] does with a time outside the samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ends {
    /// No value: only times from the first sample to the last have one.
    Inside,
    /// The end sample's value, held.
    Hold,
    /// The line through the two end samples, continued.
    Extend,
}

/// Where a time falls among sorted samples: the samples `lo` and `hi` on either side and how
/// far `t` is from `lo` to `hi` (`f`: 0 at `lo`, 1 at `hi`). On a sample, or at a held end,
/// `lo == hi` and `f` is 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bracket {
    pub lo: usize,
    pub hi: usize,
    pub f: f64,
}

impl Bracket {
    /// The value at the time, linearly between sample values `value(lo)` and `value(hi)`.
    #[inline]
    pub fn lerp(&self, value: impl Fn(usize) -> f64) -> f64 {
        let a = value(self.lo);
        if self.lo == self.hi {
            a
        } else {
            a + self.f * (value(self.hi) - a)
        }
    }

    /// Like [`Bracket::lerp`], for each of `N` coordinates.
    #[inline]
    pub fn lerp_each<const N: usize>(&self, value: impl Fn(usize) -> [f64; N]) -> [f64; N] {
        let (a, b) = (value(self.lo), value(self.hi));
        std::array::from_fn(|k| {
            if self.lo == self.hi {
                a[k]
            } else {
                a[k] + self.f * (b[k] - a[k])
            }
        })
    }
}

/// Where `t` falls among the `len` sorted sample times `time(0) ≤ … ≤ time(len − 1)`, with
/// `ends` deciding outside them; `None` without samples (and for [`Ends::Extend`], with one).
/// A time on a sample (the first of equal ones) is that sample.
#[inline]
pub fn bracket(len: usize, time: impl Fn(usize) -> f64, t: f64) -> Option<Bracket> {
    bracket_with(len, time, t, Ends::Inside, 0.0)
}

/// [`bracket`] with the ends' rule and a `tolerance` within which a time is on a sample [s].
#[inline]
pub fn bracket_with(
    len: usize,
    time: impl Fn(usize) -> f64,
    t: f64,
    ends: Ends,
    tolerance: f64,
) -> Option<Bracket> {
    if len == 0 || t.is_nan() {
        return None;
    }
    // The first sample at or after t − tolerance.
    let (mut lo, mut hi) = (0, len);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if time(mid) < t - tolerance {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    let i = lo;
    let on = |k: usize| Bracket {
        lo: k,
        hi: k,
        f: 0.0,
    };
    if i < len && (time(i) - t).abs() <= tolerance {
        return Some(on(i));
    }
    let between = |a: usize, b: usize| {
        let span = time(b) - time(a);
        let f = if span > 0.0 {
            (t - time(a)) / span
        } else {
            0.0
        };
        Bracket { lo: a, hi: b, f }
    };
    match (i, ends) {
        (_, Ends::Extend) if len < 2 => None,
        (0, Ends::Extend) => Some(between(0, 1)),
        (i, Ends::Extend) if i == len => Some(between(len - 2, len - 1)),
        (0, Ends::Hold) => Some(on(0)),
        (i, Ends::Hold) if i == len => Some(on(len - 1)),
        (0, Ends::Inside) => None,
        (i, Ends::Inside) if i == len => None,
        (i, _) => Some(between(i - 1, i)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_local_polynomial_recovers_a_quadratic_and_its_rate() {
        let times = [0.9, 0.95, 1.0, 1.05, 1.12];
        let fit = LocalPolynomial::new(&times, 1.0, 2).unwrap();
        let c = fit
            .coefficients(times.iter().map(|t| 3.0 - 2.0 * t + 0.5 * t * t))
            .unwrap();
        // At t0 = 1: value 1.5, rate -2 + 1 = -1, half the curvature 0.5.
        assert!((c[0] - 1.5).abs() < 1e-12 && (c[1] + 1.0).abs() < 1e-12);
        assert!((c[2] - 0.5).abs() < 1e-10);
        // The constant's spread per unit noise: sqrt((AᵀA)⁻¹₀₀), at most 1 for 5 samples.
        let sd = fit.coefficient_sd(0);
        assert!(sd > 0.4 && sd < 1.0, "{sd}");
        // The constant is a weighted sum of the values, the weights' squares its variance.
        let w = fit.weights(0);
        let value: f64 = (w.iter().zip(&times))
            .map(|(w, t)| w * (3.0 - 2.0 * t + 0.5 * t * t))
            .sum();
        assert!((value - 1.5).abs() < 1e-12);
        assert!((w.iter().map(|w| w * w).sum::<f64>().sqrt() - sd).abs() < 1e-12);
        assert!(LocalPolynomial::new(&times[..2], 1.0, 2).is_none());
    }

    #[test]
    fn runs_break_at_gaps_and_single_samples_drop_out() {
        let t = [0.0, 0.1, 0.2, 0.5, 0.9, 1.0, 1.1];
        assert_eq!(unbroken_runs(&t, Some(0.1)), vec![0..3, 4..7]);
        assert_eq!(unbroken_runs(&t, None), vec![0..7]);
        assert!(unbroken_runs(&[], Some(0.1)).is_empty());
    }

    #[test]
    fn robust_spread_ignores_a_few_wild_values() {
        let mut values = vec![1.0, 1.1, 0.9, 1.0, 1.05, 0.95, 50.0];
        let (centre, spread) = robust_centre_spread(&mut values);
        assert_eq!(centre, 1.0);
        assert!(spread < 0.2, "{spread}");
    }

    #[test]
    fn a_bracket_follows_its_ends_rule() {
        let t = [0.0, 1.0, 1.0, 3.0];
        let time = |i: usize| t[i];
        let at = |x, ends| bracket_with(4, time, x, ends, 0.0);
        assert_eq!(
            at(2.0, Ends::Inside),
            Some(Bracket {
                lo: 2,
                hi: 3,
                f: 0.5
            })
        );
        assert_eq!(
            at(1.0, Ends::Inside),
            Some(Bracket {
                lo: 1,
                hi: 1,
                f: 0.0
            })
        );
        assert_eq!(
            at(3.0, Ends::Inside),
            Some(Bracket {
                lo: 3,
                hi: 3,
                f: 0.0
            })
        );
        assert_eq!(at(3.5, Ends::Inside), None);
        assert_eq!(at(-1.0, Ends::Inside), None);
        assert_eq!(
            at(3.5, Ends::Hold),
            Some(Bracket {
                lo: 3,
                hi: 3,
                f: 0.0
            })
        );
        assert_eq!(
            at(-1.0, Ends::Hold),
            Some(Bracket {
                lo: 0,
                hi: 0,
                f: 0.0
            })
        );
        assert_eq!(
            at(4.0, Ends::Extend),
            Some(Bracket {
                lo: 2,
                hi: 3,
                f: 1.5
            })
        );
        assert_eq!(
            at(-1.0, Ends::Extend),
            Some(Bracket {
                lo: 0,
                hi: 1,
                f: -1.0
            })
        );
        assert_eq!(at(f64::NAN, Ends::Hold), None);
        assert_eq!(bracket_with(1, time, 5.0, Ends::Extend, 0.0), None);
        assert_eq!(bracket(0, time, 0.0), None);
        let near = bracket_with(4, time, 3.0 + 1e-10, Ends::Inside, 1e-9);
        assert_eq!(
            near,
            Some(Bracket {
                lo: 3,
                hi: 3,
                f: 0.0
            })
        );
        let b = at(2.0, Ends::Inside).unwrap();
        assert_eq!(b.lerp(|i| 10.0 * t[i]), 20.0);
        assert_eq!(b.lerp_each(|i| [t[i], -t[i]]), [2.0, -2.0]);
    }
}
