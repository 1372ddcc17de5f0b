// followbot's one shader: ambient plus one directional Lambert light, and depth along the
// optical axis for RGB-D.
//
// Light and the sRGB encoding are worked out per vertex and the encoded colour interpolated
// (Gouraud shading into an Rgba8Unorm target): on llvmpipe the per-pixel normalize and the
// target's sRGB encoding took about 30 % of the standard bench run's CPU time (issue 18).
// Every face of the floor and the obstacles has one normal, so its colour is constant and
// comes out as per-pixel lighting gives it; only the bodies' curved sides (16-sided
// cylinders, 6x12 spheres) differ, by a few levels of 255 between a face's edges.

struct Globals {
    view_proj: mat4x4<f32>,
    // World to view (x right, y up, z backward): depth along the optical axis is -z.
    view: mat4x4<f32>,
    // Unit vector toward the light, world frame.
    light_dir: vec4<f32>,
    // x: ambient, y: diffuse.
    shade: vec4<f32>,
};

@group(0) @binding(0) var<uniform> g: Globals;

struct VIn {
    @location(0) pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec3<f32>,
    @location(3) m0: vec4<f32>,
    @location(4) m1: vec4<f32>,
    @location(5) m2: vec4<f32>,
    @location(6) m3: vec4<f32>,
    @location(7) n0: vec4<f32>,
    @location(8) n1: vec4<f32>,
    @location(9) n2: vec4<f32>,
    @location(10) tint: vec4<f32>,
};

struct VOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec3<f32>,
    @location(1) depth: f32,
};

// Linear to sRGB (IEC 61966-2-1), each channel; `srgb` in src/render/draw.rs is the same.
fn encode_srgb(c: vec3<f32>) -> vec3<f32> {
    let low = 12.92 * c;
    let high = 1.055 * pow(max(c, vec3<f32>(0.0031308)), vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(high, low, c <= vec3<f32>(0.0031308));
}

@vertex
fn vs_main(v: VIn) -> VOut {
    let model = mat4x4<f32>(v.m0, v.m1, v.m2, v.m3);
    let world = model * vec4<f32>(v.pos, 1.0);
    var out: VOut;
    out.clip = g.view_proj * world;
    let n = normalize(mat3x3<f32>(v.n0.xyz, v.n1.xyz, v.n2.xyz) * v.normal);
    let lambert = max(dot(n, g.light_dir.xyz), 0.0);
    // tint.w: 1 for lit surfaces, 0 for unlit ones (the overview's paths).
    let light = mix(1.0, g.shade.x + g.shade.y * lambert, v.tint.w);
    out.color = encode_srgb(v.color * v.tint.rgb * light);
    // View-space depth is affine in world space, so its perspective-correct interpolation is
    // exact on every plane.
    out.depth = -(g.view * world).z;
    return out;
}

fn shaded(in: VOut) -> vec4<f32> {
    return vec4<f32>(in.color, 1.0);
}

struct RgbdOut {
    @location(0) color: vec4<f32>,
    // The GL backend can neither render to R32Float nor copy depth textures: write the f32
    // depth's bits into an R32Uint target and read them back as f32.
    @location(1) depth: u32,
};

@fragment
fn fs_rgbd(in: VOut) -> RgbdOut {
    var out: RgbdOut;
    out.color = shaded(in);
    out.depth = bitcast<u32>(in.depth);
    return out;
}

@fragment
fn fs_rgb(in: VOut) -> @location(0) vec4<f32> {
    return shaded(in);
}
