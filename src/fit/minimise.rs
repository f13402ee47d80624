//! The minimisation: Levenberg–Marquardt on J as a sum of squares, from several starting
//! points, and the one-descent refits from an optimum.

use super::constants::{Bounded, StartOffset, Trial};
use super::objective::Problem;
use super::{FitOptions, Fitter, Start};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use rayon::prelude::*;

impl Fitter<'_> {
    /// Minimises J over `free` constants (others as in `from`) and, per `options.start`, the
    /// segments' start offsets, by Levenberg–Marquardt from `options.starts` starting points
    /// (the first at `from`, the others spread over the bounds); stops where J or the point
    /// moves by less than 1e-8 relative, or after 20 iterations without progress per
    /// parameter. Returns J, the trial and the offsets; `progress` hears of each finished start.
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
                let mut problem = Problem::new(self, start, free, options.weighting, fit_start);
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
