//! The ISU 400 m long track, in the recordings' frame: x lateral (right positive when skating
//! the home straight), y along the home straight, z up, origin at the centre of the inner lane
//! where the home straight begins (the exit of the curve). Skating is counter-clockwise.
//!
//! ISU Special Regulations (Rule 252): two lanes of 4 m, inner curve radius 25–26 m (26 m
//! here). Lap lengths are measured 0.5 m from the inner edge of each lane; the crossing
//! straight swaps the lanes each lap, so one inner plus one outer lap make 800 m, which fixes
//! the straight length: `L = (800 - 2π (2 r + 5)) / 4` ≈ 110.46 m.

use glam::Vec2;
use std::f32::consts::PI;

/// Width of each competition lane [m].
pub const LANE_WIDTH: f32 = 4.0;
/// Radius of the inner edge of the inner lane in the curves [m].
pub const INNER_RADIUS: f32 = 26.0;

/// The track layout.
#[derive(Clone, Copy, Debug)]
pub struct Rink {
    /// Length of each straight [m].
    pub straight: f32,
    /// Inner-edge radius of the inner lane [m].
    pub radius: f32,
    /// x of the inner edge of the inner lane on the home straight.
    pub inner_edge_x: f32,
}

impl Default for Rink {
    fn default() -> Self {
        let r = INNER_RADIUS;
        Self {
            straight: (800.0 - 2.0 * PI * (2.0 * r + 2.0 * 0.5 + LANE_WIDTH)) / 4.0,
            radius: r,
            inner_edge_x: -0.5 * LANE_WIDTH,
        }
    }
}

impl Rink {
    /// x of the curve centres (the infield's long axis).
    pub fn centre_x(&self) -> f32 {
        self.inner_edge_x - self.radius
    }

    /// Length of one lap measured 0.5 m from the inner edge of lane `lane` (0 inner, 1 outer).
    pub fn lap_length(&self, lane: usize) -> f32 {
        let r = self.radius + lane as f32 * LANE_WIDTH + 0.5;
        2.0 * self.straight + 2.0 * PI * r
    }

    /// A closed line at `offset` metres outside the inner edge of the inner lane, counter-
    /// clockwise from the start of the home straight, with `per_curve` points per curve.
    pub fn contour(&self, offset: f32, per_curve: usize) -> Vec<Vec2> {
        let r = self.radius + offset;
        let (cx, l) = (self.centre_x(), self.straight);
        let mut points = Vec::with_capacity(2 * per_curve + 4);
        // Home straight (x = cx + r, y from 0 to L), far curve around (cx, L), back straight
        // (x = cx - r, y from L to 0), near curve around (cx, 0).
        for k in 0..=per_curve {
            let a = PI * k as f32 / per_curve as f32;
            points.push(Vec2::new(cx + r * a.cos(), l + r * a.sin()));
        }
        for k in 0..=per_curve {
            let a = PI + PI * k as f32 / per_curve as f32;
            points.push(Vec2::new(cx + r * a.cos(), r * a.sin()));
        }
        points.push(points[0]);
        points
    }

    /// The finish line (0 m of every distance): across both lanes at the end of the home
    /// straight, as the two end points.
    pub fn finish_line(&self) -> [Vec2; 2] {
        let x = self.inner_edge_x;
        [
            Vec2::new(x, self.straight),
            Vec2::new(x + 2.0 * LANE_WIDTH, self.straight),
        ]
    }

    /// The 500 m start line, 100 m before the finish along the inner lane's measuring line:
    /// on the home straight when it is longer than 100 m.
    pub fn start_line_500m(&self) -> [Vec2; 2] {
        let y = self.straight - 100.0;
        let x = self.inner_edge_x;
        [Vec2::new(x, y), Vec2::new(x + 2.0 * LANE_WIDTH, y)]
    }

    /// The crossing zone on the back straight, where the lane line is interrupted: y range.
    pub fn crossing(&self) -> (f32, f32) {
        (0.0, self.straight)
    }

    /// Whether a point lies on the ice of the two competition lanes.
    pub fn on_track(&self, p: Vec2) -> bool {
        let (cx, l) = (self.centre_x(), self.straight);
        let d = if p.y < 0.0 {
            p.distance(Vec2::new(cx, 0.0))
        } else if p.y > l {
            p.distance(Vec2::new(cx, l))
        } else {
            (p.x - cx).abs()
        };
        (self.radius..=self.radius + 2.0 * LANE_WIDTH).contains(&d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_inner_and_an_outer_lap_make_800_m() {
        let rink = Rink::default();
        assert!((rink.lap_length(0) + rink.lap_length(1) - 800.0).abs() < 1e-3);
        assert!((rink.straight - 110.46).abs() < 0.01, "{}", rink.straight);
    }

    #[test]
    fn the_home_straight_lane_centre_is_on_the_track() {
        let rink = Rink::default();
        assert!(rink.on_track(Vec2::new(0.0, 50.0)));
        assert!(!rink.on_track(Vec2::new(-10.0, 50.0)));
        let c = rink.contour(0.0, 32);
        assert!((c[0].x - rink.inner_edge_x).abs() < 1e-4 && (c[0].y - rink.straight).abs() < 1e-4);
    }
}
