//! Intervals: profiles of J (and the sensitivity curves of fig. 40), the curvature of J at
//! the optimum, the leave-one-segment-out spread and the spread over replicates of the model
//! input, and the effective number of independent samples behind them.

use super::constants::{Bounded, Constant, StartOffset, Trial};
use super::linearised::{Linearised, box_quadratic};
use super::objective::{self, objective};
use super::{FAILED, Fit, Fitter, Segment, Weighting};
use crate::compare::Variable;
use crate::model::{Run, StrokePlan};
use nalgebra::DMatrix;
use rayon::prelude::*;
use serde::Serialize;

/// One point of a profile or sensitivity curve (fig. 40).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct ProfilePoint {
    pub value: f64,
    pub j: f64,
}

/// J along each fitted constant's range.
pub type Profiles = Vec<(Constant, Vec<ProfilePoint>)>;

/// Points per profile.
const PROFILE_POINTS: usize = 21;
/// Model runs after which a fit stops looking for a better optimum.
const MAX_EVALUATIONS: usize = 20_000;
/// Where the curvature's optimum is checked: these shares of the way from it to each end of
/// its interval.
const VALLEY_STEPS: [f64; 3] = [0.25, 0.5, 1.0];
/// Most moves of the optimum along its intervals.
pub(super) const VALLEY_MOVES: usize = 4;
/// Fewest segments for the leave-one-out check of the intervals.
const LEAVE_ONE_OUT: usize = 3;

/// `PROFILE_POINTS` values evenly over `(lo, hi)`.
fn grid((lo, hi): (f64, f64)) -> impl Iterator<Item = f64> {
    (0..PROFILE_POINTS).map(move |i| lo + (hi - lo) * i as f64 / (PROFILE_POINTS - 1) as f64)
}

