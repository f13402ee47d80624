//! Intervals: profiles of J (and the sensitivity curves of fig. 40), the curvature of J at
//! the optimum, the leave-one-segment-out spread and the spread over replicates of the model
//! input, and the effective number of independent samples behind them.

use super::constants::{Bounded, Constant, StartOffset, Trial};
use super::objective::{Problem, objective};
use super::{FAILED, Fit, Fitter, Segment, Start, Weighting, started};
use crate::compare::Variable;
use crate::model::{Run, StrokePlan};
use levenberg_marquardt::LeastSquaresProblem;
use nalgebra::DMatrix;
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
            let (j_min, _) = objective(
                &started(self.segments, &self.starts),
                &self.trial,
                single.weighting,
            );
            let mut profiles = Vec::new();
            let mut better: Option<(f64, Trial, Vec<StartOffset>)> = None;
            for (k, (c, bounds)) in self.constants.iter().enumerate() {
                let others: Vec<Bounded> = (self.constants.iter().enumerate())
                    .filter(|(i, _)| *i != k)
                    .map(|(_, x)| *x)
                    .collect();
                let mut points = Vec::with_capacity(PROFILE_POINTS);
                for value in grid(*bounds) {
                    let mut t = self.trial;
                    t.set(*c, value);
                    let (j, at, at_starts) =
                        self.minimise((t, &self.starts), &others, &single, &mut |_| {});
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
                Some((_, from, from_starts)) if self.evaluations() < MAX_EVALUATIONS => {
                    let (_, t, s) =
                        self.minimise((from, &from_starts), self.constants, &single, &mut |_| {});
                    (self.trial, self.starts) = (t, s);
                }
                _ => return profiles,
            }
        }
    }

    /// Intervals from the curvature of J at the optimum: with `r` the residuals of the
    /// least-squares problem and `G = 2 JᵀJ` their Gauss–Newton Hessian in the constants and
    /// the start offsets, the offsets are profiled out (`H = G_cc - G_cs G_ss⁻¹ G_sc`, the
    /// curvature of the profile in the constants); a constant's profile is then
    /// `J_min + (x - x̂)² / (2 (H⁻¹)_kk)`, which reaches `J_min + dj` at
    /// `x̂ ± sqrt(2 dj (H⁻¹)_kk)`. Where H is singular (J flat in some direction) the
    /// constants with a share in that direction get their whole range.
    pub(super) fn curvature_intervals(&self, dj: f64) -> Vec<(f64, f64)> {
        let constants = self.constants;
        let n = constants.len();
        let fit_start = self.options.start == Start::Fitted;
        let mut problem = Problem::new(
            self.segments,
            self.trial,
            constants,
            self.options.weighting,
            fit_start,
            &self.evaluations,
        );
        let x = problem.encode(&self.trial, &self.starts);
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
                let value = self.trial.get(*c);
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

    /// Half-widths of 95 % jackknife intervals: the constants re-fitted without each segment
    /// in turn (from the optimum), `t₀.₉₇₅,ₙ₋₁ sqrt((n-1)/n Σ (θ_i - θ̄)²)`. The intervals
    /// from J assume that only measurement noise separates model and data; where the model
    /// input itself is off (built from sparse, noisy skate samples), that error differs from
    /// straight to straight and shows up here. Zero with fewer than `LEAVE_ONE_OUT` segments.
    pub(super) fn leave_one_out(&self) -> Vec<f64> {
        let n = self.segments.len();
        if n < LEAVE_ONE_OUT || self.constants.is_empty() {
            return vec![0.0; self.constants.len()];
        }
        let estimates: Vec<Vec<f64>> = (0..n)
            .map(|k| {
                let rest = all_but(self.segments, k);
                let without = self.on(&rest, all_but(&self.starts, k));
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
    /// one set of plans per replicate (one per segment, in order), each refitted from the
    /// optimum against the same measurement. Half-widths `t₀.₉₇₅,B sqrt(Σ (θ_b - θ̂)² / B)`:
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
        let mut squares = vec![0.0; constants.len()];
        let mut evaluations = 0;
        for plans in replicates {
            let again: Vec<Segment> = (self.segments.iter().zip(plans))
                .map(|(s, plan)| Segment {
                    plan: plan.clone(),
                    measurement: s.measurement.clone(),
                })
                .collect();
            let mut replicate = self.on(&again, fitted.starts.clone());
            replicate.trial = fitted.trial;
            let values = replicate.refit();
            evaluations += replicate.evaluations();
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
