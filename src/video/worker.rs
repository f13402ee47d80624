//! A clip decoded on a thread of its own: the frame asked for first, then the frames after
//! it while nothing else is asked, so that playing forward finds the next frame decoded
//! while the window drew the last one. The clip is shared with the thread, not copied (its
//! frames' access units are reference-counted).

use super::decode::ClipDecoder;
use super::{Picture, VideoError};
use crate::recording::video::Video;
use std::collections::BTreeMap;
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

/// Frames decoded ahead of the one asked for.
pub const AHEAD: usize = 4;

/// What the thread is asked for and what it has made, behind one lock.
#[derive(Default)]
struct State {
    /// The frame asked for last, and whether it is new to the thread.
    wanted: Option<usize>,
    fresh: bool,
    /// Decoded frames from the one asked for to `AHEAD` after it (or why one failed).
    ready: BTreeMap<usize, Result<Picture, String>>,
    /// The frames the thread decoded (for tests and benchmarks).
    decoded: usize,
    stop: bool,
}

/// The decoding thread of one clip. Dropping it stops the thread after its current frame.
pub struct DecodeWorker {
    shared: Arc<(Mutex<State>, Condvar)>,
    frames: usize,
}

impl DecodeWorker {
    /// A thread decoding `video` (a cheap clone: the access units are shared), its decoder's
    /// cache of at most `cache_bytes` of pictures kept for stepping back.
    pub fn new(video: &Video, cache_bytes: usize) -> Result<Self, VideoError> {
        let decoder = ClipDecoder::new(cache_bytes)?;
        let shared = Arc::new((Mutex::new(State::default()), Condvar::new()));
        let frames = video.frames.len();
        let (thread_shared, video) = (Arc::clone(&shared), video.clone());
        std::thread::Builder::new()
            .name(format!("decode {}", video.camera))
            .spawn(move || run(&thread_shared, &video, decoder))
            .map_err(|e| VideoError::Decode(0, format!("no decoding thread: {e}")))?;
        Ok(Self { shared, frames })
    }

    /// The picture of frame `index`, waiting for the thread at most `wait`; `None` where it
    /// is not decoded by then (the next call finds it). Asks the thread for it and the
    /// frames after it.
    pub fn picture(&self, index: usize, wait: Duration) -> Option<Result<Picture, VideoError>> {
        if index >= self.frames {
            return Some(Err(VideoError::NoFrame(index, self.frames)));
        }
        let (lock, signal) = &*self.shared;
        let mut state = lock.lock().unwrap_or_else(|e| e.into_inner());
        if state.wanted != Some(index) {
            state.wanted = Some(index);
            state.fresh = true;
            signal.notify_all();
        }
        let until = Instant::now() + wait;
        loop {
            if let Some(result) = state.ready.get(&index) {
                return Some(result.clone().map_err(|e| VideoError::Decode(index, e)));
            }
            let left = until.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return None;
            }
            state = signal
                .wait_timeout(state, left)
                .unwrap_or_else(|e| e.into_inner())
                .0;
        }
    }

    /// The frames the thread has decoded so far.
    pub fn decoded(&self) -> usize {
        let state = self.shared.0.lock().unwrap_or_else(|e| e.into_inner());
        state.decoded
    }
}

impl Drop for DecodeWorker {
    fn drop(&mut self) {
        let (lock, signal) = &*self.shared;
        lock.lock().unwrap_or_else(|e| e.into_inner()).stop = true;
        signal.notify_all();
    }
}

/// The thread: waits for a frame to be asked for, decodes it and then the `AHEAD` after it,
/// starting again whenever another is asked for.
fn run(shared: &(Mutex<State>, Condvar), video: &Video, mut decoder: ClipDecoder) {
    let (lock, signal) = shared;
    loop {
        let index = {
            let mut state = lock.lock().unwrap_or_else(|e| e.into_inner());
            while !state.stop && !state.fresh {
                state = signal.wait(state).unwrap_or_else(|e| e.into_inner());
            }
            if state.stop {
                return;
            }
            state.fresh = false;
            let index = state.wanted.unwrap_or(0);
            // Only the frames from the one asked for on are kept.
            state
                .ready
                .retain(|&k, _| (index..=index + AHEAD).contains(&k));
            index
        };
        for k in index..(index + AHEAD + 1).min(video.frames.len()) {
            let made = {
                let state = lock.lock().unwrap_or_else(|e| e.into_inner());
                if state.stop || state.fresh {
                    break;
                }
                state.ready.contains_key(&k)
            };
            if made {
                continue;
            }
            let before = decoder.decoded;
            let result = decoder.picture(video, k).map_err(|e| e.to_string());
            let mut state = lock.lock().unwrap_or_else(|e| e.into_inner());
            state.decoded += decoder.decoded - before;
            state.ready.insert(k, result);
            signal.notify_all();
        }
    }
}
