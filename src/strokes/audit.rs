//! The propulsion audit (`skater audit`): per stroke and phase (single stance, double
//! stance) the energy the measured kinematics say was taken — the change of the body's
//! kinetic and potential energy plus what air and ice friction took at the given constants —
//! against the model's leg work over the same span. Their difference is propulsion the model
//! lacks (positive) or has too much of; over the straight's distance it is a mean force.

use super::Kinematics;
use super::figures::EnergyTaken;
use crate::model::{Params, Run, Side};
use crate::model_input::Change;
use crate::numeric::Ends;
use serde::Serialize;

/// The `format` tag of an audit file.
pub const FORMAT: &str = "skater-audit/1";

/// Whether one skate or both are on the ice.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    Single,
    Double,
}

impl Phase {
    /// `single` or `double`, as the audit tables show it.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Single => "single",
            Phase::Double => "double",
        }
    }
}

/// One phase of one stroke, or a sum of them [J].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Account {
    /// Time covered [s].
    pub duration: f64,
    /// Measured `Δ(E_kin + E_pot)` of the body.
    pub change: f64,
    /// Measured change of the skates' own energy beyond the model's lumping (the swing leg's
    /// momentum, `α m / 2` at each skate; zero at α = 0 or without skate sensors).
    pub skates: f64,
    /// Air drag and ice friction at the constants.
    pub air: f64,
    pub ice: f64,
    /// What the legs must have done: change (body and skates) + losses.
    pub required: f64,
    /// The model's leg work `∫ P_h dt`.
    pub model_leg: f64,
    /// The model's secondary skate, `∫ p_ext dt` (double stance; 0 in single stance).
    pub model_second: f64,
    /// The model's kinetic energy lost at the stroke change that ends this span (the
    /// impulsive projection onto the new skate's constraint, spec "Integration").
    pub model_transition: f64,
    /// required − (leg + second − transition): propulsion the model lacks.
    pub deficit: f64,
}

impl Account {
    /// The columns of an audit table, names and values [J], in the order shown: ΔE, skates,
    /// air, ice, required, model, second, switch (the model's gain at the change), deficit.
    pub fn columns(&self) -> [(&'static str, f64); 9] {
        [
            ("dE", self.change),
            ("skates", self.skates),
            ("air", self.air),
            ("ice", self.ice),
            ("required", self.required),
            ("model", self.model_leg),
            ("second", self.model_second),
            ("switch", -self.model_transition),
            ("deficit", self.deficit),
        ]
    }

    fn add(&mut self, other: &Account) {
        self.duration += other.duration;
        self.change += other.change;
        self.skates += other.skates;
        self.air += other.air;
        self.ice += other.ice;
        self.required += other.required;
        self.model_leg += other.model_leg;
        self.model_second += other.model_second;
        self.model_transition += other.model_transition;
        self.deficit += other.deficit;
    }
}

/// One span of a stroke in one phase.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct PhaseAudit {
    pub phase: Phase,
    pub t0: f64,
    pub t1: f64,
    /// `None` where the measurement does not cover the span (a gap).
    pub account: Option<Account>,
}

/// One model stroke's phases.
#[derive(Clone, Debug, Serialize)]
pub struct StrokeAudit {
    pub index: usize,
    pub side: Side,
    pub t0: f64,
    pub t1: f64,
    pub phases: Vec<PhaseAudit>,
}

/// A straight's audit.
#[derive(Clone, Debug, Serialize)]
pub struct StraightAudit {
    pub index: usize,
    pub t0: f64,
    pub t1: f64,
    /// The constants the losses and the model run use.
    pub params: Params,
    pub strokes: Vec<StrokeAudit>,
    /// Sums over the covered spans, per phase.
    pub single: Account,
    pub double: Account,
    /// Distance the body covered along the straight [m].
    pub distance: f64,
    /// The total deficit over the distance: the mean propulsive force the model lacks [N].
    pub missing_force: Option<f64>,
    /// Horizontal body speed at the model run's end, measured and the model's [m/s].
    pub speed_end: (Option<f64>, f64),
}

