//! Eight f64 lanes, the unit the sweep (`sweep.rs`) is written in once for every instruction
//! set: `scalar.rs` (plain Rust, any target), `avx2.rs` (two 256-bit registers), `avx512.rs`
//! (one 512-bit register). Every path processes the same eight beads per block, so the energy's
//! eight lane sums (see `kernel` docs, "Summation order") are the same on all of them.
//!
//! Only operations that IEEE 754 defines exactly are offered (add, sub, mul, correctly rounded
//! div and sqrt, selects): no fused multiply-add, no reciprocal estimates, so every path gives
//! the same bits as the scalar code in `crate::force::bond`.

/// Lanes per block: the widest vector (AVX-512, 8 f64).
pub(crate) const LANES: usize = crate::gel::store::LANES;

/// A block of eight f64 lanes.
///
/// # Safety
/// `load`/`store` need 64-byte aligned pointers to 8 readable/writable f64; `loadu` any
/// pointer to 8 readable f64; the masked forms only the lanes of their mask. Implementations may only be used where their instruction set is
/// available (the dispatch in `kernel::mod` checks it).
pub(crate) trait Lanes: Copy {
    /// Which lanes an operation applies to.
    type Mask: Copy;

    fn splat(v: f64) -> Self;
    /// Lanes 0, 1, ..., 7.
    fn iota() -> Self;
    unsafe fn load(p: *const f64) -> Self;
    unsafe fn loadu(p: *const f64) -> Self;
    unsafe fn store(self, p: *mut f64);
    /// The lanes of `m` from `p` (unaligned); the others are +0 and their memory is not read.
    unsafe fn load_masked(p: *const f64, m: Self::Mask) -> Self;
    /// Writes the lanes of `m` to `p` (unaligned); the others' memory is not touched.
    unsafe fn store_masked(self, p: *mut f64, m: Self::Mask);
    fn add(self, b: Self) -> Self;
    fn sub(self, b: Self) -> Self;
    fn mul(self, b: Self) -> Self;
    fn div(self, b: Self) -> Self;
    fn sqrt(self) -> Self;
    /// Bit l of `bits` selects lane l.
    fn mask(bits: u8) -> Self::Mask;
    /// This block with the lanes outside `m` set to +0.
    fn keep(self, m: Self::Mask) -> Self;
    /// `a` in the lanes of `m`, `b` elsewhere.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// The minimum image of an x separation, exactly as `crate::geometry::separation`: where
    /// |x| > half (= period / 2), x - period * round(x / period) with round half away from
    /// zero; x elsewhere.
    fn min_image(self, period: f64, half: f64) -> Self;
    /// Lanes where `self` ranks above `best` in the displacement order: larger, or NaN where
    /// `best` is not.
    fn beats(self, best: Self) -> Self::Mask;
    /// Lanes where `best` does not beat `self` (ties included).
    fn at_least(self, best: Self) -> Self::Mask;
    fn to_array(self) -> [f64; LANES];
}

/// Asks the cache for the line holding `p` ahead of its use (a hint: no fault, no effect on any
/// value, so every path keeps its bits). Any address may be given.
#[inline(always)]
pub(crate) fn prefetch(p: *const f64) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch never faults and reads nothing the program sees.
    unsafe {
        std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T1 }>(p as *const i8)
    };
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

/// The lanes l of a block starting at column `first` with `lo <= first + l < hi`.
#[inline(always)]
pub(crate) fn range_bits(first: usize, lo: usize, hi: usize) -> u8 {
    let a = lo.saturating_sub(first).min(LANES);
    let b = hi.saturating_sub(first).min(LANES);
    if b <= a {
        0
    } else {
        ((1u32 << b) - (1u32 << a)) as u8
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_bits_cover_the_lanes_in_range() {
        assert_eq!(range_bits(0, 0, 8), 0xff);
        assert_eq!(range_bits(0, 1, 3), 0b110);
        assert_eq!(range_bits(8, 0, 11), 0b111);
        assert_eq!(range_bits(8, 0, 8), 0);
        assert_eq!(range_bits(16, 17, 100), 0xfe);
        assert_eq!(range_bits(0, 5, 2), 0);
    }
}
