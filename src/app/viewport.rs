//! The 3D viewport: the renderer draws the scene into a texture on eframe's own wgpu device,
//! and egui shows that texture; dragging orbits the camera, scrolling zooms.

use crate::render::{FrameTextures, Renderer};
use crate::scene::Scene;
use crate::scene::camera::{CameraMode, Orbit};
use egui_wgpu::RenderState;

/// Format of the viewport texture: display values, as in off-screen frames; egui draws them
/// unchanged onto the (non-sRGB) window surface, so the window shows the PNG's pixels.
const FORMAT: wgpu::TextureFormat = crate::render::OFFSCREEN_FORMAT;

/// The renderer and the texture egui shows.
pub struct Viewport {
    renderer: Renderer,
    frame: Option<(FrameTextures, egui::TextureId)>,
}

impl Viewport {
    pub fn new(gpu: &RenderState) -> Self {
        // Lines are anti-aliased in the shader: no multisampling, four times fewer samples
        // to shade and resolve every frame.
        let samples = 1;
        Self {
            renderer: Renderer::new(&gpu.device, FORMAT, samples),
            frame: None,
        }
    }

    /// Draws `scene` to fill the available space and returns the response for interaction.
    pub fn show(&mut self, ui: &mut egui::Ui, gpu: &RenderState, scene: &Scene) -> egui::Response {
        let size = ui.available_size().max(egui::vec2(16.0, 16.0));
        let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click_and_drag());
        let ppp = ui.pixels_per_point();
        let pixels = [(size.x * ppp).round() as u32, (size.y * ppp).round() as u32];
        let resized = self.frame.as_ref().is_none_or(|(f, _)| f.size() != pixels);
        if resized {
            let textures = FrameTextures::new(
                &gpu.device,
                &self.renderer,
                pixels,
                wgpu::TextureUsages::TEXTURE_BINDING,
            );
            let view = textures.color.create_view(&Default::default());
            let mut egui_renderer = gpu.renderer.write();
            // Shown pixel for pixel: no filtering to pay for.
            let id = match self.frame.take() {
                Some((_, id)) => {
                    egui_renderer.update_egui_texture_from_wgpu_texture(
                        &gpu.device,
                        &view,
                        wgpu::FilterMode::Nearest,
                        id,
                    );
                    id
                }
                None => egui_renderer.register_native_texture(
                    &gpu.device,
                    &view,
                    wgpu::FilterMode::Nearest,
                ),
            };
            self.frame = Some((textures, id));
        }
        if let Some((textures, id)) = &self.frame {
            let mut encoder = gpu.device.create_command_encoder(&Default::default());
            textures.draw(
                &mut self.renderer,
                &gpu.device,
                &gpu.queue,
                &mut encoder,
                scene,
            );
            gpu.queue.submit([encoder.finish()]);
            ui.painter().image(
                *id,
                rect,
                egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
                egui::Color32::WHITE,
            );
        }
        response
    }
}

/// Turns a drag or scroll over the viewport into orbit changes (switching to the orbit
/// camera); returns whether anything changed.
pub fn orbit_from_input(
    response: &egui::Response,
    ui: &egui::Ui,
    mode: &mut CameraMode,
    orbit: &mut Orbit,
) -> bool {
    let mut changed = false;
    if response.dragged() {
        let d = response.drag_delta();
        if d != egui::Vec2::ZERO {
            *mode = CameraMode::Orbit;
            orbit.azimuth -= d.x * 0.01;
            orbit.elevation = (orbit.elevation + d.y * 0.01).clamp(0.05, 1.5);
            changed = true;
        }
    }
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            *mode = CameraMode::Orbit;
            orbit.distance = (orbit.distance * (-scroll * 0.002).exp()).clamp(2.0, 80.0);
            changed = true;
        }
    }
    changed
}
