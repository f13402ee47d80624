//! The objective: J (or its precision-weighted form) of one trial over all segments, and the
//! same as a sum of squares of residuals for Levenberg–Marquardt.

use super::constants::{Bounded, Constant, StartOffset, Trial};
use super::{FAILED, Fitter, Segment, Weighting};
use crate::compare::{Comparison, Pairs, PerVariable, WEIGHTS};
use crate::model::sensitivity::{DIRECTIONS, Direction};
use crate::model::{Run, Schedule, SimulationError, simulate};
use levenberg_marquardt::LeastSquaresProblem;
use nalgebra::storage::Owned;
use nalgebra::{DMatrix, DVector, Dyn};
use rayon::prelude::*;
use std::sync::Arc;

/// Forward-difference steps of the Jacobian: in the bounds-mapped coordinate of a constant
/// [rad], and for the start offsets [m, m/s].
const CONSTANT_STEP: f64 = 1e-4;
const START_STEP: f64 = 1e-4;

/// The minimised error of one trial over all segments (their pairs pooled), with the runs;
/// `FAILED` where the model does not run.
pub fn objective(
    segments: &[Segment],
    trial: &Trial,
    weighting: Weighting,
) -> (f64, Option<(Vec<Run>, Comparison)>) {
    let schedules = schedules(segments);
    let starts = vec![StartOffset::default(); segments.len()];
    objective_at(segments, &schedules, (trial, &starts), weighting)
}

/// Each segment's schedule ([`Schedule`]: its plan evaluated once for all runs); `None`
/// where the plan is not valid.
pub(super) fn schedules(segments: &[Segment]) -> Vec<Option<Arc<Schedule>>> {
    (segments.iter())
        .map(|s| Schedule::new(&s.plan).ok().map(Arc::new))
        .collect()
}

/// [`objective`] of `trial` with each segment started where `starts` say, through the
/// segments' `schedules`.
pub(super) fn objective_at(
    segments: &[Segment],
    schedules: &[Option<Arc<Schedule>>],
    (trial, starts): (&Trial, &[StartOffset]),
    weighting: Weighting,
) -> (f64, Option<(Vec<Run>, Comparison)>) {
    let (pairs, runs) = pooled_pairs(segments, schedules, (trial, starts));
    let Some(runs) = runs.into_iter().collect::<Option<Vec<Run>>>() else {
        return (FAILED, None);
    };
    let c = pairs.score(&WEIGHTS, &pooled_noise(segments));
    let value = match weighting {
        Weighting::Equal => c.j,
        Weighting::Precision => c.chi2,
    };
    if value.is_finite() {
        (value, Some((runs, c)))
    } else {
        (FAILED, None)
    }
}

/// Segment `segment` run with `trial` from its start moved by `start`: through its
/// `schedule` where the trial keeps the plan's own vertical motion, else simulated anew.
pub(super) fn run_segment(
    segment: &Segment,
    schedule: Option<&Schedule>,
    trial: &Trial,
    start: &StartOffset,
) -> Result<Run, SimulationError> {
    match (schedule, trial.upper_body) {
        (Some(schedule), None) => {
            schedule.run(&trial.params, &start.apply_initial(segment.plan.initial))
        }
        _ => simulate(&start.apply(trial.plan(&segment.plan))),
    }
}

/// Each segment run with the trial (`None` where the model does not run) and the pairs of all
/// that ran, pooled.
fn pooled_pairs(
    segments: &[Segment],
    schedules: &[Option<Arc<Schedule>>],
    (trial, starts): (&Trial, &[StartOffset]),
) -> (Pairs, Vec<Option<Run>>) {
    let mut pairs = Pairs::default();
    let runs = (segments.iter().zip(schedules).zip(starts))
        .map(|((s, schedule), start)| {
            let run = run_segment(s, schedule.as_deref(), trial, start).ok()?;
            let p = s.measurement.pairs(&run, trial.shift);
            for (all, part) in pairs.values.iter_mut().zip(p.values) {
                all.extend(part);
            }
            Some(run)
        })
        .collect();
    (pairs, runs)
}

