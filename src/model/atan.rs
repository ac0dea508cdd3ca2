//! `atan` for the joint law (Eq. 1), eight arguments at a time.
//!
//! The hot path evaluates `4 (N − 1)` arctangents per RK4 step; libm's scalar `atan` was ≈ 40 %
//! of the step. This is the classic Cephes rational approximation (S. L. Moshier, `atan.c`:
//! reduction to `|x| ≤ 0.66` by `x`, `(x − 1)/(x + 1)` or `−1/x`, then
//! `x + x z P(z)/Q(z)`, `z = x²`, P and Q of degree 4 and 5), written without branches on
//! [`F64x2`] pairs (SSE2, NEON) so that eight lanes run as four SIMD pairs ([`atan8`]): written
//! on plain `f64` the compiler ran the lanes as scalar code and made the reduction's selects
//! branches. Accuracy: within 1 ulp of glibc's `atan` over `±[1e-300, 1e300]` (tests below);
//! exact at ±0, ±inf, NaN.
//!
//! Determinism: the same IEEE operations in the same order on every lane; Rust never contracts
//! `a * b + c` into an FMA, so the results are the same bits on every machine and every lane
//! (x86-64 and aarch64 compared bit for bit by `scripts/test.d/fmi3-platforms.sh`).

use super::simd::F64x2;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

/// Numerator coefficients of the rational approximation (Cephes `atan.c`, `P`), highest first,
/// with the digits as published.
#[allow(clippy::excessive_precision)]
const P: [f64; 5] = [
    -8.750_608_600_031_904_122_785e-1,
    -1.615_753_718_733_365_076_637e1,
    -7.500_855_792_314_704_667_340e1,
    -1.228_866_684_490_136_173_410e2,
    -6.485_021_904_942_025_371_773e1,
];
/// Denominator coefficients (Cephes `Q`, leading 1 implied), highest first.
#[allow(clippy::excessive_precision)]
const Q: [f64; 5] = [
    2.485_846_490_142_306_297_962e1,
    1.650_270_098_316_988_542_046e2,
    4.328_810_604_912_902_668_951e2,
    4.853_903_996_359_136_964_868e2,
    1.945_506_571_482_613_964_425e2,
];
/// `pi/2 − FRAC_PI_2` in f64: the bits of pi/2 beyond the double `FRAC_PI_2`.
const MOREBITS: f64 = 6.123_233_995_736_766e-17;
/// `tan(3 pi/8)`: above it the argument is reduced by `−1/x`.
const T3P8: f64 = 2.414_213_562_373_095;
/// Below it no reduction; between it and `T3P8` reduction by `(x − 1)/(x + 1)`.
const MID: f64 = 0.66;

/// `2^-27`: below it `atan(x)` rounds to `x` itself (the correction `x z P/Q ≈ −x³/3` is below
/// a quarter of an ulp of `x`), so the approximation need not run there, where its powers of
/// `x` (up to `x⁸`) eventually underflow.
const TINY: f64 = 7.450_580_596_923_828e-9;

/// `atan(u)` of two lanes (rad), branch-free: the argument reduction is a pair of selects.
///
/// A lane with `|u| < TINY` returns `u`: exactly what [`rational`] gives it (proved in
/// [`rational`]'s note and tested), while [`rational`] runs on `TINY` instead, because for a
/// small enough `x` (`|x| < 1e-38`) its powers (`z⁴ = x⁸`) underflow to subnormal numbers,
/// and each costs a microcode assist of ≈ 100 cycles on x86-64. A beam's far end holds such
/// arguments while a wave has not yet reached it (issue 12: ≈ 1.6× at N = 600).
/// `REDUCE = false` is for lanes all known to be `≤ MID`, which need no reduction:
/// [`rational`] then skips a division by 1 (exact), so the result is the same bits.
#[inline(always)]
fn lanes2<const REDUCE: bool>(u: F64x2) -> F64x2 {
    let x = u.abs();
    let tiny = x.lt(F64x2::splat(TINY));
    let full = rational::<REDUCE>(tiny.select(F64x2::splat(TINY), x), u);
    tiny.select(u, full)
}

