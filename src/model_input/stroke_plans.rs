//! A straight's strokes as separate plans, each from the measured state at its start
//! (appendix U's per-stroke analysis).

use super::samples::cubic_at;
use crate::model::StrokePlan;
use crate::model::plan::Initial;
use crate::recording::{Location, Recording, Track};

/// Reach of the local fits that differentiate positions [s].
pub(super) const VELOCITY_REACH: f64 = 0.15;

/// Horizontal position and velocity at `t` from a local cubic through up to four samples on
/// each side within `reach` seconds (at least four samples).
pub(super) fn local_fit(track: &Track<3>, t: f64, reach: f64) -> Option<([f64; 2], [f64; 2])> {
    let i = track.t.partition_point(|&s| s < t);
    let near: Vec<usize> = (i.saturating_sub(4)..(i + 5).min(track.len()))
        .filter(|&j| (track.t[j] - t).abs() <= reach)
        .collect();
    // Fewer than four samples differentiate noise rather than motion.
    let ([x, y, _], _) = cubic_at(track, &near, t)?;
    Some(([x[0], y[0]], [x[1], y[1]]))
}

/// A straight's strokes as separate plans, each starting from the measured body state at its
/// start (appendix U's per-stroke analysis), so that an error in one stroke's input does not
/// carry into the next. Strokes without body samples around their start are left out.
pub fn stroke_plans(rec: &Recording, plan: &StrokePlan) -> Vec<StrokePlan> {
    let Some(body) = rec.positions(Location::Body) else {
        return Vec::new();
    };
    plan.strokes
        .iter()
        .filter_map(|s| {
            let (p, v) = local_fit(body, s.t0, VELOCITY_REACH)?;
            Some(StrokePlan {
                initial: Initial {
                    x: p[0],
                    y: p[1],
                    vx: v[0],
                    vy: v[1],
                },
                strokes: vec![s.clone()],
                // One stroke: no change to overlap.
                double_stance: None,
                ..plan.clone()
            })
        })
        .collect()
}
