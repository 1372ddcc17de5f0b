//! The people's pushes on one walker, [`LANES`] neighbours at a time: the operations of
//! [`super::social`] done lane by lane (each an IEEE operation, so every lane gives the bits the
//! one-at-a-time function gives), the branches turned into selects so that the compiler keeps
//! the lanes in vector registers, and the two exponentials left to libm one lane at a time
//! (its `exp` is what the model has always used). With AVX2 the lanes are four f64 registers.

use super::{ATAN2_POLY, NEGLIGIBLE_RANGES};
use crate::scene::PedestrianDef;

/// Neighbours worked out at once.
pub const LANES: usize = 4;

/// Up to [`LANES`] neighbours of one walker: their positions and velocities.
#[derive(Debug, Clone, Copy, Default)]
pub struct Batch {
    /// Positions, m.
    pub qx: [f64; LANES],
    /// Positions, m.
    pub qy: [f64; LANES],
    /// Velocities, m/s.
    pub wx: [f64; LANES],
    /// Velocities, m/s.
    pub wy: [f64; LANES],
    /// How many lanes are set.
    pub len: usize,
}

impl Batch {
    /// Adds a neighbour; true when the batch is then full.
    pub fn push(&mut self, q: (f64, f64), w: (f64, f64)) -> bool {
        let k = self.len;
        self.qx[k] = q.0;
        self.qy[k] = q.1;
        self.wx[k] = w.0;
        self.wy[k] = w.1;
        self.len += 1;
        self.len == LANES
    }
}

/// Adds the pushes of the batch's neighbours on the walker at `p` with velocity `v` to `f`, in
/// the batch's order, as `f += social(def, p, v, q, w, 1.0)` for each would; empties it.
pub fn add_pushes(
    def: &PedestrianDef,
    p: (f64, f64),
    v: (f64, f64),
    b: &mut Batch,
    f: &mut (f64, f64),
) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            unsafe { add_pushes_avx2(def, p, v, b, f) };
            return;
        }
    }
    add_pushes_lanes(def, p, v, b, f);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn add_pushes_avx2(
    def: &PedestrianDef,
    p: (f64, f64),
    v: (f64, f64),
    b: &mut Batch,
    f: &mut (f64, f64),
) {
    add_pushes_lanes(def, p, v, b, f);
}

#[inline(always)]
fn add_pushes_lanes(
    def: &PedestrianDef,
    p: (f64, f64),
    v: (f64, f64),
    b: &mut Batch,
    f: &mut (f64, f64),
) {
    let n = b.len;
    if n == 0 {
        return;
    }
    // Unused lanes repeat the first: their results are dropped.
    for k in n..LANES {
        b.qx[k] = b.qx[0];
        b.qy[k] = b.qy[0];
        b.wx[k] = b.wx[0];
        b.wy[k] = b.wy[0];
    }
    let mut live = [false; LANES];
    let (mut tx, mut ty, mut fall, mut brake_arg, mut evade_arg, mut sign) = (
        [0.0; LANES],
        [0.0; LANES],
        [0.0; LANES],
        [0.0; LANES],
        [0.0; LANES],
        [0.0; LANES],
    );
    let a = ATAN2_POLY;
    for k in 0..LANES {
        let (ex, ey) = (b.qx[k] - p.0, b.qy[k] - p.1);
        let d = (ex * ex + ey * ey).sqrt();
        let near = d < 1e-9;
        let ds = if near { 1.0 } else { d };
        let e = (ex / ds, ey / ds);
        let dv = (
            def.lambda * (v.0 - b.wx[k]) + e.0,
            def.lambda * (v.1 - b.wy[k]) + e.1,
        );
        let dn = (dv.0 * dv.0 + dv.1 * dv.1).sqrt();
        let still = dn < 1e-9;
        let dns = if still { 1.0 } else { dn };
        let bb = def.gamma * dns * 1.0;
        let negligible = d > NEGLIGIBLE_RANGES * bb;
        live[k] = !near && !still && !negligible;
        let t = (dv.0 / dns, dv.1 / dns);
        // atan2 as `super::atan2` has it, its branches as selects.
        let (y, x) = (t.0 * e.1 - t.1 * e.0, t.0 * e.0 + t.1 * e.1);
        let (ax, ay) = (x.abs(), y.abs());
        let swap = ay > ax;
        let (num, den) = if swap { (ax, ay) } else { (ay, ax) };
        let zero = den == 0.0;
        let z = num / if zero { 1.0 } else { den };
        let z2 = z * z;
        let mut poly = a[7];
        for &c in a[..7].iter().rev() {
            poly = poly * z2 + c;
        }
        let mut r = poly * z;
        r = if swap {
            std::f64::consts::FRAC_PI_2 - r
        } else {
            r
        };
        r = if x < 0.0 { std::f64::consts::PI - r } else { r };
        r = if y.is_sign_negative() { -r } else { r };
        let on_axis = if x.is_sign_negative() {
            std::f64::consts::PI.copysign(y)
        } else {
            0.0f64.copysign(y)
        };
        let theta = if zero { on_axis } else { r };
        fall[k] = -d / bb;
        brake_arg[k] = fall[k] - (def.n_prime * bb * theta).powi(2);
        evade_arg[k] = fall[k] - (def.n * bb * theta).powi(2);
        sign[k] = if theta < 0.0 { -1.0 } else { 1.0 };
        tx[k] = t.0;
        ty[k] = t.1;
    }
    for k in 0..n {
        if !live[k] {
            continue;
        }
        let brake = -brake_arg[k].exp();
        let evade = -sign[k] * evade_arg[k].exp();
        let nl = (-ty[k], tx[k]);
        f.0 += def.social_factor * (brake * tx[k] + evade * nl.0);
        f.1 += def.social_factor * (brake * ty[k] + evade * nl.1);
    }
    b.len = 0;
}
