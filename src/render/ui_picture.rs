//! Egui drawn off screen: a picture (a stroke overlay's plot for `skater strokes --png`) or
//! a whole window frame by frame (the app's, for its pixel tests and its benchmark), the same
//! widgets and the same pass as in a window, without one.

use super::labels::screen_input;
use super::{DEPTH_FORMAT, Offscreen, RenderError};
use egui::mutex::RwLock;
use std::sync::Arc;

/// A window drawn off screen, as eframe draws one: its egui context, and the device state
/// the UI sees (`egui_wgpu::RenderState`, so that paint callbacks such as the 3D view draw
/// into the window's pass, with a depth buffer there).
pub struct OffscreenWindow {
    pub ctx: egui::Context,
    pub state: egui_wgpu::RenderState,
}

impl Offscreen {
    /// A window the size of this target, painted as the app's (`app::window`): the
    /// adapter's own texture filtering, no dithering.
    pub fn window(&self) -> OffscreenWindow {
        self.window_with(false)
    }

    /// A window whose painter filters textures in the shader where `predictable` (the same
    /// pixels on every adapter, as kittest's snapshots; a picture's cost, not a frame's).
    fn window_with(&self, predictable: bool) -> OffscreenWindow {
        let painter = egui_wgpu::Renderer::new(
            &self.gpu.device,
            self.renderer.format,
            egui_wgpu::RendererOptions {
                msaa_samples: 1,
                depth_stencil_format: Some(DEPTH_FORMAT),
                dithering: false,
                predictable_texture_filtering: predictable,
            },
        );
        OffscreenWindow {
            ctx: egui::Context::default(),
            state: egui_wgpu::RenderState {
                adapter: self.gpu.adapter.clone(),
                available_adapters: vec![self.gpu.adapter.clone()],
                instance: self.gpu.instance.clone(),
                device: self.gpu.device.clone(),
                queue: self.gpu.queue.clone(),
                target_format: self.renderer.format,
                renderer: Arc::new(RwLock::new(painter)),
            },
        }
    }

    /// Runs `ui` for one frame of `window` with `input` (its screen is this target's size)
    /// and draws it as eframe does: the pass cleared to `clear` (display values), then
    /// egui's shapes and paint callbacks; returns the frame.
    pub fn render_window_frame(
        &mut self,
        window: &OffscreenWindow,
        mut input: egui::RawInput,
        clear: [f32; 4],
        ui: impl FnMut(&mut egui::Ui),
    ) -> Result<image::RgbaImage, RenderError> {
        let size = self.frame.size();
        let [w, h] = size.map(|x| x as f32);
        input.screen_rect = screen_input(w, h).screen_rect;
        let output = window.ctx.run_ui(input, ui);
        let jobs = window.ctx.tessellate(output.shapes, 1.0);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: size,
            pixels_per_point: 1.0,
        };
        let device = &self.gpu.device;
        let queue = &self.gpu.queue;
        let mut painter = window.state.renderer.write();
        let mut textures = output.textures_delta;
        upload(&mut painter, device, queue, &textures);
        let mut encoder = device.create_command_encoder(&Default::default());
        let extra = painter.update_buffers(device, queue, &mut encoder, &jobs, &screen);
        queue.submit(extra);
        let color = self.frame.color.create_view(&Default::default());
        let depth = self.frame.depth.create_view(&Default::default());
        {
            let [r, g, b, a] = clear.map(f64::from);
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("ui window"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &color,
                    resolve_target: None,
                    depth_slice: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                ..Default::default()
            });
            painter.render(&mut pass.forget_lifetime(), &jobs, &screen);
        }
        free(&mut painter, &mut textures);
        drop(painter);
        self.read_back(encoder)
    }

    /// Runs `ui` over the whole frame (two passes, so that what egui measures on its first
    /// settles) and returns what it drew, on egui's panel colour.
    pub fn render_ui(
        &mut self,
        mut ui: impl FnMut(&mut egui::Ui),
    ) -> Result<image::RgbaImage, RenderError> {
        // Its own window: the fonts of this context are not the scene labels'. A fresh
        // context for each picture (no plot remembers another's bounds), one painter.
        let state = match self.picture_state.take() {
            Some(state) => state,
            None => self.window_with(true).state,
        };
        let window = OffscreenWindow {
            ctx: egui::Context::default(),
            state,
        };
        let background = window.ctx.global_style().visuals.panel_fill;
        let clear = background.to_normalized_gamma_f32();
        // The first pass is laid out, not drawn; its textures (the font atlas) are
        // uploaded for the second's.
        let [w, h] = self.frame.size().map(|x| x as f32);
        let mut first = window.ctx.run_ui(screen_input(w, h), &mut ui);
        {
            let mut painter = window.state.renderer.write();
            upload(
                &mut painter,
                &self.gpu.device,
                &self.gpu.queue,
                &first.textures_delta,
            );
            free(&mut painter, &mut first.textures_delta);
        }
        let picture = self.render_window_frame(&window, Default::default(), clear, &mut ui);
        self.picture_state = Some(window.state);
        picture
    }
}

/// Uploads what egui's textures gained in a frame.
fn upload(
    painter: &mut egui_wgpu::Renderer,
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    textures: &egui::TexturesDelta,
) {
    for (id, deltas) in &textures.set {
        for delta in deltas {
            painter.update_texture(device, queue, *id, delta);
        }
    }
}

/// Frees the textures egui let go of in a frame; the frame's changes are then all applied.
fn free(painter: &mut egui_wgpu::Renderer, textures: &mut egui::TexturesDelta) {
    for id in &textures.free {
        painter.free_texture(id);
    }
    textures.clear();
}
