//! The wgpu renderer: draws a [`Scene`] (triangles, then text labels through egui) into any
//! colour target, a window surface or an off-screen texture, by the same code path.
//! Works on downlevel GL adapters (Mesa llvmpipe through EGL) as well as Vulkan, Metal and
//! DX12: it asks for the limits the adapter has and uses 4× MSAA where the format allows.

pub mod export;

use crate::scene::{Label, Scene};
use egui_wgpu::ScreenDescriptor;
use glam::Vec3;
use wgpu::util::DeviceExt;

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

/// Floats per vertex: position, normal, colour.
const VERTEX_FLOATS: usize = 10;
/// Format of off-screen frames (display values, no sRGB conversion on write).
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth24Plus;

/// Pipelines and resources for one colour format and sample count.
pub struct Renderer {
    pipeline: wgpu::RenderPipeline,
    uniforms: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    format: wgpu::TextureFormat,
    sample_count: u32,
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
            size: 96,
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
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x4];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("scene"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: (VERTEX_FLOATS * 4) as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attributes,
                })],
            },
            primitive: wgpu::PrimitiveState {
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::LessEqual),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState {
                count: sample_count,
                ..Default::default()
            },
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let egui = egui_wgpu::Renderer::new(
            device,
            format,
            egui_wgpu::RendererOptions {
                msaa_samples: sample_count,
                depth_stencil_format: None,
                dithering: false,
                predictable_texture_filtering: true,
            },
        );
        Self {
            pipeline,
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

    /// Records the drawing of `scene` into `encoder`.
    pub fn draw(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        targets: &Targets,
        scene: &Scene,
    ) {
        let [w, h] = targets.size;
        let aspect = w as f32 / h.max(1) as f32;
        let mut uniforms = [0f32; 24];
        uniforms[..16].copy_from_slice(&scene.camera.view_projection(aspect).to_cols_array());
        uniforms[16..19].copy_from_slice(&Vec3::new(0.35, -0.45, 0.82).normalize().to_array());
        uniforms[20] = if self.format.is_srgb() { 1.0 } else { 0.0 };
        queue.write_buffer(&self.uniforms, 0, bytemuck_bytes(&uniforms));

        let mut vertices = Vec::with_capacity(scene.mesh.vertices.len() * VERTEX_FLOATS);
        for v in &scene.mesh.vertices {
            vertices.extend_from_slice(&v.position);
            vertices.extend_from_slice(&v.normal);
            vertices.extend_from_slice(&v.color);
        }
        let vertex_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("scene vertices"),
            contents: bytemuck_bytes(&vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let index_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("scene indices"),
            contents: bytemuck_bytes(&scene.mesh.indices),
            usage: wgpu::BufferUsages::INDEX,
        });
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
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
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
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &self.bind_group, &[]);
            pass.set_vertex_buffer(0, vertex_buffer.slice(..));
            pass.set_index_buffer(index_buffer.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..scene.mesh.indices.len() as u32, 0, 0..1);
        }
        self.draw_labels(device, queue, encoder, targets, scene);
    }

    /// Text labels through egui, on top of the scene.
    fn draw_labels(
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

fn linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn bytemuck_bytes<T: bytemuck::Pod>(data: &[T]) -> &[u8] {
    bytemuck::cast_slice(data)
}

/// 4 where `adapter` can multisample `format` (and depth), else 1.
pub fn supported_samples(adapter: &wgpu::Adapter, format: wgpu::TextureFormat) -> u32 {
    let ok = |f: wgpu::TextureFormat| {
        adapter
            .get_texture_format_features(f)
            .flags
            .sample_count_supported(4)
    };
    if ok(format) && ok(DEPTH_FORMAT) { 4 } else { 1 }
}

/// A device for off-screen work, from any backend that is there.
pub struct Gpu {
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
}

impl Gpu {
    pub fn headless() -> Result<Self, RenderError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends: wgpu::Backends::all(),
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        });
        let adapter =
            pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))
                .map_err(|e| RenderError::NoAdapter(e.to_string()))?;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("skater"),
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| RenderError::Device(e.to_string()))?;
        Ok(Self {
            adapter,
            device,
            queue,
        })
    }

    /// A human description of the adapter, e.g. "llvmpipe (LLVM 19.1.7, 256 bits) (Gl)".
    pub fn describe(&self) -> String {
        let info = self.adapter.get_info();
        format!("{} ({:?})", info.name, info.backend)
    }
}

