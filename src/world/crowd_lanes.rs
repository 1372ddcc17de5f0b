//! The people's pushes on one walker (the social force of Moussaïd et al. 2009), [`LANES`]
//! neighbours at a time: each lane's operations are IEEE operations, so a lane gives the bits
//! a one-at-a-time evaluation gives; the branches are selects, so that the compiler keeps the
//! lanes in vector registers, the exponentials included ([`exp`], the model's own). With AVX2
//! the lanes are four f64 registers. [`super::social`] is one lane of it.

use super::{NEGLIGIBLE_RANGES, atan2};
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

/// Each lane's push (x, y, m/s²), and whether it pushes at all (a lane that does not is
/// (0, 0)). Lanes past the batch's length are not to be read.
pub type Pushes = ([f64; LANES], [f64; LANES], [bool; LANES]);

/// The push of each of the batch's neighbours on the walker at `p` with velocity `v`, the
/// range stretched by `reach` (Moussaïd et al. 2009; [`super::social`] is one lane of it).
pub fn pushes(
    def: &PedestrianDef,
    p: (f64, f64),
    v: (f64, f64),
    b: &mut Batch,
    reach: f64,
) -> Pushes {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { pushes_avx2(def, p, v, b, reach) };
        }
    }
    pushes_lanes(def, p, v, b, reach, |x| x.map(exp))
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn pushes_avx2(
    def: &PedestrianDef,
    p: (f64, f64),
    v: (f64, f64),
    b: &mut Batch,
    reach: f64,
) -> Pushes {
    // SAFETY: this function runs only where the CPU has AVX2.
    pushes_lanes(def, p, v, b, reach, |x| unsafe { exp_avx2(x) })
}

#[inline(always)]
fn pushes_lanes(
    def: &PedestrianDef,
    p: (f64, f64),
    v: (f64, f64),
    b: &mut Batch,
    reach: f64,
    exp_lanes: impl Fn([f64; LANES]) -> [f64; LANES],
) -> Pushes {
    let n = b.len;
    let mut out: Pushes = ([0.0; LANES], [0.0; LANES], [false; LANES]);
    if n == 0 {
        return out;
    }
    // Unused lanes repeat the first: their results are dropped.
    for k in n..LANES {
        b.qx[k] = b.qx[0];
        b.qy[k] = b.qy[0];
        b.wx[k] = b.wx[0];
        b.wy[k] = b.wy[0];
    }
    let (mut tx, mut ty, mut brake_arg, mut evade_arg, mut sign) = (
        [0.0; LANES],
        [0.0; LANES],
        [0.0; LANES],
        [0.0; LANES],
        [0.0; LANES],
    );
    for k in 0..LANES {
        let (ex, ey) = (b.qx[k] - p.0, b.qy[k] - p.1);
        let d = (ex * ex + ey * ey).sqrt();
        // Two at one spot have no direction, nor a vanishing interaction vector: no push
        // (worked out on a stand-in denominator, then dropped).
        let near = d < 1e-9;
        let ds = if near { 1.0 } else { d };
        let e = (ex / ds, ey / ds);
        // The interaction vector: relative velocity (scaled) plus the direction to the other.
        let dv = (
            def.lambda * (v.0 - b.wx[k]) + e.0,
            def.lambda * (v.1 - b.wy[k]) + e.1,
        );
        let dn = (dv.0 * dv.0 + dv.1 * dv.1).sqrt();
        let still = dn < 1e-9;
        let dns = if still { 1.0 } else { dn };
        let range = def.gamma * dns * reach;
        // Past 14 ranges the push is under a millionth of its weight: none.
        let negligible = d > NEGLIGIBLE_RANGES * range;
        out.2[k] = !near && !still && !negligible;
        let t = (dv.0 / dns, dv.1 / dns);
        // The angle from the interaction direction to the other person; zero counts as
        // positive, so two walkers head-on both step to their right and pass.
        let theta = atan2(t.0 * e.1 - t.1 * e.0, t.0 * e.0 + t.1 * e.1);
        // exp(-d/B) times each angular fall-off, as one exponential each.
        let fall = -d / range;
        brake_arg[k] = fall - (def.n_prime * range * theta).powi(2);
        evade_arg[k] = fall - (def.n * range * theta).powi(2);
        sign[k] = if theta < 0.0 { -1.0 } else { 1.0 };
        tx[k] = t.0;
        ty[k] = t.1;
    }
    let (brake_exp, evade_exp) = (exp_lanes(brake_arg), exp_lanes(evade_arg));
    for k in 0..LANES {
        let brake = -brake_exp[k];
        let evade = -sign[k] * evade_exp[k];
        // The normal to the left of t.
        let nl = (-ty[k], tx[k]);
        let gx = def.social_factor * (brake * tx[k] + evade * nl.0);
        let gy = def.social_factor * (brake * ty[k] + evade * nl.1);
        (out.0[k], out.1[k]) = if out.2[k] { (gx, gy) } else { (0.0, 0.0) };
    }
    out
}

