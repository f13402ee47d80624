//! `skater render`: off-screen frames, numbered PNG sequences and GIFs of a recording.

use super::Failure;
use super::recording::open;
use anyhow::{Context, anyhow};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use skater::files::StagedDir;
use skater::render::Offscreen;
use skater::render::export::{save_gif, save_png};
use skater::render::video::{beside_view, picture_image};
use skater::replay::Replay;
use skater::scene::camera::CameraMode;
use skater::scene::{Scene, ViewOptions};
use skater::video::{ClipDecoder, Picture, frame_period, frame_shown_at, shown_until};
use std::path::PathBuf;

/// Render a recording off-screen: one frame (--time), a sequence (--frames) or a GIF.
#[derive(Args)]
pub struct RenderArgs {
    recording: PathBuf,
    /// Time of a single frame [s].
    #[arg(long, conflicts_with = "frames", allow_negative_numbers = true)]
    time: Option<f64>,
    /// Frames START:END:STEP [s], written as DIR/frame_00000.png … (with --out DIR) and/or a GIF.
    #[arg(long, value_name = "START:END:STEP")]
    frames: Option<String>,
    /// Output PNG for --time, output directory for --frames.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Animated GIF of the --frames.
    #[arg(long, requires = "frames")]
    gif: Option<PathBuf>,
    /// Image size WIDTHxHEIGHT in pixels.
    #[arg(long, default_value = "1280x720")]
    size: String,
    #[arg(long, value_enum, default_value_t = CameraArg::Follow)]
    camera: CameraArg,
    /// Seconds of track shown behind the skater.
    #[arg(long, default_value_t = 3.0)]
    trail: f64,
    /// Smooth the triangles' edges with 4× MSAA (lines are smooth without it).
    #[arg(long)]
    msaa: bool,
    /// Show the tracks of the whole straight instead of a trail.
    #[arg(long)]
    whole_straight: bool,
    /// Also draw the leg force.
    #[arg(long)]
    leg_force: bool,
    /// The clip of this camera (`skater video --list`): its frame shown at each time, at
    /// the clip's own resolution, or beside the 3D view with --layout side-by-side.
    #[arg(long, value_name = "CAMERA")]
    video: Option<String>,
    /// With --video: the frame alone, or the frame (scaled to --size's height) left of the
    /// 3D view.
    #[arg(long, value_enum, default_value_t = Layout::Video, requires = "video")]
    layout: Layout,
}

#[derive(Clone, Copy, PartialEq, clap::ValueEnum)]
enum Layout {
    Video,
    SideBySide,
}

/// A clip and its decoder, for the frames of a render.
struct Clip {
    video: skater::recording::video::Video,
    decoder: ClipDecoder,
}

impl Clip {
    /// The clip of `camera` in the recording, or one line naming the cameras it has.
    fn of(rec: &skater::recording::Recording, camera: &str) -> Result<Self, Failure> {
        let video = (rec.videos.iter().find(|v| v.camera == camera))
            .ok_or_else(|| super::video::no_such_camera("--video: ", camera, rec))?;
        // A sequence renders in time order: a small cache is enough.
        let decoder = ClipDecoder::new(64 << 20).map_err(Failure::other)?;
        Ok(Self {
            video: video.clone(),
            decoder,
        })
    }

    /// The picture shown at `t`, `None` outside the clip.
    fn at(&mut self, t: f64) -> Result<Option<Picture>, Failure> {
        let Some(k) = frame_shown_at(&self.video, t) else {
            return Ok(None);
        };
        self.decoder
            .picture(&self.video, k)
            .map(Some)
            .map_err(|e| Failure::input(anyhow!("--video {}: {e}", self.video.camera)))
    }

    /// Refuses times outside the clip, for frames of the clip alone.
    fn check_covers(&self, times: &[f64]) -> Result<(), Failure> {
        let v = &self.video;
        let first = v.frames[0].t;
        let end = shown_until(v, frame_period(v)).unwrap_or(first);
        match times.iter().find(|t| frame_shown_at(v, **t).is_none()) {
            Some(t) => Err(Failure::input(anyhow!(
                "--video {}: no frame at {t} s; the clip runs from {first:.3} to {end:.3} s (--layout side-by-side shows the 3D view alone there)",
                v.camera
            ))),
            None => Ok(()),
        }
    }
}

