//! A recording with the model run over each of its straights: what the scene, the app and the
//! Rerun export replay. The model input of a straight is its attached stroke plan (synthetic
//! truth or a saved fit) when there is one, else the appendix-T input built from measurement.
//! [`Overrides`] change the constants or the upper-body motion and re-run one straight.

use crate::model::{
    Params, Run, Sample, SimulatedUpperBody, SimulationError, StrokePlan, simulate,
};
use crate::model_input::{
    InputError, InputOptions, Segmentation, Stance, session_input, straights,
};
use crate::strokes::{StraightStrokes, StrokesError, stroke_table};
use std::sync::Arc;

/// Why a straight has no model input or no model run.
#[derive(Clone, Debug, thiserror::Error)]
pub enum ReplayError {
    /// No model input could be built from the measurement.
    #[error(transparent)]
    Input(Arc<InputError>),
    /// The model did not run on the input.
    #[error(transparent)]
    Simulation(Arc<SimulationError>),
}
use crate::recording::Recording;

/// Changes applied to every straight's model input before it runs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Overrides {
    /// Constants replacing each plan's own; `None` keeps them.
    pub params: Option<Params>,
    /// Simulated upper-body motion replacing the plan's `w`; `None` keeps it.
    pub upper_body: Option<SimulatedUpperBody>,
}

impl Overrides {
    /// `plan` with these changes.
    pub fn apply(&self, plan: &StrokePlan) -> StrokePlan {
        let mut plan = match &self.upper_body {
            Some(motion) => plan.with_upper_body(motion),
            None => plan.clone(),
        };
        if let Some(p) = self.params {
            plan.params = p;
        }
        plan
    }
}

/// One straight and the model's account of it.
#[derive(Clone, Debug)]
pub struct StraightModel {
    pub t0: f64,
    pub t1: f64,
    /// The model input as recorded or built from measurement; `Err` says why there is none.
    pub plan: Result<StrokePlan, ReplayError>,
    /// The simulated straight (the plan with the overrides applied); `Err` says why there is none.
    pub run: Result<Run, ReplayError>,
}

impl StraightModel {
    /// Simulates the plan with `overrides`.
    pub fn simulate(&self, overrides: &Overrides) -> Result<Run, ReplayError> {
        run_plan(&self.plan, overrides)
    }
}

/// `plan` with `overrides`, simulated.
fn run_plan(
    plan: &Result<StrokePlan, ReplayError>,
    overrides: &Overrides,
) -> Result<Run, ReplayError> {
    let plan = plan.as_ref().map_err(Clone::clone)?;
    simulate(&overrides.apply(plan)).map_err(|e| ReplayError::Simulation(Arc::new(e)))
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
        Self::with_overrides(recording, &Overrides::default())
    }

    /// Runs the model with `params` replacing each plan's constants (`None` keeps them).
    pub fn with_params(recording: Recording, params: Option<Params>) -> Self {
        let overrides = Overrides {
            params,
            upper_body: None,
        };
        Self::with_overrides(recording, &overrides)
    }

    /// Runs the model over every straight with `overrides`.
    pub fn with_overrides(recording: Recording, overrides: &Overrides) -> Self {
        Self::with_input(recording, overrides, None)
    }

    /// Runs the model over every straight with `overrides`, its input the attached plan
    /// where there is one and `stance` is `None`, else built from the measurement with
    /// `stance` (a switch rule, double stance).
    pub fn with_input(recording: Recording, overrides: &Overrides, stance: Option<Stance>) -> Self {
        let spans = straights(&recording);
        let attached = if stance.is_some() {
            0
        } else {
            recording.plans.len()
        };
        // Straights without a stored plan get one from the measurement, built together.
        let mut inputs = if attached < spans.len() {
            let options =
                InputOptions::new(recording.meta.params()).with_stance(stance.unwrap_or_default());
            session_input(&recording, &spans, &options)
        } else {
            Vec::new()
        }
        .into_iter();
        let straights = (spans.into_iter().enumerate())
            .map(|(k, (t0, t1))| {
                let input = inputs.next();
                let plan = match recording.plans.get(k).filter(|_| k < attached) {
                    Some(plan) => Ok(plan.clone()),
                    None => input
                        .expect("an input per straight")
                        .map(|input| input.plan)
                        .map_err(|e| ReplayError::Input(Arc::new(e))),
                };
                let run = run_plan(&plan, overrides);
                StraightModel { t0, t1, plan, run }
            })
            .collect();
        Self {
            recording,
            straights,
        }
    }

    /// Re-runs straight `k` with `overrides` and returns its previous run.
    pub fn rerun(&mut self, k: usize, overrides: &Overrides) -> Option<Result<Run, ReplayError>> {
        let straight = self.straights.get_mut(k)?;
        let run = straight.simulate(overrides);
        Some(std::mem::replace(&mut straight.run, run))
    }

    /// Index of the straight containing `t`, else of the nearest one.
    pub fn straight_index(&self, t: f64) -> Option<usize> {
        let distance = |s: &StraightModel| (s.t0 - t).max(t - s.t1).max(0.0);
        (0..self.straights.len())
            .min_by(|&a, &b| distance(&self.straights[a]).total_cmp(&distance(&self.straights[b])))
    }

    /// The straight containing `t`, else the nearest one.
    pub fn straight_at(&self, t: f64) -> Option<&StraightModel> {
        self.straight_index(t).map(|k| &self.straights[k])
    }

    /// The model sample nearest to `t` in its straight.
    pub fn sample_at(&self, t: f64) -> Option<&Sample> {
        let run = self.straight_at(t)?.run.as_ref().ok()?;
        nearest_sample(run, t)
    }

    /// The stroke table of straight `k`: its measured strokes beside its model run's, the
    /// measured work audited at the plan's constants; `how` overrides the segmentation.
    pub fn stroke_table(
        &self,
        k: usize,
        how: Option<Segmentation>,
    ) -> Option<Result<StraightStrokes, StrokesError>> {
        let s = self.straights.get(k)?;
        let params = (s.plan.as_ref()).map_or_else(|_| self.recording.meta.params(), |p| p.params);
        let run = s.run.as_ref().ok();
        Some(stroke_table(
            &self.recording,
            k,
            (s.t0, s.t1),
            run,
            &params,
            how,
        ))
    }

    /// First and last time of the session.
    pub fn time_range(&self) -> (f64, f64) {
        self.recording.time_range().unwrap_or((0.0, 0.0))
    }
}

/// The sample of `run` nearest to `t`.
pub fn nearest_sample(run: &Run, t: f64) -> Option<&Sample> {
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
