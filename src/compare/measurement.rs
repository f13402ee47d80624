//! What a straight's measurement offers for comparison: the body's positions and velocities
//! and both skates' normal forces on their own samples, their noise levels, and the model
//! interpolated to those samples.

use super::{Comparison, Pairs, PerVariable, Variable, WEIGHTS};
#[cfg(test)]
use crate::model::Sample;
use crate::model::sensitivity::{Columns, DIRECTIONS, SampleTangent};
use crate::model::{Run, Side};
use crate::numeric::{Ends, LocalPolynomial, bracket_with, noise_level};
use crate::recording::{Location, Recording, Track};

/// Where a time falls among a run's samples: at fraction `f` from sample `a` to sample `b`
/// (the same sample on a sample's time) for the body's state, and whose skate is on the ice.
#[derive(Clone, Copy, Debug)]
struct Located {
    a: usize,
    b: usize,
    f: f64,
    on_ice: OnIce,
}

/// Where the force of the skate on the ice comes from.
#[derive(Clone, Copy, Debug)]
enum OnIce {
    /// Both samples' skate: interpolated like the state.
    Both,
    /// One sample's skate alone (a stroke change lies between the two).
    Sample(usize),
    /// The secondary skate at that sample (double stance): its force `|F2|`.
    Second(usize),
}

impl Located {
    /// Where `t` falls in `run` (`None` outside it). Between the last sample of a stroke and
    /// the first of the next, the skate on the ice (and its force) is the old one before the
    /// stroke change and the new one from it on; a time on a sample is that sample.
    fn new(run: &Run, t: f64) -> Option<Self> {
        let s = &run.samples;
        let at = bracket_with(s.len(), |i| s[i].t, t, Ends::Inside, 1e-9)?;
        if at.lo == at.hi {
            return Some(Self {
                a: at.lo,
                b: at.lo,
                f: 0.0,
                on_ice: OnIce::Sample(at.lo),
            });
        }
        let (i, a, b) = (at.hi, &s[at.lo], &s[at.hi]);
        let on_ice = if a.side == b.side {
            OnIce::Both
        } else {
            let change = (run.strokes.iter())
                .find(|k| k.first_sample == i)
                .map_or(b.t, |k| k.t0);
            OnIce::Sample(if t < change - 1e-9 { i - 1 } else { i })
        };
        Some(Self {
            a: at.lo,
            b: at.hi,
            f: at.f,
            on_ice,
        })
    }

    /// The skate on the ice there.
    fn side(&self, run: &Run) -> Side {
        match self.on_ice {
            OnIce::Both => run.samples[self.a].side,
            OnIce::Sample(k) => run.samples[k].side,
            OnIce::Second(k) => run.second[k].map_or(run.samples[k].side, |s| s.side),
        }
    }

    /// Here, the secondary skate `side` of a double-stance run at the nearer sample; `None`
    /// where that skate is not on the ice in the model (and always in single stance).
    fn secondary(&self, run: &Run, side: Side) -> Option<Self> {
        let k = if self.f < 0.5 { self.a } else { self.b };
        let second = run.second.get(k).copied().flatten()?;
        (second.side == side).then_some(Self {
            on_ice: OnIce::Second(k),
            ..*self
        })
    }

    /// `p + f (q - p)` of a quantity at the two samples.
    fn lerp<T>(&self, p: T, q: T) -> T
    where
        T: Copy
            + std::ops::Add<Output = T>
            + std::ops::Sub<Output = T>
            + std::ops::Mul<f64, Output = T>,
    {
        p + (q - p) * self.f
    }

    /// The model's value of `variable` there.
    fn value(&self, run: &Run, variable: Variable) -> f64 {
        let (a, b) = (&run.samples[self.a], &run.samples[self.b]);
        match variable {
            Variable::XB => self.lerp(a.x_b, b.x_b),
            Variable::YB => self.lerp(a.y_b, b.y_b),
            Variable::VxB => self.lerp(a.vx_b, b.vx_b),
            Variable::VyB => self.lerp(a.vy_b, b.vy_b),
            Variable::FN => match self.on_ice {
                OnIce::Both => self.lerp(a.f_n, b.f_n),
                OnIce::Sample(k) => run.samples[k].f_n,
                OnIce::Second(k) => run.second[k].map_or(f64::NAN, |s| s.f_n),
            },
        }
    }

