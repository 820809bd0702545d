//! The analysis against known answers: the profile fit on synthetic data with noise (its error
//! against the least-squares covariance), a single cylinder's profile on the default gel, the
//! coalescence law of two cylinders against the slope the lone profile predicts, and bad input.

#[path = "analysis_common.rs"]
mod common;

use cheerios::analysis::fit::fit_exponential;
use cheerios::analysis::{analyze, ReferenceSource};
use cheerios::util::SplitMix64;
use nalgebra::Matrix2;

/// Standard normal deviates (Box-Muller) from the project's seeded generator.
fn gaussian(rng: &mut SplitMix64) -> f64 {
    let (u, v) = (rng.next_f64().max(1e-300), rng.next_f64());
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// A synthetic exponential with Gaussian noise: over 50 noisy copies, every fitted Lc and A is
/// within 4 standard errors (from the least-squares covariance sigma^2 (J^T J)^-1 at the true
/// parameters) of the truth, and the mean error of Lc is within 4 standard errors of the mean.
/// A fit that were biased or wrongly weighted would fail the second.
#[test]
fn fit_recovers_lc_and_a_from_a_noisy_exponential() {
    let (a, lc, sigma) = (0.023, 10.1, 2e-4);
    let d: Vec<f64> = (0..40).map(|k| 6.0 + 0.5 * k as f64).collect();
    let mut jtj = Matrix2::zeros();
    for &d in &d {
        let e = (-d / lc).exp();
        let j = nalgebra::Vector2::new(e, a * e * d / (lc * lc));
        jtj += j * j.transpose();
    }
    let cov = jtj.try_inverse().unwrap() * sigma * sigma;
    let (se_a, se_lc) = (cov[(0, 0)].sqrt(), cov[(1, 1)].sqrt());
    let mut rng = SplitMix64::new(7);
    let trials = 50;
    let mut sum_err = 0.0;
    for _ in 0..trials {
        let xi: Vec<f64> = d.iter().map(|d| -a * (-d / lc).exp() + sigma * gaussian(&mut rng)).collect();
        let f = fit_exponential(&d, &xi).expect("the fit converges");
        assert!((f.decay_length - lc).abs() < 4.0 * se_lc, "Lc {} vs {lc} (se {se_lc})", f.decay_length);
        assert!((f.amplitude - a).abs() < 4.0 * se_a, "A {} vs {a} (se {se_a})", f.amplitude);
        sum_err += f.decay_length - lc;
    }
    let mean = sum_err / trials as f64;
    assert!(mean.abs() < 4.0 * se_lc / (trials as f64).sqrt(), "mean Lc error {mean} (se {se_lc})");
}

/// single.toml on the default gel: the profile is near-exponential over the window (R^2 > 0.99)
/// and Lc / H lies in [0.2, 0.3]. Why that range: in the sensitivity study (docs/analysis.md)
/// Lc = 5.0, 10.1, 13.5 for H = 20, 40, 60 (0.22-0.25 H) while K, rho, lattice, walls, cutoff
/// and width move it by at most 6 %. The dent under the cylinder is deeper than the fit at the
/// window's start (the profile is monotonic towards the cylinder).
#[test]
fn single_cylinder_profile_is_exponential_with_lc_set_by_depth() {
    let dir = tempfile::tempdir().unwrap();
    common::run_into(&common::scenario("single.toml"), dir.path(), &[]);
    let a = analyze(dir.path(), ReferenceSource::Simulate).expect("the run analyses");
    let p = &a.reference.profile;
    assert!(p.fit.r_squared > 0.99, "R^2 = {}", p.fit.r_squared);
    let h = 40.0;
    assert!((0.2 * h..0.3 * h).contains(&p.fit.decay_length), "Lc = {}", p.fit.decay_length);
    // Window: starts past the contact zone, ends at half the distance to the nearest wall (25).
    assert!(p.window[0] > p.contact_zone.half_width && (p.window[1] - 25.0).abs() < 1e-9);
    assert!(p.settling_depth > -p.fit.eval(p.window[0]));
    // Mirror symmetry of the gel about the centred cylinder: it stays at x = 50.
    assert!((a.settling[0].x - 50.0).abs() < 1e-6);
}

/// pair.toml on the default gel: Fig. 2D's law is a straight line (R^2 > 0.99), and its slope
/// is within 15 % of 2 W A exp(-2R/Lc) / (zeta Lc^2) from the lone profile (an independent
/// reference: it uses no data of the pair run). 15 %: the prediction superposes lone profiles
/// and ignores the gel's own dissipation as the dents move; at the defaults it is 1.3 % off.
/// The pair ends as one cluster, and Fig. 2C's ordinate rises monotonically with the gap.
#[test]
fn two_cylinder_coalescence_law_is_linear_and_matches_the_prediction() {
    let dir = tempfile::tempdir().unwrap();
    common::run_into(&common::scenario("pair.toml"), dir.path(), &[]);
    let a = analyze(dir.path(), ReferenceSource::Simulate).expect("the run analyses");
    let law = a.coalescence.as_ref().expect("two cylinders have a coalescence law");
    assert!(law.fit.r_squared > 0.99, "R^2 = {}", law.fit.r_squared);
    assert!((law.slope_ratio - 1.0).abs() < 0.15, "measured/predicted = {}", law.slope_ratio);
    assert_eq!(a.clusters.as_ref().unwrap().final_clusters, 1);
    let depth = a.depth_vs_gap.as_ref().expect("Fig. 2C data");
    let mut by_gap: Vec<(f64, f64)> = depth.series.iter().map(|s| (s.0, s.2)).collect();
    by_gap.sort_by(|x, y| x.0.total_cmp(&y.0));
    assert!(by_gap.windows(2).all(|w| w[1].1 >= w[0].1 - 1e-4), "Fig. 2C is not monotonic");
}

/// Bad input never panics: a missing folder, one without surface.csv and a corrupt CSV give an
/// error naming the file, and the CLI exits with code 2.
#[test]
fn bad_run_folders_are_refused_with_the_file_named() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope");
    let e = analyze(&missing, ReferenceSource::Simulate).expect_err("a missing folder is refused");
    assert!(e.to_string().contains("nope"), "{e}");

    let run = dir.path().join("run");
    common::run_into(&common::scenario("single.toml"), &run, &["run.duration=2"]);
    let surface = run.join("surface.csv");
    let good = std::fs::read_to_string(&surface).unwrap();
    std::fs::remove_file(&surface).unwrap();
    let e = analyze(&run, ReferenceSource::Simulate).expect_err("no surface.csv is refused");
    assert!(e.to_string().contains("surface.csv"), "{e}");
    let (code, _, err) = common::cheerios(&["analyze", run.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("surface.csv"), "{err}");

    std::fs::write(&surface, good.replace("39.7", "3x.7")).unwrap();
    let e = analyze(&run, ReferenceSource::Simulate).expect_err("a corrupt CSV is refused");
    assert!(e.to_string().contains("surface.csv") && e.to_string().contains("row"), "{e}");
    std::fs::write(run.join("cylinders.csv"), "t,id\n1,0\n").unwrap();
    let (code, _, err) = common::cheerios(&["analyze", run.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("cylinders.csv"), "{err}");
}
