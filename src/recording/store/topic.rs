//! What a channel carries, from its topic.

use crate::recording::StreamId;

/// The topic of the centre-of-mass estimate.
pub(super) const COM_TOPIC: &str = "/com/body";

/// What a channel carries, parsed once from its topic.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Topic {
    /// A measured stream, one sample per message.
    Stream(StreamId),
    Derived(String),
    Events,
    Unaligned(StreamId, usize),
    /// A position stream's track as a point cloud: a visual aid, written afresh.
    Track,
    /// The centre-of-mass estimate (`/com/body`).
    CentreOfMass,
    /// A camera's video (`/video/<camera>`).
    Video(String),
    /// Another writer's channel: kept as it is.
    Foreign,
}

impl Topic {
    pub(super) fn parse(topic: &str) -> Self {
        let path = topic.trim_start_matches('/');
        if let Some(name) = path.strip_prefix("derived/") {
            return Topic::Derived(name.to_owned());
        }
        if path == "events" {
            return Topic::Events;
        }
        if path == COM_TOPIC.trim_start_matches('/') {
            return Topic::CentreOfMass;
        }
        if let Some(camera) = path.strip_prefix("video/")
            && !camera.is_empty()
            && !camera.contains('/')
        {
            return Topic::Video(camera.to_owned());
        }
        if let Some(rest) = path.strip_prefix("unaligned/") {
            if let Some((stream, k)) = rest.rsplit_once('/')
                && let (Some(id), Ok(k)) = (StreamId::from_path(stream), k.parse())
            {
                return Topic::Unaligned(id, k);
            }
            return Topic::Foreign;
        }
        if let Some(stream) = path.strip_suffix("/track")
            && StreamId::from_path(stream).is_some_and(|id| id.is_position())
        {
            return Topic::Track;
        }
        StreamId::from_path(path).map_or(Topic::Foreign, Topic::Stream)
    }
}