    /// The derivatives of [`Located::value`] in every direction of the run's `tangents`.
    fn tangent(&self, tangents: &[SampleTangent], variable: Variable) -> [f64; DIRECTIONS] {
        let (a, b) = (&tangents[self.a], &tangents[self.b]);
        let columns = |p: &Columns, q: &Columns, axis: usize| {
            std::array::from_fn(|j| self.lerp(p.0[j][axis], q.0[j][axis]))
        };
        match variable {
            Variable::XB => columns(&a.position, &b.position, 0),
            Variable::YB => columns(&a.position, &b.position, 1),
            Variable::VxB => columns(&a.velocity, &b.velocity, 0),
            Variable::VyB => columns(&a.velocity, &b.velocity, 1),
            Variable::FN => match self.on_ice {
                OnIce::Both => std::array::from_fn(|j| self.lerp(a.f_n[j], b.f_n[j])),
                OnIce::Sample(k) => tangents[k].f_n,
                // Double stance has no tangents (`Schedule::run_with_tangents` refuses it).
                OnIce::Second(_) => [0.0; DIRECTIONS],
            },
        }
    }
}

/// The model sample interpolated at `t` (`None` outside the run), as [`Located`] says.
#[cfg(test)]
fn model_at(run: &Run, t: f64) -> Option<Sample> {
    let at = Located::new(run, t)?;
    if at.a == at.b {
        return Some(run.samples[at.a]);
    }
    let on_ice = match at.on_ice {
        OnIce::Both => run.samples[at.a],
        OnIce::Sample(k) | OnIce::Second(k) => run.samples[k],
    };
    Some(Sample {
        t,
        x_b: at.value(run, Variable::XB),
        y_b: at.value(run, Variable::YB),
        vx_b: at.value(run, Variable::VxB),
        vy_b: at.value(run, Variable::VyB),
        f_n: at.value(run, Variable::FN),
        ..on_ice
    })
}

/// Measured body velocities: a local quadratic through the samples within 0.1 s each side,
/// only where there are samples on both sides (never across a gap). Also returns, per sample,
/// the factor by which the slope's standard deviation exceeds the position noise.
pub fn measured_velocity(track: &Track<3>) -> (Track<2>, Vec<f64>) {
    let mut out = Track::default();
    let mut gain = Vec::new();
    for (i, &t) in track.t.iter().enumerate() {
        let near: Vec<usize> = (i.saturating_sub(3)..(i + 4).min(track.len()))
            .filter(|&j| (track.t[j] - t).abs() <= 0.1)
            .collect();
        let (left, right) = (
            near.iter().filter(|&&j| j < i).count(),
            near.iter().filter(|&&j| j > i).count(),
        );
        if left == 0 || right == 0 || near.len() < 3 {
            continue;
        }
        let times: Vec<f64> = near.iter().map(|&j| track.t[j]).collect();
        let Some(fit) = LocalPolynomial::new(&times, t, 2) else {
            continue;
        };
        let rate = |axis: usize| {
            let c = fit.coefficients(near.iter().map(|&j| track.v[j][axis]))?;
            Some(c[1])
        };
        if let (Some(vx), Some(vy)) = (rate(0), rate(1)) {
            out.push(t, [vx, vy]);
            gain.push(fit.coefficient_sd(1));
        }
    }
    (out, gain)
}

/// What a straight's measurement offers for comparison, prepared once.
#[derive(Clone, Debug, Default)]
pub struct Measurement {
    pub position: Track<3>,
    pub velocity: Track<2>,
    pub force: [Track<2>; 2],
    /// Noise levels σ_j of the compared variables, estimated from the data.
    pub noise: PerVariable<f64>,
}

