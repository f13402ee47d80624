//! Estimating the constants that cannot be measured (thesis 5.3, appendix U): bounded
//! minimisation of the net error J with COBYLA from several starts, an interval for each
//! constant from its profile of J, and what-if runs.

use crate::compare::{Comparison, Measurement, Pairs, WEIGHTS};
use crate::model::{Params, Run, StrokePlan, simulate};
use crate::model_input::simulated_w;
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
    pub estimates: Vec<(Constant, Estimate)>,
    /// J against each fitted constant, the others re-optimised at every point (only with
    /// [`Intervals::Profile`]).
    pub profiles: Vec<(Constant, Vec<ProfilePoint>)>,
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
/// COBYLA's first trust-region radius, in bounds-scaled coordinates: for the search, and for
/// the final descent from the best point.
const WIDE_STEP: f64 = 0.15;
const FINE_STEP: f64 = 0.02;
/// Model runs after which a fit stops looking for a better optimum.
const MAX_EVALUATIONS: usize = 20_000;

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
    /// From the curvature of J at the optimum (its Hessian by central differences, a few
    /// dozen model runs): the quadratic approximation of the profiles.
    Curvature,
    /// From profiles: J along each constant's range with the others re-fitted at every point
    /// (thousands of model runs); exact where J is not quadratic, and a lower point found on
    /// the way restarts the fit from there.
    Profile,
}

/// How to fit.
#[derive(Clone, Copy, Debug)]
pub struct FitOptions {
    /// Starting points of the minimisation.
    pub starts: usize,
    pub weighting: Weighting,
    pub intervals: Intervals,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            starts: 3,
            weighting: Weighting::Precision,
            intervals: Intervals::Profile,
        }
    }
}

/// The minimised error of one trial over all segments (their pairs pooled), with the runs;
/// `FAILED` where the model does not run.
pub fn objective(
    segments: &[Segment],
    trial: &Trial,
    weighting: Weighting,
) -> (f64, Option<(Vec<Run>, Comparison)>) {
    let mut pairs = Pairs::default();
    let mut noise = [0.0; 5];
    let mut runs = Vec::with_capacity(segments.len());
    for s in segments {
        let Ok(run) = simulate(&trial.plan(&s.plan)) else {
            return (FAILED, None);
        };
        let p = s.measurement.pairs(&run, trial.shift);
        for (all, part) in pairs.values.iter_mut().zip(p.values) {
            all.extend(part);
        }
        for (n, sigma) in noise.iter_mut().zip(s.measurement.noise) {
            *n += sigma / segments.len() as f64;
        }
        runs.push(run);
    }
    let c = pairs.score(&WEIGHTS, &noise);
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

/// Minimises J over `free` constants (others as in `start`) with COBYLA from `starts`
/// starting points (the first at `start`), in coordinates scaled to [0, 1], with at most
/// `max_eval` runs per start and a first trust region of `rho_begin`.
fn minimise(
    segments: &[Segment],
    start: Trial,
    free: &[Bounded],
    options: &FitOptions,
    (max_eval, rho_begin): (usize, f64),
    evaluations: &Cell<usize>,
    progress: &mut dyn FnMut(usize),
) -> (f64, Trial) {
    let to_trial = |x: &[f64]| {
        let mut t = start;
        for ((c, (lo, hi)), xi) in free.iter().zip(x) {
            t.set(*c, lo + xi.clamp(0.0, 1.0) * (hi - lo));
        }
        t
    };
    let n = free.len();
    if n == 0 {
        evaluations.set(evaluations.get() + 1);
        return (objective(segments, &start, options.weighting).0, start);
    }
    let first: Vec<f64> = free
        .iter()
        .map(|(c, (lo, hi))| ((start.get(*c) - lo) / (hi - lo)).clamp(0.0, 1.0))
        .collect();
    let mut best = (f64::INFINITY, start);
    for k in 0..options.starts.max(1) {
        // The first start is the given constants; the others spread over the bounds.
        let x0: Vec<f64> = if k == 0 {
            first.clone()
        } else {
            (0..n)
                .map(|i| ((k * (i + 2) * 37 % 97) as f64 / 97.0) * 0.8 + 0.1)
                .collect()
        };
        let cost = |x: &[f64], _: &mut ()| {
            evaluations.set(evaluations.get() + 1);
            objective(segments, &to_trial(x), options.weighting).0
        };
        let no_constraints: Vec<&dyn cobyla::Func<()>> = Vec::new();
        let tolerances = cobyla::StopTols {
            ftol_rel: 1e-7,
            xtol_abs: vec![1e-4; n],
            ..Default::default()
        };
        let (x, j) = match cobyla::minimize(
            cost,
            &x0,
            &vec![(0.0, 1.0); n],
            &no_constraints,
            (),
            max_eval,
            cobyla::RhoBeg::All(rho_begin),
            Some(tolerances),
        ) {
            Ok((_, x, j)) | Err((_, x, j)) => (x, j),
        };
        progress(k + 1);
        if j < best.0 {
            best = (j, to_trial(&x));
        }
    }
    best
}

/// Fits `constants` within their bounds to the segments from `starts` starting points and
/// finds a 95 % interval for each: where J stays below `J_min (1 + 3.84 / N_eff)` (a profile
/// interval when J is a normalised sum of squares of `N_eff` independent errors), from the
/// curvature of J or from profiles ([`Intervals`]). A constant whose interval spans its whole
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
    let (_, best) = minimise(
        segments,
        start,
        constants,
        options,
        (400, WIDE_STEP),
        &evaluations,
        &mut progress,
    );
    let single = FitOptions {
        starts: 1,
        ..*options
    };
    // COBYLA stops early in the narrow valleys of J; a second pass from the best point with a
    // small trust region finishes the descent.
    let (_, mut trial) = minimise(
        segments,
        best,
        constants,
        &single,
        (200, FINE_STEP),
        &evaluations,
        &mut |_| {},
    );
    let profiles = match options.intervals {
        Intervals::Profile => {
            let (profiles, refined) = profile(segments, trial, constants, &single, &evaluations);
            trial = refined;
            profiles
        }
        Intervals::Curvature => Vec::new(),
    };
    let (j_min, result) = objective(segments, &trial, options.weighting);
    let (runs, comparison) = result.ok_or(FitError::Start)?;
    let effective_samples = effective_samples(segments, &runs);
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
            &trial,
            constants,
            options.weighting,
            threshold - j_min,
            &evaluations,
        ),
    };
    let estimates = constants
        .iter()
        .zip(ranges)
        .map(|((c, (lo, hi)), (a, b))| {
            let flat = a <= *lo + 1e-12 && b >= *hi - 1e-12;
            (
                *c,
                Estimate {
                    value: trial.get(*c),
                    lo: a,
                    hi: b,
                    identifiable: !flat,
                },
            )
        })
        .collect();
    Ok(Fit {
        trial,
        estimates,
        profiles,
        comparison,
        runs,
        evaluations: evaluations.get(),
        effective_samples,
    })
}

