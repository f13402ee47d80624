//! Opening and reading recordings: through the index where there is one, else linearly,
//! keeping the intact records of a damaged or truncated file.

use super::StoreError;
use super::chunk::{CHUNK, Chunk, FOOTER, RawRecord, RawRecords};
use super::decode::decode_message;
use super::messages::{DecodeError, Encoding, video_frame};
use super::metadata::{apply_attachment, apply_metadata};
use super::topic::Topic;
use crate::recording::Recording;
use crate::recording::clock::{MAX_TIME, nanos, seconds};
use crate::recording::foreign::{ForeignChannel, ForeignMessage, ForeignSchema};
use crate::recording::video::Video;
use mcap::records::Record;
use mcap::sans_io::{SummaryReadEvent, SummaryReader, SummaryReaderOptions};
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// An opened recording file. With an intact index (summary section), opening reads only the
/// footer, the summary, the metadata and the attachments; a time window then reads only the
/// chunks that overlap it. Without one, reads fall back to a linear scan of the whole file.
pub struct RecordingFile {
    path: PathBuf,
    file: Box<dyn Source>,
    /// The file's length [bytes] at opening.
    len: u64,
    summary: Option<mcap::Summary>,
    /// Metadata, cleaning reports, plans and attachments, read at opening when indexed.
    header: Recording,
    /// What was wrong with the file, if anything (damage, truncation).
    pub warnings: Vec<String>,
}

/// What a recording is read from: a file, or bytes in memory.
trait Source: Read + Seek + Send {}
impl<T: Read + Seek + Send> Source for T {}

/// Longest record the index may ask to read [bytes]: a guard against damaged length fields.
const RECORD_LIMIT: usize = 1 << 30;

impl RecordingFile {
    /// Opens a recording and reads its index; a missing or broken index is a warning.
    pub fn open(path: &Path) -> Result<Self, StoreError> {
        let io = |source| StoreError::Io {
            path: path.to_owned(),
            source,
        };
        // A FIFO or a device would block or never end: only regular files are opened.
        let meta = std::fs::metadata(path).map_err(io)?;
        if !meta.is_file() {
            return Err(StoreError::NotMcap {
                path: path.to_owned(),
            });
        }
        let file = File::open(path).map_err(io)?;
        let len = file.metadata().map_err(io)?.len();
        Self::from_source(path, Box::new(file), len)
    }

    /// Opens a recording held in memory (`name` stands for its path in messages): what
    /// [`RecordingFile::open`] does, without the disk.
    pub fn from_bytes(name: &Path, bytes: Vec<u8>) -> Result<Self, StoreError> {
        let len = bytes.len() as u64;
        Self::from_source(name, Box::new(std::io::Cursor::new(bytes)), len)
    }

