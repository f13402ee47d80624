//! The scene: a replay at time `t` with view options turned into drawable items (coloured
//! triangles and text labels) and a camera. No GPU types: the renderer draws whatever this
//! produces into a window or an off-screen texture.

pub mod camera;
pub mod rink;

use crate::model::{Run, Sample, Side};
use crate::recording::{Location, Track};
use crate::replay::{Replay, nearest_sample};
use camera::{CameraMode, CameraPose, Orbit};
use glam::{Vec2, Vec3};
use rink::{LANE_WIDTH, Rink};
use std::f32::consts::PI;

/// Linear RGBA colour.
pub type Color = [f32; 4];

/// Colours of the scene, exposed so that tests can find things by colour.
pub mod palette {
    use super::Color;
    pub const SKY: Color = [0.52, 0.60, 0.70, 1.0];
    pub const ICE: Color = [0.80, 0.88, 0.95, 1.0];
    pub const TRACK: Color = [0.88, 0.94, 0.99, 1.0];
    pub const LANE_LINE: Color = [0.10, 0.25, 0.75, 1.0];
    pub const FINISH: Color = [0.85, 0.05, 0.05, 1.0];
    pub const BODY: Color = [0.95, 0.45, 0.05, 1.0];
    pub const ACTIVE_SKATE: Color = [0.95, 0.80, 0.05, 1.0];
    pub const SWING_SKATE: Color = [0.35, 0.35, 0.40, 1.0];
    pub const LEG: Color = [0.30, 0.30, 0.30, 1.0];
    pub const MODEL_TRACK: Color = [0.05, 0.55, 0.20, 1.0];
    pub const MODEL_SKATE_TRACK: Color = [0.25, 0.70, 0.35, 1.0];
    pub const IGPS: Color = [0.80, 0.05, 0.55, 1.0];
    pub const LPM: Color = [0.00, 0.60, 0.70, 1.0];
    pub const ICE_FORCE: Color = [0.90, 0.10, 0.10, 1.0];
    pub const LEG_FORCE: Color = [0.45, 0.10, 0.70, 1.0];
    pub const LEAN_MODEL: Color = [0.05, 0.55, 0.20, 1.0];
    pub const LEAN_MEASURED: Color = [0.80, 0.05, 0.55, 1.0];
    pub const TEXT: Color = [0.05, 0.05, 0.08, 1.0];
    /// The previous model run, kept faint for comparison.
    pub const GHOST: Color = [0.05, 0.35, 0.15, 0.35];
}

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

/// Text at a point of the world or, with `screen`, at a pixel offset from the top left.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    pub anchor: Vec3,
    pub screen: Option<Vec2>,
    pub text: String,
    pub color: Color,
}

/// What to show.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewOptions {
    pub camera: CameraMode,
    pub orbit: Orbit,
    pub igps: bool,
    pub lpm: bool,
    pub model_track: bool,
    pub glyphs: bool,
    pub leg_force: bool,
    pub rink_markings: bool,
    pub skater: bool,
    /// The previous model run as a faint ghost (where one is given).
    pub ghost: bool,
    /// Seconds of track behind the cursor; `None` shows the whole straight.
    pub trail: Option<f64>,
    /// Arrow length per newton [m/N].
    pub force_scale: f32,
}

impl Default for ViewOptions {
    fn default() -> Self {
        Self {
            camera: CameraMode::Follow,
            orbit: Orbit::default(),
            igps: true,
            lpm: true,
            model_track: true,
            glyphs: true,
            leg_force: false,
            rink_markings: true,
            skater: true,
            ghost: true,
            trail: Some(3.0),
            force_scale: 1.0 / 1000.0,
        }
    }
}

/// Everything to draw for one frame.
#[derive(Clone, Debug)]
pub struct Scene {
    pub mesh: Mesh,
    pub labels: Vec<Label>,
    pub camera: CameraPose,
    pub background: Color,
}

/// Radius of the upper-body sphere: a sphere of water of the body mass [m].
pub fn body_radius(mass: f64) -> f32 {
    ((3.0 * mass.max(1.0) / (4.0 * std::f64::consts::PI * 1000.0)).cbrt()) as f32
}

/// Blade length, height and (exaggerated) thickness [m].
const BLADE: Vec3 = Vec3::new(0.45, 0.03, 0.08);

impl Mesh {
    fn push(&mut self, position: Vec3, normal: Vec3, color: Color) -> u32 {
        self.vertices.push(Vertex {
            position: position.into(),
            normal: normal.into(),
            color,
        });
        self.vertices.len() as u32 - 1
    }

    fn quad(&mut self, corners: [Vec3; 4], normal: Vec3, color: Color) {
        let i: Vec<u32> = corners
            .iter()
            .map(|c| self.push(*c, normal, color))
            .collect();
        self.indices.extend([i[0], i[1], i[2], i[0], i[2], i[3]]);
    }

