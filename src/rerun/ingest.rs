//! Rerun in: an in-process Rerun gRPC server (the one the viewer runs) that stock SDKs connect
//! to with `rr.connect_grpc("rerun+http://127.0.0.1:PORT/proxy")`, and a decoder that turns
//! the chunks they send on the documented paths into measured samples.

use super::{RerunError, TIMELINE, entity_name};
use crate::model::Side;
use crate::recording::SessionMeta;
use crate::recording::store::{StoreError, StreamWriter};
use crate::recording::{Location, StreamId, clock};
use re_log_channel::{DataSourceMessage, LogReceiver, SmartMessagePayload};
use re_sdk::external::re_grpc_server;
use re_sdk::log::{Chunk, LogMsg};
use re_sdk::time::TimeType;
use re_sdk::{ComponentIdentifier, MemoryLimit, ServerOptions};
use re_sdk_types::components::VideoCodec;
use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// One measured sample: positions x, y, z (LPM: z = 0), lean: roll, force: f_n, f_lat.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub stream: StreamId,
    pub t: f64,
    pub v: [f64; 3],
}

/// The stream that an entity path carries, if it is one of the documented input paths.
pub fn stream_of(path: &str) -> Option<StreamId> {
    let path = path.trim_start_matches('/');
    let location = |name: &str| Location::ALL.into_iter().find(|l| entity_name(*l) == name);
    let side = |name: &str| {
        [Side::Left, Side::Right]
            .into_iter()
            .find(|s| s.name() == name)
    };
    let parts: Vec<&str> = path.split('/').collect();
    match parts.as_slice() {
        ["skater", "igps", loc] => location(loc).map(StreamId::Igps),
        ["skater", "lpm", loc] => location(loc).map(StreamId::Lpm),
        ["skater", "mocap", loc] => location(loc).map(StreamId::Mocap),
        ["skater", "xsens", s] => side(s).map(StreamId::Lean),
        ["skater", "skate_force", s] => side(s).map(StreamId::Force),
        _ => None,
    }
}

/// Turns chunks into samples and keeps count of what it ignored.
#[derive(Clone, Debug, Default)]
pub struct Decoder {
    /// Entities that are not input paths, with the rows seen (listed, never fatal).
    pub unknown: BTreeMap<String, usize>,
    /// Rows of input paths that gave no sample, by entity and reason (no `time` timeline,
    /// another archetype, several points in one row).
    pub ignored: BTreeMap<(String, String), usize>,
    /// Samples dropped for a time a recording cannot hold (before the start, beyond
    /// [`crate::recording::clock::MAX_TIME`]) or a value that is not finite.
    pub invalid: usize,
    /// First timestamp seen, when `time` is a timestamp timeline: times count from it.
    epoch: Option<i64>,
    /// Video frames received on `skater/video/<camera>` since the caller last took them.
    pub frames: Vec<super::video::StreamedFrame>,
    /// The codec each video entity declared (its static `VideoStream:codec`).
    pub(super) codecs: BTreeMap<String, VideoCodec>,
}

pub(super) fn component(name: &'static str) -> ComponentIdentifier {
    ComponentIdentifier::from_static_str(name)
}

impl Decoder {
    pub(super) fn ignore(&mut self, entity: &str, why: &str, rows: usize) {
        *(self.ignored)
            .entry((entity.to_owned(), why.to_owned()))
            .or_default() += rows;
    }

    /// The times of `chunk`'s rows on the `time` timeline [s] (NaN where the SDK saturated
    /// them); `None`, with the rows counted as ignored, where it has no such timeline.
    pub(super) fn seconds_of(&mut self, chunk: &Chunk, path: &str) -> Option<Vec<f64>> {
        let Some(time) = chunk.timelines().get(&TIMELINE.into()) else {
            self.ignore(path, "without a `time` timeline", chunk.num_rows());
            return None;
        };
        let raw = time.times_raw();
        // The SDK saturates times it cannot hold (±inf, NaN, beyond ±292 years) to the ends
        // of its range: those are no times at all.
        let saturated = |ns: i64| ns == i64::MAX || ns <= i64::MIN + 1;
        // Timestamps count from the first one seen; durations from zero.
        let epoch = match time.timeline().typ() {
            TimeType::Sequence => {
                self.ignore(path, "on a sequence `time` timeline", raw.len());
                return None;
            }
            TimeType::TimestampNs => *self.epoch.get_or_insert(raw.first().copied().unwrap_or(0)),
            _ => 0,
        };
        let seconds: Vec<f64> = (raw.iter())
            .map(|&ns| match saturated(ns) {
                true => f64::NAN,
                false => (i128::from(ns) - i128::from(epoch)) as f64 * 1e-9,
            })
            .collect();
        Some(seconds)
    }

