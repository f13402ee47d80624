//! `skater fit` and `skater whatif`: the model against a recording's measurement.

use super::Failure;
use super::recording::open;
use anyhow::{Context, anyhow};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use skater::compare::{Measurement, Positions};
use skater::files::write_atomic;
use skater::fit::{
    Bounded, Constant, FitOptions, Intervals, Segment, SegmentReport, Start, Trial, Weighting, fit,
    sensitivity, started, widen_to_input_spread,
};
use skater::model::{Params, StrokePlan, Summary, simulate};
use skater::model_input::{InputOptions, noise_again, session_input, straights, stroke_plans};
use skater::recording::Recording;
use skater::recording::store::save;
use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

/// Estimate alpha, k1, mu (and optionally the force time shift) by minimising the error
/// between the model, fed with the measured leg extension, and the measurement.
#[derive(Args)]
pub struct FitArgs {
    recording: PathBuf,
    /// Fit one straight only.
    #[arg(long, conflicts_with = "stroke")]
    straight: Option<usize>,
    /// Fit one stroke only (numbered over the session), from the measured state at its start.
    #[arg(long)]
    stroke: Option<usize>,
    /// Fit all straights together (their laps' different speeds separate k1 from mu).
    #[arg(long, conflicts_with_all = ["straight", "stroke"])]
    joint: bool,
    /// Fit all strokes together, each from the measured state at its start (appendix U,
    /// pooled): an error of the input at a stroke change then stays in that stroke, where in
    /// a whole straight it carries on as a change of speed that looks like friction; less
    /// precise, since only the strokes' insides inform the constants.
    #[arg(long, conflicts_with_all = ["straight", "stroke", "joint"])]
    strokes: bool,
    /// Constants to fit: alpha, k1, mu, shift.
    #[arg(long, value_delimiter = ',', default_value = "alpha,k1,mu")]
    fit: Vec<String>,
    /// Bounds NAME=LO:HI, e.g. k1=0.2:0.4.
    #[arg(long, value_delimiter = ',')]
    bounds: Vec<String>,
    /// Starting points of the minimisation.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u16).range(1..=50))]
    starts: u16,
    /// What is minimised: `precision` (each variable scaled by its noise) or `equal` (J, 5.2.2).
    #[arg(long, default_value = "precision")]
    weighting: String,
    /// How the 95 % intervals are found: `profile` (J with the other constants re-fitted along
    /// each range; thorough, thousands of model runs) or `curvature` (the Gauss–Newton
    /// curvature of J at the optimum; a few dozen runs, the quadratic approximation). With
    /// three straights or more both are widened to the leave-one-straight-out spread, and to
    /// the input replicates' (see --input-replicates).
    #[arg(long, value_enum, default_value_t = IntervalsArg::Profile)]
    intervals: IntervalsArg,
    /// Where each segment's run starts: `fitted` (the measured start position and speed plus
    /// offsets fitted with the constants) or `measured` (as measured at its first sample).
    #[arg(long, value_enum, default_value_t = StartArg::Fitted)]
    start: StartArg,
    /// Replicates of the model input, built again from the measurement with its noise added
    /// once more; the constants refitted with each widen the intervals to the input's own
    /// uncertainty (0: off; per-stroke fits have none).
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u16).range(0..=100))]
    input_replicates: u16,
    /// Body positions to compare with: `igps`, or `lpm` (2D, smoothed, ~130 mm: the intervals
    /// show how little it determines).
    #[arg(long, value_enum, default_value_t = PositionsArg::Igps)]
    positions: PositionsArg,
    /// Write the skater-fit/1 report.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Write the sensitivity curves (fig. 40: J against each constant, the others fixed) as CSV.
    #[arg(long)]
    sensitivity: Option<PathBuf>,
    /// Store the fit in the recording: the report as attachment `fit.json`, the fitted model's
    /// speed, f_n and lean as derived series.
    #[arg(long)]
    save: bool,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum PositionsArg {
    Igps,
    Lpm,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum StartArg {
    Fitted,
    Measured,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum IntervalsArg {
    Curvature,
    Profile,
}

fn constants(args: &FitArgs) -> Result<Vec<Bounded>, Failure> {
    let mut out = Vec::new();
    for name in &args.fit {
        let c = Constant::ALL
            .into_iter()
            .find(|c| c.name().eq_ignore_ascii_case(name.trim()))
            .filter(|c| !matches!(c, Constant::Td | Constant::Period))
            .ok_or_else(|| {
                Failure::input(anyhow!(
                    "--fit: unknown constant `{name}` (alpha, k1, mu, shift)"
                ))
            })?;
        out.push((c, c.default_bounds()));
    }
    for b in &args.bounds {
        let parsed = b.split_once('=').and_then(|(n, r)| {
            let (lo, hi) = r.split_once(':')?;
            Some((
                n.trim(),
                lo.trim().parse::<f64>().ok()?,
                hi.trim().parse::<f64>().ok()?,
            ))
        });
        let Some((name, lo, hi)) = parsed else {
            return Err(Failure::input(anyhow!(
                "--bounds: expected NAME=LO:HI, got `{b}`"
            )));
        };
        let Some(entry) = out
            .iter_mut()
            .find(|(c, _)| c.name().eq_ignore_ascii_case(name))
        else {
            return Err(Failure::input(anyhow!(
                "--bounds: `{name}` is not being fitted"
            )));
        };
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(Failure::input(anyhow!(
                "--bounds: {name} needs finite LO < HI"
            )));
        }
        entry.1 = (lo, hi);
    }
    Ok(out)
}

/// Model input and measurement of every straight (those without input are skipped, said so).
fn straight_segments(
    rec: &Recording,
    params: Params,
    positions: Positions,
) -> Vec<(usize, Segment)> {
    let spans = straights(rec);
    let inputs = session_input(rec, &spans, &InputOptions::new(params));
    (spans.into_iter().zip(inputs).enumerate())
        .filter_map(|(k, ((t0, t1), input))| match input {
            Ok(input) => Some((
                k,
                Segment {
                    plan: input.plan,
                    measurement: Measurement::with_positions(rec, t0, t1, positions),
                },
            )),
            Err(e) => {
                eprintln!("warning: straight {k}: no model input ({e}); left out");
                None
            }
        })
        .collect()
}

/// `count` replicates of the model input of the straights `wanted` (by straight index), built
/// from the recording with its iGPS noise added once more; none where no straight is wanted.
fn input_replicates(
    rec: &Recording,
    params: Params,
    count: usize,
    wanted: &BTreeSet<usize>,
) -> Vec<BTreeMap<usize, StrokePlan>> {
    if wanted.is_empty() {
        return Vec::new();
    }
    let spans = straights(rec);
    (0..count as u64)
        .map(|seed| {
            let again = noise_again(rec, seed);
            let inputs = session_input(&again, &spans, &InputOptions::new(params));
            (inputs.into_iter().enumerate())
                .filter(|(k, _)| wanted.contains(k))
                .filter_map(|(k, input)| Some((k, input.ok()?.plan)))
                .collect()
        })
        .collect()
}

fn segment_of(rec: &Recording, plan: StrokePlan, positions: Positions) -> Segment {
    let measurement =
        Measurement::with_positions(rec, plan.t_start(), plan.t_end() - 1e-6, positions);
    Segment { plan, measurement }
}

pub fn fit_command(args: FitArgs) -> Result<(), Failure> {
    let free = constants(&args)?;
    let weighting = match args.weighting.as_str() {
        "precision" => Weighting::Precision,
        "equal" => Weighting::Equal,
        other => {
            return Err(Failure::input(anyhow!(
                "--weighting: `{other}` is neither precision nor equal"
            )));
        }
    };
    let mut rec = open(&args.recording)?;
    let params = rec.meta.params();
    let positions = match args.positions {
        PositionsArg::Igps => Positions::Igps,
        PositionsArg::Lpm => Positions::Lpm,
    };
    let all = straight_segments(&rec, params, positions);
    // Per job: its kind, index, segments and the straights they come from.
    type Job = (&'static str, usize, Vec<Segment>, Vec<usize>);
    let plans = || -> Vec<StrokePlan> {
        (all.iter())
            .flat_map(|(_, s)| stroke_plans(&rec, &s.plan))
            .collect()
    };
    let jobs: Vec<Job> = if args.strokes {
        let segments = (plans().into_iter())
            .map(|plan| segment_of(&rec, plan, positions))
            .collect();
        vec![("strokes", 0, segments, Vec::new())]
    } else if let Some(k) = args.stroke {
        let plans = plans();
        let n = plans.len();
        let plan = plans.into_iter().nth(k).ok_or_else(|| {
            Failure::input(anyhow!(
                "--stroke {k}: the recording has {n} strokes with model input"
            ))
        })?;
        vec![(
            "stroke",
            k,
            vec![segment_of(&rec, plan, positions)],
            Vec::new(),
        )]
    } else if let Some(k) = args.straight {
        let n = all.len();
        let (_, s) = all.into_iter().find(|(i, _)| *i == k).ok_or_else(|| {
            Failure::input(anyhow!(
                "--straight {k}: no such straight with model input ({n} have one)"
            ))
        })?;
        vec![("straight", k, vec![s], vec![k])]
    } else if args.joint {
        let (straights, segments) = all.into_iter().unzip();
        vec![("session", 0, segments, straights)]
    } else {
        all.into_iter()
            .map(|(k, s)| ("straight", k, vec![s], vec![k]))
            .collect()
    };
    if jobs.is_empty() || jobs.iter().any(|(_, _, s, _)| s.is_empty()) {
        return Err(Failure::input(anyhow!(
            "{}: nothing to fit (no straight with model input)",
            args.recording.display()
        )));
    }
    let options = FitOptions {
        starts: args.starts.into(),
        weighting,
        intervals: match args.intervals {
            IntervalsArg::Curvature => Intervals::Curvature,
            IntervalsArg::Profile => Intervals::Profile,
        },
        start: match args.start {
            StartArg::Fitted => Start::Fitted,
            StartArg::Measured => Start::Measured,
        },
    };
    let progress = ProgressBar::new((jobs.len() * options.starts) as u64);
    progress.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} starts {msg}").expect("valid template"),
    );
    let start = Trial {
        params,
        shift: 0.0,
        vertical: None,
    };
    let mut reports = Vec::new();
    let mut curves = Vec::new();
    let mut fitted_runs = Vec::new();
    let wanted: BTreeSet<usize> = jobs.iter().flat_map(|job| job.3.iter().copied()).collect();
    let again = input_replicates(&rec, params, args.input_replicates.into(), &wanted);
    for (kind, index, segments, straights) in &jobs {
        progress.set_message(format!("{kind} {index}"));
        let mut f = fit(segments, start, &free, &options, |_| progress.inc(1))
            .map_err(|e| Failure::input(anyhow!("{kind} {index}: {e}")))?;
        let replicates: Vec<Vec<StrokePlan>> = (again.iter())
            .filter_map(|plans| straights.iter().map(|k| plans.get(k).cloned()).collect())
            .collect();
        widen_to_input_spread(&mut f, segments, &free, &options, &replicates);
        if args.sensitivity.is_some() {
            let curves_of_fit =
                sensitivity(&started(segments, &f.starts), &f.trial, &free, weighting);
            curves.push((*kind, *index, curves_of_fit));
        }
        fitted_runs.extend(f.runs.clone());
        reports.push(f.report(kind, *index, &options));
    }
    progress.finish_and_clear();
    print_tables(&reports);
    let report = serde_json::json!({ "format": "skater-fit/1", "segments": reports });
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&report).expect("reports serialize");
        write_atomic(path, |w| writeln!(w, "{text}"))
            .with_context(|| format!("cannot write {}", path.display()))
            .map_err(Failure::other)?;
    }
    if let Some(path) = &args.sensitivity {
        write_atomic(path, |w| {
            writeln!(w, "kind,index,constant,value,J")?;
            for (kind, index, profiles) in &curves {
                for (c, points) in profiles {
                    for p in points {
                        writeln!(w, "{kind},{index},{},{},{}", c.name(), p.value, p.j)?;
                    }
                }
            }
            Ok(())
        })
        .with_context(|| format!("cannot write {}", path.display()))
        .map_err(Failure::other)?;
    }
    if args.save {
        rec.attachments.insert(
            skater::fit::SAVED_FIT.into(),
            serde_json::to_vec_pretty(&report).expect("reports serialize"),
        );
        for name in ["fit/speed", "fit/f_n", "fit/lean_deg"] {
            rec.derived.remove(name);
        }
        for run in &fitted_runs {
            for s in &run.samples {
                rec.derived
                    .entry("fit/speed".into())
                    .or_default()
                    .push(s.t, [s.speed()]);
                rec.derived
                    .entry("fit/f_n".into())
                    .or_default()
                    .push(s.t, [s.f_n]);
                rec.derived
                    .entry("fit/lean_deg".into())
                    .or_default()
                    .push(s.t, [s.lean_deg]);
            }
        }
        for track in rec.derived.values_mut() {
            // Per-stroke runs share their boundary instants; keep each time once, in order.
            let mut pairs: Vec<(f64, [f64; 1])> = track
                .t
                .iter()
                .copied()
                .zip(track.v.iter().copied())
                .collect();
            pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
            pairs.dedup_by(|a, b| a.0 == b.0);
            (track.t, track.v) = pairs.into_iter().unzip();
        }
        save(&rec, &args.recording).map_err(Failure::other)?;
        say!("saved the fit into {}", args.recording.display());
    }
    Ok(())
}

