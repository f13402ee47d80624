//! The track layers: the model's body and skate tracks over the trail, the previous run as a
//! ghost, and the measured iGPS points and LPM lines (never joined across a gap).

use super::lines::width;
use super::mesh::v3;
use super::{Frame, body_radius, palette};
use crate::model::{Run, Sample, Side};
use crate::numeric::unbroken_runs;
use crate::recording::{Location, Track};
use crate::replay::nearest_sample;
use crate::scene::palette::Color;
use glam::Vec3;

impl Frame<'_> {
    /// The model's upper-body track and, per stretch of a skate on the ice, its skate track.
    pub(super) fn model_tracks(&mut self) {
        if !self.view.model_track {
            return;
        }
        let Some(st) = self.straight else { return };
        let Ok(run) = &st.run else { return };
        let (a, b) = self.window(st.t0, st.t1);
        let part: Vec<&Sample> = (run.samples.iter())
            .filter(|s| s.t >= a && s.t <= b)
            .collect();
        let track: Vec<Vec3> = part.iter().map(|s| v3(s.x_b, s.y_b, s.z_b)).collect();
        self.lines
            .polyline(&track, width::TRACK, palette::MODEL_TRACK);
        for side in [Side::Left, Side::Right] {
            // One ribbon per contiguous stretch of this skate on the ice.
            for stretch in part
                .chunk_by(|p, q| p.side == q.side)
                .filter(|c| c[0].side == side)
            {
                let pts: Vec<Vec3> = stretch.iter().map(|s| v3(s.x_s, s.y_s, 0.006)).collect();
                (self.mesh).ribbon(&pts, 0.05, Vec3::Z, palette::MODEL_SKATE_TRACK);
            }
        }
    }

    /// The previous run of the straight, faint: its body track and, with the skater, its
    /// upper body.
    pub(super) fn ghost(&mut self, run: &Run) {
        if !self.view.ghost {
            return;
        }
        let Some(st) = self.straight else { return };
        let (a, b) = self.window(st.t0, st.t1);
        let track: Vec<Vec3> = (run.samples.iter())
            .filter(|s| s.t >= a && s.t <= b)
            .map(|s| v3(s.x_b, s.y_b, s.z_b))
            .collect();
        self.lines.polyline(&track, width::TRACK, palette::GHOST);
        if self.view.skater
            && let Some(s) = nearest_sample(run, self.t)
        {
            let radius = body_radius(self.replay.recording.meta.params().mass);
            (self.translucent).sphere(v3(s.x_b, s.y_b, s.z_b), radius, palette::GHOST);
        }
    }

    /// The measured tracks over the trail: iGPS and motion-capture points joined where no gap
    /// breaks them, LPM lines (2D: at the body's height, or on the ice for the skates).
    pub(super) fn measured_tracks(&mut self) {
        let rec = &self.replay.recording;
        let (t0, t1) = (self.straight).map_or((self.t - 5.0, self.t + 5.0), |s| (s.t0, s.t1));
        let (a, b) = self.window(t0, t1);
        let shown = [
            (self.view.igps, &rec.igps, palette::IGPS),
            (self.view.mocap, &rec.mocap, palette::MOCAP),
        ];
        for (show, tracks, color) in shown {
            if show {
                for (loc, track) in tracks {
                    self.points_and_track(*loc, &track.window(a, b + 1e-9), track, color);
                }
            }
        }
        if self.view.lpm {
            for (loc, track) in &rec.lpm {
                let part = track.window(a, b + 1e-9);
                let height = if *loc == Location::Body {
                    self.body.z
                } else {
                    0.008
                };
                for run in unbroken_runs(&part.t, track.nominal_period()) {
                    let pts: Vec<Vec3> = part.v[run]
                        .iter()
                        .map(|p| Vec3::new(p[0] as f32, p[1] as f32, height))
                        .collect();
                    self.lines.polyline(&pts, width::MEASURED, palette::LPM);
                }
            }
        }
    }

    /// A measured 3D track's samples as diamonds joined where no gap breaks them (a skate's
    /// lifted a little off the ice so that it stays visible).
    fn points_and_track(&mut self, loc: Location, part: &Track<3>, track: &Track<3>, color: Color) {
        let lift = |p: &[f64; 3]| {
            if loc == Location::Body {
                v3(p[0], p[1], p[2])
            } else {
                v3(p[0], p[1], p[2].max(0.0) + 0.01)
            }
        };
        let points: Vec<Vec3> = part.v.iter().map(lift).collect();
        for p in &points {
            self.lines.point(*p, width::SAMPLE, color);
        }
        for run in unbroken_runs(&part.t, track.nominal_period()) {
            self.lines.polyline(&points[run], width::MEASURED, color);
        }
    }
}