    /// Appends the samples of a log message (data chunks of recordings; blueprints are the
    /// sender's layout, not data) to `out`.
    pub fn message(&mut self, msg: &LogMsg, out: &mut Vec<Sample>) -> Result<(), RerunError> {
        if let LogMsg::ArrowMsg(store, arrow) = msg
            && store.kind() == re_sdk::StoreKind::Recording
        {
            self.chunk(&Chunk::from_arrow_msg(arrow)?, out);
        }
        Ok(())
    }

    /// Appends the samples of `chunk` to `out`.
    pub fn chunk(&mut self, chunk: &Chunk, out: &mut Vec<Sample>) {
        let path = chunk.entity_path().to_string();
        if let Some(camera) = super::video::camera_of(&path) {
            return self.video_chunk(chunk, &path, camera);
        }
        let Some(stream) = stream_of(&path) else {
            if !path.trim_start_matches('/').starts_with("__") {
                *self.unknown.entry(path).or_default() += chunk.num_rows();
            }
            return;
        };
        let Some(seconds) = self.seconds_of(chunk, &path) else {
            return;
        };
        let before = out.len();
        // One value per row: a row of several points (or more scalars than the stream has
        // values) is no sample of one place.
        let mut crowded = 0;
        match stream {
            StreamId::Igps(_) | StreamId::Lpm(_) | StreamId::Mocap(_) => {
                let points3 = chunk.iter_slices::<[f32; 3]>(component("Points3D:positions"));
                for (t, batch) in seconds.iter().zip(points3) {
                    match batch {
                        [p] => {
                            let v = [p[0], p[1], p[2]].map(f64::from);
                            out.push(Sample { stream, t: *t, v });
                        }
                        [] => {}
                        _ => crowded += 1,
                    }
                }
                let points2 = chunk.iter_slices::<[f32; 2]>(component("Points2D:positions"));
                for (t, batch) in seconds.iter().zip(points2) {
                    match batch {
                        [p] => {
                            let v = [f64::from(p[0]), f64::from(p[1]), 0.0];
                            out.push(Sample { stream, t: *t, v });
                        }
                        [] => {}
                        _ => crowded += 1,
                    }
                }
            }
            StreamId::Lean(_) | StreamId::Force(_) => {
                let width = stream.columns().len();
                let scalars = chunk.iter_slices::<f64>(component("Scalars:scalars"));
                for (t, batch) in seconds.iter().zip(scalars) {
                    match batch.len() {
                        0 => {}
                        n if n > width => crowded += 1,
                        _ => {
                            let second = batch.get(1).copied().unwrap_or(0.0);
                            let v = [batch[0], second, 0.0];
                            out.push(Sample { stream, t: *t, v });
                        }
                    }
                }
            }
        }
        if crowded > 0 {
            let what = match stream {
                StreamId::Lean(_) => "with more than one scalar (roll)",
                StreamId::Force(_) => "with more than two scalars (f_n, f_lat)",
                _ => "with several points",
            };
            self.ignore(&path, what, crowded);
        }
        let other = chunk
            .num_rows()
            .saturating_sub(out.len() - before + crowded);
        if other > 0 {
            let components: Vec<String> = (chunk.components_identifiers())
                .map(|c| c.to_string())
                .collect();
            let expected = match stream {
                StreamId::Lean(_) | StreamId::Force(_) => "Scalars",
                _ => "Points3D or Points2D positions",
            };
            let why = format!("without {expected} (has: {})", components.join(", "));
            self.ignore(&path, &why, other);
        }
        let received = out.split_off(before);
        let count = received.len();
        out.extend(
            (received.into_iter())
                .filter(|s| clock::representable(s.t) && s.v.iter().all(|x| x.is_finite())),
        );
        self.invalid += count - (out.len() - before);
    }
}

/// Longest time received samples wait before their chunk goes to disk.
pub const FLUSH_EVERY: Duration = Duration::from_millis(200);

/// Received samples appended to a new recording as they arrive; the current chunk goes to
/// disk at least every [`FLUSH_EVERY`], so that a crash loses at most that much.
pub struct Recorder {
    writer: StreamWriter,
    last_flush: Instant,
}

impl Recorder {
    /// Creates `path` (which must not exist yet).
    pub fn create(path: &Path, meta: &SessionMeta) -> Result<Self, StoreError> {
        Ok(Self {
            writer: StreamWriter::create(path, meta)?,
            last_flush: Instant::now(),
        })
    }