/// Per segment, the rows of its residuals that have a model value in `runs` (the segments
/// run at `base`; see [`Problem::kept`]); `None` where a free constant can move which rows
/// those are, or a run failed.
fn kept_rows(
    segments: &[Segment],
    runs: &[Option<Run>],
    base: &Trial,
    free: &[Bounded],
) -> Option<Vec<Vec<bool>>> {
    let fixed_timing =
        (free.iter()).all(|(c, _)| matches!(c, Constant::Alpha | Constant::K1 | Constant::Mu));
    if !fixed_timing || base.upper_body.is_some() {
        return None;
    }
    (segments.iter().zip(runs))
        .map(|(s, run)| Some(s.measurement.paired_rows(run.as_ref()?, base.shift)))
        .collect()
}

/// The segments' noise levels, averaged.
fn pooled_noise(segments: &[Segment]) -> PerVariable<f64> {
    let mut noise = [0.0; 5];
    for s in segments {
        for (n, sigma) in noise.iter_mut().zip(s.measurement.noise) {
            *n += sigma / segments.len() as f64;
        }
    }
    noise
}

/// J as a sum of squares for Levenberg–Marquardt: the residuals of all segments (scaled so
/// that their squares sum to J at the start, see [`Pairs::residual_scales`]) as functions of
/// the free constants and, with [`Start::Fitted`], three start offsets per segment.
///
/// A constant lives in `x = asin(2 (c - lo)/(hi - lo) - 1)`, so that any `x` maps into its
/// bounds (the usual transformation for bounded least squares, as in MINUIT).
pub(super) struct Problem<'a> {
    fitter: &'a Fitter<'a>,
    base: Trial,
    free: &'a [Bounded],
    fit_start: bool,
    scales: PerVariable<f64>,
    pub(super) x: DVector<f64>,
    rows: Vec<Vec<f64>>,
    /// Per segment, the rows kept: those with a model value. Which rows have one depends on
    /// the plans' stroke timing only, so where no free constant moves it (the force time
    /// shift) the rows that are always zero are left out of the least-squares problem.
    kept: Option<Vec<Vec<bool>>>,
}

impl<'a> Problem<'a> {
    /// The problem of fitting `free` from `base` over `fitter`'s segments, the residuals
    /// scaled as the base trial's pairs (from the plans' own starts) say.
    pub(super) fn new(
        fitter: &'a Fitter<'a>,
        base: Trial,
        free: &'a [Bounded],
        weighting: Weighting,
        fit_start: bool,
    ) -> Self {
        let segments = fitter.segments;
        let starts = vec![StartOffset::default(); segments.len()];
        let (pairs, runs) = pooled_pairs(segments, &fitter.schedules, (&base, &starts));
        let scales = pairs.residual_scales(
            &WEIGHTS,
            &pooled_noise(segments),
            weighting == Weighting::Precision,
        );
        Self {
            fitter,
            base,
            free,
            fit_start,
            scales,
            x: DVector::zeros(0),
            rows: Vec::new(),
            kept: kept_rows(segments, &runs, &base, free),
        }
    }

