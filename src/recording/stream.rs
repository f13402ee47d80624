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
    /// Motion-capture marker 3D position [m] (Qualisys, Vicon: 50–1 000 Hz, sub-millimetre).
    Mocap(Location),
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
            .chain(Location::ALL.into_iter().map(StreamId::Mocap))
            .chain(sides.into_iter().map(StreamId::Lean))
            .chain(sides.into_iter().map(StreamId::Force))
    }

    /// `igps/body`, `lpm/left_skate`, `mocap/body`, `xsens/right_skate`, `force/left_skate`.
    pub fn path(self) -> String {
        match self {
            StreamId::Igps(l) => format!("igps/{}", l.name()),
            StreamId::Lpm(l) => format!("lpm/{}", l.name()),
            StreamId::Mocap(l) => format!("mocap/{}", l.name()),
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
            StreamId::Igps(_) | StreamId::Mocap(_) => &["x", "y", "z"],
            StreamId::Lpm(_) => &["x", "y"],
            StreamId::Lean(_) => &["roll_deg"],
            StreamId::Force(_) => &["f_n", "f_lat"],
        }
    }

    /// The CSV header of the stream's files: each column with its unit, `t [s],x [m],…`.
    pub fn header(self) -> Vec<String> {
        let unit = |column: &str| match column {
            "roll_deg" => "deg",
            _ => self.unit(),
        };
        std::iter::once("t [s]".to_owned())
            .chain(self.columns().iter().map(|c| format!("{c} [{}]", unit(c))))
            .collect()
    }

    pub fn unit(self) -> &'static str {
        match self {
            StreamId::Igps(_) | StreamId::Lpm(_) | StreamId::Mocap(_) => "m",
            StreamId::Lean(_) => "deg",
            StreamId::Force(_) => "N",
        }
    }

    /// Whether the iterated z-score outlier rule applies (positions; app. J.1).
    pub fn removes_outliers(self) -> bool {
        self.accuracy().is_some()
    }

    /// Whether the stream is a position (3D or, for LPM, 2D).
    pub fn is_position(self) -> bool {
        matches!(
            self,
            StreamId::Igps(_) | StreamId::Lpm(_) | StreamId::Mocap(_)
        )
    }

    /// The sensor's largest error in normal use [m]: no sample deviating by less is an
    /// outlier (iGPS 6 mm, thesis 3.3; motion capture 1 mm; LPM 300 mm, 3.2); `None` for
    /// what is not a position.
    pub fn accuracy(self) -> Option<f64> {
        match self {
            StreamId::Igps(_) => Some(0.006),
            StreamId::Mocap(_) => Some(0.001),
            StreamId::Lpm(_) => Some(0.3),
            StreamId::Lean(_) | StreamId::Force(_) => None,
        }
    }

    /// The sensor's name in words: `iGPS`, `LPM`, `mocap`, `Xsens`, `force skate`.
    pub fn sensor(self) -> &'static str {
        match self {
            StreamId::Igps(_) => "iGPS",
            StreamId::Lpm(_) => "LPM",
            StreamId::Mocap(_) => "mocap",
            StreamId::Lean(_) => "Xsens",
            StreamId::Force(_) => "force skate",
        }
    }
}

impl fmt::Display for StreamId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(&self.path())
    }
}
