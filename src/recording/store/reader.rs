//! Opening and reading recordings: through the index where there is one, else linearly,
//! keeping the intact records of a damaged or truncated file.

use super::StoreError;
use super::decode::decode_message;
use super::messages::seconds;
use super::metadata::{apply_attachment, apply_metadata};
use super::topic::Topic;
use crate::recording::Recording;
use mcap::records::Record;
use mcap::sans_io::{
    IndexedReadEvent, IndexedReader, IndexedReaderOptions, SummaryReadEvent, SummaryReader,
    SummaryReaderOptions,
};
use std::collections::HashMap;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// An opened recording file. With an intact index (summary section), opening reads only the
/// footer, the summary, the metadata and the attachments; a time window then reads only the
/// chunks that overlap it. Without one, reads fall back to a linear scan of the whole file.
pub struct RecordingFile {
    path: PathBuf,
    file: File,
    summary: Option<mcap::Summary>,
    /// Metadata, cleaning reports, plans and attachments, read at opening when indexed.
    header: Recording,
    /// What was wrong with the file, if anything (damage, truncation).
    pub warnings: Vec<String>,
}

/// Longest record the index may ask to read [bytes]: a guard against damaged length fields.
const RECORD_LIMIT: usize = 1 << 30;

impl RecordingFile {
    /// Opens a recording and reads its index; a missing or broken index is a warning.
    pub fn open(path: &Path) -> Result<Self, StoreError> {
        let io = |source| StoreError::Io {
            path: path.to_owned(),
            source,
        };
        let mut file = File::open(path).map_err(io)?;
        let len = file.metadata().map_err(io)?.len();
        let mut magic = [0u8; 8];
        if len < 8 || file.read_exact(&mut magic).is_err() || magic != mcap::MAGIC {
            return Err(StoreError::NotMcap {
                path: path.to_owned(),
            });
        }
        let mut this = Self {
            path: path.to_owned(),
            file,
            summary: None,
            header: Recording::default(),
            warnings: Vec::new(),
        };
        let mut tail = [0u8; 8];
        let complete = len >= 16
            && this.file.seek(SeekFrom::End(-8)).is_ok()
            && this.file.read_exact(&mut tail).is_ok()
            && tail == mcap::MAGIC;
        if !complete {
            this.warnings.push("the file does not end with the MCAP magic (truncated?); keeping its intact records".into());
            return Ok(this);
        }
        match this.read_summary(len) {
            Ok(Some(summary)) => {
                this.read_header(&summary)?;
                this.summary = Some(summary);
            }
            Ok(None) => this
                .warnings
                .push("the file has no index (summary section); reading it linearly".into()),
            Err(e) => this.warnings.push(format!(
                "the file's index is damaged ({e}); reading it linearly"
            )),
        }
        Ok(this)
    }

    fn read_summary(&mut self, len: u64) -> mcap::McapResult<Option<mcap::Summary>> {
        let options = SummaryReaderOptions::default()
            .with_file_size(len)
            .with_record_length_limit(RECORD_LIMIT);
        let mut reader = SummaryReader::new_with_options(options);
        while let Some(event) = reader.next_event() {
            match event? {
                SummaryReadEvent::ReadRequest(n) => {
                    let read = self.file.read(reader.insert(n))?;
                    reader.notify_read(read);
                }
                SummaryReadEvent::SeekRequest(to) => reader.notify_seeked(self.file.seek(to)?),
            }
        }
        Ok(reader.finish())
    }

    /// Reads one top-level record at `offset` (opcode, length, body) into memory.
    fn record_at(&mut self, offset: u64, length: u64) -> Result<Vec<u8>, StoreError> {
        let damaged = |detail: String| StoreError::Damaged {
            path: self.path.clone(),
            detail,
        };
        let length = usize::try_from(length)
            .ok()
            .filter(|&l| (9..=RECORD_LIMIT).contains(&l))
            .ok_or_else(|| damaged(format!("record of {length} bytes at {offset}")))?;
        let mut buf = vec![0; length];
        self.file
            .seek(SeekFrom::Start(offset))
            .and_then(|_| self.file.read_exact(&mut buf))
            .map_err(|e| damaged(e.to_string()))?;
        Ok(buf)
    }

    fn read_header(&mut self, summary: &mcap::Summary) -> Result<(), StoreError> {
        for index in &summary.metadata_indexes {
            let buf = self.record_at(index.offset, index.length)?;
            if let Ok(Record::Metadata(m)) = mcap::parse_record(buf[0], &buf[9..]) {
                apply_metadata(&mut self.header, &m);
            }
        }
        for index in &summary.attachment_indexes {
            let buf = self.record_at(index.offset, index.length)?;
            if let Ok(Record::Attachment { header, data, .. }) =
                mcap::parse_record(buf[0], &buf[9..])
                && let Err(e) = apply_attachment(&mut self.header, &header.name, &data)
            {
                self.warnings.push(e);
            }
        }
        Ok(())
    }

    /// Number of messages according to the index, if there is one.
    pub fn message_count(&self) -> Option<u64> {
        self.summary
            .as_ref()
            .and_then(|s| s.stats.as_ref())
            .map(|s| s.message_count)
    }

