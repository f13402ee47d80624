//! The Gauss–Newton model of J around a trial: from one Jacobian of the least-squares
//! residuals, the curvature of J at the optimum and the one-step re-fits of the jackknife
//! (a segment left out) and of the input replicates (the input built again), each the
//! minimum of a quadratic within the constants' bounds.

use super::objective::Problem;
use super::{Fitter, Start};
use levenberg_marquardt::LeastSquaresProblem;
use nalgebra::{DMatrix, DVector};

/// The gradient `ĝ` and curvature `H` of J in the constants, the start offsets profiled
/// out: `J(δ) ≈ J₀ + ĝᵀδ + ½ δᵀ H δ`.
pub(super) type Quadratic = (DVector<f64>, DMatrix<f64>);

/// Each segment's share of the Gauss–Newton model of J at a trial: with `r` its
/// least-squares residuals and `J` their Jacobian in the constants (in their own units, not
/// the bounds-mapped ones) and the start offsets, `g = 2 Jᵀr` and `G = 2 JᵀJ`. J is the sum
/// of the segments' squares, so any set of segments has the sum of their shares.
pub(super) struct Linearised {
    /// The number of fitted constants: the first columns.
    constants: usize,
    /// Per segment, `(g, G)` over the constants and every segment's offsets.
    shares: Vec<(DVector<f64>, DMatrix<f64>)>,
}

impl Fitter<'_> {
    /// The Gauss–Newton model of J at the fitter's trial and starts; `None` where the
    /// Jacobian cannot be had.
    pub(super) fn linearised(&self) -> Option<Linearised> {
        let constants = self.constants;
        let fit_start = self.options.start == Start::Fitted;
        let mut problem = Problem::new(
            self,
            self.trial,
            constants,
            self.options.weighting,
            fit_start,
        );
        let x = problem.encode(&self.trial, &self.starts);
        problem.set_params(&x);
        let mut jac = problem.jacobian()?;
        let residuals = problem.residuals()?;
        // From the bounds-mapped coordinates back to the constants: dc/dx = (hi - lo) cos(x)/2.
        for (col, (_, (lo, hi))) in constants.iter().enumerate() {
            let slope = 0.5 * (hi - lo) * x[col].cos();
            jac.column_mut(col).unscale_mut(slope);
        }
        let mut first = 0;
        let shares = (problem.rows_per_segment().into_iter())
            .map(|rows| {
                let j = jac.rows(first, rows);
                let r = residuals.rows(first, rows);
                first += rows;
                (2.0 * j.transpose() * r, 2.0 * j.transpose() * j)
            })
            .collect();
        Some(Linearised {
            constants: constants.len(),
            shares,
        })
    }

    /// The constants at the minimum within their bounds of `quadratic`, a model of J around
    /// the fitter's trial ([`box_quadratic`]): one Gauss–Newton step from there.
    pub(super) fn stepped_by(&self, (gradient, h): Quadratic) -> Vec<f64> {
        let value: Vec<f64> = (self.constants.iter())
            .map(|(c, _)| self.trial.get(*c))
            .collect();
        let room: Vec<(f64, f64)> = (self.constants.iter().zip(&value))
            .map(|((_, (lo, hi)), v)| (lo - v, hi - v))
            .collect();
        let (_, delta) = box_quadratic(&h, gradient.as_slice(), &room, None);
        (value.iter().zip(delta).zip(self.constants))
            .map(|((v, d), (_, (lo, hi)))| (v + d).clamp(*lo, *hi))
            .collect()
    }

    /// The constants re-fitted by one Gauss–Newton step from the fitter's trial (the optimum
    /// of a fit on other data: a replicate of its input), one model run with tangents per
    /// segment where a full descent takes tens; a full descent ([`Fitter::refit`]) where the
    /// Jacobian cannot be had.
    pub(super) fn stepped(&self) -> Vec<f64> {
        match self.linearised().and_then(|l| l.quadratic(None)) {
            Some(quadratic) => self.stepped_by(quadratic),
            None => self.refit(),
        }
    }
}

