// followbot's one shader: ambient plus one directional Lambert light, and depth along the
// optical axis for RGB-D.
//
// Light and the sRGB encoding are worked out per vertex and the encoded colour interpolated
// (Gouraud shading into an Rgba8Unorm target): on llvmpipe the per-pixel normalize and the
// target's sRGB encoding took about 30 % of the standard bench run's CPU time (issue 18).
// Every face of the floor and the obstacles has one normal, so its colour is constant and
// comes out as per-pixel lighting gives it; only the bodies' curved sides (cylinders of 6 to
// 16 sides, spheres of 2x4 to 6x12 faces, by level of detail) differ, by a few levels of 255
// between a face's edges at 16 sides and up to about 12 at 8.
//
// Far people are the exception (`vs_round` and `fs_round_*` below): ray-cast per pixel.

struct Globals {
    view_proj: mat4x4<f32>,
    // World to view (x right, y up, z backward): depth along the optical axis is -z.
    view: mat4x4<f32>,
    // Unit vector toward the light, world frame.
    light_dir: vec4<f32>,
    // x: ambient, y: diffuse.
    shade: vec4<f32>,
    // The eye, world frame (w unused).
    eye: vec4<f32>,
    // The inverse of view_proj: a point of clip space back to the world.
    inv_view_proj: mat4x4<f32>,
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

// Linear to sRGB (IEC 61966-2-1), each channel; `srgb` in src/render/light.rs is the same.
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

// Far people's parts, drawn exactly (`render::mesh::ROUND_BELOW_PX`): each upright cylinder or
// sphere is drawn as one screen-aligned rectangle round the image of its bounding box (set by
// `render::rounds`), and every fragment casts the ray from the eye through it against the true
// shape (a miss is discarded; a hit is lit per pixel). Two triangles a part instead of a
// mesh's tens: on a software rasteriser a far person's cost is its triangles' set-up and the
// pixels it shades, not its few pixels seen (issue 16). Two ways to take the depth test: the
// `fs_round_*` entry points write the hit's depth, so the test comes after shading and every
// pixel of the rectangle is shaded; the `fs_round_early_*` ones leave the rectangle's constant
// depth, so hidden pixels fail the test unshaded (`render::rounds` says when that gives the
// same image).

struct RoundIn {
    // xyz: the shape's centre; w: its radius, m.
    @location(3) center: vec4<f32>,
    // x: half height (a cylinder's; a sphere's is its radius); y: 1 for a sphere, 0 for an
    // upright cylinder; z: 1 for a cylinder whose top cap is left out.
    @location(4) params: vec4<f32>,
    // Linear RGB.
    @location(5) color: vec4<f32>,
    // The rectangle: least x and y, greatest x and y, normalised device coordinates.
    @location(6) rect: vec4<f32>,
    // x: the rectangle's depth; y: the depth of the plane its rays' world points are taken on
    // (the part's nearest, whichever depth the rectangle is drawn at: the same rays either way).
    @location(7) depth: vec4<f32>,
};

struct RoundOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) @interpolate(flat) center: vec4<f32>,
    @location(2) @interpolate(flat) params: vec4<f32>,
    @location(3) @interpolate(flat) color: vec3<f32>,
};

@vertex
fn vs_round(@builtin(vertex_index) corner: u32, v: RoundIn) -> RoundOut {
    // Two triangles, counter-clockwise: (0, 0) (1, 0) (1, 1), (0, 0) (1, 1) (0, 1).
    let k = corner % 6u;
    let at = vec2<f32>(f32(k == 1u || k == 2u || k == 4u), f32(k == 2u || k == 4u || k == 5u));
    let ndc = mix(v.rect.xy, v.rect.zw, at);
    // The rectangle's world point lies on the pixel's ray from the eye.
    let p = g.inv_view_proj * vec4<f32>(ndc, v.depth.y, 1.0);
    var out: RoundOut;
    out.clip = vec4<f32>(ndc, v.depth.x, 1.0);
    out.world = p.xyz / p.w;
    out.center = v.center;
    out.params = v.params;
    out.color = v.color.rgb;
    return out;
}

struct Surface {
    // The hit point, world frame, and its outward unit normal.
    p: vec3<f32>,
    n: vec3<f32>,
    // False where the ray misses the shape.
    hit: bool,
};

// Height above the floor (z = 0) below which a far part's hit is not drawn, m.
const FLOOR_GRAZE: f32 = 1e-3;

