// Scene shader: per-vertex colour, Lambert lighting where a normal is given (unlit
// otherwise). Colours are display (sRGB-encoded) values; on an sRGB target, which encodes on
// write, they are decoded to linear first, so every target shows the same pixels.

// Whether the target is sRGB (it encodes on write), fixed per pipeline: a constant rather
// than a uniform, so that a software rasteriser (llvmpipe runs both sides of a branch
// under a mask) does not pay three `pow` a pixel on targets that need no decoding.
override SRGB_TARGET: bool = false;

struct Uniforms {
    view_proj: mat4x4<f32>,
    // xyz: direction towards the light; w unused.
    light: vec4<f32>,
    // x unused; y, z: the target's size [px].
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
    if (SRGB_TARGET) {
        rgb = decode_srgb(rgb);
    }
    return vec4<f32>(rgb, in.color.a);
}

// Lines of constant width in pixels: each segment is an instance, widened in screen space
// into a quad (square caps, so that the segments of a polyline join without gaps) one
// pixel wider on each side than the line, whose edge is anti-aliased by coverage.

struct LineIn {
    @location(0) a: vec3<f32>,
    @location(1) b: vec3<f32>,
    @location(2) color: vec4<f32>,
    @location(3) width: f32,
};

struct LineOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
    // Signed distance from the centre line [px], and half the line's width [px].
    @location(1) across: f32,
    @location(2) half_width: f32,
};

@vertex
fn vs_line(@builtin(vertex_index) corner: u32, l: LineIn) -> LineOut {
    var out: LineOut;
    var ca = u.view_proj * vec4<f32>(l.a, 1.0);
    var cb = u.view_proj * vec4<f32>(l.b, 1.0);
    // Ends behind the eye are brought to just in front of it.
    let near = 1e-4;
    if (ca.w < near && cb.w < near) {
        out.clip = vec4<f32>(2.0, 2.0, 2.0, 1.0);
        return out;
    }
    if (ca.w < near) {
        ca = mix(ca, cb, (near - ca.w) / (cb.w - ca.w));
    }
    if (cb.w < near) {
        cb = mix(cb, ca, (near - cb.w) / (ca.w - cb.w));
    }
    let viewport = u.flags.yz;
    let sa = ca.xy / ca.w * 0.5 * viewport;
    let sb = cb.xy / cb.w * 0.5 * viewport;
    let d = sb - sa;
    let len = length(d);
    // A segment of no length is a point: a diamond `width` pixels across.
    var dir = vec2<f32>(0.70710678, 0.70710678);
    if (len > 1e-6) {
        dir = d / len;
    }
    let normal = vec2<f32>(-dir.y, dir.x);
    let half_width = 0.5 * l.width;
    let reach = half_width + 1.0;
    // Corners 0..5 of two triangles: which end, which side.
    let at_b = corner == 2u || corner == 4u || corner == 5u;
    let side = select(-1.0, 1.0, corner == 1u || corner == 2u || corner == 4u);
    let c = select(ca, cb, at_b);
    let end = select(sa - dir * half_width, sb + dir * half_width, at_b);
    let px = end + normal * side * reach;
    out.clip = vec4<f32>(px / (0.5 * viewport) * c.w, c.z, c.w);
    out.color = l.color;
    out.across = side * reach;
    out.half_width = half_width;
    return out;
}

@fragment
fn fs_line(in: LineOut) -> @location(0) vec4<f32> {
    let coverage = clamp(in.half_width + 0.5 - abs(in.across), 0.0, 1.0);
    var rgb = in.color.rgb;
    if (SRGB_TARGET) {
        rgb = decode_srgb(rgb);
    }
    return vec4<f32>(rgb, in.color.a * coverage);
}
