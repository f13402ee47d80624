//! One message into the recording it belongs to.

use super::messages::{
    DecodeError, Encoding, event_fields, event_from, position, sample_values, scalar_value,
};
use super::topic::Topic;
use crate::recording::{Event, Recording, Track, UnalignedSegment, clock};

/// Adds the message `data` logged at `ns` on a channel of `topic` whose messages are
/// encoded as `encoding` to `rec`.
pub(super) fn decode_message(
    rec: &mut Recording,
    topic: &Topic,
    encoding: Encoding,
    ns: u64,
    data: &[u8],
) -> Result<(), DecodeError> {
    let t = clock::seconds(ns);
    match topic {
        Topic::Stream(id) => {
            let v = sample_values(*id, encoding, data)?;
            if !v.iter().all(|x| x.is_finite()) {
                return Err(DecodeError::NotFinite(id.path()));
            }
            rec.push_sample(*id, t, v)
        }
        Topic::Derived(name) => {
            let value = scalar_value(encoding, data)?;
            rec.derived
                .entry(name.clone())
                .or_default()
                .push(t, [value])
        }
        Topic::Events => {
            let event = event_from(t, event_fields(encoding, data)?);
            if let Event::Straight { t1, .. } = event
                && !(t1 >= t && clock::representable(t1))
            {
                return Err(DecodeError::StraightEnd { t, t1 });
            }
            rec.events.push(event)
        }
        Topic::Unaligned(stream, index) => {
            let p = position(encoding, data)?;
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
        Topic::CentreOfMass => {
            let p = position(encoding, data)?;
            rec.com.get_or_insert_default().positions.push(t, p)
        }
        // Frames go to their clip through the reader, which knows the channel's metadata.
        Topic::Track | Topic::Foreign | Topic::Video(_) => {}
    }
    Ok(())
}
