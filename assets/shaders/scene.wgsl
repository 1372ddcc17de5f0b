// followbot's one shader: ambient plus one directional Lambert light, linear colour out (the
// Rgba8UnormSrgb target encodes it to sRGB), and depth along the optical axis for RGB-D.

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
    @location(1) normal: vec3<f32>,
    @location(2) depth: f32,
    @location(3) lit: f32,
};

@vertex
fn vs_main(v: VIn) -> VOut {
    let model = mat4x4<f32>(v.m0, v.m1, v.m2, v.m3);
    let world = model * vec4<f32>(v.pos, 1.0);
    var out: VOut;
    out.clip = g.view_proj * world;
    out.color = v.color * v.tint.rgb;
    out.normal = mat3x3<f32>(v.n0.xyz, v.n1.xyz, v.n2.xyz) * v.normal;
    // View-space depth is affine in world space, so its perspective-correct interpolation is
    // exact on every plane.
    out.depth = -(g.view * world).z;
    out.lit = v.tint.w;
    return out;
}

fn shaded(in: VOut) -> vec4<f32> {
    let n = normalize(in.normal);
    let lambert = max(dot(n, g.light_dir.xyz), 0.0);
    let light = mix(1.0, g.shade.x + g.shade.y * lambert, in.lit);
    return vec4<f32>(in.color * light, 1.0);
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
