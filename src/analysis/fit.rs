//! Least-squares fits with nalgebra: the decaying exponential `xi = -A exp(-d / Lc)` of the
//! surface profile (Levenberg-Marquardt on (A, Lc)) and the straight line of the coalescence
//! law, each with its R^2 in linear space and the standard errors of its parameters from the
//! least-squares covariance `s^2 (J^T J)^-1`, `s^2 = SS_res / (n - 2)`. Those standard errors
//! treat the residuals as independent noise; the residuals of a fitted profile or coalescence
//! series are systematic (the model is not exactly exponential or linear), so they are a fit
//! statistic (how well the points pin the parameters of this model), not a confidence interval.

use nalgebra::{DMatrix, DVector, Matrix2, Vector2};
use serde::Serialize;

/// `xi = -A exp(-d / Lc)` fitted to points (d, xi).
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct ExpFit {
    /// Amplitude A (the fitted dent's depth extrapolated to d = 0).
    pub amplitude: f64,
    /// Decay length Lc.
    pub decay_length: f64,
    /// Standard error of A from `s^2 (J^T J)^-1` at the fitted parameters (module doc).
    pub amplitude_se: f64,
    /// Standard error of Lc, likewise.
    pub decay_length_se: f64,
    /// R^2 of the fit, in linear space.
    pub r_squared: f64,
    /// Number of points fitted.
    pub points: usize,
    /// Levenberg-Marquardt iterations taken.
    pub iterations: usize,
}

impl ExpFit {
    /// The fitted xi at distance d.
    pub fn eval(&self, d: f64) -> f64 {
        -self.amplitude * (-d / self.decay_length).exp()
    }
}

/// `y = slope t + intercept`.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct LineFit {
    /// Slope.
    pub slope: f64,
    /// Intercept.
    pub intercept: f64,
    /// Standard error of the slope from `s^2 (A^T A)^-1` (module doc); NaN with two points.
    pub slope_se: f64,
    /// Standard error of the intercept, likewise.
    pub intercept_se: f64,
    /// R^2 of the fit.
    pub r_squared: f64,
    /// Number of points fitted.
    pub points: usize,
}

