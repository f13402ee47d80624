//! The figures of one stroke, computed the same way from measurement and from a model run:
//! both are first put as [`Kinematics`] (tracks of the body, the skates, their forces and
//! lean), so that each figure has one formula.

use crate::compare::measured_velocity;
use crate::model::dynamics::Mechanics;
use crate::model::{Params, Run, Side};
use crate::model_input::{CONTACT_HEIGHT, F_ON, ice_level};
use crate::numeric::{LocalPolynomial, median};
use crate::recording::{Location, Recording, Track};
use serde::Serialize;

/// The push-off starts where the skate leaves, for good, the lowest tenth of its range of
/// distances from under the body.
const PUSH_OFF_ONSET: f64 = 0.1;
/// A load is the median over this span (noise averaged out, a step kept where it is) before
/// it is compared with [`F_ON`] [s].
const LOAD_SPAN: f64 = 0.1;
/// The state at a stroke's ends (energy, speed) is read across gaps up to this long [s].
const END_GAP: f64 = 0.25;
/// The grid step of the losses' integral [s].
const LOSS_STEP: f64 = 0.01;
/// The half-span of the local fits of the body's and skate's velocities [s].
const END_FIT_SPAN: f64 = 0.15;
/// The span over which the skate's heading at take-off is fitted: its last samples on the
/// ice [s].
const TAKE_OFF_SPAN: f64 = 0.25;
/// Fewest samples, and the shortest span [s] they must cover, for a take-off heading.
const TAKE_OFF_SAMPLES: usize = 4;
const TAKE_OFF_COVER: f64 = 0.08;

/// What a stroke's figures are computed from, measured or simulated. Index 0 is the left
/// skate, 1 the right.
pub struct Kinematics {
    /// Body positions [m].
    pub body: Track<3>,
    /// Horizontal body velocities [m/s].
    pub body_velocity: Track<2>,
    /// Skate positions [m] (heights where measured).
    pub skates: [Option<Track<3>>; 2],
    /// Normal and lateral force of each skate [N].
    pub force: [Option<Track<2>>; 2],
    /// Lean of each skate, inward positive [deg].
    pub lean: [Option<Track<1>>; 2],
    /// Leg power `P_h` of the model [W] (the model's leg work is its integral).
    pub leg_power: Option<Track<1>>,
}

/// One stroke's figures, SI units as named (`lean_peak` in degrees); `None` where the data
/// cannot give it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Figures {
    /// Duration [s].
    pub duration: f64,
    /// Push-off angle: the skate's heading at take-off, outward positive [rad].
    pub theta_takeoff: Option<f64>,
    /// The standard error of `theta_takeoff` from its fit [rad] (see [`take_off_heading`]);
    /// not one of [`Figures::values`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub theta_takeoff_sd: Option<f64>,
    /// Time from the start to the push-off [s].
    pub glide: Option<f64>,
    /// Time from the push-off's start (the skate closest to under the body) to take-off [s].
    pub push_off: Option<f64>,
    /// Time within the stroke with both skates loaded [s].
    pub double_stance: Option<f64>,
    /// Mean and peak normal force of the active skate [N].
    pub f_n_mean: Option<f64>,
    pub f_n_peak: Option<f64>,
    /// Peak lean of the active skate, inward positive [deg].
    pub lean_peak: Option<f64>,
    /// Work per stroke [J]: for the model its leg work `∫ P_h dt`; for measurement the
    /// energy it takes, `Δ(E_kin + E_pot)` of the body plus the losses `∫ (k1 |v|³ + μ m g
    /// |v_S|) dt` at the straight's constants (thesis (2.7) and 5.5.3, as an audit).
    pub work: Option<f64>,
    /// Horizontal body speed at the end [m/s].
    pub speed_end: Option<f64>,
}

impl Figures {
    /// The figures' names with their units, in the order of [`Figures::values`].
    pub const NAMES: [&'static str; 10] = [
        "duration [s]",
        "theta_takeoff [rad]",
        "glide [s]",
        "push_off [s]",
        "double_stance [s]",
        "f_n_mean [N]",
        "f_n_peak [N]",
        "lean_peak [deg]",
        "work [J]",
        "speed_end [m/s]",
    ];

