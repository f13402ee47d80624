//! The scene: a replay at time `t` with view options turned into drawable items (coloured
//! triangles and text labels) and a camera. No GPU types: the renderer draws whatever this
//! produces into a window or an off-screen texture.
//!
//! A frame is built in layers, each in its own file: the rink ([`rink_layer`]), the model's
//! and the measured tracks ([`tracks`]), the skater ([`skater`]) and the force and lean
//! glyphs with their labels ([`glyphs`]).

pub mod camera;
mod glyphs;
pub mod label_layout;
pub mod leg;
pub mod legend;
pub mod lines;
mod mesh;
pub mod palette;
pub mod rink;
mod rink_layer;
mod skater;
mod tracks;

pub use lines::{LineSegment, Lines};
pub use mesh::{Mesh, Vertex};
pub use palette::Color;

use crate::model::{Run, Sample};
use crate::recording::Location;
use crate::replay::{Replay, StraightModel};
use camera::{CameraMode, CameraPose, Orbit};
use glam::{Vec2, Vec3};
use mesh::v3;
use rink::Rink;

/// Text at a point of the world or, with `screen`, at a pixel offset from the top left (a
/// negative offset counts from the right or bottom edge).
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
    /// How the camera frames the skater (default [`CameraMode::Follow`]).
    pub camera: CameraMode,
    /// The orbit camera's angles and distance.
    pub orbit: Orbit,
    /// iGPS points and their track (default on).
    pub igps: bool,
    /// Motion-capture markers and their tracks (default on).
    pub mocap: bool,
    /// LPM lines (default on).
    pub lpm: bool,
    /// The model's upper-body and skate tracks (default on).
    pub model_track: bool,
    /// The ice-force arrow and the lean arcs with their labels (default on).
    pub glyphs: bool,
    /// The leg force arrow (default off).
    pub leg_force: bool,
    /// Lanes, lane line, finish and 500 m start lines (default on).
    pub rink_markings: bool,
    /// The skater: upper body, blades, leg (default on).
    pub skater: bool,
    /// The previous model run as a faint ghost, where one is given (default on).
    pub ghost: bool,
    /// The second straight's skater beside this one, where one is given (default on).
    pub second: bool,
    /// Seconds of track behind the cursor; `None` shows the whole straight (default 3 s).
    pub trail: Option<f64>,
    /// Arrow length per newton [m/N] (default 1 m per 1000 N).
    pub force_scale: f32,
    /// The legend of what is shown, in the frame (default on; the app lists it as toggles
    /// instead).
    pub legend: bool,
}

impl Default for ViewOptions {
    fn default() -> Self {
        Self {
            camera: CameraMode::Follow,
            orbit: Orbit::default(),
            igps: true,
            mocap: true,
            lpm: true,
            model_track: true,
            glyphs: true,
            leg_force: false,
            rink_markings: true,
            skater: true,
            ghost: true,
            second: true,
            trail: Some(3.0),
            force_scale: 1.0 / 1000.0,
            legend: true,
        }
    }
}

/// Everything to draw for one frame.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Opaque triangles.
    pub mesh: Mesh,
    /// Lines of constant width in pixels, drawn over the opaque triangles.
    pub lines: Lines,
    /// See-through triangles (the ghost of the previous run), drawn last without hiding
    /// anything behind them.
    pub translucent: Mesh,
    /// Spheres (centre, radius [m]) that labels must not cover: the skater's body.
    pub keep_out: Vec<(Vec3, f32)>,
    pub labels: Vec<Label>,
    /// The legs of the figures as drawn (hip, knee, foot), for checks of the figure.
    pub legs: Vec<leg::Leg>,
    /// The skater's upper body, which the cameras frame and the orbit turns around.
    pub focus: Vec3,
    pub camera: CameraPose,
    pub background: Color,
}

/// What is drawn beside the current straight: the run before the last change (the ghost)
/// and a second straight's skater.
#[derive(Clone, Copy, Default)]
pub struct Beside<'a> {
    pub ghost: Option<&'a Run>,
    pub second: Option<&'a SecondSkater<'a>>,
}

/// Another straight's skater drawn beside this one (two straights side by side): its replay
/// at the time synced with the cursor, moved onto this straight by `offset`.
pub struct SecondSkater<'a> {
    pub replay: &'a Replay,
    /// Its time [s]; `None` where it has no moment synced with the cursor (not drawn).
    pub t: Option<f64>,
    /// Added to its positions [m].
    pub offset: Vec3,
    /// Its label (which straight, how far behind).
    pub label: String,
}

/// What the view says between straights, where nothing was measured.
pub const NOT_MEASURED: &str = "curve — not measured";
/// How far past a straight's ends [s] its model still stands for the cursor (a sample step).
const MEASURED_SLACK: f64 = 0.011;

