//! What a forward simulation gives (spec "Integration (2.8, appendix C)"): the run, its
//! samples and strokes, and why a run failed. [`super::schedule::simulate`] makes runs.

use super::double_stance::{SecondSample, Secondary};
use super::dynamics::{Blade, Mechanics};
use super::dynamics::{BladeFrame, Forces};
use super::plan::{PlanError, Side};
use glam::{DVec2, DVec3};
use serde::{Serialize, Serializer};

/// Everything the model reports at one instant (one CSV row). SI units, angles in radians
/// except `lean_deg`; `x_s..vy_s` belong to the active skate.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Sample {
    /// Time [s].
    pub t: f64,
    /// The skate on the ice.
    #[serde(serialize_with = "side_letter")]
    pub side: Side,
    /// Position of the upper body B [m]; `z_b = w` (the skate on the ice, (2.5)).
    pub x_b: f64,
    /// See `x_b`.
    pub y_b: f64,
    /// See `x_b`.
    pub z_b: f64,
    /// Velocity of B [m/s].
    pub vx_b: f64,
    /// See `vx_b`.
    pub vy_b: f64,
    /// See `vx_b`.
    pub vz_b: f64,
    /// Acceleration of B [m/s²] (horizontal: the equations of motion; vertical: `ẅ`).
    pub ax_b: f64,
    /// See `ax_b`.
    pub ay_b: f64,
    /// See `ax_b`.
    pub az_b: f64,
    /// Direction of B's horizontal velocity, counter-clockwise from +y.
    pub heading_b: f64,
    /// Position of the active skate [m], `p_B + r` ((1.4.5) corrected).
    pub x_s: f64,
    /// See `x_s`.
    pub y_s: f64,
    /// See `x_s` (zero: on the ice).
    pub z_s: f64,
    /// Horizontal velocity of the active skate [m/s], along its blade.
    pub vx_s: f64,
    /// See `vx_s`.
    pub vy_s: f64,
    /// Lateral ice reaction along `n_in` [N] (positive pushes the skate inward).
    pub lambda_lat: f64,
    /// Vertical ice reaction [N], `M_B (ẅ + g) + M_S g`.
    pub lambda_n: f64,
    /// Local normal force in the plane of the leaned blade, `sqrt(λ_lat² + λ_n²)`.
    pub f_n: f64,
    /// Model lean angle `atan2(λ_lat, λ_n)`, inward positive [deg].
    pub lean_deg: f64,
    /// Leg force on the skate [N], `M_S a_S - λ_lat n_in - λ_n ẑ - F_S + M_S g ẑ`.
    pub f_leg_x: f64,
    /// See `f_leg_x`.
    pub f_leg_y: f64,
    /// See `f_leg_x`.
    pub f_leg_z: f64,
    /// Human power `F_leg · ṙ`.
    pub p_h: f64,
    /// Absolute power `Σ_q |F_q q̇|` over q = (u, v, w, θ).
    pub p_h_abs: f64,
    /// Friction power `-(F_B·v_B + F_S·v_S)`.
    pub p_w: f64,
    /// Kinetic energy `½ M_B |v_B|² + ½ M_S |v_S|²` [J].
    pub ke: f64,
    /// Potential energy `M_B g z_B` [J].
    pub pe: f64,
    /// The leg extension that drove this instant: u [m] behind B along the blade.
    pub u: f64,
    /// v [m] outside B across the blade.
    pub v: f64,
    /// w [m]: height of B above the skate.
    pub w: f64,
    /// θ [rad]: blade heading, positive outward.
    pub theta: f64,
    /// Components of the power split (5.5.4): `λ_lat n_in,x vx_B`, `λ_lat n_in,y vy_B`, `λ_n vz_B`.
    #[serde(skip)]
    pub split: [f64; 3],
}

fn side_letter<S: Serializer>(side: &Side, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(side.letter())
}