impl Fitter<'_> {
    /// Profiles of J for each constant (the others and the start offsets re-fitted at every
    /// point), moving the optimum to any profile point lower than it (a valley the minimiser
    /// left early) and profiling again from there, until none is lower or the runs reach
    /// `MAX_EVALUATIONS`.
    pub(super) fn profile(&mut self) -> Profiles {
        let single = self.options.single();
        loop {
            let (j_min, _) = self.objective(&self.trial, &self.starts);
            let points: Vec<(usize, f64)> = (0..self.constants.len())
                .flat_map(|k| grid(self.constants[k].1).map(move |value| (k, value)))
                .collect();
            let descents = self.profile_points(&points, &single);
            let mut better: Option<(f64, Trial, Vec<StartOffset>)> = None;
            let mut profiles: Profiles = (self.constants.iter())
                .map(|(c, _)| (*c, Vec::with_capacity(PROFILE_POINTS)))
                .collect();
            for (&(k, value), (j, at, at_starts)) in points.iter().zip(descents) {
                if j < j_min * (1.0 - 1e-6) && better.as_ref().is_none_or(|b| j < b.0) {
                    better = Some((j, at, at_starts));
                }
                profiles[k].1.push(ProfilePoint {
                    value,
                    j: j.min(FAILED),
                });
            }
            match better {
                Some((_, from, from_starts)) if self.evaluations() < MAX_EVALUATIONS => {
                    let (_, t, s) =
                        self.minimise((from, &from_starts), self.constants, &single, &|_| {});
                    (self.trial, self.starts) = (t, s);
                }
                _ => return profiles,
            }
        }
    }

    /// Points of the profiles: for each `(k, value)`, constant `k` held at `value` and the
    /// others (and the start offsets) re-fitted from the optimum; each a descent of its own,
    /// on the cores at once.
    fn profile_points(
        &self,
        points: &[(usize, f64)],
        options: &super::FitOptions,
    ) -> Vec<(f64, Trial, Vec<StartOffset>)> {
        points
            .par_iter()
            .map(|&(k, value)| {
                let others: Vec<Bounded> = (self.constants.iter().enumerate())
                    .filter(|(i, _)| *i != k)
                    .map(|(_, x)| *x)
                    .collect();
                let mut t = self.trial;
                t.set(self.constants[k].0, value);
                self.minimise((t, &self.starts), &others, options, &|_| {})
            })
            .collect()
    }

    /// Looks for a lower J inside the curvature intervals `ranges`, which the first descent
    /// can miss where J is flat (k1 against μ at one speed): for each constant, J at
    /// [`VALLEY_STEPS`] of the way to each end of its interval with the others moved along
    /// the curvature's profile path (where the quadratic model says they go), one model
    /// run per point; from the lowest point below the optimum, if any, the constants are
    /// fitted again. Returns J before and after where it moved (the profile method finds such
    /// a point too: one optimum, whichever intervals are asked for). `h` is the curvature
    /// and `j_min` the J at the optimum.
    pub(super) fn valley_check(
        &mut self,
        h: &DMatrix<f64>,
        j_min: f64,
        ranges: &[(f64, f64)],
    ) -> Option<(f64, f64)> {
        let constants = self.constants;
        let value: Vec<f64> = constants.iter().map(|(c, _)| self.trial.get(*c)).collect();
        let room: Vec<(f64, f64)> = (constants.iter().zip(&value))
            .map(|((_, (lo, hi)), v)| (lo - v, hi - v))
            .collect();
        let points: Vec<Trial> = (ranges.iter().enumerate())
            .flat_map(|(k, (lo, hi))| {
                let v = value[k];
                VALLEY_STEPS
                    .into_iter()
                    .flat_map(move |f| [f * (lo - v), f * (hi - v)])
                    .filter(move |d| d.abs() > 1e-9 * v.abs().max(1e-9))
                    .map(move |d| (k, d))
            })
            .map(|(k, d)| {
                let (_, delta) = quadratic_profile(h, &room, k, d);
                let mut t = self.trial;
                for ((c, (lo, hi)), (v, dv)) in constants.iter().zip(value.iter().zip(&delta)) {
                    t.set(*c, (v + dv).clamp(*lo, *hi));
                }
                t
            })
            .collect();
        let (j, from) = (points.par_iter())
            .map(|t| (self.objective(t, &self.starts).0, *t))
            .filter(|(j, _)| *j < j_min * (1.0 - 1e-6))
            .min_by(|a, b| a.0.total_cmp(&b.0))?;
        let single = self.options.single();
        let starts = self.starts.clone();
        let (j_after, t, s) = self.minimise((from, &starts), constants, &single, &|_| {});
        if j_after.min(j) >= j_min {
            return None;
        }
        (self.trial, self.starts) = (t, s);
        Some((j_min, j_after))
    }

    /// Intervals from the curvature of J at the optimum: with `r` the residuals of the
    /// least-squares problem and `G = 2 JᵀJ` their Gauss–Newton Hessian in the constants and
    /// the start offsets, the offsets are profiled out (`H = G_cc - G_cs G_ss⁻¹ G_sc`, the
    /// curvature of the profile in the constants), so that near the optimum
    /// `J ≈ J_min + ½ δᵀ H δ`. A constant's interval is where the profile of that quadratic,
    /// the other constants re-fitted within their bounds ([`quadratic_profile`]), stays below
    /// `J_min + dj`: without bounds `x̂ ± sqrt(2 dj (H⁻¹)_kk)`; with them, a direction in
    /// which J is flat (k1 against μ at one speed) ends where another constant meets its
    /// bound, as the profiles of J end there. `h` is the `H` of [`Linearised::quadratic`] at the optimum;
    /// without one every interval is the constant's whole range.
    pub(super) fn curvature_intervals(&self, h: Option<&DMatrix<f64>>, dj: f64) -> Vec<(f64, f64)> {
        let constants = self.constants;
        let n = constants.len();
        let Some(h) = h else {
            return constants.iter().map(|(_, b)| *b).collect();
        };
        let value: Vec<f64> = constants.iter().map(|(c, _)| self.trial.get(*c)).collect();
        // Each constant's move to either bound, the others free within theirs.
        let room: Vec<(f64, f64)> = (constants.iter().zip(&value))
            .map(|((_, (lo, hi)), v)| (lo - v, hi - v))
            .collect();
        (0..n)
            .map(|k| {
                let (lo, hi) = constants[k].1;
                let reach = |side: f64| {
                    let limit = if side < 0.0 { room[k].0 } else { room[k].1 };
                    let rise = |d: f64| quadratic_profile(h, &room, k, d).0;
                    if rise(limit) <= dj {
                        return limit;
                    }
                    // The profile is convex in the constant: bisect for its crossing of dj.
                    let (mut inside, mut outside) = (0.0, limit);
                    for _ in 0..60 {
                        let mid = 0.5 * (inside + outside);
                        if rise(mid) <= dj {
                            inside = mid;
                        } else {
                            outside = mid;
                        }
                    }
                    outside
                };
                (
                    (value[k] + reach(-1.0)).clamp(lo, hi),
                    (value[k] + reach(1.0)).clamp(lo, hi),
                )
            })
            .collect()
    }

    /// Half-widths of 95 % jackknife intervals: the constants re-fitted without each segment
    /// in turn, `t₀.₉₇₅,ₙ₋₁ sqrt((n-1)/n Σ (θ_i - θ̄)²)`. The intervals from J assume that
    /// only measurement noise separates model and data; where the model input itself is off
    /// (built from sparse, noisy skate samples), that error differs from straight to straight
    /// and shows up here. Each re-fit is the minimum within the bounds of the Gauss–Newton
    /// model of the other segments' J at the optimum ([`Linearised::quadratic`]): the
    /// linearised jackknife, from the one Jacobian the curvature has too (`linearised`, the
    /// model at the optimum where the fit has it; else made here), where a descent per
    /// segment took hundreds of model runs (a full descent where the Jacobian cannot be had).
    /// Zero with fewer than `LEAVE_ONE_OUT` segments.
    pub(super) fn leave_one_out(&self, linearised: Option<Linearised>) -> Vec<f64> {
        let n = self.segments.len();
        if n < LEAVE_ONE_OUT || self.constants.is_empty() {
            return vec![0.0; self.constants.len()];
        }
        let linearised = linearised.or_else(|| self.linearised());
        let estimates: Vec<Vec<f64>> = (0..n)
            .into_par_iter()
            .map(|k| {
                if let Some(values) = (linearised.as_ref())
                    .and_then(|l| l.quadratic(Some(k)))
                    .map(|quadratic| self.stepped_by(quadratic))
                {
                    return values;
                }
                let rest = all_but(self.segments, k);
                let schedules = all_but(&self.schedules, k);
                let without = self.on(&rest, schedules, all_but(&self.starts, k));
                let values = without.refit();
                self.count(without.evaluations());
                values
            })
            .collect();
        (0..self.constants.len())
            .map(|c| {
                let values: Vec<f64> = estimates.iter().map(|e| e[c]).collect();
                let mean = values.iter().sum::<f64>() / n as f64;
                let variance = (n - 1) as f64 / n as f64
                    * values.iter().map(|v| (v - mean).powi(2)).sum::<f64>();
                student_t975(n - 1) * variance.sqrt()
            })
            .collect()
    }

    /// Widens `fitted`'s intervals to how far the constants move when the model input is
    /// built again from the measurement with its noise added once more: `replicates` holds
    /// one set of plans per replicate (one per segment, in order), each re-fitted against the
    /// same measurement by one Gauss–Newton step from the optimum ([`Fitter::stepped`]). Half-widths `t₀.₉₇₅,B sqrt(Σ (θ_b - θ̂)² / B)`:
    /// added noise of the measurement's own level moves the input, and through it the fit,
    /// about as much as the noise already in it did. The intervals from J and the
    /// leave-one-out spread assume the input exact or its errors different from straight to
    /// straight; built from sparse skate samples, its errors at the stroke ends can be shared
    /// by all straights and pull every straight the same way, so only this shows them.
    pub fn widen_to_input_spread(&self, fitted: &mut Fit, replicates: &[Vec<StrokePlan>]) {
        if replicates.is_empty() {
            return;
        }
        let constants = self.constants;
        let refits: Vec<(Vec<f64>, usize)> = replicates
            .par_iter()
            .map(|plans| {
                let again: Vec<Segment> = (self.segments.iter().zip(plans))
                    .map(|(s, plan)| Segment {
                        plan: plan.clone(),
                        measurement: s.measurement.clone(),
                    })
                    .collect();
                let schedules = objective::schedules(&again);
                let mut replicate = self.on(&again, schedules, fitted.starts.clone());
                replicate.trial = fitted.trial;
                (replicate.stepped(), replicate.evaluations())
            })
            .collect();
        let mut squares = vec![0.0; constants.len()];
        let mut evaluations = 0;
        for (values, runs) in refits {
            evaluations += runs;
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
        fitted.evaluations += evaluations;
    }
}