    /// How a person reads each figure, in the order of [`Figures::NAMES`].
    pub const READINGS: [Reading; 10] = [
        Reading::new(
            "duration",
            "s",
            1.0,
            2,
            "the stroke's time on the ice, from its skate's touchdown (a stroke change) to the next change",
        ),
        Reading::new(
            "push-off angle",
            "°",
            RAD_TO_DEG,
            1,
            "θ at take-off: the skate's heading outward from the direction of the straight when it leaves the ice (thesis fig. 4)",
        ),
        Reading::new(
            "glide",
            "s",
            1.0,
            2,
            "time from the stroke's start to the start of the push-off",
        ),
        Reading::new(
            "push-off",
            "s",
            1.0,
            2,
            "time from the push-off's start (the skate closest to under the body) to take-off",
        ),
        Reading::new(
            "both skates on the ice",
            "s",
            1.0,
            2,
            "time within the stroke with both skates loaded (double stance)",
        ),
        Reading::new(
            "mean skate force",
            "N",
            1.0,
            0,
            "f_n: the mean force on the skate in the plane of the leaned blade, what the force skate measures",
        ),
        Reading::new(
            "peak skate force",
            "N",
            1.0,
            0,
            "the largest f_n of the stroke",
        ),
        Reading::new(
            "peak lean",
            "°",
            1.0,
            1,
            "the skate's largest lean, inward positive",
        ),
        Reading::new(
            "work",
            "J",
            1.0,
            0,
            "the energy the stroke puts in: the model's leg work ∫P_h dt, or for measurement the body's gain in kinetic and potential energy plus air and ice friction (thesis 5.5.3)",
        ),
        Reading::new(
            "end speed",
            "m/s",
            1.0,
            2,
            "the body's horizontal speed at the stroke's end",
        ),
    ];

    /// Every figure, in the order of [`Figures::NAMES`].
    pub fn values(&self) -> [Option<f64>; 10] {
        [
            Some(self.duration),
            self.theta_takeoff,
            self.glide,
            self.push_off,
            self.double_stance,
            self.f_n_mean,
            self.f_n_peak,
            self.lean_peak,
            self.work,
            self.speed_end,
        ]
    }

    /// The figures from their [`Figures::values`]; a missing duration is 0, and there is no
    /// standard error of the push-off angle.
    pub fn from_values(v: [Option<f64>; 10]) -> Self {
        let [
            duration,
            theta_takeoff,
            glide,
            push_off,
            double_stance,
            f_n_mean,
            f_n_peak,
            lean_peak,
            work,
            speed_end,
        ] = v;
        Self {
            duration: duration.unwrap_or(0.0),
            theta_takeoff,
            theta_takeoff_sd: None,
            glide,
            push_off,
            double_stance,
            f_n_mean,
            f_n_peak,
            lean_peak,
            work,
            speed_end,
        }
    }
}

/// Degrees in a radian.
const RAD_TO_DEG: f64 = 180.0 / std::f64::consts::PI;

/// How a person reads one figure: its name in words, the unit shown, the factor from the
/// SI value to that unit, the decimals shown, and what it is (a tooltip).
#[derive(Clone, Copy, Debug)]
pub struct Reading {
    pub label: &'static str,
    pub unit: &'static str,
    pub scale: f64,
    pub decimals: usize,
    pub help: &'static str,
}

impl Reading {
    const fn new(
        label: &'static str,
        unit: &'static str,
        scale: f64,
        decimals: usize,
        help: &'static str,
    ) -> Self {
        Self {
            label,
            unit,
            scale,
            decimals,
            help,
        }
    }

    /// The column's heading: `push-off angle [°]`.
    pub fn heading(&self) -> String {
        format!("{} [{}]", self.label, self.unit)
    }

