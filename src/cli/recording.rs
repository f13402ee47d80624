//! `skater import`, `synth`, `info` and `export`: measured sessions in and out of MCAP.

use super::Failure;
use anyhow::{Context, anyhow};
use clap::Args;
use skater::fit::Constant;
use skater::model::StrokePlan;
use skater::recording::import::export_csv;
use skater::recording::store::{load, save};
use skater::recording::synth::{BodyMarker, SynthOptions, synthesize};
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
    /// Relative spread of the straights' speeds (e.g. 0.06 for ±6 %; default 0, with
    /// --bundled 0.08).
    #[arg(long)]
    speed_spread: Option<f64>,
    /// Start from the bundled session's recipe (`recordings/sample.mcap`: a technique within
    /// a leg's reach, speeds spread ±8 %); the other flags change it from there.
    #[arg(long)]
    bundled: bool,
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
    /// Stroke time T [s] (default: the recipe of docs/model.md, 1.4 s).
    #[arg(long)]
    stroke_time: Option<f64>,
    /// The blade's outward heading θ in every stroke [rad] (default 0.16).
    #[arg(long)]
    theta: Option<f64>,
    /// Mean height of the body point B above the ice, z_ave [m] (default 1.1).
    #[arg(long)]
    height: Option<f64>,
    /// The skate's distance to the outside of B at touchdown, v at the stroke start [m]
    /// (default 0.15).
    #[arg(long)]
    v_start: Option<f64>,
    /// The synthetic athlete's leg length, hip joint to the ice [m], stored in the
    /// recording's metadata (default 1.05).
    #[arg(long, default_value_t = skater::recording::DEFAULT_LEG_LENGTH)]
    leg_length: f64,
    /// What the body stream follows: `thigh` (the right thigh's centre of gravity, as the
    /// public lab straight's) or `pelvis`, a marker that moves with the legs around the
    /// truth's centre of mass; the recording says so (default: the centre of mass).
    #[arg(long, value_name = "thigh|pelvis", value_parser = body_marker)]
    body_marker: Option<BodyMarker>,
}

fn body_marker(text: &str) -> Result<BodyMarker, String> {
    BodyMarker::parse(text).ok_or_else(|| format!("expected thigh or pelvis, got `{text}`"))
}

impl super::paths::Files for SynthArgs {
    fn inputs(&self) -> Vec<&std::path::Path> {
        Vec::new()
    }

    fn outputs(&self) -> Vec<&std::path::Path> {
        vec![self.out.as_path()]
    }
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

impl super::paths::Files for ExportArgs {
    fn inputs(&self) -> Vec<&std::path::Path> {
        vec![self.recording.as_path()]
    }