/// The rise `min ½ δᵀ H δ` of the quadratic model of J with constant `k` moved by `d`, the
/// others moved within `room` (their distances to their bounds) to lower it as far as they
/// can ([`box_quadratic`] without a slope). Also the move `δ` of every constant there.
pub(super) fn quadratic_profile(
    h: &DMatrix<f64>,
    room: &[(f64, f64)],
    k: usize,
    d: f64,
) -> (f64, Vec<f64>) {
    box_quadratic(h, &vec![0.0; room.len()], room, Some((k, d)))
}

/// `items` without the one at `k`.
fn all_but<T: Clone>(items: &[T], k: usize) -> Vec<T> {
    let mut rest = items.to_vec();
    rest.remove(k);
    rest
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
) -> Profiles {
    constants
        .iter()
        .map(|(c, bounds)| {
            let points = grid(*bounds)
                .map(|value| {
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

/// Where the profile stays under `threshold` around `value` (the optimum, J = `j_min`), by
/// interpolation between profile points; a side that never crosses reaches the bound.
pub(super) fn interval(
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
pub(super) fn effective_samples(segments: &[Segment], runs: &[Run]) -> f64 {
    segments
        .iter()
        .zip(runs)
        .map(|(s, run)| {
            let r: Vec<f64> = (s.measurement.pairs(run, 0.0).of(Variable::XB).iter())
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
