//! The skater layer: the upper body as a sphere sized by mass, both blades with heading and
//! lean (measured where there is a lean sensor), the active one highlighted, and its leg.

use super::leg::{HIP_DROP, HIP_HALF_WIDTH, Leg, Proportions};
use super::lines::width;
use super::mesh::{BLADE, v3};
use super::{Frame, Label, SecondSkater, body_radius, palette};
use crate::model::dynamics::BladeFrame;
use crate::model::{Sample, Side};
use crate::recording::Location;
use crate::replay::Replay;
use glam::Vec3;

/// A blade's heading and outward normal in the scene (spec "Inputs", [`BladeFrame`]).
pub(super) fn blade_axes(side: Side, theta: f64) -> (Vec3, Vec3) {
    let frame = BladeFrame::new(side, theta);
    (
        frame.h.as_vec2().extend(0.0),
        frame.n_out.as_vec2().extend(0.0),
    )
}

/// The colours of a skater's figure: its suit and the marker of its upper-body point.
struct Dress {
    suit: palette::Color,
    hip: palette::Color,
}

const CURRENT: Dress = Dress {
    suit: palette::SUIT,
    hip: palette::BODY,
};
const SECOND: Dress = Dress {
    suit: palette::SECOND_SUIT,
    hip: palette::SECOND_SUIT,
};

impl Frame<'_> {
    pub(super) fn skater(&mut self) {
        if !self.view.skater {
            return;
        }
        let Some(s) = self.sample else { return };
        self.skater_of(self.replay, s, self.t, self.body, Vec3::ZERO, &CURRENT);
    }

    /// The second straight's skater at its synced time, moved beside this one, labelled.
    pub(super) fn second_skater(&mut self, second: &SecondSkater) {
        if !self.view.second {
            return;
        }
        let Some((t, s)) = (second.t).and_then(|t| Some((t, second.replay.sample_at(t)?))) else {
            // Said in the top right corner (negative offsets count from the right).
            self.labels.push(Label {
                anchor: Vec3::ZERO,
                screen: Some(glam::Vec2::new(-360.0, 44.0)),
                text: second.label.clone(),
                color: palette::SECOND_SUIT,
            });
            return;
        };
        let body = v3(s.x_b, s.y_b, s.z_b) + second.offset;
        self.skater_of(second.replay, s, t, body, second.offset, &SECOND);
        self.labels.push(Label {
            anchor: body + Vec3::Z * 0.8,
            screen: None,
            text: second.label.clone(),
            color: palette::SECOND_SUIT,
        });
    }

    /// A skater from the model sample `s` of `replay` at `t` with its upper body at `body`,
    /// its skates moved by `offset`.
    fn skater_of(
        &mut self,
        replay: &Replay,
        s: &Sample,
        t: f64,
        body: Vec3,
        offset: Vec3,
        dress: &Dress,
    ) {
        let rec = &replay.recording;
        let active = s.side;
        let mut feet: Vec<(Side, Vec3)> = Vec::new();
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
            let position = position + offset;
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
            feet.push((side, position + up * BLADE.z));
        }
        let heading = Vec3::new(s.vx_b as f32, s.vy_b as f32, 0.0).normalize_or(Vec3::Y);
        let legs = Proportions::of_leg(rec.meta.leg());
        // The leg ends on the blade's top: the blade's height is part of the leg length.
        let legs = Proportions {
            shank: legs.shank - BLADE.z,
            ..legs
        };
        self.figure(body, heading, &feet, legs, active, dress);
        let radius = body_radius(rec.meta.params().mass);
        self.keep_out.push((body + heading * 0.2, radius.max(0.45)));
    }

    /// The skater's figure around the upper-body point `b` (the model's upper-body mass,
    /// marked by a small sphere): a trunk bent forward along the direction of travel, a
    /// head, and a leg of fixed thigh and shank lengths from each hip joint to each foot (the
    /// skate on the ice and, where measured, the swing skate) by [`Leg::solve`]; the leg on
    /// the ice is labelled with its knee and hip angles. A foot beyond the leg's reach gets
    /// a dashed line from the end of the straight leg and a warning. Only B and the feet are
    /// data; the proportions are an adult's (`scene::leg`).
    fn figure(
        &mut self,
        b: Vec3,
        heading: Vec3,
        feet: &[(Side, Vec3)],
        proportions: Proportions,
        active: Side,
        dress: &Dress,
    ) {
        let shoulders = b + heading * TRUNK.x + Vec3::Z * TRUNK.y;
        self.limb(b - Vec3::Z * 0.05, shoulders, 0.15, dress.suit);
        (self.mesh).sphere(
            shoulders + heading * 0.14 + Vec3::Z * 0.09,
            HEAD,
            dress.suit,
        );
        let right = heading.cross(Vec3::Z).normalize_or(Vec3::X);
        for &(side, foot) in feet {
            let lateral = match side {
                Side::Left => -HIP_HALF_WIDTH,
                Side::Right => HIP_HALF_WIDTH,
            };
            let hip = b - Vec3::Z * HIP_DROP + right * lateral;
            let leg = Leg::solve(hip, foot, heading, proportions);
            self.limb(leg.hip, leg.knee, 0.08, dress.suit);
            self.limb(leg.knee, leg.foot, 0.06, dress.suit);
            if leg.beyond > 0.0 {
                self.dashed(leg.foot, leg.skate, palette::WARNING);
                self.labels.push(Label {
                    anchor: leg.skate + Vec3::Z * 0.15,
                    screen: None,
                    text: format!("! skate {:.2} m beyond the leg's reach", leg.beyond),
                    color: palette::WARNING,
                });
            } else if side == active && self.view.glyphs {
                self.labels.push(Label {
                    anchor: leg.knee,
                    screen: None,
                    text: format!(
                        "knee {:.0}° · hip {:.0}°",
                        leg.knee_deg,
                        leg.hip_deg(shoulders)
                    ),
                    color: palette::LABEL,
                });
            }
            self.legs.push(leg);
        }
        (self.mesh).sphere(b, HIP, dress.hip);
    }

    /// A dashed line from `a` to `b` (dashes of about 5 cm).
    fn dashed(&mut self, a: Vec3, b: Vec3, color: palette::Color) {
        let dashes = ((b - a).length() / 0.1).ceil().max(1.0) as usize;
        for k in 0..dashes {
            let (s0, s1) = (k as f32 / dashes as f32, (k as f32 + 0.5) / dashes as f32);
            (self.lines).polyline(&[a.lerp(b, s0), a.lerp(b, s1)], width::MEASURED, color);
        }
    }

    /// A box of half thickness `half` from `a` to `b`.
    fn limb(&mut self, a: Vec3, b: Vec3, half: f32, color: palette::Color) {
        let along = b - a;
        let length = along.length();
        if length < 1e-4 {
            return;
        }
        let dir = along / length;
        let side = dir.cross(Vec3::Z).normalize_or(Vec3::X);
        let third = side.cross(dir);
        (self.mesh).cuboid(
            (a + b) * 0.5,
            [dir, side, third],
            Vec3::new(0.5 * length, half, half),
            color,
        );
    }
}

/// Where the shoulders are from the upper-body point: forward along the direction of
/// travel and up [m] (a trunk of about 0.5 m, 25° above the horizontal).
const TRUNK: glam::Vec2 = glam::Vec2::new(0.45, 0.21);
/// Radius of the head [m].
const HEAD: f32 = 0.11;
/// Radius of the marker of the upper-body point B [m]: a little wider than the trunk, so
/// that it shows from every side.
const HIP: f32 = 0.19;