    /// The SI value `value` in this reading's unit and decimals (`–` where missing).
    pub fn format(&self, value: Option<f64>) -> String {
        value.map_or_else(
            || "–".into(),
            |v| format!("{:.*}", self.decimals, v * self.scale),
        )
    }
}

impl Kinematics {
    /// The recording's measurement (motion capture or iGPS positions, force skates, Xsens).
    pub fn measured(rec: &Recording) -> Option<Self> {
        let body = rec.positions(Location::Body)?.clone();
        let (body_velocity, _) = measured_velocity(&body);
        let skate = |l| rec.positions(l).cloned();
        Some(Self {
            body,
            body_velocity,
            skates: [skate(Location::LeftSkate), skate(Location::RightSkate)],
            force: [Side::Left, Side::Right].map(|s| rec.force.get(&s).cloned()),
            lean: [Side::Left, Side::Right].map(|s| rec.lean.get(&s).cloned()),
            leg_power: None,
        })
    }

    /// A model run: the active skate on the ice, the other one unloaded.
    pub fn simulated(run: &Run) -> Self {
        let mut body = Track::default();
        let mut body_velocity = Track::default();
        let mut skates: [Track<3>; 2] = Default::default();
        let mut force: [Track<2>; 2] = Default::default();
        let mut lean: [Track<1>; 2] = Default::default();
        let mut leg_power = Track::default();
        for j in 0..run.strokes.len() {
            for s in run.stroke_interval(j) {
                // A stroke's end state and the next one's first sample share their time.
                if body.t.last().is_some_and(|&t| s.t <= t) {
                    continue;
                }
                let (active, other) = (s.side.index(), s.side.other().index());
                body.push(s.t, [s.x_b, s.y_b, s.z_b]);
                body_velocity.push(s.t, [s.vx_b, s.vy_b]);
                skates[active].push(s.t, [s.x_s, s.y_s, s.z_s]);
                force[active].push(s.t, [s.f_n, s.lambda_lat]);
                force[other].push(s.t, [0.0, 0.0]);
                lean[active].push(s.t, [s.lean_deg]);
                leg_power.push(s.t, [s.p_h]);
            }
        }
        Self {
            body,
            body_velocity,
            skates: skates.map(Some),
            force: force.map(Some),
            lean: lean.map(Some),
            leg_power: Some(leg_power),
        }
    }

    /// The figures of the stroke of `side` over [a, b] at constants `params`.
    pub fn figures(&self, side: Side, a: f64, b: f64, params: &Params) -> Figures {
        let i = side.index();
        let skate = self.skates[i].as_ref().map(|s| s.window(a, b));
        let force = self.force[i].as_ref().map(|f| f.window(a, b));
        let (glide, push_off) = skate
            .as_ref()
            .and_then(|s| self.push_off_start(s, a, b))
            .map(|t| (t - a, b - t))
            .unzip();
        let f_n: Vec<f64> = force
            .iter()
            .flat_map(|f| f.v.iter().map(|v| v[0]))
            .collect();
        let lean = self.lean[i].as_ref().map(|l| l.window(a, b));
        let take_off = skate.as_ref().and_then(|s| take_off_heading(s, side));
        Figures {
            duration: b - a,
            theta_takeoff: take_off.map(|h| h.value),
            theta_takeoff_sd: take_off.map(|h| h.sd),
            glide,
            push_off,
            double_stance: self.double_stance(a, b),
            f_n_mean: (!f_n.is_empty()).then(|| f_n.iter().sum::<f64>() / f_n.len() as f64),
            f_n_peak: f_n.iter().copied().reduce(f64::max),
            lean_peak: lean.and_then(|l| l.v.iter().map(|v| v[0]).reduce(f64::max)),
            work: match &self.leg_power {
                Some(p) => integral(&p.window(a, b)),
                None => self.energy_taken(skate.as_ref(), a, b, params),
            },
            speed_end: self.speed_at(b),
        }
    }

    fn speed_at(&self, t: f64) -> Option<f64> {
        let v = at_or_end(&self.body_velocity, t)?;
        Some(v[0].hypot(v[1]))
    }

