//! One message into the recording it belongs to.

use super::messages::{event_from, position, sample_values, seconds};
use super::schema;
use super::topic::Topic;
use crate::recording::{Recording, Track, UnalignedSegment};
use prost::Message as _;

/// Adds the message `data` logged at `ns` on a channel of `topic` to `rec`.
pub(super) fn decode_message(
    rec: &mut Recording,
    topic: &Topic,
    ns: u64,
    data: &[u8],
) -> Result<(), prost::DecodeError> {
    let t = seconds(ns);
    match topic {
        Topic::Stream(id) => rec.push_sample(*id, t, sample_values(*id, data)?),
        Topic::Derived(name) => rec
            .derived
            .entry(name.clone())
            .or_default()
            .push(t, [schema::Scalar::decode(data)?.value]),
        Topic::Events => rec.events.push(event_from(t, schema::Event::decode(data)?)),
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
        Topic::Other => {}
    }
    Ok(())
}