    /// Appends streamed video frames (the first keyframe of each camera declares its
    /// channel with the picture's size); returns how many came before their camera's first
    /// keyframe and were not written.
    pub fn append_video(
        &mut self,
        frames: &[super::video::StreamedFrame],
    ) -> Result<usize, StoreError> {
        let mut skipped = 0;
        for f in frames {
            let size = (!self.writer.has_camera(&f.camera) && f.keyframe)
                .then(|| crate::video::decode::frame_size(&f.data).ok())
                .flatten();
            if !self
                .writer
                .video_frame(&f.camera, f.t, (&f.data, f.keyframe), size)?
            {
                skipped += 1;
            }
        }
        Ok(skipped)
    }

    /// Appends `samples` (none is fine: it still flushes what is due).
    pub fn append(&mut self, samples: &[Sample]) -> Result<(), StoreError> {
        for s in samples {
            self.writer.sample(s.stream, s.t, s.v)?;
        }
        if self.writer.unflushed() > 0 && self.last_flush.elapsed() >= FLUSH_EVERY {
            self.writer.flush()?;
            self.last_flush = Instant::now();
        }
        Ok(())
    }

    /// Writes the index and closes the file.
    pub fn finish(self) -> Result<PathBuf, StoreError> {
        self.writer.finish()
    }
}

/// A running Rerun gRPC server and the receiver of what SDKs send it.
pub struct Listener {
    /// The address SDKs connect to.
    pub addr: SocketAddr,
    receiver: LogReceiver,
    shutdown: Option<re_grpc_server::shutdown::Signal>,
    runtime: tokio::runtime::Runtime,
}

/// Memory the server may keep for viewers that connect late; older messages are dropped.
const HISTORY_BYTES: u64 = 64 * 1024 * 1024;

impl Listener {
    /// Starts the server on `addr` (port 0 picks a free port).
    pub fn start(addr: SocketAddr) -> Result<Self, RerunError> {
        // Bind once here: a port in use is a clear error, and port 0 becomes a real port.
        let addr = std::net::TcpListener::bind(addr)
            .and_then(|l| l.local_addr())
            .map_err(|e| RerunError::Other(format!("cannot listen on {addr}: {e}")))?;
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()?;
        let (signal, shutdown) = re_grpc_server::shutdown::shutdown();
        let options = ServerOptions {
            memory_limit: MemoryLimit::from_bytes(HISTORY_BYTES),
            ..Default::default()
        };
        let receiver = {
            let _guard = runtime.enter();
            re_grpc_server::spawn_with_recv(addr, options, shutdown).0
        };
        Ok(Self {
            addr,
            receiver,
            shutdown: Some(signal),
            runtime,
        })
    }

    /// Sets `stop` on Ctrl+C or SIGTERM, so that the caller can finish its file.
    pub fn stop_on_signal(&self, stop: Arc<AtomicBool>) {
        self.runtime.spawn(async move {
            #[cfg(unix)]
            {
                use tokio::signal::unix::{SignalKind, signal};
                if let (Ok(mut int), Ok(mut term)) = (
                    signal(SignalKind::interrupt()),
                    signal(SignalKind::terminate()),
                ) {
                    tokio::select! {
                        _ = int.recv() => {}
                        _ = term.recv() => {}
                    }
                    stop.store(true, Ordering::Relaxed);
                }
            }
            #[cfg(not(unix))]
            if tokio::signal::ctrl_c().await.is_ok() {
                stop.store(true, Ordering::Relaxed);
            }
        });
    }

    /// The URL SDKs connect to.
    pub fn url(&self) -> String {
        format!("rerun+http://{}/proxy", self.addr)
    }

    /// The next log message, waiting at most `timeout`; `Ok(None)` when none came.
    pub fn next(&self, timeout: Duration) -> Result<Option<LogMsg>, RerunError> {
        match self.receiver.recv_timeout(timeout) {
            Ok(msg) => match msg.payload {
                SmartMessagePayload::Msg(DataSourceMessage::LogMsg(log)) => Ok(Some(log)),
                SmartMessagePayload::Flush { on_flush_done } => {
                    on_flush_done();
                    Ok(None)
                }
                SmartMessagePayload::Msg(_) => Ok(None),
                SmartMessagePayload::Quit(err) => Err(RerunError::Other(match err {
                    Some(e) => format!("the server stopped: {e}"),
                    None => "the server stopped".into(),
                })),
            },
            Err(re_log_channel::RecvTimeoutError::Timeout) => Ok(None),
            Err(re_log_channel::RecvTimeoutError::Disconnected) => {
                Err(RerunError::Other("the server stopped".into()))
            }
        }
    }
}

impl Drop for Listener {
    fn drop(&mut self) {
        if let Some(signal) = self.shutdown.take() {
            signal.stop();
        }
    }
}
