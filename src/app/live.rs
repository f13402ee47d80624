//! A live feed for the viewer (`skater view --listen`): a thread runs the Rerun listener,
//! decodes what SDKs stream and, when asked, records it; the UI takes the samples each frame.

use super::Viewer;
use crate::recording::{Recording, SessionMeta};
use crate::rerun::ingest::{Decoder, Listener, Recorder, Sample};
use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::mpsc;
use std::time::Duration;

/// Seconds of live data the viewer keeps in memory; older samples are dropped (the recording
/// on disk keeps everything).
pub const LIVE_WINDOW: f64 = 600.0;

/// Why a live feed could not start.
#[derive(Debug, thiserror::Error)]
pub enum LiveError {
    #[error(transparent)]
    Listen(#[from] crate::rerun::RerunError),
    #[error(transparent)]
    Record(#[from] crate::recording::store::StoreError),
}

/// What the feed thread reports.
pub enum Update {
    Samples(Vec<Sample>),
    /// Entities that are not input paths, with their rows so far.
    Unknown(BTreeMap<String, usize>),
    Error(String),
}

/// The receiving end of a running feed.
pub struct LiveFeed {
    pub url: String,
    pub record: Option<PathBuf>,
    updates: mpsc::Receiver<Update>,
}

impl LiveFeed {
    /// Starts listening on `addr`, recording into `record` (a new file) when given.
    pub fn start(addr: SocketAddr, record: Option<PathBuf>) -> Result<Self, LiveError> {
        let listener = Listener::start(addr)?;
        let mut recorder = match &record {
            Some(path) => Some(Recorder::create(path, &live_meta())?),
            None => None,
        };
        let url = listener.url();
        let (tx, updates) = mpsc::channel();
        std::thread::spawn(move || {
            let mut decoder = Decoder::default();
            let mut unknown = 0;
            loop {
                let msg = match listener.next(Duration::from_millis(50)) {
                    Ok(msg) => msg,
                    Err(e) => {
                        let _ = tx.send(Update::Error(e.to_string()));
                        break;
                    }
                };
                let mut samples = Vec::new();
                if let Some(msg) = msg
                    && let Err(e) = decoder.message(&msg, &mut samples)
                {
                    let _ = tx.send(Update::Error(format!("undecodable message: {e}")));
                }
                // Streamed video goes into the record only (the live view shows no clip).
                let frames = std::mem::take(&mut decoder.frames);
                if let Some(Err(e)) = recorder.as_mut().map(|r| r.append_video(&frames)) {
                    let _ = tx.send(Update::Error(format!("recording stopped: {e}")));
                    recorder = None;
                }
                if let Some(Err(e)) = recorder.as_mut().map(|r| r.append(&samples)) {
                    let _ = tx.send(Update::Error(format!("recording stopped: {e}")));
                    recorder = None;
                }
                if decoder.unknown.len() != unknown {
                    unknown = decoder.unknown.len();
                    let _ = tx.send(Update::Unknown(decoder.unknown.clone()));
                }
                if !samples.is_empty() && tx.send(Update::Samples(samples)).is_err() {
                    break;
                }
            }
            if let Some(r) = recorder {
                let _ = r.finish();
            }
        });
        Ok(Self {
            url,
            record,
            updates,
        })
    }

    /// The updates that arrived since the last call.
    pub fn take(&self) -> Vec<Update> {
        self.updates.try_iter().collect()
    }
}

fn live_meta() -> SessionMeta {
    SessionMeta {
        setup: "streamed in through Rerun (skater view --listen)".into(),
        max_gap: 0.1,
        ..Default::default()
    }
}

/// Appends live samples to `recording` and drops what falls out of [`LIVE_WINDOW`];
/// returns the latest sample time.
pub fn append(recording: &mut Recording, samples: &[Sample]) -> Option<f64> {
    let mut latest: Option<f64> = None;
    for s in samples {
        latest = Some(latest.map_or(s.t, |l| l.max(s.t)));
        recording.push_sample(s.stream, s.t, s.v);
    }
    if let Some(end) = latest {
        recording.drop_before(end - LIVE_WINDOW);
    }
    latest
}

impl Viewer {
    /// Shows what `feed` receives as it arrives.
    pub fn with_live(mut self, feed: LiveFeed) -> Self {
        let record = feed.record.as_ref().map_or(String::new(), |p| {
            format!(", recording into {}", p.display())
        });
        self.info(format!("listening on {}{record}", feed.url));
        self.live = Some(feed);
        self
    }

    /// Takes the samples the live feed received and keeps the cursor at the newest one
    /// when it was there.
    pub(super) fn poll_live(&mut self, ctx: &egui::Context) {
        let Some(feed) = &self.live else {
            return;
        };
        let at_end = self.timeline.t >= self.timeline.range.1 - 1e-6;
        for update in feed.take() {
            match update {
                Update::Samples(samples) => {
                    append(&mut self.session.replay.recording, &samples);
                }
                Update::Unknown(entities) => {
                    let names: Vec<&str> = entities.keys().map(String::as_str).collect();
                    self.info(format!(
                        "ignoring entities that are not input paths: {}",
                        names.join(", ")
                    ));
                }
                Update::Error(e) => self.error(format!("live feed: {e}")),
            }
        }
        if let Some(range) = self.session.recording().time_range() {
            self.timeline.range = range;
            if at_end {
                self.timeline.t = range.1;
            } else {
                self.timeline.seek(self.timeline.t);
            }
        }
        ctx.request_repaint_after(std::time::Duration::from_millis(50));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Side;
    use crate::recording::{Location, StreamId};

    #[test]
    fn live_samples_go_into_their_tracks_and_old_ones_leave() {
        let mut rec = Recording::default();
        let body = StreamId::Igps(Location::Body);
        let samples: Vec<Sample> = (0..=700)
            .map(|i| Sample {
                stream: body,
                t: f64::from(i),
                v: [0.0, f64::from(i), 1.1],
            })
            .collect();
        let lean = Sample {
            stream: StreamId::Lean(Side::Left),
            t: 650.0,
            v: [12.0, 0.0, 0.0],
        };
        assert_eq!(append(&mut rec, &samples), Some(700.0));
        assert_eq!(append(&mut rec, &[lean]), Some(650.0));
        let track = &rec.igps[&Location::Body];
        assert_eq!(
            track.t.first(),
            Some(&100.0),
            "only the last {LIVE_WINDOW} s stay"
        );
        assert_eq!(track.len(), 601);
        assert_eq!(rec.lean[&Side::Left].v, vec![[12.0]]);
    }
}