fn print_tables(reports: &[SegmentReport]) {
    let method = match reports.first().map(|r| r.intervals) {
        Some(Intervals::Profile) => "profile",
        _ => "curvature",
    };
    say!("Fitted constants (Table 18): value [95 % interval, {method}]");
    for r in reports {
        let cells: Vec<String> = r
            .constants
            .iter()
            .map(|(name, e)| {
                format!(
                    "{name} {:.4} [{:.4}, {:.4}]{}",
                    e.value,
                    e.lo,
                    e.hi,
                    if e.identifiable {
                        ""
                    } else {
                        " NOT IDENTIFIABLE"
                    }
                )
            })
            .collect();
        say!(
            "  {} {} ({:.2}–{:.2} s, {} strokes): {}",
            r.kind,
            r.index,
            r.t0,
            r.t1,
            r.strokes,
            cells.join("; ")
        );
    }
    say!(
        "Residuals R_j (Tables 19/21/22): x_b [m], y_b [m], vx_b [m/s], vy_b [m/s], f_n [N] (% of range; f_n % of mean), J, weighted error"
    );
    for r in reports {
        let (a, p) = (r.residuals.to_array(), r.residuals_percent.to_array());
        let cells: Vec<String> = a
            .iter()
            .zip(p)
            .map(|(v, q)| format!("{v:.4} ({q:.1} %)"))
            .collect();
        say!(
            "  {} {}: {}  J {:.3e}  {:?} {:.3}",
            r.kind,
            r.index,
            cells.join("  "),
            r.j,
            r.weighting,
            r.chi2
        );
    }
    say!("Power (Table 24, fig. 43): P_h [W], P_h,abs [W], P_w [W], split x/y/z");
    for r in reports {
        let p = &r.power;
        say!(
            "  {} {}: {:.0}  {:.0}  {:.0}  {:.0}/{:.0}/{:.0} %",
            r.kind,
            r.index,
            p.p_h,
            p.p_h_abs,
            p.p_w,
            100.0 * p.split.x,
            100.0 * p.split.y,
            100.0 * p.split.z
        );
    }
}

