//! Devices and targets for frames off-screen and in windows: the headless device, the
//! textures one frame is drawn into, and the off-screen renderer that reads frames back.

use super::{DEPTH_FORMAT, OFFSCREEN_FORMAT, RenderError, Renderer, Targets};
use crate::scene::Scene;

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
    pub instance: wgpu::Instance,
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
            instance,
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
    pub(super) depth: wgpu::Texture,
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
    pub(super) renderer: Renderer,
    pub(super) frame: FrameTextures,
    readback: wgpu::Buffer,
    padded_row: u32,
    /// The painter of [`Offscreen::render_ui`]'s pictures, made once (its pipelines take
    /// a software rasteriser a while to compile).
    pub(super) picture_state: Option<egui_wgpu::RenderState>,
}

impl Offscreen {
    /// An off-screen target of `width` × `height` without multisampling: lines are
    /// anti-aliased in the shader, and a frame costs a quarter of a 4× MSAA one.
    pub fn new(width: u32, height: u32) -> Result<Self, RenderError> {
        Self::with_msaa(width, height, false)
    }

    /// An off-screen target with 4× MSAA where the adapter can (smoother triangle edges:
    /// the skater, the arrows), else without.
    pub fn with_msaa(width: u32, height: u32, msaa: bool) -> Result<Self, RenderError> {
        Self::with_format(width, height, OFFSCREEN_FORMAT, msaa)
    }

    /// An off-screen target of `format`, `Rgba8Unorm` (the frames' format) or
    /// `Rgba8UnormSrgb` (which encodes on write, as a window surface may): both give the
    /// same pixels.
    pub fn with_format(
        width: u32,
        height: u32,
        format: wgpu::TextureFormat,
        msaa: bool,
    ) -> Result<Self, RenderError> {
        use wgpu::TextureFormat::{Rgba8Unorm, Rgba8UnormSrgb};
        if !matches!(format, Rgba8Unorm | Rgba8UnormSrgb) {
            return Err(RenderError::Device(format!(
                "off-screen frames are Rgba8Unorm or Rgba8UnormSrgb, not {format:?}"
            )));
        }
        let gpu = Gpu::headless()?;
        let samples = if msaa {
            supported_samples(&gpu.adapter, format)
        } else {
            1
        };
        let renderer = Renderer::new(&gpu.device, format, samples);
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
            picture_state: None,
        })
    }

    pub fn size(&self) -> [u32; 2] {
        self.frame.size()
    }

    pub fn sample_count(&self) -> u32 {
        self.renderer.sample_count()
    }

    /// Where the labels of `scene` go in a frame of this size.
    pub fn label_rects(&mut self, scene: &Scene) -> Vec<crate::scene::label_layout::ScreenRect> {
        let size = self.frame.size();
        self.renderer.label_rects(scene, size)
    }

    /// Renders `scene` and returns the frame.
    pub fn render(&mut self, scene: &Scene) -> Result<image::RgbaImage, RenderError> {
        let device = &self.gpu.device;
        let mut encoder = device.create_command_encoder(&Default::default());
        self.frame.draw(
            &mut self.renderer,
            device,
            &self.gpu.queue,
            &mut encoder,
            scene,
        );
        self.read_back(encoder)
    }

    /// Submits `encoder` with a copy of the frame's colour texture after its work, and
    /// returns the frame.
    pub(super) fn read_back(
        &mut self,
        mut encoder: wgpu::CommandEncoder,
    ) -> Result<image::RgbaImage, RenderError> {
        let [width, height] = self.frame.size();
        let device = &self.gpu.device;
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
