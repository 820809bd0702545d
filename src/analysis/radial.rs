//! The dent around a lone sphere on a 3D slab (docs/analysis.md, "Three dimensions"): the top
//! layer's height field at the last output time, averaged over azimuth in rings around the
//! sphere's centre (nearest images across periodic walls), and two laws fitted to the rings
//! outside the contact zone: the cylinder's exponential, xi = -A exp(-r / Lc), and the point
//! load's modified Bessel function, xi = -A K0(r / l) (the deflection of a thin layer on an
//! elastic foundation). Both have two parameters and are fitted to the same rings, so the one
//! with the smaller residual sum fits better; each carries its standard errors, its R² and
//! the spread of its length over shifted windows, and the verdict is reported per window too.

use std::path::Path;

use nalgebra::Matrix2;
use serde::{Deserialize, Serialize};

use super::bessel::{k0, k1};
use super::fit::{fit_exponential, golden_log_search, r_squared};
use super::profile::{CONTACT_FRACTION, END_FRACTION, START_SHIFTS};
use super::run_data::read_csv;
use super::AnalysisError;
use crate::force::coupling::wall_energy;
use crate::io::format::HeightRow;
use crate::io::{BodySummary, RunFolder};

/// One fitted law.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct LawFit {
    /// `exponential` or `bessel_k0`.
    pub law: &'static str,
    /// Amplitude A.
    pub amplitude: f64,
    /// Its length: Lc (exponential) or l (K0).
    pub length: f64,
    /// Standard error of A from `s^2 (J^T J)^-1` (a fit statistic: `fit`'s module doc).
    pub amplitude_se: f64,
    /// Standard error of the length, likewise.
    pub length_se: f64,
    /// R^2 over the fitted rings.
    pub r_squared: f64,
    /// Sum of squared residuals over the fitted rings.
    pub residual_sum: f64,
    /// Rings fitted.
    pub points: usize,
}

/// A ring of the azimuthal average.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Ring {
    /// Mean horizontal distance of its beads from the centre.
    pub r: f64,
    /// Mean height (y less the unloaded y) of its beads.
    pub height: f64,
    /// Standard error of that mean (the azimuthal scatter; 0 for a ring of one bead).
    pub height_se: f64,
    /// Beads in it.
    pub beads: usize,
}

/// Both laws over one window, and which fits better there.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct WindowFits {
    /// [first ring's r, last r allowed].
    pub window: [f64; 2],
    /// The exponential's Lc.
    pub exponential_length: f64,
    /// The K0 law's l.
    pub bessel_k0_length: f64,
    /// The law with the smaller residual sum.
    pub better: &'static str,
}

/// The lone sphere's dent, analysed.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RadialProfile {
    /// The body analysed (id).
    pub body: usize,
    /// Its centre (x, z) at the time analysed.
    pub centre: [f64; 2],
    /// Simulated time of the height field.
    pub time: f64,
    /// Width of the rings (half the lattice spacing).
    pub ring_width: f64,
    /// The azimuthal average, ring by ring from the centre.
    pub rings: Vec<Ring>,
    /// Largest horizontal distance of a top-layer bead feeling more than `CONTACT_FRACTION`
    /// of the largest wall force.
    pub contact_radius: f64,
    /// The default window: from the first ring outside the contact zone to `END_FRACTION` of
    /// the distance to the nearest wall (half a period with periodic walls).
    pub window: [f64; 2],
    /// xi = -A exp(-r / Lc) over the window.
    pub exponential: LawFit,
    /// xi = -A K0(r / l) over the window.
    pub bessel_k0: LawFit,
    /// The law with the smaller residual sum over the default window.
    pub better: &'static str,
    /// The same fits with the window's start moved out by one, two and three rings.
    pub window_sensitivity: Vec<WindowFits>,
    /// The dent under the centre: minus the innermost ring's mean height.
    pub settling_depth: f64,
}

/// The columns of bodies.csv the analysis reads.
#[derive(Debug, Deserialize)]
struct BodyPosition {
    t: f64,
    id: usize,
    x: f64,
    y: f64,
    z: f64,
}

