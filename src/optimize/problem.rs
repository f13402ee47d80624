//! The optimisation problem: knobs to plan, plan to the figures the constraints and the
//! objective read, and the solver's runs.

use super::Athlete;
use crate::model::example::SteadyStraight;
use crate::model::{StrokePlan, simulate};
use rayon::prelude::*;
use serde::Serialize;

/// What to optimise.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Objective {
    /// The highest mean speed.
    MaxSpeed,
    /// The least mean leg power at this mean speed [m/s].
    MinPower(f64),
}

/// The knobs of a steady straight: what the optimiser moves.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Knobs {
    /// Speed along the first blade at the start [m/s].
    pub start_speed: f64,
    /// Stroke time T [s].
    pub stroke_time: f64,
    /// Blade heading outward θ, the push-off angle [rad].
    pub theta: f64,
    /// Push-off strength: the recipe's lateral push (docs/model.md, "A steady straight")
    /// times this.
    pub push: f64,
    /// The skate's lateral offset v at the stroke start [m].
    pub v_start: f64,
    /// Mean height of B above the ice [m].
    pub height: f64,
    /// Vertical amplitude of B, a fraction of the height.
    pub amplitude: f64,
}

/// Each knob's bounds, in the order of [`Knobs::from_array`].
fn bounds(athlete: &Athlete) -> [(f64, f64); 7] {
    let (t_lo, t_hi) = athlete.stroke_time.unwrap_or((0.7, 2.0));
    [
        (5.0, 17.0),
        (t_lo, t_hi),
        (0.02, 0.40),
        (0.2, 3.0),
        (-0.2, 0.5),
        (0.5, athlete.leg_max),
        (0.0, 0.15),
    ]
}

impl Knobs {
    fn from_array(x: [f64; 7]) -> Self {
        Self {
            start_speed: x[0],
            stroke_time: x[1],
            theta: x[2],
            push: x[3],
            v_start: x[4],
            height: x[5],
            amplitude: x[6],
        }
    }

    /// The stroke plan of `strokes` identical strokes with these knobs for `athlete`.
    pub fn plan(&self, athlete: &Athlete, strokes: usize) -> StrokePlan {
        let recipe = SteadyStraight {
            strokes,
            duration: self.stroke_time,
            speed: self.start_speed,
            params: athlete.params(),
            theta: self.theta,
            z_ave: self.height,
            amplitude: self.amplitude,
            v_start: self.v_start,
            dt: 0.01,
        };
        let mut plan = recipe.plan();
        for s in &mut plan.strokes {
            s.v.c1 *= self.push;
            s.v.a.iter_mut().for_each(|a| *a *= self.push);
        }
        plan
    }
}

/// What one plan does: the figures the objective and the constraints read.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Evaluation {
    /// Distance along the straight over time [m/s].
    pub mean_speed: f64,
    /// Mean leg power P_h [W].
    pub mean_power: f64,
    /// Largest leg power P_h [W].
    pub peak_power: f64,
    /// Largest distance from B to the skate [m].
    pub leg_reach: f64,
    /// Least vertical ice force λ_n [N].
    pub least_vertical_force: f64,
    /// The last sample's horizontal speed over the start speed, less 1.
    pub speed_drift: f64,
    /// The energy balance over the straight (thesis 5.5.3), term by term [J]: the legs' work
    /// ∫P_h dt, the friction's ∫P_w dt, what the stroke changes add (less their
    /// transition losses; positive where the model's projection creates energy), the change
    /// of kinetic and potential energy, and what the first four leave unexplained.
    pub leg_work: f64,
    pub friction_work: f64,
    pub switch_energy: f64,
    pub energy_change: f64,
    pub energy_closing: f64,
}

impl Evaluation {
    /// The plan's run, measured; `None` where the plan is not valid or the run fails.
    pub fn of(plan: &StrokePlan) -> Option<Self> {
        plan.validate().ok()?;
        let run = simulate(plan).ok()?;
        let s = &run.samples;
        let (first, last) = (s.first()?, s.last()?);
        let duration = last.t - first.t;
        let n = s.len() as f64;
        let fold = |f: &dyn Fn(&crate::model::Sample) -> f64, max: bool| {
            s.iter()
                .map(f)
                .fold(if max { f64::MIN } else { f64::MAX }, |a, b| {
                    if max { a.max(b) } else { a.min(b) }
                })
        };
        let mut leg_work = 0.0;
        let mut friction_work = 0.0;
        for k in 0..run.strokes.len() {
            let interval: Vec<&crate::model::Sample> = run.stroke_interval(k).collect();
            let t: Vec<f64> = interval.iter().map(|x| x.t).collect();
            let power = |f: fn(&crate::model::Sample) -> f64| -> Vec<f64> {
                interval.iter().map(|x| f(x)).collect()
            };
            leg_work += crate::model::summary::simpson(&t, &power(|x| x.p_h));
            friction_work += crate::model::summary::simpson(&t, &power(|x| x.p_w));
        }
        let switch_energy = -(run.strokes.iter())
            .filter_map(|s| s.transition_loss)
            .sum::<f64>();
        let energy_change = (last.ke + last.pe) - (first.ke + first.pe);
        let evaluation = Self {
            leg_work,
            friction_work,
            switch_energy,
            energy_change,
            energy_closing: energy_change - (leg_work - friction_work + switch_energy),
            mean_speed: (last.y_b - first.y_b) / duration.max(1e-9),
            mean_power: s.iter().map(|x| x.p_h).sum::<f64>() / n,
            peak_power: fold(&|x| x.p_h, true),
            leg_reach: fold(
                &|x| {
                    ((x.x_b - x.x_s).powi(2) + (x.y_b - x.y_s).powi(2) + (x.z_b - x.z_s).powi(2))
                        .sqrt()
                },
                true,
            ),
            least_vertical_force: fold(&|x| x.lambda_n, false),
            speed_drift: last.vx_b.hypot(last.vy_b) / first.vx_b.hypot(first.vy_b) - 1.0,
        };
        [
            evaluation.mean_speed,
            evaluation.mean_power,
            evaluation.peak_power,
            evaluation.leg_reach,
            evaluation.least_vertical_force,
            evaluation.speed_drift,
        ]
        .iter()
        .all(|v| v.is_finite())
        .then_some(evaluation)
    }

