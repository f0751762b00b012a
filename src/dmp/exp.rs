//! exp over a slice, written so that the compiler vectorises it on baseline x86_64 (SSE2, no FMA:
//! the same bits on every machine): Cody-Waite reduction x = n ln 2 + r with |r| <= ln 2 / 2, a
//! degree-13 Taylor polynomial of e^r (Estrin's form), and 2^n put into the exponent bits. Within
//! 2 ulp of `f64::exp` on [-708, 0] (`tests` below, against `f64::exp`); below -708 it returns 0
//! (the DMP's activations are normalised by a sum of at least exp(-28), so such a term changes
//! nothing), which is the only use: the rollout's basis activations, 50 per stage time.

/// Below this the result is 0.
pub const LOW: f64 = -708.0;
/// 1.5 2^52: adding it rounds a double of magnitude < 2^51 to an integer in its low bits.
const ROUND: f64 = 6_755_399_441_055_744.0;
const LOG2E: f64 = std::f64::consts::LOG2_E;
/// ln 2 split so that n * LN2_HI is exact for |n| < 2^11 (fdlibm's constants).
const LN2_HI: f64 = 6.931_471_803_691_238e-1;
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
/// 1 / k!, k = 0..13.
const TAYLOR: [f64; 14] = [
    1.0,
    1.0,
    0.5,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5_040.0,
    1.0 / 40_320.0,
    1.0 / 362_880.0,
    1.0 / 3_628_800.0,
    1.0 / 39_916_800.0,
    1.0 / 479_001_600.0,
    1.0 / 6_227_020_800.0,
];

/// v[i] <- exp(v[i]) for v[i] <= 0 (0 below -708). Inputs above 0 are not supported (debug
/// assertion): the activations' exponents are never positive. On an x86_64 with AVX2 the same
/// kernel runs 4 lanes wide; without FMA (not enabled) every lane does the same IEEE operations,
/// so the bits do not depend on the machine (`tests::avx2_and_baseline_agree_bit_for_bit`).
pub fn exp_nonpositive(v: &mut [f64]) {
    debug_assert!(v.iter().all(|x| *x <= 0.0 || x.is_nan()));
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        unsafe { exp_avx2(v) };
        return;
    }
    exp_kernel(v);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn exp_avx2(v: &mut [f64]) {
    exp_kernel(v);
}

#[inline(always)]
fn exp_kernel(v: &mut [f64]) {
    for o in v.iter_mut() {
        let x = *o;
        let xc = x.max(LOW);
        // n = round(x / ln 2), as a double and as the integer in the low mantissa bits of t.
        let t = xc * LOG2E + ROUND;
        let n = t - ROUND;
        let r = (xc - n * LN2_HI) - n * LN2_LO;
        // e^r, |r| <= 0.347: the Taylor polynomial of degree 13 (its remainder r^14 / 14! is below
        // 5e-18) in Estrin's form, whose dependency chain is 4 multiply-adds deep instead of 13.
        let (r2, c) = (r * r, &TAYLOR);
        let r4 = r2 * r2;
        let a0 = c[0] + c[1] * r;
        let a1 = c[2] + c[3] * r;
        let a2 = c[4] + c[5] * r;
        let a3 = c[6] + c[7] * r;
        let a4 = c[8] + c[9] * r;
        let a5 = c[10] + c[11] * r;
        let a6 = c[12] + c[13] * r;
        let b0 = a0 + a1 * r2;
        let b1 = a2 + a3 * r2;
        let b2 = a4 + a5 * r2;
        let d0 = b0 + b1 * r4;
        let d1 = b2 + a6 * r4;
        let p = d0 + d1 * (r4 * r4);
        // 2^n for n in [-1022, 0]: the biased exponent n + 1023 in bits 52..62.
        let k = t.to_bits().wrapping_sub(ROUND.to_bits()) as i64;
        let scale = f64::from_bits(((k + 1023) as u64) << 52);
        *o = if x < LOW { 0.0 } else { p * scale };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    /// Against f64::exp on a dense grid of [-708, 0] and at the reduction's edges.
    #[test]
    fn within_two_ulp_of_libm() {
        let mut e: Vec<f64> = (0..=708_000).map(|i| -(i as f64) * 1e-3).collect();
        let ln2 = std::f64::consts::LN_2;
        for n in 0..1021 {
            for d in [-1e-12, 0.0, 1e-12] {
                e.push(-(n as f64 + 0.5) * ln2 + d);
            }
        }
        let mut out = e.clone();
        exp_nonpositive(&mut out);
        let worst = e.iter().zip(&out).map(|(x, o)| ulps(*o, x.exp())).max().unwrap();
        assert!(worst <= 2, "worst {worst} ulp");
        // The edges of the floor and of the range.
        let mut z = [-708.5, 0.0];
        exp_nonpositive(&mut z);
        assert_eq!(z, [0.0, 1.0]);
    }

    #[test]
    fn avx2_and_baseline_agree_bit_for_bit() {
        let e: Vec<f64> = (0..100_000).map(|i| -(i as f64) * 7.09e-3).collect();
        let (mut a, mut b) = (e.clone(), e);
        exp_nonpositive(&mut a);
        exp_kernel(&mut b);
        assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
    }
}
