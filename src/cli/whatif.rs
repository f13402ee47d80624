//! `skater whatif`: a straight re-run with changed constants, against its base run.

use super::Failure;
use super::recording::open;
use anyhow::anyhow;
use clap::Args;
use skater::model::{Params, StrokePlan, Summary, simulate};
use skater::model_input::{InputOptions, session_input, straights};
use std::path::PathBuf;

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
