//! MCAP storage: chunked, zstd-compressed, indexed; protobuf channels that Foxglove, Rerun
//! and Python decode.
//!
//! | topic | schema | content |
//! |---|---|---|
//! | `/igps/<location>`, `/lpm/<location>` | `foxglove.FrameTransform` | one pose per sample (LPM: z = 0) |
//! | `/igps/<location>/track`, `/lpm/<location>/track` | `foxglove.PointCloud` | the track, 10 s per message |
//! | `/xsens/<skate>` | `skater.Lean` | `roll_deg` |
//! | `/force/<skate>` | `skater.SkateForce` | `f_n`, `f_lat` [N] |
//! | `/derived/<name>` | `skater.Scalar` | `value` |
//! | `/events` | `skater.Event` | strokes, straights, bookmarks |
//! | `/unaligned/<stream>/<k>` | `foxglove.FrameTransform` | piece after the k-th clock reset, own clock |
//!
//! Log time is the sample time in nanoseconds. Session metadata and cleaning reports are
//! MCAP metadata records, the stroke plans attachments (`stroke-plan-<k>.json`); they are written before the messages,
//! so a truncated file still has them.

use super::{CleaningReport, Event, Recording, SessionMeta, StreamId, Track, UnalignedSegment};
use crate::files::write_atomic;
use crate::model::{Side, StrokePlan};
use foxglove::Encode;
use foxglove::messages::{
    FrameTransform, PackedElementField, PointCloud, Pose, Quaternion, Timestamp, Vector3,
};
use mcap::records::{MessageHeader, Metadata, Record};
use mcap::sans_io::{
    IndexedReadEvent, IndexedReader, IndexedReaderOptions, SummaryReadEvent, SummaryReader,
    SummaryReaderOptions,
};
use mcap::{Attachment, WriteOptions};
use prost::Message as _;
use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{Cursor, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// Attachment name of the stroke plan of straight `k`: `stroke-plan-<k>.json`.
fn plan_attachment(k: usize) -> String {
    format!("stroke-plan-{k}.json")
}
/// Seconds of track per PointCloud message.
const TRACK_WINDOW: f64 = 10.0;
/// Target uncompressed chunk size: small enough that a 1 s window decodes in a few ms.
const CHUNK_SIZE: u64 = 256 * 1024;

/// Plain protobuf messages of the scalar channels (package `skater`).
mod proto {
    #[derive(Clone, PartialEq, prost::Message)]
    pub struct Lean {
        #[prost(double, tag = "1")]
        pub roll_deg: f64,
    }

    #[derive(Clone, PartialEq, prost::Message)]
    pub struct SkateForce {
        #[prost(double, tag = "1")]
        pub f_n: f64,
        #[prost(double, tag = "2")]
        pub f_lat: f64,
    }

    #[derive(Clone, PartialEq, prost::Message)]
    pub struct Scalar {
        #[prost(double, tag = "1")]
        pub value: f64,
    }

    #[derive(Clone, PartialEq, prost::Message)]
    pub struct Event {
        #[prost(string, tag = "1")]
        pub kind: String,
        #[prost(string, tag = "2")]
        pub side: String,
        #[prost(double, tag = "3")]
        pub t1: f64,
        #[prost(string, tag = "4")]
        pub label: String,
    }

    /// The `FileDescriptorSet` describing the messages above: the protobuf schema data.
    pub fn descriptor_set() -> Vec<u8> {
        use prost::Message as _;
        use prost_types::field_descriptor_proto::{Label, Type};
        use prost_types::{
            DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet,
        };
        let message = |name: &str, fields: &[(&str, Type)]| DescriptorProto {
            name: Some(name.into()),
            field: fields
                .iter()
                .enumerate()
                .map(|(k, (field, ty))| FieldDescriptorProto {
                    name: Some((*field).into()),
                    number: Some(k as i32 + 1),
                    label: Some(Label::Optional as i32),
                    r#type: Some(*ty as i32),
                    json_name: Some((*field).into()),
                    ..Default::default()
                })
                .collect(),
            ..Default::default()
        };
        let file = FileDescriptorProto {
            name: Some("skater.proto".into()),
            package: Some("skater".into()),
            message_type: vec![
                message("Lean", &[("roll_deg", Type::Double)]),
                message(
                    "SkateForce",
                    &[("f_n", Type::Double), ("f_lat", Type::Double)],
                ),
                message("Scalar", &[("value", Type::Double)]),
                message(
                    "Event",
                    &[
                        ("kind", Type::String),
                        ("side", Type::String),
                        ("t1", Type::Double),
                        ("label", Type::String),
                    ],
                ),
            ],
            syntax: Some("proto3".into()),
            ..Default::default()
        };
        FileDescriptorSet { file: vec![file] }.encode_to_vec()
    }
}

/// Why a recording could not be stored or opened.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: not an MCAP recording (no MCAP magic at the start)", path.display())]
    NotMcap { path: PathBuf },
    #[error("{}: damaged beyond use: {detail}", path.display())]
    Damaged { path: PathBuf, detail: String },
    #[error("cannot encode the recording: {0}")]
    Encode(String),
}

