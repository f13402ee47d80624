//! Measured sessions: what was recorded, by which sensor, where on the skater, and what the
//! cleaning did to it. Stored as MCAP ([`store`]), imported from CSV ([`import`]), generated
//! ([`synth`]).

pub mod clean;
pub mod clock;
pub mod foreign;
pub mod import;
mod meta;
pub mod placement;
pub mod store;
mod stream;
pub mod synth;
mod track;
pub mod video;

pub use meta::{
    CENTRE_OF_MASS, CleaningReport, DEFAULT_LEG_LENGTH, Event, Removed, SessionMeta, epoch_seconds,
    is_centre_of_mass,
};
pub use stream::{Location, StreamId};
pub use track::{AnyTrack, Gap, MAX_WIDTH, Track};

use crate::model::{Side, StrokePlan};
use std::collections::BTreeMap;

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
    /// Motion-capture markers.
    pub mocap: BTreeMap<Location, Track<3>>,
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
    /// What other writers put in the file and this project does not read, kept as it was.
    pub foreign: foreign::Foreign,
    /// Video clips on the session clock, one per camera.
    pub videos: Vec<video::Video>,
    /// An estimate of the athlete's centre of mass made from this recording (`/com/body`).
    pub com: Option<CentreOfMassTrack>,
}

/// The athlete's centre of mass as estimated from a recording's streams: its positions and,
/// in words, how it was made (method, sources, settings, figures), as stored with it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CentreOfMassTrack {
    pub positions: Track<3>,
    /// How it was made: `method`, `body_stream`, `crossover`, … (the channel's metadata).
    pub method: BTreeMap<String, String>,
}

impl Recording {
    /// Every measured stream with its track, in a fixed order (iGPS, LPM, Xsens, force; by
    /// location or side): the one loop over the sensor maps.
    pub fn streams(&self) -> impl Iterator<Item = (StreamId, &dyn AnyTrack)> {
        let igps = (self.igps.iter()).map(|(l, tr)| (StreamId::Igps(*l), tr as &dyn AnyTrack));
        let lpm = (self.lpm.iter()).map(|(l, tr)| (StreamId::Lpm(*l), tr as &dyn AnyTrack));
        let mocap = (self.mocap.iter()).map(|(l, tr)| (StreamId::Mocap(*l), tr as &dyn AnyTrack));
        let lean = (self.lean.iter()).map(|(s, tr)| (StreamId::Lean(*s), tr as &dyn AnyTrack));
        let force = (self.force.iter()).map(|(s, tr)| (StreamId::Force(*s), tr as &dyn AnyTrack));
        igps.chain(lpm).chain(mocap).chain(lean).chain(force)
    }

    /// [`Recording::streams`], mutably.
    pub fn streams_mut(&mut self) -> impl Iterator<Item = (StreamId, &mut dyn AnyTrack)> {
        let igps =
            (self.igps.iter_mut()).map(|(l, tr)| (StreamId::Igps(*l), tr as &mut dyn AnyTrack));
        let lpm = (self.lpm.iter_mut()).map(|(l, tr)| (StreamId::Lpm(*l), tr as &mut dyn AnyTrack));
        let mocap =
            (self.mocap.iter_mut()).map(|(l, tr)| (StreamId::Mocap(*l), tr as &mut dyn AnyTrack));
        let lean =
            (self.lean.iter_mut()).map(|(s, tr)| (StreamId::Lean(*s), tr as &mut dyn AnyTrack));
        let force =
            (self.force.iter_mut()).map(|(s, tr)| (StreamId::Force(*s), tr as &mut dyn AnyTrack));
        igps.chain(lpm).chain(mocap).chain(lean).chain(force)
    }

    /// The track of stream `id`, if the recording has it.
    pub fn stream(&self, id: StreamId) -> Option<&dyn AnyTrack> {
        self.streams().find(|(s, _)| *s == id).map(|(_, tr)| tr)
    }

    /// The track of stream `id`, created empty where the recording has none yet.
    pub fn stream_mut(&mut self, id: StreamId) -> &mut dyn AnyTrack {
        match id {
            StreamId::Igps(l) => self.igps.entry(l).or_default(),
            StreamId::Lpm(l) => self.lpm.entry(l).or_default(),
            StreamId::Mocap(l) => self.mocap.entry(l).or_default(),
            StreamId::Lean(s) => self.lean.entry(s).or_default(),
            StreamId::Force(s) => self.force.entry(s).or_default(),
        }
    }

