//! `(sin, cos)` for the exact chain's link directions ([`super::exact`]), two angles at a time.
//!
//! The exact chain needs `sin theta_k` and `cos theta_k` of every link at every evaluation; as
//! calls of libm's scalar `sincos` they were ≈ 18 % of an evaluation (issue 17). Its link
//! angles stay within the fold-back bound `|theta| < pi/2`, so the argument reduction is one
//! step: `k = round(2 theta/pi) ∈ {−1, 0, 1}` and `r = theta − k pi/2` by Cody–Waite in two
//! parts (exact first product and difference), `|r| ≤ 0.78 < pi/4`; then both kernels on
//! `r`, and the quadrant's swap and signs as selects, on [`F64x2`] pairs (SSE2, NEON). The
//! kernels are fdlibm's `__kernel_sin` and `__kernel_cos` (Sun Microsystems, 1993; the
//! minimax polynomials of degree 13 and 14, coefficients as published), without their
//! reduction tail, since `r` is exact to within half an ulp here. Any angle beyond
//! [`FAST`] (or not finite) is left to libm, so every input gets a correct result.
//!
//! Accuracy: within 1 ulp of glibc's (correctly rounded) `sin` and `cos` over `|x| ≤ FAST`
//! (tested), exact at ±0. Determinism: correctly rounded IEEE operations and bit selects only,
//! never a fused multiply–add, the same in both lanes: the same bits on every target.

use super::simd::F64x2;

/// The largest `|x|` of the fast path (rad): below `3 pi/4`, so that `round(2 x/pi)` is
/// `−1`, `0` or `1` and the reduced argument stays within `±pi/4` (`2.35 − pi/2 < pi/4`).
pub const FAST: f64 = 2.35;

/// `2/pi`.
const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
/// `1.5 · 2^52`: adding and subtracting it rounds a double of magnitude below `2^51` to the
/// nearest integer.
const TOINT: f64 = 6_755_399_441_055_744.0;
/// The first 33 bits of `pi/2` (fdlibm's `pio2_1`, digits as published): `k · PIO2_1` is
/// exact for `|k| < 2^20`.
#[allow(clippy::excessive_precision)]
const PIO2_1: f64 = 1.570_796_326_734_125_614_17;
/// `pi/2 − PIO2_1` (fdlibm's `pio2_1t`).
#[allow(clippy::excessive_precision)]
const PIO2_1T: f64 = 6.077_100_506_506_192_249_32e-11;

/// fdlibm's `__kernel_sin` coefficients `S1 … S6`: `sin r ≈ r + r³ (S1 + z S2 + … + z⁵ S6)`,
/// `z = r²`.
#[allow(clippy::excessive_precision)]
const S: [f64; 6] = [
    -1.666_666_666_666_663_243_48e-01,
    8.333_333_333_322_489_461_24e-03,
    -1.984_126_982_985_794_931_34e-04,
    2.755_731_370_707_006_767_89e-06,
    -2.505_076_025_340_686_341_95e-08,
    1.589_690_995_211_550_102_21e-10,
];
/// fdlibm's `__kernel_cos` coefficients `C1 … C6`: `cos r ≈ 1 − z/2 + z² (C1 + … + z⁵ C6)`.
#[allow(clippy::excessive_precision)]
const C: [f64; 6] = [
    4.166_666_666_666_660_190_37e-02,
    -1.388_888_888_887_410_957_49e-03,
    2.480_158_728_947_672_941_78e-05,
    -2.755_731_435_139_066_330_35e-07,
    2.087_572_321_298_174_827_90e-09,
    -1.135_964_755_778_819_482_65e-11,
];