/// What a channel carries, parsed once from its topic.
#[derive(Clone, Debug, PartialEq)]
enum Topic {
    Position(StreamId),
    Lean(Side),
    Force(Side),
    Derived(String),
    Events,
    Unaligned(StreamId, usize),
    /// Visual aids (track point clouds) and foreign channels.
    Other,
}

impl Topic {
    fn parse(topic: &str) -> Self {
        let path = topic.trim_start_matches('/');
        if let Some(name) = path.strip_prefix("derived/") {
            return Topic::Derived(name.to_owned());
        }
        if path == "events" {
            return Topic::Events;
        }
        if let Some(rest) = path.strip_prefix("unaligned/") {
            if let Some((stream, k)) = rest.rsplit_once('/')
                && let (Some(id), Ok(k)) = (StreamId::from_path(stream), k.parse())
            {
                return Topic::Unaligned(id, k);
            }
            return Topic::Other;
        }
        match StreamId::from_path(path) {
            Some(id @ (StreamId::Igps(_) | StreamId::Lpm(_))) => Topic::Position(id),
            Some(StreamId::Lean(s)) => Topic::Lean(s),
            Some(StreamId::Force(s)) => Topic::Force(s),
            None => Topic::Other,
        }
    }
}

fn nanos(t: f64) -> u64 {
    (t * 1e9).round() as u64
}

fn seconds(ns: u64) -> f64 {
    ns as f64 / 1e9
}

fn timestamp(ns: u64) -> Timestamp {
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

fn frame_transform(child: &str, ns: u64, p: [f64; 3]) -> FrameTransform {
    FrameTransform {
        timestamp: Some(timestamp(ns)),
        parent_frame_id: "rink".into(),
        child_frame_id: child.into(),
        translation: Some(Vector3 {
            x: p[0],
            y: p[1],
            z: p[2],
        }),
        rotation: Some(Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }),
    }
}

/// Point clouds of a track, one per `TRACK_WINDOW` seconds, logged at each window's first sample.
fn track_clouds(track: &Track<3>) -> Vec<(u64, PointCloud)> {
    let field = |name: &str, offset: u32| PackedElementField {
        name: name.into(),
        offset,
        r#type: foxglove::messages::packed_element_field::NumericType::Float64 as i32,
    };
    let mut out = Vec::new();
    let mut start = 0;
    while start < track.len() {
        let t0 = track.t[start];
        let end = start + track.t[start..].partition_point(|&t| t < t0 + TRACK_WINDOW);
        let data: Vec<u8> = track.v[start..end]
            .iter()
            .flatten()
            .flat_map(|x| x.to_le_bytes())
            .collect();
        out.push((
            nanos(t0),
            PointCloud {
                timestamp: Some(timestamp(nanos(t0))),
                frame_id: "rink".into(),
                pose: Some(Pose {
                    position: Some(Vector3::default()),
                    orientation: Some(Quaternion {
                        x: 0.0,
                        y: 0.0,
                        z: 0.0,
                        w: 1.0,
                    }),
                }),
                point_stride: 24,
                fields: vec![field("x", 0), field("y", 8), field("z", 16)],
                data: data.into(),
            },
        ));
        start = end;
    }
    out
}

/// Accumulates channels and time-stamped messages, then writes them in log-time order
/// (or, streaming, writes each message as it comes).
struct Writer<W: std::io::Write + Seek> {
    mcap: mcap::Writer<W>,
    messages: Vec<(u64, u16, Vec<u8>)>,
    skater_schema: HashMap<&'static str, u16>,
    sequence: u32,
}

impl Writer<Cursor<Vec<u8>>> {
    fn new() -> mcap::McapResult<Self> {
        Writer::on(Cursor::new(Vec::new()))
    }

