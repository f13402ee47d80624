//! Measured sessions: what was recorded, by which sensor, where on the skater, and what the
//! cleaning did to it. Stored as MCAP ([`store`]), imported from CSV ([`import`]), generated
//! ([`synth`]).

pub mod clean;
pub mod import;
pub mod store;
pub mod synth;

use crate::model::{Side, StrokePlan};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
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

/// A time series of measured samples: strictly increasing times [s] and `N` values each.
/// Gaps are where samples are missing; they are never filled in storage.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Track<const N: usize> {
    pub t: Vec<f64>,
    pub v: Vec<[f64; N]>,
}

/// A stretch without samples: between `t0` and `t1` no sample arrived.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Gap {
    pub t0: f64,
    pub t1: f64,
}

impl Gap {
    pub fn duration(&self) -> f64 {
        self.t1 - self.t0
    }
}

impl<const N: usize> Track<N> {
    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    pub fn push(&mut self, t: f64, v: [f64; N]) {
        self.t.push(t);
        self.v.push(v);
    }

    /// Drops the samples before `t`.
    pub fn drop_before(&mut self, t: f64) {
        let n = self.t.partition_point(|&x| x < t);
        self.t.drain(..n);
        self.v.drain(..n);
    }

    /// Median sample interval [s]: the sensor's nominal period.
    pub fn nominal_period(&self) -> Option<f64> {
        median(&mut self.t.windows(2).map(|w| w[1] - w[0]).collect::<Vec<_>>())
    }

    /// Share of [t0, t1] covered by samples: samples in it times the nominal period, over
    /// its length (at most 1).
    pub fn coverage_in(&self, t0: f64, t1: f64) -> f64 {
        let Some(period) = self.nominal_period() else {
            return 0.0;
        };
        let n = self.t.partition_point(|&t| t <= t1) - self.t.partition_point(|&t| t < t0);
        (n as f64 * period / (t1 - t0 + period)).min(1.0)
    }

    /// Gaps inside [t0, t1], including a missing start or end of the window.
    pub fn gaps_in(&self, t0: f64, t1: f64) -> Vec<Gap> {
        let Some(period) = self.nominal_period() else {
            return vec![Gap { t0, t1 }];
        };
        let inside = self.window(t0, t1 + period * 0.5);
        let mut bounds = vec![t0 - period];
        bounds.extend(&inside.t);
        bounds.push(t1 + period);
        bounds
            .windows(2)
            .filter(|w| w[1] - w[0] > 1.5 * period)
            .map(|w| Gap {
                t0: w[0].max(t0),
                t1: w[1].min(t1),
            })
            .collect()
    }

    /// The samples with `t0 ≤ t < t1`.
    pub fn window(&self, t0: f64, t1: f64) -> Track<N> {
        let a = self.t.partition_point(|&t| t < t0);
        let b = self.t.partition_point(|&t| t < t1);
        Track {
            t: self.t[a..b].to_vec(),
            v: self.v[a..b].to_vec(),
        }
    }

    /// Linear interpolation at `t`, only across intervals no longer than `max_gap`.
    pub fn interpolate(&self, t: f64, max_gap: f64) -> Option<[f64; N]> {
        let i = self.t.partition_point(|&s| s < t);
        if i < self.t.len() && self.t[i] == t {
            return Some(self.v[i]);
        }
        if i == 0 || i == self.t.len() {
            return None;
        }
        let (t0, t1) = (self.t[i - 1], self.t[i]);
        if t1 - t0 > max_gap {
            return None;
        }
        let f = (t - t0) / (t1 - t0);
        Some(std::array::from_fn(|k| {
            self.v[i - 1][k] + f * (self.v[i][k] - self.v[i - 1][k])
        }))
    }
}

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
}

impl SessionMeta {
    /// The default constants with this skater's mass (the default mass where none is known).
    pub fn params(&self) -> crate::model::Params {
        let defaults = crate::model::Params::default();
        crate::model::Params {
            mass: if self.mass > 0.0 {
                self.mass
            } else {
                defaults.mass
            },
            ..defaults
        }
    }
}

/// A labelled moment or span of the session.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Event {
    /// A stroke of `side` starts at `t`.
    Stroke { t: f64, side: Side },
    /// A straight from `t` to `t1`.
    Straight { t: f64, t1: f64 },
    /// A key moment with a label.
    Bookmark { t: f64, label: String },
}

impl Event {
    pub fn t(&self) -> f64 {
        match self {
            Event::Stroke { t, .. } | Event::Straight { t, .. } | Event::Bookmark { t, .. } => *t,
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
    /// Rows repeating the previous timestamp with the same values (dropped).
    pub duplicates: usize,
    /// Rows repeating the previous timestamp with other values (the first one kept).
    pub conflicting_duplicates: usize,
    /// Times where the clock jumped back (iGPS resets, thesis app. E).
    pub resets: Vec<f64>,
    /// Samples removed by the iterated z-score rule (app. J.1).
    pub outliers: usize,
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
        )
    }
}

/// A piece of a stream after a timestamp reset whose place on the session clock is unknown.
#[derive(Clone, Debug, PartialEq)]
pub struct UnalignedSegment {
    pub stream: StreamId,
    /// 1 for the piece after the first reset, and so on.
    pub index: usize,
    /// Samples on the sensor's own clock after the reset.
    pub positions: Track<3>,
}

