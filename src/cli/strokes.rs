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
    #[command(flatten)]
    body: super::body::BodyArgs,
    /// Only this straight (numbered from 1, as `skater info` lists them); default: every
    /// straight.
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
    /// The straight of `--against` (numbered from 1; default: the one of `--straight`, else
    /// the first).
    #[arg(long)]
    against_straight: Option<usize>,
}

impl super::paths::Files for StrokesArgs {
    fn inputs(&self) -> Vec<&std::path::Path> {
        let mut inputs = vec![self.recording.as_path()];
        inputs.extend(self.against.as_deref());
        inputs
    }

    fn outputs(&self) -> Vec<&std::path::Path> {
        #[cfg(feature = "app")]
        let png = &self.png;
        #[cfg(not(feature = "app"))]
        let png = &None;
        super::paths::given(&[&self.csv, &self.json, png])
    }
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

/// The stroke table of the straight at `k` (an index checked by [`super::straight_index`]).
fn table(replay: &Replay, k: usize, how: Option<Segmentation>) -> Result<StraightStrokes, Failure> {
    replay
        .stroke_table(k, how)
        .ok_or_else(|| {
            Failure::input(anyhow!(skater::numbering::out_of_range(
                "straight",
                skater::numbering::number(k),
                replay.straights.len()
            )))
        })?
        .with_context(|| format!("straight {}", skater::numbering::number(k)))
        .map_err(Failure::input)
}

pub fn strokes(args: StrokesArgs) -> Result<(), Failure> {
    let how = args.segmentation.map(Segmentation::from);
    let (rec, _body) = args.body.apply(open(&args.recording)?)?;
    let replay = Replay::new(rec);
    let straight = (args.straight)
        .map(|n| super::straight_index("--straight", n, replay.straights.len()))
        .transpose()?;
    let indices: Vec<usize> = match straight {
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
        let k = straight.unwrap_or(0);
        let m = match args.against_straight {
            Some(n) => super::straight_index("--against-straight", n, other.straights.len())?,
            None => k,
        };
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
        let written = skater::provenance::Written::new(
            &file,
            &args.recording,
            skater::provenance::STROKES_UNITS,
        );
        let json = written.to_json().map_err(Failure::other)?;
        write(path, &json)?;
    }
    Ok(())
}

/// Size of an overlay picture [px].
#[cfg(feature = "app")]
const PICTURE: [u32; 2] = [1200, 700];

/// Each table's overlays of every quantity as PNGs in `dir` (made if missing, in an
/// existing folder), all written before any is put in place.
#[cfg(feature = "app")]
fn write_pictures(replay: &Replay, tables: &[StraightStrokes], dir: &Path) -> Result<(), Failure> {
    use skater::strokes::normalised::{Quantity, overlay};
    let staged = skater::files::StagedDir::new(dir)
        .with_context(|| format!("cannot write into {}", dir.display()))
        .map_err(Failure::other)?;
    let mut offscreen =
        skater::render::Offscreen::new(PICTURE[0], PICTURE[1]).map_err(Failure::other)?;
    let measured = Kinematics::measured(&replay.recording);
    let mut written = Vec::new();
    for table in tables {
        let straight = &replay.straights[table.index];
        let (plan, run) = (straight.plan.as_ref().ok(), straight.run.as_ref().ok());
        for quantity in Quantity::ALL {
            let drawn = overlay(quantity, table, measured.as_ref(), run, plan);
            let title = format!(
                "straight {}: {} over each complete stroke; measured solid, model dashed; thick: mean, thin: ±SD and each stroke",
                skater::numbering::number(table.index),
                quantity.label()
            );
            let picture = skater::app::stroke_curves::picture(&mut offscreen, &drawn, &title)
                .map_err(Failure::other)?;
            let name = format!(
                "straight{}-{}.png",
                skater::numbering::number(table.index),
                quantity.key()
            );
            skater::render::export::save_png(&picture, &staged.path(&name))
                .with_context(|| format!("cannot write {}", dir.join(&name).display()))
                .map_err(Failure::other)?;
            written.push(dir.join(name));
        }
    }
    staged
        .commit()
        .with_context(|| format!("cannot write into {}", dir.display()))
        .map_err(Failure::other)?;
    for path in written {
        say!("wrote {}", path.display());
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

/// The figures the terminal table shows, as indices into [`Figures::READINGS`]: duration,
/// glide, push-off, both skates on the ice, push-off angle, mean skate force, work, end speed.
const TABLE_FIGURES: [usize; 8] = [0, 2, 3, 4, 1, 5, 8, 9];

fn print_table(t: &StraightStrokes) {
    use skater::numbering::number;
    use skater::strokes::Figures;
    say!(
        "straight {} ({:.2}–{:.2} s), strokes from {}; model in brackets; * incomplete (cut by the straight's ends, not in the means)",
        number(t.index),
        t.t0,
        t.t1,
        t.segmentation.description()
    );
    let readings = TABLE_FIGURES.map(|f| Figures::READINGS[f]);
    let widths = readings.map(|r| r.heading().chars().count().max(15));
    let mut header = format!("{:>6} {:<5} {:>9}", "stroke", "side", "start [s]");
    for (r, w) in readings.iter().zip(widths) {
        header += &format!(" {:>w$}", r.heading());
    }
    say!("{header}");
    for (k, row) in t.strokes.iter().enumerate() {
        let (m, model) = (&row.measured, row.model.as_ref().map(|s| &s.figures));
        let (values, model_values) = (m.figures.values(), model.map(|f| f.values()));
        let mut line = format!(
            "{:>6} {:<5} {:>9.2}",
            format!("{}{}", number(k), if m.complete { "" } else { "*" }),
            m.side.name(),
            m.start
        );
        for ((&f, r), w) in TABLE_FIGURES.iter().zip(&readings).zip(widths) {
            let cell = match model_values {
                // Double stance is measured only: the model has one skate on the ice.
                Some(mv) if f != 4 => format!("{} ({})", r.format(values[f]), r.format(mv[f])),
                _ => r.format(values[f]),
            };
            line += &format!(" {cell:>w$}");
        }
        say!("{line}");
    }
    let [duration, angle, work] = [0, 1, 8].map(|f| Figures::READINGS[f]);
    for (name, m, model) in [
        ("left", &t.measured.left, t.model.as_ref().map(|s| &s.left)),
        (
            "right",
            &t.measured.right,
            t.model.as_ref().map(|s| &s.right),
        ),
    ] {
        say!(
            "  {name}: {} complete strokes, duration {} ± {} s, push-off angle {} ± {}°, work {} ± {} J (model {} ± {} J)",
            m.count,
            duration.format(Some(m.mean.duration)),
            duration.format(Some(m.sd.duration)),
            angle.format(m.mean.theta_takeoff),
            angle.format(m.sd.theta_takeoff),
            work.format(m.mean.work),
            work.format(m.sd.work),
            work.format(model.and_then(|s| s.mean.work)),
            work.format(model.and_then(|s| s.sd.work)),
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
        skater::numbering::number(a.index),
        skater::numbering::number(b.index),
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
            "  stroke {}: {} {:.2} s / {} {:.2} s",
            k + 1,
            x.side.name(),
            duration(x),
            y.side.name(),
            duration(y)
        );
    }
}