// The first point where the ray from the eye through `in.world` meets the shape.
fn round_surface(in: RoundOut) -> Surface {
    let o = g.eye.xyz;
    let d = in.world - o;
    let c = in.center.xyz;
    let r = in.center.w;
    var s: Surface;
    s.hit = false;
    var t = -1.0;
    if in.params.y > 0.5 {
        let q = o - c;
        let a = dot(d, d);
        let b = dot(q, d);
        let k = dot(q, q) - r * r;
        let disc = b * b - a * k;
        if disc >= 0.0 {
            t = (-b - sqrt(disc)) / a;
            s.n = (q + t * d) / r;
        }
    } else {
        let hh = in.params.x;
        let q = o.xy - c.xy;
        let a = dot(d.xy, d.xy);
        let b = dot(q, d.xy);
        let k = dot(q, q) - r * r;
        let disc = b * b - a * k;
        if disc >= 0.0 {
            // Where the ray enters the infinite cylinder (an eye outside its circle).
            let ts = (-b - sqrt(disc)) / a;
            let z = o.z + ts * d.z - c.z;
            if k > 0.0 && abs(z) <= hh {
                t = ts;
                s.n = vec3<f32>((q + ts * d.xy) / r, 0.0);
            } else {
                // Otherwise only the cap on the eye's side can be met first.
                let up = o.z > c.z;
                let tc = (c.z + select(-hh, hh, up) - o.z) / d.z;
                let pc = q + tc * d.xy;
                // params.z: the top cap lies on a wider part's bottom (the legs' under the
                // shirt), so it is never met first; left out, the two never tie.
                if dot(pc, pc) <= r * r && !(up && in.params.z > 0.5) {
                    t = tc;
                    s.n = vec3<f32>(0.0, 0.0, select(-1.0, 1.0, up));
                }
            }
        }
    }
    // A hit within FLOOR_GRAZE of the floor is left to the floor (drawn before): there the
    // floor's interpolated depth and the hit's are equal but for rounding, and the early and
    // the late depth test would settle the tie differently (`render::rounds`).
    if t > 0.0 && o.z + t * d.z >= FLOOR_GRAZE {
        s.hit = true;
        s.p = o + t * d;
    }
    return s;
}

fn round_color(in: RoundOut, s: Surface) -> vec4<f32> {
    let lambert = max(dot(s.n, g.light_dir.xyz), 0.0);
    return vec4<f32>(encode_srgb(in.color * (g.shade.x + g.shade.y * lambert)), 1.0);
}

fn round_depth(p: vec3<f32>) -> f32 {
    let clip = g.view_proj * vec4<f32>(p, 1.0);
    return clip.z / clip.w;
}

struct RoundRgbdOut {
    @builtin(frag_depth) z: f32,
    @location(0) color: vec4<f32>,
    @location(1) depth: u32,
};

@fragment
fn fs_round_rgbd(in: RoundOut) -> RoundRgbdOut {
    let s = round_surface(in);
    let z = round_depth(s.p);
    // A miss, or a hit beyond the far plane (where a mesh would be clipped).
    if !s.hit || z > 1.0 {
        discard;
    }
    var out: RoundRgbdOut;
    out.z = z;
    out.color = round_color(in, s);
    out.depth = bitcast<u32>(-(g.view * vec4<f32>(s.p, 1.0)).z);
    return out;
}

struct RoundRgbOut {
    @builtin(frag_depth) z: f32,
    @location(0) color: vec4<f32>,
};

@fragment
fn fs_round_rgb(in: RoundOut) -> RoundRgbOut {
    let s = round_surface(in);
    let z = round_depth(s.p);
    // A miss, or a hit beyond the far plane (where a mesh would be clipped).
    if !s.hit || z > 1.0 {
        discard;
    }
    var out: RoundRgbOut;
    out.z = z;
    out.color = round_color(in, s);
    return out;
}

@fragment
fn fs_round_early_rgbd(in: RoundOut) -> RgbdOut {
    let s = round_surface(in);
    if !s.hit || round_depth(s.p) > 1.0 {
        discard;
    }
    var out: RgbdOut;
    out.color = round_color(in, s);
    out.depth = bitcast<u32>(-(g.view * vec4<f32>(s.p, 1.0)).z);
    return out;
}

@fragment
fn fs_round_early_rgb(in: RoundOut) -> @location(0) vec4<f32> {
    let s = round_surface(in);
    if !s.hit || round_depth(s.p) > 1.0 {
        discard;
    }
    return round_color(in, s);
}
