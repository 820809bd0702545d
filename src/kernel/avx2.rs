//! The AVX2 path: a block of eight lanes as two 256-bit registers. Only exactly rounded
//! instructions (vaddpd, vsubpd, vmulpd, vdivpd, vsqrtpd, vroundpd toward zero, bitwise
//! selects); FMA is never enabled or used, so each lane rounds as the scalar path does.

#[cfg(target_arch = "x86")]
use std::arch::x86::*;
#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

use super::lanes::{Lanes, LANES};
use super::sweep::{self, Job, Phase};

#[derive(Clone, Copy)]
pub(crate) struct Avx2(__m256d, __m256d);

#[derive(Clone, Copy)]
pub(crate) struct Mask2(__m256d, __m256d);

/// Sign bits only.
#[inline(always)]
fn sign() -> __m256d {
    unsafe { _mm256_set1_pd(-0.0) }
}

#[inline(always)]
fn nibble(bits: u8) -> __m256d {
    unsafe {
        let lane_bit = _mm256_set_epi64x(8, 4, 2, 1);
        let b = _mm256_and_si256(_mm256_set1_epi64x(bits as i64), lane_bit);
        _mm256_castsi256_pd(_mm256_cmpeq_epi64(b, lane_bit))
    }
}

#[inline(always)]
fn min_image4(x: __m256d, period: f64, half: f64) -> __m256d {
    unsafe {
        let wrap = _mm256_cmp_pd::<_CMP_GT_OQ>(_mm256_andnot_pd(sign(), x), _mm256_set1_pd(half));
        if _mm256_movemask_pd(wrap) == 0 {
            return x; // no lane crosses the seam (the common case)
        }
        let p = _mm256_set1_pd(period);
        let q = _mm256_div_pd(x, p);
        // round half away from zero, exactly: trunc(q), plus sign(q) where |q - trunc(q)| >= 1/2.
        let t = _mm256_round_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(q);
        let frac = _mm256_andnot_pd(sign(), _mm256_sub_pd(q, t));
        let up = _mm256_cmp_pd::<_CMP_GE_OQ>(frac, _mm256_set1_pd(0.5));
        let one = _mm256_or_pd(_mm256_and_pd(q, sign()), _mm256_set1_pd(1.0));
        let r = _mm256_add_pd(t, _mm256_and_pd(one, up));
        _mm256_blendv_pd(x, _mm256_sub_pd(x, _mm256_mul_pd(p, r)), wrap)
    }
}

#[inline(always)]
fn beats4(s: __m256d, b: __m256d) -> __m256d {
    unsafe {
        let gt = _mm256_cmp_pd::<_CMP_GT_OQ>(s, b);
        let s_nan = _mm256_cmp_pd::<_CMP_UNORD_Q>(s, s);
        let b_nan = _mm256_cmp_pd::<_CMP_UNORD_Q>(b, b);
        _mm256_or_pd(gt, _mm256_andnot_pd(b_nan, s_nan))
    }
}

macro_rules! both {
    ($a:expr, $b:expr, $f:ident) => {
        unsafe { Avx2($f($a.0, $b.0), $f($a.1, $b.1)) }
    };
}

impl Lanes for Avx2 {
    type Mask = Mask2;

    #[inline(always)]
    fn splat(v: f64) -> Self {
        unsafe { Avx2(_mm256_set1_pd(v), _mm256_set1_pd(v)) }
    }

    #[inline(always)]
    fn iota() -> Self {
        unsafe { Avx2(_mm256_set_pd(3.0, 2.0, 1.0, 0.0), _mm256_set_pd(7.0, 6.0, 5.0, 4.0)) }
    }

    #[inline(always)]
    unsafe fn load(p: *const f64) -> Self {
        Avx2(_mm256_load_pd(p), _mm256_load_pd(p.add(4)))
    }

    #[inline(always)]
    unsafe fn loadu(p: *const f64) -> Self {
        Avx2(_mm256_loadu_pd(p), _mm256_loadu_pd(p.add(4)))
    }

    #[inline(always)]
    unsafe fn store(self, p: *mut f64) {
        _mm256_store_pd(p, self.0);
        _mm256_store_pd(p.add(4), self.1);
    }

    #[inline(always)]
    unsafe fn load_masked(p: *const f64, m: Mask2) -> Self {
        Avx2(
            _mm256_maskload_pd(p, _mm256_castpd_si256(m.0)),
            _mm256_maskload_pd(p.add(4), _mm256_castpd_si256(m.1)),
        )
    }

    #[inline(always)]
    unsafe fn store_masked(self, p: *mut f64, m: Mask2) {
        _mm256_maskstore_pd(p, _mm256_castpd_si256(m.0), self.0);
        _mm256_maskstore_pd(p.add(4), _mm256_castpd_si256(m.1), self.1);
    }

    #[inline(always)]
    fn add(self, b: Self) -> Self {
        both!(self, b, _mm256_add_pd)
    }

    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        both!(self, b, _mm256_sub_pd)
    }

    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        both!(self, b, _mm256_mul_pd)
    }

    #[inline(always)]
    fn div(self, b: Self) -> Self {
        both!(self, b, _mm256_div_pd)
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        unsafe { Avx2(_mm256_sqrt_pd(self.0), _mm256_sqrt_pd(self.1)) }
    }

    #[inline(always)]
    fn mask(bits: u8) -> Mask2 {
        Mask2(nibble(bits & 0xf), nibble(bits >> 4))
    }

    #[inline(always)]
    fn keep(self, m: Mask2) -> Self {
        unsafe { Avx2(_mm256_and_pd(self.0, m.0), _mm256_and_pd(self.1, m.1)) }
    }

    #[inline(always)]
    fn select(m: Mask2, a: Self, b: Self) -> Self {
        unsafe { Avx2(_mm256_blendv_pd(b.0, a.0, m.0), _mm256_blendv_pd(b.1, a.1, m.1)) }
    }

    #[inline(always)]
    fn min_image(self, period: f64, half: f64) -> Self {
        Avx2(min_image4(self.0, period, half), min_image4(self.1, period, half))
    }

    #[inline(always)]
    fn beats(self, best: Self) -> Mask2 {
        Mask2(beats4(self.0, best.0), beats4(self.1, best.1))
    }

    #[inline(always)]
    fn at_least(self, best: Self) -> Mask2 {
        let m = best.beats(self);
        unsafe {
            let all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
            Mask2(_mm256_xor_pd(m.0, all), _mm256_xor_pd(m.1, all))
        }
    }

    #[inline(always)]
    fn to_array(self) -> [f64; LANES] {
        let mut out = [0.0; LANES];
        unsafe {
            _mm256_storeu_pd(out.as_mut_ptr(), self.0);
            _mm256_storeu_pd(out.as_mut_ptr().add(4), self.1);
        }
        out
    }
}

/// One phase of one band of the sweep, compiled for AVX2.
///
/// # Safety
/// The CPU must support AVX2, and `job` must satisfy `sweep::run`'s contract.
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn run(job: &Job, band: usize, phase: Phase) {
    sweep::run::<Avx2>(job, band, phase)
}

/// `min_image` of eight values on this path (for the tests).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(test)]
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn min_image_of(x: &[f64; LANES], period: f64) -> [f64; LANES] {
    Avx2::loadu(x.as_ptr()).min_image(period, 0.5 * period).to_array()
}