/// The radial profile of the lone sphere of the 3D run folder `dir` at its last output time.
pub fn analyze_slab(dir: &Path) -> Result<RadialProfile, AnalysisError> {
    crate::io::seal::verify(dir, &["scenario.toml", "bodies.csv", "surface.csv", "summary.json"])
        .map_err(|e| AnalysisError::new(&e.file, &e.message))?;
    let summary_path = dir.join("summary.json");
    let summary = RunFolder::read_summary(dir)
        .map_err(|m| AnalysisError::new(&summary_path, &m))?
        .ok_or_else(|| AnalysisError::new(&summary_path, "missing: the run wrote no summary"))?;
    let [sphere] = summary.bodies.as_slice() else {
        return Err(AnalysisError::new(
            &summary_path,
            &format!(
                "the radial profile is measured around a lone sphere; this run has {} bodies",
                summary.bodies.len()
            ),
        ));
    };
    if sphere.shape != "sphere" {
        return Err(AnalysisError::new(
            &summary_path,
            "the radial profile is measured around a sphere, not a rod",
        ));
    }
    let mut warnings = Vec::new();
    let bodies: Vec<BodyPosition> = read_csv(&dir.join("bodies.csv"), &mut warnings)?;
    let heights: Vec<HeightRow> = read_csv(&dir.join("surface.csv"), &mut warnings)?;
    let last = bodies.last().ok_or_else(|| AnalysisError::new(&dir.join("bodies.csv"), "holds no row"))?;
    let top: Vec<&HeightRow> = heights.iter().filter(|h| h.t == last.t).collect();
    if top.is_empty() {
        return Err(AnalysisError::new(&dir.join("surface.csv"), &format!("holds no row at t = {}", last.t)));
    }
    let lattice = &summary.lattice;
    let periods = [lattice.period, summary.period_z];
    let extent = |c: usize| {
        let v = top.iter().map(|h| if c == 0 { h.x } else { h.z });
        let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)));
        [lo, hi]
    };
    let input =
        SlabDent { sphere, centre: [last.x, last.y, last.z], extents: [extent(0), extent(1)], periods };
    radial_profile(&top, &input, lattice.spacing, last.t, last.id)
        .map_err(|m| AnalysisError::new(&dir.join("surface.csv"), &m))
}

/// What `radial_profile` measures around.
struct SlabDent<'a> {
    sphere: &'a BodySummary,
    /// Centre x, y, z.
    centre: [f64; 3],
    /// [lo, hi] of the top layer's x and z.
    extents: [[f64; 2]; 2],
    periods: [Option<f64>; 2],
}

fn radial_profile(
    top: &[&HeightRow],
    s: &SlabDent,
    spacing: f64,
    time: f64,
    body: usize,
) -> Result<RadialProfile, String> {
    let [cx, cy, cz] = s.centre;
    let image = |d: f64, p: Option<f64>| p.map_or(d, |p| d - p * (d / p).round());
    let r: Vec<f64> =
        top.iter().map(|h| image(h.x - cx, s.periods[0]).hypot(image(h.z - cz, s.periods[1]))).collect();
    let contact_radius = contact_radius(top, &r, s.sphere.sigma, cy)?;
    let ring_width = 0.5 * spacing;
    let rings = rings(&r, top, ring_width);
    let end = END_FRACTION * s.nearest_wall();
    let outside: Vec<&Ring> = rings.iter().filter(|g| g.r > contact_radius && g.r <= end).collect();
    let fits_from = |skip: usize| -> Option<(LawFit, LawFit, [f64; 2])> {
        let (d, xi): (Vec<f64>, Vec<f64>) = outside.iter().skip(skip).map(|g| (g.r, g.height)).unzip();
        let window = [*d.first()?, end];
        Some((exponential(&d, &xi)?, bessel(&d, &xi)?, window))
    };
    let (exp_fit, k0_fit, window) = fits_from(0).ok_or_else(|| {
        format!(
            "too few rings between the contact zone (r <= {contact_radius:.2}) and {end:.2} (half the distance to \
             the nearest wall) to fit: make the slab wider"
        )
    })?;
    let better =
        |e: &LawFit, k: &LawFit| if k.residual_sum < e.residual_sum { "bessel_k0" } else { "exponential" };
    let window_sensitivity = START_SHIFTS
        .iter()
        .filter_map(|&skip| fits_from(skip))
        .map(|(e, k, window)| WindowFits {
            window,
            exponential_length: e.length,
            bessel_k0_length: k.length,
            better: better(&e, &k),
        })
        .collect();
    Ok(RadialProfile {
        body,
        centre: [cx, cz],
        time,
        ring_width,
        settling_depth: -rings.first().map_or(f64::NAN, |g| g.height),
        rings,
        contact_radius,
        window,
        better: better(&exp_fit, &k0_fit),
        exponential: exp_fit,
        bessel_k0: k0_fit,
        window_sensitivity,
    })
}