/// Which body positions the model is compared with.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Positions {
    /// A 3D tracking system: motion capture (sub-millimetre) where there is, else iGPS
    /// (~30 Hz, millimetres).
    #[default]
    Tracked,
    /// LPM (2D, 100 Hz, smoothed, ~130 mm error): the thesis found it too coarse.
    Lpm,
}

impl Measurement {
    /// The 3D body track (motion capture, else iGPS: position, velocity) and both force skates
    /// within [t0, t1].
    pub fn new(rec: &Recording, t0: f64, t1: f64) -> Self {
        Self::with_positions(rec, t0, t1, Positions::Tracked)
    }

    /// The body track from `positions` (position, velocity) and both force skates.
    pub fn with_positions(rec: &Recording, t0: f64, t1: f64, positions: Positions) -> Self {
        let position = match positions {
            Positions::Tracked => (rec.positions(Location::Body))
                .map(|b| b.window(t0, t1 + 1e-6))
                .unwrap_or_default(),
            Positions::Lpm => rec
                .lpm
                .get(&Location::Body)
                .map(|b| {
                    let w = b.window(t0, t1 + 1e-6);
                    Track {
                        t: w.t,
                        v: w.v.iter().map(|p| [p[0], p[1], 0.0]).collect(),
                    }
                })
                .unwrap_or_default(),
        };
        let (velocity, gain) = measured_velocity(&position);
        let force = [Side::Left, Side::Right].map(|s| {
            rec.force
                .get(&s)
                .map(|f| f.window(t0, t1 + 1e-6))
                .unwrap_or_default()
        });
        let sigma_x = noise_level(&position.t, |i| position.v[i][0]);
        let sigma_y = noise_level(&position.t, |i| position.v[i][1]);
        let mean_gain = if gain.is_empty() {
            0.0
        } else {
            gain.iter().sum::<f64>() / gain.len() as f64
        };
        let sigma_f = {
            let levels: Vec<f64> = force
                .iter()
                .filter(|f| f.len() > 2)
                .map(|f| noise_level(&f.t, |i| f.v[i][0]))
                .collect();
            if levels.is_empty() {
                0.0
            } else {
                levels.iter().sum::<f64>() / levels.len() as f64
            }
        };
        let noise = [
            sigma_x,
            sigma_y,
            sigma_x * mean_gain,
            sigma_y * mean_gain,
            sigma_f,
        ];
        Self {
            position,
            velocity,
            force,
            noise,
        }
    }

    /// Every measured sample in a fixed order, as `(variable, (where, measured))`, where the
    /// model has a value (`None` outside the run, or the other skate on the ice); the force
    /// data are compared `shift` seconds later on the model clock (the time shift between
    /// position and force data, 5.3.2.2).
    fn visit(&self, run: &Run, shift: f64, mut f: impl FnMut(Variable, Option<(Located, f64)>)) {
        for (t, p) in self.position.t.iter().zip(&self.position.v) {
            let at = Located::new(run, *t);
            f(Variable::XB, at.map(|at| (at, p[0])));
            f(Variable::YB, at.map(|at| (at, p[1])));
        }
        for (t, v) in self.velocity.t.iter().zip(&self.velocity.v) {
            let at = Located::new(run, *t);
            f(Variable::VxB, at.map(|at| (at, v[0])));
            f(Variable::VyB, at.map(|at| (at, v[1])));
        }
        for (side, track) in [Side::Left, Side::Right].into_iter().zip(&self.force) {
            for (t, force) in track.t.iter().zip(&track.v) {
                // The local normal force of the skate the model has on the ice, or of its
                // secondary skate in double stance.
                let on_ice = Located::new(run, t + shift).and_then(|at| match at.side(run) {
                    s if s == side => Some(at),
                    _ => at.secondary(run, side),
                });
                f(Variable::FN, on_ice.map(|at| (at, force[0])));
            }
        }
    }