    /// Where the push-off starts: the last time the skate is within `PUSH_OFF_ONSET` of its
    /// range from its least distance across the direction of travel (closest to under the
    /// body); from there it moves sideways to take-off (thesis ch. 1: "in the push-off phase
    /// the skate moves sideways with respect to the upper body").
    fn push_off_start(&self, skate: &Track<3>, a: f64, b: f64) -> Option<f64> {
        let v = self.body_velocity.window(a, b);
        let sum = (v.v.iter()).fold(glam::DVec2::ZERO, |s, v| s + glam::DVec2::new(v[0], v[1]));
        let across = sum.try_normalize()?.perp();
        let distance: Vec<(f64, f64)> = (skate.t.iter().zip(&skate.v))
            .filter_map(|(&t, s)| {
                let b = self.body.interpolate(t, 0.1)?;
                Some((
                    t,
                    glam::DVec2::new(s[0] - b[0], s[1] - b[1]).dot(across).abs(),
                ))
            })
            .collect();
        let least = distance.iter().map(|d| d.1).reduce(f64::min)?;
        let most = distance.iter().map(|d| d.1).reduce(f64::max)?;
        let onset = least + PUSH_OFF_ONSET * (most - least);
        distance.iter().rev().find(|d| d.1 <= onset).map(|d| d.0)
    }

    /// Time in [a, b] with both skates loaded: from the force skates where both have
    /// forces, else from both skate sensors at the ice.
    fn double_stance(&self, a: f64, b: f64) -> Option<f64> {
        // The left sensor's samples in the stroke, each standing for its nominal period.
        let both =
            |grid: &[f64], period: Option<f64>, loaded: &dyn Fn(usize, f64) -> Option<bool>| {
                let n = (grid.iter())
                    .filter(|&&t| loaded(0, t) == Some(true) && loaded(1, t) == Some(true))
                    .count();
                Some(n as f64 * period?)
            };
        if let [Some(l), Some(r)] = &self.force {
            let grid = l.window(a, b - 1e-9);
            let tracks = [l, r];
            return both(&grid.t, grid.nominal_period(), &|k, t| {
                let near = tracks[k].window(t - 0.5 * LOAD_SPAN, t + 0.5 * LOAD_SPAN);
                let mut loads: Vec<f64> = near.v.iter().map(|v| v[0]).collect();
                Some(median(&mut loads)? > F_ON)
            });
        }
        if let [Some(l), Some(r)] = &self.skates {
            let ice = [ice_level(l)?, ice_level(r)?];
            let grid = l.window(a, b - 1e-9);
            let tracks = [l, r];
            return both(&grid.t, grid.nominal_period(), &|k, t| {
                Some(tracks[k].interpolate(t, 0.1)?[2] - ice[k] <= CONTACT_HEIGHT)
            });
        }
        None
    }

    /// The energy the stroke takes from the measured kinematics: the change of the body's
    /// kinetic and potential energy ((2.7): `½ M_B |v_B|²`, `M_B g z_B`, with
    /// `M_B = (1 - α/2) m`) plus what air and ice friction take (`(1 - α/2) k1 |v_B|³` and
    /// `μ m g |v_S|`, the skate's speed from its sensor where it has one).
    fn energy_taken(&self, skate: Option<&Track<3>>, a: f64, b: f64, p: &Params) -> Option<f64> {
        self.energy_audit(skate, a, b, p).map(|e| e.taken())
    }