    /// A flat, unlit band of `width` along `points` in the plane with normal `up`.
    fn ribbon(&mut self, points: &[Vec3], width: f32, up: Vec3, color: Color) {
        self.band(
            points,
            width,
            |_, dir| dir.cross(up).normalize_or_zero(),
            color,
        );
    }

    /// A band of `width` along `points` that faces `eye` (a thick line in 3D).
    fn line(&mut self, points: &[Vec3], width: f32, eye: Vec3, color: Color) {
        self.band(
            points,
            width,
            |p, dir| dir.cross(eye - p).normalize_or_zero(),
            color,
        );
    }

    /// An unlit band of `width` along `points`, offset sideways by `side(point, direction)`.
    fn band(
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

    fn sphere(&mut self, centre: Vec3, radius: f32, color: Color) {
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
    fn cuboid(&mut self, centre: Vec3, axes: [Vec3; 3], half: Vec3, color: Color) {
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
    fn arrow(&mut self, from: Vec3, vector: Vec3, width: f32, eye: Vec3, color: Color) {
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
fn arc(centre: Vec3, start: Vec3, towards: Vec3, radius: f32, angle: f32) -> Vec<Vec3> {
    let steps = ((angle.abs() / 0.05).ceil() as usize).max(2);
    (0..=steps)
        .map(|k| {
            let a = angle * k as f32 / steps as f32;
            centre + (start * a.cos() + towards * a.sin()) * radius
        })
        .collect()
}

fn v3(x: f64, y: f64, z: f64) -> Vec3 {
    Vec3::new(x as f32, y as f32, z as f32)
}

/// Heading unit vector and outward normal of a blade (spec "Inputs").
fn blade_frame(side: Side, theta: f32) -> (Vec3, Vec3) {
    let s = match side {
        Side::Left => -1.0,
        Side::Right => 1.0,
    };
    let (sin, cos) = theta.sin_cos();
    (Vec3::new(s * sin, cos, 0.0), Vec3::new(s * cos, -sin, 0.0))
}

impl Scene {
    /// The scene of `replay` at time `t`.
    pub fn build(replay: &Replay, t: f64, view: &ViewOptions) -> Scene {
        Self::build_with_ghost(replay, t, view, None)
    }

    /// The scene of `replay` at time `t`, with `ghost` (a previous run of the current
    /// straight) drawn faintly beside the current one.
    pub fn build_with_ghost(
        replay: &Replay,
        t: f64,
        view: &ViewOptions,
        ghost: Option<&Run>,
    ) -> Scene {
        let rec = &replay.recording;
        let rink = Rink::default();
        let straight = replay.straight_at(t);
        let sample = replay.sample_at(t);
        let body = sample
            .map(|s| v3(s.x_b, s.y_b, s.z_b))
            .or_else(|| {
                rec.igps
                    .get(&Location::Body)
                    .and_then(|b| b.interpolate(t, 0.2))
                    .map(|p| v3(p[0], p[1], p[2]))
            })
            .unwrap_or(Vec3::new(0.0, 0.0, 1.1));
        let span = straight.map_or((0.0, rink.straight), |s| {
            let ys: Vec<f32> = rec
                .igps
                .get(&Location::Body)
                .map(|b| {
                    b.window(s.t0, s.t1 + 1e-6)
                        .v
                        .iter()
                        .map(|p| p[1] as f32)
                        .collect()
                })
                .unwrap_or_default();
            let lo = ys.iter().copied().fold(f32::INFINITY, f32::min);
            let hi = ys.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            if lo < hi {
                (lo, hi)
            } else {
                (0.0, rink.straight)
            }
        });
        let camera = CameraPose::new(view.camera, view.orbit, body, span, 0.0);
        let eye = camera.eye;
        // Lines keep a minimum on-screen width whatever the distance.
        let scale = |p: Vec3| (p - eye).length() * 0.0025;
        let mut mesh = Mesh::default();
        let mut labels = Vec::new();

        // The ice, the track and its markings.
        let (cx, l) = (rink.centre_x(), rink.straight);
        let margin = rink.radius + 2.0 * LANE_WIDTH + 20.0;
        let z = |h: f32| move |p: &Vec2| p.extend(h);
        mesh.quad(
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
        mesh.ribbon(&lane_middle, 2.0 * LANE_WIDTH, Vec3::Z, palette::TRACK);
        if view.rink_markings {
            for offset in [0.0, 2.0 * LANE_WIDTH] {
                let edge: Vec<Vec3> = rink.contour(offset, 48).iter().map(z(0.004)).collect();
                mesh.ribbon(&edge, 0.08, Vec3::Z, palette::LANE_LINE);
            }
            // The lane line, open over the crossing straight (the back straight).
            let lane_line: Vec<Vec3> = rink.contour(LANE_WIDTH, 48).iter().map(z(0.004)).collect();
            let half = lane_line.len() / 2;
            mesh.ribbon(&lane_line[..half], 0.06, Vec3::Z, palette::LANE_LINE);
            mesh.ribbon(&lane_line[half..], 0.06, Vec3::Z, palette::LANE_LINE);
            for (line, color, text) in [
                (rink.finish_line(), palette::FINISH, "finish (0 m)"),
                (rink.start_line_500m(), palette::LANE_LINE, "500 m start"),
            ] {
                let pts = [line[0].extend(0.005), line[1].extend(0.005)];
                mesh.ribbon(&pts, 0.10, Vec3::Z, color);
                labels.push(Label {
                    anchor: line[1].extend(0.3),
                    screen: None,
                    text: text.into(),
                    color: palette::TEXT,
                });
            }
        }

        let window = |t0: f64, t1: f64| match view.trail {
            Some(trail) => ((t - trail).max(t0), t.min(t1)),
            None => (t0, t1),
        };
        if view.model_track
            && let Some(st) = straight
            && let Ok(run) = &st.run
        {
            let (a, b) = window(st.t0, st.t1);
            let part: Vec<&Sample> = run
                .samples
                .iter()
                .filter(|s| s.t >= a && s.t <= b)
                .collect();
            let track: Vec<Vec3> = part.iter().map(|s| v3(s.x_b, s.y_b, s.z_b)).collect();
            mesh.line(&track, 0.04f32.max(scale(body)), eye, palette::MODEL_TRACK);
            for side in [Side::Left, Side::Right] {
                // One ribbon per contiguous stretch of this skate on the ice.
                for stretch in part
                    .chunk_by(|p, q| p.side == q.side)
                    .filter(|c| c[0].side == side)
                {
                    let pts: Vec<Vec3> = stretch.iter().map(|s| v3(s.x_s, s.y_s, 0.006)).collect();
                    mesh.ribbon(&pts, 0.05, Vec3::Z, palette::MODEL_SKATE_TRACK);
                }
            }
        }
        if view.ghost
            && let Some(run) = ghost
            && let Some(st) = straight
        {
            let (a, b) = window(st.t0, st.t1);
            let track: Vec<Vec3> = run
                .samples
                .iter()
                .filter(|s| s.t >= a && s.t <= b)
                .map(|s| v3(s.x_b, s.y_b, s.z_b))
                .collect();
            mesh.line(&track, 0.04f32.max(scale(body)), eye, palette::GHOST);
            if view.skater
                && let Some(s) = nearest_sample(run, t)
            {
                let radius = body_radius(rec.meta.params().mass);
                mesh.sphere(v3(s.x_b, s.y_b, s.z_b), radius, palette::GHOST);
            }
        }
        let (t0, t1) = straight.map_or((t - 5.0, t + 5.0), |s| (s.t0, s.t1));
        let (a, b) = window(t0, t1);
        if view.igps {
            for (loc, track) in &rec.igps {
                let part = track.window(a, b + 1e-9);
                let lift = |p: &[f64; 3]| {
                    if *loc == Location::Body {
                        v3(p[0], p[1], p[2])
                    } else {
                        v3(p[0], p[1], p[2].max(0.0) + 0.01)
                    }
                };
                let points: Vec<Vec3> = part.v.iter().map(lift).collect();
                for p in &points {
                    let r = 0.05f32.max(scale(*p) * 1.5);
                    mesh.quad(
                        [
                            *p + Vec3::new(-r, 0.0, 0.0),
                            *p + Vec3::new(0.0, -r, 0.0),
                            *p + Vec3::new(r, 0.0, 0.0),
                            *p + Vec3::new(0.0, r, 0.0),
                        ],
                        Vec3::ZERO,
                        palette::IGPS,
                    );
                    mesh.quad(
                        [
                            *p + Vec3::new(0.0, 0.0, -r),
                            *p + Vec3::new(0.0, -r, 0.0),
                            *p + Vec3::new(0.0, 0.0, r),
                            *p + Vec3::new(0.0, r, 0.0),
                        ],
                        Vec3::ZERO,
                        palette::IGPS,
                    );
                }
                for run in connected(&part, track.nominal_period()) {
                    let pts: Vec<Vec3> = run.iter().map(|&i| points[i]).collect();
                    mesh.line(&pts, 0.015f32.max(scale(body) * 0.5), eye, palette::IGPS);
                }
            }
        }
        if view.lpm {
            for (loc, track) in &rec.lpm {
                let part = track.window(a, b + 1e-9);
                let height = if *loc == Location::Body {
                    body.z
                } else {
                    0.008
                };
                for run in connected(&part, track.nominal_period()) {
                    let pts: Vec<Vec3> = run
                        .iter()
                        .map(|&i| Vec3::new(part.v[i][0] as f32, part.v[i][1] as f32, height))
                        .collect();
                    mesh.line(&pts, 0.02f32.max(scale(body) * 0.6), eye, palette::LPM);
                }
            }
        }

        if view.skater
            && let Some(s) = sample
        {
            mesh.sphere(body, body_radius(rec.meta.params().mass), palette::BODY);
            let active = s.side;
            for side in [Side::Left, Side::Right] {
                let measured_lean = rec
                    .lean
                    .get(&side)
                    .and_then(|tr| tr.interpolate(t, 0.05))
                    .map(|v| v[0] as f32);
                let (position, theta, lean, color) = if side == active {
                    (
                        v3(s.x_s, s.y_s, 0.0),
                        s.theta as f32,
                        measured_lean.unwrap_or(s.lean_deg as f32),
                        palette::ACTIVE_SKATE,
                    )
                } else {
                    let Some(p) = rec
                        .igps
                        .get(&Location::skate(side))
                        .and_then(|tr| tr.interpolate(t, 0.2))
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
                let (h, n_out) = blade_frame(side, theta);
                let n_in = -n_out;
                let tilt = lean.to_radians();
                let up = Vec3::Z * tilt.cos() + n_in * tilt.sin();
                let across = up.cross(h).normalize_or_zero();
                mesh.cuboid(
                    position + up * (0.5 * BLADE.z),
                    [h, across, up],
                    0.5 * BLADE,
                    color,
                );
                if side == active {
                    mesh.line(&[body, position + up * BLADE.z], 0.05, eye, palette::LEG);
                }
            }
        }
        if view.glyphs
            && let Some(s) = sample
        {
            let active = s.side;
            let (_, n_out) = blade_frame(active, s.theta as f32);
            let skate = v3(s.x_s, s.y_s, 0.0);
            let force = s.ice_force().as_vec3();
            mesh.arrow(
                skate,
                force * view.force_scale,
                0.03,
                eye,
                palette::ICE_FORCE,
            );
            labels.push(Label {
                anchor: skate + force * view.force_scale,
                screen: None,
                text: format!("{:.0} N", s.f_n),
                color: palette::ICE_FORCE,
            });
            if view.leg_force {
                let leg = Vec3::new(s.f_leg_x as f32, s.f_leg_y as f32, s.f_leg_z as f32);
                mesh.arrow(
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
            mesh.line(
                &arc(arc_centre, Vec3::Z, -n_out, 0.6, model.to_radians()),
                0.02,
                eye,
                palette::LEAN_MODEL,
            );
            let tip = |deg: f32, r: f32| {
                arc_centre + (Vec3::Z * deg.to_radians().cos() - n_out * deg.to_radians().sin()) * r
            };
            labels.push(Label {
                anchor: tip(model, 0.7),
                screen: None,
                text: format!("model {model:.0}°"),
                color: palette::LEAN_MODEL,
            });
            if let Some(measured) = rec.lean.get(&active).and_then(|tr| tr.interpolate(t, 0.05)) {
                let m = measured[0] as f32;
                mesh.line(
                    &arc(arc_centre, Vec3::Z, -n_out, 0.8, m.to_radians()),
                    0.02,
                    eye,
                    palette::LEAN_MEASURED,
                );
                labels.push(Label {
                    anchor: tip(m, 0.95),
                    screen: None,
                    text: format!("Xsens {m:.0}°"),
                    color: palette::LEAN_MEASURED,
                });
            }
            labels.push(Label {
                anchor: Vec3::ZERO,
                screen: Some(Vec2::new(12.0, 12.0)),
                text: format!(
                    "t = {t:.2} s   ice force: 1 m = {:.0} N",
                    1.0 / view.force_scale
                ),
                color: palette::TEXT,
            });
        }
        Scene {
            mesh,
            labels,
            camera,
            background: palette::SKY,
        }
    }
}

/// Runs of consecutive sample indices without a gap (an interval over 1.5 nominal periods).
fn connected<const N: usize>(track: &Track<N>, period: Option<f64>) -> Vec<Vec<usize>> {
    let limit = period.map_or(f64::INFINITY, |p| 1.5 * p);
    let mut runs: Vec<Vec<usize>> = Vec::new();
    for i in 0..track.len() {
        match runs.last_mut() {
            Some(run) if track.t[i] - track.t[i - 1] <= limit => run.push(i),
            _ => runs.push(vec![i]),
        }
    }
    runs.retain(|r| r.len() > 1);
    runs
}
