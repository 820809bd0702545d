//! The portable path: eight lanes as a plain array, compiled for whatever the target offers
//! (the compiler may pack lane pairs into SSE2 registers, which rounds exactly the same). It is
//! the reference the SIMD paths are tested against and the path on non-x86 targets.

use super::lanes::{Lanes, LANES};

#[derive(Clone, Copy)]
pub(crate) struct Scalar([f64; LANES]);

impl Scalar {
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        Scalar(self.0.map(f))
    }

    #[inline(always)]
    fn zip(self, b: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        Scalar(std::array::from_fn(|l| f(self.0[l], b.0[l])))
    }
}

impl Lanes for Scalar {
    type Mask = u8;

    #[inline(always)]
    fn splat(v: f64) -> Self {
        Scalar([v; LANES])
    }

    #[inline(always)]
    fn iota() -> Self {
        Scalar(std::array::from_fn(|l| l as f64))
    }

    #[inline(always)]
    unsafe fn load(p: *const f64) -> Self {
        Scalar(*(p as *const [f64; LANES]))
    }

    #[inline(always)]
    unsafe fn loadu(p: *const f64) -> Self {
        Scalar(std::ptr::read_unaligned(p as *const [f64; LANES]))
    }

    #[inline(always)]
    unsafe fn store(self, p: *mut f64) {
        *(p as *mut [f64; LANES]) = self.0;
    }

    #[inline(always)]
    unsafe fn load_masked(p: *const f64, m: u8) -> Self {
        Scalar(std::array::from_fn(|l| if m >> l & 1 == 1 { *p.add(l) } else { 0.0 }))
    }

    #[inline(always)]
    unsafe fn store_masked(self, p: *mut f64, m: u8) {
        for l in 0..LANES {
            if m >> l & 1 == 1 {
                *p.add(l) = self.0[l];
            }
        }
    }

    #[inline(always)]
    fn add(self, b: Self) -> Self {
        self.zip(b, |a, b| a + b)
    }

    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        self.zip(b, |a, b| a - b)
    }

    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        self.zip(b, |a, b| a * b)
    }

    #[inline(always)]
    fn div(self, b: Self) -> Self {
        self.zip(b, |a, b| a / b)
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }

    #[inline(always)]
    fn mask(bits: u8) -> u8 {
        bits
    }

    #[inline(always)]
    fn keep(self, m: u8) -> Self {
        let mut out = [0.0; LANES];
        for (l, o) in out.iter_mut().enumerate() {
            if m >> l & 1 == 1 {
                *o = self.0[l];
            }
        }
        Scalar(out)
    }

    #[inline(always)]
    fn select(m: u8, a: Self, b: Self) -> Self {
        Scalar(std::array::from_fn(|l| if m >> l & 1 == 1 { a.0[l] } else { b.0[l] }))
    }

    #[inline(always)]
    fn min_image(self, period: f64, half: f64) -> Self {
        // The same expression as `geometry::separation`.
        self.map(|x| if x.abs() > half { x - period * (x / period).round() } else { x })
    }

    #[inline(always)]
    fn beats(self, best: Self) -> u8 {
        let mut m = 0;
        for l in 0..LANES {
            let (s, b) = (self.0[l], best.0[l]);
            if s > b || (s.is_nan() && !b.is_nan()) {
                m |= 1 << l;
            }
        }
        m
    }

    #[inline(always)]
    fn at_least(self, best: Self) -> u8 {
        !best.beats(self)
    }

    #[inline(always)]
    fn to_array(self) -> [f64; LANES] {
        self.0
    }
}

/// One phase of one band of the sweep on the portable path.
///
/// # Safety
/// As `sweep::run`.
pub(crate) unsafe fn run(job: &super::sweep::Job, band: usize, phase: super::sweep::Phase) {
    super::sweep::run::<Scalar>(job, band, phase)
}