impl Sample {
    /// The first output that is not finite, by its name in the CSV, with its value.
    pub fn non_finite(&self) -> Option<(&'static str, f64)> {
        [
            ("t", self.t),
            ("x_b", self.x_b),
            ("y_b", self.y_b),
            ("z_b", self.z_b),
            ("vx_b", self.vx_b),
            ("vy_b", self.vy_b),
            ("vz_b", self.vz_b),
            ("ax_b", self.ax_b),
            ("ay_b", self.ay_b),
            ("az_b", self.az_b),
            ("heading_b", self.heading_b),
            ("x_s", self.x_s),
            ("y_s", self.y_s),
            ("z_s", self.z_s),
            ("vx_s", self.vx_s),
            ("vy_s", self.vy_s),
            ("lambda_lat", self.lambda_lat),
            ("lambda_n", self.lambda_n),
            ("f_n", self.f_n),
            ("lean_deg", self.lean_deg),
            ("f_leg_x", self.f_leg_x),
            ("f_leg_y", self.f_leg_y),
            ("f_leg_z", self.f_leg_z),
            ("p_h", self.p_h),
            ("p_h_abs", self.p_h_abs),
            ("p_w", self.p_w),
            ("ke", self.ke),
            ("pe", self.pe),
            ("u", self.u),
            ("v", self.v),
            ("w", self.w),
            ("theta", self.theta),
        ]
        .into_iter()
        .find(|(_, x)| !x.is_finite())
    }

    /// The force of the ice on the active skate in the rink frame [N]: the lateral constraint
    /// force `λ_lat` along `n_in = -n_out` plus the normal force `λ_n` up.
    pub fn ice_force(&self) -> DVec3 {
        let n_out = BladeFrame::new(self.side, self.theta).n_out;
        (-n_out * self.lambda_lat).extend(self.lambda_n)
    }

    /// Evaluates every output for body state (`p_b`, `v_b`) under `blade` at time `t`.
    pub fn new(mech: &Mechanics, blade: &Blade, t: f64, p_b: DVec2, v_b: DVec2) -> Self {
        Self::with_secondary(mech, blade, None, t, p_b, v_b).0
    }

    /// [`Sample::new`] with a secondary skate on the ice (double stance): the primary
    /// skate's outputs under its force, and the secondary skate's ([`SecondSample`]).
    pub fn with_secondary(
        mech: &Mechanics,
        blade: &Blade,
        secondary: Option<&Secondary>,
        t: f64,
        p_b: DVec2,
        v_b: DVec2,
    ) -> (Self, Option<SecondSample>) {
        let (f, f2): (Forces, _) = mech.solve_with(blade, secondary, v_b);
        let second = (secondary.zip(f2))
            .map(|(s, f2)| SecondSample::new(s, f2, (p_b, v_b), blade.leg.w.rate));
        (Self::of(mech, blade, &f, t, p_b, v_b), second)
    }

    fn of(mech: &Mechanics, blade: &Blade, f: &Forces, t: f64, p_b: DVec2, v_b: DVec2) -> Self {
        let leg = blade.leg;
        let f_leg = f.leg_force(mech, blade);
        let v_b3 = v_b.extend(leg.w.rate);
        let p_h = f_leg.dot(blade.r_dot);
        let rates = [leg.u.rate, leg.v.rate, leg.w.rate, leg.theta.rate];
        let p_h_abs = blade
            .partials()
            .iter()
            .zip(rates)
            .map(|(d, q_dot)| (f_leg.dot(*d) * q_dot).abs())
            .sum();
        let p_w = -(f.f_body.dot(v_b) + f.f_skate.dot(f.v_s));
        let p_s = p_b.extend(leg.w.value) + blade.r;
        let n_in = -blade.n_out;
        Self {
            t,
            side: blade.side,
            x_b: p_b.x,
            y_b: p_b.y,
            z_b: leg.w.value,
            vx_b: v_b.x,
            vy_b: v_b.y,
            vz_b: leg.w.rate,
            ax_b: f.a_b.x,
            ay_b: f.a_b.y,
            az_b: leg.w.accel,
            heading_b: (-v_b.x).atan2(v_b.y),
            x_s: p_s.x,
            y_s: p_s.y,
            z_s: p_s.z,
            vx_s: f.v_s.x,
            vy_s: f.v_s.y,
            lambda_lat: f.lambda_lat,
            lambda_n: f.lambda_n,
            f_n: f.lambda_lat.hypot(f.lambda_n),
            lean_deg: f.lambda_lat.atan2(f.lambda_n).to_degrees(),
            f_leg_x: f_leg.x,
            f_leg_y: f_leg.y,
            f_leg_z: f_leg.z,
            p_h,
            p_h_abs,
            p_w,
            ke: 0.5 * mech.m_body * v_b3.length_squared()
                + 0.5 * mech.m_skate * f.v_s.length_squared(),
            pe: mech.m_body * mech.g * leg.w.value,
            u: leg.u.value,
            v: leg.v.value,
            w: leg.w.value,
            theta: leg.theta.value,
            split: [
                f.lambda_lat * n_in.x * v_b.x,
                f.lambda_lat * n_in.y * v_b.y,
                f.lambda_n * leg.w.rate,
            ],
        }
    }

