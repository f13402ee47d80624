//! `skater import`, `synth`, `info` and `export`: measured sessions in and out of MCAP.

use super::Failure;
use anyhow::{Context, anyhow};
use clap::Args;
use skater::model::StrokePlan;
use skater::model::example::SteadyStraight;
use skater::recording::import::export_csv;
use skater::recording::store::{load, save};
use skater::recording::synth::{SynthOptions, synthesize};
use skater::recording::{AnyTrack, Recording};
use std::path::{Path, PathBuf};

/// Generate a synthetic session (model ground truth seen through sensor models).
#[derive(Args)]
pub struct SynthArgs {
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[arg(long)]
    out: PathBuf,
    /// Measured straights (one per lap).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u16).range(1..=1000))]
    straights: u16,
    /// Air friction coefficient [N s²/m²].
    #[arg(long)]
    k1: Option<f64>,
    /// Ice friction coefficient [-].
    #[arg(long)]
    mu: Option<f64>,
    /// Mass distribution [-], in [0, 1).
    #[arg(long)]
    alpha: Option<f64>,
    /// Total mass [kg].
    #[arg(long)]
    mass: Option<f64>,
    /// Exact samples: no noise, gaps, outliers or drift.
    #[arg(long)]
    ideal: bool,
    /// Relative spread of the straights' speeds (e.g. 0.06 for ±6 %).
    #[arg(long, default_value_t = 0.0)]
    speed_spread: f64,
    /// Measure with motion capture (100 Hz markers) instead of iGPS and LPM.
    #[arg(long)]
    mocap: bool,
    /// Both skates on the ice around every stroke change: the truth runs the compliant double
    /// stance (docs/model-double-stance.md) over `--overlap`.
    #[arg(long)]
    double_stance: bool,
    /// The double stance before and after each change [s].
    #[arg(long, default_value = "0.10:0.12", requires = "double_stance")]
    overlap: String,
}

/// Describe a recording: sensors, rates, coverage, gaps, cleaning, strokes, straights.
#[derive(Args)]
pub struct InfoArgs {
    recording: PathBuf,
    /// Also list every sample the outlier rule removed: time, stream, size of the deviation.
    #[arg(long)]
    removed: bool,
}

/// Write a recording's streams back as CSV files in the import format.
#[derive(Args)]
pub struct ExportArgs {
    recording: PathBuf,
    /// Output directory: an existing one, or a new one in an existing folder.
    #[arg(long)]
    csv: PathBuf,
}

/// `BEFORE:AFTER` in seconds, each in [0, 0.5].
fn overlap(text: &str) -> Result<(f64, f64), Failure> {
    let parsed = text.split_once(':').and_then(|(a, b)| {
        let (a, b) = (a.trim().parse::<f64>().ok()?, b.trim().parse::<f64>().ok()?);
        ((0.0..=0.5).contains(&a) && (0.0..=0.5).contains(&b)).then_some((a, b))
    });
    parsed.ok_or_else(|| {
        Failure::input(anyhow!(
            "--overlap: expected BEFORE:AFTER in seconds, each within 0–0.5, got `{text}`"
        ))
    })
}

pub fn synth(args: SynthArgs) -> Result<(), Failure> {
    let mut recipe = SteadyStraight::default();
    let p = &mut recipe.params;
    p.k1 = args.k1.unwrap_or(p.k1);
    p.mu = args.mu.unwrap_or(p.mu);
    p.alpha = args.alpha.unwrap_or(p.alpha);
    p.mass = args.mass.unwrap_or(p.mass);
    recipe
        .plan()
        .validate()
        .map_err(|e| Failure::input(anyhow!("{}", e.to_string().replace("params.", "--"))))?;
    if !(args.speed_spread.is_finite() && (0.0..0.5).contains(&args.speed_spread)) {
        return Err(Failure::input(anyhow!(
            "--speed-spread: must lie in [0, 0.5)"
        )));
    }
    let options = SynthOptions {
        seed: args.seed,
        straights: args.straights.into(),
        recipe,
        noise: !args.ideal,
        speed_spread: args.speed_spread,
        mocap: args.mocap,
        double_stance: match args.double_stance {
            true => Some(overlap(&args.overlap)?),
            false => None,
        },
    };
    let rec = synthesize(&options).map_err(Failure::input)?;
    save(&rec, &args.out).map_err(Failure::other)?;
    say!(
        "wrote {} (synthetic, seed {}, {} straights)",
        args.out.display(),
        args.seed,
        args.straights
    );
    Ok(())
}