    /// The constraints as `g ≥ 0` each, scaled to comparable sizes, with their names.
    fn constraints(
        &self,
        athlete: &Athlete,
        objective: Objective,
        no_switch_gain: bool,
    ) -> Vec<(&'static str, f64)> {
        let mut g = vec![
            (
                "leg reach",
                (athlete.leg_max - self.leg_reach) / athlete.leg_max,
            ),
            (
                "peak power",
                (athlete.power_peak - self.peak_power) / athlete.power_peak,
            ),
            (
                "mean power",
                (athlete.power_mean - self.mean_power) / athlete.power_mean,
            ),
            (
                "ice pushes",
                self.least_vertical_force / (athlete.mass * 9.81),
            ),
            (
                "steady (speed back within 1 %)",
                0.01 - self.speed_drift.abs(),
            ),
        ];
        if let Objective::MinPower(v) = objective {
            g.push(("the given speed", 0.005 - (self.mean_speed / v - 1.0).abs()));
        }
        if no_switch_gain {
            g.push((
                "no energy from the stroke changes",
                -self.switch_energy / self.leg_work.abs().max(1.0),
            ));
        }
        g
    }
}

/// How one start ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StartReport {
    pub start: Knobs,
    pub end: Knobs,
    pub status: String,
    pub objective: f64,
    pub feasible: bool,
}

/// The best technique found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Optimum {
    pub knobs: Knobs,
    pub evaluation: Evaluation,
    /// The constraints within 1 % of their limit at the optimum.
    pub active: Vec<String>,
    /// Every constraint's margin (`g ≥ 0`, scaled) at the optimum.
    pub margins: Vec<(String, f64)>,
    pub starts: Vec<StartReport>,
    /// Model runs over all starts.
    pub evaluations: usize,
}

/// How the optimiser runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OptimizeOptions {
    /// Strokes in the plan.
    pub strokes: usize,
    /// Solver starts, run in parallel.
    pub starts: usize,
    /// Keep out techniques whose speed leans on energy the stroke changes create (the
    /// model's projection at a change can add energy): the switches' net energy ≤ 0.
    pub no_switch_gain: bool,
    /// Figures held at a value (a measured one) while the others are optimised.
    pub hold: Hold,
}

/// Figures of the technique held fixed: the stroke time [s], the push-off angle θ [rad] and
/// the height of B [m], each within its range.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Hold {
    pub stroke_time: Option<f64>,
    pub theta: Option<f64>,
    pub height: Option<f64>,
}

impl Hold {
    /// `bounds` with the held figures' ranges shrunk to their values (clamped into them).
    fn apply(&self, mut bounds: [(f64, f64); 7]) -> [(f64, f64); 7] {
        for (i, value) in [(1, self.stroke_time), (2, self.theta), (5, self.height)] {
            if let Some(v) = value.filter(|v| v.is_finite()) {
                let v = v.clamp(bounds[i].0, bounds[i].1);
                bounds[i] = (v, v);
            }
        }
        bounds
    }
}

impl Default for OptimizeOptions {
    fn default() -> Self {
        Self {
            strokes: 6,
            starts: 8,
            no_switch_gain: false,
            hold: Hold::default(),
        }
    }
}