/// The contact zone's radius: the largest r of the beads the sphere's wall (centre height
/// `cy`) pushes on with more than `CONTACT_FRACTION` of the largest push (the 2D rule).
fn contact_radius(top: &[&HeightRow], r: &[f64], sigma: f64, cy: f64) -> Result<f64, String> {
    let force: Vec<f64> =
        top.iter().zip(r).map(|(h, &r)| wall_energy(sigma, f64::INFINITY, r.hypot(h.y - cy)).1).collect();
    let max_force = force.iter().cloned().fold(0.0, f64::max);
    if max_force <= 0.0 {
        return Err("no top-layer bead feels the sphere: it is not on the slab".into());
    }
    Ok(r.iter()
        .zip(&force)
        .filter(|(_, &f)| f > CONTACT_FRACTION * max_force)
        .map(|(&r, _)| r)
        .fold(0.0, f64::max))
}

impl SlabDent<'_> {
    /// The distance to the nearest wall (half a period along a periodic axis), x or z.
    fn nearest_wall(&self) -> f64 {
        (0..2)
            .map(|c| match self.periods[c] {
                Some(p) => 0.5 * p,
                None => {
                    (self.centre[2 * c] - self.extents[c][0]).min(self.extents[c][1] - self.centre[2 * c])
                }
            })
            .fold(f64::INFINITY, f64::min)
    }
}

/// Rings of `width` from the centre, each with its beads' mean r and height (empty rings left
/// out).
pub(crate) fn rings(r: &[f64], top: &[&HeightRow], width: f64) -> Vec<Ring> {
    let n = r.iter().map(|&r| (r / width) as usize).max().map_or(0, |m| m + 1);
    let mut sums = vec![(0.0, 0.0, 0.0, 0usize); n];
    for (&r, h) in r.iter().zip(top) {
        let s = &mut sums[(r / width) as usize];
        *s = (s.0 + r, s.1 + h.height, s.2 + h.height * h.height, s.3 + 1);
    }
    sums.into_iter()
        .filter(|s| s.3 > 0)
        .map(|(sr, sh, sh2, k)| {
            let n = k as f64;
            let mean = sh / n;
            let var = if k > 1 { ((sh2 - n * mean * mean) / (n - 1.0)).max(0.0) } else { 0.0 };
            Ring { r: sr / n, height: mean, height_se: (var / n).sqrt(), beads: k }
        })
        .collect()
}

/// The exponential law (`fit::fit_exponential`) as a `LawFit`.
pub(crate) fn exponential(d: &[f64], xi: &[f64]) -> Option<LawFit> {
    let f = fit_exponential(d, xi)?;
    let residual_sum = d.iter().zip(xi).map(|(&d, &x)| (x - f.eval(d)).powi(2)).sum();
    Some(LawFit {
        law: "exponential",
        amplitude: f.amplitude,
        length: f.decay_length,
        amplitude_se: f.amplitude_se,
        length_se: f.decay_length_se,
        r_squared: f.r_squared,
        residual_sum,
        points: d.len(),
    })
}