/// The Cephes approximation of `atan(u)` (rad) for two lanes, `x = |u|`, branch-free; with
/// `REDUCE = false` only for `x ≤ MID` (no reduction, `xr = x/1 = x`).
///
/// For `x < TINY` it returns `u` exactly: `xr = x / 1`, `r = z P(z)/Q(z) ∈ (−z/3·1.01, 0]`, so
/// `|xr r| < x·2^-54/3`, below half the ulp of `x` even on the lower side of a power of two
/// (`x·2^-54`): `xr r + xr` rounds to `x`; adding `corr = 0` and `y0 = 0` keeps it, and
/// `copysign` restores `u` (zeros and subnormals included).
#[inline(always)]
fn rational<const REDUCE: bool>(x: F64x2, u: F64x2) -> F64x2 {
    let s = F64x2::splat;
    let (xr, y0, corr) = if REDUCE {
        let big = x.gt(s(T3P8));
        let mid = x.gt(s(MID));
        let one = s(1.0);
        // x ≤ 0.66: x/1; 0.66 < x ≤ tan(3π/8): (x − 1)/(x + 1) and π/4; above: −1/x and π/2
        let num = big.select(s(-1.0), mid.select(x - one, x));
        let den = big.select(x, mid.select(x + one, one));
        let y0 = big.select(s(FRAC_PI_2), mid.select(s(FRAC_PI_4), s(0.0)));
        let corr = big.select(s(MOREBITS), mid.select(s(0.5 * MOREBITS), s(0.0)));
        (num / den, y0, corr)
    } else {
        (x, s(0.0), s(0.0))
    };
    // z P(z) and Q(z) by Estrin's scheme: powers z², z⁴ and independent pairs rather than one
    // Horner chain, which halves the latency before the division (the rig's RK4 stages wait
    // on it). Every coefficient of P is negative and of Q positive, and z ≥ 0, so no sum
    // cancels and the grouping costs no accuracy (within 1 ulp of libm, tested).
    let z = xr * xr;
    let z2 = z * z;
    let z4 = z2 * z2;
    let zpz = z4 * (s(P[0]) * z + s(P[1])) + (z2 * (s(P[2]) * z + s(P[3])) + s(P[4]) * z);
    let qz = z4 * (z + s(Q[0])) + (z2 * (s(Q[1]) * z + s(Q[2])) + (s(Q[3]) * z + s(Q[4])));
    let r = zpz / qz;
    (y0 + (xr * r + xr + corr)).copysign(u)
}

/// `atan(x)` (rad), the same approximation as [`atan8`] for a single argument (its first lane,
/// so the same instructions and the same bits).
#[inline]
pub fn atan(x: f64) -> f64 {
    lanes2::<true>(F64x2::splat(x)).to_array()[0]
}

/// `atan` of eight arguments (rad), lane by lane the same operations as [`atan`], as four SIMD
/// pairs ([`F64x2`]) whose divisions overlap. Bit-identical to eight calls of [`atan`].
#[inline(always)]
pub fn atan8(u: [f64; 8]) -> [f64; 8] {
    atan_lanes(u)
}

