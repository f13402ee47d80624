//! `skater fit`: the model against a recording's measurement; parses the arguments, runs the
//! library's fit and prints its tables.

use super::Failure;
use super::recording::open;
use super::stance::StanceArgs;
use anyhow::{Context, anyhow};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use skater::compare::Positions;
use skater::files::write_atomic;
use skater::fit::select::Scope;
use skater::fit::session::{FitRequest, fit_recording};
use skater::fit::{Bounded, Constant, FitOptions, Intervals, SegmentReport, Start, Weighting};
use skater::model::SimulatedUpperBody;
use skater::model_input::SwitchRule;
use skater::model_input::straights;
use skater::recording::store::save;
use std::path::PathBuf;

/// Estimate alpha, k1, mu (and optionally the force time shift) by minimising the error
/// between the model, fed with the measured leg extension, and the measurement.
#[derive(Args)]
pub struct FitArgs {
    recording: PathBuf,
    /// Fit one straight only (numbered from 1, as `skater info` lists them).
    #[arg(long, conflicts_with = "stroke")]
    straight: Option<usize>,
    /// Fit one stroke only (numbered from 1 over the session), from the measured state at
    /// its start.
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
    /// Constants to fit: alpha, k1, mu, shift, and with --simulated-w the phase t_d/T and the
    /// period T of the simulated vertical motion (5.2.3).
    #[arg(long, value_delimiter = ',', default_value = "alpha,k1,mu")]
    fit: Vec<String>,
    /// Replace the measured height of the upper body by the simulated vertical motion (5.2.3)
    /// with this amplitude (fraction of the mean height, e.g. 0.07), lowest at the stroke
    /// change and one stroke long unless phase and T are fitted.
    #[arg(long, value_name = "AMPLITUDE")]
    simulated_w: Option<f64>,
    /// Bounds NAME=LO:HI, e.g. k1=0.2:0.4.
    #[arg(long, value_delimiter = ',')]
    bounds: Vec<String>,
    /// Starting points of the minimisation.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u16).range(1..=50))]
    starts: u16,
    /// What is minimised: `precision` (each variable scaled by its noise) or `equal` (J, 5.2.2).
    #[arg(long, default_value = "precision")]
    weighting: String,
    /// How the 95 % intervals are found: `curvature` (default: the Gauss–Newton curvature of
    /// J at the optimum, profiled within the other constants' bounds; a few dozen runs) or
    /// `profile` (J itself with the other constants re-fitted along each range; exact where J
    /// is not quadratic, thousands of runs). With three straights or more both are widened to
    /// the leave-one-straight-out spread, and to the input replicates' (see
    /// --input-replicates): what the data cannot see outweighs the difference between them.
    #[arg(long, value_enum, default_value_t = IntervalsArg::Curvature)]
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
    /// Body positions to compare with: `tracked` (3D: motion capture where there is, else
    /// iGPS), or `lpm` (2D, smoothed, ~130 mm: the intervals show how little it determines).
    #[arg(long, value_enum, default_value_t = PositionsArg::Tracked)]
    positions: PositionsArg,
    #[command(flatten)]
    stance: StanceArgs,
    #[command(flatten)]
    body: super::body::BodyArgs,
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

impl super::paths::Files for FitArgs {
    fn inputs(&self) -> Vec<&std::path::Path> {
        vec![self.recording.as_path()]
    }

