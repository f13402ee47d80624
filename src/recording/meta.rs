//! What a recording says about itself: who, where and how it was measured, its labelled
//! moments, and what the cleaning did to each stream.

use crate::model::{Params, Side};
use serde::{Deserialize, Serialize};
use std::fmt;

/// Who, where and how the session was recorded.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SessionMeta {
    pub skater: String,
    /// Skater's mass [kg].
    pub mass: f64,
    pub date: String,
    pub rink: String,
    /// Sensor set-up in words.
    pub setup: String,
    pub notes: String,
    /// True for generated sessions: their ground truth is the model, not a skater.
    pub synthetic: bool,
    /// Longest gap [s] that consumers may bridge by interpolation.
    pub max_gap: f64,
    /// The athlete's leg length [m]: hip joint to the ice under the blade with the leg
    /// straight, boot and blade included; 0 where the recording does not say
    /// ([`SessionMeta::leg`] then gives [`DEFAULT_LEG_LENGTH`]).
    pub leg_length: f64,
    /// Where the positions came from another frame: the transform that put them on the
    /// rink (a lab capture placed on the home straight, [`super::placement`]).
    pub placement: Option<super::import::Frame>,
    /// What point of the athlete each body stream follows, by stream path (`mocap/body` →
    /// `right thigh centre of gravity`); a body stream not listed follows the centre of mass
    /// ([`SessionMeta::body_point`]).
    pub body_points: std::collections::BTreeMap<String, String>,
}

/// The leg length of an adult speed skater about 1.80 m tall on skates [m]: a leg (greater
/// trochanter to the floor) of about 0.53 of the height, 0.95 m, and 0.10 m of boot and
/// blade under the sole.
pub const DEFAULT_LEG_LENGTH: f64 = 1.05;

impl SessionMeta {
    /// The default constants with this skater's mass (the default mass where none is known).
    pub fn params(&self) -> Params {
        let defaults = Params::default();
        Params {
            mass: if self.mass > 0.0 {
                self.mass
            } else {
                defaults.mass
            },
            ..defaults
        }
    }

    /// What point of the athlete body stream `path` follows: what the recording says, else
    /// [`CENTRE_OF_MASS`].
    pub fn body_point(&self, path: &str) -> &str {
        self.body_points
            .get(path)
            .map_or(CENTRE_OF_MASS, String::as_str)
    }

    /// Whether body stream `path` follows the athlete's centre of mass (as the model's B
    /// does): what a recording that says nothing else is taken to have.
    pub fn body_is_centre_of_mass(&self, path: &str) -> bool {
        is_centre_of_mass(self.body_point(path))
    }

    /// The leg length to draw and check against [m]: the recording's, else the default.
    pub fn leg(&self) -> f64 {
        if self.leg_length.is_finite() && self.leg_length > 0.0 {
            self.leg_length
        } else {
            DEFAULT_LEG_LENGTH
        }
    }
}

/// The words for the point the model's B is: the athlete's centre of mass.
pub const CENTRE_OF_MASS: &str = "centre of mass";

/// Whether a body point's description names the centre of mass (`centre of mass`, `COM`,
/// `center of mass`, any case).
pub fn is_centre_of_mass(point: &str) -> bool {
    let p = point.trim().to_lowercase().replace("center", "centre");
    p == CENTRE_OF_MASS || p == "com"
}

/// A labelled moment or span of the session.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Event {
    /// A stroke of `side` starts at `t`.
    Stroke { t: f64, side: Side },
    /// A straight from `t` to `t1`.
    Straight { t: f64, t1: f64 },
    /// The skate of `side` leaves the ice at `t` (C3D `Foot Off`).
    LiftOff { t: f64, side: Side },
    /// A key moment with a label.
    Bookmark { t: f64, label: String },
}

impl Event {
    pub fn t(&self) -> f64 {
        match self {
            Event::Stroke { t, .. }
            | Event::Straight { t, .. }
            | Event::LiftOff { t, .. }
            | Event::Bookmark { t, .. } => *t,
        }
    }
}

/// What cleaning did to one imported stream.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CleaningReport {
    /// Data rows read.
    pub rows: usize,
    /// Rows with a blank or NaN cell (kept out as gaps).
    pub missing: usize,
    /// Rows whose time a recording cannot hold (not a number, negative, beyond
    /// [`super::clock::MAX_TIME`]): dropped.
    pub bad_times: usize,
    /// Rows repeating the previous timestamp (to the nanosecond) with the same values
    /// (dropped).
    pub duplicates: usize,
    /// Rows repeating the previous timestamp with other values (the first one kept).
    pub conflicting_duplicates: usize,
    /// Times where the clock jumped back (iGPS resets, thesis app. E).
    pub resets: Vec<f64>,
    /// Samples removed by the iterated z-score rule (app. J.1).
    pub outliers: usize,
    /// What the outlier rule removed: when, and how far off the sample was.
    pub removed: Vec<Removed>,
}

/// A sample the outlier rule removed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Removed {
    /// Its time [s].
    pub t: f64,
    /// How far it was from the best prediction of its neighbours, in its unit (m for
    /// positions).
    pub size: f64,
}

impl fmt::Display for CleaningReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} rows, {} missing, {} duplicates ({} conflicting), {} outliers removed, {} resets",
            self.rows,
            self.missing,
            self.duplicates,
            self.conflicting_duplicates,
            self.outliers,
            self.resets.len()
        )?;
        if self.bad_times > 0 {
            write!(
                f,
                ", {} with a time a recording cannot hold",
                self.bad_times
            )?;
        }
        Ok(())
    }
}

/// A session's `date` as seconds since the Unix epoch: RFC 3339, or a civil date-time or
/// date (`2026-01-05`) taken as UTC; `None` where it is empty or none of these.
pub fn epoch_seconds(date: &str) -> Option<f64> {
    let date = date.trim();
    if date.is_empty() {
        return None;
    }
    let utc = |d: jiff::civil::DateTime| d.to_zoned(jiff::tz::TimeZone::UTC).ok();
    let ts = (date.parse::<jiff::Timestamp>().ok())
        .or_else(|| utc(date.parse::<jiff::civil::DateTime>().ok()?).map(|z| z.timestamp()))
        .or_else(|| {
            let day = date.parse::<jiff::civil::Date>().ok()?;
            utc(day.to_datetime(jiff::civil::Time::midnight())).map(|z| z.timestamp())
        })?;
    Some(ts.as_millisecond() as f64 / 1000.0)
}