    /// Pairs of model and measured values, where the model has one.
    pub fn pairs(&self, run: &Run, shift: f64) -> Pairs {
        let mut pairs = Pairs::default();
        self.visit(run, shift, |v, pair| {
            pairs.values[v.index()].extend(pair.map(|(at, y)| (at.value(run, v), y)))
        });
        pairs
    }

    /// Whether each row of [`Measurement::weighted_residuals`] has a model value (a force
    /// sample of the skate the model has in the air has none: its row is zero), in the same
    /// order.
    pub fn paired_rows(&self, run: &Run, shift: f64) -> Vec<bool> {
        let mut out = Vec::new();
        self.visit(run, shift, |_, pair| out.push(pair.is_some()));
        out
    }

    /// Model minus measurement times `scales` at every measured sample, one value per sample
    /// and variable in a fixed order (zero where the model has no value), so that their squares
    /// sum as [`Pairs::residual_scales`] says.
    pub fn weighted_residuals(
        &self,
        run: &Run,
        shift: f64,
        scales: &PerVariable<f64>,
        out: &mut Vec<f64>,
    ) {
        self.visit(run, shift, |v, pair| {
            out.push(pair.map_or(0.0, |(at, y)| scales[v.index()] * (at.value(run, v) - y)));
        });
    }

    /// The derivatives of [`Measurement::weighted_residuals`] in every direction of the run's
    /// `tangents` ([`Schedule::run_with_tangents`](crate::model::Schedule::run_with_tangents)),
    /// one row per residual in the same order.
    pub fn weighted_residual_tangents(
        &self,
        run: &Run,
        tangents: &[SampleTangent],
        shift: f64,
        scales: &PerVariable<f64>,
        out: &mut Vec<[f64; DIRECTIONS]>,
    ) {
        self.visit(run, shift, |v, pair| {
            out.push(pair.map_or([0.0; DIRECTIONS], |(at, _)| {
                at.tangent(tangents, v).map(|d| scales[v.index()] * d)
            }));
        });
    }

