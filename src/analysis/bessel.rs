//! The modified Bessel functions K0 and K1 of real argument, by the polynomial approximations
//! of Abramowitz & Stegun 9.8.1-9.8.8 (with I0 and I1 for x <= 2): relative error below 2e-7
//! over x > 0, far below the scatter of a measured dent. K0 is the deflection of a thin
//! elastic layer on a foundation under a point load (the sphere's counterpart of the
//! cylinder's exponential); K1 = -K0' gives the fit's Jacobian.

/// I0(x) for |x| <= 3.75 (A&S 9.8.1).
fn i0_small(x: f64) -> f64 {
    let s = (x / 3.75).powi(2);
    1.0 + s
        * (3.5156229 + s * (3.0899424 + s * (1.2067492 + s * (0.2659732 + s * (0.0360768 + s * 0.0045813)))))
}

/// I1(x) for |x| <= 3.75 (A&S 9.8.3).
fn i1_small(x: f64) -> f64 {
    let s = (x / 3.75).powi(2);
    x * (0.5
        + s * (0.87890594
            + s * (0.51498869 + s * (0.15084934 + s * (0.02658733 + s * (0.00301532 + s * 0.00032411))))))
}

/// K0(x) for x > 0 (A&S 9.8.5 for x <= 2, 9.8.6 beyond); NaN for x <= 0.
pub fn k0(x: f64) -> f64 {
    if x.is_nan() || x <= 0.0 {
        return f64::NAN;
    }
    if x <= 2.0 {
        let t = (x / 2.0).powi(2);
        -(x / 2.0).ln() * i0_small(x) - 0.57721566
            + t * (0.42278420
                + t * (0.23069756 + t * (0.03488590 + t * (0.00262698 + t * (0.00010750 + t * 0.00000740)))))
    } else {
        let u = 2.0 / x;
        let p = 1.25331414
            + u * (-0.07832358
                + u * (0.02189568
                    + u * (-0.01062446 + u * (0.00587872 + u * (-0.00251540 + u * 0.00053208)))));
        p * (-x).exp() / x.sqrt()
    }
}

/// K1(x) for x > 0 (A&S 9.8.7 for x <= 2, 9.8.8 beyond); NaN for x <= 0.
pub fn k1(x: f64) -> f64 {
    if x.is_nan() || x <= 0.0 {
        return f64::NAN;
    }
    if x <= 2.0 {
        let t = (x / 2.0).powi(2);
        let xk1 = x * (x / 2.0).ln() * i1_small(x)
            + 1.0
            + t * (0.15443144
                + t * (-0.67278579
                    + t * (-0.18156897 + t * (-0.01919402 + t * (-0.00110404 + t * -0.00004686)))));
        xk1 / x
    } else {
        let u = 2.0 / x;
        let p = 1.25331414
            + u * (0.23498619
                + u * (-0.03655620
                    + u * (0.01504268 + u * (-0.00780353 + u * (0.00325614 + u * -0.00068245)))));
        p * (-x).exp() / x.sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tabulated values (A&S Table 9.8, to 10 digits): the approximations' stated relative
    /// error is below 2e-7, so 3e-7 is the tolerance.
    #[test]
    fn k0_and_k1_match_the_tables() {
        let table = [
            (0.1, 2.4270690247, 9.8538447809),
            (0.5, 0.9244190712, 1.6564411200),
            (1.0, 0.4210244382, 0.6019072302),
            (2.0, 0.1138938727, 0.1398658818),
            (5.0, 0.0036910983, 0.0040446134),
        ];
        for (x, want0, want1) in table {
            assert!((k0(x) / want0 - 1.0).abs() < 3e-7, "K0({x}) = {} against {want0}", k0(x));
            assert!((k1(x) / want1 - 1.0).abs() < 3e-7, "K1({x}) = {} against {want1}", k1(x));
        }
    }

    /// K0' = -K1: a centred difference of K0 against K1 on both branches, away from the
    /// branches' seam at x = 2 (h = 1e-4: truncation ~h^2 K0''' ~ 1e-8, rounding ~1e-16 / h;
    /// the two approximations are separate polynomials, each within 2e-7, whose slopes agree
    /// to a few 1e-6).
    #[test]
    fn k1_is_minus_the_derivative_of_k0() {
        let h = 1e-4;
        for x in [0.3, 1.0, 1.5, 3.0, 8.0] {
            let d = (k0(x + h) - k0(x - h)) / (2.0 * h);
            assert!((d + k1(x)).abs() < 5e-6 * k1(x), "x = {x}: K0' = {d}, -K1 = {}", -k1(x));
        }
        assert!(k0(0.0).is_nan() && k1(-1.0).is_nan());
    }
}