/// Loads a recording; damage is a warning on stderr.
pub(super) fn open(path: &Path) -> Result<Recording, Failure> {
    let (rec, warnings) = load(path).map_err(Failure::input)?;
    for w in warnings {
        eprintln!("warning: {}: {w}", path.display());
    }
    Ok(rec)
}

pub fn info(args: InfoArgs) -> Result<(), Failure> {
    let rec = open(&args.recording)?;
    let m = &rec.meta;
    say!("{}", args.recording.display());
    if m.synthetic {
        say!("  SYNTHETIC session");
    }
    for (k, v) in [
        ("skater", &m.skater),
        ("date", &m.date),
        ("rink", &m.rink),
        ("setup", &m.setup),
        ("notes", &m.notes),
    ] {
        if !v.is_empty() {
            say!("  {k}: {v}");
        }
    }
    say!(
        "  mass: {} kg; gaps up to {} s may be interpolated",
        m.mass,
        m.max_gap
    );
    let straights = rec.straights();
    let spans = if straights.is_empty() {
        rec.time_range().into_iter().collect()
    } else {
        straights.clone()
    };
    say!("  sensors:");
    for (id, track) in rec.streams() {
        let (n, period, coverage, gaps) = stats(track, &spans);
        let rate = period.map_or("-".to_owned(), |p| format!("{:.1} Hz", 1.0 / p));
        say!(
            "    {id:<18} {n:>7} samples  {rate:>9}  coverage {:5.1} %  [{}]",
            coverage * 100.0,
            id.unit()
        );
        if let Some(r) = rec.reports.get(&id.path()) {
            say!("      cleaning: {r}");
            if args.removed {
                for removed in &r.removed {
                    say!(
                        "        removed {:10.4} s  {id}  {:.4} {}",
                        removed.t,
                        removed.size,
                        id.unit()
                    );
                }
            }
        }
        let long: Vec<String> = gaps
            .iter()
            .filter(|g| g.duration() > m.max_gap)
            .map(|g| format!("{:.2}–{:.2}", g.t0, g.t1))
            .collect();
        let short = gaps.len() - long.len();
        say!(
            "      gaps: {} (≤ {} s: {short}); longer: {}",
            gaps.len(),
            m.max_gap,
            if long.is_empty() {
                "none".into()
            } else {
                long.join(", ")
            }
        );
    }
    for seg in &rec.unaligned {
        say!(
            "    {} after reset {}: {} samples on its own clock (not placed)",
            seg.stream,
            seg.index,
            seg.positions.len()
        );
    }
    let strokes = rec.strokes();
    say!("  strokes: {}", strokes.len());
    say!("  straights: {}", straights.len());
    for (k, (t0, t1)) in straights.iter().enumerate() {
        let n = strokes
            .iter()
            .filter(|(t, _)| (*t0..*t1).contains(t))
            .count();
        say!("    {k}: {t0:.2}–{t1:.2} s, {n} strokes");
    }
    let bookmarks = rec
        .events
        .iter()
        .filter(|e| matches!(e, skater::recording::Event::Bookmark { .. }))
        .count();
    say!(
        "  bookmarks: {bookmarks}; stroke plans attached: {}",
        rec.plans.len()
    );
    Ok(())
}

fn stats(
    track: &dyn AnyTrack,
    spans: &[(f64, f64)],
) -> (usize, Option<f64>, f64, Vec<skater::recording::Gap>) {
    let total: f64 = spans.iter().map(|(a, b)| b - a).sum();
    let coverage = if total > 0.0 {
        spans
            .iter()
            .map(|(a, b)| track.coverage_in(*a, *b) * (b - a))
            .sum::<f64>()
            / total
    } else {
        0.0
    };
    let gaps = spans
        .iter()
        .flat_map(|(a, b)| track.gaps_in(*a, *b))
        .collect();
    (track.times().len(), track.nominal_period(), coverage, gaps)
}

pub fn export(args: ExportArgs) -> Result<(), Failure> {
    let rec = open(&args.recording)?;
    output_folder(&args.csv)?;
    let files = export_csv(&rec, &args.csv)
        .with_context(|| format!("cannot write into {}", args.csv.display()))
        .map_err(Failure::other)?;
    for (k, plan) in rec.plans.iter().enumerate() {
        let path = args.csv.join(format!("stroke-plan-{k}.json"));
        write_plan(plan, &path)?;
    }
    say!(
        "wrote {} CSV files into {}",
        files.len(),
        args.csv.display()
    );
    Ok(())
}

