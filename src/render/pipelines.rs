//! The three pipelines of a frame, one shader: opaque triangles (depth written), lines of
//! constant width in pixels (instanced segments, anti-aliased by coverage) and see-through
//! triangles (the ghost), the last two blended and tested against depth without writing it.

use super::DEPTH_FORMAT;
use crate::scene::{Lines, Mesh};
use wgpu::util::DeviceExt;

/// Floats per triangle vertex: position, normal, colour.
const VERTEX_FLOATS: usize = 10;
/// Floats per line segment: both ends, colour, width.
const SEGMENT_FLOATS: usize = 11;

#[derive(Clone)]
pub(super) struct Pipelines {
    pub(super) opaque: wgpu::RenderPipeline,
    pub(super) lines: wgpu::RenderPipeline,
    pub(super) translucent: wgpu::RenderPipeline,
}

/// What the pipelines have in common: the shader module, its layout, the target.
struct Common<'a> {
    device: &'a wgpu::Device,
    shader: &'a wgpu::ShaderModule,
    layout: &'a wgpu::PipelineLayout,
    format: wgpu::TextureFormat,
    sample_count: u32,
    /// The shader's pipeline constants (`SRGB_TARGET`).
    constants: &'a [(&'a str, f64)],
}

impl Common<'_> {
    fn pipeline(
        &self,
        label: &str,
        entry: (&str, &str),
        buffer: wgpu::VertexBufferLayout<'_>,
        see_through: bool,
    ) -> wgpu::RenderPipeline {
        self.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(self.layout),
                vertex: wgpu::VertexState {
                    module: self.shader,
                    entry_point: Some(entry.0),
                    compilation_options: Default::default(),
                    buffers: &[Some(buffer)],
                },
                primitive: wgpu::PrimitiveState {
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(!see_through),
                    depth_compare: Some(wgpu::CompareFunction::LessEqual),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: self.sample_count,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: self.shader,
                    entry_point: Some(entry.1),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: self.constants,
                        ..Default::default()
                    },
                    targets: &[Some(wgpu::ColorTargetState {
                        format: self.format,
                        // Opaque triangles replace what is there (blending costs a read of
                        // every pixel they cover); lines and the ghost blend.
                        blend: see_through.then_some(wgpu::BlendState::ALPHA_BLENDING),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
    }
}

impl Pipelines {
    pub(super) fn new(
        device: &wgpu::Device,
        shader: &wgpu::ShaderModule,
        layout: &wgpu::PipelineLayout,
        format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Self {
        let srgb_target = [("SRGB_TARGET", if format.is_srgb() { 1.0 } else { 0.0 })];
        let common = Common {
            device,
            shader,
            layout,
            format,
            sample_count,
            constants: &srgb_target,
        };
        let triangle = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x4];
        let triangles = || wgpu::VertexBufferLayout {
            array_stride: (VERTEX_FLOATS * 4) as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &triangle,
        };
        let segment = wgpu::vertex_attr_array![
            0 => Float32x3, 1 => Float32x3, 2 => Float32x4, 3 => Float32
        ];
        let segments = wgpu::VertexBufferLayout {
            array_stride: (SEGMENT_FLOATS * 4) as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &segment,
        };
        Self {
            opaque: common.pipeline("opaque", ("vs_main", "fs_main"), triangles(), false),
            lines: common.pipeline("lines", ("vs_line", "fs_line"), segments, true),
            translucent: common.pipeline("translucent", ("vs_main", "fs_main"), triangles(), true),
        }
    }
}

/// A mesh's vertex and index buffers, or `None` for an empty mesh.
pub(super) fn mesh_buffers(
    device: &wgpu::Device,
    mesh: &Mesh,
) -> Option<(wgpu::Buffer, wgpu::Buffer, u32)> {
    if mesh.indices.is_empty() {
        return None;
    }
    let mut vertices = Vec::with_capacity(mesh.vertices.len() * VERTEX_FLOATS);
    for v in &mesh.vertices {
        vertices.extend_from_slice(&v.position);
        vertices.extend_from_slice(&v.normal);
        vertices.extend_from_slice(&v.color);
    }
    let vertex = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("vertices"),
        contents: bytemuck::cast_slice(&vertices),
        usage: wgpu::BufferUsages::VERTEX,
    });
    let index = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("indices"),
        contents: bytemuck::cast_slice(&mesh.indices),
        usage: wgpu::BufferUsages::INDEX,
    });
    Some((vertex, index, mesh.indices.len() as u32))
}

/// The lines' segment buffer and count, or `None` without lines.
pub(super) fn line_buffer(device: &wgpu::Device, lines: &Lines) -> Option<(wgpu::Buffer, u32)> {
    if lines.segments.is_empty() {
        return None;
    }
    let mut floats = Vec::with_capacity(lines.segments.len() * SEGMENT_FLOATS);
    for s in &lines.segments {
        floats.extend_from_slice(&s.a.to_array());
        floats.extend_from_slice(&s.b.to_array());
        floats.extend_from_slice(&s.color);
        floats.push(s.width);
    }
    let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("line segments"),
        contents: bytemuck::cast_slice(&floats),
        usage: wgpu::BufferUsages::VERTEX,
    });
    Some((buffer, lines.segments.len() as u32))
}
