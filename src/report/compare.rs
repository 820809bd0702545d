//! The one function that compares a model value with a reference:
//! every "agrees" or "does not reproduce" of REPORT.md is a `Comparison` made here, with its
//! tolerance and where the tolerance comes from.

use serde::Serialize;

use super::paper::{LC_FIG2B, LC_FIG3};
use super::studies::Reproduction;
use crate::analysis::coalescence::CoalescenceLaw;
use crate::analysis::profile::ProfileAnalysis;

/// A model value against a reference value.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// What is compared.
    pub quantity: String,
    /// The model's value.
    pub model: f64,
    /// The reference value (the paper's, or another run's).
    pub reference: f64,
    /// 100 (model / reference - 1).
    pub difference_percent: f64,
    /// The tolerance, in % of the reference.
    pub tolerance_percent: f64,
    /// What the tolerance is.
    pub tolerance_from: String,
    /// The candidates the tolerance is the larger of (e.g. 3 standard errors, a window spread).
    pub tolerance_parts: Vec<f64>,
    /// |model - reference| <= tolerance.
    pub agrees: bool,
}

/// Compares `model` with `reference` within `tolerance` (absolute, in the reference's units).
pub fn compare(quantity: &str, model: f64, reference: f64, tolerance: Tolerance) -> Comparison {
    let Tolerance { value: tolerance, from: tolerance_from, parts: tolerance_parts } = tolerance;
    Comparison {
        quantity: quantity.into(),
        model,
        reference,
        difference_percent: 100.0 * (model / reference - 1.0),
        tolerance_percent: 100.0 * tolerance / reference.abs(),
        tolerance_from,
        tolerance_parts,
        agrees: (model - reference).abs() <= tolerance,
    }
}

impl Comparison {
    /// "agrees to 0.3 % (tolerance 2.5 %: ...)" or "does not reproduce: 10.10 vs 7.23 (+39.7 %;
    /// tolerance ...)", the values with `digits` decimals.
    pub fn sentence(&self, digits: usize) -> String {
        if self.agrees {
            format!(
                "agrees to {:.1} % (tolerance {:.1} %: {})",
                self.difference_percent.abs(),
                self.tolerance_percent,
                self.tolerance_from
            )
        } else {
            format!(
                "does not reproduce: {:.digits$} vs {:.digits$} ({:+.1} %; tolerance {:.1} %: {})",
                self.model,
                self.reference,
                self.difference_percent,
                self.tolerance_percent,
                self.tolerance_from
            )
        }
    }
}

/// An absolute tolerance, the larger of `parts`, and a sentence saying what it is.
#[derive(Debug, Clone)]
pub struct Tolerance {
    /// The tolerance (absolute, in the reference's units).
    pub value: f64,
    /// What it is.
    pub from: String,
    /// The candidates it is the larger of.
    pub parts: Vec<f64>,
}

/// The uncertainty we give a fitted Lc: the larger of 3 standard errors and the largest
/// distance of another window's Lc from it (docs/analysis.md, "Uncertainty of Lc").
pub fn lc_tolerance(p: &ProfileAnalysis) -> Tolerance {
    let se3 = 3.0 * p.fit.decay_length_se;
    let window = p.window_sensitivity.decay_length_deviation(p.fit.decay_length);
    Tolerance {
        value: se3.max(window),
        from: format!(
            "the larger of 3 standard errors ({se3:.2}) and the window spread ({window:.2}) of our Lc"
        ),
        parts: vec![se3, window],
    }
}

/// The same for the Fig. 2D ratio: 3 standard errors of the slope, or the ratio's largest
/// distance from its value over the Lc fit windows.
pub fn ratio_tolerance(l: &CoalescenceLaw) -> Tolerance {
    let se3 = 3.0 * l.slope_ratio_se;
    let [lo, hi] = l.slope_ratio_window_range;
    let window = (hi - l.slope_ratio).max(l.slope_ratio - lo);
    Tolerance {
        value: se3.max(window),
        from: format!(
            "the larger of 3 standard errors of the slope ({se3:.4}) and the ratio's spread over the Lc \
             fit windows ({window:.3})"
        ),
        parts: vec![se3, window],
    }
}

/// Every comparison of REPORT.md.
#[derive(Debug, Clone, Serialize)]
pub struct Comparisons {
    /// single.toml's Lc against Fig. 2B's 7.23.
    pub lc_fig2b: Comparison,
    /// The five-cylinder gel's lone Lc against Fig. 3's 10.03.
    pub lc_fig3: Comparison,
    /// The five-cylinder gel's Lc against single.toml's (tolerance: both uncertainties added).
    pub lc_between_gels: Comparison,
    /// Fig. 2D: measured / predicted slope against 1.
    pub slope_ratio: Option<Comparison>,
}

/// Every comparison REPORT.md makes, from the reproduction.
pub fn comparisons(r: &Reproduction) -> Comparisons {
    let single = &r.single.analysis.reference.profile;
    let five = &r.five.analysis.reference.profile;
    let (ts, tf) = (lc_tolerance(single), lc_tolerance(five));
    let both = Tolerance {
        value: ts.value + tf.value,
        from: format!("the two Lc's uncertainties added ({:.2} + {:.2})", ts.value, tf.value),
        parts: vec![ts.value, tf.value],
    };
    Comparisons {
        lc_fig2b: compare("Lc, Fig. 2B", single.fit.decay_length, LC_FIG2B, ts),
        lc_fig3: compare("Lc, Fig. 3", five.fit.decay_length, LC_FIG3, tf),
        lc_between_gels: compare(
            "Lc, Fig. 3 gel against Fig. 2 gel",
            five.fit.decay_length,
            single.fit.decay_length,
            both,
        ),
        slope_ratio: r
            .pair
            .analysis
            .coalescence
            .as_ref()
            .map(|l| compare("Fig. 2D slope, measured / predicted", l.slope_ratio, 1.0, ratio_tolerance(l))),
    }
}
