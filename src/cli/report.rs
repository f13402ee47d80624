//! `skater report`: one self-contained HTML page of a session to send (no network, prints
//! to PDF from a browser).

use super::Failure;
use super::recording::open;
use anyhow::{Context, anyhow};
use clap::Args;
use skater::files::write_atomic;
use skater::replay::Replay;
use std::path::PathBuf;

/// Write a self-contained HTML report of a session: strokes, plots, constants, audit.
#[derive(Args)]
pub struct ReportArgs {
    #[arg(required_unless_present = "season", conflicts_with = "season")]
    recording: Option<PathBuf>,
    /// A season table of `skater batch` (Parquet or CSV) in place of a recording: the
    /// trends of speed, stroke figures and fitted constants per athlete.
    #[arg(long, value_name = "TABLE")]
    season: Option<PathBuf>,
    /// The HTML file to write.
    #[arg(long)]
    out: PathBuf,
    /// Only this straight (numbered from 1, as `skater info` lists them); default: every
    /// straight.
    #[arg(long)]
    straight: Option<usize>,
    /// Leave out the pictures of the 3D view at each take-off (no renderer needed).
    #[arg(long)]
    no_pictures: bool,
    /// The camera whose frame is beside each picture (default: the recording's first).
    #[arg(long, value_name = "NAME")]
    camera: Option<String>,
    #[command(flatten)]
    body: super::body::BodyArgs,
}

impl super::paths::Files for ReportArgs {
    fn inputs(&self) -> Vec<&std::path::Path> {
        self.recording
            .iter()
            .chain(&self.season)
            .map(PathBuf::as_path)
            .collect()
    }

    fn outputs(&self) -> Vec<&std::path::Path> {
        vec![self.out.as_path()]
    }
}

/// Size of a picture of the 3D view in the report [px].
#[cfg(feature = "render")]
const PICTURE: [u32; 2] = [600, 375];

pub fn report(args: ReportArgs) -> Result<(), Failure> {
    let Some(recording) = &args.recording else {
        return season(&args);
    };
    let (rec, _body) = args.body.apply(open(recording)?)?;
    let replay = Replay::new(rec);
    if replay.straights.is_empty() {
        return Err(Failure::input(anyhow!(
            "{}: no straights found to report on",
            recording.display()
        )));
    }
    let only = (args.straight)
        .map(|n| super::straight_index("--straight", n, replay.straights.len()))
        .transpose()?;
    if let Some(camera) = &args.camera
        && !replay.recording.videos.iter().any(|v| &v.camera == camera)
    {
        let rec = &replay.recording;
        return Err(super::video::no_such_camera("--camera: ", camera, rec));
    }
    let mut pictures = pictures(&replay, args.no_pictures, args.camera.as_deref())?;
    let page = skater::report::html(&replay, recording, only, None, &mut *pictures);
    write_page(&args, &page)?;
    say!(
        "wrote {} ({} straight{}, {:.1} MB)",
        args.out.display(),
        only.map_or(replay.straights.len(), |_| 1),
        if only.is_none() && replay.straights.len() != 1 {
            "s"
        } else {
            ""
        },
        page.len() as f64 / 1e6
    );
    Ok(())
}

fn write_page(args: &ReportArgs, page: &str) -> Result<(), Failure> {
    write_atomic(&args.out, |w| w.write_all(page.as_bytes()))
        .with_context(|| format!("cannot write {}", args.out.display()))
        .map_err(Failure::other)
}

/// The season page of a batch table.
fn season(args: &ReportArgs) -> Result<(), Failure> {
    let path = args
        .season
        .as_ref()
        .expect("clap requires a recording or --season");
    let rows = skater::batch::read_season(path).map_err(|e| Failure::input(anyhow!(e)))?;
    if !rows
        .iter()
        .any(|r| r.contains_key("straight") && r.contains_key("mean_speed"))
    {
        return Err(Failure::input(anyhow!(
            "{}: not a season table of `skater batch` (no straight and mean_speed columns)",
            path.display()
        )));
    }
    let page = skater::report::season_html(&rows, path);
    write_page(args, &page)?;
    say!(
        "wrote {} ({} rows of {})",
        args.out.display(),
        rows.len(),
        path.display()
    );
    Ok(())
}

/// What draws the 3D view at a time (with `camera`'s frame beside it, the first camera's
/// where `None`, where the recording has video): the off-screen renderer, or nothing.
fn pictures<'a>(
    replay: &'a Replay,
    none: bool,
    camera: Option<&str>,
) -> Result<Box<skater::report::Picture<'a>>, Failure> {
    #[cfg(feature = "render")]
    if !none {
        let mut pictures = skater::render::video::ReportPictures::new(replay, PICTURE, camera)
            .map_err(Failure::other)?;
        return Ok(Box::new(move |t| pictures.png_at(t)));
    }
    let _ = (replay, none, camera);
    Ok(Box::new(|_| None))
}
