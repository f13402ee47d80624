//! `skater optimize`: the fastest steady straight within an athlete's limits (thesis 7.2.3).

use super::Failure;
use anyhow::{Context, anyhow};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use skater::files::write_atomic;
use skater::optimize::feedback::{
    Change, Measured, Sensitivity, athlete_at, held_one_at_a_time, one_at_a_time, sensitivity,
    v_star,
};
use skater::optimize::{Athlete, Objective, OptimizeOptions, Optimum, optimize};
use std::path::PathBuf;

/// The fastest technique (or the cheapest at a speed) within an athlete's limits.
#[derive(Args)]
pub struct OptimizeArgs {
    /// The athlete (`skater-athlete/1` JSON: mass, alpha, k1, mu, leg_max, power_mean,
    /// power_peak, optional stroke_time bounds).
    #[arg(long)]
    athlete: PathBuf,
    /// The technique as a stroke plan (`skater-stroke-plan/1`) that `skater simulate` runs.
    #[arg(long)]
    out: PathBuf,
    /// The optimum's figures (`skater-optimum/1` JSON).
    #[arg(long)]
    summary: PathBuf,
    #[arg(long, value_enum, default_value = "max-speed")]
    objective: ObjectiveArg,
    /// With `--objective min-power`: the mean speed to hold [m/s].
    #[arg(long)]
    speed: Option<f64>,
    /// Strokes in the plan (at least 6).
    #[arg(long, default_value_t = 6)]
    strokes: usize,
    /// Starts of the solver, run in parallel.
    #[arg(long, default_value_t = 8)]
    starts: usize,
    /// A measured straight: the athlete's constants and mass from it (its saved fit, else
    /// the recording's), its mean leg power as the limit, and the feedback: what the same
    /// power gains with the optimal technique, each measured figure's cost.
    #[arg(long, value_name = "RECORDING")]
    from: Option<PathBuf>,
    /// Keep out techniques whose speed leans on energy the stroke changes create (the
    /// model's projection at a change can add it): the changes' net energy ≤ 0.
    #[arg(long)]
    no_switch_gain: bool,
    /// With --from: the straight (numbered from 1).
    #[arg(long, default_value_t = 1, requires = "from")]
    straight: usize,
}

#[derive(Clone, Copy, ValueEnum)]
enum ObjectiveArg {
    MaxSpeed,
    MinPower,
}

impl super::paths::Files for OptimizeArgs {
    fn inputs(&self) -> Vec<&std::path::Path> {
        std::iter::once(self.athlete.as_path())
            .chain(self.from.as_deref())
            .collect()
    }

    fn outputs(&self) -> Vec<&std::path::Path> {
        vec![self.out.as_path(), self.summary.as_path()]
    }
}

/// The `skater-optimum/1` summary.
#[derive(serde::Serialize)]
struct Summary<'a> {
    format: &'static str,
    objective: Objective,
    athlete: &'a Athlete,
    mean_speed: f64,
    mean_power: f64,
    peak_power: f64,
    stroke_time: f64,
    push_off_angle: f64,
    push_off_angle_deg: f64,
    height: f64,
    active_constraints: &'a [String],
    /// `k1 v*³ + μ m g v* = mean power`, and the optimum's speed over it.
    v_star: f64,
    speed_over_v_star: f64,
    /// The stroke changes add energy (the model's projection), on which the speed leans.
    leans_on_switch_energy: bool,
    /// Each knob ±10 %, the others kept.
    sensitivity: Vec<Sensitivity>,
    optimum: &'a Optimum,
    /// With --from: the measured straight and what the optimum changes.
    #[serde(skip_serializing_if = "Option::is_none")]
    from: Option<From>,
}