    /// The same problem over `free` only, from `base` (the residuals scaled alike).
    pub(super) fn narrowed<'b>(&self, base: Trial, free: &'b [Bounded]) -> Problem<'b>
    where
        'a: 'b,
    {
        Problem {
            fitter: self.fitter,
            base,
            free,
            fit_start: self.fit_start,
            scales: self.scales,
            x: DVector::zeros(0),
            rows: Vec::new(),
            kept: self.kept.clone(),
        }
    }

    /// The constants the problem varies.
    pub(super) fn free(&self) -> &[Bounded] {
        self.free
    }

    /// This problem set at `trial` with the segments started at `starts`.
    pub(super) fn at(mut self, trial: &Trial, starts: &[StartOffset]) -> Self {
        let x = self.encode(trial, starts);
        self.set_params(&x);
        self
    }

    pub(super) fn encode(&self, trial: &Trial, starts: &[StartOffset]) -> DVector<f64> {
        let mut x: Vec<f64> = self
            .free
            .iter()
            .map(|(c, (lo, hi))| {
                let inside = 1e-3 * (hi - lo);
                let v = trial.get(*c).clamp(lo + inside, hi - inside);
                (2.0 * (v - lo) / (hi - lo) - 1.0).asin()
            })
            .collect();
        if self.fit_start {
            for s in starts {
                x.extend([s.x, s.y, s.speed]);
            }
        }
        DVector::from_vec(x)
    }

    pub(super) fn decode(&self, x: &DVector<f64>) -> (Trial, Vec<StartOffset>) {
        let mut trial = self.base;
        for ((c, (lo, hi)), xi) in self.free.iter().zip(x.iter()) {
            trial.set(*c, lo + (hi - lo) * 0.5 * (1.0 + xi.sin()));
        }
        let n = self.free.len();
        let starts = (0..self.fitter.segments.len())
            .map(|k| {
                if self.fit_start {
                    let o = n + 3 * k;
                    StartOffset {
                        x: x[o],
                        y: x[o + 1],
                        speed: x[o + 2],
                    }
                } else {
                    StartOffset::default()
                }
            })
            .collect();
        (trial, starts)
    }

    /// The scaled residuals of segment `k`; a run that fails gives rows whose squares sum
    /// to `FAILED`.
    fn segment_rows(&self, k: usize, trial: &Trial, start: &StartOffset) -> Vec<f64> {
        self.fitter.count(1);
        let s = &self.fitter.segments[k];
        let mut out = Vec::new();
        match run_segment(s, self.fitter.schedules[k].as_deref(), trial, start) {
            Ok(run) => s
                .measurement
                .weighted_residuals(&run, trial.shift, &self.scales, &mut out),
            Err(_) => {
                s.measurement.weighted_residuals(
                    &Run {
                        samples: Vec::new(),
                        strokes: Vec::new(),
                        second: Vec::new(),
                    },
                    0.0,
                    &self.scales,
                    &mut out,
                );
                self.keep_rows(k, &mut out);
                let fill = (FAILED / out.len().max(1) as f64).sqrt();
                out.iter_mut().for_each(|r| *r = fill);
                return out;
            }
        }
        self.keep_rows(k, &mut out);
        out
    }

    /// How many residual rows each segment has, in order (after [`Problem::set_params`]).
    pub(super) fn rows_per_segment(&self) -> Vec<usize> {
        self.rows.iter().map(Vec::len).collect()
    }

    /// Leaves out of segment `k`'s `rows` those that never have a model value.
    fn keep_rows<T>(&self, k: usize, rows: &mut Vec<T>) {
        if let Some(kept) = self.kept.as_ref().and_then(|kept| kept.get(k))
            && kept.len() == rows.len()
        {
            let mut flags = kept.iter();
            rows.retain(|_| *flags.next().expect("one flag per row"));
        }
    }
}

