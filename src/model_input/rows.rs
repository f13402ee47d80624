//! Least-squares rows of one coordinate of a stroke and the (T.1.1) series fitted to them:
//! harmonics and period (T or 2T) chosen by the Bayesian information criterion.

use super::samples::StrokeSamples;
use crate::model::series::{HARMONICS, Series};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::TAU;

/// Least-squares rows of one coordinate's series: values and rates, each `[τ, y, σ]`.
#[derive(Default)]
pub(super) struct Rows {
    pub(super) values: Vec<[f64; 3]>,
    pub(super) rates: Vec<[f64; 3]>,
    /// How many independent observations the rows hold: a rate from a local fit shares its
    /// samples with its neighbours' and counts as one over the samples it uses; a template's
    /// prior rows restate other strokes' rows and count nothing.
    pub(super) independent: f64,
}

impl Rows {
    pub(super) fn extend(&mut self, other: &Rows) {
        self.values.extend(&other.values);
        self.rates.extend(&other.rates);
        self.independent += other.independent;
    }

    /// RMS residual of the value rows about `series` over a stroke of `duration`.
    pub(super) fn value_rms(&self, series: &Series, duration: f64) -> f64 {
        let rss: f64 = (self.values.iter())
            .map(|[t, y, _]| (series.eval(*t, duration).value - y).powi(2))
            .sum();
        (rss / self.values.len().max(1) as f64).sqrt()
    }

    /// The rows of `y` where these are of `gain · y + offset`.
    pub(super) fn unmapped(mut self, (gain, offset): (f64, f64)) -> Self {
        for [_, y, sigma] in &mut self.values {
            (*y, *sigma) = ((*y - offset) / gain, *sigma / gain);
        }
        for [_, y, sigma] in &mut self.rates {
            (*y, *sigma) = (*y / gain, *sigma / gain);
        }
        self
    }

    /// The same rows in stroke-normalised time `τ / nominal`.
    pub(super) fn normalised(mut self, nominal: f64) -> Self {
        for [tau, _, _] in &mut self.values {
            *tau /= nominal;
        }
        for [tau, rate, sigma] in &mut self.rates {
            *tau /= nominal;
            *rate *= nominal;
            *sigma *= nominal;
        }
        self
    }
}

/// The measured coordinates of a stroke.
#[derive(Clone, Copy)]
pub(super) enum Coordinate {
    U,
    V,
    Theta,
    Height,
}

impl Coordinate {
    /// This coordinate in `stroke` as `gain · template + offset`: the straight's own for v
    /// ([`map_onto_template`]), else the template itself.
    pub(super) fn map(self, stroke: &StrokeSamples) -> (f64, f64) {
        match self {
            Coordinate::V => stroke.v_map,
            _ => (1.0, 0.0),
        }
    }

    /// The stroke's rows for this coordinate, times into the stroke.
    pub(super) fn rows(self, x: &StrokeSamples) -> Rows {
        let values = |tau: &[f64], y: &[f64], sigma: &dyn Fn(usize) -> f64| -> Vec<[f64; 3]> {
            (tau.iter().zip(y).enumerate())
                .map(|(i, (&t, &y))| [t, y, sigma(i)])
                .collect()
        };
        let (values, rates, shares) = match self {
            Coordinate::U => (values(&x.tau, &x.u, &|_| x.noise.offset), Vec::new(), 0.0),
            Coordinate::V => (
                values(&x.tau, &x.v, &|_| x.noise.offset),
                values(&x.rate_tau, &x.v_rate, &|i| x.rate_sigma[i]),
                x.rate_share.iter().sum(),
            ),
            Coordinate::Theta => (
                values(&x.theta_tau, &x.theta, &|i| x.theta_sigma[i]),
                Vec::new(),
                0.0,
            ),
            Coordinate::Height => (
                values(&x.body_tau, &x.z, &|_| x.noise.body),
                Vec::new(),
                0.0,
            ),
        };
        Rows {
            independent: values.len() as f64 + shares,
            values,
            rates,
        }
    }
}

/// Harmonics that `rows` over a stroke of `duration` support: at most 5, with 1.5 rows per
/// parameter, and no harmonic whose half period fits inside the largest stretch without rows
/// (which would let the fit swing freely there).
pub(super) fn harmonics_for(rows: &Rows, duration: f64) -> usize {
    let count = rows.values.len() + rows.rates.len();
    let by_count = (count * 2 / 3).saturating_sub(2) / 2;
    let mut edges: Vec<f64> = [0.0, duration]
        .into_iter()
        .chain(rows.values.iter().chain(&rows.rates).map(|r| r[0]))
        .collect();
    edges.sort_by(f64::total_cmp);
    let stretch = edges.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    let by_gap = (duration / (2.0 * stretch.max(1e-9))).floor() as usize;
    by_count.min(by_gap).min(HARMONICS)
}

