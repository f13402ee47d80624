//! The stroke plan: the model input exchanged as `skater-stroke-plan/1` JSON
//! (spec "The stroke-plan exchange file"), with its validation.

use super::series::{Jet, Series};
use super::stance_plan::DoubleStance;
use serde::{Deserialize, Serialize};

/// The `format` tag of a stroke-plan file.
pub const FORMAT: &str = "skater-stroke-plan/1";

/// Most samples a plan may ask for (duration / dt), so a tiny `dt` cannot exhaust memory.
pub const MAX_SAMPLES: f64 = 1.0e7;

/// Which skate is on the ice.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// The left skate.
    Left,
    /// The right skate.
    Right,
}

impl Side {
    /// The other skate.
    pub fn other(self) -> Self {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }

    /// `left` or `right`, as in the plan file.
    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }

    /// Its place in `[left, right]` arrays: 0 or 1.
    pub fn index(self) -> usize {
        match self {
            Side::Left => 0,
            Side::Right => 1,
        }
    }

    /// `L` or `R`, as in the CSV output.
    pub fn letter(self) -> &'static str {
        match self {
            Side::Left => "L",
            Side::Right => "R",
        }
    }
}

/// Mechanical constants (SI), spec "Frames, bodies, parameters".
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Params {
    /// Total mass m [kg].
    pub mass: f64,
    /// Mass distribution α [-]: each skate carries α m / 2.
    pub alpha: f64,
    /// Air friction coefficient k1 [N s²/m²].
    pub k1: f64,
    /// Ice friction coefficient μ [-].
    pub mu: f64,
    /// Gravitational acceleration [m/s²].
    pub g: f64,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            mass: 77.0,
            alpha: 0.0,
            k1: 0.28,
            mu: 0.0046,
            g: 9.81,
        }
    }
}

impl Params {
    /// Checks what the model relies on: finite numbers, positive mass and g, `alpha` in
    /// [0, 1), non-negative friction.
    pub fn validate(&self) -> Result<(), PlanError> {
        positive("params.mass", self.mass)?;
        positive("params.g", self.g)?;
        finite("params.alpha", self.alpha)?;
        if !(0.0..1.0).contains(&self.alpha) {
            return Err(invalid(
                "params.alpha",
                format!("must lie in [0, 1), got {}", self.alpha),
            ));
        }
        non_negative("params.k1", self.k1)?;
        non_negative("params.mu", self.mu)
    }
}

/// Horizontal position and velocity of the upper body B at the first stroke's start.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Initial {
    /// Position of B [m].
    pub x: f64,
    /// See `x`.
    pub y: f64,
    /// Velocity of B [m/s]; projected onto the first skate's constraint before integration.
    pub vx: f64,
    /// See `vx`.
    pub vy: f64,
}

impl Initial {
    /// Checks that every number is finite.
    pub fn validate(&self) -> Result<(), PlanError> {
        for (name, x) in [
            ("x", self.x),
            ("y", self.y),
            ("vx", self.vx),
            ("vy", self.vy),
        ] {
            finite(&format!("initial.{name}"), x)?;
        }
        Ok(())
    }
}

/// One stroke: the active skate and its leg extension (u, v, w, θ) as (T.1.1) series.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stroke {
    /// The active skate.
    pub side: Side,
    /// Start time [s].
    pub t0: f64,
    /// Duration [s].
    pub duration: f64,
    /// Distance of the skate behind B along the blade [m].
    pub u: Series,
    /// Distance of the skate outside B, perpendicular to the blade [m].
    pub v: Series,
    /// Height of B above the skate [m].
    pub w: Series,
    /// Blade heading, positive outward [rad].
    pub theta: Series,
}

/// The leg extension of the active skate at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LegExtension {
    /// Distance of the skate behind B along the blade [m].
    pub u: Jet,
    /// Distance of the skate outside B across the blade [m].
    pub v: Jet,
    /// Height of B above the skate [m].
    pub w: Jet,
    /// Blade heading, positive outward [rad].
    pub theta: Jet,
}

impl Stroke {
    /// End time [s].
    pub fn t1(&self) -> f64 {
        self.t0 + self.duration
    }

    /// Leg extension at absolute time `t` (the series extend analytically past the ends).
    pub fn leg_at(&self, t: f64) -> LegExtension {
        let tau = t - self.t0;
        LegExtension {
            u: self.u.eval(tau, self.duration),
            v: self.v.eval(tau, self.duration),
            w: self.w.eval(tau, self.duration),
            theta: self.theta.eval(tau, self.duration),
        }
    }

    /// The same stroke on the other skate (mirror image in x).
    pub fn mirrored(&self) -> Self {
        Self {
            side: self.side.other(),
            ..self.clone()
        }
    }
}

/// A complete model input: constants, initial state, step and strokes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StrokePlan {
    /// Always [`FORMAT`].
    pub format: String,
    /// The mechanical constants (default [`Params::default`]).
    #[serde(default)]
    pub params: Params,
    /// B's state at the first stroke's start.
    pub initial: Initial,
    /// Integration step and output sample interval [s].
    #[serde(default = "default_dt")]
    pub dt: f64,
    /// Contiguous strokes on alternating skates.
    pub strokes: Vec<Stroke>,
    /// Both skates on the ice around the stroke changes (`docs/model-double-stance.md`);
    /// absent: the spec's single stance.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub double_stance: Option<DoubleStance>,
}

fn default_dt() -> f64 {
    0.01
}

