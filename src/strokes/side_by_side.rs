//! Two straights side by side (a skater before and after a change, two skaters, two laps):
//! synced by distance along the straight or by stroke number, and the differences a coach
//! asks for — time over the distance, stroke frequency, push-off angle, power.

use super::{StraightStrokes, Stroke};
use crate::model::summary::{TimeToCover, time_to_cover_along};
use crate::numeric::mean_sd;
use crate::recording::Track;
use serde::Serialize;

/// A straight's headline figures for the comparison, over its complete strokes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Headline {
    /// Distance covered along the straight (y) [m].
    pub distance: f64,
    /// Strokes per second (one over the mean complete stroke's duration) [1/s].
    pub stroke_frequency: Option<f64>,
    /// Mean push-off angle at take-off [rad].
    pub theta_takeoff: Option<f64>,
    /// Mean work per stroke over the mean stroke's duration [W].
    pub power: Option<f64>,
}

/// B minus A.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Differences {
    pub a: Headline,
    pub b: Headline,
    /// The distance both are timed over: A's [m].
    pub distance: f64,
    /// Time B needs for it minus A's [s] (positive: B is slower); B's time is extrapolated
    /// at its end speed where it ends short, as `skater whatif` does.
    pub time: Option<f64>,
    /// How far B ends short of the distance and was extrapolated [m].
    pub extrapolated: f64,
    pub stroke_frequency: Option<f64>,
    pub theta_takeoff: Option<f64>,
    pub power: Option<f64>,
}

/// One row of the differences table: its name with unit, A, B, B − A, decimals shown.
pub type DifferenceRow = (String, Option<f64>, Option<f64>, Option<f64>, usize);

impl Differences {
    /// The table `skater strokes --against` prints and the app's Compare window shows.
    pub fn rows(&self) -> Vec<DifferenceRow> {
        let (a, b) = (&self.a, &self.b);
        vec![
            (
                "distance [m]".into(),
                Some(a.distance),
                Some(b.distance),
                Some(b.distance - a.distance),
                2,
            ),
            (
                format!("time for {:.1} m [s]", self.distance),
                None,
                None,
                self.time,
                3,
            ),
            (
                "stroke frequency [1/s]".into(),
                a.stroke_frequency,
                b.stroke_frequency,
                self.stroke_frequency,
                3,
            ),
            (
                "push-off angle [rad]".into(),
                a.theta_takeoff,
                b.theta_takeoff,
                self.theta_takeoff,
                3,
            ),
            (
                "power per stroke [W]".into(),
                a.power,
                b.power,
                self.power,
                0,
            ),
        ]
    }
}

/// A straight's body path along y: its times and positions, and its end speed along y.
pub struct Path {
    t: Vec<f64>,
    y: Vec<f64>,
    end_speed: f64,
    /// Where the body is at the straight's start (x, y, z) [m].
    start: [f64; 3],
}

impl Path {
    /// The path of `body` (positions) over [t0, t1], with the last of `velocity` in it as its
    /// end speed.
    pub fn new(body: &Track<3>, velocity: &Track<2>, t0: f64, t1: f64) -> Self {
        let w = body.window(t0, t1);
        let end_speed = (velocity.window(t0, t1).v.last()).map_or(0.0, |v| v[1]);
        Self {
            start: w.v.first().copied().unwrap_or_default(),
            y: w.v.iter().map(|p| p[1]).collect(),
            t: w.t,
            end_speed,
        }
    }

    /// Where the body is at the straight's start (x, y, z) [m].
    pub fn start(&self) -> [f64; 3] {
        self.start
    }

    /// The span of the path's samples [s]; `None` without any.
    pub fn span(&self) -> Option<(f64, f64)> {
        Some((*self.t.first()?, *self.t.last()?))
    }

    /// The distance covered along y from the start by time `t`, between the samples either
    /// side; `None` outside the path's span.
    pub fn covered_at(&self, t: f64) -> Option<f64> {
        let (t0, t1) = self.span()?;
        if !(t0..=t1).contains(&t) {
            return None;
        }
        let b = crate::numeric::bracket(self.t.len(), |i| self.t[i], t)?;
        Some(b.lerp(|i| self.y[i]) - self.y[0])
    }

    /// The time at which the body has covered `distance` from the start, within the path
    /// (not extrapolated); the start for a distance of zero or less.
    fn time_at_distance(&self, distance: f64) -> Option<f64> {
        let (t0, _) = self.span()?;
        if distance <= 0.0 {
            return Some(t0);
        }
        let cover = self.time_to_cover(distance)?;
        (cover.extrapolated == 0.0).then_some(t0 + cover.time)
    }

