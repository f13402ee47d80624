//! Estimating the constants that cannot be measured (thesis 5.3, appendix U): bounded
//! least-squares minimisation of the net error J (Levenberg–Marquardt) from several starts,
//! with each segment's start fitted alongside, and an interval for each constant from its
//! profile of J or the curvature at the optimum.

use crate::compare::{Comparison, Measurement, Pairs, WEIGHTS};
use crate::model::{Params, Run, StrokePlan, simulate};
use crate::model_input::simulated_w;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::storage::Owned;
use nalgebra::{DMatrix, DVector, Dyn};
use serde::Serialize;
use std::cell::Cell;

/// A constant the fit can estimate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Constant {
    /// Mass distribution α [-].
    Alpha,
    /// Air friction k1 [N s²/m²].
    K1,
    /// Ice friction μ [-].
    Mu,
    /// Time shift of the force data against the positions [s] (5.3.2.2).
    Shift,
    /// Delay t_d of the simulated vertical motion [s] (5.2.3).
    Td,
    /// Period T of the simulated vertical motion [s] (5.2.3).
    #[serde(rename = "T")]
    Period,
}

impl Constant {
    pub const ALL: [Constant; 6] = [
        Constant::Alpha,
        Constant::K1,
        Constant::Mu,
        Constant::Shift,
        Constant::Td,
        Constant::Period,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Constant::Alpha => "alpha",
            Constant::K1 => "k1",
            Constant::Mu => "mu",
            Constant::Shift => "shift",
            Constant::Td => "td",
            Constant::Period => "T",
        }
    }

    /// Default search bounds, wide around the thesis' values (Table 18).
    pub fn default_bounds(self) -> (f64, f64) {
        match self {
            Constant::Alpha => (0.0, 0.4),
            Constant::K1 => (0.1, 0.6),
            Constant::Mu => (0.0, 0.02),
            Constant::Shift => (-0.2, 0.2),
            Constant::Td => (0.0, 1.4),
            Constant::Period => (0.8, 2.0),
        }
    }
}

/// A constant to fit with its (lower, upper) bounds.
pub type Bounded = (Constant, (f64, f64));

/// Everything a trial run varies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trial {
    pub params: Params,
    pub shift: f64,
    /// Simulated vertical motion (amplitude, z_ave, period, t_d); `None` keeps the plan's w.
    pub vertical: Option<(f64, f64, f64, f64)>,
}

impl Trial {
    fn get(&self, c: Constant) -> f64 {
        match c {
            Constant::Alpha => self.params.alpha,
            Constant::K1 => self.params.k1,
            Constant::Mu => self.params.mu,
            Constant::Shift => self.shift,
            Constant::Td => self.vertical.map_or(0.0, |v| v.3),
            Constant::Period => self.vertical.map_or(0.0, |v| v.2),
        }
    }

    fn set(&mut self, c: Constant, x: f64) {
        match c {
            Constant::Alpha => self.params.alpha = x,
            Constant::K1 => self.params.k1 = x,
            Constant::Mu => self.params.mu = x,
            Constant::Shift => self.shift = x,
            Constant::Td => {
                if let Some(v) = &mut self.vertical {
                    v.3 = x;
                }
            }
            Constant::Period => {
                if let Some(v) = &mut self.vertical {
                    v.2 = x;
                }
            }
        }
    }

    /// The plan with this trial's constants and vertical motion.
    pub fn plan(&self, base: &StrokePlan) -> StrokePlan {
        let mut plan = base.clone();
        plan.params = self.params;
        if let Some((amplitude, z_ave, period, t_d)) = self.vertical {
            for s in &mut plan.strokes {
                s.w = simulated_w(amplitude, z_ave, period, t_d);
            }
        }
        plan
    }
}

/// A fitted constant with its interval.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Estimate {
    pub value: f64,
    pub lo: f64,
    pub hi: f64,
    /// False when J is flat over the bounds: the data do not determine the constant.
    pub identifiable: bool,
}

