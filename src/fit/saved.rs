//! A fit saved into its recording (`skater fit --save`): the report as an attachment and the
//! fitted model's speed, normal force and lean as derived series; read back by the app's
//! "Fitted" preset and by `skater fit --start fitted`.

use super::constants::{Constant, Fitted};
use super::report::{FitReport, SegmentReport};
use crate::model::Run;
use crate::recording::Recording;

/// Name of the attachment that `skater fit --save` writes into a recording.
pub const SAVED_FIT: &str = "fit.json";

/// Derived series of the fitted model runs.
const SERIES: [&str; 3] = ["fit/speed", "fit/f_n", "fit/lean_deg"];

impl FitReport {
    /// The fit saved in `recording`, if it has one that parses.
    pub fn saved(recording: &Recording) -> Option<Self> {
        let bytes = recording.attachments.get(SAVED_FIT)?;
        serde_json::from_slice(bytes).ok()
    }

    /// The segment that overlaps [t0, t1] the most, if any does.
    pub fn segment_over(&self, t0: f64, t1: f64) -> Option<&SegmentReport> {
        let overlap = |a: f64, b: f64| (b.min(t1) - a.max(t0)).max(0.0);
        (self.segments.iter())
            .filter(|s| overlap(s.t0, s.t1) > 0.0)
            .max_by(|a, b| overlap(a.t0, a.t1).total_cmp(&overlap(b.t0, b.t1)))
    }

    /// The fitted constants of the segment that overlaps [t0, t1] the most (those this
    /// program knows by name); empty where none does.
    pub fn constants_over(&self, t0: f64, t1: f64) -> Fitted {
        self.segment_over(t0, t1)
            .map(|s| {
                (s.constants.iter())
                    .filter_map(|(name, e)| Some((Constant::named(name)?, e.value)))
                    .collect()
            })
            .unwrap_or_default()
    }

    /// Stores this report in `recording` as its saved fit, with the speed, normal force and
    /// lean of the fitted `runs` as derived series (replacing an earlier fit's).
    pub fn save_into(&self, recording: &mut Recording, runs: &[Run]) {
        recording
            .attachments
            .insert(SAVED_FIT.into(), self.to_json().into_bytes());
        for name in SERIES {
            recording.derived.remove(name);
        }
        for run in runs {
            for s in &run.samples {
                for (name, value) in SERIES.iter().zip([s.speed(), s.f_n, s.lean_deg]) {
                    (recording.derived.entry((*name).into()).or_default()).push(s.t, [value]);
                }
            }
        }
        for name in SERIES {
            // Per-stroke runs share their boundary instants; keep each time once, in order.
            if let Some(track) = recording.derived.get_mut(name) {
                crate::recording::AnyTrack::sort(track);
            }
        }
    }
}

/// The fitted constants of `recording`'s saved fit over [t0, t1]
/// ([`FitReport::constants_over`]); empty without a saved fit.
pub fn saved_constants(recording: &Recording, t0: f64, t1: f64) -> Fitted {
    FitReport::saved(recording).map_or_else(Fitted::new, |r| r.constants_over(t0, t1))
}