impl Linearised {
    /// The model of J over every segment but `without`, the start offsets moved to their
    /// minimum for each move `δ` of the constants (`δ_s = -G_ss⁻¹ (g_s + G_sc δ)`): `ĝ = g_c -
    /// G_cs G_ss⁻¹ g_s`, `H = G_cc - G_cs G_ss⁻¹ G_sc` (a left-out segment's offsets have no
    /// rows, and the pseudo-inverse leaves them be). `None` where it is not finite.
    pub(super) fn quadratic(&self, without: Option<usize>) -> Option<Quadratic> {
        let (g0, big_g0) = self.shares.first()?;
        let (mut g, mut big_g) = (
            DVector::zeros(g0.len()),
            DMatrix::zeros(big_g0.nrows(), big_g0.ncols()),
        );
        for (k, (gk, big_gk)) in self.shares.iter().enumerate() {
            if Some(k) != without {
                g += gk;
                big_g += big_gk;
            }
        }
        let (n, columns) = (self.constants, big_g.ncols());
        let (gradient, h) = if columns > n {
            let gcs = big_g.view((0, n), (n, columns - n)).into_owned();
            let gss = big_g.view((n, n), (columns - n, columns - n)).into_owned();
            let inverse = gss
                .pseudo_inverse(1e-12)
                .unwrap_or_else(|_| DMatrix::zeros(columns - n, columns - n));
            let through_offsets = &gcs * inverse;
            (
                g.rows(0, n) - &through_offsets * g.rows(n, columns - n),
                big_g.view((0, 0), (n, n)).into_owned() - through_offsets * gcs.transpose(),
            )
        } else {
            (g, big_g)
        };
        let finite = h.iter().chain(gradient.iter()).all(|x| x.is_finite());
        finite.then_some((gradient, h))
    }
}

