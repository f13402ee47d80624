//! A whole fit of a recording, as `skater fit` and the app run it: the segments a scope asks
//! for, the model input's replicates, each job fitted (the jobs on the cores at once) and
//! widened to what the data cannot see, and the `skater-fit/1` report with its provenance.

use super::report::{FitReport, InputFile, ReportedOptions};
use super::select::{Job, Scope, SelectError, input_replicates, select};
use super::{
    Bounded, Constant, Fit, FitError, FitOptions, Fitter, Profiles, Trial, sensitivity, started,
};
use crate::compare::Positions;
use crate::model::{Run, SimulatedUpperBody};
use crate::model_input::{InputError, Stance};
use crate::recording::Recording;
use rayon::prelude::*;
use std::collections::BTreeSet;
use std::path::Path;

/// What to fit and how.
#[derive(Clone, Debug)]
pub struct FitRequest {
    /// Which part of the recording (default: each straight).
    pub scope: Scope,
    /// The constants to fit with their bounds (default α, k1, μ in their default bounds).
    pub constants: Vec<Bounded>,
    pub options: FitOptions,
    /// Replicates of the model input built again with the measurement's noise added once
    /// more, whose refits widen the intervals (default 8; 0: none).
    pub input_replicates: usize,
    /// The body positions compared with (default: motion capture, else iGPS).
    pub positions: Positions,
    /// The simulated vertical motion (5.2.3) in place of the measured height, where wanted
    /// (needed to fit its phase and period).
    pub upper_body: Option<SimulatedUpperBody>,
    /// Also the sensitivity curves (fig. 40) of each job.
    pub sensitivity: bool,
    /// The model input's switch rule and double stance (default: crossover, single stance).
    pub stance: Stance,
}

impl Default for FitRequest {
    fn default() -> Self {
        Self {
            scope: Scope::EachStraight,
            constants: Constant::MODEL
                .iter()
                .map(|c| (*c, c.default_bounds()))
                .collect(),
            options: FitOptions::default(),
            input_replicates: 8,
            positions: Positions::Tracked,
            upper_body: None,
            sensitivity: false,
            stance: Stance::default(),
        }
    }
}

/// One job's outcome.
#[derive(Clone, Debug)]
pub struct JobFit {
    pub kind: &'static str,
    pub index: usize,
    pub fit: Fit,
    /// Fig. 40's curves, where asked for.
    pub sensitivity: Option<Profiles>,
}

/// A recording fitted.
#[derive(Debug)]
pub struct RecordingFit {
    pub jobs: Vec<JobFit>,
    /// Straights left out for want of model input, with why.
    pub left_out: Vec<(usize, InputError)>,
    /// The `skater-fit/1` report.
    pub report: FitReport,
}

impl RecordingFit {
    /// The fitted runs of every job, in order.
    pub fn runs(&self) -> Vec<Run> {
        self.jobs.iter().flat_map(|j| j.fit.runs.clone()).collect()
    }
}

/// Why a recording could not be fitted.
#[derive(Debug, thiserror::Error)]
pub enum RecordingFitError {
    #[error(transparent)]
    Select(#[from] SelectError),
    #[error("{kind} {index}: {source}")]
    Job {
        kind: &'static str,
        index: usize,
        source: FitError,
    },
}

impl FitRequest {
    /// How many descents the fit's progress counts: one per start of each job.
    pub fn steps(&self, jobs: usize) -> usize {
        jobs * self.options.starts.max(1)
    }
}

/// Fits `recording` (read from `path`, for the report's provenance) as `request` says;
/// `progress` hears of each finished start.
pub fn fit_recording(
    recording: &Recording,
    path: Option<&Path>,
    request: &FitRequest,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<RecordingFit, RecordingFitError> {
    let params = recording.meta.params();
    let selection = select(
        recording,
        request.scope,
        params,
        request.positions,
        request.stance,
    )?;
    let jobs = selection.jobs;
    let start = start_trial(request, &jobs, params);
    let wanted: BTreeSet<usize> = (jobs.iter())
        .flat_map(|job| job.straights.iter().copied())
        .collect();
    let seeds = 0..request.input_replicates as u64;
    let again = input_replicates(recording, (params, request.stance), seeds, &wanted);
    let fitted = jobs
        .par_iter()
        .map(|job| {
            let failed = |source| RecordingFitError::Job {
                kind: job.kind,
                index: job.index,
                source,
            };
            let constants = &request.constants;
            let mut fitter =
                Fitter::new(&job.segments, start, constants, request.options).map_err(failed)?;
            let mut fit = fitter.fit(progress).map_err(failed)?;
            fitter.widen_to_input_spread(&mut fit, &job.replicates(&again));
            let sensitivity = request.sensitivity.then(|| {
                let segments = started(&job.segments, &fit.starts);
                sensitivity(&segments, &fit.trial, constants, request.options.weighting)
            });
            Ok(JobFit {
                kind: job.kind,
                index: job.index,
                fit,
                sensitivity,
            })
        })
        .collect::<Result<Vec<JobFit>, RecordingFitError>>()?;
    let segments = (fitted.iter())
        .map(|j| j.fit.report(j.kind, j.index, &request.options))
        .collect();
    let report = FitReport {
        input: path.and_then(InputFile::of),
        options: Some(request.reported(&start)),
        ..FitReport::new(segments)
    };
    Ok(RecordingFit {
        jobs: fitted,
        left_out: selection.left_out,
        report,
    })
}

/// Where the fit starts: the recording's constants, and the simulated vertical motion where
/// asked, its fitted period from the strokes' mean duration.
fn start_trial(request: &FitRequest, jobs: &[Job], params: crate::model::Params) -> Trial {
    let mut start = Trial {
        upper_body: request.upper_body,
        ..Trial::new(params)
    };
    if let Some(motion) = &mut start.upper_body
        && request
            .constants
            .iter()
            .any(|(c, _)| *c == Constant::Period)
    {
        let durations: Vec<f64> = (jobs.iter().flat_map(|j| &j.segments))
            .flat_map(|s| s.plan.strokes.iter().map(|k| k.duration))
            .collect();
        motion.period = Some(durations.iter().sum::<f64>() / durations.len().max(1) as f64);
    }
    start
}

impl FitRequest {
    /// The request as the report states it.
    fn reported(&self, start: &Trial) -> ReportedOptions {
        ReportedOptions {
            scope: match self.scope {
                Scope::EachStraight => "each straight".into(),
                Scope::Straight(k) => format!("straight {k}"),
                Scope::Joint => "joint".into(),
                Scope::Stroke(k) => format!("stroke {k}"),
                Scope::Strokes => "strokes".into(),
            },
            constants: (self.constants.iter())
                .map(|(c, b)| (c.name().to_owned(), *b))
                .collect(),
            starts: self.options.starts,
            weighting: self.options.weighting,
            intervals: self.options.intervals,
            start: self.options.start,
            input_replicates: self.input_replicates,
            positions: match self.positions {
                Positions::Tracked => "tracked".into(),
                Positions::Lpm => "lpm".into(),
            },
            upper_body: start.upper_body,
            start_params: start.params,
        }
    }
}
