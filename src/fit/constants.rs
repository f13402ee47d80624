//! What a fit varies: the constants with their bounds, a trial point (the constants, the time
//! shift and the simulated vertical motion), and each segment's start.

use crate::model::plan::Initial;
use crate::model::{Params, SimulatedUpperBody, StrokePlan};
use serde::{Deserialize, Serialize};

/// A constant the fit can estimate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Constant {
    /// Mass distribution α [-].
    Alpha,
    /// Air friction k1 [N s²/m²].
    K1,
    /// Ice friction μ [-].
    Mu,
    /// Time shift of the force data against the positions [s] (5.3.2.2).
    Shift,
    /// Delay `t_d` of the simulated vertical motion as a fraction of its period [-] (5.2.3).
    Phase,
    /// Period `T` of the simulated vertical motion [s] (5.2.3).
    #[serde(rename = "T")]
    Period,
}

impl Constant {
    pub const ALL: [Constant; 6] = [
        Constant::Alpha,
        Constant::K1,
        Constant::Mu,
        Constant::Shift,
        Constant::Phase,
        Constant::Period,
    ];

    /// The model's own constants (α, k1, μ): the default set to fit, the ones a [`Params`]
    /// holds.
    pub const MODEL: [Constant; 3] = [Constant::Alpha, Constant::K1, Constant::Mu];

    /// This constant's field in `params`, where it is one of the model's ([`Self::MODEL`]).
    pub fn in_params_mut(self, params: &mut Params) -> Option<&mut f64> {
        match self {
            Constant::Alpha => Some(&mut params.alpha),
            Constant::K1 => Some(&mut params.k1),
            Constant::Mu => Some(&mut params.mu),
            Constant::Shift | Constant::Phase | Constant::Period => None,
        }
    }

    /// This constant's value in `params`, where it is one of the model's.
    pub fn in_params(self, params: &Params) -> Option<f64> {
        let mut copy = *params;
        self.in_params_mut(&mut copy).copied()
    }

    /// The name in `--fit`, `--bounds` and the reports.
    pub fn name(self) -> &'static str {
        match self {
            Constant::Alpha => "alpha",
            Constant::K1 => "k1",
            Constant::Mu => "mu",
            Constant::Shift => "shift",
            Constant::Phase => "phase",
            Constant::Period => "T",
        }
    }

    /// What a person reads: the constant in words with its symbol.
    pub fn words(self) -> &'static str {
        match self {
            Constant::Alpha => "mass at the skates α",
            Constant::K1 => "air friction k1",
            Constant::Mu => "ice friction μ",
            Constant::Shift => "time shift of the positions",
            Constant::Phase => "phase of the vertical motion t_d/T",
            Constant::Period => "period of the vertical motion T",
        }
    }

    /// The constant `name` names (case-insensitive), if any.
    pub fn named(name: &str) -> Option<Self> {
        Constant::ALL
            .into_iter()
            .find(|c| c.name().eq_ignore_ascii_case(name.trim()))
    }

    /// The unit of its values: `-` for a pure number.
    pub fn unit(self) -> &'static str {
        match self {
            Constant::Alpha | Constant::Mu | Constant::Phase => "-",
            Constant::K1 => "N s²/m²",
            Constant::Shift | Constant::Period => "s",
        }
    }

    /// Default search bounds, wide around the thesis' values (Table 18).
    pub fn default_bounds(self) -> (f64, f64) {
        match self {
            Constant::Alpha => (0.0, 0.4),
            Constant::K1 => (0.1, 0.6),
            Constant::Mu => (0.0, 0.02),
            Constant::Shift => (-0.2, 0.2),
            Constant::Phase => (0.0, 1.0),
            Constant::Period => (0.8, 2.0),
        }
    }

    /// The values the constant can take at all (mass fractions below 1, friction
    /// coefficients in [0, 1], positive periods), as `(lowest, highest)` with whether the
    /// highest is included; search bounds must lie within.
    pub fn valid_range(self) -> (f64, f64, bool) {
        match self {
            Constant::Alpha => (0.0, 1.0, false),
            Constant::K1 => (0.0, 10.0, true),
            Constant::Mu => (0.0, 1.0, true),
            Constant::Shift => (-2.0, 2.0, true),
            Constant::Phase => (0.0, 1.0, true),
            Constant::Period => (0.1, 10.0, true),
        }
    }

    /// Why `(lo, hi)` cannot be the constant's search bounds, or `None` when it can.
    pub fn bounds_problem(self, lo: f64, hi: f64) -> Option<String> {
        let (low, high, high_included) = self.valid_range();
        let within = |x: f64| x >= low && (x < high || (high_included && x == high));
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            Some(format!("{} needs finite LO < HI", self.name()))
        } else if !(within(lo) && within(hi)) {
            let close = if high_included { ']' } else { ')' };
            Some(format!(
                "{} bounds {lo}:{hi} leave its valid range [{low}, {high}{close}",
                self.name()
            ))
        } else {
            None
        }
    }

    /// Whether the constant belongs to the simulated vertical motion (5.2.3), which a trial
    /// must then carry.
    pub fn is_vertical(self) -> bool {
        matches!(self, Constant::Phase | Constant::Period)
    }
}