    fn from_source(path: &Path, mut file: Box<dyn Source>, len: u64) -> Result<Self, StoreError> {
        let mut magic = [0u8; 8];
        if len < 8 || file.read_exact(&mut magic).is_err() || magic != mcap::MAGIC {
            return Err(StoreError::NotMcap {
                path: path.to_owned(),
            });
        }
        let mut this = Self {
            path: path.to_owned(),
            file,
            len,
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
            Ok(Some(summary)) => match this.read_header(&summary) {
                Ok(()) => this.summary = Some(summary),
                Err(e) => {
                    this.header = Recording::default();
                    this.warnings.push(format!(
                        "the file's index is damaged ({e}); reading it linearly"
                    ));
                }
            },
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

    /// Reads one top-level record at `offset` (opcode, length, body) into memory: a length
    /// that does not fit the file (or [`RECORD_LIMIT`]) is damage, a failing read an I/O
    /// error.
    fn record_at(&mut self, offset: u64, length: u64) -> Result<Vec<u8>, StoreError> {
        let damaged = |detail: String| StoreError::Damaged {
            path: self.path.clone(),
            detail,
        };
        let length = usize::try_from(length)
            .ok()
            .filter(|&l| (9..=RECORD_LIMIT).contains(&l))
            .filter(|&l| {
                offset
                    .checked_add(l as u64)
                    .is_some_and(|end| end <= self.len)
            })
            .ok_or_else(|| damaged(format!("record of {length} bytes at {offset}")))?;
        let mut buf = vec![0; length];
        self.file
            .seek(SeekFrom::Start(offset))
            .and_then(|_| self.file.read_exact(&mut buf))
            .map_err(|source| StoreError::Io {
                path: self.path.clone(),
                source,
            })?;
        Ok(buf)
    }

    fn read_header(&mut self, summary: &mcap::Summary) -> Result<(), StoreError> {
        for index in &summary.metadata_indexes {
            let buf = self.record_at(index.offset, index.length)?;
            if let Ok(Record::Metadata(m)) = mcap::parse_record(buf[0], &buf[9..])
                && let Some(warning) = apply_metadata(&mut self.header, &m)
            {
                self.warnings.push(warning);
            }
        }
        for index in &summary.attachment_indexes {
            let buf = self.record_at(index.offset, index.length)?;
            if let Ok(Record::Attachment { header, data, .. }) =
                mcap::parse_record(buf[0], &buf[9..])
                && let Err(e) = apply_attachment(&mut self.header, &header, &data)
            {
                self.warnings.push(e.to_string());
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

    /// Reads the whole recording. A damaged record is skipped with a warning and its
    /// neighbours kept: a chunk whose contents fail their CRC, a message that does not
    /// decode; where a length field is damaged the walk cannot go on, and the chunks after it
    /// come from the index when there is one. Only a file with nothing readable is an error.
    pub fn read(&mut self) -> Result<Recording, StoreError> {
        let mut data = Vec::new();
        self.file
            .seek(SeekFrom::Start(0))
            .and_then(|_| self.file.read_to_end(&mut data))
            .map_err(|source| StoreError::Io {
                path: self.path.clone(),
                source,
            })?;
        let mut rec = Recording::default();
        let mut decoder = MessageDecoder {
            keep_foreign: true,
            ..MessageDecoder::default()
        };
        if let Some(summary) = &self.summary {
            decoder.channels_of(summary);
        }
        let mut walk = RawRecords::new(&data, mcap::MAGIC.len());
        let mut saw_header = false;
        let mut complete = false;
        for record in walk.by_ref() {
            match record.opcode {
                FOOTER => {
                    complete = true;
                    break;
                }
                CHUNK => decoder.chunk(&mut rec, record, None),
                _ => match mcap::parse_record(record.opcode, record.body) {
                    Ok(Record::Header(_)) => saw_header = true,
                    Ok(parsed) => decoder.record(&mut rec, parsed, None, Place::At(record.offset)),
                    Err(e) => decoder.damage(format!(
                        "skipped an unreadable record at byte {}: {e}",
                        record.offset
                    )),
                },
            }
        }
        if !saw_header {
            return Err(StoreError::Damaged {
                path: self.path.clone(),
                detail: "no MCAP header record after the magic".into(),
            });
        }
        let intact = walk.end();
        if !complete && let Some(summary) = &self.summary {
            let after: Vec<_> = (summary.chunk_indexes.iter())
                .filter(|c| c.chunk_start_offset >= intact as u64)
                .cloned()
                .collect();
            self.warnings.push(format!(
                "the file is damaged after byte {intact} of {}; {} later chunks read through its index",
                data.len(),
                after.len()
            ));
            for index in after {
                match chunk_record(&data, index.chunk_start_offset, index.chunk_length) {
                    Some(record) => decoder.chunk(&mut rec, record, None),
                    None => decoder.damage(format!(
                        "skipped the chunk at byte {}: its index points outside the file",
                        index.chunk_start_offset
                    )),
                }
            }
        }
        // Opening met the same attachments: each warning once.
        for warning in decoder.finish(&mut rec) {
            if !self.warnings.contains(&warning) {
                self.warnings.push(warning);
            }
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
        let clamp = |t: f64| nanos(t.clamp(0.0, MAX_TIME));
        let window = (clamp(t0), clamp(t1));
        let mut rec = self.header.clone();
        let mut decoder = MessageDecoder::default();
        decoder.channels_of(summary);
        let chunks: Vec<_> = (summary.chunk_indexes.iter())
            .filter(|c| c.message_end_time >= window.0 && c.message_start_time < window.1)
            .cloned()
            .collect();
        for index in chunks {
            let buffer = match self.record_at(index.chunk_start_offset, index.chunk_length) {
                Ok(buffer) => buffer,
                Err(e @ StoreError::Io { .. }) => return Err(e),
                Err(_) => {
                    decoder.damage(format!(
                        "skipped the chunk at byte {}: its index points outside the file",
                        index.chunk_start_offset
                    ));
                    continue;
                }
            };
            match chunk_record(&buffer, 0, index.chunk_length) {
                Some(record) => decoder.chunk(&mut rec, record, Some(window)),
                None => decoder.damage(format!(
                    "skipped the chunk at byte {}: its record does not match its index",
                    index.chunk_start_offset
                )),
            }
        }
        self.warnings.extend(decoder.finish(&mut rec));
        self.sorted(&mut rec);
        Ok(rec)
    }
}

/// The chunk record of `length` bytes at `offset` in `data`, if it lies there whole.
fn chunk_record(data: &[u8], offset: u64, length: u64) -> Option<RawRecord<'_>> {
    let offset = usize::try_from(offset).ok()?;
    let end = offset.checked_add(usize::try_from(length).ok()?)?;
    let record = RawRecords::new(data.get(..end)?, offset).next()?;
    (record.opcode == CHUNK && offset + 9 + record.body.len() == end).then_some(record)
}

/// Where a record lies, for warnings.
#[derive(Clone, Copy)]
enum Place {
    At(usize),
    InChunk(usize),
}

impl std::fmt::Display for Place {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Place::At(offset) => write!(f, "at byte {offset}"),
            Place::InChunk(offset) => write!(f, "in the chunk at byte {offset}"),
        }
    }
}

/// A channel whose messages cannot be read, and why.
#[derive(Debug, thiserror::Error)]
#[error("{problem} on {topic}")]
struct UnreadableChannel {
    problem: DecodeError,
    topic: String,
}

/// Turns records into the recording: channels, messages (within a window, if given),
/// metadata and attachments; what it had to skip, counted by reason.
#[derive(Default)]
struct MessageDecoder {
    /// Each channel's topic, and its message encoding or why it cannot be read.
    channels: HashMap<u16, (Topic, Result<Encoding, UnreadableChannel>)>,
    /// Whether other writers' channels and messages are kept (a whole read, not a window).
    keep_foreign: bool,
    /// Schema records met so far, for the foreign channels that name them.
    schemas: HashMap<u16, ForeignSchema>,
    /// Other writers' channels by id, with their messages.
    foreign: BTreeMap<u16, ForeignChannel>,
    /// Video clips by channel id, with their frames.
    videos: BTreeMap<u16, Video>,
    /// How the centre-of-mass estimate was made (its channel's metadata).
    com_method: Option<BTreeMap<String, String>>,
    /// Reason → (how many, the first time [s] or byte it happened at).
    skipped: BTreeMap<String, (usize, String)>,
    /// Damage, in the order met.
    damage: Vec<String>,
}

impl MessageDecoder {
    fn channels_of(&mut self, summary: &mcap::Summary) {
        for (id, c) in &summary.channels {
            let schema = c.schema.as_ref().map(|s| ForeignSchema {
                name: s.name.clone(),
                encoding: s.encoding.clone(),
                data: s.data.to_vec(),
            });
            self.declare(*id, &c.topic, &c.message_encoding, &c.metadata, schema);
        }
    }

    /// Takes a channel record (from the summary or the data): its topic, and for another
    /// writer's topic the channel as declared.
    fn declare(
        &mut self,
        id: u16,
        topic: &str,
        encoding_name: &str,
        metadata: &BTreeMap<String, String>,
        schema: Option<ForeignSchema>,
    ) {
        let encoding = encoding_name;
        let parsed = Topic::parse(topic);
        let encoding = Encoding::of(encoding).map_err(|problem| UnreadableChannel {
            problem,
            topic: topic.into(),
        });
        if parsed == Topic::Foreign && self.keep_foreign {
            self.foreign.entry(id).or_insert_with(|| ForeignChannel {
                topic: topic.to_owned(),
                message_encoding: encoding_name.to_owned(),
                metadata: metadata.clone(),
                schema,
                messages: Vec::new(),
            });
        }
        if parsed == Topic::CentreOfMass {
            self.com_method = Some(metadata.clone());
        }
        if let Topic::Video(camera) = &parsed {
            let number = |k: &str| metadata.get(k).and_then(|v| v.parse().ok());
            self.videos.entry(id).or_insert_with(|| Video {
                camera: camera.clone(),
                format: String::new(),
                offset: number("offset").unwrap_or(0.0),
                sync: metadata.get("sync").cloned().unwrap_or_default(),
                source: metadata.get("source").cloned().unwrap_or_default(),
                width: number("width").map_or(0, |w: f64| w as u16),
                height: number("height").map_or(0, |h: f64| h as u16),
                frames: Vec::new(),
            });
        }
        self.channels.insert(id, (parsed, encoding));
    }

    fn damage(&mut self, text: String) {
        self.damage.push(text);
    }

    fn chunk(&mut self, rec: &mut Recording, record: RawRecord<'_>, window: Option<(u64, u64)>) {
        let chunk = match Chunk::read(record.body) {
            Ok(chunk) => chunk,
            Err(e) => {
                return self.damage(format!("skipped the chunk at byte {}: {e}", record.offset));
            }
        };
        if let Some((start, end)) = window
            && !Chunk::overlaps(&chunk.header, start, end)
        {
            return;
        }
        let place = Place::InChunk(record.offset);
        let mut inner = chunk.records();
        for r in inner.by_ref() {
            match mcap::parse_record(r.opcode, r.body) {
                Ok(parsed) => self.record(rec, parsed, window, place),
                Err(e) => self.skip(format!("unreadable records ({e})"), || place.to_string()),
            }
        }
        if inner.end() != chunk.content.len() {
            self.damage(format!(
                "the chunk at byte {} ends in a record that runs past it; kept the records before it",
                record.offset
            ));
        }
    }

    /// Takes one parsed record; `place` says where it lies, for warnings.
    fn record(
        &mut self,
        rec: &mut Recording,
        record: Record<'_>,
        window: Option<(u64, u64)>,
        place: Place,
    ) {
        match record {
            Record::Schema { header, data } => {
                let schema = ForeignSchema {
                    name: header.name,
                    encoding: header.encoding,
                    data: data.into_owned(),
                };
                self.schemas.insert(header.id, schema);
            }
            Record::Channel(c) => {
                let schema = self.schemas.get(&c.schema_id).cloned();
                self.declare(c.id, &c.topic, &c.message_encoding, &c.metadata, schema);
            }
            Record::Message { header, data } => {
                if let Some((start, end)) = window
                    && !(start..end).contains(&header.log_time)
                {
                    return;
                }
                let t = seconds(header.log_time);
                let Some((topic, encoding)) = self.channels.get(&header.channel_id) else {
                    return self.skip(
                        "messages on a channel not declared before them".into(),
                        || format!("at {t} s"),
                    );
                };
                if *topic == Topic::Foreign {
                    if let Some(channel) = self.foreign.get_mut(&header.channel_id) {
                        channel.messages.push(ForeignMessage {
                            log_time: header.log_time,
                            publish_time: header.publish_time,
                            sequence: header.sequence,
                            data: data.into_owned(),
                        });
                    }
                    return;
                }
                if header.log_time > nanos(MAX_TIME) {
                    return self.skip(
                        format!("messages logged after {MAX_TIME:e} s, the latest time a recording holds"),
                        || format!("at {t} s"),
                    );
                }
                let encoding = match encoding {
                    Ok(encoding) => *encoding,
                    Err(e) => return self.skip(e.to_string(), || format!("at {t} s")),
                };
                if let Topic::Video(_) = topic {
                    match (
                        self.videos.get_mut(&header.channel_id),
                        video_frame(encoding, t, &data),
                    ) {
                        (Some(video), Ok((format, frame))) => {
                            video.format = format;
                            video.frames.push(frame);
                        }
                        (_, Err(e)) => self
                            .skip(format!("video frames that do not decode ({e})"), || {
                                format!("at {t} s")
                            }),
                        (None, _) => {}
                    }
                    return;
                }
                if let Err(e) = decode_message(rec, topic, encoding, header.log_time, &data) {
                    self.skip(format!("messages that do not decode ({e})"), || {
                        format!("at {t} s")
                    });
                }
            }
            // Unknown kinds are for later versions of the format, but may be damaged ones
            // of this: said, not skipped unseen.
            Record::Unknown { opcode, .. } => self.skip(
                format!("records of an unknown kind (opcode {opcode:#04x})"),
                || place.to_string(),
            ),
            Record::Metadata(m) if window.is_none() => {
                if let Some(warning) = apply_metadata(rec, &m) {
                    self.damage(warning);
                }
            }
            Record::Attachment { header, data, .. } if window.is_none() => {
                if let Err(e) = apply_attachment(rec, &header, &data) {
                    self.damage(e.to_string());
                }
            }
            _ => {}
        }
    }

    /// Counts a skipped record; `place` says where the first one was.
    fn skip(&mut self, reason: String, place: impl FnOnce() -> String) {
        let entry = self.skipped.entry(reason).or_insert_with(|| (0, place()));
        entry.0 += 1;
    }

    /// Hands the foreign channels to `rec`; the warnings: damage, then each kind of skipped
    /// message with its count.
    fn finish(self, rec: &mut Recording) -> Vec<String> {
        rec.foreign.channels.extend(self.foreign.into_values());
        rec.videos
            .extend(self.videos.into_values().filter(|v| !v.frames.is_empty()));
        if let (Some(com), Some(method)) = (rec.com.as_mut(), self.com_method) {
            com.method = method;
        }
        let mut out = self.damage;
        out.extend(
            (self.skipped.into_iter())
                .map(|(reason, (n, first))| format!("skipped {n} of {reason}, the first {first}")),
        );
        out
    }
}

impl RecordingFile {
    /// Puts `rec`'s series in time order (files from other writers may interleave) and says
    /// which were not.
    fn sorted(&mut self, rec: &mut Recording) {
        for (name, dropped) in rec.sort() {
            self.warnings.push(match dropped {
                0 => format!("{name}: messages were out of time order; sorted"),
                n => format!(
                    "{name}: messages were out of time order; sorted, and {n} that repeated an earlier message's time dropped (the first at each time kept)"
                ),
            });
        }
    }
}

/// Opens and reads a whole recording, with the warnings about damage.
pub fn load(path: &Path) -> Result<(Recording, Vec<String>), StoreError> {
    let mut file = RecordingFile::open(path)?;
    let rec = file.read()?;
    Ok((rec, file.warnings))
}