    /// [`Kinematics::energy_taken`] in its parts: the change of energy and the air and ice
    /// losses over [a, b]; `None` where the body's samples do not cover it.
    pub fn energy_audit(
        &self,
        skate: Option<&Track<3>>,
        a: f64,
        b: f64,
        p: &Params,
    ) -> Option<EnergyTaken> {
        let m = Mechanics::new(p);
        let energy = |t: f64| {
            let z = self.body.interpolate(t, END_GAP)?[2];
            let v = velocity_within(&self.body, t, END_FIT_SPAN)?;
            Some(0.5 * m.m_body * v.length_squared() + m.m_body * m.g * z)
        };
        let change = energy(b)? - energy(a)?;
        // The losses over the whole of [a, b], on a fine grid: the measured velocities stop
        // short of a stroke's ends by up to a sample (a 30 Hz iGPS loses 2 % of the work).
        let steps = ((b - a) / LOSS_STEP).ceil().max(2.0) as usize;
        let grid: Vec<f64> = (0..=steps)
            .map(|k| a + (b - a) * k as f64 / steps as f64)
            .collect();
        let mut at = Vec::with_capacity(grid.len());
        let (mut air, mut ice) = (
            Vec::with_capacity(grid.len()),
            Vec::with_capacity(grid.len()),
        );
        for &t in &grid {
            let Some(v) = velocity_within(&self.body, t, END_FIT_SPAN) else {
                continue;
            };
            let body = v.truncate().length();
            let on_ice = skate
                .and_then(|s| velocity_within(s, t, END_FIT_SPAN))
                .map_or(body, |v| v.truncate().length());
            at.push(t);
            air.push(m.drag_body * body.powi(3) + m.drag_skate * on_ice.powi(3));
            ice.push(m.ice_friction * on_ice);
        }
        // Across a gap in the sensor's samples the losses are integrated over their
        // neighbours, up to `END_GAP`; longer gaps leave the work unknown.
        let covered = at.first() == grid.first()
            && at.last() == grid.last()
            && at.windows(2).all(|w| w[1] - w[0] <= END_GAP);
        let simpson = crate::model::summary::simpson;
        covered.then(|| EnergyTaken {
            change,
            air: simpson(&at, &air),
            ice: simpson(&at, &ice),
        })
    }

    /// The skates' own energy beyond what the model lumps (the swing skate carried at B's
    /// velocity and height, the active one on the ice): `½ m_s (|v_L|² + |v_R|² - |v_B|²) +
    /// m_s g (z_L + z_R - z_B)`, `m_s = α m / 2`, from the measured skate sensors; its change
    /// over [a, b] [J], `None` without both skates' samples there.
    pub fn skate_energy_change(&self, a: f64, b: f64, p: &Params) -> Option<f64> {
        let m = Mechanics::new(p);
        let [Some(l), Some(r)] = &self.skates else {
            return None;
        };
        let energy = |t: f64| {
            let v_b = velocity_within(&self.body, t, END_FIT_SPAN)?;
            let z_b = self.body.interpolate(t, END_GAP)?[2];
            let mut e = -0.5 * v_b.length_squared() - m.g * z_b;
            for skate in [l, r] {
                let v = velocity_within(skate, t, END_FIT_SPAN)?;
                e += 0.5 * v.length_squared() + m.g * skate.interpolate(t, END_GAP)?[2];
            }
            Some(m.m_skate * e)
        };
        Some(energy(b)? - energy(a)?)
    }
}

/// The energy measured kinematics say a span took: its change and its losses [J].
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct EnergyTaken {
    /// `Δ(½ M_B |v_B|² + M_B g z_B)`.
    pub change: f64,
    /// Air drag, `∫ ((1 - α/2) k1 |v_B|³ + (α/2) k1 |v_S|³) dt`.
    pub air: f64,
    /// Ice friction, `∫ μ m g |v_S| dt`.
    pub ice: f64,
}

impl EnergyTaken {
    /// What the legs must have put in: the change plus the losses.
    pub fn taken(&self) -> f64 {
        self.change + self.air + self.ice
    }
}

/// The value at `t`, or the last one where `t` lies just past the last sample (a stroke's
/// end, where the grid stops a step short).
pub(super) fn at_or_end<const N: usize>(track: &Track<N>, t: f64) -> Option<[f64; N]> {
    track.interpolate(t, END_GAP).or_else(|| {
        let i = track.t.partition_point(|&s| s <= t).checked_sub(1)?;
        (t - track.t[i] <= 0.02).then(|| track.v[i])
    })
}