/// `atan` of `L` arguments (rad, `L` even), lane by lane the same operations as [`atan`], as
/// `L/2` SIMD pairs. Bit-identical to `L` calls of [`atan`].
///
/// The block takes one of three paths by its largest `|u|`, each giving every lane the bits
/// the full approximation gives it: all below `TINY`, `u` itself; all `≤ MID`, no reduction
/// (a division fewer); else the full reduction. A long beam's joints far from a disturbance
/// sit at tiny angles for many steps, so the test is well predicted there (issue 12: at
/// N = 600 the tiny path halves the cost of a step).
#[inline(always)]
pub fn atan_lanes<const L: usize>(u: [f64; L]) -> [f64; L] {
    const { assert!(L % 2 == 0, "atan_lanes takes pairs of lanes") };
    // `&`, not `&&`: no branch per lane. NaN compares false, so a NaN lane takes the full path.
    let all = |small: fn(f64) -> bool| u.iter().fold(true, |all, &v| all & small(v.abs()));
    if all(|x| x < TINY) {
        return u;
    }
    let mut out = [0.0; L];
    let pairs = out.chunks_exact_mut(2).zip(u.chunks_exact(2));
    if all(|x| x <= MID) {
        for (o, u) in pairs {
            o.copy_from_slice(&lanes2::<false>(F64x2::from_array([u[0], u[1]])).to_array());
        }
    } else {
        for (o, u) in pairs {
            o.copy_from_slice(&lanes2::<true>(F64x2::from_array([u[0], u[1]])).to_array());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`super::rational`] of one argument (its first lane).
    fn rational(x: f64, u: f64) -> f64 {
        super::rational::<true>(F64x2::splat(x), F64x2::splat(u)).to_array()[0]
    }

    /// The shortcut for tiny arguments changes no bit: the approximation itself returns `u`
    /// there, down through the subnormals to ±0, at and around powers of two.
    #[test]
    fn tiny_arguments_are_returned_exactly_as_the_approximation_gives_them() {
        let mut x = TINY;
        let mut count = 0;
        while x > 0.0 {
            for v in [x, x.next_down(), x.next_up(), 0.7 * x, 0.3 * x] {
                for u in [v, -v] {
                    if u.abs() < TINY {
                        assert_eq!(rational(u.abs(), u).to_bits(), u.to_bits(), "{u:e}");
                        assert_eq!(atan(u).to_bits(), u.to_bits(), "{u:e}");
                        count += 1;
                    }
                }
            }
            x *= 0.5;
        }
        assert!(count > 5000);
        for u in [0.0, -0.0, f64::MIN_POSITIVE, -f64::from_bits(1)] {
            assert_eq!(rational(u.abs(), u).to_bits(), atan(u).to_bits());
        }
        // and just above the threshold the full approximation runs, unchanged
        assert_eq!(atan(TINY).to_bits(), rational(TINY, TINY).to_bits());
    }

    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64).abs_diff(b.to_bits() as i64)
    }

    /// Within 1 ulp of libm (glibc's atan is correctly rounded) on a log sweep of both signs,
    /// through every reduction boundary.
    #[test]
    fn within_one_ulp_of_libm() {
        let mut x = 1e-300f64;
        let mut worst = 0;
        while x < 1e300 {
            for v in [x, -x] {
                worst = worst.max(ulps(atan(v), v.atan()));
            }
            x *= 1.003;
        }
        for b in [MID, T3P8, 1.0] {
            let mut v = b * (1.0 - 1e-12);
            while v < b * (1.0 + 1e-12) {
                worst = worst.max(ulps(atan(v), v.atan()));
                v = f64::from_bits(v.to_bits() + 4096);
            }
        }
        assert!(worst <= 1, "{worst} ulp");
    }

    #[test]
    fn special_values_are_exact() {
        for v in [
            0.0,
            -0.0,
            5e-324,
            -5e-324,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e308,
        ] {
            assert_eq!(atan(v).to_bits(), v.atan().to_bits(), "atan({v})");
        }
        assert!(atan(f64::NAN).is_nan());
    }

    /// The SIMD lanes give the same bits as the scalar function, and stay within 1 ulp of
    /// libm, for random arguments of any sign and exponent up to 1e6.
    #[test]
    fn lanes_agree_with_the_scalar_bit_for_bit() {
        let mut s = 0x1234_5678_9abc_def0u64;
        for _ in 0..20_000 {
            let mut u = [0.0; 8];
            for v in &mut u {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                *v = f64::from_bits(s) % 1e6;
            }
            let t = atan8(std::hint::black_box(u));
            for j in 0..8 {
                let a = atan(u[j]);
                assert!(t[j].to_bits() == a.to_bits() || (a.is_nan() && t[j].is_nan()));
                assert!(u[j].is_nan() || ulps(a, u[j].atan()) <= 1);
            }
        }
    }
}
