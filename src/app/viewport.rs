//! The 3D viewport: the renderer draws the scene straight into the window's pass, inside
//! the viewport's rectangle (an egui paint callback), and the labels are painted over it
//! by egui; dragging orbits the camera, scrolling zooms.
//!
//! Drawing into the window itself, rather than into a texture that egui then copies onto
//! the window, spares a software rasteriser a whole pass over the view's pixels every frame.
//! The pass has the window's format, one sample and a depth buffer (see
//! [`crate::app::window`]); the window's clear colour is the scene's sky.

use crate::render::{Renderer, SceneDraws, paint_labels};
use crate::scene::Scene;
use crate::scene::camera::{
    CameraMode, MAX_DISTANCE, MAX_ELEVATION, MIN_DISTANCE, MIN_ELEVATION, Orbit,
};
use egui_wgpu::RenderState;

/// The renderer for the window's format.
pub struct Viewport {
    renderer: Renderer,
}

impl Viewport {
    pub fn new(gpu: &RenderState) -> Self {
        // Lines are anti-aliased in the shader: no multisampling, as in the window's pass.
        let samples = 1;
        Self {
            renderer: Renderer::new(&gpu.device, gpu.target_format, samples),
        }
    }

    /// Draws `scene` to fill the available space and returns the response for interaction.
    pub fn show(&mut self, ui: &mut egui::Ui, gpu: &RenderState, scene: &Scene) -> egui::Response {
        let size = ui.available_size().max(egui::vec2(16.0, 16.0));
        let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click_and_drag());
        let ppp = ui.pixels_per_point();
        let pixels = [(size.x * ppp).round() as u32, (size.y * ppp).round() as u32];
        let draws = self
            .renderer
            .prepare(&gpu.device, &gpu.queue, pixels, scene);
        ui.painter().add(egui_wgpu::Callback::new_paint_callback(
            rect,
            SceneCallback(draws),
        ));
        paint_labels(&ui.painter_at(rect), scene, rect);
        response
    }
}

/// The scene's draws, painted in the window's pass where egui reaches the viewport.
struct SceneCallback(SceneDraws);

impl egui_wgpu::CallbackTrait for SceneCallback {
    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        _resources: &egui_wgpu::CallbackResources,
    ) {
        self.0.paint(pass);
    }
}

/// Turns a drag or scroll over the viewport into orbit changes around `skater`; returns
/// whether anything changed. Another camera becomes the orbit camera from where its eye is
/// (`eye`, the pose on screen), so that the view turns instead of jumping.
pub fn orbit_from_input(
    response: &egui::Response,
    ui: &egui::Ui,
    (mode, orbit): (&mut CameraMode, &mut Orbit),
    (eye, skater): (glam::Vec3, glam::Vec3),
) -> bool {
    let drag = Some(response.drag_delta()).filter(|d| response.dragged() && *d != egui::Vec2::ZERO);
    let scroll =
        Some(ui.input(|i| i.smooth_scroll_delta.y)).filter(|s| response.hovered() && *s != 0.0);
    if drag.is_none() && scroll.is_none() {
        return false;
    }
    if *mode != CameraMode::Orbit {
        *mode = CameraMode::Orbit;
        *orbit = Orbit::through(eye, skater);
    }
    if let Some(d) = drag {
        orbit.azimuth -= d.x * 0.01;
        orbit.elevation = (orbit.elevation + d.y * 0.01).clamp(MIN_ELEVATION, MAX_ELEVATION);
    }
    if let Some(scroll) = scroll {
        orbit.distance =
            (orbit.distance * (-scroll * 0.002).exp()).clamp(MIN_DISTANCE, MAX_DISTANCE);
    }
    true
}
