//! `skater strokes`: the stroke table of each straight, measured beside the model, as text,
//! CSV or `skater-strokes/1` JSON; with `--against`, two straights side by side.

use super::Failure;
use super::recording::open;
use anyhow::{Context, anyhow};
use clap::{Args, ValueEnum};
use skater::model_input::Segmentation;
use skater::replay::Replay;
use skater::strokes::side_by_side::{Path as BodyPath, differences};
use skater::strokes::{FORMAT, Kinematics, StraightStrokes, Stroke, StrokesFile};
use std::path::{Path, PathBuf};

/// Per-stroke figures by side (duration, glide and push-off, double stance, push-off angle,
/// forces, lean, work, end speed), measured beside the model, with each side's mean and SD.
#[derive(Args)]
pub struct StrokesArgs {
    recording: PathBuf,
    /// Only this straight (0-based); default: every straight.
    #[arg(long)]
    straight: Option<usize>,
    /// Write the table as CSV here (units in the header).
    #[arg(long, conflicts_with = "json")]
    csv: Option<PathBuf>,
    /// Write the tables as `skater-strokes/1` JSON here.
    #[arg(long)]
    json: Option<PathBuf>,
    /// What separates the strokes; default: stored events, else forces, else kinematics.
    #[arg(long, value_enum)]
    segmentation: Option<SegmentationArg>,
    /// Draw each straight's stroke-normalised curves of every quantity (measured and model,
    /// mean ± SD per side) as `straight<N>-<quantity>.png` into this folder.
    #[cfg(feature = "app")]
    #[arg(long)]
    png: Option<PathBuf>,
    /// Compare with a straight of this recording (the same file for two of its straights).
    #[arg(long)]
    against: Option<PathBuf>,
    /// The straight of `--against` (default: the one of `--straight`, else 0).
    #[arg(long)]
    against_straight: Option<usize>,
}

#[derive(Clone, Copy, ValueEnum)]
enum SegmentationArg {
    Events,
    Forces,
    Kinematics,
}

impl From<SegmentationArg> for Segmentation {
    fn from(s: SegmentationArg) -> Self {
        match s {
            SegmentationArg::Events => Segmentation::Events,
            SegmentationArg::Forces => Segmentation::Forces,
            SegmentationArg::Kinematics => Segmentation::Kinematics,
        }
    }
}

fn table(replay: &Replay, k: usize, how: Option<Segmentation>) -> Result<StraightStrokes, Failure> {
    let n = replay.straights.len();
    replay
        .stroke_table(k, how)
        .ok_or_else(|| Failure::input(anyhow!("--straight {k}: the recording has {n} straights")))?
        .with_context(|| format!("straight {k}"))
        .map_err(Failure::input)
}

pub fn strokes(args: StrokesArgs) -> Result<(), Failure> {
    for out in [&args.csv, &args.json].into_iter().flatten() {
        skater::files::not_an_input(out, &[&args.recording])
            .map_err(|e| Failure::input(anyhow!(e)))?;
    }
    let how = args.segmentation.map(Segmentation::from);
    let replay = Replay::new(open(&args.recording)?);
    let indices: Vec<usize> = match args.straight {
        Some(k) => vec![k],
        None => (0..replay.straights.len()).collect(),
    };
    if indices.is_empty() {
        return Err(Failure::input(anyhow!(
            "{}: no straights found",
            args.recording.display()
        )));
    }
    let tables = (indices.iter())
        .map(|&k| table(&replay, k, how))
        .collect::<Result<Vec<_>, _>>()?;
    for t in &tables {
        print_table(t);
    }
    if let Some(path) = &args.against {
        let other = Replay::new(open(path)?);
        let k = args.straight.unwrap_or(0);
        let m = args.against_straight.unwrap_or(k);
        let b = table(&other, m, how)?;
        let a = tables
            .iter()
            .find(|t| t.index == k)
            .expect("the table of --straight");
        print_side_by_side((&replay, a), (&other, &b), path);
    }
    #[cfg(feature = "app")]
    if let Some(dir) = &args.png {
        write_pictures(&replay, &tables, dir)?;
    }
    if let Some(path) = &args.csv {
        let text: String = tables.iter().map(|t| t.csv()).collect::<Vec<_>>().join("");
        write(path, &text)?;
    }
    if let Some(path) = &args.json {
        let file = StrokesFile {
            format: FORMAT,
            straights: tables,
        };
        let json = serde_json::to_string_pretty(&file).map_err(Failure::other)?;
        write(path, &json)?;
    }
    Ok(())
}

/// Size of an overlay picture [px].
#[cfg(feature = "app")]
const PICTURE: [u32; 2] = [1200, 700];

/// Each table's overlays of every quantity as PNGs in `dir` (made if missing).
#[cfg(feature = "app")]
fn write_pictures(replay: &Replay, tables: &[StraightStrokes], dir: &Path) -> Result<(), Failure> {
    use skater::strokes::normalised::{Quantity, overlay};
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot make the folder {}", dir.display()))
        .map_err(Failure::other)?;
    let mut offscreen =
        skater::render::Offscreen::new(PICTURE[0], PICTURE[1]).map_err(Failure::other)?;
    let measured = Kinematics::measured(&replay.recording);
    for table in tables {
        let straight = &replay.straights[table.index];
        let (plan, run) = (straight.plan.as_ref().ok(), straight.run.as_ref().ok());
        for quantity in Quantity::ALL {
            let drawn = overlay(quantity, table, measured.as_ref(), run, plan);
            let title = format!(
                "straight {}: {} over each complete stroke; measured solid, model dashed; thick: mean, thin: ±SD and each stroke",
                table.index,
                quantity.label()
            );
            let picture = skater::app::stroke_curves::picture(&mut offscreen, &drawn, &title)
                .map_err(Failure::other)?;
            let path = dir.join(format!("straight{}-{}.png", table.index, quantity.key()));
            skater::render::export::save_png(&picture, &path)
                .with_context(|| format!("cannot write {}", path.display()))
                .map_err(Failure::other)?;
            say!("wrote {}", path.display());
        }
    }
    Ok(())
}