/// The length in [lo, hi] that minimises `cost`, by 200 golden-section steps on its log (the
/// shared search of the K0 length and of the free-Lc coalescence law).
pub fn golden_log_search(cost: &dyn Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    let (mut lo, mut hi) = (lo.ln(), hi.ln());
    let g = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..200 {
        let (m1, m2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if cost(m1.exp()) < cost(m2.exp()) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    (0.5 * (lo + hi)).exp()
}

/// 1 - SS_res / SS_tot (linear space); 1 for a perfect fit, and 0 when the data are constant.
pub fn r_squared(y: &[f64], model: impl Fn(usize) -> f64) -> f64 {
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let ss_tot: f64 = y.iter().map(|v| (v - mean).powi(2)).sum();
    let ss_res: f64 = y.iter().enumerate().map(|(i, v)| (v - model(i)).powi(2)).sum();
    if ss_tot > 0.0 {
        1.0 - ss_res / ss_tot
    } else {
        0.0
    }
}

/// s^2 = SS_res / (n - 2), the residual variance of a two-parameter fit (NaN for n <= 2).
fn residual_variance(y: &[f64], model: impl Fn(usize) -> f64) -> f64 {
    let ss_res: f64 = y.iter().enumerate().map(|(i, v)| (v - model(i)).powi(2)).sum();
    if y.len() > 2 {
        ss_res / (y.len() - 2) as f64
    } else {
        f64::NAN
    }
}

/// Ordinary least squares of a straight line (SVD of the design matrix); None with < 2 points.
pub fn fit_line(t: &[f64], y: &[f64]) -> Option<LineFit> {
    let n = t.len();
    if n < 2 || y.len() != n {
        return None;
    }
    let a = DMatrix::from_fn(n, 2, |i, j| if j == 0 { t[i] } else { 1.0 });
    let b = DVector::from_column_slice(y);
    let x = a.svd(true, true).solve(&b, 1e-14).ok()?;
    let (slope, intercept) = (x[0], x[1]);
    if !(slope.is_finite() && intercept.is_finite()) {
        return None;
    }
    let r2 = r_squared(y, |i| slope * t[i] + intercept);
    // (A^T A)^-1 of the design [t, 1] in closed form: var(slope) = s^2 / Sxx,
    // var(intercept) = s^2 (1/n + mean^2 / Sxx).
    let mean = t.iter().sum::<f64>() / n as f64;
    let sxx: f64 = t.iter().map(|v| (v - mean).powi(2)).sum();
    let s2 = residual_variance(y, |i| slope * t[i] + intercept);
    Some(LineFit {
        slope,
        intercept,
        slope_se: (s2 / sxx).sqrt(),
        intercept_se: (s2 * (1.0 / n as f64 + mean * mean / sxx)).sqrt(),
        r_squared: r2,
        points: n,
    })
}

/// Fits `xi = -A exp(-d / Lc)` by Levenberg-Marquardt, started from a log-linear fit of the
/// points where xi < 0. None when there are fewer than 3 points or no dent to fit.
pub fn fit_exponential(d: &[f64], xi: &[f64]) -> Option<ExpFit> {
    let n = d.len();
    if n < 3 || xi.len() != n {
        return None;
    }
    let (amp, lc) = initial_guess(d, xi)?;
    let (amp, lc, iterations) = levenberg_marquardt(d, xi, amp, lc);
    // Covariance s^2 (J^T J)^-1 at the fitted parameters.
    let (jtj, _) = normal_equations(d, xi, amp, lc);
    let model = |d: f64| -amp * (-d / lc).exp();
    let s2 = residual_variance(xi, |i| model(d[i]));
    let cov = jtj.try_inverse().map(|m| m * s2).unwrap_or_else(|| Matrix2::repeat(f64::NAN));
    let fit = ExpFit {
        amplitude: amp,
        decay_length: lc,
        amplitude_se: cov[(0, 0)].sqrt(),
        decay_length_se: cov[(1, 1)].sqrt(),
        r_squared: r_squared(xi, |i| model(d[i])),
        points: n,
        iterations,
    };
    (amp.is_finite() && lc.is_finite()).then_some(fit)
}

/// Sum of squared residuals `xi + A e^(-d/Lc)`.
fn exp_cost(d: &[f64], xi: &[f64], amp: f64, lc: f64) -> f64 {
    d.iter().zip(xi).map(|(&d, &x)| (x + amp * (-d / lc).exp()).powi(2)).sum()
}

/// `J^T J` and `J^T r` of the residual r = xi + A e^(-d/Lc), Jacobian columns dr/dA, dr/dLc.
fn normal_equations(d: &[f64], xi: &[f64], amp: f64, lc: f64) -> (Matrix2<f64>, Vector2<f64>) {
    let mut jtj = Matrix2::zeros();
    let mut jtr = Vector2::zeros();
    for (&d, &x) in d.iter().zip(xi) {
        let e = (-d / lc).exp();
        let r = x + amp * e;
        let j = Vector2::new(e, amp * e * d / (lc * lc));
        jtj += j * j.transpose();
        jtr += j * r;
    }
    (jtj, jtr)
}

/// Levenberg-Marquardt on (A, Lc) from a starting guess: the fitted (A, Lc) and the
/// iterations taken (at most 200).
fn levenberg_marquardt(d: &[f64], xi: &[f64], mut amp: f64, mut lc: f64) -> (f64, f64, usize) {
    let mut c = exp_cost(d, xi, amp, lc);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    for _ in 0..200 {
        iterations += 1;
        let (jtj, jtr) = normal_equations(d, xi, amp, lc);
        let mut improved = false;
        while lambda < 1e12 {
            let mut m = jtj;
            m[(0, 0)] *= 1.0 + lambda;
            m[(1, 1)] *= 1.0 + lambda;
            let Some(step) = m.lu().solve(&(-jtr)) else {
                lambda *= 10.0;
                continue;
            };
            let (a2, l2) = (amp + step[0], lc + step[1]);
            let c2 = if l2 > 0.0 { exp_cost(d, xi, a2, l2) } else { f64::INFINITY };
            if c2 < c {
                let converged = (c - c2) <= 1e-15 * c.max(1e-300) || step.norm() < 1e-12 * (amp.abs() + lc);
                amp = a2;
                lc = l2;
                c = c2;
                lambda = (lambda * 0.3).max(1e-12);
                improved = !converged;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    (amp, lc, iterations)
}

/// ln(-xi) = ln A - d / Lc on the points with xi < 0 (the far field may cross zero).
fn initial_guess(d: &[f64], xi: &[f64]) -> Option<(f64, f64)> {
    let (t, y): (Vec<f64>, Vec<f64>) =
        d.iter().zip(xi).filter(|(_, &x)| x < 0.0).map(|(&d, &x)| (d, (-x).ln())).unzip();
    let line = fit_line(&t, &y)?;
    if line.slope < 0.0 {
        Some((line.intercept.exp(), -1.0 / line.slope))
    } else {
        // No decay in the log data: start from the mean depth and the window's extent.
        let span = d.iter().cloned().fold(0.0, f64::max).max(1.0);
        Some((y.iter().map(|v| v.exp()).sum::<f64>() / y.len() as f64, span))
    }
}

/// Local decay length -xi / (dxi/dd) = -1 / (d ln|xi| / dd) by centred differences along one
/// side of a profile (points sorted by d); only where xi keeps the sign of a dent.
pub fn local_decay_length(d: &[f64], xi: &[f64]) -> Vec<(f64, f64)> {
    (1..d.len().saturating_sub(1))
        .filter(|&k| xi[k - 1] < 0.0 && xi[k + 1] < 0.0 && xi[k] < 0.0)
        .filter_map(|k| {
            let dlog = (-xi[k + 1]).ln() - (-xi[k - 1]).ln();
            let lc = -(d[k + 1] - d[k - 1]) / dlog;
            (lc.is_finite() && dlog != 0.0).then_some((d[k], lc))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exact exponential is recovered to rounding, whatever the start.
    #[test]
    fn exact_exponential_is_recovered() {
        let d: Vec<f64> = (0..40).map(|k| 3.0 + 0.5 * k as f64).collect();
        let xi: Vec<f64> = d.iter().map(|d| -0.03 * (-d / 7.23).exp()).collect();
        let f = fit_exponential(&d, &xi).unwrap();
        assert!((f.decay_length - 7.23).abs() < 1e-8, "{f:?}");
        assert!((f.amplitude - 0.03).abs() < 1e-10, "{f:?}");
        assert!(f.r_squared > 1.0 - 1e-12);
        // No residual, no scatter: the standard errors vanish (to rounding).
        assert!(f.decay_length_se < 1e-9 && f.amplitude_se < 1e-11, "{f:?}");
    }

    /// Standard errors of a line against the textbook closed form: residuals -0.03, 0.09,
    /// -0.09, 0.03 about y = 1.98 t + 1.03 give s^2 = 0.018 / 2, Sxx = 5, so se(slope) =
    /// sqrt(0.009 / 5) and se(intercept) = sqrt(0.009 (1/4 + 1.5^2 / 5)).
    #[test]
    fn line_fit_standard_errors_match_the_closed_form() {
        let f = fit_line(&[0.0, 1.0, 2.0, 3.0], &[1.0, 3.1, 4.9, 7.0]).unwrap();
        assert!((f.slope - 1.98).abs() < 1e-12 && (f.intercept - 1.03).abs() < 1e-12, "{f:?}");
        assert!((f.slope_se - (0.009f64 / 5.0).sqrt()).abs() < 1e-12, "{f:?}");
        assert!((f.intercept_se - (0.009f64 * 0.7).sqrt()).abs() < 1e-12, "{f:?}");
        assert!(fit_line(&[0.0, 1.0], &[0.0, 1.0]).unwrap().slope_se.is_nan());
    }

    #[test]
    fn line_fit_is_exact_on_a_line_and_refuses_one_point() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let y = [1.0, 3.0, 5.0, 7.0];
        let f = fit_line(&t, &y).unwrap();
        assert!((f.slope - 2.0).abs() < 1e-12 && (f.intercept - 1.0).abs() < 1e-12);
        assert!(fit_line(&[1.0], &[1.0]).is_none());
        // Local decay length of an exact exponential is its Lc everywhere.
        let d: Vec<f64> = (0..10).map(|k| k as f64).collect();
        let xi: Vec<f64> = d.iter().map(|d| -(-d / 4.0f64).exp()).collect();
        for (_, lc) in local_decay_length(&d, &xi) {
            assert!((lc - 4.0).abs() < 1e-9);
        }
    }
}