    fn finish(mut self) -> mcap::McapResult<Vec<u8>> {
        let mut messages = std::mem::take(&mut self.messages);
        messages.sort_by_key(|(ns, ch, _)| (*ns, *ch));
        for (ns, channel_id, data) in &messages {
            self.write_now(*channel_id, *ns, data)?;
        }
        self.mcap.finish()?;
        Ok(self.mcap.into_inner().into_inner())
    }
}

impl<W: std::io::Write + Seek> Writer<W> {
    fn on(out: W) -> mcap::McapResult<Self> {
        let options = WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .chunk_size(Some(CHUNK_SIZE))
            .profile("")
            .library(concat!("skater ", env!("CARGO_PKG_VERSION")));
        Ok(Self {
            mcap: options.create(out)?,
            messages: Vec::new(),
            skater_schema: HashMap::new(),
            sequence: 0,
        })
    }

    fn write_now(&mut self, channel_id: u16, ns: u64, data: &[u8]) -> mcap::McapResult<()> {
        self.sequence += 1;
        let header = MessageHeader {
            sequence: self.sequence,
            channel_id,
            log_time: ns,
            publish_time: ns,
        };
        self.mcap.write_to_known_channel(&header, data)
    }

    fn foxglove_channel<T: Encode>(
        &mut self,
        topic: &str,
        meta: &[(&str, &str)],
    ) -> mcap::McapResult<u16> {
        let schema = T::get_schema().expect("foxglove messages have schemas");
        let id = self
            .mcap
            .add_schema(&schema.name, &schema.encoding, &schema.data)?;
        self.channel(id, topic, meta)
    }

    fn skater_channel(
        &mut self,
        message: &'static str,
        topic: &str,
        meta: &[(&str, &str)],
    ) -> mcap::McapResult<u16> {
        let id = match self.skater_schema.get(message) {
            Some(id) => *id,
            None => {
                let id = self.mcap.add_schema(
                    &format!("skater.{message}"),
                    "protobuf",
                    &proto::descriptor_set(),
                )?;
                self.skater_schema.insert(message, id);
                id
            }
        };
        self.channel(id, topic, meta)
    }

    fn channel(
        &mut self,
        schema: u16,
        topic: &str,
        meta: &[(&str, &str)],
    ) -> mcap::McapResult<u16> {
        let meta: BTreeMap<String, String> = meta
            .iter()
            .map(|(k, v)| ((*k).into(), (*v).into()))
            .collect();
        self.mcap.add_channel(schema, topic, "protobuf", &meta)
    }

    fn push(&mut self, channel: u16, ns: u64, message: &impl prost::Message) {
        self.messages.push((ns, channel, message.encode_to_vec()));
    }

    /// The channel of measured stream `id`: topic `/<path>`, its schema and unit.
    fn stream_channel(&mut self, id: StreamId) -> mcap::McapResult<u16> {
        let topic = format!("/{}", id.path());
        match id {
            StreamId::Igps(_) => {
                self.foxglove_channel::<FrameTransform>(&topic, &[("unit", "m"), ("dims", "3")])
            }
            StreamId::Lpm(_) => {
                self.foxglove_channel::<FrameTransform>(&topic, &[("unit", "m"), ("dims", "2")])
            }
            StreamId::Lean(_) => self.skater_channel("Lean", &topic, &[("unit", "deg")]),
            StreamId::Force(_) => self.skater_channel("SkateForce", &topic, &[("unit", "N")]),
        }
    }

    /// Queues the samples of measured stream `id` on a new channel.
    fn stream(
        &mut self,
        id: StreamId,
        samples: impl IntoIterator<Item = (f64, [f64; 3])>,
    ) -> mcap::McapResult<()> {
        let ch = self.stream_channel(id)?;
        for (t, v) in samples {
            let ns = nanos(t);
            self.messages.push((ns, ch, sample_message(id, ns, v)));
        }
        Ok(())
    }

    fn positions(
        &mut self,
        topic: &str,
        child: &str,
        track: &Track<3>,
        meta: &[(&str, &str)],
    ) -> mcap::McapResult<()> {
        let ch = self.foxglove_channel::<FrameTransform>(topic, meta)?;
        for (t, p) in track.t.iter().zip(&track.v) {
            let ns = nanos(*t);
            self.push(ch, ns, &frame_transform(child, ns, *p));
        }
        Ok(())
    }
}