    fn distance(&self) -> f64 {
        match (self.y.first(), self.y.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }

    /// Time to cover `distance` from the straight's start.
    pub fn time_to_cover(&self, distance: f64) -> Option<TimeToCover> {
        time_to_cover_along(&self.t, &self.y, self.end_speed, distance)
    }
}

fn headline(strokes: &StraightStrokes, path: &Path) -> Headline {
    let mean = |f: &dyn Fn(&Stroke) -> Option<f64>| -> Option<f64> {
        let v: Option<Vec<f64>> = strokes.complete_strokes().map(f).collect();
        Some(mean_sd(&v?)?.0)
    };
    let duration = mean(&|s| Some(s.figures.duration));
    Headline {
        distance: path.distance(),
        stroke_frequency: duration.map(|d| 1.0 / d),
        theta_takeoff: mean(&|s| s.figures.theta_takeoff),
        power: mean(&|s| s.figures.work).zip(duration).map(|(w, d)| w / d),
    }
}

/// B against A: their headlines and differences, the time over A's distance.
pub fn differences(
    (a, path_a): (&StraightStrokes, &Path),
    (b, path_b): (&StraightStrokes, &Path),
) -> Differences {
    let (ha, hb) = (headline(a, path_a), headline(b, path_b));
    let d = ha.distance;
    let (ta, tb) = (path_a.time_to_cover(d), path_b.time_to_cover(d));
    let minus = |x: Option<f64>, y: Option<f64>| Some(y? - x?);
    Differences {
        a: ha,
        b: hb,
        distance: d,
        time: minus(ta.map(|t| t.time), tb.map(|t| t.time)),
        extrapolated: tb.map_or(0.0, |t| t.extrapolated),
        stroke_frequency: minus(ha.stroke_frequency, hb.stroke_frequency),
        theta_takeoff: minus(ha.theta_takeoff, hb.theta_takeoff),
        power: minus(ha.power, hb.power),
    }
}

/// Synced by distance: the time B is behind A (positive: behind) at every `step` metres
/// along the straight up to the shorter of the two.
pub fn time_gap(a: &Path, b: &Path, step: f64) -> Vec<(f64, f64)> {
    let reach = a.distance().min(b.distance());
    if !(step > 0.0 && reach > 0.0) {
        return Vec::new();
    }
    (1..=(reach / step).floor() as usize)
        .filter_map(|k| {
            let d = k as f64 * step;
            let (ta, tb) = (a.time_to_cover(d)?, b.time_to_cover(d)?);
            Some((d, tb.time - ta.time))
        })
        .collect()
}

/// Synced by stroke number: the complete strokes of A and B paired in order, side by side.
pub fn paired_strokes<'a>(
    a: &'a StraightStrokes,
    b: &'a StraightStrokes,
) -> Vec<(&'a Stroke, &'a Stroke)> {
    a.complete_strokes().zip(b.complete_strokes()).collect()
}

/// How the second straight is lined up with the first.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SyncBy {
    /// The same time since each straight's start (a race: who is ahead).
    Time,
    /// The same distance along the straight (the same place: how differently each skates it).
    #[default]
    Distance,
    /// The same point of the same-numbered complete stroke (the same phase of the stroke).
    Stroke,
}

impl SyncBy {
    pub const ALL: [SyncBy; 3] = [SyncBy::Time, SyncBy::Distance, SyncBy::Stroke];

    pub fn name(self) -> &'static str {
        match self {
            SyncBy::Time => "time",
            SyncBy::Distance => "distance",
            SyncBy::Stroke => "stroke number",
        }
    }
}

/// One straight for the side by side: its body path and its complete strokes' spans
/// (start, duration) [s] in order.
pub struct Straight {
    pub path: Path,
    pub strokes: Vec<(f64, f64)>,
}

impl Straight {
    pub fn new(path: Path, strokes: &StraightStrokes) -> Self {
        let strokes = (strokes.complete_strokes())
            .map(|s| (s.start, s.figures.duration))
            .collect();
        Self { path, strokes }
    }

    /// Which complete stroke `t` is in and how far through it (0–1).
    fn stroke_phase(&self, t: f64) -> Option<(usize, f64)> {
        (self.strokes.iter().enumerate())
            .find(|(_, (start, duration))| *start <= t && t < start + duration)
            .map(|(j, (start, duration))| (j, (t - start) / duration))
    }
}

/// Two straights lined up by time, distance or stroke number: B's time that goes with a
/// time of A, and back.
pub struct Synced {
    pub by: SyncBy,
    pub a: Straight,
    pub b: Straight,
}

impl Synced {
    /// The time of `to` that goes with time `t` of `from`; `None` where `to` has no such
    /// moment (past its end, outside its paired strokes).
    fn map(by: SyncBy, from: &Straight, to: &Straight, t: f64) -> Option<f64> {
        let (f0, _) = from.path.span()?;
        let (t0, t1) = to.path.span()?;
        let mapped = match by {
            SyncBy::Time => t0 + (t - f0),
            SyncBy::Distance => to.path.time_at_distance(from.path.covered_at(t)?)?,
            SyncBy::Stroke => {
                let (j, phase) = from.stroke_phase(t)?;
                let (start, duration) = *to.strokes.get(j)?;
                start + phase * duration
            }
        };
        (t0..=t1).contains(&mapped).then_some(mapped)
    }

    /// B's time that goes with A's time `t_a`.
    pub fn b_time(&self, t_a: f64) -> Option<f64> {
        Self::map(self.by, &self.a, &self.b, t_a)
    }

    /// A's time that goes with B's time `t_b`.
    pub fn a_time(&self, t_b: f64) -> Option<f64> {
        Self::map(self.by, &self.b, &self.a, t_b)
    }

    /// What moves B's positions onto A's straight: B's start onto A's, `lateral` metres to
    /// the side (x), so that the two skaters are next to each other [m].
    pub fn offset(&self, lateral: f64) -> [f64; 3] {
        let (a, b) = (self.a.path.start(), self.b.path.start());
        [a[0] - b[0] + lateral, a[1] - b[1], 0.0]
    }
}
