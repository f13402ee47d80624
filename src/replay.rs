//! A recording with the model run over each of its straights: what the scene, the app and the
//! Rerun export replay. The model input of a straight is its attached stroke plan (synthetic
//! truth or a saved fit) when there is one, else the appendix-T input built from measurement.

use crate::model::{Params, Run, Sample, simulate};
use crate::model_input::{InputOptions, straight_input, straights};
use crate::recording::Recording;

/// One straight and the model's account of it.
#[derive(Clone, Debug)]
pub struct StraightModel {
    pub t0: f64,
    pub t1: f64,
    /// The simulated straight; `Err` says why there is none.
    pub run: Result<Run, String>,
}

/// A recording with its model runs.
#[derive(Clone, Debug)]
pub struct Replay {
    pub recording: Recording,
    pub straights: Vec<StraightModel>,
}

impl Replay {
    /// Runs the model over every straight of `recording` with its own constants.
    pub fn new(recording: Recording) -> Self {
        Self::with_params(recording, None)
    }

    /// Runs the model with `params` replacing each plan's constants (`None` keeps them).
    pub fn with_params(recording: Recording, params: Option<Params>) -> Self {
        let straights = straights(&recording)
            .into_iter()
            .enumerate()
            .map(|(k, (t0, t1))| {
                let plan = match recording.plans.get(k) {
                    Some(plan) => Ok(plan.clone()),
                    None => {
                        let defaults = recording.meta.params();
                        straight_input(&recording, t0, t1, &InputOptions::new(defaults))
                            .map(|input| input.plan)
                            .map_err(|e| e.to_string())
                    }
                };
                let run = plan.and_then(|mut plan| {
                    if let Some(p) = params {
                        plan.params = p;
                    }
                    simulate(&plan).map_err(|e| e.to_string())
                });
                StraightModel { t0, t1, run }
            })
            .collect();
        Self {
            recording,
            straights,
        }
    }

    /// The straight containing `t`, else the nearest one.
    pub fn straight_at(&self, t: f64) -> Option<&StraightModel> {
        let distance = |s: &StraightModel| (s.t0 - t).max(t - s.t1).max(0.0);
        self.straights
            .iter()
            .min_by(|a, b| distance(a).total_cmp(&distance(b)))
    }

    /// The model sample nearest to `t` in its straight.
    pub fn sample_at(&self, t: f64) -> Option<&Sample> {
        let run = self.straight_at(t)?.run.as_ref().ok()?;
        let s = &run.samples;
        let i = s
            .partition_point(|x| x.t < t)
            .min(s.len().saturating_sub(1));
        let best = if i > 0 && (s[i - 1].t - t).abs() <= (s[i].t - t).abs() {
            i - 1
        } else {
            i
        };
        s.get(best)
    }

    /// First and last time of the session.
    pub fn time_range(&self) -> (f64, f64) {
        self.recording.time_range().unwrap_or((0.0, 0.0))
    }
}
