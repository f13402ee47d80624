//! A straight prepared for its fit: its strokes cut from the recording with their samples,
//! and the plan made from their fitted series.

use super::rows::Fitted;
use super::samples::{Noise, StrokeSamples};
use super::segmentation::{TIME_TOLERANCE, stroke_starts};
use super::stroke_plans::{VELOCITY_REACH, local_fit};
use super::switching::{self, Change, SwitchRule};
use super::{
    InputError, InputOptions, Segmentation, StraightInput, StrokeFit, body_track, interpolation_gap,
};
use crate::model::Side;
use crate::model::plan::{FORMAT, Initial, Stroke, StrokePlan};
use crate::numeric::median;
use crate::recording::Recording;

/// A straight's strokes with their samples, before their series are fitted.
pub(super) struct Prepared {
    pub(super) how: Segmentation,
    pub(super) samples: Vec<StrokeSamples>,
    /// Time from the first stroke's start to the first body sample, where the plan starts.
    pub(super) trim: f64,
    /// The measured stroke changes (touchdown, crossover, lift-off), one per change, where
    /// the stance asks for them (another switch rule, double stance); else empty.
    pub(super) changes: Vec<Change>,
}

impl Prepared {
    pub(super) fn new(
        rec: &Recording,
        t0: f64,
        t1: f64,
        options: &InputOptions,
    ) -> Result<Self, InputError> {
        let body = body_track(rec)?;
        let how = options.segmentation.unwrap_or(Segmentation::best(rec));
        let mut starts = stroke_starts(rec, t0, t1, how)?;
        let end = body
            .window(t0, t1 + TIME_TOLERANCE)
            .t
            .last()
            .copied()
            .unwrap_or(t1);
        let stance = options.stance;
        let mut changes = Vec::new();
        if stance.switch != SwitchRule::Crossover || stance.double.is_some() {
            changes = switching::changes(rec, &starts, end);
            for (start, change) in starts.iter_mut().skip(1).zip(&changes) {
                start.0 = change.at(stance.switch);
            }
        }
        let mut bounds: Vec<(f64, f64, Side)> = starts
            .iter()
            .enumerate()
            .map(|(k, (t, side))| (*t, starts.get(k + 1).map_or(end, |n| n.0), *side))
            .filter(|(a, b, _)| b - a > 1e-9)
            .collect();
        if bounds.len() != starts.len() {
            // A stroke of no length dropped: the changes no longer pair with the strokes.
            changes.clear();
        }
        // The simulation starts from the measured body state: where the body sensor missed
        // the first stroke's start, the plan starts at its first body sample.
        let Some(first) = bounds.first_mut() else {
            return Err(InputError::NoStrokes { t0, t1 });
        };
        let start = body.t[body
            .t
            .partition_point(|&t| t < first.0 - TIME_TOLERANCE)
            .min(body.len() - 1)];
        if start >= first.1 {
            return Err(InputError::Stroke {
                t0: first.0,
                side: first.2.name(),
                problem: "no body samples in the first stroke for the initial state".into(),
            });
        }
        let trim = (start - first.0).max(0.0);
        let max_gap = interpolation_gap(rec);
        let noise = Noise::of(rec, body);
        let mut samples: Vec<StrokeSamples> = bounds
            .iter()
            .map(|&(s0, s1, side)| StrokeSamples::new(rec, body, (s0, s1), side, max_gap, noise))
            .collect();
        if samples.len() > 2 {
            let mut others: Vec<f64> = samples[..samples.len() - 1]
                .iter()
                .map(|s| s.duration)
                .collect();
            let typical = median(&mut others).expect("more than two strokes");
            let last = samples.last_mut().expect("more than two strokes");
            last.nominal = last.duration.max(typical);
        }
        Ok(Self {
            how,
            samples,
            trim,
            changes,
        })
    }

    /// The plan from the fitted series of every stroke.
    pub(super) fn finish(
        self,
        rec: &Recording,
        options: &InputOptions,
        [theta, u, v, w]: [Result<Vec<Fitted>, InputError>; 4],
    ) -> Result<StraightInput, InputError> {
        let (theta, u, v, w) = (theta?, u?, v?, w?);
        let (mut strokes, fits): (Vec<Stroke>, Vec<StrokeFit>) = (self.samples.iter())
            .zip(theta.into_iter().zip(u).zip(v).zip(w))
            .map(|(s, (((theta, u), v), w))| fit_stroke(s, [theta, u, v, w]))
            .unzip();
        // The first stroke's series keep their shape; the plan starts at the first body sample.
        if self.trim > 0.0 {
            let s = &mut strokes[0];
            for series in [&mut s.u, &mut s.v, &mut s.w, &mut s.theta] {
                *series = series.shifted(self.trim, s.duration);
            }
            s.t0 += self.trim;
            s.duration -= self.trim;
        }
        // Contiguity: each stroke starts exactly where the previous ends.
        for k in 1..strokes.len() {
            strokes[k].t0 = strokes[k - 1].t0 + strokes[k - 1].duration;
        }
        let first = &strokes[0];
        let (p, v) = local_fit(body_track(rec)?, first.t0, VELOCITY_REACH).ok_or_else(|| {
            InputError::Stroke {
                t0: first.t0,
                side: first.side.name(),
                problem: "no body samples around the stroke start for the initial state".into(),
            }
        })?;
        let plan = StrokePlan {
            format: FORMAT.into(),
            params: options.params,
            initial: Initial {
                x: p[0],
                y: p[1],
                vx: v[0],
                vy: v[1],
            },
            dt: options.dt,
            double_stance: (options.stance.double)
                .filter(|_| self.changes.len() + 1 == strokes.len())
                .map(|double| {
                    switching::double_stance(rec, &strokes, &self.changes, double, options.dt)
                }),
            strokes,
        };
        plan.validate()?;
        Ok(StraightInput {
            plan,
            segmentation: self.how,
            strokes: fits,
        })
    }
}

/// One stroke's input from its fitted θ, u, v and w.
pub(super) fn fit_stroke(s: &StrokeSamples, [theta, u, v, w]: [Fitted; 4]) -> (Stroke, StrokeFit) {
    let fit = StrokeFit {
        side: s.side,
        t0: s.t0,
        duration: s.duration,
        skate_samples: s.tau.len(),
        body_samples: s.body_tau.len(),
        harmonics: u.harmonics,
        rms: [u.rms, v.rms, w.rms, theta.rms],
        pooled: u.pooled || w.pooled,
    };
    let stroke = Stroke {
        side: s.side,
        t0: s.t0,
        duration: s.duration,
        u: u.series,
        v: v.series,
        w: w.series,
        theta: theta.series,
    };
    (stroke, fit)
}