/// `(sin x, cos x)` of two lanes with `|x| ≤ FAST`, branch-free.
#[inline(always)]
fn fast2(x: F64x2) -> (F64x2, F64x2) {
    let s = F64x2::splat;
    // k = round(2x/pi) ∈ {−1, 0, 1}; r = x − k pi/2 (x − k PIO2_1 is exact: Sterbenz)
    let k = (x * s(INV_PIO2) + s(TOINT)) - s(TOINT);
    let r = (x - k * s(PIO2_1)) - k * s(PIO2_1T);
    let z = r * r;
    // __kernel_sin(r, 0): r + r z (S1 + z (S2 + … ))
    let ps = s(S[1]) + z * (s(S[2]) + z * (s(S[3]) + z * (s(S[4]) + z * s(S[5]))));
    let sin_r = r + (z * r) * (s(S[0]) + z * ps);
    // __kernel_cos(r, 0): w + (((1 − w) − z/2) + z q), w = 1 − z/2, the sum split so that the
    // leading term is exact
    let z2 = z * z;
    let pc = z * (s(C[0]) + z * (s(C[1]) + z * s(C[2])))
        + (z2 * z2) * (s(C[3]) + z * (s(C[4]) + z * s(C[5])));
    let hz = s(0.5) * z;
    let w = s(1.0) - hz;
    let cos_r = w + (((s(1.0) - w) - hz) + z * pc);
    // the quadrant: k = ±1 swaps them, sin x = k cos r, cos x = −k sin r (k = ±1, exact);
    // sin x has the sign of x on |x| < pi, which keeps sin(−0) = −0
    let swap = k.abs().gt(s(0.5));
    let minus_k = s(0.0) - k;
    (
        swap.select(k * cos_r, sin_r).copysign(x),
        swap.select(minus_k * sin_r, cos_r),
    )
}

/// `(sin, cos)` of two angles (rad), lane by lane: the fast path for an angle within
/// [`FAST`], libm for any other (a lane's bits never depend on its neighbour).
#[inline(always)]
pub fn sincos2(a: [f64; 2]) -> ([f64; 2], [f64; 2]) {
    let (sn, cs) = fast2(F64x2::from_array(a));
    let (mut sn, mut cs) = (sn.to_array(), cs.to_array());
    // NaN compares false and takes libm's path; `&`, not `&&`: one branch for the pair
    let fast = |v: f64| v.abs() <= FAST;
    if !(fast(a[0]) & fast(a[1])) {
        for j in 0..2 {
            if !fast(a[j]) {
                (sn[j], cs[j]) = libm::sincos(a[j]);
            }
        }
    }
    (sn, cs)
}

/// `(sin x, cos x)` (rad), the same bits as a lane of [`sincos2`].
#[inline]
pub fn sincos(x: f64) -> (f64, f64) {
    let (s, c) = sincos2([x, x]);
    (s[0], c[0])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64).abs_diff(b.to_bits() as i64)
    }

    /// Within 1 ulp of glibc's correctly rounded `sin` and `cos` on a fine sweep of the fast
    /// path's range, both signs, through the quadrant boundaries `±pi/4`.
    #[test]
    fn within_one_ulp_of_glibc() {
        let mut worst = (0, 0);
        let steps = 2_000_000;
        for i in 0..=steps {
            let x = FAST * i as f64 / steps as f64;
            for v in [x, -x] {
                let (s, c) = sincos(v);
                worst.0 = worst.0.max(ulps(s, v.sin()));
                worst.1 = worst.1.max(ulps(c, v.cos()));
            }
        }
        let q = std::f64::consts::FRAC_PI_4;
        let mut v = q * (1.0 - 1e-12);
        while v < q * (1.0 + 1e-12) {
            for u in [v, -v] {
                let (s, c) = sincos(u);
                worst.0 = worst.0.max(ulps(s, u.sin()));
                worst.1 = worst.1.max(ulps(c, u.cos()));
            }
            v = f64::from_bits(v.to_bits() + 4096);
        }
        assert!(worst.0 <= 1 && worst.1 <= 1, "{worst:?} ulp");
    }

    /// Small angles (the tiny path of a beam at rest) keep `sin x = x` where it rounds so.
    #[test]
    fn small_and_special_arguments() {
        for x in [0.0, -0.0, 1e-300, -1e-200, 1e-9, 5e-324] {
            let (s, c) = sincos(x);
            assert_eq!(s.to_bits(), x.to_bits(), "sin {x:e}");
            assert_eq!(c, 1.0);
        }
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c) = sincos(x);
            assert!(s.is_nan() && c.is_nan());
        }
        // beyond the fast path: libm's own values
        for x in [2.36, -3.0, 10.0, 1e6, -1e300] {
            assert_eq!(sincos(x), libm::sincos(x));
        }
    }

    /// The lanes are independent: each equals the scalar function, whatever its neighbour.
    #[test]
    fn lanes_agree_with_the_scalar() {
        let mut s = 0x2545_f491_4f6c_dd1du64;
        for _ in 0..100_000 {
            let mut a = [0.0; 2];
            for v in &mut a {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                *v = (s >> 11) as f64 / (1u64 << 53) as f64 * 6.0 - 3.0;
            }
            let (sn, cs) = sincos2(a);
            for j in 0..2 {
                assert_eq!((sn[j], cs[j]), sincos(a[j]), "{a:?}");
            }
        }
    }
}