fn write(path: &Path, text: &str) -> Result<(), Failure> {
    skater::files::write_atomic(path, |w| writeln!(w, "{text}"))
        .with_context(|| format!("cannot write {}", path.display()))
        .map_err(Failure::other)?;
    say!("wrote {}", path.display());
    Ok(())
}

fn cell(v: Option<f64>, decimals: usize) -> String {
    v.map_or_else(|| "–".into(), |v| format!("{v:.decimals$}"))
}

fn print_table(t: &StraightStrokes) {
    say!(
        "straight {} ({:.2}–{:.2} s), strokes from {}; model in brackets; * incomplete (cut by the straight's ends, not in the means)",
        t.index,
        t.t0,
        t.t1,
        t.segmentation.description()
    );
    say!(
        "{:>3} {:<5} {:>7} {:>15} {:>13} {:>13} {:>11} {:>15} {:>13} {:>15} {:>13}",
        "#",
        "side",
        "start s",
        "duration s",
        "glide s",
        "push-off s",
        "double s",
        "θ take-off rad",
        "f_n mean N",
        "work J",
        "end speed m/s"
    );
    let pair = |m: Option<f64>, model: Option<f64>, d: usize| {
        format!("{} ({})", cell(m, d), cell(model, d))
    };
    for (k, row) in t.strokes.iter().enumerate() {
        let (m, model) = (&row.measured, row.model.as_ref().map(|s| &s.figures));
        let f = &m.figures;
        let get = |g: fn(&skater::strokes::Figures) -> Option<f64>| model.and_then(g);
        say!(
            "{:>3} {:<5} {:>7.2} {:>15} {:>13} {:>13} {:>11} {:>15} {:>13} {:>15} {:>13}",
            format!("{k}{}", if m.complete { "" } else { "*" }),
            m.side.name(),
            m.start,
            pair(Some(f.duration), model.map(|x| x.duration), 2),
            pair(f.glide, get(|x| x.glide), 2),
            pair(f.push_off, get(|x| x.push_off), 2),
            cell(f.double_stance, 2),
            pair(f.theta_takeoff, get(|x| x.theta_takeoff), 3),
            pair(f.f_n_mean, get(|x| x.f_n_mean), 0),
            pair(f.work, get(|x| x.work), 0),
            pair(f.speed_end, get(|x| x.speed_end), 2),
        );
    }
    for (name, m, model) in [
        ("left", &t.measured.left, t.model.as_ref().map(|s| &s.left)),
        (
            "right",
            &t.measured.right,
            t.model.as_ref().map(|s| &s.right),
        ),
    ] {
        say!(
            "  {name}: {} complete strokes, duration {} ± {} s, θ take-off {} ± {} rad, work {} ± {} J (model {} ± {} J)",
            m.count,
            cell(Some(m.mean.duration), 3),
            cell(Some(m.sd.duration), 3),
            cell(m.mean.theta_takeoff, 3),
            cell(m.sd.theta_takeoff, 3),
            cell(m.mean.work, 0),
            cell(m.sd.work, 0),
            cell(model.and_then(|s| s.mean.work), 0),
            cell(model.and_then(|s| s.sd.work), 0),
        );
    }
}

fn path_of(kinematics: &Kinematics, t: &StraightStrokes) -> BodyPath {
    BodyPath::new(&kinematics.body, &kinematics.body_velocity, t.t0, t.t1)
}

fn print_side_by_side(
    (ra, a): (&Replay, &StraightStrokes),
    (rb, b): (&Replay, &StraightStrokes),
    other: &Path,
) {
    let (Some(ka), Some(kb)) = (
        Kinematics::measured(&ra.recording),
        Kinematics::measured(&rb.recording),
    ) else {
        return;
    };
    let d = differences((a, &path_of(&ka, a)), (b, &path_of(&kb, b)));
    say!(
        "side by side: A straight {}, B straight {} of {} (B minus A)",
        a.index,
        b.index,
        other.display()
    );
    let row = |label: &str, x: Option<f64>, y: Option<f64>, diff: Option<f64>, dec: usize| {
        say!(
            "  {label:<26}{:>10} {:>10} {:>+10}",
            cell(x, dec),
            cell(y, dec),
            diff.map_or_else(|| "–".into(), |v| format!("{v:+.dec$}"))
        );
    };
    say!("  {:<26}{:>10} {:>10} {:>10}", "", "A", "B", "B − A");
    for (label, x, y, diff, decimals) in d.rows() {
        row(&label, x, y, diff, decimals);
    }
    if d.extrapolated > 0.0 {
        say!(
            "    B ends {:.2} m short: its time covers those at its end speed",
            d.extrapolated
        );
    }
    let pairs = skater::strokes::side_by_side::paired_strokes(a, b);
    let duration = |s: &Stroke| s.figures.duration;
    for (k, (x, y)) in pairs.iter().enumerate() {
        say!(
            "  stroke {k}: {} {:.2} s / {} {:.2} s",
            x.side.name(),
            duration(x),
            y.side.name(),
            duration(y)
        );
    }
}