    /// Reads the whole recording. Damage ends the reading at the last intact record, with a
    /// warning; only a file with nothing readable is an error.
    pub fn read(&mut self) -> Result<Recording, StoreError> {
        let mut data = Vec::new();
        self.file
            .seek(SeekFrom::Start(0))
            .and_then(|_| self.file.read_to_end(&mut data))
            .map_err(|source| StoreError::Io {
                path: self.path.clone(),
                source,
            })?;
        let (intact, complete) = intact_prefix(&data);
        if !complete && self.summary.is_some() {
            self.warnings.push(format!(
                "the file is damaged after byte {intact} of {}; keeping the records before it",
                data.len()
            ));
        }
        let mut rec = Recording::default();
        let mut channels: HashMap<u16, Topic> = HashMap::new();
        let mut decoded = 0usize;
        let reader = mcap::read::ChunkFlattener::new_with_options(
            &data[..intact],
            mcap::read::Options::IgnoreEndMagic.into(),
        )
        .map_err(|e| StoreError::Damaged {
            path: self.path.clone(),
            detail: e.to_string(),
        })?;
        let mut saw_header = false;
        for record in reader {
            let record = match record {
                Ok(r) => r,
                Err(e) if saw_header => {
                    self.warnings
                        .push(format!("reading stopped after {decoded} messages: {e}"));
                    break;
                }
                Err(e) => {
                    return Err(StoreError::Damaged {
                        path: self.path.clone(),
                        detail: e.to_string(),
                    });
                }
            };
            match record {
                Record::Header(_) => saw_header = true,
                Record::Channel(c) => {
                    channels.insert(c.id, Topic::parse(&c.topic));
                }
                Record::Message { header, data } => {
                    let topic = channels.get(&header.channel_id).unwrap_or(&Topic::Other);
                    match decode_message(&mut rec, topic, header.log_time, &data) {
                        Ok(()) => decoded += 1,
                        Err(e) => self.warnings.push(format!(
                            "skipped an undecodable message at {} s: {e}",
                            seconds(header.log_time)
                        )),
                    }
                }
                Record::Metadata(m) => apply_metadata(&mut rec, &m),
                Record::Attachment { header, data, .. } => {
                    if let Err(e) = apply_attachment(&mut rec, &header.name, &data) {
                        self.warnings.push(e);
                    }
                }
                _ => {}
            }
        }
        if !saw_header {
            return Err(StoreError::Damaged {
                path: self.path.clone(),
                detail: "no MCAP header record after the magic".into(),
            });
        }
        self.sorted(&mut rec);
        Ok(rec)
    }

    /// Reads only the messages with `t0 ≤ t < t1`, touching only the chunks that overlap the
    /// window (metadata and attachments come along). Falls back to a full read without an index.
    pub fn read_window(&mut self, t0: f64, t1: f64) -> Result<Recording, StoreError> {
        let Some(summary) = &self.summary else {
            let full = self.read()?;
            return Ok(full.window(t0, t1));
        };
        let damaged = |e: mcap::McapError| StoreError::Damaged {
            path: self.path.clone(),
            detail: e.to_string(),
        };
        let mut rec = self.header.clone();
        let topics: HashMap<u16, Topic> = summary
            .channels
            .iter()
            .map(|(id, c)| (*id, Topic::parse(&c.topic)))
            .collect();
        let options = IndexedReaderOptions::new()
            .starting_at(super::messages::nanos(t0.max(0.0)))
            .ending_before(super::messages::nanos(t1.max(0.0)))
            .with_record_length_limit(RECORD_LIMIT);
        let mut reader = IndexedReader::new_with_options(summary, options).map_err(damaged)?;
        let mut buffer = Vec::new();
        while let Some(event) = reader.next_event() {
            match event.map_err(damaged)? {
                IndexedReadEvent::ReadChunkRequest { offset, length } => {
                    buffer.resize(length, 0);
                    self.file
                        .seek(SeekFrom::Start(offset))
                        .and_then(|_| self.file.read_exact(&mut buffer))
                        .map_err(|source| StoreError::Io {
                            path: self.path.clone(),
                            source,
                        })?;
                    reader
                        .insert_chunk_record_data(offset, &buffer)
                        .map_err(damaged)?;
                }
                IndexedReadEvent::Message { header, data } => {
                    let topic = topics.get(&header.channel_id).unwrap_or(&Topic::Other);
                    decode_message(&mut rec, topic, header.log_time, data).map_err(|e| {
                        StoreError::Damaged {
                            path: self.path.clone(),
                            detail: e.to_string(),
                        }
                    })?;
                }
            }
        }
        self.sorted(&mut rec);
        Ok(rec)
    }
}

impl RecordingFile {
    /// Puts `rec`'s series in time order (files from other writers may interleave) and says
    /// which were not.
    fn sorted(&mut self, rec: &mut Recording) {
        for name in rec.sort() {
            self.warnings
                .push(format!("{name}: messages were out of time order; sorted"));
        }
    }
}

/// Walks the top-level records by their length fields (no parsing) and returns the end of
/// the last record that lies wholly inside the file, and whether the file is complete (a
/// footer followed by the closing magic). This keeps damaged length fields away from the
/// MCAP reader.
fn intact_prefix(data: &[u8]) -> (usize, bool) {
    const FOOTER: u8 = 0x02;
    let magic = mcap::MAGIC.len();
    let mut pos = magic;
    while let Some(head) = data.get(pos..pos + 9) {
        let len = u64::from_le_bytes(head[1..9].try_into().expect("8 bytes"));
        let end = usize::try_from(len)
            .ok()
            .and_then(|l| l.checked_add(pos + 9));
        let Some(end) = end.filter(|&e| e <= data.len()) else {
            return (pos, false);
        };
        pos = end;
        if head[0] == FOOTER {
            return (
                pos,
                data.len() == pos + magic && data.ends_with(mcap::MAGIC),
            );
        }
    }
    (pos, false)
}

/// Opens and reads a whole recording, with the warnings about damage.
pub fn load(path: &Path) -> Result<(Recording, Vec<String>), StoreError> {
    let mut file = RecordingFile::open(path)?;
    let rec = file.read()?;
    Ok((rec, file.warnings))
}
