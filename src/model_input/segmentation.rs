//! Straights and strokes: where they are, from stored events, the crossing of the skates'
//! normal forces (fig. 33) or the skates' take-off (fig. 26).

use super::{InputError, Segmentation};
use crate::model::Side;
use crate::recording::{Location, Recording, Track};

/// Straights: the straight events if any, else stretches where the body moves within 30° of
/// the y axis with no gap over 2 s, at least 3 s long, each opened by a stored stroke that
/// starts up to the bridgeable gap before its first body sample.
pub fn straights(rec: &Recording) -> Vec<(f64, f64)> {
    let stored = rec.straights();
    if !stored.is_empty() {
        return stored;
    }
    let mut found = match (rec.positions(Location::Body), rec.lpm.get(&Location::Body)) {
        (Some(b), _) => straights_of(&b.t, |i| [b.v[i][0], b.v[i][1]]),
        (None, Some(b)) => straights_of(&b.t, |i| b.v[i]),
        (None, None) => Vec::new(),
    };
    // A stored stroke that starts just before the first body sample (within the gap that
    // may be bridged) opens the straight: the sensor's first sample came a little after it.
    let strokes = rec.strokes();
    let reach = rec.meta.max_gap.max(0.0);
    for (t0, _) in &mut found {
        let before = strokes
            .iter()
            .rev()
            .find(|(t, _)| *t < *t0 && *t >= *t0 - reach);
        if let Some((t, _)) = before {
            *t0 = *t;
        }
    }
    found
}

fn straights_of(t: &[f64], xy: impl Fn(usize) -> [f64; 2]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut start: Option<usize> = None;
    for i in 1..t.len() {
        let (a, b) = (xy(i - 1), xy(i));
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let along =
            dy.abs() > dx.abs() * 30f64.to_radians().tan().recip() && t[i] - t[i - 1] <= 2.0;
        match (along, start) {
            (true, None) => start = Some(i - 1),
            (false, Some(s)) => {
                out.push((t[s], t[i - 1]));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((t[s], t[t.len() - 1]));
    }
    out.retain(|(a, b)| b - a >= 3.0);
    out
}

/// Stroke starts in [t0, t1] from the given evidence.
pub fn stroke_starts(
    rec: &Recording,
    t0: f64,
    t1: f64,
    how: Segmentation,
) -> Result<Vec<(f64, Side)>, InputError> {
    match how {
        Segmentation::Events => Ok(rec
            .strokes()
            .into_iter()
            .filter(|(t, _)| (t0 - TIME_TOLERANCE..t1).contains(t))
            .collect()),
        Segmentation::Forces => {
            let (Some(left), Some(right)) =
                (rec.force.get(&Side::Left), rec.force.get(&Side::Right))
            else {
                return Err(InputError::Missing("force"));
            };
            let grid: Vec<f64> = left.window(t0 - TIME_TOLERANCE, t1 + TIME_TOLERANCE).t;
            let max_gap = rec.meta.max_gap.max(0.02);
            let active = grid.iter().map(|&t| {
                let (l, r) = (
                    left.interpolate(t, max_gap)?,
                    right.interpolate(t, max_gap)?,
                );
                Some(if l[0] >= r[0] {
                    Side::Left
                } else {
                    Side::Right
                })
            });
            Ok(changes(&grid, active))
        }
        Segmentation::Kinematics => {
            let (Some(left), Some(right)) = (
                rec.positions(Location::LeftSkate),
                rec.positions(Location::RightSkate),
            ) else {
                return Err(InputError::Missing("iGPS or mocap skate"));
            };
            let mut lifts: Vec<(f64, Side)> = take_offs(&left.window(t0, t1))
                .into_iter()
                .map(|t| (t, Side::Left))
                .chain(
                    take_offs(&right.window(t0, t1))
                        .into_iter()
                        .map(|t| (t, Side::Right)),
                )
                .collect();
            lifts.sort_by(|a, b| a.0.total_cmp(&b.0));
            // After a skate lifts, the other one's stroke runs; a skate seen lifting twice
            // in a row (the other's take-off fell in a gap) starts nothing new.
            let mut runs: Vec<(f64, Side)> = Vec::new();
            for (t, lifted) in lifts {
                if runs.last().is_none_or(|(_, s)| *s == lifted) {
                    runs.push((t, lifted.other()));
                }
            }
            if let Some(&(_, second)) = runs.first() {
                runs.insert(0, (t0, second.other()));
            }
            Ok(merge_short(runs))
        }
    }
}

/// Take-off times in a skate's track: where its sensor rises `CONTACT_HEIGHT` above the ice
/// level (the 25th percentile of its height) for two samples in a row; the time is the
/// midpoint between the last sample on the ice and the first one lifted when they are close.
fn take_offs(track: &Track<3>) -> Vec<f64> {
    let Some(ice) = ice_level(track).filter(|_| track.len() >= 3) else {
        return Vec::new();
    };
    let lifted = |i: usize| track.v[i][2] - ice > CONTACT_HEIGHT;
    (1..track.len() - 1)
        .filter(|&i| !lifted(i - 1) && lifted(i) && lifted(i + 1))
        .map(|i| {
            let (before, at) = (track.t[i - 1], track.t[i]);
            if at - before <= 0.1 {
                0.5 * (before + at)
            } else {
                at
            }
        })
        .collect()
}

/// The ice level of a skate sensor: the 25th percentile of its heights (a skate is on the
/// ice for most of a straight); `None` without samples.
pub fn ice_level(track: &Track<3>) -> Option<f64> {
    let mut z: Vec<f64> = track.v.iter().map(|p| p[2]).collect();
    z.sort_by(f64::total_cmp);
    z.get(z.len() / 4).copied()
}

/// Sample times this close to a window's edge count as inside [s].
pub(super) const TIME_TOLERANCE: f64 = 1e-6;

/// Height above the ice level over which a skate sensor counts as lifted [m]: 3σ of iGPS noise.
pub const CONTACT_HEIGHT: f64 = 0.005;
/// Shortest stroke kept by the segmentation [s]; shorter flickers merge into their neighbours.
pub const MIN_STROKE: f64 = 0.3;

/// Start times of runs of the same side.
fn changes(t: &[f64], active: impl Iterator<Item = Option<Side>>) -> Vec<(f64, Side)> {
    let mut runs: Vec<(f64, Side)> = Vec::new();
    for (&time, side) in t.iter().zip(active) {
        let Some(side) = side else { continue };
        if runs.last().is_none_or(|(_, s)| *s != side) {
            runs.push((time, side));
        }
    }
    merge_short(runs)
}

/// Drops runs shorter than `MIN_STROKE` (flicker at a crossing), merging their neighbours.
fn merge_short(mut runs: Vec<(f64, Side)>) -> Vec<(f64, Side)> {
    loop {
        let short =
            (0..runs.len().saturating_sub(1)).find(|&k| runs[k + 1].0 - runs[k].0 < MIN_STROKE);
        let Some(k) = short else { break };
        runs.remove(k);
        runs.dedup_by(|b, a| a.1 == b.1);
    }
    runs
}
