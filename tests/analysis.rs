//! The analysis against known answers: the profile fit on synthetic data with noise (its error
//! and its reported standard errors against the least-squares covariance), a single cylinder's
//! profile on the default gel from damped dynamics against FIRE and against its own window
//! spread, the coalescence law of two cylinders against the slope the lone profile predicts,
//! and bad input. Each tolerance says what it is derived from and which wrong model fails it.

mod common;

use cheerios::analysis::fit::fit_exponential;
use cheerios::analysis::lone::analyze_run;
use cheerios::io::RunFolder;
use cheerios::ops::write_relaxed;
use cheerios::relax::{relax, RelaxOptions};
use cheerios::util::SplitMix64;
use cheerios::Scenario;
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
    let (mut sum_se_lc, mut sum_se_a) = (0.0, 0.0);
    for _ in 0..trials {
        let xi: Vec<f64> = d.iter().map(|d| -a * (-d / lc).exp() + sigma * gaussian(&mut rng)).collect();
        let f = fit_exponential(&d, &xi).expect("the fit converges");
        assert!((f.decay_length - lc).abs() < 4.0 * se_lc, "Lc {} vs {lc} (se {se_lc})", f.decay_length);
        assert!((f.amplitude - a).abs() < 4.0 * se_a, "A {} vs {a} (se {se_a})", f.amplitude);
        sum_err += f.decay_length - lc;
        sum_se_lc += f.decay_length_se;
        sum_se_a += f.amplitude_se;
    }
    // The fit's own standard errors (s^2 (J^T J)^-1 at the fitted parameters, s^2 from the
    // residuals) estimate the true ones: each trial's s^2 has 38 degrees of freedom (11 %
    // scatter in s), so the mean over 50 trials is within 10 % (6 of its standard errors).
    let (mean_se_lc, mean_se_a) = (sum_se_lc / trials as f64, sum_se_a / trials as f64);
    assert!((mean_se_lc / se_lc - 1.0).abs() < 0.1, "mean reported se(Lc) {mean_se_lc} vs {se_lc}");
    assert!((mean_se_a / se_a - 1.0).abs() < 0.1, "mean reported se(A) {mean_se_a} vs {se_a}");
    let mean = sum_err / trials as f64;
    assert!(mean.abs() < 4.0 * se_lc / (trials as f64).sqrt(), "mean Lc error {mean} (se {se_lc})");
}

/// Regression pins, blessed from this program's own output (not independent values): what
/// single.toml's profile gives on the default gel (docs/analysis.md, "Uncertainty of Lc"):
/// Lc = 10.097 ± 0.046 (standard error), 10.05-10.35 over the alternative windows; A = 0.02283
/// ± 0.00011, 0.0220-0.0229 over the windows; R^2 = 0.99941. The independent checks of the
/// same physics are the FIRE minimum (below) and the LAMMPS trajectory (tests/reference.rs).
const PINNED_LC_SINGLE: f64 = 10.097;
const PINNED_A_SINGLE: f64 = 0.02283;

/// single.toml on the default gel, settled by damped dynamics (100 time units) and relaxed by
/// FIRE: two solvers of one energy, so the fits agree within 3 standard errors of the
/// dynamics' fit (Lc 0.14, A 0.5 %; measured: 1e-4 and 1e-6). A dynamics that had not settled
/// fails it (t = 10: Lc 9.85, 5 standard errors off) and so does a weight that the dynamics
/// applies differently from the energy (Rapier's gravity_scale 10 % heavy: A 10 % off, 20
/// standard errors). Then the model's own numbers, each bounded by what the fit and the window
/// spread say it is known to:
/// - 1 - R^2 < 1e-3 (measured 5.9e-4): the profile is exponential over the window;
/// - the window spread (max - min over the windows) below 6 % of Lc, twice the measured 3.0 %
///   (a near-field inside the window, such as a contact zone cut at 10 % instead of 1 % of the
///   largest bead force, fails it);
/// - Lc and A within their window spread of the values above (Lc 3 %, A 4 %): a change of the
///   model that moves them further changes a reported result (a 10 % heavier cylinder moves A
///   by 10 %; the square lattice moves Lc by 5 %).
#[test]
fn single_cylinder_profile_dynamics_against_fire_and_its_uncertainty() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("dynamics");
    common::run_into(&common::scenario_path("single.toml"), &run, &[]);
    let a = analyze_run(&run, None).expect("the run analyses");
    let p = &a.reference.profile;

    let s = Scenario::load(&common::scenario_path("single.toml"), &[]).unwrap();
    let mut sim = s.simulation().unwrap();
    let report = relax(&mut sim, RelaxOptions::default()).unwrap();
    assert!(report.converged, "{report:?}");
    let folder = RunFolder::create(&dir.path().join("fire"), false).unwrap();
    write_relaxed(&s, &sim, &folder, &report).unwrap();
    let q = analyze_run(&folder.dir, None).unwrap().reference.profile;
    let (lc, se) = (p.fit.decay_length, p.fit.decay_length_se);
    assert!(se > 0.0 && p.fit.amplitude_se > 0.0, "{:?}", p.fit);
    assert!(
        (lc - q.fit.decay_length).abs() < 3.0 * se,
        "Lc {lc} (dynamics) vs {} (FIRE), se {se}",
        q.fit.decay_length
    );
    assert!(
        (p.fit.amplitude - q.fit.amplitude).abs() < 3.0 * p.fit.amplitude_se,
        "A {} (dynamics) vs {} (FIRE), se {}",
        p.fit.amplitude,
        q.fit.amplitude,
        p.fit.amplitude_se
    );

    assert!(1.0 - p.fit.r_squared < 1e-3, "R^2 = {}", p.fit.r_squared);
    let w = &p.window_sensitivity;
    assert_eq!(w.variants.len(), 5, "every alternative window fits");
    let [lo, hi] = w.decay_length_range;
    assert!(lo <= lc && lc <= hi);
    assert!((hi - lo) / lc < 0.06, "window spread {lo}-{hi} of Lc = {lc}");
    assert!(
        (lc - PINNED_LC_SINGLE).abs() < 0.03 * PINNED_LC_SINGLE,
        "Lc = {lc}, expected {PINNED_LC_SINGLE} within 3 %"
    );
    let amp = p.fit.amplitude;
    assert!(
        (amp - PINNED_A_SINGLE).abs() < 0.04 * PINNED_A_SINGLE,
        "A = {amp}, expected {PINNED_A_SINGLE} within 4 %"
    );
    // The alternative windows: start 1, 2, 3 beads out (one spacing each), end at 0.4 and 0.6
    // of the wall distance (50 here).
    let starts: Vec<f64> = w.variants[..3].iter().map(|v| v.window[0] - p.window[0]).collect();
    for (k, d) in starts.iter().enumerate() {
        assert!((d - (k + 1) as f64).abs() < 0.05, "start shift {d} for {} spacings", k + 1);
    }
    assert!((w.variants[3].window[1] - 20.0).abs() < 1e-9 && (w.variants[4].window[1] - 30.0).abs() < 1e-9);

    // Window: starts past the contact zone, ends at half the distance to the nearest wall (25).
    assert!(p.window[0] > p.contact_zone.half_width && (p.window[1] - 25.0).abs() < 1e-9);
    assert!(p.settling_depth > -p.fit.eval(p.window[0]));
    // Mirror symmetry of the gel about the centred cylinder: it stays at x = 50.
    assert!((a.settling[0].x - 50.0).abs() < 1e-6);
}