/// The textures one frame is drawn into: a single-sample colour texture (what is read back
/// or shown), a multisampled one resolved into it where MSAA is on, and depth.
pub struct FrameTextures {
    pub color: wgpu::Texture,
    msaa: Option<wgpu::Texture>,
    depth: wgpu::Texture,
    size: [u32; 2],
}

impl FrameTextures {
    /// Textures of `size` for `renderer`'s format and sample count; `usage` is added to the
    /// colour texture's (e.g. `COPY_SRC` for readback, `TEXTURE_BINDING` to show it).
    pub fn new(
        device: &wgpu::Device,
        renderer: &Renderer,
        size: [u32; 2],
        usage: wgpu::TextureUsages,
    ) -> Self {
        let [width, height] = size.map(|x| x.max(1));
        let texture = |format, samples, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some("frame"),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let samples = renderer.sample_count;
        let color = texture(
            renderer.format,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT | usage,
        );
        let msaa = (samples > 1).then(|| {
            texture(
                renderer.format,
                samples,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            )
        });
        let depth = texture(
            DEPTH_FORMAT,
            samples,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        Self {
            color,
            msaa,
            depth,
            size: [width, height],
        }
    }

    pub fn size(&self) -> [u32; 2] {
        self.size
    }

    /// Records the drawing of `scene` into these textures.
    pub fn draw(
        &self,
        renderer: &mut Renderer,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        scene: &Scene,
    ) {
        let view = |t: &wgpu::Texture| t.create_view(&Default::default());
        let (color, depth) = (view(&self.color), view(&self.depth));
        let msaa = self.msaa.as_ref().map(view);
        let targets = match &msaa {
            Some(m) => Targets {
                color: m,
                resolve: Some(&color),
                depth: &depth,
                size: self.size,
            },
            None => Targets {
                color: &color,
                resolve: None,
                depth: &depth,
                size: self.size,
            },
        };
        renderer.draw(device, queue, encoder, &targets, scene);
    }
}

/// Renders scenes into an off-screen texture and reads them back as RGBA images.
pub struct Offscreen {
    pub gpu: Gpu,
    renderer: Renderer,
    frame: FrameTextures,
    readback: wgpu::Buffer,
    padded_row: u32,
}

impl Offscreen {
    pub fn new(width: u32, height: u32) -> Result<Self, RenderError> {
        let gpu = Gpu::headless()?;
        let samples = supported_samples(&gpu.adapter, OFFSCREEN_FORMAT);
        let renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, samples);
        let frame = FrameTextures::new(
            &gpu.device,
            &renderer,
            [width, height],
            wgpu::TextureUsages::COPY_SRC,
        );
        let [width, height] = frame.size();
        let padded_row = (width * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
            * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let readback = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: u64::from(padded_row) * u64::from(height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Ok(Self {
            gpu,
            renderer,
            frame,
            readback,
            padded_row,
        })
    }

    pub fn size(&self) -> [u32; 2] {
        self.frame.size()
    }

    pub fn sample_count(&self) -> u32 {
        self.renderer.sample_count()
    }

    /// Renders `scene` and returns the frame.
    pub fn render(&mut self, scene: &Scene) -> Result<image::RgbaImage, RenderError> {
        let [width, height] = self.frame.size();
        let device = &self.gpu.device;
        let mut encoder = device.create_command_encoder(&Default::default());
        self.frame.draw(
            &mut self.renderer,
            device,
            &self.gpu.queue,
            &mut encoder,
            scene,
        );
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.frame.color,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
        );
        self.gpu.queue.submit([encoder.finish()]);
        let slice = self.readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        rx.recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let mut pixels = Vec::with_capacity((width * height * 4) as usize);
        {
            let data = slice
                .get_mapped_range()
                .map_err(|e| RenderError::Readback(e.to_string()))?;
            for row in data.chunks(self.padded_row as usize).take(height as usize) {
                pixels.extend_from_slice(&row[..(width * 4) as usize]);
            }
        }
        self.readback.unmap();
        image::RgbaImage::from_raw(width, height, pixels)
            .ok_or_else(|| RenderError::Readback("frame size mismatch".into()))
    }
}
