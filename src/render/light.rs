//! The scene's light and colour encoding, shared by the shader's uniforms (`draw`) and the
//! detector-only frames' colour bounds (`redcull`).

/// Background colour where nothing is hit, linear RGB: a pale sky, not red.
pub const SKY: [f64; 3] = [0.55, 0.7, 0.9];
/// Unit vector toward the light (world frame, before normalisation): high, front-left of +x.
pub const LIGHT_DIR: [f32; 3] = [0.4, 0.5, 0.75];
/// Ambient light. With [`DIFFUSE`] the light factor spans 0.4..1.0, which keeps the default
/// shirt (0.8, 0.03, 0.03) inside the red rule both lit and in shadow.
pub const AMBIENT: f32 = 0.4;
/// Diffuse (Lambert) light at normal incidence.
pub const DIFFUSE: f32 = 0.6;

/// Linear to sRGB (IEC 61966-2-1) for one channel in 0..=1: the shader's `encode_srgb`, for the
/// clear colour (the colour target stores encoded values) and the red rule's colour bounds.
pub fn srgb(c: f64) -> f64 {
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}