/// pair.toml on the default gel: Fig. 2D's law is a straight line (1 - R^2 < 1e-3, measured
/// 2.3e-4), and its slope against 2 W A exp(-2R/Lc) / (zeta Lc^2) from the lone profile (an
/// independent reference: it uses no data of the pair run) is 1 within 2.5 % plus 3 standard
/// errors of the slope. Why: measured 0.987 ± 0.0003, so 1.3 % off (the prediction superposes
/// lone profiles and ignores the gel's own dissipation); 2.5 % is about twice that, and the
/// ratio moves by up to 1.8 % with the Lc window (0.984-1.018). It fails for a drift 7 % too
/// fast (friction zeta 7 % low in the dynamics, like Rapier's own linear damping, docs/model.md),
/// for a cylinder 10 % heavier than the analysis assumes, and for a prediction that puts the
/// dent's edge at the coupling stand-off 0.9 R instead of R (exp(-1.8R/Lc): 7 % off); the old
/// 15 % passed all three. The pair ends as one cluster, and Fig. 2C's ordinate rises
/// monotonically with the gap.
#[test]
fn two_cylinder_coalescence_law_is_linear_and_matches_the_prediction() {
    let dir = tempfile::tempdir().unwrap();
    common::run_into(&common::scenario_path("pair.toml"), dir.path(), &[]);
    let a = analyze_run(dir.path(), None).expect("the run analyses");
    let law = a.coalescence.as_ref().expect("two cylinders have a coalescence law");
    assert!(1.0 - law.fit.r_squared < 1e-3, "R^2 = {}", law.fit.r_squared);
    let tolerance = 0.025 + 3.0 * law.slope_ratio_se;
    assert!(
        (law.slope_ratio - 1.0).abs() < tolerance,
        "measured/predicted = {} ± {} (tolerance {tolerance})",
        law.slope_ratio,
        law.slope_ratio_se
    );
    let [lo, hi] = law.slope_ratio_window_range;
    assert!(lo <= law.slope_ratio && law.slope_ratio <= hi && hi - lo < 0.1, "window range {lo}-{hi}");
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
    let e = analyze_run(&missing, None).expect_err("a missing folder is refused");
    assert!(e.to_string().contains("nope"), "{e}");

    let run = dir.path().join("run");
    common::run_into(&common::scenario_path("single.toml"), &run, &["run.duration=2"]);
    let surface = run.join("surface.csv");
    let good = std::fs::read_to_string(&surface).unwrap();
    std::fs::remove_file(&surface).unwrap();
    let e = analyze_run(&run, None).expect_err("no surface.csv is refused");
    assert!(e.to_string().contains("surface.csv"), "{e}");
    let (code, _, err) = common::cheerios(&["analyze", run.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("surface.csv"), "{err}");

    // A sealed run refuses any edit (tests/run_folder.rs); the readers' own checks are for a
    // folder without a seal (a run killed before its last write).
    std::fs::remove_file(run.join("checksums.json")).unwrap();
    std::fs::write(&surface, good.replace("39.7", "3x.7")).unwrap();
    let e = analyze_run(&run, None).expect_err("a corrupt CSV is refused");
    assert!(e.to_string().contains("surface.csv") && e.to_string().contains("row"), "{e}");
    std::fs::write(run.join("cylinders.csv"), "t,id\n1,0\n").unwrap();
    let (code, _, err) = common::cheerios(&["analyze", run.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("cylinders.csv"), "{err}");
}