/// Makes sure `dir` is a folder to write into: an existing one, or a new one made in an
/// existing folder (a mistyped path does not grow a tree of folders).
fn output_folder(dir: &Path) -> Result<(), Failure> {
    if dir.is_dir() {
        return Ok(());
    }
    if dir.exists() {
        return Err(Failure::input(anyhow!(
            "--csv {}: not a folder",
            dir.display()
        )));
    }
    let parent = skater::files::folder_of(dir);
    if !parent.is_dir() {
        return Err(Failure::input(anyhow!(
            "--csv {}: the folder {} does not exist",
            dir.display(),
            parent.display()
        )));
    }
    std::fs::create_dir(dir)
        .with_context(|| format!("cannot create {}", dir.display()))
        .map_err(Failure::other)?;
    say!("created {}", dir.display());
    Ok(())
}

fn write_plan(plan: &StrokePlan, path: &Path) -> Result<(), Failure> {
    let json = plan.to_json();
    skater::files::write_atomic(path, |w| writeln!(w, "{json}"))
        .with_context(|| format!("cannot write {}", path.display()))
        .map_err(Failure::other)
}

/// Turn one straight of a recording into model input (thesis appendix T): a stroke plan.
#[derive(Args)]
pub struct PlanArgs {
    recording: PathBuf,
    /// Straight index (see `skater info`).
    #[arg(long, default_value_t = 0)]
    straight: usize,
    /// Output stroke plan (JSON).
    #[arg(long)]
    out: PathBuf,
    /// Stroke segmentation; default: stored events, else forces, else kinematics.
    #[arg(long, value_enum)]
    segmentation: Option<SegmentationArg>,
    /// Simulate the vertical motion (5.2.3) with this amplitude (fraction of the mean height)
    /// instead of using the measured body height.
    #[arg(long, value_name = "AMPLITUDE")]
    simulated_w: Option<f64>,
    #[command(flatten)]
    stance: super::stance::StanceArgs,
}

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum SegmentationArg {
    Events,
    Forces,
    Kinematics,
}

pub fn plan(args: PlanArgs) -> Result<(), Failure> {
    use skater::model::SimulatedUpperBody;
    use skater::model_input::{InputOptions, Segmentation, Vertical, session_input, straights};
    let rec = open(&args.recording)?;
    let spans = straights(&rec);
    let Some(&(t0, t1)) = spans.get(args.straight) else {
        return Err(Failure::input(anyhow!(
            "--straight {}: the recording has {} straights",
            args.straight,
            spans.len()
        )));
    };
    let mut options = InputOptions::new(rec.meta.params());
    options.stance = args.stance.fixed_stance()?;
    options.segmentation = args.segmentation.map(|s| match s {
        SegmentationArg::Events => Segmentation::Events,
        SegmentationArg::Forces => Segmentation::Forces,
        SegmentationArg::Kinematics => Segmentation::Kinematics,
    });
    if let Some(amplitude) = args.simulated_w {
        if !(amplitude.is_finite() && (0.0..0.5).contains(&amplitude)) {
            return Err(Failure::input(anyhow!(
                "--simulated-w: amplitude must lie in [0, 0.5)"
            )));
        }
        options.vertical = Vertical::Simulated(SimulatedUpperBody::with_amplitude(amplitude));
    }
    let input = (session_input(&rec, &spans, &options).swap_remove(args.straight))
        .with_context(|| format!("{}: straight {}", args.recording.display(), args.straight))
        .map_err(Failure::input)?;
    skater::files::not_an_input(&args.out, &[&args.recording])
        .map_err(|e| Failure::input(anyhow!(e)))?;
    write_plan(&input.plan, &args.out)?;
    say!(
        "straight {} ({t0:.2}–{t1:.2} s): {} strokes from {:?}; wrote {}",
        args.straight,
        input.plan.strokes.len(),
        input.segmentation,
        args.out.display()
    );
    for f in &input.strokes {
        say!(
            "  {:>5} {:7.2} s + {:.2} s: {} skate / {} body samples, {} harmonics{}, rms u {:.1} mm, v {:.1} mm, w {:.1} mm, θ {:.2}°",
            f.side.name(),
            f.t0,
            f.duration,
            f.skate_samples,
            f.body_samples,
            f.harmonics,
            if f.pooled { " (skate template)" } else { "" },
            f.rms[0] * 1e3,
            f.rms[1] * 1e3,
            f.rms[2] * 1e3,
            f.rms[3].to_degrees()
        );
    }
    Ok(())
}