/// Weighted least-squares fit of (T.1.1) to `rows` with period T or 2T and up to `harmonics`
/// harmonics, the combination chosen by the Bayesian information criterion
/// `m ln(χ²/n) + p ln m` over the `n` rows, `m` of them independent: noise does not buy
/// harmonics, real shape does (a coordinate that stays constant keeps two parameters, the late
/// push its four). Returns the series and its harmonics.
pub(super) fn fit_series(rows: &Rows, duration: f64, harmonics: usize) -> (Series, usize) {
    let n = (rows.values.len() + rows.rates.len()).max(1) as f64;
    let m = rows.independent.max(1.0);
    // Exact fits (noise-free data) tie instead of racing on rounding.
    let scale = rows
        .values
        .iter()
        .map(|[_, y, s]| (y / s).powi(2))
        .sum::<f64>()
        / n;
    let bic = |chi2: f64, h: usize| {
        m * (chi2 / n + 1e-24 * (1.0 + scale)).ln() + (2 + 2 * h) as f64 * m.ln()
    };
    // Each period's design once: the columns of h harmonics are its first 2 + 2h.
    let designs = [duration, 2.0 * duration].map(|period| design(rows, period, harmonics));
    (0..=harmonics)
        .flat_map(|h| {
            designs
                .each_ref()
                .map(|d| (h, fit_with_period(d, duration, h)))
        })
        .min_by(|(ha, a), (hb, b)| bic(a.1, *ha).total_cmp(&bic(b.1, *hb)))
        .map(|(h, (series, _))| (series, h))
        .expect("candidates")
}

/// The weighted rows (values, then rates) against the basis of (T.1.1) with `period` and
/// `harmonics` harmonics: its matrix, whose first 2 + 2h columns are those of h harmonics,
/// and the weighted values.
struct Design {
    period: f64,
    a: DMatrix<f64>,
    b: DVector<f64>,
}

/// The [`Design`] of `rows` with `period` and up to `harmonics` harmonics.
fn design(rows: &Rows, period: f64, harmonics: usize) -> Design {
    let cols = 2 + 2 * harmonics;
    // Basis functions of (T.1.1) and their time derivatives.
    let basis = |t: f64, j: usize, rate: bool| -> f64 {
        match (j, rate) {
            (0, false) => 1.0,
            (0, true) => 0.0,
            (1, false) => t,
            (1, true) => 1.0,
            _ => {
                let w = TAU * ((j - 2) / 2 + 1) as f64 / period;
                let (sin, cos) = (w * t).sin_cos();
                match ((j - 2).is_multiple_of(2), rate) {
                    (true, false) => sin,
                    (true, true) => w * cos,
                    (false, false) => cos,
                    (false, true) => -w * sin,
                }
            }
        }
    };
    let all: Vec<([f64; 3], bool)> = (rows.values.iter().map(|r| (*r, false)))
        .chain(rows.rates.iter().map(|r| (*r, true)))
        .collect();
    let a = DMatrix::from_fn(all.len(), cols, |i, j| {
        let ([t, _, sigma], rate) = all[i];
        basis(t, j, rate) / sigma
    });
    let b = DVector::from_iterator(all.len(), all.iter().map(|([_, y, s], _)| y / s));
    Design { period, a, b }
}

/// The fit of `design`'s first `harmonics` harmonics over a stroke of `duration`: the series
/// and its weighted residual sum of squares χ².
fn fit_with_period(design: &Design, duration: f64, harmonics: usize) -> (Series, f64) {
    let cols = 2 + 2 * harmonics;
    let (a, b, period) = (
        design.a.columns(0, cols).into_owned(),
        &design.b,
        design.period,
    );
    let coef = a
        .clone()
        .svd(true, true)
        .solve(b, 1e-12)
        .unwrap_or_else(|_| DVector::zeros(cols));
    let mut s = Series::constant(coef[0]);
    s.c1 = coef[1];
    for k in 0..harmonics {
        s.a[k] = coef[2 + 2 * k];
        s.b[k] = coef[3 + 2 * k];
    }
    s.period = (period != duration).then_some(period);
    (s, (&a * &coef - b).norm_squared())
}
/// One coordinate of one stroke as fitted (`template::coordinate`).
pub(super) struct Fitted {
    pub(super) series: Series,
    /// RMS residual of the value rows [m or rad].
    pub(super) rms: f64,
    pub(super) harmonics: usize,
    /// The stroke's own rows were too sparse for the full series: the template filled in.
    pub(super) pooled: bool,
}
