//! Rerun in and out (rerun 0.36). [`export`] logs a session and its model runs to a viewer or
//! an `.rrd` file; [`ingest`] runs a Rerun gRPC server that stock SDKs connect to and turns the
//! measured tracks they stream into recording samples.
//!
//! Entity paths (all on the `time` timeline, seconds from session start):
//! - `rink/…`: static line strips of the track and its markings.
//! - `skater/igps/{upper_body,left_skate,right_skate}`, `skater/lpm/…`: measured positions
//!   (Points3D per sample; `…/track`: static LineStrips3D per straight, broken at gaps). The
//!   same paths are read by [`ingest`].
//! - `skater/model/upper_body`, `skater/model/skate`: the model's upper body and active skate
//!   (Points3D per sample), `skater/model/trajectory`: static LineStrips3D per straight.
//! - `skater/forces/{left,right}`: the model's ice force on that skate (Arrows3D, 1 m per 1000 N).
//! - `plots/speed/{model,igps}`, `plots/f_n/{model,left,right}`, `plots/lean/{model,left,right}`,
//!   `plots/power/{p_h,p_w}`, `plots/residuals/{x_b,y_b,vx_b,vy_b,f_n}` and `plots/J`: Scalars
//!   with SeriesLines styling (residuals at each straight's end).
//! - `video/<camera>`: each camera clip as a VideoStream (codec H.264 static, one Annex B
//!   sample per frame at its session time, with its keyframe flag), in a 2D view under the
//!   3D view ([`video`]). Not read by [`ingest`] yet.
//!
//! Read by [`ingest`] besides the positions: `skater/xsens/{left,right}` (Scalars: roll [°],
//! inward positive) and `skater/skate_force/{left,right}` (Scalars: f_n [, f_lat] [N]).

pub mod export;
pub mod ingest;
pub mod video;

use crate::recording::Location;

/// Name of the timeline everything is logged on.
pub const TIMELINE: &str = "time";
/// Name of the wall-clock timeline (where the session has a start time).
pub const WALL_CLOCK: &str = "wall_clock";
/// Name of the sequence timeline of the stroke tables: each stroke's number in the session.
pub const STROKE_TIMELINE: &str = "stroke";

/// The entity-path part of a sensor location (`upper_body`, `left_skate`, `right_skate`), in
/// and out alike.
pub fn entity_name(location: Location) -> &'static str {
    match location {
        Location::Body => "upper_body",
        Location::LeftSkate => "left_skate",
        Location::RightSkate => "right_skate",
    }
}

/// Why Rerun output or input failed.
#[derive(Debug, thiserror::Error)]
pub enum RerunError {
    #[error("rerun: {0}")]
    Stream(#[from] re_sdk::RecordingStreamError),
    #[error("rerun: {0}")]
    Chunk(#[from] re_sdk::log::ChunkError),
    #[error("rerun: {0}")]
    Serialization(#[from] re_sdk::SerializationError),
    #[error("{0}")]
    Io(#[from] std::io::Error),
    #[error("{0}")]
    Other(String),
    #[error(
        "no Rerun Viewer (`rerun`) on PATH: install it (`pip install rerun-sdk==0.36.3`), \
         or write an .rrd file instead (--save OUT.rrd)"
    )]
    NoViewer,
}