/// The best steady straight for `athlete` by `objective` (`progress` after each start);
/// `None` where no start found a technique that keeps every limit.
pub fn optimize(
    athlete: &Athlete,
    objective: Objective,
    options: &OptimizeOptions,
    progress: &(dyn Fn() + Sync),
) -> Option<Optimum> {
    let (strokes, starts) = (options.strokes, options.starts);
    let bounds = options.hold.apply(bounds(athlete));
    let scale = |u: &[f64]| -> [f64; 7] {
        std::array::from_fn(|i| bounds[i].0 + u[i].clamp(0.0, 1.0) * (bounds[i].1 - bounds[i].0))
    };
    let evaluations = std::sync::atomic::AtomicUsize::new(0);
    let evaluate = |u: &[f64]| {
        evaluations.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        Evaluation::of(&Knobs::from_array(scale(u)).plan(athlete, strokes))
    };
    // Starts spread over the box (a fixed low-discrepancy sequence: reproducible).
    let first: Vec<[f64; 7]> = (0..starts.max(1))
        .map(|k| std::array::from_fn(|i| ((k as f64 + 0.5) * GOLDEN[i]).fract() * 0.6 + 0.2))
        .collect();
    let reports: Vec<(StartReport, Vec<f64>)> = first
        .par_iter()
        .map(|u0| {
            let report = solve(u0, &evaluate, athlete, objective, options.no_switch_gain);
            progress();
            report
        })
        .map(|(status, u, value)| {
            let end = Knobs::from_array(scale(&u));
            let feasible = evaluate(&u).is_some_and(|e| {
                e.constraints(athlete, objective, options.no_switch_gain)
                    .iter()
                    .all(|(_, g)| *g >= -1e-4)
            });
            (
                StartReport {
                    start: Knobs::from_array(scale(&first[0])),
                    end,
                    status,
                    objective: value,
                    feasible,
                },
                u,
            )
        })
        .collect();
    let mut reports = reports;
    for (k, (report, _)) in reports.iter_mut().enumerate() {
        report.start = Knobs::from_array(scale(&first[k]));
    }
    let best = (reports.iter())
        .filter(|(r, _)| r.feasible)
        .min_by(|a, b| a.0.objective.total_cmp(&b.0.objective))?;
    let knobs = best.0.end;
    let evaluation = Evaluation::of(&knobs.plan(athlete, strokes))?;
    let margins: Vec<(String, f64)> = (evaluation
        .constraints(athlete, objective, options.no_switch_gain)
        .into_iter())
    .map(|(n, g)| (n.to_owned(), g))
    .collect();
    let active = (margins.iter())
        .filter(|(_, g)| *g < 0.01)
        .map(|(n, _)| n.clone())
        .collect();
    Some(Optimum {
        knobs,
        evaluation,
        active,
        margins,
        starts: reports.into_iter().map(|(r, _)| r).collect(),
        evaluations: evaluations.into_inner(),
    })
}

/// Fractional parts of multiples of these spread the starts (the first primes' square roots).
const GOLDEN: [f64; 7] = [
    0.414_213_562,
    0.732_050_808,
    0.236_067_977,
    0.645_751_311,
    0.316_624_790,
    0.605_551_275,
    0.123_105_626,
];

/// Most model runs one start may make.
const MAX_EVALUATIONS: usize = 600;

/// One COBYLA run from `u0` (scaled knobs): status, end point and objective.
fn solve(
    u0: &[f64; 7],
    evaluate: &(dyn Fn(&[f64]) -> Option<Evaluation> + Sync),
    athlete: &Athlete,
    objective: Objective,
    no_switch_gain: bool,
) -> (String, Vec<f64>, f64) {
    // COBYLA asks for the objective and then each constraint at the same point: the model
    // runs once per point, its figures kept for the calls that follow.
    let last: std::cell::RefCell<Option<(Vec<f64>, Option<Evaluation>)>> = Default::default();
    let evaluate = |u: &[f64]| {
        if let Some((at, e)) = &*last.borrow()
            && at.as_slice() == u
        {
            return *e;
        }
        let e = evaluate(u);
        *last.borrow_mut() = Some((u.to_vec(), e));
        e
    };
    let evaluate = &evaluate;
    let cost = |u: &[f64], _: &mut ()| match evaluate(u) {
        Some(e) => match objective {
            Objective::MaxSpeed => -e.mean_speed,
            Objective::MinPower(_) => e.mean_power / athlete.power_mean,
        },
        None => 1e3,
    };
    // One closure per constraint (COBYLA asks for them one by one); a failed run counts as
    // far outside.
    let names = Evaluation::default()
        .constraints(athlete, objective, no_switch_gain)
        .len();
    let constraint = |k: usize| {
        move |u: &[f64], _: &mut ()| {
            evaluate(u).map_or(-1.0, |e| {
                e.constraints(athlete, objective, no_switch_gain)[k].1
            })
        }
    };
    let closures: Vec<_> = (0..names).map(constraint).collect();
    let cons: Vec<&dyn cobyla::Func<()>> = closures
        .iter()
        .map(|c| c as &dyn cobyla::Func<()>)
        .collect();
    let unit = [(0.0, 1.0); 7];
    let tolerances = cobyla::StopTols {
        ftol_rel: 1e-6,
        ..cobyla::StopTols::default()
    };
    match cobyla::minimize(
        cost,
        u0,
        &unit,
        &cons,
        (),
        MAX_EVALUATIONS,
        cobyla::RhoBeg::All(0.1),
        Some(tolerances),
    ) {
        Ok((status, u, value)) => (format!("{status:?}"), u, value),
        Err((status, u, value)) => (format!("{status:?}"), u, value),
    }
}
