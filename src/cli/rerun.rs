//! `skater rerun` (a session to a Rerun viewer or `.rrd`) and `skater listen` (measured
//! tracks streamed in by Rerun SDKs, recorded into MCAP as they arrive).

use super::Failure;
use super::recording::open;
use anyhow::anyhow;
use clap::Args;
use skater::recording::SessionMeta;
use skater::replay::Replay;
use skater::rerun::export::{Sink, export};
use skater::rerun::ingest::{Decoder, Listener, Recorder};
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Log a session and its model runs to Rerun: an .rrd file, a running viewer, or a new one.
#[derive(Args)]
pub struct RerunArgs {
    recording: PathBuf,
    #[command(flatten)]
    body: super::body::BodyArgs,
    /// Write an .rrd file.
    #[arg(long, conflicts_with_all = ["connect", "spawn"])]
    save: Option<PathBuf>,
    /// Stream to a viewer or server, e.g. rerun+http://127.0.0.1:9876/proxy.
    #[arg(long, conflicts_with = "spawn")]
    connect: Option<String>,
    /// Start a `rerun` viewer (from PATH) and stream to it.
    #[arg(long)]
    spawn: bool,
}

impl super::paths::Files for RerunArgs {
    fn inputs(&self) -> Vec<&std::path::Path> {
        vec![self.recording.as_path()]
    }

    fn outputs(&self) -> Vec<&std::path::Path> {
        super::paths::given(&[&self.save])
    }
}

pub fn rerun(args: RerunArgs) -> Result<(), Failure> {
    let sink = match (args.save, args.connect, args.spawn) {
        (Some(path), _, _) => Sink::Save(path),
        (_, Some(url), _) => Sink::Connect(url),
        (_, _, true) => Sink::Spawn,
        _ => {
            return Err(Failure::input(anyhow!(
                "say where to: --save OUT.rrd, --connect URL or --spawn"
            )));
        }
    };
    let (rec, _body) = args.body.apply(open(&args.recording)?)?;
    let replay = Replay::new(rec);
    let logged = export(&replay, &sink).map_err(Failure::other)?;
    say!(
        "logged {} entities, {} rows{}",
        logged.entities.len(),
        logged.rows,
        if logged.wall_clock {
            ", with the wall-clock timeline"
        } else {
            " (no session date: no wall-clock timeline)"
        }
    );
    if let Sink::Save(path) = sink {
        say!("wrote {}", path.display());
    }
    Ok(())
}

/// Receive measured tracks from Rerun SDKs (rr.connect_grpc) and record them into MCAP.
#[derive(Args)]
pub struct ListenArgs {
    /// Address to listen on (port 0: any free port).
    #[arg(default_value = "127.0.0.1:9876")]
    addr: SocketAddr,
    /// The MCAP recording to write (must not exist yet).
    #[arg(long)]
    record: PathBuf,
    /// Stop after this many seconds without any message (counted from the start) [s].
    #[arg(long, value_parser = idle_seconds)]
    idle: Option<Duration>,
    /// The skater's mass, for the recording's metadata [kg] (0: not known).
    #[arg(long, default_value_t = 0.0, value_parser = mass_or_unknown)]
    mass: f64,
}

impl super::paths::Files for ListenArgs {
    fn inputs(&self) -> Vec<&std::path::Path> {
        Vec::new()
    }

    fn outputs(&self) -> Vec<&std::path::Path> {
        vec![self.record.as_path()]
    }
}

pub fn listen(args: ListenArgs) -> Result<(), Failure> {
    let meta = SessionMeta {
        mass: args.mass,
        setup: "streamed in through Rerun".into(),
        max_gap: 0.1,
        ..Default::default()
    };
    // The port first: a busy one leaves no record file behind.
    let listener = Listener::start(args.addr).map_err(Failure::input)?;
    let mut recorder = Recorder::create(&args.record, &meta).map_err(Failure::other)?;
    let stop = Arc::new(AtomicBool::new(false));
    listener.stop_on_signal(stop.clone());
    say!("listening on {}", listener.url());
    let mut decoder = Decoder::default();
    let mut samples = Vec::new();
    let mut before_keyframe = 0;
    // Idle time counts from the start and from the last message of any kind.
    let mut last_message = Instant::now();
    let idle = args.idle;
    let result: anyhow::Result<()> = (|| {
        while !stop.load(Ordering::Relaxed) {
            if let Some(msg) = listener.next(Duration::from_millis(50))? {
                last_message = Instant::now();
                if let Err(e) = decoder.message(&msg, &mut samples) {
                    eprintln!("warning: a message could not be decoded: {e}");
                }
            }
            recorder.append(&samples)?;
            samples.clear();
            before_keyframe += recorder.append_video(&std::mem::take(&mut decoder.frames))?;
            if idle.is_some_and(|idle| last_message.elapsed() >= idle) {
                break;
            }
        }
        Ok(())
    })();
    // After a failed write (a full disk) the file keeps what was flushed; the first error
    // is the one to name.
    let finished = recorder.finish();
    say_ignored(&decoder);
    let (kept, _) = skater::recording::store::load(&args.record).unwrap_or_default();
    let mut total = 0;
    for (stream, track) in kept.streams() {
        say!("  {}: {} samples", stream.path(), track.times().len());
        total += track.times().len();
    }
    for video in &kept.videos {
        say!("  video/{}: {} frames", video.camera, video.frames.len());
    }
    if before_keyframe > 0 {
        say!(
            "ignored {before_keyframe} video frames before their camera's first keyframe (nothing decodes them)"
        );
    }
    say!(
        "recorded {total} samples into {}{}",
        args.record.display(),
        if result.is_err() || finished.is_err() {
            " (up to the failure below)"
        } else {
            ""
        }
    );
    result.map_err(Failure::other)?;
    finished.map_err(Failure::other)?;
    Ok(())
}

/// What the listener received and did not record, by entity and reason.
fn say_ignored(decoder: &Decoder) {
    for (entity, rows) in &decoder.unknown {
        say!("ignored {entity}: {rows} rows (not an input path)");
    }
    for ((entity, why), rows) in &decoder.ignored {
        say!("ignored {entity}: {rows} rows {why}");
    }
    if decoder.invalid > 0 {
        say!(
            "ignored {} samples with a time before the start or beyond what a recording holds, or a value that is not finite",
            decoder.invalid
        );
    }
}

/// `--idle`: a positive, finite number of seconds, at most a day.
fn idle_seconds(text: &str) -> Result<Duration, String> {
    let seconds: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a number of seconds"))?;
    if !(seconds > 0.0 && seconds <= 86_400.0) {
        return Err(format!(
            "{seconds} s: give a positive time of at most a day (86400 s)"
        ));
    }
    Ok(Duration::from_secs_f64(seconds))
}

/// `--mass`: 0 (not known) or a positive, finite mass of at most 500 kg.
fn mass_or_unknown(text: &str) -> Result<f64, String> {
    let mass: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a mass in kg"))?;
    if !(0.0..=500.0).contains(&mass) {
        return Err(format!(
            "{mass} kg: give 0 (not known) or a mass of at most 500 kg"
        ));
    }
    Ok(mass)
}
