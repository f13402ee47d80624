//! What a fit covers: a recording cut into segments (straights, strokes or the whole
//! session) with their model input built from the measurement (appendix T), and the
//! replicates of that input for honest intervals.

use super::Segment;
use crate::compare::{Measurement, Positions};
use crate::model::{Params, StrokePlan};
use crate::model_input::{
    InputError, InputOptions, Stance, noise_again, session_input, straights, stroke_plans,
};
use crate::recording::Recording;
use rayon::prelude::*;
use std::collections::{BTreeMap, BTreeSet};
use std::ops::Range;

/// Which part of a recording the fits cover.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scope {
    /// Each straight alone, one fit per straight.
    EachStraight,
    /// One straight.
    Straight(usize),
    /// All straights in one fit (their laps' different speeds separate k1 from μ).
    Joint,
    /// One stroke (numbered over the session), from the measured state at its start.
    Stroke(usize),
    /// All strokes in one fit, each from the measured state at its start (appendix U).
    Strokes,
}

/// One fit to run.
#[derive(Clone, Debug)]
pub struct Job {
    /// `straight`, `stroke`, `strokes` or `session`, as the report names it.
    pub kind: &'static str,
    /// The straight's or stroke's number (0 for the whole session).
    pub index: usize,
    pub segments: Vec<Segment>,
    /// The straights the segments are, for their input replicates (none for strokes: their
    /// plans start from the measured state of each stroke).
    pub straights: Vec<usize>,
}

/// Every straight with model input as a segment (by straight index), and the straights left
/// out for want of it, with why.
#[derive(Debug)]
pub struct StraightSegments {
    pub segments: Vec<(usize, Segment)>,
    pub left_out: Vec<(usize, InputError)>,
}

/// The fits a scope asks for, and the straights left out for want of model input.
#[derive(Debug)]
pub struct Selection {
    pub jobs: Vec<Job>,
    pub left_out: Vec<(usize, InputError)>,
}

/// Why nothing can be fitted.
#[derive(Debug, thiserror::Error)]
pub enum SelectError {
    #[error("--straight {}: that straight has no model input ({count} straights have one)", index + 1)]
    NoStraight { index: usize, count: usize },
    #[error("{} with model input", crate::numbering::out_of_range_as("--stroke", "stroke", index + 1, *count))]
    NoStroke { index: usize, count: usize },
    #[error("nothing to fit (no straight with model input)")]
    Nothing,
}

/// Model input and measurement of every straight of `rec` with input built from the
/// measurement (the session at once, [`session_input`]) and constants `params`, compared
/// with the body track from `positions`; the straights without input are left out, with why.
pub fn straight_segments(
    rec: &Recording,
    params: Params,
    positions: Positions,
    stance: Stance,
) -> StraightSegments {
    let spans = straights(rec);
    let inputs = session_input(rec, &spans, &InputOptions::new(params).with_stance(stance));
    let mut segments = Vec::new();
    let mut left_out = Vec::new();
    for (k, ((t0, t1), input)) in spans.into_iter().zip(inputs).enumerate() {
        match input {
            Ok(input) => segments.push((
                k,
                Segment {
                    plan: input.plan,
                    measurement: Measurement::with_positions(rec, t0, t1, positions),
                },
            )),
            Err(e) => left_out.push((k, e)),
        }
    }
    StraightSegments { segments, left_out }
}

/// The fits that `scope` asks for on `rec`, with model input built with `params`.
pub fn select(
    rec: &Recording,
    scope: Scope,
    params: Params,
    positions: Positions,
    stance: Stance,
) -> Result<Selection, SelectError> {
    let StraightSegments {
        segments: all,
        left_out,
    } = straight_segments(rec, params, positions, stance);
    let stroke_segments = || -> Vec<Segment> {
        (all.iter())
            .flat_map(|(_, s)| stroke_plans(rec, &s.plan))
            .map(|plan| stroke_segment(rec, plan, positions))
            .collect()
    };
    let jobs = match scope {
        Scope::Strokes => vec![Job {
            kind: "strokes",
            index: 0,
            segments: stroke_segments(),
            straights: Vec::new(),
        }],
        Scope::Stroke(index) => {
            let mut strokes = stroke_segments();
            let count = strokes.len();
            if index >= count {
                return Err(SelectError::NoStroke { index, count });
            }
            vec![Job {
                kind: "stroke",
                index,
                segments: vec![strokes.swap_remove(index)],
                straights: Vec::new(),
            }]
        }
        Scope::Straight(index) => {
            let count = all.len();
            let (_, segment) = (all.into_iter().find(|(k, _)| *k == index))
                .ok_or(SelectError::NoStraight { index, count })?;
            vec![Job {
                kind: "straight",
                index,
                segments: vec![segment],
                straights: vec![index],
            }]
        }
        Scope::Joint => {
            let (straights, segments) = all.into_iter().unzip();
            vec![Job {
                kind: "session",
                index: 0,
                segments,
                straights,
            }]
        }
        Scope::EachStraight => (all.into_iter())
            .map(|(k, segment)| Job {
                kind: "straight",
                index: k,
                segments: vec![segment],
                straights: vec![k],
            })
            .collect(),
    };
    if jobs.is_empty() || jobs.iter().any(|job| job.segments.is_empty()) {
        return Err(SelectError::Nothing);
    }
    Ok(Selection { jobs, left_out })
}

/// A stroke's plan with the measurement over its span.
fn stroke_segment(rec: &Recording, plan: StrokePlan, positions: Positions) -> Segment {
    let measurement =
        Measurement::with_positions(rec, plan.t_start(), plan.t_end() - 1e-6, positions);
    Segment { plan, measurement }
}

/// Replicates of the model input of the straights `wanted` (by straight index), one per
/// seed: built again from the recording with its iGPS noise added once more
/// ([`noise_again`]); none where no straight is wanted.
pub fn input_replicates(
    rec: &Recording,
    (params, stance): (Params, Stance),
    seeds: Range<u64>,
    wanted: &BTreeSet<usize>,
) -> Vec<BTreeMap<usize, StrokePlan>> {
    if wanted.is_empty() {
        return Vec::new();
    }
    let spans = straights(rec);
    seeds
        .into_par_iter()
        .map(|seed| {
            let again = noise_again(rec, seed);
            let inputs = session_input(
                &again,
                &spans,
                &InputOptions::new(params).with_stance(stance),
            );
            (inputs.into_iter().enumerate())
                .filter(|(k, _)| wanted.contains(k))
                .filter_map(|(k, input)| Some((k, input.ok()?.plan)))
                .collect()
        })
        .collect()
}

impl Job {
    /// This job's plans in each of `replicates` (those that have a plan for every one of its
    /// straights).
    pub fn replicates(&self, replicates: &[BTreeMap<usize, StrokePlan>]) -> Vec<Vec<StrokePlan>> {
        (replicates.iter())
            .filter_map(|plans| {
                (self.straights.iter())
                    .map(|k| plans.get(k).cloned())
                    .collect()
            })
            .collect()
    }
}