    /// Horizontal speed of B.
    pub fn speed(&self) -> f64 {
        self.vx_b.hypot(self.vy_b)
    }
}

/// What happened over one stroke.
#[derive(Clone, Copy, Debug)]
pub struct StrokeRun {
    /// The skate on the ice.
    pub side: Side,
    /// Start and end [s].
    pub t0: f64,
    /// See `t0`.
    pub t1: f64,
    /// Index of the stroke's first sample in [`Run::samples`].
    pub first_sample: usize,
    /// Number of samples that belong to the stroke (`t0 ≤ t < t1`; the last stroke includes `t1`).
    pub sample_count: usize,
    /// The state at `t1` with this stroke still active (before any switch).
    pub end: Sample,
    /// The secondary skate at `t1`, in double stance.
    pub end_second: Option<SecondSample>,
    /// `ke` just before minus just after the switch to the next stroke; `None` for the last.
    pub transition_loss: Option<f64>,
}

/// The result of simulating a plan.
#[derive(Clone, Debug)]
pub struct Run {
    /// Every output sample on the plan's grid.
    pub samples: Vec<Sample>,
    /// What happened over each stroke.
    pub strokes: Vec<StrokeRun>,
    /// In double stance, the secondary skate at each sample (`None` in single stance there);
    /// empty for a plan without double stance.
    pub second: Vec<Option<SecondSample>>,
}

impl Run {
    /// Every output finite, or the first one that is not, with its stroke.
    pub fn finite(&self) -> Result<(), SimulationError> {
        for k in 0..self.strokes.len() {
            for sample in self.stroke_interval(k) {
                if let Some((quantity, value)) = sample.non_finite() {
                    return Err(SimulationError::NonFinite {
                        stroke: k,
                        quantity,
                        value,
                        t: sample.t,
                    });
                }
            }
        }
        Ok(())
    }

    /// The samples of stroke `k` followed by its end state: the whole closed interval [t0, t1].
    pub fn stroke_interval(&self, k: usize) -> impl Iterator<Item = &Sample> {
        self.stroke_interval_with_second(k).map(|(s, _)| s)
    }

    /// [`Run::stroke_interval`] with the secondary skate at each of its samples (double
    /// stance; `None` in single stance).
    pub fn stroke_interval_with_second(
        &self,
        k: usize,
    ) -> impl Iterator<Item = (&Sample, Option<&SecondSample>)> {
        let s = &self.strokes[k];
        let range = s.first_sample..s.first_sample + s.sample_count;
        let own = &self.samples[range.clone()];
        let second = |i: usize| self.second.get(i).and_then(Option::as_ref);
        let end_is_sampled = own.last().is_some_and(|last| last.t == s.t1);
        (own.iter()
            .zip(range)
            .map(move |(sample, i)| (sample, second(i))))
        .chain((!end_is_sampled).then_some((&s.end, s.end_second.as_ref())))
    }
}

/// Why a simulation failed.
#[derive(Debug, thiserror::Error)]
pub enum SimulationError {
    /// The plan is not valid model input.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// An output stopped being finite (a plan whose numbers overflow the model).
    #[error(
        "stroke {stroke}: {quantity} is {value} at t = {t} s; the plan's numbers are out of range"
    )]
    NonFinite {
        /// Index of the stroke.
        stroke: usize,
        /// The output's name (as in the CSV).
        quantity: &'static str,
        /// Its value (NaN or ±inf).
        value: f64,
        /// When [s].
        t: f64,
    },
    /// The state stopped being finite at time `t` [s].
    #[error("the simulation diverged at t = {t} s (non-finite state)")]
    Diverged {
        /// When [s].
        t: f64,
    },
}