/// Re-run a straight of the recording with changed constants and compare the end of the
/// straight: speed, time to cover it, power.
#[derive(Args)]
pub struct WhatifArgs {
    recording: PathBuf,
    #[arg(long, default_value_t = 0)]
    straight: usize,
    /// Changes NAME=VALUE with NAME mass, alpha, k1, mu; VALUE absolute, or relative as +20% / -3.
    #[arg(long = "set", required = true)]
    set: Vec<String>,
}

fn apply(params: &mut Params, change: &str) -> Result<(), Failure> {
    let bad = || {
        Failure::input(anyhow!(
            "--set: expected NAME=VALUE (mass, alpha, k1, mu; e.g. mu=0.006, mu=+20%, mass=-3), got `{change}`"
        ))
    };
    let (name, value) = change.split_once('=').ok_or_else(bad)?;
    let field = match name.trim() {
        "mass" => &mut params.mass,
        "alpha" => &mut params.alpha,
        "k1" => &mut params.k1,
        "mu" => &mut params.mu,
        _ => return Err(bad()),
    };
    let value = value.trim();
    *field = if let Some(p) = value.strip_suffix('%') {
        *field * (1.0 + p.parse::<f64>().map_err(|_| bad())? / 100.0)
    } else if value.starts_with(['+', '-']) {
        *field + value.parse::<f64>().map_err(|_| bad())?
    } else {
        value.parse().map_err(|_| bad())?
    };
    Ok(())
}