impl super::paths::Files for RenderArgs {
    fn inputs(&self) -> Vec<&std::path::Path> {
        vec![self.recording.as_path()]
    }

    fn outputs(&self) -> Vec<&std::path::Path> {
        super::paths::given(&[&self.out, &self.gif])
    }
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum CameraArg {
    Follow,
    Top,
    Side,
    Orbit,
}

fn parse_size(text: &str) -> Option<(u32, u32)> {
    let (w, h) = text.split_once(['x', 'X'])?;
    let (w, h) = (w.trim().parse().ok()?, h.trim().parse().ok()?);
    ((16..=8192).contains(&w) && (16..=8192).contains(&h)).then_some((w, h))
}

fn parse_frames(text: &str) -> Option<Vec<f64>> {
    let parts: Vec<f64> = text
        .split(':')
        .map(|p| p.trim().parse().ok())
        .collect::<Option<_>>()?;
    let [start, end, step] = parts[..] else {
        return None;
    };
    if !(start.is_finite() && end.is_finite() && step.is_finite() && step > 0.0 && end >= start) {
        return None;
    }
    // Counted in floating point first: a huge range saturates the integer count.
    let count = ((end - start) / step + 1e-9).floor() + 1.0;
    if !(count.is_finite() && count <= 10_000.0) {
        return None;
    }
    Some(
        (0..count as usize)
            .map(|k| start + k as f64 * step)
            .collect(),
    )
}

/// The times asked for: --time's one, or --frames' sequence.
fn requested_times(args: &RenderArgs) -> Result<Vec<f64>, Failure> {
    Ok(match (&args.time, &args.frames) {
        (Some(t), None) if t.is_finite() => vec![*t],
        (None, Some(f)) => parse_frames(f).ok_or_else(|| Failure::input(anyhow!("--frames: expected START:END:STEP with STEP > 0, END ≥ START and at most 10000 frames, got `{f}`")))?,
        _ => return Err(Failure::input(anyhow!("give --time T for one frame or --frames START:END:STEP"))),
    })
}

/// Refuses times outside the recording, with its range.
fn check_inside(
    args: &RenderArgs,
    rec: &skater::recording::Recording,
    times: &[f64],
) -> Result<(), Failure> {
    let (first, last) = rec.time_range().ok_or_else(|| {
        Failure::input(anyhow!(
            "{}: the recording has no samples to render",
            args.recording.display()
        ))
    })?;
    match (times.iter()).find(|t| **t < first - 1e-9 || **t > last + 1e-9) {
        Some(t) => {
            let what = if args.time.is_some() {
                "--time"
            } else {
                "--frames"
            };
            Err(Failure::input(anyhow!(
                "{what}: {t} s is outside the recording, which runs from {first:.2} to {last:.2} s"
            )))
        }
        None => Ok(()),
    }
}

/// What draws each frame: the 3D view, the clip's frame, or both side by side.
struct Painter {
    offscreen: Option<Offscreen>,
    clip: Option<Clip>,
}

impl Painter {
    fn frame(
        &mut self,
        replay: &Replay,
        view: &ViewOptions,
        t: f64,
    ) -> Result<image::RgbaImage, Failure> {
        let view_frame = match &mut self.offscreen {
            Some(o) => Some(
                o.render(&Scene::build(replay, t, view))
                    .map_err(Failure::other)?,
            ),
            None => None,
        };
        Ok(match (&mut self.clip, view_frame) {
            (Some(clip), Some(view)) => beside_view(&clip.video, &mut clip.decoder, t, &view)
                .map_err(|e| Failure::input(anyhow!("--video {}: {e}", clip.video.camera)))?,
            (Some(clip), None) => match clip.at(t)? {
                Some(picture) => picture_image(&picture),
                None => return Err(Failure::input(anyhow!("--video: no frame at {t} s"))),
            },
            (None, Some(view)) => view,
            (None, None) => return Err(Failure::other(anyhow!("nothing to render"))),
        })
    }

