//! The skater layer: the upper body as a sphere sized by mass, both blades with heading and
//! lean (measured where there is a lean sensor), the active one highlighted, and its leg.

use super::lines::width;
use super::mesh::{BLADE, v3};
use super::{Frame, body_radius, palette};
use crate::model::Side;
use crate::model::dynamics::BladeFrame;
use crate::recording::Location;
use glam::Vec3;

/// A blade's heading and outward normal in the scene (spec "Inputs", [`BladeFrame`]).
pub(super) fn blade_axes(side: Side, theta: f64) -> (Vec3, Vec3) {
    let frame = BladeFrame::new(side, theta);
    (
        frame.h.as_vec2().extend(0.0),
        frame.n_out.as_vec2().extend(0.0),
    )
}

impl Frame<'_> {
    pub(super) fn skater(&mut self) {
        if !self.view.skater {
            return;
        }
        let Some(s) = self.sample else { return };
        let rec = &self.replay.recording;
        let t = self.t;
        let radius = body_radius(rec.meta.params().mass);
        (self.mesh).sphere(self.body, radius, palette::BODY);
        self.keep_out.push((self.body, radius));
        let active = s.side;
        for side in [Side::Left, Side::Right] {
            let measured_lean = (rec.lean.get(&side))
                .and_then(|tr| tr.interpolate(t, 0.05))
                .map(|v| v[0] as f32);
            let (position, theta, lean, color) = if side == active {
                (
                    v3(s.x_s, s.y_s, 0.0),
                    s.theta,
                    measured_lean.unwrap_or(s.lean_deg as f32),
                    palette::ACTIVE_SKATE,
                )
            } else {
                let Some(p) =
                    (rec.positions(Location::skate(side))).and_then(|tr| tr.interpolate(t, 0.2))
                else {
                    continue;
                };
                (
                    v3(p[0], p[1], p[2].max(0.0)),
                    0.0,
                    measured_lean.unwrap_or(0.0),
                    palette::SWING_SKATE,
                )
            };
            let (h, n_out) = blade_axes(side, theta);
            let n_in = -n_out;
            let tilt = lean.to_radians();
            let up = Vec3::Z * tilt.cos() + n_in * tilt.sin();
            let across = up.cross(h).normalize_or_zero();
            self.mesh.cuboid(
                position + up * (0.5 * BLADE.z),
                [h, across, up],
                0.5 * BLADE,
                color,
            );
            if side == active {
                let leg = [self.body, position + up * BLADE.z];
                self.lines.polyline(&leg, width::LEG, palette::LEG);
            }
        }
    }
}
