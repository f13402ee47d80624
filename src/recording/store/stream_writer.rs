//! Writing a recording as its samples arrive (a live stream).

use super::StoreError;
use super::messages::{nanos, sample_message};
use super::metadata::session_metadata;
use super::writer::{Writer, video_message};
use crate::recording::video::Video;
use crate::recording::{MAX_WIDTH, SessionMeta, StreamId};
use prost::Message;
use std::collections::HashMap;
use std::fs::File;
use std::path::{Path, PathBuf};

/// Writes a recording as its samples arrive (a live stream): each sample goes into the
/// current chunk at once, and [`StreamWriter::flush`] closes the chunk on disk, so that a
/// crash loses at most the samples since the last flush (the reader keeps a truncated
/// file's intact chunks). [`StreamWriter::finish`] writes the index.
pub struct StreamWriter {
    writer: Writer<std::io::BufWriter<File>>,
    channels: HashMap<StreamId, u16>,
    /// Each streamed camera's channel, declared at its first keyframe.
    video_channels: HashMap<String, (u16, Video)>,
    path: PathBuf,
    unflushed: usize,
}

impl StreamWriter {
    /// Creates `path` (which must not exist yet) with the session's metadata.
    pub fn create(path: &Path, meta: &SessionMeta) -> Result<Self, StoreError> {
        let io = |source| StoreError::Io {
            path: path.to_owned(),
            source,
        };
        let file = File::options()
            .write(true)
            .create_new(true)
            .open(path)
            .map_err(io)?;
        let encode = |e: mcap::McapError| StoreError::Encode(e.to_string());
        let mut writer = Writer::on(std::io::BufWriter::new(file)).map_err(encode)?;
        writer
            .mcap
            .write_metadata(&session_metadata(meta))
            .map_err(encode)?;
        Ok(Self {
            writer,
            channels: HashMap::new(),
            video_channels: HashMap::new(),
            path: path.to_owned(),
            unflushed: 0,
        })
    }

    /// Samples written since the last flush.
    pub fn unflushed(&self) -> usize {
        self.unflushed
    }

    /// Appends one sample of stream `id` at `t` (positions: x, y, z; LPM ignores z; lean:
    /// roll in degrees; force: f_n, f_lat).
    pub fn sample(&mut self, id: StreamId, t: f64, v: [f64; MAX_WIDTH]) -> Result<(), StoreError> {
        let result = (|| {
            let ch = match self.channels.get(&id) {
                Some(ch) => *ch,
                None => {
                    let ch = self.writer.stream_channel(id)?;
                    self.channels.insert(id, ch);
                    ch
                }
            };
            let ns = nanos(t);
            self.writer.write_now(ch, ns, &sample_message(id, ns, v))
        })();
        self.unflushed += 1;
        result.map_err(|e| self.error(e))
    }

    /// Whether camera `camera` has frames written (its channel is declared).
    pub fn has_camera(&self, camera: &str) -> bool {
        self.video_channels.contains_key(camera)
    }

    /// Appends one H.264 access unit (Annex B) of camera `camera` at `t` as a message of
    /// `/video/<camera>`; `Ok(false)` where it comes before the camera's first keyframe
    /// (nothing could decode it) and is not written. The first keyframe declares the channel
    /// with the picture's `size` (width, height), which the caller decodes.
    pub fn video_frame(
        &mut self,
        camera: &str,
        t: f64,
        (data, keyframe): (&[u8], bool),
        size: Option<(u32, u32)>,
    ) -> Result<bool, StoreError> {
        if !self.video_channels.contains_key(camera) {
            if !keyframe {
                return Ok(false);
            }
            let (width, height) = size.unwrap_or((0, 0));
            let video = Video {
                camera: camera.to_owned(),
                format: "h264".into(),
                // The clip starts at its first keyframe.
                offset: t,
                sync: "streamed through Rerun (session time)".into(),
                source: "rerun".into(),
                width: width.min(u32::from(u16::MAX)) as u16,
                height: height.min(u32::from(u16::MAX)) as u16,
                ..Video::default()
            };
            let ch = (self.writer.video_channel_of(&video)).map_err(|e| self.error(e))?;
            self.video_channels.insert(camera.to_owned(), (ch, video));
        }
        let (ch, video) = &self.video_channels[camera];
        let ns = nanos(t.max(0.0));
        let message = video_message(video, ns, data).encode_to_vec();
        let ch = *ch;
        self.writer
            .write_now(ch, ns, &message)
            .map_err(|e| self.error(e))?;
        self.unflushed += 1;
        Ok(true)
    }

    /// Closes the current chunk and pushes it to disk.
    pub fn flush(&mut self) -> Result<(), StoreError> {
        // Ends the chunk and flushes the buffered file.
        self.writer.mcap.flush().map_err(|e| self.error(e))?;
        self.unflushed = 0;
        Ok(())
    }

    /// Writes the summary and index and closes the file.
    pub fn finish(mut self) -> Result<PathBuf, StoreError> {
        self.writer.mcap.finish().map_err(|e| self.error(e))?;
        Ok(self.path)
    }

    /// A failed write in words: an I/O error as what the system said (a full disk is "No
    /// space left on device"), not only that one happened.
    fn error(&self, e: mcap::McapError) -> StoreError {
        match e {
            mcap::McapError::Io(source) => StoreError::Io {
                path: self.path.clone(),
                source,
            },
            e => StoreError::Damaged {
                path: self.path.clone(),
                detail: format!("writing failed: {e}"),
            },
        }
    }
}