impl StraightAudit {
    /// The missing force as a sentence: `over 108.6 m the model lacks 5.6 N of mean
    /// propulsion`, or, negative, `… the model pushes 14.8 N more than the measurement
    /// needs`; `None` where it is not known.
    pub fn missing_force_words(&self) -> Option<String> {
        let f = self.missing_force?;
        let over = format!("over {:.1} m", self.distance);
        Some(if f.abs() < 0.05 {
            format!(
                "{over} the model's propulsion and the measurement's needs agree (within 0.1 N)"
            )
        } else if f > 0.0 {
            format!("{over} the model lacks {f:.1} N of mean propulsion")
        } else {
            format!(
                "{over} the model pushes {:.1} N more than the measurement needs",
                -f
            )
        })
    }
}

/// The `skater-audit/1` file.
#[derive(Serialize)]
pub struct AuditFile {
    pub format: &'static str,
    pub straights: Vec<StraightAudit>,
}

/// The spans of each of `run`'s strokes in double stance (from the measured `changes`: the
/// old skate until its lift-off, the new one from its touchdown) and single stance.
fn phases(run: &Run, changes: &[Change]) -> Vec<Vec<(Phase, f64, f64)>> {
    let n = run.strokes.len();
    (run.strokes.iter().enumerate())
        .map(|(j, s)| {
            let lead = j
                .checked_sub(1)
                .and_then(|i| changes.get(i))
                .map_or(s.t0, |c| c.lift_off.clamp(s.t0, s.t1));
            let trail = (j + 1 < n)
                .then(|| changes.get(j))
                .flatten()
                .map_or(s.t1, |c| c.touchdown.clamp(lead, s.t1));
            [
                (Phase::Double, s.t0, lead),
                (Phase::Single, lead, trail),
                (Phase::Double, trail, s.t1),
            ]
            .into_iter()
            .filter(|(_, a, b)| b - a > 1e-6)
            .collect()
        })
        .collect()
}

/// `∫ f dt` over [a, b] of the run's samples, linear between them (trapezoids, the ends
/// interpolated).
fn model_integral(run: &Run, a: f64, b: f64, f: impl Fn(usize) -> f64) -> f64 {
    let s = &run.samples;
    let value = |t: f64| {
        crate::numeric::bracket_with(s.len(), |i| s[i].t, t, Ends::Extend, 0.0)
            .map_or(0.0, |b| b.lerp(&f))
    };
    if s.len() < 2 {
        return 0.0;
    }
    let mut points = vec![(a, value(a))];
    points.extend(
        (s.iter().enumerate())
            .filter(|(_, x)| a < x.t && x.t < b)
            .map(|(i, x)| (x.t, f(i))),
    );
    points.push((b, value(b)));
    points
        .windows(2)
        .map(|w| 0.5 * (w[1].0 - w[0].0) * (w[0].1 + w[1].1))
        .sum()
}

/// The audit of straight `index` ([t0, t1]) of the measured `kinematics`: each of `run`'s
/// strokes in its phases, the losses at `params` (the run's constants).
pub fn audit(
    kinematics: &Kinematics,
    (index, t0, t1): (usize, f64, f64),
    run: &Run,
    changes: &[Change],
    params: &Params,
) -> StraightAudit {
    let external = |i: usize| {
        run.second
            .get(i)
            .copied()
            .flatten()
            .map_or(0.0, |s| s.p_ext)
    };
    let mut single = Account::default();
    let mut double = Account::default();
    let strokes = (run.strokes.iter().zip(phases(run, changes)).enumerate())
        .map(|(j, (stroke, spans))| {
            let skate = kinematics.skates[stroke.side.index()].as_ref();
            let phases = (spans.into_iter())
                .map(|(phase, a, b)| {
                    let window = skate.map(|s| s.window(a, b));
                    let taken: Option<EnergyTaken> =
                        kinematics.energy_audit(window.as_ref(), a, b, params);
                    let account = taken.map(|e| {
                        let model_leg = model_integral(run, a, b, |i| run.samples[i].p_h);
                        let model_second = model_integral(run, a, b, external);
                        // The change at the stroke's end belongs to the span that ends there.
                        let model_transition = match b == stroke.t1 {
                            true => stroke.transition_loss.unwrap_or(0.0),
                            false => 0.0,
                        };
                        let done = model_leg + model_second - model_transition;
                        let skates = (params.alpha > 0.0)
                            .then(|| kinematics.skate_energy_change(a, b, params))
                            .flatten()
                            .unwrap_or(0.0);
                        let required = e.taken() + skates;
                        Account {
                            duration: b - a,
                            change: e.change,
                            skates,
                            air: e.air,
                            ice: e.ice,
                            required,
                            model_leg,
                            model_second,
                            model_transition,
                            deficit: required - done,
                        }
                    });
                    if let Some(a) = &account {
                        match phase {
                            Phase::Single => single.add(a),
                            Phase::Double => double.add(a),
                        }
                    }
                    PhaseAudit {
                        phase,
                        t0: a,
                        t1: b,
                        account,
                    }
                })
                .collect();
            StrokeAudit {
                index: j,
                side: stroke.side,
                t0: stroke.t0,
                t1: stroke.t1,
                phases,
            }
        })
        .collect();
    let along = kinematics.body.window(t0, t1 + 1e-6);
    let distance = match (along.v.first(), along.v.last()) {
        (Some(a), Some(b)) => b[1] - a[1],
        _ => 0.0,
    };
    let deficit = single.deficit + double.deficit;
    let end = run.samples.last();
    // The measured velocity's last sample within 0.1 s of the run's end (its estimate stops
    // short of the track's ends).
    let measured_end = end.and_then(|e| {
        let track = &kinematics.body_velocity;
        let i = track
            .t
            .partition_point(|&t| t <= e.t + 1e-9)
            .checked_sub(1)?;
        let v = track.v[i];
        (e.t - track.t[i] <= 0.1).then(|| v[0].hypot(v[1]))
    });
    StraightAudit {
        speed_end: (measured_end, end.map_or(0.0, |e| e.speed())),
        index,
        t0,
        t1,
        params: *params,
        strokes,
        single,
        double,
        distance,
        missing_force: (distance > 0.0).then(|| deficit / distance),
    }
}

