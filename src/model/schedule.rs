//! The integration's schedule: everything about a run that depends on the plan alone (its
//! times, where steps split at stroke changes, the blade frame and leg extension at every
//! RK4 stage), worked out once. Runs with other constants or another start replay it: a fit
//! varies those hundreds of times over one plan.

use super::double_stance::Secondary;
use super::dynamics::{Blade, Mechanics};
use super::plan::{Initial, Params, PlanError, Side, StrokePlan};
use super::sensitivity::{Columns, Linearised, SampleTangent, StateTangent};
use super::simulate::{Run, Sample, SimulationError, StrokeRun};
use glam::DVec2;
use std::ops::{Add, Mul};

/// One thing the integration does, in order.
#[derive(Clone, Copy, Debug)]
enum Op {
    /// An output sample at `t` with the current blade.
    Sample { t: f64 },
    /// One RK4 step of length `h` to `t_next`, with the blades at the middle and the end
    /// (which becomes the current one), followed by the velocity projection.
    Step {
        t_next: f64,
        h: f64,
        mid: usize,
        end: usize,
    },
    /// Stroke `k` ends at `t1`; the next one's blade, if there is a next one.
    StrokeEnd {
        k: usize,
        t1: f64,
        next: Option<usize>,
    },
}

/// A plan's schedule (see the module docs).
#[derive(Clone, Debug)]
pub struct Schedule {
    blades: Vec<Blade>,
    /// The secondary skate at each blade's instant, in double stance (parallel to `blades`;
    /// empty without double stance).
    seconds: Vec<Option<Secondary>>,
    ops: Vec<Op>,
    /// Side, start and end of each stroke.
    strokes: Vec<(Side, f64, f64)>,
    samples: usize,
}

impl Schedule {
    /// The schedule of a valid plan: the grid `t0 + n dt`, each step that would cross a
    /// stroke change split there (spec "Integration (2.8, appendix C)").
    pub fn new(plan: &StrokePlan) -> Result<Self, SimulationError> {
        plan.validate()?;
        let (t_start, dt) = (plan.t_start(), plan.dt);
        let grid = |n: usize| t_start + n as f64 * dt;
        // Grid points this close to a stroke change are taken to be on it.
        let snap = 1e-6 * dt;
        let first = &plan.strokes[0];
        let mut blades = vec![Blade::new(first.side, first.leg_at(t_start))];
        let secondary = |k: usize, t: f64| {
            let d = plan.double_stance.as_ref()?;
            d.secondary(&plan.strokes, k, t, (dt, plan.params.mass))
        };
        let double = plan.double_stance.is_some();
        let mut seconds = Vec::new();
        let mut second_at = |k: usize, t: f64| {
            if double {
                seconds.push(secondary(k, t));
            }
        };
        second_at(0, t_start);
        let mut ops = Vec::with_capacity(3 * ((plan.t_end() - t_start) / dt) as usize + 8);
        let mut strokes = Vec::with_capacity(plan.strokes.len());
        let (mut t, mut n, mut samples) = (t_start, 0usize, 0usize);
        for (k, stroke) in plan.strokes.iter().enumerate() {
            let last = k + 1 == plan.strokes.len();
            let t1 = stroke.t1();
            loop {
                let on_grid = (grid(n) - t).abs() <= snap;
                if on_grid {
                    ops.push(Op::Sample { t });
                    samples += 1;
                    n += 1;
                }
                if t >= t1 {
                    break;
                }
                let next = if grid(n) < t1 - snap { grid(n) } else { t1 };
                let h = next - t;
                blades.push(Blade::new(stroke.side, stroke.leg_at(t + 0.5 * h)));
                second_at(k, t + 0.5 * h);
                blades.push(Blade::new(stroke.side, stroke.leg_at(t + h)));
                second_at(k, t + h);
                ops.push(Op::Step {
                    t_next: next,
                    h,
                    mid: blades.len() - 2,
                    end: blades.len() - 1,
                });
                t = next;
                if t == t1 && !last {
                    break;
                }
            }
            let next = plan.strokes.get(k + 1).map(|next| {
                blades.push(Blade::new(next.side, next.leg_at(t1)));
                second_at(k + 1, t1);
                blades.len() - 1
            });
            ops.push(Op::StrokeEnd { k, t1, next });
            strokes.push((stroke.side, stroke.t0, t1));
        }
        Ok(Self {
            blades,
            seconds,
            ops,
            strokes,
            samples,
        })
    }

