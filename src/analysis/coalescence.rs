//! The coalescence law of two cylinders (paper Fig. 2D): `Y(t) = exp(l_inf/Lc) - exp(l(t)/Lc)`
//! against t is a straight line while they approach, and the slope that overdamped motion in
//! the single-cylinder profile predicts.
//!
//! Prediction. Linear elasticity with dead loads (Betti): the interaction energy of two
//! cylinders of weight W at centre distance r is `U = -W |xi_1(r)|` with `xi_1 = -A exp(-r/Lc)`
//! the lone-cylinder profile, so with r = l + 2R the force on each is `W A / Lc exp(-(l+2R)/Lc)`.
//! Each drifts at F / zeta (viscous friction), so `dl/dt = -2F/zeta` and
//! `dY/dt = -(1/Lc) exp(l/Lc) dl/dt = 2 W A exp(-2R/Lc) / (zeta Lc^2)`, a constant: the paper's
//! `Delta rho g R^2 L xi_0(0) / (zeta Lc^2)` with xi_0(0) = A exp(-2R/Lc) the dent extrapolated to
//! the cylinder's edge, and the factor 2 because both cylinders move.

use serde::Serialize;

use super::fit::{fit_line, golden_log_search, r_squared, LineFit};
use rapier2d_f64::math::Vector;

use super::run_data::CylinderFrame;
use crate::compute::pair_gap;

/// The fit stops once the gap is below this (length units, about a lattice spacing): closer,
/// the two dents merge under the cylinders and the far-field exponential no longer holds.
pub const END_GAP: f64 = 1.0;

/// The coalescence law of a two-cylinder run, measured and predicted.
#[derive(Debug, Clone, Serialize)]
pub struct CoalescenceLaw {
    /// Decay length Lc used (from the lone-cylinder profile).
    pub decay_length: f64,
    /// Amplitude A used (from the lone-cylinder profile).
    pub amplitude: f64,
    /// Gap at the start of the window (the paper's l_inf).
    pub l_inf: f64,
    /// The fit window in t: [first, last output time].
    pub window: [f64; 2],
    /// The line fitted to Y(t) over the window.
    pub fit: LineFit,
    /// The slope overdamped viscous motion predicts, 2 W A exp(-2R/Lc) / (zeta Lc^2).
    pub predicted_slope: f64,
    /// measured / predicted.
    pub slope_ratio: f64,
    /// Standard error of the ratio from the line fit's slope alone (`fit.slope_se / predicted`).
    pub slope_ratio_se: f64,
    /// [smallest, largest] ratio when Lc and A come from the lone profile's alternative fit
    /// windows (both Y and the prediction recomputed), the default window included.
    pub slope_ratio_window_range: [f64; 2],
    /// (t, l, Y) at every output time.
    pub series: Vec<(f64, f64, f64)>,
    /// When the gap first fell below the cluster tolerance (None if it never did).
    pub contact_time: Option<f64>,
}

/// The first output time at which every cylinder has settled: its vertical speed is below its
/// horizontal one (the fall onto the gel is over and the drift towards the neighbour dominates).
pub(crate) fn settled_index(frames: &[CylinderFrame]) -> Option<usize> {
    frames.iter().position(|f| f.t > 0.0 && f.rows.iter().all(|r| r.vy.abs() < r.vx.abs()))
}

/// The edge-to-edge gap of the two cylinders of one output time (`compute::pair_gap`, across
/// the seam when that is nearer on a periodic gel).
pub(crate) fn frame_gap(f: &CylinderFrame, radius: [f64; 2], period: Option<f64>) -> f64 {
    let (a, b) = (&f.rows[0], &f.rows[1]);
    pair_gap(Vector::new(a.x, a.y), radius[0], Vector::new(b.x, b.y), radius[1], period)
}

/// The last index of the law's window that starts at `settled`: the last output time whose
/// gap is still above `END_GAP` (`settled` itself if none is).
pub(crate) fn window_end(gaps: &[f64], settled: usize) -> usize {
    (settled..gaps.len()).take_while(|&k| gaps[k] > END_GAP).last().unwrap_or(settled)
}

/// The law's ordinate Y = exp(l_inf / Lc) - exp(l / Lc) at gap `l`.
pub(crate) fn law_y(l_inf: f64, l: f64, lc: f64) -> f64 {
    (l_inf / lc).exp() - (l / lc).exp()
}

/// What the coalescence law is computed from.
pub struct LawInput<'a> {
    /// The run's output times, each with both cylinders.
    pub frames: &'a [CylinderFrame],
    /// The two radii.
    pub radius: [f64; 2],
    /// The weight W (the mean of the two).
    pub weight: f64,
    /// Viscous drag zeta (`friction.zeta`).
    pub zeta: f64,
    /// Lc of the lone-cylinder profile.
    pub decay_length: f64,
    /// A of the lone-cylinder profile.
    pub amplitude: f64,
    /// (Lc, A) of the lone profile's alternative fit windows.
    pub window_variants: &'a [(f64, f64)],
    /// The gap below which the two are in contact (`run.cluster_gap`).
    pub cluster_gap: f64,
    /// The gel's period, with periodic walls.
    pub period: Option<f64>,
}

