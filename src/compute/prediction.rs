//! When will two neighbours touch? The two-body law of the measured lone profile, integrated
//! over the gap (docs/model.md, "Outcome"; docs/analysis.md, "Predicted slope").
//!
//! Linear elasticity with dead loads: a cylinder of weight W_i sits in the dent of its
//! neighbour j, `xi_j(r) = -a W_j exp(-r / Lc)` with `a = A / W` the lone dent's amplitude per
//! unit weight, so the pair attracts with
//!
//! ```text
//! F(l) = a W_i W_j / Lc exp(-(l + R_i + R_j) / Lc)
//! ```
//!
//! at gap l. Each cylinder drifts at the speed its friction model gives under F (`v_i(F)`, the
//! model's drift law), so `dl/dt = -(v_i + v_j)` and the time to contact is
//! `int_{l_c}^{l} dl' / (v_i(F(l')) + v_j(F(l')))`, l_c the cluster gap. For viscous drag this
//! is the Fig. 2D law exactly: `(exp(l/Lc) - exp(l_c/Lc)) / slope`. It is a two-body estimate
//! from the current gap: the other neighbours' dents and the current velocities are left out.

use serde::{Deserialize, Serialize};

/// The lone cylinder's profile as the law needs it.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct LoneLaw {
    /// Dent amplitude A of the fit `xi = -A exp(-d/Lc)`, divided by the lone cylinder's weight.
    pub amplitude_per_weight: f64,
    /// Decay length Lc of that fit.
    pub decay_length: f64,
}

impl LoneLaw {
    /// The pull between cylinders of weights `wi`, `wj` and radii summing to `radii` at gap `l`.
    pub fn pull(&self, wi: f64, wj: f64, radii: f64, l: f64) -> f64 {
        self.amplitude_per_weight * wi * wj / self.decay_length * (-(l + radii) / self.decay_length).exp()
    }
}

/// One neighbouring pair not in contact.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ContactPrediction {
    /// Cylinder ids, left then right (across the seam for the last pair of a periodic gel).
    pub pair: [usize; 2],
    /// Edge-to-edge gap now.
    pub gap: f64,
    /// The law's pull at this gap (None without a lone profile).
    pub pull: Option<f64>,
    /// Predicted time of contact (absolute simulated time), if the friction models have a
    /// drift law.
    pub time: Option<f64>,
    /// Why there is no time, when there is none.
    pub note: Option<String>,
}

/// A neighbouring pair as the prediction needs it.
pub struct OpenPair {
    /// Cylinder ids, left then right.
    pub pair: [usize; 2],
    /// Edge-to-edge gap now.
    pub gap: f64,
    /// The two cylinders' weights.
    pub weights: [f64; 2],
    /// The sum of their radii.
    pub radii: f64,
}

/// Simpson intervals of the gap integral: its integrand grows like exp(l / (n Lc)), so with
/// h = gap / 400 the relative error (h / n Lc)^4 / 180 stays below 1e-7 for gaps up to 20 Lc.
const INTERVALS: usize = 400;

/// The predicted contact of each open pair at time `now`; `drift(k, force, load)` is the
/// drift speed of the pair's member k (0 or 1) under `force`, or Err(reason).
pub fn predict_contacts(
    pairs: &[OpenPair],
    law: &LoneLaw,
    contact_gap: f64,
    now: f64,
    drift: &dyn Fn(&OpenPair, usize, f64) -> Result<f64, String>,
) -> Vec<ContactPrediction> {
    pairs
        .iter()
        .map(|p| {
            let pull = Some(law.pull(p.weights[0], p.weights[1], p.radii, p.gap));
            let closing = |l: f64| -> Result<f64, String> {
                let f = law.pull(p.weights[0], p.weights[1], p.radii, l);
                Ok(drift(p, 0, f)? + drift(p, 1, f)?)
            };
            let time = integrate_inverse(&closing, contact_gap.min(p.gap), p.gap);
            match time {
                Ok(t) if t.is_finite() => {
                    ContactPrediction { pair: p.pair, gap: p.gap, pull, time: Some(now + t), note: None }
                }
                Ok(_) => ContactPrediction {
                    pair: p.pair,
                    gap: p.gap,
                    pull,
                    time: None,
                    note: Some("the drift law gives no approach at this gap".into()),
                },
                Err(note) => {
                    ContactPrediction { pair: p.pair, gap: p.gap, pull, time: None, note: Some(note) }
                }
            }
        })
        .collect()
}

/// int_a^b dl / speed(l) by Simpson's rule; infinite when the speed vanishes.
fn integrate_inverse(speed: &dyn Fn(f64) -> Result<f64, String>, a: f64, b: f64) -> Result<f64, String> {
    if b <= a {
        return Ok(0.0);
    }
    let h = (b - a) / INTERVALS as f64;
    let mut sum = 0.0;
    for k in 0..=INTERVALS {
        let v = speed(a + h * k as f64)?;
        if v <= 0.0 {
            return Ok(f64::INFINITY);
        }
        let w = if k == 0 || k == INTERVALS {
            1.0
        } else if k % 2 == 1 {
            4.0
        } else {
            2.0
        };
        sum += w / v;
    }
    Ok(sum * h / 3.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Viscous drag has the closed form (exp(l/Lc) - exp(l_c/Lc)) / slope with the Fig. 2D
    /// slope 2 W A exp(-2R/Lc) / (zeta Lc^2); the quadrature must meet it to its error bound.
    #[test]
    fn viscous_prediction_is_the_fig_2d_law() {
        let (w, a, lc, zeta, r) = (30.9, 0.0228, 10.1, 10.0, 3.0);
        let law = LoneLaw { amplitude_per_weight: a / w, decay_length: lc };
        let pair = OpenPair { pair: [0, 1], gap: 10.0, weights: [w, w], radii: 2.0 * r };
        let got = predict_contacts(&[pair], &law, 0.05, 100.0, &|_, _, f| Ok(f / zeta));
        let slope = 2.0 * w * a * (-2.0 * r / lc).exp() / (zeta * lc * lc);
        let exact = ((10.0 / lc).exp() - (0.05 / lc).exp()) / slope;
        let t = got[0].time.unwrap() - 100.0;
        assert!((t / exact - 1.0).abs() < 1e-9, "{t} vs {exact}");
        // A model without a drift law gives its reason instead of a time.
        let pair = OpenPair { pair: [0, 1], gap: 10.0, weights: [w, w], radii: 2.0 * r };
        let none = predict_contacts(&[pair], &law, 0.05, 0.0, &|_, _, _| Err("no law".into()));
        assert_eq!((none[0].time, none[0].note.as_deref()), (None, Some("no law")));
    }
}