    /// What was written, in one line.
    fn say_done(&self, frames: usize, (width, height): (u32, u32)) {
        match (&self.offscreen, &self.clip) {
            (Some(o), clip) => say!(
                "rendered {frames} frame(s) of {width}×{height} on {} ({}× MSAA){}",
                o.gpu.describe(),
                o.sample_count(),
                if clip.is_some() {
                    ", the video frame beside it"
                } else {
                    ""
                }
            ),
            (None, Some(c)) => say!(
                "wrote {frames} frame(s) of camera {} ({}×{})",
                c.video.camera,
                c.video.width,
                c.video.height
            ),
            (None, None) => {}
        }
    }
}

pub fn render(args: RenderArgs) -> Result<(), Failure> {
    let (width, height) = parse_size(&args.size).ok_or_else(|| {
        Failure::input(anyhow!(
            "--size: expected WIDTHxHEIGHT between 16 and 8192, got `{}`",
            args.size
        ))
    })?;
    if !(args.trail.is_finite() && args.trail > 0.0) {
        return Err(Failure::input(anyhow!(
            "--trail: must be a positive number of seconds"
        )));
    }
    let times = requested_times(&args)?;
    if args.out.is_none() && args.gif.is_none() {
        return Err(Failure::input(anyhow!(
            "--out: where to write the frame(s)"
        )));
    }
    let replay = Replay::new(open(&args.recording)?);
    check_inside(&args, &replay.recording, &times)?;
    for (k, s) in replay.straights.iter().enumerate() {
        if let Err(e) = &s.run {
            eprintln!(
                "warning: straight {}: no model run ({e}); showing the measurement only",
                skater::numbering::number(k)
            );
        }
    }
    let view = ViewOptions {
        camera: match args.camera {
            CameraArg::Follow => CameraMode::Follow,
            CameraArg::Top => CameraMode::Top,
            CameraArg::Side => CameraMode::Side,
            CameraArg::Orbit => CameraMode::Orbit,
        },
        trail: (!args.whole_straight).then_some(args.trail),
        leg_force: args.leg_force,
        ..ViewOptions::default()
    };
    let clip = (args.video.as_deref())
        .map(|camera| Clip::of(&replay.recording, camera))
        .transpose()?;
    let video_alone = clip.is_some() && args.layout == Layout::Video;
    if let (Some(clip), true) = (&clip, video_alone) {
        clip.check_covers(&times)?;
    }
    // The frame alone needs no 3D view.
    let offscreen = match video_alone {
        true => None,
        false => Some(Offscreen::with_msaa(width, height, args.msaa).map_err(Failure::other)?),
    };
    let mut painter = Painter { offscreen, clip };
    let single = args.time.is_some();
    // Frames go into a hidden folder first and move into place when all are written.
    let staged = match (single, &args.out) {
        (false, Some(dir)) => Some(
            StagedDir::new(dir)
                .with_context(|| format!("cannot write into {}", dir.display()))
                .map_err(Failure::other)?,
        ),
        _ => None,
    };
    let progress = ProgressBar::new(times.len() as u64);
    progress.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} frames, {eta} left")
            .expect("valid template"),
    );
    if single {
        progress.finish_and_clear();
    }
    let mut frames = Vec::new();
    for (k, &t) in times.iter().enumerate() {
        let frame = painter.frame(&replay, &view, t)?;
        if let Some(out) = &args.out {
            let name = format!("frame_{k:05}.png");
            let path = match &staged {
                Some(dir) => dir.path(&name),
                None => out.clone(),
            };
            save_png(&frame, &path)
                .with_context(|| format!("cannot write {}", out.join(&name).display()))
                .map_err(Failure::other)?;
        }
        if args.gif.is_some() {
            frames.push(frame);
        }
        progress.inc(1);
    }
    if let Some(gif) = &args.gif {
        // Real time: one frame per STEP seconds.
        let fps = times
            .get(1)
            .map_or(10, |b| (1.0 / (b - times[0])).round() as u32);
        save_gif(frames, fps.clamp(1, 50), gif)
            .with_context(|| format!("cannot write {}", gif.display()))
            .map_err(Failure::other)?;
    }
    if let (Some(dir), Some(out)) = (staged, &args.out) {
        dir.commit()
            .with_context(|| format!("cannot write into {}", out.display()))
            .map_err(Failure::other)?;
    }
    progress.finish_and_clear();
    painter.say_done(times.len(), (width, height));
    Ok(())
}