/// The law of a two-cylinder run: Y(t) from the settled drift to a gap of `END_GAP`, its line
/// fit, and the predicted slope.
pub fn coalescence_law(input: &LawInput) -> Result<CoalescenceLaw, String> {
    let lc = input.decay_length;
    if input.frames.iter().any(|f| f.rows.len() != 2) {
        return Err("the coalescence law needs exactly two cylinders".into());
    }
    let settled = settled_index(input.frames).ok_or("the cylinders never settled into a horizontal drift")?;
    let gaps: Vec<f64> = input.frames.iter().map(|f| frame_gap(f, input.radius, input.period)).collect();
    let l_inf = gaps[settled];
    let end = window_end(&gaps, settled);
    let series: Vec<(f64, f64, f64)> =
        input.frames.iter().zip(&gaps).map(|(f, &l)| (f.t, l, law_y(l_inf, l, lc))).collect();
    let (t, y): (Vec<f64>, Vec<f64>) = series[settled..=end].iter().map(|&(t, _, y)| (t, y)).unzip();
    let fit = fit_line(&t, &y).ok_or_else(|| {
        format!("too few output times ({}) between settling and a gap of {END_GAP}", t.len())
    })?;
    let r = 0.5 * (input.radius[0] + input.radius[1]);
    let prediction =
        |lc: f64, amp: f64| 2.0 * input.weight * amp * (-2.0 * r / lc).exp() / (input.zeta * lc * lc);
    let predicted = prediction(lc, input.amplitude);
    let ratio = fit.slope / predicted;
    // The same window of output times, Y and the prediction with another window's Lc and A.
    let mut range = [ratio, ratio];
    for &(lc_v, amp_v) in input.window_variants {
        let y: Vec<f64> = gaps[settled..=end].iter().map(|&l| law_y(l_inf, l, lc_v)).collect();
        if let Some(f) = fit_line(&t, &y) {
            let q = f.slope / prediction(lc_v, amp_v);
            range = [range[0].min(q), range[1].max(q)];
        }
    }
    Ok(CoalescenceLaw {
        decay_length: lc,
        amplitude: input.amplitude,
        l_inf,
        window: [t[0], t[t.len() - 1]],
        fit,
        predicted_slope: predicted,
        slope_ratio: ratio,
        slope_ratio_se: fit.slope_se / predicted,
        slope_ratio_window_range: range,
        contact_time: input.frames.iter().zip(&gaps).find(|(_, &g)| g < input.cluster_gap).map(|(f, _)| f.t),
        series,
    })
}

/// The coalescence law with its decay length free, fitted to gaps against time: the law
/// `exp(l / Lc) = a + b t` (Y linear in t) as the gap `l(t) = Lc ln(a + b t)`. For each Lc
/// the best a and b are the line through `exp(l / Lc)` (`fit_line`); Lc is the one whose
/// gaps have the least squared residual (a golden-section search on log Lc, as for K0).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FreeLawFit {
    /// The law's own decay length Lc.
    pub decay_length: f64,
    /// Its standard error from `s^2 (J^T J)^-1` over (Lc, a, b) (a fit statistic).
    pub decay_length_se: f64,
    /// a: exp(l / Lc) at t = 0.
    pub intercept: f64,
    /// -b: the slope of Y = exp(l_inf / Lc) - exp(l / Lc), positive while they approach.
    pub y_slope: f64,
    /// R^2 of the gaps.
    pub r_squared: f64,
    /// Sum of the squared gap residuals.
    pub residual_sum: f64,
    /// Root mean square gap residual.
    pub rms_residual: f64,
    /// (t, measured gap minus the law's) at each fitted output time.
    pub residuals: Vec<(f64, f64)>,
}

/// `FreeLawFit` of the gaps `l` at times `t` (at least four points, gaps positive), or None.
pub fn fit_free_law(t: &[f64], l: &[f64]) -> Option<FreeLawFit> {
    if t.len() < 4 || t.len() != l.len() || l.iter().any(|&g| !(g > 0.0 && g.is_finite())) {
        return None;
    }
    let line = |lc: f64| fit_line(t, &l.iter().map(|&g| (g / lc).exp()).collect::<Vec<f64>>());
    let model = |lc: f64, f: &LineFit, t: f64| lc * (f.intercept + f.slope * t).ln();
    let cost = |lc: f64| {
        line(lc).map_or(f64::INFINITY, |f| {
            let s: f64 = t.iter().zip(l).map(|(&t, &g)| (g - model(lc, &f, t)).powi(2)).sum();
            if s.is_finite() {
                s
            } else {
                f64::INFINITY
            }
        })
    };
    // From well under the smallest gap (exp(l / Lc) steep) to far over the largest (the law
    // then a straight approach): the same bracket rule as the K0 length's.
    let top = l.iter().cloned().fold(0.0, f64::max);
    let lc = golden_log_search(&cost, 0.05 * top, 1000.0 * top);
    let f = line(lc)?;
    let residuals: Vec<(f64, f64)> = t.iter().zip(l).map(|(&t, &g)| (t, g - model(lc, &f, t))).collect();
    let residual_sum: f64 = residuals.iter().map(|r| r.1 * r.1).sum();
    residual_sum.is_finite().then(|| FreeLawFit {
        decay_length: lc,
        decay_length_se: free_law_se(t, lc, &f, residual_sum),
        intercept: f.intercept,
        y_slope: -f.slope,
        r_squared: r_squared(l, |i| model(lc, &f, t[i])),
        residual_sum,
        rms_residual: (residual_sum / t.len() as f64).sqrt(),
        residuals,
    })
}

/// Lc's standard error: the Jacobian of `Lc ln(a + b t)` in (Lc, a, b) is
/// (ln(a + b t), Lc / (a + b t), Lc t / (a + b t)).
fn free_law_se(t: &[f64], lc: f64, f: &LineFit, residual_sum: f64) -> f64 {
    let mut jtj = nalgebra::Matrix3::zeros();
    for &t in t {
        let u = f.intercept + f.slope * t;
        let j = nalgebra::Vector3::new(u.ln(), lc / u, lc * t / u);
        jtj += j * j.transpose();
    }
    let s2 = residual_sum / (t.len() as f64 - 3.0);
    jtj.try_inverse().map_or(f64::NAN, |m| (m[(0, 0)] * s2).sqrt())
}
