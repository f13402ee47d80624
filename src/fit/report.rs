//! The `skater-fit/1` report: per fitted segment its constants with intervals, the
//! residuals R_j (Tables 19–23), J and the power of the fitted run (Table 24).

use super::constants::Estimate;
use super::{Fit, FitOptions, Intervals, Weighting};
use crate::model::Run;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The `format` tag of a fit report.
pub const FORMAT: &str = "skater-fit/1";

/// A fit report: what `skater fit --json` writes and `--save` attaches.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FitReport {
    pub format: String,
    pub segments: Vec<SegmentReport>,
}

impl FitReport {
    pub fn new(segments: Vec<SegmentReport>) -> Self {
        Self {
            format: FORMAT.into(),
            segments,
        }
    }

    /// Pretty JSON, keys in alphabetical order.
    pub fn to_json(&self) -> String {
        let value = serde_json::to_value(self).expect("reports serialize");
        serde_json::to_string_pretty(&value).expect("values serialize")
    }
}

/// One fitted segment as the `skater-fit/1` report gives it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SegmentReport {
    /// `straight`, `stroke` or `session` (several straights fitted together).
    pub kind: String,
    pub index: usize,
    pub t0: f64,
    pub t1: f64,
    pub strokes: usize,
    /// Only the fitted constants.
    pub constants: BTreeMap<String, Estimate>,
    pub residuals: crate::compare::Residuals,
    /// Residuals as percentages of the measured ranges (means for f_n), Table 23.
    pub residuals_percent: crate::compare::Residuals,
    #[serde(rename = "J")]
    pub j: f64,
    pub chi2: f64,
    pub weighting: Weighting,
    pub intervals: Intervals,
    pub power: Power,
    pub evaluations: usize,
}

/// Mean powers of the fitted run (5.5.3, Table 24) and their x/y/z split (5.5.4, fig. 43).
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct Power {
    pub p_h: f64,
    pub p_h_abs: f64,
    pub p_w: f64,
    pub split: crate::model::summary::PowerSplit,
}

impl Power {
    /// Sample-weighted means over `runs`.
    pub fn of(runs: &[Run]) -> Self {
        let n: usize = runs.iter().map(|r| r.samples.len()).sum();
        let summaries: Vec<crate::model::Summary> =
            runs.iter().map(crate::model::Summary::of).collect();
        let mean = |f: fn(&crate::model::Summary) -> f64| {
            summaries
                .iter()
                .zip(runs)
                .map(|(s, r)| f(s) * r.samples.len() as f64)
                .sum::<f64>()
                / n.max(1) as f64
        };
        Self {
            p_h: mean(|s| s.mean_p_h),
            p_h_abs: mean(|s| s.mean_p_h_abs),
            p_w: mean(|s| s.mean_p_w),
            split: crate::model::summary::PowerSplit {
                x: mean(|s| s.power_split.x),
                y: mean(|s| s.power_split.y),
                z: mean(|s| s.power_split.z),
            },
        }
    }
}

impl Fit {
    /// The report of this fit for a segment of `kind` number `index`.
    pub fn report(&self, kind: &'static str, index: usize, options: &FitOptions) -> SegmentReport {
        let t0 = self
            .runs
            .iter()
            .filter_map(|r| r.samples.first())
            .map(|s| s.t)
            .fold(f64::INFINITY, f64::min);
        let t1 = self
            .runs
            .iter()
            .filter_map(|r| r.samples.last())
            .map(|s| s.t)
            .fold(f64::NEG_INFINITY, f64::max);
        SegmentReport {
            kind: kind.to_owned(),
            index,
            t0,
            t1,
            strokes: self.runs.iter().map(|r| r.strokes.len()).sum(),
            constants: (self.estimates.iter())
                .map(|(c, e)| (c.name().to_owned(), *e))
                .collect(),
            residuals: self.comparison.residuals,
            residuals_percent: self.comparison.percent,
            j: self.comparison.j,
            chi2: self.comparison.chi2,
            weighting: options.weighting,
            intervals: options.intervals,
            power: Power::of(&self.runs),
            evaluations: self.evaluations,
        }
    }
}