/// Why a stroke plan was rejected; `Invalid` names the offending field.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// Not JSON at all (the message carries line and column).
    #[error("malformed JSON: {0}")]
    Json(serde_json::Error),
    /// A field is missing or out of range.
    #[error("{field}: {problem}")]
    Invalid {
        /// Its path in the document, e.g. `strokes[2].duration`.
        field: String,
        /// What is wrong with it.
        problem: String,
    },
}

fn invalid(field: impl Into<String>, problem: impl Into<String>) -> PlanError {
    PlanError::Invalid {
        field: field.into(),
        problem: problem.into(),
    }
}

impl StrokePlan {
    /// Parses and validates a `skater-stroke-plan/1` document.
    pub fn from_json(text: &str) -> Result<Self, PlanError> {
        let value: serde_json::Value = serde_json::from_str(text).map_err(PlanError::Json)?;
        match value.get("format") {
            None => return Err(invalid("format", "missing")),
            Some(serde_json::Value::String(f)) if f == FORMAT => {}
            Some(other) => {
                return Err(invalid(
                    "format",
                    format!("unknown format {other}, expected \"{FORMAT}\""),
                ));
            }
        }
        let plan: Self = serde_path_to_error::deserialize(value).map_err(|e| {
            let field = e.path().to_string();
            invalid(field, e.into_inner().to_string())
        })?;
        plan.validate()?;
        Ok(plan)
    }

    /// Pretty JSON in the exchange format.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a stroke plan always serializes")
    }

    /// Checks everything the model relies on: finite numbers, positive mass, step and
    /// durations, `alpha` in [0, 1), non-negative friction, contiguous alternating strokes.
    pub fn validate(&self) -> Result<(), PlanError> {
        if self.format != FORMAT {
            return Err(invalid("format", format!("expected \"{FORMAT}\"")));
        }
        self.params.validate()?;
        self.initial.validate()?;
        positive("dt", self.dt)?;
        if self.strokes.is_empty() {
            return Err(invalid("strokes", "needs at least one stroke"));
        }
        for (k, s) in self.strokes.iter().enumerate() {
            let at = |f: &str| format!("strokes[{k}].{f}");
            finite(&at("t0"), s.t0)?;
            positive(&at("duration"), s.duration)?;
            for (name, series) in [("u", &s.u), ("v", &s.v), ("w", &s.w), ("theta", &s.theta)] {
                if series.coefficients().any(|c| !c.is_finite()) {
                    return Err(invalid(at(name), "coefficients must be finite numbers"));
                }
                if let Some(period) = series.period {
                    positive(&at(&format!("{name}.period")), period)?;
                }
            }
            if k > 0 {
                let prev = &self.strokes[k - 1];
                if s.side == prev.side {
                    return Err(invalid(
                        at("side"),
                        format!(
                            "strokes must alternate sides, but stroke {} is also {}",
                            k - 1,
                            s.side.name()
                        ),
                    ));
                }
                let end = prev.t1();
                if (s.t0 - end).abs() > 1e-9 * end.abs().max(1.0) {
                    return Err(invalid(
                        at("t0"),
                        format!(
                            "strokes must be contiguous: expected {end} (end of stroke {}), got {}",
                            k - 1,
                            s.t0
                        ),
                    ));
                }
            }
        }
        if let Some(double_stance) = &self.double_stance {
            double_stance.validate(&self.strokes)?;
        }
        let samples = (self.t_end() - self.t_start()) / self.dt;
        if samples > MAX_SAMPLES {
            return Err(invalid(
                "dt",
                format!("too small: {samples:.0} samples exceed the limit of {MAX_SAMPLES:.0}"),
            ));
        }
        Ok(())
    }

    /// Start of the first stroke [s].
    pub fn t_start(&self) -> f64 {
        self.strokes.first().map_or(0.0, |s| s.t0)
    }

    /// End of the last stroke [s].
    pub fn t_end(&self) -> f64 {
        self.strokes.last().map_or(0.0, Stroke::t1)
    }

    /// The same plan starting `offset` seconds later.
    pub fn shifted(&self, offset: f64) -> Self {
        let mut plan = self.clone();
        for s in &mut plan.strokes {
            s.t0 += offset;
        }
        for o in plan.double_stance.iter_mut().flat_map(|d| &mut d.overlaps) {
            o.touchdown += offset;
            o.lift_off += offset;
            let forces = [&mut o.new_force, &mut o.old_force];
            for t in forces.into_iter().flatten().flat_map(|f| &mut f.t) {
                *t += offset;
            }
        }
        plan
    }

    /// The same plan with left and right swapped: the motion mirrored in x.
    pub fn mirrored(&self) -> Self {
        Self {
            initial: Initial {
                x: -self.initial.x,
                vx: -self.initial.vx,
                ..self.initial
            },
            strokes: self.strokes.iter().map(Stroke::mirrored).collect(),
            ..self.clone()
        }
    }
}

fn finite(field: &str, x: f64) -> Result<(), PlanError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(invalid(field, format!("must be a finite number, got {x}")))
    }
}

fn positive(field: &str, x: f64) -> Result<(), PlanError> {
    finite(field, x)?;
    if x > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, format!("must be positive, got {x}")))
    }
}

fn non_negative(field: &str, x: f64) -> Result<(), PlanError> {
    finite(field, x)?;
    if x >= 0.0 {
        Ok(())
    } else {
        Err(invalid(field, format!("must not be negative, got {x}")))
    }
}
