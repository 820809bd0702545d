//! The bond law of paper eq. 5, U(r) = K/2 (r - l)^2 - (L/r)^6, as plain functions: the bond
//! term, the stability bound and the input limits all evaluate it from here.

/// Energy and dU/dr of one bond at length r.
#[inline(always)]
pub(crate) fn bond_energy(k: f64, rest: f64, l6: f64, r: f64) -> (f64, f64) {
    let inv_r2 = 1.0 / (r * r);
    let s6 = l6 * inv_r2 * inv_r2 * inv_r2;
    let stretch = r - rest;
    (0.5 * k * stretch * stretch - s6, k * stretch + 6.0 * s6 / r)
}

/// d2U/dr2 of one bond at length r (the spring's K less the r^-6 term's curvature).
#[inline(always)]
pub(crate) fn bond_curvature(k: f64, l6: f64, r: f64) -> f64 {
    k - 42.0 * l6 / r.powi(8)
}

/// The stable zero-force length r0 of a bond (root of U'(r) = 0 with U'' > 0), if it has one:
/// about `rest - 6 / (K L)` for stiff bonds; too soft a bond collapses under the r^-6 term.
pub fn rest_length(k: f64, rest: f64, lj_length: f64) -> Option<f64> {
    let l6 = lj_length.powi(6);
    let du = |r: f64| bond_energy(k, rest, l6, r).1;
    let d2u = |r: f64| bond_curvature(k, l6, r);
    // U' is convex for r > 0 with its minimum at r* where U'' = 0; the stable root lies in (r*, rest].
    let r_star = (42.0 * l6 / k).powf(1.0 / 8.0);
    if r_star >= rest || du(r_star) >= 0.0 {
        return None;
    }
    let (mut lo, mut hi) = (r_star, rest);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if du(mid) < 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    let r0 = 0.5 * (lo + hi);
    (d2u(r0) > 0.0).then_some(r0)
}
