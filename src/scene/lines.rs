//! Lines of constant width in pixels (tracks, arcs, LPM lines, legs): segments that the
//! renderer widens in screen space and anti-aliases in the shader, so that a track is as
//! thin next to the camera as far away, and crisp without multisampling.

use super::palette::Color;
use glam::Vec3;

/// One straight piece of a line, `width` pixels wide.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineSegment {
    pub a: Vec3,
    pub b: Vec3,
    pub color: Color,
    /// Width [px].
    pub width: f32,
}

/// The lines of a frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Lines {
    pub segments: Vec<LineSegment>,
}

impl Lines {
    /// A line through `points`, `width` pixels wide.
    pub(super) fn polyline(&mut self, points: &[Vec3], width: f32, color: Color) {
        self.segments.extend(points.windows(2).map(|p| LineSegment {
            a: p[0],
            b: p[1],
            color,
            width,
        }));
    }
}

impl Lines {
    /// A point drawn as a diamond `size` pixels across.
    pub(super) fn point(&mut self, at: Vec3, size: f32, color: Color) {
        self.segments.push(LineSegment {
            a: at,
            b: at,
            color,
            width: size / std::f32::consts::SQRT_2,
        });
    }
}

/// Widths [px] of the kinds of line.
pub(super) mod width {
    /// The model's body track and the ghost's.
    pub const TRACK: f32 = 3.0;
    /// Measured tracks and LPM lines.
    pub const MEASURED: f32 = 2.0;
    /// Lean arcs.
    pub const ARC: f32 = 2.5;
    /// Measured samples (diamonds).
    pub const SAMPLE: f32 = 7.0;
}