    fn outputs(&self) -> Vec<&std::path::Path> {
        vec![self.csv.as_path()]
    }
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
    let base = if args.bundled {
        SynthOptions::bundled()
    } else {
        SynthOptions::default()
    };
    let mut recipe = base.recipe;
    let speed_spread = args.speed_spread.unwrap_or(base.speed_spread);
    let p = &mut recipe.params;
    let constants = [Constant::K1, Constant::Mu, Constant::Alpha];
    for (c, value) in constants.into_iter().zip([args.k1, args.mu, args.alpha]) {
        if let (Some(field), Some(value)) = (c.in_params_mut(p), value) {
            *field = value;
        }
    }
    p.mass = args.mass.unwrap_or(p.mass);
    recipe.duration = args.stroke_time.unwrap_or(recipe.duration);
    recipe.theta = args.theta.unwrap_or(recipe.theta);
    recipe.z_ave = args.height.unwrap_or(recipe.z_ave);
    recipe.v_start = args.v_start.unwrap_or(recipe.v_start);
    for (flag, value, range) in [
        ("--stroke-time", recipe.duration, 0.5..=3.0),
        ("--theta", recipe.theta, 0.0..=0.5),
        ("--height", recipe.z_ave, 0.5..=1.5),
        ("--v-start", recipe.v_start, -0.3..=0.6),
        ("--leg-length", args.leg_length, 0.5..=1.5),
    ] {
        if !range.contains(&value) {
            return Err(Failure::input(anyhow!(
                "{flag}: must lie in [{}, {}], got {value}",
                range.start(),
                range.end()
            )));
        }
    }
    recipe
        .plan()
        .validate()
        .map_err(|e| Failure::input(anyhow!("{}", e.to_string().replace("params.", "--"))))?;
    if !(speed_spread.is_finite() && (0.0..0.5).contains(&speed_spread)) {
        return Err(Failure::input(anyhow!(
            "--speed-spread: must lie in [0, 0.5)"
        )));
    }
    let options = SynthOptions {
        seed: args.seed,
        straights: args.straights.into(),
        recipe,
        noise: !args.ideal,
        speed_spread,
        mocap: args.mocap,
        leg_length: args.leg_length,
        double_stance: match args.double_stance {
            true => Some(overlap(&args.overlap)?),
            false => None,
        },
        body_marker: args.body_marker.unwrap_or_default(),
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

/// The rewrite lock on `path` where `wanted`: held from reading the recording to writing it
/// back, so that two rewrites of one file run one after the other.
pub(super) fn rewrite_lock(
    path: &Path,
    wanted: bool,
) -> Result<Option<skater::files::RewriteLock>, Failure> {
    wanted
        .then(|| skater::files::RewriteLock::acquire(path))
        .transpose()
        .with_context(|| format!("cannot lock {}", path.display()))
        .map_err(Failure::input)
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
    let mass = if m.mass > 0.0 {
        format!("{} kg", m.mass)
    } else {
        format!(
            "not known (the model takes the default, {} kg)",
            m.params().mass
        )
    };
    say!(
        "  mass: {mass}; gaps up to {} s may be interpolated",
        m.max_gap
    );
    say!(
        "  leg length: {:.2} m{}",
        m.leg(),
        if m.leg_length > 0.0 {
            ""
        } else {
            " (not in the recording: the default)"
        }
    );
    if let Some(frame) = &m.placement {
        say!("  frame: {}", skater::recording::placement::describe(frame));
    }
    // The straights and strokes that fit, audit, strokes and the app use: stored events,
    // else found in the measurement.
    let straights = skater::model_input::straights(&rec);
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
        if id.is_position() && id.path().ends_with("/body") {
            let point = m.body_point(&id.path());
            let said = if m.body_points.contains_key(&id.path()) {
                ""
            } else {
                " (the recording does not say: taken as such)"
            };
            say!("      follows: {point}{said}");
        }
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
    let how = skater::model_input::Segmentation::best(&rec);
    let found = |store: bool| {
        if store {
            "stored"
        } else {
            "found in the measurement"
        }
    };
    let per_straight: Vec<usize> = (straights.iter())
        .map(|&(t0, t1)| {
            skater::model_input::stroke_starts(&rec, t0, t1, how).map_or(0, |s| s.len())
        })
        .collect();
    say!(
        "  strokes: {} (from {})",
        per_straight.iter().sum::<usize>(),
        how.description()
    );
    say!(
        "  straights: {} ({})",
        straights.len(),
        found(!rec.straights().is_empty())
    );
    for (k, ((t0, t1), n)) in straights.iter().zip(&per_straight).enumerate() {
        say!("    {}: {t0:.2}–{t1:.2} s, {n} strokes", k + 1);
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
    for v in &rec.videos {
        say!("  video: camera {}", super::video::words(v));
    }
    if let Some(com) = &rec.com {
        let get = |k: &str| com.method.get(k).map_or("?", String::as_str);
        say!(
            "  centre-of-mass estimate (/com/body): {} samples from {} ({}), {} harmonics of the stroke cycle taken out; --body com uses it",
            com.positions.len(),
            get("body_stream"),
            get("body_point"),
            get("harmonics")
        );
    }
    let foreign = foreign_words(&rec.foreign);
    if !foreign.is_empty() {
        say!("  kept from other writers: {foreign}");
    }
    Ok(())
}

/// What other writers put in the file, in words: channels with their messages, metadata
/// records and attachments by name.
fn foreign_words(foreign: &skater::recording::foreign::Foreign) -> String {
    let channels = (foreign.channels.iter())
        .map(|c| format!("{} ({} messages)", c.topic, c.messages.len()))
        .collect::<Vec<_>>();
    let metadata = (foreign.metadata.iter()).map(|(name, _)| name.as_str());
    let attachments = (foreign.attachments.keys())
        .map(String::as_str)
        .filter(|name| *name != skater::fit::SAVED_FIT);
    let mut parts = Vec::new();
    if !channels.is_empty() {
        parts.push(format!("channels {}", channels.join(", ")));
    }
    let metadata: Vec<_> = metadata.collect();
    if !metadata.is_empty() {
        parts.push(format!("metadata {}", metadata.join(", ")));
    }
    let attachments: Vec<_> = attachments.collect();
    if !attachments.is_empty() {
        parts.push(format!("attachments {}", attachments.join(", ")));
    }
    parts.join("; ")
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
    // Every file is written before any is put in place: a full disk leaves the folder as
    // it was (or no folder).
    let cannot = || format!("cannot write into {}", args.csv.display());
    let staged = skater::files::StagedDir::new(&args.csv)
        .with_context(cannot)
        .map_err(Failure::other)?;
    let files = export_csv(&rec, staged.folder())
        .with_context(cannot)
        .map_err(Failure::other)?;
    for (k, plan) in rec.plans.iter().enumerate() {
        write_plan(plan, &staged.path(&format!("stroke-plan-{k}.json")))?;
    }
    staged
        .commit()
        .with_context(cannot)
        .map_err(Failure::other)?;
    say!(
        "wrote {} CSV files into {}",
        files.len(),
        args.csv.display()
    );
    Ok(())
}

/// Makes sure `dir` is a folder to write into: an existing one, or a new one to be made in
/// an existing folder (a mistyped path does not grow a tree of folders).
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
    /// The straight (numbered from 1, as `skater info` lists them).
    #[arg(long, default_value_t = 1)]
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
    #[command(flatten)]
    body: super::body::BodyArgs,
}

impl super::paths::Files for PlanArgs {
    fn inputs(&self) -> Vec<&std::path::Path> {
        vec![self.recording.as_path()]
    }

    fn outputs(&self) -> Vec<&std::path::Path> {
        vec![self.out.as_path()]
    }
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
    let (rec, _body) = args.body.apply(open(&args.recording)?)?;
    let spans = straights(&rec);
    let k = super::straight_index("--straight", args.straight, spans.len())?;
    let (t0, t1) = spans[k];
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
    let input = (session_input(&rec, &spans, &options).swap_remove(k))
        .with_context(|| format!("{}: straight {}", args.recording.display(), args.straight))
        .map_err(Failure::input)?;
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
