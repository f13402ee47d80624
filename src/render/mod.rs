//! The wgpu renderer: draws a [`Scene`] (triangles, then text labels through egui) into any
//! colour target, a window surface or an off-screen texture, by the same code path.
//! Works on downlevel GL adapters (Mesa llvmpipe through EGL) as well as Vulkan, Metal and
//! DX12: it asks for the limits the adapter has. Lines are widened in pixels and
//! anti-aliased in the shader, so multisampling is an option (`Offscreen::with_msaa`).

pub mod export;
mod labels;
mod offscreen;
mod pipelines;
mod ui_picture;
pub mod video;

pub use labels::paint_labels;
pub use offscreen::{FrameTextures, Gpu, Offscreen, supported_samples};
pub use ui_picture::OffscreenWindow;

use crate::scene::Scene;
use glam::Vec3;
use pipelines::{Pipelines, line_buffer, mesh_buffers};

/// Why nothing could be rendered.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(
        "no graphics adapter: {0} (off-screen rendering needs Vulkan, Metal, DX12 or OpenGL/EGL, e.g. Mesa llvmpipe)"
    )]
    NoAdapter(String),
    #[error("the graphics device refused: {0}")]
    Device(String),
    #[error("reading the frame back failed: {0}")]
    Readback(String),
}

/// The scene shader's uniforms (`Uniforms` in `shaders/scene.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct Uniforms {
    view_proj: [f32; 16],
    /// xyz: direction towards the light; w unused.
    light: [f32; 4],
    /// x unused (the target's encoding is the pipelines' `SRGB_TARGET`); y, z: the
    /// target's size [px] (lines are widened in pixels).
    flags: [f32; 4],
}
/// Format of off-screen frames (display values, no sRGB conversion on write).
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// The depth buffer of every pass the scene is drawn into.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth24Plus;

/// Pipelines and resources for one colour format and sample count.
pub struct Renderer {
    pipelines: Pipelines,
    uniforms: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    pub(crate) format: wgpu::TextureFormat,
    pub(crate) sample_count: u32,
    egui: egui_wgpu::Renderer,
    egui_ctx: egui::Context,
}

/// Targets of one frame: the (multisampled) colour view, its resolve target, and depth.
pub struct Targets<'a> {
    pub color: &'a wgpu::TextureView,
    pub resolve: Option<&'a wgpu::TextureView>,
    pub depth: &'a wgpu::TextureView,
    pub size: [u32; 2],
}

impl Renderer {
    /// Builds the pipelines for targets of `format` with `sample_count` samples.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, sample_count: u32) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/scene.wgsl").into()),
        });
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("scene uniforms"),
            size: std::mem::size_of::<Uniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("scene"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("scene"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniforms.as_entire_binding(),
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipelines = Pipelines::new(device, &shader, &pipeline_layout, format, sample_count);
        let egui = egui_wgpu::Renderer::new(
            device,
            format,
            egui_wgpu::RendererOptions {
                msaa_samples: sample_count,
                // Painted in the scene's pass, which has depth.
                depth_stencil_format: Some(DEPTH_FORMAT),
                dithering: false,
                // The adapter's own filtering: egui's filter in the shader (four texel loads
                // and wrapping a pixel) cost a third of a frame on llvmpipe.
                predictable_texture_filtering: false,
            },
        );
        Self {
            pipelines,
            uniforms,
            bind_group,
            format,
            sample_count,
            egui,
            egui_ctx: egui::Context::default(),
        }
    }

    pub fn sample_count(&self) -> u32 {
        self.sample_count
    }

    /// Writes the frame's uniforms for a target of `size` pixels and uploads the buffers of
    /// `scene`'s triangles and lines: what [`SceneDraws::paint`] draws into a pass. It
    /// draws no background and no labels: a caller painting into a pass of its own (the
    /// app's window) clears it to the scene's background first and lays the labels out
    /// with [`paint_labels`].
    pub fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        size: [u32; 2],
        scene: &Scene,
    ) -> SceneDraws {
        let [w, h] = size;
        let aspect = w as f32 / h.max(1) as f32;
        let uniforms = Uniforms {
            view_proj: scene.camera.view_projection(aspect).to_cols_array(),
            light: Vec3::new(0.35, -0.45, 0.82)
                .normalize()
                .extend(0.0)
                .to_array(),
            flags: [0.0, w as f32, h as f32, 0.0],
        };
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&uniforms));
        SceneDraws {
            pipelines: self.pipelines.clone(),
            bind_group: self.bind_group.clone(),
            opaque: mesh_buffers(device, &scene.mesh),
            lines: line_buffer(device, &scene.lines),
            translucent: mesh_buffers(device, &scene.translucent),
        }
    }

    /// Records the drawing of `scene` into `encoder`: the background, the scene, the labels.
    pub fn draw(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        scene: &Scene,
    ) {
        let draws = self.prepare(device, queue, targets.size, scene);
        let labels = self.prepare_labels(device, queue, encoder, targets.size, scene);
        let [r, g, b, a] = scene.background.map(f64::from);
        let background = if self.format.is_srgb() {
            wgpu::Color {
                r: linear(r),
                g: linear(g),
                b: linear(b),
                a,
            }
        } else {
            wgpu::Color { r, g, b, a }
        };
        {
            let mut pass = encoder
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("scene"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: targets.color,
                        depth_slice: None,
                        resolve_target: targets.resolve,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(background),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                        view: targets.depth,
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(1.0),
                            store: wgpu::StoreOp::Discard,
                        }),
                        stencil_ops: None,
                    }),
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                })
                .forget_lifetime();
            draws.paint(&mut pass);
            self.paint_labels(&mut pass, &labels);
        }
        self.finish_labels(labels);
    }
}

/// One frame's draws of a scene, its buffers uploaded: opaque triangles, then lines, then
/// the see-through triangles (the ghost). Paints into any pass whose targets have the
/// renderer's colour format and sample count and a [`DEPTH_FORMAT`] depth buffer cleared
/// to 1, within the pass's viewport.
pub struct SceneDraws {
    pipelines: Pipelines,
    bind_group: wgpu::BindGroup,
    opaque: Option<(wgpu::Buffer, wgpu::Buffer, u32)>,
    lines: Option<(wgpu::Buffer, u32)>,
    translucent: Option<(wgpu::Buffer, wgpu::Buffer, u32)>,
}

impl SceneDraws {
    /// Records the draws into `pass`.
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_bind_group(0, &self.bind_group, &[]);
        if let Some((vertices, indices, n)) = &self.opaque {
            pass.set_pipeline(&self.pipelines.opaque);
            pass.set_vertex_buffer(0, vertices.slice(..));
            pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..*n, 0, 0..1);
        }
        if let Some((segments, n)) = &self.lines {
            pass.set_pipeline(&self.pipelines.lines);
            pass.set_vertex_buffer(0, segments.slice(..));
            pass.draw(0..6, 0..*n);
        }
        if let Some((vertices, indices, n)) = &self.translucent {
            pass.set_pipeline(&self.pipelines.translucent);
            pass.set_vertex_buffer(0, vertices.slice(..));
            pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..*n, 0, 0..1);
        }
    }
}

fn linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}
