//! Feedback for a coach from a measured straight: what the same athlete at the same mean
//! leg power gains with the optimal technique, and what each of the measured technique's
//! figures costs when put back into the optimum one at a time, the others as they were or
//! optimised again around it.

use super::{Athlete, Evaluation, Hold, Knobs, Objective, OptimizeOptions, optimize};
use crate::replay::{Replay, ReplayError};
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

/// Why a straight has no measured technique.
#[derive(Clone, Debug, thiserror::Error)]
pub enum NoTechnique {
    #[error("no such straight")]
    NoStraight,
    #[error(transparent)]
    Replay(#[from] ReplayError),
    #[error("an empty run")]
    EmptyRun,
}

/// The measured technique of straight `k`.
pub fn measured(replay: &Replay, k: usize) -> Result<Measured, NoTechnique> {
    let s = replay.straights.get(k).ok_or(NoTechnique::NoStraight)?;
    let plan = s.plan.as_ref().map_err(|e| e.clone())?;
    let run = s.run.as_ref().map_err(|e| e.clone())?;
    let samples = &run.samples;
    let (first, last) = (
        samples.first().ok_or(NoTechnique::EmptyRun)?,
        samples.last().ok_or(NoTechnique::EmptyRun)?,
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

/// `athlete` at straight `k`: its mass and constants from the straight (the recording's
/// saved fit over it, else the constants its input runs with) and its model mean leg power
/// as the limit (the peak raised to it where lower); with the straight's measured technique.
pub fn athlete_at(
    replay: &Replay,
    k: usize,
    athlete: &mut Athlete,
) -> Result<Measured, NoTechnique> {
    let measured = measured(replay, k)?;
    let s = &replay.straights[k];
    let params = (s.plan.as_ref()).map_or_else(|_| replay.recording.meta.params(), |p| p.params);
    let saved = crate::fit::saved::saved_constants(&replay.recording, s.t0, s.t1);
    let params = crate::fit::with_fitted(params, &saved);
    athlete.mass = params.mass;
    athlete.alpha = params.alpha;
    athlete.k1 = params.k1;
    athlete.mu = params.mu;
    athlete.power_mean = measured.mean_power.max(10.0);
    athlete.power_peak = athlete.power_peak.max(athlete.power_mean);
    Ok(measured)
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

/// One of the measured technique's figures, as both kinds of feedback use it.
struct Figure {
    knob: &'static str,
    /// As measured.
    measured: f64,
    /// As put into a technique (the height no higher than the leg reaches).
    value: f64,
    /// Where the knobs have it.
    of: fn(&mut Knobs) -> &mut f64,
    /// Held at a value.
    hold: fn(f64) -> Hold,
}

/// The measured figures: stroke time, push-off angle (where the straight has complete
/// strokes), height of B.
fn figures(measured: &Measured, athlete: &Athlete) -> Vec<Figure> {
    let mut figures = vec![Figure {
        knob: "stroke time [s]",
        measured: measured.stroke_time,
        value: measured.stroke_time,
        of: |k| &mut k.stroke_time,
        hold: |v| Hold {
            stroke_time: Some(v),
            ..Hold::default()
        },
    }];
    if let Some(theta) = measured.push_off_angle {
        figures.push(Figure {
            knob: "push-off angle [rad]",
            measured: theta,
            value: theta,
            of: |k| &mut k.theta,
            hold: |v| Hold {
                theta: Some(v),
                ..Hold::default()
            },
        });
    }
    figures.push(Figure {
        knob: "height of B [m]",
        measured: measured.height,
        value: measured.height.min(athlete.leg_max),
        of: |k| &mut k.height,
        hold: |v| Hold {
            height: Some(v),
            ..Hold::default()
        },
    });
    figures
}

/// `changes` with the largest loss of speed first.
fn slowest_first(mut changes: Vec<Change>) -> Vec<Change> {
    changes.sort_by(|a, b| a.mean_speed.total_cmp(&b.mean_speed));
    changes
}

/// Each measured figure (stroke time, push-off angle, height) in place of the optimum's,
/// the others kept: the speed and power it gives, largest loss first.
pub fn one_at_a_time(
    optimum: &Knobs,
    measured: &Measured,
    athlete: &Athlete,
    strokes: usize,
) -> Vec<Change> {
    let changes = (figures(measured, athlete).into_iter())
        .filter_map(|f| {
            let mut knobs = *optimum;
            let optimal = *(f.of)(&mut knobs);
            *(f.of)(&mut knobs) = f.value;
            let e = Evaluation::of(&knobs.plan(athlete, strokes))?;
            Some(Change {
                knob: f.knob,
                measured: f.measured,
                optimal,
                mean_speed: e.mean_speed,
                mean_power: e.mean_power,
            })
        })
        .collect();
    slowest_first(changes)
}

/// Each measured figure (stroke time, push-off angle, height) held while the rest of the
/// technique is optimised again (`objective` within `athlete`'s limits): what the figure
/// costs when the athlete adapts everything else to it, which the figure put into the
/// optimum alone ([`one_at_a_time`]) overstates. Largest loss first; a figure with which no
/// technique keeps the limits is left out.
pub fn held_one_at_a_time(
    measured: &Measured,
    athlete: &Athlete,
    objective: Objective,
    options: &OptimizeOptions,
) -> Vec<Change> {
    let changes = (figures(measured, athlete).into_iter())
        .filter_map(|f| {
            let held = OptimizeOptions {
                hold: (f.hold)(f.value),
                ..*options
            };
            let mut optimum = optimize(athlete, objective, &held, &|| {})?;
            Some(Change {
                knob: f.knob,
                measured: f.measured,
                optimal: *(f.of)(&mut optimum.knobs),
                mean_speed: optimum.evaluation.mean_speed,
                mean_power: optimum.evaluation.mean_power,
            })
        })
        .collect();
    slowest_first(changes)
}

/// The speed at which the drag and the ice friction take exactly `power` [W]:
/// `k1 v*³ + μ m g v* = power` (Newton's method from above). In this model it is not a bound
/// (the stroke changes and the swing exchange energy), so an optimum's speed is reported
/// against it as a ratio.
pub fn v_star(athlete: &Athlete, power: f64) -> f64 {
    let p = athlete.params();
    let f = |v: f64| p.k1 * v.powi(3) + p.mu * p.mass * p.g * v - power;
    let df = |v: f64| 3.0 * p.k1 * v * v + p.mu * p.mass * p.g;
    let mut v = (power / p.k1.max(1e-6)).cbrt().max(1.0);
    for _ in 0..50 {
        let step = f(v) / df(v);
        v -= step;
        if step.abs() < 1e-12 {
            break;
        }
    }
    v
}

/// One knob moved by a share of its optimal value, the others kept.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sensitivity {
    pub knob: &'static str,
    /// The move, a share of the optimal value (−0.1, +0.1).
    pub change: f64,
    pub mean_speed: f64,
    pub mean_power: f64,
}

/// A knob of a technique, to move.
type KnobField = fn(&mut Knobs) -> &mut f64;

/// Each knob of `optimum` moved by −10 % and +10 %: how flat the optimum is (Allinger & van
/// den Bogert's many near-equal techniques), speed and power beside each other.
pub fn sensitivity(optimum: &Knobs, athlete: &Athlete, strokes: usize) -> Vec<Sensitivity> {
    let knobs: [(&'static str, KnobField); 7] = [
        ("start speed", |k| &mut k.start_speed),
        ("stroke time", |k| &mut k.stroke_time),
        ("push-off angle", |k| &mut k.theta),
        ("push strength", |k| &mut k.push),
        ("v at the stroke start", |k| &mut k.v_start),
        ("height of B", |k| &mut k.height),
        ("vertical amplitude", |k| &mut k.amplitude),
    ];
    let mut out = Vec::new();
    for (knob, field) in knobs {
        for change in [-0.1, 0.1] {
            let mut moved = *optimum;
            *field(&mut moved) *= 1.0 + change;
            if let Some(e) = Evaluation::of(&moved.plan(athlete, strokes)) {
                out.push(Sensitivity {
                    knob,
                    change,
                    mean_speed: e.mean_speed,
                    mean_power: e.mean_power,
                });
            }
        }
    }
    out
}
