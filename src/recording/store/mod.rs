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
//! MCAP metadata records, the stroke plans attachments (`stroke-plan-<k>.json`); they are
//! written before the messages, so a truncated file still has them.

mod chunk;
mod decode;
mod messages;
mod metadata;
mod reader;
mod schema;
mod stream_writer;
mod topic;
mod writer;

pub use reader::{RecordingFile, load};
pub use stream_writer::StreamWriter;
pub use writer::{encode, save};

use std::path::PathBuf;

/// Why a recording could not be stored or opened.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("{}: {}", path.display(), crate::files::io_problem(source))]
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