/// Fitted values, a pair per constant.
pub type Fitted = Vec<(Constant, f64)>;

/// `params` with the model's constants among `fitted` put in (the others left alone).
pub fn with_fitted(mut params: Params, fitted: &[(Constant, f64)]) -> Params {
    for &(c, value) in fitted {
        if let Some(field) = c.in_params_mut(&mut params) {
            *field = value;
        }
    }
    params
}

/// A constant to fit with its (lower, upper) bounds.
pub type Bounded = (Constant, (f64, f64));

/// Everything a trial run varies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trial {
    pub params: Params,
    /// Time shift of the force data against the positions [s] (5.3.2.2).
    pub shift: f64,
    /// The simulated vertical motion (5.2.3) replacing each plan's `w`; `None` keeps the
    /// plan's own (measured) `w`.
    pub upper_body: Option<SimulatedUpperBody>,
}

impl Trial {
    /// The constants `params`, no time shift, the plans' own vertical motion.
    pub fn new(params: Params) -> Self {
        Self {
            params,
            shift: 0.0,
            upper_body: None,
        }
    }

    /// The value of constant `c` in this trial (the vertical motion's: 0 without one; its
    /// period: 0 while it is each stroke's own).
    pub fn get(&self, c: Constant) -> f64 {
        match c {
            Constant::Shift => self.shift,
            Constant::Phase => self.upper_body.map_or(0.0, |u| u.phase),
            Constant::Period => self.upper_body.and_then(|u| u.period).unwrap_or(0.0),
            model => model.in_params(&self.params).unwrap_or(0.0),
        }
    }

    /// Sets constant `c` (the vertical motion's only where the trial has one).
    pub fn set(&mut self, c: Constant, x: f64) {
        match c {
            Constant::Alpha | Constant::K1 | Constant::Mu => {
                if let Some(field) = c.in_params_mut(&mut self.params) {
                    *field = x;
                }
            }
            Constant::Shift => self.shift = x,
            Constant::Phase => {
                if let Some(u) = &mut self.upper_body {
                    u.phase = x;
                }
            }
            Constant::Period => {
                if let Some(u) = &mut self.upper_body {
                    u.period = Some(x);
                }
            }
        }
    }

    /// The plan with this trial's constants and vertical motion.
    pub fn plan(&self, base: &StrokePlan) -> StrokePlan {
        let mut plan = match &self.upper_body {
            Some(motion) => base.with_upper_body(motion),
            None => base.clone(),
        };
        plan.params = self.params;
        plan
    }
}

/// A segment's fitted start: offsets from the plan's initial position [m] and speed [m/s]
/// (along the initial velocity).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct StartOffset {
    pub x: f64,
    pub y: f64,
    pub speed: f64,
}

impl StartOffset {
    /// This offset with component `axis` (x, y, speed) moved by `step`.
    pub(super) fn nudged(mut self, axis: usize, step: f64) -> Self {
        match axis {
            0 => self.x += step,
            1 => self.y += step,
            _ => self.speed += step,
        }
        self
    }

    /// `plan` with its initial state moved by this offset.
    pub fn apply(&self, mut plan: StrokePlan) -> StrokePlan {
        plan.initial = self.apply_initial(plan.initial);
        plan
    }

    /// `initial` moved by this offset.
    pub fn apply_initial(&self, mut i: Initial) -> Initial {
        let (ux, uy) = Self::speed_direction(&i);
        i.x += self.x;
        i.y += self.y;
        i.vx += self.speed * ux;
        i.vy += self.speed * uy;
        i
    }

    /// The direction the speed offset moves `initial`'s velocity in: along it (+y where it
    /// is zero).
    pub(super) fn speed_direction(initial: &Initial) -> (f64, f64) {
        let speed = initial.vx.hypot(initial.vy);
        if speed > 0.0 {
            (initial.vx / speed, initial.vy / speed)
        } else {
            (0.0, 1.0)
        }
    }
}

/// A fitted constant with its interval.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct Estimate {
    pub value: f64,
    pub lo: f64,
    pub hi: f64,
    /// False when J is flat over the bounds: the data do not determine the constant.
    pub identifiable: bool,
}

impl Estimate {
    /// The interval widened to at least `half` either side of the value, within `bounds`;
    /// not identifiable where it then spans them.
    pub(super) fn widened(self, half: f64, (lo, hi): (f64, f64)) -> Self {
        let (a, b) = (
            self.lo.min(self.value - half).max(lo),
            self.hi.max(self.value + half).min(hi),
        );
        Self {
            lo: a,
            hi: b,
            identifiable: !(a <= lo + 1e-12 && b >= hi - 1e-12),
            ..self
        }
    }
}
