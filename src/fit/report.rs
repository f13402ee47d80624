//! The `skater-fit/1` report: per fitted segment its constants with intervals, the
//! residuals R_j (Tables 19–23), J and the power of the fitted run (Table 24).

use super::constants::{Constant, Estimate};
use super::{Fit, FitOptions, Intervals, Weighting};
use crate::model::Run;
pub use crate::provenance::InputFile;
use crate::provenance::Program;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The `format` tag of a fit report.
pub const FORMAT: &str = "skater-fit/1";

/// A fit report: what `skater fit --json` writes and `--save` attaches.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FitReport {
    pub format: String,
    /// The program that wrote the report.
    #[serde(default)]
    pub program: Program,
    /// The unit of each quantity, by key ([`crate::provenance::FIT_UNITS`]).
    #[serde(default)]
    pub units: BTreeMap<String, String>,
    /// The recording fitted.
    #[serde(default)]
    pub input: Option<InputFile>,
    /// Everything that changes the result.
    #[serde(default)]
    pub options: Option<ReportedOptions>,
    /// The point the model's B was taken from, in words (`--body`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body_point: Option<String>,
    pub segments: Vec<SegmentReport>,
}

/// The options of a fit as its report states them.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ReportedOptions {
    /// What was fitted: `each straight`, `straight 2`, `joint`, `stroke 3`, `strokes`.
    pub scope: String,
    /// The fitted constants with their bounds.
    pub constants: BTreeMap<String, (f64, f64)>,
    pub starts: usize,
    pub weighting: Weighting,
    pub intervals: Intervals,
    pub start: super::Start,
    pub input_replicates: usize,
    /// `tracked` (motion capture, else iGPS) or `lpm`.
    pub positions: String,
    /// The simulated vertical motion in place of the measured height, where used.
    pub upper_body: Option<crate::model::SimulatedUpperBody>,
    /// The constants the fit started from.
    pub start_params: crate::model::Params,
}

impl FitReport {
    /// A report of `segments`, without provenance.
    pub fn new(segments: Vec<SegmentReport>) -> Self {
        Self {
            format: FORMAT.into(),
            program: Program::this(),
            units: (crate::provenance::FIT_UNITS.iter().copied())
                .chain(Constant::ALL.map(|c| (c.name(), c.unit())))
                .map(|(k, u)| (k.to_owned(), u.to_owned()))
                .collect(),
            input: None,
            options: None,
            body_point: None,
            segments,
        }
    }

    /// Pretty JSON, keys in alphabetical order, every number as computed (what the
    /// recording keeps, so that a saved fit reads back to the same constants).
    pub fn to_json(&self) -> String {
        let value = serde_json::to_value(self).expect("reports serialize");
        serde_json::to_string_pretty(&value).expect("values serialize")
    }

    /// [`FitReport::to_json`] for a reader: times on the clock's nanoseconds and other
    /// numbers to 15 significant digits ([`crate::provenance::tidy_by_unit`]).
    pub fn to_json_for_readers(&self) -> String {
        let mut value = serde_json::to_value(self).expect("reports serialize");
        crate::provenance::tidy_by_unit(&mut value, crate::provenance::FIT_UNITS);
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
    pub constants: BTreeMap<String, ConstantReport>,
    pub residuals: crate::compare::Residuals,
    /// Residuals as percentages as Table 23 defines them: x_B of the stroke width (the
    /// measured lateral range), y_B of the distance covered, the velocities and f_n of their
    /// mean magnitude.
    pub residuals_percent: crate::compare::Residuals,
    /// Net error J (5.2.2).
    #[serde(rename = "J")]
    pub j: f64,
    /// Precision-weighted error χ²: about 1 where the model explains the data to their noise.
    pub chi2: f64,
    pub weighting: Weighting,
    pub intervals: Intervals,
    pub power: Power,
    pub evaluations: usize,
    /// J before and after the optimum moved to a lower J found along its intervals after
    /// the first descent (a flat valley the descent left early); absent where it did not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moved: Option<(f64, f64)>,
}

impl SegmentReport {
    /// What a person reads for the segment: `straight 2`, `stroke 5` (counted from 1, as
    /// everywhere a person reads them), `session`.
    pub fn name(&self) -> String {
        match self.kind.as_str() {
            "straight" | "stroke" => {
                format!("{} {}", self.kind, crate::numbering::number(self.index))
            }
            other => other.to_owned(),
        }
    }
}

/// A fitted constant in a report: its estimate and unit.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ConstantReport {
    pub value: f64,
    pub lo: f64,
    pub hi: f64,
    pub identifiable: bool,
    /// `-` for a pure number.
    #[serde(default)]
    pub unit: String,
}

impl ConstantReport {
    fn of(c: Constant, e: &Estimate) -> Self {
        Self {
            value: e.value,
            lo: e.lo,
            hi: e.hi,
            identifiable: e.identifiable,
            unit: c.unit().into(),
        }
    }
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
                .map(|(c, e)| (c.name().to_owned(), ConstantReport::of(*c, e)))
                .collect(),
            residuals: self.comparison.residuals,
            residuals_percent: self.comparison.percent,
            j: self.comparison.j,
            chi2: self.comparison.chi2,
            weighting: options.weighting,
            intervals: options.intervals,
            power: Power::of(&self.runs),
            evaluations: self.evaluations,
            moved: self.moved,
        }
    }
}