    /// Runs the schedule with constants `params` from `initial`: the initial velocity
    /// projected onto the first skate's constraint ((1.7.2)), classic RK4 with the projection
    /// after every step, an impulsive projection at each stroke change.
    pub fn run(&self, params: &Params, initial: &Initial) -> Result<Run, SimulationError> {
        self.run_traced(params, initial, None)
    }

    /// [`Schedule::run`] with the forward sensitivities of every output sample
    /// ([`SampleTangent`], in the order of the run's samples): the same run, bit for bit.
    pub fn run_with_tangents(
        &self,
        params: &Params,
        initial: &Initial,
    ) -> Result<(Run, Vec<SampleTangent>), SimulationError> {
        if !self.seconds.is_empty() {
            return Err(SimulationError::Plan(PlanError::Invalid {
                field: "double_stance".into(),
                problem: "forward sensitivities are derived for single stance only".into(),
            }));
        }
        let mut tangents = Vec::with_capacity(self.samples);
        let run = self.run_traced(params, initial, Some(&mut tangents))?;
        Ok((run, tangents))
    }

    /// The run, and where `tangents` is given the samples' tangents pushed onto it.
    fn run_traced(
        &self,
        params: &Params,
        initial: &Initial,
        mut tangents: Option<&mut Vec<SampleTangent>>,
    ) -> Result<Run, SimulationError> {
        params.validate()?;
        initial.validate()?;
        let mech = Mechanics::new(params);
        let mut samples = Vec::with_capacity(self.samples);
        let mut strokes: Vec<StrokeRun> = Vec::with_capacity(self.strokes.len());
        let mut blade = &self.blades[0];
        let mut second = self.second(0);
        let mut seconds = Vec::with_capacity(if self.seconds.is_empty() {
            0
        } else {
            self.samples
        });
        let mut p = DVec2::new(initial.x, initial.y);
        let mut v = blade.project(DVec2::new(initial.vx, initial.vy));
        let mut state = tangents.is_some().then(|| StateTangent::initial(blade));
        let mut first_sample = 0;
        for op in &self.ops {
            match *op {
                Op::Sample { t } => {
                    let (sample, secondary) = Sample::with_secondary(&mech, blade, second, t, p, v);
                    if !self.seconds.is_empty() {
                        seconds.push(secondary);
                    }
                    if let (Some(out), Some(state)) = (tangents.as_deref_mut(), &state) {
                        out.push(SampleTangent::new(&mech, blade, v, &sample, state));
                    }
                    samples.push(sample);
                }
                Op::Step {
                    t_next,
                    h,
                    mid,
                    end,
                } => {
                    let stages = [
                        (blade, second),
                        (&self.blades[mid], self.second(mid)),
                        (&self.blades[end], self.second(end)),
                    ];
                    (p, v) = step(&mech, stages, h, (p, v), state.as_mut());
                    if !(p.is_finite() && v.is_finite()) {
                        return Err(SimulationError::Diverged { t: t_next });
                    }
                    blade = &self.blades[end];
                    second = self.second(end);
                }
                Op::StrokeEnd { k, t1, next } => {
                    let (end, end_second) = Sample::with_secondary(&mech, blade, second, t1, p, v);
                    let transition_loss = next.map(|next| {
                        blade = &self.blades[next];
                        second = self.second(next);
                        v = blade.project(v);
                        if let Some(state) = &mut state {
                            state.v = state.v.projected(blade.n_out);
                        }
                        end.ke - Sample::new(&mech, blade, t1, p, v).ke
                    });
                    let (side, t0, t1) = self.strokes[k];
                    strokes.push(StrokeRun {
                        side,
                        t0,
                        t1,
                        first_sample,
                        sample_count: samples.len() - first_sample,
                        end,
                        end_second,
                        transition_loss,
                    });
                    first_sample = samples.len();
                }
            }
        }
        Ok(Run {
            samples,
            strokes,
            second: seconds,
        })
    }

