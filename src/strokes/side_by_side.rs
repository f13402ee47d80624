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

/// A straight's body path along y: its times and positions, and its end speed along y.
pub struct Path {
    t: Vec<f64>,
    y: Vec<f64>,
    end_speed: f64,
}

impl Path {
    /// The path of `body` (positions) over [t0, t1], with the last of `velocity` in it as its
    /// end speed.
    pub fn new(body: &Track<3>, velocity: &Track<2>, t0: f64, t1: f64) -> Self {
        let w = body.window(t0, t1);
        let end_speed = (velocity.window(t0, t1).v.last()).map_or(0.0, |v| v[1]);
        Self {
            y: w.v.iter().map(|p| p[1]).collect(),
            t: w.t,
            end_speed,
        }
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
