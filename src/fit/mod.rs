//! Estimating the constants that cannot be measured (thesis 5.3, appendix U): bounded
//! least-squares minimisation of the net error J (Levenberg–Marquardt) from several starts,
//! with each segment's start fitted alongside, and an interval for each constant from its
//! profile of J or the curvature at the optimum, widened to what the data cannot see.
//!
//! One [`Fitter`] holds a fit's segments, constants, options, current optimum and count of
//! model runs; its phases live in their own files: [`constants`] (what varies), the objective
//! and its least-squares form, the minimisation, the intervals, the [`report`] and the
//! [`saved`] fit; [`select`] cuts a recording into the segments of a fit.
//!
//! # Example
//! ```
//! use skater::compare::Measurement;
//! use skater::fit::{Constant, FitOptions, Intervals, Segment, Trial, fit};
//! use skater::model::Params;
//! use skater::recording::synth::{SynthOptions, synthesize};
//!
//! // One exact synthetic straight with its true leg extension; fit the total resistance.
//! let rec = synthesize(&SynthOptions { straights: 1, noise: false, ..Default::default() })?;
//! let (t0, t1) = rec.straights()[0];
//! let segments = [Segment {
//!     plan: rec.plans[0].clone(),
//!     measurement: Measurement::new(&rec, t0, t1),
//! }];
//! let k1 = [(Constant::K1, Constant::K1.default_bounds())];
//! let options = FitOptions { intervals: Intervals::Curvature, ..FitOptions::default() };
//! let f = fit(&segments, Trial::new(Params { k1: 0.4, ..rec.plans[0].params }), &k1, &options, |_| {})?;
//! assert!((f.trial.params.k1 - rec.plans[0].params.k1).abs() < 1e-3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod constants;
mod intervals;
mod linearised;
mod minimise;
mod objective;
mod options;
pub mod report;
pub mod saved;
pub mod select;
pub mod session;

pub use constants::{Bounded, Constant, Estimate, Fitted, StartOffset, Trial, with_fitted};
pub use intervals::sensitivity;
pub use intervals::{ProfilePoint, Profiles};
pub use objective::objective;
pub use options::{FitOptions, Intervals, Start, Weighting};
pub use report::FitReport;
pub use report::{Power, SegmentReport};
pub use saved::{SAVED_FIT, saved_constants};

use crate::compare::{Comparison, Measurement};
use crate::model::{Run, Schedule, StrokePlan};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

/// A stretch of measurement with its model input: a straight, a stroke, or any window.
#[derive(Clone, Debug)]
pub struct Segment {
    pub plan: StrokePlan,
    pub measurement: Measurement,
}

/// The result of a fit over one or more segments.
#[derive(Clone, Debug)]
pub struct Fit {
    pub trial: Trial,
    /// Each segment's fitted start (zero with [`Start::Measured`]).
    pub starts: Vec<StartOffset>,
    pub estimates: Vec<(Constant, Estimate)>,
    /// J against each fitted constant, the others re-optimised at every point (only with
    /// [`Intervals::Profile`]).
    pub profiles: Profiles,
    pub comparison: Comparison,
    pub runs: Vec<Run>,
    /// Model runs the fit took.
    pub evaluations: usize,
    /// Effective number of independent samples behind the intervals.
    pub effective_samples: f64,
    /// J before and after the optimum moved to a lower J found along the intervals after
    /// the first descent (a flat valley it had left early); `None` where it did not move.
    pub moved: Option<(f64, f64)>,
}

/// Why a fit failed.
#[derive(Debug, thiserror::Error)]
pub enum FitError {
    #[error("the model does not run with the starting constants")]
    Start,
    #[error("bounds of {0}: lower {1} must lie below upper {2}")]
    Bounds(&'static str, f64, f64),
    #[error("nothing measured to compare with")]
    NoMeasurement,
    #[error("{0} belongs to the simulated vertical motion, which the fit's start lacks")]
    NoVerticalMotion(&'static str),
}

/// J given to trials whose model run fails.
const FAILED: f64 = 1e6;

/// A fit in progress: the segments and the constants to fit, the options, the optimum so far
/// (the constants and each segment's start) and how many model runs it took.
pub struct Fitter<'a> {
    segments: &'a [Segment],
    /// Each segment's plan evaluated once ([`Schedule`]), for the runs that keep it.
    schedules: Vec<Option<Arc<Schedule>>>,
    constants: &'a [Bounded],
    options: FitOptions,
    /// The best point so far, at first the start.
    trial: Trial,
    starts: Vec<StartOffset>,
    evaluations: AtomicUsize,
}

impl<'a> Fitter<'a> {
    /// A fit of `constants` within their bounds to `segments` from `start`; bounds must be
    /// finite with the lower below the upper.
    pub fn new(
        segments: &'a [Segment],
        start: Trial,
        constants: &'a [Bounded],
        options: FitOptions,
    ) -> Result<Self, FitError> {
        for (c, (lo, hi)) in constants {
            if !(lo.is_finite() && hi.is_finite()) || lo >= hi {
                return Err(FitError::Bounds(c.name(), *lo, *hi));
            }
            if c.is_vertical() && start.upper_body.is_none() {
                return Err(FitError::NoVerticalMotion(c.name()));
            }
        }
        Ok(Self {
            segments,
            schedules: objective::schedules(segments),
            constants,
            options,
            trial: start,
            starts: vec![StartOffset::default(); segments.len()],
            evaluations: AtomicUsize::new(0),
        })
    }

