//! Writing a recording as its samples arrive (a live stream).

use super::StoreError;
use super::messages::{nanos, sample_message};
use super::metadata::session_metadata;
use super::writer::Writer;
use crate::recording::{MAX_WIDTH, SessionMeta, StreamId};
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