/// Sensitivity curves (fig. 40): J along each constant's range, the others fixed as in
/// `trial` (the optimum of a fit).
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

/// Profiles of J for each constant (the others re-fitted at every point), and the optimum,
/// restarted from any profile point lower than it (a narrow valley the minimiser left early).
fn profile(
    segments: &[Segment],
    mut trial: Trial,
    constants: &[Bounded],
    single: &FitOptions,
    evaluations: &Cell<usize>,
) -> (Vec<(Constant, Vec<ProfilePoint>)>, Trial) {
    loop {
        let (j_min, _) = objective(segments, &trial, single.weighting);
        let mut profiles = Vec::new();
        let mut better: Option<(f64, Trial)> = None;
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
                let (j, at) = minimise(
                    segments,
                    t,
                    &others,
                    single,
                    (60, WIDE_STEP),
                    evaluations,
                    &mut |_| {},
                );
                if j < j_min * (1.0 - 1e-6) && better.is_none_or(|(b, _)| j < b) {
                    better = Some((j, at));
                }
                points.push(ProfilePoint {
                    value,
                    j: j.min(FAILED),
                });
            }
            profiles.push((*c, points));
        }
        match better {
            Some((_, from)) if evaluations.get() < MAX_EVALUATIONS => {
                trial = minimise(
                    segments,
                    from,
                    constants,
                    single,
                    (400, WIDE_STEP),
                    evaluations,
                    &mut |_| {},
                )
                .1;
            }
            _ => return (profiles, trial),
        }
    }
}

/// Intervals from the curvature of J at `trial`: with H the Hessian of J in the constants
/// (central differences on a step of 2 % of each range, kept inside the bounds), a constant's
/// profile near the optimum is `J_min + (x - x̂)² / (2 (H⁻¹)_kk)`, which reaches `J_min + dj` at
/// `x̂ ± sqrt(2 dj (H⁻¹)_kk)`. Where H is not positive definite (J flat or falling in some
/// direction) the constants with a share in that direction get their whole range.
fn curvature_intervals(
    segments: &[Segment],
    trial: &Trial,
    constants: &[Bounded],
    weighting: Weighting,
    dj: f64,
    evaluations: &Cell<usize>,
) -> Vec<(f64, f64)> {
    let n = constants.len();
    let steps: Vec<f64> = constants
        .iter()
        .map(|(_, (lo, hi))| 0.02 * (hi - lo))
        .collect();
    // The stencil's centre, moved inside the bounds where the optimum sits on one.
    let centre: Vec<f64> = constants
        .iter()
        .zip(&steps)
        .map(|((c, (lo, hi)), h)| trial.get(*c).clamp(lo + h, hi - h))
        .collect();
    let j_at = |offsets: &[(usize, f64)]| {
        let mut t = *trial;
        for (k, (c, _)) in constants.iter().enumerate() {
            t.set(*c, centre[k]);
        }
        for (k, d) in offsets {
            t.set(constants[*k].0, centre[*k] + d * steps[*k]);
        }
        evaluations.set(evaluations.get() + 1);
        objective(segments, &t, weighting).0
    };
    let j0 = j_at(&[]);
    let mut h = nalgebra::DMatrix::<f64>::zeros(n, n);
    for i in 0..n {
        let (plus, minus) = (j_at(&[(i, 1.0)]), j_at(&[(i, -1.0)]));
        h[(i, i)] = (plus - 2.0 * j0 + minus) / (steps[i] * steps[i]);
        for k in 0..i {
            let pp = j_at(&[(i, 1.0), (k, 1.0)]);
            let pm = j_at(&[(i, 1.0), (k, -1.0)]);
            let mp = j_at(&[(i, -1.0), (k, 1.0)]);
            let mm = j_at(&[(i, -1.0), (k, -1.0)]);
            h[(i, k)] = (pp - pm - mp + mm) / (4.0 * steps[i] * steps[k]);
            h[(k, i)] = h[(i, k)];
        }
    }
    // Var(x_k) = Σ_i V_ki² / λ_i over the eigenpairs of H; a direction whose curvature is
    // not clearly positive is flat, and a constant with a share in it is not determined.
    let eigen = nalgebra::SymmetricEigen::new(h);
    let largest = eigen.eigenvalues.iter().fold(0.0f64, |a, &l| a.max(l));
    let usable = j0 < FAILED && largest.is_finite() && largest > 0.0;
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