/// xi = -A K0(r / l): for each l the best A is linear least squares, so l is found by a
/// golden-section search of the residual sum over [0.05, 1000] times the window's mean r (on
/// log l); the standard errors from the Jacobian (K0(r/l), A K1(r/l) r / l^2) at the fit.
fn bessel(d: &[f64], xi: &[f64]) -> Option<LawFit> {
    if d.len() < 3 || d.iter().any(|&r| r <= 0.0) {
        return None;
    }
    let best_amp = |l: f64| {
        let (num, den) = d.iter().zip(xi).fold((0.0, 0.0), |(n, m), (&r, &x)| {
            let k = k0(r / l);
            (n - x * k, m + k * k)
        });
        num / den
    };
    let cost = |l: f64| {
        let a = best_amp(l);
        d.iter().zip(xi).map(|(&r, &x)| (x + a * k0(r / l)).powi(2)).sum::<f64>()
    };
    let mean_r = d.iter().sum::<f64>() / d.len() as f64;
    let l = golden_log_search(&cost, 0.05 * mean_r, 1000.0 * mean_r);
    let a = best_amp(l);
    let mut jtj = Matrix2::zeros();
    for &r in d {
        let j = nalgebra::Vector2::new(k0(r / l), -a * k1(r / l) * r / (l * l));
        jtj += j * j.transpose();
    }
    let residual_sum = cost(l);
    let s2 = residual_sum / (d.len() as f64 - 2.0).max(1.0);
    let cov = jtj.try_inverse().map(|m| m * s2).unwrap_or_else(|| Matrix2::repeat(f64::NAN));
    (a.is_finite() && l.is_finite()).then(|| LawFit {
        law: "bessel_k0",
        amplitude: a,
        length: l,
        amplitude_se: cov[(0, 0)].sqrt(),
        length_se: cov[(1, 1)].sqrt(),
        r_squared: r_squared(xi, |i| -a * k0(d[i] / l)),
        residual_sum,
        points: d.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(law: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<f64>) {
        (1..30).map(|i| 2.0 + 0.5 * i as f64).map(|r| (r, law(r))).unzip()
    }

    /// Each law, fitted to exact data of its own form, gives back its parameters (to the
    /// search's and LM's convergence, 1e-6 relative) and fits better than the other law.
    #[test]
    fn each_law_recovers_its_own_data_and_wins_on_it() {
        let (d, xi) = grid(|r| -0.02 * (-r / 4.0).exp());
        let (e, k) = (exponential(&d, &xi).unwrap(), bessel(&d, &xi).unwrap());
        assert!((e.length / 4.0 - 1.0).abs() < 1e-6 && (e.amplitude / 0.02 - 1.0).abs() < 1e-6, "{e:?}");
        assert!(e.residual_sum < k.residual_sum);
        let (d, xi) = grid(|r| -0.03 * k0(r / 5.0));
        let (e, k) = (exponential(&d, &xi).unwrap(), bessel(&d, &xi).unwrap());
        assert!((k.length / 5.0 - 1.0).abs() < 1e-6 && (k.amplitude / 0.03 - 1.0).abs() < 1e-6, "{k:?}");
        assert!(k.residual_sum < e.residual_sum && k.r_squared > 0.999_999);
    }

    /// The rings' means and standard errors are the beads' (two beads at r 1.1 and 1.3 in
    /// one ring of width 0.5, heights -1 and -3: mean -2, se = sd / sqrt 2 = 1).
    #[test]
    fn rings_average_their_beads() {
        let rows: Vec<HeightRow> = [(-1.0, 1.1), (-3.0, 1.3), (0.5, 2.6)]
            .iter()
            .map(|&(height, x)| HeightRow { t: 0.0, id: 0, x, z: 0.0, y: 0.0, height })
            .collect();
        let refs: Vec<&HeightRow> = rows.iter().collect();
        let r: Vec<f64> = rows.iter().map(|h| h.x).collect();
        let g = rings(&r, &refs, 0.5);
        assert_eq!(g.len(), 2);
        assert!((g[0].r - 1.2).abs() < 1e-15 && g[0].height == -2.0 && (g[0].height_se - 1.0).abs() < 1e-15);
        assert_eq!((g[1].beads, g[1].height, g[1].height_se), (1, 0.5, 0.0));
    }
}
