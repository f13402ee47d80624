//! A time series of measured samples, typed by how many values each sample has, and the same
//! series seen without its width ([`AnyTrack`]) where every stream is treated alike.

use crate::numeric::median;
use serde::Serialize;

/// A time series of measured samples: strictly increasing times [s] and `N` values each.
/// Gaps are where samples are missing; they are never filled in storage.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Track<const N: usize> {
    pub t: Vec<f64>,
    pub v: Vec<[f64; N]>,
}

/// A stretch without samples: between `t0` and `t1` no sample arrived.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Gap {
    pub t0: f64,
    pub t1: f64,
}

impl Gap {
    pub fn duration(&self) -> f64 {
        self.t1 - self.t0
    }
}

impl<const N: usize> Track<N> {
    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    pub fn push(&mut self, t: f64, v: [f64; N]) {
        self.t.push(t);
        self.v.push(v);
    }

    /// Drops the samples before `t`.
    pub fn drop_before(&mut self, t: f64) {
        let n = self.t.partition_point(|&x| x < t);
        self.t.drain(..n);
        self.v.drain(..n);
    }

    /// Median sample interval [s]: the sensor's nominal period.
    pub fn nominal_period(&self) -> Option<f64> {
        median(&mut self.t.windows(2).map(|w| w[1] - w[0]).collect::<Vec<_>>())
    }

    /// Share of [t0, t1] covered by samples: samples in it times the nominal period, over
    /// its length (at most 1).
    pub fn coverage_in(&self, t0: f64, t1: f64) -> f64 {
        let Some(period) = self.nominal_period() else {
            return 0.0;
        };
        let n = (self.t.partition_point(|&t| t <= t1))
            .saturating_sub(self.t.partition_point(|&t| t < t0));
        (n as f64 * period / (t1 - t0 + period)).min(1.0)
    }

    /// Gaps inside [t0, t1], including a missing start or end of the window (none in an
    /// empty or reversed window).
    pub fn gaps_in(&self, t0: f64, t1: f64) -> Vec<Gap> {
        if t0.partial_cmp(&t1) != Some(std::cmp::Ordering::Less) {
            return Vec::new();
        }
        let Some(period) = self.nominal_period() else {
            return vec![Gap { t0, t1 }];
        };
        let inside = self.window(t0, t1 + period * 0.5);
        let mut bounds = vec![t0 - period];
        bounds.extend(&inside.t);
        bounds.push(t1 + period);
        bounds
            .windows(2)
            .filter(|w| w[1] - w[0] > 1.5 * period)
            .map(|w| Gap {
                t0: w[0].max(t0),
                t1: w[1].min(t1),
            })
            .collect()
    }

    /// The samples with `t0 ≤ t < t1` (none where `t1 ≤ t0` or a bound is not a number).
    pub fn window(&self, t0: f64, t1: f64) -> Track<N> {
        if t0.partial_cmp(&t1) != Some(std::cmp::Ordering::Less) {
            return Track::default();
        }
        let a = self.t.partition_point(|&t| t < t0);
        let b = self.t.partition_point(|&t| t < t1).max(a);
        Track {
            t: self.t[a..b].to_vec(),
            v: self.v[a..b].to_vec(),
        }
    }

    /// Linear interpolation at `t`, only across intervals no longer than `max_gap`.
    pub fn interpolate(&self, t: f64, max_gap: f64) -> Option<[f64; N]> {
        let b = crate::numeric::bracket(self.t.len(), |i| self.t[i], t)?;
        (self.t[b.hi] - self.t[b.lo] <= max_gap).then(|| b.lerp_each(|i| self.v[i]))
    }
}

/// Most values a measured sample has (a 3D position); narrower samples are padded with zeros
/// where they travel as rows of this width.
pub const MAX_WIDTH: usize = 3;

/// Any [`Track`], whatever its width: what every stream of a recording has in common, so that
/// one loop serves them all.
pub trait AnyTrack {
    fn times(&self) -> &[f64];
    /// Values per sample.
    fn width(&self) -> usize;
    /// Sample `i`'s values, padded with zeros to [`MAX_WIDTH`].
    fn row(&self, i: usize) -> [f64; MAX_WIDTH];
    /// Appends a sample from the first [`Track::width`] values of `v`.
    fn push_row(&mut self, t: f64, v: [f64; MAX_WIDTH]);
    fn drop_before(&mut self, t: f64);
    /// Keeps only the samples with `t0 ≤ t < t1`.
    fn keep_window(&mut self, t0: f64, t1: f64);
    /// Puts the samples in time order, one per time (the first of equal times); returns
    /// `None` when they were in order, else how many samples repeated a time and were
    /// dropped.
    fn sort(&mut self) -> Option<usize>;
    fn nominal_period(&self) -> Option<f64>;
    fn coverage_in(&self, t0: f64, t1: f64) -> f64;
    fn gaps_in(&self, t0: f64, t1: f64) -> Vec<Gap>;
}

impl<const N: usize> AnyTrack for Track<N> {
    fn times(&self) -> &[f64] {
        &self.t
    }

    fn width(&self) -> usize {
        N
    }

    fn row(&self, i: usize) -> [f64; MAX_WIDTH] {
        std::array::from_fn(|k| if k < N { self.v[i][k] } else { 0.0 })
    }

    fn push_row(&mut self, t: f64, v: [f64; MAX_WIDTH]) {
        self.push(t, std::array::from_fn(|k| v[k]));
    }

    fn drop_before(&mut self, t: f64) {
        Track::drop_before(self, t);
    }

    fn keep_window(&mut self, t0: f64, t1: f64) {
        *self = self.window(t0, t1);
    }

    fn sort(&mut self) -> Option<usize> {
        if self.t.windows(2).all(|w| w[0] < w[1]) {
            return None;
        }
        let mut pairs: Vec<(f64, [f64; N])> =
            self.t.iter().copied().zip(self.v.iter().copied()).collect();
        let before = pairs.len();
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        pairs.dedup_by(|a, b| a.0 == b.0);
        let dropped = before - pairs.len();
        (self.t, self.v) = pairs.into_iter().unzip();
        Some(dropped)
    }

    fn nominal_period(&self) -> Option<f64> {
        Track::nominal_period(self)
    }

    fn coverage_in(&self, t0: f64, t1: f64) -> f64 {
        Track::coverage_in(self, t0, t1)
    }

    fn gaps_in(&self, t0: f64, t1: f64) -> Vec<Gap> {
        Track::gaps_in(self, t0, t1)
    }
}
