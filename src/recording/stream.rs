//! Which sensor measured a stream, and where on the skater it sat.

use crate::model::Side;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Where a position sensor sits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Location {
    Body,
    LeftSkate,
    RightSkate,
}

impl Location {
    pub const ALL: [Location; 3] = [Location::Body, Location::LeftSkate, Location::RightSkate];

    pub fn name(self) -> &'static str {
        match self {
            Location::Body => "body",
            Location::LeftSkate => "left_skate",
            Location::RightSkate => "right_skate",
        }
    }

    pub fn skate(side: Side) -> Self {
        match side {
            Side::Left => Location::LeftSkate,
            Side::Right => Location::RightSkate,
        }
    }
}

/// The stream names used in MCAP topics, CSV file names and reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum StreamId {
    /// iGPS 3D position [m].
    Igps(Location),
    /// LPM 2D position [m].
    Lpm(Location),
    /// Xsens lean (roll) of a skate [deg].
    Lean(Side),
    /// Instrumented-skate normal and lateral force [N].
    Force(Side),
}

impl StreamId {
    pub fn all() -> impl Iterator<Item = StreamId> {
        let sides = [Side::Left, Side::Right];
        Location::ALL
            .into_iter()
            .map(StreamId::Igps)
            .chain(Location::ALL.into_iter().map(StreamId::Lpm))
            .chain(sides.into_iter().map(StreamId::Lean))
            .chain(sides.into_iter().map(StreamId::Force))
    }

    /// `igps/body`, `lpm/left_skate`, `xsens/right_skate`, `force/left_skate`.
    pub fn path(self) -> String {
        match self {
            StreamId::Igps(l) => format!("igps/{}", l.name()),
            StreamId::Lpm(l) => format!("lpm/{}", l.name()),
            StreamId::Lean(s) => format!("xsens/{}", Location::skate(s).name()),
            StreamId::Force(s) => format!("force/{}", Location::skate(s).name()),
        }
    }

    pub fn from_path(path: &str) -> Option<Self> {
        StreamId::all().find(|s| s.path() == path)
    }

    /// CSV columns after `t`, with their units.
    pub fn columns(self) -> &'static [&'static str] {
        match self {
            StreamId::Igps(_) => &["x", "y", "z"],
            StreamId::Lpm(_) => &["x", "y"],
            StreamId::Lean(_) => &["roll_deg"],
            StreamId::Force(_) => &["f_n", "f_lat"],
        }
    }

    pub fn unit(self) -> &'static str {
        match self {
            StreamId::Igps(_) | StreamId::Lpm(_) => "m",
            StreamId::Lean(_) => "deg",
            StreamId::Force(_) => "N",
        }
    }

    /// Whether the iterated z-score outlier rule applies (positions; app. J.1).
    pub fn removes_outliers(self) -> bool {
        matches!(self, StreamId::Igps(_) | StreamId::Lpm(_))
    }
}

impl fmt::Display for StreamId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(&self.path())
    }
}
