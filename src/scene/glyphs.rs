//! The glyph layer: the ice force on the active skate as an arrow with its value, the leg
//! force where asked, the lean arcs of model and measurement, and the time and force scale.

use super::label_layout::degrees;
use super::lines::width;
use super::mesh::{arc, v3};
use super::skater::blade_axes;
use super::{Frame, Label, palette};
use glam::{Vec2, Vec3};

impl Frame<'_> {
    pub(super) fn glyphs(&mut self) {
        if !self.view.glyphs {
            return;
        }
        let Some(s) = self.sample else { return };
        let (view, eye, t) = (self.view, self.eye, self.t);
        let active = s.side;
        let (_, n_out) = blade_axes(active, s.theta);
        let skate = v3(s.x_s, s.y_s, 0.0);
        let force = s.ice_force().as_vec3();
        let arrow = force * view.force_scale;
        self.mesh.arrow(skate, arrow, 0.03, eye, palette::ICE_FORCE);
        self.labels.push(Label {
            anchor: skate + arrow,
            screen: None,
            text: format!("{:.0} N", s.f_n),
            color: palette::ICE_FORCE,
        });
        if view.leg_force {
            let leg = Vec3::new(s.f_leg_x as f32, s.f_leg_y as f32, s.f_leg_z as f32);
            (self.mesh).arrow(
                skate,
                -leg * view.force_scale,
                0.025,
                eye,
                palette::LEG_FORCE,
            );
        }
        // Lean: arcs from the vertical towards the inside, model and measurement.
        let arc_centre = skate + Vec3::Z * 0.02;
        let model = s.lean_deg as f32;
        self.lines.polyline(
            &arc(arc_centre, Vec3::Z, -n_out, 0.6, model.to_radians()),
            width::ARC,
            palette::LEAN_MODEL,
        );
        let tip = |deg: f32, r: f32| {
            arc_centre + (Vec3::Z * deg.to_radians().cos() - n_out * deg.to_radians().sin()) * r
        };
        self.labels.push(Label {
            anchor: tip(model, 0.7),
            screen: None,
            text: format!("model {}", degrees(model)),
            color: palette::LEAN_MODEL,
        });
        let measured =
            (self.replay.recording.lean.get(&active)).and_then(|tr| tr.interpolate(t, 0.05));
        if let Some(measured) = measured {
            let m = measured[0] as f32;
            self.lines.polyline(
                &arc(arc_centre, Vec3::Z, -n_out, 0.8, m.to_radians()),
                width::ARC,
                palette::LEAN_MEASURED,
            );
            self.labels.push(Label {
                anchor: tip(m, 0.95),
                screen: None,
                text: format!("Xsens {}", degrees(m)),
                color: palette::LEAN_MEASURED,
            });
        }
        self.labels.push(Label {
            anchor: Vec3::ZERO,
            screen: Some(Vec2::new(12.0, 12.0)),
            text: format!(
                "t = {t:.2} s   ice force: 1 m = {:.0} N",
                1.0 / view.force_scale
            ),
            color: palette::TEXT,
        });
    }
}