/// A whole session: metadata, measured streams, derived series and events.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recording {
    pub meta: SessionMeta,
    pub igps: BTreeMap<Location, Track<3>>,
    pub lpm: BTreeMap<Location, Track<2>>,
    pub lean: BTreeMap<Side, Track<1>>,
    pub force: BTreeMap<Side, Track<2>>,
    /// Model results and other derived scalars, by name (`model/speed`, …).
    pub derived: BTreeMap<String, Track<1>>,
    pub events: Vec<Event>,
    /// Pieces after clock resets that could not be placed on the session clock.
    pub unaligned: Vec<UnalignedSegment>,
    /// Cleaning reports of imported streams.
    pub reports: BTreeMap<String, CleaningReport>,
    /// Stroke plans behind the session, one per straight (synthetic truth, or fitted).
    pub plans: Vec<StrokePlan>,
    /// Attachments other tools may read (name → bytes), e.g. fit results.
    pub attachments: BTreeMap<String, Vec<u8>>,
}

impl Recording {
    /// Every stream with its sample times and sample count, for listings.
    pub fn streams(&self) -> Vec<(StreamId, &[f64])> {
        let mut out: Vec<(StreamId, &[f64])> = Vec::new();
        out.extend(
            self.igps
                .iter()
                .map(|(l, tr)| (StreamId::Igps(*l), tr.t.as_slice())),
        );
        out.extend(
            self.lpm
                .iter()
                .map(|(l, tr)| (StreamId::Lpm(*l), tr.t.as_slice())),
        );
        out.extend(
            self.lean
                .iter()
                .map(|(s, tr)| (StreamId::Lean(*s), tr.t.as_slice())),
        );
        out.extend(
            self.force
                .iter()
                .map(|(s, tr)| (StreamId::Force(*s), tr.t.as_slice())),
        );
        out
    }

    /// The samples of stream `id` as rows of `t` followed by its columns.
    pub fn rows(&self, id: StreamId) -> Option<Vec<Vec<f64>>> {
        fn rows<const N: usize>(tr: &Track<N>) -> Vec<Vec<f64>> {
            tr.t.iter()
                .zip(&tr.v)
                .map(|(t, v)| std::iter::once(*t).chain(v.iter().copied()).collect())
                .collect()
        }
        match id {
            StreamId::Igps(l) => self.igps.get(&l).map(rows),
            StreamId::Lpm(l) => self.lpm.get(&l).map(rows),
            StreamId::Lean(s) => self.lean.get(&s).map(rows),
            StreamId::Force(s) => self.force.get(&s).map(rows),
        }
    }

    /// First and last sample time over all measured streams.
    pub fn time_range(&self) -> Option<(f64, f64)> {
        self.streams()
            .iter()
            .filter(|(_, t)| !t.is_empty())
            .map(|(_, t)| (t[0], t[t.len() - 1]))
            .reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)))
    }

    /// Drops the measured samples before `t` (a live view keeping a bounded window).
    pub fn drop_before(&mut self, t: f64) {
        self.igps.values_mut().for_each(|tr| tr.drop_before(t));
        self.lpm.values_mut().for_each(|tr| tr.drop_before(t));
        self.lean.values_mut().for_each(|tr| tr.drop_before(t));
        self.force.values_mut().for_each(|tr| tr.drop_before(t));
    }

    /// Stroke events `(t, side)` in time order.
    pub fn strokes(&self) -> Vec<(f64, Side)> {
        self.events_of(|e| match e {
            Event::Stroke { t, side } => Some((*t, *side)),
            _ => None,
        })
    }

    /// Bookmarks `(t, label)` in time order.
    pub fn bookmarks(&self) -> Vec<(f64, String)> {
        self.events_of(|e| match e {
            Event::Bookmark { t, label } => Some((*t, label.clone())),
            _ => None,
        })
    }

    /// Straight events `(t0, t1)` in time order.
    pub fn straights(&self) -> Vec<(f64, f64)> {
        self.events_of(|e| match e {
            Event::Straight { t, t1 } => Some((*t, *t1)),
            _ => None,
        })
    }

    /// The events `pick` takes, in time order.
    fn events_of<T>(&self, pick: impl Fn(&Event) -> Option<(f64, T)>) -> Vec<(f64, T)> {
        let mut out: Vec<(f64, T)> = self.events.iter().filter_map(pick).collect();
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        out
    }
}

/// The median (the upper one of an even count), reordering `values`; `None` when empty.
pub(crate) fn median(values: &mut [f64]) -> Option<f64> {
    let mid = values.len() / 2;
    (!values.is_empty()).then(|| *values.select_nth_unstable_by(mid, f64::total_cmp).1)
}

/// White-noise level of a sampled signal: from the second differences `x_i - (interpolated
/// neighbours)` of consecutive samples, robustly (median absolute deviation), so that the
/// signal's own smooth motion and its few jumps do not count.
pub fn noise_level(t: &[f64], x: impl Fn(usize) -> f64) -> f64 {
    let mut d: Vec<f64> = (1..t.len().saturating_sub(1))
        .filter_map(|i| {
            let (h0, h1) = (t[i] - t[i - 1], t[i + 1] - t[i]);
            if h0 <= 0.0 || h1 <= 0.0 || h0.max(h1) > 2.0 * h0.min(h1) {
                return None;
            }
            let (w0, w1) = (h1 / (h0 + h1), h0 / (h0 + h1));
            Some((x(i) - w0 * x(i - 1) - w1 * x(i + 1)) / (1.0 + w0 * w0 + w1 * w1).sqrt())
        })
        .collect();
    d.iter_mut().for_each(|x| *x = x.abs());
    1.4826 * median(&mut d).unwrap_or(0.0)
}