    /// The same fit on other `segments` (with their `schedules`) from this one's optimum
    /// and `starts` (a segment left out, the model input built again), its runs counted
    /// apart.
    fn on<'b>(
        &self,
        segments: &'b [Segment],
        schedules: Vec<Option<Arc<Schedule>>>,
        starts: Vec<StartOffset>,
    ) -> Fitter<'b>
    where
        'a: 'b,
    {
        Fitter {
            segments,
            schedules,
            constants: self.constants,
            options: self.options,
            trial: self.trial,
            starts,
            evaluations: AtomicUsize::new(0),
        }
    }

    /// Model runs so far.
    pub fn evaluations(&self) -> usize {
        self.evaluations.load(Ordering::Relaxed)
    }

    fn count(&self, runs: usize) {
        self.evaluations.fetch_add(runs, Ordering::Relaxed);
    }

    /// J (or χ², per the weighting) of `trial` with the segments started at `starts`.
    fn objective(
        &self,
        trial: &Trial,
        starts: &[StartOffset],
    ) -> (f64, Option<(Vec<Run>, Comparison)>) {
        objective::objective_at(
            self.segments,
            &self.schedules,
            (trial, starts),
            self.options.weighting,
        )
    }

    /// Fits the constants from `options.starts` starting points and finds a 95 % interval
    /// for each: where J stays below `J_min (1 + 3.84 / N_eff)` (a profile interval when J is
    /// a normalised sum of squares of `N_eff` independent errors), from the curvature of J
    /// or from profiles ([`Intervals`]), widened to the leave-one-segment-out spread where
    /// there are three segments or more. A constant whose interval spans its whole range is
    /// not identifiable from these data. `progress` hears of each finished start.
    pub fn fit(&mut self, progress: impl Fn(usize) + Sync) -> Result<Fit, FitError> {
        let (_, first) = self.objective(&self.trial, &self.starts);
        let (_, comparison0) = first.ok_or(FitError::Start)?;
        if comparison0.samples.iter().all(|&n| n == 0) {
            return Err(FitError::NoMeasurement);
        }
        self.evaluations.store(1, Ordering::Relaxed);
        let (_, trial, starts) = self.minimise(
            (self.trial, &self.starts),
            self.constants,
            &self.options,
            &progress,
        );
        (self.trial, self.starts) = (trial, starts);
        let profiles = match self.options.intervals {
            Intervals::Profile => self.profile(),
            Intervals::Curvature => Vec::new(),
        };
        let (mut moved, mut moves) = (None, 0);
        // The Gauss–Newton model at the last optimum: its curvature and, after the loop, the
        // leave-one-out steps come from its one Jacobian.
        let (runs, comparison, ranges, effective_samples, linearised) = loop {
            let (j_min, result) = self.objective(&self.trial, &self.starts);
            let (runs, comparison) = result.ok_or(FitError::Start)?;
            let effective_samples = intervals::effective_samples(self.segments, &runs);
            let threshold = j_min * (1.0 + 3.84 / effective_samples.max(1.0));
            // One curvature at the optimum serves its intervals and their valley check.
            let linearised = match self.options.intervals {
                Intervals::Profile => None,
                Intervals::Curvature => self.linearised(),
            };
            let curvature = (linearised.as_ref()).and_then(|l| l.quadratic(None).map(|(_, h)| h));
            let ranges: Vec<(f64, f64)> = match self.options.intervals {
                Intervals::Profile => (profiles.iter().zip(self.constants))
                    .map(|((c, points), (_, bounds))| {
                        intervals::interval(points, self.trial.get(*c), (j_min, threshold), *bounds)
                    })
                    .collect(),
                Intervals::Curvature => {
                    self.curvature_intervals(curvature.as_ref(), threshold - j_min)
                }
            };
            // The curvature's point estimate is checked along its intervals, as the
            // profiles check theirs; a lower J found there becomes the optimum.
            let again = (curvature.as_ref())
                .filter(|_| moves < intervals::VALLEY_MOVES)
                .and_then(|h| self.valley_check(h, j_min, &ranges));
            match again {
                Some((before, after)) => {
                    moves += 1;
                    let first = moved.map_or(before, |(first, _)| first);
                    moved = Some((first, after));
                }
                None => break (runs, comparison, ranges, effective_samples, linearised),
            }
        };
        let spreads = self.leave_one_out(linearised);
        let estimates = (self.constants.iter().zip(ranges).zip(spreads))
            .map(|(((c, bounds), (lo, hi)), spread)| {
                let estimate = Estimate {
                    value: self.trial.get(*c),
                    lo,
                    hi,
                    identifiable: true,
                };
                (*c, estimate.widened(spread, *bounds))
            })
            .collect();
        Ok(Fit {
            trial: self.trial,
            starts: self.starts.clone(),
            estimates,
            profiles,
            comparison,
            runs,
            evaluations: self.evaluations(),
            effective_samples,
            moved,
        })
    }
}

/// Fits `constants` within their bounds to `segments` from `start`: [`Fitter::fit`] in one
/// call.
pub fn fit(
    segments: &[Segment],
    start: Trial,
    constants: &[Bounded],
    options: &FitOptions,
    progress: impl Fn(usize) + Sync,
) -> Result<Fit, FitError> {
    Fitter::new(segments, start, constants, *options)?.fit(progress)
}

/// Segments whose plans start where `starts` say.
pub fn started(segments: &[Segment], starts: &[StartOffset]) -> Vec<Segment> {
    segments
        .iter()
        .zip(
            starts
                .iter()
                .copied()
                .chain(std::iter::repeat(StartOffset::default())),
        )
        .map(|(s, offset)| Segment {
            plan: offset.apply(s.plan.clone()),
            measurement: s.measurement.clone(),
        })
        .collect()
}
