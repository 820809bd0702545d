//! The AVX-512 path: a block of eight lanes in one 512-bit register, lane masks in mask
//! registers. Only exactly rounded instructions (add, sub, mul, vdivpd, vsqrtpd, vrndscalepd
//! toward zero, masked moves); no FMA, so each lane rounds as the scalar path does.

#[cfg(target_arch = "x86")]
use std::arch::x86::*;
#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

use super::lanes::{Lanes, LANES};
use super::sweep::{self, Job, Phase};

#[derive(Clone, Copy)]
pub(crate) struct Avx512(__m512d);

impl Lanes for Avx512 {
    type Mask = __mmask8;

    #[inline(always)]
    fn splat(v: f64) -> Self {
        unsafe { Avx512(_mm512_set1_pd(v)) }
    }

    #[inline(always)]
    fn iota() -> Self {
        unsafe { Avx512(_mm512_set_pd(7.0, 6.0, 5.0, 4.0, 3.0, 2.0, 1.0, 0.0)) }
    }

    #[inline(always)]
    unsafe fn load(p: *const f64) -> Self {
        Avx512(_mm512_load_pd(p))
    }

    #[inline(always)]
    unsafe fn loadu(p: *const f64) -> Self {
        Avx512(_mm512_loadu_pd(p))
    }

    #[inline(always)]
    unsafe fn store(self, p: *mut f64) {
        _mm512_store_pd(p, self.0)
    }

    #[inline(always)]
    unsafe fn load_masked(p: *const f64, m: __mmask8) -> Self {
        Avx512(_mm512_maskz_loadu_pd(m, p))
    }

    #[inline(always)]
    unsafe fn store_masked(self, p: *mut f64, m: __mmask8) {
        _mm512_mask_storeu_pd(p, m, self.0)
    }

    #[inline(always)]
    fn add(self, b: Self) -> Self {
        unsafe { Avx512(_mm512_add_pd(self.0, b.0)) }
    }

    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        unsafe { Avx512(_mm512_sub_pd(self.0, b.0)) }
    }

    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        unsafe { Avx512(_mm512_mul_pd(self.0, b.0)) }
    }

    #[inline(always)]
    fn div(self, b: Self) -> Self {
        unsafe { Avx512(_mm512_div_pd(self.0, b.0)) }
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        unsafe { Avx512(_mm512_sqrt_pd(self.0)) }
    }

    #[inline(always)]
    fn mask(bits: u8) -> __mmask8 {
        bits
    }

    #[inline(always)]
    fn keep(self, m: __mmask8) -> Self {
        unsafe { Avx512(_mm512_maskz_mov_pd(m, self.0)) }
    }

    #[inline(always)]
    fn select(m: __mmask8, a: Self, b: Self) -> Self {
        unsafe { Avx512(_mm512_mask_blend_pd(m, b.0, a.0)) }
    }

    #[inline(always)]
    fn min_image(self, period: f64, half: f64) -> Self {
        unsafe {
            let x = self.0;
            let wrap = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(_mm512_abs_pd(x), _mm512_set1_pd(half));
            if wrap == 0 {
                return self; // no lane crosses the seam (the common case)
            }
            let p = _mm512_set1_pd(period);
            let q = _mm512_div_pd(x, p);
            // round half away from zero, exactly: trunc(q), plus sign(q) where |q - trunc(q)| >= 1/2.
            let t = _mm512_roundscale_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(q);
            let up =
                _mm512_cmp_pd_mask::<_CMP_GE_OQ>(_mm512_abs_pd(_mm512_sub_pd(q, t)), _mm512_set1_pd(0.5));
            let sign = _mm512_and_si512(_mm512_castpd_si512(q), _mm512_set1_epi64(i64::MIN));
            let one = _mm512_castsi512_pd(_mm512_or_si512(sign, _mm512_castpd_si512(_mm512_set1_pd(1.0))));
            let r = _mm512_mask_add_pd(t, up, t, one);
            Avx512(_mm512_mask_sub_pd(x, wrap, x, _mm512_mul_pd(p, r)))
        }
    }

    #[inline(always)]
    fn beats(self, best: Self) -> __mmask8 {
        unsafe {
            let gt = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(self.0, best.0);
            let s_nan = _mm512_cmp_pd_mask::<_CMP_UNORD_Q>(self.0, self.0);
            let b_nan = _mm512_cmp_pd_mask::<_CMP_UNORD_Q>(best.0, best.0);
            gt | (s_nan & !b_nan)
        }
    }

    #[inline(always)]
    fn at_least(self, best: Self) -> __mmask8 {
        !best.beats(self)
    }

    #[inline(always)]
    fn to_array(self) -> [f64; LANES] {
        let mut out = [0.0; LANES];
        unsafe { _mm512_storeu_pd(out.as_mut_ptr(), self.0) };
        out
    }
}

/// One phase of one band of the sweep, compiled for AVX-512F.
///
/// # Safety
/// The CPU must support AVX-512F, and `job` must satisfy `sweep::run`'s contract.
#[target_feature(enable = "avx512f")]
pub(crate) unsafe fn run(job: &Job, band: usize, phase: Phase) {
    sweep::run::<Avx512>(job, band, phase)
}

/// `min_image` of eight values on this path (for the tests).
///
/// # Safety
/// The CPU must support AVX-512F.
#[cfg(test)]
#[target_feature(enable = "avx512f")]
pub(crate) unsafe fn min_image_of(x: &[f64; LANES], period: f64) -> [f64; LANES] {
    Avx512::loadu(x.as_ptr()).min_image(period, 0.5 * period).to_array()
}
