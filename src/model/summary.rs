//! The run summary: means and peaks over the straight, the power budget (5.5.3, 5.5.4),
//! per-stroke energy balance and transition losses.

use super::double_stance::SecondSample;
use super::plan::Side;
use super::simulate::{Run, Sample};
use serde::{Deserialize, Serialize};

/// Headline figures of a run. Means are over the output samples (a uniform grid).
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// Simulated time [s].
    pub duration: f64,
    pub samples: usize,
    /// Horizontal speed of B [m/s].
    pub start_speed: f64,
    pub end_speed: f64,
    pub mean_speed: f64,
    /// Local normal force [N].
    pub mean_f_n: f64,
    pub peak_f_n: f64,
    /// Largest inward model lean [deg].
    pub peak_lean_deg: f64,
    /// Powers [W].
    pub mean_p_h: f64,
    pub mean_p_h_abs: f64,
    pub mean_p_w: f64,
    /// Shares of the mean absolute powers in x, y and z (5.5.4); they sum to 1.
    pub power_split: PowerSplit,
    pub strokes: Vec<StrokeSummary>,
}

/// Power split over the directions, as fractions.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct PowerSplit {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// Per-stroke figures.
#[derive(Clone, Debug, Serialize)]
pub struct StrokeSummary {
    pub index: usize,
    pub side: Side,
    pub t0: f64,
    pub t1: f64,
    /// `Δ(ke + pe) - ∫(p_h - p_w) dt` over the stroke [J] (Simpson's rule on the samples).
    pub energy_residual: f64,
    /// Kinetic energy lost at the switch to the next stroke [J]; absent for the last stroke.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub transition_loss: Option<f64>,
}

impl Summary {
    pub fn of(run: &Run) -> Self {
        let s = &run.samples;
        let mean = |f: fn(&Sample) -> f64| s.iter().map(f).sum::<f64>() / s.len() as f64;
        let peak = |f: fn(&Sample) -> f64| s.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
        let mut split = [0.0; 3];
        for sample in s {
            for (acc, c) in split.iter_mut().zip(sample.split) {
                *acc += c.abs();
            }
        }
        let total: f64 = split.iter().sum();
        let share = |c: f64| if total > 0.0 { c / total } else { 0.0 };
        let strokes = run
            .strokes
            .iter()
            .enumerate()
            .map(|(k, st)| StrokeSummary {
                index: k,
                side: st.side,
                t0: st.t0,
                t1: st.t1,
                energy_residual: energy_residual(run.stroke_interval_with_second(k)),
                transition_loss: st.transition_loss,
            })
            .collect();
        let (first, last) = (s.first().map(Sample::speed), s.last().map(Sample::speed));
        Self {
            duration: s.last().map_or(0.0, |l| l.t) - s.first().map_or(0.0, |f| f.t),
            samples: s.len(),
            start_speed: first.unwrap_or(0.0),
            end_speed: last.unwrap_or(0.0),
            mean_speed: mean(Sample::speed),
            mean_f_n: mean(|x| x.f_n),
            peak_f_n: peak(|x| x.f_n),
            peak_lean_deg: peak(|x| x.lean_deg),
            mean_p_h: mean(|x| x.p_h),
            mean_p_h_abs: mean(|x| x.p_h_abs),
            mean_p_w: mean(|x| x.p_w),
            power_split: PowerSplit {
                x: share(split[0]),
                y: share(split[1]),
                z: share(split[2]),
            },
            strokes,
        }
    }
}

/// How long a run takes to cover `distance` metres along the straight (y) from its start.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeToCover {
    /// [s] from the run's first sample.
    pub time: f64,
    /// Metres past the run's end covered at its end speed, where the run stops short
    /// (0 where it reaches the distance itself).
    pub extrapolated: f64,
}

/// The time `run` takes to cover `distance` along y: interpolated between the samples
/// either side, or, where the run ends short of it, extrapolated at the run's end speed
/// along y. `None` for an empty run, a distance that is not a positive number, or a run that
/// ends short without moving forward.
pub fn time_to_cover(run: &Run, distance: f64) -> Option<TimeToCover> {
    let s = &run.samples;
    let t: Vec<f64> = s.iter().map(|x| x.t).collect();
    let y: Vec<f64> = s.iter().map(|x| x.y_b).collect();
    time_to_cover_along(&t, &y, s.last()?.vy_b, distance)
}

/// The time positions `y` at times `t` take to cover `distance` along y from the first:
/// interpolated between the samples either side, or, where they end short of it,
/// extrapolated at `end_speed` along y. `None` without samples, for a distance that is not a
/// positive number, or where they end short without moving forward.
pub fn time_to_cover_along(
    t: &[f64],
    y: &[f64],
    end_speed: f64,
    distance: f64,
) -> Option<TimeToCover> {
    let (&t0, &y0) = (t.first()?, y.first()?);
    if !(distance.is_finite() && distance > 0.0) {
        return None;
    }
    let covered = |i: usize| y[i] - y0;
    if let Some(i) = (0..y.len()).position(|i| covered(i) >= distance) {
        let time = match i {
            0 => 0.0,
            _ => {
                let f = (distance - covered(i - 1)) / (covered(i) - covered(i - 1));
                t[i - 1] + f * (t[i] - t[i - 1]) - t0
            }
        };
        return Some(TimeToCover {
            time,
            extrapolated: 0.0,
        });
    }
    let last = y.len().min(t.len()) - 1;
    let rest = distance - covered(last);
    (end_speed > 0.0).then(|| TimeToCover {
        time: t[last] - t0 + rest / end_speed,
        extrapolated: rest,
    })
}

