//! Egui drawn off screen into a picture (a stroke overlay's plot for `skater strokes --png`):
//! the same widgets as the app, without a window.

use super::labels::screen_input;
use super::{Offscreen, RenderError};

impl Offscreen {
    /// Runs `ui` over the whole frame (two passes, so that what egui measures on its first
    /// settles) and returns what it drew, on egui's panel colour.
    pub fn render_ui(
        &mut self,
        mut ui: impl FnMut(&mut egui::Ui),
    ) -> Result<image::RgbaImage, RenderError> {
        let size = self.frame.size();
        let [w, h] = size.map(|x| x as f32);
        let ctx = egui::Context::default();
        let first = ctx.run_ui(screen_input(w, h), &mut ui);
        let mut output = ctx.run_ui(screen_input(w, h), &mut ui);
        // The first pass's textures (the font atlas) are the ones the second builds on.
        let mut textures = first.textures_delta;
        textures.append(std::mem::take(&mut output.textures_delta));
        let background = ctx.global_style().visuals.panel_fill;
        let device = &self.gpu.device;
        let queue = &self.gpu.queue;
        // Its own painter: the fonts of this context are not the scene labels'.
        let mut painter = egui_wgpu::Renderer::new(
            device,
            self.renderer.format,
            egui_wgpu::RendererOptions {
                msaa_samples: 1,
                depth_stencil_format: None,
                dithering: false,
                predictable_texture_filtering: true,
            },
        );
        let jobs = ctx.tessellate(output.shapes, 1.0);
        for (id, deltas) in textures.set.drain() {
            for delta in deltas {
                painter.update_texture(device, queue, id, &delta);
            }
        }
        textures.clear();
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: size,
            pixels_per_point: 1.0,
        };
        let mut encoder = device.create_command_encoder(&Default::default());
        let extra = painter.update_buffers(device, queue, &mut encoder, &jobs, &screen);
        queue.submit(extra);
        let view = self.frame.color.create_view(&Default::default());
        {
            let [r, g, b, a] = background.to_normalized_gamma_f32().map(f64::from);
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("ui picture"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    resolve_target: None,
                    depth_slice: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                ..Default::default()
            });
            painter.render(&mut pass.forget_lifetime(), &jobs, &screen);
        }
        self.read_back(encoder)
    }
}
