//! Cameras: orbit, follow-the-skater, top-down over the straight and side view, each a pose
//! that is a function of the skater's position; [`SmoothCamera`] eases between poses.

use glam::{Mat4, Vec3};
use serde::{Deserialize, Serialize};

/// Where the camera looks from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum CameraMode {
    /// Behind and above the skater, looking along the straight.
    #[default]
    Follow,
    /// Straight down over the straight, the direction of travel to the right.
    Top,
    /// From outside the track at skater height, travel to the right.
    Side,
    /// Around the skater at a chosen azimuth and elevation.
    Orbit,
}

impl CameraMode {
    pub const ALL: [CameraMode; 4] = [
        CameraMode::Follow,
        CameraMode::Top,
        CameraMode::Side,
        CameraMode::Orbit,
    ];

    pub fn name(self) -> &'static str {
        match self {
            CameraMode::Follow => "follow",
            CameraMode::Top => "top",
            CameraMode::Side => "side",
            CameraMode::Orbit => "orbit",
        }
    }
}

/// Orbit parameters [rad, m].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    pub azimuth: f32,
    pub elevation: f32,
    pub distance: f32,
}

impl Default for Orbit {
    fn default() -> Self {
        Self {
            azimuth: -2.2,
            elevation: 0.35,
            distance: 9.0,
        }
    }
}

impl Orbit {
    /// The orbit around `skater` whose eye is at `eye`: where a drag starts orbiting from
    /// the pose on screen, instead of jumping to the orbit's last angles.
    pub fn through(eye: Vec3, skater: Vec3) -> Self {
        let d = eye - skater;
        let distance = d.length().clamp(MIN_DISTANCE, MAX_DISTANCE);
        let horizontal = d.truncate().length();
        Self {
            azimuth: d.y.atan2(d.x),
            elevation: d.z.atan2(horizontal).clamp(MIN_ELEVATION, MAX_ELEVATION),
            distance,
        }
    }
}

/// The orbit camera's nearest and farthest distance from the skater [m].
pub const MIN_DISTANCE: f32 = 2.0;
pub const MAX_DISTANCE: f32 = 80.0;
/// The orbit camera's lowest and highest elevation [rad].
pub const MIN_ELEVATION: f32 = 0.05;
pub const MAX_ELEVATION: f32 = 1.5;

/// A camera pose with its lens.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraPose {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    /// Vertical field of view [rad].
    pub fov_y: f32,
}

impl CameraPose {
    /// The pose for `mode` with the skater's upper body at `skater` and the straight spanning
    /// `y0..y1` along the lane at `lane_x`.
    pub fn new(
        mode: CameraMode,
        orbit: Orbit,
        skater: Vec3,
        straight: (f32, f32),
        lane_x: f32,
    ) -> Self {
        let fov_y = 40f32.to_radians();
        match mode {
            CameraMode::Follow => Self {
                eye: skater + Vec3::new(1.4, -4.8, 1.0),
                target: skater + Vec3::new(0.0, 1.5, -0.55),
                up: Vec3::Z,
                fov_y,
            },
            CameraMode::Top => {
                let (y0, y1) = straight;
                let middle = Vec3::new(lane_x, 0.5 * (y0 + y1), 0.0);
                // The straight runs across the screen: fit its length in the horizontal view.
                let half = 0.5 * (y1 - y0).max(10.0) * 1.1;
                let height = half / (fov_y * 0.5).tan() / (16.0 / 9.0);
                Self {
                    eye: middle + Vec3::Z * height,
                    target: middle,
                    up: Vec3::NEG_X,
                    fov_y,
                }
            }
            CameraMode::Side => Self {
                eye: Vec3::new(skater.x + 9.0, skater.y, 1.1),
                target: Vec3::new(skater.x, skater.y, 0.6),
                up: Vec3::Z,
                fov_y,
            },
            CameraMode::Orbit => {
                let dir = Vec3::new(
                    orbit.elevation.cos() * orbit.azimuth.cos(),
                    orbit.elevation.cos() * orbit.azimuth.sin(),
                    orbit.elevation.sin(),
                );
                Self {
                    eye: skater + dir * orbit.distance,
                    target: skater,
                    up: Vec3::Z,
                    fov_y,
                }
            }
        }
    }

