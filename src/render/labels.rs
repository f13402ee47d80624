//! Text labels through egui: laid out (without overlap) and tessellated before the scene's
//! pass, painted at its end, in the same pass.

use super::Renderer;
use crate::scene::label_layout::{Placed, ScreenRect, ToPlace, place};
use crate::scene::{Label, Scene};
use egui_wgpu::ScreenDescriptor;

/// Labels tessellated and their buffers uploaded: ready to paint.
pub(super) struct PreparedLabels {
    jobs: Vec<egui::ClippedPrimitive>,
    screen: ScreenDescriptor,
    free: Vec<egui::TextureId>,
}

impl Renderer {
    /// Lays out and tessellates the labels of `scene` for a target of `size` pixels and
    /// uploads what they need; call before the pass that paints them.
    pub(super) fn prepare_labels(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        size: [u32; 2],
        scene: &Scene,
    ) -> PreparedLabels {
        let [w, h] = size.map(|x| x as f32);
        let output = self.egui_ctx.run_pass(screen_input(w, h), |ctx| {
            let painter = ctx.layer_painter(egui::LayerId::background());
            let screen = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(w, h));
            paint_labels(&painter, scene, screen);
        });
        let screen = ScreenDescriptor {
            size_in_pixels: size,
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
        PreparedLabels {
            jobs,
            screen,
            free: textures.free.drain().collect(),
        }
    }

    /// Paints prepared labels into `pass` (on top of what it drew).
    pub(super) fn paint_labels(
        &self,
        pass: &mut wgpu::RenderPass<'static>,
        labels: &PreparedLabels,
    ) {
        self.egui.render(pass, &labels.jobs, &labels.screen);
    }

    /// Frees what the painted labels no longer need.
    pub(super) fn finish_labels(&mut self, labels: PreparedLabels) {
        for id in &labels.free {
            self.egui.free_texture(id);
        }
    }
}

/// Padding around a label's text [px].
const PAD: f32 = 3.0;

/// Paints the labels of `scene` with `painter` over the part of the screen where the scene
/// is drawn (`view`, in points): laid out without overlapping each other or the skater,
/// each on a light box in its colour, with a leader line to its anchor where it had to
/// move. The off-screen frames and the app's window paint them by this one function.
pub fn paint_labels(painter: &egui::Painter, scene: &Scene, view: egui::Rect) {
    let (w, h) = (view.width(), view.height());
    let offset = view.min.to_vec2();
    let shown = shown_labels(painter, scene, w, h);
    for ((label, _, galley), placed) in shown.iter().zip(layout(scene, &shown, w, h)) {
        let rect = egui::Rect::from_min_size(
            egui::pos2(placed.rect.min.x, placed.rect.min.y),
            egui::vec2(placed.rect.size.x, placed.rect.size.y),
        )
        .translate(offset);
        if let Some(to) = placed.leader {
            let to = egui::pos2(to.x, to.y) + offset;
            painter.line_segment(
                [rect.clamp(to), to],
                egui::Stroke::new(1.0, color32(label.color)),
            );
        }
        painter.rect_filled(rect, 3.0, egui::Color32::from_white_alpha(200));
        painter.galley(
            rect.min + egui::vec2(PAD, PAD),
            galley.clone(),
            color32(label.color),
        );
    }
}

fn color32(c: crate::scene::Color) -> egui::Color32 {
    egui::Color32::from_rgb(
        (c[0] * 255.0) as u8,
        (c[1] * 255.0) as u8,
        (c[2] * 255.0) as u8,
    )
}

/// Where a label points: its anchor projected, or its fixed place; `None` off screen.
fn label_anchor(scene: &Scene, label: &Label, w: f32, h: f32) -> Option<glam::Vec2> {
    let p = match label.screen {
        Some(p) => glam::Vec2::new(
            if p.x < 0.0 { w + p.x } else { p.x },
            if p.y < 0.0 { h + p.y } else { p.y },
        ),
        None => scene.camera.project(label.anchor, w, h)?,
    };
    (p.x > -200.0 && p.x < w && p.y > -20.0 && p.y < h).then_some(p)
}

/// A label on screen: its anchor there and its text laid out.
type Shown<'a> = (&'a Label, glam::Vec2, std::sync::Arc<egui::Galley>);

/// An egui frame the size of the target.
pub(super) fn screen_input(w: f32, h: f32) -> egui::RawInput {
    egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(
            egui::Pos2::ZERO,
            egui::vec2(w, h),
        )),
        ..Default::default()
    }
}

/// The labels of `scene` that are on a screen of `w` × `h`, laid out.
fn shown_labels<'a>(painter: &egui::Painter, scene: &'a Scene, w: f32, h: f32) -> Vec<Shown<'a>> {
    let font = egui::FontId::proportional(15.0);
    (scene.labels.iter())
        .filter_map(|label| {
            let anchor = label_anchor(scene, label, w, h)?;
            let galley =
                painter.layout_no_wrap(label.text.clone(), font.clone(), color32(label.color));
            Some((label, anchor, galley))
        })
        .collect()
}

/// The labels placed without overlap (see [`crate::scene::label_layout`]).
fn layout(scene: &Scene, shown: &[Shown<'_>], w: f32, h: f32) -> Vec<Placed> {
    let screen = glam::Vec2::new(w, h);
    let to_place: Vec<ToPlace> = (shown.iter())
        .map(|(label, anchor, galley)| ToPlace {
            anchor: *anchor,
            size: glam::Vec2::new(galley.size().x, galley.size().y) + glam::Vec2::splat(2.0 * PAD),
            fixed: label.screen.is_some(),
        })
        .collect();
    place(&to_place, &scene.keep_out_rects(screen), screen)
}

impl Renderer {
    /// The rectangles the labels of `scene` take on a target of `size` pixels (as drawn).
    pub fn label_rects(&mut self, scene: &Scene, size: [u32; 2]) -> Vec<ScreenRect> {
        let [w, h] = size.map(|x| x as f32);
        let mut rects = Vec::new();
        let _ = self.egui_ctx.run_pass(screen_input(w, h), |ctx| {
            let painter = ctx.layer_painter(egui::LayerId::background());
            let shown = shown_labels(&painter, scene, w, h);
            rects = layout(scene, &shown, w, h)
                .into_iter()
                .map(|p| p.rect)
                .collect();
        });
        rects
    }
}
