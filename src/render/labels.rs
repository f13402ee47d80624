//! Text labels through egui, drawn over the scene in the same pass targets.

use super::{Renderer, Targets};
use crate::scene::{Label, Scene};
use egui_wgpu::ScreenDescriptor;

impl Renderer {
    /// Text labels through egui, on top of the scene.
    pub(super) fn draw_labels(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        scene: &Scene,
    ) {
        let [w, h] = targets.size.map(|x| x as f32);
        let input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(w, h),
            )),
            ..Default::default()
        };
        let output = self.egui_ctx.run_pass(input, |ctx| {
            let painter = ctx.layer_painter(egui::LayerId::background());
            for label in &scene.labels {
                if let Some(pos) = label_position(scene, label, w, h) {
                    let color = egui::Color32::from_rgb(
                        (label.color[0] * 255.0) as u8,
                        (label.color[1] * 255.0) as u8,
                        (label.color[2] * 255.0) as u8,
                    );
                    let galley = painter.layout_no_wrap(
                        label.text.clone(),
                        egui::FontId::proportional(15.0),
                        color,
                    );
                    let rect = egui::Rect::from_min_size(pos, galley.size()).expand(3.0);
                    painter.rect_filled(rect, 3.0, egui::Color32::from_white_alpha(200));
                    painter.galley(pos, galley, color);
                }
            }
        });
        let screen = ScreenDescriptor {
            size_in_pixels: targets.size,
            pixels_per_point: 1.0,
        };
        let jobs = self.egui_ctx.tessellate(output.shapes, 1.0);
        let mut textures = output.textures_delta;
        for (id, deltas) in textures.set.drain() {
            for delta in deltas {
                self.egui.update_texture(device, queue, id, &delta);
            }
        }
        let extra = self
            .egui
            .update_buffers(device, queue, encoder, &jobs, &screen);
        queue.submit(extra);
        {
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("labels"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: targets.color,
                    depth_slice: None,
                    resolve_target: targets.resolve,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            self.egui
                .render(&mut pass.forget_lifetime(), &jobs, &screen);
        }
        for id in textures.free.drain() {
            self.egui.free_texture(&id);
        }
    }
}

/// Where a label's top-left corner goes on screen.
fn label_position(scene: &Scene, label: &Label, w: f32, h: f32) -> Option<egui::Pos2> {
    let p = match label.screen {
        Some(p) => p,
        None => scene.camera.project(label.anchor, w, h)? + glam::Vec2::new(6.0, -18.0),
    };
    (p.x > -200.0 && p.x < w && p.y > -20.0 && p.y < h).then_some(egui::pos2(p.x, p.y))
}