    /// The secondary skate at blade `i`'s instant, in double stance.
    fn second(&self, i: usize) -> Option<&Secondary> {
        self.seconds.get(i).and_then(Option::as_ref)
    }
}

/// One RK4 step of length `h` from the state (`p`, `v`) under the blades (and secondary
/// skates, in double stance) at its start, middle and end, followed by the velocity
/// projection at the end; where `tangent` is given, its state's tangent taken through the same
/// stages ([`Linearised`]).
fn step(
    mech: &Mechanics,
    [(start, s1), (mid, s2), (end, s3)]: [(&Blade, Option<&Secondary>); 3],
    h: f64,
    (p, v): (DVec2, DVec2),
    tangent: Option<&mut StateTangent>,
) -> (DVec2, DVec2) {
    let a1 = mech.acceleration_with(start, s1, v);
    let v2 = v + 0.5 * h * a1;
    let a2 = mech.acceleration_with(mid, s2, v2);
    let v3 = v + 0.5 * h * a2;
    let a3 = mech.acceleration_with(mid, s2, v3);
    let v4 = v + h * a3;
    let a4 = mech.acceleration_with(end, s3, v4);
    if let Some(tangent) = tangent {
        let stage =
            |blade, v, dv: &Columns| Linearised::new(mech, blade, v).acceleration_tangent(dv);
        let dv1 = tangent.v;
        let da1 = stage(start, v, &dv1);
        let dv2 = dv1 + da1 * (0.5 * h);
        let da2 = stage(mid, v2, &dv2);
        let dv3 = dv1 + da2 * (0.5 * h);
        let da3 = stage(mid, v3, &dv3);
        let dv4 = dv1 + da3 * h;
        let da4 = stage(end, v4, &dv4);
        tangent.p = rk4_sum(tangent.p, [dv1, dv2, dv3, dv4], h);
        tangent.v = rk4_sum(dv1, [da1, da2, da3, da4], h).projected(end.n_out);
    }
    let p_next = rk4_sum(p, [v, v2, v3, v4], h);
    let v_next = rk4_sum(v, [a1, a2, a3, a4], h);
    (p_next, end.project(v_next))
}

/// The classic RK4 update `y + h/6 (k1 + 2 k2 + 2 k3 + k4)` (appendix C).
fn rk4_sum<T>(y: T, [k1, k2, k3, k4]: [T; 4], h: f64) -> T
where
    T: Copy + Add<Output = T> + Mul<f64, Output = T>,
{
    y + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

/// Simulates a plan: validates it, projects the initial velocity onto the first skate's
/// constraint (spec "Integration", (1.7.2)), then integrates stroke by stroke with RK4 on the
/// grid `t0 + n dt` (2.8, appendix C); a step that would cross a stroke change is split
/// there, so switches happen exactly at the boundary.
///
/// # Example
/// ```
/// use skater::model::{Summary, example::SteadyStraight, simulate};
///
/// // The spec's steady straight: six strokes of 1.4 s at 8.7 m/s.
/// let run = simulate(&SteadyStraight::default().plan())?;
/// assert_eq!(run.strokes.len(), 6);
/// let summary = Summary::of(&run);
/// assert!((summary.mean_speed - 8.7).abs() < 0.2);
/// // Energy balance (spec "Outputs"): Δ(ke + pe) = ∫ p_h dt - ∫ p_w dt within each stroke.
/// assert!(summary.strokes.iter().all(|s| s.energy_residual.abs() < 0.05));
/// # Ok::<(), skater::model::SimulationError>(())
/// ```
pub fn simulate(plan: &StrokePlan) -> Result<Run, SimulationError> {
    let run = Schedule::new(plan)?.run(&plan.params, &plan.initial)?;
    run.finite()?;
    Ok(run)
}
