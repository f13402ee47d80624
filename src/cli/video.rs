//! `skater video`: camera clips in a recording, on the session clock.

use super::Failure;
use super::recording::open;
use anyhow::anyhow;
use clap::Args;
use skater::recording::Recording;
use skater::recording::import::mp4::read_clip;
use skater::recording::store::save;
use skater::recording::video::{Video, is_camera_name};
use skater::video::decode::{mean_luma, motion_energy};
use skater::video::frame_period;
use skater::video::sync::{find_flash, find_rhythm};
use std::path::PathBuf;

/// Add, list, re-sync or remove the video clips of a recording (MP4/MOV with H.264; stored
/// as `/video/<camera>`, `foxglove.CompressedVideo`, one message per frame at its session
/// time). The recording is rewritten atomically; a clip that cannot be read leaves it as it
/// was.
#[derive(Args)]
pub struct VideoArgs {
    recording: PathBuf,
    /// A clip to add (MP4 or MOV, H.264 without B-frames).
    #[arg(long, value_name = "CLIP", requires = "camera", conflicts_with_all = ["list", "remove"])]
    add: Option<PathBuf>,
    /// The camera's name for --add (letters, digits, `-` and `_`).
    #[arg(long)]
    camera: Option<String>,
    /// With --add: the session time of the clip's first frame [s]. Alone: NAME=S re-syncs a
    /// clip already stored.
    #[arg(long, allow_negative_numbers = true)]
    offset: Option<String>,
    /// Set the offset automatically: `flash` puts the clip's first bright frame (a flash,
    /// a light switched on) at --flash-at; `strokes` matches the clip's motion (its
    /// frame-to-frame change) to how fast the skate forces change (needs both force
    /// skates). With --add, or with --camera for a stored clip.
    #[arg(long, value_enum, conflicts_with = "offset")]
    sync: Option<SyncArg>,
    /// With --sync flash: the session time of the flash [s] (default: the recording's first
    /// sample, where a lab's trigger fires its light).
    #[arg(long, requires = "sync", allow_negative_numbers = true)]
    flash_at: Option<f64>,
    /// With --sync strokes: the clip's start is about here [s] (within 0.45 s, less than half
    /// a stroke): the rhythm finds the frame. Without it the whole recording is searched,
    /// where strokes alike match a stroke early or late nearly as well.
    #[arg(long, requires = "sync", allow_negative_numbers = true)]
    near: Option<f64>,
    /// List the clips: camera, frames, rate, size, offset and how it was set.
    #[arg(long)]
    list: bool,
    /// Remove the clip of this camera.
    #[arg(long, value_name = "CAMERA")]
    remove: Option<String>,
}

impl super::paths::Files for VideoArgs {
    fn inputs(&self) -> Vec<&std::path::Path> {
        let mut inputs = vec![self.recording.as_path()];
        inputs.extend(self.add.as_deref());
        inputs
    }