impl Estimate {
    /// The interval widened to at least `half` either side of the value, within `bounds`;
    /// not identifiable where it then spans them.
    fn widened(self, half: f64, (lo, hi): (f64, f64)) -> Self {
        let (a, b) = (
            self.lo.min(self.value - half).max(lo),
            self.hi.max(self.value + half).min(hi),
        );
        Self {
            lo: a,
            hi: b,
            identifiable: !(a <= lo + 1e-12 && b >= hi - 1e-12),
            ..self
        }
    }
}

/// One point of a sensitivity curve (fig. 40).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct ProfilePoint {
    pub value: f64,
    pub j: f64,
}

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
    pub evaluations: usize,
    /// Effective number of independent samples behind the intervals.
    pub effective_samples: f64,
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
}

/// J given to trials whose model run fails.
const FAILED: f64 = 1e6;
/// Points per profile.
const PROFILE_POINTS: usize = 21;
/// Model runs after which a fit stops looking for a better optimum.
const MAX_EVALUATIONS: usize = 20_000;
/// Forward-difference steps of the Jacobian: in the bounds-mapped coordinate of a constant
/// [rad], and for the start offsets [m, m/s].
const CONSTANT_STEP: f64 = 1e-4;
const START_STEP: f64 = 1e-4;

/// What the fit minimises.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Weighting {
    /// J with unit weights, as the thesis (5.2.2): each variable scaled by its RMS, so the
    /// distance covered (y_B, RMS tens of metres) hardly counts.
    Equal,
    /// J with `w_j = ȳ_j²/σ_j²`: each variable scaled by its measurement noise σ_j (estimated
    /// from the data), so every variable counts as far as it is precise.
    Precision,
}

/// How the intervals are found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Intervals {
    /// From the curvature of J at the optimum (Gauss–Newton: `2 JᵀJ` of the residuals, with
    /// the segments' start offsets profiled out): the quadratic approximation of the profiles.
    Curvature,
    /// From profiles: J along each constant's range with the others (and the start offsets)
    /// re-fitted at every point; exact where J is not quadratic, and a lower point found on
    /// the way restarts the fit from there.
    Profile,
}

/// Where each segment's simulation starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Start {
    /// At the plan's initial state, measured at the segment's first body sample.
    Measured,
    /// At the plan's initial position and speed plus offsets fitted with the constants. The
    /// measured start speed comes from a one-sided local fit at the segment's first sample
    /// (iGPS-grade data: errors of 0.1 m/s and more), and an error there grows linearly in
    /// the position over the whole segment, which the fit would otherwise put on the friction.
    Fitted,
}

/// How to fit.
#[derive(Clone, Copy, Debug)]
pub struct FitOptions {
    /// Starting points of the minimisation.
    pub starts: usize,
    pub weighting: Weighting,
    pub intervals: Intervals,
    pub start: Start,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            starts: 3,
            weighting: Weighting::Precision,
            intervals: Intervals::Profile,
            start: Start::Fitted,
        }
    }
}

/// A segment's fitted start: offsets from the plan's initial position [m] and speed [m/s]
/// (along the initial velocity).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct StartOffset {
    pub x: f64,
    pub y: f64,
    pub speed: f64,
}

impl StartOffset {
    /// This offset with component `axis` (x, y, speed) moved by `step`.
    fn nudged(mut self, axis: usize, step: f64) -> Self {
        match axis {
            0 => self.x += step,
            1 => self.y += step,
            _ => self.speed += step,
        }
        self
    }