/// Radius of the upper-body sphere: a sphere of water of the body mass [m].
pub fn body_radius(mass: f64) -> f32 {
    ((3.0 * mass.max(1.0) / (4.0 * std::f64::consts::PI * 1000.0)).cbrt()) as f32
}

/// One frame under construction: what every layer needs, and what they have drawn so far.
struct Frame<'a> {
    replay: &'a Replay,
    view: &'a ViewOptions,
    t: f64,
    /// The straight under the cursor, else the nearest one.
    straight: Option<&'a StraightModel>,
    /// The model at the cursor.
    sample: Option<&'a Sample>,
    /// Where the upper body is drawn: the model's, else the measured one.
    body: Vec3,
    eye: Vec3,
    mesh: Mesh,
    lines: Lines,
    translucent: Mesh,
    keep_out: Vec<(Vec3, f32)>,
    labels: Vec<Label>,
    legs: Vec<leg::Leg>,
}

impl Frame<'_> {
    /// The part of [t0, t1] that the trail shows.
    fn window(&self, t0: f64, t1: f64) -> (f64, f64) {
        match self.view.trail {
            Some(trail) => ((self.t - trail).max(t0), self.t.min(t1)),
            None => (t0, t1),
        }
    }
}

impl Scene {
    /// Where the keep-out spheres lie on a screen of `size` pixels (their bounding squares).
    pub fn keep_out_rects(&self, size: Vec2) -> Vec<label_layout::ScreenRect> {
        let right = (self.camera.target - self.camera.eye)
            .cross(self.camera.up)
            .normalize_or_zero();
        (self.keep_out.iter())
            .filter_map(|(centre, radius)| {
                let c = self.camera.project(*centre, size.x, size.y)?;
                let edge = self
                    .camera
                    .project(*centre + right * *radius, size.x, size.y)?;
                let r = (edge - c).length();
                Some(label_layout::ScreenRect {
                    min: c - Vec2::splat(r),
                    size: Vec2::splat(2.0 * r),
                })
            })
            .collect()
    }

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
        Self::build_beside(
            replay,
            t,
            view,
            Beside {
                ghost,
                second: None,
            },
        )
    }

    /// The scene of `replay` at time `t` with what `beside` adds: the ghost, a second
    /// straight's skater.
    pub fn build_beside(replay: &Replay, t: f64, view: &ViewOptions, beside: Beside) -> Scene {
        let rec = &replay.recording;
        let straight = replay.straight_at(t);
        let nearest = replay.sample_at(t);
        // Between straights (a curve) nothing is measured: the camera stays by the nearest
        // straight, but no figure or glyph is drawn there, and the view says why.
        let measured =
            straight.is_some_and(|s| t >= s.t0 - MEASURED_SLACK && t <= s.t1 + MEASURED_SLACK);
        let sample = nearest.filter(|_| measured);
        let body = nearest
            .map(|s| v3(s.x_b, s.y_b, s.z_b))
            .or_else(|| {
                rec.positions(Location::Body)
                    .and_then(|b| b.interpolate(t, 0.2))
                    .map(|p| v3(p[0], p[1], p[2]))
            })
            .unwrap_or(Vec3::new(0.0, 0.0, 1.1));
        let camera = CameraPose::new(
            view.camera,
            view.orbit,
            body,
            straight_span(replay, straight),
            0.0,
        );
        let mut frame = Frame {
            replay,
            view,
            t,
            straight,
            sample,
            body,
            eye: camera.eye,
            mesh: Mesh::default(),
            lines: Lines::default(),
            translucent: Mesh::default(),
            keep_out: Vec::new(),
            labels: Vec::new(),
            legs: Vec::new(),
        };
        frame.rink();
        frame.model_tracks();
        if let Some(run) = beside.ghost {
            frame.ghost(run);
        }
        frame.measured_tracks();
        frame.skater();
        if let Some(second) = beside.second {
            frame.second_skater(second);
        }
        frame.glyphs();
        if !measured && !replay.straights.is_empty() {
            frame.labels.push(Label {
                anchor: body,
                screen: None,
                text: NOT_MEASURED.to_owned(),
                color: palette::TEXT,
            });
        }
        frame.legend(&legend::Present::of(
            replay,
            beside.ghost.is_some(),
            beside.second.is_some(),
        ));
        frame.scale_bar();
        Scene {
            mesh: frame.mesh,
            lines: frame.lines,
            translucent: frame.translucent,
            keep_out: frame.keep_out,
            labels: frame.labels,
            legs: frame.legs,
            focus: body,
            camera,
            background: palette::SKY,
        }
    }
}

/// The span of y the camera frames for `straight`: where its body samples lie, else the
/// home straight of the rink.
fn straight_span(replay: &Replay, straight: Option<&StraightModel>) -> (f32, f32) {
    let rink = Rink::default();
    straight.map_or((0.0, rink.straight), |s| {
        let ys: Vec<f32> = (replay.recording.positions(Location::Body))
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
    })
}