/// The minimum of `gᵀδ + ½ δᵀ H δ` over moves `δ` within `room` (each constant's distances
/// to its bounds), with constant `k` held at `d` where `held` says. Exactly, over every
/// face of the box: each other constant free or at one of its bounds, the free ones at the
/// minimum of the quadratic on that face (the pseudo-inverse where J is flat there); the
/// lowest that stays inside the box is the minimum (the quadratic is convex, and a fit has a
/// handful of constants, so the faces are few). Returns the value and `δ`.
pub(super) fn box_quadratic(
    h: &DMatrix<f64>,
    g: &[f64],
    room: &[(f64, f64)],
    held: Option<(usize, f64)>,
) -> (f64, Vec<f64>) {
    let n = room.len();
    let others: Vec<usize> = (0..n)
        .filter(|&j| held.is_none_or(|(k, _)| j != k))
        .collect();
    let value = |delta: &[f64]| -> f64 {
        let mut q = 0.0;
        for i in 0..n {
            q += g[i] * delta[i];
            for j in 0..n {
                q += 0.5 * delta[i] * h[(i, j)] * delta[j];
            }
        }
        q
    };
    let mut best = (f64::INFINITY, vec![0.0; n]);
    for face in 0..3usize.pow(others.len() as u32) {
        let mut delta = vec![0.0; n];
        if let Some((k, d)) = held {
            delta[k] = d;
        }
        let mut free = Vec::new();
        let mut code = face;
        for &j in &others {
            match code % 3 {
                0 => free.push(j),
                1 => delta[j] = room[j].0,
                _ => delta[j] = room[j].1,
            }
            code /= 3;
        }
        if !free.is_empty() {
            // ∂/∂δ_free: H_ff δ_f = -g_f - H_f,fixed δ_fixed.
            let h_ff = DMatrix::from_fn(free.len(), free.len(), |a, b| h[(free[a], free[b])]);
            let rhs = DVector::from_fn(free.len(), |a, _| {
                -g[free[a]]
                    - (0..n)
                        .filter(|i| !free.contains(i))
                        .map(|i| h[(free[a], i)] * delta[i])
                        .sum::<f64>()
            });
            let Ok(inverse) = h_ff.pseudo_inverse(1e-12) else {
                continue;
            };
            let solution = inverse * rhs;
            for (a, &j) in free.iter().enumerate() {
                delta[j] = solution[a];
            }
            let inside = (free.iter())
                .all(|&j| delta[j] >= room[j].0 - 1e-12 && delta[j] <= room[j].1 + 1e-12);
            if !inside {
                continue;
            }
        }
        let q = value(&delta);
        if q < best.0 {
            best = (q, delta);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::box_quadratic;
    use crate::fit::constants::Constant;
    use crate::fit::select::{Scope, select};
    use crate::fit::{FitOptions, Fitter, Intervals};
    use crate::recording::store::RecordingFile;
    use nalgebra::DMatrix;

    /// On the bundled session's joint fit, each one-step re-fit without a straight lands
    /// where a full descent without it does: within a hundredth of the constant's interval (1e-5 of k1 found).
    #[test]
    fn one_step_re_fits_agree_with_full_descents_on_the_bundled_session() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings/sample.mcap");
        let rec = RecordingFile::open(&path).unwrap().read().unwrap();
        let params = rec.meta.params();
        let stance = Default::default();
        let selection = select(&rec, Scope::Joint, params, Default::default(), stance).unwrap();
        let job = &selection.jobs[0];
        let constants: Vec<_> = (Constant::MODEL.iter())
            .map(|c| (*c, c.default_bounds()))
            .collect();
        let options = FitOptions {
            intervals: Intervals::Curvature,
            ..FitOptions::default()
        };
        let start = crate::fit::constants::Trial::new(params);
        let mut fitter = Fitter::new(&job.segments, start, &constants, options).unwrap();
        let fit = fitter.fit(|_| {}).unwrap();
        let linearised = fitter.linearised().unwrap();
        for k in 0..job.segments.len() {
            let stepped = fitter.stepped_by(linearised.quadratic(Some(k)).unwrap());
            let rest: Vec<_> = (job.segments.iter().enumerate())
                .filter(|(i, _)| *i != k)
                .map(|(_, s)| s.clone())
                .collect();
            let starts: Vec<_> = (fit.starts.iter().enumerate())
                .filter(|(i, _)| *i != k)
                .map(|(_, s)| *s)
                .collect();
            let mut without = Fitter::new(&rest, fit.trial, &constants, options).unwrap();
            without.starts = starts;
            let descended = without.refit();
            for (((c, e), a), b) in fit.estimates.iter().zip(&stepped).zip(&descended) {
                assert!(
                    (a - b).abs() <= 0.01 * (e.hi - e.lo),
                    "without straight {}: {} stepped {a}, descended {b}, interval {e:?}",
                    k + 1,
                    c.name()
                );
            }
        }
    }

    /// Inside the box, the step is Newton's `-H⁻¹ g`; where that leaves the box, the
    /// constant meets its bound and the others move to the minimum on that face.
    #[test]
    fn box_quadratic_is_newton_inside_and_the_face_minimum_outside() {
        let h = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0]);
        let wide = [(-10.0, 10.0), (-10.0, 10.0)];
        let (_, inside) = box_quadratic(&h, &[-3.0, 0.0], &wide, None);
        // H⁻¹ = [[2, -1], [-1, 2]] / 3, so -H⁻¹ g = (2, -1).
        assert!((inside[0] - 2.0).abs() < 1e-12 && (inside[1] + 1.0).abs() < 1e-12);
        let narrow = [(-10.0, 1.0), (-10.0, 10.0)];
        let (_, face) = box_quadratic(&h, &[-3.0, 0.0], &narrow, None);
        // δ₀ on its bound 1; then 2 δ₁ + δ₀ = 0.
        assert!((face[0] - 1.0).abs() < 1e-12 && (face[1] + 0.5).abs() < 1e-12);
        let (_, held) = box_quadratic(&h, &[0.0, 0.0], &wide, Some((0, 1.0)));
        assert!((held[0] - 1.0).abs() < 1e-12 && (held[1] + 0.5).abs() < 1e-12);
    }
}