/// One sample of measured stream `id` as its message: positions x, y, z (LPM drops z), lean
/// roll in degrees, force f_n and f_lat.
fn sample_message(id: StreamId, ns: u64, v: [f64; 3]) -> Vec<u8> {
    match id {
        StreamId::Igps(_) => frame_transform(&id.path(), ns, v).encode_to_vec(),
        StreamId::Lpm(_) => frame_transform(&id.path(), ns, [v[0], v[1], 0.0]).encode_to_vec(),
        StreamId::Lean(_) => proto::Lean { roll_deg: v[0] }.encode_to_vec(),
        StreamId::Force(_) => proto::SkateForce {
            f_n: v[0],
            f_lat: v[1],
        }
        .encode_to_vec(),
    }
}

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
            .write_metadata(&Metadata {
                name: "session".into(),
                metadata: meta_map(meta),
            })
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
    pub fn sample(&mut self, id: StreamId, t: f64, v: [f64; 3]) -> Result<(), StoreError> {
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

    fn error(&self, e: mcap::McapError) -> StoreError {
        StoreError::Damaged {
            path: self.path.clone(),
            detail: format!("writing failed: {e}"),
        }
    }
}

fn meta_map(meta: &SessionMeta) -> BTreeMap<String, String> {
    [
        ("skater", meta.skater.clone()),
        ("mass", meta.mass.to_string()),
        ("date", meta.date.clone()),
        ("rink", meta.rink.clone()),
        ("setup", meta.setup.clone()),
        ("notes", meta.notes.clone()),
        ("synthetic", meta.synthetic.to_string()),
        ("max_gap", meta.max_gap.to_string()),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_owned(), v))
    .collect()
}

fn meta_from_map(map: &BTreeMap<String, String>) -> SessionMeta {
    let text = |k: &str| map.get(k).cloned().unwrap_or_default();
    let number = |k: &str| map.get(k).and_then(|v| v.parse().ok()).unwrap_or(0.0);
    SessionMeta {
        skater: text("skater"),
        mass: number("mass"),
        date: text("date"),
        rink: text("rink"),
        setup: text("setup"),
        notes: text("notes"),
        synthetic: map.get("synthetic").is_some_and(|v| v == "true"),
        max_gap: number("max_gap"),
    }
}

/// Encodes a recording as MCAP bytes.
pub fn encode(recording: &Recording) -> Result<Vec<u8>, StoreError> {
    encode_mcap(recording).map_err(|e| StoreError::Encode(e.to_string()))
}

fn encode_mcap(rec: &Recording) -> mcap::McapResult<Vec<u8>> {
    let mut w = Writer::new()?;
    w.mcap.write_metadata(&Metadata {
        name: "session".into(),
        metadata: meta_map(&rec.meta),
    })?;
    let reports: BTreeMap<String, String> = rec
        .reports
        .iter()
        .map(|(k, r)| {
            (
                k.clone(),
                serde_json::to_string(r).expect("reports serialize"),
            )
        })
        .collect();
    w.mcap.write_metadata(&Metadata {
        name: "cleaning".into(),
        metadata: reports,
    })?;
    let attachments = rec
        .plans
        .iter()
        .enumerate()
        .map(|(k, p)| (plan_attachment(k), p.to_json().into_bytes()))
        .chain(rec.attachments.iter().map(|(k, v)| (k.clone(), v.clone())));
    for (name, data) in attachments {
        let media_type = if name.ends_with(".json") {
            "application/json"
        } else {
            "application/octet-stream"
        };
        w.mcap.attach(&Attachment {
            log_time: 0,
            create_time: 0,
            name,
            media_type: media_type.into(),
            data: Cow::Owned(data),
        })?;
    }

    for (loc, track) in &rec.igps {
        let id = StreamId::Igps(*loc);
        w.stream(id, track.t.iter().copied().zip(track.v.iter().copied()))?;
        let topic = format!("/{}/track", id.path());
        let ch = w.foxglove_channel::<PointCloud>(&topic, &[("unit", "m")])?;
        for (ns, cloud) in track_clouds(track) {
            w.push(ch, ns, &cloud);
        }
    }
    for (loc, track) in &rec.lpm {
        let id = StreamId::Lpm(*loc);
        let flat = Track {
            t: track.t.clone(),
            v: track.v.iter().map(|p| [p[0], p[1], 0.0]).collect(),
        };
        w.stream(id, flat.t.iter().copied().zip(flat.v.iter().copied()))?;
        let topic = format!("/{}/track", id.path());
        let ch = w.foxglove_channel::<PointCloud>(&topic, &[("unit", "m")])?;
        for (ns, cloud) in track_clouds(&flat) {
            w.push(ch, ns, &cloud);
        }
    }
    for (side, track) in &rec.lean {
        let samples = track.v.iter().map(|v| [v[0], 0.0, 0.0]);
        w.stream(StreamId::Lean(*side), track.t.iter().copied().zip(samples))?;
    }
    for (side, track) in &rec.force {
        let samples = track.v.iter().map(|v| [v[0], v[1], 0.0]);
        w.stream(StreamId::Force(*side), track.t.iter().copied().zip(samples))?;
    }
    for (name, track) in &rec.derived {
        let ch = w.skater_channel("Scalar", &format!("/derived/{name}"), &[])?;
        for (t, v) in track.t.iter().zip(&track.v) {
            w.push(ch, nanos(*t), &proto::Scalar { value: v[0] });
        }
    }
    if !rec.events.is_empty() {
        let ch = w.skater_channel("Event", "/events", &[])?;
        for e in &rec.events {
            let msg = match e {
                Event::Stroke { side, .. } => proto::Event {
                    kind: "stroke".into(),
                    side: side.name().into(),
                    ..Default::default()
                },
                Event::Straight { t1, .. } => proto::Event {
                    kind: "straight".into(),
                    t1: *t1,
                    ..Default::default()
                },
                Event::Bookmark { label, .. } => proto::Event {
                    kind: "bookmark".into(),
                    label: label.clone(),
                    ..Default::default()
                },
            };
            w.push(ch, nanos(e.t()), &msg);
        }
    }
    for seg in &rec.unaligned {
        let path = seg.stream.path();
        let topic = format!("/unaligned/{path}/{}", seg.index);
        w.positions(
            &topic,
            &format!("unaligned/{path}/{}", seg.index),
            &seg.positions,
            &[("clock", "own clock after a reset")],
        )?;
    }
    w.finish()
}