    /// View-projection matrix (right-handed, depth 0..1) for an `aspect` width / height.
    pub fn view_projection(&self, aspect: f32) -> Mat4 {
        let far = (self.eye - self.target).length() * 4.0 + 200.0;
        Mat4::perspective_rh(self.fov_y, aspect, 0.1, far)
            * Mat4::look_at_rh(self.eye, self.target, self.up)
    }

    /// Pixel position of a world point in a `width` × `height` image, if in front of the camera.
    pub fn project(&self, p: Vec3, width: f32, height: f32) -> Option<glam::Vec2> {
        let clip = self.view_projection(width / height) * p.extend(1.0);
        (clip.w > 0.0).then(|| {
            let ndc = clip.truncate() / clip.w;
            glam::Vec2::new((ndc.x + 1.0) * 0.5 * width, (1.0 - ndc.y) * 0.5 * height)
        })
    }
}

/// Eases the camera towards the requested pose (critically damped, time constant `tau`),
/// so that mode changes and the skater's sway do not jerk the view.
#[derive(Clone, Copy, Debug)]
pub struct SmoothCamera {
    pub pose: Option<CameraPose>,
    pub tau: f32,
}

impl Default for SmoothCamera {
    fn default() -> Self {
        Self {
            pose: None,
            tau: 0.25,
        }
    }
}

impl SmoothCamera {
    /// Moves `dt` seconds towards `goal` and returns the current pose.
    pub fn update(&mut self, goal: CameraPose, dt: f32) -> CameraPose {
        let f = 1.0 - (-dt / self.tau).exp();
        let pose = match self.pose {
            None => goal,
            Some(p) => CameraPose {
                eye: p.eye.lerp(goal.eye, f),
                target: p.target.lerp(goal.target, f),
                up: p.up.lerp(goal.up, f).normalize_or(goal.up),
                fov_y: goal.fov_y,
            },
        };
        self.pose = Some(pose);
        pose
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoothing_converges_and_keeps_the_up_axis() {
        let skater = Vec3::new(0.0, 10.0, 1.1);
        let from = CameraPose::new(
            CameraMode::Follow,
            Orbit::default(),
            skater,
            (0.0, 80.0),
            0.0,
        );
        let to = CameraPose::new(CameraMode::Side, Orbit::default(), skater, (0.0, 80.0), 0.0);
        let mut cam = SmoothCamera::default();
        cam.update(from, 0.016);
        let mut last = (cam.pose.unwrap().eye - to.eye).length();
        for _ in 0..120 {
            let p = cam.update(to, 1.0 / 60.0);
            let d = (p.eye - to.eye).length();
            assert!(d <= last + 1e-6, "monotone approach");
            assert!((p.up - Vec3::Z).length() < 1e-6, "up stays vertical");
            last = d;
        }
        assert!(last < 0.01, "arrives: {last} m left");
    }

    #[test]
    fn the_top_view_puts_travel_to_the_right() {
        let pose = CameraPose::new(
            CameraMode::Top,
            Orbit::default(),
            Vec3::new(0.0, 40.0, 1.1),
            (0.0, 80.0),
            0.0,
        );
        let a = pose
            .project(Vec3::new(0.0, 10.0, 0.0), 1600.0, 900.0)
            .unwrap();
        let b = pose
            .project(Vec3::new(0.0, 70.0, 0.0), 1600.0, 900.0)
            .unwrap();
        assert!(b.x > a.x + 600.0 && (b.y - a.y).abs() < 1.0);
        assert!(a.x > 0.0 && b.x < 1600.0, "the straight fits");
    }
}