    /// Appends one sample of stream `id` at `t` from the first values of `v` (positions: x, y,
    /// z, where LPM takes x and y; lean: roll in degrees; force: f_n, f_lat).
    pub fn push_sample(&mut self, id: StreamId, t: f64, v: [f64; MAX_WIDTH]) {
        self.stream_mut(id).push_row(t, v);
    }

    /// The 3D position track at `location` and the stream it is: motion capture where there
    /// is, else iGPS (what model input, comparison and the views use); `None` without either.
    pub fn position(&self, location: Location) -> Option<(StreamId, &Track<3>)> {
        let mocap = (self.mocap.get(&location)).map(|t| (StreamId::Mocap(location), t));
        let igps = (self.igps.get(&location)).map(|t| (StreamId::Igps(location), t));
        [mocap, igps]
            .into_iter()
            .flatten()
            .find(|(_, t)| !t.is_empty())
    }

    /// The 3D position track at `location` ([`Recording::position`]).
    pub fn positions(&self, location: Location) -> Option<&Track<3>> {
        self.position(location).map(|(_, t)| t)
    }

    /// The samples of stream `id` as rows of `t` followed by its columns.
    pub fn rows(&self, id: StreamId) -> Option<Vec<Vec<f64>>> {
        let track = self.stream(id)?;
        let rows = (track.times().iter().enumerate())
            .map(|(i, t)| {
                let row = track.row(i);
                std::iter::once(*t)
                    .chain(row[..track.width()].iter().copied())
                    .collect()
            })
            .collect();
        Some(rows)
    }

    /// First and last sample time over all measured streams.
    pub fn time_range(&self) -> Option<(f64, f64)> {
        self.streams()
            .map(|(_, tr)| tr.times())
            .filter(|t| !t.is_empty())
            .map(|t| (t[0], t[t.len() - 1]))
            .reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)))
    }

    /// Adds a straight from `t0` to `t1` skated to `plan`: its event, an event at each of the
    /// plan's strokes, and the plan itself.
    pub fn add_planned_straight(&mut self, plan: StrokePlan, t0: f64, t1: f64) {
        self.events.push(Event::Straight { t: t0, t1 });
        (self.events).extend(plan.strokes.iter().map(|s| Event::Stroke {
            t: s.t0,
            side: s.side,
        }));
        self.plans.push(plan);
    }

    /// Drops the measured samples before `t` (a live view keeping a bounded window).
    pub fn drop_before(&mut self, t: f64) {
        self.streams_mut().for_each(|(_, tr)| tr.drop_before(t));
    }

    /// The part of the recording with `t0 ≤ t < t1`: its streams, derived series and events
    /// in that window, with all of its metadata, reports, plans and attachments (pieces on
    /// their own clocks after a reset have no place in it).
    pub fn window(&self, t0: f64, t1: f64) -> Recording {
        let mut part = Recording {
            unaligned: Vec::new(),
            ..self.clone()
        };
        part.streams_mut()
            .for_each(|(_, tr)| tr.keep_window(t0, t1));
        part.derived
            .values_mut()
            .for_each(|tr| tr.keep_window(t0, t1));
        part.events.retain(|e| (t0..t1).contains(&e.t()));
        part.foreign
            .keep_window(clock::nanos(t0.max(0.0)), clock::nanos(t1.max(0.0)));
        for video in &mut part.videos {
            video.keep_window(t0, t1);
        }
        part
    }

    /// Puts every stream and derived series in time order, one sample per time, and the
    /// events too (files from other writers may interleave); returns the series that were
    /// out of order, each with the number of samples that repeated a time and were dropped.
    pub fn sort(&mut self) -> Vec<(String, usize)> {
        let mut resorted: Vec<(String, usize)> = (self.streams_mut())
            .filter_map(|(id, tr)| tr.sort().map(|n| (id.path(), n)))
            .collect();
        resorted.extend(
            (self.derived.iter_mut()).filter_map(|(name, tr)| tr.sort().map(|n| (name.clone(), n))),
        );
        if let Some(com) = &mut self.com
            && let Some(n) = com.positions.sort()
        {
            resorted.push(("com/body".to_owned(), n));
        }
        self.events.sort_by(|a, b| a.t().total_cmp(&b.t()));
        for video in &mut self.videos {
            video.frames.sort_by(|a, b| a.t.total_cmp(&b.t));
        }
        resorted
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