    /// `plan` with its initial state moved by this offset.
    pub fn apply(&self, mut plan: StrokePlan) -> StrokePlan {
        let i = &mut plan.initial;
        let speed = i.vx.hypot(i.vy);
        let (ux, uy) = if speed > 0.0 {
            (i.vx / speed, i.vy / speed)
        } else {
            (0.0, 1.0)
        };
        i.x += self.x;
        i.y += self.y;
        i.vx += self.speed * ux;
        i.vy += self.speed * uy;
        plan
    }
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

/// The minimised error of one trial over all segments (their pairs pooled), with the runs;
/// `FAILED` where the model does not run.
pub fn objective(
    segments: &[Segment],
    trial: &Trial,
    weighting: Weighting,
) -> (f64, Option<(Vec<Run>, Comparison)>) {
    let (pairs, runs) = pooled_pairs(segments, trial);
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

/// Each segment run with the trial (`None` where the model does not run) and the pairs of all
/// that ran, pooled.
fn pooled_pairs(segments: &[Segment], trial: &Trial) -> (Pairs, Vec<Option<Run>>) {
    let mut pairs = Pairs::default();
    let runs = segments
        .iter()
        .map(|s| {
            let run = simulate(&trial.plan(&s.plan)).ok()?;
            let p = s.measurement.pairs(&run, trial.shift);
            for (all, part) in pairs.values.iter_mut().zip(p.values) {
                all.extend(part);
            }
            Some(run)
        })
        .collect();
    (pairs, runs)
}

/// The segments' noise levels, averaged.
fn pooled_noise(segments: &[Segment]) -> [f64; 5] {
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
struct Problem<'a> {
    segments: &'a [Segment],
    base: Trial,
    free: &'a [Bounded],
    fit_start: bool,
    scales: [f64; 5],
    evaluations: &'a Cell<usize>,
    x: DVector<f64>,
    rows: Vec<Vec<f64>>,
}

impl<'a> Problem<'a> {
    fn new(
        segments: &'a [Segment],
        base: Trial,
        free: &'a [Bounded],
        weighting: Weighting,
        fit_start: bool,
        evaluations: &'a Cell<usize>,
    ) -> Self {
        let scales = pooled_pairs(segments, &base).0.residual_scales(
            &WEIGHTS,
            &pooled_noise(segments),
            weighting == Weighting::Precision,
        );
        Self {
            segments,
            base,
            free,
            fit_start,
            scales,
            evaluations,
            x: DVector::zeros(0),
            rows: Vec::new(),
        }
    }

    fn encode(&self, trial: &Trial, starts: &[StartOffset]) -> DVector<f64> {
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

    fn decode(&self, x: &DVector<f64>) -> (Trial, Vec<StartOffset>) {
        let mut trial = self.base;
        for ((c, (lo, hi)), xi) in self.free.iter().zip(x.iter()) {
            trial.set(*c, lo + (hi - lo) * 0.5 * (1.0 + xi.sin()));
        }
        let n = self.free.len();
        let starts = (0..self.segments.len())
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
        self.evaluations.set(self.evaluations.get() + 1);
        let s = &self.segments[k];
        let mut out = Vec::new();
        match simulate(&start.apply(trial.plan(&s.plan))) {
            Ok(run) => s
                .measurement
                .weighted_residuals(&run, trial.shift, &self.scales, &mut out),
            Err(_) => {
                s.measurement.weighted_residuals(
                    &Run {
                        samples: Vec::new(),
                        strokes: Vec::new(),
                    },
                    0.0,
                    &self.scales,
                    &mut out,
                );
                let fill = (FAILED / out.len().max(1) as f64).sqrt();
                out.iter_mut().for_each(|r| *r = fill);
            }
        }
        out
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.x = x.clone();
        let (trial, starts) = self.decode(x);
        self.rows = (0..self.segments.len())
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

    /// Forward differences; a start offset moves only its own segment's rows.
    fn jacobian(&self) -> Option<DMatrix<f64>> {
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
        for col in 0..self.free.len() {
            let mut x = self.x.clone();
            x[col] += CONSTANT_STEP;
            let (trial, starts) = self.decode(&x);
            for (k, start) in starts.iter().enumerate() {
                let moved = self.segment_rows(k, &trial, start);
                column(col, k, &moved, CONSTANT_STEP);
            }
        }
        if self.fit_start {
            let (trial, starts) = self.decode(&self.x);
            for (k, start) in starts.iter().enumerate() {
                for axis in 0..3 {
                    let moved = self.segment_rows(k, &trial, &start.nudged(axis, START_STEP));
                    column(self.free.len() + 3 * k + axis, k, &moved, START_STEP);
                }
            }
        }
        Some(jac)
    }
}

/// Minimises J over `free` constants (others as in `start`) and, per `options.start`, the
/// segments' start offsets, by Levenberg–Marquardt from `options.starts` starting points (the
/// first at `start` and `offsets`, the others spread over the bounds). Returns J, the trial
/// and the offsets.
fn minimise(
    segments: &[Segment],
    (start, offsets): (Trial, &[StartOffset]),
    free: &[Bounded],
    options: &FitOptions,
    evaluations: &Cell<usize>,
    progress: &mut dyn FnMut(usize),
) -> (f64, Trial, Vec<StartOffset>) {
    let fit_start = options.start == Start::Fitted;
    let mut problem = Problem::new(
        segments,
        start,
        free,
        options.weighting,
        fit_start,
        evaluations,
    );
    let n = free.len();
    let mut best = (f64::INFINITY, start, offsets.to_vec());
    for k in 0..options.starts.max(1) {
        let mut first = start;
        if k > 0 {
            for (i, (c, (lo, hi))) in free.iter().enumerate() {
                let spread = ((k * (i + 2) * 37 % 97) as f64 / 97.0) * 0.8 + 0.1;
                first.set(*c, lo + spread * (hi - lo));
            }
        }
        let x0 = problem.encode(&first, offsets);
        problem.set_params(&x0);
        let solved = if n > 0 || fit_start {
            let (solved, _) = LevenbergMarquardt::new()
                .with_ftol(1e-8)
                .with_xtol(1e-8)
                .with_patience(20)
                .minimize(problem);
            solved
        } else {
            problem
        };
        let (trial, starts) = solved.decode(&solved.x);
        let j = objective(&started(segments, &starts), &trial, options.weighting).0;
        progress(k + 1);
        if j < best.0 {
            best = (j, trial, starts);
        }
        problem = solved;
    }
    best
}

/// Fits `constants` within their bounds to the segments from `starts` starting points and
/// finds a 95 % interval for each: where J stays below `J_min (1 + 3.84 / N_eff)` (a profile
/// interval when J is a normalised sum of squares of `N_eff` independent errors), from the
/// curvature of J or from profiles ([`Intervals`]), widened to the leave-one-segment-out
/// spread where there are three segments or more. A constant whose interval spans its whole
/// range is not identifiable from these data.
pub fn fit(
    segments: &[Segment],
    start: Trial,
    constants: &[Bounded],
    options: &FitOptions,
    mut progress: impl FnMut(usize),
) -> Result<Fit, FitError> {
    for (c, (lo, hi)) in constants {
        if !(lo.is_finite() && hi.is_finite()) || lo >= hi {
            return Err(FitError::Bounds(c.name(), *lo, *hi));
        }
    }
    let (_, first) = objective(segments, &start, options.weighting);
    let (_, comparison0) = first.ok_or(FitError::Start)?;
    if comparison0.samples.iter().all(|&n| n == 0) {
        return Err(FitError::NoMeasurement);
    }
    let evaluations = Cell::new(1usize);
    let none = vec![StartOffset::default(); segments.len()];
    let (_, mut trial, mut starts) = minimise(
        segments,
        (start, &none),
        constants,
        options,
        &evaluations,
        &mut progress,
    );
    let single = FitOptions {
        starts: 1,
        ..*options
    };
    let profiles = match options.intervals {
        Intervals::Profile => {
            let (profiles, refined, refined_starts) =
                profile(segments, (trial, starts), constants, &single, &evaluations);
            (trial, starts) = (refined, refined_starts);
            profiles
        }
        Intervals::Curvature => Vec::new(),
    };
    let fitted = started(segments, &starts);
    let (j_min, result) = objective(&fitted, &trial, options.weighting);
    let (runs, comparison) = result.ok_or(FitError::Start)?;
    let effective_samples = effective_samples(&fitted, &runs);
    let threshold = j_min * (1.0 + 3.84 / effective_samples.max(1.0));
    let bounds: Vec<(f64, f64)> = constants.iter().map(|(_, b)| *b).collect();
    let ranges: Vec<(f64, f64)> = match options.intervals {
        Intervals::Profile => profiles
            .iter()
            .zip(&bounds)
            .map(|((c, points), b)| interval(points, trial.get(*c), (j_min, threshold), *b))
            .collect(),
        Intervals::Curvature => curvature_intervals(
            segments,
            (&trial, &starts),
            constants,
            options,
            threshold - j_min,
            &evaluations,
        ),
    };
    let spreads = leave_one_out(segments, (trial, &starts), constants, options, &evaluations);
    let estimates = constants
        .iter()
        .zip(ranges)
        .zip(spreads)
        .map(|(((c, bounds), (lo, hi)), spread)| {
            let estimate = Estimate {
                value: trial.get(*c),
                lo,
                hi,
                identifiable: true,
            };
            (*c, estimate.widened(spread, *bounds))
        })
        .collect();
    Ok(Fit {
        trial,
        starts,
        estimates,
        profiles,
        comparison,
        runs,
        evaluations: evaluations.get(),
        effective_samples,
    })
}

/// The constants re-fitted to `segments` in one descent from `trial` moved off the bounds
/// (where the bounds mapping leaves the minimiser no slope to leave them by).
fn refit(
    segments: &[Segment],
    (trial, starts): (Trial, &[StartOffset]),
    constants: &[Bounded],
    options: &FitOptions,
    evaluations: &Cell<usize>,
) -> Vec<f64> {
    let mut from = trial;
    for (c, (lo, hi)) in constants {
        let inside = 0.05 * (hi - lo);
        from.set(*c, trial.get(*c).clamp(lo + inside, hi - inside));
    }
    let single = FitOptions {
        starts: 1,
        ..*options
    };
    let (_, t, _) = minimise(
        segments,
        (from, starts),
        constants,
        &single,
        evaluations,
        &mut |_| {},
    );
    constants.iter().map(|(c, _)| t.get(*c)).collect()
}

/// Fewest segments for the leave-one-out check of the intervals.
const LEAVE_ONE_OUT: usize = 3;

/// Half-widths of 95 % jackknife intervals: the constants re-fitted without each segment in
/// turn (from the optimum), `t₀.₉₇₅,ₙ₋₁ sqrt((n-1)/n Σ (θ_i - θ̄)²)`. The intervals from J
/// assume that only measurement noise separates model and data; where the model input itself
/// is off (built from sparse, noisy skate samples), that error differs from straight to
/// straight and shows up here. Zero with fewer than `LEAVE_ONE_OUT` segments.
fn leave_one_out(
    segments: &[Segment],
    (trial, starts): (Trial, &[StartOffset]),
    constants: &[Bounded],
    options: &FitOptions,
    evaluations: &Cell<usize>,
) -> Vec<f64> {
    let n = segments.len();
    if n < LEAVE_ONE_OUT || constants.is_empty() {
        return vec![0.0; constants.len()];
    }
    let estimates: Vec<Vec<f64>> = (0..n)
        .map(|k| {
            refit(
                &all_but(segments, k),
                (trial, &all_but(starts, k)),
                constants,
                options,
                evaluations,
            )
        })
        .collect();
    (0..constants.len())
        .map(|c| {
            let values: Vec<f64> = estimates.iter().map(|e| e[c]).collect();
            let mean = values.iter().sum::<f64>() / n as f64;
            let variance =
                (n - 1) as f64 / n as f64 * values.iter().map(|v| (v - mean).powi(2)).sum::<f64>();
            student_t975(n - 1) * variance.sqrt()
        })
        .collect()
}

/// `items` without the one at `k`.
fn all_but<T: Clone>(items: &[T], k: usize) -> Vec<T> {
    let mut rest = items.to_vec();
    rest.remove(k);
    rest
}

/// Widens `fitted`'s intervals to how far the constants move when the model input is built
/// again from the measurement with its noise added once more: `replicates` holds one set of
/// plans per replicate (one per segment, in order), each refitted from the optimum against the
/// same measurement. Half-widths `t₀.₉₇₅,B sqrt(Σ (θ_b - θ̂)² / B)`: added noise of the
/// measurement's own level moves the input, and through it the fit, about as much as the
/// noise already in it did. The intervals from J and the leave-one-out spread assume the
/// input exact or its errors different from straight to straight; built from sparse skate
/// samples, its errors at the stroke ends can be shared by all straights and pull every
/// straight the same way, so only this shows them.
pub fn widen_to_input_spread(
    fitted: &mut Fit,
    segments: &[Segment],
    constants: &[Bounded],
    options: &FitOptions,
    replicates: &[Vec<StrokePlan>],
) {
    if replicates.is_empty() {
        return;
    }
    let evaluations = Cell::new(0);
    let mut squares = vec![0.0; constants.len()];
    for plans in replicates {
        let again: Vec<Segment> = segments
            .iter()
            .zip(plans)
            .map(|(s, plan)| Segment {
                plan: plan.clone(),
                measurement: s.measurement.clone(),
            })
            .collect();
        let values = refit(
            &again,
            (fitted.trial, &fitted.starts),
            constants,
            options,
            &evaluations,
        );
        for ((square, (c, _)), value) in squares.iter_mut().zip(constants).zip(values) {
            *square += (value - fitted.trial.get(*c)).powi(2);
        }
    }
    let t = student_t975(replicates.len());
    for ((_, e), ((_, bounds), square)) in
        (fitted.estimates.iter_mut()).zip(constants.iter().zip(squares))
    {
        *e = e.widened(t * (square / replicates.len() as f64).sqrt(), *bounds);
    }
    fitted.evaluations += evaluations.get();
}

/// The 97.5 % quantile of Student's t with `dof` degrees of freedom.
fn student_t975(dof: usize) -> f64 {
    const TABLE: [f64; 10] = [12.71, 4.30, 3.18, 2.78, 2.57, 2.45, 2.36, 2.31, 2.26, 2.23];
    TABLE
        .get(dof.saturating_sub(1))
        .copied()
        .unwrap_or(1.96 + 2.4 / dof as f64)
}

/// Sensitivity curves (fig. 40): J along each constant's range, the others fixed as in
/// `trial` (the optimum of a fit; give the segments its fitted starts, see [`started`]).
pub fn sensitivity(
    segments: &[Segment],
    trial: &Trial,
    constants: &[Bounded],
    weighting: Weighting,
) -> Vec<(Constant, Vec<ProfilePoint>)> {
    constants
        .iter()
        .map(|(c, (lo, hi))| {
            let points = (0..PROFILE_POINTS)
                .map(|i| {
                    let value = lo + (hi - lo) * i as f64 / (PROFILE_POINTS - 1) as f64;
                    let mut t = *trial;
                    t.set(*c, value);
                    let j = objective(segments, &t, weighting).0;
                    ProfilePoint {
                        value,
                        j: j.min(FAILED),
                    }
                })
                .collect();
            (*c, points)
        })
        .collect()
}

/// J along each fitted constant's range.
pub type Profiles = Vec<(Constant, Vec<ProfilePoint>)>;

/// Profiles of J for each constant (the others and the start offsets re-fitted at every
/// point), and the optimum, restarted from any profile point lower than it (a valley the
/// minimiser left early).
fn profile(
    segments: &[Segment],
    (mut trial, mut starts): (Trial, Vec<StartOffset>),
    constants: &[Bounded],
    single: &FitOptions,
    evaluations: &Cell<usize>,
) -> (Profiles, Trial, Vec<StartOffset>) {
    loop {
        let (j_min, _) = objective(&started(segments, &starts), &trial, single.weighting);
        let mut profiles = Vec::new();
        let mut better: Option<(f64, Trial, Vec<StartOffset>)> = None;
        for (k, (c, (lo, hi))) in constants.iter().enumerate() {
            let others: Vec<Bounded> = constants
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != k)
                .map(|(_, x)| *x)
                .collect();
            let mut points = Vec::with_capacity(PROFILE_POINTS);
            for i in 0..PROFILE_POINTS {
                let value = lo + (hi - lo) * i as f64 / (PROFILE_POINTS - 1) as f64;
                let mut t = trial;
                t.set(*c, value);
                let (j, at, at_starts) = minimise(
                    segments,
                    (t, &starts),
                    &others,
                    single,
                    evaluations,
                    &mut |_| {},
                );
                if j < j_min * (1.0 - 1e-6) && better.as_ref().is_none_or(|b| j < b.0) {
                    better = Some((j, at, at_starts));
                }
                points.push(ProfilePoint {
                    value,
                    j: j.min(FAILED),
                });
            }
            profiles.push((*c, points));
        }
        match better {
            Some((_, from, from_starts)) if evaluations.get() < MAX_EVALUATIONS => {
                let (_, t, s) = minimise(
                    segments,
                    (from, &from_starts),
                    constants,
                    single,
                    evaluations,
                    &mut |_| {},
                );
                (trial, starts) = (t, s);
            }
            _ => return (profiles, trial, starts),
        }
    }
}

/// Intervals from the curvature of J at the optimum: with `r` the residuals of [`Problem`]
/// and `G = 2 JᵀJ` their Gauss–Newton Hessian in the constants and the start offsets, the
/// offsets are profiled out (`H = G_cc - G_cs G_ss⁻¹ G_sc`, the curvature of the profile in
/// the constants); a constant's profile is then `J_min + (x - x̂)² / (2 (H⁻¹)_kk)`, which
/// reaches `J_min + dj` at `x̂ ± sqrt(2 dj (H⁻¹)_kk)`. Where H is singular (J flat in some
/// direction) the constants with a share in that direction get their whole range.
fn curvature_intervals(
    segments: &[Segment],
    (trial, starts): (&Trial, &[StartOffset]),
    constants: &[Bounded],
    options: &FitOptions,
    dj: f64,
    evaluations: &Cell<usize>,
) -> Vec<(f64, f64)> {
    let n = constants.len();
    let fit_start = options.start == Start::Fitted;
    let mut problem = Problem::new(
        segments,
        *trial,
        constants,
        options.weighting,
        fit_start,
        evaluations,
    );
    let x = problem.encode(trial, starts);
    problem.set_params(&x);
    let Some(mut jac) = problem.jacobian() else {
        return constants.iter().map(|(_, b)| *b).collect();
    };
    // From the bounds-mapped coordinates back to the constants: dc/dx = (hi - lo) cos(x)/2.
    for (col, (_, (lo, hi))) in constants.iter().enumerate() {
        let slope = 0.5 * (hi - lo) * x[col].cos();
        jac.column_mut(col).unscale_mut(slope);
    }
    let g = 2.0 * jac.transpose() * &jac;
    let columns = g.ncols();
    let h = if columns > n {
        let gcs = g.view((0, n), (n, columns - n)).into_owned();
        let gss = g.view((n, n), (columns - n, columns - n)).into_owned();
        let inverse = gss
            .pseudo_inverse(1e-12)
            .unwrap_or_else(|_| DMatrix::zeros(columns - n, columns - n));
        g.view((0, 0), (n, n)).into_owned() - &gcs * inverse * gcs.transpose()
    } else {
        g
    };
    // Var(x_k) = Σ_i V_ki² / λ_i over the eigenpairs of H; a direction whose curvature is
    // not clearly positive is flat, and a constant with a share in it is not determined.
    let eigen = nalgebra::SymmetricEigen::new(h);
    let largest = eigen.eigenvalues.iter().fold(0.0f64, |a, &l| a.max(l));
    let usable = largest.is_finite() && largest > 0.0;
    constants
        .iter()
        .enumerate()
        .map(|(k, (c, (lo, hi)))| {
            let value = trial.get(*c);
            let mut variance = 0.0;
            for (i, &lambda) in eigen.eigenvalues.iter().enumerate() {
                let share = eigen.eigenvectors[(k, i)].powi(2);
                if lambda > 1e-9 * largest {
                    variance += share / lambda;
                } else if share > 1e-4 {
                    variance = f64::INFINITY;
                }
            }
            if usable && variance.is_finite() {
                let half = (2.0 * dj * variance).sqrt();
                ((value - half).max(*lo), (value + half).min(*hi))
            } else {
                (*lo, *hi)
            }
        })
        .collect()
}

/// Where the profile stays under `threshold` around `value` (the optimum, J = `j_min`), by
/// interpolation between profile points; a side that never crosses reaches the bound.
fn interval(
    points: &[ProfilePoint],
    value: f64,
    (j_min, threshold): (f64, f64),
    bounds: (f64, f64),
) -> (f64, f64) {
    let step = (bounds.1 - bounds.0) / (points.len().max(2) - 1) as f64;
    // Between the grid points next to the optimum the profile is a parabola through the
    // optimum (a straight line there would put the crossing far too close); further out,
    // linear interpolation.
    let crossing = |inside: &ProfilePoint, outside: &ProfilePoint| {
        if (inside.value - value).abs() <= 1.01 * step && outside.j > j_min {
            value + (outside.value - value) * ((threshold - j_min) / (outside.j - j_min)).sqrt()
        } else if (outside.j - inside.j).abs() < f64::EPSILON {
            outside.value
        } else {
            inside.value
                + (threshold - inside.j) / (outside.j - inside.j) * (outside.value - inside.value)
        }
    };
    let i = points
        .partition_point(|p| p.value < value)
        .min(points.len() - 1);
    let mut lo = bounds.0;
    for k in (0..i).rev() {
        if points[k].j > threshold {
            lo = crossing(&points[k + 1], &points[k]).clamp(bounds.0, value);
            break;
        }
    }
    let mut hi = bounds.1;
    for k in i.max(1)..points.len() {
        if points[k].j > threshold {
            hi = crossing(&points[k - 1], &points[k]).clamp(value, bounds.1);
            break;
        }
    }
    (lo, hi)
}

/// Independent samples behind the x_B residuals: N (1 - ρ)/(1 + ρ) with ρ their lag-1
/// autocorrelation (model errors are smooth in time, so neighbouring samples are not
/// independent), summed over the segments.
fn effective_samples(segments: &[Segment], runs: &[Run]) -> f64 {
    segments
        .iter()
        .zip(runs)
        .map(|(s, run)| {
            let r: Vec<f64> = s.measurement.pairs(run, 0.0).values[0]
                .iter()
                .map(|(m, y)| m - y)
                .collect();
            if r.len() < 3 {
                return r.len() as f64;
            }
            let mean = r.iter().sum::<f64>() / r.len() as f64;
            let var: f64 = r.iter().map(|x| (x - mean).powi(2)).sum();
            let rho = if var > 0.0 {
                r.windows(2)
                    .map(|w| (w[0] - mean) * (w[1] - mean))
                    .sum::<f64>()
                    / var
            } else {
                0.0
            };
            let rho = rho.clamp(0.0, 0.99);
            r.len() as f64 * (1.0 - rho) / (1.0 + rho)
        })
        .sum()
}

/// One fitted segment as the `skater-fit/1` report gives it.
#[derive(Clone, Debug, Serialize)]
pub struct SegmentReport {
    /// `straight`, `stroke` or `session` (several straights fitted together).
    pub kind: &'static str,
    pub index: usize,
    pub t0: f64,
    pub t1: f64,
    pub strokes: usize,
    /// Only the fitted constants.
    pub constants: std::collections::BTreeMap<&'static str, Estimate>,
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
#[derive(Clone, Copy, Debug, Serialize)]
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
            kind,
            index,
            t0,
            t1,
            strokes: self.runs.iter().map(|r| r.strokes.len()).sum(),
            constants: self.estimates.iter().map(|(c, e)| (c.name(), *e)).collect(),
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

/// Name of the attachment that `skater fit --save` writes into a recording.
pub const SAVED_FIT: &str = "fit.json";

/// The fitted constants (`name → value`) of the saved fit's segment that overlaps [t0, t1]
/// the most; empty without a saved fit or without such a segment.
pub fn saved_constants(
    recording: &crate::recording::Recording,
    t0: f64,
    t1: f64,
) -> std::collections::BTreeMap<String, f64> {
    let report: Option<serde_json::Value> = recording
        .attachments
        .get(SAVED_FIT)
        .and_then(|bytes| serde_json::from_slice(bytes).ok());
    let overlap = |s: &serde_json::Value| {
        let a = s["t0"].as_f64().unwrap_or(f64::NAN).max(t0);
        let b = s["t1"].as_f64().unwrap_or(f64::NAN).min(t1);
        if b > a { b - a } else { 0.0 }
    };
    report
        .as_ref()
        .and_then(|r| r["segments"].as_array())
        .and_then(|segments| {
            segments
                .iter()
                .filter(|s| overlap(s) > 0.0)
                .max_by(|a, b| overlap(a).total_cmp(&overlap(b)))
        })
        .and_then(|s| s["constants"].as_object())
        .map(|constants| {
            constants
                .iter()
                .filter_map(|(name, c)| Some((name.clone(), c["value"].as_f64()?)))
                .collect()
        })
        .unwrap_or_default()
}
