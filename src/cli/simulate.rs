//! `skater simulate` and `skater example-plan`.

use super::Failure;
use anyhow::Context;
use clap::Args;
use skater::files::{stage, write_atomic};
use skater::model::example::SteadyStraight;
use skater::model::{StrokePlan, Summary, simulate as run_model};
use std::path::PathBuf;

/// Largest stroke plan read [bytes]: a plan of a thousand strokes is a few MB.
const MAX_PLAN: u64 = 64 << 20;

/// Run the skater model on a stroke plan and write one CSV row per sample.
#[derive(Args)]
pub struct SimulateArgs {
    /// Stroke plan (`skater-stroke-plan/1` JSON).
    plan: PathBuf,
    /// Output CSV (header row, SI units).
    #[arg(long)]
    out: PathBuf,
    /// Also write the run summary as JSON.
    #[arg(long)]
    summary: Option<PathBuf>,
}

impl super::paths::Files for SimulateArgs {
    fn inputs(&self) -> Vec<&std::path::Path> {
        vec![self.plan.as_path()]
    }

    fn outputs(&self) -> Vec<&std::path::Path> {
        let mut outputs = vec![self.out.as_path()];
        outputs.extend(self.summary.as_deref());
        outputs
    }
}

/// Write the steady-straight example plan (the recipe behind `assets/steady-straight.json`).
#[derive(Args)]
pub struct ExamplePlanArgs {
    /// Output JSON.
    #[arg(long)]
    out: PathBuf,
    /// Number of strokes.
    #[arg(long, default_value_t = 6, value_parser = clap::value_parser!(u16).range(1..))]
    strokes: u16,
    /// Start speed [m/s].
    #[arg(long, default_value_t = 8.7)]
    speed: f64,
}

impl super::paths::Files for ExamplePlanArgs {
    fn inputs(&self) -> Vec<&std::path::Path> {
        Vec::new()
    }

    fn outputs(&self) -> Vec<&std::path::Path> {
        vec![self.out.as_path()]
    }
}

pub fn simulate(args: SimulateArgs) -> Result<(), Failure> {
    let bytes = skater::files::read_input(&args.plan, MAX_PLAN)
        .map_err(|problem| anyhow::anyhow!("cannot read {}: {problem}", args.plan.display()))
        .map_err(Failure::input)?;
    let text = String::from_utf8(bytes)
        .map_err(|_| anyhow::anyhow!("{}: not UTF-8 text", args.plan.display()))
        .map_err(Failure::input)?;
    let plan = StrokePlan::from_json(&text)
        .with_context(|| format!("{}", args.plan.display()))
        .map_err(Failure::input)?;
    let run = run_model(&plan)
        .with_context(|| format!("{}", args.plan.display()))
        .map_err(Failure::input)?;
    let summary = Summary::of(&run);
    // Both outputs written in full before either is put in place: all or nothing.
    let csv = stage(&args.out, |w| {
        let mut csv = csv::Writer::from_writer(w);
        for s in &run.samples {
            csv.serialize(s)?;
        }
        csv.flush()
    })
    .with_context(|| format!("cannot write {}", args.out.display()))
    .map_err(Failure::other)?;
    let json = match &args.summary {
        Some(path) => Some(
            stage(path, |w| {
                let written = skater::provenance::Written::new(
                    &summary,
                    &args.plan,
                    skater::provenance::SUMMARY_UNITS,
                );
                w.write_all(written.to_json()?.as_bytes())?;
                writeln!(w)
            })
            .with_context(|| format!("cannot write {}", path.display()))
            .map_err(Failure::other)?,
        ),
        None => None,
    };
    let outputs = std::iter::once(&args.out).chain(&args.summary);
    for (staged, path) in std::iter::once(csv).chain(json).zip(outputs) {
        staged
            .commit()
            .with_context(|| format!("cannot write {}", path.display()))
            .map_err(Failure::other)?;
    }
    say!(
        "{} samples over {:.2} s: mean speed {:.2} m/s, mean f_n {:.0} N, peak lean {:.1}°, p_h,abs {:.0} W, p_w {:.0} W",
        summary.samples,
        summary.duration,
        summary.mean_speed,
        summary.mean_f_n,
        summary.peak_lean_deg,
        summary.mean_p_h_abs,
        summary.mean_p_w
    );
    Ok(())
}

pub fn example_plan(args: ExamplePlanArgs) -> Result<(), Failure> {
    if !(args.speed.is_finite() && args.speed > 0.0) {
        return Err(Failure::input(anyhow::anyhow!(
            "--speed: must be a positive number of m/s"
        )));
    }
    let recipe = SteadyStraight {
        strokes: args.strokes.into(),
        speed: args.speed,
        ..SteadyStraight::default()
    };
    let json = recipe.plan().to_json();
    write_atomic(&args.out, |w| writeln!(w, "{json}"))
        .with_context(|| format!("cannot write {}", args.out.display()))
        .map_err(Failure::other)
}
