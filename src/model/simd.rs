//! Two `f64` lanes in one SIMD register, for the branch-free kernels of the hot path
//! ([`super::atan`]).
//!
//! Left to itself the compiler did not keep the arctangent's lanes in vector registers: it ran
//! them as scalar code and turned the selects of the argument reduction into branches, which
//! mispredict as a beam's joints move between the reduction's ranges (issue 12's profile).
//! Written on [`F64x2`], every lane runs the same straight-line instructions: SSE2 on x86-64
//! and NEON on aarch64 (both part of the baseline of their targets, so no run-time detection),
//! plain `[f64; 2]` elsewhere.
//!
//! Determinism: only correctly rounded IEEE operations (+, −, ×, ÷) and exact bit operations
//! (select, absolute value, sign transfer); never a fused multiply–add. A lane therefore gives
//! the same bits on every target and in every lane.

/// Two `f64` lanes.
#[derive(Clone, Copy, Debug)]
pub struct F64x2(imp::V);

/// A lane mask from a comparison: all ones where it holds.
#[derive(Clone, Copy, Debug)]
pub struct Mask2(imp::M);

impl F64x2 {
    /// Both lanes `a`.
    #[inline(always)]
    pub fn splat(a: f64) -> F64x2 {
        F64x2(imp::splat(a))
    }

    /// Lanes `[a[0], a[1]]`.
    #[inline(always)]
    pub fn from_array(a: [f64; 2]) -> F64x2 {
        F64x2(imp::from_array(a))
    }

    /// The two lanes.
    #[inline(always)]
    pub fn to_array(self) -> [f64; 2] {
        imp::to_array(self.0)
    }

    /// `|self|`, lane by lane (clears the sign bit).
    #[inline(always)]
    pub fn abs(self) -> F64x2 {
        F64x2(imp::abs(self.0))
    }

    /// The magnitude of `self` with the sign bit of `sign`, lane by lane.
    #[inline(always)]
    pub fn copysign(self, sign: F64x2) -> F64x2 {
        F64x2(imp::copysign(self.0, sign.0))
    }

    /// `self < b`, lane by lane (false for NaN).
    #[inline(always)]
    pub fn lt(self, b: F64x2) -> Mask2 {
        Mask2(imp::lt(self.0, b.0))
    }

    /// `self > b`, lane by lane (false for NaN).
    #[inline(always)]
    pub fn gt(self, b: F64x2) -> Mask2 {
        Mask2(imp::gt(self.0, b.0))
    }
}

impl Mask2 {
    /// `a` where the mask holds, else `b`, lane by lane (an exact bit select).
    #[inline(always)]
    pub fn select(self, a: F64x2, b: F64x2) -> F64x2 {
        F64x2(imp::select(self.0, a.0, b.0))
    }
}

macro_rules! binary {
    ($trait:ident, $method:ident, $imp:ident) => {
        impl std::ops::$trait for F64x2 {
            type Output = F64x2;
            #[inline(always)]
            fn $method(self, b: F64x2) -> F64x2 {
                F64x2(imp::$imp(self.0, b.0))
            }
        }
    };
}
binary!(Add, add, add);
binary!(Sub, sub, sub);
binary!(Mul, mul, mul);
binary!(Div, div, div);

// SAFETY (every unsafe block below): the intrinsics are marked `#[target_feature]`, so a call
// is unsafe where the feature is not known; SSE2 and NEON are part of the x86-64 and aarch64
// baselines, required here by `cfg(target_feature)`, so every call is to an instruction this
// CPU has. None of them touches memory.
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
mod imp {
    use std::arch::x86_64::*;

    pub type V = __m128d;
    pub type M = __m128d;

    #[inline(always)]
    fn sign_bit() -> V {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { _mm_set1_pd(-0.0) }
    }
    #[inline(always)]
    pub fn splat(a: f64) -> V {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { _mm_set1_pd(a) }
    }
    #[inline(always)]
    pub fn from_array(a: [f64; 2]) -> V {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { _mm_set_pd(a[1], a[0]) }
    }
    #[inline(always)]
    pub fn to_array(v: V) -> [f64; 2] {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { [_mm_cvtsd_f64(v), _mm_cvtsd_f64(_mm_unpackhi_pd(v, v))] }
    }
    #[inline(always)]
    pub fn add(a: V, b: V) -> V {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { _mm_add_pd(a, b) }
    }
    #[inline(always)]
    pub fn sub(a: V, b: V) -> V {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { _mm_sub_pd(a, b) }
    }
    #[inline(always)]
    pub fn mul(a: V, b: V) -> V {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { _mm_mul_pd(a, b) }
    }
    #[inline(always)]
    pub fn div(a: V, b: V) -> V {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { _mm_div_pd(a, b) }
    }
    #[inline(always)]
    pub fn abs(a: V) -> V {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { _mm_andnot_pd(sign_bit(), a) }
    }
    #[inline(always)]
    pub fn copysign(magnitude: V, sign: V) -> V {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe {
            _mm_or_pd(
                _mm_andnot_pd(sign_bit(), magnitude),
                _mm_and_pd(sign_bit(), sign),
            )
        }
    }
    #[inline(always)]
    pub fn lt(a: V, b: V) -> M {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { _mm_cmplt_pd(a, b) }
    }
    #[inline(always)]
    pub fn gt(a: V, b: V) -> M {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { _mm_cmpgt_pd(a, b) }
    }
    #[inline(always)]
    pub fn select(m: M, a: V, b: V) -> V {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { _mm_or_pd(_mm_and_pd(m, a), _mm_andnot_pd(m, b)) }
    }
}