/// `Δ(ke + pe) - ∫(p_h + p_ext - p_w) dt` over consecutive samples of one stroke, `p_ext`
/// the power of the secondary skate's ice force in double stance
/// (`docs/model-double-stance.md`, "Energy"; zero in single stance).
pub fn energy_residual<'a>(
    interval: impl Iterator<Item = (&'a Sample, Option<&'a SecondSample>)>,
) -> f64 {
    let (mut t, mut net, mut energy) = (Vec::new(), Vec::new(), Vec::new());
    for (s, second) in interval {
        t.push(s.t);
        net.push(match second {
            Some(x) => s.p_h + x.p_ext - s.p_w,
            None => s.p_h - s.p_w,
        });
        energy.push(s.ke + s.pe);
    }
    match (energy.first(), energy.last()) {
        (Some(e0), Some(e1)) => (e1 - e0) - simpson(&t, &net),
        _ => 0.0,
    }
}

/// Composite Simpson's rule for possibly irregular abscissae `t` (strictly increasing).
/// Pairs of intervals use the three-point rule for unequal spacing; an odd interval count
/// closes with the matching three-point formula for the last interval alone. Exact for
/// quadratics.
pub fn simpson(t: &[f64], f: &[f64]) -> f64 {
    assert_eq!(
        t.len(),
        f.len(),
        "simpson: abscissae and values differ in length"
    );
    let n = t.len().saturating_sub(1);
    if n == 0 {
        return 0.0;
    }
    if n == 1 {
        return 0.5 * (t[1] - t[0]) * (f[0] + f[1]);
    }
    let mut sum = 0.0;
    let mut i = 0;
    while i + 2 <= n {
        let (h0, h1) = (t[i + 1] - t[i], t[i + 2] - t[i + 1]);
        sum += (h0 + h1) / 6.0
            * ((2.0 - h1 / h0) * f[i]
                + (h0 + h1).powi(2) / (h0 * h1) * f[i + 1]
                + (2.0 - h0 / h1) * f[i + 2]);
        i += 2;
    }
    if i < n {
        let (h0, h1) = (t[n - 1] - t[n - 2], t[n] - t[n - 1]);
        sum += f[n] * (2.0 * h1 * h1 + 3.0 * h0 * h1) / (6.0 * (h0 + h1))
            + f[n - 1] * (h1 * h1 + 3.0 * h1 * h0) / (6.0 * h0)
            - f[n - 2] * h1.powi(3) / (6.0 * h0 * (h0 + h1));
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::{simpson, time_to_cover};
    use crate::model::example::SteadyStraight;
    use crate::model::simulate;

    #[test]
    fn the_time_to_cover_interpolates_inside_the_run_and_extrapolates_past_it() {
        let run = simulate(&SteadyStraight::default().plan()).unwrap();
        let (first, last) = (run.samples[0], *run.samples.last().unwrap());
        let length = last.y_b - first.y_b;
        let whole = time_to_cover(&run, length).unwrap();
        assert!((whole.time - (last.t - first.t)).abs() < 1e-9);
        assert_eq!(whole.extrapolated, 0.0);
        // Halfway between two samples: halfway between their times.
        let (a, b) = (run.samples[10], run.samples[11]);
        let mid = time_to_cover(&run, 0.5 * (a.y_b + b.y_b) - first.y_b).unwrap();
        assert!((mid.time - (0.5 * (a.t + b.t) - first.t)).abs() < 1e-3 * (b.t - a.t));
        // Five metres past the end at the end speed.
        let past = time_to_cover(&run, length + 5.0).unwrap();
        assert!((past.time - (last.t - first.t + 5.0 / last.vy_b)).abs() < 1e-9);
        assert!((past.extrapolated - 5.0).abs() < 1e-9);
        assert_eq!(time_to_cover(&run, f64::NAN), None);
        assert_eq!(time_to_cover(&run, -1.0), None);
    }

    #[test]
    fn simpson_is_exact_for_quadratics_on_irregular_grids() {
        let f = |x: f64| 3.0 * x * x - 2.0 * x + 0.5;
        let integral = |x: f64| x.powi(3) - x * x + 0.5 * x;
        for t in [
            vec![0.0, 0.1, 0.2, 0.3, 0.4],
            vec![0.0, 0.1, 0.2, 0.3],
            vec![0.0, 0.13, 0.2, 0.41, 0.5, 0.52],
        ] {
            let v: Vec<f64> = t.iter().map(|&x| f(x)).collect();
            let exact = integral(*t.last().unwrap()) - integral(t[0]);
            assert!((simpson(&t, &v) - exact).abs() < 1e-12, "{t:?}");
        }
    }

    #[test]
    fn simpson_converges_at_fourth_order() {
        let err = |n: usize| {
            let t: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
            let v: Vec<f64> = t.iter().map(|x| x.exp()).collect();
            (simpson(&t, &v) - (1f64.exp() - 1.0)).abs()
        };
        let ratio = err(16) / err(32);
        assert!((14.0..18.0).contains(&ratio), "ratio {ratio}");
    }
}
