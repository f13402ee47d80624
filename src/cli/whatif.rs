//! `skater whatif`: a straight re-run with changed constants, against its base run.

use super::Failure;
use super::recording::open;
use anyhow::anyhow;
use clap::Args;
use skater::fit::Constant;
use skater::model::summary::time_to_cover;
use skater::model::{Params, StrokePlan, Summary, simulate};
use skater::model_input::{InputOptions, session_input, straights};
use std::path::PathBuf;

/// Re-run a straight of the recording with changed constants and compare the end of the
/// straight: speed, time to cover it, power.
#[derive(Args)]
pub struct WhatifArgs {
    recording: PathBuf,
    #[command(flatten)]
    body: super::body::BodyArgs,
    /// The straight (numbered from 1, as `skater info` lists them).
    #[arg(long, default_value_t = 1)]
    straight: usize,
    /// Changes NAME=VALUE with NAME mass, alpha, k1, mu; VALUE absolute, or relative as +20% / -3.
    #[arg(long = "set", required = true)]
    set: Vec<String>,
}

pub(super) fn apply(params: &mut Params, change: &str) -> Result<(), Failure> {
    let bad = || {
        Failure::input(anyhow!(
            "--set: expected NAME=VALUE (mass, alpha, k1, mu; e.g. mu=0.006, mu=+20%, mass=-3), got `{change}`"
        ))
    };
    let (name, value) = change.split_once('=').ok_or_else(bad)?;
    let field = match name.trim() {
        "mass" => &mut params.mass,
        name => (Constant::named(name).and_then(|c| c.in_params_mut(params))).ok_or_else(bad)?,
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
    let (rec, _body) = args.body.apply(open(&args.recording)?)?;
    let spans = straights(&rec);
    let k = super::straight_index("--straight", args.straight, spans.len())?;
    let (t0, t1) = spans[k];
    let base = match rec.plans.get(k) {
        Some(plan) => plan.clone(),
        None => {
            let options = InputOptions::new(rec.meta.params());
            (session_input(&rec, &spans, &options).swap_remove(k))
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
    say!(
        "straight {} ({:.2}–{:.2} s), {}",
        args.straight,
        t0,
        t1,
        args.set.join(", ")
    );
    say!(
        "{:<26}{:>9} {:>12} {:>12}",
        "",
        "base",
        "changed",
        "difference"
    );
    let row = |label: &str, x: f64, y: f64, decimals: usize| {
        say!(
            "{label:<26}{x:>9.decimals$} {y:>12.decimals$} {:>+12.decimals$}",
            y - x
        );
    };
    let (pa, pb) = (base.params, changed.params);
    row("mass m [kg]", pa.mass, pb.mass, 1);
    row("mass at the skates α [-]", pa.alpha, pb.alpha, 4);
    row("air friction k1 [N s²/m²]", pa.k1, pb.k1, 4);
    row("ice friction μ [-]", pa.mu, pb.mu, 4);
    row("end speed [m/s]", sa.end_speed, sb.end_speed, 3);
    // Time the changed skater needs for the base run's distance.
    let first = a.samples.first().map_or(0.0, |s| s.y_b);
    let d = a.samples.last().map_or(0.0, |s| s.y_b) - first;
    match (time_to_cover(&a, d), time_to_cover(&b, d)) {
        (Some(x), Some(y)) => {
            let label = format!("time for {d:.1} m [s]");
            say!(
                "{label:<26}{:>9.3} {:>12.3} {:>+12.3}  ({})",
                x.time,
                y.time,
                y.time - x.time,
                if y.time > x.time { "lost" } else { "gained" }
            );
            if y.extrapolated > 0.0 {
                say!(
                    "  the changed run ends {:.2} m short of {d:.1} m: its time covers those at its end speed",
                    y.extrapolated
                );
            }
        }
        _ => say!("time for {d:.1} m: the changed run does not move forward at its end"),
    }
    row("mean leg power P_h [W]", sa.mean_p_h, sb.mean_p_h, 1);
    row("mean friction P_w [W]", sa.mean_p_w, sb.mean_p_w, 1);
    Ok(())
}