#[cfg(all(target_arch = "aarch64", target_feature = "neon"))]
mod imp {
    use std::arch::aarch64::*;

    pub type V = float64x2_t;
    pub type M = uint64x2_t;

    #[inline(always)]
    pub fn splat(a: f64) -> V {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { vdupq_n_f64(a) }
    }
    #[inline(always)]
    pub fn from_array(a: [f64; 2]) -> V {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { vsetq_lane_f64::<1>(a[1], vdupq_n_f64(a[0])) }
    }
    #[inline(always)]
    pub fn to_array(v: V) -> [f64; 2] {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { [vgetq_lane_f64::<0>(v), vgetq_lane_f64::<1>(v)] }
    }
    #[inline(always)]
    pub fn add(a: V, b: V) -> V {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { vaddq_f64(a, b) }
    }
    #[inline(always)]
    pub fn sub(a: V, b: V) -> V {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { vsubq_f64(a, b) }
    }
    #[inline(always)]
    pub fn mul(a: V, b: V) -> V {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { vmulq_f64(a, b) }
    }
    #[inline(always)]
    pub fn div(a: V, b: V) -> V {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { vdivq_f64(a, b) }
    }
    #[inline(always)]
    pub fn abs(a: V) -> V {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { vabsq_f64(a) }
    }
    #[inline(always)]
    pub fn copysign(magnitude: V, sign: V) -> V {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe {
            // the sign bit from `sign`, every other bit from `magnitude`
            vbslq_f64(vdupq_n_u64(1 << 63), sign, magnitude)
        }
    }
    #[inline(always)]
    pub fn lt(a: V, b: V) -> M {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { vcltq_f64(a, b) }
    }
    #[inline(always)]
    pub fn gt(a: V, b: V) -> M {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { vcgtq_f64(a, b) }
    }
    #[inline(always)]
    pub fn select(m: M, a: V, b: V) -> V {
        // SAFETY: see the module: the instruction set is statically enabled
        unsafe { vbslq_f64(m, a, b) }
    }
}

#[cfg(not(any(
    all(target_arch = "x86_64", target_feature = "sse2"),
    all(target_arch = "aarch64", target_feature = "neon")
)))]
mod imp {
    pub type V = [f64; 2];
    pub type M = [bool; 2];

    #[inline(always)]
    fn lanes(a: V, b: V, f: impl Fn(f64, f64) -> f64) -> V {
        [f(a[0], b[0]), f(a[1], b[1])]
    }
    #[inline(always)]
    pub fn splat(a: f64) -> V {
        [a, a]
    }
    #[inline(always)]
    pub fn from_array(a: [f64; 2]) -> V {
        a
    }
    #[inline(always)]
    pub fn to_array(v: V) -> [f64; 2] {
        v
    }
    #[inline(always)]
    pub fn add(a: V, b: V) -> V {
        lanes(a, b, |x, y| x + y)
    }
    #[inline(always)]
    pub fn sub(a: V, b: V) -> V {
        lanes(a, b, |x, y| x - y)
    }
    #[inline(always)]
    pub fn mul(a: V, b: V) -> V {
        lanes(a, b, |x, y| x * y)
    }
    #[inline(always)]
    pub fn div(a: V, b: V) -> V {
        lanes(a, b, |x, y| x / y)
    }
    #[inline(always)]
    pub fn abs(a: V) -> V {
        [a[0].abs(), a[1].abs()]
    }
    #[inline(always)]
    pub fn copysign(magnitude: V, sign: V) -> V {
        lanes(magnitude, sign, f64::copysign)
    }
    #[inline(always)]
    pub fn lt(a: V, b: V) -> M {
        [a[0] < b[0], a[1] < b[1]]
    }
    #[inline(always)]
    pub fn gt(a: V, b: V) -> M {
        [a[0] > b[0], a[1] > b[1]]
    }
    #[inline(always)]
    pub fn select(m: M, a: V, b: V) -> V {
        [
            if m[0] { a[0] } else { b[0] },
            if m[1] { a[1] } else { b[1] },
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_do_what_the_scalar_operations_do() {
        let (a, b) = ([1.5, -0.0], [-3.25, f64::NAN]);
        let (va, vb) = (F64x2::from_array(a), F64x2::from_array(b));
        let bits = |v: F64x2| v.to_array().map(f64::to_bits);
        let same = |v: F64x2, f: &dyn Fn(f64, f64) -> f64| {
            assert_eq!(bits(v), [f(a[0], b[0]).to_bits(), f(a[1], b[1]).to_bits()]);
        };
        same(va + vb, &|x, y| x + y);
        same(va - vb, &|x, y| x - y);
        same(va * vb, &|x, y| x * y);
        same(va / vb, &|x, y| x / y);
        same(va.copysign(vb), &f64::copysign);
        same(vb.abs(), &|_, y| y.abs());
        assert_eq!(F64x2::splat(2.0).to_array(), [2.0, 2.0]);
        // NaN compares false; the select is exact
        let m = va.lt(vb);
        assert_eq!(bits(m.select(va, vb)), bits(vb));
        let m = vb.lt(va);
        assert_eq!(bits(m.select(va, vb)), [a[0].to_bits(), b[1].to_bits()]);
        let m = va.gt(vb);
        assert_eq!(bits(m.select(va, vb)), [a[0].to_bits(), b[1].to_bits()]);
    }
}