    fn outputs(&self) -> Vec<&std::path::Path> {
        super::paths::given(&[&self.json, &self.sensitivity])
    }
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum PositionsArg {
    #[value(alias = "igps", alias = "mocap")]
    Tracked,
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
        let c = Constant::named(name).ok_or_else(|| {
            Failure::input(anyhow!(
                "--fit: unknown constant `{name}` (alpha, k1, mu, shift, phase, T)"
            ))
        })?;
        if c.is_vertical() && args.simulated_w.is_none() {
            return Err(Failure::input(anyhow!(
                "--fit {}: needs --simulated-w (the simulated vertical motion it belongs to)",
                c.name()
            )));
        }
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
        if let Some(problem) = entry.0.bounds_problem(lo, hi) {
            return Err(Failure::input(anyhow!("--bounds: {problem}")));
        }
        entry.1 = (lo, hi);
    }
    Ok(out)
}

/// The switch shifts scanned by `--switch fitted` [s].
const SHIFTS: [f64; 11] = [
    -0.15, -0.12, -0.09, -0.06, -0.03, 0.0, 0.03, 0.06, 0.09, 0.12, 0.15,
];

/// `--switch fitted`: the shift of the crossover that gives the least J (the sum over the
/// fit's jobs), each scanned with one start and no input replicates; prints the profile.
fn fitted_switch(
    rec: &skater::recording::Recording,
    request: &FitRequest,
) -> Result<SwitchRule, Failure> {
    let scan = FitRequest {
        options: FitOptions {
            starts: 1,
            ..request.options
        },
        input_replicates: 0,
        sensitivity: false,
        ..request.clone()
    };
    let mut profile = Vec::new();
    for shift in SHIFTS {
        let mut at = scan.clone();
        at.stance.switch = SwitchRule::Shift(shift);
        if let Ok(fit) = fit_recording(rec, None, &at, &|_| {}) {
            let j: f64 = fit.report.segments.iter().map(|s| s.j).sum();
            profile.push((shift, j));
        }
    }
    let best = (profile.iter())
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .ok_or_else(|| Failure::input(anyhow!("--switch fitted: no shift could be fitted")))?;
    let text: Vec<String> = (profile.iter())
        .map(|(s, j)| format!("{s:+.2} s: {j:.3e}"))
        .collect();
    say!(
        "--switch fitted: J over the shift of the crossover: {}",
        text.join(", ")
    );
    say!("--switch fitted: shift {:+.2} s", best.0);
    Ok(SwitchRule::Shift(best.0))
}

/// What to fit; straight and stroke numbers (counted from 1) become indices, a straight
/// the recording lacks is refused with the valid range.
fn scope(args: &FitArgs, straight_count: usize) -> Result<Scope, Failure> {
    Ok(
        match (args.strokes, args.stroke, args.straight, args.joint) {
            (true, _, _, _) => Scope::Strokes,
            (_, Some(n), _, _) => Scope::Stroke(n.checked_sub(1).ok_or_else(|| {
                Failure::input(anyhow!("--stroke 0: strokes are counted from 1"))
            })?),
            (_, _, Some(n), _) => {
                Scope::Straight(super::straight_index("--straight", n, straight_count)?)
            }
            (_, _, _, true) => Scope::Joint,
            _ => Scope::EachStraight,
        },
    )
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
    let upper_body = match args.simulated_w {
        Some(a) if a.is_finite() && (0.0..0.5).contains(&a) => {
            Some(SimulatedUpperBody::with_amplitude(a))
        }
        Some(_) => {
            return Err(Failure::input(anyhow!(
                "--simulated-w: amplitude must lie in [0, 0.5)"
            )));
        }
        None => None,
    };
    let _lock = super::recording::rewrite_lock(&args.recording, args.save)?;
    let mut rec = open(&args.recording)?;
    // The model runs on `model_rec` (its body point as --body says); what is saved is the
    // recording as read, with the fit added.
    let (model_rec, body) = args.body.apply(rec.clone())?;
    let request = FitRequest {
        scope: scope(&args, straights(&model_rec).len())?,
        constants: free,
        options: FitOptions {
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
        },
        input_replicates: args.input_replicates.into(),
        positions: match args.positions {
            PositionsArg::Tracked => Positions::Tracked,
            PositionsArg::Lpm => Positions::Lpm,
        },
        upper_body,
        sensitivity: args.sensitivity.is_some(),
        stance: args.stance.stance()?,
    };
    let jobs = match request.scope {
        Scope::EachStraight => straights(&model_rec).len(),
        _ => 1,
    };
    let progress = ProgressBar::new(request.steps(jobs) as u64);
    progress.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} starts, {elapsed}")
            .expect("valid template"),
    );
    let mut request = request;
    if args.stance.fitted() {
        request.stance.switch = fitted_switch(&model_rec, &request)?;
    }
    let mut fitted = fit_recording(&model_rec, Some(&args.recording), &request, &|_| {
        progress.inc(1)
    })
    .map_err(|e| Failure::input(anyhow!("{}: {e}", args.recording.display())))?;
    progress.finish_and_clear();
    for (k, e) in &fitted.left_out {
        eprintln!(
            "warning: straight {}: no model input ({e}); left out",
            skater::numbering::number(*k)
        );
    }
    print_tables(&fitted.report.segments);
    fitted.report.body_point = Some(body.words());
    let report = &fitted.report;
    if let Some(path) = &args.json {
        let text = report.to_json_for_readers();
        write_atomic(path, |w| writeln!(w, "{text}"))
            .with_context(|| format!("cannot write {}", path.display()))
            .map_err(Failure::other)?;
    }
    if let Some(path) = &args.sensitivity {
        write_atomic(path, |w| {
            writeln!(w, "kind,index,constant,value,J")?;
            for job in &fitted.jobs {
                let (kind, index) = (job.kind, job.index);
                for (c, points) in job.sensitivity.iter().flatten() {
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
        report.save_into(&mut rec, &fitted.runs());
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
            "  {} ({:.2}–{:.2} s, {} strokes): {}",
            r.name(),
            r.t0,
            r.t1,
            r.strokes,
            cells.join("; ")
        );
    }
    for r in reports {
        if let Some((before, after)) = r.moved {
            say!(
                "  {}: the first descent stopped early on a flat valley of J; a lower J along the intervals moved the optimum there (J {before:.4e} → {after:.4e})",
                r.name()
            );
        }
    }
    say!(
        "Residuals R_j (Tables 19/21/22): x_b [m], y_b [m], vx_b [m/s], vy_b [m/s], f_n [N] (% as Table 23: x_b of the stroke width, y_b of the distance covered, velocities and f_n of their mean magnitude), J, χ² (precision-weighted error)"
    );
    for r in reports {
        let (a, p) = (r.residuals.to_array(), r.residuals_percent.to_array());
        let cells: Vec<String> = a
            .iter()
            .zip(p)
            .map(|(v, q)| format!("{v:.4} ({q:.1} %)"))
            .collect();
        say!(
            "  {}: {}  J {:.3e}  χ² {:.3}",
            r.name(),
            cells.join("  "),
            r.j,
            r.chi2
        );
    }
    say!("Power (Table 24, fig. 43): P_h [W], P_h,abs [W], P_w [W], split x/y/z");
    for r in reports {
        let p = &r.power;
        say!(
            "  {}: {:.0}  {:.0}  {:.0}  {:.0}/{:.0}/{:.0} %",
            r.name(),
            p.p_h,
            p.p_h_abs,
            p.p_w,
            100.0 * p.split.x,
            100.0 * p.split.y,
            100.0 * p.split.z
        );
    }
}