/// The feedback from a measured straight.
#[derive(serde::Serialize)]
struct From {
    file: String,
    straight: usize,
    measured: Measured,
    /// The optimum's mean speed less the measured straight's model speed [m/s].
    gain: f64,
    /// Each measured figure in place of the optimum's, largest loss first.
    changes: Vec<Change>,
    /// Each measured figure held while the rest of the technique is optimised again: what
    /// it costs when the athlete adapts the rest to it. Largest loss first.
    held: Vec<Change>,
}

/// The athlete with the constants, mass and mean power of straight `number` of `path`.
fn from_recording(
    athlete: &mut Athlete,
    path: &std::path::Path,
    number: usize,
) -> Result<(Measured, usize), Failure> {
    let replay = skater::replay::Replay::new(super::recording::open(path)?);
    let k = super::straight_index("--straight", number, replay.straights.len())?;
    let measured = athlete_at(&replay, k, athlete)
        .map_err(|e| Failure::input(anyhow!("{}: straight {number}: {e}", path.display())))?;
    Ok((measured, k))
}

pub fn optimize_command(args: OptimizeArgs) -> Result<(), Failure> {
    let text = std::fs::read_to_string(&args.athlete)
        .with_context(|| format!("cannot read {}", args.athlete.display()))
        .map_err(Failure::input)?;
    let mut athlete = Athlete::parse(&text)
        .map_err(|e| Failure::input(anyhow!("{}: {e}", args.athlete.display())))?;
    let from = (args.from.as_deref())
        .map(|path| from_recording(&mut athlete, path, args.straight))
        .transpose()?;
    if !(6..=40).contains(&args.strokes) || !(1..=64).contains(&args.starts) {
        return Err(Failure::input(anyhow!(
            "--strokes: 6–40 and --starts: 1–64, got {} and {}",
            args.strokes,
            args.starts
        )));
    }
    let objective = match (args.objective, args.speed) {
        (ObjectiveArg::MaxSpeed, None) => Objective::MaxSpeed,
        (ObjectiveArg::MinPower, Some(v)) if v.is_finite() && (4.0..=18.0).contains(&v) => {
            Objective::MinPower(v)
        }
        (ObjectiveArg::MinPower, _) => {
            return Err(Failure::input(anyhow!(
                "--objective min-power needs --speed V in 4–18 m/s"
            )));
        }
        (ObjectiveArg::MaxSpeed, Some(_)) => {
            return Err(Failure::input(anyhow!(
                "--speed goes with --objective min-power"
            )));
        }
    };
    let progress = ProgressBar::new(args.starts as u64);
    progress.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} starts, {elapsed}")
            .expect("valid template"),
    );
    let options = OptimizeOptions {
        strokes: args.strokes,
        starts: args.starts,
        no_switch_gain: args.no_switch_gain,
        ..OptimizeOptions::default()
    };
    let found = optimize(&athlete, objective, &options, &|| progress.inc(1));
    progress.finish_and_clear();
    let Some(optimum) = found else {
        return Err(Failure::input(anyhow!(
            "no start found a steady straight within the athlete's limits (leg_max {} m, power_mean {} W, power_peak {} W){}",
            athlete.leg_max,
            athlete.power_mean,
            athlete.power_peak,
            match objective {
                Objective::MinPower(v) => format!(" at {v} m/s"),
                Objective::MaxSpeed => String::new(),
            }
        )));
    };
    let plan = optimum.knobs.plan(&athlete, args.strokes);
    let e = &optimum.evaluation;
    let feedback = from.map(|(measured, k)| From {
        file: args
            .from
            .as_ref()
            .map(|p| p.display().to_string())
            .unwrap_or_default(),
        straight: skater::numbering::number(k),
        measured,
        gain: e.mean_speed - measured.mean_speed,
        changes: one_at_a_time(&optimum.knobs, &measured, &athlete, args.strokes),
        held: held_one_at_a_time(&measured, &athlete, objective, &options),
    });
    let summary = Summary {
        format: "skater-optimum/1",
        objective,
        athlete: &athlete,
        mean_speed: e.mean_speed,
        mean_power: e.mean_power,
        peak_power: e.peak_power,
        stroke_time: optimum.knobs.stroke_time,
        push_off_angle: optimum.knobs.theta,
        push_off_angle_deg: optimum.knobs.theta.to_degrees(),
        height: optimum.knobs.height,
        active_constraints: &optimum.active,
        v_star: v_star(&athlete, e.mean_power),
        speed_over_v_star: e.mean_speed / v_star(&athlete, e.mean_power),
        leans_on_switch_energy: e.switch_energy > 0.01 * e.leg_work.abs(),
        sensitivity: sensitivity(&optimum.knobs, &athlete, args.strokes),
        optimum: &optimum,
        from: feedback,
    };
    let written = skater::provenance::Written::new(
        &summary,
        &args.athlete,
        skater::provenance::OPTIMUM_UNITS,
    );
    let json = written.to_json().map_err(Failure::other)?;
    write_atomic(&args.out, |w| writeln!(w, "{}", plan.to_json()))
        .with_context(|| format!("cannot write {}", args.out.display()))
        .map_err(Failure::other)?;
    write_atomic(&args.summary, |w| writeln!(w, "{json}"))
        .with_context(|| format!("cannot write {}", args.summary.display()))
        .map_err(Failure::other)?;
    say!(
        "the fastest steady straight found: {:.2} m/s ({:.1} km/h), strokes of {:.2} s, push-off angle {:.1}°, B {:.2} m above the ice; mean leg power {:.0} W (of {:.0}), peak {:.0} W (of {:.0}), the leg reaching {:.2} m (of {:.2})",
        e.mean_speed,
        e.mean_speed * 3.6,
        optimum.knobs.stroke_time,
        optimum.knobs.theta.to_degrees(),
        optimum.knobs.height,
        e.mean_power,
        athlete.power_mean,
        e.peak_power,
        athlete.power_peak,
        e.leg_reach,
        athlete.leg_max
    );
    say!(
        "  energy over the straight: legs {:.0} J, friction {:.0} J, stroke changes {:+.0} J, kinetic and potential {:+.0} J (unexplained {:.1} J, {:.2} % of the legs'); speed {:.2} × v* ({:.2} m/s, where drag and ice take the mean power){}",
        e.leg_work,
        e.friction_work,
        e.switch_energy,
        e.energy_change,
        e.energy_closing,
        100.0 * e.energy_closing.abs() / e.leg_work.abs().max(1e-9),
        summary.speed_over_v_star,
        summary.v_star,
        if summary.leans_on_switch_energy {
            "; FLAGGED: the speed leans on energy the stroke changes create (--no-switch-gain keeps it out)"
        } else {
            ""
        }
    );
    if let Some(f) = &summary.from {
        say!(
            "  from {} straight {}: the model runs it at {:.2} m/s on {:.0} W; the optimum at that power {:+.2} m/s",
            f.file,
            f.straight,
            f.measured.mean_speed,
            f.measured.mean_power,
            f.gain
        );
        for c in &f.changes {
            say!(
                "    with the measured {} {:.3} instead of {:.3}: {:.2} m/s ({:+.2}) on {:.0} W",
                c.knob,
                c.measured,
                c.optimal,
                c.mean_speed,
                c.mean_speed - e.mean_speed,
                c.mean_power
            );
        }
        for c in &f.held {
            say!(
                "    the measured {} {:.3} held, the rest optimised again: {:.2} m/s ({:+.2}) on {:.0} W",
                c.knob,
                c.measured,
                c.mean_speed,
                c.mean_speed - e.mean_speed,
                c.mean_power
            );
        }
    }
    say!(
        "  limits reached: {}; {} model runs over {} starts ({} within the limits)",
        if optimum.active.is_empty() {
            "none".to_owned()
        } else {
            optimum.active.join(", ")
        },
        optimum.evaluations,
        optimum.starts.len(),
        optimum.starts.iter().filter(|s| s.feasible).count()
    );
    Ok(())
}