/// Why a straight has no audit.
#[derive(Debug, thiserror::Error)]
pub enum AuditError {
    #[error("no straight {index}: the recording has {count}")]
    NoStraight { index: usize, count: usize },
    #[error("no body positions to audit")]
    NoBody,
    /// The straight has no model input (the input error's words).
    #[error("{0}")]
    NoInput(String),
    #[error(transparent)]
    Input(#[from] crate::model_input::InputError),
    #[error(transparent)]
    Simulation(#[from] crate::model::SimulationError),
}

/// The audit of straight `index` of `rec` ([`audit_straights`] for one).
pub fn audit_straight(
    rec: &crate::recording::Recording,
    index: usize,
    stance: crate::model_input::Stance,
    params: &Params,
) -> Result<StraightAudit, AuditError> {
    (audit_straights(rec, &[index], stance, params).pop()).expect("one audit per index")
}

/// The audits of straights `indices` of `rec`, one per index: their model input built from
/// the measurement with `stance` (the session's straights together, once, as the fit does),
/// run at `params`, their double-stance spans from the measured stroke changes.
pub fn audit_straights(
    rec: &crate::recording::Recording,
    indices: &[usize],
    stance: crate::model_input::Stance,
    params: &Params,
) -> Vec<Result<StraightAudit, AuditError>> {
    use crate::model_input::{InputOptions, Segmentation, session_input, straights};
    let spans = straights(rec);
    let count = spans.len();
    let options = InputOptions::new(*params).with_stance(stance);
    let inputs = if indices.iter().any(|&k| k < count) {
        session_input(rec, &spans, &options)
    } else {
        Vec::new()
    };
    let kinematics = Kinematics::measured(rec);
    (indices.iter())
        .map(|&index| {
            let &(t0, t1) = spans
                .get(index)
                .ok_or(AuditError::NoStraight { index, count })?;
            let mut plan = match &inputs[index] {
                Ok(input) => input.plan.clone(),
                Err(e) => return Err(AuditError::NoInput(e.to_string())),
            };
            plan.params = *params;
            let run = crate::model::simulate(&plan)?;
            let kinematics = kinematics.as_ref().ok_or(AuditError::NoBody)?;
            let how = Segmentation::best(rec);
            let starts = crate::model_input::stroke_starts(rec, t0, t1, how)?;
            let end = kinematics
                .body
                .window(t0, t1 + 1e-6)
                .t
                .last()
                .copied()
                .unwrap_or(t1);
            let mut changes = crate::model_input::changes(rec, &starts, end);
            if changes.len() + 1 != run.strokes.len() {
                // The plan's strokes do not pair with the measured changes: no double-stance
                // spans.
                changes.clear();
            }
            Ok(audit(kinematics, (index, t0, t1), &run, &changes, params))
        })
        .collect()
}
