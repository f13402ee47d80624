//! Triangles in the world: the primitives the scene is made of (quads, ribbons, camera-facing
//! lines, spheres, boxes, arrows, arcs).

use super::palette::Color;
use glam::Vec3;
use std::f32::consts::PI;

/// One vertex: position, normal (zero for unlit geometry) and colour.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub color: Color,
}

/// Indexed triangles.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
}

/// Blade length, height and (exaggerated) thickness [m].
pub(super) const BLADE: Vec3 = Vec3::new(0.45, 0.03, 0.08);

impl Mesh {
    pub(super) fn push(&mut self, position: Vec3, normal: Vec3, color: Color) -> u32 {
        self.vertices.push(Vertex {
            position: position.into(),
            normal: normal.into(),
            color,
        });
        self.vertices.len() as u32 - 1
    }

    pub(super) fn quad(&mut self, corners: [Vec3; 4], normal: Vec3, color: Color) {
        let i: Vec<u32> = corners
            .iter()
            .map(|c| self.push(*c, normal, color))
            .collect();
        self.indices.extend([i[0], i[1], i[2], i[0], i[2], i[3]]);
    }

    /// A flat, unlit band of `width` along `points` in the plane with normal `up`.
    pub(super) fn ribbon(&mut self, points: &[Vec3], width: f32, up: Vec3, color: Color) {
        self.band(
            points,
            width,
            |_, dir| dir.cross(up).normalize_or_zero(),
            color,
        );
    }

    /// A band of `width` along `points` that faces `eye` (a thick line in 3D).
    pub(super) fn line(&mut self, points: &[Vec3], width: f32, eye: Vec3, color: Color) {
        self.band(
            points,
            width,
            |p, dir| dir.cross(eye - p).normalize_or_zero(),
            color,
        );
    }

    /// An unlit band of `width` along `points`, offset sideways by `side(point, direction)`.
    pub(super) fn band(
        &mut self,
        points: &[Vec3],
        width: f32,
        side: impl Fn(Vec3, Vec3) -> Vec3,
        color: Color,
    ) {
        if points.len() < 2 {
            return;
        }
        let base = self.vertices.len() as u32;
        for (k, p) in points.iter().enumerate() {
            let dir = points[(k + 1).min(points.len() - 1)] - points[k.saturating_sub(1)];
            let offset = side(*p, dir) * (0.5 * width);
            self.push(*p - offset, Vec3::ZERO, color);
            self.push(*p + offset, Vec3::ZERO, color);
        }
        for k in 0..points.len() as u32 - 1 {
            let (a, b, c, d) = (
                base + 2 * k,
                base + 2 * k + 1,
                base + 2 * k + 2,
                base + 2 * k + 3,
            );
            self.indices.extend([a, b, d, a, d, c]);
        }
    }

    pub(super) fn sphere(&mut self, centre: Vec3, radius: f32, color: Color) {
        let (rings, segments) = (12u32, 24u32);
        let base = self.vertices.len() as u32;
        for r in 0..=rings {
            let phi = PI * r as f32 / rings as f32;
            for s in 0..=segments {
                let theta = 2.0 * PI * s as f32 / segments as f32;
                let n = Vec3::new(phi.sin() * theta.cos(), phi.sin() * theta.sin(), phi.cos());
                self.push(centre + n * radius, n, color);
            }
        }
        for r in 0..rings {
            for s in 0..segments {
                let a = base + r * (segments + 1) + s;
                let b = a + segments + 1;
                self.indices.extend([a, b, a + 1, a + 1, b, b + 1]);
            }
        }
    }

    /// A box with the given centre, unit axes and half extents.
    pub(super) fn cuboid(&mut self, centre: Vec3, axes: [Vec3; 3], half: Vec3, color: Color) {
        let [ax, ay, az] = [axes[0] * half.x, axes[1] * half.y, axes[2] * half.z];
        for (n, u, v) in [(ax, ay, az), (ay, az, ax), (az, ax, ay)] {
            for sign in [1.0f32, -1.0] {
                let c = centre + n * sign;
                let normal = (n * sign).normalize_or_zero();
                let (u, v) = if sign > 0.0 { (u, v) } else { (v, u) };
                self.quad([c - u - v, c + u - v, c + u + v, c - u + v], normal, color);
            }
        }
    }

    /// An arrow from `from` along `vector` facing `eye`.
    pub(super) fn arrow(&mut self, from: Vec3, vector: Vec3, width: f32, eye: Vec3, color: Color) {
        let length = vector.length();
        if length < 1e-4 {
            return;
        }
        let dir = vector / length;
        let head = (4.0 * width).min(0.4 * length);
        let neck = from + dir * (length - head);
        self.line(&[from, neck], width, eye, color);
        let side = dir.cross(eye - neck).normalize_or_zero() * (1.5 * width);
        let tip = from + vector;
        let i = [
            self.push(neck - side, Vec3::ZERO, color),
            self.push(neck + side, Vec3::ZERO, color),
            self.push(tip, Vec3::ZERO, color),
        ];
        self.indices.extend(i);
    }
}

/// Points of a circular arc around `centre` from direction `start` turning towards `towards`
/// by `angle` radians.
pub(super) fn arc(centre: Vec3, start: Vec3, towards: Vec3, radius: f32, angle: f32) -> Vec<Vec3> {
    let steps = ((angle.abs() / 0.05).ceil() as usize).max(2);
    (0..=steps)
        .map(|k| {
            let a = angle * k as f32 / steps as f32;
            centre + (start * a.cos() + towards * a.sin()) * radius
        })
        .collect()
}

pub(super) fn v3(x: f64, y: f64, z: f64) -> Vec3 {
    Vec3::new(x as f32, y as f32, z as f32)
}
