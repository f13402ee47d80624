//! One sample, track or event as its MCAP message, and the time stamps they carry.

use super::schema;
use crate::model::Side;
use crate::recording::video::{VideoFrame, is_idr};
use crate::recording::{AnyTrack, Event, MAX_WIDTH, StreamId};
use foxglove::messages::{
    CompressedVideo, FrameTransform, PackedElementField, PointCloud, Pose, Quaternion, Timestamp,
    Vector3,
};
use prost::Message as _;

/// Seconds of track per PointCloud message.
const TRACK_WINDOW: f64 = 10.0;

pub(super) use crate::recording::clock::nanos;

pub(super) fn timestamp(ns: u64) -> Timestamp {
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

/// A position as a pose in the rink frame.
pub(super) fn frame_transform(child: &str, ns: u64, p: [f64; 3]) -> FrameTransform {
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

/// Point clouds of a position track (x, y and z, zero for a 2D track), one per
/// `TRACK_WINDOW` seconds, logged at each window's first sample.
pub(super) fn track_clouds(track: &dyn AnyTrack) -> Vec<(u64, PointCloud)> {
    let field = |name: &str, offset: u32| PackedElementField {
        name: name.into(),
        offset,
        r#type: foxglove::messages::packed_element_field::NumericType::Float64 as i32,
    };
    let mut out = Vec::new();
    let mut start = 0;
    let t = track.times();
    while start < t.len() {
        let t0 = t[start];
        // At least one sample per cloud, whatever the times (a loop that cannot stall).
        let end = start
            + t[start..]
                .partition_point(|&t| t < t0 + TRACK_WINDOW)
                .max(1);
        let data: Vec<u8> = (start..end)
            .flat_map(|i| track.row(i))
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

/// One sample of measured stream `id` as its message: positions x, y, z (LPM drops z), lean
/// roll in degrees, force f_n and f_lat.
pub(super) fn sample_message(id: StreamId, ns: u64, v: [f64; MAX_WIDTH]) -> Vec<u8> {
    match id {
        StreamId::Igps(_) | StreamId::Mocap(_) => {
            frame_transform(&id.path(), ns, v).encode_to_vec()
        }
        StreamId::Lpm(_) => frame_transform(&id.path(), ns, [v[0], v[1], 0.0]).encode_to_vec(),
        StreamId::Lean(_) => schema::Lean { roll_deg: v[0] }.encode_to_vec(),
        StreamId::Force(_) => schema::SkateForce {
            f_n: v[0],
            f_lat: v[1],
        }
        .encode_to_vec(),
    }
}

/// An event as its message (its time is the log time).
pub(super) fn event_message(event: &Event) -> schema::Event {
    match event {
        Event::Stroke { side, .. } => schema::Event {
            kind: "stroke".into(),
            side: side.name().into(),
            ..Default::default()
        },
        Event::Straight { t1, .. } => schema::Event {
            kind: "straight".into(),
            t1: *t1,
            ..Default::default()
        },
        Event::LiftOff { side, .. } => schema::Event {
            kind: "lift_off".into(),
            side: side.name().into(),
            ..Default::default()
        },
        Event::Bookmark { label, .. } => schema::Event {
            kind: "bookmark".into(),
            label: label.clone(),
            ..Default::default()
        },
    }
}

/// The event of a message logged at `t`.
pub(super) fn event_from(t: f64, message: schema::Event) -> Event {
    let side = match message.side.as_str() {
        "right" => Side::Right,
        _ => Side::Left,
    };
    match message.kind.as_str() {
        "stroke" => Event::Stroke { t, side },
        "straight" => Event::Straight { t, t1: message.t1 },
        "lift_off" => Event::LiftOff { t, side },
        _ => Event::Bookmark {
            t,
            label: message.label,
        },
    }
}

/// How a channel's messages are encoded (its `message_encoding`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Encoding {
    Protobuf,
    /// JSON objects with the protobuf schema's field names (Foxglove's JSON schemas).
    Json,
}

impl Encoding {
    /// The encoding named `name`, or the reason it cannot be read.
    pub(super) fn of(name: &str) -> Result<Self, DecodeError> {
        match name {
            "protobuf" => Ok(Self::Protobuf),
            "json" => Ok(Self::Json),
            "cdr" | "ros1" | "flatbuffer" | "cbor" | "msgpack" => {
                Err(DecodeError::OtherEncoding(name.into()))
            }
            other => Err(DecodeError::UnknownEncoding(other.into())),
        }
    }
}

/// Why a message did not decode (the text is also the key under which such messages are
/// counted).
#[derive(Debug, thiserror::Error)]
pub(super) enum DecodeError {
    #[error("messages encoded as `{0}` (this reader decodes protobuf and JSON)")]
    OtherEncoding(String),
    #[error("messages of the unknown encoding `{0}`")]
    UnknownEncoding(String),
    #[error("{0}")]
    Protobuf(#[from] prost::DecodeError),
    #[error("a JSON message that is not an object")]
    NotAnObject,
    #[error("JSON: {0}")]
    Json(#[from] serde_json::Error),
    #[error("a JSON message without the number `{0}`")]
    MissingNumber(String),
    #[error("a pose without a translation")]
    NoTranslation,
    #[error("a JSON pose without a translation")]
    JsonNoTranslation,
    #[error("a JSON event without its `kind`")]
    NoKind,
    #[error("video frames that are not protobuf")]
    VideoNotProtobuf,
    #[error("an empty frame")]
    EmptyFrame,
    #[error("a value of {0} is not finite")]
    NotFinite(String),
    #[error("a straight from {t} s that ends at {t1} s")]
    StraightEnd { t: f64, t1: f64 },
}

/// Why a message did not decode.
type DecodeResult<T> = Result<T, DecodeError>;

/// The JSON object of a message, or why it is not one.
fn json_object(data: &[u8]) -> DecodeResult<serde_json::Map<String, serde_json::Value>> {
    match serde_json::from_slice(data) {
        Ok(serde_json::Value::Object(map)) => Ok(map),
        Ok(_) => Err(DecodeError::NotAnObject),
        Err(e) => Err(DecodeError::Json(e)),
    }
}

/// The number `object[name]`, or why it is missing.
fn json_number(
    object: &serde_json::Map<String, serde_json::Value>,
    name: &str,
) -> DecodeResult<f64> {
    (object.get(name).and_then(serde_json::Value::as_f64))
        .ok_or_else(|| DecodeError::MissingNumber(name.into()))
}

/// The position a pose message carries; a pose without a translation is no position.
pub(super) fn position(encoding: Encoding, data: &[u8]) -> DecodeResult<[f64; 3]> {
    match encoding {
        Encoding::Protobuf => {
            let pose = FrameTransform::decode(data)?;
            let tr = pose.translation.ok_or(DecodeError::NoTranslation)?;
            Ok([tr.x, tr.y, tr.z])
        }
        Encoding::Json => {
            let object = json_object(data)?;
            let Some(serde_json::Value::Object(tr)) = object.get("translation") else {
                return Err(DecodeError::JsonNoTranslation);
            };
            Ok([
                json_number(tr, "x")?,
                json_number(tr, "y")?,
                json_number(tr, "z")?,
            ])
        }
    }
}

/// The values of a sample message of stream `id` (the inverse of [`sample_message`]).
/// In protobuf a value of exactly 0 is not written, so an empty lean or force message is
/// a zero; in JSON every field must be there.
pub(super) fn sample_values(
    id: StreamId,
    encoding: Encoding,
    data: &[u8],
) -> DecodeResult<[f64; MAX_WIDTH]> {
    match (id, encoding) {
        (StreamId::Igps(_) | StreamId::Lpm(_) | StreamId::Mocap(_), _) => position(encoding, data),
        (StreamId::Lean(_), Encoding::Protobuf) => {
            Ok([schema::Lean::decode(data)?.roll_deg, 0.0, 0.0])
        }
        (StreamId::Force(_), Encoding::Protobuf) => {
            let f = schema::SkateForce::decode(data)?;
            Ok([f.f_n, f.f_lat, 0.0])
        }
        (StreamId::Lean(_), Encoding::Json) => {
            Ok([json_number(&json_object(data)?, "roll_deg")?, 0.0, 0.0])
        }
        (StreamId::Force(_), Encoding::Json) => {
            let object = json_object(data)?;
            Ok([
                json_number(&object, "f_n")?,
                json_number(&object, "f_lat")?,
                0.0,
            ])
        }
    }
}

/// The value of a derived series' message.
pub(super) fn scalar_value(encoding: Encoding, data: &[u8]) -> DecodeResult<f64> {
    match encoding {
        Encoding::Protobuf => Ok(schema::Scalar::decode(data)?.value),
        Encoding::Json => json_number(&json_object(data)?, "value"),
    }
}

/// The event message's fields.
pub(super) fn event_fields(encoding: Encoding, data: &[u8]) -> DecodeResult<schema::Event> {
    match encoding {
        Encoding::Protobuf => Ok(schema::Event::decode(data)?),
        Encoding::Json => {
            let object = json_object(data)?;
            let text = |name: &str| {
                (object.get(name).and_then(serde_json::Value::as_str))
                    .unwrap_or_default()
                    .to_owned()
            };
            let kind = text("kind");
            if kind.is_empty() {
                return Err(DecodeError::NoKind);
            }
            Ok(schema::Event {
                kind,
                side: text("side"),
                t1: (object.get("t1").and_then(serde_json::Value::as_f64)).unwrap_or_default(),
                label: text("label"),
            })
        }
    }
}

/// A `foxglove.CompressedVideo` message logged at `t` [s]: its format and frame. Its bytes
/// have no JSON form this reader takes.
pub(super) fn video_frame(
    encoding: Encoding,
    t: f64,
    data: &[u8],
) -> DecodeResult<(String, VideoFrame)> {
    if encoding != Encoding::Protobuf {
        return Err(DecodeError::VideoNotProtobuf);
    }
    let message = CompressedVideo::decode(data)?;
    if message.data.is_empty() {
        return Err(DecodeError::EmptyFrame);
    }
    let frame = VideoFrame {
        t,
        keyframe: is_idr(&message.data),
        data: std::sync::Arc::from(&message.data[..]),
    };
    Ok((message.format, frame))
}
