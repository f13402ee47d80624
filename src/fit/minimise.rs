//! The minimisation: Levenberg–Marquardt on J as a sum of squares, from several starting
//! points, and the one-descent refits from an optimum.

use super::constants::{Bounded, StartOffset, Trial};
use super::objective::Problem;
use super::{FitOptions, Fitter, Start};
use levenberg_marquardt::LevenbergMarquardt;
use rayon::prelude::*;

/// A descent's end: the trial and the segments' start offsets.
type Descent = (Trial, Vec<StartOffset>);

/// Relative change of J (or of the point) in one iteration below which a descent has
/// converged. The intervals resolve a rise of J by `3.84 / N_eff` relative (0.09–0.38 on the
/// bundled session's straights, N_eff 10–45; 0.01 would take N_eff = 384): points whose J
/// differs by 1e-5 are a thousandth of that or less apart, as good as equal for these data.
/// Along a direction the data hardly determine, Gauss–Newton steps shrink geometrically
/// (its curvature there is mostly the residuals' own), so a tighter rule buys hundreds of
/// runs that move the constants within their intervals (by 5 % of them on the bundled
/// session at 1e-8) and J not at all.
const CONVERGED: f64 = 1e-5;
/// How close to a bound, as a fraction of the range, a converged constant is held on it.
const ON_BOUND: f64 = 1e-3;

/// Levenberg–Marquardt on `problem` until J or the point moves by less than `CONVERGED`
/// relative in an iteration, or 20 iterations per parameter pass without progress.
fn run_lm(problem: Problem) -> Problem {
    if problem.x.is_empty() {
        return problem;
    }
    LevenbergMarquardt::new()
        .with_ftol(CONVERGED)
        .with_xtol(CONVERGED)
        .with_patience(20)
        .minimize(problem)
        .0
}

impl Fitter<'_> {
    /// Minimises J over `free` constants (others as in `from`) and, per `options.start`, the
    /// segments' start offsets, by Levenberg–Marquardt from `options.starts` starting points
    /// (the first at `from`, the others spread over the bounds), each in two stages
    /// ([`Fitter::descend`]). Returns J, the trial and the offsets; `progress` hears of each
    /// finished start.
    pub(super) fn minimise(
        &self,
        (start, offsets): (Trial, &[StartOffset]),
        free: &[Bounded],
        options: &FitOptions,
        progress: &(dyn Fn(usize) + Sync),
    ) -> (f64, Trial, Vec<StartOffset>) {
        let fit_start = options.start == Start::Fitted;
        let n = free.len();
        // The starts are independent descents: on the cores at once, then the best (the
        // first of equals) in their order.
        let descents: Vec<(f64, Trial, Vec<StartOffset>)> = (0..options.starts.max(1))
            .into_par_iter()
            .map(|k| {
                let mut first = start;
                if k > 0 {
                    for (i, (c, (lo, hi))) in free.iter().enumerate() {
                        let spread = ((k * (i + 2) * 37 % 97) as f64 / 97.0) * 0.8 + 0.1;
                        first.set(*c, lo + spread * (hi - lo));
                    }
                }
                let problem = Problem::new(self, start, free, options.weighting, fit_start);
                let (trial, starts) = if n > 0 || fit_start {
                    self.descend(problem, (&first, offsets))
                } else {
                    (first, offsets.to_vec())
                };
                let j = self.objective(&trial, &starts).0;
                progress(k + 1);
                (j, trial, starts)
            })
            .collect();
        let mut best = (f64::INFINITY, start, offsets.to_vec());
        for descent in descents {
            if descent.0 < best.0 {
                best = descent;
            }
        }
        best
    }

    /// One descent of `problem` from `from`: all its parameters until they converge; then,
    /// where a constant has converged within `ON_BOUND` of its range from a bound, that
    /// constant held on the bound and the others descended again. (A constant whose optimum
    /// lies on a bound only creeps towards it: the bounds mapping leaves it no slope there,
    /// and the trust region shrinks for every parameter with it.)
    fn descend(&self, problem: Problem, (from, offsets): (&Trial, &[StartOffset])) -> Descent {
        let settled = run_lm(problem.at(from, offsets));
        let (mut trial, starts) = settled.decode(&settled.x);
        let mut rest = Vec::with_capacity(settled.free().len());
        for &(c, (lo, hi)) in settled.free() {
            let value = trial.get(c);
            if value - lo <= ON_BOUND * (hi - lo) {
                trial.set(c, lo);
            } else if hi - value <= ON_BOUND * (hi - lo) {
                trial.set(c, hi);
            } else {
                rest.push((c, (lo, hi)));
            }
        }
        if rest.len() == settled.free().len() {
            return (trial, starts);
        }
        let polished = run_lm(settled.narrowed(trial, &rest).at(&trial, &starts));
        polished.decode(&polished.x)
    }

    /// The constants re-fitted in one descent from the optimum moved off the bounds (where
    /// the bounds mapping leaves the minimiser no slope to leave them by).
    pub(super) fn refit(&self) -> Vec<f64> {
        let mut from = self.trial;
        for (c, (lo, hi)) in self.constants {
            let inside = 0.05 * (hi - lo);
            from.set(*c, self.trial.get(*c).clamp(lo + inside, hi - inside));
        }
        let (_, t, _) = self.minimise(
            (from, &self.starts),
            self.constants,
            &self.options.single(),
            &|_| {},
        );
        self.constants.iter().map(|(c, _)| t.get(*c)).collect()
    }
}
