//! One message into the recording it belongs to.

use super::messages::{event_from, position, sample_values, seconds};
use super::schema;
use super::topic::Topic;
use crate::recording::{Event, Recording, Track, UnalignedSegment, clock};
use prost::Message as _;

/// Adds the message `data` logged at `ns` on a channel of `topic` to `rec`.
pub(super) fn decode_message(
    rec: &mut Recording,
    topic: &Topic,
    ns: u64,
    data: &[u8],
) -> Result<(), String> {
    let t = seconds(ns);
    let decoded = |e: prost::DecodeError| e.to_string();
    match topic {
        Topic::Stream(id) => {
            let v = sample_values(*id, data).map_err(decoded)?;
            if !v.iter().all(|x| x.is_finite()) {
                return Err(format!("a value of {} is not finite", id.path()));
            }
            rec.push_sample(*id, t, v)
        }
        Topic::Derived(name) => rec
            .derived
            .entry(name.clone())
            .or_default()
            .push(t, [schema::Scalar::decode(data).map_err(decoded)?.value]),
        Topic::Events => {
            let event = event_from(t, schema::Event::decode(data).map_err(decoded)?);
            if let Event::Straight { t1, .. } = event
                && !(t1 >= t && clock::representable(t1))
            {
                return Err(format!("a straight from {t} s that ends at {t1} s"));
            }
            rec.events.push(event)
        }
        Topic::Unaligned(stream, index) => {
            let p = position(data).map_err(decoded)?;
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
        Topic::Track | Topic::Foreign => {}
    }
    Ok(())
}