/// The 3D velocity at `t` from a local quadratic through the samples of `track` within
/// `span` of it (for the body and skate, `END_FIT_SPAN` each side: across a stroke
/// change the bias of its kink is 0.4 % of a stroke's work on the bundled recipe, where a
/// one-sided cubic's noise on 30 Hz iGPS is hundreds of joules).
fn velocity_within(track: &Track<3>, t: f64, span: f64) -> Option<glam::DVec3> {
    let from = track.t.partition_point(|&s| s < t - span);
    let to = track.t.partition_point(|&s| s <= t + span);
    let fit = LocalPolynomial::new(&track.t[from..to], t, 2)?;
    let rate = |k: usize| Some(fit.coefficients(track.v[from..to].iter().map(|p| p[k]))?[1]);
    Some(glam::DVec3::new(rate(0)?, rate(1)?, rate(2)?))
}

/// `∫ f dt` over a track's samples (Simpson's rule); `None` with fewer than two.
fn integral(f: &Track<1>) -> Option<f64> {
    (f.len() >= 2).then(|| {
        let values: Vec<f64> = f.v.iter().map(|v| v[0]).collect();
        crate::model::summary::simpson(&f.t, &values)
    })
}

/// A heading fitted to samples, with its standard error [rad].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Heading {
    pub value: f64,
    pub sd: f64,
}

/// The skate's heading at the end of `skate` (its samples on the ice in this stroke), as the
/// model's θ (spec "Measured data → model input": L `atan2(-vx, vy)`, R `atan2(vx, vy)`):
/// the direction of a straight line fitted by least squares to the skate's positions over
/// its last [`TAKE_OFF_SPAN`] on the ice (x and y each linear in time, which keeps the
/// direction of a path along the blade whatever its speed does), with the standard error of
/// that direction from the fit's residuals. One chord or a local quadratic at the end carries
/// the sensor's noise straight into the angle (0.03 rad on iGPS); the line averages it over
/// the span, at the cost of reading the mean heading over it where the blade turns.
/// Where a gap leaves too few samples there, the span is doubled; `None` with fewer than
/// [`TAKE_OFF_SAMPLES`] samples covering [`TAKE_OFF_COVER`] even then.
pub fn take_off_heading(skate: &Track<3>, side: Side) -> Option<Heading> {
    let end = *skate.t.last()?;
    // The last span, or twice that where a gap left too few samples in it.
    let (t, p) = [TAKE_OFF_SPAN, 2.0 * TAKE_OFF_SPAN]
        .into_iter()
        .find_map(|span| {
            let from = skate.t.partition_point(|&t| t < end - span);
            let t = &skate.t[from..];
            (t.len() >= TAKE_OFF_SAMPLES && end - t[0] >= TAKE_OFF_COVER)
                .then(|| (t, &skate.v[from..]))
        })?;
    let n = t.len();
    let mean = |f: &dyn Fn(usize) -> f64| (0..n).map(f).sum::<f64>() / n as f64;
    let t_mean = mean(&|i| t[i]);
    let spread: f64 = (0..n).map(|i| (t[i] - t_mean).powi(2)).sum();
    // Slope, and its standard error, of one coordinate against time.
    let slope = |k: usize| {
        let y_mean = mean(&|i| p[i][k]);
        let rate = (0..n)
            .map(|i| (t[i] - t_mean) * (p[i][k] - y_mean))
            .sum::<f64>()
            / spread;
        let residual: f64 = (0..n)
            .map(|i| (p[i][k] - y_mean - rate * (t[i] - t_mean)).powi(2))
            .sum();
        (rate, (residual / (n - 2) as f64 / spread).sqrt())
    };
    let ((vx, sx), (vy, sy)) = (slope(0), slope(1));
    let speed2 = vx * vx + vy * vy;
    if speed2.is_nan() || speed2 <= 0.0 {
        return None;
    }
    let value = match side {
        Side::Left => (-vx).atan2(vy),
        Side::Right => vx.atan2(vy),
    };
    let sd = ((vy * sx).powi(2) + (vx * sy).powi(2)).sqrt() / speed2;
    Some(Heading { value, sd })
}
