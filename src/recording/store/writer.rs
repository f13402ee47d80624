//! Writing a whole recording: channels and their messages, queued and written in log-time
//! order, chunked and compressed.

use super::StoreError;
use super::messages::{event_message, frame_transform, nanos, sample_message, track_clouds};
use super::metadata::write_header;
use super::schema;
use super::topic::COM_TOPIC;
use crate::files::write_atomic;
use crate::recording::foreign::ForeignChannel;
use crate::recording::video::Video;
use crate::recording::{Recording, StreamId, Track};
use foxglove::Encode;
use foxglove::messages::{CompressedVideo, FrameTransform, PointCloud};
use mcap::WriteOptions;
use mcap::records::MessageHeader;
use std::cmp::Reverse;
use std::collections::{BTreeMap, BinaryHeap, HashMap};
use std::io::{Cursor, Seek};
use std::path::Path;

/// Target uncompressed chunk size: small enough that a 1 s window decodes in a few ms.
const CHUNK_SIZE: u64 = 256 * 1024;

/// Accumulates channels and time-stamped messages, then writes them in log-time order
/// (or, streaming, writes each message as it comes).
pub(super) struct Writer<W: std::io::Write + Seek> {
    pub(super) mcap: mcap::Writer<W>,
    messages: Vec<Message>,
    skater_schema: HashMap<&'static str, u16>,
    sequence: u32,
}

impl Writer<Cursor<Vec<u8>>> {
    fn new() -> mcap::McapResult<Self> {
        Writer::on(Cursor::new(Vec::new()))
    }

    /// Writes the queued messages and `streams` (each already in time order, encoded as
    /// they are written: a long recording is never held twice in memory) merged in
    /// log-time order, ties by channel.
    fn finish(mut self, streams: Vec<MessageStream<'_>>) -> mcap::McapResult<Vec<u8>> {
        let mut queued = std::mem::take(&mut self.messages);
        queued.sort_by_key(|m| (m.log_time, m.channel));
        let mut sources: Vec<MessageStream<'_>> = vec![Box::new(queued.into_iter())];
        sources.extend(streams);
        let mut next: Vec<Option<Message>> = sources.iter_mut().map(Iterator::next).collect();
        let mut heap: BinaryHeap<Reverse<(u64, u16, usize)>> = (next.iter().enumerate())
            .filter_map(|(k, m)| m.as_ref().map(|m| Reverse((m.log_time, m.channel, k))))
            .collect();
        while let Some(Reverse((_, _, k))) = heap.pop() {
            let message = next[k].take().expect("a message waits for each entry");
            self.write_message(&message)?;
            next[k] = sources[k].next();
            if let Some(m) = &next[k] {
                heap.push(Reverse((m.log_time, m.channel, k)));
            }
        }
        self.mcap.finish()?;
        Ok(self.mcap.into_inner().into_inner())
    }
}

/// A message to write: log time [ns], channel, encoded bytes, and for another writer's
/// message the publish time [ns] and sequence number it came with.
struct Message {
    log_time: u64,
    channel: u16,
    data: Vec<u8>,
    kept: Option<(u64, u32)>,
}

impl Message {
    fn new(log_time: u64, channel: u16, data: Vec<u8>) -> Self {
        Self {
            log_time,
            channel,
            data,
            kept: None,
        }
    }
}

/// Messages of one channel in time order, encoded on demand.
type MessageStream<'a> = Box<dyn Iterator<Item = Message> + 'a>;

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

    /// Writes `message`: another writer's with the header it came with, this project's
    /// numbered in writing order.
    fn write_message(&mut self, message: &Message) -> mcap::McapResult<()> {
        match message.kept {
            Some((publish_time, sequence)) => {
                let header = MessageHeader {
                    sequence,
                    channel_id: message.channel,
                    log_time: message.log_time,
                    publish_time,
                };
                self.mcap.write_to_known_channel(&header, &message.data)
            }
            None => self.write_now(message.channel, message.log_time, &message.data),
        }
    }

    /// Declares another writer's channel as it was (schema, encoding, metadata) and queues
    /// its messages with their own headers.
    fn foreign_channel(&mut self, channel: &ForeignChannel) -> mcap::McapResult<()> {
        let schema = match &channel.schema {
            Some(s) => self.mcap.add_schema(&s.name, &s.encoding, &s.data)?,
            None => 0,
        };
        let id = (self.mcap).add_channel(
            schema,
            &channel.topic,
            &channel.message_encoding,
            &channel.metadata,
        )?;
        self.messages
            .extend(channel.messages.iter().map(|m| Message {
                log_time: m.log_time,
                channel: id,
                data: m.data.clone(),
                kept: Some((m.publish_time, m.sequence)),
            }));
        Ok(())
    }

    /// A camera's clip: channel `/video/<camera>` (`foxglove.CompressedVideo`, its offset,
    /// sync, source and size in the channel metadata), one message per frame.
    fn video_channel(&mut self, video: &Video) -> mcap::McapResult<()> {
        let ch = self.video_channel_of(video)?;
        for frame in &video.frames {
            let ns = nanos(frame.t.max(0.0));
            self.push(ch, ns, &video_message(video, ns, &frame.data));
        }
        Ok(())
    }

    /// Declares the channel of `video`'s camera (its frames aside).
    pub(super) fn video_channel_of(&mut self, video: &Video) -> mcap::McapResult<u16> {
        let offset = video.offset.to_string();
        let (width, height) = (video.width.to_string(), video.height.to_string());
        let meta = [
            ("offset", offset.as_str()),
            ("sync", video.sync.as_str()),
            ("source", video.source.as_str()),
            ("width", width.as_str()),
            ("height", height.as_str()),
        ];
        let topic = format!("/video/{}", video.camera);
        self.foxglove_channel::<CompressedVideo>(&topic, &meta)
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
        (self.messages).push(Message::new(ns, channel, message.encode_to_vec()));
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
    let mut streams: Vec<MessageStream<'_>> = Vec::new();
    for (id, track) in rec.streams() {
        let ch = w.stream_channel(id)?;
        let messages = track.times().iter().enumerate().map(move |(i, t)| {
            let ns = nanos(*t);
            Message::new(ns, ch, sample_message(id, ns, track.row(i)))
        });
        if track.times().is_sorted() {
            streams.push(Box::new(messages));
        } else {
            // Out of order (a recording built by hand): queued and sorted with the rest.
            w.messages.extend(messages);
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
    if let Some(com) = &rec.com {
        let method: Vec<(&str, &str)> = (com.method.iter())
            .map(|(k, v)| (k.as_str(), v.as_str()))
            .collect();
        w.positions(COM_TOPIC, "com/body", &com.positions, &method)?;
    }
    for video in &rec.videos {
        w.video_channel(video)?;
    }
    for channel in &rec.foreign.channels {
        w.foreign_channel(channel)?;
    }
    w.finish(streams)
}

/// One frame of `video` as the message logged at `ns`.
pub(super) fn video_message(video: &Video, ns: u64, data: &[u8]) -> CompressedVideo {
    CompressedVideo {
        timestamp: Some(super::messages::timestamp(ns)),
        frame_id: video.camera.clone(),
        data: data.to_vec().into(),
        format: video.format.clone(),
    }
}

/// Writes a recording to `path` atomically.
pub fn save(recording: &Recording, path: &Path) -> Result<(), StoreError> {
    let bytes = encode(recording)?;
    write_atomic(path, |w| w.write_all(&bytes)).map_err(|source| StoreError::Io {
        path: path.to_owned(),
        source,
    })
}