pub fn whatif(args: WhatifArgs) -> Result<(), Failure> {
    let rec = open(&args.recording)?;
    let spans = straights(&rec);
    let &(t0, t1) = spans.get(args.straight).ok_or_else(|| {
        Failure::input(anyhow!(
            "--straight {}: the recording has {} straights",
            args.straight,
            spans.len()
        ))
    })?;
    let base = match rec.plans.get(args.straight) {
        Some(plan) => plan.clone(),
        None => {
            let options = InputOptions::new(rec.meta.params());
            (session_input(&rec, &spans, &options).swap_remove(args.straight))
                .map_err(Failure::input)?
                .plan
        }
    };
    let mut changed = base.clone();
    for change in &args.set {
        apply(&mut changed.params, change)?;
    }
    changed
        .validate()
        .map_err(|e| Failure::input(anyhow!("--set: {e}")))?;
    let run = |plan: &StrokePlan| simulate(plan).map_err(Failure::input);
    let (a, b) = (run(&base)?, run(&changed)?);
    let (sa, sb) = (Summary::of(&a), Summary::of(&b));
    let distance = |r: &skater::model::Run| {
        r.samples.last().map_or(0.0, |s| s.y_b) - r.samples.first().map_or(0.0, |s| s.y_b)
    };
    let d = distance(&a);
    // Time the changed skater needs for the base run's distance.
    let time_for = |r: &skater::model::Run| {
        r.samples
            .iter()
            .find(|s| s.y_b - r.samples[0].y_b >= d)
            .map(|s| s.t - r.samples[0].t)
    };
    say!(
        "straight {} ({:.2}–{:.2} s), {}",
        args.straight,
        t0,
        t1,
        args.set.join(", ")
    );
    say!("                         base      changed   difference");
    say!(
        "end speed [m/s]     {:>9.3} {:>12.3} {:>+12.3}",
        sa.end_speed,
        sb.end_speed,
        sb.end_speed - sa.end_speed
    );
    match (time_for(&a), time_for(&b)) {
        (Some(x), Some(y)) => say!("time for {d:.1} m [s] {x:>8.3} {y:>12.3} {:>+12.3}", y - x),
        (Some(x), None) => {
            say!("time for {d:.1} m [s] {x:>8.3}  not reached within the straight's time")
        }
        _ => {}
    }
    say!(
        "mean P_h [W]        {:>9.1} {:>12.1} {:>+12.1}",
        sa.mean_p_h,
        sb.mean_p_h,
        sb.mean_p_h - sa.mean_p_h
    );
    say!(
        "mean P_w [W]        {:>9.1} {:>12.1} {:>+12.1}",
        sa.mean_p_w,
        sb.mean_p_w,
        sb.mean_p_w - sa.mean_p_w
    );
    Ok(())
}
