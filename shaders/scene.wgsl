// Scene shader: per-vertex colour, Lambert lighting where a normal is given (unlit
// otherwise). Colours are display (sRGB-encoded) values; on an sRGB target, which encodes on
// write, they are decoded to linear first, so every target shows the same pixels.

struct Uniforms {
    view_proj: mat4x4<f32>,
    // xyz: direction towards the light; w unused.
    light: vec4<f32>,
    // x > 0.5: the target is sRGB (it encodes on write).
    flags: vec4<f32>,
};

@group(0) @binding(0) var<uniform> u: Uniforms;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) color: vec4<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = u.view_proj * vec4<f32>(v.position, 1.0);
    out.normal = v.normal;
    out.color = v.color;
    return out;
}

fn decode_srgb(c: vec3<f32>) -> vec3<f32> {
    let low = c / 12.92;
    let high = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(high, low, c <= vec3<f32>(0.04045));
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    var rgb = in.color.rgb;
    if (length(in.normal) > 0.5) {
        let lambert = max(dot(normalize(in.normal), u.light.xyz), 0.0);
        rgb = rgb * (0.45 + 0.55 * lambert);
    }
    if (u.flags.x > 0.5) {
        rgb = decode_srgb(rgb);
    }
    return vec4<f32>(rgb, in.color.a);
}
