//! Feedback for a coach from a measured straight: what the same athlete at the same mean
//! leg power gains with the optimal technique, and what each of the measured technique's
//! figures costs when put back into the optimum one at a time.

use super::{Athlete, Evaluation, Knobs};
use crate::replay::Replay;
use serde::Serialize;

/// The measured straight's technique, as the model runs it from the measurement.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Measured {
    /// The model's mean speed on the straight's input [m/s].
    pub mean_speed: f64,
    /// Its mean leg power P_h [W].
    pub mean_power: f64,
    /// Mean stroke time [s].
    pub stroke_time: f64,
    /// Mean push-off angle at take-off over the complete strokes [rad].
    pub push_off_angle: Option<f64>,
    /// Mean height of B over the straight [m].
    pub height: f64,
}

/// The measured technique of straight `k`; why there is none.
pub fn measured(replay: &Replay, k: usize) -> Result<Measured, String> {
    let s = replay.straights.get(k).ok_or("no such straight")?;
    let plan = s.plan.as_ref().map_err(|e| e.to_string())?;
    let run = s.run.as_ref().map_err(|e| e.to_string())?;
    let samples = &run.samples;
    let (first, last) = (
        samples.first().ok_or("an empty run")?,
        samples.last().ok_or("an empty run")?,
    );
    let n = samples.len() as f64;
    let angles: Vec<f64> = match replay.stroke_table(k, None) {
        Some(Ok(table)) => (table.strokes.iter())
            .filter(|r| r.measured.complete)
            .filter_map(|r| r.measured.figures.theta_takeoff)
            .collect(),
        _ => Vec::new(),
    };
    Ok(Measured {
        mean_speed: (last.y_b - first.y_b) / (last.t - first.t).max(1e-9),
        mean_power: samples.iter().map(|x| x.p_h).sum::<f64>() / n,
        stroke_time: plan.strokes.iter().map(|s| s.duration).sum::<f64>()
            / plan.strokes.len().max(1) as f64,
        push_off_angle: (!angles.is_empty())
            .then(|| angles.iter().sum::<f64>() / angles.len() as f64),
        height: samples.iter().map(|x| x.z_b).sum::<f64>() / n,
    })
}

/// One of the measured figures put into the optimum technique.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Change {
    pub knob: &'static str,
    pub measured: f64,
    pub optimal: f64,
    /// The optimum's mean speed and power with this figure as measured [m/s, W].
    pub mean_speed: f64,
    pub mean_power: f64,
}

/// Each measured figure (stroke time, push-off angle, height) in place of the optimum's,
/// the others kept: the speed and power it gives, largest loss first.
pub fn one_at_a_time(
    optimum: &Knobs,
    measured: &Measured,
    athlete: &Athlete,
    strokes: usize,
) -> Vec<Change> {
    let mut candidates: Vec<(&'static str, f64, f64, Knobs)> = vec![(
        "stroke time [s]",
        measured.stroke_time,
        optimum.stroke_time,
        Knobs {
            stroke_time: measured.stroke_time,
            ..*optimum
        },
    )];
    if let Some(theta) = measured.push_off_angle {
        candidates.push((
            "push-off angle [rad]",
            theta,
            optimum.theta,
            Knobs { theta, ..*optimum },
        ));
    }
    candidates.push((
        "height of B [m]",
        measured.height,
        optimum.height,
        Knobs {
            height: measured.height.min(athlete.leg_max),
            ..*optimum
        },
    ));
    let mut changes: Vec<Change> = (candidates.into_iter())
        .filter_map(|(knob, measured, optimal, knobs)| {
            let e = Evaluation::of(&knobs.plan(athlete, strokes))?;
            Some(Change {
                knob,
                measured,
                optimal,
                mean_speed: e.mean_speed,
                mean_power: e.mean_power,
            })
        })
        .collect();
    changes.sort_by(|a, b| a.mean_speed.total_cmp(&b.mean_speed));
    changes
}
