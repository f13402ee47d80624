//! The rink layer: the ice, the track and its markings (lanes, lane line open over the
//! crossing straight, the finish and 500 m start lines with their labels).

use super::rink::{LANE_WIDTH, Rink};
use super::{Frame, Label, palette};
use glam::{Vec2, Vec3};

impl Frame<'_> {
    pub(super) fn rink(&mut self) {
        let rink = Rink::default();
        let (cx, l) = (rink.centre_x(), rink.straight);
        let margin = rink.radius + 2.0 * LANE_WIDTH + 20.0;
        let z = |h: f32| move |p: &Vec2| p.extend(h);
        self.mesh.quad(
            [
                Vec3::new(cx - margin, -margin, 0.0),
                Vec3::new(cx + margin, -margin, 0.0),
                Vec3::new(cx + margin, l + margin, 0.0),
                Vec3::new(cx - margin, l + margin, 0.0),
            ],
            Vec3::ZERO,
            palette::ICE,
        );
        let lane_middle: Vec<Vec3> = rink.contour(LANE_WIDTH, 48).iter().map(z(0.002)).collect();
        (self.mesh).ribbon(&lane_middle, 2.0 * LANE_WIDTH, Vec3::Z, palette::TRACK);
        if !self.view.rink_markings {
            return;
        }
        for offset in [0.0, 2.0 * LANE_WIDTH] {
            let edge: Vec<Vec3> = rink.contour(offset, 48).iter().map(z(0.004)).collect();
            self.mesh.ribbon(&edge, 0.08, Vec3::Z, palette::LANE_LINE);
        }
        // The lane line, open over the crossing straight (the back straight).
        let lane_line: Vec<Vec3> = rink.contour(LANE_WIDTH, 48).iter().map(z(0.004)).collect();
        let half = lane_line.len() / 2;
        (self.mesh).ribbon(&lane_line[..half], 0.06, Vec3::Z, palette::LANE_LINE);
        (self.mesh).ribbon(&lane_line[half..], 0.06, Vec3::Z, palette::LANE_LINE);
        for (line, color, text) in [
            (rink.finish_line(), palette::FINISH, "finish (0 m)"),
            (rink.start_line_500m(), palette::LANE_LINE, "500 m start"),
        ] {
            let pts = [line[0].extend(0.005), line[1].extend(0.005)];
            self.mesh.ribbon(&pts, 0.10, Vec3::Z, color);
            self.labels.push(Label {
                anchor: line[1].extend(0.3),
                screen: None,
                text: text.into(),
                color: palette::TEXT,
            });
        }
    }
}
