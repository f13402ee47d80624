//! Stroke-normalised curves: a quantity over 0–100 % of each stroke's duration (the stroke's
//! start at 0 %, its end at 100 %), and per side the mean ± SD over the complete strokes, as
//! biomechanics software shows gait or stroke cycles.

use super::Stroke;
use super::figures::{Kinematics, at_or_end};
use crate::model::StrokePlan;
use crate::model::plan::LegExtension;
use crate::numeric::mean_sd;
use serde::Serialize;

/// Points of a normalised curve: 0, 1, …, 100 % of the stroke.
pub const POINTS: usize = 101;

/// What a curve shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Horizontal body speed [m/s].
    Speed,
    /// Normal force of the active skate [N].
    NormalForce,
    /// Lean of the active skate [deg].
    Lean,
    /// Leg power P_h [W] (the model's).
    LegPower,
    /// The leg extension of the model input: u, v, w [m] and θ [rad].
    U,
    V,
    W,
    Theta,
}

impl Quantity {
    pub const ALL: [Quantity; 8] = [
        Quantity::Speed,
        Quantity::NormalForce,
        Quantity::Lean,
        Quantity::LegPower,
        Quantity::U,
        Quantity::V,
        Quantity::W,
        Quantity::Theta,
    ];

    /// A short name without spaces (file names, JSON): `speed`, `normal_force`, `lean`,
    /// `leg_power`, `u`, `v`, `w`, `theta`.
    pub fn key(self) -> &'static str {
        match self {
            Quantity::Speed => "speed",
            Quantity::NormalForce => "normal_force",
            Quantity::Lean => "lean",
            Quantity::LegPower => "leg_power",
            Quantity::U => "u",
            Quantity::V => "v",
            Quantity::W => "w",
            Quantity::Theta => "theta",
        }
    }

    /// Name and unit, as on a plot's axis.
    pub fn label(self) -> &'static str {
        match self {
            Quantity::Speed => "speed [m/s]",
            Quantity::NormalForce => "f_n [N]",
            Quantity::Lean => "lean [deg]",
            Quantity::LegPower => "leg power P_h [W]",
            Quantity::U => "u [m]",
            Quantity::V => "v [m]",
            Quantity::W => "w [m]",
            Quantity::Theta => "θ [rad]",
        }
    }

    fn of_leg(self, leg: &LegExtension) -> Option<f64> {
        Some(match self {
            Quantity::U => leg.u.value,
            Quantity::V => leg.v.value,
            Quantity::W => leg.w.value,
            Quantity::Theta => leg.theta.value,
            _ => return None,
        })
    }
}

/// One stroke's curve; `None` where the data has no value (a gap).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StrokeCurve {
    /// Which stroke (its index in the table) and skate.
    pub stroke: usize,
    pub side: crate::model::Side,
    pub values: Vec<Option<f64>>,
}

/// Mean and sample SD at each point over the curves that have a value there.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Band {
    pub mean: Vec<Option<f64>>,
    pub sd: Vec<Option<f64>>,
}

/// The time at `percent` of the stroke [a, b].
pub fn time_at(a: f64, b: f64, percent: f64) -> f64 {
    a + percent / 100.0 * (b - a)
}

/// `value(t)` at the `POINTS` times from `a` (0 %) to `b` (100 %).
pub fn normalise(a: f64, b: f64, value: impl Fn(f64) -> Option<f64>) -> Vec<Option<f64>> {
    (0..POINTS)
        .map(|k| value(time_at(a, b, k as f64 * 100.0 / (POINTS - 1) as f64)))
        .collect()
}

/// The curves of `quantity` over `strokes` (measured or model), from `kinematics` (speed,
/// force, lean, power) or from `plan` (u, v, w, θ of the model input).
pub fn curves(
    quantity: Quantity,
    strokes: &[(usize, Stroke)],
    kinematics: &Kinematics,
    plan: Option<&StrokePlan>,
) -> Vec<StrokeCurve> {
    strokes
        .iter()
        .map(|&(k, s)| {
            let (a, b) = (s.start, s.start + s.figures.duration);
            let i = s.side.index();
            let values = match quantity {
                Quantity::Speed => normalise(a, b, |t| {
                    let v = at_or_end(&kinematics.body_velocity, t)?;
                    Some(v[0].hypot(v[1]))
                }),
                Quantity::NormalForce => normalise(a, b, |t| {
                    Some(at_or_end(kinematics.force[i].as_ref()?, t)?[0])
                }),
                Quantity::Lean => normalise(a, b, |t| {
                    Some(at_or_end(kinematics.lean[i].as_ref()?, t)?[0])
                }),
                Quantity::LegPower => normalise(a, b, |t| {
                    Some(at_or_end(kinematics.leg_power.as_ref()?, t)?[0])
                }),
                _ => {
                    let stroke = plan.and_then(|p| {
                        p.strokes
                            .iter()
                            .find(|st| st.side == s.side && (st.t0 - a).abs() < 1e-6)
                    });
                    normalise(a, b, |t| quantity.of_leg(&stroke?.leg_at(t)))
                }
            };
            StrokeCurve {
                stroke: k,
                side: s.side,
                values,
            }
        })
        .collect()
}

/// Mean ± SD at each point of `curves`.
pub fn band<'a>(curves: impl Iterator<Item = &'a StrokeCurve> + Clone) -> Band {
    let at = |k: usize| -> (Option<f64>, Option<f64>) {
        let v: Vec<f64> = curves.clone().filter_map(|c| c.values[k]).collect();
        mean_sd(&v).unzip()
    };
    let (mean, sd) = (0..POINTS).map(at).unzip();
    Band { mean, sd }
}

/// One source's curves in an overlay: the measured strokes or the model's.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OverlaySeries {
    /// `measured` or `model`.
    pub source: &'static str,
    pub curves: Vec<StrokeCurve>,
}

/// A straight's stroke-normalised overlay of one quantity: the complete strokes' curves,
/// measured and (where given) the model's, as the app's Strokes window and
/// `skater strokes --png` draw them.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Overlay {
    pub quantity: Quantity,
    /// The straight it is of.
    pub straight: usize,
    pub series: Vec<OverlaySeries>,
}

/// The overlay of `quantity` over the complete strokes of `table`: measured from
/// `measured`, and the model's from `run` where given (u, v, w, θ from `plan`).
pub fn overlay(
    quantity: Quantity,
    table: &super::StraightStrokes,
    measured: Option<&Kinematics>,
    run: Option<&crate::model::Run>,
    plan: Option<&StrokePlan>,
) -> Overlay {
    let complete = || (table.strokes.iter().enumerate()).filter(|(_, r)| r.measured.complete);
    let mut series = Vec::new();
    if let Some(kinematics) = measured {
        let strokes: Vec<(usize, Stroke)> = complete().map(|(i, r)| (i, r.measured)).collect();
        series.push(OverlaySeries {
            source: "measured",
            curves: curves(quantity, &strokes, kinematics, plan),
        });
    }
    if let Some(run) = run {
        let strokes: Vec<(usize, Stroke)> = complete()
            .filter_map(|(i, r)| Some((i, r.model?)))
            .collect();
        series.push(OverlaySeries {
            source: "model",
            curves: curves(quantity, &strokes, &Kinematics::simulated(run), plan),
        });
    }
    Overlay {
        quantity,
        straight: table.index,
        series,
    }
}
