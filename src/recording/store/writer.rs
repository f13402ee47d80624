//! Writing a whole recording: channels and their messages, queued and written in log-time
//! order, chunked and compressed.

use super::StoreError;
use super::messages::{event_message, frame_transform, nanos, sample_message, track_clouds};
use super::metadata::write_header;
use super::schema;
use crate::files::write_atomic;
use crate::recording::{Recording, StreamId, Track};
use foxglove::Encode;
use foxglove::messages::{FrameTransform, PointCloud};
use mcap::WriteOptions;
use mcap::records::MessageHeader;
use std::collections::{BTreeMap, HashMap};
use std::io::{Cursor, Seek};
use std::path::Path;

/// Target uncompressed chunk size: small enough that a 1 s window decodes in a few ms.
const CHUNK_SIZE: u64 = 256 * 1024;

/// Accumulates channels and time-stamped messages, then writes them in log-time order
/// (or, streaming, writes each message as it comes).
pub(super) struct Writer<W: std::io::Write + Seek> {
    pub(super) mcap: mcap::Writer<W>,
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
    pub(super) fn on(out: W) -> mcap::McapResult<Self> {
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

    pub(super) fn write_now(
        &mut self,
        channel_id: u16,
        ns: u64,
        data: &[u8],
    ) -> mcap::McapResult<()> {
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
                    &schema::descriptor_set(),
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
    pub(super) fn stream_channel(&mut self, id: StreamId) -> mcap::McapResult<u16> {
        let topic = format!("/{}", id.path());
        match id {
            StreamId::Igps(_) | StreamId::Mocap(_) => {
                self.foxglove_channel::<FrameTransform>(&topic, &[("unit", "m"), ("dims", "3")])
            }
            StreamId::Lpm(_) => {
                self.foxglove_channel::<FrameTransform>(&topic, &[("unit", "m"), ("dims", "2")])
            }
            StreamId::Lean(_) => self.skater_channel("Lean", &topic, &[("unit", "deg")]),
            StreamId::Force(_) => self.skater_channel("SkateForce", &topic, &[("unit", "N")]),
        }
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

/// Encodes a recording as MCAP bytes.
pub fn encode(recording: &Recording) -> Result<Vec<u8>, StoreError> {
    encode_mcap(recording).map_err(|e| StoreError::Encode(e.to_string()))
}

fn encode_mcap(rec: &Recording) -> mcap::McapResult<Vec<u8>> {
    let mut w = Writer::new()?;
    write_header(&mut w.mcap, rec)?;
    for (id, track) in rec.streams() {
        let ch = w.stream_channel(id)?;
        for (i, t) in track.times().iter().enumerate() {
            let ns = nanos(*t);
            w.messages
                .push((ns, ch, sample_message(id, ns, track.row(i))));
        }
        if id.is_position() {
            let topic = format!("/{}/track", id.path());
            let ch = w.foxglove_channel::<PointCloud>(&topic, &[("unit", "m")])?;
            for (ns, cloud) in track_clouds(track) {
                w.push(ch, ns, &cloud);
            }
        }
    }
    for (name, track) in &rec.derived {
        let ch = w.skater_channel("Scalar", &format!("/derived/{name}"), &[])?;
        for (t, v) in track.t.iter().zip(&track.v) {
            w.push(ch, nanos(*t), &schema::Scalar { value: v[0] });
        }
    }
    if !rec.events.is_empty() {
        let ch = w.skater_channel("Event", "/events", &[])?;
        for e in &rec.events {
            w.push(ch, nanos(e.t()), &event_message(e));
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