    fn outputs(&self) -> Vec<&std::path::Path> {
        Vec::new()
    }
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum SyncArg {
    Flash,
    Strokes,
}

/// How a clip's offset is set.
enum Sync {
    Offset(f64),
    /// At the flash, which happened at this session time (`None`: the recording's start).
    Flash(Option<f64>),
    /// Where the clip's motion matches the skate forces' change (near this start, where
    /// given).
    Strokes(Option<f64>),
}

/// What the command changes.
enum Change {
    Add(PathBuf, String, Sync),
    Resync(String, Sync),
    Remove(String),
}

fn seconds(text: &str, what: &str) -> Result<f64, Failure> {
    text.trim()
        .parse::<f64>()
        .ok()
        .filter(|s| s.is_finite() && s.abs() <= 1e6)
        .ok_or_else(|| Failure::input(anyhow!("{what}: `{text}` is not a time in seconds")))
}

fn camera_name(name: &str) -> Result<String, Failure> {
    is_camera_name(name)
        .then(|| name.to_owned())
        .ok_or_else(|| {
            Failure::input(anyhow!(
                "--camera `{name}`: letters, digits, `-` and `_` only (at most 64)"
            ))
        })
}

fn change(args: &VideoArgs) -> Result<Option<Change>, Failure> {
    if let Some(t) = args.flash_at.filter(|t| !t.is_finite()) {
        return Err(Failure::input(anyhow!("--flash-at: `{t}` is not a time")));
    }
    if let Some(t) = args.near.filter(|t| !t.is_finite()) {
        return Err(Failure::input(anyhow!("--near: `{t}` is not a time")));
    }
    let flash = args.sync.map(|sync| match sync {
        SyncArg::Flash => Sync::Flash(args.flash_at),
        SyncArg::Strokes => Sync::Strokes(args.near),
    });
    Ok(match (&args.add, &args.remove, &args.offset) {
        (Some(clip), _, offset) => {
            let camera = camera_name(args.camera.as_deref().unwrap_or_default())?;
            let sync = match (flash, offset) {
                (Some(flash), _) => flash,
                (None, Some(o)) => Sync::Offset(seconds(o, "--offset")?),
                (None, None) => Sync::Offset(0.0),
            };
            Some(Change::Add(clip.clone(), camera, sync))
        }
        (None, Some(_), Some(_)) => {
            return Err(Failure::input(anyhow!(
                "--remove and --offset: one at a time"
            )));
        }
        (None, Some(camera), None) => Some(Change::Remove(camera.clone())),
        (None, None, Some(spec)) => {
            let (camera, s) = spec.split_once('=').ok_or_else(|| {
                Failure::input(anyhow!(
                    "--offset without --add: CAMERA=SECONDS, got `{spec}`"
                ))
            })?;
            let offset = Sync::Offset(seconds(s, "--offset")?);
            Some(Change::Resync(camera.trim().to_owned(), offset))
        }
        (None, None, None) => match (flash, &args.camera) {
            (Some(flash), Some(camera)) => Some(Change::Resync(camera.clone(), flash)),
            (Some(_), None) => {
                return Err(Failure::input(anyhow!(
                    "--sync without --add: name the stored clip with --camera"
                )));
            }
            (None, _) => None,
        },
    })
}

/// Sets the clip's offset as `sync` says, and refuses an offset that puts none of its frames
/// inside the recording.
fn apply_sync(rec: &Recording, video: &mut Video, sync: &Sync) -> Result<(), Failure> {
    let (first, last) = rec.time_range().unwrap_or((0.0, 0.0));
    match sync {
        Sync::Offset(offset) => {
            video.set_offset(*offset);
            video.sync = "manual".into();
        }
        Sync::Flash(at) => {
            let luma = mean_luma(video)
                .map_err(|e| Failure::input(anyhow!("camera {}: {e}", video.camera)))?;
            let period = frame_period(video);
            let flash = match find_flash(&luma) {
                Some(flash) if flash.is_clear() => flash,
                found => {
                    return Err(Failure::input(anyhow!(
                        "camera {}: no clear flash in the clip ({}); give --offset instead",
                        video.camera,
                        found.map_or("it never brightens".into(), |f| f.words(period))
                    )));
                }
            };
            let at = at.unwrap_or(first);
            let since_start = video.frames[flash.frame].t - video.offset;
            video.set_offset(at - since_start);
            video.sync = format!("flash at {at} s: {}", flash.words(period));
        }
        Sync::Strokes(near) => {
            let motion = motion_energy(video)
                .map_err(|e| Failure::input(anyhow!("camera {}: {e}", video.camera)))?;
            let period = frame_period(video);
            let rhythm = match find_rhythm(video, &motion, rec, *near) {
                Some(rhythm) if rhythm.is_clear() => rhythm,
                Some(rhythm) => {
                    return Err(Failure::input(anyhow!(
                        "camera {}: the stroke rhythm does not match clearly ({}); give --near S (about where the clip starts) or --offset instead",
                        video.camera,
                        rhythm.words(period)
                    )));
                }
                None => {
                    return Err(Failure::input(anyhow!(
                        "camera {}: --sync strokes needs the forces of both skates over at least half the clip; give --offset instead",
                        video.camera
                    )));
                }
            };
            video.set_offset(rhythm.offset);
            video.sync = rhythm.words(period);
        }
    }
    let inside = (video.frames.iter()).any(|f| (first..=last).contains(&f.t));
    if !inside {
        return Err(Failure::input(anyhow!(
            "camera {}: at offset {} s none of its frames ({:.3}–{:.3} s) lies inside the recording ({first:.3}–{last:.3} s)",
            video.camera,
            video.offset,
            video.frames.first().map_or(0.0, |f| f.t),
            video.frames.last().map_or(0.0, |f| f.t)
        )));
    }
    Ok(())
}

/// The one line for a camera the recording has no clip of, naming those it has; `option`
/// (`--video: `, or empty) leads it.
pub(super) fn no_such_camera(option: &str, camera: &str, rec: &Recording) -> Failure {
    let cameras: Vec<&str> = rec.videos.iter().map(|v| v.camera.as_str()).collect();
    Failure::input(anyhow!(
        "{option}no clip of camera `{camera}` (the recording has: {})",
        if cameras.is_empty() {
            "none".into()
        } else {
            cameras.join(", ")
        }
    ))
}

pub fn video(args: VideoArgs) -> Result<(), Failure> {
    let change = change(&args)?;
    let Some(change) = change else {
        return list(&open(&args.recording)?);
    };
    let _lock = super::recording::rewrite_lock(&args.recording, true)?;
    let mut rec = open(&args.recording)?;
    let missing = |camera: &str, rec: &Recording| no_such_camera("", camera, rec);
    match change {
        Change::Add(clip, camera, sync) => {
            if rec.videos.iter().any(|v| v.camera == camera) {
                return Err(Failure::input(anyhow!(
                    "camera `{camera}` has a clip already; --remove {camera} first, or give another --camera"
                )));
            }
            let mut video = read_clip(&clip, &camera, 0.0).map_err(Failure::input)?;
            apply_sync(&rec, &mut video, &sync)?;
            say!(
                "added {} frames of {} ({}×{}, {:.2} s) as camera {camera} from {} s ({})",
                video.frames.len(),
                clip.display(),
                video.width,
                video.height,
                video.duration(),
                video.offset,
                video.sync
            );
            rec.videos.push(video);
        }
        Change::Resync(camera, sync) => {
            let Some(k) = rec.videos.iter().position(|v| v.camera == camera) else {
                return Err(missing(&camera, &rec));
            };
            let mut video = rec.videos[k].clone();
            apply_sync(&rec, &mut video, &sync)?;
            say!(
                "camera {camera} now starts at {} s ({})",
                video.offset,
                video.sync
            );
            rec.videos[k] = video;
        }
        Change::Remove(camera) => {
            let before = rec.videos.len();
            rec.videos.retain(|v| v.camera != camera);
            if rec.videos.len() == before {
                return Err(missing(&camera, &rec));
            }
            say!("removed camera {camera}");
        }
    }
    save(&rec, &args.recording).map_err(Failure::other)?;
    list(&rec)
}

fn list(rec: &skater::recording::Recording) -> Result<(), Failure> {
    if rec.videos.is_empty() {
        say!("no video");
    }
    for v in &rec.videos {
        say!("{}", words(v));
    }
    Ok(())
}

/// A clip in one line, as `--list` and `skater info` show it: camera, frames, rate, size,
/// format, times, offset and how it was set, and where it came from.
pub(super) fn words(v: &skater::recording::video::Video) -> String {
    let rate = (v.frames.len().saturating_sub(1)) as f64 / v.duration().max(1e-9);
    let keyframes = v.frames.iter().filter(|f| f.keyframe).count();
    format!(
        "{}: {} frames ({keyframes} keyframes), {rate:.2} fps, {}×{}, {} Annex B, {:.3}–{:.3} s; offset {} s ({}), from {}",
        v.camera,
        v.frames.len(),
        v.width,
        v.height,
        v.format,
        v.frames.first().map_or(0.0, |f| f.t),
        v.frames.last().map_or(0.0, |f| f.t),
        v.offset,
        v.sync,
        v.source
    )
}