/// Writes a recording to `path` atomically.
pub fn save(recording: &Recording, path: &Path) -> Result<(), StoreError> {
    let bytes = encode(recording)?;
    write_atomic(path, |w| w.write_all(&bytes)).map_err(|source| StoreError::Io {
        path: path.to_owned(),
        source,
    })
}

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
        sort_tracks(&mut rec, &mut self.warnings);
        Ok(rec)
    }

    /// Reads only the messages with `t0 ≤ t < t1`, touching only the chunks that overlap the
    /// window (metadata and attachments come along). Falls back to a full read without an index.
    pub fn read_window(&mut self, t0: f64, t1: f64) -> Result<Recording, StoreError> {
        let Some(summary) = &self.summary else {
            let full = self.read()?;
            return Ok(window(&full, t0, t1));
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
            .starting_at(nanos(t0.max(0.0)))
            .ending_before(nanos(t1.max(0.0)))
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
        sort_tracks(&mut rec, &mut self.warnings);
        Ok(rec)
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

fn decode_message(
    rec: &mut Recording,
    topic: &Topic,
    ns: u64,
    data: &[u8],
) -> Result<(), prost::DecodeError> {
    let t = seconds(ns);
    let position = |data: &[u8]| -> Result<[f64; 3], prost::DecodeError> {
        let tr = FrameTransform::decode(data)?
            .translation
            .unwrap_or_default();
        Ok([tr.x, tr.y, tr.z])
    };
    match topic {
        Topic::Position(StreamId::Igps(l)) => {
            rec.igps.entry(*l).or_default().push(t, position(data)?)
        }
        Topic::Position(StreamId::Lpm(l)) => {
            let p = position(data)?;
            rec.lpm.entry(*l).or_default().push(t, [p[0], p[1]]);
        }
        Topic::Lean(s) => rec
            .lean
            .entry(*s)
            .or_default()
            .push(t, [proto::Lean::decode(data)?.roll_deg]),
        Topic::Force(s) => {
            let f = proto::SkateForce::decode(data)?;
            rec.force.entry(*s).or_default().push(t, [f.f_n, f.f_lat]);
        }
        Topic::Derived(name) => rec
            .derived
            .entry(name.clone())
            .or_default()
            .push(t, [proto::Scalar::decode(data)?.value]),
        Topic::Events => {
            let e = proto::Event::decode(data)?;
            let side = match e.side.as_str() {
                "right" => Side::Right,
                _ => Side::Left,
            };
            rec.events.push(match e.kind.as_str() {
                "stroke" => Event::Stroke { t, side },
                "straight" => Event::Straight { t, t1: e.t1 },
                _ => Event::Bookmark { t, label: e.label },
            });
        }
        Topic::Unaligned(stream, index) => {
            let p = position(data)?;
            match rec
                .unaligned
                .iter_mut()
                .find(|s| s.stream == *stream && s.index == *index)
            {
                Some(seg) => seg.positions.push(t, p),
                None => rec.unaligned.push(UnalignedSegment {
                    stream: *stream,
                    index: *index,
                    positions: Track {
                        t: vec![t],
                        v: vec![p],
                    },
                }),
            }
        }
        Topic::Position(_) | Topic::Other => {}
    }
    Ok(())
}

fn apply_metadata(rec: &mut Recording, m: &Metadata) {
    match m.name.as_str() {
        "session" => rec.meta = meta_from_map(&m.metadata),
        "cleaning" => {
            for (k, v) in &m.metadata {
                if let Ok(r) = serde_json::from_str::<CleaningReport>(v) {
                    rec.reports.insert(k.clone(), r);
                }
            }
        }
        _ => {}
    }
}

fn apply_attachment(rec: &mut Recording, name: &str, data: &[u8]) -> Result<(), String> {
    let index = name
        .strip_prefix("stroke-plan-")
        .and_then(|n| n.strip_suffix(".json"))
        .and_then(|k| k.parse::<usize>().ok());
    if let Some(k) = index {
        let text = std::str::from_utf8(data).map_err(|e| format!("{name}: {e}"))?;
        let plan = StrokePlan::from_json(text).map_err(|e| format!("{name}: {e}"))?;
        if rec.plans.len() <= k {
            rec.plans.resize(k + 1, plan.clone());
        }
        rec.plans[k] = plan;
    } else {
        rec.attachments.insert(name.to_owned(), data.to_vec());
    }
    Ok(())
}

/// Tracks must be time-ordered; files from other writers may interleave, so sort and say so.
fn sort_tracks(rec: &mut Recording, warnings: &mut Vec<String>) {
    fn sort<const N: usize>(name: &str, tr: &mut Track<N>, warnings: &mut Vec<String>) {
        if tr.t.windows(2).all(|w| w[0] < w[1]) {
            return;
        }
        let mut pairs: Vec<(f64, [f64; N])> =
            tr.t.iter().copied().zip(tr.v.iter().copied()).collect();
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        pairs.dedup_by(|a, b| a.0 == b.0);
        (tr.t, tr.v) = pairs.into_iter().unzip();
        warnings.push(format!("{name}: messages were out of time order; sorted"));
    }
    for (l, tr) in rec.igps.iter_mut() {
        sort(&StreamId::Igps(*l).path(), tr, warnings);
    }
    for (l, tr) in rec.lpm.iter_mut() {
        sort(&StreamId::Lpm(*l).path(), tr, warnings);
    }
    for (s, tr) in rec.lean.iter_mut() {
        sort(&StreamId::Lean(*s).path(), tr, warnings);
    }
    for (s, tr) in rec.force.iter_mut() {
        sort(&StreamId::Force(*s).path(), tr, warnings);
    }
    for (name, tr) in rec.derived.iter_mut() {
        sort(name, tr, warnings);
    }
    rec.events.sort_by(|a, b| a.t().total_cmp(&b.t()));
}

/// The part of a recording with `t0 ≤ t < t1`.
pub fn window(rec: &Recording, t0: f64, t1: f64) -> Recording {
    Recording {
        igps: rec
            .igps
            .iter()
            .map(|(k, v)| (*k, v.window(t0, t1)))
            .collect(),
        lpm: rec
            .lpm
            .iter()
            .map(|(k, v)| (*k, v.window(t0, t1)))
            .collect(),
        lean: rec
            .lean
            .iter()
            .map(|(k, v)| (*k, v.window(t0, t1)))
            .collect(),
        force: rec
            .force
            .iter()
            .map(|(k, v)| (*k, v.window(t0, t1)))
            .collect(),
        derived: rec
            .derived
            .iter()
            .map(|(k, v)| (k.clone(), v.window(t0, t1)))
            .collect(),
        events: rec
            .events
            .iter()
            .filter(|e| (t0..t1).contains(&e.t()))
            .cloned()
            .collect(),
        unaligned: Vec::new(),
        meta: rec.meta.clone(),
        reports: rec.reports.clone(),
        plans: rec.plans.clone(),
        attachments: rec.attachments.clone(),
    }
}