    pub fn compare(&self, run: &Run, shift: f64) -> Comparison {
        self.pairs(run, shift).score(&WEIGHTS, &self.noise)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compare::{Pairs, Variable, WEIGHTS};
    use crate::model::example::SteadyStraight;
    use crate::model::{Side, simulate};

    #[test]
    fn a_force_sample_on_a_stroke_change_belongs_to_the_new_skate() {
        // A plan starting 5 ms into its first stroke puts the model's samples 5 ms off the
        // stroke changes (1.4 s, 2.8 s, …): a force sample exactly on a change, or between it
        // and the next model sample, is the new skate's; one just before it the old skate's.
        let mut plan = SteadyStraight::default().plan();
        let first = &mut plan.strokes[0];
        for series in [&mut first.u, &mut first.v, &mut first.w, &mut first.theta] {
            *series = series.shifted(0.005, first.duration);
        }
        first.t0 += 0.005;
        first.duration -= 0.005;
        let run = simulate(&plan).unwrap();
        let new_skate = run.samples.iter().find(|s| s.t > 1.4).unwrap();
        assert_eq!(new_skate.side, Side::Right);
        let track = |t: &[f64]| Track {
            t: t.to_vec(),
            v: vec![[0.0, 0.0]; t.len()],
        };
        let measurement = Measurement {
            force: [track(&[1.399, 1.4]), track(&[1.399, 1.4, 1.402])],
            ..Measurement::default()
        };
        let forces = measurement.pairs(&run, 0.0).of(Variable::FN).to_vec();
        assert_eq!(
            forces.len(),
            3,
            "left at 1.399, right at 1.4 and 1.402: {forces:?}"
        );
        let old_skate = run.samples.iter().rev().find(|s| s.t < 1.4).unwrap();
        assert_eq!(forces[0].0, old_skate.f_n);
        assert_eq!(forces[1].0, new_skate.f_n);
        assert_eq!(forces[2].0, new_skate.f_n);
    }

    #[test]
    fn weighted_residuals_square_to_the_score() {
        let run = simulate(&SteadyStraight::default().plan()).unwrap();
        let times: Vec<f64> = (0..50).map(|i| 0.013 + 0.16 * i as f64).collect();
        let shifted = |dx: f64| Track {
            t: times.clone(),
            v: times
                .iter()
                .map(|&t| {
                    let m = model_at(&run, t).unwrap();
                    [m.x_b + dx * t.sin(), m.y_b - dx, 1.0]
                })
                .collect(),
        };
        let position = shifted(0.01);
        let (velocity, _) = measured_velocity(&position);
        let measurement = Measurement {
            position,
            velocity,
            noise: [0.002, 0.003, 0.05, 0.05, 40.0],
            ..Measurement::default()
        };
        let pairs = measurement.pairs(&run, 0.0);
        for precision in [false, true] {
            let scales = pairs.residual_scales(&WEIGHTS, &measurement.noise, precision);
            let mut rows = Vec::new();
            measurement.weighted_residuals(&run, 0.0, &scales, &mut rows);
            let sum: f64 = rows.iter().map(|r| r * r).sum();
            let score = pairs.score(&WEIGHTS, &measurement.noise);
            let expected = if precision { score.chi2 } else { score.j };
            assert!(
                (sum / expected - 1.0).abs() < 1e-9,
                "precision {precision}: {sum} vs {expected}"
            );
        }
    }

    #[test]
    fn residuals_and_j_by_hand() {
        let mut pairs = Pairs::default();
        // x: measured 1, 2, 3 (RMS √(14/3)); model off by +1, -1, 0.
        pairs.values[Variable::XB.index()] = vec![(2.0, 1.0), (1.0, 2.0), (3.0, 3.0)];
        // f_n: measured 800 twice, model 790 and 820.
        pairs.values[Variable::FN.index()] = vec![(790.0, 800.0), (820.0, 800.0)];
        let c = pairs.score(&WEIGHTS, &[0.0; 5]);
        assert!((c.residuals.x_b - 2.0 / 3.0).abs() < 1e-12);
        assert!((c.residuals.f_n - 15.0).abs() < 1e-12);
        assert!(
            (c.percent.x_b - 100.0 * (2.0 / 3.0) / 2.0).abs() < 1e-9,
            "of the range 1..3"
        );
        assert!(
            (c.percent.f_n - 100.0 * 15.0 / 800.0).abs() < 1e-9,
            "of the mean"
        );
        let jx = (1.0 + 1.0 + 0.0) / (14.0 / 3.0) / 3.0;
        let jf = (100.0 + 400.0) / (800.0 * 800.0) / 2.0;
        assert!(
            (c.j - (jx + jf) / 2.0).abs() < 1e-12,
            "J = {} vs {}",
            c.j,
            (jx + jf) / 2.0
        );
        assert_eq!(c.samples, [3, 0, 0, 0, 2]);
        // Precision-weighted: the mean over x (σ 1) and f_n (σ 10) of mean(((ŷ - y)/σ)²).
        let p = pairs.score(&WEIGHTS, &[1.0, 0.0, 0.0, 0.0, 10.0]);
        let chi2 = (2.0 / 3.0 + (1.0 + 4.0) / 2.0) / 2.0;
        assert!((p.chi2 - chi2).abs() < 1e-12, "χ² {} vs {chi2}", p.chi2);
    }

    #[test]
    fn velocity_percentages_are_of_the_average_magnitude_as_in_table_23() {
        let mut pairs = Pairs::default();
        // Sideways speed measured ±1.4 m/s (both ways), the model 0.07 m/s off: 5 % of 1.4,
        // where the range (2.8 m/s) would give 2.5 % and the signed mean (0) nothing.
        pairs.values[Variable::VxB.index()] = vec![(1.47, 1.4), (-1.33, -1.4)];
        let c = pairs.score(&WEIGHTS, &[0.0; 5]);
        assert!((c.percent.vx_b - 5.0).abs() < 1e-9, "{}", c.percent.vx_b);
    }
}