// The constants of [`exp`]. ln 2 in two parts: the high one has its low 32 bits zero, so k
// times it is exact.
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
// 1.5 * 2^52: adding it rounds to an integer (ties to even), kept in the low bits.
const SHIFT: f64 = 6_755_399_441_055_744.0;
const LOWEST: f64 = -708.0;
// ln of the largest double.
const HIGHEST: f64 = 709.782_712_893_384;
// 1/n! for n = 13 down to 2.
const C: [f64; 12] = [
    1.0 / 6_227_020_800.0,
    1.0 / 479_001_600.0,
    1.0 / 39_916_800.0,
    1.0 / 3_628_800.0,
    1.0 / 362_880.0,
    1.0 / 40_320.0,
    1.0 / 5_040.0,
    1.0 / 720.0,
    1.0 / 120.0,
    1.0 / 24.0,
    1.0 / 6.0,
    1.0 / 2.0,
];

/// [`exp`] of four lanes at once in AVX2 registers: the same operations in the same order,
/// lane by lane, so the same bits ([`exp`]'s clamp is a maximum then a minimum whose NaN
/// passes through, its 2^k the same integer arithmetic on the bits).
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub unsafe fn exp_avx2(x: [f64; LANES]) -> [f64; LANES] {
    use std::arch::x86_64::*;
    let set = |v: f64| _mm256_set1_pd(v);
    // SAFETY: `x` and `out` are four f64 each; unaligned loads and stores.
    let xv = unsafe { _mm256_loadu_pd(x.as_ptr()) };
    // max(LOWEST, x) then min(HIGHEST, .): each returns its second operand, x, when x is NaN.
    let xc = _mm256_min_pd(set(HIGHEST), _mm256_max_pd(set(LOWEST), xv));
    let shifted = _mm256_add_pd(_mm256_mul_pd(xc, set(std::f64::consts::LOG2_E)), set(SHIFT));
    let kf = _mm256_sub_pd(shifted, set(SHIFT));
    let r = _mm256_sub_pd(
        _mm256_sub_pd(xc, _mm256_mul_pd(kf, set(LN2_HI))),
        _mm256_mul_pd(kf, set(LN2_LO)),
    );
    let mut q = set(C[0]);
    for &c in &C[1..] {
        q = _mm256_add_pd(_mm256_mul_pd(q, r), set(c));
    }
    let one = set(1.0);
    let er = _mm256_add_pd(
        _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(q, r), one), r),
        one,
    );
    // Where k = 1024, all ones (-1 as an integer): added, it takes the 1 off.
    let top = _mm256_cmp_pd::<_CMP_GT_OQ>(kf, set(1023.0));
    let k = _mm256_add_epi64(
        _mm256_sub_epi64(
            _mm256_castpd_si256(shifted),
            _mm256_set1_epi64x(SHIFT.to_bits() as i64),
        ),
        _mm256_castpd_si256(top),
    );
    let scale = _mm256_castsi256_pd(_mm256_slli_epi64::<52>(_mm256_add_epi64(
        k,
        _mm256_set1_epi64x(1023),
    )));
    let y = _mm256_mul_pd(
        _mm256_blendv_pd(er, _mm256_mul_pd(er, set(2.0)), top),
        scale,
    );
    let below = _mm256_cmp_pd::<_CMP_LT_OQ>(xv, set(LOWEST));
    let above = _mm256_cmp_pd::<_CMP_GT_OQ>(xv, set(HIGHEST));
    let y = _mm256_blendv_pd(y, _mm256_setzero_pd(), below);
    let y = _mm256_blendv_pd(y, set(f64::INFINITY), above);
    let mut out = [0.0; LANES];
    // SAFETY: as above.
    unsafe { _mm256_storeu_pd(out.as_mut_ptr(), y) };
    out
}

/// e^x within a few units in the last place, from IEEE operations alone (no libm, no fused
/// multiply-add), so that it gives the same bits on every CPU and, branch-free, stays in
/// vector registers across the lanes. x = k ln 2 + r with |r| <= ln 2 / 2 (Cody and Waite's
/// two-part ln 2, fdlibm's constants), e^r by its Taylor series to r^13 (the first term left
/// out is under 4e-18), times 2^k built in the exponent's bits. Results that would be
/// subnormal (x < -708) are 0, past ln(f64::MAX) infinite; NaN stays NaN.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    let xc = x.clamp(LOWEST, HIGHEST);
    let shifted = xc * std::f64::consts::LOG2_E + SHIFT;
    let kf = shifted - SHIFT;
    let r = (xc - kf * LN2_HI) - kf * LN2_LO;
    let mut q = C[0];
    for &c in &C[1..] {
        q = q * r + c;
    }
    let er = (q * r + 1.0) * r + 1.0;
    // k sits in the low bits of `shifted`; 2^k's bits are (k + 1023) << 52. Near the top
    // (k = 1024) 2^k is not a double: 2 * 2^1023 instead.
    let top = kf > 1023.0;
    let k = shifted
        .to_bits()
        .wrapping_sub(SHIFT.to_bits())
        .wrapping_sub(u64::from(top));
    let scale = f64::from_bits(k.wrapping_add(1023) << 52);
    let y = if top { er * 2.0 } else { er } * scale;
    if x < LOWEST {
        0.0
    } else if x > HIGHEST {
        f64::INFINITY
    } else {
        y
    }
}