impl Problem<'_> {
    /// The Jacobian from one run with tangents per segment ([`Schedule::run_with_tangents`]):
    /// a constant's column through `dc/dx = (hi - lo)/2 cos x`, a start offset's through the
    /// initial state it moves. `None` where that does not apply (another constant free, a
    /// simulated vertical motion, a plan without a schedule) or a run fails.
    fn sensitivity_jacobian(&self) -> Option<DMatrix<f64>> {
        if self.base.upper_body.is_some() {
            return None;
        }
        let directions: Vec<Direction> = (self.free.iter())
            .map(|(c, _)| match c {
                Constant::Alpha => Some(Direction::Alpha),
                Constant::K1 => Some(Direction::K1),
                Constant::Mu => Some(Direction::Mu),
                _ => None,
            })
            .collect::<Option<_>>()?;
        let (trial, starts) = self.decode(&self.x);
        let m: usize = self.rows.iter().map(Vec::len).sum();
        let mut jac = DMatrix::zeros(m, self.x.len());
        let mut row = 0;
        // Each segment's rows' tangents, the segments on the cores at once.
        let tangents: Vec<Option<Vec<[f64; DIRECTIONS]>>> = (0..self.fitter.segments.len())
            .into_par_iter()
            .map(|k| {
                let segment = &self.fitter.segments[k];
                let schedule = self.fitter.schedules[k].as_deref()?;
                let initial = starts[k].apply_initial(segment.plan.initial);
                self.fitter.count(1);
                let (run, tangents) = schedule.run_with_tangents(&trial.params, &initial).ok()?;
                let mut tangent_rows = Vec::new();
                (segment.measurement).weighted_residual_tangents(
                    &run,
                    &tangents,
                    trial.shift,
                    &self.scales,
                    &mut tangent_rows,
                );
                self.keep_rows(k, &mut tangent_rows);
                (tangent_rows.len() == self.rows[k].len()).then_some(tangent_rows)
            })
            .collect();
        for (k, (segment, tangent_rows)) in self.fitter.segments.iter().zip(tangents).enumerate() {
            let tangent_rows = tangent_rows?;
            let (ux, uy) = StartOffset::speed_direction(&segment.plan.initial);
            for (i, d) in tangent_rows.iter().enumerate() {
                for (col, (direction, (_, (lo, hi)))) in
                    directions.iter().zip(self.free).enumerate()
                {
                    let dc_dx = 0.5 * (hi - lo) * self.x[col].cos();
                    jac[(row + i, col)] = d[direction.index()] * dc_dx;
                }
                if self.fit_start {
                    let o = self.free.len() + 3 * k;
                    jac[(row + i, o)] = d[Direction::X0.index()];
                    jac[(row + i, o + 1)] = d[Direction::Y0.index()];
                    jac[(row + i, o + 2)] =
                        d[Direction::Vx0.index()] * ux + d[Direction::Vy0.index()] * uy;
                }
            }
            row += tangent_rows.len();
        }
        Some(jac)
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.x = x.clone();
        let (trial, starts) = self.decode(x);
        // The segments on the cores at once (a joint fit's straights).
        self.rows = (0..self.fitter.segments.len())
            .into_par_iter()
            .map(|k| self.segment_rows(k, &trial, &starts[k]))
            .collect();
    }

    fn params(&self) -> DVector<f64> {
        self.x.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        Some(DVector::from_iterator(
            self.rows.iter().map(Vec::len).sum(),
            self.rows.iter().flatten().copied(),
        ))
    }

    /// From the runs' forward sensitivities where every free constant is one of α, k1, μ and
    /// the segments keep their plans' vertical motion ([`Problem::sensitivity_jacobian`]),
    /// else forward differences; a start offset moves only its own segment's rows.
    fn jacobian(&self) -> Option<DMatrix<f64>> {
        if let Some(jac) = self.sensitivity_jacobian() {
            return Some(jac);
        }
        let m: usize = self.rows.iter().map(Vec::len).sum();
        let mut jac = DMatrix::zeros(m, self.x.len());
        let mut first_row = Vec::with_capacity(self.rows.len());
        let mut row = 0;
        for r in &self.rows {
            first_row.push(row);
            row += r.len();
        }
        let mut column = |col: usize, k: usize, moved: &[f64], step: f64| {
            for (i, (a, b)) in moved.iter().zip(&self.rows[k]).enumerate() {
                jac[(first_row[k] + i, col)] = (a - b) / step;
            }
        };
        // Every moved run (a constant's column over each segment, a start offset's over its
        // own) on the cores at once, then the columns in order.
        let segments = self.fitter.segments.len();
        let mut moves: Vec<(usize, usize, Option<usize>)> = (0..self.free.len())
            .flat_map(|col| (0..segments).map(move |k| (col, k, None)))
            .collect();
        if self.fit_start {
            moves.extend((0..segments).flat_map(|k| {
                (0..3).map(move |axis| (self.free.len() + 3 * k + axis, k, Some(axis)))
            }));
        }
        let moved: Vec<Vec<f64>> = (moves.par_iter())
            .map(|&(col, k, axis)| match axis {
                None => {
                    let mut x = self.x.clone();
                    x[col] += CONSTANT_STEP;
                    let (trial, starts) = self.decode(&x);
                    self.segment_rows(k, &trial, &starts[k])
                }
                Some(axis) => {
                    let (trial, starts) = self.decode(&self.x);
                    self.segment_rows(k, &trial, &starts[k].nudged(axis, START_STEP))
                }
            })
            .collect();
        for ((col, k, axis), rows) in moves.into_iter().zip(moved) {
            let step = if axis.is_some() {
                START_STEP
            } else {
                CONSTANT_STEP
            };
            column(col, k, &rows, step);
        }
        Some(jac)
    }
}
